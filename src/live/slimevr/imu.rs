//! One SlimeVR IMU's last arrivals: rotations, with the linear
//! acceleration sent with each, and the specific force made of them.

use glam::{Quat, Vec3};

use super::packet;
use super::types::{ImuCounters, ImuId};
use crate::live::receiver::us;
use crate::math::STANDARD_GRAVITY_M_S2;

/// Arrivals kept per IMU: at 100 Hz, 320 ms, several times the latency.
const HISTORY: usize = 32;

/// One IMU: its id, its tracker, its last arrivals.
#[derive(Debug, Clone)]
pub(super) struct Imu {
    pub(super) id: ImuId,
    pub(super) tracker: usize,
    /// Ring of (arrival, value), `head` the next slot.
    pub(super) history: [(u64, Quat); HISTORY],
    pub(super) head: usize,
    pub(super) len: usize,
    /// Ring of (arrival, linear acceleration): the firmware sends its
    /// accelerations as they come, whether the rotation changed or not.
    pub(super) linear_history: [(u64, Vec3); HISTORY],
    pub(super) linear_head: usize,
    pub(super) linear_len: usize,
    pub(super) counters: ImuCounters,
    pub(super) info: Option<packet::SensorInfo>,
    /// Rotations counted since `rate_since_us`, and the last rate.
    pub(super) rate_since_us: Option<u64>,
    pub(super) rate_count: u32,
    pub(super) rate_hz: f64,
    pub(super) first_us: Option<u64>,
    pub(super) last_us: Option<u64>,
    /// The newest arrival handed to a frame's arrivals.
    pub(super) handed_us: Option<u64>,
}

impl Imu {
    pub(super) fn new(id: ImuId, tracker: usize) -> Self {
        Self {
            id,
            tracker,
            history: [(0, Quat::IDENTITY); HISTORY],
            head: 0,
            len: 0,
            linear_history: [(0, Vec3::ZERO); HISTORY],
            linear_head: 0,
            linear_len: 0,
            counters: ImuCounters::default(),
            info: None,
            rate_since_us: None,
            rate_count: 0,
            rate_hz: 0.0,
            first_us: None,
            last_us: None,
            handed_us: None,
        }
    }

    /// A rotation, and the linear acceleration sent with it (type 23).
    pub(super) fn push(&mut self, now_us: u64, q: Quat, linear: Option<Vec3>) {
        if let Some(a) = linear {
            self.linear(now_us, a);
        }
        self.history[self.head] = (now_us, q);
        self.head = (self.head + 1) % HISTORY;
        self.len = (self.len + 1).min(HISTORY);
        self.counters.rotations += 1;
        self.first_us.get_or_insert(now_us);
        self.last_us = Some(now_us);
        let since = *self.rate_since_us.get_or_insert(now_us);
        self.rate_count += 1;
        let elapsed = now_us.saturating_sub(since);
        if elapsed >= 1_000_000 {
            self.rate_hz = f64::from(self.rate_count) * 1e6 / us(elapsed);
            self.rate_since_us = Some(now_us);
            self.rate_count = 0;
        }
    }

    /// A linear acceleration (type 4, or with a rotation).
    pub(super) fn linear(&mut self, now_us: u64, a: Vec3) {
        self.linear_history[self.linear_head] = (now_us, a);
        self.linear_head = (self.linear_head + 1) % HISTORY;
        self.linear_len = (self.linear_len + 1).min(HISTORY);
    }

    /// The k-th newest rotation (0 the newest).
    pub(super) fn nth_newest(&self, k: usize) -> Option<(u64, Quat)> {
        (k < self.len).then(|| self.history[(self.head + HISTORY - 1 - k) % HISTORY])
    }

    /// The value at `t_us`: between the last arrival at or before it and
    /// the first after, slerped at `t_us`'s place between their arrivals
    /// (trackers sample out of step with each other and with the frames:
    /// each one's value at the frame's time, not its newest, up to a frame
    /// old); held where none came after it within [`MAX_SLERP_US`] (a
    /// tracker sends a rotation only when it changed: silence is
    /// "unchanged"). `None` unless the last arrival is at or after
    /// `since_us`. With it the linear acceleration at `t_us`, likewise
    /// interpolated (linearly), if the last at or before it is not older
    /// than that rotation by more than 20 ms (an IMU that stopped sending
    /// accelerations has none, one that stopped sending rotations keeps
    /// its last).
    pub(super) fn at(&self, t_us: f64, since_us: f64) -> Option<(Quat, Option<Vec3>)> {
        let rotations = (0..self.len).filter_map(|k| self.nth_newest(k));
        let ((arrival, q0), after) = around(rotations, t_us)?;
        if us(arrival) < since_us {
            return None;
        }
        let q = match after {
            Some((b, q1)) => {
                // the shorter way: q and -q are one rotation
                let q1 = if q0.dot(q1) < 0.0 { -q1 } else { q1 };
                q0.slerp(q1, fraction(arrival, b, t_us)).normalize()
            }
            None => q0,
        };
        let linears = (0..self.linear_len)
            .map(|k| self.linear_history[(self.linear_head + HISTORY - 1 - k) % HISTORY]);
        let linear = around(linears, t_us)
            .filter(|((at, _), _)| at + LINEAR_WITH_ROTATION_US >= arrival && us(*at) >= since_us)
            .map(|((at, a0), after)| match after {
                Some((b, a1)) => a0.lerp(a1, fraction(at, b, t_us)),
                None => a0,
            });
        Some((q, linear))
    }

