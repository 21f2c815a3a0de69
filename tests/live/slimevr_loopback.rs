//! SlimeVR trackers end to end on loopback: ten simulated trackers (the
//! firmware's handshake, sensor infos, feature flags, bundles, heartbeats
//! and pings) stream a simulated session in a z-up world to the host; one
//! reboots; a spoofer claims a listed MAC from another port and an
//! unlisted tracker asks to join. The frames hold exactly what was sent,
//! and a robust calibration recovers the mountings.

#![allow(clippy::needless_range_loop)] // sensor i of several parallel slices

use std::collections::HashSet;
use std::net::UdpSocket;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use mimu_calib::formats::recording::Recording;
use mimu_calib::live::host::Host;
use mimu_calib::live::sim::{
    SimPerson, SimTracker, TrackerSim, spawn_simulated_tracker, zup_from_yup,
};
use mimu_calib::live::slimevr::{ImuId, Mac, SlimeOptions, packet};
use mimu_calib::sim::{N_SEGMENTS, SEGMENT_NAMES, Session, SessionConfig};
use mimu_calib::{CalibrationOptions, Calibrator, Method, Quat, Vec3};

fn mac(i: usize) -> Mac {
    Mac([
        0x02,
        0x5e,
        0x00,
        0x00,
        0x00,
        u8::try_from(i).expect("small"),
    ])
}

fn bits(q: Quat) -> [u32; 4] {
    [q.x.to_bits(), q.y.to_bits(), q.z.to_bits(), q.w.to_bits()]
}

