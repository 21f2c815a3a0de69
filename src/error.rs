//! The crate's one error type.

use core::fmt;

use crate::Phase;

/// What is wrong with one quaternion or vector taken from a user.
///
/// Carried by [`Error::BadReading`], which adds which reading it was.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum Fault {
    /// A component is NaN or infinite.
    NonFinite,
    /// The norm is further from 1 than [`NORM_TOLERANCE`](crate::rotation::NORM_TOLERANCE).
    NotUnit {
        /// The norm that was found (computed in `f64`, so it does not overflow).
        norm: f32,
    },
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NonFinite => f.write_str("a component is NaN or infinite"),
            Self::NotUnit { norm } => write!(
                f,
                "norm {norm} is not 1 (tolerance {})",
                crate::rotation::NORM_TOLERANCE
            ),
        }
    }
}

/// Everything that can go wrong in this crate.
///
/// Each variant carries the numbers a user needs to act on it. `Display` is
/// lowercase, without trailing punctuation, as for the standard library's
/// errors.
///
/// # Example
///
/// ```
/// use mimu_calib::{Error, Quat, formulas::rotation_axis};
///
/// match rotation_axis(Quat::from_rotation_x(0.001)) {
///     Err(Error::InsufficientRotation { degrees, min_degrees }) => {
///         assert!(degrees < min_degrees);
///     }
///     other => unreachable!("{other:?}"),
/// }
/// let e = rotation_axis(Quat::from_xyzw(0.0, 0.0, 0.0, 2.0)).unwrap_err();
/// assert_eq!(e.to_string(), "expected unit length, got norm 2 (tolerance 0.01)");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum Error {
    /// A quaternion or vector has a NaN or infinite component.
    NonFinite,
    /// A quaternion or vector that must have unit length does not, within
    /// [`NORM_TOLERANCE`](crate::rotation::NORM_TOLERANCE).
    NotUnit {
        /// The norm that was found.
        norm: f32,
    },
    /// A vector is zero (or so short that no direction can be taken from it).
    ZeroVector,
    /// A rotation is too small for its axis to mean anything: for the arm's
    /// N-to-T rotation, the arm was barely raised.
    InsufficientRotation {
        /// The rotation angle that was found, in degrees.
        degrees: f32,
        /// The smallest angle accepted, in degrees.
        min_degrees: f32,
    },
    /// A direction that must be projected onto the horizontal plane points
    /// (almost) straight up or down, so its horizontal part is noise.
    AxisNearlyVertical {
        /// The angle between the direction and the vertical, in degrees
        /// (0 to 90: up and down count alike).
        degrees_from_vertical: f32,
        /// The smallest angle accepted, in degrees.
        min_degrees: f32,
    },
    /// A slice has the wrong number of elements.
    WrongLength {
        /// The number of elements expected.
        expected: usize,
        /// The number of elements received.
        got: usize,
    },
    /// A sensor index is out of range.
    NoSuchSensor {
        /// The index that was given.
        sensor: usize,
        /// The number of sensors.
        n_sensors: usize,
    },
    /// One sensor reading is unusable.
    BadReading {
        /// Which sensor (its index in the frame).
        sensor: usize,
        /// The phase the reading belongs to.
        phase: Phase,
        /// The index of the frame within that phase (0 for the first).
        frame: usize,
        /// What is wrong with it.
        fault: Fault,
    },
}

impl From<Fault> for Error {
    fn from(fault: Fault) -> Self {
        match fault {
            Fault::NonFinite => Self::NonFinite,
            Fault::NotUnit { norm } => Self::NotUnit { norm },
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NonFinite => {
                f.write_str("a quaternion or vector has a NaN or infinite component")
            }
            Self::NotUnit { norm } => write!(
                f,
                "expected unit length, got norm {norm} (tolerance {})",
                crate::rotation::NORM_TOLERANCE
            ),
            Self::ZeroVector => f.write_str("a direction was taken from a zero-length vector"),
            Self::InsufficientRotation {
                degrees,
                min_degrees,
            } => write!(
                f,
                "rotation of {degrees:.2} degrees is below the minimum of {min_degrees:.2} degrees: \
                 raise the arm further"
            ),
            Self::AxisNearlyVertical {
                degrees_from_vertical,
                min_degrees,
            } => write!(
                f,
                "axis is {degrees_from_vertical:.2} degrees from vertical, below the minimum of \
                 {min_degrees:.2} degrees: its horizontal direction is not defined"
            ),
            Self::WrongLength { expected, got } => {
                write!(f, "expected {expected} elements, got {got}")
            }
            Self::NoSuchSensor { sensor, n_sensors } => {
                write!(
                    f,
                    "sensor index {sensor} is out of range for {n_sensors} sensors"
                )
            }
            Self::BadReading {
                sensor,
                phase,
                frame,
                fault,
            } => write!(f, "sensor {sensor}, {phase} frame {frame}: {fault}"),
        }
    }
}

impl core::error::Error for Error {}
