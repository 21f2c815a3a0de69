//! The heading through the joints over SlimeVR trackers (issue 19): ten
//! simulated trackers and the receiver in virtual time, sans-IO (each
//! tracker on a phase of its own within the 10 ms frame, arrivals jittered
//! by up to 1 ms, bundles of rotation and acceleration as the firmware
//! sends them), the receiver's frames corrected live as `mimu live
//! --heading joints` does.

use mimu_calib::heading::{CalibratedAt, HeadingCorrector, HeadingOptions, Rating};
use mimu_calib::live::sim::{SimPerson, SimTracker};
use mimu_calib::live::slimevr::{ImuId, Mac, SlimeOptions, SlimeReceiver, packet};
use mimu_calib::sim::{N_SEGMENTS, SEGMENT_NAMES, Session, SessionConfig};
use mimu_calib::skeleton::Skeleton;
use mimu_calib::{CalibrationOptions, Method, Quat, Vec3};
use std::net::SocketAddr;

fn mac(i: usize) -> Mac {
    Mac([0x02, 0x5e, 0, 0, 1, u8::try_from(i).expect("ten")])
}

fn xorshift(s: &mut u64) -> u64 {
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    *s
}

/// A walk of three minutes with turns in a z-up world (SlimeVR's), played
/// by ten trackers whose headings drift as `drift` says (`(deg/s, deg)`
/// per sensor, none if empty); the worst difference, per sensor, between
/// the live estimate and the true relative drift from minute 1 of the
/// walk on, and the ratings at the end.
fn worst_live_error(seed: u64, drift: &[(f32, f32)], in_step: bool) -> Errors {
    let session = Session::generate(&SessionConfig {
        seed,
        up_glob: Vec3::Z,
        movement_s: 180.0,
        walk_turn_deg: 60.0,
        knee_adduction_deg: 4.0,
        hip_adduction_deg: 6.0,
        hip_rotation_deg: 8.0,
        ..SessionConfig::default()
    });
    let start_s = session.phases.movement.start as f64 / f64::from(session.config.rate_hz);
    let person = SimPerson::scripted(session.clone(), 0.0).drifting(drift);
    // the calibration from the readings the trackers send at the N-pose
    // and T-pose (the offsets and drift then in the mountings)
    let mut played = session.clone();
    for k in 0..session.phases.movement.start {
        for i in 0..N_SEGMENTS {
            played.readings[k * N_SEGMENTS + i] = person.orientation(i, k as f64 * 1e4);
        }
    }
    // 6-axis trackers' headings differ at the N-pose: the Static method,
    // with the pelvis sensor's forward axis, which takes the body's
    // heading from the reference alone
    let method = if drift.is_empty() {
        Method::Robust
    } else {
        Method::Static {
            forward_in_reference: session.truth.seg_from_sensor[0].conjugate() * Vec3::X,
        }
    };
    let calibration = played
        .calibrator(CalibrationOptions::default())
        .expect("a session")
        .finish(method)
        .expect("calibrates");
    let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
    let rig = Skeleton::paper_ten_link()
        .bind(&calibration, &pairs)
        .expect("the ten-link sensors");
    let calibrated_s = 0.5 * (session.phases.npose.start + session.phases.npose.end) as f64 * 0.01;
    let mut corrector = HeadingCorrector::new(
        &calibration,
        &rig,
        HeadingOptions {
            calibrated_at: CalibratedAt::Time(calibrated_s),
            ..HeadingOptions::default()
        },
    )
    .expect("valid");

    let ids: Vec<ImuId> = (0..N_SEGMENTS)
        .map(|i| ImuId {
            mac: mac(i),
            sensor: 0,
        })
        .collect();
    let mut rx = SlimeReceiver::new(&ids, SlimeOptions::default()).expect("valid");
    let mut trackers: Vec<SimTracker> = (0..N_SEGMENTS)
        .map(|i| SimTracker::new(mac(i), &[0], 5, drift.is_empty()))
        .collect();
    let from: Vec<SocketAddr> = (0..N_SEGMENTS)
        .map(|i| SocketAddr::from(([10, 0, 0, 10 + u8::try_from(i).expect("ten")], 6969)))
        .collect();
    let server = SocketAddr::from(([10, 0, 0, 1], 6969));
    let mut random = seed.wrapping_mul(0x9E37_79B9) | 1;
    let phase_ms: Vec<u64> = (0..N_SEGMENTS)
        .map(|_| {
            if in_step {
                0
            } else {
                xorshift(&mut random) % 10
            }
        })
        .collect();
    let mut frame = rx.new_frame();
    let mut out = vec![Quat::IDENTITY; N_SEGMENTS];
    let mut acc = vec![Vec3::ZERO; N_SEGMENTS];
    let mut buf = [0u8; packet::MAX_DATAGRAM];
    let mut in_flight: Vec<(u64, usize, Vec<u8>)> = Vec::new();
    let mut worst = vec![0.0f32; N_SEGMENTS];
    let mut sq = [0.0f64; N_SEGMENTS];
    let mut count = 0u32;
    let end_us = session.n_frames() as u64 * 10_000;
    for now in (0..end_us).step_by(1_000) {
        // the trackers' own packets, the receiver's answers (no delay)
        for (i, t) in trackers.iter_mut().enumerate() {
            while let Some((_, len)) = t.poll(now as f64, server, &mut buf) {
                rx.handle(&buf[..len], from[i], now);
            }
        }
        while let Some(sent) = rx.poll_transmit(now, &mut buf) {
            let bytes = buf[..sent.len].to_vec();
            if let Some(i) = from.iter().position(|f| *f == sent.to) {
                let mut back = [0u8; packet::MAX_DATAGRAM];
                if let Some(len) = trackers[i].receive(&bytes, server, now as f64, &mut back) {
                    rx.handle(&back[..len], from[i], now);
                }
            }
        }
        // each tracker's sample, on its phase, up to 1 ms on the way
        for (i, t) in trackers.iter_mut().enumerate() {
            if (now / 1_000) % 10 == phase_ms[i] {
                let q = person.orientation(i, now as f64);
                let a = person.linear_acceleration(i, now as f64);
                let delay = if in_step {
                    0
                } else {
                    xorshift(&mut random) % 1_001
                };
                t.rotations_and_accelerations(&[(0, q)], &[(0, a)], |d| {
                    in_flight.push((now + delay, i, d.to_vec()));
                });
            }
        }
        in_flight.sort_by_key(|p| p.0);
        let arrived = in_flight.iter().take_while(|p| p.0 <= now).count();
        for (at, i, d) in in_flight.drain(..arrived) {
            rx.handle(&d, from[i], at);
        }
        while rx.next_frame(now, &mut frame) {
            if !frame.is_complete() {
                continue;
            }
            let t_s = frame.t_us * 1e-6;
            if frame.acc_sensor.iter().all(Option::is_some) {
                for (a, s) in acc.iter_mut().zip(&frame.acc_sensor) {
                    *a = s.unwrap_or(Vec3::ZERO);
                }
                corrector.correct(t_s, &frame.glob_from_sensor, &acc, &mut out)
            } else {
                corrector.correct_held(t_s, &frame.glob_from_sensor, &mut out)
            }
            .expect("a valid frame");
            if t_s > start_s + 60.0 {
                count += 1;
                for (s, (w, h)) in worst.iter_mut().zip(corrector.headings()).enumerate() {
                    #[allow(clippy::cast_possible_truncation)]
                    let truth = drift.get(s).zip(drift.first()).map_or(0.0, |(d, r)| {
                        (f64::from(d.1 - r.1) + f64::from(d.0 - r.0) * t_s) as f32
                    });
                    let e = (h.delta_deg - truth + 180.0).rem_euclid(360.0) - 180.0;
                    *w = w.max(e.abs());
                    sq[s] += f64::from(e * e);
                }
            }
        }
    }
    Errors {
        worst_deg: worst,
        rms_deg: sq
            .iter()
            .map(|x| (x / f64::from(count.max(1))).sqrt())
            .collect(),
        ratings: corrector.headings().iter().map(|h| h.rating).collect(),
    }
}

