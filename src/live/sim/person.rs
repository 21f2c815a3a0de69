//! A simulated person wearing the simulated sensors: what each sensor's
//! orientation, specific force and raw IMU read at any host time.

use glam::Quat;

use crate::calib::phase::Phase;
use crate::live::wire::RawReading;

/// What a simulated person does.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Activity {
    /// The session's own timeline, from a host time.
    Script { start_us: f64 },
    /// What was asked last, since a host time.
    Asked { phase: Phase, since_us: f64 },
    /// Moves freely (the session's movement), since a host time.
    Free { since_us: f64 },
}

/// A simulated person wearing the sensors of a simulated
/// [`Session`](crate::sim::Session), shared by the simulated boards:
/// either playing the session's own timeline, or doing what the prompts
/// of a [guided session](crate::live::session) ask, so that a UI can be tried
/// without hardware.
#[derive(Debug)]
pub struct SimPerson {
    session: crate::sim::Session,
    activity: std::sync::Mutex<Activity>,
    /// Per sensor: its heading's drift, (rad/s, rad at host time 0).
    drift: std::vec::Vec<(f64, f64)>,
}

impl SimPerson {
    /// A person who plays `session` as recorded, from host time
    /// `start_us`.
    #[must_use]
    pub fn scripted(session: crate::sim::Session, start_us: f64) -> Self {
        Self {
            session,
            activity: std::sync::Mutex::new(Activity::Script { start_us }),
            drift: std::vec::Vec::new(),
        }
    }

    /// A person who stands in the N-pose until asked to do something else.
    #[must_use]
    pub fn reactive(session: crate::sim::Session) -> Self {
        Self {
            session,
            activity: std::sync::Mutex::new(Activity::Asked {
                phase: Phase::NPose,
                since_us: 0.0,
            }),
            drift: std::vec::Vec::new(),
        }
    }

    /// The same person, each sensor's orientation reported in a heading
    /// of its own that drifts, as a 6-axis IMU's does: sensor `i`'s
    /// reading turned about the world's up by `offset_deg + rate_deg_s *
    /// t` (`drift[i] = (rate_deg_s, offset_deg)`, `t` host seconds).
    /// Sensors past `drift` do not drift. The linear accelerations, in the
    /// sensors' own frames, are unchanged.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::live::sim::SimPerson;
    /// use mimu_calib::sim::{Session, SessionConfig};
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let up = session.config.up_glob.normalize();
    /// let person = SimPerson::reactive(session).drifting(&[(0.5, 10.0)]);
    /// let (at_0, at_2) = (person.orientation(0, 0.0), person.orientation(0, 2e6));
    /// // 10 deg from the start, 11 two seconds on, about the vertical
    /// let turn = at_2 * at_0.inverse();
    /// let (axis, angle) = turn.to_axis_angle();
    /// assert!((angle.to_degrees() - 1.0).abs() < 1e-3 && axis.dot(up) > 0.999);
    /// ```
    #[must_use]
    pub fn drifting(mut self, drift: &[(f32, f32)]) -> Self {
        self.drift = drift
            .iter()
            .map(|&(rate, offset)| (f64::from(rate).to_radians(), f64::from(offset).to_radians()))
            .collect();
        self
    }

    /// Whether the person plays the session's own timeline (which ends).
    pub(super) fn is_scripted(&self) -> bool {
        matches!(
            self.activity.lock().map(|g| *g),
            Ok(Activity::Script { .. })
        )
    }

    /// The session the person is made of (its truth among it).
    #[must_use]
    pub fn session(&self) -> &crate::sim::Session {
        &self.session
    }

    fn set(&self, a: Activity) {
        if let Ok(mut g) = self.activity.lock() {
            *g = a;
        }
    }

    /// The person hears a prompt for `phase` at host time `host_us`. A
    /// raise flows into the T-pose by itself, so a T-pose prompt during the
    /// raise changes nothing.
    pub fn hear(&self, phase: Phase, host_us: f64) {
        let raising = matches!(
            self.activity.lock().map(|g| *g),
            Ok(Activity::Asked {
                phase: Phase::Raise,
                ..
            })
        );
        if !(phase == Phase::TPose && raising) {
            self.set(Activity::Asked {
                phase,
                since_us: host_us,
            });
        }
    }

