//! The body's error: skeletons, their binding to a calibration, joint
//! angles and the map of sensors to segments. It uses nothing else of the
//! crate.

use alloc::string::String;
use alloc::vec::Vec;
use core::fmt;

/// What can go wrong building a [`Skeleton`](crate::skeleton::Skeleton),
/// binding it to a calibration, solving it, reading a map of sensors to
/// segments ([`segment_map`](crate::skeleton::segment_map)) or computing
/// joint angles ([`joints`](crate::joints)).
///
/// `?` turns it into the crate's [`Error`](crate::Error)
/// ([`Error::Skeleton`](crate::Error::Skeleton)), with the same text.
///
/// # Example
///
/// ```
/// use mimu_calib::skeleton::{SkeletonError, Skeleton};
///
/// let e = Skeleton::paper_ten_link_for_height(-1.0).unwrap_err();
/// assert!(matches!(e, SkeletonError::BadSegment { .. }));
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum SkeletonError {
    /// Two skeleton segments were given the same name.
    DuplicateSegment {
        /// The name.
        name: String,
    },
    /// A segment name given to [`Skeleton::bind`](crate::skeleton::Skeleton::bind)
    /// that the skeleton lacks, with the segments it has.
    SegmentNotInSkeleton {
        /// The name given.
        name: String,
        /// The skeleton's segments, in order.
        segments: Vec<String>,
    },
    /// A sensor name given to [`Skeleton::bind`](crate::skeleton::Skeleton::bind)
    /// that the calibration lacks, with the sensors it has.
    SensorNotInCalibration {
        /// The name given.
        name: String,
        /// The calibration's sensors, in order.
        sensors: Vec<String>,
    },
    /// A segment name that the skeleton does not have (a parent not yet
    /// added, or a joint whose segment is not there).
    UnknownSegment {
        /// The name.
        name: String,
    },
    /// A second segment without a parent: a skeleton has one root.
    SecondRoot {
        /// The second root's name.
        name: String,
    },
    /// A segment with an unusable number.
    BadSegment {
        /// The segment's name.
        name: String,
        /// What is wrong (e.g. `length_m is negative or not finite`).
        what: String,
    },
    /// Two sensors were bound to one segment.
    SegmentHasTwoSensors {
        /// The segment's name.
        segment: String,
    },
    /// A sensor was calibrated with another `seg_from_body_n` than the
    /// skeleton gives its segment.
    ModelMismatch {
        /// The sensor's name.
        sensor: String,
    },
    /// A pose or frame with another number of segments or sensors than
    /// expected.
    WrongLength {
        /// The number of elements expected.
        expected: usize,
        /// The number of elements received.
        got: usize,
    },
    /// A malformed line of a map of sensors to segments.
    BadCsvLine {
        /// The line, 1-based.
        line: usize,
        /// What is wrong with it.
        reason: String,
    },
    /// No sensor is known to be on the pelvis, the calibration's reference.
    NoPelvisSensor {
        /// The sensors there are.
        sensors: Vec<String>,
    },
}

impl fmt::Display for SkeletonError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::DuplicateSegment { name } => write!(f, "segment name {name:?} is used twice"),
            Self::UnknownSegment { name } => write!(f, "there is no segment {name:?}"),
            Self::SegmentNotInSkeleton { name, segments } => write!(
                f,
                "the skeleton has no segment {name:?}; it has {}",
                segments.join(", ")
            ),
            Self::SensorNotInCalibration { name, sensors } => write!(
                f,
                "the calibration has no sensor {name:?}; it has {}",
                sensors.join(", ")
            ),
            Self::SecondRoot { name } => write!(
                f,
                "segment {name:?} has no parent, but the skeleton already has a root"
            ),
            Self::BadSegment { name, what } => write!(f, "segment {name:?}: {what}"),
            Self::SegmentHasTwoSensors { segment } => {
                write!(f, "segment {segment:?} is given two sensors")
            }
            Self::ModelMismatch { sensor } => write!(
                f,
                "sensor {sensor:?} was calibrated with another seg_from_body_n than its segment has"
            ),
            Self::WrongLength { expected, got } => {
                write!(f, "expected {expected} elements, got {got}")
            }
            Self::BadCsvLine { line, reason } => write!(f, "line {line}: {reason}"),
            Self::NoPelvisSensor { sensors } => write!(
                f,
                "no sensor is known to be on the pelvis (sensors: {}): give a map of `sensor,segment` lines",
                sensors.join(", ")
            ),
        }
    }
}

impl core::error::Error for SkeletonError {}
