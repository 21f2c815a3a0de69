//! The calibration session: sensors, phases, frames in; a [`Calibration`]
//! out, by one of three [`Method`]s.
//!
//! Frames follow the crate's [conventions](crate#conventions).

use alloc::string::{String, ToString};
use alloc::vec::Vec;

use glam::{Quat, Vec3};

use crate::average::{OutlierRule, WindowStats, robust_mean};
use crate::axis_fit::fit_axis;
use crate::error::Error;
use crate::formulas::{
    arm_rotation, body_frame_with_min, forward_from_axis, project_horizontal_with_min,
    rotation_axis_with_min, segment_offset, sensor_offset, trunk_compensated,
};
use crate::math;
use crate::report::{ArmReport, CalibrationReport, SensorReport, Warning};
use crate::rotation::{
    canonical, check_quat, check_unit_vec3, elevation_rad, try_unit_vec3, twist_angle_rad,
};
use crate::{PaperArm, PaperOptions, Phase, Side, paper_calibration};

/// (3.8)/(3.9) for every sensor: `body_from_sensor` from its mean N-pose
/// reading.
fn body_offsets(glob_from_body_n: Quat, glob_from_sensor_n: &[Quat]) -> Vec<Quat> {
    glob_from_sensor_n
        .iter()
        .map(|&q| sensor_offset(glob_from_body_n, q))
        .collect()
}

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

/// A sensor's place in every frame, from [`Calibrator::add_sensor`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SensorId(usize);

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

/// How to turn a calibration session into a [`Calibration`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Method {
    /// Exactly the paper: the first N-pose frame, the first T-pose frame,
    /// the first [`Role::Arm`] sensor added, through
    /// [`paper_calibration`](crate::paper_calibration). For comparison.
    Paper,
    /// The recommended method (the default): every still window averaged
    /// with outliers dropped and its stillness checked; the reference
    /// sensor's turn removed from the arms' rotation; each arm's axis fitted
    /// to the whole raise and T-pose; both arms combined.
    #[default]
    Robust,
    /// No T-pose: the body's forward direction is a known axis of the
    /// reference sensor (unit, in the sensor's frame), taken from its mean
    /// N-pose orientation and projected onto the horizontal. What OpenSim's
    /// IMU Placer (`base_heading_axis`) and x-io's IMU-Mocap do.
    Static {
        /// The reference sensor's axis that points forward, e.g. `Vec3::Z`
        /// for a pelvis sensor whose +z points forward.
        forward_in_reference: Vec3,
    },
    /// Not a way to finish a session: the method of a calibration whose
    /// offsets were given ([`Calibration::from_offsets`], or a saved file
    /// without a report), so that its report says nothing was measured.
    /// [`Calibrator::finish`] refuses it.
    Imported,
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
    /// Warning: a spread above this, in degrees (default 1).
    pub warn_still_rms_deg: f32,
    /// The outlier rule of each still window's mean.
    pub outliers: OutlierRule,
    /// Warning: more than this fraction of a window dropped as outliers
    /// (default 0.1).
    pub warn_dropped_fraction: f32,
    /// Error: the smallest N-to-T rotation of an arm, in degrees (default
    /// 60; see [`PaperOptions::min_arm_rotation_deg`]).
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
    /// ([`Calibrator::push_with_acc`]), in degrees (default 10). A wrong up
    /// is otherwise silent: the calibration is clean and every angle wrong.
    pub max_up_mismatch_deg: f32,
}

impl Default for CalibrationOptions {
    fn default() -> Self {
        Self {
            max_still_rms_deg: 2.0,
            warn_still_rms_deg: 1.0,
            outliers: OutlierRule::default(),
            warn_dropped_fraction: 0.1,
            min_arm_rotation_deg: 60.0,
            warn_arm_rotation_deg: 75.0,
            min_forward_from_vertical_deg: crate::formulas::MIN_FROM_VERTICAL_DEG,
            warn_forward_elevation_deg: 20.0,
            warn_fit_residual_deg: 5.0,
            max_arm_disagreement_deg: 30.0,
            warn_arm_disagreement_deg: 10.0,
            warn_trunk_turn_deg: 10.0,
            max_up_mismatch_deg: 10.0,
        }
    }
}

/// One sensor of a [`Calibration`]: its name, role and offsets.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct CalibratedSensor {
    /// The sensor's name.
    pub name: String,
    /// Its role.
    pub role: Role,
    /// Its segment's `seg_from_body(N)` from the body model (identity where
    /// the segment frame is the body frame in N-pose).
    pub seg_from_body_n: Quat,
    /// Its offset to the body frame, (3.8)/(3.9).
    pub body_from_sensor: Quat,
    /// Its offset to its segment, (3.10).
    pub seg_from_sensor: Quat,
}

/// The result of a calibration: every sensor's offsets, the body frame at
/// N-pose, and the [`CalibrationReport`].
///
/// With the `serde` feature it is saved and loaded as a versioned document
/// ([`FORMAT_VERSION`] 2; `json` adds [`Calibration::to_json`] and
/// [`Calibration::from_json`] with the crate's own errors):
///
/// ```text
/// {
///   "format_version": 2,
///   "up_glob": {"x": 0, "y": 1, "z": 0},                  the world's up
///   "glob_from_body_n": {"w": .., "x": .., "y": .., "z": ..},   (3.7)
///   "reference": "pelvis",                                the reference sensor's name
///   "sensors": [                                          in frame order
///     {"name": "pelvis", "role": "Reference",             or "Segment", or {"Arm": "Right"}
///      "seg_from_body_n": {"w": 1, "x": 0, "y": 0, "z": 0},
///      "seg_from_sensor": {"w": .., "x": .., "y": .., "z": ..}},   (3.10)
///     ...
///   ],
///   "report": {...},                                      optional: the CalibrationReport
///   "metadata": {"subject": "S01", "height_m": 1.75}      optional: any JSON object
/// }
/// ```
///
/// Quaternions are objects with named components, so that their order
/// cannot be misread; a bare array is refused in version 2. Version 1 files
/// (quaternions `[x, y, z, w]`, vectors `[x, y, z]`, the report required)
/// still load. Loading refuses, with a typed error naming the part: a
/// missing or unknown field, another format version, a non-unit or
/// non-finite rotation, a body frame whose up is not `up_glob`, duplicate
/// names, a `reference` that is not the reference sensor, and a report
/// whose sensors are not the calibration's or whose numbers are not
/// finite. Without a report, the calibration reads as given offsets
/// ([`Method::Imported`]). Loading takes `n log n` in the number of
/// sensors.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(
        try_from = "crate::saved::SavedCalibration",
        into = "crate::saved::SavedCalibration"
    )
)]
pub struct Calibration {
    pub(crate) up_glob: Vec3,
    pub(crate) glob_from_body_n: Quat,
    pub(crate) reference: usize,
    pub(crate) sensors: Vec<CalibratedSensor>,
    pub(crate) report: CalibrationReport,
    /// Whether the report was measured (false for given offsets).
    pub(crate) measured: bool,
    /// Free-form data kept with it.
    pub(crate) metadata: Metadata,
    /// `seg_from_sensor^-1` of every sensor, for the run-time path:
    /// derived, kept so that `apply` does not recompute it.
    pub(crate) sensor_from_seg: Vec<Quat>,
}

