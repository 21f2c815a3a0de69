//! Heading through the joints: every sensor's heading error about the
//! world's up, relative to the reference sensor, estimated from the joints
//! and taken out of its readings, for 6-axis sensors (no common heading,
//! drifting 10 to 25 degrees a minute) and magnetometers pulled by steel.
//!
//! # What it does
//!
//! Two segments joined at a joint agree on one thing whatever their
//! sensors' headings: the joint centre's acceleration. Each sensor sees
//! it as its own specific force, turned into its world by its orientation,
//! plus the centre's motion about it (Seel, Raisch and Schauer, 2012):
//!
//! ```text
//! a_i = glob_from_sensor_i * f_i + d²/dt² (glob_from_sensor_i * r_i)
//! a_c = R(up, delta_c - delta_p) * a_p                              (H.1)
//! ```
//!
//! where `r_i` is the joint centre in sensor `i`'s frame and `delta_i` is
//! the sensor's heading error. Whenever the joint accelerates sideways or
//! forwards, the two horizontal vectors fix the relative heading
//! `delta_c - delta_p`; the centres `r_p`, `r_c` are estimated from the
//! same data by least squares. Over a window, with
//! `U_i = [glob_from_sensor_i * f_i | d²/dt² glob_from_sensor_i]` and
//! `x_i = [1, r_i]` (so that `a_i = U_i x_i`), the moments
//! `N_P = sum U_c^T P U_p` (horizontal part), `N_J = sum U_c^T [up]x U_p`,
//! `N_V` (vertical) and `G_i = sum U_i^T U_i` give both in closed form:
//!
//! ```text
//! delta = atan2(x_c^T N_J x_p, x_c^T N_P x_p)                        (H.2)
//! E     = x_c^T G_c x_c + x_p^T G_p x_p - 2 x_c^T N(delta) x_p        (H.3)
//!         N(delta) = N_V + cos(delta) N_P + sin(delta) N_J
//! ```
//!
//! `E` is quadratic in the centres for fixed headings: the fit alternates,
//! from the guess (each sensor halfway along its segment) and from the fit
//! of the vertical part alone (which no heading changes), and keeps the one
//! of smaller residual; offline, where the calibration came from the same
//! readings, the guesses' vertical parts come first (a mounting holds a
//! share of its sensor's heading, which turns a guess's horizontal part),
//! then the whole guesses carried into each sensor's own frame by the
//! shares that fit found ((H.5)). The smoothing applies one Gaussian to the specific
//! force and its second difference to the orientation, so that (H.1) holds
//! for the smoothed signals exactly as for the raw ones; where the
//! gyroscopes' rates `w` are given
//! ([`correct_frames_with_rates`], [`HeadingCorrector::correct_with_rates`]),
//! its central difference to `glob_from_sensor [w]x` instead
//! (`d/dt glob_from_sensor = glob_from_sensor [w]x`: one difference, not
//! two). The estimates of
//! one-second windows feed a Kalman filter of heading and drift rate per
//! joint (live), smoothed both ways in time offline; the headings add up
//! along the skeleton from the reference (pelvis), whose own heading is the
//! body's and is left alone. Any joint works, a hinge (knee, elbow) as a
//! ball (hip, shoulder, spine).
//!
//! **A constant offset is drift's first value.** A calibration made from
//! the same readings (a 6-axis tracker's own heading at the N-pose) took
//! each sensor's offset then into its mounting, as a turn about the
//! direction that was up in the sensor at the N-pose; the corrector takes
//! it out again ([`CalibratedAt`]), so that segments are right when they
//! tilt, not only in the N-pose:
//!
//! ```text
//! glob_from_sensor' = R(up, -delta_i(t)) * glob_from_sensor * R(u_i, delta_i(t_N))   (H.4)
//! ```
//!
//! with `u_i` the sensor's up at the N-pose; `glob_from_sensor'` goes to
//! [`Calibration::apply`] as before. That holds where the body's heading
//! came from the reference's world and every mounting holds its sensor's
//! world's difference to it. In general the body's frame was calibrated in
//! the world of the sensors [`Calibration::body_heading_from`] names (the
//! arms' for the N/T methods, the knees' for the functional one), and a
//! sensor whose mounting is its own ([`MountingHeading::Own`]) holds no
//! heading at all:
//!
//! ```text
//! delta_B = sum_k w_k delta_k(t_N)                  the body's world     (H.5)
//!           (each delta_k - delta_1 on the turn nearest the offset
//!           the calibration measured)
//! share_i = 0 (own mounting),  delta_i(t_N) - delta_B (the body's)
//! glob_from_sensor' = R(up, delta_B - delta_i(t)) * glob_from_sensor * R(u_i, share_i)
//! ```
//!
//! so that every segment comes out in the body's world at the N-pose,
//! whatever heading each sensor's world had and whatever method calibrated
//! it.
//!
//! [`MountingHeading::Own`]: crate::MountingHeading::Own
//!
//! # What it cannot see
//!
//! No motion, no information: standing still, or moving a joint only
//! about the vertical, says nothing of the heading; the estimate then
//! holds at its last value and rate, its uncertainty grows, and
//! [`Rating::Holding`] says so. A sensor with no sensor on the segment
//! next to it ([`Rating::NoJoint`]) is left as it is. The accelerometers
//! must be the sensors' own (specific force in the sensor's frame).
//!
//! Frames follow the crate's [conventions](crate#conventions).