#[test]
fn ten_slimevr_trackers_over_loopback_are_recorded_as_sent_and_calibrate_to_the_truth() {
    let session = Session::generate(&SessionConfig {
        seed: 5,
        noise_deg: 0.3,
        npose_s: 1.5,
        raise_s: 1.2,
        tpose_s: 1.5,
        movement_s: 2.0,
        ..SessionConfig::default()
    });
    let imus: Vec<ImuId> = (0..N_SEGMENTS)
        .map(|i| ImuId {
            mac: mac(i),
            sensor: 0,
        })
        .collect();
    let mut host =
        Host::bind_slimevr("127.0.0.1:0", &imus, SlimeOptions::default()).expect("a loopback port");
    let server = host.local_addr().expect("bound");
    let stop = Arc::new(AtomicBool::new(false));
    let start_after = Duration::from_millis(500);
    let person = Arc::new(SimPerson::scripted(
        session,
        start_after.as_secs_f64() * 1e6,
    ));
    let session = person.session();
    // tracker 7 power-cycles in the free movement after the poses
    let reboot_s = 4.6;
    let trackers: Vec<_> = (0..N_SEGMENTS)
        .map(|i| {
            let sim = TrackerSim {
                mac: mac(i),
                imus: vec![(0, i)],
                reboot_after_s: (i == 7).then_some(reboot_s),
                zup: true,
                // two trackers run 6-axis, as SlimeVR's default firmware does
                magnetometer: i < 8,
                accelerations: false,
            };
            spawn_simulated_tracker(
                sim,
                Arc::clone(&person),
                server,
                host.epoch(),
                start_after,
                Arc::clone(&stop),
            )
            .expect("a loopback port")
        })
        .collect();
    // a spoofer: tracker 0's MAC from another port, and its rotations, once
    // the real tracker is bound (before that, without a key, nothing tells
    // the two apart: the module docs say so)
    let spoofed = Quat::from_rotation_y(2.0);
    let spoofer = {
        let stop = Arc::clone(&stop);
        std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(300));
            let socket = UdpSocket::bind("127.0.0.1:0").expect("a port");
            let mut buf = [0u8; 256];
            let mut number = 0;
            while !stop.load(Ordering::Relaxed) {
                let n = packet::encode_handshake(&mut buf, mac(0), 5, "evil");
                let _ = socket.send_to(&buf[..n], server);
                number += 1;
                let n = packet::encode_rotation(&mut buf, number, 0, spoofed);
                let _ = socket.send_to(&buf[..n], server);
                std::thread::sleep(Duration::from_millis(10));
            }
        })
    };
    // an unlisted tracker that would like to join
    let stranger = {
        let stop = Arc::clone(&stop);
        std::thread::spawn(move || {
            let socket = UdpSocket::bind("127.0.0.1:0").expect("a port");
            socket
                .set_read_timeout(Some(Duration::from_millis(20)))
                .expect("timeout");
            let mut t = SimTracker::new(mac(99), &[0], 5, false);
            let epoch = Instant::now();
            let (mut buf, mut out) = ([0u8; 2048], [0u8; 2048]);
            while !stop.load(Ordering::Relaxed) {
                let now = epoch.elapsed().as_secs_f64() * 1e6;
                while let Some((to, len)) = t.poll(now, server, &mut out) {
                    let _ = socket.send_to(&out[..len], to);
                }
                if let Ok((n, from)) = socket.recv_from(&mut buf) {
                    let _ = t.receive(&buf[..n], from, now, &mut out);
                }
            }
            t.is_connected()
        })
    };

    let duration = start_after + Duration::from_secs_f64(session.n_frames() as f64 / 100.0 + 0.3);
    let end = host.epoch() + duration;
    let mut frames: Vec<(f64, Vec<Quat>)> = Vec::new();
    let mut presence: Vec<(f64, Vec<bool>)> = Vec::new();
    let mut frame = host.new_frame();
    while Instant::now() < end {
        host.poll_until(Instant::now() + Duration::from_millis(5))
            .expect("socket");
        while host.next_frame(&mut frame) {
            let s = (frame.t_us - start_after.as_secs_f64() * 1e6) / 1e6;
            presence.push((s, frame.present.clone()));
            if frame.is_complete() {
                frames.push((s, frame.glob_from_sensor.clone()));
            }
        }
    }
    stop.store(true, Ordering::SeqCst);
    let sent: Vec<_> = trackers
        .into_iter()
        .map(|t| t.join().expect("tracker thread"))
        .collect();
    spoofer.join().expect("spoofer");
    assert!(
        !stranger.join().expect("stranger"),
        "the unlisted tracker was answered"
    );

    // 100 Hz frames, every value one that its tracker sent (bit for bit),
    // or between two it sent one after the other
    let sent_bits: Vec<HashSet<[u32; 4]>> = sent
        .iter()
        .map(|s| s.iter().map(|(_, q)| bits(*q)).collect())
        .collect();
    let recorded_s = presence.last().expect("frames").0 - presence[0].0;
    let rate = presence.len() as f64 / recorded_s;
    assert!((rate - 100.0).abs() < 2.0, "{rate} frames/s");
    let sent_values: Vec<Vec<Quat>> = sent
        .iter()
        .map(|s| s.iter().map(|(_, q)| *q).collect())
        .collect();
    let mut cursors = [0usize; N_SEGMENTS];
    for (s, values) in &frames {
        for i in 0..N_SEGMENTS {
            // a value sent, or slerped between two sent one after the
            // other (the value at the frame's time, issue 31)
            assert!(
                sent_bits[i].contains(&bits(values[i]))
                    || crate::common::on_arc_between(
                        &sent_values[i],
                        values[i],
                        &mut cursors[i],
                        1e-5
                    ),
                "sensor {i} at {s:.3} s holds a value its tracker never sent"
            );
            assert!(
                values[i].angle_between(spoofed) > 1e-3,
                "the spoofer's value at {s}"
            );
        }
    }
    let c = host.receiver().counters();
    assert!(c.unknown_mac > 0 && c.unknown_source > 0, "{c:?}");
    let st0 = host.status(0).expect("tracker 0");
    assert!(st0.counters.source_refused > 0, "{st0:?}");
    // the trackers say which IMUs fuse a magnetometer, and the host says so
    for i in 0..N_SEGMENTS {
        assert_eq!(host.heading_shared(i), Some(i < 8), "tracker {i}");
    }
    // the rebooted tracker is back within 1.5 s
    let st7 = host.status(7).expect("tracker 7");
    assert_eq!(st7.counters.reboots, 1, "{st7:?}");
    let absent_after_reboot = presence
        .iter()
        .filter(|(s, p)| *s >= reboot_s && !p[7])
        .count();
    assert!(
        absent_after_reboot <= 150,
        "{absent_after_reboot} frames without tracker 7"
    );
    // every sensor in (almost) every frame of the poses
    let p = &session.phases;
    let poses_end = p.tpose.end as f64 / 100.0;
    let incomplete = presence
        .iter()
        .filter(|(s, pr)| (0.1..poses_end).contains(s) && pr.iter().any(|x| !x))
        .count();
    assert!(
        incomplete <= 5,
        "{incomplete} incomplete frames in the poses"
    );

    // the recording calibrates, in the trackers' z-up world, to the truth
    let recording = Recording {
        sensors: SEGMENT_NAMES.iter().map(|n| (*n).to_string()).collect(),
        ..crate::common::live_recording(session, frames)
    };
    let mut cal = Calibrator::new(Vec3::Z, CalibrationOptions::default());
    for (i, name) in SEGMENT_NAMES.iter().enumerate() {
        cal.add_sensor(name, Session::role(i)).expect("distinct");
    }
    recording.replay_into(&mut cal).expect("valid frames");
    let live = cal.finish(Method::Robust).expect("calibrates");
    let t = &session.truth;
    let mut worst = 0.0f32;
    for (i, s) in live.sensors().iter().enumerate() {
        let e = s
            .seg_from_sensor
            .angle_between(t.seg_from_sensor[i])
            .to_degrees();
        worst = worst.max(e);
        assert!(e < 3.0, "{}: mounting off by {e} degrees", s.name);
    }
    let heading = live
        .glob_from_body_n()
        .angle_between(zup_from_yup() * t.glob_from_body_n)
        .to_degrees();
    assert!(heading < 3.0, "heading off by {heading} degrees");
    eprintln!(
        "{rate:.1} frames/s; worst mounting {worst:.2} deg, heading {heading:.2} deg; \
         tracker 7 absent {absent_after_reboot} frames after its reboot; \
         {} of tracker 0's handshakes from the spoofer refused",
        st0.counters.source_refused
    );
}
