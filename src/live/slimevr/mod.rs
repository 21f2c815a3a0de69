//! SlimeVR's tracker protocol, received sans-IO: so that existing SlimeVR
//! trackers (ESP8266/ESP32 with a BNO055, `BNO08x`, BMI160, ICM-series, ...,
//! and the phone apps that speak the protocol) feed the crate's frames,
//! guided session and recordings without new firmware.
//!
//! Shaped like the crate's own [`Receiver`](super::receiver::Receiver):
//! bytes, their source and the host time in ([`SlimeReceiver::handle`]);
//! packets to send ([`SlimeReceiver::poll_transmit`]), frames
//! ([`SlimeReceiver::next_frame`], the same [`Frame`]) and each IMU's
//! status ([`SlimeReceiver::status`]) out. No socket and no clock is read
//! inside. The byte layout is in [`packet`].
//!
//! ```text
//!  handle(bytes, from, now) ─┬─ handshake (type 3) ─ listed MAC? ─ bind to `from`, answer ─┐
//!                            │                        unlisted: counted, no answer          │
//!                            └─ anything else ─ from a bound address? ─ newer number? ─ rotations (17, 1, 23): kept, stamped `now`
//!                                                                                      sensor info (15): kept, acknowledged
//!                                                                                      feature flags (22): answered (bundle)
//!                                                                                      ping echo (10): round trip
//!  poll_transmit(now)  <── answers, then a heartbeat and a ping per bound tracker every 500 ms
//!  next_frame(now)     <── every IMU's last value at or before the frame's time
//! ```
//!
//! **Trackers and IMUs.** Only the IMUs given to [`SlimeReceiver::new`]
//! exist, by their tracker's MAC and their id on it ([`ImuId`]); each is a
//! sensor of its own in the frames, in the order given. A handshake from
//! any other MAC is counted and not answered (SlimeVR-Server too stops
//! answering unknown MACs), so an unlisted tracker never starts
//! streaming. A tracker is bound to the address and port its handshake
//! came from; a packet from any other address is refused and counted. A
//! new handshake from the bound address (a reboot: the tracker sends from
//! the server's port, so it comes back from the same address) rebinds it
//! at once, its packet numbers from the start; a handshake for a bound MAC
//! from another address is refused while the bound one has been heard
//! within [`SlimeOptions::rebind_silence_s`], and rebinds it after.
//!
//! **Packet numbers.** A packet is taken only if its number is newer than
//! the last one taken from its tracker (0, the number of echoed pings, is
//! always taken and changes nothing): a late, duplicated or replayed
//! packet is refused and counted. SlimeVR has no sample times, so an older
//! packet's value is of no use anyway.
//!
//! **Times.** SlimeVR's packets carry no sample time: each value is
//! stamped with its arrival on the host clock. Its true time is earlier by
//! the one-way network delay and, for a bundled packet, up to the ~10 ms a
//! bundle gathers; each value's time bound in a frame is the tracker's
//! last measured round trip (the whole of it: an upper bound of the
//! one-way delay) plus [`SlimeOptions::bundle_jitter_s`]. A tracker sends a
//! rotation only when it changed (by 1e-4 in some component): a still
//! tracker sends almost nothing, so silence with a live heartbeat means
//! "unchanged". A frame holds each IMU's value at the frame's time:
//! slerped between the arrivals around it (trackers sample out of step
//! with each other: the newest value is up to a frame old, and a lag
//! times the rate of a turn looks like heading to the heading through the
//! joints), its acceleration likewise; where nothing came after it within
//! 100 ms (the resampler's rule), its last value, however old, for as
//! long as its tracker answers; never into a silence longer than
//! [`SlimeOptions::stale_after_s`] (a frame made later for a time inside
//! one, once the tracker is back, leaves it out).
//!
//! **Liveness.** Every bound tracker gets a heartbeat and a ping every 500
//! ms ([`SlimeOptions::heartbeat_period_s`], SlimeVR-Server's rate): a
//! tracker that hears nothing for 3 s drops the connection and searches
//! for a server again. A tracker from which nothing has come for
//! [`SlimeOptions::stale_after_s`] is stale and leaves the frames.
//!
//! **Accelerations.** A tracker that sends its linear acceleration (type
//! 23 with the rotation, or type 4 on its own, as the firmware does
//! whether the rotation changed or not) gives the frame its IMU's specific
//! force: the acceleration at the frame's time (between the arrivals
//! around it), unless the last before it is older than the rotation by
//! more than 20 ms (a tracker that stopped sending accelerations has none)
//! ([`Frame::acc_sensor`]): the linear acceleration, which the
//! firmware sends in the sensor's frame with gravity removed (SlimeVR-Server
//! turns it into the world with the raw rotation), plus gravity, 9.81 m/s²
//! up the tracker's z-up world seen from the sensor. Below protocol 22 the
//! firmware's acceleration is a quarter turn about z off its rotation's
//! frame, and it is turned back as SlimeVR-Server does. The heading through
//! the joints ([`heading`](crate::heading)) needs it.
//!
//! **What is never sent**: SlimeVR's resets, configuration flags, commands
//! and vibration. The receiver answers handshakes, sensor infos and
//! feature flags, and sends heartbeats and pings: nothing that changes a
//! tracker.
//!
//! **Security: none.** The protocol has no authentication and no
//! integrity check, and a MAC is whatever a tracker says it is: anyone who
//! can send to the host's port can pose as a listed tracker before it
//! handshakes, or after it has been silent for
//! [`SlimeOptions::rebind_silence_s`]. Keep the host on a network you
//! trust (the program binds to loopback unless told otherwise), list every
//! MAC, and watch the `source_refused` counters. Use the crate's own wire
//! format ([`wire`](super::wire), with a key) where that matters.
//!
//! **Heading.** A tracker reports `glob_from_sensor` in its IMU's z-up
//! world (SlimeVR-Server's `AXES_OFFSET` is the server's own turn to y-up,
//! not applied here: calibrate with `World::Enu`-like z up). A 6-axis IMU
//! (a BNO055 in SlimeVR's default IMUPLUS mode, a BMI160, an MPU6050) has
//! a heading of its own that drifts; only 9-axis IMUs share one.
//! [`ImuStatus::magnetometer`] says which, where the tracker does.
//!
//! # Example
//!
//! ```
//! use mimu_calib::Quat;
//! use mimu_calib::live::slimevr::{ImuId, SlimeHandled, SlimeOptions, SlimeReceiver, packet};
//!
//! let mac = "aa:bb:cc:00:00:01".parse()?;
//! let mut rx = SlimeReceiver::new(&[ImuId { mac, sensor: 0 }], SlimeOptions::default())?;
//! let tracker: std::net::SocketAddr = "192.168.1.20:6969".parse().expect("an address");
//! let mut buf = [0u8; packet::MAX_DATAGRAM];
//! // the tracker's handshake binds it, and is answered
//! let n = packet::encode_handshake(&mut buf, mac, 5, "0.5.0");
//! assert_eq!(rx.handle(&buf[..n], tracker, 0), SlimeHandled::Bound { tracker: 0 });
//! let reply = rx.poll_transmit(0, &mut buf).expect("the handshake's answer");
//! assert_eq!((reply.to, &buf[1..13]), (tracker, &b"Hey OVR =D 5"[..]));
//! // its rotations are kept, stamped on arrival
//! for k in 0..20u64 {
//!     let q = Quat::from_rotation_z(0.01 * k as f32);
//!     let n = packet::encode_rotation(&mut buf, k + 1, 0, q);
//!     rx.handle(&buf[..n], tracker, 10_000 * k);
//! }
//! let mut frame = rx.new_frame();
//! assert!(rx.next_frame(250_000, &mut frame));
//! assert!(frame.present[0]);
//! # Ok::<(), mimu_calib::Error>(())
//! ```