use alloc::vec;
use alloc::vec::Vec;

use glam::{DVec3, Quat, Vec3};

use crate::body::skeleton::Rig;
use crate::calib::Calibration;
use crate::math::floor_f64;
use crate::math::rotation::check_quat;

mod error;
pub(crate) mod joint;
mod kernel;
mod live;
mod offline;
mod track;

pub use error::{HeadingError, HeadingInput};
use joint::{
    U, WindowEstimate, WindowStats, homogeneous, ridge_scale, solve_centres, solve_centres_vertical,
};
use kernel::{Kernel, Smoother};
pub use live::HeadingCorrector;
pub use offline::{CorrectedFrames, correct_frames, correct_frames_with_rates};
use track::Noise;

/// Which readings the calibration's mountings came from, and so what share
/// of a sensor's heading error they already hold.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum CalibratedAt {
    /// From these readings, at or just before their first frame (a live
    /// session calibrated at its start; a recording that starts with its
    /// N-pose): each sensor's heading error then is in its mounting.
    Start,
    /// From these readings, at this time in seconds (the middle of the
    /// N-pose window).
    Time(f64),
    /// From other readings whose sensors shared one heading (9-axis
    /// sensors in a clean field): the mountings hold no heading error.
    Elsewhere,
}

impl CalibratedAt {
    /// When `calibration`'s N-pose was, for a recording read from
    /// `source`: the middle of the window its metadata keep
    /// (`npose_start_s`, `npose_end_s`) if it was calibrated from the same
    /// source (its `source`), else [`CalibratedAt::Start`].
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Calibration, MetaValue, Quat, Role, Vec3, heading::CalibratedAt};
    ///
    /// let i = Quat::IDENTITY;
    /// let mut cal = Calibration::from_offsets(Vec3::Y, i, "pelvis", &[("pelvis", Role::Reference, i, i)])?;
    /// let meta = cal.metadata_mut();
    /// meta.insert("source".into(), MetaValue::Text("walk.csv".into()));
    /// meta.insert("npose_start_s".into(), MetaValue::Number(1.0));
    /// meta.insert("npose_end_s".into(), MetaValue::Number(2.0));
    /// assert_eq!(CalibratedAt::for_source(&cal, Some("walk.csv")), CalibratedAt::Time(1.5));
    /// assert_eq!(CalibratedAt::for_source(&cal, Some("run.csv")), CalibratedAt::Start);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn for_source(calibration: &Calibration, source: Option<&str>) -> Self {
        use crate::calib::MetaValue;
        let meta = calibration.metadata();
        let same =
            matches!((meta.get("source"), source), (Some(MetaValue::Text(s)), Some(t)) if s == t);
        match (same, meta.get("npose_start_s"), meta.get("npose_end_s")) {
            (true, Some(MetaValue::Number(a)), Some(MetaValue::Number(b))) => {
                Self::Time(0.5 * (a + b))
            }
            _ => Self::Start,
        }
    }
}

