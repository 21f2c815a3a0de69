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

    /// The newest value that arrived at or before `t_us`, if it arrived at
    /// or after `since_us`; with the newest linear acceleration that
    /// arrived at or before `t_us`, if it is not older than that value by
    /// more than 20 ms (an IMU that stopped sending accelerations has
    /// none, one that stopped sending rotations keeps its last).
    pub(super) fn at(&self, t_us: f64, since_us: f64) -> Option<(Quat, Option<Vec3>)> {
        let (arrival, q) = (0..self.len)
            .filter_map(|k| self.nth_newest(k))
            .find(|(arrival, _)| us(*arrival) <= t_us)
            .filter(|(arrival, _)| us(*arrival) >= since_us)?;
        let linear = (0..self.linear_len)
            .map(|k| self.linear_history[(self.linear_head + HISTORY - 1 - k) % HISTORY])
            .find(|(at, _)| us(*at) <= t_us)
            .filter(|(at, _)| at + LINEAR_WITH_ROTATION_US >= arrival && us(*at) >= since_us)
            .map(|(_, a)| a);
        Some((q, linear))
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
