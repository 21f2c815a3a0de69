//! Simulated sensor boards (feature `sim`): a sans-IO [`SimBoard`] that
//! makes the packets a real board would (its own clock offset and drift,
//! boot id, sequence numbers, optional key) for deterministic tests, and
//! the same board on the loopback interface in a thread,
//! [`spawn_simulated_board`], playing a simulated session in real time.

use std::net::{SocketAddr, UdpSocket};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use glam::Quat;

use crate::live::LiveError;
use crate::live::wire::{Body, Key, MAX_PACKET, Packet, Payload, RawPayload, RawReading};

mod person;

pub use person::SimPerson;

/// One simulated board, sans-IO: its clock reads
/// `offset_us + host_us * (1 + drift_ppm 1e-6)` at host time `host_us`.
#[derive(Debug, Clone)]
pub struct SimBoard {
    /// Its id.
    pub id: u16,
    /// Its boot id.
    pub boot: u32,
    /// Its clock at host time 0, microseconds.
    pub offset_us: f64,
    /// Its clock's drift, ppm.
    pub drift_ppm: f64,
    /// The next sample's number.
    pub seq: u32,
    /// Its key, if packets are authenticated.
    pub key: Option<Key>,
}

impl SimBoard {
    /// A board with its id, boot id, clock offset (µs) and drift (ppm).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::live::sim::SimBoard;
    ///
    /// let b = SimBoard::new(3, 0xb007, 5e6, 20.0);
    /// assert_eq!(b.device_us(1e6), 6_000_020); // 5 s ahead, 20 ppm fast
    /// ```
    #[must_use]
    pub fn new(id: u16, boot: u32, offset_us: f64, drift_ppm: f64) -> Self {
        Self {
            id,
            boot,
            offset_us,
            drift_ppm,
            seq: 0,
            key: None,
        }
    }

    /// The board's clock at host time `host_us` (the truth).
    #[must_use]
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    pub fn device_us(&self, host_us: f64) -> u64 {
        (self.offset_us + host_us * (1.0 + self.drift_ppm * 1e-6)).max(0.0) as u64
    }

    /// The host time at which the board's clock reads `device_us` (the
    /// truth).
    #[must_use]
    pub fn host_us_of(&self, device_us: f64) -> f64 {
        (device_us - self.offset_us) / (1.0 + self.drift_ppm * 1e-6)
    }

    /// Powers the board up again: a new boot id and clock offset; its
    /// sample numbers start from 0.
    pub fn reboot(&mut self, boot: u32, offset_us: f64) {
        self.boot = boot;
        self.offset_us = offset_us;
        self.seq = 0;
    }

    fn encode(&self, seq: u32, body: Body, buf: &mut [u8]) -> usize {
        let p = Packet {
            board: self.id,
            boot: self.boot,
            seq,
            body,
        };
        p.encode(buf, self.key.as_ref()).unwrap_or(0)
    }

    /// The sample `q` taken at host time `host_us` (BNO055 raw payload),
    /// encoded into `buf`; returns its length. The sample number advances.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::Quat;
    /// use mimu_calib::live::{sim::SimBoard, wire::{MAX_PACKET, Packet}};
    ///
    /// let mut b = SimBoard::new(0, 1, 0.0, 0.0);
    /// let mut buf = [0u8; MAX_PACKET];
    /// let n = b.sample(10_000.0, Quat::IDENTITY, &mut buf);
    /// assert_eq!(Packet::decode(&buf[..n], None).map(|d| d.packet.seq), Ok(0));
    /// ```
    pub fn sample(&mut self, host_us: f64, q: Quat, buf: &mut [u8]) -> usize {
        let body = Body::Sample {
            device_time_us: self.device_us(host_us),
            payload: Payload::bno055_from_quat(q),
        };
        let n = self.encode(self.seq, body, buf);
        self.seq = self.seq.wrapping_add(1);
        n
    }