/// How the corrector weighs its evidence. Units are in the names.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct HeadingOptions {
    /// The length of the windows whose estimates feed the filter (default
    /// 1 s).
    pub window_s: f64,
    /// The smoothing kernel's sigma, in samples (default 6: 60 ms at
    /// 100 Hz, 120 ms at 50 Hz), from 1 to 20: more filters the noise of a
    /// second derivative better and the motion's own detail worse.
    pub smoothing_samples: f64,
    /// How fast a relative heading may wander besides its drift rate
    /// (default 0.3 deg per square-root second).
    pub heading_walk_deg_sqrt_s: f64,
    /// How fast the drift rate may change (default 0.02 deg/s per
    /// square-root second).
    pub rate_walk_deg_s_sqrt_s: f64,
    /// The least RMS horizontal acceleration of a joint centre over a
    /// window for the window to count (default 0.3 m/s²).
    pub min_excitation_m_s2: f64,
    /// The least uncertainty of one window's estimate (default 0.2 deg):
    /// what soft tissue and timing leave however strong the motion.
    pub min_window_sigma_deg: f64,
    /// Which readings the calibration came from (default
    /// [`CalibratedAt::Start`]).
    pub calibrated_at: CalibratedAt,
    /// Live: how many past windows the joint centres are fitted to
    /// (default 60).
    pub centre_windows: usize,
    /// The fastest turn of a sensor between two samples that counts as
    /// motion (default 1500 deg/s: a shank swings at up to 500 in walking,
    /// 1000 in running; raise it for throwing, whose upper arm turns
    /// faster still, up to the gyroscope's range, commonly 2000): where an
    /// orientation turns faster (a reset, a glitch, a recording cut and
    /// joined), its joints' windows say nothing and are left out.
    pub max_angular_rate_deg_s: f64,
}

impl Default for HeadingOptions {
    fn default() -> Self {
        Self {
            window_s: 1.0,
            smoothing_samples: 6.0,
            heading_walk_deg_sqrt_s: 0.3,
            rate_walk_deg_s_sqrt_s: 0.02,
            min_excitation_m_s2: 0.3,
            min_window_sigma_deg: 0.2,
            calibrated_at: CalibratedAt::Start,
            centre_windows: 60,
            max_angular_rate_deg_s: 1500.0,
        }
    }
}

impl HeadingOptions {
    fn check(&self) -> Result<(), HeadingError> {
        let positive = |x: f64| x.is_finite() && x > 0.0;
        let bad = |name: &str, must: &str| {
            Err(HeadingError::BadOption {
                name: name.into(),
                must: must.into(),
            })
        };
        if !positive(self.window_s) {
            return bad("window_s", "positive and finite");
        }
        if !(self.smoothing_samples.is_finite() && (1.0..=20.0).contains(&self.smoothing_samples)) {
            return bad("smoothing_samples", "from 1 to 20");
        }
        for (name, x) in [
            ("heading_walk_deg_sqrt_s", self.heading_walk_deg_sqrt_s),
            ("rate_walk_deg_s_sqrt_s", self.rate_walk_deg_s_sqrt_s),
            ("min_excitation_m_s2", self.min_excitation_m_s2),
            ("min_window_sigma_deg", self.min_window_sigma_deg),
        ] {
            if !(x.is_finite() && x >= 0.0) {
                return bad(name, "finite and not negative");
            }
        }
        if !positive(self.max_angular_rate_deg_s) {
            return bad("max_angular_rate_deg_s", "positive and finite");
        }
        if self.centre_windows < 2 {
            return bad("centre_windows", "at least 2");
        }
        if let CalibratedAt::Time(t) = self.calibrated_at
            && !t.is_finite()
        {
            return bad("calibrated_at", "a finite time");
        }
        Ok(())
    }

    fn noise(&self) -> Noise {
        let h = self.heading_walk_deg_sqrt_s.to_radians();
        let r = self.rate_walk_deg_s_sqrt_s.to_radians();
        Noise {
            heading: h * h,
            rate: r * r,
            rate_prior: 1.0_f64.to_radians(),
        }
    }
}

/// How well the recent motion has shown a sensor's heading.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Rating {
    /// The reference sensor: its heading is the body's, left alone.
    Reference,
    /// No sensor on the segment next to it: left alone.
    NoJoint,
    /// No motion yet has shown its heading: left alone.
    Unknown,
    /// Shown before, not in the last five seconds: the estimate holds at
    /// its value and rate, and its uncertainty grows.
    Holding,
    /// Shown in the last five seconds.
    Tracking,
    /// Shown, but not yet by enough windows to settle the calibration's
    /// share ([`HeadingCorrector`] after a calibration, the first half
    /// minute of motion): the estimate may still move by several degrees,
    /// and its uncertainty says so ([`SETTLING_DEG`]).
    Settling,
}