impl Calibration {
    /// Assembles a calibration, deriving the run-time constants.
    pub(crate) fn new(
        up_glob: Vec3,
        glob_from_body_n: Quat,
        reference: usize,
        sensors: Vec<CalibratedSensor>,
        report: CalibrationReport,
    ) -> Self {
        let sensor_from_seg = sensors
            .iter()
            .map(|s| s.seg_from_sensor.conjugate())
            .collect();
        Self {
            up_glob,
            glob_from_body_n,
            reference,
            sensors,
            report,
            measured: true,
            metadata: Metadata::new(),
            sensor_from_seg,
        }
    }

    /// A calibration of given offsets: its report says nothing was measured
    /// ([`Method::Imported`], [`Warning::Imported`](crate::Warning::Imported)).
    pub(crate) fn imported(
        up_glob: Vec3,
        glob_from_body_n: Quat,
        reference: usize,
        sensors: Vec<CalibratedSensor>,
    ) -> Self {
        let report = CalibrationReport::imported(&sensors);
        let mut c = Self::new(up_glob, glob_from_body_n, reference, sensors, report);
        c.measured = false;
        c
    }

    /// A calibration from offsets measured elsewhere (OpenSim's IMU Placer,
    /// another tool, a hand-written file): the world's `up_glob`, the body
    /// frame at N-pose `glob_from_body_n`, the reference sensor's name, and
    /// per sensor (in frame order) its name, role, `seg_from_body_n` and
    /// `seg_from_sensor` (3.10). Everything is checked as a saved file is;
    /// the report says nothing was measured.
    ///
    /// # Errors
    ///
    /// [`Error::BadOffset`] for a rotation or vector that is not unit and
    /// finite (naming it); [`Error::BadSavedCalibration`] for a body frame
    /// whose up is not `up_glob`, or a `reference` that is not the
    /// reference sensor; [`Error::DuplicateSensor`],
    /// [`Error::DuplicateReference`], [`Error::NoReference`].
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Calibration, Method, Quat, Role, Vec3};
    ///
    /// let cal = Calibration::from_offsets(Vec3::Z, Quat::from_rotation_x(std::f32::consts::FRAC_PI_2), "pelvis", &[
    ///     ("pelvis", Role::Reference, Quat::IDENTITY, Quat::from_rotation_z(0.3)),
    ///     ("r_thigh", Role::Segment, Quat::IDENTITY, Quat::from_rotation_y(1.2)),
    /// ])?;
    /// assert_eq!(cal.report().method, Method::Imported);
    /// assert!(!cal.report().is_clean()); // "imported: nothing was measured"
    /// assert!(Calibration::from_offsets(Vec3::Z, Quat::IDENTITY, "pelvis", &[]).is_err()); // y up is not z up
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn from_offsets(
        up_glob: Vec3,
        glob_from_body_n: Quat,
        reference: &str,
        sensors: &[(&str, Role, Quat, Quat)],
    ) -> Result<Self, Error> {
        let checked = |what: &dyn Fn() -> String, q: Quat| {
            check_quat(q).map_err(|fault| Error::BadOffset {
                what: what(),
                fault,
            })
        };
        let up_glob = check_unit_vec3(up_glob).map_err(|fault| Error::BadOffset {
            what: String::from("up_glob"),
            fault,
        })?;
        let glob_from_body_n = checked(&|| String::from("glob_from_body_n"), glob_from_body_n)?;
        check_up(up_glob, glob_from_body_n)?;
        let mut list = Vec::with_capacity(sensors.len());
        for &(name, role, seg_from_body_n, seg_from_sensor) in sensors {
            let seg_from_body_n = checked(
                &|| alloc::format!("sensor {name:?} seg_from_body_n"),
                seg_from_body_n,
            )?;
            let seg_from_sensor = checked(
                &|| alloc::format!("sensor {name:?} seg_from_sensor"),
                seg_from_sensor,
            )?;
            list.push((String::from(name), role, seg_from_body_n, seg_from_sensor));
        }
        let (reference, sensors) = checked_sensors(reference, list)?;
        Ok(Self::imported(
            up_glob,
            glob_from_body_n,
            reference,
            sensors,
        ))
    }

    /// The free-form data kept with the calibration (saved with it).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{MetaValue, sim::{Session, SessionConfig}, CalibrationOptions, Method};
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let mut cal = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// cal.metadata_mut().insert("subject".into(), MetaValue::Text("S01".into()));
    /// assert_eq!(cal.metadata()["subject"], MetaValue::Text("S01".into()));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn metadata(&self) -> &Metadata {
        &self.metadata
    }

    /// The free-form data, to change. See [`Calibration::metadata`].
    pub fn metadata_mut(&mut self) -> &mut Metadata {
        &mut self.metadata
    }
}

fn bad_saved(reason: String) -> Error {
    Error::BadSavedCalibration { reason }
}

