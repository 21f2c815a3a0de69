//! One board as the receiver keeps it: its binding, clock, samples,
//! sequence window, sample timing (steps between exchanges) and
//! challenges.

use core::net::SocketAddr;

use crate::live::clock::ClockSync;
use crate::math::resample::Resampler;

use super::types::*;

/// How many sync requests to one board may await an answer at once.
pub(crate) const OUTSTANDING: usize = 4;

/// The sequence window of one boot: which of the last [`REORDER_WINDOW`]
/// numbers have arrived.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct SeqWindow {
    /// The highest number seen.
    pub(crate) top: Option<u32>,
    /// Bit `i`: number `top - i` has arrived.
    pub(crate) seen: u128,
}

pub(crate) enum SeqCheck {
    New { lost: u64, reordered: bool },
    Duplicate,
    TooOld,
}

impl SeqWindow {
    /// Whether `seq` is within the window's reach (before its first, any
    /// number is).
    pub(crate) fn near(&self, seq: u32) -> bool {
        self.top.is_none_or(|top| {
            seq.wrapping_sub(top) < REORDER_WINDOW || top.wrapping_sub(seq) < REORDER_WINDOW
        })
    }

    /// Records a number that arrived but cannot be used, so that it is not
    /// later counted lost, if it is near enough not to move the window far.
    pub(crate) fn record_unusable(&mut self, seq: u32) -> u64 {
        if !self.near(seq) {
            return 0;
        }
        match self.check(seq) {
            SeqCheck::New { lost, .. } => lost,
            SeqCheck::Duplicate | SeqCheck::TooOld => 0,
        }
    }

    pub(crate) fn check(&mut self, seq: u32) -> SeqCheck {
        let Some(top) = self.top else {
            // Numbers before the first are not ours to count.
            self.top = Some(seq);
            self.seen = u128::MAX;
            return SeqCheck::New {
                lost: 0,
                reordered: false,
            };
        };
        let ahead = seq.wrapping_sub(top);
        if ahead == 0 {
            return SeqCheck::Duplicate;
        }
        if ahead < u32::MAX / 2 {
            // Newer: the window slides by `ahead`; the numbers that leave it
            // without having arrived are lost.
            let lost = if ahead >= 128 {
                u64::from(self.seen.count_zeros()) + u64::from(ahead - 128)
            } else {
                let leaving = self.seen >> (128 - ahead);
                u64::from(ahead - leaving.count_ones())
            };
            self.seen = if ahead >= 128 { 0 } else { self.seen << ahead };
            self.seen |= 1;
            self.top = Some(seq);
            return SeqCheck::New {
                lost,
                reordered: false,
            };
        }
        let behind = top.wrapping_sub(seq);
        if behind >= REORDER_WINDOW {
            return SeqCheck::TooOld;
        }
        let bit = 1u128 << behind;
        if self.seen & bit != 0 {
            return SeqCheck::Duplicate;
        }
        self.seen |= bit;
        SeqCheck::New {
            lost: 0,
            reordered: true,
        }
    }
}

#[derive(Debug, Clone, Copy)]
pub(crate) struct Request {
    pub(crate) id: u32,
    pub(crate) boot: u32,
    pub(crate) to: SocketAddr,
    pub(crate) t1_us: u64,
}

/// A binding that waits for its challenge (keyed mode).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Pending {
    pub(crate) source: SocketAddr,
    pub(crate) boot: u32,
    /// The request sent to it, and when, once sent.
    pub(crate) request: Option<(u32, u64)>,
    /// Challenges sent so far: after [`CHALLENGES`] unanswered, the
    /// binding is forgotten.
    pub(crate) tries: u8,
}

/// How many challenges a would-be binding gets before it is forgotten.
pub(crate) const CHALLENGES: u8 = 3;

/// How many sources may await a challenge for one board at once.
pub(crate) const CANDIDATES: usize = 4;

/// The exchanges a board's clock filter holds ([`ClockSync`]'s default).
pub(crate) const CLOCK_WINDOW: usize = 32;