impl Rating {
    /// A short name: `reference`, `no joint`, `unknown`, `holding`,
    /// `tracking`, `settling`.
    ///
    /// # Example
    ///
    /// ```
    /// assert_eq!(mimu_calib::heading::Rating::Holding.name(), "holding");
    /// ```
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Reference => "reference",
            Self::NoJoint => "no joint",
            Self::Unknown => "unknown",
            Self::Holding => "holding",
            Self::Tracking => "tracking",
            Self::Settling => "settling",
        }
    }
}

/// One sensor's heading estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SensorHeading {
    /// The heading error taken out, degrees about the world's up,
    /// relative to the reference sensor (`delta_i` of (H.4)).
    pub delta_deg: f32,
    /// Its uncertainty, one sigma, degrees (infinite while unknown).
    pub uncertainty_deg: f32,
    /// The share the mounting held, degrees (`share_i` of (H.5):
    /// `delta_i(t_N)` of (H.4) where the body's heading is the
    /// reference's and the mounting the body's, 0 for an own mounting).
    pub mounting_deg: f32,
    /// The heading at the calibration, degrees (`delta_i(t_N)`; 0 for a
    /// calibration from other readings): `delta_deg` minus this is how
    /// far the sensor's heading moved since.
    pub calibration_deg: f32,
    /// The RMS horizontal acceleration of its joint's centre over the last
    /// window, m/s².
    pub excitation_m_s2: f32,
    /// How well the motion has shown it.
    pub rating: Rating,
}

impl SensorHeading {
    const LEFT_ALONE: Self = Self {
        delta_deg: 0.0,
        uncertainty_deg: f32::INFINITY,
        mounting_deg: 0.0,
        calibration_deg: 0.0,
        excitation_m_s2: 0.0,
        rating: Rating::Unknown,
    };
}

/// One joint between two sensed segments.
#[derive(Debug, Clone, PartialEq)]
struct JointSpec {
    parent: usize,
    child: usize,
    /// First guesses of the centre in the parent's and child's sensor
    /// frames, metres (each sensor halfway along its segment).
    prior: (DVec3, DVec3),
}

/// The skeleton's joints between sensors, and the order to add headings.
#[derive(Debug, Clone, PartialEq)]
struct Plan {
    n_sensors: usize,
    reference: usize,
    up: Vec3,
    joints: Vec<JointSpec>,
    /// Per sensor: the joint that ties it to the sensor nearer the
    /// reference, with the sign of its heading along that way.
    via: Vec<Option<(usize, f64, usize)>>,
    /// Sensors, the reference first, each after the one it is tied to.
    order: Vec<usize>,
    /// Per sensor: the direction that was up in its frame at the N-pose.
    up_in_sensor: Vec<Vec3>,
    /// Per sensor: whether its mounting is its own (holds no world's
    /// heading, [`MountingHeading::Own`](crate::MountingHeading::Own)).
    own_mounting: Vec<bool>,
    /// Whether the calibration found its sensors each in a heading of its
    /// own ([`SensorHeadings::Own`](crate::SensorHeadings::Own)): then a
    /// mounting not its own holds an unknown share.
    own_headings: bool,
    /// The sensors whose worlds the body's heading came from, their
    /// weights and their worlds' offsets from the first's, radians
    /// ([`Calibration::body_heading_from`]).
    body_from: Vec<(usize, f64, f64)>,
}