    /// The raw sample `reading` taken at host time `host_us` (the BNO055's
    /// registers, wire kind 5: 9-axis with a magnetometer, else 6-axis),
    /// encoded into `buf`; returns its length. The sample number advances.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::Vec3;
    /// use mimu_calib::live::{sim::SimBoard, wire::{Body, MAX_PACKET, Packet, RawReading}};
    ///
    /// let mut b = SimBoard::new(0, 1, 0.0, 0.0);
    /// let mut buf = [0u8; MAX_PACKET];
    /// let still = RawReading { acc_m_s2: Vec3::Z * 9.81, gyr_rad_s: Vec3::ZERO, mag_ut: None };
    /// let n = b.raw_sample(10_000.0, &still, &mut buf);
    /// let body = Packet::decode(&buf[..n], None).map(|d| d.packet.body);
    /// assert!(matches!(body, Ok(Body::RawSample { device_time_us: 10_000, .. })));
    /// ```
    pub fn raw_sample(&mut self, host_us: f64, reading: &RawReading, buf: &mut [u8]) -> usize {
        let body = Body::RawSample {
            device_time_us: self.device_us(host_us),
            payload: RawPayload::bno055_from(reading),
        };
        let n = self.encode(self.seq, body, buf);
        self.seq = self.seq.wrapping_add(1);
        n
    }

    /// [`SimBoard::raw_sample`] as `f32` in SI units (wire encodings 1 and
    /// 3): no register's range clips it.
    pub fn raw_sample_f32(&mut self, host_us: f64, reading: &RawReading, buf: &mut [u8]) -> usize {
        let body = Body::RawSample {
            device_time_us: self.device_us(host_us),
            payload: RawPayload::f32_from(reading),
        };
        let n = self.encode(self.seq, body, buf);
        self.seq = self.seq.wrapping_add(1);
        n
    }

    /// A hello at host time `host_us`, into `buf`; returns its length.
    pub fn hello(&self, host_us: f64, rate_hz: u16, buf: &mut [u8]) -> usize {
        let body = Body::Hello {
            rate_hz,
            device_time_us: self.device_us(host_us),
        };
        self.encode(0, body, buf)
    }

    /// The answer to `request` (the bytes the host sent), received at host
    /// time `receive_host_us` and answered at `send_host_us`, into `buf`;
    /// `None` for anything but a valid request for this board and boot.
    pub fn answer(
        &self,
        request: &[u8],
        receive_host_us: f64,
        send_host_us: f64,
        buf: &mut [u8],
    ) -> Option<usize> {
        let d = Packet::decode(request, self.key.as_ref()).ok()?;
        if self.key.is_some() && !d.authenticated {
            return None;
        }
        let Body::SyncRequest { host_send_us } = d.packet.body else {
            return None;
        };
        if d.packet.board != self.id || (d.packet.boot != 0 && d.packet.boot != self.boot) {
            return None;
        }
        let body = Body::SyncResponse {
            host_send_us,
            device_receive_us: self.device_us(receive_host_us),
            device_send_us: self.device_us(send_host_us),
        };
        Some(self.encode(d.packet.seq, body, buf))
    }
}

/// A simulated sensor board's imperfections (and key), for
/// [`spawn_simulated_board`].
#[derive(Debug, Clone, Default)]
pub struct BoardSim {
    /// Its clock's offset from the host's, seconds.
    pub offset_s: f64,
    /// Its clock's drift, ppm.
    pub drift_ppm: f64,
    /// Up to this much random delay before each packet, milliseconds.
    pub jitter_ms: f64,
    /// Every `lose_every`-th sample is not sent (0: none lost).
    pub lose_every: u32,
    /// The pre-shared key, if its packets carry a tag.
    pub key: Option<Key>,
    /// What it sends: orientations (`None`, the BNO055's fusion), or raw
    /// samples (wire kind 5) with a magnetometer (`Some(true)`, 9-axis)
    /// or without (`Some(false)`, 6-axis), its gyroscope biased by
    /// [`BoardSim::gyr_bias_deg_s`].
    pub raw: Option<bool>,
    /// Its raw gyroscope's bias, deg/s, about an axis of its own.
    pub gyr_bias_deg_s: f32,
}