use alloc::collections::VecDeque;
use alloc::string::String;
use alloc::vec::Vec;
use core::net::SocketAddr;

use crate::live::LiveError;
use crate::live::receiver::{Arrival, BoardState, Frame, Transmit, s_to_us, skip_to_data, us};
use crate::math::rotation::check_quat;

pub mod packet;
mod types;

pub use packet::{Mac, SlimeFault};
use packet::{Message, kind};
pub use types::{
    Heard, ImuCounters, ImuId, ImuStatus, SlimeCounters, SlimeHandled, SlimeOptions, SlimeRefusal,
    imu_type_name, read_trackers,
};

mod imu;
use imu::{Imu, specific_force};

/// Answers that may wait at once (more are dropped and counted).
const MAX_REPLIES: usize = 256;

/// Trackers that discovery keeps at most (more are counted as unknown): a
/// flood of made-up MACs cannot grow it without bound.
const MAX_DISCOVERED: usize = 256;

/// One tracker: its MAC, where it is bound, its liveness.
#[derive(Debug, Clone)]
struct Tracker {
    mac: Mac,
    source: Option<SocketAddr>,
    last_number: Option<u64>,
    last_heard_us: Option<u64>,
    /// Packets taken since the last bind (a repeated handshake before any
    /// is a retry, not a reboot).
    since_bind: u64,
    next_heartbeat_us: u64,
    next_ping_us: u64,
    ping: Option<(i32, u64)>,
    round_trip_us: Option<f64>,
    refused_at_us: Option<u64>,
    rebooted_at_us: Option<u64>,
    firmware: String,
    handshake_imu: Option<u8>,
    /// Its handshake's protocol version (below 22, its accelerations are
    /// a quarter turn about z off its rotations' frame).
    protocol: i32,
    imus: Vec<usize>,
    /// Its last silences longer than the stale time, `(last heard, heard
    /// again)`, and its last binds, `(bound, bound)`, newest last: no frame
    /// inside a silence holds its value, and no frame after one (or after a
    /// bind) holds a value from before it.
    gaps: [(u64, u64); GAPS],
    n_gaps: usize,
}

