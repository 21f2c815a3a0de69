//! A seeded, deterministic simulator of calibration sessions with known
//! truth (feature `sim`).
//!
//! A session is a person wearing one sensor on each of the paper's ten
//! segments ([`SEGMENT_NAMES`]), standing in N-pose, raising both arms
//! sideways to a T-pose, holding it, then lowering the arms and walking on
//! the spot. The simulator returns every sensor's reading,
//! `glob_from_sensor`, at every sample, which samples belong to which
//! [`Phases`], and the [`Truth`]: the body's heading, every sensor's
//! mounting `seg_from_sensor`, and every segment's `glob_from_seg` at every
//! sample.
//!
//! Frames follow the crate's [conventions](crate#conventions). How the body
//! moves, in the body frame at N-pose (x forward, y up, z right):
//!
//! - **Raise.** The right arm turns by `arm_elevation_deg` about
//!   `R_y(+swing_r) R_z(tilt) (-x)`, the left about `R_y(-swing_l) R_z(tilt) (+x)`,
//!   where `tilt` is [`SessionConfig::raise_tilt_deg`] (the raise plane
//!   tilted about the body's z axis: it only adds a vertical part to the
//!   axis) and `swing` is [`SessionConfig::right_arm_swing_deg`] and
//!   [`SessionConfig::left_arm_swing_deg`] (each arm raised that far in
//!   front of the frontal plane). Meanwhile the whole body turns about up by
//!   [`SessionConfig::trunk_turn_deg`]. Both follow a smooth step in time,
//!   so the raise is a rotation about one fixed axis per arm.
//! - **T-pose.** The pose at the end of the raise, held still.
//! - **Movement.** The arms come down over the first second, then the
//!   person walks on the spot: hips, knees, elbows, shoulders and trunk
//!   swing with amplitudes and phases drawn from the seed.
//!
//! The forearms move with the upper arms (elbows straight) until the
//! movement, the shanks with the thighs.
//!
//! Each reading is `glob_from_seg * seg_from_sensor * noise`, where
//! `noise` is a random rotation whose angle has an RMS of
//! [`SessionConfig::noise_deg`], independent from sample to sample, and its
//! sign is random when [`SessionConfig::random_signs`] is on.
//!
//! # Example
//!
//! ```
//! use mimu_calib::rotation::angle_between_rad;
//! use mimu_calib::sim::{Session, SessionConfig, PELVIS};
//!
//! let session = Session::generate(&SessionConfig { seed: 7, ..SessionConfig::default() });
//! assert_eq!(session.n_sensors, 10);
//! let k = session.phases.npose.start;
//! // Noiseless by default: the reading is exactly truth times mounting.
//! let t = &session.truth;
//! let expected = t.glob_from_seg(k)[PELVIS] * t.seg_from_sensor[PELVIS];
//! assert!(angle_between_rad(session.frame(k)[PELVIS], expected) < 1e-5);
//! ```

use alloc::vec::Vec;
use core::f32::consts::{PI, TAU};
use core::ops::Range;

use glam::{Quat, Vec3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use crate::calib::CalibError;
use crate::calib::phase::{Phase, Side};
use crate::calib::{CalibrationOptions, Calibrator, Role};
use crate::math::rotation::canonical;

mod drift;
mod motion;

pub use drift::{DriftedReadings, HeadingDrift};

/// The gravity the simulated accelerometers feel, m/s².
pub(crate) const GRAVITY_M_S2: f32 = 9.81;

/// The number of segments (and sensors) of the paper's ten-link model.
pub const N_SEGMENTS: usize = 10;

/// Index of the pelvis (lumbar) segment and sensor: the reference sensor.
pub const PELVIS: usize = 0;
/// Index of the thorax (shoulder girdle).
pub const THORAX: usize = 1;
/// Index of the right upper arm.
pub const R_UPPER_ARM: usize = 2;
/// Index of the right forearm.
pub const R_FOREARM: usize = 3;
/// Index of the left upper arm.
pub const L_UPPER_ARM: usize = 4;
/// Index of the left forearm.
pub const L_FOREARM: usize = 5;
/// Index of the right thigh.
pub const R_THIGH: usize = 6;
/// Index of the right shank.
pub const R_SHANK: usize = 7;
/// Index of the left thigh.
pub const L_THIGH: usize = 8;
/// Index of the left shank.
pub const L_SHANK: usize = 9;

/// The names of the ten segments, by index.
pub const SEGMENT_NAMES: [&str; N_SEGMENTS] = crate::body::skeleton::TEN_LINK;

/// How the sensors are mounted on their segments.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Mounting {
    /// A rotation drawn uniformly from all rotations, per sensor.
    Random,
    /// Every sensor aligned with its segment.
    Aligned,
    /// The same given rotation, `seg_from_sensor`, for every sensor.
    Fixed(Quat),
}