    /// The person moves freely from host time `host_us` on.
    pub fn move_freely(&self, host_us: f64) {
        self.set(Activity::Free { since_us: host_us });
    }

    /// Sensor `sensor`'s `glob_from_sensor` at host time `host_us`: the
    /// session's frames around it, slerped, in its drifting heading
    /// ([`SimPerson::drifting`]).
    #[must_use]
    pub fn orientation(&self, sensor: usize, host_us: f64) -> Quat {
        let q = self.true_orientation(sensor, host_us);
        match self.drift.get(sensor) {
            #[allow(clippy::cast_possible_truncation)]
            Some(&(rate, offset)) => {
                let up = self.session.config.up_glob.normalize();
                Quat::from_axis_angle(up, (offset + rate * host_us * 1e-6) as f32) * q
            }
            None => q,
        }
    }

    /// Sensor `sensor`'s true `glob_from_sensor` at host time `host_us`, in
    /// the session's own world (no drift): the session's frames around
    /// it, slerped. With the session's truth
    /// ([`Session::truth`](crate::sim::Session::truth)), the true angles
    /// of what the boards send.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::live::sim::SimPerson;
    /// use mimu_calib::sim::{Session, SessionConfig};
    ///
    /// let person = SimPerson::reactive(Session::generate(&SessionConfig::default())).drifting(&[(1.0, 30.0)]);
    /// let (truth, reported) = (person.true_orientation(0, 0.0), person.orientation(0, 0.0));
    /// assert!((truth.angle_between(reported).to_degrees() - 30.0).abs() < 1e-3);
    /// ```
    #[must_use]
    pub fn true_orientation(&self, sensor: usize, host_us: f64) -> Quat {
        let (k0, k1, f) = self.between(host_us);
        let at = |k: usize| {
            self.session
                .frame(k)
                .get(sensor)
                .copied()
                .unwrap_or(Quat::IDENTITY)
        };
        let (q0, q1) = (at(k0), at(k1));
        let q1 = if q0.dot(q1) < 0.0 { -q1 } else { q1 };
        q0.slerp(q1, f).normalize()
    }

    /// Sensor `sensor`'s linear acceleration at host time `host_us`, m/s²
    /// in its own frame, gravity removed (the session's specific force
    /// less gravity along the up of the orientation it reports), as
    /// SlimeVR firmware sends it.
    #[must_use]
    pub fn linear_acceleration(&self, sensor: usize, host_us: f64) -> glam::Vec3 {
        let s = &self.session;
        let (k0, k1, f) = self.between(host_us);
        // the firmware takes gravity out along its own fusion's up: the
        // orientation it reports
        let linear = |k: usize| {
            let (Some(force), Some(q)) = (
                s.specific_force(k).get(sensor).copied(),
                s.frame(k).get(sensor).copied(),
            ) else {
                return glam::Vec3::ZERO;
            };
            force - q.inverse() * (crate::sim::GRAVITY_M_S2 * s.config.up_glob.normalize())
        };
        linear(k0).lerp(linear(k1), f)
    }

