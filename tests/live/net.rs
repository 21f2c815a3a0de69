//! The simulated network every receiver test runs on: boards
//! ([`SimBoard`]) on their own clocks, a host [`Receiver`], and the packets
//! between them in simulated time (delay, jitter, faults, stalls), so that
//! every fault is reproducible. Shared by the live tests (issue 17: the
//! network driver in one place).
//!
//! The truth: board `i` turns at 10 rad/s about its own axis, so a clock
//! error of 1 ms is 0.01 rad in the frame.
#![allow(
    clippy::cast_precision_loss,
    clippy::cast_possible_truncation,
    clippy::cast_sign_loss,
    unreachable_pub
)]

use std::net::SocketAddr;

use mimu_calib::live::receiver::{BoardState, Frame, Receiver, ReceiverOptions};
use mimu_calib::live::sim::SimBoard;
use mimu_calib::live::wire::{Key, MAX_PACKET, RawReading};
use mimu_calib::{Quat, Vec3};

pub const OMEGA: f64 = 10.0; // rad/s

pub fn truth(board: usize, host_us: f64) -> Quat {
    let axis = Vec3::new(0.2 + board as f32 * 0.1, 1.0, -0.3).normalize();
    Quat::from_axis_angle(axis, (OMEGA * host_us / 1e6) as f32) * Quat::from_rotation_x(0.5)
}

/// Gravity and the field in the truth's world (z up, y north: east-north-up,
/// VQF's 9D world), m/s^2 and uT.
pub const GRAVITY: Vec3 = Vec3::new(0.0, 0.0, 9.81);
pub const FIELD: Vec3 = Vec3::new(0.0, 20.0, -40.0);

/// Board `i`'s angular rate in its own frame, rad/s: the truth turns at
/// `OMEGA` about a fixed axis of the world.
pub fn truth_rate(board: usize, host_us: f64) -> Vec3 {
    let axis = Vec3::new(0.2 + board as f32 * 0.1, 1.0, -0.3).normalize();
    truth(board, host_us).inverse() * (axis * OMEGA as f32)
}

/// What board `i`'s raw IMU reads at host time `host_us`: its rate, the
/// specific force of a sensor turning in place (gravity), and the field;
/// without the magnetometer when `nine_d` is false.
pub fn raw_truth(board: usize, host_us: f64, nine_d: bool) -> RawReading {
    let q = truth(board, host_us);
    RawReading {
        acc_m_s2: q.inverse() * GRAVITY,
        gyr_rad_s: truth_rate(board, host_us),
        mag_ut: nine_d.then(|| q.inverse() * FIELD),
    }
}

pub fn addr(port: u16) -> SocketAddr {
    SocketAddr::from(([127, 0, 0, 1], port))
}

pub enum To {
    Host,
    Board(usize),
}

pub struct Flight {
    pub at: u64,
    pub bytes: Vec<u8>,
    pub from: SocketAddr,
    pub to: To,
}

pub struct Sim {
    pub board: SimBoard,
    pub addr: SocketAddr,
    pub period_us: f64,
    pub next_us: f64,
    pub on: bool,
}

/// What the network does to one sample packet of board `i` at `now`:
/// the copies delivered, each with its extra delay.
pub type Fault = Box<dyn FnMut(u64, usize, Vec<u8>) -> Vec<(Vec<u8>, u64)>>;

pub struct Net {
    pub rx: Receiver,
    pub sims: Vec<Sim>,
    pub flights: Vec<Flight>,
    pub now: u64,
    pub host: SocketAddr,
    pub frames: Vec<Frame>,
    /// The host handles nothing before this (a stall).
    pub stall_until: u64,
    /// Packets the receiver sent to addresses that are no board's.
    pub sent_elsewhere: u64,
    pub fault: Fault,
    pub rng: u64,
    /// A step of board `.0`'s clock by `.1` µs, right after it answers its
    /// first sync request at or after host time `.2`.
    pub step_after_answer: Option<(usize, f64, u64)>,
    /// Board `.0`'s first answer at or after host time `.2` arrives `.1`
    /// µs late.
    pub late_answer: Option<(usize, u64, u64)>,
    /// Extra one-way delay on every packet, µs.
    pub extra_delay: u64,
    /// The boards send raw samples of their truth (wire kind 5), with a
    /// magnetometer (`Some(true)`) or without; `None`: orientations.
    pub raw: Option<bool>,
    /// Board `i`'s raw samples from a recording, (host µs, sample number,
    /// reading), sent at their times (within the 1 ms tick) in place of
    /// its own.
    pub replay: Vec<std::collections::VecDeque<(f64, u32, RawReading)>>,
}