/// Everything that shapes a simulated session. Units are in the names.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SessionConfig {
    /// Seed of the random generator (ChaCha8): the same config gives the
    /// same session, on every platform.
    pub seed: u64,
    /// The world's up, unit (default `Vec3::Y`; `Vec3::Z` for a BNO055 or
    /// Xsens world).
    pub up_glob: Vec3,
    /// The body's heading at N-pose in degrees, about `up_glob` from the
    /// reference direction (see [`Truth::glob_from_body_n`]); `None` (the
    /// default) draws it uniformly.
    pub heading_deg: Option<f32>,
    /// How the sensors sit on their segments (default [`Mounting::Random`]).
    pub mounting: Mounting,
    /// Every segment's `seg_from_body(N)`, the body frame seen from the
    /// segment at N-pose (default identity, as in the paper's model).
    pub seg_from_body_n: [Quat; N_SEGMENTS],
    /// Sample rate in Hz (default 100, the BNO055's fusion rate).
    pub rate_hz: f32,
    /// Length of the N-pose still window in seconds (default 2).
    pub npose_s: f32,
    /// Length of the N-to-T raise in seconds (default 1.5).
    pub raise_s: f32,
    /// Length of the T-pose still window in seconds (default 2).
    pub tpose_s: f32,
    /// Length of the movement after the T-pose in seconds (default 3).
    pub movement_s: f32,
    /// RMS angle of the per-sample orientation noise in degrees (default 0).
    pub noise_deg: f32,
    /// How far the arms are raised in T-pose, in degrees (default 90).
    pub arm_elevation_deg: f32,
    /// Tilt of both arms' raise plane about the body's z axis, in degrees
    /// (default 0; positive tilts the axis up).
    pub raise_tilt_deg: f32,
    /// How far in front of the frontal plane the right arm is raised, in
    /// degrees (default 0).
    pub right_arm_swing_deg: f32,
    /// How far in front of the frontal plane the left arm is raised, in
    /// degrees (default 0).
    pub left_arm_swing_deg: f32,
    /// How far the whole body turns about up (to the left for positive
    /// values) while the arms are raised, in degrees (default 0).
    pub trunk_turn_deg: f32,
    /// Whether every reading's quaternion sign is drawn at random (default
    /// on): `q` and `-q` are the same reading.
    pub random_signs: bool,
    /// How far the whole body turns about up while it moves after the
    /// T-pose, degrees (default 0): its heading swings by this much, as
    /// `sin(2 pi t / 20 s)`, so that a long movement walks with turns.
    #[cfg_attr(feature = "serde", serde(default))]
    pub walk_turn_deg: f32,
    /// The knees' ab/adduction with the gait, degrees (default 0: pure
    /// hinges): a few degrees make them near-hinges, as real knees are.
    #[cfg_attr(feature = "serde", serde(default))]
    pub knee_adduction_deg: f32,
    /// The hips' ab/adduction with the gait, degrees (default 0).
    #[cfg_attr(feature = "serde", serde(default))]
    pub hip_adduction_deg: f32,
    /// The hips' internal/external rotation with the gait, degrees
    /// (default 0).
    #[cfg_attr(feature = "serde", serde(default))]
    pub hip_rotation_deg: f32,
    /// The knees' laxity with the gait, degrees (default 0): ab/adduction
    /// and internal/external rotation of this amplitude, at twice the gait's
    /// frequency, in step with neither the flexion nor the hip, so that no
    /// fixed axis describes the
    /// motion (unlike `knee_adduction_deg`, in step with the flexion, which
    /// turns about a fixed axis tilted from the segments'): the imperfect
    /// hinge of a real knee.
    #[cfg_attr(feature = "serde", serde(default))]
    pub knee_laxity_deg: f32,
    /// How far each leg turns outwards about the vertical at the hip from
    /// the N-pose on, degrees (default 0): toes out, an N-pose that is not
    /// perfect. The segments' truth has it; a method that takes the legs'
    /// heading from the body's is off by it.
    #[cfg_attr(feature = "serde", serde(default))]
    pub toe_out_deg: f32,
    /// The forearms' pronation and supination with the gait, degrees
    /// (default 0): a turn about the forearm's long axis, out of step with
    /// the elbow's flexion, so that a forearm sensor is not on a hinge.
    #[cfg_attr(feature = "serde", serde(default))]
    pub forearm_pronation_deg: f32,
}

