//! A finished [`Calibration`]: every sensor's offsets, the body frame at
//! N-pose, the report and metadata; and the checks every way of making
//! one shares.

use crate::calib::error::SetupError;
use alloc::string::String;
use alloc::vec::Vec;

use glam::{Quat, Vec3};

use crate::apply::error::ApplyError;
use crate::calib::error::CalibError;
use crate::calib::method::Method;
use crate::calib::options::{HeadingSource, Metadata, MountingHeading, Role, SensorId};
use crate::calib::report::{CalibrationReport, SensorReport, Warning};
use crate::math::average::WindowStats;
use crate::math::rotation::{canonical, check_quat, check_unit_vec3};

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
    /// Whose world's heading `seg_from_sensor` holds: the body's (every
    /// method, for a sensor without a hinge next to it) or its own (the
    /// functional method's hinge sensors: the true mounting).
    #[cfg_attr(feature = "serde", serde(default))]
    pub heading: MountingHeading,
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
///      "seg_from_sensor": {"w": .., "x": .., "y": .., "z": ..},    (3.10)
///      "mounting_heading": "own"},                        optional: "body" (absent) or "own"
///     ...
///   ],
///   "body_heading_from": [{"sensor": "r_thigh", "weight": 0.25}, ...],
///                                                         optional: absent for the reference alone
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
/// finite, a `body_heading_from` naming unknown sensors or with weights
/// that are not positive and summing to 1. `mounting_heading` says whose
/// heading a sensor's mounting holds ([`MountingHeading`]), and
/// `body_heading_from` the sensors whose worlds the body's heading came
/// from ([`Calibration::body_heading_from`]); the heading through the
/// joints needs both where the sensors do not share a heading. Without a
/// report, the calibration reads as given offsets
/// ([`Method::Imported`](crate::Method::Imported)). Loading takes `n log n` in the number of
/// sensors.
// serde's `Serialize` and `Deserialize` are implemented in `saved`, by way
// of the saved document, so that this file does not import it.
#[derive(Debug, Clone, PartialEq)]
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
    /// The sensors whose worlds the body's heading came from, with their
    /// weights (summing to 1).
    pub(crate) body_heading_from: Vec<HeadingSource>,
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
            body_heading_from: alloc::vec![HeadingSource::only(reference)],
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
    /// [`SetupError::BadOffset`] for a rotation or vector that is not unit and
    /// finite (naming it); [`SetupError::Inconsistent`] for a body frame
    /// whose up is not `up_glob`, or a `reference` that is not the
    /// reference sensor; [`SetupError::DuplicateSensor`],
    /// [`SetupError::DuplicateReference`], [`SetupError::NoReference`].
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
    ) -> Result<Self, CalibError> {
        let checked = |what: &dyn Fn() -> String, q: Quat| {
            check_quat(q).map_err(|fault| {
                CalibError::Setup(SetupError::BadOffset {
                    what: what(),
                    fault,
                })
            })
        };
        let up_glob = check_unit_vec3(up_glob).map_err(|fault| {
            CalibError::Setup(SetupError::BadOffset {
                what: String::from("up_glob"),
                fault,
            })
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

fn inconsistent(reason: String) -> SetupError {
    SetupError::Inconsistent { reason }
}

/// The sensors of a calibration, checked: distinct names (in n log n), one
/// reference, named by `reference`; `body_from_sensor` by (3.10). Shared by
/// loading and [`Calibration::from_offsets`].
pub(crate) fn checked_sensors(
    reference: &str,
    sensors: Vec<(String, Role, Quat, Quat)>,
) -> Result<(usize, Vec<CalibratedSensor>), SetupError> {
    let mut seen: alloc::collections::BTreeSet<&str> = alloc::collections::BTreeSet::new();
    for (name, ..) in &sensors {
        if !seen.insert(name.as_str()) {
            return Err(SetupError::DuplicateSensor { name: name.clone() });
        }
    }
    let mut reference_at = None;
    for (i, (name, role, ..)) in sensors.iter().enumerate() {
        if *role == Role::Reference {
            if reference_at.is_some() {
                return Err(SetupError::DuplicateReference { name: name.clone() });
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
        None => return Err(SetupError::NoReference),
        Some(r) if sensors[r].0 == reference => r,
        Some(r) if seen.contains(reference) => {
            return Err(inconsistent(alloc::format!(
                "\"reference\" names {reference:?}, whose role is not the reference; \
                 {:?} has that role",
                sensors[r].0
            )));
        }
        Some(_) => {
            return Err(inconsistent(alloc::format!(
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
                heading: MountingHeading::Body,
            },
        )
        .collect();
    Ok((reference_at, out))
}

/// The body frame's up must be the world's: (3.4)-(3.7) make them one.
pub(crate) fn check_up(up_glob: Vec3, glob_from_body_n: Quat) -> Result<(), SetupError> {
    let off_deg = (glob_from_body_n * Vec3::Y)
        .angle_between(up_glob)
        .to_degrees();
    if !(off_deg <= 0.5) {
        return Err(inconsistent(alloc::format!(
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
    /// this calibration by index only ([`ApplyError::BadSample`], from the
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
    pub fn named(&self, error: ApplyError) -> ApplyError {
        match error {
            ApplyError::BadSample {
                frame,
                sensor,
                name: None,
                fault,
            } if sensor < self.sensors.len() => ApplyError::BadSample {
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

    /// The sensors whose worlds the body's heading (`glob_from_body_n`) was
    /// taken in, with their weights (summing to 1): the reference for the
    /// static method and given offsets, the arms for the N/T methods, the
    /// hinge sensors for the functional method. Where the sensors do not
    /// share a heading, each sensor whose mounting holds the body's heading
    /// ([`MountingHeading::Body`]) holds the difference of its world's
    /// heading at the N-pose to these worlds' weighted mean, which the
    /// heading through the joints takes out again.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, sim::{Session, SessionConfig}};
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let cal = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let names: Vec<&str> = cal.body_heading_from().iter().map(|s| cal.sensors()[s.sensor.index()].name.as_str()).collect();
    /// assert_eq!(names, ["r_upper_arm", "l_upper_arm"]); // both arms, half each
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn body_heading_from(&self) -> &[HeadingSource] {
        &self.body_heading_from
    }

    /// Whether the sensors share one heading, as the report says
    /// ([`CalibrationReport::headings`]).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, SensorHeadings, sim::{Session, SessionConfig}};
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let cal = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// assert_eq!(cal.sensor_headings(), SensorHeadings::Unknown); // the N/T method cannot tell
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn sensor_headings(&self) -> crate::calib::SensorHeadings {
        self.report.headings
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

// The report's parts that know a calibration's sensors: here, so that the
// report does not import the calibration.
impl CalibrationReport {
    /// The report of given offsets: every sensor with empty windows, and
    /// [`Warning::Imported`].
    pub(crate) fn imported(sensors: &[CalibratedSensor]) -> Self {
        let empty = WindowStats {
            used: 0,
            dropped: 0,
            rms_deg: 0.0,
            max_deg: 0.0,
        };
        Self {
            method: Method::Imported,
            sensors: sensors
                .iter()
                .map(|s| SensorReport {
                    name: s.name.clone(),
                    role: s.role,
                    npose: empty,
                    tpose: None,
                })
                .collect(),
            arms: Vec::new(),
            arm_disagreement_deg: None,
            trunk_turn_deg: None,
            forward_elevation_deg: 0.0,
            warnings: alloc::vec![Warning::Imported],
            up_checked_deg: None,
            hinges: Vec::new(),
            headings: crate::calib::SensorHeadings::Unknown,
            heading_spread_deg: None,
        }
    }

    /// Whether this report can be the report of `sensors`: the same sensors
    /// in the same order with the same roles, arms that are arm sensors,
    /// and every number finite (spreads not negative). A loaded file whose
    /// report does not fit is refused.
    #[cfg_attr(not(feature = "serde"), allow(dead_code))]
    pub(crate) fn check_matches(&self, sensors: &[CalibratedSensor]) -> Result<(), String> {
        if self.sensors.len() != sensors.len() {
            return Err(alloc::format!(
                "the report lists {} sensors, the calibration has {}",
                self.sensors.len(),
                sensors.len()
            ));
        }
        for (r, s) in self.sensors.iter().zip(sensors) {
            if r.name != s.name || r.role != s.role {
                return Err(alloc::format!(
                    "the report's sensor {:?} ({:?}) is not the calibration's {:?} ({:?})",
                    r.name,
                    r.role,
                    s.name,
                    s.role
                ));
            }
            for w in core::iter::once(&r.npose).chain(r.tpose.as_ref()) {
                if !(w.rms_deg.is_finite()
                    && w.rms_deg >= 0.0
                    && w.max_deg.is_finite()
                    && w.max_deg >= 0.0)
                {
                    return Err(alloc::format!(
                        "the report's spread of {:?} is not a finite angle",
                        r.name
                    ));
                }
            }
        }
        for a in &self.arms {
            if !sensors
                .iter()
                .any(|s| s.name == a.name && matches!(s.role, Role::Arm(_)))
            {
                return Err(alloc::format!(
                    "the report's arm {:?} is not an arm sensor",
                    a.name
                ));
            }
            let numbers = [
                Some(a.rotation_deg),
                Some(a.forward_elevation_deg),
                a.fit_residual_deg,
            ];
            if numbers.iter().flatten().any(|v| !v.is_finite()) {
                return Err(alloc::format!(
                    "the report's arm {:?} has a number that is not finite",
                    a.name
                ));
            }
        }
        let others = [
            self.arm_disagreement_deg,
            self.trunk_turn_deg,
            Some(self.forward_elevation_deg),
        ];
        if others.iter().flatten().any(|v| !v.is_finite()) {
            return Err(String::from("the report has a number that is not finite"));
        }
        Ok(())
    }
}
