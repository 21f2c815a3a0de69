//! Orientations from raw inertial samples, with VQF (feature `fusion`).
//!
//! Laidig and Seel's VQF ("VQF: Highly accurate IMU orientation estimation
//! with bias estimation and magnetic disturbance rejection", Information
//! Fusion 91, 2023): 6D (gyroscope and accelerometer: the heading is the
//! sensor's own, and drifts) and 9D (with the magnetometer: a magnetic
//! heading shared by every sensor in one field), rest detection, gyroscope
//! bias estimation in rest and in motion, magnetic disturbance rejection.
//! The filter is `vqf-rs`'s port of the authors' C++, which this crate's
//! parity test holds to the official implementation (`vqf` 2.1.2) within
//! 1e-9 per component, flags exactly.
//!
//! Samples are checked before they reach the filter, where a NaN would
//! corrupt its state for good: a value that is not finite, or a time that
//! goes back, is a [`FusionError`] naming the sensor and the time.
//! Magnitudes are not limited (16 g and 21 rad/s occur in real data).
//! Units are in the names: `gyr_rad_s` (rad/s), `acc_m_s2` (m/s^2, the
//! specific force: a sensor at rest reads +9.81 upward), `mag` (any unit:
//! only its direction and the changes of its norm matter).
//!
//! The filter runs at one fixed rate. [`fuse`] takes samples at any times,
//! resamples them onto that rate (linear interpolation between
//! neighbours; nothing across a gap longer than
//! [`DEFAULT_MAX_GAP_S`](crate::resample::DEFAULT_MAX_GAP_S), which it
//! reports), and gives the orientation back at each input sample's time.
//!
//! # Frames
//!
//! VQF's world is z up. Its 9D orientation is `glob_from_sensor` in
//! east-north-up ([`World::Enu`](crate::world::World::Enu)); its 6D one in
//! a world whose heading is wherever the sensor pointed at the start (the
//! previous issues' "own heading").
//!
//! # Example
//!
//! ```
//! use mimu_calib::glam::DVec3;
//! use mimu_calib::fusion::{Fusion, FusionOptions};
//!
//! // a sensor at rest, lying flat: 6D finds its tilt at once
//! let mut f = Fusion::new("pelvis", 100.0, &FusionOptions::default())?;
//! for k in 0..200 {
//!     f.update(k as f64 * 0.01, DVec3::ZERO, DVec3::new(0.0, 0.0, 9.81), None)?;
//! }
//! let q = f.quat_6d();
//! assert!(q.angle_between(mimu_calib::glam::DQuat::IDENTITY) < 1e-6);
//! // a NaN is refused, naming the sensor and the time
//! let e = f.update(2.0, DVec3::new(f64::NAN, 0.0, 0.0), DVec3::Z, None).unwrap_err();
//! assert_eq!(e.to_string(), "sensor \"pelvis\" at 2.000000 s: the gyroscope's sample is not finite");
//! # Ok::<(), mimu_calib::fusion::FusionError>(())
//! ```

mod error;
mod resample;

use alloc::string::String;

use glam::{DQuat, DVec3};
use vqf_rs::{Params, Quaternion, VQF};

pub use error::FusionError;
pub use resample::{FuseReport, RawSample, fuse};

/// How the filter runs: VQF's parameters that a user may want to change
/// (the rest stay the authors' defaults), each with its default.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FusionOptions {
    /// The accelerometer's time constant, seconds (VQF's `tauAcc`, 3).
    pub tau_acc_s: f64,
    /// The magnetometer's time constant, seconds (VQF's `tauMag`, 9).
    pub tau_mag_s: f64,
    /// Gyroscope bias estimation in motion (on).
    pub motion_bias: bool,
    /// Gyroscope bias estimation at rest (on).
    pub rest_bias: bool,
    /// Magnetic disturbance rejection (on).
    pub mag_dist_rejection: bool,
}

impl Default for FusionOptions {
    fn default() -> Self {
        let p = Params::default();
        Self {
            tau_acc_s: p.tau_acc,
            tau_mag_s: p.tau_mag,
            motion_bias: p.motion_bias_est_enabled,
            rest_bias: p.rest_bias_est_enabled,
            mag_dist_rejection: p.mag_dist_rejection_enabled,
        }
    }
}

/// One sensor's VQF, at a fixed rate, its samples checked.
pub struct Fusion {
    sensor: String,
    vqf: VQF,
    rate_hz: f64,
    last_t_s: Option<f64>,
    /// The last heading difference `delta` of the 9D quaternion, with
    /// `cos(delta / 2)` and `sin(delta / 2)`: `delta` changes only with the
    /// magnetometer, and the two library calls were a fifth of a sample.
    delta: core::cell::Cell<(f64, f64, f64)>,
}