    /// What sensor `sensor`'s raw IMU reads at host time `host_us`, in its
    /// own frame, without noise or bias: the angular rate over the
    /// `period_us` before it (rad/s; integrated sample after sample, it
    /// gives the true orientations back), the specific force (m/s^2), and
    /// with `magnetometer` a field of 20 uT horizontal and 40 uT down
    /// (the world's north: its horizontal direction nearest x, or z).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::live::sim::SimPerson;
    /// use mimu_calib::sim::{Session, SessionConfig};
    ///
    /// let person = SimPerson::reactive(Session::generate(&SessionConfig::default()));
    /// let r = person.raw_reading(0, 0.0, 10_000.0, true);
    /// // standing still: gravity, the field's 44.7 uT, hardly any rate
    /// assert!((r.acc_m_s2.length() - 9.81).abs() < 0.5);
    /// assert!((r.mag_ut.map_or(0.0, |m| m.length()) - 44.72).abs() < 0.01);
    /// ```
    #[must_use]
    pub fn raw_reading(
        &self,
        sensor: usize,
        host_us: f64,
        period_us: f64,
        magnetometer: bool,
    ) -> RawReading {
        let s = &self.session;
        let q = self.true_orientation(sensor, host_us);
        let q0 = self.true_orientation(sensor, host_us - period_us);
        let d = q0.inverse() * q;
        let d = if d.w < 0.0 { -d } else { d };
        let (axis, angle) = d.to_axis_angle();
        #[allow(clippy::cast_possible_truncation)]
        let gyr_rad_s = axis * angle / (period_us * 1e-6) as f32;
        let (k0, k1, f) = self.between(host_us);
        let force = |k: usize| {
            s.specific_force(k)
                .get(sensor)
                .copied()
                .unwrap_or(glam::Vec3::ZERO)
        };
        let up = s.config.up_glob.normalize();
        let across = if up.x.abs() < 0.9 {
            glam::Vec3::X
        } else {
            glam::Vec3::Z
        };
        let north = (across - up * across.dot(up)).normalize();
        RawReading {
            acc_m_s2: force(k0).lerp(force(k1), f),
            gyr_rad_s: if gyr_rad_s.is_finite() {
                gyr_rad_s
            } else {
                glam::Vec3::ZERO
            },
            mag_ut: magnetometer.then(|| q.inverse() * (20.0 * north - 40.0 * up)),
        }
    }

    /// The session's frame the person is at, at host time `host_us` (the
    /// one at or before it: [`SimPerson::orientation`] is between it and
    /// the next), for a test or a page that shows the truth.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::Phase;
    /// use mimu_calib::live::sim::SimPerson;
    /// use mimu_calib::sim::{Session, SessionConfig};
    ///
    /// let person = SimPerson::reactive(Session::generate(&SessionConfig::default()));
    /// let npose = person.session().phases.npose.clone();
    /// assert!(npose.contains(&person.frame_index(0.0)));
    /// person.hear(Phase::Motion, 1e6);
    /// assert_eq!(person.frame_index(1.5e6), person.session().phases.movement.start + 50);
    /// ```
    #[must_use]
    pub fn frame_index(&self, host_us: f64) -> usize {
        self.between(host_us).0
    }

    /// Where the person is between the session's frames at host time
    /// `host_us`: the frame at or before it, the next, and how far
    /// between them (0 to 1). A person moves between a session's samples
    /// too: trackers that sample out of step with its grid see it in
    /// between, as real ones do.
    fn between(&self, host_us: f64) -> (usize, usize, f32) {
        let s = &self.session;
        let p = &s.phases;
        let rate = f64::from(s.config.rate_hz);
        // a hair over, so that a time on the session's grid is its sample
        let x = |since: f64| (host_us - since).max(0.0) * 1e-6 * rate + 1e-6;
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let whole = |x: f64| x as usize;
        let cycle = |r: &core::ops::Range<usize>, j: usize| r.start + j % r.len().max(1);
        let activity = self
            .activity
            .lock()
            .map_or(Activity::Free { since_us: 0.0 }, |g| *g);
        let at = |j: usize| match activity {
            Activity::Script { .. } => j.min(s.n_frames().saturating_sub(1)),
            Activity::Asked { phase, .. } => match phase {
                Phase::NPose => cycle(&p.npose, j),
                Phase::Raise if j < p.raise.len() => p.raise.start + j,
                Phase::Raise => cycle(&p.tpose, j - p.raise.len()),
                Phase::TPose => cycle(&p.tpose, j),
                Phase::Motion => cycle(&p.movement, j),
            },
            Activity::Free { .. } => cycle(&p.movement, j),
        };
        let since = match activity {
            Activity::Script { start_us } => start_us,
            Activity::Asked { since_us, .. } | Activity::Free { since_us } => since_us,
        };
        let x = x(since);
        let j = whole(x);
        #[allow(clippy::cast_possible_truncation, clippy::cast_precision_loss)]
        let f = (x - j as f64) as f32;
        (at(j), at(j + 1), f)
    }
}