impl Net {
    pub fn new(n: usize, options: ReceiverOptions) -> Self {
        let ids: Vec<u16> = (0..n as u16).collect();
        let sims = (0..n)
            .map(|i| Sim {
                board: SimBoard::new(
                    i as u16,
                    0x1000 + i as u32,
                    1e9 * (i as f64 + 1.0),
                    40.0 - 20.0 * i as f64,
                ),
                addr: addr(40_000 + i as u16),
                period_us: 10_000.0,
                next_us: 1_000.0 + 137.0 * i as f64,
                on: true,
            })
            .collect();
        Self {
            rx: Receiver::new(&ids, options).expect("valid options"),
            sims,
            flights: Vec::new(),
            now: 0,
            host: addr(5555),
            frames: Vec::new(),
            stall_until: 0,
            sent_elsewhere: 0,
            fault: Box::new(|_, _, b| vec![(b, 0)]),
            rng: 0x9e37_79b9_7f4a_7c15,
            step_after_answer: None,
            late_answer: None,
            extra_delay: 0,
            raw: None,
            replay: Vec::new(),
        }
    }

    pub fn keyed(n: usize, key: &Key) -> Self {
        let mut net = Self::new(
            n,
            ReceiverOptions {
                key: Some(key.clone()),
                ..ReceiverOptions::default()
            },
        );
        for s in &mut net.sims {
            s.board.key = Some(key.clone());
        }
        net
    }

    pub fn rand(&mut self) -> u64 {
        self.rng ^= self.rng << 13;
        self.rng ^= self.rng >> 7;
        self.rng ^= self.rng << 17;
        self.rng
    }

    /// One-way delay: 300 us plus up to 100 us of jitter (plus any extra).
    pub fn delay(&mut self) -> u64 {
        300 + self.rand() % 100 + self.extra_delay
    }

    pub fn send_to_host(&mut self, bytes: Vec<u8>, from: SocketAddr, extra: u64) {
        let at = self.now + self.delay() + extra;
        self.flights.push(Flight {
            at,
            bytes,
            from,
            to: To::Host,
        });
    }

