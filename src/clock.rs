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
//! a constant offset `a` with a slow drift `b` (crystals: tens of ppm).
//! [`ClockSync`] keeps the last `N` exchanges. The offset is that of the
//! exchange with the shortest round trip, at its host mid-time
//! `(t1 + t4) / 2`: its error is at most half that round trip
//! ([`ClockEstimate::bound_us`]), whatever the asymmetry. The drift is the
//! least-squares slope of the offsets of the quarter of exchanges with the
//! shortest round trips (at least three, spread over at least a second);
//! since each of their offsets is off by at most half its round trip, the
//! slope is off by at most [`ClockEstimate::drift_bound_ppm`], the
//! worst case of those errors through the least-squares weights. A time
//! `Δt` away from the offset's, the error is at most
//! `bound_us + drift_bound_ppm * Δt`.

use crate::error::Error;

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

impl Exchange {
    /// NTP's offset `θ = ((t2 - t1) + (t3 - t4)) / 2`: the board's clock
    /// minus the host's, in microseconds.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::clock::Exchange;
    ///
    /// // board 1000 us ahead; 30 us out, 10 us back, 5 us on the board
    /// let e = Exchange { host_send_us: 0, device_receive_us: 1030, device_send_us: 1035, host_receive_us: 45 };
    /// assert_eq!(e.offset_us(), 1010.0); // off by half the asymmetry, (30 - 10) / 2
    /// assert_eq!(e.delay_us(), 40.0);
    /// ```
    #[must_use]
    #[allow(clippy::cast_precision_loss)] // microseconds: exact below 2^53
    pub fn offset_us(&self) -> f64 {
        ((self.device_receive_us - self.host_send_us) as f64
            + (self.device_send_us - self.host_receive_us) as f64)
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
        ((self.host_receive_us - self.host_send_us)
            - (self.device_send_us - self.device_receive_us)) as f64
    }

    /// The host mid-time of the exchange, `(t1 + t4) / 2`.
    #[allow(clippy::cast_precision_loss)]
    fn host_mid_us(&self) -> f64 {
        (self.host_send_us as f64 + self.host_receive_us as f64) / 2.0
    }
}

/// What [`ClockSync`] knows of a board's clock.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ClockEstimate {
    /// The offset (board minus host) at host time `at_host_us`, in
    /// microseconds.
    pub offset_us: f64,
    /// The host time the offset is given at: the mid-time of the exchange
    /// with the shortest round trip.
    pub at_host_us: f64,
    /// Half that round trip: the offset's error bound at `at_host_us`, in
    /// microseconds.
    pub bound_us: f64,
    /// The drift: microseconds of offset per second of host time (= ppm);
    /// 0 until the trusted exchanges span a second.
    pub drift_ppm: f64,
    /// The drift's worst-case error, in ppm (infinite while the drift is
    /// not fitted).
    pub drift_bound_ppm: f64,
    /// How many exchanges the drift was fitted to.
    pub trusted: usize,
}

/// A filter over the last `N` exchanges with one board. See the
/// [module docs](self) for the model.
#[derive(Debug, Clone)]
pub struct ClockSync<const N: usize = 32> {
    window: [Exchange; N],
    len: usize,
    next: usize,
    /// The estimate from the window, refreshed by `push` (queries, made for
    /// every frame, are far more frequent than exchanges).
    current: Option<ClockEstimate>,
}

