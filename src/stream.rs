//! Streams of timestamped samples onto one clock: per-sensor resampling by
//! slerp, and the assembly of many sensors' streams into frames at a chosen
//! rate, with the status a UI shows per sensor.
//!
//! Frames follow the crate's [conventions](crate#conventions). Times are
//! host microseconds (`f64`); device times are turned into host times with
//! each board's [`ClockSync`].

use alloc::collections::VecDeque;
use alloc::vec::Vec;

use glam::Quat;

use crate::clock::{ClockSync, Exchange};
use crate::error::Error;
use crate::rotation::{canonical, check_quat};

/// How a [`Resampler`] treats time.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ResampleOptions {
    /// Two neighbours further apart than this (seconds) are a gap: no
    /// value between them (default 0.1, ten BNO055 samples).
    pub max_gap_s: f64,
    /// After the newest sample, its value is held this long (seconds),
    /// then there is none: no extrapolation (default 0.05).
    pub max_hold_s: f64,
    /// Samples kept (default 256): older ones are dropped first.
    pub capacity: usize,
}

impl Default for ResampleOptions {
    fn default() -> Self {
        Self {
            max_gap_s: 0.1,
            max_hold_s: 0.05,
            capacity: 256,
        }
    }
}

/// What became of one pushed sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Pushed {
    /// Kept.
    Accepted,
    /// Older than the newest kept sample: dropped and counted.
    OutOfOrder,
    /// The same time as the newest kept sample: dropped and counted.
    Duplicate,
    /// Not a usable quaternion or time: dropped and counted.
    Invalid,
}

/// One sensor's samples, and its orientation at any time.
///
/// Policy: samples must come in time order: an older or equal time is
/// dropped and counted, never a panic. Between two neighbours at most
/// `max_gap_s` apart, the orientation is their slerp (shortest path,
/// whatever their signs); across a longer gap there is none. Before the
/// first sample there is none; after the newest it is held for
/// `max_hold_s`, then there is none.
#[derive(Debug, Clone)]
pub struct Resampler {
    samples: VecDeque<(f64, Quat)>,
    options: ResampleOptions,
    /// Samples dropped as out of order.
    pub out_of_order: u64,
    /// Samples dropped as duplicates.
    pub duplicates: u64,
    /// Samples dropped as invalid.
    pub invalid: u64,
}

impl Resampler {
    /// An empty resampler.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Quat, stream::{Pushed, ResampleOptions, Resampler}};
    ///
    /// let mut r = Resampler::new(ResampleOptions::default());
    /// r.push(0.0, Quat::IDENTITY);
    /// r.push(10_000.0, Quat::from_rotation_z(0.2));
    /// assert_eq!(r.push(5_000.0, Quat::IDENTITY), Pushed::OutOfOrder);
    /// let mid = r.at(5_000.0).expect("between two samples");
    /// assert!(mid.angle_between(Quat::from_rotation_z(0.1)) < 1e-3);
    /// ```
    #[must_use]
    pub fn new(options: ResampleOptions) -> Self {
        Self {
            samples: VecDeque::with_capacity(options.capacity.min(1 << 16)),
            options,
            out_of_order: 0,
            duplicates: 0,
            invalid: 0,
        }
    }

    /// Adds a sample taken at host time `t_us`.
    ///
    /// # Example
    ///
    /// See [`Resampler::new`].
    pub fn push(&mut self, t_us: f64, q: Quat) -> Pushed {
        let Ok(q) = check_quat(q) else {
            self.invalid += 1;
            return Pushed::Invalid;
        };
        if !t_us.is_finite() {
            self.invalid += 1;
            return Pushed::Invalid;
        }
        if let Some(&(last, _)) = self.samples.back() {
            if t_us < last {
                self.out_of_order += 1;
                return Pushed::OutOfOrder;
            }
            // exactly the same timestamp: a duplicate, by definition
            #[allow(clippy::float_cmp)]
            if t_us == last {
                self.duplicates += 1;
                return Pushed::Duplicate;
            }
        }
        if self.samples.len() >= self.options.capacity.max(2) {
            self.samples.pop_front();
        }
        self.samples.push_back((t_us, q));
        Pushed::Accepted
    }

