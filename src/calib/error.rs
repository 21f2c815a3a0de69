//! The calibration's errors, by who meets them: [`CalibError`] for what a
//! formula or a frame refuses, with three kinds inside it:
//! [`SetupError`] (how the calibration was set up: sensors, roles,
//! options), [`QualityError`] (what the person did: "redo this pose", with
//! the poses to redo) and [`SavedError`] (a saved calibration that does not
//! load).
//!
//! They use only the session's words ([`Phase`]) and the math's [`Fault`],
//! so that every file of the calibration can return them.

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
/// The variants of its own are what a formula or a frame refuses (a bad
/// quaternion, a rotation too small, a frame of the wrong size). The rest
/// come in three kinds, by who meets them:
///
/// | Variant | Kind | Who acts on it |
/// |---|---|---|
/// | [`Setup`](CalibError::Setup) | [`SetupError`] | the program or the operator: sensors, roles, options, the world's up |
/// | [`Quality`](CalibError::Quality) | [`QualityError`] | the person: redo a pose ([`QualityError::redo`] says which) |
/// | [`Saved`](CalibError::Saved) | [`SavedError`] | whoever wrote or chose the saved calibration |
///
/// Each variant carries the numbers a person needs to act on it: which
/// sensor moved and by how much, how far an arm was raised. `Display` is
/// lowercase, without trailing punctuation, as for the standard library's
/// errors, and whole: a wrapped [`Fault`] is in the text and also given by
/// [`source`](core::error::Error::source). Names in the variants are the
/// sensor names given to [`Calibrator::add_sensor`](crate::Calibrator::add_sensor).
///
/// `?` turns it into the crate's [`Error`](crate::Error)
/// ([`Error::Calib`](crate::Error::Calib)), with the same text, and each
/// kind into it.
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
    /// The calibration was set up wrong: see [`SetupError`].
    Setup(SetupError),
    /// The poses or the motion recorded do not calibrate: see
    /// [`QualityError`], whose [`redo`](QualityError::redo) says what to
    /// record again.
    Quality(QualityError),
    /// A saved calibration does not load: see [`SavedError`].
    Saved(SavedError),
}

/// How a calibration was set up, wrong: the sensors and their roles, the
/// method and its options, the world's up, offsets given by hand. Nothing
/// the person being calibrated does fixes it.
///
/// # Example
///
/// ```
/// use mimu_calib::{CalibError, Calibrator, CalibrationOptions, Role, SetupError, Vec3};
///
/// let mut calibrator = Calibrator::new(Vec3::Z, CalibrationOptions::default());
/// calibrator.add_sensor("pelvis", Role::Reference)?;
/// let e = calibrator.add_sensor("pelvis", Role::Segment).unwrap_err();
/// assert_eq!(e, CalibError::Setup(SetupError::DuplicateSensor { name: "pelvis".into() }));
/// assert_eq!(e.to_string(), "sensor name \"pelvis\" is used twice");
/// # Ok::<(), CalibError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum SetupError {
    /// [`Method::Functional`](crate::Method::Functional) without a hinge
    /// ([`Calibrator::add_hinge`](crate::Calibrator::add_hinge)).
    NoHinge,
    /// An option out of its range.
    BadOption {
        /// The option's name.
        name: String,
        /// What it must be.
        must: String,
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
    /// Offsets given to [`Calibration::from_offsets`](crate::Calibration::from_offsets)
    /// (or loaded from a file) whose parts do not fit together: the body
    /// frame's up is not the world's, the reference named is not the
    /// reference sensor.
    Inconsistent {
        /// What does not fit, naming the parts.
        reason: String,
    },
}