impl Default for SessionConfig {
    fn default() -> Self {
        Self {
            seed: 0,
            up_glob: Vec3::Y,
            heading_deg: None,
            mounting: Mounting::Random,
            seg_from_body_n: [Quat::IDENTITY; N_SEGMENTS],
            rate_hz: 100.0,
            npose_s: 2.0,
            raise_s: 1.5,
            tpose_s: 2.0,
            movement_s: 3.0,
            noise_deg: 0.0,
            arm_elevation_deg: 90.0,
            raise_tilt_deg: 0.0,
            right_arm_swing_deg: 0.0,
            left_arm_swing_deg: 0.0,
            trunk_turn_deg: 0.0,
            random_signs: true,
            walk_turn_deg: 0.0,
            knee_adduction_deg: 0.0,
            hip_adduction_deg: 0.0,
            hip_rotation_deg: 0.0,
            knee_laxity_deg: 0.0,
            toe_out_deg: 0.0,
            forearm_pronation_deg: 0.0,
        }
    }
}

impl SessionConfig {
    /// A session with the faults a real person brings, drawn from `seed`:
    ///
    /// | parameter | distribution |
    /// |---|---|
    /// | `noise_deg` | 0.5 |
    /// | `right_arm_swing_deg`, `left_arm_swing_deg` | uniform 0 to 10, each |
    /// | `raise_tilt_deg` | uniform -15 to 15 |
    /// | `trunk_turn_deg` | uniform -10 to 10 |
    /// | `arm_elevation_deg` | uniform 80 to 95 |
    /// | `up_glob` | `Vec3::Y` for even seeds, `Vec3::Z` for odd |
    ///
    /// and the defaults otherwise (random heading and mountings). The same
    /// seed gives the same config; the session drawn from it uses `seed`
    /// too, through a separate stream.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::sim::{Session, SessionConfig};
    ///
    /// let config = SessionConfig::realistic(42);
    /// assert!((0.0..=10.0).contains(&config.right_arm_swing_deg));
    /// assert_eq!(config, SessionConfig::realistic(42));
    /// let session = Session::generate(&config);
    /// # let _ = session;
    /// ```
    #[must_use]
    pub fn realistic(seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5EED_FA17_0000_0001);
        let mut uniform = |lo: f32, hi: f32| lo + (hi - lo) * rng.random::<f32>();
        Self {
            seed,
            up_glob: if seed.is_multiple_of(2) {
                Vec3::Y
            } else {
                Vec3::Z
            },
            noise_deg: 0.5,
            right_arm_swing_deg: uniform(0.0, 10.0),
            left_arm_swing_deg: uniform(0.0, 10.0),
            raise_tilt_deg: uniform(-15.0, 15.0),
            trunk_turn_deg: uniform(-10.0, 10.0),
            arm_elevation_deg: uniform(80.0, 95.0),
            ..Self::default()
        }
    }
}

/// Which samples (frame indices) belong to which phase. The ranges are
/// consecutive and cover every frame.
#[derive(Debug, Clone, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Phases {
    /// The N-pose still window.
    pub npose: Range<usize>,
    /// The N-to-T raise.
    pub raise: Range<usize>,
    /// The T-pose still window.
    pub tpose: Range<usize>,
    /// The movement after the T-pose.
    pub movement: Range<usize>,
}

