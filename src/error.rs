//! The crate's one error type.

use alloc::string::String;
use alloc::vec::Vec;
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
/// Names in the variants are the sensor names given to
/// [`Calibrator::add_sensor`](crate::Calibrator::add_sensor).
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
#[derive(Debug, Clone, PartialEq)]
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
        /// Its name, where the sensors have names (a [`Calibrator`](crate::Calibrator)'s;
        /// not [`paper_calibration`](crate::paper_calibration)'s).
        name: Option<String>,
        /// The phase the reading belongs to.
        phase: Phase,
        /// The index of the frame within that phase (0 for the first).
        frame: usize,
        /// What is wrong with it.
        fault: Fault,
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
        path: crate::SimdPath,
    },
    /// A batch of frames does not hold a whole number of frames.
    NotWholeFrames {
        /// The number of quaternions given.
        len: usize,
        /// The number of sensors per frame.
        n_sensors: usize,
    },
    /// BNO055 axis-remap registers that do not describe a rotation.
    InvalidAxisRemap {
        /// The `AXIS_MAP_CONFIG` value.
        axis_map_config: u8,
        /// The `AXIS_MAP_SIGN` value.
        axis_map_sign: u8,
    },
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
    /// A sensor name that the calibration does not have.
    NoSuchSensorName {
        /// The name.
        name: String,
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
    /// A malformed line of a recording (CSV, or an OpenSim table) or a
    /// table of angles.
    BadCsvLine {
        /// The line, 1-based (the header is line 1).
        line: usize,
        /// What is wrong with it.
        reason: String,
    },
    /// A recording whose times span far more frames than its samples can
    /// fill (a time off by years, or a wrong rate): refused rather than
    /// walked, so that reading takes time bounded by the input's size.
    SpanTooLong {
        /// The span of the sensors' common times, seconds.
        span_s: f64,
        /// The rate asked for, Hz.
        rate_hz: f64,
        /// The frames the span would make.
        frames: f64,
        /// The samples read.
        samples: usize,
    },
    /// A name (of a world, an axis, a segment) that is not one of those
    /// known.
    UnknownName {
        /// The name given.
        name: String,
        /// What is known instead, as a phrase: `worlds are enu, nwu, ...`.
        /// (Two strings, not three, so that `Error` stays 56 bytes: the
        /// hot loop returns it.)
        known: String,
    },
    /// An error about one file, naming it (from
    /// [`formats::open`](crate::formats::open::open)): the reader's own
    /// error is its [`source`](core::error::Error::source).
    InFile {
        /// The file's path.
        path: String,
        /// What is wrong with it.
        error: alloc::boxed::Box<Error>,
    },
    /// A recording without one complete frame.
    NoFrames,
    /// A folder of Xsens exports none of which says its update rate.
    NoRate,
    /// A folder that is no recording this crate reads.
    UnknownLayout,
    /// [`Method::Static`](crate::Method::Static) was asked for by name
    /// without the reference sensor's forward axis.
    NoForwardAxis,
    /// No sensor is known to be on the pelvis, the calibration's reference.
    NoPelvisSensor {
        /// The sensors there are.
        sensors: Vec<String>,
    },
    /// Reading or writing a file failed.
    Io {
        /// The underlying error, as text.
        reason: String,
    },
    /// The live system failed: see [`LiveError`](crate::live::LiveError).
    Live(crate::live::LiveError),
    /// Two sensors were given the same name.
    DuplicateSensor {
        /// The name.
        name: String,
    },
    /// A second sensor was given [`Role::Reference`](crate::Role::Reference).
    DuplicateReference {
        /// The second sensor's name.
        name: String,
    },
    /// A sensor was added after frames were pushed: every frame must have
    /// the same sensors.
    SensorAfterFrames {
        /// The sensor's name.
        name: String,
    },
    /// No sensor has [`Role::Reference`](crate::Role::Reference).
    NoReference,
    /// The method needs an [`Role::Arm`](crate::Role::Arm) sensor and there
    /// is none.
    NoArm,
    /// A frame was pushed before any [`Calibrator::begin`](crate::Calibrator::begin).
    NoPhase,
    /// A phase the method needs has no frames.
    EmptyPhase {
        /// The phase.
        phase: Phase,
    },
    /// A sensor moved during a pose that should be still.
    NotStill {
        /// The sensor's index in the frame.
        sensor: usize,
        /// The sensor's name.
        name: String,
        /// The pose.
        phase: Phase,
        /// The RMS angle of its samples to their mean, in degrees.
        rms_deg: f32,
        /// The largest accepted, in degrees.
        max_rms_deg: f32,
    },
    /// An arm turned too little between N-pose and T-pose.
    ArmNotRaised {
        /// The arm sensor's name.
        name: String,
        /// Its N-to-T rotation, in degrees.
        degrees: f32,
        /// The smallest accepted, in degrees.
        min_degrees: f32,
    },
    /// An arm's rotation axis is nearly vertical: it was swung forward or
    /// turned rather than raised sideways.
    ArmAxisNearlyVertical {
        /// The arm sensor's name.
        name: String,
        /// The axis's angle to the vertical, in degrees.
        degrees_from_vertical: f32,
        /// The smallest accepted, in degrees.
        min_degrees: f32,
    },
    /// The two arms give forward directions too far apart.
    ArmsDisagree {
        /// The angle between their horizontal forward directions, in degrees.
        degrees: f32,
        /// The largest accepted, in degrees.
        max_degrees: f32,
    },
    /// A saved calibration has a format version this build cannot read.
    UnsupportedFormatVersion {
        /// The version in the file.
        found: u32,
        /// The version this build reads and writes.
        supported: u32,
    },
    /// The world's up that was given is not where gravity shows it: during
    /// the N-pose, sensor `sensor`'s accelerometer, turned into the world,
    /// points this far from `up_glob`.
    UpMismatch {
        /// The sensor's index.
        sensor: usize,
        /// Its name.
        name: String,
        /// The angle, degrees.
        angle_deg: f32,
        /// The largest allowed, degrees.
        max_deg: f32,
    },
    /// A left-handed world where a right-handed one is needed.
    LeftHandedWorld {
        /// The world.
        world: crate::world::World,
    },
    /// A recording's sensors are not the ones expected (by a calibrator or
    /// a calibration): both lists, so that the missing and the extra names
    /// show.
    SensorsMismatch {
        /// The names expected, in their order.
        expected: Vec<String>,
        /// The names the recording has, in its order.
        got: Vec<String>,
    },
    /// A saved calibration whose parts do not fit together (the report's
    /// sensors are not the calibration's, the body frame's up is not the
    /// world's, the reference is not the reference sensor, an array where
    /// version 2 writes named components, ...).
    BadSavedCalibration {
        /// What is wrong, naming the part.
        reason: String,
    },
    /// A saved calibration that is not a JSON document of the right shape
    /// (from [`Calibration::from_json`](crate::Calibration::from_json)):
    /// where, and what the parser says.
    BadSavedFile {
        /// The line, 1-based.
        line: usize,
        /// The column, 1-based.
        column: usize,
        /// The parser's message (a missing or unknown field, a type).
        reason: String,
    },
    /// An offset given to [`Calibration::from_offsets`](crate::Calibration::from_offsets)
    /// that is not a unit, finite rotation or vector.
    BadOffset {
        /// Which value (e.g. `sensor "r_thigh" seg_from_sensor`).
        what: String,
        /// What is wrong with it.
        fault: Fault,
    },
    /// [`Method::Imported`](crate::Method::Imported) names calibrations made
    /// from given offsets; it cannot finish a session.
    ImportedMethod,
    /// A saved calibration holds an unusable rotation or vector.
    BadSavedValue {
        /// Which value (e.g. `sensor "r_thigh" seg_from_sensor`).
        what: String,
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

impl Error {
    /// A [`Error::BadSample`] from one frame's [`Calibration::apply`](crate::Calibration::apply)
    /// (which names frame 0) renamed to frame `frame` of a whole run.
    #[must_use]
    pub(crate) fn in_frame(self, frame: usize) -> Self {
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
                name: Some(name),
                phase,
                frame,
                fault,
            } => write!(
                f,
                "sensor {sensor} ({name:?}), {phase} frame {frame}: {fault}"
            ),
            Self::BadReading {
                sensor,
                name: None,
                phase,
                frame,
                fault,
            } => write!(f, "sensor {sensor}, {phase} frame {frame}: {fault}"),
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
            Self::InvalidAxisRemap {
                axis_map_config,
                axis_map_sign,
            } => write!(
                f,
                "the BNO055 axis remap 0x{axis_map_config:02x} / sign 0x{axis_map_sign:02x} is not a \
                 rotation of the chip's axes"
            ),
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
            Self::NoSuchSensorName { name } => write!(f, "the calibration has no sensor {name:?}"),
            Self::SegmentHasTwoSensors { segment } => {
                write!(f, "segment {segment:?} is given two sensors")
            }
            Self::ModelMismatch { sensor } => write!(
                f,
                "sensor {sensor:?} was calibrated with another seg_from_body_n than its segment has"
            ),
            Self::BadCsvLine { line, reason } => write!(f, "line {line}: {reason}"),
            Self::SpanTooLong {
                span_s,
                rate_hz,
                frames,
                samples,
            } => write!(
                f,
                "the recording spans {span_s:.6e} s: {frames:.3e} frames at {rate_hz} Hz from \
                 {samples} samples is absurd (a time is wrong, or the rate)"
            ),
            Self::UnknownName { name, known } => {
                write!(f, "{name:?} is not known: the {known}")
            }
            Self::InFile { path, error } => write!(f, "{path}: {error}"),
            Self::NoFrames => f.write_str("no complete frames"),
            Self::NoRate => f.write_str("no file says its update rate"),
            Self::UnknownLayout => f.write_str(
                "neither myIMUMappings.xml (Xsens) nor device folders with Quaternion.csv (x-IMU3)",
            ),
            Self::NoForwardAxis => f.write_str(
                "the static method needs the reference sensor's axis that points forward (+x, -z, ...)",
            ),
            Self::NoPelvisSensor { sensors } => write!(
                f,
                "no sensor is known to be on the pelvis (sensors: {}): give a map of `sensor,segment` lines",
                sensors.join(", ")
            ),
            Self::Io { reason } => write!(f, "input/output failed: {reason}"),
            Self::Live(e) => write!(f, "{e}"),
            Self::DuplicateSensor { name } => write!(f, "sensor name {name:?} is used twice"),
            Self::DuplicateReference { name } => write!(
                f,
                "sensor {name:?} is a second reference sensor: there must be exactly one"
            ),
            Self::SensorAfterFrames { name } => write!(
                f,
                "sensor {name:?} was added after frames were pushed: add every sensor first"
            ),
            Self::NoReference => f.write_str("no sensor has the reference role"),
            Self::NoArm => f.write_str("this method needs an arm sensor and there is none"),
            Self::NoPhase => f.write_str("a frame was pushed before any phase was begun"),
            Self::EmptyPhase { phase } => write!(f, "the {phase} phase has no frames"),
            Self::NotStill {
                sensor,
                name,
                phase,
                rms_deg,
                max_rms_deg,
            } => write!(
                f,
                "sensor {sensor} ({name:?}) moved during the {phase}: spread {rms_deg:.2} degrees \
                 RMS, above the maximum of {max_rms_deg:.2}: hold still and record the {phase} again"
            ),
            Self::ArmNotRaised {
                name,
                degrees,
                min_degrees,
            } => write!(
                f,
                "arm {name:?} turned only {degrees:.1} degrees between N-pose and T-pose \
                 (minimum {min_degrees:.1}): raise the arms fully to the side"
            ),
            Self::ArmAxisNearlyVertical {
                name,
                degrees_from_vertical,
                min_degrees,
            } => write!(
                f,
                "arm {name:?} turned about an axis {degrees_from_vertical:.1} degrees from \
                 vertical (minimum {min_degrees:.1}): raise the arms sideways, not forward"
            ),
            Self::ArmsDisagree {
                degrees,
                max_degrees,
            } => write!(
                f,
                "the arms disagree on forward by {degrees:.1} degrees (maximum {max_degrees:.1}): \
                 raise both arms straight out to the sides, in one plane"
            ),
            Self::UnsupportedFormatVersion { found, supported } => write!(
                f,
                "saved calibration has format version {found}, this build reads versions 1 to {supported}"
            ),
            Self::BadSavedValue { what, fault } => write!(f, "saved calibration: {what}: {fault}"),
            Self::BadSavedCalibration { reason } => write!(f, "saved calibration: {reason}"),
            Self::UpMismatch {
                sensor,
                name,
                angle_deg,
                max_deg,
            } => write!(
                f,
                "sensor {sensor} ({name:?}): gravity points {angle_deg:.1} degrees from the up given \
                 (at most {max_deg}): up_glob is not this world's up"
            ),
            Self::LeftHandedWorld { world } => write!(
                f,
                "the {world:?} world is left-handed: convert the orientations to a right-handed \
                 world first (world::convert_orientation)"
            ),
            Self::SensorsMismatch { expected, got } => {
                let missing: Vec<&str> = expected
                    .iter()
                    .filter(|e| !got.contains(e))
                    .map(String::as_str)
                    .collect();
                let extra: Vec<&str> = got
                    .iter()
                    .filter(|g| !expected.contains(g))
                    .map(String::as_str)
                    .collect();
                write!(
                    f,
                    "the recording's sensors are not the ones expected: missing [{}], extra [{}] \
                     (expected {}; the recording has {})",
                    missing.join(", "),
                    extra.join(", "),
                    expected.join(", "),
                    got.join(", ")
                )
            }
            Self::BadSavedFile {
                line,
                column,
                reason,
            } => write!(
                f,
                "saved calibration, line {line} column {column}: {reason}"
            ),
            Self::BadOffset { what, fault } => write!(f, "offset {what}: {fault}"),
            Self::ImportedMethod => f.write_str(
                "Method::Imported names calibrations made from given offsets: finish a session \
                 with Paper, Robust or Static",
            ),
        }
    }
}

impl core::error::Error for Error {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            Self::InFile { error, .. } => Some(error.as_ref()),
            _ => None,
        }
    }
}