/// What the person did, or the sensors saw, does not calibrate: a sensor
/// moved during a still pose, an arm was barely raised, a knee never bent.
/// [`redo`](QualityError::redo) says what to record again.
///
/// # Example
///
/// ```
/// use mimu_calib::{CalibError, Phase, QualityError};
///
/// let e = QualityError::ArmNotRaised { name: "r_upper_arm".into(), degrees: 12.0, min_degrees: 45.0 };
/// assert_eq!(e.redo().phases, [Phase::Raise, Phase::TPose]);
/// assert!(!e.redo().motion);
/// assert!(CalibError::from(e).to_string().contains("raise the arms fully"));
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum QualityError {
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
    /// A phase the method needs has no frames.
    EmptyPhase {
        /// The phase.
        phase: Phase,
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
    /// A recording too short to hold a still window of the length asked.
    TooShortForStill {
        /// The recording's length, seconds.
        duration_s: f64,
        /// The shortest still window, seconds.
        min_s: f32,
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
}

/// What to record again after a [`QualityError`]: the poses, in order,
/// and whether the motion (the walk or bends of
/// [`Method::Functional`](crate::Method::Functional)).
///
/// # Example
///
/// ```
/// use mimu_calib::{Phase, QualityError};
///
/// let e = QualityError::HingeNotMoved { parent: "r_thigh".into(), child: "r_shank".into(), flexion_deg: 3.0, min_deg: 20.0 };
/// assert!(e.redo().phases.is_empty() && e.redo().motion);
/// let e = QualityError::NoStillWindow { name: "pelvis".into(), moved_deg: 9.0, start_s: 0.0, end_s: 2.0, band_deg: 3.0, min_s: 1.0 };
/// assert_eq!(e.redo().phases, [Phase::NPose]);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Redo {
    /// The poses to record again, in the order they are recorded.
    pub phases: &'static [Phase],
    /// Whether the motion is to be recorded again.
    pub motion: bool,
}

impl QualityError {
    /// What to record again to get past this error.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Phase, QualityError};
    ///
    /// let e = QualityError::EmptyPhase { phase: Phase::TPose };
    /// assert_eq!(e.redo().phases, [Phase::TPose]);
    /// ```
    #[must_use]
    pub fn redo(&self) -> Redo {
        const fn poses(phases: &'static [Phase]) -> Redo {
            Redo {
                phases,
                motion: false,
            }
        }
        const ARMS: &[Phase] = &[Phase::Raise, Phase::TPose];
        match self {
            Self::NotStill { phase, .. } | Self::EmptyPhase { phase } => match phase {
                Phase::NPose => poses(&[Phase::NPose]),
                Phase::Raise => poses(&[Phase::Raise]),
                Phase::TPose => poses(&[Phase::TPose]),
                Phase::Motion => Redo {
                    phases: &[],
                    motion: true,
                },
            },
            Self::NoStillWindow { .. } | Self::TooShortForStill { .. } => poses(&[Phase::NPose]),
            Self::ArmNotRaised { .. }
            | Self::ArmAxisNearlyVertical { .. }
            | Self::ArmsDisagree { .. }
            | Self::HeadingsDiffer { .. } => poses(ARMS),
            Self::HingeNotMoved { .. }
            | Self::HingeAxisNearlyVertical { .. }
            | Self::NotAHinge { .. }
            | Self::HingeSignUnclear { .. } => Redo {
                phases: &[],
                motion: true,
            },
            Self::FlexionWrongWay { .. } => Redo {
                phases: &[Phase::NPose],
                motion: true,
            },
        }
    }
}

/// A saved calibration that does not load (from
/// [`Calibration::from_json`](crate::Calibration::from_json)): not JSON of
/// the right shape, a version this build does not read, a value that is
/// no rotation, or parts that do not fit together.
///
/// # Example
///
/// ```
/// use mimu_calib::{CalibError, Calibration, SavedError};
///
/// match Calibration::from_json("{\"format_version\": 9}") {
///     Err(CalibError::Saved(SavedError::Syntax { line: 1, .. })) => {} // fields missing
///     other => unreachable!("{other:?}"),
/// }
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum SavedError {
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
    Inconsistent {
        /// What is wrong, naming the part.
        reason: String,
    },
    /// A saved calibration that is not a JSON document of the right shape
    /// (from [`Calibration::from_json`](crate::Calibration::from_json)):
    /// where, and what the parser says.
    Syntax {
        /// The line, 1-based.
        line: usize,
        /// The column, 1-based.
        column: usize,
        /// The parser's message (a missing or unknown field, a type).
        reason: String,
    },
    /// A saved calibration holds an unusable rotation or vector.
    BadValue {
        /// Which value (e.g. `sensor "r_thigh" seg_from_sensor`).
        what: String,
        /// What is wrong with it.
        fault: Fault,
    },
    /// The file's sensors or offsets do not make a calibration, as
    /// [`Calibration::from_offsets`](crate::Calibration::from_offsets)
    /// would refuse them: two sensors of one name, no reference or two.
    Parts(SetupError),
}

impl From<Fault> for CalibError {
    fn from(fault: Fault) -> Self {
        Self::Fault(fault)
    }
}

impl From<SetupError> for CalibError {
    fn from(e: SetupError) -> Self {
        Self::Setup(e)
    }
}

impl From<QualityError> for CalibError {
    fn from(e: QualityError) -> Self {
        Self::Quality(e)
    }
}

impl From<SavedError> for CalibError {
    fn from(e: SavedError) -> Self {
        Self::Saved(e)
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
            Self::BadMotionReading {
                sensor,
                name,
                frame,
                fault,
            } => {
                write!(f, "sensor {sensor} ({name:?}), motion frame {frame}: ")?;
                fault.fmt_alone(f)
            }
            Self::Setup(e) => e.fmt(f),
            Self::Quality(e) => e.fmt(f),
            Self::Saved(e) => e.fmt(f),
        }
    }
}