/// The truth behind a simulated session.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Truth {
    /// The body's heading at N-pose, in radians about `up_glob`.
    pub heading_rad: f32,
    /// The body frame at N-pose:
    /// `from_rotation_arc(Y, up_glob) * R_y(heading_rad)`, so that for a
    /// y-up world heading 0 faces +x, and for a z-up world too.
    pub glob_from_body_n: Quat,
    /// Every sensor's mounting on its segment.
    pub seg_from_sensor: Vec<Quat>,
    /// Every segment's `seg_from_body(N)`.
    pub seg_from_body_n: Vec<Quat>,
    /// Every segment's orientation in the world, frame-major
    /// (`n_frames * N_SEGMENTS`): see [`Truth::glob_from_seg`].
    pub glob_from_seg_all: Vec<Quat>,
    /// The body frame (the trunk's) in the world at every frame.
    pub glob_from_body: Vec<Quat>,
    /// Every sensor's position in the world, metres, frame-major
    /// (`n_frames * N_SEGMENTS`): the ten-link skeleton of a person 1.75 m
    /// tall, each sensor part of the way along its segment and a few
    /// centimetres off its axis (drawn from the seed), the pelvis swaying
    /// with the steps. See [`Session::specific_force`].
    #[cfg_attr(feature = "serde", serde(default))]
    pub sensor_pos_m: Vec<Vec3>,
}

impl Truth {
    /// Every segment's true `glob_from_seg` at frame `k`.
    ///
    /// # Panics
    ///
    /// If `k` is not a frame of the session.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::sim::{Session, SessionConfig, N_SEGMENTS};
    ///
    /// let s = Session::generate(&SessionConfig::default());
    /// assert_eq!(s.truth.glob_from_seg(0).len(), N_SEGMENTS);
    /// ```
    #[must_use]
    pub fn glob_from_seg(&self, k: usize) -> &[Quat] {
        &self.glob_from_seg_all[k * N_SEGMENTS..(k + 1) * N_SEGMENTS]
    }
}

/// A simulated calibration session: readings and truth.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Session {
    /// The config it was generated from.
    pub config: SessionConfig,
    /// The number of sensors per frame ([`N_SEGMENTS`]: sensor `i` is on
    /// segment `i`).
    pub n_sensors: usize,
    /// Every reading, `glob_from_sensor`, frame-major
    /// (`n_frames * n_sensors`): see [`Session::frame`].
    pub readings: Vec<Quat>,
    /// Which frames belong to which phase.
    pub phases: Phases,
    /// The truth.
    pub truth: Truth,
}

/// The smooth step `3p^2 - 2p^3` on `[0, 1]`, clamped outside.
fn smooth_step(p: f32) -> f32 {
    let p = p.clamp(0.0, 1.0);
    p * p * (3.0 - 2.0 * p)
}

/// Sample count of a window of `seconds` at `rate_hz` (at least zero).
fn samples(seconds: f32, rate_hz: f32) -> usize {
    let n = (seconds * rate_hz).round();
    if n.is_finite() && n > 0.0 {
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let n = n as usize;
        n
    } else {
        0
    }
}

fn normal(rng: &mut ChaCha8Rng) -> f32 {
    rng.sample(StandardNormal)
}

/// A rotation drawn uniformly from SO(3): a normalised 4D Gaussian.
fn random_rotation(rng: &mut ChaCha8Rng) -> Quat {
    loop {
        let q = Quat::from_xyzw(normal(rng), normal(rng), normal(rng), normal(rng));
        let len = q.length();
        if len > 1e-3 {
            return canonical(q / len);
        }
    }
}

/// The walking-on-the-spot motion: amplitudes in radians, phases, frequency.
struct Gait {
    freq_hz: f32,
    phase: f32,
    hip: f32,
    knee: f32,
    elbow: f32,
    shoulder: f32,
    trunk_yaw: f32,
    trunk_pitch: f32,
}

impl Gait {
    fn draw(rng: &mut ChaCha8Rng) -> Self {
        let mut uniform = |lo: f32, hi: f32| lo + (hi - lo) * rng.random::<f32>();
        Self {
            freq_hz: uniform(0.6, 1.1),
            phase: uniform(0.0, TAU),
            hip: uniform(15.0, 35.0).to_radians(),
            knee: uniform(20.0, 60.0).to_radians(),
            elbow: uniform(10.0, 60.0).to_radians(),
            shoulder: uniform(10.0, 30.0).to_radians(),
            trunk_yaw: uniform(5.0, 20.0).to_radians(),
            trunk_pitch: uniform(2.0, 8.0).to_radians(),
        }
    }
}

/// Rotations of each part in the body-at-N-pose frame at one instant.
struct Posture {
    trunk: Quat,
    r_arm: Quat,
    l_arm: Quat,
    r_elbow: Quat,
    l_elbow: Quat,
    r_hip: Quat,
    l_hip: Quat,
    r_knee: Quat,
    l_knee: Quat,
}

