//! One sensor's timestamped samples, and its orientation at any time: the
//! resampling by slerp that [`Receiver`](crate::live::receiver::Receiver) uses to
//! put every board onto the frame times of the host clock, and that the
//! readers of recordings whose sensors have their own clocks use too.
//!
//! Frames follow the crate's [conventions](crate#conventions). Times are
//! microseconds of whichever clock the caller keeps the samples on (the
//! receiver keeps each board's on the board's own clock, which never runs
//! backwards, so that a change of the clock estimate never reorders them).

use alloc::collections::VecDeque;
use alloc::vec::Vec;

use glam::Quat;

use crate::math::rotation::{canonical, check_quat};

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
    /// Samples kept at most (default 8192): when full, the oldest is
    /// dropped (and counted) to make room. The receiver prunes what its
    /// frames no longer need, so this is only reached by a board sending
    /// faster than `capacity / (latency + hold)`.
    pub capacity: usize,
}

/// [`ResampleOptions::max_gap_s`]'s default, seconds: the longest gap
/// interpolated across (the SlimeVR frames' too).
pub const DEFAULT_MAX_GAP_S: f64 = 0.1;

/// The rate of samples at `times_s` (seconds, in order), Hz: one over
/// their mean interval, pauses left out (intervals over four times the
/// mean of the others, found in three passes); `None` for fewer than two
/// distinct times. The mean, not the median: samples stamped at their
/// arrival come in bunches (two read at once, then a longer wait), whose
/// median interval is off, and so is jitter's. Not rounded:
/// [`formats::open::rate_hz`](crate::formats::open::rate_hz) rounds it to
/// a whole Hz for the readers; a filter at a fixed rate takes it as it is.
///
/// # Example
///
/// ```
/// use mimu_calib::resample::mean_rate_hz;
///
/// // 285.7 Hz (BROAD's), with 0.1 ms of jitter
/// let times: Vec<f64> = (0..1000)
///     .map(|k| f64::from(k) / 285.714 + [0.0, 1e-4, -1e-4][k as usize % 3])
///     .collect();
/// assert!((mean_rate_hz(&times).unwrap() - 285.714).abs() < 0.05);
/// assert_eq!(mean_rate_hz(&[1.0, 1.0]), None);
/// ```
#[must_use]
pub fn mean_rate_hz(times_s: &[f64]) -> Option<f64> {
    let steps: Vec<f64> = times_s
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| d.is_finite() && *d > 0.0)
        .collect();
    if steps.is_empty() {
        return None;
    }
    #[allow(clippy::cast_precision_loss)]
    let mean_below = |limit: f64| {
        let kept = steps.iter().filter(|d| **d <= limit);
        let n = kept.clone().count();
        (n > 0).then(|| kept.sum::<f64>() / n as f64)
    };
    let mut step = mean_below(f64::INFINITY)?;
    for _ in 0..3 {
        step = mean_below(4.0 * step).unwrap_or(step);
    }
    Some(1.0 / step)
}

impl Default for ResampleOptions {
    fn default() -> Self {
        Self {
            max_gap_s: DEFAULT_MAX_GAP_S,
            max_hold_s: 0.05,
            capacity: 8192,
        }
    }
}

/// What became of one pushed sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Pushed {
    /// Kept, after the newest.
    Accepted,
    /// Kept, in its place among older samples (it arrived out of order).
    Reordered,
    /// Older than the oldest kept sample: dropped and counted.
    OutOfOrder,
    /// The same time as a kept sample: dropped and counted.
    Duplicate,
    /// Not a usable quaternion or time: dropped and counted.
    Invalid,
}

/// One sensor's samples, and its orientation at any time.
///
/// Policy: samples are kept in time order; one that arrives late is put in
/// its place, unless it is older than every kept sample (then it is dropped
/// and counted, never a panic). Between two neighbours at most `max_gap_s`
/// apart, the orientation is their slerp (shortest path, whatever their
/// signs); across a longer gap there is none. Before the first sample
/// there is none; after the newest it is held for `max_hold_s`, then there
/// is none.
#[derive(Debug, Clone)]
pub struct Resampler {
    samples: VecDeque<(f64, Quat)>,
    options: ResampleOptions,
    /// Samples dropped as older than every kept one.
    pub out_of_order: u64,
    /// Samples dropped as duplicates.
    pub duplicates: u64,
    /// Samples dropped as invalid.
    pub invalid: u64,
    /// Samples dropped to make room in a full buffer.
    pub overflowed: u64,
}

impl Resampler {
    /// An empty resampler.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Quat, resample::{Pushed, ResampleOptions, Resampler}};
    ///
    /// let mut r = Resampler::new(ResampleOptions::default());
    /// r.push(0.0, Quat::IDENTITY);
    /// r.push(10_000.0, Quat::from_rotation_z(0.2));
    /// assert_eq!(r.push(-5_000.0, Quat::IDENTITY), Pushed::OutOfOrder);
    /// let mid = r.at(5_000.0).expect("between two samples");
    /// assert!(mid.angle_between(Quat::from_rotation_z(0.1)) < 1e-3);
    /// ```
    #[must_use]
    pub fn new(options: ResampleOptions) -> Self {
        Self {
            samples: VecDeque::new(),
            options,
            out_of_order: 0,
            duplicates: 0,
            invalid: 0,
            overflowed: 0,
        }
    }

    /// The options.
    #[must_use]
    pub fn options(&self) -> &ResampleOptions {
        &self.options
    }