impl fmt::Display for SetupError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NoHinge => f.write_str(
                "the functional method needs a hinge (a knee or an elbow, both segments sensed)",
            ),
            Self::BadOption { name, must } => write!(f, "option {name} must be {must}"),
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
            Self::NoReference => f.write_str("no sensor has the reference role"),
            Self::NoArm => f.write_str("this method needs an arm sensor and there is none"),
            Self::NoPhase => f.write_str("a frame was pushed before any phase was begun"),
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
            Self::Inconsistent { reason } => f.write_str(reason),
        }
    }
}

impl fmt::Display for QualityError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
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
            Self::EmptyPhase { phase } => write!(f, "the {phase} phase has no frames"),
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
            Self::TooShortForStill { duration_s, min_s } => write!(
                f,
                "the recording lasts {duration_s:.2} s, shorter than the {min_s} s still window \
                 the N-pose needs"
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
            Self::HeadingsDiffer {
                degrees,
                max_pose_deg,
            } => write!(
                f,
                "the arms disagree on forward by {degrees:.1} degrees, more than a pose explains \
                 ({max_pose_deg:.1}): these sensors do not share a heading (6-axis?): use \
                 --method functional or static"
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
        }
    }
}

impl fmt::Display for SavedError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::UnsupportedFormatVersion { found, supported } => write!(
                f,
                "saved calibration has format version {found}, this build reads versions 1 to {supported}"
            ),
            Self::Inconsistent { reason } => write!(f, "saved calibration: {reason}"),
            Self::Syntax {
                line,
                column,
                reason,
            } => write!(
                f,
                "saved calibration, line {line} column {column}: {reason}"
            ),
            Self::BadValue { what, fault } => write!(f, "saved calibration: {what}: {fault}"),

            Self::Parts(e) => write!(f, "saved calibration: {e}"),
        }
    }
}

impl core::error::Error for CalibError {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            Self::Fault(fault)
            | Self::BadReading { fault, .. }
            | Self::BadMotionReading { fault, .. } => Some(fault),
            Self::Setup(e) => e.source(),
            Self::Quality(e) => e.source(),
            Self::Saved(e) => e.source(),
            _ => None,
        }
    }
}

impl core::error::Error for SetupError {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            Self::BadOffset { fault, .. } => Some(fault),
            _ => None,
        }
    }
}

impl core::error::Error for QualityError {}

impl core::error::Error for SavedError {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            Self::BadValue { fault, .. } => Some(fault),
            Self::Parts(e) => Some(e),
            _ => None,
        }
    }
}
