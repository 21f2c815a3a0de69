//! The hot loop's error. It uses only the math's [`Fault`] and the
//! [`SimdPath`] names, so that returning it allocates nothing.

use alloc::string::String;
use core::fmt;

use crate::apply::simd::SimdPath;
use crate::math::rotation::Fault;

/// What can go wrong in the run-time path (3.11)–(3.13):
/// [`Calibration::apply`](crate::Calibration::apply),
/// [`apply_batch`](crate::Calibration::apply_batch) and
/// [`apply_on`](crate::Calibration::apply_on).
///
/// Returning it never allocates: a bad sample names its frame and sensor
/// by index, and [`Calibration::named`](crate::Calibration::named) adds the
/// sensor's name afterwards, off the hot path. `?` turns it into the
/// crate's [`Error`](crate::Error) ([`Error::Apply`](crate::Error::Apply)),
/// with the same text.
///
/// # Example
///
/// ```
/// use mimu_calib::{ApplyError, Calibration, Fault, Quat, Role, Vec3};
///
/// let cal = Calibration::from_offsets(Vec3::Y, Quat::IDENTITY, "pelvis", &[
///     ("pelvis", Role::Reference, Quat::IDENTITY, Quat::IDENTITY),
/// ])?;
/// let mut pose = cal.new_pose();
/// let e = cal.apply(&[Quat::from_xyzw(0.0, 0.0, 0.0, 2.0)], &mut pose).unwrap_err();
/// assert_eq!(
///     e,
///     ApplyError::BadSample { frame: 0, sensor: 0, name: None, fault: Fault::NotUnit { norm: 2.0 } }
/// );
/// assert_eq!(cal.named(e).to_string(), "frame 0, sensor 0 (\"pelvis\"): norm 2 is not 1 (tolerance 0.01)");
/// # Ok::<(), mimu_calib::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum ApplyError {
    /// A frame or an output slice has the wrong number of elements.
    WrongLength {
        /// The number of elements expected.
        expected: usize,
        /// The number of elements received.
        got: usize,
    },
    /// One sample of a run-time frame is unusable.
    BadSample {
        /// The index of the frame (0 for [`Calibration::apply`](crate::Calibration::apply)).
        frame: usize,
        /// The sensor (its index in the frame).
        sensor: usize,
        /// Its name. The hot loop ([`Calibration::apply`](crate::Calibration::apply),
        /// [`Calibration::apply_batch`](crate::Calibration::apply_batch))
        /// leaves it `None`, so that it does not allocate even to fail;
        /// [`Calibration::named`](crate::Calibration::named) fills it in,
        /// and every path over whole recordings does.
        name: Option<String>,
        /// What is wrong with it.
        fault: Fault,
    },
    /// A hot-loop path forced that this build or CPU does not have.
    PathUnavailable {
        /// The path.
        path: SimdPath,
    },
    /// A batch of frames does not hold a whole number of frames.
    NotWholeFrames {
        /// The number of quaternions given.
        len: usize,
        /// The number of sensors per frame.
        n_sensors: usize,
    },
}

impl ApplyError {
    /// A [`ApplyError::BadSample`] from one frame's
    /// [`Calibration::apply`](crate::Calibration::apply) (which names frame
    /// 0) renamed to frame `frame` of a whole run; any other error as it
    /// is. For a caller that applies a recording frame by frame.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{ApplyError, CalibrationOptions, Method, Quat, sim::{Session, SessionConfig}};
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let mut frame = session.frame(0).to_vec();
    /// frame[3] = Quat::from_xyzw(0.0, 0.0, 0.0, 2.0);
    /// let e = calibration.apply(&frame, &mut calibration.new_pose()).expect_err("not unit");
    /// assert!(matches!(e.in_frame(7), ApplyError::BadSample { frame: 7, sensor: 3, .. }));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn in_frame(self, frame: usize) -> Self {
        match self {
            Self::BadSample {
                frame: 0,
                sensor,
                name,
                fault,
            } => Self::BadSample {
                frame,
                sensor,
                name,
                fault,
            },
            other => other,
        }
    }
}

impl fmt::Display for ApplyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::WrongLength { expected, got } => {
                write!(f, "expected {expected} elements, got {got}")
            }
            Self::BadSample {
                frame,
                sensor,
                name: Some(name),
                fault,
            } => write!(f, "frame {frame}, sensor {sensor} ({name:?}): {fault}"),
            Self::BadSample {
                frame,
                sensor,
                name: None,
                fault,
            } => write!(f, "frame {frame}, sensor {sensor}: {fault}"),
            Self::PathUnavailable { path } => write!(
                f,
                "the {path} path of the hot loop is not available in this build or on this CPU"
            ),
            Self::NotWholeFrames { len, n_sensors } => write!(
                f,
                "{len} quaternions are not whole frames of {n_sensors} sensors"
            ),
        }
    }
}

impl core::error::Error for ApplyError {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            Self::BadSample { fault, .. } => Some(fault),
            _ => None,
        }
    }
}