impl BoardSim {
    /// Board `i` of a typical set, as `mimu live --simulate` runs them:
    /// its own clock (offset by 100 s per board, drifting by 20 - 5 i
    /// ppm), 1 ms of jitter, and every 97th sample lost.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::live::sim::BoardSim;
    ///
    /// let third = BoardSim::typical(2, None);
    /// assert_eq!((third.offset_s, third.drift_ppm, third.lose_every), (300.0, 10.0, 97));
    /// ```
    #[must_use]
    pub fn typical(i: u16, key: Option<Key>) -> Self {
        Self {
            offset_s: 100.0 * (f64::from(i) + 1.0),
            drift_ppm: 20.0 - 5.0 * f64::from(i),
            jitter_ms: 1.0,
            lose_every: 97,
            key,
            raw: None,
            gyr_bias_deg_s: 0.5,
        }
    }
}

/// One [typical](BoardSim::typical) simulated board for every board
/// `host` listens for, each on its own thread and socket, worn by
/// `person`, until `stop`: what `mimu live --simulate 10` runs.
///
/// # Errors
///
/// As [`spawn_simulated_board`].
///
/// # Example
///
/// See `examples/live_app.rs`.
#[cfg(feature = "std")]
pub fn spawn_simulated_boards(
    host: &crate::live::host::Host,
    person: &Arc<SimPerson>,
    key: Option<&Key>,
    stop: &Arc<AtomicBool>,
) -> Result<alloc::vec::Vec<std::thread::JoinHandle<u64>>, LiveError> {
    spawn_simulated_boards_as(host, person, &|i| BoardSim::typical(i, key.cloned()), stop)
}

/// [`spawn_simulated_boards`] with board `i` (in the host's order) as
/// `board(i)` says: what `mimu live --simulate 10 --simulate-axes 6` runs,
/// [typical](BoardSim::typical) boards sending raw samples.
///
/// # Errors
///
/// As [`spawn_simulated_board`].
///
/// # Example
///
/// ```no_run
/// use std::sync::{Arc, atomic::AtomicBool};
/// use mimu_calib::live::{host::Host, receiver::ReceiverOptions};
/// use mimu_calib::live::sim::{BoardSim, SimPerson, spawn_simulated_boards_as};
/// use mimu_calib::sim::{Session, SessionConfig};
///
/// let host = Host::bind("127.0.0.1:0", &[0, 1], ReceiverOptions::default())?;
/// let person = Arc::new(SimPerson::reactive(Session::generate(&SessionConfig::default())));
/// let stop = Arc::new(AtomicBool::new(false));
/// // 6-axis raw boards, fused on the host
/// let raw = |i| BoardSim { raw: Some(false), ..BoardSim::typical(i, None) };
/// let boards = spawn_simulated_boards_as(&host, &person, &raw, &stop)?;
/// # let _ = boards;
/// # Ok::<(), mimu_calib::Error>(())
/// ```
#[cfg(feature = "std")]
pub fn spawn_simulated_boards_as(
    host: &crate::live::host::Host,
    person: &Arc<SimPerson>,
    board: &dyn Fn(u16) -> BoardSim,
    stop: &Arc<AtomicBool>,
) -> Result<alloc::vec::Vec<std::thread::JoinHandle<u64>>, LiveError> {
    let addr = host.local_addr()?;
    host.receiver()
        .board_ids()
        .into_iter()
        .enumerate()
        .map(|(i, id)| {
            let sim = board(u16::try_from(i).unwrap_or(u16::MAX));
            let (person, stop) = (Arc::clone(person), Arc::clone(stop));
            spawn_simulated_board(id, person, sim, addr, host.epoch(), Duration::ZERO, stop)
        })
        .collect()
}

