//! Clock synchronisation between a sensor board and the host, from
//! request/response exchanges with four timestamps, as NTP does. `no_std`,
//! no allocation.
//!
//! ```text
//! host   t1 ---- request ---->  t2   board
//!        t4 <--- response ----  t3
//!
//! offset θ = ((t2 - t1) + (t3 - t4)) / 2      the board's clock minus the host's
//! delay  δ = (t4 - t1) - (t3 - t2)            the round trip, less the board's time
//! ```
//!
//! Whatever the split of `δ` between the two directions, the true offset
//! at the exchange lies within `θ ± δ/2`: a short round trip pins the clock
//! down, a long one does not. The model: `board = host + a + b (host - t0)`,
//! a constant offset `a` with a slow drift `b`, at most
//! [`ClockOptions::max_drift_ppm`] (crystals: tens of ppm).
//!
//! [`ClockSync`] keeps the last `N` exchanges. The drift is the
//! least-squares slope of the offsets of the quarter of exchanges with the
//! shortest round trips (at least three; all of them when those span less
//! than a second), once they span at least a second;
//! since each of their offsets is off by at most half its round trip, the
//! slope is off by at most the worst case of those errors through the
//! least-squares weights, and never more than the prior bound
//! `max_drift_ppm + |drift|` ([`ClockEstimate::drift_bound_ppm`]). Until
//! the drift is fitted it is taken as 0, off by at most `max_drift_ppm`.
//! The offset is anchored at the exchange `i` whose bound is the smallest
//! at the newest exchange's time. Its bound holds while the clock has not
//! stepped since; a step too small to show, or hidden in one exchange's
//! long round trip, would leave it too small. The newest exchange `n`
//! alone bounds the error whatever happened before it: the truth lies in
//! `θ_n ± δ_n/2`, so the estimate is off by at most `|offset(t_n) - θ_n| +
//! δ_n/2`. The bound reported is the larger of the two, each grown by the
//! drift's error since its exchange:
//!
//! ```text
//! bound(t) = max( δ_i/2                   + drift_bound_ppm · |t - t_i|,
//!                 |offset(t_n) - θ_n| + δ_n/2 + drift_bound_ppm · |t - t_n| )   (ClockEstimate::bound_at_us)
//! ```
//!
//! so it grows while no exchange comes, as NTP's dispersion does. An
//! exchange whose round trip is an outlier (more than
//! [`ClockOptions::outlier_factor`] times the window's median, plus a
//! millisecond: a popcorn spike, in NTP's words) is still checked for a
//! step and kept in the window, but `n` is the newest exchange that was
//! not one: one late answer no longer widens the bound past use. A step
//! too small to be seen by the exchanges, or hidden in an outlier, is
//! what the receiver's sample timing looks for
//! ([`receiver`](super::receiver): a board's sample times that jump
//! against its sequence numbers widen its bound at once).
//!
//! **Steps.** An exchange whose interval `θ ± δ/2` does not meet the
//! estimate's `offset(t) ± bound(t)` cannot come from the same clock: the
//! board was reset, or its clock jumped. The filter is cleared, the
//! exchange starts a new one, the step is counted, and the clock is not
//! [established](ClockSync::is_established) again until
//! [`ClockOptions::confirmations`] consistent exchanges have come.
//!
//! **Input.** Every timestamp must lie in `0..=MAX_TIME_US` (2^53 µs, 285
//! years: exact in `f64`), so no arithmetic here can overflow; a round trip
//! longer than [`ClockOptions::max_round_trip_us`] is refused.

use crate::live::LiveError;

/// The largest timestamp accepted, microseconds: 2^53, so that every time
/// and every difference of two is exact in `f64`.
pub const MAX_TIME_US: i64 = 1 << 53;

