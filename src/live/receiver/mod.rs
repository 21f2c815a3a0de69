//! The host's whole protocol logic, sans-IO: packets in, frames and packets
//! to send out. No socket and no clock is read inside: every call takes the
//! bytes, the address they came from and the current time, so every fault
//! is a reproducible test. [`Host`](super::host::Host) is the thin UDP
//! wrapper over it (as quinn is over quinn-proto).
//!
//! ```text
//!  handle(bytes, from, now) ──> decode ──> admission ──> board ──┬─ sample   ──> resampler (board clock)
//!                                 │          │             │     ├─ response ──> clock sync
//!                                 │          │             │     └─ hello    ──> bind, ask for the clock
//!                            refused and counted, nothing sent back
//!  poll_transmit(now)  <── sync requests: only to bound boards, at a bounded rate
//!  next_frame(now)     <── every board resampled at the frame's host time
//!  status(i, now)      <── one BoardState per board, with counters
//! ```
//!
//! **Admission.** Only the boards given to [`Receiver::new`] exist: a packet
//! for any other id is counted and gets no reply, and never enters the
//! board table. A board is bound to the first source address it is heard
//! from, with its boot id. A packet for it from another source is refused
//! and counted (and the board's state says so), unless it carries a new
//! boot id while the bound source has been silent for
//! [`ReceiverOptions::rebind_silence_s`]: then the board rebooted onto a new
//! port, and it is rebound. A new boot id from the bound source is a reboot
//! on the same port. With a [`Key`](crate::live::wire::Key), every packet must carry a valid tag,
//! and a binding (first, after a reboot, or onto a new port) only takes
//! effect once the board answers a fresh sync request, so a replayed
//! packet cannot bind anyone. Each candidate source gets its own
//! challenge (up to four at once), and the first to answer binds: a
//! stranger replaying an old hello cannot keep the real board out.
//!
//! **Samples.** Each board's sequence numbers pass a window of
//! [`REORDER_WINDOW`]: a repeat is a duplicate (dropped, counted), a sample
//! arriving late within the window is put in its place (not a loss), and a
//! sample counts as lost once that many newer ones have arrived without it.
//! Samples are kept on the board's own clock. Once the board's clock is
//! established, a sample whose time, on the host clock, lies in the future
//! or more than [`ReceiverOptions::max_sample_age_s`] in the past is refused
//! and counted; before, samples are counted and not used.
//!
//! **Steps between exchanges.** A board stamps its samples at a steady
//! period on its own clock, so its sample times against their sequence
//! numbers show a step of that clock at once, long before the next
//! exchange: a time that goes back against a newer sequence number, or an
//! interval further from the board's period (the median of its recent
//! intervals) than four times their spread (at least 200 µs), is a step.
//! The board's clock and kept samples are dropped (counted in
//! `timing_steps`), it leaves the frames until its clock is established
//! again, and an exchange is asked for at once. A smaller step is not
//! flagged, but every value's bound is widened by how far the board's
//! sample times have moved against its period since its last exchange
//! (and by what moved before it, until the clock's window of 32
//! exchanges no longer holds exchanges from before).
//! A sync response far slower than the usual (an outlier, see
//! [`ClockOptions::outlier_factor`](super::clock::ClockOptions::outlier_factor))
//! is kept out of the bound: one late answer does not evict a board.
//!
//! **Frames** are due every `1 / rate_hz` on the host clock, `latency_s`
//! behind it. A frame holds every board whose clock is established, whose
//! bound is within [`ReceiverOptions::max_clock_bound_us`] and which has a
//! value at the frame's time; the others are marked absent, so one bad or
//! silent board never stops the frames of the rest. With each value comes
//! its clock's bound at the frame's time: the true time of the value is
//! within that many microseconds of the frame's.

use alloc::vec::Vec;
use core::net::SocketAddr;

use crate::live::LiveError;
use crate::live::clock::{Exchange, Update};
use crate::live::wire::{Body, Decoded, MAX_PACKET, Packet, PacketFault};

mod board;
#[cfg(feature = "fusion")]
mod raw;
mod sample;
mod types;

use board::*;
pub use types::{
    Arrival, BoardCounters, BoardState, BoardStatus, Frame, Handled, REORDER_WINDOW,
    ReceiverCounters, ReceiverOptions, Refusal, Transmit,
};
pub(crate) use types::{Value, s_to_us, skip_to_data, us};

