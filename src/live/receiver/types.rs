//! What the receiver takes and gives: its options, each board's state,
//! counters and status, the outcome of a packet, and frames.

use alloc::vec::Vec;
use core::net::SocketAddr;

use glam::{Quat, Vec3};

use crate::live::clock::ClockOptions;
use crate::live::wire::{Key, PacketFault};
use crate::math::resample::ResampleOptions;

/// How many sequence numbers back a late sample is still put in its place.
pub const REORDER_WINDOW: u32 = 128;

/// How the receiver works, with units.
#[derive(Debug, Clone)]
pub struct ReceiverOptions {
    /// Frames per second on the host clock (default 100).
    pub rate_hz: f64,
    /// How far behind the host clock frames are made, seconds (default
    /// 0.06: enough for Wi-Fi), so that every board's samples around a
    /// frame's time have arrived.
    pub latency_s: f64,
    /// Gaps and holds of each board's samples.
    pub resample: ResampleOptions,
    /// The clock model.
    pub clock: ClockOptions,
    /// How often each board is asked for its clock, seconds (default 0.2).
    pub sync_period_s: f64,
    /// The shortest time between two requests to one board, seconds
    /// (default 0.05): the rate bound when a board asks to be (re)bound.
    pub min_sync_interval_s: f64,
    /// A board whose clock bound exceeds this is unsynced and left out of
    /// frames, microseconds (default 5000).
    pub max_clock_bound_us: f64,
    /// A board silent this long is stale, seconds (default 0.25).
    pub stale_after_s: f64,
    /// A sample older than this on arrival is refused, seconds (default 2).
    pub max_sample_age_s: f64,
    /// How long a bound source must be silent before another may take its
    /// board with a new boot id, seconds (default 0.5).
    pub rebind_silence_s: f64,
    /// How long a refused source keeps a board's state at
    /// [`BoardState::SourceRefused`], seconds (default 2).
    pub refused_shown_s: f64,
    /// How long a raw board's samples wait for a late one before its gap
    /// is filled, seconds (default 0.03: within the frames' latency).
    pub raw_hold_s: f64,
    /// The filter of raw boards (feature `fusion`).
    #[cfg(feature = "fusion")]
    #[cfg_attr(docsrs, doc(cfg(feature = "fusion")))]
    pub fusion: crate::fusion::FusionOptions,
    /// The pre-shared key: when set, every packet must carry a valid tag.
    pub key: Option<Key>,
    /// Seeds the request ids, which a forger would have to guess.
    pub seed: u64,
}

impl Default for ReceiverOptions {
    fn default() -> Self {
        Self {
            rate_hz: 100.0,
            latency_s: 0.06,
            resample: ResampleOptions::default(),
            clock: ClockOptions::default(),
            sync_period_s: 0.2,
            min_sync_interval_s: 0.05,
            max_clock_bound_us: 5000.0,
            stale_after_s: 0.25,
            max_sample_age_s: 2.0,
            rebind_silence_s: 0.5,
            refused_shown_s: 2.0,
            raw_hold_s: 0.03,
            #[cfg(feature = "fusion")]
            fusion: crate::fusion::FusionOptions::default(),
            key: None,
            seed: 0x6d69_6d75_2d63_616c,
        }
    }
}

/// One board's state, as a UI shows it. See [`Receiver::status`](super::Receiver::status).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum BoardState {
    /// Never heard from.
    Silent,
    /// Samples arriving, clock established and within its bound: in frames.
    Live,
    /// No sample for [`ReceiverOptions::stale_after_s`]: out of frames.
    Stale,
    /// Samples arriving, but the clock is not (yet) established, or its
    /// bound is too large: out of frames.
    Unsynced,
    /// The board rebooted (a new boot id) and its clock is being
    /// established again: out of frames.
    Rebooted,
    /// Another source sent packets as this board lately; they were
    /// refused. The board's own samples still go into frames.
    SourceRefused,
    /// The board sends faster than its buffer holds: samples are being
    /// dropped (counted in `overflowed`).
    TooFast,
}

