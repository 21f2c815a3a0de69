//! What a calibration takes: each sensor's [`Role`], the [`Method`](crate::Method), the
//! [`CalibrationOptions`] with their units, and free-form [`MetaValue`]s.

use alloc::string::String;
use alloc::vec::Vec;

use crate::calib::phase::Side;
use crate::math::average::OutlierRule;

/// What a sensor is for in the calibration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Role {
    /// The reference sensor (pelvis or waist): its reading gives the body
    /// frame at every later moment, (3.11). Exactly one.
    Reference,
    /// An upper-arm sensor whose N-to-T rotation gives the forward axis.
    Arm(Side),
    /// Any other sensor.
    Segment,
}

impl Role {
    /// The role of a sensor on `segment` (a segment of
    /// [`Skeleton::full_body_for_height`](crate::skeleton::Skeleton::full_body_for_height)):
    /// the pelvis is the reference; with `arms` (the methods that use the
    /// arms' N-to-T motion: Robust and Paper), the upper arms are the arms;
    /// every other segment is a segment.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Role, Side};
    ///
    /// assert_eq!(Role::for_segment("pelvis", true), Role::Reference);
    /// assert_eq!(Role::for_segment("l_upper_arm", true), Role::Arm(Side::Left));
    /// assert_eq!(Role::for_segment("l_upper_arm", false), Role::Segment); // Static
    /// ```
    #[must_use]
    pub fn for_segment(segment: &str, arms: bool) -> Self {
        match segment {
            "pelvis" => Self::Reference,
            "r_upper_arm" if arms => Self::Arm(Side::Right),
            "l_upper_arm" if arms => Self::Arm(Side::Left),
            _ => Self::Segment,
        }
    }
}

/// A sensor's place in every frame, from [`Calibrator::add_sensor`](crate::Calibrator::add_sensor).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SensorId(pub(crate) usize);

impl SensorId {
    /// The sensor's index in every frame.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Calibrator, Role, Vec3};
    ///
    /// let mut cal = Calibrator::new(Vec3::Y, CalibrationOptions::default());
    /// let pelvis = cal.add_sensor("pelvis", Role::Reference)?;
    /// let thigh = cal.add_sensor("r_thigh", Role::Segment)?;
    /// assert_eq!((pelvis.index(), thigh.index()), (0, 1));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub const fn index(self) -> usize {
        self.0
    }
}

/// Free-form data kept with a saved calibration (subject, date, height,
/// ...): any JSON object. Not read by the crate.
pub type Metadata = alloc::collections::BTreeMap<String, MetaValue>;

/// One value of [`Metadata`]: what JSON can hold.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(untagged)
)]
pub enum MetaValue {
    /// `null`.
    Null,
    /// `true` or `false`.
    Bool(bool),
    /// A number, as `f64` (an integer is written back with a decimal
    /// point: `3` as `3.0`).
    Number(f64),
    /// A string.
    Text(String),
    /// An array.
    List(Vec<MetaValue>),
    /// An object.
    Map(alloc::collections::BTreeMap<String, MetaValue>),
}