impl<const N: usize> Default for ClockSync<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> ClockSync<N> {
    /// An empty filter.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::clock::{ClockSync, Exchange};
    ///
    /// let mut sync: ClockSync = ClockSync::new();
    /// for k in 0..10i64 {
    ///     let t = k * 100_000; // every 100 ms
    ///     sync.push(Exchange { host_send_us: t, device_receive_us: t + 5_000 + 800,
    ///                          device_send_us: t + 5_000 + 850, host_receive_us: t + 1_650 })?;
    /// }
    /// let est = sync.estimate().expect("ten exchanges");
    /// assert!((est.offset_us - 5_000.0).abs() <= est.bound_us);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn new() -> Self {
        Self {
            window: [Exchange::default(); N],
            len: 0,
            next: 0,
            current: None,
        }
    }

    /// Adds an exchange, replacing the oldest when the window is full.
    ///
    /// # Errors
    ///
    /// [`Error::BadExchange`] if the timestamps cannot be: the response
    /// arrives before the request left (`t4 < t1`), the board answers
    /// before it received (`t3 < t2`), or the board's time exceeds the
    /// round trip (`δ < 0`).
    ///
    /// # Example
    ///
    /// See [`ClockSync::new`].
    pub fn push(&mut self, e: Exchange) -> Result<(), Error> {
        if e.host_receive_us < e.host_send_us
            || e.device_send_us < e.device_receive_us
            || e.delay_us() < 0.0
        {
            return Err(Error::BadExchange);
        }
        if N == 0 {
            return Ok(());
        }
        self.window[self.next] = e;
        self.next = (self.next + 1) % N;
        self.len = (self.len + 1).min(N);
        self.current = self.fit();
        Ok(())
    }

    /// The estimate from the exchanges so far; `None` before the first.
    ///
    /// # Example
    ///
    /// See [`ClockSync::new`].
    #[must_use]
    pub fn estimate(&self) -> Option<ClockEstimate> {
        self.current
    }

    /// The estimate from the window, as the module docs describe.
    fn fit(&self) -> Option<ClockEstimate> {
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
        let chosen = &idx[..trusted];
        let best = &all[chosen[0]];
        // Least squares of offset against host time, centred for precision.
        #[allow(clippy::cast_precision_loss)]
        let n = trusted as f64;
        let mean_t = chosen.iter().map(|&i| all[i].host_mid_us()).sum::<f64>() / n;
        let mean_o = chosen.iter().map(|&i| all[i].offset_us()).sum::<f64>() / n;
        let (mut stt, mut sto, mut sabs) = (0.0, 0.0, 0.0);
        for &i in chosen {
            let dt = all[i].host_mid_us() - mean_t;
            stt += dt * dt;
            sto += dt * (all[i].offset_us() - mean_o);
            sabs += dt.abs() * all[i].delay_us() / 2.0;
        }
        let span_us = chosen
            .iter()
            .map(|&i| all[i].host_mid_us())
            .fold(f64::MIN, f64::max)
            - chosen
                .iter()
                .map(|&i| all[i].host_mid_us())
                .fold(f64::MAX, f64::min);
        // slope = sum(dt * e) / sum(dt^2): with |e_i| <= delay_i / 2 its error
        // is at most sum(|dt_i| delay_i / 2) / sum(dt^2).
        let (drift_ppm, drift_bound_ppm) = if trusted >= 3 && span_us >= 1e6 && stt > 0.0 {
            (sto / stt * 1e6, sabs / stt * 1e6)
        } else {
            (0.0, f64::INFINITY)
        };
        Some(ClockEstimate {
            offset_us: best.offset_us(),
            at_host_us: best.host_mid_us(),
            bound_us: best.delay_us() / 2.0,
            drift_ppm,
            drift_bound_ppm,
            trusted,
        })
    }

    /// A host time turned into the board's clock, in microseconds, with the
    /// current estimate; `None` before the first exchange.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::clock::{ClockSync, Exchange};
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
        Some(host_us + e.offset_us + e.drift_ppm * 1e-6 * (host_us - e.at_host_us))
    }

    /// A board timestamp turned into host time, in microseconds, with the
    /// current estimate; `None` before the first exchange.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::clock::{ClockSync, Exchange};
    ///
    /// let mut sync: ClockSync<8> = ClockSync::new();
    /// sync.push(Exchange { host_send_us: 0, device_receive_us: 500_010, device_send_us: 500_020, host_receive_us: 30 })?;
    /// let host = sync.device_to_host_us(600_000).expect("one exchange");
    /// assert!((host - 100_005.0).abs() < 20.0);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    #[allow(clippy::cast_precision_loss)]
    pub fn device_to_host_us(&self, device_us: i64) -> Option<f64> {
        let e = self.estimate()?;
        let offset_at = |host: f64| e.offset_us + e.drift_ppm * 1e-6 * (host - e.at_host_us);
        // host = device - offset(host): two fixed-point steps converge for any
        // drift below 1e6 ppm.
        let mut host = device_us as f64 - e.offset_us;
        for _ in 0..2 {
            host = device_us as f64 - offset_at(host);
        }
        Some(host)
    }
}