impl core::fmt::Debug for Fusion {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Fusion")
            .field("sensor", &self.sensor)
            .field("rate_hz", &self.rate_hz)
            .field("last_t_s", &self.last_t_s)
            .finish_non_exhaustive()
    }
}

fn dquat(q: Quaternion) -> DQuat {
    // VQF's quaternions are (w, x, y, z)
    DQuat::from_xyzw(q.1, q.2, q.3, q.0)
}

fn array(v: DVec3) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// One sample checked, as every path into the filter checks it: its time
/// finite and not before `last_s`, then the gyroscope's, the
/// accelerometer's (`gyr_acc`) and the magnetometer's values finite.
pub(crate) fn check_sample(
    sensor: &str,
    t_s: f64,
    last_s: Option<f64>,
    gyr_acc: [DVec3; 2],
    mag: Option<DVec3>,
) -> Result<(), FusionError> {
    let bad = |what: &'static str| FusionError::NotFinite {
        sensor: String::from(sensor),
        t_s,
        what,
    };
    if !t_s.is_finite() {
        return Err(bad("time"));
    }
    if let Some(last) = last_s
        && t_s < last
    {
        return Err(FusionError::TimeBack {
            sensor: String::from(sensor),
            t_s,
            last_s: last,
        });
    }
    let [gyr, acc] = gyr_acc;
    if !gyr.is_finite() {
        return Err(bad("gyroscope"));
    }
    if !acc.is_finite() {
        return Err(bad("accelerometer"));
    }
    if mag.is_some_and(|m| !m.is_finite()) {
        return Err(bad("magnetometer"));
    }
    Ok(())
}