/// One request/response exchange, in microseconds of each clock.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Exchange {
    /// t1: host clock, request sent.
    pub host_send_us: i64,
    /// t2: board clock, request received.
    pub device_receive_us: i64,
    /// t3: board clock, response sent.
    pub device_send_us: i64,
    /// t4: host clock, response received.
    pub host_receive_us: i64,
}

pub use crate::live::error::ExchangeFault;

impl Exchange {
    /// Checks the timestamps; see [`ExchangeFault`].
    ///
    /// # Errors
    ///
    /// The first fault found.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::live::clock::{Exchange, ExchangeFault};
    ///
    /// let e = Exchange { host_send_us: 100, device_receive_us: 0, device_send_us: 0, host_receive_us: 50 };
    /// assert_eq!(e.check(1_000_000), Err(ExchangeFault::ResponseBeforeRequest));
    /// let huge = Exchange { host_send_us: i64::MAX, ..e };
    /// assert_eq!(huge.check(1_000_000), Err(ExchangeFault::OutOfRange));
    /// ```
    pub fn check(&self, max_round_trip_us: i64) -> Result<(), ExchangeFault> {
        let all = [
            self.host_send_us,
            self.device_receive_us,
            self.device_send_us,
            self.host_receive_us,
        ];
        if all.iter().any(|t| !(0..=MAX_TIME_US).contains(t)) {
            return Err(ExchangeFault::OutOfRange);
        }
        // Every value is in 0..=2^53: no difference below can overflow.
        let round_trip = self.host_receive_us - self.host_send_us;
        let turnaround = self.device_send_us - self.device_receive_us;
        if round_trip < 0 {
            return Err(ExchangeFault::ResponseBeforeRequest);
        }
        if turnaround < 0 {
            return Err(ExchangeFault::AnsweredBeforeReceived);
        }
        if turnaround > round_trip {
            return Err(ExchangeFault::NegativeDelay);
        }
        if round_trip > max_round_trip_us {
            return Err(ExchangeFault::RoundTripTooLong);
        }
        Ok(())
    }

    /// NTP's offset `θ = ((t2 - t1) + (t3 - t4)) / 2`: the board's clock
    /// minus the host's, in microseconds. Exact for timestamps that pass
    /// [`Exchange::check`].
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::live::clock::Exchange;
    ///
    /// // board 1000 us ahead; 30 us out, 10 us back, 5 us on the board
    /// let e = Exchange { host_send_us: 0, device_receive_us: 1030, device_send_us: 1035, host_receive_us: 45 };
    /// assert_eq!(e.offset_us(), 1010.0); // off by half the asymmetry, (30 - 10) / 2
    /// assert_eq!(e.delay_us(), 40.0);
    /// ```
    #[must_use]
    #[allow(clippy::cast_precision_loss)] // microseconds: exact below 2^53
    pub fn offset_us(&self) -> f64 {
        ((self.device_receive_us as f64 - self.host_send_us as f64)
            + (self.device_send_us as f64 - self.host_receive_us as f64))
            / 2.0
    }

    /// NTP's delay `δ = (t4 - t1) - (t3 - t2)`: the round trip without the
    /// board's own time, in microseconds.
    ///
    /// # Example
    ///
    /// See [`Exchange::offset_us`].
    #[must_use]
    #[allow(clippy::cast_precision_loss)]
    pub fn delay_us(&self) -> f64 {
        (self.host_receive_us as f64 - self.host_send_us as f64)
            - (self.device_send_us as f64 - self.device_receive_us as f64)
    }

    /// The host mid-time of the exchange, `(t1 + t4) / 2`.
    #[allow(clippy::cast_precision_loss)]
    fn host_mid_us(&self) -> f64 {
        (self.host_send_us as f64 + self.host_receive_us as f64) / 2.0
    }
}