    /// The orientation at host time `t_us`, by the policy above.
    ///
    /// # Example
    ///
    /// See [`Resampler::new`].
    #[must_use]
    pub fn at(&self, t_us: f64) -> Option<Quat> {
        let (&(first, _), &(last, q_last)) = (self.samples.front()?, self.samples.back()?);
        if !(t_us >= first) {
            return None;
        }
        if t_us >= last {
            return (t_us - last <= self.options.max_hold_s * 1e6).then_some(q_last);
        }
        // The first sample after t (samples are in time order).
        let k = self.samples.partition_point(|&(t, _)| t <= t_us);
        let (t0, q0) = self.samples[k - 1];
        let (t1, q1) = self.samples[k];
        if t1 - t0 > self.options.max_gap_s * 1e6 {
            return None;
        }
        #[allow(clippy::cast_possible_truncation)]
        let s = ((t_us - t0) / (t1 - t0)) as f32;
        Some(canonical(q0.slerp(q1, s).normalize()))
    }

    /// The newest sample's time.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Quat, stream::{ResampleOptions, Resampler}};
    ///
    /// let mut r = Resampler::new(ResampleOptions::default());
    /// assert_eq!(r.newest_us(), None);
    /// r.push(42.0, Quat::IDENTITY);
    /// assert_eq!(r.newest_us(), Some(42.0));
    /// ```
    #[must_use]
    pub fn newest_us(&self) -> Option<f64> {
        self.samples.back().map(|&(t, _)| t)
    }
}

/// What a UI shows for one sensor of an [`Assembler`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SensorStatus {
    /// Samples received.
    pub received: u64,
    /// Samples lost, from gaps in the sequence numbers.
    pub lost: u64,
    /// Samples dropped: out of order, duplicate or invalid.
    pub dropped: u64,
    /// Samples that arrived too late for the frame they belonged to.
    pub late: u64,
    /// The sample rate seen over the last second, in Hz.
    pub rate_hz: f64,
    /// Host time since the newest sample, in seconds (infinite before the
    /// first).
    pub age_s: f64,
    /// Whether the board's clock has been synchronised.
    pub synced: bool,
}

/// One board: its samples, kept on its own clock (monotonic by nature, so
/// that a change of the clock estimate never reorders them), and the
/// clock's estimate to go between host and board time.
struct SensorStream {
    resampler: Resampler,
    clock: ClockSync,
    /// Before the first clock exchange: board time minus host arrival time
    /// of the newest sample (network delay included).
    unsynced_offset_us: Option<f64>,
    last_seq: Option<u32>,
    recent: VecDeque<f64>,
    status: SensorStatus,
}

impl SensorStream {
    fn host_to_device(&self, host_us: f64) -> Option<f64> {
        self.clock
            .host_to_device_us(host_us)
            .or_else(|| self.unsynced_offset_us.map(|o| host_us + o))
    }

    #[allow(clippy::cast_possible_truncation)]
    fn device_to_host(&self, device_us: f64) -> Option<f64> {
        self.clock
            .device_to_host_us(device_us as i64)
            .or_else(|| self.unsynced_offset_us.map(|o| device_us - o))
    }

    /// The newest sample's time, on the host clock.
    fn newest_host(&self) -> Option<f64> {
        self.resampler
            .newest_us()
            .and_then(|d| self.device_to_host(d))
    }
}

/// Many sensors' streams, each on its own clock and rate, into frames on
/// the host clock at one rate.
///
/// Samples go in with [`push_sample`](Assembler::push_sample) (device
/// times, turned into host times by each board's clock estimate, fed with
/// [`push_exchange`](Assembler::push_exchange)); frames come out with
/// [`next_frame`](Assembler::next_frame), each at `start + k / rate`, once
/// the host clock is `latency_s` past it and every sensor has a sample at or
/// after it (or has been silent longer than its `max_hold_s`), with every
/// sensor resampled to that time. A frame for which some sensor has no
/// value is skipped and counted in [`Assembler::frames_missed`].
pub struct Assembler {
    sensors: Vec<SensorStream>,
    period_us: f64,
    latency_us: f64,
    next_us: Option<f64>,
    /// Frames skipped because a sensor had no value.
    pub frames_missed: u64,
}

