//! The [`Calibrator`]: sensors, phases and frames in, checked as they
//! come; [`Calibrator::finish`] hands them to a method (`calib/method/`).

use alloc::string::{String, ToString};
use alloc::vec::Vec;

use glam::{Quat, Vec3};

use crate::calib::calibration::{CalibratedSensor, Calibration};
use crate::calib::error::{CalibError, QualityError, SetupError};
use crate::calib::formulas::{segment_offset, sensor_offset};
use crate::calib::method::Method;
use crate::calib::options::{CalibrationOptions, Hinge, MountingHeading, Role, SensorId};
use crate::calib::phase::{Phase, Side};
use crate::calib::report::{ArmReport, CalibrationReport, SensorReport, Warning};
use crate::math::average::{WindowStats, robust_mean};
use crate::math::rotation::{check_quat, try_unit_vec3};

/// (3.8)/(3.9) for every sensor: `body_from_sensor` from its mean N-pose
/// reading.
pub(crate) fn body_offsets(glob_from_body_n: Quat, glob_from_sensor_n: &[Quat]) -> Vec<Quat> {
    glob_from_sensor_n
        .iter()
        .map(|&q| sensor_offset(glob_from_body_n, q))
        .collect()
}

#[derive(Debug, Clone)]
pub(crate) struct SensorEntry {
    pub(crate) name: String,
    pub(crate) role: Role,
    pub(crate) seg_from_body_n: Quat,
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
    pub(crate) up_glob: Vec3,
    pub(crate) options: CalibrationOptions,
    pub(crate) sensors: Vec<SensorEntry>,
    pub(crate) reference: Option<usize>,
    pub(crate) phase: Option<Phase>,
    /// Frame-major windows, indexed by [`phase_index`].
    pub(crate) windows: [Vec<Quat>; 4],
    /// The accelerometers' readings beside the windows' frames, where
    /// given (frame-major, in each sensor's frame).
    pub(crate) acc: [Vec<Vec3>; 4],
    /// The hinges for [`Method::Functional`]: (parent, child, which).
    pub(crate) hinges: Vec<(usize, usize, Hinge)>,
    /// The sensors held to the stillness limit, if not all
    /// ([`Calibrator::set_still_checked`]).
    pub(crate) still_checked: Option<Vec<usize>>,
}

pub(crate) const fn phase_index(phase: Phase) -> usize {
    match phase {
        Phase::NPose => 0,
        Phase::Raise => 1,
        Phase::TPose => 2,
        Phase::Motion => 3,
    }
}