/// Starts a simulated board on the loopback interface: it samples sensor
/// `sensor` of `person` at the session's rate, in real time from
/// `start_after` past `epoch` (the host's clock), sending samples (the
/// BNO055's orientation registers, or with [`BoardSim::raw`] its raw
/// samples as `f32`: the simulated person jumps where its motion loops
/// and its phases change, faster than a BNO055's 2000 deg/s range, which
/// its registers would clip for good in a 6-axis heading) to `host` and answering clock requests, until `stop` is
/// set (or, for a scripted person, the session ends). Returns the thread,
/// which returns the number of samples it did not send.
///
/// # Errors
///
/// [`LiveError::Io`] if its socket cannot be bound.
pub fn spawn_simulated_board(
    sensor: u16,
    person: Arc<SimPerson>,
    sim: BoardSim,
    host: SocketAddr,
    epoch: Instant,
    start_after: Duration,
    stop: Arc<AtomicBool>,
) -> Result<std::thread::JoinHandle<u64>, LiveError> {
    let socket =
        UdpSocket::bind("127.0.0.1:0").map_err(|e| LiveError::io("bind 127.0.0.1:0", e))?;
    Ok(std::thread::spawn(move || {
        let boot = 0x5eed_0000 | u32::from(sensor) | 1;
        let mut board = SimBoard::new(sensor, boot, sim.offset_s * 1e6, sim.drift_ppm);
        board.key = sim.key.clone();
        let host_us = |at: Instant| at.duration_since(epoch).as_secs_f64() * 1e6;
        let period = Duration::from_secs_f64(1.0 / f64::from(person.session().config.rate_hz));
        let scripted = person.is_scripted();
        let frames = person.session().n_frames();
        let start = epoch + start_after;
        let mut lost = 0u64;
        let mut buf = [0u8; MAX_PACKET + 1];
        let mut out = [0u8; MAX_PACKET];
        let mut jitter_state = u64::from(sensor) * 0x9E37_79B9 + 1;
        // the raw gyroscope's bias, about an axis of the board's own
        let bias = glam::Vec3::new(1.0, f32::from(sensor % 3) - 1.0, 0.5).normalize()
            * sim.gyr_bias_deg_s.to_radians();
        // Announce itself.
        let n = board.hello(host_us(Instant::now()), 100, &mut out);
        let _ = socket.send_to(&out[..n], host);
        for k in 0u32.. {
            if stop.load(Ordering::Relaxed) || (scripted && k as usize >= frames) {
                break;
            }
            let due = start + period * k;
            // Answer clock requests until the sample is due.
            loop {
                let now = Instant::now();
                if now >= due {
                    break;
                }
                let _ = socket.set_read_timeout(Some((due - now).max(Duration::from_micros(50))));
                if let Ok((n, from)) = socket.recv_from(&mut buf) {
                    let t2 = host_us(Instant::now());
                    if let Some(len) =
                        board.answer(&buf[..n], t2, host_us(Instant::now()), &mut out)
                    {
                        let _ = socket.send_to(&out[..len], from);
                    }
                }
            }
            let t = host_us(due);
            if sim.lose_every > 0 && board.seq % sim.lose_every == sim.lose_every / 2 {
                lost += 1;
                board.seq = board.seq.wrapping_add(1);
                continue;
            }
            // stamped at its nominal moment, as a sensor's sample clock would
            let len = match sim.raw {
                None => board.sample(t, person.orientation(usize::from(sensor), t), &mut out),
                Some(magnetometer) => {
                    let mut r = person.raw_reading(
                        usize::from(sensor),
                        t,
                        period.as_secs_f64() * 1e6,
                        magnetometer,
                    );
                    r.gyr_rad_s += bias;
                    board.raw_sample_f32(t, &r, &mut out)
                }
            };
            // network jitter: a short random wait before sending
            jitter_state ^= jitter_state << 13;
            jitter_state ^= jitter_state >> 7;
            jitter_state ^= jitter_state << 17;
            #[allow(clippy::cast_precision_loss)]
            let wait = (jitter_state % 1000) as f64 / 1000.0 * sim.jitter_ms;
            std::thread::sleep(Duration::from_secs_f64(wait / 1e3));
            let _ = socket.send_to(&out[..len], host);
        }
        lost
    }))
}

/// The simulator's y-up world turned into the z-up world a SlimeVR tracker
/// reports in: `glob_zup_from_glob_yup`, a quarter turn about x (y up
/// becomes z up).
#[must_use]
pub fn zup_from_yup() -> Quat {
    Quat::from_rotation_x(core::f32::consts::FRAC_PI_2)
}