impl Plan {
    fn new(calibration: &Calibration, rig: &Rig) -> Result<Self, HeadingError> {
        let n = calibration.sensors().len();
        let segments = rig.skeleton().segments();
        for g in 0..segments.len() {
            if let Some(s) = rig.sensor_on(g)
                && s.index() >= n
            {
                return Err(HeadingError::RigMismatch {
                    sensor: s.index(),
                    n_sensors: n,
                });
            }
        }
        let body_from_sensor: Vec<Quat> = calibration
            .sensors()
            .iter()
            .map(|s| s.body_from_sensor)
            .collect();
        let mut joints = Vec::new();
        for (g, seg) in segments.iter().enumerate() {
            let (Some(p), Some(child)) = (seg.parent, rig.sensor_on(g)) else {
                continue;
            };
            let Some(parent) = rig.sensor_on(p) else {
                continue;
            };
            let ps = &segments[p];
            let v_c = -0.5 * seg.length_m * seg.direction;
            let v_p = seg.origin_m - 0.5 * ps.length_m * ps.direction;
            let (parent, child) = (parent.index(), child.index());
            joints.push(JointSpec {
                parent,
                child,
                prior: (
                    (body_from_sensor[parent].conjugate() * v_p).as_dvec3(),
                    (body_from_sensor[child].conjugate() * v_c).as_dvec3(),
                ),
            });
        }
        let reference = calibration.reference().index();
        let mut via = vec![None; n];
        let mut order = vec![reference];
        let mut reached = vec![false; n];
        reached[reference] = true;
        let mut next = 0;
        while next < order.len() {
            let s = order[next];
            next += 1;
            for (j, spec) in joints.iter().enumerate() {
                let (other, sign) = if spec.parent == s {
                    (spec.child, 1.0)
                } else if spec.child == s {
                    (spec.parent, -1.0)
                } else {
                    continue;
                };
                if !reached[other] {
                    reached[other] = true;
                    via[other] = Some((j, sign, s));
                    order.push(other);
                }
            }
        }
        let up_in_sensor = body_from_sensor
            .iter()
            .map(|b| (b.conjugate() * Vec3::Y).normalize())
            .collect();
        Ok(Self {
            n_sensors: n,
            reference,
            up: calibration.up_glob(),
            joints,
            via,
            order,
            up_in_sensor,
            own_headings: calibration.sensor_headings() == crate::calib::SensorHeadings::Own,
            own_mounting: calibration
                .sensors()
                .iter()
                .map(|s| s.heading == crate::calib::MountingHeading::Own)
                .collect(),
            body_from: calibration
                .body_heading_from()
                .iter()
                .map(|h| {
                    (
                        h.sensor.index(),
                        f64::from(h.weight),
                        f64::from(h.offset_deg).to_radians(),
                    )
                })
                .collect(),
        })
    }

    /// Every joint's first guesses of its centre in its two sensors'
    /// frames, as the calibration's mountings put them.
    fn priors(&self) -> Vec<(DVec3, DVec3)> {
        self.joints.iter().map(|j| j.prior).collect()
    }

    /// Every joint's guesses, each side `v` of sensor `s` taken by `side`.
    fn priors_by(&self, side: impl Fn(usize, DVec3) -> DVec3) -> Vec<(DVec3, DVec3)> {
        self.joints
            .iter()
            .map(|j| (side(j.parent, j.prior.0), side(j.child, j.prior.1)))
            .collect()
    }

    /// `v`'s part along sensor `s`'s up at the N-pose: what no share of a
    /// heading in its mounting changes.
    fn vertical_part(&self, s: usize, v: DVec3) -> DVec3 {
        let u = self.up_in_sensor[s].as_dvec3();
        u * u.dot(v)
    }

    /// The guesses' vertical parts (along each sensor's up at the N-pose):
    /// what no share of a heading in a mounting changes.
    fn vertical_priors(&self) -> Vec<(DVec3, DVec3)> {
        self.priors_by(|s, v| self.vertical_part(s, v))
    }

    /// The guesses a live corrector starts from: each side's whole guess
    /// where its mounting holds no unknown share of a heading (its own,
    /// or the sensors share one), else its vertical part alone (which no
    /// share changes): a guess turned by an unknown share pulls the first
    /// windows' headings by tens of degrees.
    fn trusted_priors(&self) -> Vec<(DVec3, DVec3)> {
        self.priors_by(|s, v| {
            if self.own_mounting[s] || !self.own_headings {
                v
            } else {
                self.vertical_part(s, v)
            }
        })
    }

    /// The guesses carried into each sensor's own frame: turned about its
    /// up at the N-pose by its mounting's share `shares[s]` (radians).
    fn priors_turned(&self, shares: &[f64]) -> Vec<(DVec3, DVec3)> {
        self.priors_by(|s, v| {
            let u = self.up_in_sensor[s].as_dvec3();
            glam::DQuat::from_axis_angle(u, shares[s]) * v
        })
    }

