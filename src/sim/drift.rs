//! Heading drift for simulated sessions: 6-axis fusion's drift about the
//! vertical and constant per-sensor offsets, with their truth.

use alloc::vec::Vec;

use glam::Quat;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{Session, normal};

/// A heading that drifts, sensor by sensor, as 6-axis fusion's does (a
/// gyroscope's bias integrated about the vertical), and constant
/// per-sensor heading offsets (6-axis trackers, each in a heading of its
/// own from the start), for [`Session::drifted`].
///
/// Each sensor `i` gets `delta_i(t) = offset_i + rate_i t + walk_i(t)`
/// about the world's up from the session's first frame: `offset_i` uniform
/// in `+-max_offset_deg`, `rate_i` uniform in `+-max_rate_deg_s`, and
/// `walk_i` a random walk of `random_walk_deg_sqrt_s` per square-root
/// second. The reference (pelvis) sensor drifts too: only the relative
/// headings are observable.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct HeadingDrift {
    /// Seed of the drift's own random stream.
    pub seed: u64,
    /// The largest constant drift rate, degrees per second (SlimeVR
    /// assumes 0.15 to 0.40).
    pub max_rate_deg_s: f32,
    /// The random walk's strength, degrees per square-root second.
    pub random_walk_deg_sqrt_s: f32,
    /// The largest constant offset, degrees (up to 180: any heading).
    pub max_offset_deg: f32,
}

/// A session's readings with their headings drifted
/// ([`Session::drifted`]), and the drift itself.
#[derive(Debug, Clone, PartialEq)]
pub struct DriftedReadings {
    /// The readings, frame-major as [`Session::readings`]: each one turned
    /// by its sensor's drift about the world's up.
    pub readings: Vec<Quat>,
    /// Each reading's drift, degrees, frame-major.
    pub delta_deg: Vec<f32>,
}

impl Session {
    /// The readings with every sensor's heading drifting as `drift` says:
    /// `R(up_glob, delta_i(t)) * reading`. The truth (mountings, segments)
    /// is the session's own.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::sim::{HeadingDrift, Session, SessionConfig};
    ///
    /// let session = Session::generate(&SessionConfig { movement_s: 10.0, ..SessionConfig::default() });
    /// let drift = HeadingDrift { seed: 1, max_rate_deg_s: 0.4, random_walk_deg_sqrt_s: 0.0, max_offset_deg: 0.0 };
    /// let drifted = session.drifted(&drift);
    /// let last = drifted.delta_deg.len() - 1;
    /// assert!(drifted.delta_deg[0] == 0.0 && drifted.delta_deg[last].abs() <= 0.4 * 17.5);
    /// ```
    #[must_use]
    pub fn drifted(&self, drift: &HeadingDrift) -> DriftedReadings {
        let mut rng = ChaCha8Rng::seed_from_u64(drift.seed ^ 0xD41F_7000_0000_0001);
        let mut uniform = |max: f32| max * (2.0 * rng.random::<f32>() - 1.0);
        let offsets: Vec<f32> = (0..self.n_sensors)
            .map(|_| uniform(drift.max_offset_deg))
            .collect();
        let rates: Vec<f32> = (0..self.n_sensors)
            .map(|_| uniform(drift.max_rate_deg_s))
            .collect();
        let dt = 1.0 / self.config.rate_hz;
        let step = drift.random_walk_deg_sqrt_s * dt.sqrt();
        let up = self.config.up_glob.normalize();
        let mut walks = alloc::vec![0.0f32; self.n_sensors];
        let mut readings = Vec::with_capacity(self.readings.len());
        let mut delta_deg = Vec::with_capacity(self.readings.len());
        for k in 0..self.n_frames() {
            #[allow(clippy::cast_precision_loss)]
            let t = k as f32 * dt;
            for i in 0..self.n_sensors {
                if k > 0 && step > 0.0 {
                    walks[i] += step * normal(&mut rng);
                }
                let d = offsets[i] + rates[i] * t + walks[i];
                delta_deg.push(d);
                readings.push(
                    (Quat::from_axis_angle(up, d.to_radians())
                        * self.readings[k * self.n_sensors + i])
                        .normalize(),
                );
            }
        }
        DriftedReadings {
            readings,
            delta_deg,
        }
    }
}
