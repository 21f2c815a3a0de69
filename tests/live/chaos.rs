//! The live system end to end on loopback through a chaos proxy: every
//! board's packets pass a UDP proxy that loses, duplicates, reorders and
//! corrupts them, and injects packets that pose as another board. The host
//! still calibrates to the simulator's truth, refuses every corrupted and
//! spoofed packet (counted exactly), and never counts a reordered or
//! duplicated sample as lost.

#![allow(clippy::needless_range_loop)] // sensor i of several parallel slices

use crate::common;

use std::net::{SocketAddr, UdpSocket};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use mimu_calib::Quat;
use mimu_calib::live::host::Host;
use mimu_calib::live::receiver::ReceiverOptions;
use mimu_calib::live::sim::{BoardSim, SimPerson, spawn_simulated_board};
use mimu_calib::live::wire::{Body, MAX_PACKET, Packet, Payload};
use mimu_calib::sim::{N_SEGMENTS, Session, SessionConfig};

/// What the proxies did, to compare with what the host counted.
#[derive(Default)]
struct Injected {
    corrupted: AtomicU64,
    duplicated: AtomicU64,
    lost: AtomicU64,
    spoofed: AtomicU64,
}

/// A proxy for one board: board -> `listen` -> host, and back. Board
/// packets: every 50th lost, every 40th duplicated, every 30th held back
/// behind the next, every 60th with one bit flipped; proxy 0 also sends a
/// forged sample as board 1 every 25th packet.
fn proxy(
    index: usize,
    listen: UdpSocket,
    host: SocketAddr,
    injected: Arc<Injected>,
    stop: Arc<AtomicBool>,
) -> std::thread::JoinHandle<()> {
    std::thread::spawn(move || {
        let _ = listen.set_read_timeout(Some(Duration::from_millis(2)));
        let mut board: Option<SocketAddr> = None;
        let mut held: Option<Vec<u8>> = None;
        let mut buf = [0u8; 256];
        let mut k = 0u64;
        while !stop.load(Ordering::Relaxed) {
            let Ok((n, from)) = listen.recv_from(&mut buf) else {
                continue;
            };
            let bytes = buf[..n].to_vec();
            if from == host {
                if let Some(b) = board {
                    let _ = listen.send_to(&bytes, b);
                }
                continue;
            }
            board = Some(from);
            // only samples are damaged: the clock's exchanges pass clean
            let is_sample = bytes.get(3) == Some(&1);
            if !is_sample {
                let _ = listen.send_to(&bytes, host);
                continue;
            }
            k += 1;
            if index == 0 && k.is_multiple_of(25) {
                let forged = Packet {
                    board: 1,
                    boot: 0x5eed_0001,
                    seq: u32::try_from(k).unwrap_or(0),
                    body: Body::Sample {
                        device_time_us: 0,
                        payload: Payload::F32([0.0, 1.0, 0.0, 0.0]),
                    },
                };
                let mut out = [0u8; MAX_PACKET];
                if let Ok(len) = forged.encode(&mut out, None) {
                    let _ = listen.send_to(&out[..len], host);
                    injected.spoofed.fetch_add(1, Ordering::Relaxed);
                }
            }
            if k.is_multiple_of(50) {
                injected.lost.fetch_add(1, Ordering::Relaxed);
                continue;
            }
            let mut out = bytes;
            if k.is_multiple_of(60) {
                let bit = (k as usize * 7) % (out.len() * 8);
                out[bit / 8] ^= 1 << (bit % 8);
                injected.corrupted.fetch_add(1, Ordering::Relaxed);
            }
            if k.is_multiple_of(30) && held.is_none() {
                held = Some(out);
                continue;
            }
            let _ = listen.send_to(&out, host);
            if k.is_multiple_of(40) {
                let _ = listen.send_to(&out, host);
                injected.duplicated.fetch_add(1, Ordering::Relaxed);
            }
            if let Some(h) = held.take() {
                let _ = listen.send_to(&h, host);
            }
        }
    })
}

