//! The crate's umbrella error: one variant per part of the pipeline, each
//! carrying that part's own error. The parts' errors live beside their
//! code and import nothing above them; this file imports them all, and no
//! part imports it, so the errors make no import circle.

use core::fmt;

use crate::apply::error::ApplyError;
use crate::body::error::SkeletonError;
use crate::body::heading::HeadingError;
use crate::body::world::WorldError;
use crate::calib::error::CalibError;
use crate::formats::FileError;
use crate::live::LiveError;
use crate::math::rotation::Fault;

/// Everything that can go wrong in this crate: the part's own error, by
/// who meets it.
///
/// | variant | the part's error | returned by |
/// |---|---|---|
/// | [`Fault`](Error::Fault) | [`Fault`] | the rotation checks ([`rotation`](crate::rotation)) |
/// | [`Calib`](Error::Calib) | [`CalibError`] | the formulas, the [`Calibrator`](crate::Calibrator) and its `finish`, [`paper_calibration`](crate::paper_calibration), [`Calibration::from_offsets`](crate::Calibration::from_offsets) and `from_json` |
/// | [`Apply`](Error::Apply) | [`ApplyError`] | the hot loop: [`Calibration::apply`](crate::Calibration::apply) and `apply_batch` |
/// | [`Skeleton`](Error::Skeleton) | [`SkeletonError`](crate::skeleton::SkeletonError) | the skeleton builders, `bind`, `solve`, joint angles, `segment_map` |
/// | [`Heading`](Error::Heading) | [`HeadingError`](crate::heading::HeadingError) | the heading corrector ([`heading`](crate::heading)) |
/// | [`World`](Error::World) | [`WorldError`](crate::world::WorldError) | worlds, axes, BNO055 registers |
/// | [`File`](Error::File) | [`FileError`](crate::formats::FileError) | the readers and writers, [`formats::open`](crate::formats::open::open) |
/// | [`Live`](Error::Live) | [`LiveError`](crate::live::LiveError) | the receiver, the clock, the wire format |
///
/// A function that crosses parts (computing angles over a recording, the
/// guided session) returns `Error`; every part's error turns into it with
/// `?`. `Display` is the part's own text (lowercase, without trailing
/// punctuation, as for the standard library's errors), and so is
/// [`source`](core::error::Error::source): `Error` adds no message of its
/// own, so that a chain of sources never says a thing twice.
///
/// # Example
///
/// ```
/// use mimu_calib::{CalibError, Error, Quat, formulas::rotation_axis};
///
/// fn axis(q: Quat) -> Result<mimu_calib::Vec3, Error> {
///     Ok(rotation_axis(q)?.0) // a CalibError, into the umbrella
/// }
/// match axis(Quat::from_rotation_x(0.001)) {
///     Err(Error::Calib(CalibError::InsufficientRotation { degrees, min_degrees })) => {
///         assert!(degrees < min_degrees);
///     }
///     other => unreachable!("{other:?}"),
/// }
/// let e = axis(Quat::from_xyzw(0.0, 0.0, 0.0, 2.0)).unwrap_err();
/// assert_eq!(e.to_string(), "expected unit length, got norm 2 (tolerance 0.01)");
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum Error {
    /// A quaternion or vector is unusable (NaN, infinite, not unit, zero).
    Fault(Fault),
    /// A calibration failed: see [`CalibError`].
    Calib(CalibError),
    /// The hot loop refused a frame: see [`ApplyError`].
    Apply(ApplyError),
    /// A skeleton, its binding or a joint angle failed: see
    /// [`SkeletonError`](crate::skeleton::SkeletonError).
    Skeleton(SkeletonError),
    /// The heading corrector refused its input: see
    /// [`HeadingError`](crate::heading::HeadingError).
    Heading(HeadingError),
    /// A world, an axis or a BNO055 register failed: see
    /// [`WorldError`](crate::world::WorldError).
    World(WorldError),
    /// Reading or writing failed: see [`FileError`](crate::formats::FileError).
    File(FileError),
    /// The live system failed: see [`LiveError`](crate::live::LiveError).
    Live(LiveError),
    /// The VMC performer refused: see [`VmcError`](crate::vmc::VmcError).
    #[cfg(feature = "vmc")]
    Vmc(crate::vmc::VmcError),
}

#[cfg(feature = "vmc")]
impl From<crate::vmc::VmcError> for Error {
    fn from(e: crate::vmc::VmcError) -> Self {
        Self::Vmc(e)
    }
}

impl From<Fault> for Error {
    fn from(fault: Fault) -> Self {
        Self::Fault(fault)
    }
}

impl From<CalibError> for Error {
    fn from(e: CalibError) -> Self {
        Self::Calib(e)
    }
}

impl From<ApplyError> for Error {
    fn from(e: ApplyError) -> Self {
        Self::Apply(e)
    }
}

impl From<SkeletonError> for Error {
    fn from(e: SkeletonError) -> Self {
        Self::Skeleton(e)
    }
}

impl From<HeadingError> for Error {
    fn from(e: HeadingError) -> Self {
        Self::Heading(e)
    }
}

impl From<crate::pipeline::PipelineError> for Error {
    /// Into the variant of the part that refused.
    fn from(e: crate::pipeline::PipelineError) -> Self {
        use crate::pipeline::PipelineError;
        match e {
            PipelineError::Apply(e) => Self::Apply(e),
            PipelineError::Skeleton(e) => Self::Skeleton(e),
            PipelineError::Heading(e) => Self::Heading(e),
        }
    }
}

#[cfg(feature = "std")]
impl From<crate::live::app::AppError> for Error {
    /// Into the variant of the part that refused.
    fn from(e: crate::live::app::AppError) -> Self {
        use crate::live::app::AppError;
        match e {
            AppError::Setup(e) => Self::Calib(e),
            AppError::Recording(e) => Self::File(e),
            AppError::Pipeline(e) => e.into(),
            AppError::Live(e) => Self::Live(e),
        }
    }
}

impl From<WorldError> for Error {
    fn from(e: WorldError) -> Self {
        Self::World(e)
    }
}

impl From<FileError> for Error {
    fn from(e: FileError) -> Self {
        Self::File(e)
    }
}

impl From<LiveError> for Error {
    fn from(e: LiveError) -> Self {
        Self::Live(e)
    }
}

impl From<crate::live::wire::PacketFault> for Error {
    fn from(fault: crate::live::wire::PacketFault) -> Self {
        Self::Live(LiveError::BadPacket { fault })
    }
}

#[cfg(feature = "std")]
impl From<std::io::Error> for Error {
    fn from(e: std::io::Error) -> Self {
        Self::File(FileError::from(e))
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Fault(fault) => fault.fmt_alone(f),
            Self::Calib(e) => e.fmt(f),
            Self::Apply(e) => e.fmt(f),
            Self::Skeleton(e) => e.fmt(f),
            Self::Heading(e) => e.fmt(f),
            Self::World(e) => e.fmt(f),
            Self::File(e) => e.fmt(f),
            Self::Live(e) => e.fmt(f),
            #[cfg(feature = "vmc")]
            Self::Vmc(e) => e.fmt(f),
        }
    }
}

impl core::error::Error for Error {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            Self::Fault(fault) => Some(fault),
            Self::Calib(e) => e.source(),
            Self::Apply(e) => e.source(),
            Self::Skeleton(e) => e.source(),
            Self::Heading(e) => e.source(),
            Self::World(e) => e.source(),
            Self::File(e) => e.source(),
            Self::Live(e) => e.source(),
            #[cfg(feature = "vmc")]
            Self::Vmc(e) => e.source(),
        }
    }
}