impl core::fmt::Display for BoardState {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Self::Silent => "silent",
            Self::Live => "live",
            Self::Stale => "stale",
            Self::Unsynced => "unsynced",
            Self::Rebooted => "rebooted",
            Self::SourceRefused => "source refused",
            Self::TooFast => "too fast",
        })
    }
}

/// One board's counters. Every sample received is counted once in
/// `received` and, if it was not used, once more in exactly one of the
/// reasons.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct BoardCounters {
    /// Samples admitted (from the bound source, with the current boot).
    pub received: u64,
    /// Samples never received: gaps in the sequence numbers, counted once
    /// [`REORDER_WINDOW`] newer samples have arrived.
    pub lost: u64,
    /// Samples received again (the same sequence number): dropped.
    pub duplicates: u64,
    /// Samples that arrived out of order within the window, and were used.
    pub reordered: u64,
    /// Samples older than the window: dropped.
    pub too_old: u64,
    /// Samples whose device time is impossible for the board's clock (in
    /// the future, or long past): dropped.
    pub bad_time: u64,
    /// Samples whose quaternion is not finite and unit, or whose raw
    /// values are not finite: dropped.
    pub invalid: u64,
    /// Samples that arrived before the board's clock was established: not
    /// used.
    pub before_sync: u64,
    /// Samples that arrived after the frames of their time had been made.
    pub late: u64,
    /// Samples dropped from a full buffer.
    pub overflowed: u64,
    /// Packets for this board from another source, refused.
    pub source_refused: u64,
    /// Reboots seen (a new boot id).
    pub reboots: u64,
    /// Clock exchanges used.
    pub exchanges: u64,
    /// Sync responses refused: unknown request, wrong boot, impossible
    /// timestamps.
    pub bad_responses: u64,
    /// Steps of the board's clock detected, forwards or backwards, by an
    /// exchange or by its own sample times (`timing_steps`): the filter
    /// restarted.
    pub clock_steps: u64,
    /// Sync requests sent to this board.
    pub requests_sent: u64,
    /// Of `clock_steps`, those seen in the board's own sample times
    /// between exchanges (a time going back against a newer sequence
    /// number, or an interval far from its period): the board left frames
    /// until its next exchange.
    pub timing_steps: u64,
    /// Sync exchanges whose round trip was an outlier: kept, but they did
    /// not set the bound.
    pub outlier_exchanges: u64,
    /// Samples of the other kind than the board sent first this boot
    /// (orientations from a raw board, or raw samples from one that sends
    /// orientations): dropped.
    pub mixed_kinds: u64,
    /// Raw samples in a build without feature `fusion`: dropped.
    pub no_fusion: u64,
    /// Raw samples the filter could not take in order: they arrived after
    /// it had gone past their number (their gap filled), or had to leave a
    /// full hold before the board's rate was known. Dropped.
    pub unfused: u64,
    /// Raw samples never received whose place in the filter was filled,
    /// interpolating their neighbours (not counted in `received`; counted
    /// in `lost` as well, once the sequence window has passed them).
    pub filled: u64,
    /// A raw board's filter restarted after a gap too long to fill
    /// ([`MAX_FILL_S`](super::MAX_FILL_S)): its heading, without a
    /// magnetometer, starts again.
    pub fusion_restarts: u64,
}

/// What [`Receiver::status`](super::Receiver::status) says of one board.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct BoardStatus {
    /// The board's id.
    pub board: u16,
    /// Its state now.
    pub state: BoardState,
    /// Its counters.
    pub counters: BoardCounters,
    /// Samples received over the last whole second, Hz.
    pub rate_hz: f64,
    /// Seconds since its newest sample arrived: never negative, infinite
    /// before the first.
    pub age_s: f64,
    /// The clock's error bound now, microseconds (infinite while unsynced).
    pub clock_bound_us: f64,
    /// The source it is bound to.
    pub source: Option<SocketAddr>,
    /// Its boot id.
    pub boot: Option<u32>,
}

