//! The calibration's error: what goes wrong between the first sensor added
//! to a [`Calibrator`](crate::Calibrator) and a finished or loaded
//! [`Calibration`](crate::Calibration).
//!
//! It uses only the session's words ([`Phase`]) and the math's [`Fault`],
//! so that every file of the calibration can return it.

use alloc::string::String;
use alloc::vec::Vec;
use core::fmt;

use crate::calib::phase::Phase;
use crate::math::rotation::Fault;

/// What can go wrong in a calibration: the formulas, the
/// [`Calibrator`](crate::Calibrator) and its
/// [`finish`](crate::Calibrator::finish), the paper's one-sample
/// calibration, and calibrations made from offsets or loaded from JSON.
///
/// Each variant carries the numbers a person needs to act on it: which
/// sensor moved and by how much, how far an arm was raised. `Display` is
/// lowercase, without trailing punctuation, as for the standard library's
/// errors. Names in the variants are the sensor names given to
/// [`Calibrator::add_sensor`](crate::Calibrator::add_sensor).
///
/// `?` turns it into the crate's [`Error`](crate::Error)
/// ([`Error::Calib`](crate::Error::Calib)), with the same text.
///
/// # Example
///
/// ```
/// use mimu_calib::{CalibError, Quat, formulas::rotation_axis};
///
/// match rotation_axis(Quat::from_rotation_x(0.001)) {
///     Err(CalibError::InsufficientRotation { degrees, min_degrees }) => {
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
pub enum CalibError {
    /// A quaternion or vector given to a formula is unusable (NaN,
    /// infinite, not unit, or zero).
    Fault(Fault),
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
    /// A frame or slice has the wrong number of elements.
    WrongLength {
        /// The number of elements expected.
        expected: usize,
        /// The number of elements received.
        got: usize,
    },
    /// No window of the recording stood still long enough for an N-pose
    /// found by itself ([`find_still_window`](crate::find_still_window)):
    /// the window closest to still, and the sensor that moved most in it.
    NoStillWindow {
        /// The sensor that moved most in the stillest window.
        name: String,
        /// How far it moved from its mean there, degrees.
        moved_deg: f32,
        /// The stillest window's first and last frame times, seconds.
        start_s: f64,
        /// See `start_s`.
        end_s: f64,
        /// The band every sample had to stay in, degrees
        /// ([`CalibrationOptions::npose_band_deg`](crate::CalibrationOptions::npose_band_deg)).
        band_deg: f32,
        /// The shortest still window, seconds
        /// ([`CalibrationOptions::npose_min_s`](crate::CalibrationOptions::npose_min_s)).
        min_s: f32,
    },
    /// [`Method::Functional`](crate::Method::Functional) without a hinge
    /// ([`Calibrator::add_hinge`](crate::Calibrator::add_hinge)).
    NoHinge,
    /// A hinge barely flexed in the motion: its axis would be noise.
    HingeNotMoved {
        /// Its parent segment's sensor.
        parent: String,
        /// Its child segment's sensor.
        child: String,
        /// The largest flexion from the N-pose, degrees.
        flexion_deg: f32,
        /// The least accepted, degrees.
        min_deg: f32,
    },
    /// A hinge's axis points (almost) straight up in the N-pose: not a
    /// knee's or an elbow's, or the sensors are on the wrong segments.
    HingeAxisNearlyVertical {
        /// The sensor whose axis it is.
        name: String,
        /// Its angle from the vertical, degrees.
        degrees_from_vertical: f32,
        /// The least accepted, degrees.
        min_degrees: f32,
    },
    /// A hinge's motion is not a hinge's: the fit's residual (the RMS
    /// angle between the child's axis carried into the parent's frame and
    /// the parent's) is above the limit. The sensors are on other
    /// segments, slipped, or the joint turned about more than one axis.
    NotAHinge {
        /// Its parent segment's sensor.
        parent: String,
        /// Its child segment's sensor.
        child: String,
        /// The fit's residual, degrees.
        residual_deg: f32,
        /// The largest accepted, degrees.
        max_deg: f32,
    },
    /// Without a shared heading, which way a hinge's two axes point
    /// relative to each other shows only where the axis leaves the
    /// horizontal (a hip's ab/adduction and rotation, the pelvis's
    /// obliquity); the motion never did that enough to tell.
    HingeSignUnclear {
        /// Its parent segment's sensor.
        parent: String,
        /// Its child segment's sensor.
        child: String,
        /// How clearly it showed, 0 to 1.
        margin: f32,
        /// The least accepted.
        min_margin: f32,
    },
    /// A hinge's flexion does not run one way from the straight N-pose:
    /// a knee or elbow that seems to bend both ways, or backwards, in the
    /// motion. The N-pose was not straight, the sensors are on other
    /// segments, or it is no knee or elbow.
    FlexionWrongWay {
        /// Its parent segment's sensor.
        parent: String,
        /// Its child segment's sensor.
        child: String,
        /// The share of the motion that bent it more than 10 deg the wrong
        /// way, percent.
        backwards_percent: f32,
        /// How clearly the flexion's direction showed, 0 to 1.
        margin: f32,
    },
    /// The arms disagree on forward by more than any pose explains: the
    /// sensors do not share a heading (6-axis sensors, or 9-axis ones
    /// indoors), which the N/T methods need.
    HeadingsDiffer {
        /// The angle between the arms' horizontal forward directions,
        /// degrees.
        degrees: f32,
        /// The most that a pose explains, degrees (twice
        /// [`CalibrationOptions::max_arm_disagreement_deg`](crate::CalibrationOptions::max_arm_disagreement_deg)).
        max_pose_deg: f32,
    },
    /// A motion frame's reading is unusable.
    BadMotionReading {
        /// Which sensor (its index in the frame).
        sensor: usize,
        /// Its name.
        name: String,
        /// The index of the motion frame (0 for the first).
        frame: usize,
        /// What is wrong with it.
        fault: Fault,
    },
    /// An option out of its range.
    BadOption {
        /// The option's name.
        name: String,
        /// What it must be.
        must: String,
    },
    /// A recording too short to hold a still window of the length asked.
    TooShortForStill {
        /// The recording's length, seconds.
        duration_s: f64,
        /// The shortest still window, seconds.
        min_s: f32,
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
    /// A sensor name that the calibrator lacks, with the sensors it has.
    SensorNotInCalibration {
        /// The name given.
        name: String,
        /// The sensors there are, in order.
        sensors: Vec<String>,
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
    /// [`Method::Imported`](crate::Method::Imported) names calibrations made
    /// from given offsets; it cannot finish a session.
    ImportedMethod,
    /// [`Method::Static`](crate::Method::Static) was asked for by name
    /// without the reference sensor's forward axis.
    NoForwardAxis,
    /// A method's name that is not one of [`Method::NAMES`](crate::Method::NAMES).
    UnknownName {
        /// The name given.
        name: String,
        /// What is known instead, as a phrase: `methods are paper, ...`.
        known: String,
    },
    /// An offset given to [`Calibration::from_offsets`](crate::Calibration::from_offsets)
    /// that is not a unit, finite rotation or vector.
    BadOffset {
        /// Which value (e.g. `sensor "r_thigh" seg_from_sensor`).
        what: String,
        /// What is wrong with it.
        fault: Fault,
    },
    /// A saved calibration has a format version this build cannot read.
    UnsupportedFormatVersion {
        /// The version in the file.
        found: u32,
        /// The version this build reads and writes.
        supported: u32,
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
    /// A saved calibration holds an unusable rotation or vector.
    BadSavedValue {
        /// Which value (e.g. `sensor "r_thigh" seg_from_sensor`).
        what: String,
        /// What is wrong with it.
        fault: Fault,
    },
}

impl From<Fault> for CalibError {
    fn from(fault: Fault) -> Self {
        Self::Fault(fault)
    }
}

impl fmt::Display for CalibError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Fault(fault) => fault.fmt_alone(f),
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
            Self::DuplicateSensor { name } => write!(f, "sensor name {name:?} is used twice"),
            Self::DuplicateReference { name } => write!(
                f,
                "sensor {name:?} is a second reference sensor: there must be exactly one"
            ),
            Self::SensorAfterFrames { name } => write!(
                f,
                "sensor {name:?} was added after frames were pushed: add every sensor first"
            ),
            Self::SensorNotInCalibration { name, sensors } => write!(
                f,
                "the calibration has no sensor {name:?}; it has {}",
                sensors.join(", ")
            ),
            Self::NoStillWindow {
                name,
                moved_deg,
                start_s,
                end_s,
                band_deg,
                min_s,
            } => write!(
                f,
                "no window of {min_s} s stands still within {band_deg} degrees: in the stillest \
                 ({start_s:.2} to {end_s:.2} s) {name:?} moved {moved_deg:.1} degrees from its \
                 mean; give the N-pose window (--npose START:END), widen the band, or check \
                 fewer sensors"
            ),
            Self::BadOption { name, must } => write!(f, "option {name} must be {must}"),
            Self::NoHinge => f.write_str(
                "the functional method needs a hinge (a knee or an elbow, both segments sensed)",
            ),
            Self::HingeNotMoved {
                parent,
                child,
                flexion_deg,
                min_deg,
            } => write!(
                f,
                "the hinge {parent:?} -> {child:?} flexed only {flexion_deg:.1} degrees in the \
                 motion (minimum {min_deg:.1}): walk, or bend the knees and elbows, after the N-pose"
            ),
            Self::NotAHinge {
                parent,
                child,
                residual_deg,
                max_deg,
            } => write!(
                f,
                "the joint {parent:?} -> {child:?} did not move as a hinge (fit residual \
                 {residual_deg:.1} degrees, maximum {max_deg:.1}): check that the sensors are on \
                 these segments and did not slip"
            ),
            Self::HingeSignUnclear {
                parent,
                child,
                margin,
                min_margin,
            } => write!(
                f,
                "the joint {parent:?} -> {child:?}: without a shared heading, the motion did not \
                 show which way its two sensors' axes point (margin {margin:.2}, minimum \
                 {min_margin:.2}): walk a few steps naturally, turning, rather than bending it in \
                 one plane"
            ),
            Self::FlexionWrongWay {
                parent,
                child,
                backwards_percent,
                margin,
            } => write!(
                f,
                "the joint {parent:?} -> {child:?} seems to bend both ways from the N-pose \
                 ({backwards_percent:.0}% of the motion more than 10 degrees the wrong way, \
                 margin {margin:.2}): stand straight in the N-pose, and check that the sensors \
                 are on these segments"
            ),
            Self::HeadingsDiffer {
                degrees,
                max_pose_deg,
            } => write!(
                f,
                "the arms disagree on forward by {degrees:.1} degrees, more than a pose explains \
                 ({max_pose_deg:.1}): these sensors do not share a heading (6-axis?): use \
                 --method functional or static"
            ),
            Self::HingeAxisNearlyVertical {
                name,
                degrees_from_vertical,
                min_degrees,
            } => write!(
                f,
                "the hinge axis of {name:?} is {degrees_from_vertical:.1} degrees from vertical in \
                 the N-pose (minimum {min_degrees:.1}; a knee's and an elbow's are horizontal): is \
                 the sensor on the segment it is named for, or did the forearm turn (pronation) \
                 more than the elbow bent?"
            ),
            Self::BadMotionReading {
                sensor,
                name,
                frame,
                fault,
            } => {
                write!(f, "sensor {sensor} ({name:?}), motion frame {frame}: ")?;
                fault.fmt_alone(f)
            }
            Self::TooShortForStill { duration_s, min_s } => write!(
                f,
                "the recording lasts {duration_s:.2} s, shorter than the {min_s} s still window \
                 the N-pose needs"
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
                 raise both arms straight out to the sides, in one plane; or, if the sensors have \
                 no magnetometer (6-axis), they do not share a heading: use --method functional \
                 or static"
            ),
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
            Self::ImportedMethod => f.write_str(
                "Method::Imported names calibrations made from given offsets: finish a session \
                 with Paper, Robust or Static",
            ),
            Self::NoForwardAxis => f.write_str(
                "the static method needs the reference sensor's axis that points forward (+x, -z, ...)",
            ),
            Self::UnknownName { name, known } => {
                write!(f, "{name:?} is not known: the {known}")
            }
            Self::BadOffset { what, fault } => write!(f, "offset {what}: {fault}"),
            Self::UnsupportedFormatVersion { found, supported } => write!(
                f,
                "saved calibration has format version {found}, this build reads versions 1 to {supported}"
            ),
            Self::BadSavedCalibration { reason } => write!(f, "saved calibration: {reason}"),
            Self::BadSavedFile {
                line,
                column,
                reason,
            } => write!(
                f,
                "saved calibration, line {line} column {column}: {reason}"
            ),
            Self::BadSavedValue { what, fault } => write!(f, "saved calibration: {what}: {fault}"),
        }
    }
}

impl core::error::Error for CalibError {}