#[test]
fn through_a_lossy_reordering_corrupting_spoofing_proxy_the_host_calibrates_to_the_truth() {
    let session = Session::generate(&SessionConfig {
        seed: 5,
        noise_deg: 0.3,
        npose_s: 1.5,
        raise_s: 1.2,
        tpose_s: 1.5,
        movement_s: 1.5,
        ..SessionConfig::default()
    });
    let ids: Vec<u16> = (0..N_SEGMENTS as u16).collect();
    let mut host =
        Host::bind("127.0.0.1:0", &ids, ReceiverOptions::default()).expect("a loopback port");
    let host_addr = host.local_addr().expect("bound");
    let stop = Arc::new(AtomicBool::new(false));
    let injected = Arc::new(Injected::default());
    let start_after = Duration::from_millis(500);
    let person = Arc::new(SimPerson::scripted(
        session,
        start_after.as_secs_f64() * 1e6,
    ));
    let mut proxies = Vec::new();
    let boards: Vec<_> = (0..N_SEGMENTS)
        .map(|i| {
            let listen = UdpSocket::bind("127.0.0.1:0").expect("a loopback port");
            let via = listen.local_addr().expect("bound");
            proxies.push(proxy(
                i,
                listen,
                host_addr,
                Arc::clone(&injected),
                Arc::clone(&stop),
            ));
            let sim = BoardSim {
                offset_s: 500.0 * (i as f64 + 1.0),
                drift_ppm: if i % 2 == 0 { 25.0 } else { -15.0 },
                jitter_ms: 0.3,
                lose_every: 0,
                key: None,
                ..BoardSim::default()
            };
            spawn_simulated_board(
                u16::try_from(i).expect("ten"),
                Arc::clone(&person),
                sim,
                via,
                host.epoch(),
                start_after,
                Arc::clone(&stop),
            )
            .expect("a loopback port")
        })
        .collect();
    let session = person.session();
    let end = host.epoch()
        + start_after
        + Duration::from_secs_f64(session.n_frames() as f64 / 100.0 + 0.3);
    let mut frames: Vec<(f64, Vec<Quat>)> = Vec::new();
    let mut frame = host.new_frame();
    while Instant::now() < end {
        host.poll_until(Instant::now() + Duration::from_millis(5))
            .expect("socket");
        while host.next_frame(&mut frame) {
            if frame.is_complete() {
                frames.push((
                    (frame.t_us - start_after.as_secs_f64() * 1e6) / 1e6,
                    frame.glob_from_sensor.clone(),
                ));
            }
        }
    }
    for b in boards {
        b.join().expect("board thread");
    }
    // the last packets through the proxies
    host.poll_until(Instant::now() + Duration::from_millis(100))
        .expect("socket");
    stop.store(true, Ordering::Relaxed);
    for p in proxies {
        p.join().expect("proxy thread");
    }

    let c = host.receiver().counters();
    let flips = injected.corrupted.load(Ordering::Relaxed);
    assert!(flips > 10);
    assert_eq!(c.corrupted + c.foreign, flips, "{c:?}");
    let st = |i: usize| host.status(i).expect("board").counters;
    let spoofed = injected.spoofed.load(Ordering::Relaxed);
    assert!(spoofed > 10);
    assert_eq!(st(1).source_refused, spoofed);
    let duplicates: u64 = (0..N_SEGMENTS).map(|i| st(i).duplicates).sum();
    assert_eq!(duplicates, injected.duplicated.load(Ordering::Relaxed));
    // lost: the proxies' losses and corruptions, less those in the last
    // REORDER_WINDOW (128) samples of each board, not yet counted
    let lost: u64 = (0..N_SEGMENTS).map(|i| st(i).lost).sum();
    let never_arrived = injected.lost.load(Ordering::Relaxed) + flips;
    assert!(
        lost <= never_arrived,
        "{lost} lost, {never_arrived} never arrived"
    );
    assert!(
        lost + 10 * (128 / 30 + 1) >= never_arrived,
        "{lost} lost, {never_arrived} never arrived"
    );
    let reordered: u64 = (0..N_SEGMENTS).map(|i| st(i).reordered).sum();
    assert!(reordered > 50, "{reordered}");

    // calibrated from the frames, against the truth
    let live = common::calibrate_recording(session, &common::live_recording(session, frames));
    common::assert_near_truth(session, &live, 0.5);
}
