//! The heading corrector's error.

use alloc::string::String;
use core::fmt;

use crate::math::rotation::Fault;

/// Which input of the corrector an error is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum HeadingInput {
    /// The frame of readings.
    Frame,
    /// The accelerations (of a frame, or of a recording's frames).
    Accelerations,
    /// The output buffer.
    Output,
    /// The frame's time.
    Time,
    /// The gyroscopes' rates (of a frame, or of a recording's frames).
    Rates,
}

impl HeadingInput {
    fn name(self) -> &'static str {
        match self {
            Self::Frame => "frame",
            Self::Accelerations => "accelerations",
            Self::Output => "output",
            Self::Time => "time",
            Self::Rates => "gyroscope rates",
        }
    }
}

/// What [`HeadingCorrector`](super::HeadingCorrector) and
/// [`correct_frames`](super::correct_frames) refuse.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum HeadingError {
    /// A frame, its accelerations or the output buffer has not one entry
    /// per sensor of the calibration.
    WrongLength {
        /// Which of them.
        what: HeadingInput,
        /// One per sensor.
        expected: usize,
        /// What was given.
        got: usize,
    },
    /// A reading is not a unit quaternion.
    BadSample {
        /// The frame's index (0 live).
        frame: usize,
        /// The sensor's index.
        sensor: usize,
        /// What is wrong with it.
        fault: Fault,
    },
    /// An acceleration or a time is not finite.
    NotFinite {
        /// The frame's index (0 live).
        frame: usize,
        /// What is not finite: the time or the accelerations.
        what: HeadingInput,
    },
    /// A recording without accelerometers: the joint centres need them.
    NoAccelerometers,
    /// The rig was bound to another calibration: it names a sensor the
    /// calibration lacks.
    RigMismatch {
        /// The sensor index the rig names.
        sensor: usize,
        /// The calibration's number of sensors.
        n_sensors: usize,
    },
    /// An option is out of its range.
    BadOption {
        /// The option's name.
        name: String,
        /// What it must be.
        must: String,
    },
}

impl fmt::Display for HeadingError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::WrongLength {
                what,
                expected,
                got,
            } => write!(
                f,
                "{}: expected {expected} elements, one per sensor, got {got}",
                what.name()
            ),
            Self::BadSample {
                frame,
                sensor,
                fault,
            } => write!(f, "frame {frame}, sensor {sensor}: {fault}"),
            Self::NotFinite { frame, what } => {
                write!(f, "frame {frame}: the {} is not finite", what.name())
            }
            Self::NoAccelerometers => f.write_str(
                "the heading through the joints needs accelerometers (specific force), and the recording has none",
            ),
            Self::RigMismatch { sensor, n_sensors } => write!(
                f,
                "the rig names sensor {sensor}, and the calibration has {n_sensors} sensors: bind the skeleton to this calibration"
            ),
            Self::BadOption { name, must } => write!(f, "heading option {name} must be {must}"),
        }
    }
}

impl core::error::Error for HeadingError {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            Self::BadSample { fault, .. } => Some(fault),
            _ => None,
        }
    }
}
