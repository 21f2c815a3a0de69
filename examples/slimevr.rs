//! Simulated SlimeVR trackers on loopback, speaking the protocol as the
//! firmware does (handshake, sensor infos, feature flags, bundles at 100
//! Hz, heartbeats and pings).
//!
//! ```text
//! # 100 trackers at 100 Hz into a host in this process, for 5 s: what arrives
//! cargo run --release --example slimevr
//! cargo run --release --example slimevr -- --count 100 --seconds 10
//!
//! # ten trackers for `mimu live`, playing a simulated session (N-pose,
//! # raise, T-pose, walking) once: the trackers file,
//! cargo run --release --example slimevr -- --write-trackers trackers.csv
//! # the host, in another terminal,
//! mimu live --protocol slimevr --trackers trackers.csv --record rec.csv
//! # then the trackers (they print the session's windows for mimu calibrate)
//! cargo run --release --example slimevr -- --to 127.0.0.1:6969
//! ```

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use mimu_calib::live::host::Host;
use mimu_calib::live::receiver::BoardState;
use std::net::UdpSocket;

use mimu_calib::live::sim::{
    SimPerson, SimTracker, TrackerSim, spawn_simulated_tracker, zup_from_yup,
};
use mimu_calib::live::slimevr::{ImuId, Mac, SlimeOptions};
use mimu_calib::sim::{N_SEGMENTS, SEGMENT_NAMES, Session, SessionConfig};

fn mac(i: usize) -> Mac {
    let [a, b] = u16::try_from(i).unwrap_or(u16::MAX).to_be_bytes();
    Mac([0x02, 0x5e, 0x00, 0x00, a, b])
}

fn arg(name: &str) -> Option<String> {
    let args: Vec<String> = std::env::args().collect();
    args.iter()
        .position(|a| a == name)
        .and_then(|k| args.get(k + 1).cloned())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let count: usize = arg("--count").map_or(Ok(100), |s| s.parse())?;
    let seconds: f64 = arg("--seconds").map_or(Ok(5.0), |s| s.parse())?;
    if let Some(path) = arg("--write-trackers") {
        let mut text = String::from("mac,sensor_id,segment\n");
        for (i, segment) in SEGMENT_NAMES.iter().enumerate() {
            text += &format!("{},0,{segment}\n", mac(i));
        }
        std::fs::write(&path, text)?;
        println!("wrote {path}");
        return Ok(());
    }
    if let Some(to) = arg("--to") {
        return serve(&to);
    }
    let imus: Vec<ImuId> = (0..count)
        .map(|i| ImuId {
            mac: mac(i),
            sensor: 0,
        })
        .collect();
    let mut host = Host::bind_slimevr("127.0.0.1:0", &imus, SlimeOptions::default())?;
    let server = host.local_addr()?;
    let stop = Arc::new(AtomicBool::new(false));
    // One thread plays every tracker (its own socket and port each): 100
    // threads waking 100 times a second would measure the scheduler of a
    // small machine, not the receiver.
    let session = Session::generate(&SessionConfig {
        noise_deg: 0.3,
        movement_s: 30.0,
        ..SessionConfig::default()
    });
    let sender = {
        let stop = Arc::clone(&stop);
        let epoch = host.epoch();
        std::thread::spawn(move || -> std::io::Result<u64> {
            let mut trackers = Vec::with_capacity(count);
            for i in 0..count {
                let socket = UdpSocket::bind("127.0.0.1:0")?;
                socket.set_nonblocking(true)?;
                trackers.push((SimTracker::new(mac(i), &[0], 5, true), socket));
            }
            let (mut buf, mut out) = ([0u8; 2048], [0u8; 2048]);
            let movement = session.phases.movement.clone();
            let mut sent = 0u64;
            for k in 0u64.. {
                if stop.load(Ordering::Relaxed) {
                    break;
                }
                let due = epoch + Duration::from_millis(10 * k);
                if let Some(wait) = due.checked_duration_since(Instant::now()) {
                    std::thread::sleep(wait);
                }
                let now_us = epoch.elapsed().as_secs_f64() * 1e6;
                let frame = movement.start + (k as usize) % movement.len();
                for (i, (t, socket)) in trackers.iter_mut().enumerate() {
                    while let Ok((n, from)) = socket.recv_from(&mut buf) {
                        if let Some(len) = t.receive(&buf[..n], from, now_us, &mut out) {
                            let _ = socket.send_to(&out[..len], from);
                        }
                    }
                    while let Some((to, len)) = t.poll(now_us, server, &mut out) {
                        let _ = socket.send_to(&out[..len], to);
                    }
                    let q = zup_from_yup() * session.frame(frame)[i % N_SEGMENTS];
                    sent += t
                        .rotations(&[(0, mimu_calib::rotation::canonical(q))], |d| {
                            let _ = socket.send_to(d, server);
                        })
                        .len() as u64;
                }
            }
            Ok(sent)
        })
    };
    // the first second is the handshakes and the feature flags; then measure
    let warm = Instant::now() + Duration::from_secs(1);
    let mut frame = host.new_frame();
    while Instant::now() < warm {
        host.poll_until(Instant::now() + Duration::from_millis(5))?;
        while host.next_frame(&mut frame) {}
    }
    let before: Vec<u64> = (0..count)
        .map(|i| host.status(i).map_or(0, |s| s.counters.received))
        .collect();
    let (mut frames, mut present) = (0u64, 0u64);
    let start = Instant::now();
    while start.elapsed().as_secs_f64() < seconds {
        host.poll_until(Instant::now() + Duration::from_millis(5))?;
        while host.next_frame(&mut frame) {
            frames += 1;
            present += frame.n_present() as u64;
        }
    }
    let elapsed = start.elapsed().as_secs_f64();
    let mut rates: Vec<f64> = (0..count)
        .map(|i| {
            let got = host.status(i).map_or(0, |s| s.counters.received) - before[i];
            got as f64 / elapsed
        })
        .collect();
    rates.sort_by(f64::total_cmp);
    let live = (0..count)
        .filter(|&i| host.status(i).is_ok_and(|s| s.state == BoardState::Live))
        .count();
    stop.store(true, Ordering::SeqCst);
    let _ = sender.join();
    let c = host.receiver().counters();
    println!(
        "{count} trackers for {elapsed:.1} s: {:.1} frames/s, {:.1}% of IMUs present per frame, \
         rotations/s per IMU min {:.1} median {:.1} max {:.1}; {live} live at the end; \
         {} packets, {} malformed, {} from unknown sources",
        frames as f64 / elapsed,
        100.0 * present as f64 / (frames.max(1) as f64 * count as f64),
        rates[0],
        rates[count / 2],
        rates[count - 1],
        c.packets,
        c.malformed,
        c.unknown_source
    );
    Ok(())
}