/// Every threshold of a calibration, with units in the names. The errors
/// stop a calibration; the warnings go into its report.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct CalibrationOptions {
    /// Error: the largest spread of a still window, RMS angle to its mean
    /// in degrees (default 2). Standing sway and sensor noise stay well
    /// below one degree; a person who moved goes far beyond.
    pub max_still_rms_deg: f32,
    /// The N-pose found by itself ([`find_still_window`](crate::find_still_window)):
    /// every sample of every checked sensor within this of its sensor's
    /// mean over the window, degrees (default 1).
    pub npose_band_deg: f32,
    /// The N-pose found by itself: the shortest still window, seconds
    /// (default 1).
    pub npose_min_s: f32,
    /// Error ([`Method::Functional`](crate::Method::Functional)): the least flexion of a hinge over
    /// the motion, degrees (default 20): below it, its axis is noise.
    pub min_hinge_flexion_deg: f32,
    /// Warning: a spread above this, in degrees (default 1).
    pub warn_still_rms_deg: f32,
    /// The outlier rule of each still window's mean.
    pub outliers: OutlierRule,
    /// Warning: more than this fraction of a window dropped as outliers
    /// (default 0.1).
    pub warn_dropped_fraction: f32,
    /// Error: the smallest N-to-T rotation of an arm, in degrees (default
    /// 60; see [`PaperOptions::min_arm_rotation_deg`](crate::PaperOptions::min_arm_rotation_deg)).
    pub min_arm_rotation_deg: f32,
    /// Warning: an arm rotation below this, in degrees (default 75).
    pub warn_arm_rotation_deg: f32,
    /// Error: the smallest angle between a forward direction (an arm's
    /// axis, or the static method's reference axis) and the vertical, in
    /// degrees (default 10).
    pub min_forward_from_vertical_deg: f32,
    /// Warning: an arm's forward estimate more than this above or below the
    /// horizontal, in degrees (default 20).
    pub warn_forward_elevation_deg: f32,
    /// Warning: an arm's axis-fit residual above this, in degrees (default
    /// 5).
    pub warn_fit_residual_deg: f32,
    /// Error: the largest angle between the two arms' horizontal forward
    /// directions, in degrees (default 30).
    ///
    /// Each degree an arm is raised in front of the frontal plane turns its
    /// estimate by a degree, the right arm's one way and the left arm's the
    /// other: the disagreement is the sum of the two arms' swings, while the
    /// error of their mean is half their difference. Both arms 10 degrees
    /// forward disagree by 20 degrees and still give the right heading; the
    /// threshold is there for grossly wrong poses (an arm raised forward,
    /// a sensor on the wrong arm).
    pub max_arm_disagreement_deg: f32,
    /// Warning: a disagreement above this, in degrees (default 10).
    pub warn_arm_disagreement_deg: f32,
    /// Warning: a trunk turn between N-pose and T-pose above this, in
    /// degrees (default 10).
    pub warn_trunk_turn_deg: f32,
    /// Error: the largest angle between `up_glob` and the up that gravity
    /// shows in the N-pose, where accelerometer data was given
    /// ([`Calibrator::push_with_acc`](crate::Calibrator::push_with_acc)), in degrees (default 10). A wrong up
    /// is otherwise silent: the calibration is clean and every angle wrong.
    pub max_up_mismatch_deg: f32,
    /// Error ([`Method::Functional`](crate::Method::Functional)): the largest residual of a hinge's fit,
    /// degrees (default 15): above it the joint did not move as a hinge
    /// ([`QualityError::NotAHinge`](crate::QualityError::NotAHinge)). Real
    /// knees walking fit to 9 to 10 deg (OpenSense's Xsens trial: soft
    /// tissue, the knee's own rotation); a forearm sensor that turns with
    /// pronation, fitted as a hinge, far more.
    #[cfg_attr(feature = "serde", serde(default = "default_max_hinge_residual_deg"))]
    pub max_hinge_residual_deg: f32,
    /// Error ([`Method::Functional`](crate::Method::Functional)): the least angle of a hinge's axis
    /// from the vertical in the N-pose, degrees (default 55): a knee's and
    /// an elbow's axes are mediolateral, horizontal within a few degrees
    /// standing straight; one near vertical is a forearm's pronation fitted
    /// as the hinge (a forearm sensor turns with it), or a sensor on
    /// another segment
    /// ([`QualityError::HingeAxisNearlyVertical`](crate::QualityError::HingeAxisNearlyVertical)).
    #[cfg_attr(
        feature = "serde",
        serde(default = "default_min_hinge_axis_from_vertical_deg")
    )]
    pub min_hinge_axis_from_vertical_deg: f32,
    /// Error ([`Method::Functional`](crate::Method::Functional) without a shared heading): the least
    /// margin by which the motion tells a hinge's two axes' relative sign
    /// and its flexion's direction, 0 to 1 (default 0.2).
    #[cfg_attr(feature = "serde", serde(default = "default_min_hinge_sign_margin"))]
    pub min_hinge_sign_margin: f32,
    /// The largest angle, degrees, by which the hinge sensors' N-pose
    /// headings of the body's right may differ for them to be taken as
    /// sharing one heading (default 30): toes out, a knee's own tilt and
    /// the fit's error stay well inside it, while sensors each in a heading
    /// of its own (6-axis) differ by anything up to 180.
    #[cfg_attr(feature = "serde", serde(default = "default_max_shared_heading_deg"))]
    pub max_shared_heading_deg: f32,
    /// Whether the sensors share one heading, where the source says so
    /// (SlimeVR's 6-axis mode, a recording's notes); by default
    /// ([`SensorHeadings::Unknown`]) the functional method measures it.
    #[cfg_attr(feature = "serde", serde(default))]
    pub sensor_headings: SensorHeadings,
}

