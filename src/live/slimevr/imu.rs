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
    /// Ring of (arrival, value, linear acceleration sent with it),
    /// `head` the next slot.
    pub(super) history: [(u64, Quat, Option<Vec3>); HISTORY],
    /// The last linear acceleration sent on its own (type 4) and when.
    pub(super) last_linear: Option<(u64, Vec3)>,
    pub(super) head: usize,
    pub(super) len: usize,
    pub(super) counters: ImuCounters,
    pub(super) info: Option<packet::SensorInfo>,
    /// Rotations counted since `rate_since_us`, and the last rate.
    pub(super) rate_since_us: Option<u64>,
    pub(super) rate_count: u32,
    pub(super) rate_hz: f64,
    pub(super) first_us: Option<u64>,
    pub(super) last_us: Option<u64>,
}

impl Imu {
    pub(super) fn new(id: ImuId, tracker: usize) -> Self {
        Self {
            id,
            tracker,
            history: [(0, Quat::IDENTITY, None); HISTORY],
            last_linear: None,
            head: 0,
            len: 0,
            counters: ImuCounters::default(),
            info: None,
            rate_since_us: None,
            rate_count: 0,
            rate_hz: 0.0,
            first_us: None,
            last_us: None,
        }
    }

    pub(super) fn push(&mut self, now_us: u64, q: Quat, linear: Option<Vec3>) {
        // a linear acceleration sent on its own goes with the rotation
        // that arrived within the same 20 ms
        let linear = linear.or_else(|| {
            self.last_linear
                .filter(|(at, _)| now_us.abs_diff(*at) <= LINEAR_WITH_ROTATION_US)
                .map(|(_, a)| a)
        });
        self.history[self.head] = (now_us, q, linear);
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

    /// A linear acceleration sent on its own (type 4): kept for the next
    /// rotation, and given to the newest if it came within 20 ms without.
    pub(super) fn linear(&mut self, now_us: u64, a: Vec3) {
        self.last_linear = Some((now_us, a));
        if self.len > 0 {
            let newest = (self.head + HISTORY - 1) % HISTORY;
            let (at, _, linear) = &mut self.history[newest];
            if linear.is_none() && now_us.abs_diff(*at) <= LINEAR_WITH_ROTATION_US {
                *linear = Some(a);
            }
        }
    }

    /// The k-th newest arrival (0 the newest).
    pub(super) fn nth_newest(&self, k: usize) -> Option<(u64, Quat, Option<Vec3>)> {
        (k < self.len).then(|| self.history[(self.head + HISTORY - 1 - k) % HISTORY])
    }

    /// The newest value that arrived at or before `t_us`, if it arrived at
    /// or after `since_us`.
    pub(super) fn at(&self, t_us: f64, since_us: f64) -> Option<(Quat, Option<Vec3>)> {
        (0..self.len)
            .filter_map(|k| self.nth_newest(k))
            .find(|(arrival, _, _)| us(*arrival) <= t_us)
            .filter(|(arrival, _, _)| us(*arrival) >= since_us)
            .map(|(_, q, a)| (q, a))
    }

    /// The earliest arrival after `t_us`, up to `until_us`.
    pub(super) fn earliest_after(&self, t_us: f64, until_us: f64) -> Option<f64> {
        (0..self.len)
            .filter_map(|k| self.nth_newest(k))
            .map(|(arrival, _, _)| us(arrival))
            .filter(|a| *a > t_us && *a <= until_us)
            .reduce(f64::min)
    }
}

/// How far apart a linear acceleration sent on its own and a rotation may
/// arrive and still go together, microseconds.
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