/// How many recent sample intervals give a board's period.
pub(crate) const PERIODS: usize = 16;

/// A board's sample times against its sequence numbers: the evidence of a
/// clock step between exchanges. A board stamps its samples with its own
/// clock at a steady period, so `device time - seq · period` stays put
/// while its clock does; a step moves it by the step.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Timing {
    /// The newest sample in sequence order: (seq, device time, µs).
    pub(crate) last: Option<(u32, f64)>,
    /// Recent intervals per sequence number, µs.
    pub(crate) periods: [f64; PERIODS],
    pub(crate) n_periods: usize,
    pub(crate) next_period: usize,
    /// Recent in-order samples (seq, device µs), to anchor at an exchange.
    pub(crate) recent: [(u32, f64); 8],
    pub(crate) n_recent: usize,
    /// The anchor: (seq, device µs, period µs), set at an exchange.
    pub(crate) anchor: Option<(u32, f64, f64)>,
    /// The largest `|device - anchor - (seq - anchor seq) · period|` since
    /// the anchor, µs: how far the board's clock may have stepped since
    /// its last exchange. Added to every value's time bound.
    pub(crate) moved_us: f64,
    /// What moved before the last exchanges, µs: a step too small to be
    /// flagged leaves the clock's window mixed until its exchanges from
    /// before the step have left it, so it stays in the bound until then.
    pub(crate) carried_us: f64,
    /// Exchanges left before `carried_us` is dropped.
    pub(crate) carried_for: usize,
    /// The period and the step tolerance, µs, recomputed every 8 intervals
    /// kept (a median of 16 per sample cost 67 ns of the receiver's 210).
    pub(crate) gauge: Option<(f64, f64)>,
    /// Intervals kept since the gauge was computed.
    pub(crate) kept_since_gauge: u8,
    /// Intervals in a row far shorter than the period ([`BURST`]): two or
    /// more are a burst (the samples go on to the buffer, which shows it
    /// overflowing: too fast), one followed by a normal one a step back
    /// by less than a period.
    pub(crate) short: u32,
}

/// An interval per sample shorter than this share of the period is far
/// too soon: a burst, or a step back ([`Timing::sample`]).
const BURST: f64 = 0.25;

impl Timing {
    /// What a value's time bound gains from the board's sample times, µs.
    pub(crate) fn widening_us(&self) -> f64 {
        self.moved_us + self.carried_us
    }
}

impl Timing {
    /// The board's period, µs: the median of the recent intervals, once
    /// there are four.
    pub(crate) fn period_us(&self) -> Option<f64> {
        if self.n_periods < 4 {
            return None;
        }
        let mut p = self.periods;
        let p = &mut p[..self.n_periods];
        p.sort_unstable_by(f64::total_cmp);
        Some(p[self.n_periods / 2])
    }

    /// The largest deviation of the recent intervals from `period_us`.
    pub(crate) fn spread_us(&self, period_us: f64) -> f64 {
        self.periods[..self.n_periods]
            .iter()
            .map(|p| (p - period_us).abs())
            .fold(0.0, f64::max)
    }

    /// The period and the step tolerance ([`step_tolerance_us`]), µs: from
    /// the recent intervals, recomputed once 8 more have been kept.
    pub(crate) fn gauge(&mut self) -> Option<(f64, f64)> {
        if self.gauge.is_none() || self.kept_since_gauge >= 8 {
            self.gauge = self
                .period_us()
                .map(|p| (p, step_tolerance_us(self.spread_us(p))));
            self.kept_since_gauge = 0;
        }
        self.gauge
    }