    /// (H.5): the heading of the world the body's frame was calibrated in,
    /// relative to the reference's, from each sensor's heading at the
    /// calibration `at_n(s)`: the weighted mean over the sensors it came
    /// from (0 where it came from the reference alone).
    fn body_heading(&self, at_n: impl Fn(usize) -> f64) -> f64 {
        use core::f64::consts::TAU;
        let Some(&(first, ..)) = self.body_from.first() else {
            return 0.0;
        };
        let d0 = at_n(first);
        // each source's difference to the first on the turn the
        // calibration measured it on
        self.body_from
            .iter()
            .map(|&(s, w, offset)| {
                let d = at_n(s) - d0;
                w * (d0 + d - TAU * floor_f64((d - offset) / TAU + 0.5))
            })
            .sum()
    }

    /// (H.5): the share of sensor `s`'s heading that its mounting holds,
    /// from its heading at the calibration `at_n` and the body's
    /// `body_n`: none for its own mounting, else the difference of its
    /// world to the body's then.
    fn mounting_share(&self, s: usize, at_n: f64, body_n: f64) -> f64 {
        if self.own_mounting[s] {
            0.0
        } else {
            at_n - body_n
        }
    }

    /// Every sensor's heading error from the joints' relative headings:
    /// `(delta, variance)` in radians, by `joint(j)`; `None` where a joint
    /// on the way is unknown.
    fn chain(&self, joint: impl Fn(usize) -> Option<(f64, f64)>, out: &mut [Option<(f64, f64)>]) {
        for o in out.iter_mut() {
            *o = None;
        }
        out[self.reference] = Some((0.0, 0.0));
        for &s in &self.order[1..] {
            if let Some((j, sign, from)) = self.via[s] {
                out[s] = match (out[from], joint(j)) {
                    (Some((d0, v0)), Some((d, v))) => Some((d0 + sign * d, v0 + v)),
                    _ => None,
                };
            }
        }
    }

    /// (H.4): the reading with heading error `delta` (relative to the
    /// body's world at the calibration) and mounting share `mounting`
    /// (radians) taken out.
    fn corrected(&self, sensor: usize, q: Quat, delta: f64, mounting: f64) -> Quat {
        // nothing to take out (the reference): the reading as it came
        #[allow(clippy::float_cmp)]
        if delta == 0.0 && mounting == 0.0 {
            return q;
        }
        #[allow(clippy::cast_possible_truncation)]
        let (delta, mounting) = (delta as f32, mounting as f32);
        (Quat::from_axis_angle(self.up, -delta)
            * q
            * Quat::from_axis_angle(self.up_in_sensor[sensor], mounting))
        .normalize()
    }

    /// Frame `k`'s time and readings: finite, one unit quaternion per
    /// sensor.
    fn check_readings(&self, k: usize, t_s: f64, frame: &[Quat]) -> Result<(), HeadingError> {
        if frame.len() != self.n_sensors {
            return Err(HeadingError::WrongLength {
                what: HeadingInput::Frame,
                expected: self.n_sensors,
                got: frame.len(),
            });
        }
        if !t_s.is_finite() {
            return Err(HeadingError::NotFinite {
                frame: k,
                what: HeadingInput::Time,
            });
        }
        for (sensor, q) in frame.iter().enumerate() {
            check_quat(*q).map_err(|fault| HeadingError::BadSample {
                frame: k,
                sensor,
                fault,
            })?;
        }
        Ok(())
    }

    /// Frame `k`'s gyroscope rates: one finite vector per sensor.
    fn check_rates(&self, k: usize, gyr: &[Vec3]) -> Result<(), HeadingError> {
        self.check_vectors(k, gyr, HeadingInput::Rates)
    }

    fn check_frame(
        &self,
        k: usize,
        t_s: f64,
        frame: &[Quat],
        acc: &[Vec3],
    ) -> Result<(), HeadingError> {
        self.check_readings(k, t_s, frame)?;
        self.check_vectors(k, acc, HeadingInput::Accelerations)
    }