impl Default for CalibrationOptions {
    fn default() -> Self {
        Self {
            max_still_rms_deg: 2.0,
            npose_band_deg: 1.0,
            npose_min_s: 1.0,
            min_hinge_flexion_deg: 20.0,
            warn_still_rms_deg: 1.0,
            outliers: OutlierRule::default(),
            warn_dropped_fraction: 0.1,
            min_arm_rotation_deg: 60.0,
            warn_arm_rotation_deg: 75.0,
            min_forward_from_vertical_deg: crate::calib::formulas::MIN_FROM_VERTICAL_DEG,
            warn_forward_elevation_deg: 20.0,
            warn_fit_residual_deg: 5.0,
            max_arm_disagreement_deg: 30.0,
            warn_arm_disagreement_deg: 10.0,
            warn_trunk_turn_deg: 10.0,
            max_up_mismatch_deg: 10.0,
            max_hinge_residual_deg: 15.0,
            min_hinge_axis_from_vertical_deg: 55.0,
            min_hinge_sign_margin: 0.2,
            max_shared_heading_deg: 30.0,
            sensor_headings: SensorHeadings::Unknown,
        }
    }
}

/// A hinge joint between two sensed segments, for [`Method::Functional`](crate::Method::Functional)
/// ([`Calibrator::add_hinge`](crate::Calibrator::add_hinge)): its flexion
/// turns the child's distal end backwards (a knee) or forwards (an elbow),
/// which signs its axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Hinge {
    /// A knee: thigh (parent) and shank (child).
    Knee,
    /// An elbow: upper arm (parent) and forearm (child).
    Elbow,
}

#[cfg(feature = "serde")]
const fn default_max_hinge_residual_deg() -> f32 {
    15.0
}

#[cfg(feature = "serde")]
const fn default_min_hinge_axis_from_vertical_deg() -> f32 {
    55.0
}

#[cfg(feature = "serde")]
const fn default_min_hinge_sign_margin() -> f32 {
    0.2
}

#[cfg(feature = "serde")]
const fn default_max_shared_heading_deg() -> f32 {
    30.0
}

/// Whether a calibration's sensors report in one shared heading: 9-axis
/// sensors in a clean magnetic field do, each 6-axis sensor (no
/// magnetometer, or one switched off) has a heading of its own, fixed at
/// power-on and drifting slowly after.
///
/// A calibration says which ([`CalibrationReport::headings`](crate::CalibrationReport::headings)):
/// measured by the functional method (do the hinges' axes agree on the
/// body's right?), or as the source declared it
/// ([`CalibrationOptions::sensor_headings`]). With [`SensorHeadings::Own`]
/// the joint angles need the heading through the joints
/// ([`heading`](crate::heading)), which the programs then use by
/// themselves.
///
/// # Example
///
/// ```
/// use mimu_calib::SensorHeadings;
///
/// assert_eq!("own".parse::<SensorHeadings>(), Ok(SensorHeadings::Own));
/// assert_eq!(SensorHeadings::Shared.name(), "shared");
/// assert!("6-axis".parse::<SensorHeadings>().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum SensorHeadings {
    /// Not known: nothing measured it, and the source did not say.
    #[default]
    Unknown,
    /// One heading for all (9-axis sensors).
    Shared,
    /// Each sensor in a heading of its own (6-axis sensors).
    Own,
}

