//! The sans-IO receiver: packets decoded, checked, admitted and assembled
//! into frames on one core, with the HMAC tag off and on (issue 9's target:
//! at least 1 M packets/s), raw 9-axis samples fused on the host (feature
//! `fusion`: one VQF per board), and the decoder alone; and SlimeVR's
//! receiver (issue 18's target: at least 1 M packets/s).
//!
//! ```text
//! cargo bench --bench receiver
//! ```

use std::hint::black_box;
use std::net::SocketAddr;

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use mimu_calib::live::receiver::{Handled, Receiver, ReceiverOptions};
use mimu_calib::live::sim::SimBoard;
use mimu_calib::live::wire::{Key, MAX_PACKET, Packet, RawReading};
use mimu_calib::{Quat, Vec3};

const BOARDS: usize = 10;
const PACKETS: usize = 10_000; // 1000 samples of each board: 10 s at 100 Hz

fn addr(i: usize) -> SocketAddr {
    SocketAddr::from(([127, 0, 0, 1], 40_000 + u16::try_from(i).unwrap_or(0)))
}

/// Sample `k` of a board turning about y at 0.1 rad/s: its orientation,
/// or with `raw` its raw 9-axis reading.
fn encode(b: &mut SimBoard, t_us: f64, k: u64, raw: bool, buf: &mut [u8]) -> usize {
    let q = Quat::from_rotation_y(0.001 * k as f32);
    if !raw {
        return b.sample(t_us, q, buf);
    }
    let reading = RawReading {
        acc_m_s2: q.inverse() * Vec3::new(0.0, 0.0, 9.81),
        gyr_rad_s: Vec3::new(0.0, 0.1, 0.0),
        mag_ut: Some(q.inverse() * Vec3::new(0.0, 20.0, -40.0)),
    };
    b.raw_sample(t_us, &reading, buf)
}

/// A receiver whose boards are bound and whose clocks are established, and
/// the next `PACKETS` sample packets of its boards (raw 9-axis ones with
/// `raw`), in arrival order.
fn setup(key: Option<&Key>, raw: bool) -> (Receiver, Vec<(Vec<u8>, usize, u64)>) {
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
            let n = encode(b, now as f64, 0, raw, &mut buf);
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
            let n = encode(b, t as f64, k, raw, &mut buf);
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
fn check(key: Option<&Key>, raw: bool) {
    let (mut rx, packets) = setup(key, raw);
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
    check(None, false);
    check(Some(&key), false);
    check(None, true);
    let mut g = c.benchmark_group("receiver");
    g.throughput(Throughput::Elements(PACKETS as u64));
    for (name, k, raw) in [
        ("handle+frames, no tag", None, false),
        ("handle+frames, HMAC tag", Some(&key), false),
        ("handle+frames, raw 9-axis fused by VQF", None, true),
    ] {
        g.bench_function(name, |b| {
            b.iter_batched(
                || setup(k, raw),
                |(mut rx, packets)| black_box(run(&mut rx, &packets)),
                BatchSize::LargeInput,
            );
        });
    }
    let (_, plain) = setup(None, false);
    let (_, tagged) = setup(Some(&key), false);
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

/// SlimeVR's receiver: ten bound trackers, `PACKETS` rotation packets
/// (one per tracker every 10 ms) in arrival order, and the same as bundles
/// of two IMUs per tracker.
fn slimevr_setup(
    imus_per_tracker: u8,
) -> (
    mimu_calib::live::slimevr::SlimeReceiver,
    Vec<(Vec<u8>, usize, u64)>,
) {
    use mimu_calib::live::slimevr::{ImuId, Mac, SlimeOptions, SlimeReceiver, packet};
    let mac = |i: usize| Mac([2, 0, 0, 0, 0, u8::try_from(i).unwrap_or(0)]);
    let imus: Vec<ImuId> = (0..BOARDS)
        .flat_map(|i| {
            (0..imus_per_tracker).map(move |s| ImuId {
                mac: mac(i),
                sensor: s,
            })
        })
        .collect();
    let mut rx = SlimeReceiver::new(&imus, SlimeOptions::default()).expect("valid");
    let mut buf = [0u8; packet::MAX_DATAGRAM];
    for i in 0..BOARDS {
        let n = packet::encode_handshake(&mut buf, mac(i), 5, "0.6.3");
        rx.handle(&buf[..n], addr(i), 0);
    }
    let mut packets = Vec::with_capacity(PACKETS);
    for k in 0..PACKETS {
        let (i, tick) = (k % BOARDS, k / BOARDS);
        let q = |s: u8| Quat::from_rotation_z(0.001 * tick as f32 + f32::from(s));
        let number = tick as u64 + 1;
        let n = if imus_per_tracker == 1 {
            packet::encode_rotation(&mut buf, number, 0, q(0))
        } else {
            let rotations: Vec<(u8, Quat)> = (0..imus_per_tracker).map(|s| (s, q(s))).collect();
            packet::encode_rotation_bundle(&mut buf, number, &rotations)
        };
        packets.push((
            buf[..n].to_vec(),
            i,
            1_000 + 10_000 * tick as u64 + k as u64,
        ));
    }
    (rx, packets)
}

fn slimevr_run(
    rx: &mut mimu_calib::live::slimevr::SlimeReceiver,
    packets: &[(Vec<u8>, usize, u64)],
) -> u64 {
    let mut frame = rx.new_frame();
    let mut out = [0u8; 128];
    let mut frames = 0;
    for (bytes, i, now) in packets {
        rx.handle(bytes, addr(*i), *now);
        while rx.poll_transmit(*now, &mut out).is_some() {}
        while rx.next_frame(*now, &mut frame) {
            frames += 1;
        }
    }
    frames
}

fn slimevr(c: &mut Criterion) {
    let (mut rx, packets) = slimevr_setup(1);
    let frames = slimevr_run(&mut rx, &packets);
    assert!(frames >= (PACKETS / BOARDS) as u64 - 10, "{frames} frames");
    let mut g = c.benchmark_group("slimevr");
    g.throughput(Throughput::Elements(PACKETS as u64));
    for (name, imus) in [
        ("handle+frames, rotation packets", 1),
        ("handle+frames, bundles of 2 IMUs", 2),
    ] {
        g.bench_function(name, |b| {
            b.iter_batched(
                || slimevr_setup(imus),
                |(mut rx, packets)| black_box(slimevr_run(&mut rx, &packets)),
                BatchSize::LargeInput,
            );
        });
    }
    g.finish();
}

criterion_group!(benches, receiver, slimevr);
criterion_main!(benches);