/// Silences kept per tracker (the frames are at most a latency behind, so
/// only the last one or two ever matter).
const GAPS: usize = 4;

impl Tracker {
    fn new(mac: Mac) -> Self {
        Self {
            mac,
            source: None,
            last_number: None,
            last_heard_us: None,
            since_bind: 0,
            next_heartbeat_us: 0,
            next_ping_us: 0,
            ping: None,
            round_trip_us: None,
            refused_at_us: None,
            rebooted_at_us: None,
            firmware: String::new(),
            handshake_imu: None,
            protocol: 0,
            imus: Vec::new(),
            gaps: [(0, 0); GAPS],
            n_gaps: 0,
        }
    }

    fn push_gap(&mut self, gap: (u64, u64)) {
        if self.n_gaps == GAPS {
            self.gaps.copy_within(1.., 0);
            self.n_gaps -= 1;
        }
        self.gaps[self.n_gaps] = gap;
        self.n_gaps += 1;
    }

    /// Heard at `now_us`: a silence longer than `stale_us` before it is kept.
    fn heard(&mut self, now_us: u64, stale_us: u64) {
        if let Some(h) = self.last_heard_us
            && now_us.saturating_sub(h) > stale_us
        {
            self.push_gap((h, now_us));
        }
        self.last_heard_us = Some(now_us);
    }

    /// The end of its last silence or bind at or before `t_us`: a value
    /// from before it is not held at `t_us`.
    fn fresh_since(&self, t_us: f64) -> f64 {
        self.gaps[..self.n_gaps]
            .iter()
            .map(|&(_, b)| us(b))
            .filter(|&b| b <= t_us)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Whether it was live at host time `t_us`: heard within `stale_us`
    /// before it, and not inside one of its silences.
    fn live_at(&self, t_us: f64, stale_us: u64) -> bool {
        let stale = us(stale_us);
        let Some(h) = self.last_heard_us else {
            return false;
        };
        if t_us > us(h) + stale {
            return false;
        }
        !self.gaps[..self.n_gaps]
            .iter()
            .any(|&(a, b)| t_us > us(a) + stale && t_us < us(b))
    }
}

/// An answer waiting to be sent.
#[derive(Debug, Clone, Copy)]
enum Reply {
    Handshake,
    Features,
    SensorAck { sensor: u8, status: u8 },
}

/// The host's logic for SlimeVR trackers. See the [module docs](self).
#[derive(Debug, Clone)]
pub struct SlimeReceiver {
    imus: Vec<Imu>,
    trackers: Vec<Tracker>,
    discovering: bool,
    options: SlimeOptions,
    counters: SlimeCounters,
    rng: u64,
    replies: VecDeque<(SocketAddr, Reply)>,
    next_frame_us: Option<f64>,
    frames: u64,
    transmit_cursor: usize,
}

impl SlimeReceiver {
    /// A receiver for the IMUs `imus`, in the order of every frame.
    ///
    /// # Errors
    ///
    /// [`LiveError::BadRate`] for a rate, period or latency that is not
    /// positive and finite; [`LiveError::DuplicateImu`] for an IMU given
    /// twice.
    ///
    /// # Example
    ///
    /// See the [module docs](self).
    pub fn new(imus: &[ImuId], options: SlimeOptions) -> Result<Self, LiveError> {
        let mut rx = Self::empty(options)?;
        for (k, id) in imus.iter().enumerate() {
            if imus[..k].contains(id) {
                return Err(LiveError::DuplicateImu {
                    imu: alloc::format!("{id}"),
                });
            }
            rx.add_imu(*id);
        }
        Ok(rx)
    }

