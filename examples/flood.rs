//! Floods a UDP host on loopback and measures what it handles: packets per
//! second through `Host::poll_until` (receive, decode, check, admit,
//! assemble), and the process's resident memory before and after, for
//! valid samples of ten boards, for unknown board ids, and for garbage.
//!
//! ```text
//! cargo run --release --example flood        # 3 s each
//! cargo run --release --example flood -- 10  # 10 s each
//! ```

use std::net::UdpSocket;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use mimu_calib::Quat;
use mimu_calib::live::host::Host;
use mimu_calib::live::receiver::ReceiverOptions;
use mimu_calib::live::sim::SimBoard;
use mimu_calib::live::wire::MAX_PACKET;

/// Resident memory, KiB (Linux; 0 elsewhere).
fn rss_kib() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmRSS:"))
                .and_then(|l| l.split_whitespace().nth(1).and_then(|v| v.parse().ok()))
        })
        .unwrap_or(0)
}

fn flood(kind: &str, seconds: f64) -> Result<(), Box<dyn std::error::Error>> {
    let ids: Vec<u16> = (0..10).collect();
    let mut host = Host::bind("127.0.0.1:0", &ids, ReceiverOptions::default())?;
    let to = host.local_addr()?;
    let stop = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&stop);
    let epoch = host.epoch();
    let kind_owned = kind.to_string();
    // One sender, as fast as loopback takes it (the other core is the host's).
    let senders: Vec<_> = (0..1u16)
        .map(|_| {
            let flag = Arc::clone(&flag);
            let kind = kind_owned.clone();
            std::thread::spawn(move || {
                let socket = UdpSocket::bind("127.0.0.1:0").expect("a loopback port");
                let _ = socket.set_nonblocking(true);
                let mut inbox = [0u8; MAX_PACKET];
                let mut answer = [0u8; MAX_PACKET];
                let mut boards: Vec<SimBoard> = (0..10u16)
                    .map(|i| SimBoard::new(i, 1 + u32::from(i), 1e9, 0.0))
                    .collect();
                let mut buf = [0u8; MAX_PACKET];
                let mut k: u64 = 0;
                while !flag.load(Ordering::Relaxed) {
                    let t = epoch.elapsed().as_secs_f64() * 1e6;
                    let n = match kind.as_str() {
                        "valid" => {
                            let i = usize::try_from(k % 10).unwrap_or(0);
                            boards[i].sample(t, Quat::IDENTITY, &mut buf)
                        }
                        "unknown ids" => {
                            let id = 10 + u16::try_from(k % 60_000).unwrap_or(0);
                            SimBoard::new(id, 1, 0.0, 0.0).sample(t, Quat::IDENTITY, &mut buf)
                        }
                        _ => {
                            buf[..37].fill(u8::try_from(k % 251).unwrap_or(0));
                            37
                        }
                    };
                    let _ = socket.send_to(&buf[..n], to);
                    k += 1;
                    // the boards answer the host's clock requests
                    if k.is_multiple_of(64) {
                        while let Ok((m, from)) = socket.recv_from(&mut inbox) {
                            let t = epoch.elapsed().as_secs_f64() * 1e6;
                            for b in &boards {
                                if let Some(len) = b.answer(&inbox[..m], t, t, &mut answer) {
                                    let _ = socket.send_to(&answer[..len], from);
                                }
                            }
                        }
                    }
                }
            })
        })
        .collect();
    let before = rss_kib();
    let start = Instant::now();
    let handled_before = host.receiver().counters().packets;
    let mut frame = host.new_frame();
    let mut frames = 0u64;
    while start.elapsed().as_secs_f64() < seconds {
        host.poll_until(Instant::now() + Duration::from_millis(10))?;
        while host.next_frame(&mut frame) {
            frames += 1;
        }
    }
    let handled = host.receiver().counters().packets - handled_before;
    let after = rss_kib();
    stop.store(true, Ordering::Relaxed);
    for s in senders {
        let _ = s.join();
    }
    let c = host.receiver().counters();
    println!(
        "{kind:>12}: {:8.0} packets/s handled, {frames} frames, memory {before} -> {after} KiB; refused: {} unknown board, {} foreign, {} corrupted",
        handled as f64 / start.elapsed().as_secs_f64(),
        c.unknown_board,
        c.foreign,
        c.corrupted
    );
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // seconds per flood: the first argument, default 3
    let seconds: f64 = std::env::args().nth(1).map_or(Ok(3.0), |s| s.parse())?;
    for kind in ["valid", "unknown ids", "garbage"] {
        flood(kind, seconds)?;
    }
    Ok(())
}