impl Calibrator {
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
            windows: [Vec::new(), Vec::new(), Vec::new(), Vec::new()],
            acc: [Vec::new(), Vec::new(), Vec::new(), Vec::new()],
            hinges: Vec::new(),
            still_checked: None,
        }
    }

    /// The place of the sensor called `name` in every frame.
    fn sensor_index(&self, name: &str) -> Result<usize, CalibError> {
        self.sensors
            .iter()
            .position(|s| s.name == name)
            .ok_or_else(|| {
                CalibError::Setup(SetupError::SensorNotInCalibration {
                    name: name.into(),
                    sensors: self.sensors.iter().map(|s| s.name.clone()).collect(),
                })
            })
    }

    /// Holds only the sensors named to the stillness limit
    /// ([`CalibrationOptions::max_still_rms_deg`]): the others' still
    /// windows are averaged as they are, and a spread above the limit is a
    /// [`Warning::Unsteady`] in the report instead of an error. For a
    /// recording that exists, whose hands moved while the trunk and legs
    /// stood still. An empty list holds every sensor again.
    ///
    /// # Errors
    ///
    /// [`SetupError::SensorNotInCalibration`] for a name not added.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::sim::{Session, SessionConfig};
    /// use mimu_calib::{CalibError, CalibrationOptions, Method, QualityError, Quat, Vec3};
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// // the right forearm fidgets through the N-pose
    /// let mut moving = session.clone();
    /// for k in moving.phases.npose.clone() {
    ///     let i = k * moving.n_sensors + 3;
    ///     moving.readings[i] = Quat::from_rotation_x(0.2 * (k as f32 * 0.3).sin()) * moving.readings[i];
    /// }
    /// let mut cal = moving.calibrator(CalibrationOptions::default())?;
    /// let forward = Method::Static { forward_in_reference: session.truth.seg_from_sensor[0].conjugate() * Vec3::X };
    /// assert!(matches!(cal.finish(forward), Err(CalibError::Quality(QualityError::NotStill { sensor: 3, .. }))));
    /// cal.set_still_checked(&["pelvis", "thorax", "r_thigh", "r_shank", "l_thigh", "l_shank"])?;
    /// let c = cal.finish(forward)?;
    /// assert!(!c.report().is_clean(), "the fidget is still reported");
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn set_still_checked(&mut self, names: &[&str]) -> Result<(), CalibError> {
        if names.is_empty() {
            self.still_checked = None;
            return Ok(());
        }
        let checked = names
            .iter()
            .map(|name| self.sensor_index(name))
            .collect::<Result<Vec<usize>, CalibError>>()?;
        self.still_checked = Some(checked);
        Ok(())
    }

    /// Names a hinge between two sensors already added, `parent` (thigh,
    /// upper arm) and `child` (shank, forearm), for [`Method::Functional`],
    /// which takes their heading from its axis.
    ///
    /// # Errors
    ///
    /// [`SetupError::SensorNotInCalibration`] for a name not added;
    /// [`SetupError::DuplicateSensor`] for a sensor already in a hinge as
    /// the same side, or a hinge from a sensor to itself.
    ///
    /// # Example
    ///
    /// See [`Calibrator::push_motion`].
    pub fn add_hinge(&mut self, parent: &str, child: &str, hinge: Hinge) -> Result<(), CalibError> {
        let (p, c) = (self.sensor_index(parent)?, self.sensor_index(child)?);
        if p == c || self.hinges.iter().any(|h| h.0 == p || h.1 == c) {
            return Err(CalibError::Setup(SetupError::DuplicateSensor {
                name: if p == c { parent } else { child }.into(),
            }));
        }
        self.hinges.push((p, c, hinge));
        Ok(())
    }

    /// One frame of the motion after the N-pose (walking, or any flexing
    /// of the knees and elbows), for [`Method::Functional`]: every
    /// sensor's `glob_from_sensor`, in the order added.
    ///
    /// # Errors
    ///
    /// [`CalibError::WrongLength`] for a frame not one per sensor;
    /// [`CalibError::BadMotionReading`] for a reading that is not a unit
    /// quaternion (the frame is not kept).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::sim::{Session, SessionConfig, SEGMENT_NAMES};
    /// use mimu_calib::{CalibrationOptions, Hinge, Method, Phase};
    ///
    /// let session = Session::generate(&SessionConfig { movement_s: 20.0, ..SessionConfig::default() });
    /// let mut cal = session.calibrator(CalibrationOptions::default())?;
    /// for (thigh, shank) in [("r_thigh", "r_shank"), ("l_thigh", "l_shank")] {
    ///     cal.add_hinge(thigh, shank, Hinge::Knee)?;
    /// }
    /// for frame in session.frames(session.phases.movement.clone()) {
    ///     cal.push_motion(frame)?;
    /// }
    /// let functional = cal.finish(Method::Functional)?;
    /// println!("{}", functional.report());
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn push_motion(&mut self, frame: &[Quat]) -> Result<(), CalibError> {
        let n = self.sensors.len();
        if frame.len() != n {
            return Err(CalibError::WrongLength {
                expected: n,
                got: frame.len(),
            });
        }
        let motion = &mut self.windows[phase_index(Phase::Motion)];
        let index = motion.len() / n.max(1);
        let start = motion.len();
        for (sensor, &q) in frame.iter().enumerate() {
            match check_quat(q) {
                Ok(q) => motion.push(q),
                Err(fault) => {
                    motion.truncate(start);
                    return Err(CalibError::BadMotionReading {
                        sensor,
                        name: self.sensors[sensor].name.clone(),
                        frame: index,
                        fault,
                    });
                }
            }
        }
        Ok(())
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
    pub fn add_sensor(&mut self, name: &str, role: Role) -> Result<SensorId, CalibError> {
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
    /// [`SetupError::SensorNotInCalibration`] (with the names) if `reference` is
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
    ) -> Result<(), CalibError> {
        let names: Vec<S> = names.into_iter().collect();
        if !names.iter().any(|n| n.as_ref() == reference) {
            return Err(CalibError::Setup(SetupError::SensorNotInCalibration {
                name: reference.to_string(),
                sensors: names.iter().map(|n| n.as_ref().to_string()).collect(),
            }));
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
    /// [`SetupError::DuplicateSensor`] for a name already used;
    /// [`SetupError::DuplicateReference`] for a second [`Role::Reference`];
    /// [`SetupError::SensorAfterFrames`] once frames have been pushed;
    /// [`CalibError::Fault`] for a bad
    /// `seg_from_body_n`.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Calibrator, Quat, Role, Vec3};
    /// use mimu_calib::{CalibError, QualityError, SetupError};
    ///
    /// let mut cal = Calibrator::new(Vec3::Y, CalibrationOptions::default());
    /// // A forearm whose segment frame is turned 90 degrees about its long axis.
    /// let forearm = cal.add_sensor_with_npose("r_forearm", Role::Segment, Quat::from_rotation_y(core::f32::consts::FRAC_PI_2))?;
    /// assert_eq!(forearm.index(), 0);
    /// assert!(matches!(cal.add_sensor("r_forearm", Role::Segment), Err(CalibError::Setup(SetupError::DuplicateSensor { .. }))));
    /// # Ok::<(), CalibError>(())
    /// ```
    pub fn add_sensor_with_npose(
        &mut self,
        name: &str,
        role: Role,
        seg_from_body_n: Quat,
    ) -> Result<SensorId, CalibError> {
        if self.sensors.iter().any(|s| s.name == name) {
            return Err(CalibError::Setup(SetupError::DuplicateSensor {
                name: name.to_string(),
            }));
        }
        if role == Role::Reference && self.reference.is_some() {
            return Err(CalibError::Setup(SetupError::DuplicateReference {
                name: name.to_string(),
            }));
        }
        if self.windows.iter().any(|w| !w.is_empty()) {
            return Err(CalibError::Setup(SetupError::SensorAfterFrames {
                name: name.to_string(),
            }));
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
    /// `up_glob` for the median sensor held still (every sensor, unless
    /// [`Calibrator::set_still_checked`] named some: the others may move,
    /// and feel their own acceleration), else `up_glob` is not this world's
    /// up; a sensor beyond it alone is a [`Warning::UpOff`] (it moved, or
    /// its accelerometer is off); the report says how far the worst was
    /// ([`CalibrationReport::up_checked_deg`](crate::CalibrationReport::up_checked_deg)).
    ///
    /// # Errors
    ///
    /// As [`Calibrator::push`]; [`CalibError::WrongLength`] for another number
    /// of readings; [`CalibError::BadReading`] for a reading that is not finite
    /// or is zero. A refused frame is not kept.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Calibrator, Method, Phase, Quat, Role, Vec3};
    /// use mimu_calib::{CalibError, QualityError, SetupError};
    ///
    /// // a sensor lying flat in a z-up world: it feels +z
    /// let mut cal = Calibrator::new(Vec3::Y, CalibrationOptions::default()); // but y is given as up
    /// cal.add_sensor("pelvis", Role::Reference)?;
    /// cal.begin(Phase::NPose);
    /// for _ in 0..10 {
    ///     cal.push_with_acc(&[Quat::IDENTITY], &[Vec3::new(0.0, 0.0, 9.81)])?;
    /// }
    /// let wrong_up = cal.finish(Method::Static { forward_in_reference: Vec3::X });
    /// assert!(matches!(wrong_up, Err(CalibError::Setup(SetupError::UpMismatch { sensor: 0, .. }))));
    /// # Ok::<(), CalibError>(())
    /// ```
    pub fn push_with_acc(&mut self, frame: &[Quat], acc_sensor: &[Vec3]) -> Result<(), CalibError> {
        let phase = self.phase.ok_or(CalibError::Setup(SetupError::NoPhase))?;
        if acc_sensor.len() != self.sensors.len() {
            return Err(CalibError::WrongLength {
                expected: self.sensors.len(),
                got: acc_sensor.len(),
            });
        }
        if let Some(sensor) = acc_sensor
            .iter()
            .position(|a| !a.is_finite() || a.length_squared() == 0.0)
        {
            return Err(CalibError::BadReading {
                sensor,
                name: Some(self.sensors[sensor].name.clone()),
                phase,
                frame: self.frames_in(phase),
                fault: if acc_sensor[sensor].is_finite() {
                    crate::math::rotation::Fault::NotUnit { norm: 0.0 }
                } else {
                    crate::math::rotation::Fault::NonFinite
                },
            });
        }
        self.push(frame)?;
        self.acc[phase_index(phase)].extend_from_slice(acc_sensor);
        Ok(())
    }

    /// The worst angle between `up_glob` and gravity's up over the N-pose,
    /// degrees, if accelerometer data came with every N-pose frame, and a
    /// warning for each sensor beyond the limit while the world is right.
    ///
    /// The world is wrong when the median sensor held still is beyond
    /// `options.max_up_mismatch_deg` (a wrong up turns every sensor's
    /// gravity alike); one sensor beyond it alone felt more than gravity
    /// (it moved, or its accelerometer is off), which is a warning.
    pub(crate) fn up_against_gravity(
        &self,
        up_glob: Vec3,
    ) -> Result<(Option<f32>, Vec<Warning>), CalibError> {
        let n = self.sensors.len();
        let (frames, acc) = (&self.windows[0], &self.acc[0]);
        if n == 0 || acc.len() != frames.len() {
            return Ok((None, Vec::new()));
        }
        // a sensor let off the stillness check may move, and feel its own
        // acceleration on top of gravity: only those held still say where
        // up is
        let held = |i: usize| self.still_checked.as_ref().is_none_or(|c| c.contains(&i));
        let mut angles: Vec<(usize, f32)> = Vec::with_capacity(n);
        for i in (0..n).filter(|&i| held(i)) {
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
            // NaN (no mean direction) sorts last and counts as beyond
            angles.push((i, if angle.is_nan() { f32::INFINITY } else { angle }));
        }
        if angles.is_empty() {
            return Ok((None, Vec::new()));
        }
        let max = self.options.max_up_mismatch_deg;
        let mut sorted = angles.clone();
        sorted.sort_by(|a, b| a.1.total_cmp(&b.1));
        // the upper median: of two sensors, the worse
        let (median_sensor, median) = sorted[sorted.len() / 2];
        if !(median <= max) {
            return Err(CalibError::Setup(SetupError::UpMismatch {
                sensor: median_sensor,
                name: self.sensors[median_sensor].name.clone(),
                angle_deg: median,
                max_deg: max,
            }));
        }
        let warnings = angles
            .iter()
            .filter(|(_, a)| !(*a <= max))
            .map(|&(i, angle_deg)| Warning::UpOff {
                name: self.sensors[i].name.clone(),
                angle_deg,
                max_deg: max,
            })
            .collect();
        let worst = sorted.last().map(|(_, a)| *a);
        Ok((worst, warnings))
    }

    /// Adds one frame to the current phase: `glob_from_sensor` of every
    /// sensor, in the order added.
    ///
    /// # Errors
    ///
    /// [`SetupError::NoPhase`] before any [`begin`](Calibrator::begin);
    /// [`CalibError::WrongLength`] for a frame without one quaternion per
    /// sensor; [`CalibError::BadReading`] (naming the sensor, the phase and the
    /// frame's index within it) for a non-finite or non-unit quaternion. A
    /// refused frame is not kept.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Calibrator, Phase, Quat, Role, Vec3};
    /// use mimu_calib::CalibError;
    ///
    /// let mut cal = Calibrator::new(Vec3::Y, CalibrationOptions::default());
    /// cal.add_sensor("pelvis", Role::Reference)?;
    /// cal.begin(Phase::NPose);
    /// cal.push(&[Quat::IDENTITY])?;
    /// let bad = cal.push(&[Quat::from_xyzw(0.0, 0.0, 0.0, 0.0)]);
    /// assert!(matches!(bad, Err(CalibError::BadReading { sensor: 0, frame: 1, .. })));
    /// assert_eq!(cal.frames_in(Phase::NPose), 1); // the bad frame was not kept
    /// # Ok::<(), CalibError>(())
    /// ```
    pub fn push(&mut self, frame: &[Quat]) -> Result<(), CalibError> {
        let phase = self.phase.ok_or(CalibError::Setup(SetupError::NoPhase))?;
        let n = self.sensors.len();
        if frame.len() != n {
            return Err(CalibError::WrongLength {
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
                    return Err(CalibError::BadReading {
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
    /// [`QualityError::NotStill`] for the first sensor that moved;
    /// [`QualityError::EmptyPhase`] for a still phase without frames.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Calibrator, Phase, Quat, Role, Vec3};
    /// use mimu_calib::{CalibError, QualityError, SetupError};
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
    /// assert!(matches!(cal.check_still(Phase::NPose), Err(CalibError::Quality(QualityError::NotStill { sensor: 0, .. }))));
    /// # Ok::<(), CalibError>(())
    /// ```
    pub fn check_still(&self, phase: Phase) -> Result<(), CalibError> {
        let mut warnings = Vec::new();
        for (i, s) in self.sensors.iter().enumerate() {
            let checked = match phase {
                Phase::NPose => true,
                Phase::TPose => matches!(s.role, Role::Reference | Role::Arm(_)),
                Phase::Raise | Phase::Motion => false,
            };
            if checked {
                self.still_mean(phase, i, &mut warnings)?;
            }
        }
        Ok(())
    }

    /// Sensor `i`'s samples in `phase`, in order.
    pub(crate) fn column(&self, phase: Phase, i: usize) -> Vec<Quat> {
        let n = self.sensors.len();
        self.windows[phase_index(phase)]
            .iter()
            .skip(i)
            .step_by(n)
            .copied()
            .collect()
    }

    /// Frame `k` of `phase`.
    pub(crate) fn frame(&self, phase: Phase, k: usize) -> &[Quat] {
        let n = self.sensors.len();
        &self.windows[phase_index(phase)][k * n..(k + 1) * n]
    }

    /// The checked mean of sensor `i`'s window in `phase`, with its stats
    /// and warnings.
    pub(crate) fn still_mean(
        &self,
        phase: Phase,
        i: usize,
        warnings: &mut Vec<Warning>,
    ) -> Result<(Quat, WindowStats), CalibError> {
        let o = &self.options;
        let samples = self.column(phase, i);
        let (mean, stats) = robust_mean(&samples, &o.outliers)
            .ok_or(CalibError::Quality(QualityError::EmptyPhase { phase }))?;
        let name = &self.sensors[i].name;
        let held = self.still_checked.as_ref().is_none_or(|c| c.contains(&i));
        // Written so that a NaN threshold refuses.
        if held && !(stats.rms_deg <= o.max_still_rms_deg) {
            return Err(CalibError::Quality(QualityError::NotStill {
                sensor: i,
                name: name.clone(),
                phase,
                rms_deg: stats.rms_deg,
                max_rms_deg: o.max_still_rms_deg,
            }));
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
    /// - [`CalibError::Fault`] for a bad `up_glob` (or
    ///   a bad `forward_in_reference` of [`Method::Static`]);
    /// - [`SetupError::NoReference`]; [`SetupError::NoArm`] for [`Method::Paper`] and
    ///   [`Method::Robust`] without an arm sensor;
    /// - [`QualityError::EmptyPhase`] for an N-pose (any method) or a T-pose
    ///   ([`Method::Paper`], [`Method::Robust`]) without frames;
    /// - [`QualityError::NotStill`] ([`Method::Robust`], [`Method::Static`]) for a
    ///   sensor whose N-pose, or (reference and arms) T-pose, spread exceeds
    ///   `options.max_still_rms_deg`;
    /// - [`QualityError::ArmNotRaised`], [`QualityError::ArmAxisNearlyVertical`] for an
    ///   arm raised too little or about a nearly vertical axis;
    /// - [`QualityError::ArmsDisagree`] ([`Method::Robust`]) for arms more than
    ///   `options.max_arm_disagreement_deg` apart;
    /// - [`CalibError::AxisNearlyVertical`] ([`Method::Static`]) for a reference
    ///   axis within `options.min_forward_from_vertical_deg` of vertical.
    ///
    /// # Example
    ///
    /// See [`Calibrator`].
    pub fn finish(&self, method: Method) -> Result<Calibration, CalibError> {
        if method == Method::Imported {
            return Err(CalibError::Setup(SetupError::ImportedMethod));
        }
        let up_glob = try_unit_vec3(self.up_glob)?;
        let reference = self
            .reference
            .ok_or(CalibError::Setup(SetupError::NoReference))?;
        if self.frames_in(Phase::NPose) == 0 {
            return Err(CalibError::Quality(QualityError::EmptyPhase {
                phase: Phase::NPose,
            }));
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
        let needs_arm = method.uses_arms();
        if needs_arm {
            if arms.is_empty() {
                return Err(CalibError::Setup(SetupError::NoArm));
            }
            if self.frames_in(Phase::TPose) == 0 {
                return Err(CalibError::Quality(QualityError::EmptyPhase {
                    phase: Phase::TPose,
                }));
            }
        }
        let (up_checked_deg, up_warnings) = self.up_against_gravity(up_glob)?;
        // each method's own file (`calib/method/`), by the list there
        let start = Start {
            up_glob,
            reference,
            arms,
            method,
        };
        let mut calibration = crate::calib::method::finish_by_method!(self, method, &start)?;
        calibration.report.up_checked_deg = up_checked_deg;
        calibration.report.warnings.extend(up_warnings);
        Ok(calibration)
    }

    pub(crate) fn arm_error(&self, arm: usize, e: CalibError) -> CalibError {
        let name = self.sensors[arm].name.clone();
        match e {
            CalibError::InsufficientRotation {
                degrees,
                min_degrees,
            } => CalibError::Quality(QualityError::ArmNotRaised {
                name,
                degrees,
                min_degrees,
            }),
            CalibError::AxisNearlyVertical {
                degrees_from_vertical,
                min_degrees,
            } => CalibError::Quality(QualityError::ArmAxisNearlyVertical {
                name,
                degrees_from_vertical,
                min_degrees,
            }),
            other => other,
        }
    }

    pub(crate) fn arm_warnings(&self, arm: &ArmReport, warnings: &mut Vec<Warning>) {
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

    pub(crate) fn trunk_warning(
        &self,
        turn_deg: f32,
        compensated: bool,
        warnings: &mut Vec<Warning>,
    ) {
        if turn_deg.abs() > self.options.warn_trunk_turn_deg {
            warnings.push(Warning::TrunkTurned {
                degrees: turn_deg,
                compensated,
            });
        }
    }

    /// Every sensor's checked N-pose mean, with its report.
    pub(crate) fn npose_means(
        &self,
        warnings: &mut Vec<Warning>,
    ) -> Result<(Vec<Quat>, Vec<SensorReport>), CalibError> {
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
    pub(crate) fn calibration(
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
                heading: MountingHeading::Body,
            })
            .collect();
        Calibration::new(up_glob, glob_from_body_n, reference, sensors, report)
    }
}

/// What every method's `finish` starts from, checked by
/// [`Calibrator::finish`]: the world's up, the reference sensor, the arm
/// sensors (not empty for a method that uses them) and the method asked
/// for (with its options, such as the static method's forward axis).
#[derive(Debug, Clone)]
pub(crate) struct Start {
    pub(crate) up_glob: Vec3,
    pub(crate) reference: usize,
    pub(crate) arms: Vec<(usize, Side)>,
    pub(crate) method: Method,
}
