//! The live system's pieces on a host (feature `std`): a UDP receiver that
//! speaks the [`wire`](crate::wire) format, keeps every board's clock
//! synchronised and assembles frames on the host clock; and (feature `sim`)
//! simulated boards on the loopback interface, each with its own clock
//! offset, drift, jitter and packet loss.
//!
//! Frames follow the crate's [conventions](crate#conventions). Host times
//! are microseconds since the [`Host`] was made.

use std::collections::BTreeMap;
use std::net::{SocketAddr, UdpSocket};
use std::string::ToString;
use std::time::{Duration, Instant};
use std::vec::Vec;

use glam::Quat;

use crate::clock::Exchange;
use crate::error::Error;
use crate::stream::{Assembler, ResampleOptions, SensorStatus};
use crate::wire::{MAX_PACKET, Packet};

fn io(e: &std::io::Error) -> Error {
    Error::Io {
        reason: e.to_string(),
    }
}

/// The host side: receives samples and clock-sync responses, asks every
/// board for its clock every `sync_period`, and assembles frames.
pub struct Host {
    socket: UdpSocket,
    epoch: Instant,
    assembler: Assembler,
    boards: BTreeMap<u16, SocketAddr>,
    sync_period: Duration,
    next_sync: Instant,
    request: u32,
    /// Packets that did not decode, or named an unknown sensor.
    pub bad_packets: u64,
}

impl Host {
    /// A host listening on `addr` (for example `127.0.0.1:5555`, the
    /// paper's port, on loopback), for sensors `0..n_sensors`, assembling
    /// frames at `rate_hz` with `latency_s` of delay.
    ///
    /// # Errors
    ///
    /// [`Error::Io`] if the socket cannot be bound; [`Error::BadRate`].
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::live::Host;
    ///
    /// let host = Host::bind("127.0.0.1:0", 10, 60.0, 0.05)?;
    /// assert!(host.local_addr()?.ip().is_loopback());
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn bind(addr: &str, n_sensors: usize, rate_hz: f64, latency_s: f64) -> Result<Self, Error> {
        let socket = UdpSocket::bind(addr).map_err(|e| io(&e))?;
        let epoch = Instant::now();
        Ok(Self {
            socket,
            epoch,
            assembler: Assembler::new(n_sensors, rate_hz, latency_s, ResampleOptions::default())?,
            boards: BTreeMap::new(),
            sync_period: Duration::from_millis(200),
            next_sync: epoch,
            request: 0,
            bad_packets: 0,
        })
    }

    /// The address the host listens on.
    ///
    /// # Errors
    ///
    /// [`Error::Io`].
    ///
    /// # Example
    ///
    /// See [`Host::bind`].
    pub fn local_addr(&self) -> Result<SocketAddr, Error> {
        self.socket.local_addr().map_err(|e| io(&e))
    }

    /// The host clock, microseconds since the host was made.
    ///
    /// # Example
    ///
    /// ```
    /// # let host = mimu_calib::live::Host::bind("127.0.0.1:0", 1, 60.0, 0.05)?;
    /// assert!(host.now_us() >= 0.0);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn now_us(&self) -> f64 {
        self.epoch.elapsed().as_secs_f64() * 1e6
    }

    /// The instant the host clock counts from.
    #[must_use]
    pub fn epoch(&self) -> Instant {
        self.epoch
    }

    /// Receives and handles packets until `deadline`, asking the boards
    /// for their clocks on the way.
    ///
    /// # Errors
    ///
    /// [`Error::Io`] if the socket fails (a bad packet is counted, not an
    /// error).
    pub fn poll_until(&mut self, deadline: Instant) -> Result<(), Error> {
        let mut buf = [0u8; MAX_PACKET + 1];
        loop {
            let now = Instant::now();
            if now >= self.next_sync {
                self.sync_all()?;
                self.next_sync = now + self.sync_period;
            }
            if now >= deadline {
                return Ok(());
            }
            let wait = (deadline.min(self.next_sync) - now).max(Duration::from_micros(100));
            self.socket
                .set_read_timeout(Some(wait))
                .map_err(|e| io(&e))?;
            match self.socket.recv_from(&mut buf) {
                Ok((n, from)) => self.handle(&buf[..n], from),
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                    ) => {}
                Err(e) => return Err(io(&e)),
            }
        }
    }

    fn sync_all(&mut self) -> Result<(), Error> {
        let boards: Vec<(u16, SocketAddr)> = self.boards.iter().map(|(k, v)| (*k, *v)).collect();
        for (sensor, addr) in boards {
            self.request = self.request.wrapping_add(1);
            #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
            let p = Packet::SyncRequest {
                sensor,
                request: self.request,
                host_send_us: self.now_us() as u64,
            };
            let mut buf = [0u8; MAX_PACKET];
            let n = p.encode(&mut buf)?;
            self.socket.send_to(&buf[..n], addr).map_err(|e| io(&e))?;
        }
        Ok(())
    }

    fn handle(&mut self, bytes: &[u8], from: SocketAddr) {
        let now = self.now_us();
        let ok = match Packet::decode(bytes) {
            Ok(Packet::Sample {
                sensor,
                seq,
                device_time_us,
                payload,
            }) => {
                self.boards.entry(sensor).or_insert(from);
                self.assembler
                    .push_sample(
                        usize::from(sensor),
                        seq,
                        device_time_us,
                        payload.quat(),
                        now,
                    )
                    .is_ok()
            }
            Ok(Packet::SyncResponse {
                sensor,
                host_send_us,
                device_receive_us,
                device_send_us,
                ..
            }) => {
                #[allow(clippy::cast_possible_truncation, clippy::cast_possible_wrap)]
                let e = Exchange {
                    host_send_us: host_send_us as i64,
                    device_receive_us: device_receive_us as i64,
                    device_send_us: device_send_us as i64,
                    host_receive_us: now as i64,
                };
                self.assembler.push_exchange(usize::from(sensor), e).is_ok()
            }
            Ok(Packet::SyncRequest { .. }) | Err(_) => false,
        };
        if !ok {
            self.bad_packets += 1;
        }
    }

    /// The next assembled frame (every sensor's `glob_from_sensor` into
    /// `frame`), with its host time, if one is due.
    pub fn next_frame(&mut self, frame: &mut [Quat]) -> Option<f64> {
        let now = self.now_us();
        self.assembler.next_frame(now, frame)
    }

    /// Sensor `sensor`'s status now.
    ///
    /// # Errors
    ///
    /// [`Error::NoSuchSensor`].
    pub fn status(&self, sensor: usize) -> Result<SensorStatus, Error> {
        self.assembler.status_at(sensor, self.now_us())
    }

    /// Frames skipped because a sensor had no value.
    #[must_use]
    pub fn frames_missed(&self) -> u64 {
        self.assembler.frames_missed
    }
}