/// A simulated SlimeVR tracker, sans-IO: it speaks the protocol as the
/// firmware does (SlimeVR-Tracker-ESP's `connection.cpp`): a handshake
/// every second until answered, sensor infos until acknowledged, feature
/// flags asked every 500 ms (up to 15 times), heartbeats answered, pings
/// echoed, rotations sent only when a component changed by 1e-4 or more
/// (`Quat::equalsWithEpsilon` in its `lib/math/quat.cpp`), in one
/// bundle per call once the server asks for bundles, and the connection
/// dropped after 3 s without a word from the server.
#[derive(Debug, Clone)]
pub struct SimTracker {
    /// Its MAC.
    pub mac: crate::live::slimevr::Mac,
    /// Its IMUs' ids.
    pub sensors: std::vec::Vec<u8>,
    /// Its IMUs' type (SlimeVR's `SensorTypeID`; 5 is the BNO055).
    pub imu_type: u8,
    /// Whether its IMUs fuse their magnetometers.
    pub magnetometer: bool,
    number: u64,
    server: Option<SocketAddr>,
    bundle: bool,
    acked: std::vec::Vec<bool>,
    last_sent: std::vec::Vec<Option<Quat>>,
    last_heard_us: f64,
    next_handshake_us: f64,
    info_due_us: std::vec::Vec<f64>,
    next_features_us: f64,
    features_asked: u32,
    features_known: bool,
}

impl SimTracker {
    /// A tracker with the IMUs `sensors`, just powered on.
    #[must_use]
    pub fn new(
        mac: crate::live::slimevr::Mac,
        sensors: &[u8],
        imu_type: u8,
        magnetometer: bool,
    ) -> Self {
        Self {
            mac,
            sensors: sensors.to_vec(),
            imu_type,
            magnetometer,
            number: 0,
            server: None,
            bundle: false,
            acked: std::vec![false; sensors.len()],
            last_sent: std::vec![None; sensors.len()],
            last_heard_us: 0.0,
            next_handshake_us: 0.0,
            info_due_us: std::vec![0.0; sensors.len()],
            next_features_us: 0.0,
            features_asked: 0,
            features_known: false,
        }
    }

    /// Power-cycled: disconnected, its packet numbers from 0 again.
    pub fn reboot(&mut self) {
        *self = Self::new(
            self.mac,
            &self.sensors.clone(),
            self.imu_type,
            self.magnetometer,
        );
    }

    /// Whether a server has answered its handshake.
    #[must_use]
    pub fn is_connected(&self) -> bool {
        self.server.is_some()
    }

    /// Whether the server asked it to bundle.
    #[must_use]
    pub fn bundles(&self) -> bool {
        self.bundle
    }

    fn next_number(&mut self) -> u64 {
        let n = self.number;
        self.number += 1;
        n
    }

    /// Takes one datagram from the server; the answer to send back to
    /// `from`, if any, is written into `out` (its length returned).
    pub fn receive(
        &mut self,
        bytes: &[u8],
        from: SocketAddr,
        now_us: f64,
        out: &mut [u8],
    ) -> Option<usize> {
        use crate::live::slimevr::packet;
        if self.server.is_none() {
            // searching: only the handshake's answer counts
            if bytes.len() >= 13 && bytes[0] == 3 && &bytes[1..13] == packet::HANDSHAKE_TEXT {
                self.server = Some(from);
                self.last_heard_us = now_us;
                self.features_asked = 0;
                self.features_known = false;
                self.bundle = false;
                self.info_due_us.fill(now_us);
                self.next_features_us = now_us;
            }
            return None;
        }
        if Some(from) != self.server || bytes.len() < 4 {
            return None;
        }
        self.last_heard_us = now_us;
        match bytes[3] {
            1 => {
                let n = self.next_number();
                Some(packet::encode_empty(out, packet::kind::HEARTBEAT_ANSWER, n))
            }
            10 => {
                // the firmware echoes the packet as it came
                let n = bytes.len().min(out.len());
                out[..n].copy_from_slice(&bytes[..n]);
                Some(n)
            }
            15 if bytes.len() >= 6 => {
                if let Some(k) = self.sensors.iter().position(|s| *s == bytes[4]) {
                    self.acked[k] = true;
                }
                None
            }
            22 if bytes.len() >= 13 => {
                self.features_known = true;
                self.bundle = bytes[12] & packet::FEATURE_BUNDLE != 0;
                None
            }
            _ => None,
        }
    }