    /// A sample newer in sequence than every one before: returns whether
    /// its time shows a step (back in time against a newer number, or an
    /// interval further than the tolerance from the period; see
    /// [`Timing::gauge`]). An interval far shorter than the period
    /// ([`BURST`]) is not one yet: in a run of two or more it is a burst
    /// (200 kHz from a board of 100 Hz: the buffer overflows, and says
    /// so); alone, followed by a normal one, it was a step back by less
    /// than a period, flagged then.
    pub(crate) fn sample(&mut self, seq: u32, device_us: f64) -> bool {
        let mut step = false;
        if let Some((last_seq, last_us)) = self.last {
            let k = seq.wrapping_sub(last_seq);
            let interval = device_us - last_us;
            if !(interval > 0.0) {
                step = true;
            } else if k <= 8 {
                let per = interval / f64::from(k);
                match self.gauge() {
                    Some((p, _)) if per < BURST * p => self.short += 1,
                    Some((p, tolerance)) if (per - p).abs() * f64::from(k) > tolerance => {
                        step = true;
                        self.short = 0;
                    }
                    _ => {
                        step = self.short == 1;
                        self.short = 0;
                        self.periods[self.next_period] = per;
                        self.next_period = (self.next_period + 1) % PERIODS;
                        self.n_periods = (self.n_periods + 1).min(PERIODS);
                        self.kept_since_gauge = self.kept_since_gauge.saturating_add(1);
                    }
                }
            }
        }
        self.last = Some((seq, device_us));
        self.recent[self.n_recent % self.recent.len()] = (seq, device_us);
        self.n_recent += 1;
        if let Some((a_seq, a_us, p)) = self.anchor {
            let n = f64::from(seq.wrapping_sub(a_seq));
            // a sequence number behind the anchor (a wrap or a reboot's
            // restart) is far off either way: the board is suspect
            let moved = (device_us - a_us - n * p).abs();
            self.moved_us = self.moved_us.max(moved);
        }
        step
    }

    /// After a step: the board's period is kept, everything measured
    /// against the old timeline is dropped, and the sample that showed the
    /// step is the newest.
    pub(crate) fn restart(&mut self, seq: u32, device_us: f64) {
        *self = Self {
            periods: self.periods,
            n_periods: self.n_periods,
            next_period: self.next_period,
            gauge: self.gauge,
            kept_since_gauge: self.kept_since_gauge,
            last: Some((seq, device_us)),
            recent: [(seq, device_us); 8],
            n_recent: 1,
            ..Self::default()
        };
    }

    /// A trusted exchange came, the board answering at device time
    /// `t3_us`: re-anchors at the newest sample stamped before it; what
    /// had moved is carried for as many exchanges as the clock's window
    /// holds.
    pub(crate) fn exchanged(&mut self, t3_us: f64, window: usize) {
        self.carried_for = self.carried_for.saturating_sub(1);
        if self.carried_for == 0 {
            self.carried_us = 0.0;
        }
        if self.moved_us > 0.0 {
            self.carried_us = self.carried_us.max(self.moved_us);
            self.carried_for = window;
        }
        let Some(p) = self.period_us() else {
            return;
        };
        let n = self.n_recent.min(self.recent.len());
        let before = self.recent[..n]
            .iter()
            .filter(|(_, d)| *d <= t3_us)
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .copied();
        if let Some((seq, d)) = before.or(self.last) {
            self.anchor = Some((seq, d, p));
            self.moved_us = 0.0;
            // the samples after the anchor count from it
            for &(s, dd) in &self.recent[..n] {
                let k = s.wrapping_sub(seq);
                if k > 0 && k < u32::MAX / 2 {
                    self.moved_us = self.moved_us.max((dd - d - f64::from(k) * p).abs());
                }
            }
        }
    }
}

/// The largest interval error a board's own sample times may show without
/// being a step, µs: four times their spread about the period (the largest
/// recent deviation), at least 200 µs. A step smaller than this is not
/// flagged, but widens the bound until the next exchange
/// ([`Timing::moved_us`]).
pub(crate) fn step_tolerance_us(spread_us: f64) -> f64 {
    (4.0 * spread_us).max(200.0)
}