impl Posture {
    /// Every segment's rotation from the N-pose, in the body frame at
    /// N-pose (`bodyn_from_seg * seg_from_body(N)`).
    fn parts(&self) -> [Quat; N_SEGMENTS] {
        let r_arm = self.trunk * self.r_arm;
        let l_arm = self.trunk * self.l_arm;
        let r_hip = self.trunk * self.r_hip;
        let l_hip = self.trunk * self.l_hip;
        [
            self.trunk,
            self.trunk,
            r_arm,
            r_arm * self.r_elbow,
            l_arm,
            l_arm * self.l_elbow,
            r_hip,
            r_hip * self.r_knee,
            l_hip,
            l_hip * self.l_knee,
        ]
    }

    /// `bodyn_from_seg` of every segment: the segment's orientation in the
    /// body frame at N-pose.
    fn bodyn_from_seg(&self, body_from_seg_n: &[Quat; N_SEGMENTS]) -> [Quat; N_SEGMENTS] {
        let parts = self.parts();
        let mut out = [Quat::IDENTITY; N_SEGMENTS];
        for (o, (part, n)) in out.iter_mut().zip(parts.iter().zip(body_from_seg_n)) {
            *o = *part * *n;
        }
        out
    }
}

impl Session {
    /// Generates the session that `config` describes.
    ///
    /// Deterministic: the same config gives the same session. A
    /// non-positive or non-finite duration or rate gives an empty window.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::sim::{Session, SessionConfig};
    ///
    /// let config = SessionConfig { seed: 3, noise_deg: 0.5, ..SessionConfig::default() };
    /// let a = Session::generate(&config);
    /// let b = Session::generate(&config);
    /// assert_eq!(a, b);
    /// assert_eq!(a.n_frames(), 850); // 2 + 1.5 + 2 + 3 seconds at 100 Hz
    /// ```
    #[must_use]
    pub fn generate(config: &SessionConfig) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
        let rate = config.rate_hz;
        let n_npose = samples(config.npose_s, rate);
        let n_raise = samples(config.raise_s, rate);
        let n_tpose = samples(config.tpose_s, rate);
        let n_move = samples(config.movement_s, rate);
        let phases = Phases {
            npose: 0..n_npose,
            raise: n_npose..n_npose + n_raise,
            tpose: n_npose + n_raise..n_npose + n_raise + n_tpose,
            movement: n_npose + n_raise + n_tpose..n_npose + n_raise + n_tpose + n_move,
        };
        let n_frames = phases.movement.end;

        let up_glob = config.up_glob.normalize();
        let heading_rad = match config.heading_deg {
            Some(deg) => deg.to_radians(),
            None => rng.random::<f32>() * TAU - PI,
        };
        let glob_from_body_n = canonical(
            Quat::from_rotation_arc(Vec3::Y, up_glob) * Quat::from_rotation_y(heading_rad),
        );
        let seg_from_sensor: Vec<Quat> = (0..N_SEGMENTS)
            .map(|_| match config.mounting {
                Mounting::Random => random_rotation(&mut rng),
                Mounting::Aligned => Quat::IDENTITY,
                Mounting::Fixed(q) => canonical(q.normalize()),
            })
            .collect();
        let seg_from_body_n: Vec<Quat> = config
            .seg_from_body_n
            .iter()
            .map(|q| canonical(q.normalize()))
            .collect();
        let mut body_from_seg_n = [Quat::IDENTITY; N_SEGMENTS];
        for (b, s) in body_from_seg_n.iter_mut().zip(&seg_from_body_n) {
            *b = s.conjugate();
        }
        let gait = Gait::draw(&mut rng);
        let geometry = motion::Geometry::draw(config.seed);