/// The sensors of a calibration, checked: distinct names (in n log n), one
/// reference, named by `reference`; `body_from_sensor` by (3.10). Shared by
/// loading and [`Calibration::from_offsets`].
pub(crate) fn checked_sensors(
    reference: &str,
    sensors: Vec<(String, Role, Quat, Quat)>,
) -> Result<(usize, Vec<CalibratedSensor>), Error> {
    let mut seen: alloc::collections::BTreeSet<&str> = alloc::collections::BTreeSet::new();
    for (name, ..) in &sensors {
        if !seen.insert(name.as_str()) {
            return Err(Error::DuplicateSensor { name: name.clone() });
        }
    }
    let mut reference_at = None;
    for (i, (name, role, ..)) in sensors.iter().enumerate() {
        if *role == Role::Reference {
            if reference_at.is_some() {
                return Err(Error::DuplicateReference { name: name.clone() });
            }
            reference_at = Some(i);
        }
    }
    let names = || {
        sensors
            .iter()
            .map(|s| s.0.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let reference_at = match reference_at {
        None => return Err(Error::NoReference),
        Some(r) if sensors[r].0 == reference => r,
        Some(r) if seen.contains(reference) => {
            return Err(bad_saved(alloc::format!(
                "\"reference\" names {reference:?}, whose role is not the reference; \
                 {:?} has that role",
                sensors[r].0
            )));
        }
        Some(_) => {
            return Err(bad_saved(alloc::format!(
                "\"reference\" names {reference:?}, which is not a sensor (sensors: {})",
                names()
            )));
        }
    };
    let out = sensors
        .into_iter()
        .map(
            |(name, role, seg_from_body_n, seg_from_sensor)| CalibratedSensor {
                // (3.10) solved for body_from_sensor.
                body_from_sensor: canonical(seg_from_body_n.conjugate() * seg_from_sensor),
                name,
                role,
                seg_from_body_n,
                seg_from_sensor,
            },
        )
        .collect();
    Ok((reference_at, out))
}

/// The body frame's up must be the world's: (3.4)-(3.7) make them one.
pub(crate) fn check_up(up_glob: Vec3, glob_from_body_n: Quat) -> Result<(), Error> {
    let off_deg = (glob_from_body_n * Vec3::Y)
        .angle_between(up_glob)
        .to_degrees();
    if !(off_deg <= 0.5) {
        return Err(bad_saved(alloc::format!(
            "the body frame's up (glob_from_body_n * y) is {off_deg:.2} degrees from up_glob: \
             they must agree (within 0.5 degree)"
        )));
    }
    Ok(())
}

/// The version of the saved-calibration format this build reads and writes.
pub const FORMAT_VERSION: u32 = 2;

impl Calibration {
    /// The body frame at N-pose, `glob_from_body(N)`, (3.7).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, Vec3, sim::{Session, SessionConfig}};
    ///
    /// let session = Session::generate(&SessionConfig { heading_deg: Some(90.0), ..SessionConfig::default() });
    /// let cal = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// // heading 90 degrees about y (up) from +x: facing -z
    /// assert!((cal.glob_from_body_n() * Vec3::X).abs_diff_eq(-Vec3::Z, 1e-4));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn glob_from_body_n(&self) -> Quat {
        self.glob_from_body_n
    }

    /// The sensor-to-segment offset `seg_from_sensor` of (3.10).
    ///
    /// # Panics
    ///
    /// If `id` does not come from the calibrator that made this
    /// calibration (or one with at least as many sensors).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, sim::{Session, SessionConfig, R_THIGH}};
    /// use mimu_calib::rotation::angle_between_rad;
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let cal = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let thigh = cal.sensor_id("r_thigh").expect("named so");
    /// let err = angle_between_rad(cal.seg_from_sensor(thigh), session.truth.seg_from_sensor[R_THIGH]);
    /// assert!(err.to_degrees() < 0.01);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn seg_from_sensor(&self, id: SensorId) -> Quat {
        self.sensors[id.0].seg_from_sensor
    }

    /// The sensor-to-body offset `body_from_sensor` of (3.8)/(3.9).
    ///
    /// # Panics
    ///
    /// As [`Calibration::seg_from_sensor`].
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, formulas::body_in_global, sim::{Session, SessionConfig}};
    /// use mimu_calib::rotation::angle_between_rad;
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let cal = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let pelvis = cal.reference();
    /// let gfb = body_in_global(session.frame(0)[pelvis.index()], cal.body_from_sensor(pelvis));
    /// assert!(angle_between_rad(gfb, cal.glob_from_body_n()).to_degrees() < 0.01);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn body_from_sensor(&self, id: SensorId) -> Quat {
        self.sensors[id.0].body_from_sensor
    }

    /// The reference sensor.
    ///
    /// # Example
    ///
    /// See [`Calibration::body_from_sensor`].
    #[must_use]
    pub fn reference(&self) -> SensorId {
        SensorId(self.reference)
    }

    /// The id of the sensor called `name`.
    ///
    /// # Example
    ///
    /// See [`Calibration::seg_from_sensor`].
    #[must_use]
    pub fn sensor_id(&self, name: &str) -> Option<SensorId> {
        self.sensors
            .iter()
            .position(|s| s.name == name)
            .map(SensorId)
    }

    /// Every sensor, in frame order.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, sim::{Session, SessionConfig}};
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let cal = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// assert_eq!(cal.sensors()[0].name, "pelvis");
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn sensors(&self) -> &[CalibratedSensor] {
        &self.sensors
    }

    /// `error` with the sensor's name filled in where it names a sensor of
    /// this calibration by index only ([`Error::BadSample`], from the
    /// allocation-free hot loop): for the message a person reads.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, Quat, sim::{Session, SessionConfig}};
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let cal = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let mut frame = session.frame(0).to_vec();
    /// frame[4] = Quat::from_xyzw(0.0, 0.0, 0.0, 2.0);
    /// let e = cal.apply(&frame, &mut cal.new_pose()).unwrap_err();
    /// assert_eq!(e.to_string(), "frame 0, sensor 4: norm 2 is not 1 (tolerance 0.01)");
    /// assert_eq!(cal.named(e).to_string(), "frame 0, sensor 4 (\"l_upper_arm\"): norm 2 is not 1 (tolerance 0.01)");
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn named(&self, error: Error) -> Error {
        match error {
            Error::BadSample {
                frame,
                sensor,
                name: None,
                fault,
            } if sensor < self.sensors.len() => Error::BadSample {
                frame,
                sensor,
                name: Some(self.sensors[sensor].name.clone()),
                fault,
            },
            other => other,
        }
    }

    /// The world's up.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, Vec3, sim::{Session, SessionConfig}};
    ///
    /// let session = Session::generate(&SessionConfig { up_glob: Vec3::Z, ..SessionConfig::default() });
    /// let cal = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// assert_eq!(cal.up_glob(), Vec3::Z);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn up_glob(&self) -> Vec3 {
        self.up_glob
    }

    /// What the calibration measured, and what to check or redo.
    ///
    /// # Example
    ///
    /// See [`CalibrationReport::is_clean`].
    #[must_use]
    pub fn report(&self) -> &CalibrationReport {
        &self.report
    }
}

#[derive(Debug, Clone)]
struct SensorEntry {
    name: String,
    role: Role,
    seg_from_body_n: Quat,
}