/// A simulated sensor board's imperfections.
#[cfg(feature = "sim")]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoardSim {
    /// Its clock's offset from the host's, seconds.
    pub offset_s: f64,
    /// Its clock's drift, ppm.
    pub drift_ppm: f64,
    /// Up to this much random delay before each packet, milliseconds.
    pub jitter_ms: f64,
    /// Every `lose_every`-th sample is not sent (0: none lost).
    pub lose_every: u32,
}

/// Starts a simulated board on the loopback interface: it plays sensor
/// `sensor` of `session` in real time from `start` (host time), sending
/// [`Packet::Sample`]s (BNO055 raw payloads) to `host` and answering clock
/// requests, until the session ends. Returns the thread, which returns the
/// number of samples it did not send.
///
/// # Errors
///
/// [`Error::Io`] if its socket cannot be bound.
#[cfg(feature = "sim")]
pub fn spawn_simulated_board(
    sensor: u16,
    session: std::sync::Arc<crate::sim::Session>,
    sim: BoardSim,
    host: SocketAddr,
    epoch: Instant,
    start_after: Duration,
) -> Result<std::thread::JoinHandle<u64>, Error> {
    let socket = UdpSocket::bind("127.0.0.1:0").map_err(|e| io(&e))?;
    Ok(std::thread::spawn(move || {
        let device_us = |at: Instant| {
            let host_us = at.duration_since(epoch).as_secs_f64() * 1e6;
            #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
            let d = (host_us * (1.0 + sim.drift_ppm * 1e-6) + sim.offset_s * 1e6) as u64;
            d
        };
        let period = Duration::from_secs_f64(1.0 / f64::from(session.config.rate_hz));
        let start = epoch + start_after;
        let mut lost = 0u64;
        let mut buf = [0u8; MAX_PACKET + 1];
        let mut jitter_state = u64::from(sensor) * 0x9E37_79B9 + 1;
        for k in 0..session.n_frames() {
            let due = start + period * u32::try_from(k).unwrap_or(u32::MAX);
            // Answer clock requests until the sample is due.
            loop {
                let now = Instant::now();
                if now >= due {
                    break;
                }
                let _ = socket.set_read_timeout(Some((due - now).max(Duration::from_micros(50))));
                if let Ok((n, from)) = socket.recv_from(&mut buf) {
                    let t2 = device_us(Instant::now());
                    if let Ok(Packet::SyncRequest {
                        sensor: s,
                        request,
                        host_send_us,
                    }) = Packet::decode(&buf[..n])
                    {
                        let reply = Packet::SyncResponse {
                            sensor: s,
                            request,
                            host_send_us,
                            device_receive_us: t2,
                            device_send_us: device_us(Instant::now()),
                        };
                        let mut out = [0u8; MAX_PACKET];
                        if let Ok(len) = reply.encode(&mut out) {
                            let _ = socket.send_to(&out[..len], from);
                        }
                    }
                }
            }
            let seq = u32::try_from(k).unwrap_or(u32::MAX);
            if sim.lose_every > 0 && seq % sim.lose_every == sim.lose_every / 2 {
                lost += 1;
                continue;
            }
            let q = session.frame(k)[usize::from(sensor)];
            // the BNO055's 2^-14 steps
            #[allow(clippy::cast_possible_truncation)]
            let raw =
                [q.w, q.x, q.y, q.z].map(|c| (c * 16384.0).round().clamp(-32768.0, 32767.0) as i16);
            // stamped at its nominal moment, as a sensor's sample clock would
            let taken = device_us(due);
            // network jitter: a short random wait before sending
            jitter_state ^= jitter_state << 13;
            jitter_state ^= jitter_state >> 7;
            jitter_state ^= jitter_state << 17;
            #[allow(clippy::cast_precision_loss)]
            let wait = (jitter_state % 1000) as f64 / 1000.0 * sim.jitter_ms;
            std::thread::sleep(Duration::from_secs_f64(wait / 1e3));
            let p = Packet::Sample {
                sensor,
                seq,
                device_time_us: taken,
                payload: crate::wire::Payload::Bno055Raw(raw),
            };
            let mut out = [0u8; MAX_PACKET];
            if let Ok(len) = p.encode(&mut out) {
                let _ = socket.send_to(&out[..len], host);
            }
        }
        lost
    }))
}