    /// A receiver that answers every tracker's handshake and keeps every
    /// IMU it hears (up to 256 trackers of up to 8 IMUs each), for finding
    /// the MACs ([`SlimeReceiver::heard`]). Its frames are empty.
    ///
    /// # Errors
    ///
    /// As [`SlimeReceiver::new`].
    pub fn discover(options: SlimeOptions) -> Result<Self, LiveError> {
        let mut rx = Self::empty(options)?;
        rx.discovering = true;
        Ok(rx)
    }

    fn empty(options: SlimeOptions) -> Result<Self, LiveError> {
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !(positive(options.rate_hz)
            && positive(options.heartbeat_period_s)
            && positive(options.ping_period_s)
            && positive(options.stale_after_s)
            && options.latency_s.is_finite()
            && options.latency_s >= 0.0
            && options.bundle_jitter_s.is_finite()
            && options.bundle_jitter_s >= 0.0
            && positive(options.assumed_round_trip_s))
        {
            return Err(LiveError::BadRate);
        }
        Ok(Self {
            imus: Vec::new(),
            trackers: Vec::new(),
            discovering: false,
            rng: options.seed | 1,
            options,
            counters: SlimeCounters::default(),
            replies: VecDeque::with_capacity(MAX_REPLIES),
            next_frame_us: None,
            frames: 0,
            transmit_cursor: 0,
        })
    }

    fn add_imu(&mut self, id: ImuId) -> usize {
        let t = match self.trackers.iter().position(|t| t.mac == id.mac) {
            Some(t) => t,
            None => {
                self.trackers.push(Tracker::new(id.mac));
                self.trackers.len() - 1
            }
        };
        self.imus.push(Imu::new(id, t));
        let i = self.imus.len() - 1;
        self.trackers[t].imus.push(i);
        i
    }

    /// The IMUs, in frame order.
    #[must_use]
    pub fn imus(&self) -> Vec<ImuId> {
        self.imus.iter().map(|i| i.id).collect()
    }

    /// The number of IMUs (the frames' size).
    #[must_use]
    pub fn n_imus(&self) -> usize {
        self.imus.len()
    }

    /// The MAC of tracker `index` (as [`SlimeHandled`] names them).
    #[must_use]
    pub fn tracker_mac(&self, index: usize) -> Option<Mac> {
        self.trackers.get(index).map(|t| t.mac)
    }

    /// A frame of the right size for [`SlimeReceiver::next_frame`].
    #[must_use]
    pub fn new_frame(&self) -> Frame {
        Frame {
            by_arrival: true,
            ..Frame::new(self.imus.len())
        }
    }

    /// The receiver's own counters.
    #[must_use]
    pub fn counters(&self) -> SlimeCounters {
        self.counters
    }

    /// Frames made so far.
    #[must_use]
    pub fn frames_made(&self) -> u64 {
        self.frames
    }

    fn next_id(&mut self) -> i32 {
        // xorshift64*: ping ids that a stranger cannot guess from the last
        self.rng ^= self.rng >> 12;
        self.rng ^= self.rng << 25;
        self.rng ^= self.rng >> 27;
        #[allow(clippy::cast_possible_truncation)]
        let id = (self.rng.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 32) as i32;
        id
    }

    fn queue(&mut self, to: SocketAddr, reply: Reply) {
        if self.replies.len() >= MAX_REPLIES {
            self.counters.replies_dropped += 1;
        } else {
            self.replies.push_back((to, reply));
        }
    }