    /// Runs the world until host time `until_us`.
    pub fn run(&mut self, until_us: u64) {
        let mut frame = self.rx.new_frame();
        let mut buf = [0u8; MAX_PACKET];
        while self.now < until_us {
            let stall = self.stall_until;
            let next_flight = self
                .flights
                .iter()
                .map(|f| {
                    if matches!(f.to, To::Host) {
                        f.at.max(stall)
                    } else {
                        f.at
                    }
                })
                .min()
                .unwrap_or(u64::MAX);
            let next_sample = self
                .sims
                .iter()
                .filter(|s| s.on)
                .map(|s| s.next_us.ceil() as u64)
                .min()
                .unwrap_or(u64::MAX);
            let next_tick = (self.now / 1000 + 1) * 1000;
            self.now = next_flight
                .min(next_sample)
                .min(next_tick)
                .min(until_us)
                .max(self.now);
            let stalled = self.now < self.stall_until;
            // deliveries
            let mut due: Vec<Flight> = Vec::new();
            let mut k = 0;
            while k < self.flights.len() {
                let host_bound = matches!(self.flights[k].to, To::Host);
                if self.flights[k].at <= self.now && !(stalled && host_bound) {
                    due.push(self.flights.remove(k));
                } else {
                    k += 1;
                }
            }
            due.sort_by_key(|f| f.at);
            for f in due {
                match f.to {
                    To::Host => {
                        self.rx.handle(&f.bytes, f.from, self.now);
                    }
                    To::Board(i) => {
                        let t = self.now as f64;
                        if let Some(n) = self.sims[i].board.answer(&f.bytes, t, t + 50.0, &mut buf)
                        {
                            let (bytes, from) = (buf[..n].to_vec(), self.sims[i].addr);
                            // the answer leaves 50 us later
                            let mut at = self.now + 50 + self.delay();
                            if let Some((b, jump, after)) = self.step_after_answer
                                && b == i
                                && self.now >= after
                            {
                                self.sims[i].board.offset_us += jump;
                                self.step_after_answer = None;
                            }
                            if let Some((b, late, after)) = self.late_answer
                                && b == i
                                && self.now >= after
                            {
                                at += late;
                                self.late_answer = None;
                            }
                            self.flights.push(Flight {
                                at,
                                bytes,
                                from,
                                to: To::Host,
                            });
                        }
                    }
                }
            }
            // samples
            for i in 0..self.replay.len().min(self.sims.len()) {
                while let Some(&(t, seq, r)) = self.replay[i]
                    .front()
                    .filter(|(t, ..)| *t <= self.now as f64)
                {
                    self.replay[i].pop_front();
                    self.sims[i].board.seq = seq;
                    let n = self.sims[i].board.raw_sample(t, &r, &mut buf);
                    let from = self.sims[i].addr;
                    for (bytes, extra) in (self.fault)(self.now, i, buf[..n].to_vec()) {
                        self.send_to_host(bytes, from, extra);
                    }
                }
            }
            for i in 0..self.sims.len() {
                while self.sims[i].on && self.sims[i].next_us <= self.now as f64 {
                    let t = self.sims[i].next_us;
                    self.sims[i].next_us += self.sims[i].period_us;
                    let n = match self.raw {
                        None => self.sims[i].board.sample(t, truth(i, t), &mut buf),
                        Some(nine_d) => {
                            self.sims[i]
                                .board
                                .raw_sample(t, &raw_truth(i, t, nine_d), &mut buf)
                        }
                    };
                    let from = self.sims[i].addr;
                    for (bytes, extra) in (self.fault)(self.now, i, buf[..n].to_vec()) {
                        self.send_to_host(bytes, from, extra);
                    }
                }
            }
            if stalled {
                continue;
            }
            // the host's turn: requests out, frames
            while let Some(t) = self.rx.poll_transmit(self.now, &mut buf) {
                let bytes = buf[..t.len].to_vec();
                match self.sims.iter().position(|s| s.addr == t.to) {
                    Some(i) if self.sims[i].on => {
                        let at = self.now + self.delay();
                        self.flights.push(Flight {
                            at,
                            bytes,
                            from: self.host,
                            to: To::Board(i),
                        });
                    }
                    Some(_) => {} // a board that is off hears nothing
                    None => self.sent_elsewhere += 1,
                }
            }
            while self.rx.next_frame(self.now, &mut frame) {
                self.frames.push(frame.clone());
            }
        }
    }

    /// Every present value is board i's own truth at the frame's time,
    /// within what its reported clock bound allows (plus the BNO055's
    /// 2^-14 steps): a spoofer's data or a wrong clock shows.
    pub fn check_frames(&self) {
        for f in &self.frames {
            for i in 0..self.sims.len() {
                if !f.present[i] {
                    continue;
                }
                let err = f64::from(f.glob_from_sensor[i].angle_between(truth(i, f.t_us)));
                let allowed = OMEGA * f.time_bound_us[i] * 1e-6 + 4e-4;
                assert!(
                    err <= allowed,
                    "board {i} at {:.0} us: {err:.5} rad off, the bound allows {allowed:.5}",
                    f.t_us
                );
            }
        }
    }

    /// Frames in which board `i` is present, between `from_us` and `to_us`.
    pub fn present(&self, i: usize, from_us: f64, to_us: f64) -> usize {
        self.frames
            .iter()
            .filter(|f| f.t_us >= from_us && f.t_us < to_us && f.present[i])
            .count()
    }

    /// Every board is in at least 95% of the frames of the last second.
    pub fn check_healthy(&self, boards: &[usize]) {
        let end = self.now as f64 - 100_000.0;
        for &i in boards {
            let n = self.present(i, end - 1e6, end);
            assert!(n >= 95, "board {i}: in {n} of the last second's 100 frames");
            let st = self.rx.status(i, self.now).expect("board");
            assert_eq!(st.state, BoardState::Live, "board {i}: {st:?}");
        }
    }
}