impl SensorHeadings {
    /// Every name [`SensorHeadings::name`] gives, in order.
    pub const NAMES: [&'static str; 3] = ["unknown", "shared", "own"];

    /// Its name: `unknown`, `shared` or `own`.
    ///
    /// # Example
    ///
    /// See [`SensorHeadings`].
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Unknown => "unknown",
            Self::Shared => "shared",
            Self::Own => "own",
        }
    }
}

impl core::str::FromStr for SensorHeadings {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "unknown" => Ok(Self::Unknown),
            "shared" => Ok(Self::Shared),
            "own" => Ok(Self::Own),
            _ => Err(alloc::format!(
                "unknown sensor headings {s:?}: expected one of {}",
                Self::NAMES.join(", ")
            )),
        }
    }
}

/// Whose world's heading a sensor's mounting (`seg_from_sensor`) holds.
///
/// A sensor in a heading of its own sees its segment turned about the
/// vertical by that heading. A calibration that takes a sensor's heading
/// from the body's (every method, for a sensor with no hinge next to it)
/// puts that turn into the sensor's mounting, relative to the world whose
/// heading the body's came from
/// ([`Calibration::body_heading_from`](crate::Calibration::body_heading_from));
/// one that takes it from the sensor's own motion (the functional method's
/// hinge sensors) gives its true mounting. The heading through the joints
/// ([`heading`](crate::heading)) takes out what each holds.
///
/// # Example
///
/// ```
/// use mimu_calib::MountingHeading;
///
/// assert_eq!(MountingHeading::default(), MountingHeading::Body);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum MountingHeading {
    /// The body's heading at the N-pose, in the world of the sensors it came
    /// from: the mounting holds the difference of the sensor's world to
    /// theirs.
    #[default]
    Body,
    /// The sensor's own: its true mounting, no world's heading in it.
    Own,
}

/// One of the sensors whose worlds a calibration's body heading came from
/// ([`Calibration::body_heading_from`](crate::Calibration::body_heading_from)).
///
/// The body's heading is the weighted mean of what each source said of
/// it, each in its own world; `offset_deg` is how far its world's heading
/// was measured from the first source's at the calibration (0 for the
/// first, and where the sources share a heading), so that the heading
/// through the joints resolves their relative headings to the same turn
/// as the calibration did ([`heading`](crate::heading), (H.5)).
///
/// # Example
///
/// ```
/// use mimu_calib::{Calibration, HeadingSource, Quat, Role, Vec3};
///
/// let i = Quat::IDENTITY;
/// let cal = Calibration::from_offsets(Vec3::Y, i, "pelvis", &[("pelvis", Role::Reference, i, i)])?;
/// let HeadingSource { sensor, weight, offset_deg } = cal.body_heading_from()[0];
/// assert_eq!((sensor, weight, offset_deg), (cal.reference(), 1.0, 0.0)); // the reference alone
/// # Ok::<(), mimu_calib::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingSource {
    /// The sensor.
    pub sensor: SensorId,
    /// Its weight (the weights sum to 1).
    pub weight: f32,
    /// Its world's heading from the first source's at the calibration,
    /// degrees, within a half turn.
    pub offset_deg: f32,
}

impl HeadingSource {
    /// The sensor alone.
    pub(crate) fn only(sensor: usize) -> Self {
        Self {
            sensor: SensorId(sensor),
            weight: 1.0,
            offset_deg: 0.0,
        }
    }
}