/// The receiver's own counters: packets that never reached a board.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ReceiverCounters {
    /// Datagrams handled.
    pub packets: u64,
    /// Not ours, or of another version.
    pub foreign: u64,
    /// Failed the CRC: corrupted on the way.
    pub corrupted: u64,
    /// Well formed by the CRC but malformed (size, kind, flags, encoding).
    pub malformed: u64,
    /// Without a valid tag while a key is set, or with a tag and no key.
    pub unauthenticated: u64,
    /// For a board id not configured: no reply.
    pub unknown_board: u64,
    /// A kind the host never receives (a sync request).
    pub unexpected: u64,
}

/// Why [`Receiver::handle`](super::Receiver::handle) did not use a packet.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Refusal {
    /// It does not decode.
    Malformed(PacketFault),
    /// A key is set and it has no valid tag.
    Unauthenticated,
    /// The board id is not configured.
    UnknownBoard(u16),
    /// Another source is bound to the board.
    SourceRefused,
    /// A new binding waits for the board to answer a sync request.
    AwaitingChallenge,
    /// A repeated sample.
    Duplicate,
    /// A sample older than the reorder window.
    TooOld,
    /// A sample time impossible for the board's clock.
    BadTime,
    /// A quaternion that is not finite and unit, or raw values that are
    /// not finite.
    Invalid,
    /// A sample of the other kind than the board sends this boot.
    MixedKinds,
    /// A raw sample in a build without feature `fusion`.
    NoFusion,
    /// A raw sample after the filter had gone past its number.
    Unfused,
    /// A sample before the board's clock is established.
    BeforeSync,
    /// A sync response to no outstanding request, or with impossible
    /// timestamps.
    BadResponse,
    /// A kind the host does not take.
    Unexpected,
}

/// What [`Receiver::handle`](super::Receiver::handle) did with a packet.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Handled {
    /// A sample, kept for frames (board index).
    Sample(usize),
    /// A clock exchange, used (board index).
    Exchange(usize),
    /// A hello (board index).
    Hello(usize),
    /// Refused, and counted.
    Refused(Refusal),
}

/// A packet to send: `len` bytes at the front of the buffer given to
/// [`Receiver::poll_transmit`](super::Receiver::poll_transmit), to `to`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Transmit {
    /// The destination.
    pub to: SocketAddr,
    /// The packet's length.
    pub len: usize,
}

/// One frame: every board's `glob_from_sensor` at one host time, with
/// which are present and how well their clocks are known.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// The frame's host time, microseconds.
    pub t_us: f64,
    /// Every board's orientation, in the receiver's board order (a stale
    /// value where the board is absent).
    pub glob_from_sensor: Vec<Quat>,
    /// Whether each board has a value in this frame.
    pub present: Vec<bool>,
    /// Each present board's time bound, microseconds: its value is the
    /// board's orientation at a true time within this of `t_us`. It is the
    /// clock's bound at the frame's time, plus, for a value held past the
    /// board's newest sample, how long it has been held.
    pub time_bound_us: Vec<f64>,
    /// Each present board's specific force in its own frame, m/s² (what a
    /// still accelerometer reads: 9.81 upward), where it sent one with
    /// this value; `None` otherwise. The crate's raw boards (wire kind 5)
    /// send theirs, interpolated at the value's time; its boards of
    /// orientations send none. The heading through the joints needs them
    /// ([`heading`](crate::heading)).
    pub acc_sensor: Vec<Option<Vec3>>,
    /// Each present board's angular rate in its own frame, rad/s, where it
    /// sent one with this value (the crate's raw boards, interpolated at
    /// the value's time); `None` otherwise. The heading through the
    /// joints takes them for the orientations' derivatives
    /// ([`Pipeline::push_with_rates`](crate::pipeline::Pipeline::push_with_rates)).
    pub gyr_sensor: Vec<Option<Vec3>>,
    /// Where the protocol stamps each value by its arrival (SlimeVR's,
    /// whose frames hold values interpolated at the frame's time): every
    /// sample that arrived since the frame before, up to this one's time,
    /// oldest first, once each, as it came. A recording writes these, so
    /// that it holds each sample once at its arrival time. Empty for the
    /// crate's own boards, whose frames are their timestamped samples
    /// resampled at the frame's time.
    pub arrivals: Vec<Arrival>,
    /// Whether the receiver stamps values by their arrival (SlimeVR's):
    /// then [`Frame::arrivals`] are the samples (none, in a frame with no
    /// new one), and a recording writes them rather than the frame.
    pub by_arrival: bool,
}

