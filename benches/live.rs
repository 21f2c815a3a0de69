//! The live loop's frame (issue 32's target: with VMC on, within 5 % of
//! the frame without), as `mimu live --simulate 10` runs it without the
//! operating system: ten boards' sample packets through the sans-IO
//! receiver (decoded, checked, clock-mapped, assembled), the frame into a
//! calibrated `LiveApp` (the robust method), every board's state; with
//! VMC, each frame's bundles made and taken out (`drain_vmc`), and, in
//! the last case, handed to a thread that sends them to a socket on
//! loopback, as `mimu live --vmc` does.
//!
//! The boards' packets are made before each batch of 1000 frames, outside
//! the timing: they are the boards' work, not the loop's.
//!
//! ```text
//! cargo bench --bench live
//! ```

use std::cell::RefCell;
use std::hint::black_box;
use std::net::{SocketAddr, UdpSocket};

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use mimu_calib::Vec3;
use mimu_calib::live::app::{LiveApp, LiveEvent, LiveOptions};
use mimu_calib::live::receiver::{Frame, Receiver, ReceiverOptions};
use mimu_calib::live::sim::{SimBoard, SimPerson};
use mimu_calib::live::wire::MAX_PACKET;
use mimu_calib::sim::{SEGMENT_NAMES, Session, SessionConfig};

const BOARDS: usize = 10;
const FRAMES: usize = 1000;

fn addr(i: usize) -> SocketAddr {
    SocketAddr::from(([127, 0, 0, 1], 40_000 + u16::try_from(i).unwrap_or(0)))
}

/// The live loop on simulated boards worn by a simulated person, on a
/// clock of its own (microseconds on the host).
struct Run {
    app: LiveApp,
    person: SimPerson,
    rx: Receiver,
    boards: Vec<SimBoard>,
    now_us: u64,
    frame: Frame,
}

/// One frame's packets: each board's sample, and when it arrives.
type Packets = Vec<(Vec<u8>, usize, u64)>;

impl Run {
    /// Calibrated: every board's clock established, the person led through
    /// the N-pose, the raise and the T-pose.
    fn calibrated(vmc: bool) -> Self {
        let names = SEGMENT_NAMES.map(String::from).to_vec();
        let session = Session::generate(&SessionConfig {
            seed: 9,
            noise_deg: 0.3,
            movement_s: 600.0,
            ..SessionConfig::default()
        });
        let ids: Vec<u16> = (0..BOARDS as u16).collect();
        let rx = Receiver::new(&ids, ReceiverOptions::default()).expect("ten boards");
        let boards = (0..BOARDS)
            .map(|i| SimBoard::new(ids[i], 1 + i as u32, 1e9 * (i as f64 + 1.0), 10.0))
            .collect();
        let mut run = Self {
            app: LiveApp::new(Vec3::Y, names, LiveOptions::default()).expect("ten names"),
            person: SimPerson::reactive(session),
            frame: rx.new_frame(),
            rx,
            boards,
            now_us: 0,
        };
        if vmc {
            run.app.enable_vmc();
        }
        run.app.start(0.0).expect("starts");
        while run.app.stage() != "calibrated" {
            assert!(
                run.now_us < 90_000_000,
                "not calibrated: {}",
                run.app.stage()
            );
            let packets = run.packets(1);
            run.step(&packets, |_| {});
        }
        run
    }

    /// The boards' sample packets for the next `frames` frames, 10 ms
    /// apart.
    fn packets(&mut self, frames: usize) -> Vec<Packets> {
        let mut buf = [0u8; MAX_PACKET];
        (1..=frames as u64)
            .map(|k| {
                let t = self.now_us + 10_000 * k;
                (0..BOARDS)
                    .map(|i| {
                        let q = self.person.orientation(i, t as f64);
                        let n = self.boards[i].sample(t as f64, q, &mut buf);
                        (buf[..n].to_vec(), i, t + 300)
                    })
                    .collect()
            })
            .collect()
    }