    /// The rotations that arrived after the last ones handed out, up to
    /// `t_us`, oldest first, each with the newest linear acceleration that
    /// arrived with it or within 20 ms before it: each once
    /// ([`Frame::arrivals`](crate::live::receiver::Frame::arrivals)).
    pub(super) fn hand_out(&mut self, t_us: f64, mut each: impl FnMut(u64, Quat, Option<Vec3>)) {
        let handed = self.handed_us;
        // oldest first (the k-th newest for k from the oldest kept down)
        let mut newest = None;
        for k in (0..self.len).rev() {
            let Some((at, q)) = self.nth_newest(k) else {
                continue;
            };
            if handed.is_some_and(|h| at <= h) || us(at) > t_us {
                continue;
            }
            let linear = (0..self.linear_len)
                .map(|j| self.linear_history[(self.linear_head + HISTORY - 1 - j) % HISTORY])
                .find(|(a, _)| *a <= at)
                .filter(|(a, _)| a + LINEAR_WITH_ROTATION_US >= at)
                .map(|(_, a)| a);
            each(at, q, linear);
            newest = Some(at);
        }
        if newest.is_some() {
            self.handed_us = newest;
        }
    }

    /// The earliest arrival after `t_us`, up to `until_us`.
    pub(super) fn earliest_after(&self, t_us: f64, until_us: f64) -> Option<f64> {
        (0..self.len)
            .filter_map(|k| self.nth_newest(k))
            .map(|(arrival, _)| us(arrival))
            .filter(|a| *a > t_us && *a <= until_us)
            .reduce(f64::min)
    }
}

/// The longest span between two arrivals that a value is interpolated
/// across, microseconds: beyond, the tracker was silent (unchanged) and
/// the older value is held. The resampler's own rule
/// ([`ResampleOptions::max_gap_s`](crate::resample::ResampleOptions::max_gap_s),
/// 0.1 s), by which a recording of these samples is read back: the live
/// frames and the offline ones interpolate alike.
#[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
pub(super) const MAX_SLERP_US: u64 = (crate::math::resample::DEFAULT_MAX_GAP_S * 1e6) as u64;

/// A value and its arrival, microseconds on the host clock.
type Stamped<T> = (u64, T);

/// From `values` (newest first): the last at or before `t_us`, and the
/// first after it within [`MAX_SLERP_US`] of that one, if any.
fn around<T: Copy>(
    values: impl Iterator<Item = Stamped<T>>,
    t_us: f64,
) -> Option<(Stamped<T>, Option<Stamped<T>>)> {
    let mut after = None;
    for (at, v) in values {
        if us(at) <= t_us {
            let after = after.filter(|&(b, _): &(u64, T)| b > at && b - at <= MAX_SLERP_US);
            return Some(((at, v), after));
        }
        after = Some((at, v));
    }
    None
}

/// Where `t_us` lies between arrivals `a` and `b` (`a < b`), 0 to 1.
#[allow(clippy::cast_possible_truncation)]
fn fraction(a: u64, b: u64, t_us: f64) -> f32 {
    ((t_us - us(a)) / us(b - a)).clamp(0.0, 1.0) as f32
}

/// How much older than its rotation a linear acceleration may be and
/// still go with it, microseconds.
const LINEAR_WITH_ROTATION_US: u64 = 20_000;

/// The specific force a tracker's accelerometer felt, in its sensor's
/// frame, m/s²: its linear acceleration (gravity removed, sent in the
/// sensor's frame as SlimeVR-Server reads it: `rawRot.sandwich(accel)`)
/// plus gravity, 9.81 up its z-up world, seen from the sensor. Below
/// protocol 22 the firmware sent the acceleration a quarter turn about z
/// off (SlimeVR-Server's `SENSOR_OFFSET_CORRECTION`).
pub(super) fn specific_force(glob_from_sensor: Quat, linear: Vec3, protocol: i32) -> Vec3 {
    let linear = if protocol < 22 {
        Quat::from_rotation_z(-core::f32::consts::FRAC_PI_2) * linear
    } else {
        linear
    };
    linear + glob_from_sensor.inverse() * Vec3::new(0.0, 0.0, STANDARD_GRAVITY_M_S2)
}