    /// Adds a sample taken at time `t_us`.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Quat, resample::{Pushed, ResampleOptions, Resampler}};
    ///
    /// let mut r = Resampler::new(ResampleOptions::default());
    /// assert_eq!(r.push(0.0, Quat::IDENTITY), Pushed::Accepted);
    /// assert_eq!(r.push(20_000.0, Quat::IDENTITY), Pushed::Accepted);
    /// assert_eq!(r.push(10_000.0, Quat::IDENTITY), Pushed::Reordered); // late, but in its place
    /// assert_eq!(r.push(10_000.0, Quat::IDENTITY), Pushed::Duplicate);
    /// assert_eq!(r.len(), 3);
    /// ```
    pub fn push(&mut self, t_us: f64, q: Quat) -> Pushed {
        let Ok(q) = check_quat(q) else {
            self.invalid += 1;
            return Pushed::Invalid;
        };
        self.push_unit(t_us, q)
    }

    /// As [`Resampler::push`], for a quaternion already checked and
    /// normalised ([`check_quat`]): the receiver checks each sample once.
    pub(crate) fn push_unit(&mut self, t_us: f64, q: Quat) -> Pushed {
        if !t_us.is_finite() {
            self.invalid += 1;
            return Pushed::Invalid;
        }
        // Where it goes: after every sample at or before it.
        let k = match self.samples.back() {
            Some(&(last, _)) if t_us > last => self.samples.len(),
            None => 0,
            Some(_) => self.samples.partition_point(|&(t, _)| t < t_us),
        };
        #[allow(clippy::float_cmp)] // the very same timestamp: a duplicate by definition
        if self.samples.get(k).is_some_and(|&(t, _)| t == t_us) {
            self.duplicates += 1;
            return Pushed::Duplicate;
        }
        if k == 0 && !self.samples.is_empty() {
            self.out_of_order += 1;
            return Pushed::OutOfOrder;
        }
        let mut k = k;
        if self.samples.len() >= self.options.capacity.max(2) {
            self.samples.pop_front();
            self.overflowed += 1;
            k = k.saturating_sub(1);
        }
        if k == self.samples.len() {
            self.samples.push_back((t_us, q));
            Pushed::Accepted
        } else {
            self.samples.insert(k, (t_us, q));
            Pushed::Reordered
        }
    }

    /// The orientation at time `t_us`, by the policy above.
    ///
    /// # Example
    ///
    /// See [`Resampler::new`].
    #[must_use]
    pub fn at(&self, t_us: f64) -> Option<Quat> {
        self.sample_at(t_us).map(|(q, _)| q)
    }

    /// The orientation at time `t_us`, by the policy above, and how long
    /// it has been held past the newest sample (0 between two samples), in
    /// the same unit as `t_us`.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Quat, resample::{ResampleOptions, Resampler}};
    ///
    /// let mut r = Resampler::new(ResampleOptions::default());
    /// r.push(0.0, Quat::IDENTITY);
    /// r.push(10_000.0, Quat::IDENTITY);
    /// assert_eq!(r.sample_at(5_000.0), Some((Quat::IDENTITY, 0.0)));
    /// assert_eq!(r.sample_at(30_000.0), Some((Quat::IDENTITY, 20_000.0)));
    /// ```
    #[must_use]
    pub fn sample_at(&self, t_us: f64) -> Option<(Quat, f64)> {
        let (&(first, _), &(last, q_last)) = (self.samples.front()?, self.samples.back()?);
        if !(t_us >= first) {
            return None;
        }
        if t_us >= last {
            let held = t_us - last;
            return (held <= self.options.max_hold_s * 1e6).then_some((q_last, held));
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
        Some((canonical(q0.slerp(q1, s).normalize()), 0.0))
    }

    /// Drops the samples that no time at or after `t_us` needs: all before
    /// it but the last.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Quat, resample::{ResampleOptions, Resampler}};
    ///
    /// let mut r = Resampler::new(ResampleOptions::default());
    /// for k in 0..10 {
    ///     r.push(f64::from(k) * 10_000.0, Quat::IDENTITY);
    /// }
    /// r.prune_before(45_000.0);
    /// assert_eq!(r.len(), 6); // 40 000 (still needed for 45 000) to 90 000
    /// assert!(r.at(45_000.0).is_some());
    /// ```
    pub fn prune_before(&mut self, t_us: f64) {
        let k = self.samples.partition_point(|&(t, _)| t <= t_us);
        if k > 1 {
            self.samples.drain(..k - 1);
        }
    }

    /// The time of the first kept sample after `t_us`.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Quat, resample::{ResampleOptions, Resampler}};
    ///
    /// let mut r = Resampler::new(ResampleOptions::default());
    /// r.push(10.0, Quat::IDENTITY);
    /// r.push(20.0, Quat::IDENTITY);
    /// assert_eq!((r.first_after(10.0), r.first_after(5.0), r.first_after(20.0)), (Some(20.0), Some(10.0), None));
    /// ```
    #[must_use]
    pub fn first_after(&self, t_us: f64) -> Option<f64> {
        let k = self.samples.partition_point(|&(t, _)| t <= t_us);
        self.samples.get(k).map(|&(t, _)| t)
    }

    /// Forgets every sample (the counters stay).
    pub fn clear(&mut self) {
        self.samples.clear();
    }

    /// How many samples are kept.
    #[must_use]
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// Whether no sample is kept.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// The oldest kept sample's time.
    #[must_use]
    pub fn oldest_us(&self) -> Option<f64> {
        self.samples.front().map(|&(t, _)| t)
    }

    /// The newest sample's time.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Quat, resample::{ResampleOptions, Resampler}};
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