#[cfg(feature = "fusion")]
#[cfg_attr(docsrs, doc(cfg(feature = "fusion")))]
pub use raw::{HOLD, MAX_FILL, MAX_FILL_S};

/// The longest gap in a raw board's samples that is filled by
/// interpolation, seconds (without feature `fusion` no raw sample is
/// fused).
#[cfg(not(feature = "fusion"))]
pub const MAX_FILL_S: f64 = 0.5;

/// The host's protocol logic for a set of boards. See the
/// [module docs](self).
pub struct Receiver {
    boards: Vec<Board>,
    options: ReceiverOptions,
    counters: ReceiverCounters,
    rng: u64,
    /// The next frame's host time.
    next_frame_us: Option<f64>,
    /// The first frame's host time.
    first_frame_us: Option<f64>,
    /// Frames made so far.
    frames: u64,
    /// Where the search for a due request starts (fair among boards).
    sync_cursor: usize,
}

impl Receiver {
    /// A receiver for the boards `board_ids`, in the order of every frame.
    ///
    /// # Errors
    ///
    /// [`LiveError::BadRate`] for a rate, latency or period that is not
    /// positive and finite; [`LiveError::DuplicateBoard`] for an id given
    /// twice.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::live::receiver::{BoardState, Receiver, ReceiverOptions};
    ///
    /// let rx = Receiver::new(&[0, 1, 2], ReceiverOptions::default())?;
    /// assert_eq!(rx.status(1, 0)?.state, BoardState::Silent);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn new(board_ids: &[u16], options: ReceiverOptions) -> Result<Self, LiveError> {
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if !(positive(options.rate_hz)
            && options.latency_s.is_finite()
            && options.latency_s >= 0.0
            && positive(options.sync_period_s)
            && positive(options.min_sync_interval_s)
            && positive(options.stale_after_s)
            && positive(options.max_sample_age_s)
            && options.rebind_silence_s >= 0.0
            && options.raw_hold_s.is_finite()
            && options.raw_hold_s >= 0.0
            && positive(options.max_clock_bound_us))
        {
            return Err(LiveError::BadRate);
        }
        let mut boards: Vec<Board> = Vec::with_capacity(board_ids.len());
        for &id in board_ids {
            if boards.iter().any(|b| b.id == id) {
                return Err(LiveError::DuplicateBoard { board: id });
            }
            boards.push(Board::new(id, &options));
        }
        let rng = options.seed | 1;
        Ok(Self {
            boards,
            options,
            counters: ReceiverCounters::default(),
            rng,
            next_frame_us: None,
            first_frame_us: None,
            frames: 0,
            sync_cursor: 0,
        })
    }

    /// The board ids, in frame order.
    #[must_use]
    pub fn board_ids(&self) -> Vec<u16> {
        self.boards.iter().map(|b| b.id).collect()
    }

    /// How many boards.
    #[must_use]
    pub fn n_boards(&self) -> usize {
        self.boards.len()
    }

    /// An empty frame of the right size for [`Receiver::next_frame`].
    #[must_use]
    pub fn new_frame(&self) -> Frame {
        Frame::new(self.boards.len())
    }

    /// The receiver's own counters.
    #[must_use]
    pub fn counters(&self) -> ReceiverCounters {
        self.counters
    }

    /// Frames made so far.
    #[must_use]
    pub fn frames_made(&self) -> u64 {
        self.frames
    }

    fn index_of(&self, id: u16) -> Option<usize> {
        self.boards.iter().position(|b| b.id == id)
    }

    fn next_request_id(&mut self) -> u32 {
        // xorshift64*: request ids a forger cannot guess from the last one
        // without the seed.
        self.rng ^= self.rng >> 12;
        self.rng ^= self.rng << 25;
        self.rng ^= self.rng >> 27;
        #[allow(clippy::cast_possible_truncation)]
        let id = (self.rng.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 32) as u32;
        id
    }

    /// Handles one datagram `bytes` that arrived from `from` at host time
    /// `now_us` (microseconds of a monotonic clock).
    ///
    /// Never panics and never allocates for a refused packet, whatever the
    /// bytes; nothing is sent in answer to a packet (requests come from
    /// [`Receiver::poll_transmit`]).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::Quat;
    /// use mimu_calib::live::receiver::{Handled, Receiver, ReceiverOptions, Refusal};
    /// use mimu_calib::live::wire::{Body, MAX_PACKET, Packet, Payload};
    ///
    /// let mut rx = Receiver::new(&[0], ReceiverOptions::default())?;
    /// let from = "127.0.0.1:40000".parse().expect("an address");
    /// let sample = |board| Packet { board, boot: 7, seq: 0, body: Body::Sample {
    ///     device_time_us: 1_000, payload: Payload::F32([1.0, 0.0, 0.0, 0.0]) } };
    /// let mut buf = [0u8; MAX_PACKET];
    /// let n = sample(0).encode(&mut buf, None)?;
    /// // the clock is not known yet: counted, not used
    /// assert_eq!(rx.handle(&buf[..n], from, 10), Handled::Refused(Refusal::BeforeSync));
    /// let n = sample(9).encode(&mut buf, None)?;
    /// assert_eq!(rx.handle(&buf[..n], from, 20), Handled::Refused(Refusal::UnknownBoard(9)));
    /// assert_eq!(rx.counters().unknown_board, 1);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn handle(&mut self, bytes: &[u8], from: SocketAddr, now_us: u64) -> Handled {
        self.counters.packets += 1;
        let Decoded {
            packet,
            authenticated,
        } = match Packet::decode(bytes, self.options.key.as_ref()) {
            Ok(d) => d,
            Err(fault) => {
                match fault {
                    PacketFault::BadMagic | PacketFault::UnsupportedVersion { .. } => {
                        self.counters.foreign += 1;
                    }
                    PacketFault::BadChecksum => self.counters.corrupted += 1,
                    PacketFault::KeyNeeded | PacketFault::BadTag => {
                        self.counters.unauthenticated += 1;
                    }
                    _ => self.counters.malformed += 1,
                }
                return Handled::Refused(Refusal::Malformed(fault));
            }
        };
        if self.options.key.is_some() && !authenticated {
            self.counters.unauthenticated += 1;
            return Handled::Refused(Refusal::Unauthenticated);
        }
        let Some(i) = self.index_of(packet.board) else {
            self.counters.unknown_board += 1;
            return Handled::Refused(Refusal::UnknownBoard(packet.board));
        };
        match packet.body {
            Body::Sample {
                device_time_us,
                payload,
            } => self.sample(
                i,
                from,
                packet.boot,
                packet.seq,
                device_time_us,
                Value::Quat(payload.quat()),
                now_us,
            ),
            Body::RawSample {
                device_time_us,
                payload,
            } => self.sample(
                i,
                from,
                packet.boot,
                packet.seq,
                device_time_us,
                Value::Raw(payload.reading()),
                now_us,
            ),
            Body::SyncResponse {
                device_receive_us,
                device_send_us,
                ..
            } => self.response(
                i,
                from,
                packet.boot,
                packet.seq,
                device_receive_us,
                device_send_us,
                now_us,
            ),
            Body::Hello { rate_hz, .. } => match self.admit(i, from, packet.boot, now_us) {
                Ok(()) => {
                    #[cfg(feature = "fusion")]
                    {
                        self.boards[i].raw.hello_rate_hz = Some(rate_hz);
                    }
                    let _ = rate_hz;
                    Handled::Hello(i)
                }
                Err(r) => Handled::Refused(r),
            },
            Body::SyncRequest { .. } => {
                self.counters.unexpected += 1;
                Handled::Refused(Refusal::Unexpected)
            }
        }
    }

    /// Admission of a packet for board `i` from `from` with `boot`: binds,
    /// rebinds, or refuses, as the [module docs](self) say.
    fn admit(&mut self, i: usize, from: SocketAddr, boot: u32, now_us: u64) -> Result<(), Refusal> {
        let keyed = self.options.key.is_some();
        let silence = s_to_us(self.options.rebind_silence_s);
        let b = &mut self.boards[i];
        let same_source = b.source == Some(from);
        let same_boot = b.boot == Some(boot);
        if same_source && same_boot {
            b.last_heard_us = Some(now_us);
            return Ok(());
        }
        let bound = b.source.is_some();
        let silent = b
            .last_heard_us
            .is_none_or(|t| now_us.saturating_sub(t) >= silence);
        // Another source, with the bound boot, or while the bound source
        // still speaks: refused.
        if bound && !same_source && (same_boot || !silent) {
            b.counters.source_refused += 1;
            b.refused_at_us = Some(now_us);
            return Err(Refusal::SourceRefused);
        }
        if keyed {
            // Binds once the board answers a fresh request.
            // One candidate per source: a source's newer boot replaces
            // its own; a new source takes a free place, or the one that
            // has had the most challenges unanswered.
            let fresh = Pending {
                source: from,
                boot,
                request: None,
                tries: 0,
            };
            if let Some(slot) = b
                .pending
                .iter_mut()
                .find(|p| p.is_some_and(|p| p.source == from))
            {
                if slot.is_some_and(|p| p.boot != boot) {
                    *slot = Some(fresh);
                }
            } else if let Some(slot) = b.pending.iter_mut().find(|p| p.is_none()) {
                *slot = Some(fresh);
            } else if let Some(slot) = b
                .pending
                .iter_mut()
                .max_by_key(|p| p.map_or(0, |p| p.tries))
            {
                *slot = Some(fresh);
            }
            return Err(Refusal::AwaitingChallenge);
        }
        b.bind(from, boot, now_us);
        Ok(())
    }

    /// Whether board `index` reports in a heading shared with the others:
    /// `Some(true)` for a raw board with a magnetometer (its 9D
    /// orientation, east-north-up), `Some(false)` for a raw 6-axis board
    /// (a heading of its own, drifting), `None` for a board of
    /// orientations (its fusion's, not said) or one not heard yet.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::live::receiver::{Receiver, ReceiverOptions};
    ///
    /// let rx = Receiver::new(&[0], ReceiverOptions::default())?;
    /// assert_eq!(rx.heading_shared(0), None);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn heading_shared(&self, index: usize) -> Option<bool> {
        let b = self.boards.get(index)?;
        #[cfg(feature = "fusion")]
        if b.kind == Some(5) {
            return Some(b.raw.nine_d);
        }
        let _ = b;
        None
    }

    #[allow(clippy::too_many_arguments)]
    fn response(
        &mut self,
        i: usize,
        from: SocketAddr,
        boot: u32,
        request: u32,
        t2: u64,
        t3: u64,
        now_us: u64,
    ) -> Handled {
        let keyed = self.options.key.is_some();
        let b = &mut self.boards[i];
        // The answer to a challenge binds (keyed mode).
        let challenge = b.pending.iter().flatten().copied().find(|p| {
            p.source == from && p.boot == boot && p.request.is_some_and(|(id, _)| id == request)
        });
        if challenge.is_none()
            && let Err(r) = self.admit(i, from, boot, now_us)
        {
            return Handled::Refused(r);
        }
        let b = &mut self.boards[i];
        let Some(slot) = b
            .outstanding
            .iter()
            .position(|r| r.is_some_and(|r| r.id == request && r.boot == boot && r.to == from))
        else {
            b.counters.bad_responses += 1;
            return Handled::Refused(Refusal::BadResponse);
        };
        let Some(sent) = b.outstanding[slot].take() else {
            return Handled::Refused(Refusal::BadResponse);
        };
        let to_i64 = |t: u64| i64::try_from(t).unwrap_or(i64::MAX);
        let e = Exchange {
            // our own record of t1: a forged echo cannot move it
            host_send_us: to_i64(sent.t1_us),
            device_receive_us: to_i64(t2),
            device_send_us: to_i64(t3),
            host_receive_us: to_i64(now_us),
        };
        if e.check(self.options.clock.max_round_trip_us).is_err() {
            b.counters.bad_responses += 1;
            return Handled::Refused(Refusal::BadResponse);
        }
        if keyed && challenge.is_some() {
            b.bind(from, boot, now_us);
        }
        let outliers = b.clock.outliers();
        match b.clock.push(e) {
            Ok(Update::Kept) => {
                if b.clock.outliers() > outliers {
                    b.counters.outlier_exchanges += 1;
                } else {
                    #[allow(clippy::cast_precision_loss)]
                    b.timing.exchanged(t3 as f64, CLOCK_WINDOW);
                }
            }
            Ok(Update::Step) => {
                // The board's clock jumped: its samples and numbers are of
                // another timeline.
                b.counters.clock_steps += 1;
                b.samples.clear();
                #[cfg(feature = "fusion")]
                b.raw.forget_frames();
                b.window = SeqWindow::default();
                b.timing = Timing::default();
            }
            Err(_) => {
                b.counters.bad_responses += 1;
                return Handled::Refused(Refusal::BadResponse);
            }
        }
        b.counters.exchanges += 1;
        // A long round trip widens the bound (a step could hide in it): ask
        // again soon rather than a whole period later.
        let widened = b
            .clock
            .estimate()
            .is_some_and(|est| est.newest_bound_us > 2.0 * est.bound_us + 1000.0);
        if b.clock.is_established() {
            b.rebooted = false;
        }
        if !b.clock.is_established() || widened {
            // confirm soon (the spacing of requests still applies)
            b.next_sync_us = b.next_sync_us.min(now_us);
        }
        Handled::Exchange(i)
    }

    /// The next packet to send at host time `now_us`, encoded into the
    /// front of `buf` (at least [`MAX_PACKET`] bytes): a sync request to a
    /// bound board (or to a source that asks to be bound, in keyed mode)
    /// whose time has come. Call until `None`.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::live::receiver::{Receiver, ReceiverOptions};
    /// use mimu_calib::live::wire::MAX_PACKET;
    ///
    /// let mut rx = Receiver::new(&[0], ReceiverOptions::default())?;
    /// let mut buf = [0u8; MAX_PACKET];
    /// assert_eq!(rx.poll_transmit(0, &mut buf), None); // no board is bound: nothing to send
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn poll_transmit(&mut self, now_us: u64, buf: &mut [u8]) -> Option<Transmit> {
        let n = self.boards.len();
        let period = s_to_us(self.options.sync_period_s);
        let min_interval = s_to_us(self.options.min_sync_interval_s);
        let max_rt = u64::try_from(self.options.clock.max_round_trip_us).unwrap_or(u64::MAX);
        for k in 0..n {
            let i = (self.sync_cursor + k) % n;
            let b = &mut self.boards[i];
            // Requests unanswered for longer than a round trip may be are gone.
            for slot in &mut b.outstanding {
                if slot.is_some_and(|r| now_us.saturating_sub(r.t1_us) > max_rt) {
                    *slot = None;
                }
            }
            let spaced = b
                .last_request_us
                .is_none_or(|t| now_us.saturating_sub(t) >= min_interval);
            if !spaced {
                continue;
            }
            // A challenge first, then the bound source's periodic request.
            for slot in &mut b.pending {
                if slot.is_some_and(|p| {
                    p.tries >= CHALLENGES
                        && p.request
                            .is_some_and(|(_, sent)| now_us.saturating_sub(sent) > period)
                }) {
                    *slot = None;
                }
            }
            // the due candidate with the fewest challenges so far
            let due = (0..CANDIDATES)
                .filter(|&k| {
                    b.pending[k].is_some_and(|p| {
                        p.request
                            .is_none_or(|(_, sent)| now_us.saturating_sub(sent) > period)
                    })
                })
                .min_by_key(|&k| b.pending[k].map_or(u8::MAX, |p| p.tries));
            let (to, boot, challenge) = match due.and_then(|k| b.pending[k].map(|p| (k, p))) {
                Some((k, p)) => (p.source, p.boot, Some(k)),
                None => match (b.source, b.boot) {
                    (Some(s), Some(boot)) if now_us >= b.next_sync_us => (s, boot, None),
                    _ => continue,
                },
            };
            let id = self.next_request_id();
            let packet = Packet {
                board: self.boards[i].id,
                boot,
                seq: id,
                body: Body::SyncRequest {
                    host_send_us: now_us,
                },
            };
            let Ok(len) = packet.encode(buf, self.options.key.as_ref()) else {
                return None;
            };
            let b = &mut self.boards[i];
            if let Some(k) = challenge {
                if let Some(p) = b.pending[k].as_mut() {
                    p.request = Some((id, now_us));
                    p.tries += 1;
                }
            } else {
                b.next_sync_us = now_us + period;
            }
            b.outstanding[b.next_outstanding] = Some(Request {
                id,
                boot,
                to,
                t1_us: now_us,
            });
            b.next_outstanding = (b.next_outstanding + 1) % OUTSTANDING;
            b.last_request_us = Some(now_us);
            b.counters.requests_sent += 1;
            self.sync_cursor = (i + 1) % n;
            return Some(Transmit { to, len });
        }
        None
    }

    /// The next host time at which [`Receiver::poll_transmit`] may have a
    /// request to send, microseconds; `None` while no board is bound.
    #[must_use]
    pub fn transmit_due_us(&self) -> Option<u64> {
        let min_interval = s_to_us(self.options.min_sync_interval_s);
        let period = s_to_us(self.options.sync_period_s);
        self.boards
            .iter()
            .filter(|b| b.source.is_some() || b.pending.iter().any(Option::is_some))
            .map(|b| {
                let spaced = b.last_request_us.map_or(0, |t| t + min_interval);
                let challenges = b.pending.iter().flatten().map(|p| match p.request {
                    None => 0,
                    Some((_, sent)) => sent + period,
                });
                let periodic = b.source.is_some().then_some(b.next_sync_us);
                let due = challenges.chain(periodic).min().unwrap_or(u64::MAX);
                due.max(spaced)
            })
            .min()
    }

    /// The next host time at which [`Receiver::poll_transmit`] or
    /// [`Receiver::next_frame`] may have something, microseconds; `None`
    /// while no board is bound.
    #[must_use]
    pub fn poll_timeout(&self) -> Option<u64> {
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let frame = self
            .next_frame_us
            .map(|t| (t + self.options.latency_s * 1e6).max(0.0) as u64);
        match (self.transmit_due_us(), frame) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }

    /// The next frame, if host time `now_us` is far enough past it, into
    /// `frame` (from [`Receiver::new_frame`]); `false` if none is due.
    ///
    /// A frame is due `latency_s` after its time, and waits (up to each
    /// board's hold) for a live board that has nothing at or after its
    /// time yet. Absent boards are marked in [`Frame::present`]; a frame in
    /// which no board is present is not made. After a pause, the frames
    /// missed are made in order, from the data kept.
    ///
    /// # Example
    ///
    /// See the tests in `tests/live/receiver.rs`, and
    /// [`Host`](super::host::Host) for the loop around it.
    pub fn next_frame(&mut self, now_us: u64, frame: &mut Frame) -> bool {
        if frame.present.len() != self.boards.len()
            || frame.glob_from_sensor.len() != self.boards.len()
            || frame.time_bound_us.len() != self.boards.len()
        {
            return false;
        }
        let period = 1e6 / self.options.rate_hz;
        let ready_until = us(now_us) - self.options.latency_s * 1e6;
        let max_bound = self.options.max_clock_bound_us;
        let hold_us = self.options.resample.max_hold_s * 1e6;
        let stale_us = self.options.stale_after_s * 1e6;
        let now = us(now_us);
        #[cfg(feature = "fusion")]
        for i in 0..self.boards.len() {
            self.release_raw(i, now_us);
        }
        let sized = frame.acc_sensor.len() == self.boards.len()
            && frame.gyr_sensor.len() == self.boards.len();
        loop {
            // Start at the earliest time any usable board has data for.
            if self.next_frame_us.is_none() {
                self.next_frame_us = self.earliest_after(f64::NEG_INFINITY, ready_until);
            }
            let Some(t) = self.next_frame_us.filter(|t| *t <= ready_until) else {
                return false;
            };
            // Wait for a live board with nothing at or after t yet, while its
            // hold lasts (a late or lost sample).
            let waiting = self.boards.iter().any(|b| {
                let (Some(est), Some(newest), Some(heard)) = (
                    b.usable_clock(t, max_bound),
                    b.samples.newest_us(),
                    b.last_sample_us,
                ) else {
                    return false;
                };
                let newest_host = newest - est.offset_at_us(t);
                now - us(heard) <= stale_us
                    && newest_host < t
                    && ready_until < newest_host + hold_us
            });
            if waiting {
                return false;
            }
            self.next_frame_us = Some(t + period);
            let mut any = false;
            for (i, b) in self.boards.iter_mut().enumerate() {
                frame.present[i] = false;
                frame.time_bound_us[i] = f64::INFINITY;
                if sized {
                    frame.acc_sensor[i] = None;
                    frame.gyr_sensor[i] = None;
                }
                let Some(est) = b.usable_clock(t, max_bound) else {
                    continue;
                };
                let device_t = t + est.offset_at_us(t);
                if let Some((q, held_us)) = b.samples.sample_at(device_t) {
                    frame.glob_from_sensor[i] = q;
                    frame.present[i] = true;
                    frame.time_bound_us[i] = est.bound_at_us(t) + b.timing.widening_us() + held_us;
                    any = true;
                    #[cfg(feature = "fusion")]
                    if sized
                        && b.kind == Some(5)
                        && let Some((acc, gyr)) = b.raw.vectors_at(device_t, hold_us)
                    {
                        frame.acc_sensor[i] = Some(acc);
                        frame.gyr_sensor[i] = Some(gyr);
                    }
                }
                // What no later frame needs (a little slack for the estimate
                // moving within its bound).
                b.samples.prune_before(device_t - 2.0 * max_bound - period);
            }
            if any {
                frame.t_us = t;
                self.frames += 1;
                self.first_frame_us.get_or_insert(t);
                return true;
            }
            // Nobody has anything at t: on to the grid point at the next data.
            match self.earliest_after(t, ready_until) {
                Some(next) => skip_to_data(&mut self.next_frame_us, t, next, period),
                None => return false,
            }
        }
    }

    /// The host time of the earliest sample after host time `t_us`, among
    /// the boards whose clocks are usable at `at_us`.
    fn earliest_after(&self, t_us: f64, at_us: f64) -> Option<f64> {
        let max_bound = self.options.max_clock_bound_us;
        self.boards
            .iter()
            .filter_map(|b| {
                let est = b.usable_clock(at_us, max_bound)?;
                let offset = est.offset_at_us(at_us);
                let device = b.samples.first_after(t_us + offset)?;
                Some(device - offset)
            })
            .reduce(f64::min)
    }

    /// Board `index`'s status at host time `now_us`.
    ///
    /// # Errors
    ///
    /// [`LiveError::NoSuchSensor`] for an index past the boards.
    ///
    /// # Example
    ///
    /// See [`Receiver::new`].
    pub fn status(&self, index: usize, now_us: u64) -> Result<BoardStatus, LiveError> {
        let b = self.boards.get(index).ok_or(LiveError::NoSuchSensor {
            sensor: index,
            n_sensors: self.boards.len(),
        })?;
        let o = &self.options;
        let now = us(now_us);
        let age_s = b
            .last_sample_us
            .map_or(f64::INFINITY, |t| us(now_us.saturating_sub(t)) / 1e6);
        let clock_bound_us = if b.clock.is_established() {
            b.clock.estimate().map_or(f64::INFINITY, |e| {
                e.bound_at_us(now) + b.timing.widening_us()
            })
        } else {
            f64::INFINITY
        };
        let within =
            |at: Option<u64>, s: f64| at.is_some_and(|t| us(now_us.saturating_sub(t)) <= s * 1e6);
        let state = if within(b.refused_at_us, o.refused_shown_s) {
            BoardState::SourceRefused
        } else if b.source.is_none() || b.last_sample_us.is_none() {
            BoardState::Silent
        } else if age_s > o.stale_after_s {
            BoardState::Stale
        } else if within(b.overflowed_at_us, 1.0) {
            BoardState::TooFast
        } else if !(clock_bound_us <= o.max_clock_bound_us) {
            if b.rebooted {
                BoardState::Rebooted
            } else {
                BoardState::Unsynced
            }
        } else {
            BoardState::Live
        };
        // 0 once the last second's bucket is more than a second old
        let rate_hz = if now_us.saturating_sub(b.rate_bucket_start_us) > 2_000_000 {
            0.0
        } else {
            b.rate_hz
        };
        Ok(BoardStatus {
            board: b.id,
            state,
            counters: b.counters,
            rate_hz,
            age_s,
            clock_bound_us,
            source: b.source,
            boot: b.boot,
        })
    }
}

impl core::fmt::Debug for Receiver {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Receiver")
            .field("boards", &self.board_ids())
            .field("counters", &self.counters)
            .field("frames", &self.frames)
            .finish_non_exhaustive()
    }
}

// A buffer of this size takes any packet the receiver sends.
const _: () = assert!(MAX_PACKET >= 16 + 8 + 16 + 4);