/// Per sensor, the live estimate's error from minute 1 of the walk on
/// (worst and RMS, degrees), and the ratings at the end.
struct Errors {
    worst_deg: Vec<f32>,
    rms_deg: Vec<f64>,
    ratings: Vec<Rating>,
}

/// 9-axis trackers that share a heading, their samples in step: the
/// estimates stay near zero (worst 0.6 deg). Out of step (each tracker
/// sampling the person's continuous motion up to a frame off the frames'
/// grid, and 1 ms of jitter on the way): each tracker's value at the
/// frame's time is slerped between its arrivals (issue 31, item 3), and
/// the estimates stay within 1 deg (0.26 at worst; holding the newest
/// value, a lag times the rate of a turn looked like heading: 1.3 at
/// worst here, 3.6 when the simulated person moved in steps of a frame).
#[test]
fn drift_free_slimevr_trackers_keep_their_heading_live() {
    for seed in [3, 4] {
        for in_step in [true, false] {
            let e = worst_live_error(seed, &[], in_step);
            eprintln!(
                "seed {seed}, drift-free, in step {in_step}: worst {:.2?}, RMS {:.2?} deg",
                e.worst_deg, e.rms_deg
            );
            let limit = if in_step { 0.75 } else { 1.0 };
            assert!(
                e.worst_deg.iter().all(|w| *w <= limit),
                "seed {seed}, in step {in_step}: {:.2?}",
                e.worst_deg
            );
            assert_eq!(e.ratings[0], Rating::Reference);
            assert!(
                e.ratings[1..].iter().all(|r| *r == Rating::Tracking),
                "{:?}",
                e.ratings
            );
        }
    }
}

/// 6-axis trackers, each heading its own: offsets up to 180 deg from the
/// start, drifting from -0.4 to 0.4 deg/s (the pelvis and the left shank
/// 0.8 deg/s apart, 140 deg by the end), calibrated by the Static method:
/// every estimate follows the truth within 0.6 deg from minute 1 on with
/// the samples in step, within 1 out of step (0.57 at worst; 2.0 holding
/// each tracker's newest value).
#[test]
fn drifting_6_axis_slimevr_trackers_are_followed_live() {
    let drift: Vec<(f32, f32)> = (0..N_SEGMENTS)
        .map(|i| {
            let x = i as f32 / (N_SEGMENTS - 1) as f32;
            (0.4 - 0.8 * x, 180.0 * (7.0 * x).sin())
        })
        .collect();
    for in_step in [true, false] {
        let e = worst_live_error(5, &drift, in_step);
        eprintln!(
            "drifting 6-axis trackers, in step {in_step}: worst {:.2?}, RMS {:.2?} deg",
            e.worst_deg, e.rms_deg
        );
        let limit = if in_step { 0.75 } else { 1.0 };
        assert!(
            e.worst_deg.iter().all(|w| *w <= limit),
            "in step {in_step}: {:.2?}",
            e.worst_deg
        );
        assert!(
            e.ratings[1..].iter().all(|r| *r == Rating::Tracking),
            "{:?}",
            e.ratings
        );
    }
}