    /// Frame `k`'s vectors of input `what`: one finite vector per sensor.
    fn check_vectors(&self, k: usize, v: &[Vec3], what: HeadingInput) -> Result<(), HeadingError> {
        if v.len() != self.n_sensors {
            return Err(HeadingError::WrongLength {
                what,
                expected: self.n_sensors,
                got: v.len(),
            });
        }
        if !v.iter().all(|a| a.is_finite()) {
            return Err(HeadingError::NotFinite { frame: k, what });
        }
        Ok(())
    }
}

/// The window clock and the joints' moments of the window under way.
#[derive(Debug, Clone, PartialEq)]
struct Windows {
    smoother: Smoother,
    u: Vec<U>,
    /// The windows' length, seconds.
    window_s: f64,

    open: Vec<WindowStats>,
    start_s: Option<f64>,
}

impl Windows {
    fn new(plan: &Plan, options: &HeadingOptions) -> Self {
        Self {
            smoother: Smoother::new(
                Kernel::new(options.smoothing_samples),
                plan.n_sensors,
                options.max_angular_rate_deg_s.to_radians(),
            ),
            u: vec![[DVec3::ZERO; 4]; plan.n_sensors],
            window_s: options.window_s,
            open: vec![WindowStats::default(); plan.joints.len()],
            start_s: None,
        }
    }

    /// Takes a frame; returns whether the window before it closed (its
    /// moments are then in `closed`, and the new one is open).
    fn push(
        &mut self,
        plan: &Plan,
        t_s: f64,
        frame: &[Quat],
        acc: &[Vec3],
        gyr: Option<&[Vec3]>,
        closed: &mut [WindowStats],
    ) -> bool {
        self.smoother.push(t_s, frame, acc, gyr);
        let window_s = self.window_s;
        let Some(tc) = self.smoother.centre(&mut self.u) else {
            return false;
        };
        // windows on a grid of absolute time, so that a recording read
        // backwards (from a whole number of windows) has the same ones
        let grid = floor_f64(tc / window_s) * window_s;
        let mut was_closed = false;
        match self.start_s {
            Some(start) if tc >= start + window_s => {
                closed.copy_from_slice(&self.open);
                for w in &mut self.open {
                    *w = WindowStats::default();
                }
                self.start_s = Some(grid);
                was_closed = true;
            }
            Some(_) => {}
            None => self.start_s = Some(grid),
        }
        let up = plan.up.as_dvec3();
        for (w, spec) in self.open.iter_mut().zip(&plan.joints) {
            w.add(tc, &self.u[spec.parent], &self.u[spec.child], up);
            w.jumped |= self.smoother.jumped(spec.parent) || self.smoother.jumped(spec.child);
        }
        was_closed
    }

    /// The moments of the window under way, if any samples.
    fn flush(&self, closed: &mut [WindowStats]) -> bool {
        closed.copy_from_slice(&self.open);
        self.open.iter().any(|w| w.n > 0)
    }
}

/// One window's estimate for a joint at its centres, whatever its
/// excitation; `None` for an empty window or one in which a sensor's
/// orientation jumped.
fn raw_estimate(
    w: &WindowStats,
    centres: (DVec3, DVec3),
    correlated: f64,
) -> Option<WindowEstimate> {
    if w.jumped {
        return None;
    }
    w.estimate(&homogeneous(centres.0), &homogeneous(centres.1), correlated)
}

/// `e` with the floor on its variance, if the window excited the joint.
fn informative(e: WindowEstimate, options: &HeadingOptions) -> Option<WindowEstimate> {
    let floor = options.min_window_sigma_deg.to_radians();
    (e.excitation_m_s2 >= options.min_excitation_m_s2).then_some(WindowEstimate {
        var_rad2: e.var_rad2.max(floor * floor),
        ..e
    })
}

/// One window's estimate for a joint at its centres, with the floor on its
/// variance; `None` if the window did not excite the joint.
fn window_estimate(
    w: &WindowStats,
    centres: (DVec3, DVec3),
    correlated: f64,
    options: &HeadingOptions,
) -> Option<WindowEstimate> {
    raw_estimate(w, centres, correlated).and_then(|e| informative(e, options))
}