    /// Handles one datagram `bytes` from `from`, received at host time
    /// `now_us`. Never allocates for a listed tracker's packets; never
    /// panics, whatever the bytes.
    ///
    /// # Example
    ///
    /// See the [module docs](self).
    pub fn handle(&mut self, bytes: &[u8], from: SocketAddr, now_us: u64) -> SlimeHandled {
        self.counters.packets += 1;
        let Some(kind_bytes) = bytes.get(..4) else {
            return self.malformed(SlimeFault::Truncated {
                kind: 0,
                expected: packet::HEADER_LEN,
                got: bytes.len(),
            });
        };
        let kind = u32::from_be_bytes([kind_bytes[0], kind_bytes[1], kind_bytes[2], kind_bytes[3]]);
        if kind == kind::HANDSHAKE {
            let mut handshake = None;
            return match packet::decode(bytes, |m| {
                if let Message::Handshake(h) = m {
                    handshake = Some((
                        h.mac,
                        h.imu,
                        h.protocol_version,
                        String::from_utf8_lossy(h.firmware),
                    ));
                }
            }) {
                Err(fault) => self.malformed(fault),
                Ok(_) => match handshake {
                    Some((mac, imu, protocol, firmware)) => {
                        self.handshake(mac, imu, protocol, &firmware, from, now_us)
                    }
                    None => self.malformed(SlimeFault::NoMac),
                },
            };
        }
        let Some(t) = self.trackers.iter().position(|t| t.source == Some(from)) else {
            self.counters.unknown_source += 1;
            return SlimeHandled::Refused(SlimeRefusal::UnknownSource);
        };
        // the number, before anything in the packet is used
        let number = bytes.get(4..12).map_or(0, |n| {
            u64::from_be_bytes([n[0], n[1], n[2], n[3], n[4], n[5], n[6], n[7]])
        });
        if number != 0
            && self.trackers[t]
                .last_number
                .is_some_and(|last| number <= last)
        {
            for &i in &self.trackers[t].imus {
                self.imus[i].counters.out_of_order += 1;
            }
            return SlimeHandled::Refused(SlimeRefusal::OutOfOrder);
        }
        let mut rotations = 0;
        let result = packet::decode(bytes, |m| {
            rotations += self.message(t, m, from, now_us);
        });
        let stale_us = s_to_us(self.options.stale_after_s);
        let tracker = &mut self.trackers[t];
        tracker.heard(now_us, stale_us);
        tracker.since_bind += 1;
        if number != 0 {
            if let Some(last) = tracker.last_number {
                let lost = number - last - 1; // number > last, checked above
                if lost > 0 {
                    for &i in &tracker.imus {
                        self.imus[i].counters.lost_packets += lost;
                    }
                }
            }
            tracker.last_number = Some(number);
        }
        match result {
            Ok(_) => SlimeHandled::Taken {
                tracker: t,
                rotations,
            },
            Err(fault) => self.malformed(fault),
        }
    }

    fn malformed(&mut self, fault: SlimeFault) -> SlimeHandled {
        self.counters.malformed += 1;
        SlimeHandled::Refused(SlimeRefusal::Malformed(fault))
    }

    fn handshake(
        &mut self,
        mac: Mac,
        imu: i32,
        protocol: i32,
        firmware: &str,
        from: SocketAddr,
        now_us: u64,
    ) -> SlimeHandled {
        let t = match self.trackers.iter().position(|t| t.mac == mac) {
            Some(t) => t,
            None if self.discovering && self.trackers.len() < MAX_DISCOVERED => {
                self.trackers.push(Tracker::new(mac));
                self.trackers.len() - 1
            }
            None => {
                self.counters.unknown_mac += 1;
                return SlimeHandled::Refused(SlimeRefusal::UnknownMac(mac));
            }
        };
        let rebind_us = s_to_us(self.options.rebind_silence_s);
        let tracker = &mut self.trackers[t];
        match tracker.source {
            // a reboot or a reconnect: its numbers start again (a repeated
            // handshake before any packet is a retry: our answer was lost)
            Some(bound) if bound == from && tracker.since_bind > 0 => {
                tracker.rebooted_at_us = Some(now_us);
                for &i in &tracker.imus {
                    self.imus[i].counters.reboots += 1;
                }
            }
            Some(bound) if bound == from => {}
            Some(_)
                if tracker
                    .last_heard_us
                    .is_some_and(|h| now_us.saturating_sub(h) < rebind_us) =>
            {
                tracker.refused_at_us = Some(now_us);
                for &i in &tracker.imus {
                    self.imus[i].counters.source_refused += 1;
                }
                return SlimeHandled::Refused(SlimeRefusal::SourceRefused);
            }
            Some(_) => {
                tracker.rebooted_at_us = Some(now_us);
                for &i in &tracker.imus {
                    self.imus[i].counters.reboots += 1;
                }
            }
            None => {}
        }
        tracker.source = Some(from);
        tracker.last_number = None;
        tracker.heard(now_us, s_to_us(self.options.stale_after_s));
        // what it sent before this bind (another boot, another heading) is
        // not held after it
        tracker.push_gap((now_us, now_us));
        tracker.since_bind = 0;
        tracker.next_heartbeat_us = now_us;
        tracker.next_ping_us = now_us;
        tracker.ping = None;
        if tracker.firmware != firmware {
            tracker.firmware = String::from(firmware);
        }
        tracker.handshake_imu = u8::try_from(imu).ok();
        tracker.protocol = protocol;
        self.queue(from, Reply::Handshake);
        SlimeHandled::Bound { tracker: t }
    }