pub(crate) struct Board {
    pub(crate) id: u16,
    pub(crate) source: Option<SocketAddr>,
    pub(crate) boot: Option<u32>,
    pub(crate) clock: ClockSync,
    pub(crate) samples: Resampler,
    pub(crate) window: SeqWindow,
    pub(crate) outstanding: [Option<Request>; OUTSTANDING],
    pub(crate) next_outstanding: usize,
    pub(crate) next_sync_us: u64,
    pub(crate) last_request_us: Option<u64>,
    /// Would-be bindings, one per candidate source (keyed mode): the first
    /// to answer its challenge binds, so a replaying stranger cannot
    /// displace the real board's.
    pub(crate) pending: [Option<Pending>; CANDIDATES],
    /// Host time of the newest packet from the bound source.
    pub(crate) last_heard_us: Option<u64>,
    /// Host arrival time of the newest sample admitted.
    pub(crate) last_sample_us: Option<u64>,
    pub(crate) rebooted: bool,
    pub(crate) refused_at_us: Option<u64>,
    pub(crate) overflowed_at_us: Option<u64>,
    pub(crate) rate_bucket_start_us: u64,
    pub(crate) rate_bucket: u64,
    pub(crate) rate_hz: f64,
    pub(crate) counters: BoardCounters,
    pub(crate) timing: Timing,
    /// The sample kind this boot sends (1 orientations, 5 raw), once known.
    pub(crate) kind: Option<u8>,
    /// The filter of a raw board.
    #[cfg(feature = "fusion")]
    pub(crate) raw: super::raw::RawStage,
}

impl Board {
    pub(crate) fn new(id: u16, options: &ReceiverOptions) -> Self {
        Self {
            id,
            source: None,
            boot: None,
            clock: ClockSync::with_options(options.clock),
            samples: Resampler::new(options.resample),
            window: SeqWindow::default(),
            outstanding: [None; OUTSTANDING],
            next_outstanding: 0,
            next_sync_us: 0,
            last_request_us: None,
            pending: [None; CANDIDATES],
            last_heard_us: None,
            last_sample_us: None,
            rebooted: false,
            refused_at_us: None,
            overflowed_at_us: None,
            rate_bucket_start_us: 0,
            rate_bucket: 0,
            rate_hz: 0.0,
            counters: BoardCounters::default(),
            timing: Timing::default(),
            kind: None,
            #[cfg(feature = "fusion")]
            raw: super::raw::RawStage::new(),
        }
    }

    /// Binds the board to `source` with `boot`, forgetting the old boot's
    /// clock, samples and sequence numbers.
    pub(crate) fn bind(&mut self, source: SocketAddr, boot: u32, now_us: u64) {
        if self.boot.is_some() {
            self.counters.reboots += 1;
            self.rebooted = true;
        }
        self.source = Some(source);
        self.boot = Some(boot);
        self.clock.reset();
        self.samples.clear();
        self.window = SeqWindow::default();
        self.timing = Timing::default();
        self.kind = None;
        #[cfg(feature = "fusion")]
        {
            self.raw = super::raw::RawStage::new();
        }
        self.outstanding = [None; OUTSTANDING];
        self.pending = [None; CANDIDATES];
        self.next_sync_us = now_us;
        self.last_heard_us = Some(now_us);
    }

    /// Counts what the resampler dropped from its full buffer since the
    /// last look, at host time `now_us` (the state shows it: too fast).
    pub(crate) fn note_overflow(&mut self, now_us: u64) {
        if self.samples.overflowed > self.counters.overflowed {
            self.counters.overflowed = self.samples.overflowed;
            self.overflowed_at_us = Some(now_us);
        }
    }

    /// The clock, if it may be used for frames at host time `t_us`.
    pub(crate) fn usable_clock(
        &self,
        t_us: f64,
        max_bound_us: f64,
    ) -> Option<crate::live::clock::ClockEstimate> {
        if !self.clock.is_established() {
            return None;
        }
        let est = self.clock.estimate()?;
        (est.bound_at_us(t_us) + self.timing.widening_us() <= max_bound_us).then_some(est)
    }
}