    /// What it sends on its own at `now_us`, one datagram per call into
    /// `out`, to the server (or to `server` while searching): the
    /// handshake, sensor infos, the feature flags request. `None` when
    /// nothing is due.
    pub fn poll(
        &mut self,
        now_us: f64,
        server: SocketAddr,
        out: &mut [u8],
    ) -> Option<(SocketAddr, usize)> {
        use crate::live::slimevr::packet;
        if let Some(to) = self.server {
            if now_us - self.last_heard_us > 3e6 {
                // the connection timed out: search again (the numbers go on)
                self.server = None;
                self.acked.fill(false);
                self.next_handshake_us = now_us;
            } else {
                if let Some(k) = (0..self.sensors.len())
                    .find(|&k| !self.acked[k] && now_us >= self.info_due_us[k])
                {
                    // each unacknowledged info again a second later
                    self.info_due_us[k] = now_us + 1e6;
                    let n = self.next_number();
                    let len = packet::encode_sensor_info(
                        out,
                        n,
                        self.sensors[k],
                        self.imu_type,
                        self.magnetometer,
                    );
                    return Some((to, len));
                }
                if !self.features_known
                    && self.features_asked < 15
                    && now_us >= self.next_features_us
                {
                    self.features_asked += 1;
                    self.next_features_us = now_us + 5e5;
                    let n = self.next_number();
                    let mut len = packet::encode_empty(out, packet::kind::FEATURE_FLAGS, n);
                    out[len] = 0b110; // the firmware's own flags (bits 1 and 2)
                    len += 1;
                    return Some((to, len));
                }
                return None;
            }
        }
        if now_us >= self.next_handshake_us {
            self.next_handshake_us = now_us + 1e6;
            let len =
                packet::encode_handshake(out, self.mac, i32::from(self.imu_type), "0.6.3-sim");
            return Some((server, len));
        }
        None
    }

    /// Its IMUs' orientations now (`(sensor id, glob_from_sensor)`), as the
    /// datagrams it sends: the changed ones, in one bundle when the server
    /// asked for bundles, else one packet each. Each datagram is passed to
    /// `send`. Returns the rotations sent.
    pub fn rotations(
        &mut self,
        values: &[(u8, Quat)],
        send: impl FnMut(&[u8]),
    ) -> std::vec::Vec<(u8, Quat)> {
        self.rotations_and_accelerations(values, &[], send)
    }

    /// As [`SimTracker::rotations`], and every IMU's linear acceleration
    /// in `linear` (`(sensor id, m/s² in the sensor's frame, gravity
    /// removed)`) after them, in the same bundle or as type-4 packets, as
    /// SlimeVR firmware sends them.
    pub fn rotations_and_accelerations(
        &mut self,
        values: &[(u8, Quat)],
        linear: &[(u8, glam::Vec3)],
        mut send: impl FnMut(&[u8]),
    ) -> std::vec::Vec<(u8, Quat)> {
        use crate::live::slimevr::packet;
        if self.server.is_none() {
            return std::vec::Vec::new();
        }
        let mut changed: std::vec::Vec<(u8, Quat)> = std::vec::Vec::new();
        for &(sensor, q) in values {
            let Some(k) = self.sensors.iter().position(|s| *s == sensor) else {
                continue;
            };
            let moved = self.last_sent[k].is_none_or(|last| {
                let d = glam::Vec4::from(last) - glam::Vec4::from(q);
                d.abs().max_element() >= 1e-4
            });
            if moved {
                self.last_sent[k] = Some(q);
                changed.push((sensor, q));
            }
        }
        if changed.is_empty() && linear.is_empty() {
            return changed;
        }
        let mut out = [0u8; packet::MAX_DATAGRAM];
        if self.bundle {
            let n = self.next_number();
            let len = packet::encode_bundle(&mut out, n, &changed, linear);
            send(&out[..len]);
        } else {
            for &(sensor, q) in &changed {
                let n = self.next_number();
                let len = packet::encode_rotation(&mut out, n, sensor, q);
                send(&out[..len]);
            }
            for &(sensor, a) in linear {
                let n = self.next_number();
                let len = packet::encode_acceleration(&mut out, n, sensor, a);
                send(&out[..len]);
            }
        }
        changed
    }
}