    /// The IMU `sensor` of tracker `t` (added when discovering).
    fn imu_of(&mut self, t: usize, sensor: u8) -> Option<usize> {
        let found = self.trackers[t]
            .imus
            .iter()
            .copied()
            .find(|&i| self.imus[i].id.sensor == sensor);
        match found {
            Some(i) => Some(i),
            // a tracker has a handful of IMUs: more ids are made up
            None if self.discovering && self.trackers[t].imus.len() < 8 => {
                let mac = self.trackers[t].mac;
                Some(self.add_imu(ImuId { mac, sensor }))
            }
            None => {
                self.counters.unknown_sensor += 1;
                None
            }
        }
    }

    /// One message of tracker `t`'s packet; the rotations kept (0 or 1).
    fn message(&mut self, t: usize, m: Message<'_>, from: SocketAddr, now_us: u64) -> usize {
        match m {
            Message::Rotation {
                sensor,
                data_type: 1,
                quat,
                ..
            }
            | Message::RotationAcceleration { sensor, quat, .. } => {
                let linear = match m {
                    Message::RotationAcceleration { linear_acc, .. } => Some(linear_acc),
                    _ => None,
                };
                let Some(i) = self.imu_of(t, sensor) else {
                    return 0;
                };
                let imu = &mut self.imus[i];
                if linear.is_some() {
                    imu.counters.linear_accelerations += 1;
                }
                let linear = linear.filter(|a| a.is_finite());
                match check_quat(quat) {
                    Ok(q) => {
                        imu.push(now_us, q, linear);
                        1
                    }
                    Err(_) => {
                        imu.counters.invalid += 1;
                        0
                    }
                }
            }
            Message::Acceleration { sensor, linear_acc } => {
                if let Some(i) = self.imu_of(t, sensor) {
                    self.imus[i].counters.linear_accelerations += 1;
                    if linear_acc.is_finite() {
                        self.imus[i].linear(now_us, linear_acc);
                    }
                }
                0
            }
            Message::Pong { id } => {
                let tracker = &mut self.trackers[t];
                if let Some((sent_id, sent_us)) = tracker.ping
                    && sent_id == id
                {
                    tracker.round_trip_us = Some(us(now_us.saturating_sub(sent_us)));
                    tracker.ping = None;
                    for &i in &tracker.imus {
                        self.imus[i].counters.pongs += 1;
                    }
                }
                0
            }
            Message::SensorInfo(info) => {
                if let Some(i) = self.imu_of(t, info.sensor) {
                    self.imus[i].info = Some(info);
                }
                self.queue(
                    from,
                    Reply::SensorAck {
                        sensor: info.sensor,
                        status: info.status,
                    },
                );
                0
            }
            Message::FeatureFlags => {
                self.queue(from, Reply::Features);
                0
            }
            Message::Heartbeat
            | Message::Battery { .. }
            | Message::SignalStrength { .. }
            | Message::Temperature { .. }
            | Message::Handshake(_) => 0,
            Message::Rotation { .. } | Message::Other { .. } => {
                self.counters.unknown_kind += 1;
                0
            }
        }
    }

    /// The next packet to send, written into `buf` (at least 64 bytes;
    /// [`packet::MAX_DATAGRAM`] is right): the answers first (handshakes,
    /// sensor infos, feature flags), then each bound tracker's heartbeat
    /// and ping when due. `None` when nothing is due.
    ///
    /// # Example
    ///
    /// See the [module docs](self).
    pub fn poll_transmit(&mut self, now_us: u64, buf: &mut [u8]) -> Option<Transmit> {
        if buf.len() < 64 {
            return None;
        }
        if let Some((to, reply)) = self.replies.pop_front() {
            let len = match reply {
                Reply::Handshake => packet::handshake_reply(buf),
                Reply::Features => packet::feature_flags(buf, true),
                Reply::SensorAck { sensor, status } => packet::sensor_info_ack(buf, sensor, status),
            };
            return Some(Transmit { to, len });
        }
        let n = self.trackers.len();
        for k in 0..n {
            let t = (self.transmit_cursor + k) % n;
            let Some(to) = self.trackers[t].source else {
                continue;
            };
            if now_us >= self.trackers[t].next_heartbeat_us {
                self.trackers[t].next_heartbeat_us =
                    now_us + s_to_us(self.options.heartbeat_period_s);
                self.transmit_cursor = (t + 1) % n;
                return Some(Transmit {
                    to,
                    len: packet::heartbeat(buf),
                });
            }
            if now_us >= self.trackers[t].next_ping_us {
                let id = self.next_id();
                let tracker = &mut self.trackers[t];
                tracker.next_ping_us = now_us + s_to_us(self.options.ping_period_s);
                tracker.ping = Some((id, now_us));
                for &i in &tracker.imus {
                    self.imus[i].counters.pings += 1;
                }
                self.transmit_cursor = (t + 1) % n;
                return Some(Transmit {
                    to,
                    len: packet::ping(buf, id),
                });
            }
        }
        None
    }

