//! The live system end to end on loopback: ten simulated boards, each with
//! its own clock offset, drift, jitter and packet losses, streaming a
//! simulated session over UDP to the host, which synchronises their clocks,
//! assembles frames, and calibrates from them.

#![allow(clippy::needless_range_loop)] // sensor i of several parallel slices

use crate::common;

use std::sync::Arc;
use std::time::{Duration, Instant};

use mimu_calib::Quat;
use mimu_calib::formats::recording::Recording;
use mimu_calib::live::host::Host;
use mimu_calib::live::receiver::{BoardState, ReceiverOptions};
use mimu_calib::live::sim::{BoardSim, SimPerson, spawn_simulated_board};
use mimu_calib::sim::{N_SEGMENTS, Session, SessionConfig};
use std::sync::atomic::AtomicBool;

/// Ten simulated boards worn by `person`, from `start_after`, each with
/// its own clock offset and drift, jitter, and every 41st sample of every
/// third board lost; sending raw samples (`raw`: with a magnetometer or
/// without) with a gyroscope bias of 0.5 deg/s, or orientations.
fn spawn_boards(
    host: &Host,
    person: &Arc<SimPerson>,
    start_after: Duration,
    stop: &Arc<AtomicBool>,
    raw: Option<bool>,
) -> Vec<std::thread::JoinHandle<u64>> {
    (0..N_SEGMENTS)
        .map(|i| {
            let sim = BoardSim {
                offset_s: 1000.0 * (i as f64 + 1.0),
                drift_ppm: if i % 2 == 0 { 30.0 } else { -20.0 },
                jitter_ms: 0.5,
                lose_every: if i % 3 == 0 { 41 } else { 0 },
                key: None,
                raw,
                gyr_bias_deg_s: 0.5,
            };
            spawn_simulated_board(
                u16::try_from(i).expect("ten"),
                Arc::clone(person),
                sim,
                host.local_addr().expect("bound"),
                host.epoch(),
                start_after,
                Arc::clone(stop),
            )
            .expect("a loopback port")
        })
        .collect()
}

#[test]
fn ten_boards_over_loopback_calibrate_to_the_simulators_truth() {
    let session = Session::generate(&SessionConfig {
        seed: 3,
        noise_deg: 0.3,
        npose_s: 1.5,
        raise_s: 1.2,
        tpose_s: 1.5,
        movement_s: 0.5,
        ..SessionConfig::default()
    });
    let ids: Vec<u16> = (0..N_SEGMENTS as u16).collect();
    let mut host =
        Host::bind("127.0.0.1:0", &ids, ReceiverOptions::default()).expect("a loopback port");
    let stop = Arc::new(AtomicBool::new(false));
    let start_after = Duration::from_millis(500); // time for the clocks to sync first
    let person = Arc::new(SimPerson::scripted(
        session,
        start_after.as_secs_f64() * 1e6,
    ));
    let session = person.session();
    let boards = spawn_boards(&host, &person, start_after, &stop, None);

    let duration = start_after + Duration::from_secs_f64(session.n_frames() as f64 / 100.0 + 0.3);
    let end = host.epoch() + duration;
    let mut frames: Vec<(f64, Vec<Quat>)> = Vec::new();
    let mut frame = host.new_frame();
    while Instant::now() < end {
        host.poll_until(Instant::now() + Duration::from_millis(5))
            .expect("socket");
        while host.next_frame(&mut frame) {
            // the session's own time of this host time
            let s = (frame.t_us - start_after.as_secs_f64() * 1e6) / 1e6;
            if frame.is_complete() {
                frames.push((s, frame.glob_from_sensor.clone()));
            }
        }
    }
    let simulated_losses: u64 = boards
        .into_iter()
        .map(|b| b.join().expect("board thread"))
        .sum();
    let seen_losses: u64 = (0..N_SEGMENTS)
        .map(|i| host.status(i).expect("board").counters.lost)
        .sum();
    // a gap counts as lost once REORDER_WINDOW (128) newer samples have
    // come: the last 1.28 s of each losing board's gaps are not counted yet
    let uncounted = 4 * 128u64.div_ceil(41);
    assert!(
        seen_losses <= simulated_losses && seen_losses + uncounted >= simulated_losses,
        "{seen_losses} losses seen, {simulated_losses} simulated"
    );
    assert!(simulated_losses > 0);
    let c = host.receiver().counters();
    assert_eq!(
        (c.corrupted, c.malformed, c.foreign, c.unknown_board),
        (0, 0, 0, 0)
    );
    for i in 0..N_SEGMENTS {
        let st = host.status(i).expect("board");
        assert!(
            // a loaded machine's last round trips can take milliseconds
            st.clock_bound_us < 20_000.0 && st.counters.duplicates == 0,
            "board {i}: {st:?}"
        );
        assert!(
            matches!(st.state, BoardState::Stale | BoardState::Live),
            "board {i}: {st:?}"
        );
    }

    let recording = common::live_recording(session, frames);
    let calibrate = |r: &Recording| common::calibrate_recording(session, r);
    let live = calibrate(&recording);
    assert!(
        live.report().sensors.iter().all(|s| s.npose.used > 50),
        "{}",
        live.report()
    );

    // Against the truth: 0.3 degree of noise per sample averaged over 100 or
    // more samples, the BNO055's 2^-14 steps (0.007 degree) and sub-
    // millisecond clock errors during still poses leave a few hundredths of
    // a degree; 0.5 degree leaves room for a slow thread.
    common::assert_near_truth(session, &live, 0.5);

    // The recording, written and read back, calibrates to the same.
    let (mut samples, mut phases) = (Vec::new(), Vec::new());
    recording.write_samples(&mut samples).expect("in memory");
    recording.write_phases(&mut phases).expect("in memory");
    let mut back = Recording::read_samples(samples.as_slice()).expect("valid");
    back.read_phases(phases.as_slice()).expect("valid");
    let offline = calibrate(&back);
    assert_eq!(offline.sensors(), live.sensors());
    assert_eq!(offline.glob_from_body_n(), live.glob_from_body_n());
}