    /// One loop turn for each frame of `packets`: the packets received,
    /// the clock exchanges answered, the frames assembled into the
    /// application, the boards' states; `out` gets each VMC bundle.
    fn step(&mut self, packets: &[Packets], mut out: impl FnMut(&[u8])) {
        let (mut buf, mut answer) = ([0u8; MAX_PACKET], [0u8; MAX_PACKET]);
        for frame in packets {
            for (bytes, i, at) in frame {
                self.rx.handle(bytes, addr(*i), *at);
                self.now_us = *at;
            }
            let now = self.now_us;
            while let Some(t) = self.rx.poll_transmit(now + 100, &mut buf) {
                let i = usize::from(t.to.port() - 40_000);
                if let Some(n) = self.boards[i].answer(
                    &buf[..t.len],
                    now as f64 + 400.0,
                    now as f64 + 420.0,
                    &mut answer,
                ) {
                    self.rx.handle(&answer[..n], addr(i), now + 700);
                }
            }
            while self.rx.next_frame(now + 1000, &mut self.frame) {
                let t_s = self.frame.t_s();
                self.app.frame(t_s, &self.frame).expect("good frames");
            }
            let states: Vec<_> = (0..BOARDS)
                .map(|i| (self.rx.status(i, now).ok(), None))
                .collect();
            let now_s = now as f64 / 1e6;
            self.app.statuses(now_s, &states);
            while let Some(event) = self.app.poll_event() {
                match event {
                    LiveEvent::Prompted(phase) => self.person.hear(phase, now as f64),
                    LiveEvent::Calibrated => self.person.move_freely(now as f64),
                    _ => {}
                }
            }
            self.app.drain_vmc(&mut out);
        }
    }
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("live_loop_frame");
    group.sample_size(40);
    group.throughput(Throughput::Elements(FRAMES as u64));
    let plain = RefCell::new(Run::calibrated(false));
    group.bench_function("without_vmc", |b| {
        b.iter_batched_ref(
            || plain.borrow_mut().packets(FRAMES),
            |p| plain.borrow_mut().step(p, |_| {}),
            BatchSize::PerIteration,
        );
    });
    let vmc = RefCell::new(Run::calibrated(true));
    let mut bundles = 0u64;
    group.bench_function("with_vmc", |b| {
        b.iter_batched_ref(
            || vmc.borrow_mut().packets(FRAMES),
            |p| {
                vmc.borrow_mut().step(p, |bundle| {
                    black_box(bundle);
                    bundles += 1;
                });
            },
            BatchSize::PerIteration,
        );
    });
    assert!(bundles > 0, "the calibrated loop sends");
    // as `mimu live` sends them: handed to a thread of their own, which
    // sends each to a socket on loopback
    let listener = UdpSocket::bind("127.0.0.1:0").expect("a port");
    let to = listener.local_addr().expect("bound");
    let socket = UdpSocket::bind("127.0.0.1:0").expect("a port");
    let (queue, bundles) = std::sync::mpsc::sync_channel::<Vec<u8>>(256);
    let (back, free) = std::sync::mpsc::channel::<Vec<u8>>();
    let sending = std::thread::spawn(move || {
        for b in bundles {
            let _ = socket.send_to(&b, to);
            let _ = back.send(b);
        }
    });
    let sent = RefCell::new(Run::calibrated(true));
    group.bench_function("with_vmc_handed_to_a_sending_thread", |b| {
        b.iter_batched_ref(
            || sent.borrow_mut().packets(FRAMES),
            |p| {
                sent.borrow_mut().step(p, |bundle| {
                    // a buffer back from the thread, as `mimu live`'s sender
                    let mut b = free.try_recv().unwrap_or_default();
                    b.clear();
                    b.extend_from_slice(bundle);
                    let _ = queue.try_send(b);
                });
            },
            BatchSize::PerIteration,
        );
    });
    drop(queue);
    let _ = sending.join();
    drop(listener);
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