impl Fusion {
    /// A filter for sensor `sensor` (named in errors) sampled at `rate_hz`.
    ///
    /// # Errors
    ///
    /// [`FusionError::BadRate`] for a rate that is not finite and positive,
    /// [`FusionError::BadOption`] for a time constant that is not.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::fusion::{Fusion, FusionOptions};
    ///
    /// assert!(Fusion::new("thigh", 0.0, &FusionOptions::default()).is_err());
    /// ```
    pub fn new(sensor: &str, rate_hz: f64, options: &FusionOptions) -> Result<Self, FusionError> {
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            return Err(FusionError::BadRate {
                sensor: String::from(sensor),
                rate_hz,
            });
        }
        for (name, v) in [
            ("tau_acc_s", options.tau_acc_s),
            ("tau_mag_s", options.tau_mag_s),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(FusionError::BadOption { name, value: v });
            }
        }
        let params = Params {
            tau_acc: options.tau_acc_s,
            tau_mag: options.tau_mag_s,
            motion_bias_est_enabled: options.motion_bias,
            rest_bias_est_enabled: options.rest_bias,
            mag_dist_rejection_enabled: options.mag_dist_rejection,
            ..Params::default()
        };
        Ok(Self {
            sensor: String::from(sensor),
            vqf: VQF::new(1.0 / rate_hz, None, None, Some(params)),
            rate_hz,
            last_t_s: None,
            delta: core::cell::Cell::new((0.0, 1.0, 0.0)),
        })
    }

    /// The sensor's name.
    ///
    /// # Example
    ///
    /// ```
    /// # use mimu_calib::fusion::{Fusion, FusionOptions};
    /// let f = Fusion::new("thigh", 100.0, &FusionOptions::default())?;
    /// assert_eq!((f.sensor(), f.rate_hz()), ("thigh", 100.0));
    /// # Ok::<(), mimu_calib::fusion::FusionError>(())
    /// ```
    #[must_use]
    pub fn sensor(&self) -> &str {
        &self.sensor
    }

    /// The filter's fixed rate, Hz.
    ///
    /// # Example
    ///
    /// See [`Fusion::sensor`].
    #[must_use]
    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }

    /// One sample at `t_s` (the next of the fixed rate; the time is
    /// checked and named in errors, not used by the filter), checked
    /// first: the filter is untouched by a refused sample.
    ///
    /// # Errors
    ///
    /// [`FusionError::NotFinite`] for a value or a time that is not
    /// finite; [`FusionError::TimeBack`] for a time before the last one.
    ///
    /// # Example
    ///
    /// See the [module docs](self).
    pub fn update(
        &mut self,
        t_s: f64,
        gyr_rad_s: DVec3,
        acc_m_s2: DVec3,
        mag: Option<DVec3>,
    ) -> Result<(), FusionError> {
        check_sample(&self.sensor, t_s, self.last_t_s, [gyr_rad_s, acc_m_s2], mag)?;
        self.step(t_s, gyr_rad_s, acc_m_s2, mag);
        Ok(())
    }

    /// [`update`](Self::update) for a sample already checked.
    pub(super) fn step(&mut self, t_s: f64, gyr_rad_s: DVec3, acc_m_s2: DVec3, mag: Option<DVec3>) {
        self.last_t_s = Some(t_s);
        self.vqf
            .update(array(gyr_rad_s), array(acc_m_s2), mag.map(array));
    }

    /// The 6D orientation (gyroscope and accelerometer): `glob_from_sensor`
    /// in a z-up world of the sensor's own heading.
    ///
    /// # Example
    ///
    /// See the [module docs](self).
    #[must_use]
    pub fn quat_6d(&self) -> DQuat {
        dquat(self.vqf.quat_6d())
    }

    /// The 9D orientation (with the magnetometer): `glob_from_sensor` in
    /// east-north-up. Without magnetometer samples, the 6D one.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::glam::DVec3;
    /// use mimu_calib::fusion::{Fusion, FusionOptions};
    ///
    /// // flat, the field pointing north and down: the sensor faces east
    /// let mut f = Fusion::new("pelvis", 100.0, &FusionOptions::default())?;
    /// let (acc, mag) = (DVec3::new(0.0, 0.0, 9.81), DVec3::new(0.0, 20.0, -40.0));
    /// for k in 0..3000 {
    ///     f.update(k as f64 * 0.01, DVec3::ZERO, acc, Some(mag))?;
    /// }
    /// let x_glob = f.quat_9d() * DVec3::X;
    /// assert!(x_glob.angle_between(DVec3::X) < 1e-3, "{x_glob}");
    /// # Ok::<(), mimu_calib::fusion::FusionError>(())
    /// ```
    #[must_use]
    pub fn quat_9d(&self) -> DQuat {
        // VQF's own `quat_9d`, the rotation by `delta` about up applied to
        // the 6D one, with the same arithmetic (so the same bits), its
        // cosine and sine kept while `delta` stays
        let delta = self.vqf.delta();
        let (last, mut c, mut s) = self.delta.get();
        if delta.to_bits() != last.to_bits() {
            (c, s) = (libm::cos(delta / 2.0), libm::sin(delta / 2.0));
            self.delta.set((delta, c, s));
        }
        let q = self.vqf.quat_6d();
        dquat(Quaternion(
            c * q.0 - s * q.3,
            c * q.1 - s * q.2,
            c * q.2 + s * q.1,
            c * q.3 + s * q.0,
        ))
    }

    /// The gyroscope's bias estimate (rad/s) and its uncertainty (standard
    /// deviation, deg/s).
    ///
    /// # Example
    ///
    /// ```
    /// # use mimu_calib::fusion::{Fusion, FusionOptions};
    /// let f = Fusion::new("thigh", 100.0, &FusionOptions::default())?;
    /// let (bias, sigma_deg_s) = f.bias_rad_s();
    /// assert_eq!(bias, mimu_calib::glam::DVec3::ZERO);
    /// assert!(sigma_deg_s > 0.0);
    /// # Ok::<(), mimu_calib::fusion::FusionError>(())
    /// ```
    #[must_use]
    pub fn bias_rad_s(&self) -> (DVec3, f64) {
        let (b, sigma) = self.vqf.bias_estimate();
        (DVec3::from_array(b), sigma)
    }

    /// Whether the sensor is at rest (VQF's rest detection).
    ///
    /// # Example
    ///
    /// See [`Fusion::magnetic_disturbance`].
    #[must_use]
    pub fn rest(&self) -> bool {
        self.vqf.rest_detected()
    }

    /// Whether the magnetic field is disturbed (VQF's rejection is on:
    /// the heading then follows the gyroscope). True until the field's
    /// reference is learnt.
    ///
    /// # Example
    ///
    /// ```
    /// # use mimu_calib::fusion::{Fusion, FusionOptions};
    /// let f = Fusion::new("thigh", 100.0, &FusionOptions::default())?;
    /// assert!(!f.rest() && f.magnetic_disturbance()); // nothing seen yet
    /// # Ok::<(), mimu_calib::fusion::FusionError>(())
    /// ```
    #[must_use]
    pub fn magnetic_disturbance(&self) -> bool {
        self.vqf.mag_dist_detected()
    }
}