/// Ten trackers worn by a simulated person who plays one session, sent to
/// `to`.
fn serve(to: &str) -> Result<(), Box<dyn std::error::Error>> {
    let server: std::net::SocketAddr = to.parse()?;
    let session = Session::generate(&SessionConfig {
        noise_deg: 0.3,
        movement_s: 10.0,
        ..SessionConfig::default()
    });
    let p = &session.phases;
    // the session starts 2 s after the trackers do: time to connect
    let lead = 2.0;
    let window = |name: &str, r: &std::ops::Range<usize>| {
        format!(
            "--{name} {:.2}:{:.2}",
            r.start as f64 / 100.0 + 0.1,
            r.end as f64 / 100.0 - 0.1
        )
    };
    println!(
        "the session's windows, seconds after its start (its first rotation: add the recording's first time): {} {} {}",
        window("npose", &p.npose),
        window("raise", &p.raise),
        window("tpose", &p.tpose)
    );
    let epoch = Instant::now();
    let person = Arc::new(SimPerson::scripted(session, lead * 1e6));
    let stop = Arc::new(AtomicBool::new(false));
    let trackers: Vec<_> = (0..N_SEGMENTS)
        .map(|i| {
            let sim = TrackerSim {
                mac: mac(i),
                imus: vec![(0, i)],
                reboot_after_s: None,
                zup: true,
                magnetometer: true,
                accelerations: false,
            };
            spawn_simulated_tracker(
                sim,
                Arc::clone(&person),
                server,
                epoch,
                Duration::from_secs_f64(lead),
                Arc::clone(&stop),
            )
        })
        .collect::<Result<_, _>>()?;
    for t in trackers {
        let sent = t.join().map_err(|_| "a tracker thread panicked")?;
        println!("a tracker sent {} rotations", sent.len());
    }
    Ok(())
}