    /// The host time at which the next packet is due (now, if answers
    /// wait); `None` while no tracker is bound.
    #[must_use]
    pub fn poll_timeout(&self) -> Option<u64> {
        if !self.replies.is_empty() {
            return Some(0);
        }
        self.trackers
            .iter()
            .filter(|t| t.source.is_some())
            .map(|t| t.next_heartbeat_us.min(t.next_ping_us))
            .min()
    }

    /// The time bound of tracker `t`'s values, microseconds.
    fn time_bound_us(&self, t: usize) -> f64 {
        self.trackers[t]
            .round_trip_us
            .unwrap_or(self.options.assumed_round_trip_s * 1e6)
            + self.options.bundle_jitter_s * 1e6
    }

    /// The next frame, if host time `now_us` is far enough past it, into
    /// `frame` (from [`SlimeReceiver::new_frame`]); `false` if none is due.
    ///
    /// Frames are due every `1 / rate_hz`, [`SlimeOptions::latency_s`]
    /// behind the host clock, from the first value's arrival on. Each IMU
    /// whose tracker is live holds its value at the frame's time (slerped
    /// between the arrivals around it; its last, where none came after it
    /// within 100 ms); the others are absent. A frame in which no
    /// IMU is present is not made.
    ///
    /// # Example
    ///
    /// See the [module docs](self).
    pub fn next_frame(&mut self, now_us: u64, frame: &mut Frame) -> bool {
        let n = self.imus.len();
        if n == 0
            || frame.present.len() != n
            || frame.glob_from_sensor.len() != n
            || frame.time_bound_us.len() != n
        {
            return false;
        }
        let period = 1e6 / self.options.rate_hz;
        let ready_until = us(now_us) - self.options.latency_s * 1e6;
        let stale_us = s_to_us(self.options.stale_after_s);
        loop {
            if self.next_frame_us.is_none() {
                self.next_frame_us = self.earliest_after(f64::NEG_INFINITY, ready_until);
            }
            let Some(t) = self.next_frame_us.filter(|t| *t <= ready_until) else {
                return false;
            };
            self.next_frame_us = Some(t + period);
            let mut any = false;
            for i in 0..n {
                frame.present[i] = false;
                frame.time_bound_us[i] = f64::INFINITY;
                if let Some(a) = frame.acc_sensor.get_mut(i) {
                    *a = None;
                }
                let tracker = self.imus[i].tracker;
                let bound = self.time_bound_us(tracker);
                let live = self.trackers[tracker].live_at(t, stale_us);
                if !live || bound > self.options.max_time_bound_us {
                    continue;
                }
                let since = self.trackers[tracker].fresh_since(t);
                if let Some((q, linear)) = self.imus[i].at(t, since) {
                    frame.glob_from_sensor[i] = q;
                    frame.present[i] = true;
                    frame.time_bound_us[i] = bound;
                    if let (Some(a), Some(slot)) = (linear, frame.acc_sensor.get_mut(i)) {
                        *slot = Some(specific_force(q, a, self.trackers[tracker].protocol));
                    }
                    any = true;
                }
            }
            if any {
                // every sample that arrived up to this frame's time, once
                // (a frame not made hands none out: the next one does)
                frame.arrivals.clear();
                for i in 0..n {
                    let protocol = self.trackers[self.imus[i].tracker].protocol;
                    self.imus[i].hand_out(t, |at, q, linear| {
                        frame.arrivals.push(Arrival {
                            sensor: i,
                            t_us: us(at),
                            glob_from_sensor: q,
                            acc_sensor: linear.map(|a| specific_force(q, a, protocol)),
                        });
                    });
                }
                frame.arrivals.sort_unstable_by(|a, b| {
                    a.t_us.total_cmp(&b.t_us).then(a.sensor.cmp(&b.sensor))
                });
                frame.t_us = t;
                self.frames += 1;
                return true;
            }
            match self.earliest_after(t, ready_until) {
                Some(next) => skip_to_data(&mut self.next_frame_us, t, next, period),
                None => return false,
            }
        }
    }