/// What [`ClockSync`] assumes, with units.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ClockOptions {
    /// The largest drift between the two clocks that is believed, ppm
    /// (default 500: crystals are specified at tens of ppm). Bounds the
    /// error of an unfitted drift; a clock drifting faster is seen as
    /// steps.
    pub max_drift_ppm: f64,
    /// The longest round trip accepted, microseconds (default 1 s).
    pub max_round_trip_us: i64,
    /// Consistent exchanges needed before the clock counts as established,
    /// at the start and after a step (default 2).
    pub confirmations: usize,
    /// An exchange whose round trip is longer than this many times the
    /// window's median, plus a millisecond, is an outlier (default 2), as
    /// NTP's clock filter sees a popcorn spike: it is kept in the window
    /// and checked for a step, but does not set the newest exchange's
    /// bound, so one slow answer does not widen the bound past use.
    pub outlier_factor: f64,
}

impl Default for ClockOptions {
    fn default() -> Self {
        Self {
            max_drift_ppm: 500.0,
            max_round_trip_us: 1_000_000,
            confirmations: 2,
            outlier_factor: 2.0,
        }
    }
}

/// What [`ClockSync`] knows of a board's clock.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ClockEstimate {
    /// The offset (board minus host) at host time `at_host_us`, in
    /// microseconds.
    pub offset_us: f64,
    /// The host time the offset is anchored at: the mid-time of the
    /// anchor exchange.
    pub at_host_us: f64,
    /// Half the anchor's round trip: the offset's error bound at
    /// `at_host_us`, in microseconds.
    pub bound_us: f64,
    /// The drift: microseconds of offset per second of host time (= ppm);
    /// 0 until the trusted exchanges span a second.
    pub drift_ppm: f64,
    /// The drift's worst-case error, in ppm.
    pub drift_bound_ppm: f64,
    /// How many exchanges the drift was fitted to.
    pub trusted: usize,
    /// The newest exchange's bound on the estimate's error at its own time
    /// (`|offset(t_n) - θ_n| + δ_n/2`), microseconds: it holds whatever
    /// happened before that exchange.
    pub newest_bound_us: f64,
    /// The newest exchange's host mid-time, microseconds.
    pub newest_at_host_us: f64,
}

impl ClockEstimate {
    /// The offset at host time `host_us`, microseconds.
    ///
    /// # Example
    ///
    /// See [`ClockSync::new`].
    #[must_use]
    pub fn offset_at_us(&self, host_us: f64) -> f64 {
        self.offset_us + self.drift_ppm * 1e-6 * (host_us - self.at_host_us)
    }

    /// The offset's error bound at host time `host_us`, microseconds: the
    /// anchor's bound grown by the drift's error, see the
    /// [module docs](self).
    ///
    /// # Example
    ///
    /// See [`ClockSync::new`].
    #[must_use]
    pub fn bound_at_us(&self, host_us: f64) -> f64 {
        let grown =
            |bound: f64, at: f64| bound + self.drift_bound_ppm * 1e-6 * (host_us - at).abs();
        grown(self.bound_us, self.at_host_us)
            .max(grown(self.newest_bound_us, self.newest_at_host_us))
    }
}

/// What became of a pushed exchange.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Update {
    /// Consistent with the estimate (or the first): kept.
    Kept,
    /// Inconsistent with the estimate: the filter was cleared and starts
    /// again from this exchange.
    Step,
}

/// A filter over the last `N` exchanges with one board. See the
/// [module docs](self) for the model.
#[derive(Debug, Clone)]
pub struct ClockSync<const N: usize = 32> {
    window: [Exchange; N],
    len: usize,
    next: usize,
    options: ClockOptions,
    /// Exchanges kept since the last step (or the start).
    consistent: usize,
    steps: u64,
    /// The estimate from the window, refreshed by `push` (queries, made for
    /// every frame, are far more frequent than exchanges).
    current: Option<ClockEstimate>,
    /// The newest exchange that was not an outlier: it sets the newest
    /// bound.
    newest_good: Option<Exchange>,
    /// Outlier exchanges so far.
    outliers: u64,
}