        let tilt = Quat::from_rotation_z(config.raise_tilt_deg.to_radians());
        let r_axis =
            Quat::from_rotation_y(config.right_arm_swing_deg.to_radians()) * tilt * -Vec3::X;
        let l_axis =
            Quat::from_rotation_y(-config.left_arm_swing_deg.to_radians()) * tilt * Vec3::X;
        let elevation = config.arm_elevation_deg.to_radians();
        let turn = config.trunk_turn_deg.to_radians();
        let raised = |p: f32| {
            (
                Quat::from_axis_angle(r_axis, elevation * p),
                Quat::from_axis_angle(l_axis, elevation * p),
            )
        };
        let toe_out = config.toe_out_deg.to_radians();
        let (r_toe, l_toe) = (
            Quat::from_rotation_y(-toe_out),
            Quat::from_rotation_y(toe_out),
        );
        let still = Posture {
            trunk: Quat::IDENTITY,
            r_arm: Quat::IDENTITY,
            l_arm: Quat::IDENTITY,
            r_elbow: Quat::IDENTITY,
            l_elbow: Quat::IDENTITY,
            r_hip: r_toe,
            l_hip: l_toe,
            r_knee: Quat::IDENTITY,
            l_knee: Quat::IDENTITY,
        };
        let noise_sigma = config.noise_deg.to_radians() / 3.0_f32.sqrt();

        let mut readings = Vec::with_capacity(n_frames * N_SEGMENTS);
        let mut glob_from_seg_all = Vec::with_capacity(n_frames * N_SEGMENTS);
        let mut glob_from_body = Vec::with_capacity(n_frames);
        let mut sensor_pos_m = Vec::with_capacity(n_frames * N_SEGMENTS);
        #[allow(clippy::cast_precision_loss)]
        for k in 0..n_frames {
            let mut root = Vec3::ZERO;
            let posture = if phases.npose.contains(&k) {
                Posture { ..still }
            } else if phases.raise.contains(&k) {
                let p = smooth_step((k - phases.raise.start) as f32 / n_raise as f32);
                let (r_arm, l_arm) = raised(p);
                Posture {
                    trunk: Quat::from_rotation_y(turn * p),
                    r_arm,
                    l_arm,
                    ..still
                }
            } else if phases.tpose.contains(&k) {
                let (r_arm, l_arm) = raised(1.0);
                Posture {
                    trunk: Quat::from_rotation_y(turn),
                    r_arm,
                    l_arm,
                    ..still
                }
            } else {
                let t = (k - phases.movement.start) as f32 / rate;
                let (r_arm, l_arm) = raised(1.0 - smooth_step(t));
                let w = TAU * gait.freq_hz * t + gait.phase;
                let (s, c) = w.sin_cos();
                let ramp = smooth_step(t);
                let swing = |a: f32| Quat::from_rotation_z(a * ramp);
                let bend = |a: f32, x: f32| Quat::from_rotation_z(a * ramp * 0.5 * (1.0 + x));
                // the extra degrees of freedom (0 by default: exact identities)
                let walk = Quat::from_rotation_y(
                    config.walk_turn_deg.to_radians() * ramp * (TAU * t / 20.0).sin(),
                );
                // ab/adduction about the shank's forward in step with the
                // flexion (x: 0 to 1), and the laxity: ab/adduction and
                // rotation about the long axis at twice the gait's
                // frequency (a double hump per stride, in step with neither
                // the flexion nor the hip), y the side's sign
                let lax = config.knee_laxity_deg.to_radians() * ramp;
                let (lax_ad, lax_rot) = ((2.0 * w + 0.5).sin(), (2.0 * w + 1.7).sin());
                let knee_ad = |x: f32, y: f32| {
                    Quat::from_rotation_x(
                        config.knee_adduction_deg.to_radians() * ramp * x + lax * lax_ad * y,
                    ) * Quat::from_rotation_y(lax * lax_rot * y)
                };
                let pronation = |y: f32| {
                    Quat::from_rotation_y(
                        config.forearm_pronation_deg.to_radians() * ramp * (w + 0.9).sin() * y,
                    )
                };
                let hip_3d = |x: f32, y: f32| {
                    Quat::from_rotation_y(config.hip_rotation_deg.to_radians() * ramp * y)
                        * Quat::from_rotation_x(config.hip_adduction_deg.to_radians() * ramp * x)
                };
                let trunk = walk
                    * Quat::from_rotation_y(turn + gait.trunk_yaw * s * ramp)
                    * Quat::from_rotation_z(-gait.trunk_pitch * ramp * 0.5 * (1.0 + c));
                root = trunk * geometry.sway_at(w, ramp);
                Posture {
                    trunk,
                    r_arm: swing(-gait.shoulder * s) * r_arm,
                    l_arm: swing(gait.shoulder * s) * l_arm,
                    r_elbow: bend(gait.elbow, c) * pronation(1.0),
                    l_elbow: bend(gait.elbow, -c) * pronation(-1.0),
                    r_hip: r_toe * swing(gait.hip * s) * hip_3d(c, s),
                    l_hip: l_toe * swing(-gait.hip * s) * hip_3d(-c, -s),
                    r_knee: bend(-gait.knee, -c) * knee_ad(0.5 * (1.0 - c), 1.0),
                    l_knee: bend(-gait.knee, c) * knee_ad(-0.5 * (1.0 + c), -1.0),
                }
            };
            glob_from_body.push(canonical(glob_from_body_n * posture.trunk));
            for p in geometry.sensor_positions(&posture.parts(), root) {
                sensor_pos_m.push(glob_from_body_n * p);
            }
            for (i, bodyn_from_seg) in posture.bodyn_from_seg(&body_from_seg_n).iter().enumerate() {
                let glob_from_seg = canonical(glob_from_body_n * *bodyn_from_seg);
                glob_from_seg_all.push(glob_from_seg);
                let mut reading = glob_from_seg * seg_from_sensor[i];
                if noise_sigma > 0.0 {
                    let r = Vec3::new(normal(&mut rng), normal(&mut rng), normal(&mut rng));
                    reading *= Quat::from_scaled_axis(r * noise_sigma);
                }
                if config.random_signs && rng.random::<bool>() {
                    reading = -reading;
                }
                readings.push(reading.normalize());
            }
        }

