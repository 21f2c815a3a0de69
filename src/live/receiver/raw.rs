//! A raw board's filter (feature `fusion`): its raw samples (wire kind 5)
//! put back in sequence order, gaps filled, and fused by VQF into
//! `glob_from_sensor` at each sample's device time.
//!
//! A filter integrates every gyroscope sample at its fixed rate, so it must
//! take them in order, once each. Samples are held up to
//! [`ReceiverOptions::raw_hold_s`] (or [`HOLD`] of them) for a late one to
//! arrive; then the gap is filled: each missing sample is the linear
//! interpolation of its neighbours (counted in `filled`). A gap longer than
//! [`MAX_FILL_S`] (or [`MAX_FILL`] samples) cannot be filled honestly: the
//! filter restarts (counted in `fusion_restarts`). A sample that arrives after the filter has gone
//! past its number is dropped (counted in `unfused`).
//!
//! The filter's rate is the board's own period, the median interval of its
//! sample times per sequence number (its hello's nominal rate where that
//! is within 2 % of it, so exact); until it is known the samples wait.

use alloc::format;

use glam::{Quat, Vec3};

use crate::fusion::{Fusion, FusionOptions};
use crate::live::wire::RawReading;

/// How many raw samples a board's filter holds for a late one, at most.
pub const HOLD: usize = 16;

/// The longest gap in a raw board's samples that is filled by
/// interpolation, seconds; after a longer one the filter restarts.
pub const MAX_FILL_S: f64 = 0.5;

/// The most samples one gap's fill feeds the filter, whatever the board's
/// rate: a hostile board claiming a high rate cannot make one packet cost
/// more than this many filter steps (about 0.25 ms).
pub const MAX_FILL: u32 = 512;

/// How many recent samples' accelerations and rates are kept for the
/// frames (0.64 s at 100 Hz, more than a frame's latency and hold).
const RECENT: usize = 64;

/// One raw sample waiting for its turn.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Held {
    pub(crate) seq: u32,
    pub(crate) device_us: f64,
    pub(crate) arrived_us: u64,
    pub(crate) reading: RawReading,
    /// Whether its orientation goes into frames (the board's clock was
    /// established when it arrived); before, it only feeds the filter.
    pub(crate) to_frames: bool,
}

/// One fused sample, for the board's resampler.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Released {
    pub(crate) device_us: f64,
    pub(crate) glob_from_sensor: Quat,
    pub(crate) to_frames: bool,
}

/// What a release did, for the board's counters.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Tally {
    pub(crate) filled: u64,
    pub(crate) restarts: u64,
    pub(crate) unfused: u64,
}

pub(crate) struct RawStage {
    filter: Option<Fusion>,
    /// Samples fed to the filter since it was made (its time, for its
    /// checks).
    fed: u64,
    next_seq: Option<u32>,
    /// One more place than [`HOLD`], so that a sample is always taken
    /// before the hold is released.
    held: [Option<Held>; HOLD + 1],
    /// The last sample fed, real or filled.
    last: Option<RawReading>,
    /// Whether the board has sent a magnetometer this boot: its
    /// orientation is then the 9D one.
    pub(crate) nine_d: bool,
    /// Its hello's nominal rate this boot.
    pub(crate) hello_rate_hz: Option<u16>,
    /// Recent (device µs, specific force, rate) in sequence order.
    recent: [(f64, Vec3, Vec3); RECENT],
    n_recent: usize,
}

impl RawStage {
    pub(crate) fn new() -> Self {
        Self {
            filter: None,
            fed: 0,
            next_seq: None,
            held: [None; HOLD + 1],
            last: None,
            nine_d: false,
            hello_rate_hz: None,
            recent: [(0.0, Vec3::ZERO, Vec3::ZERO); RECENT],
            n_recent: 0,
        }
    }

    /// Whether samples wait in the hold (else a release has nothing to
    /// do).
    pub(crate) fn holds_any(&self) -> bool {
        self.held.iter().any(Option::is_some)
    }

    /// Whether the filter waits for the board's rate (only then does a
    /// release need the measured period).
    pub(crate) fn needs_rate(&self) -> bool {
        self.filter.is_none()
    }

    /// Takes a sample into the hold; `false` if the filter has gone past
    /// its number (dropped: the caller counts it).
    pub(crate) fn admit(&mut self, h: Held) -> bool {
        let next = *self.next_seq.get_or_insert(h.seq);
        let repeated = self.held.iter().flatten().any(|k| k.seq == h.seq);
        if repeated || next.wrapping_sub(h.seq).wrapping_sub(1) < u32::MAX / 2 {
            return false;
        }
        self.nine_d |= h.reading.mag_ut.is_some();
        if let Some(slot) = self.held.iter_mut().find(|s| s.is_none()) {
            *slot = Some(h);
        }
        true
    }

    /// After a step of the board's clock: what is held is of the old
    /// timeline; it feeds the filter, and no frame.
    pub(crate) fn forget_frames(&mut self) {
        for h in self.held.iter_mut().flatten() {
            h.to_frames = false;
        }
        self.n_recent = 0;
    }

    /// The filter's rate from the board's measured period (µs) and its
    /// hello.
    fn rate_hz(&self, period_us: Option<f64>) -> Option<f64> {
        let measured = 1e6 / period_us.filter(|p| p.is_finite() && *p > 0.0)?;
        Some(match self.hello_rate_hz.map(f64::from) {
            Some(h) if (h - measured).abs() <= 0.02 * measured => h,
            _ => measured,
        })
    }