/// A simulated SlimeVR tracker's setup, for [`spawn_simulated_tracker`].
#[derive(Debug, Clone)]
pub struct TrackerSim {
    /// Its MAC.
    pub mac: crate::live::slimevr::Mac,
    /// Its IMUs: `(sensor id, the simulated person's sensor it wears)`.
    pub imus: std::vec::Vec<(u8, usize)>,
    /// Power-cycle once, this long after it starts, seconds.
    pub reboot_after_s: Option<f64>,
    /// Send each IMU's orientation through a quarter turn (the simulator's
    /// y-up world into a SlimeVR tracker's z-up one, [`zup_from_yup`]).
    pub zup: bool,
    /// Whether its IMUs say they fuse their magnetometers (9-axis) in their
    /// sensor infos; `false` is SlimeVR's default, 6-axis.
    pub magnetometer: bool,
    /// Whether it sends its IMUs' linear accelerations too (type 4, as
    /// firmware with an accelerometer does), for the heading through the
    /// joints.
    pub accelerations: bool,
}

/// What a simulated tracker sent: every rotation, `(sensor id, value)`,
/// in order.
pub type SentRotations = std::vec::Vec<(u8, Quat)>;

/// Runs a simulated SlimeVR tracker on loopback in a thread: it finds the
/// server at `server`, streams the person's orientations at the session's
/// rate (bundled once the server asks), answers heartbeats and pings, and
/// reboots if told to, until `stop` is set (or a scripted person's session
/// ends). The thread returns what it sent.
///
/// # Errors
///
/// [`LiveError::Io`] if its socket cannot
/// be bound.
pub fn spawn_simulated_tracker(
    sim: TrackerSim,
    person: Arc<SimPerson>,
    server: SocketAddr,
    epoch: Instant,
    start_after: Duration,
    stop: Arc<AtomicBool>,
) -> Result<std::thread::JoinHandle<SentRotations>, LiveError> {
    let socket =
        UdpSocket::bind("127.0.0.1:0").map_err(|e| LiveError::io("bind 127.0.0.1:0", e))?;
    Ok(std::thread::spawn(move || {
        let ids: std::vec::Vec<u8> = sim.imus.iter().map(|(s, _)| *s).collect();
        let mut tracker = SimTracker::new(sim.mac, &ids, 5, sim.magnetometer);
        let host_us = |at: Instant| at.duration_since(epoch).as_secs_f64() * 1e6;
        let period = Duration::from_secs_f64(1.0 / f64::from(person.session().config.rate_hz));
        let scripted = person.is_scripted();
        let frames = person.session().n_frames();
        let start = epoch + start_after;
        let mut sent = SentRotations::new();
        let mut rebooted = false;
        let mut buf = [0u8; 2048];
        let mut out = [0u8; 2048];
        let turn = if sim.zup {
            zup_from_yup()
        } else {
            Quat::IDENTITY
        };
        for k in 0u32.. {
            if stop.load(Ordering::Relaxed) || (scripted && k as usize >= frames) {
                break;
            }
            let due = start + period * k;
            if let Some(after) = sim.reboot_after_s
                && !rebooted
                && due >= start + Duration::from_secs_f64(after)
            {
                rebooted = true;
                tracker.reboot();
            }
            // its own packets and the server's, until the sample is due
            loop {
                let now = Instant::now();
                while let Some((to, len)) = tracker.poll(host_us(now), server, &mut out) {
                    let _ = socket.send_to(&out[..len], to);
                }
                if now >= due {
                    break;
                }
                let _ = socket.set_read_timeout(Some((due - now).max(Duration::from_micros(50))));
                if let Ok((n, from)) = socket.recv_from(&mut buf)
                    && let Some(len) =
                        tracker.receive(&buf[..n], from, host_us(Instant::now()), &mut out)
                {
                    let _ = socket.send_to(&out[..len], from);
                }
            }
            let t = host_us(due);
            let values: std::vec::Vec<(u8, Quat)> = sim
                .imus
                .iter()
                .map(|&(id, worn)| {
                    (
                        id,
                        crate::math::rotation::canonical(turn * person.orientation(worn, t)),
                    )
                })
                .collect();
            let linear: std::vec::Vec<(u8, glam::Vec3)> = if sim.accelerations {
                sim.imus
                    .iter()
                    .map(|&(id, worn)| (id, person.linear_acceleration(worn, t)))
                    .collect()
            } else {
                std::vec::Vec::new()
            };
            let went = tracker.rotations_and_accelerations(&values, &linear, |d| {
                let _ = socket.send_to(d, server);
            });
            sent.extend(went);
        }
        sent
    }))
}