        Self {
            config: config.clone(),
            n_sensors: N_SEGMENTS,
            readings,
            phases,
            truth: Truth {
                heading_rad,
                glob_from_body_n,
                seg_from_sensor,
                seg_from_body_n,
                glob_from_seg_all,
                glob_from_body,
                sensor_pos_m,
            },
        }
    }

    /// The role of each simulated sensor: the pelvis is the reference, the
    /// upper arms are the arms, the rest are segments.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Role, Side, sim::{Session, R_UPPER_ARM}};
    ///
    /// assert_eq!(Session::role(R_UPPER_ARM), Role::Arm(Side::Right));
    /// ```
    #[must_use]
    pub fn role(sensor: usize) -> Role {
        match sensor {
            PELVIS => Role::Reference,
            R_UPPER_ARM => Role::Arm(Side::Right),
            L_UPPER_ARM => Role::Arm(Side::Left),
            _ => Role::Segment,
        }
    }

    /// A [`Calibrator`] with this session's ten sensors (named
    /// [`SEGMENT_NAMES`], roles by [`Session::role`], the model's
    /// `seg_from_body_n`) and its N-pose, raise and T-pose frames pushed,
    /// ready to [`finish`](Calibrator::finish).
    ///
    /// # Errors
    ///
    /// Whatever [`Calibrator::push`] refuses (nothing, for a generated
    /// session).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, sim::{Session, SessionConfig}};
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibrator = session.calibrator(CalibrationOptions::default())?;
    /// let calibration = calibrator.finish(Method::Robust)?;
    /// # let _ = calibration;
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn calibrator(&self, options: CalibrationOptions) -> Result<Calibrator, CalibError> {
        let mut cal = Calibrator::new(self.config.up_glob, options);
        for (i, name) in SEGMENT_NAMES.iter().enumerate() {
            cal.add_sensor_with_npose(name, Self::role(i), self.truth.seg_from_body_n[i])?;
        }
        for (phase, range) in [
            (Phase::NPose, &self.phases.npose),
            (Phase::Raise, &self.phases.raise),
            (Phase::TPose, &self.phases.tpose),
        ] {
            cal.begin(phase);
            for k in range.clone() {
                cal.push_with_acc(self.frame(k), &self.acc_sensor(k))?;
            }
        }
        Ok(cal)
    }

    /// Frame `k`'s accelerometer readings, in sensor order: the specific
    /// force each sensor feels if the body is still, `9.81 · up_glob` seen
    /// in the sensor's true frame (the truth's orientation, without the
    /// readings' noise), m/s². The simulated motions are slow, so this is
    /// what real accelerometers read up to the body's own accelerations;
    /// [`Session::calibrator`] pushes them, so the world's up is checked.
    ///
    /// # Panics
    ///
    /// If `k >= self.n_frames()`.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::sim::{Session, SessionConfig, PELVIS};
    ///
    /// let s = Session::generate(&SessionConfig::default());
    /// let k = s.phases.npose.start;
    /// let up_in_world = s.frame(k)[PELVIS] * s.acc_sensor(k)[PELVIS].normalize();
    /// assert!(up_in_world.angle_between(s.config.up_glob) < 0.05);
    /// ```
    #[must_use]
    pub fn acc_sensor(&self, k: usize) -> Vec<Vec3> {
        let glob_from_seg = self.truth.glob_from_seg(k);
        glob_from_seg
            .iter()
            .zip(&self.truth.seg_from_sensor)
            .map(|(g, s)| (*g * *s).inverse() * (GRAVITY_M_S2 * self.config.up_glob))
            .collect()
    }

    /// Frame `k`'s accelerometer readings while the body moves, in sensor
    /// order: the specific force `glob_from_sensor^-1 * (a + 9.81 up_glob)`
    /// in each sensor's true frame (the truth's orientation, without the
    /// readings' noise or drift), where `a` is the sensor's acceleration in
    /// the world, the second difference of [`Truth::sensor_pos_m`] (one
    /// frame in from either end). m/s². Still, it is [`Session::acc_sensor`].
    ///
    /// # Panics
    ///
    /// If `k >= self.n_frames()`.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::sim::{Session, SessionConfig, R_SHANK};
    ///
    /// let s = Session::generate(&SessionConfig::default());
    /// let k = s.phases.npose.start + 10;
    /// assert!((s.specific_force(k)[R_SHANK] - s.acc_sensor(k)[R_SHANK]).length() < 0.01);
    /// let swing = s.phases.movement.start + 150; // the shank swings
    /// assert!((s.specific_force(swing)[R_SHANK] - s.acc_sensor(swing)[R_SHANK]).length() > 0.1);
    /// ```
    #[must_use]
    pub fn specific_force(&self, k: usize) -> Vec<Vec3> {
        let n = self.n_frames();
        let pos = |j: usize| &self.truth.sensor_pos_m[j * N_SEGMENTS..(j + 1) * N_SEGMENTS];
        let j = k.clamp(1, n.saturating_sub(2).max(1));
        let rate2 = self.config.rate_hz * self.config.rate_hz;
        let g = GRAVITY_M_S2 * self.config.up_glob.normalize();
        (0..N_SEGMENTS)
            .map(|i| {
                let a = if n >= 3 {
                    (pos(j + 1)[i] - 2.0 * pos(j)[i] + pos(j - 1)[i]) * rate2
                } else {
                    Vec3::ZERO
                };
                let glob_from_sensor =
                    self.truth.glob_from_seg(k)[i] * self.truth.seg_from_sensor[i];
                glob_from_sensor.inverse() * (a + g)
            })
            .collect()
    }

    /// The number of frames.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::sim::{Session, SessionConfig};
    ///
    /// let s = Session::generate(&SessionConfig { movement_s: 0.0, ..SessionConfig::default() });
    /// assert_eq!(s.n_frames(), s.phases.tpose.end);
    /// ```
    #[must_use]
    pub fn n_frames(&self) -> usize {
        self.readings.len() / self.n_sensors
    }

    /// Frame `k`: every sensor's reading `glob_from_sensor`, in sensor order.
    ///
    /// # Panics
    ///
    /// If `k >= self.n_frames()`.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::sim::{Session, SessionConfig, R_UPPER_ARM};
    ///
    /// let s = Session::generate(&SessionConfig::default());
    /// let arm_at_t = s.frame(s.phases.tpose.start)[R_UPPER_ARM];
    /// assert!(arm_at_t.is_normalized());
    /// ```
    #[must_use]
    pub fn frame(&self, k: usize) -> &[Quat] {
        &self.readings[k * self.n_sensors..(k + 1) * self.n_sensors]
    }

    /// The frames of `range`, in order.
    ///
    /// # Panics
    ///
    /// If `range` reaches past the last frame.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::sim::{Session, SessionConfig};
    ///
    /// let s = Session::generate(&SessionConfig::default());
    /// assert_eq!(s.frames(s.phases.npose.clone()).count(), 200);
    /// ```
    #[must_use]
    pub fn frames(&self, range: Range<usize>) -> impl ExactSizeIterator<Item = &[Quat]> + '_ {
        self.readings[range.start * self.n_sensors..range.end * self.n_sensors]
            .chunks_exact(self.n_sensors)
    }
}