    fn feed(&mut self, reading: &RawReading) -> Option<Quat> {
        let filter = self.filter.as_mut()?;
        #[allow(clippy::cast_precision_loss)]
        let t_s = self.fed as f64 / filter.rate_hz();
        let d = |v: Vec3| v.as_dvec3();
        // checked finite at arrival; the time is the filter's own count
        filter
            .update(
                t_s,
                d(reading.gyr_rad_s),
                d(reading.acc_m_s2),
                reading.mag_ut.map(d),
            )
            .ok()?;
        self.fed += 1;
        self.last = Some(*reading);
        let q = if self.nine_d {
            filter.quat_9d()
        } else {
            filter.quat_6d()
        };
        Some(q.as_quat().normalize())
    }

    fn held_count(&self) -> usize {
        self.held.iter().flatten().count()
    }

    /// Feeds the filter every held sample whose turn has come at host time
    /// `now_us`, in sequence order, filling gaps whose hold (`hold_us`) has
    /// passed; each fused sample goes to `out`.
    pub(crate) fn release(
        &mut self,
        now_us: u64,
        hold_us: u64,
        period_us: Option<f64>,
        options: &FusionOptions,
        board: u16,
        out: &mut impl FnMut(Released),
    ) -> Tally {
        let mut tally = Tally::default();
        loop {
            let count = self.held_count();
            let Some(next) = self.next_seq.filter(|_| count > 0) else {
                break;
            };
            if self.filter.is_none() {
                if let Some(rate) = self.rate_hz(period_us) {
                    self.filter = Fusion::new(&format!("board {board}"), rate, options).ok();
                    self.fed = 0;
                }
                if self.filter.is_none() {
                    if count < HOLD {
                        break;
                    }
                    // no rate yet and no room: the oldest goes
                    if let Some(k) = self.nearest(next) {
                        let dropped = self.held[k].take();
                        self.next_seq = dropped.map(|h| h.seq.wrapping_add(1));
                        tally.unfused += 1;
                    }
                    continue;
                }
            }
            if let Some(k) = self
                .held
                .iter()
                .position(|h| h.is_some_and(|h| h.seq == next))
                && let Some(h) = self.held[k].take()
            {
                self.next_seq = Some(next.wrapping_add(1));
                if let Some(q) = self.feed(&h.reading) {
                    self.remember(&h);
                    out(Released {
                        device_us: h.device_us,
                        glob_from_sensor: q,
                        to_frames: h.to_frames,
                    });
                }
                continue;
            }
            let oldest = self.held.iter().flatten().map(|h| h.arrived_us).min();
            let due = count >= HOLD || oldest.is_some_and(|t| now_us >= t.saturating_add(hold_us));
            let Some(k) = self.nearest(next).filter(|_| due) else {
                break;
            };
            let Some(h) = self.held[k] else { break };
            let gap = h.seq.wrapping_sub(next);
            let rate = self.filter.as_ref().map_or(100.0, Fusion::rate_hz);
            if gap > MAX_FILL || f64::from(gap) > MAX_FILL_S * rate {
                // too long to fill: a new filter from this sample on
                self.filter = Fusion::new(&format!("board {board}"), rate, options).ok();
                self.fed = 0;
                self.last = None;
                tally.restarts += 1;
            } else {
                let before = self.last.unwrap_or(h.reading);
                for j in 1..=gap {
                    let f = j as f32 / (gap + 1) as f32;
                    let lerp = |a: Vec3, b: Vec3| a.lerp(b, f);
                    let filled = RawReading {
                        acc_m_s2: lerp(before.acc_m_s2, h.reading.acc_m_s2),
                        gyr_rad_s: lerp(before.gyr_rad_s, h.reading.gyr_rad_s),
                        mag_ut: before.mag_ut.zip(h.reading.mag_ut).map(|(a, b)| lerp(a, b)),
                    };
                    let _ = self.feed(&filled);
                }
                tally.filled += u64::from(gap);
            }
            self.next_seq = Some(h.seq);
        }
        tally
    }

    /// The held sample next in sequence after `next`.
    fn nearest(&self, next: u32) -> Option<usize> {
        (0..self.held.len())
            .filter(|&k| self.held[k].is_some())
            .min_by_key(|&k| self.held[k].map_or(u32::MAX, |h| h.seq.wrapping_sub(next)))
    }

    fn remember(&mut self, h: &Held) {
        self.recent[self.n_recent % RECENT] =
            (h.device_us, h.reading.acc_m_s2, h.reading.gyr_rad_s);
        self.n_recent += 1;
    }

    /// The specific force and the rate at device time `device_us`,
    /// interpolated between the fused samples around it; the nearest
    /// within `reach_us` of either end.
    pub(crate) fn vectors_at(&self, device_us: f64, reach_us: f64) -> Option<(Vec3, Vec3)> {
        let n = self.n_recent.min(RECENT);
        let start = self.n_recent - n;
        let at = |j: usize| self.recent[(start + j) % RECENT];
        // in sequence order, so in time order: from the newest back to
        // the first at or before the time (a frame's is a few back)
        let mut before: Option<(f64, Vec3, Vec3)> = None;
        let mut after: Option<(f64, Vec3, Vec3)> = None;
        for j in (0..n).rev() {
            let s = at(j);
            if s.0 >= device_us {
                after = Some(s);
            }
            if s.0 <= device_us {
                before = Some(s);
                break;
            }
        }
        match (before, after) {
            (Some(b), Some(a)) if a.0 > b.0 => {
                #[allow(clippy::cast_possible_truncation)]
                let f = ((device_us - b.0) / (a.0 - b.0)) as f32;
                Some((b.1.lerp(a.1, f), b.2.lerp(a.2, f)))
            }
            (Some(s), _) | (None, Some(s)) => {
                ((s.0 - device_us).abs() <= reach_us).then_some((s.1, s.2))
            }
            (None, None) => None,
        }
    }
}