/// A calibration session being recorded: add the sensors, then for each
/// phase [`begin`](Calibrator::begin) it and [`push`](Calibrator::push)
/// its frames; then [`finish`](Calibrator::finish) with a [`Method`].
///
/// Frames are `glob_from_sensor` for every sensor, in the order the
/// sensors were added. Each is checked when pushed; a refused frame is not
/// kept and the calibrator stays usable.
///
/// # Example
///
/// ```
/// use mimu_calib::{CalibrationOptions, Calibrator, Method, Phase, Role, Side, Vec3};
/// use mimu_calib::sim::{Session, SessionConfig};
///
/// let session = Session::generate(&SessionConfig { noise_deg: 0.5, ..SessionConfig::default() });
/// let mut cal = Calibrator::new(Vec3::Y, CalibrationOptions::default());
/// for (i, name) in mimu_calib::sim::SEGMENT_NAMES.iter().enumerate() {
///     let role = match i {
///         0 => Role::Reference,
///         2 => Role::Arm(Side::Right),
///         4 => Role::Arm(Side::Left),
///         _ => Role::Segment,
///     };
///     cal.add_sensor(name, role)?;
/// }
/// for (phase, range) in [
///     (Phase::NPose, session.phases.npose.clone()),
///     (Phase::Raise, session.phases.raise.clone()),
///     (Phase::TPose, session.phases.tpose.clone()),
/// ] {
///     cal.begin(phase);
///     for frame in session.frames(range) {
///         cal.push(frame)?;
///     }
/// }
/// let robust = cal.finish(Method::Robust)?;
/// let paper = cal.finish(Method::Paper)?; // the same session, another method
/// println!("{}", robust.report());
/// # let _ = paper;
/// # Ok::<(), mimu_calib::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct Calibrator {
    up_glob: Vec3,
    options: CalibrationOptions,
    sensors: Vec<SensorEntry>,
    reference: Option<usize>,
    phase: Option<Phase>,
    /// Frame-major windows, indexed by [`phase_index`].
    windows: [Vec<Quat>; 3],
    /// The accelerometers' readings beside the windows' frames, where
    /// given (frame-major, in each sensor's frame).
    acc: [Vec<Vec3>; 3],
}

const fn phase_index(phase: Phase) -> usize {
    match phase {
        Phase::NPose => 0,
        Phase::Raise => 1,
        Phase::TPose => 2,
    }
}

impl Calibrator {
    /// A new session in a named world (its up is [`World::up`](crate::world::World::up)):
    /// say where the sensors' orientations are given, not which axis is up.
    ///
    /// # Errors
    ///
    /// [`Error::LeftHandedWorld`] for a left-handed world (Unity, Unreal):
    /// the crate's rotations are right-handed, so convert the sensors'
    /// orientations first, with
    /// [`world::convert_orientation`](crate::world::convert_orientation).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Calibrator, world::World};
    ///
    /// let cal = Calibrator::in_world(World::Nwu, CalibrationOptions::default())?; // x-io: north-west-up
    /// # let _ = cal;
    /// assert!(Calibrator::in_world(World::Unity, CalibrationOptions::default()).is_err());
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn in_world(
        world: crate::world::World,
        options: CalibrationOptions,
    ) -> Result<Self, Error> {
        if !world.is_right_handed() {
            return Err(Error::LeftHandedWorld { world });
        }
        Ok(Self::new(world.up(), options))
    }

    /// A new session in a world whose up is `up_glob` (unit: `Vec3::Y` for
    /// a y-up world, `Vec3::Z` for BNO055's). `up_glob` is checked by
    /// [`finish`](Calibrator::finish).
    ///
    /// # Example
    ///
    /// See [`Calibrator`].
    #[must_use]
    pub fn new(up_glob: Vec3, options: CalibrationOptions) -> Self {
        Self {
            up_glob,
            options,
            sensors: Vec::new(),
            reference: None,
            phase: None,
            windows: [Vec::new(), Vec::new(), Vec::new()],
            acc: [Vec::new(), Vec::new(), Vec::new()],
        }
    }

    /// Adds a sensor whose segment frame coincides with the body frame in
    /// N-pose (as all do in the paper's model). Returns its place in every
    /// frame.
    ///
    /// # Errors
    ///
    /// As [`Calibrator::add_sensor_with_npose`].
    ///
    /// # Example
    ///
    /// See [`SensorId::index`].
    pub fn add_sensor(&mut self, name: &str, role: Role) -> Result<SensorId, Error> {
        self.add_sensor_with_npose(name, role, Quat::IDENTITY)
    }