/// The joint centres fitted to `windows` by turns (each window's heading
/// at the centres, then the centres at those headings), from `centres` and
/// from the vertical fit, keeping the fit of the smaller residual: the
/// turns alone can settle in a valley where a wrong heading and wrong
/// centres fit together. At most `rounds` turns from each start, fewer
/// where the centres stop moving.
///
/// In such a valley a turn's step is short and points along it (a 30 s
/// walk's hip took 100 plain turns to come within 0.1 deg), so each turn's
/// step is stretched (2, 4, ... [`MAX_STRETCH`] times) while that lowers
/// the sum the turns lower: (H.3) at each window's best heading, and the
/// ridge towards `prior`.
fn refit_centres<'a>(
    windows: impl Iterator<Item = &'a WindowStats> + Clone,
    centres: (DVec3, DVec3),
    prior: (DVec3, DVec3),
    correlated: f64,
    options: &HeadingOptions,
    rounds: usize,
) -> (DVec3, DVec3) {
    // a window in which an orientation jumped fits no centre
    let windows = windows.filter(|w| !w.jumped);
    let residual = |c: (DVec3, DVec3)| -> f64 {
        let (x_p, x_c) = (homogeneous(c.0), homogeneous(c.1));
        windows.clone().map(|w| w.residual(&x_p, &x_c)).sum()
    };
    let lambda = GUESSED * ridge_scale(windows.clone().map(WindowStats::free_diagonal).sum());
    let objective = |c: (DVec3, DVec3)| -> f64 {
        residual(c) + lambda * ((c.0 - prior.0).length_squared() + (c.1 - prior.1).length_squared())
    };
    let turns = |mut c: (DVec3, DVec3)| {
        for _ in 0..rounds {
            let used = windows.clone().filter_map(|w| {
                window_estimate(w, c, correlated, options).map(|e| (w, e.delta_rad))
            });
            let Some(next) = solve_centres(used, prior, (GUESSED, GUESSED)) else {
                break;
            };
            let step = (next.0 - c.0, next.1 - c.1);
            let (mut best, mut least) = (next, objective(next));
            let mut k = 2.0;
            while k <= MAX_STRETCH {
                let stretched = (c.0 + k * step.0, c.1 + k * step.1);
                let e = objective(stretched);
                if e >= least || !e.is_finite() {
                    break;
                }
                (best, least) = (stretched, e);
                k *= 2.0;
            }
            let moved = (best.0 - c.0).length().max((best.1 - c.1).length());
            c = best;
            if moved < SETTLED_M {
                break;
            }
        }
        c
    };
    let from_given = turns(centres);
    let Some(vertical) = solve_centres_vertical(windows.clone(), prior, (GUESSED, GUESSED)) else {
        return from_given;
    };
    let from_vertical = turns(vertical);
    if residual(from_vertical) < residual(from_given) {
        from_vertical
    } else {
        from_given
    }
}

/// The most a turn's step is stretched along a valley ([`refit_centres`]).
const MAX_STRETCH: f64 = 64.0;

/// A turn that moves the centres less than this (metres) ends the fit
/// ([`refit_centres`]): a tenth of a millimetre.
const SETTLED_M: f64 = 1e-4;

/// The model error a live estimate adds to its uncertainty after a
/// calibration (in quadrature), degrees,
/// after one informative window: it falls with the square root of their
/// number, to this over the root of 30 (2.9 deg) once settled; the
/// Kalman variance alone shows the noise, not the model's own error (the
/// joint centres, a trunk that is no ball joint). Measured on simulated
/// 6-axis walks calibrated on 3 s of motion (6 sessions): the worst
/// errors were 6-9 deg after 2-4 windows and 6 deg after 10-30 (one
/// session's trunk biased by 4-6 deg, offline too), 0.1-2 deg in the
/// others.
pub const SETTLING_DEG: f32 = 16.0;

/// A settling estimate's least uncertainty after `informed` informative
/// windows, degrees ([`SETTLING_DEG`]).
fn settling_floor_deg(informed: u32) -> f32 {
    #[allow(clippy::cast_precision_loss)]
    let n = informed.max(1) as f32;
    SETTLING_DEG / crate::math::sqrt(n)
}

/// How many informative windows settle a joint's share of the mounting
/// (live): enough for its centres, few enough that the windows since the
/// calibration are all still kept.
const SETTLE_WINDOWS: u32 = 30;

/// The prior's weight on a joint centre guessed (each sensor halfway along
/// its segment, on its axis), relative to the fit's mean diagonal: it
/// decides only what the motion leaves unseen.
const GUESSED: f64 = 1e-3;