    fn earliest_after(&self, t_us: f64, until_us: f64) -> Option<f64> {
        self.imus
            .iter()
            .filter_map(|i| i.earliest_after(t_us, until_us))
            .reduce(f64::min)
    }

    /// IMU `index`'s status at host time `now_us`.
    ///
    /// # Errors
    ///
    /// [`LiveError::NoSuchSensor`] for an index past the IMUs.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::live::receiver::BoardState;
    /// use mimu_calib::live::slimevr::{ImuId, SlimeOptions, SlimeReceiver};
    ///
    /// let imu = ImuId { mac: "aa:bb:cc:00:00:01".parse()?, sensor: 0 };
    /// let rx = SlimeReceiver::new(&[imu], SlimeOptions::default())?;
    /// assert_eq!(rx.status(0, 0)?.state, BoardState::Silent);
    /// assert!(rx.status(1, 0).is_err());
    /// # Ok::<(), mimu_calib::live::LiveError>(())
    /// ```
    pub fn status(&self, index: usize, now_us: u64) -> Result<ImuStatus, LiveError> {
        let imu = self.imus.get(index).ok_or(LiveError::NoSuchSensor {
            sensor: index,
            n_sensors: self.imus.len(),
        })?;
        let tracker = &self.trackers[imu.tracker];
        let shown = s_to_us(self.options.shown_s);
        let recent = |at: Option<u64>| at.is_some_and(|a| now_us.saturating_sub(a) <= shown);
        let state = if tracker.source.is_none() {
            BoardState::Silent
        } else if recent(tracker.refused_at_us) {
            BoardState::SourceRefused
        } else if !tracker.live_at(us(now_us), s_to_us(self.options.stale_after_s)) {
            BoardState::Stale
        } else if recent(tracker.rebooted_at_us) {
            BoardState::Rebooted
        } else if imu.len == 0 {
            BoardState::Unsynced
        } else {
            BoardState::Live
        };
        let age_s = tracker
            .last_heard_us
            .map_or(f64::INFINITY, |h| us(now_us.saturating_sub(h)) / 1e6);
        Ok(ImuStatus {
            imu: imu.id,
            state,
            counters: imu.counters,
            rate_hz: if age_s > 2.0 { 0.0 } else { imu.rate_hz },
            age_s,
            time_bound_us: if tracker.source.is_some() {
                self.time_bound_us(imu.tracker)
            } else {
                f64::INFINITY
            },
            source: tracker.source,
            imu_type: imu.info.and_then(|i| i.imu_type).or(if imu.id.sensor == 0 {
                tracker.handshake_imu
            } else {
                None
            }),
            magnetometer: imu.info.and_then(|i| i.magnetometer()),
            round_trip_ms: tracker.round_trip_us.map(|r| r / 1e3),
        })
    }

    /// Every IMU heard (with a rotation or a sensor info), for discovery
    /// ([`SlimeReceiver::discover`]); on a listed receiver, the listed
    /// IMUs that were.
    #[must_use]
    pub fn heard(&self) -> Vec<Heard> {
        self.imus
            .iter()
            .filter(|i| i.first_us.is_some() || i.info.is_some())
            .map(|i| {
                let tracker = &self.trackers[i.tracker];
                let span = match (i.first_us, i.last_us) {
                    (Some(a), Some(b)) if b > a => us(b - a) / 1e6,
                    _ => 0.0,
                };
                #[allow(clippy::cast_precision_loss)]
                let rotations_per_s = if span > 0.0 {
                    (i.counters.rotations.saturating_sub(1)) as f64 / span
                } else {
                    0.0
                };
                Heard {
                    imu: i.id,
                    imu_type: i.info.and_then(|x| x.imu_type).or(if i.id.sensor == 0 {
                        tracker.handshake_imu
                    } else {
                        None
                    }),
                    magnetometer: i.info.and_then(|x| x.magnetometer()),
                    firmware: tracker.firmware.clone(),
                    rotations_per_s,
                    source: tracker.source,
                }
            })
            .collect()
    }
}