    /// Adds every sensor of `names` in order, `reference` as
    /// [`Role::Reference`] and every other as [`Role::Segment`]: a
    /// recording's sensors in one call, for [`Method::Static`] (add arm
    /// sensors one by one with [`Calibrator::add_sensor`] for the methods
    /// that need them). Nothing is added on error.
    ///
    /// # Errors
    ///
    /// [`Error::SensorNotInCalibration`] (with the names) if `reference` is
    /// not among `names`; then as [`Calibrator::add_sensor`].
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Calibrator, Role, Vec3};
    ///
    /// let mut cal = Calibrator::new(Vec3::Z, CalibrationOptions::default());
    /// cal.add_sensors(["femur_r_imu", "pelvis_imu"], "pelvis_imu")?;
    /// assert_eq!(cal.sensor_names().collect::<Vec<_>>(), ["femur_r_imu", "pelvis_imu"]);
    /// assert!(Calibrator::new(Vec3::Z, CalibrationOptions::default()).add_sensors(["a"], "pelvis").is_err());
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn add_sensors<S: AsRef<str>>(
        &mut self,
        names: impl IntoIterator<Item = S>,
        reference: &str,
    ) -> Result<(), Error> {
        let names: Vec<S> = names.into_iter().collect();
        if !names.iter().any(|n| n.as_ref() == reference) {
            return Err(Error::SensorNotInCalibration {
                name: reference.to_string(),
                sensors: names.iter().map(|n| n.as_ref().to_string()).collect(),
            });
        }
        let before = self.sensors.len();
        let reference_before = self.reference;
        for name in &names {
            let name = name.as_ref();
            let role = if name == reference {
                Role::Reference
            } else {
                Role::Segment
            };
            if let Err(e) = self.add_sensor(name, role) {
                self.sensors.truncate(before);
                self.reference = reference_before;
                return Err(e);
            }
        }
        Ok(())
    }

    /// Adds a sensor whose segment frame is `seg_from_body_n` away from the
    /// body frame in N-pose (from the body model, (3.10)).
    ///
    /// # Errors
    ///
    /// [`Error::DuplicateSensor`] for a name already used;
    /// [`Error::DuplicateReference`] for a second [`Role::Reference`];
    /// [`Error::SensorAfterFrames`] once frames have been pushed;
    /// [`Error::NonFinite`] or [`Error::NotUnit`] for a bad
    /// `seg_from_body_n`.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Calibrator, Error, Quat, Role, Vec3};
    ///
    /// let mut cal = Calibrator::new(Vec3::Y, CalibrationOptions::default());
    /// // A forearm whose segment frame is turned 90 degrees about its long axis.
    /// let forearm = cal.add_sensor_with_npose("r_forearm", Role::Segment, Quat::from_rotation_y(core::f32::consts::FRAC_PI_2))?;
    /// assert_eq!(forearm.index(), 0);
    /// assert!(matches!(cal.add_sensor("r_forearm", Role::Segment), Err(Error::DuplicateSensor { .. })));
    /// # Ok::<(), Error>(())
    /// ```
    pub fn add_sensor_with_npose(
        &mut self,
        name: &str,
        role: Role,
        seg_from_body_n: Quat,
    ) -> Result<SensorId, Error> {
        if self.sensors.iter().any(|s| s.name == name) {
            return Err(Error::DuplicateSensor {
                name: name.to_string(),
            });
        }
        if role == Role::Reference && self.reference.is_some() {
            return Err(Error::DuplicateReference {
                name: name.to_string(),
            });
        }
        if self.windows.iter().any(|w| !w.is_empty()) {
            return Err(Error::SensorAfterFrames {
                name: name.to_string(),
            });
        }
        let seg_from_body_n = check_quat(seg_from_body_n)?;
        let id = self.sensors.len();
        if role == Role::Reference {
            self.reference = Some(id);
        }
        self.sensors.push(SensorEntry {
            name: name.to_string(),
            role,
            seg_from_body_n,
        });
        Ok(SensorId(id))
    }

    /// Starts recording `phase`. Beginning a phase again discards its
    /// earlier frames: redo a pose by beginning it anew.
    ///
    /// # Example
    ///
    /// See [`Calibrator`].
    pub fn begin(&mut self, phase: Phase) {
        self.windows[phase_index(phase)].clear();
        self.acc[phase_index(phase)].clear();
        self.phase = Some(phase);
    }

    /// As [`Calibrator::push`], with every sensor's accelerometer reading
    /// of the same frame (specific force in the sensor's frame: a still
    /// sensor reads gravity's reaction, pointing up; any unit). When every
    /// N-pose frame comes with them, [`finish`](Calibrator::finish) checks
    /// `up_glob` against gravity: `glob_from_sensor * acc`, averaged over
    /// the N-pose, must point within `options.max_up_mismatch_deg` of
    /// `up_glob`, for every sensor; the report says how far the worst was
    /// ([`CalibrationReport::up_checked_deg`](crate::CalibrationReport::up_checked_deg)).
    ///
    /// # Errors
    ///
    /// As [`Calibrator::push`]; [`Error::WrongLength`] for another number
    /// of readings; [`Error::BadReading`] for a reading that is not finite
    /// or is zero. A refused frame is not kept.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Calibrator, Error, Method, Phase, Quat, Role, Vec3};
    ///
    /// // a sensor lying flat in a z-up world: it feels +z
    /// let mut cal = Calibrator::new(Vec3::Y, CalibrationOptions::default()); // but y is given as up
    /// cal.add_sensor("pelvis", Role::Reference)?;
    /// cal.begin(Phase::NPose);
    /// for _ in 0..10 {
    ///     cal.push_with_acc(&[Quat::IDENTITY], &[Vec3::new(0.0, 0.0, 9.81)])?;
    /// }
    /// let wrong_up = cal.finish(Method::Static { forward_in_reference: Vec3::X });
    /// assert!(matches!(wrong_up, Err(Error::UpMismatch { sensor: 0, .. })));
    /// # Ok::<(), Error>(())
    /// ```
    pub fn push_with_acc(&mut self, frame: &[Quat], acc_sensor: &[Vec3]) -> Result<(), Error> {
        let phase = self.phase.ok_or(Error::NoPhase)?;
        if acc_sensor.len() != self.sensors.len() {
            return Err(Error::WrongLength {
                expected: self.sensors.len(),
                got: acc_sensor.len(),
            });
        }
        if let Some(sensor) = acc_sensor
            .iter()
            .position(|a| !a.is_finite() || a.length_squared() == 0.0)
        {
            return Err(Error::BadReading {
                sensor,
                name: Some(self.sensors[sensor].name.clone()),
                phase,
                frame: self.frames_in(phase),
                fault: if acc_sensor[sensor].is_finite() {
                    crate::Fault::NotUnit { norm: 0.0 }
                } else {
                    crate::Fault::NonFinite
                },
            });
        }
        self.push(frame)?;
        self.acc[phase_index(phase)].extend_from_slice(acc_sensor);
        Ok(())
    }

    /// The worst angle between `up_glob` and gravity's up over the N-pose,
    /// degrees, if accelerometer data came with every N-pose frame.
    fn up_against_gravity(&self, up_glob: Vec3) -> Result<Option<f32>, Error> {
        let n = self.sensors.len();
        let (frames, acc) = (&self.windows[0], &self.acc[0]);
        if n == 0 || acc.len() != frames.len() {
            return Ok(None);
        }
        let mut worst = 0.0f32;
        for i in 0..n {
            // in f64: a long window of near-equal vectors
            let mut sum = [0.0f64; 3];
            for (q, a) in frames.iter().zip(acc).skip(i).step_by(n) {
                let g = *q * a.normalize();
                for (s, c) in sum.iter_mut().zip([g.x, g.y, g.z]) {
                    *s += f64::from(c);
                }
            }
            #[allow(clippy::cast_possible_truncation)]
            let mean = Vec3::new(sum[0] as f32, sum[1] as f32, sum[2] as f32);
            let angle = mean.angle_between(up_glob).to_degrees();
            if !(angle <= self.options.max_up_mismatch_deg) {
                return Err(Error::UpMismatch {
                    sensor: i,
                    name: self.sensors[i].name.clone(),
                    angle_deg: angle,
                    max_deg: self.options.max_up_mismatch_deg,
                });
            }
            worst = worst.max(angle);
        }
        Ok(Some(worst))
    }

    /// Adds one frame to the current phase: `glob_from_sensor` of every
    /// sensor, in the order added.
    ///
    /// # Errors
    ///
    /// [`Error::NoPhase`] before any [`begin`](Calibrator::begin);
    /// [`Error::WrongLength`] for a frame without one quaternion per
    /// sensor; [`Error::BadReading`] (naming the sensor, the phase and the
    /// frame's index within it) for a non-finite or non-unit quaternion. A
    /// refused frame is not kept.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Calibrator, Error, Phase, Quat, Role, Vec3};
    ///
    /// let mut cal = Calibrator::new(Vec3::Y, CalibrationOptions::default());
    /// cal.add_sensor("pelvis", Role::Reference)?;
    /// cal.begin(Phase::NPose);
    /// cal.push(&[Quat::IDENTITY])?;
    /// let bad = cal.push(&[Quat::from_xyzw(0.0, 0.0, 0.0, 0.0)]);
    /// assert!(matches!(bad, Err(Error::BadReading { sensor: 0, frame: 1, .. })));
    /// assert_eq!(cal.frames_in(Phase::NPose), 1); // the bad frame was not kept
    /// # Ok::<(), Error>(())
    /// ```
    pub fn push(&mut self, frame: &[Quat]) -> Result<(), Error> {
        let phase = self.phase.ok_or(Error::NoPhase)?;
        let n = self.sensors.len();
        if frame.len() != n {
            return Err(Error::WrongLength {
                expected: n,
                got: frame.len(),
            });
        }
        let index = self.frames_in(phase);
        let window = &mut self.windows[phase_index(phase)];
        let start = window.len();
        for (sensor, &q) in frame.iter().enumerate() {
            match check_quat(q) {
                Ok(q) => window.push(q),
                Err(fault) => {
                    window.truncate(start);
                    return Err(Error::BadReading {
                        sensor,
                        name: Some(self.sensors[sensor].name.clone()),
                        phase,
                        frame: index,
                        fault,
                    });
                }
            }
        }
        Ok(())
    }

    /// How many frames `phase` holds.
    ///
    /// # Example
    ///
    /// See [`Calibrator::push`].
    #[must_use]
    pub fn frames_in(&self, phase: Phase) -> usize {
        match self.sensors.len() {
            0 => 0,
            n => self.windows[phase_index(phase)].len() / n,
        }
    }

    /// The sensors' names, in the order added (the order of every frame).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Calibrator, Role, Vec3};
    ///
    /// let mut cal = Calibrator::new(Vec3::Y, CalibrationOptions::default());
    /// cal.add_sensor("pelvis", Role::Reference)?;
    /// cal.add_sensor("r_thigh", Role::Segment)?;
    /// assert_eq!(cal.sensor_names().collect::<Vec<_>>(), ["pelvis", "r_thigh"]);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn sensor_names(&self) -> impl Iterator<Item = &str> {
        self.sensors.iter().map(|s| s.name.as_str())
    }

    /// The number of sensors added.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Calibrator, Role, Vec3};
    ///
    /// let mut cal = Calibrator::new(Vec3::Y, CalibrationOptions::default());
    /// cal.add_sensor("pelvis", Role::Reference)?;
    /// assert_eq!(cal.n_sensors(), 1);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn n_sensors(&self) -> usize {
        self.sensors.len()
    }

    /// Checks the stillness of `phase`'s frames so far with the rule
    /// [`finish`](Calibrator::finish) applies (each window's robust mean,
    /// its RMS spread at most `options.max_still_rms_deg`): every sensor
    /// for the N-pose, the reference and the arms for the T-pose, nothing
    /// for the raise. A guided session calls it while a pose is held, so
    /// that a person who moves is told at once, not at the end.
    ///
    /// # Errors
    ///
    /// [`Error::NotStill`] for the first sensor that moved;
    /// [`Error::EmptyPhase`] for a still phase without frames.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Calibrator, Error, Phase, Quat, Role, Vec3};
    ///
    /// let mut cal = Calibrator::new(Vec3::Y, CalibrationOptions::default());
    /// cal.add_sensor("pelvis", Role::Reference)?;
    /// cal.begin(Phase::NPose);
    /// for k in 0..50 {
    ///     cal.push(&[Quat::from_rotation_y(0.001 * (k % 3) as f32)])?;
    /// }
    /// assert!(cal.check_still(Phase::NPose).is_ok());
    /// for k in 0..50 {
    ///     cal.push(&[Quat::from_rotation_y(0.05 * k as f32)])?; // turning
    /// }
    /// assert!(matches!(cal.check_still(Phase::NPose), Err(Error::NotStill { sensor: 0, .. })));
    /// # Ok::<(), Error>(())
    /// ```
    pub fn check_still(&self, phase: Phase) -> Result<(), Error> {
        let mut warnings = Vec::new();
        for (i, s) in self.sensors.iter().enumerate() {
            let checked = match phase {
                Phase::NPose => true,
                Phase::TPose => matches!(s.role, Role::Reference | Role::Arm(_)),
                Phase::Raise => false,
            };
            if checked {
                self.still_mean(phase, i, &mut warnings)?;
            }
        }
        Ok(())
    }

    /// Sensor `i`'s samples in `phase`, in order.
    fn column(&self, phase: Phase, i: usize) -> Vec<Quat> {
        let n = self.sensors.len();
        self.windows[phase_index(phase)]
            .iter()
            .skip(i)
            .step_by(n)
            .copied()
            .collect()
    }

    /// Frame `k` of `phase`.
    fn frame(&self, phase: Phase, k: usize) -> &[Quat] {
        let n = self.sensors.len();
        &self.windows[phase_index(phase)][k * n..(k + 1) * n]
    }

    /// The checked mean of sensor `i`'s window in `phase`, with its stats
    /// and warnings.
    fn still_mean(
        &self,
        phase: Phase,
        i: usize,
        warnings: &mut Vec<Warning>,
    ) -> Result<(Quat, WindowStats), Error> {
        let o = &self.options;
        let samples = self.column(phase, i);
        let (mean, stats) =
            robust_mean(&samples, &o.outliers).ok_or(Error::EmptyPhase { phase })?;
        let name = &self.sensors[i].name;
        // Written so that a NaN threshold refuses.
        if !(stats.rms_deg <= o.max_still_rms_deg) {
            return Err(Error::NotStill {
                sensor: i,
                name: name.clone(),
                phase,
                rms_deg: stats.rms_deg,
                max_rms_deg: o.max_still_rms_deg,
            });
        }
        if stats.rms_deg > o.warn_still_rms_deg {
            warnings.push(Warning::Unsteady {
                name: name.clone(),
                phase,
                rms_deg: stats.rms_deg,
            });
        }
        #[allow(clippy::cast_precision_loss)]
        let dropped_fraction = stats.dropped as f32 / samples.len() as f32;
        if dropped_fraction > o.warn_dropped_fraction {
            warnings.push(Warning::Outliers {
                name: name.clone(),
                phase,
                dropped: stats.dropped,
                total: samples.len(),
            });
        }
        Ok((mean, stats))
    }

    /// Calibrates the session with `method`. Takes `&self`: the same
    /// session can be finished with several methods and compared.
    ///
    /// # Errors
    ///
    /// - [`Error::NonFinite`] or [`Error::NotUnit`] for a bad `up_glob` (or
    ///   a bad `forward_in_reference` of [`Method::Static`]);
    /// - [`Error::NoReference`]; [`Error::NoArm`] for [`Method::Paper`] and
    ///   [`Method::Robust`] without an arm sensor;
    /// - [`Error::EmptyPhase`] for an N-pose (any method) or a T-pose
    ///   ([`Method::Paper`], [`Method::Robust`]) without frames;
    /// - [`Error::NotStill`] ([`Method::Robust`], [`Method::Static`]) for a
    ///   sensor whose N-pose, or (reference and arms) T-pose, spread exceeds
    ///   `options.max_still_rms_deg`;
    /// - [`Error::ArmNotRaised`], [`Error::ArmAxisNearlyVertical`] for an
    ///   arm raised too little or about a nearly vertical axis;
    /// - [`Error::ArmsDisagree`] ([`Method::Robust`]) for arms more than
    ///   `options.max_arm_disagreement_deg` apart;
    /// - [`Error::AxisNearlyVertical`] ([`Method::Static`]) for a reference
    ///   axis within `options.min_forward_from_vertical_deg` of vertical.
    ///
    /// # Example
    ///
    /// See [`Calibrator`].
    pub fn finish(&self, method: Method) -> Result<Calibration, Error> {
        if method == Method::Imported {
            return Err(Error::ImportedMethod);
        }
        let up_glob = try_unit_vec3(self.up_glob)?;
        let reference = self.reference.ok_or(Error::NoReference)?;
        if self.frames_in(Phase::NPose) == 0 {
            return Err(Error::EmptyPhase {
                phase: Phase::NPose,
            });
        }
        let arms: Vec<(usize, Side)> = self
            .sensors
            .iter()
            .enumerate()
            .filter_map(|(i, s)| match s.role {
                Role::Arm(side) => Some((i, side)),
                _ => None,
            })
            .collect();
        let needs_arm = !matches!(method, Method::Static { .. });
        if needs_arm {
            if arms.is_empty() {
                return Err(Error::NoArm);
            }
            if self.frames_in(Phase::TPose) == 0 {
                return Err(Error::EmptyPhase {
                    phase: Phase::TPose,
                });
            }
        }
        let up_checked_deg = self.up_against_gravity(up_glob)?;
        let mut calibration = match method {
            Method::Paper => self.finish_paper(up_glob, reference, arms[0]),
            Method::Robust => self.finish_robust(up_glob, reference, &arms),
            Method::Static {
                forward_in_reference,
            } => self.finish_static(up_glob, reference, forward_in_reference),
            Method::Imported => Err(Error::ImportedMethod),
        }?;
        calibration.report.up_checked_deg = up_checked_deg;
        Ok(calibration)
    }

    fn arm_error(&self, arm: usize, e: Error) -> Error {
        let name = self.sensors[arm].name.clone();
        match e {
            Error::InsufficientRotation {
                degrees,
                min_degrees,
            } => Error::ArmNotRaised {
                name,
                degrees,
                min_degrees,
            },
            Error::AxisNearlyVertical {
                degrees_from_vertical,
                min_degrees,
            } => Error::ArmAxisNearlyVertical {
                name,
                degrees_from_vertical,
                min_degrees,
            },
            other => other,
        }
    }

    fn arm_warnings(&self, arm: &ArmReport, warnings: &mut Vec<Warning>) {
        let o = &self.options;
        if arm.rotation_deg < o.warn_arm_rotation_deg {
            warnings.push(Warning::ArmLow {
                name: arm.name.clone(),
                rotation_deg: arm.rotation_deg,
            });
        }
        if arm.forward_elevation_deg.abs() > o.warn_forward_elevation_deg {
            warnings.push(Warning::RaiseTilted {
                name: arm.name.clone(),
                forward_elevation_deg: arm.forward_elevation_deg,
            });
        }
        if let Some(r) = arm.fit_residual_deg
            && r > o.warn_fit_residual_deg
        {
            warnings.push(Warning::RaiseNotPlanar {
                name: arm.name.clone(),
                residual_deg: r,
            });
        }
    }

    fn trunk_warning(&self, turn_deg: f32, compensated: bool, warnings: &mut Vec<Warning>) {
        if turn_deg.abs() > self.options.warn_trunk_turn_deg {
            warnings.push(Warning::TrunkTurned {
                degrees: turn_deg,
                compensated,
            });
        }
    }

    fn finish_paper(
        &self,
        up_glob: Vec3,
        reference: usize,
        (arm, side): (usize, Side),
    ) -> Result<Calibration, Error> {
        let o = &self.options;
        let n_frame = self.frame(Phase::NPose, 0);
        let t_frame = self.frame(Phase::TPose, 0);
        let seg_from_body_n: Vec<Quat> = self.sensors.iter().map(|s| s.seg_from_body_n).collect();
        let paper = paper_calibration(
            up_glob,
            PaperArm {
                sensor: arm,
                side,
                glob_from_arm_t: t_frame[arm],
            },
            n_frame,
            Some(&seg_from_body_n),
            &PaperOptions {
                min_arm_rotation_deg: o.min_arm_rotation_deg,
                min_axis_from_vertical_deg: o.min_forward_from_vertical_deg,
            },
        )
        .map_err(|e| self.arm_error(arm, e))?;
        let single = WindowStats {
            used: 1,
            dropped: 0,
            rms_deg: 0.0,
            max_deg: 0.0,
        };
        let mut warnings = Vec::new();
        let arm_report = ArmReport {
            name: self.sensors[arm].name.clone(),
            side,
            rotation_deg: paper.arm_rotation_deg,
            forward_elevation_deg: paper.forward_elevation_deg,
            fit_residual_deg: None,
            axis_samples: 1,
        };
        self.arm_warnings(&arm_report, &mut warnings);
        let trunk_turn_deg = twist_angle_rad(
            arm_rotation(n_frame[reference], t_frame[reference]),
            up_glob,
        )
        .to_degrees();
        self.trunk_warning(trunk_turn_deg, false, &mut warnings);
        let report = CalibrationReport {
            method: Method::Paper,
            sensors: self
                .sensors
                .iter()
                .enumerate()
                .map(|(i, s)| SensorReport {
                    name: s.name.clone(),
                    role: s.role,
                    npose: single,
                    tpose: (i == arm || i == reference).then_some(single),
                })
                .collect(),
            forward_elevation_deg: paper.forward_elevation_deg,
            arms: alloc::vec![arm_report],
            arm_disagreement_deg: None,
            trunk_turn_deg: Some(trunk_turn_deg),
            warnings,
            up_checked_deg: None,
        };
        Ok(self.calibration(
            up_glob,
            reference,
            paper.glob_from_body_n,
            &paper.body_from_sensor,
            report,
        ))
    }

    fn finish_robust(
        &self,
        up_glob: Vec3,
        reference: usize,
        arms: &[(usize, Side)],
    ) -> Result<Calibration, Error> {
        let o = &self.options;
        let mut warnings = Vec::new();
        let (n_means, mut sensor_reports) = self.npose_means(&mut warnings)?;
        let ref_n = n_means[reference];
        let (ref_t, ref_t_stats) = self.still_mean(Phase::TPose, reference, &mut warnings)?;
        sensor_reports[reference].tpose = Some(ref_t_stats);
        let trunk_turn_deg = twist_angle_rad(arm_rotation(ref_n, ref_t), up_glob).to_degrees();
        self.trunk_warning(trunk_turn_deg, true, &mut warnings);

        let n_raise = self.frames_in(Phase::Raise);
        if n_raise == 0 {
            warnings.push(Warning::NoRaise);
        }
        let mut horizontals: Vec<Vec3> = Vec::with_capacity(arms.len());
        let mut forward_sum = Vec3::ZERO;
        let mut arm_reports = Vec::with_capacity(arms.len());
        for &(arm, side) in arms {
            let arm_n = n_means[arm];
            let (arm_t, arm_t_stats) = self.still_mean(Phase::TPose, arm, &mut warnings)?;
            sensor_reports[arm].tpose = Some(arm_t_stats);
            // (3.1) on the means, trunk-compensated; (3.2) checks the angle.
            let d_t = arm_rotation(arm_n, trunk_compensated(ref_n, ref_t, arm_t));
            let (axis_t, angle) = rotation_axis_with_min(d_t, o.min_arm_rotation_deg)
                .map_err(|e| self.arm_error(arm, e))?;
            // The paper's future work 3: the axis fitted to the whole motion.
            let (axis_glob, fit_residual_deg, axis_samples) = if n_raise == 0 {
                (axis_t, None, arm_t_stats.used)
            } else {
                let motion = [Phase::Raise, Phase::TPose].into_iter().flat_map(|phase| {
                    (0..self.frames_in(phase)).map(move |k| {
                        let f = self.frame(phase, k);
                        arm_rotation(arm_n, trunk_compensated(ref_n, f[reference], f[arm]))
                    })
                });
                match fit_axis(motion) {
                    Some(fit) => (fit.axis, Some(fit.residual_deg), fit.samples),
                    None => (axis_t, None, arm_t_stats.used),
                }
            };
            let forward_glob = forward_from_axis(axis_glob, side);
            let horizontal =
                project_horizontal_with_min(forward_glob, up_glob, o.min_forward_from_vertical_deg)
                    .map_err(|e| self.arm_error(arm, e))?;
            let report = ArmReport {
                name: self.sensors[arm].name.clone(),
                side,
                rotation_deg: angle.to_degrees(),
                forward_elevation_deg: elevation_rad(forward_glob, up_glob).to_degrees(),
                fit_residual_deg,
                axis_samples,
            };
            self.arm_warnings(&report, &mut warnings);
            arm_reports.push(report);
            horizontals.push(horizontal);
            forward_sum += forward_glob;
        }
        // Both arms (the paper's future work 2): the largest disagreement
        // between two, then the mean horizontal direction.
        let mut disagreement: Option<f32> = None;
        for (i, a) in horizontals.iter().enumerate() {
            for b in &horizontals[i + 1..] {
                let d = math::atan2(a.cross(*b).length(), a.dot(*b)).to_degrees();
                disagreement = Some(disagreement.map_or(d, |m| m.max(d)));
            }
        }
        if let Some(d) = disagreement {
            if !(d <= o.max_arm_disagreement_deg) {
                return Err(Error::ArmsDisagree {
                    degrees: d,
                    max_degrees: o.max_arm_disagreement_deg,
                });
            }
            if d > o.warn_arm_disagreement_deg {
                warnings.push(Warning::ArmsDisagree { degrees: d });
            }
        }
        let horizontal_sum: Vec3 = horizontals.iter().copied().sum();
        let glob_from_body_n =
            body_frame_with_min(horizontal_sum, up_glob, o.min_forward_from_vertical_deg)?;
        let body_from_sensor = body_offsets(glob_from_body_n, &n_means);
        let report = CalibrationReport {
            method: Method::Robust,
            sensors: sensor_reports,
            arms: arm_reports,
            arm_disagreement_deg: disagreement,
            trunk_turn_deg: Some(trunk_turn_deg),
            forward_elevation_deg: elevation_rad(forward_sum, up_glob).to_degrees(),
            warnings,
            up_checked_deg: None,
        };
        Ok(self.calibration(
            up_glob,
            reference,
            glob_from_body_n,
            &body_from_sensor,
            report,
        ))
    }

    fn finish_static(
        &self,
        up_glob: Vec3,
        reference: usize,
        forward_in_reference: Vec3,
    ) -> Result<Calibration, Error> {
        let forward_in_reference = try_unit_vec3(forward_in_reference)?;
        let mut warnings = Vec::new();
        let (n_means, sensor_reports) = self.npose_means(&mut warnings)?;
        let forward_glob = n_means[reference] * forward_in_reference;
        let glob_from_body_n = body_frame_with_min(
            forward_glob,
            up_glob,
            self.options.min_forward_from_vertical_deg,
        )?;
        let body_from_sensor = body_offsets(glob_from_body_n, &n_means);
        let report = CalibrationReport {
            method: Method::Static {
                forward_in_reference,
            },
            sensors: sensor_reports,
            arms: Vec::new(),
            arm_disagreement_deg: None,
            trunk_turn_deg: None,
            forward_elevation_deg: elevation_rad(forward_glob, up_glob).to_degrees(),
            warnings,
            up_checked_deg: None,
        };
        Ok(self.calibration(
            up_glob,
            reference,
            glob_from_body_n,
            &body_from_sensor,
            report,
        ))
    }

    /// Every sensor's checked N-pose mean, with its report.
    fn npose_means(
        &self,
        warnings: &mut Vec<Warning>,
    ) -> Result<(Vec<Quat>, Vec<SensorReport>), Error> {
        let mut means = Vec::with_capacity(self.sensors.len());
        let mut reports = Vec::with_capacity(self.sensors.len());
        for (i, s) in self.sensors.iter().enumerate() {
            let (mean, stats) = self.still_mean(Phase::NPose, i, warnings)?;
            means.push(mean);
            reports.push(SensorReport {
                name: s.name.clone(),
                role: s.role,
                npose: stats,
                tpose: None,
            });
        }
        Ok((means, reports))
    }

    /// Assembles the calibration from the body frame and the body offsets:
    /// (3.10) for every sensor.
    fn calibration(
        &self,
        up_glob: Vec3,
        reference: usize,
        glob_from_body_n: Quat,
        body_from_sensor: &[Quat],
        report: CalibrationReport,
    ) -> Calibration {
        let sensors = self
            .sensors
            .iter()
            .zip(body_from_sensor)
            .map(|(s, &body_from_sensor)| CalibratedSensor {
                name: s.name.clone(),
                role: s.role,
                seg_from_body_n: s.seg_from_body_n,
                body_from_sensor,
                seg_from_sensor: segment_offset(s.seg_from_body_n, body_from_sensor),
            })
            .collect();
        Calibration::new(up_glob, glob_from_body_n, reference, sensors, report)
    }
}