impl<const N: usize> Default for ClockSync<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> ClockSync<N> {
    /// An empty filter with the default [`ClockOptions`].
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::live::clock::{ClockSync, Exchange};
    ///
    /// let mut sync: ClockSync = ClockSync::new();
    /// for k in 0..10i64 {
    ///     let t = k * 100_000; // every 100 ms
    ///     sync.push(Exchange { host_send_us: t, device_receive_us: t + 5_000 + 800,
    ///                          device_send_us: t + 5_000 + 850, host_receive_us: t + 1_650 })?;
    /// }
    /// let est = sync.estimate().expect("ten exchanges");
    /// assert!(sync.is_established());
    /// // the truth (5 ms ahead) lies within the bound, now and 2 s later
    /// assert!((est.offset_at_us(900_000.0) - 5_000.0).abs() <= est.bound_at_us(900_000.0));
    /// assert!(est.bound_at_us(2_900_000.0) > est.bound_at_us(900_000.0));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn new() -> Self {
        Self::with_options(ClockOptions::default())
    }

    /// An empty filter with `options`.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::live::clock::{ClockOptions, ClockSync};
    ///
    /// let sync: ClockSync<16> = ClockSync::with_options(ClockOptions { max_drift_ppm: 100.0, ..ClockOptions::default() });
    /// assert!(sync.estimate().is_none());
    /// ```
    #[must_use]
    pub fn with_options(options: ClockOptions) -> Self {
        Self {
            window: [Exchange::default(); N],
            len: 0,
            next: 0,
            options,
            consistent: 0,
            steps: 0,
            current: None,
            newest_good: None,
            outliers: 0,
        }
    }

    /// Forgets every exchange (a board rebooted); the step count stays.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::live::clock::{ClockSync, Exchange};
    ///
    /// let mut sync: ClockSync<8> = ClockSync::new();
    /// sync.push(Exchange { host_send_us: 0, device_receive_us: 10, device_send_us: 20, host_receive_us: 30 })?;
    /// sync.reset();
    /// assert!(sync.estimate().is_none());
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn reset(&mut self) {
        self.len = 0;
        self.next = 0;
        self.consistent = 0;
        self.current = None;
        self.newest_good = None;
    }

    /// Adds an exchange, replacing the oldest when the window is full, or
    /// starting afresh from it when it shows a step (see the
    /// [module docs](self)).
    ///
    /// # Errors
    ///
    /// [`LiveError::BadExchange`] for timestamps
    /// that cannot be, are out of range, or a round trip too long; see
    /// [`Exchange::check`]. The filter is unchanged.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::live::clock::{ClockSync, Exchange, Update};
    ///
    /// let mut sync: ClockSync<8> = ClockSync::new();
    /// let e = |t: i64, offset: i64| Exchange { host_send_us: t, device_receive_us: t + offset + 50,
    ///                                          device_send_us: t + offset + 60, host_receive_us: t + 110 };
    /// assert_eq!(sync.push(e(0, 5_000))?, Update::Kept);
    /// assert_eq!(sync.push(e(200_000, 5_000))?, Update::Kept);
    /// // the board was reset: its clock starts again from 0
    /// assert_eq!(sync.push(e(400_000, -400_000))?, Update::Step);
    /// assert!(!sync.is_established());
    /// assert_eq!(sync.steps(), 1);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn push(&mut self, e: Exchange) -> Result<Update, LiveError> {
        e.check(self.options.max_round_trip_us)
            .map_err(|fault| LiveError::BadExchange { fault })?;
        let mut update = Update::Kept;
        if let Some(est) = self.current {
            let t = e.host_mid_us();
            let gap = (e.offset_us() - est.offset_at_us(t)).abs();
            if gap > est.bound_at_us(t) + e.delay_us() / 2.0 {
                self.steps += 1;
                self.reset();
                update = Update::Step;
            }
        }
        if N == 0 {
            return Ok(update);
        }
        // A popcorn spike: far slower than the window's usual round trip.
        let outlier = update == Update::Kept && self.len >= 4 && {
            let mut delays = [0.0f64; N];
            for (d, x) in delays.iter_mut().zip(&self.window[..self.len]) {
                *d = x.delay_us();
            }
            let delays = &mut delays[..self.len];
            delays.sort_unstable_by(f64::total_cmp);
            e.delay_us() > self.options.outlier_factor * delays[self.len / 2] + 1000.0
        };
        self.window[self.next] = e;
        self.next = (self.next + 1) % N;
        self.len = (self.len + 1).min(N);
        self.consistent += 1;
        if outlier {
            self.outliers += 1;
        } else {
            self.newest_good = Some(e);
        }
        let newest = self.newest_good.unwrap_or(e);
        self.current = self.fit(&newest);
        Ok(update)
    }

    /// Exchanges seen as outliers so far (see
    /// [`ClockOptions::outlier_factor`]).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::live::clock::{ClockSync, Exchange};
    ///
    /// let mut sync: ClockSync<8> = ClockSync::new();
    /// let e = |t: i64, rtt: i64| Exchange { host_send_us: t, device_receive_us: t + 5_000 + rtt / 2,
    ///                                       device_send_us: t + 5_000 + rtt / 2 + 10, host_receive_us: t + rtt + 10 };
    /// for k in 0..6 {
    ///     sync.push(e(k * 200_000, 400))?;
    /// }
    /// let before = sync.estimate().expect("exchanges").bound_at_us(1_200_000.0);
    /// sync.push(e(1_200_000, 12_000))?; // one answer 12 ms late
    /// assert_eq!(sync.outliers(), 1);
    /// // the bound is not widened past use by it
    /// assert!(sync.estimate().expect("exchanges").bound_at_us(1_206_000.0) < before + 100.0);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn outliers(&self) -> u64 {
        self.outliers
    }

    /// The estimate from the exchanges so far; `None` before the first (or
    /// after a reset).
    ///
    /// # Example
    ///
    /// See [`ClockSync::new`].
    #[must_use]
    pub fn estimate(&self) -> Option<ClockEstimate> {
        self.current
    }

    /// Whether enough consistent exchanges have come since the start or the
    /// last step ([`ClockOptions::confirmations`]).
    ///
    /// # Example
    ///
    /// See [`ClockSync::push`].
    #[must_use]
    pub fn is_established(&self) -> bool {
        self.current.is_some() && self.consistent >= self.options.confirmations
    }

    /// Steps detected so far.
    ///
    /// # Example
    ///
    /// See [`ClockSync::push`].
    #[must_use]
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The estimate from the window, as the module docs describe; `newest`
    /// is the newest exchange that was not an outlier.
    fn fit(&self, newest: &Exchange) -> Option<ClockEstimate> {
        let now = newest.host_mid_us();
        let all = &self.window[..self.len];
        if all.is_empty() {
            return None;
        }
        // The quarter with the shortest round trips, at least three (or all).
        let trusted = (self.len / 4).max(3).min(self.len);
        let mut idx = [0usize; N];
        for (i, slot) in idx.iter_mut().enumerate().take(self.len) {
            *slot = i;
        }
        let idx = &mut idx[..self.len];
        idx.sort_unstable_by(|&a, &b| all[a].delay_us().total_cmp(&all[b].delay_us()));
        // Their span: too short to fit a drift (round trips alike, the
        // shortest may be neighbours), then every exchange is used.
        let span = |set: &[usize]| {
            let t = |i: &usize| all[*i].host_mid_us();
            set.iter().map(t).fold(f64::MIN, f64::max) - set.iter().map(t).fold(f64::MAX, f64::min)
        };
        let trusted = if span(&idx[..trusted]) < 1e6 {
            self.len
        } else {
            trusted
        };
        let chosen = &idx[..trusted];
        // Least squares of offset against host time, centred for precision.
        #[allow(clippy::cast_precision_loss)]
        let n = trusted as f64;
        let mean_t = chosen.iter().map(|&i| all[i].host_mid_us()).sum::<f64>() / n;
        let mean_o = chosen.iter().map(|&i| all[i].offset_us()).sum::<f64>() / n;
        let (mut stt, mut sto, mut sabs) = (0.0, 0.0, 0.0);
        let (mut t_min, mut t_max) = (f64::MAX, f64::MIN);
        for &i in chosen {
            let t = all[i].host_mid_us();
            let dt = t - mean_t;
            stt += dt * dt;
            sto += dt * (all[i].offset_us() - mean_o);
            sabs += dt.abs() * all[i].delay_us() / 2.0;
            t_min = t_min.min(t);
            t_max = t_max.max(t);
        }
        let prior = self.options.max_drift_ppm;
        // slope = sum(dt * e) / sum(dt^2): with |e_i| <= delay_i / 2 its error
        // is at most sum(|dt_i| delay_i / 2) / sum(dt^2).
        let (drift_ppm, drift_bound_ppm) = if trusted >= 3 && t_max - t_min >= 1e6 && stt > 0.0 {
            let drift = (sto / stt * 1e6).clamp(-prior, prior);
            (drift, (sabs / stt * 1e6).min(prior + drift.abs()))
        } else {
            (0.0, prior)
        };
        // The anchor: the exchange whose bound is the smallest now.
        let bound_now = |e: &Exchange| {
            e.delay_us() / 2.0 + drift_bound_ppm * 1e-6 * (now - e.host_mid_us()).abs()
        };
        let anchor = all
            .iter()
            .min_by(|a, b| bound_now(a).total_cmp(&bound_now(b)))?;
        let offset_now = anchor.offset_us() + drift_ppm * 1e-6 * (now - anchor.host_mid_us());
        Some(ClockEstimate {
            offset_us: anchor.offset_us(),
            at_host_us: anchor.host_mid_us(),
            bound_us: anchor.delay_us() / 2.0,
            drift_ppm,
            drift_bound_ppm,
            trusted,
            newest_bound_us: (offset_now - newest.offset_us()).abs() + newest.delay_us() / 2.0,
            newest_at_host_us: now,
        })
    }

    /// A host time turned into the board's clock, in microseconds, with the
    /// current estimate; `None` before the first exchange.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::live::clock::{ClockSync, Exchange};
    ///
    /// let mut sync: ClockSync<8> = ClockSync::new();
    /// sync.push(Exchange { host_send_us: 0, device_receive_us: 500_010, device_send_us: 500_020, host_receive_us: 30 })?;
    /// let device = sync.host_to_device_us(100_000.0).expect("one exchange");
    /// assert!((device - 600_000.0).abs() < 20.0);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn host_to_device_us(&self, host_us: f64) -> Option<f64> {
        let e = self.estimate()?;
        Some(host_us + e.offset_at_us(host_us))
    }

    /// A board timestamp turned into host time, in microseconds, with the
    /// current estimate; `None` before the first exchange.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::live::clock::{ClockSync, Exchange};
    ///
    /// let mut sync: ClockSync<8> = ClockSync::new();
    /// sync.push(Exchange { host_send_us: 0, device_receive_us: 500_010, device_send_us: 500_020, host_receive_us: 30 })?;
    /// let host = sync.device_to_host_us(600_000.0).expect("one exchange");
    /// assert!((host - 100_005.0).abs() < 20.0);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn device_to_host_us(&self, device_us: f64) -> Option<f64> {
        let e = self.estimate()?;
        // host = device - offset(host): two fixed-point steps converge for any
        // drift below 1e6 ppm.
        let mut host = device_us - e.offset_us;
        for _ in 0..2 {
            host = device_us - e.offset_at_us(host);
        }
        Some(host)
    }
}