/// One sample as it arrived ([`Frame::arrivals`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arrival {
    /// Its sensor, in the receiver's order.
    pub sensor: usize,
    /// Its arrival, host microseconds.
    pub t_us: f64,
    /// Its orientation, as sent.
    pub glob_from_sensor: Quat,
    /// Its specific force in the sensor's frame, m/s², where the tracker
    /// sent an acceleration with it (within 20 ms before it).
    pub acc_sensor: Option<Vec3>,
}

impl Frame {
    /// An empty frame for `n` boards.
    #[must_use]
    pub fn new(n: usize) -> Self {
        Self {
            t_us: f64::NAN,
            glob_from_sensor: alloc::vec![Quat::IDENTITY; n],
            present: alloc::vec![false; n],
            time_bound_us: alloc::vec![f64::INFINITY; n],
            acc_sensor: alloc::vec![None; n],
            gyr_sensor: alloc::vec![None; n],
            // a few per sensor between two frames, allocated once
            arrivals: Vec::with_capacity(4 * n),
            by_arrival: false,
        }
    }

    /// The frame's host time in seconds, the unit of every file, recording
    /// and session ([time in the crate](crate#conventions)).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::live::receiver::Frame;
    ///
    /// let frame = Frame { t_us: 2_500_000.0, ..Frame::new(3) };
    /// assert_eq!(frame.t_s(), 2.5);
    /// ```
    #[must_use]
    pub fn t_s(&self) -> f64 {
        self.t_us / 1e6
    }

    /// Whether every board is present.
    #[must_use]
    pub fn is_complete(&self) -> bool {
        self.present.iter().all(|&p| p)
    }

    /// How many boards are present.
    #[must_use]
    pub fn n_present(&self) -> usize {
        self.present.iter().filter(|&&p| p).count()
    }
}

/// A sample's value as it came: an orientation (kind 1) or raw (kind 5).
#[derive(Clone, Copy)]
pub(crate) enum Value {
    Quat(Quat),
    Raw(crate::live::wire::RawReading),
}

impl Value {
    pub(crate) const fn kind(&self) -> u8 {
        match self {
            Self::Quat(_) => 1,
            Self::Raw(_) => 5,
        }
    }
}

/// Host microseconds as `f64` (exact below 2^53).
#[allow(clippy::cast_precision_loss)]
pub(crate) fn us(t: u64) -> f64 {
    t as f64
}

/// Seconds to whole microseconds, saturating.
#[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
pub(crate) fn s_to_us(s: f64) -> u64 {
    (s.max(0.0) * 1e6) as u64
}

/// After a frame time `t_us` with nothing to show: the next frame time is
/// the grid point (every `period_us` from `t_us`) at or before the next
/// data at `next_us`, when that is more than a period ahead. Both
/// receivers' frame clocks skip a silence this way.
pub(crate) fn skip_to_data(
    next_frame_us: &mut Option<f64>,
    t_us: f64,
    next_us: f64,
    period_us: f64,
) {
    if next_us > t_us + period_us {
        *next_frame_us =
            Some(t_us + crate::math::floor_f64((next_us - t_us) / period_us) * period_us);
    }
}