/// A socket that cannot be bound is the live system's own error, naming
/// what was done, with the `io::Error` kept as its source.
#[test]
fn a_port_in_use_is_a_live_io_error_with_its_source() {
    use mimu_calib::live::LiveError;
    use mimu_calib::live::host::Host;
    use mimu_calib::live::receiver::ReceiverOptions;
    let taken = std::net::UdpSocket::bind("127.0.0.1:0").expect("a free port");
    let addr = taken.local_addr().expect("bound").to_string();
    let e = Host::bind(&addr, &[0], ReceiverOptions::default())
        .err()
        .expect("the port is taken");
    let LiveError::Io { kind, reason, .. } = &e else {
        unreachable!("{e:?}")
    };
    assert_eq!(*kind, std::io::ErrorKind::AddrInUse);
    assert!(reason.starts_with(&format!("bind {addr}: ")), "{reason}");
    let source = core::error::Error::source(&e).expect("the io::Error");
    assert!(source.downcast_ref::<std::io::Error>().is_some());
    // and through the umbrella, the same text and source
    let umbrella = mimu_calib::Error::from(e.clone());
    assert_eq!(umbrella.to_string(), e.to_string());
    assert!(core::error::Error::source(&umbrella).is_some());
}

/// Ten raw 9-axis boards (wire kind 5, the BNO055's registers, a gyroscope
/// bias of 0.5 deg/s each) over loopback, fused on the host: each board's
/// value, against the person's true orientation, is one constant turn
/// (VQF's east-north-up from the simulator's y-up world) through the walk.
#[test]
fn raw_boards_over_loopback_are_fused_on_the_host_into_their_true_orientations() {
    use mimu_calib::Vec3;
    let session = Session::generate(&SessionConfig {
        seed: 5,
        noise_deg: 0.0,
        npose_s: 1.5,
        raise_s: 1.2,
        tpose_s: 1.5,
        movement_s: 4.0,
        ..SessionConfig::default()
    });
    let up = session.config.up_glob.normalize();
    let ids: Vec<u16> = (0..N_SEGMENTS as u16).collect();
    let mut host =
        Host::bind("127.0.0.1:0", &ids, ReceiverOptions::default()).expect("a loopback port");
    let stop = Arc::new(AtomicBool::new(false));
    let start_after = Duration::from_millis(500);
    let person = Arc::new(SimPerson::scripted(
        session.clone(),
        start_after.as_secs_f64() * 1e6,
    ));
    let boards = spawn_boards(&host, &person, start_after, &stop, Some(true));
    let duration = start_after + Duration::from_secs_f64(session.n_frames() as f64 / 100.0 + 0.3);
    let end = host.epoch() + duration;
    // per board: (host s, fused * true^-1), and whether rates came along
    let mut turns: Vec<Vec<(f64, Quat)>> = vec![Vec::new(); N_SEGMENTS];
    let mut with_rates = 0usize;
    let mut frame = host.new_frame();
    while Instant::now() < end {
        host.poll_until(Instant::now() + Duration::from_millis(5))
            .expect("socket");
        while host.next_frame(&mut frame) {
            for i in 0..N_SEGMENTS {
                if frame.present[i] {
                    let truth = person.true_orientation(i, frame.t_us);
                    turns[i].push((frame.t_s(), frame.glob_from_sensor[i] * truth.inverse()));
                    with_rates += usize::from(frame.gyr_sensor[i].is_some());
                }
            }
        }
    }
    for b in boards {
        b.join().expect("board thread");
    }
    let total: usize = turns.iter().map(Vec::len).sum();
    assert!(
        with_rates * 100 >= total * 99,
        "{with_rates} of {total} with rates"
    );
    let settled_s = start_after.as_secs_f64() + 3.0;
    let mut references = Vec::new();
    for i in 0..N_SEGMENTS {
        let st = host.status(i).expect("board");
        assert_eq!(host.receiver().heading_shared(i), Some(true));
        assert_eq!(
            (
                st.counters.invalid,
                st.counters.mixed_kinds,
                st.counters.fusion_restarts
            ),
            (0, 0, 0),
            "board {i}: {st:?}"
        );
        let late: Vec<Quat> = turns[i]
            .iter()
            .filter(|(t, _)| *t >= settled_s)
            .map(|(_, q)| *q)
            .collect();
        assert!(late.len() > 300, "board {i}: {} values", late.len());
        let reference = late[late.len() / 2];
        // VQF's up is the simulator's
        let up_vqf = reference * up;
        assert!(
            up_vqf.angle_between(Vec3::Z).to_degrees() < 2.0,
            "board {i}: up {up_vqf}"
        );
        let rms = (late
            .iter()
            .map(|q| f64::from(q.angle_between(reference)).powi(2))
            .sum::<f64>()
            / late.len() as f64)
            .sqrt()
            .to_degrees();
        println!("board {i}: fused within {rms:.2} deg RMS of one turn from the truth");
        assert!(rms < 1.5, "board {i}: {rms:.2} deg RMS");
        references.push(reference);
    }
    // and the turn is one for all: the magnetic heading is shared
    for (i, r) in references.iter().enumerate() {
        let apart = r.angle_between(references[0]).to_degrees();
        assert!(
            apart < 2.0,
            "board {i}: {apart:.2} deg from board 0's world"
        );
    }
}