impl Assembler {
    /// An assembler for `n_sensors` sensors, frames at `rate_hz`, emitted
    /// `latency_s` behind the host clock (so that every sensor's samples
    /// around a frame time have arrived; 0.03 s suits Wi-Fi).
    ///
    /// # Errors
    ///
    /// [`Error::BadRate`] for a rate or latency that is not positive and
    /// finite.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Quat, stream::{Assembler, ResampleOptions}};
    ///
    /// let mut a = Assembler::new(2, 100.0, 0.02, ResampleOptions::default())?;
    /// for k in 0..50u32 {
    ///     let t = f64::from(k) * 10_000.0; // both boards at 100 Hz
    ///     a.push_sample(0, k, t as u64, Quat::IDENTITY, t)?;
    ///     a.push_sample(1, k, t as u64 + 3_000, Quat::IDENTITY, t)?; // a clock 3 ms ahead
    /// }
    /// let mut frame = [Quat::NAN; 2];
    /// let t = a.next_frame(400_000.0, &mut frame).expect("a frame is due");
    /// assert!(t <= 380_000.0 && frame.iter().all(|q| q.is_normalized()));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn new(
        n_sensors: usize,
        rate_hz: f64,
        latency_s: f64,
        options: ResampleOptions,
    ) -> Result<Self, Error> {
        if !(rate_hz.is_finite() && rate_hz > 0.0 && latency_s.is_finite() && latency_s >= 0.0) {
            return Err(Error::BadRate);
        }
        let sensors = (0..n_sensors)
            .map(|_| SensorStream {
                resampler: Resampler::new(options),
                clock: ClockSync::new(),
                unsynced_offset_us: None,
                last_seq: None,
                recent: VecDeque::new(),
                status: SensorStatus {
                    age_s: f64::INFINITY,
                    ..SensorStatus::default()
                },
            })
            .collect();
        Ok(Self {
            sensors,
            period_us: 1e6 / rate_hz,
            latency_us: latency_s * 1e6,
            next_us: None,
            frames_missed: 0,
        })
    }

    fn stream(&mut self, sensor: usize) -> Result<&mut SensorStream, Error> {
        let n_sensors = self.sensors.len();
        self.sensors
            .get_mut(sensor)
            .ok_or(Error::NoSuchSensor { sensor, n_sensors })
    }

    /// A clock-synchronisation exchange with board `sensor`.
    ///
    /// # Errors
    ///
    /// [`Error::NoSuchSensor`]; [`Error::BadExchange`] for impossible
    /// timestamps.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{clock::Exchange, stream::{Assembler, ResampleOptions}};
    ///
    /// let mut a = Assembler::new(1, 100.0, 0.02, ResampleOptions::default())?;
    /// a.push_exchange(0, Exchange { host_send_us: 0, device_receive_us: 5_010, device_send_us: 5_020, host_receive_us: 30 })?;
    /// assert!(a.status(0)?.synced);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn push_exchange(&mut self, sensor: usize, e: Exchange) -> Result<(), Error> {
        let s = self.stream(sensor)?;
        s.clock.push(e)?;
        s.status.synced = true;
        Ok(())
    }

    /// One sample of board `sensor`: its sequence number, its device time,
    /// the quaternion, and the host time it arrived (used as its time until
    /// the board's clock is synchronised).
    ///
    /// # Errors
    ///
    /// [`Error::NoSuchSensor`]. Everything else about a sample (order,
    /// duplicates, validity, lateness, losses) is counted in its
    /// [`SensorStatus`], not refused.
    ///
    /// # Example
    ///
    /// See [`Assembler::new`].
    #[allow(clippy::cast_precision_loss)]
    pub fn push_sample(
        &mut self,
        sensor: usize,
        seq: u32,
        device_time_us: u64,
        q: Quat,
        host_receive_us: f64,
    ) -> Result<(), Error> {
        // Frames up to this time have gone out: a sample before it is late.
        let emitted_until = self.next_us.map(|n| n - self.period_us);
        let s = self.stream(sensor)?;
        s.status.received += 1;
        if let Some(last) = s.last_seq {
            let gap = seq.wrapping_sub(last);
            if gap > 1 && gap < u32::MAX / 2 {
                s.status.lost += u64::from(gap - 1);
            }
        }
        s.last_seq = Some(seq);
        #[allow(clippy::cast_precision_loss)]
        let device_us = device_time_us as f64;
        if !s.status.synced {
            s.unsynced_offset_us = Some(device_us - host_receive_us);
        }
        if s.device_to_host(device_us)
            .zip(emitted_until)
            .is_some_and(|(t, e)| t < e)
        {
            s.status.late += 1;
        }
        // Kept on the board's own clock: only a real reordering or a repeat
        // of the board's timestamps is dropped.
        if s.resampler.push(device_us, q) != Pushed::Accepted {
            s.status.dropped += 1;
            return Ok(());
        }
        s.recent.push_back(device_us);
        while s.recent.front().is_some_and(|&f| f < device_us - 1e6) {
            s.recent.pop_front();
        }
        s.status.rate_hz = s.recent.len() as f64;
        Ok(())
    }

    /// The next frame, if the host clock `now_us` is far enough past it:
    /// every sensor's orientation at the frame's time, into `frame` (one
    /// per sensor). Returns the frame's host time. Frames in which a sensor
    /// has no value are skipped (and counted).
    ///
    /// # Example
    ///
    /// See [`Assembler::new`].
    pub fn next_frame(&mut self, now_us: f64, frame: &mut [Quat]) -> Option<f64> {
        if frame.len() != self.sensors.len() {
            return None;
        }
        if self.next_us.is_none() {
            // Start at the newest time every sensor has reached.
            let start = self
                .sensors
                .iter()
                .map(|s| {
                    let &(first, _) = s.resampler.samples.front()?;
                    s.device_to_host(first)
                })
                .try_fold(f64::MIN, |m, t| t.map(|t| m.max(t)))?;
            self.next_us = Some(start);
        }
        loop {
            let t = self.next_us?;
            let ready_until = now_us - self.latency_us;
            if t > ready_until {
                return None;
            }
            // Wait while a sensor has nothing at or after t yet but may still
            // send it (a late or lost sample): until its hold has run out.
            let waiting = self.sensors.iter().any(|s| {
                s.newest_host().is_some_and(|newest| {
                    newest < t && ready_until < newest + s.resampler.options.max_hold_s * 1e6
                })
            });
            if waiting {
                return None;
            }
            self.next_us = Some(t + self.period_us);
            let mut complete = true;
            for (slot, s) in frame.iter_mut().zip(&self.sensors) {
                match s.host_to_device(t).and_then(|d| s.resampler.at(d)) {
                    Some(q) => *slot = q,
                    None => complete = false,
                }
            }
            if complete {
                return Some(t);
            }
            self.frames_missed += 1;
        }
    }

    /// Sensor `sensor`'s status at host time `now_us`.
    ///
    /// # Errors
    ///
    /// [`Error::NoSuchSensor`].
    ///
    /// # Example
    ///
    /// See [`Assembler::push_exchange`].
    pub fn status(&self, sensor: usize) -> Result<SensorStatus, Error> {
        let s = self.sensors.get(sensor).ok_or(Error::NoSuchSensor {
            sensor,
            n_sensors: self.sensors.len(),
        })?;
        let mut status = s.status;
        status.dropped = s.resampler.out_of_order + s.resampler.duplicates + s.resampler.invalid;
        Ok(status)
    }

    /// As [`Assembler::status`], with `age_s` measured at host time `now_us`.
    ///
    /// # Errors
    ///
    /// [`Error::NoSuchSensor`].
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Quat, stream::{Assembler, ResampleOptions}};
    ///
    /// let mut a = Assembler::new(1, 100.0, 0.02, ResampleOptions::default())?;
    /// a.push_sample(0, 0, 0, Quat::IDENTITY, 1_000.0)?;
    /// assert!((a.status_at(0, 251_000.0)?.age_s - 0.25).abs() < 1e-9);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn status_at(&self, sensor: usize, now_us: f64) -> Result<SensorStatus, Error> {
        let mut status = self.status(sensor)?;
        if let Some(t) = self.sensors[sensor].newest_host() {
            status.age_s = (now_us - t) / 1e6;
        }
        Ok(status)
    }
}
