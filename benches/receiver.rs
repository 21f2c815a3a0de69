//! The sans-IO receiver: packets decoded, checked, admitted and assembled
//! into frames on one core, with the HMAC tag off and on (issue 9's target:
//! at least 1 M packets/s), and the decoder alone.
//!
//! ```text
//! cargo bench --bench receiver
//! ```

use std::hint::black_box;
use std::net::SocketAddr;

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use mimu_calib::Quat;
use mimu_calib::live::receiver::{Handled, Receiver, ReceiverOptions};
use mimu_calib::live::sim::SimBoard;
use mimu_calib::live::wire::{Key, MAX_PACKET, Packet};

const BOARDS: usize = 10;
const PACKETS: usize = 10_000; // 1000 samples of each board: 10 s at 100 Hz

fn addr(i: usize) -> SocketAddr {
    SocketAddr::from(([127, 0, 0, 1], 40_000 + u16::try_from(i).unwrap_or(0)))
}

/// A receiver whose boards are bound and whose clocks are established, and
/// the next `PACKETS` sample packets of its boards, in arrival order.
fn setup(key: Option<&Key>) -> (Receiver, Vec<(Vec<u8>, usize, u64)>) {
    let ids: Vec<u16> = (0..BOARDS as u16).collect();
    let options = ReceiverOptions {
        key: key.cloned(),
        ..ReceiverOptions::default()
    };
    let mut rx = Receiver::new(&ids, options).expect("valid");
    let mut boards: Vec<SimBoard> = (0..BOARDS)
        .map(|i| {
            let mut b = SimBoard::new(ids[i], 1 + i as u32, 1e9 * (i as f64 + 1.0), 10.0);
            b.key = key.cloned();
            b
        })
        .collect();
    let mut buf = [0u8; MAX_PACKET];
    let mut out = [0u8; MAX_PACKET];
    let mut now = 0u64;
    // 3 s of samples and clock exchanges: every board bound, its clock
    // established and its drift fitted (so that 10 s without an exchange
    // keeps the bound small)
    for k in 0..300u64 {
        now = k * 10_000;
        for (i, b) in boards.iter_mut().enumerate() {
            let n = b.sample(now as f64, Quat::IDENTITY, &mut buf);
            rx.handle(&buf[..n], addr(i), now + 300);
        }
        while let Some(t) = rx.poll_transmit(now + 400, &mut buf) {
            let i = usize::from(t.to.port() - 40_000);
            if let Some(n) = boards[i].answer(
                &buf[..t.len],
                now as f64 + 700.0,
                now as f64 + 720.0,
                &mut out,
            ) {
                rx.handle(&out[..n], addr(i), now + 1000);
            }
        }
        let mut frame = rx.new_frame();
        while rx.next_frame(now + 1000, &mut frame) {}
    }
    let mut packets = Vec::with_capacity(PACKETS);
    for k in 0..(PACKETS / BOARDS) as u64 {
        let t = now + 10_000 * (k + 1);
        for (i, b) in boards.iter_mut().enumerate() {
            let q = Quat::from_rotation_y(0.001 * k as f32);
            let n = b.sample(t as f64, q, &mut buf);
            packets.push((buf[..n].to_vec(), i, t + 300));
        }
    }
    (rx, packets)
}

/// Handles every packet, and makes the frames that come due.
fn run(rx: &mut Receiver, packets: &[(Vec<u8>, usize, u64)]) -> u64 {
    let mut frame = rx.new_frame();
    let mut frames = 0;
    let mut buf = [0u8; MAX_PACKET];
    for (k, (bytes, i, now)) in packets.iter().enumerate() {
        black_box(rx.handle(bytes, addr(*i), *now));
        if k % BOARDS == BOARDS - 1 {
            while rx.next_frame(*now, &mut frame) {
                frames += 1;
            }
            while rx.poll_transmit(*now, &mut buf).is_some() {}
        }
    }
    frames
}

/// The benchmark measures the accept path: check once that every packet is
/// used and the frames come.
fn check(key: Option<&Key>) {
    let (mut rx, packets) = setup(key);
    let mut used = 0;
    for (bytes, i, now) in &packets {
        used += usize::from(matches!(
            rx.handle(bytes, addr(*i), *now),
            Handled::Sample(_)
        ));
    }
    assert_eq!(used, PACKETS, "every sample accepted");
    let mut frame = rx.new_frame();
    let mut frames = 0;
    let mut first = None;
    while rx.next_frame(packets.last().map_or(0, |p| p.2) + 100_000, &mut frame) {
        first = first.or(Some(frame.t_us));
        frames += usize::from(frame.is_complete());
    }
    assert!(
        frames >= PACKETS / BOARDS,
        "{frames} complete frames from {first:?}"
    );
}

fn receiver(c: &mut Criterion) {
    let key = Key::new(&[7u8; 32]).expect("32 bytes");
    check(None);
    check(Some(&key));
    let mut g = c.benchmark_group("receiver");
    g.throughput(Throughput::Elements(PACKETS as u64));
    for (name, k) in [
        ("handle+frames, no tag", None),
        ("handle+frames, HMAC tag", Some(&key)),
    ] {
        g.bench_function(name, |b| {
            b.iter_batched(
                || setup(k),
                |(mut rx, packets)| black_box(run(&mut rx, &packets)),
                BatchSize::LargeInput,
            );
        });
    }
    let (_, plain) = setup(None);
    let (_, tagged) = setup(Some(&key));
    for (name, packets, k) in [
        ("decode, no tag", &plain, None),
        ("decode, HMAC tag", &tagged, Some(&key)),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                for (bytes, _, _) in packets.iter() {
                    black_box(Packet::decode(black_box(bytes), k).ok());
                }
            });
        });
    }
    g.finish();
}

criterion_group!(benches, receiver);
criterion_main!(benches);
