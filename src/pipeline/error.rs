//! The frame pipeline's error: the part that refused the frame.

use core::fmt;

use crate::apply::error::ApplyError;
use crate::body::error::SkeletonError;
use crate::body::heading::HeadingError;

/// What [`Pipeline`](super::Pipeline) refuses, by the part that refused
/// it. `Display` and [`source`](core::error::Error::source) are that
/// part's own, as for the crate's [`Error`](crate::Error), which `?` turns
/// it into (into the part's own variant: [`Error::Apply`](crate::Error::Apply),
/// [`Error::Skeleton`](crate::Error::Skeleton) or
/// [`Error::Heading`](crate::Error::Heading)).
///
/// # Example
///
/// ```
/// use mimu_calib::{ApplyError, Calibration, Quat, Role, Vec3};
/// use mimu_calib::pipeline::{Pipeline, PipelineError};
///
/// let cal = Calibration::from_offsets(Vec3::Y, Quat::IDENTITY, "pelvis", &[
///     ("pelvis", Role::Reference, Quat::IDENTITY, Quat::IDENTITY),
/// ])?;
/// let mut pipeline = Pipeline::for_calibration(cal)?;
/// let e = pipeline.push(0.0, &[Quat::IDENTITY, Quat::IDENTITY]).unwrap_err();
/// assert!(matches!(e, PipelineError::Apply(ApplyError::WrongLength { expected: 1, got: 2 })));
/// # Ok::<(), mimu_calib::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum PipelineError {
    /// The calibration refused the frame (its size, a bad sample, named
    /// by frame and sensor): see [`ApplyError`].
    Apply(ApplyError),
    /// The skeleton or the angles refused: see
    /// [`SkeletonError`](crate::skeleton::SkeletonError).
    Skeleton(SkeletonError),
    /// The heading corrector refused the frame or its accelerations: see
    /// [`HeadingError`](crate::heading::HeadingError).
    Heading(HeadingError),
}

impl From<ApplyError> for PipelineError {
    fn from(e: ApplyError) -> Self {
        Self::Apply(e)
    }
}

impl From<SkeletonError> for PipelineError {
    fn from(e: SkeletonError) -> Self {
        Self::Skeleton(e)
    }
}

impl From<HeadingError> for PipelineError {
    fn from(e: HeadingError) -> Self {
        Self::Heading(e)
    }
}

impl fmt::Display for PipelineError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Apply(e) => e.fmt(f),
            Self::Skeleton(e) => e.fmt(f),
            Self::Heading(e) => e.fmt(f),
        }
    }
}

impl core::error::Error for PipelineError {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            Self::Apply(e) => e.source(),
            Self::Skeleton(e) => e.source(),
            Self::Heading(e) => e.source(),
        }
    }
}
