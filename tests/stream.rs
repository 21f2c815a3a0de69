//! Resampling and frame assembly against known motion: slerp between
//! neighbours, the gap and hold policy, drops counted, and many boards on
//! their own clocks and rates assembled onto one.

mod common;

use common::{angle_deg, garbage_quat};
use mimu_calib::clock::Exchange;
use mimu_calib::stream::{Assembler, Pushed, ResampleOptions, Resampler};
use mimu_calib::{Quat, Vec3};
use proptest::prelude::*;

/// The true motion: a steady turn about a tilted axis, 0.5 rad/s.
fn truth(t_us: f64) -> Quat {
    let axis = Vec3::new(0.3, 0.9, -0.2).normalize();
    #[allow(clippy::cast_possible_truncation)]
    let angle = (0.5 * t_us / 1e6) as f32;
    Quat::from_axis_angle(axis, angle) * Quat::from_rotation_x(0.4)
}

#[test]
fn slerp_between_neighbours_follows_the_motion_whatever_the_signs() {
    let mut r = Resampler::new(ResampleOptions::default());
    for k in 0..100 {
        let t = f64::from(k) * 10_000.0;
        let q = if k % 3 == 0 { -truth(t) } else { truth(t) };
        assert_eq!(r.push(t, q), Pushed::Accepted);
    }
    for k in 0..990 {
        let t = f64::from(k) * 1_000.0 + 123.0;
        let got = r.at(t).expect("inside the samples");
        assert!(angle_deg(got, truth(t)) < 1e-3, "{t}");
        assert!(got.w >= 0.0);
    }
}

#[test]
fn gaps_holds_and_edges_follow_the_documented_policy() {
    let o = ResampleOptions {
        max_gap_s: 0.1,
        max_hold_s: 0.05,
        capacity: 64,
    };
    let mut r = Resampler::new(o);
    assert_eq!(r.at(0.0), None); // nothing yet
    r.push(0.0, truth(0.0));
    r.push(50_000.0, truth(50_000.0));
    r.push(250_000.0, truth(250_000.0)); // a 200 ms gap
    assert_eq!(r.at(-1.0), None); // before the first
    assert!(r.at(25_000.0).is_some());
    assert_eq!(r.at(150_000.0), None); // inside the gap
    assert_eq!(r.at(290_000.0), Some(truth(250_000.0).normalize())); // held
    assert_eq!(r.at(300_001.0), None); // past the hold: no extrapolation
    // order, duplicates and garbage are dropped and counted
    assert_eq!(r.push(100_000.0, truth(0.0)), Pushed::OutOfOrder);
    assert_eq!(r.push(250_000.0, truth(0.0)), Pushed::Duplicate);
    assert_eq!(
        r.push(300_000.0, Quat::from_xyzw(0.0, 0.0, 0.0, 3.0)),
        Pushed::Invalid
    );
    assert_eq!(r.push(f64::NAN, truth(0.0)), Pushed::Invalid);
    assert_eq!((r.out_of_order, r.duplicates, r.invalid), (1, 1, 2));
    // capacity: the oldest go first
    for k in 1..200 {
        r.push(250_000.0 + f64::from(k) * 1_000.0, truth(0.0));
    }
    assert_eq!(r.at(0.0), None);
}

proptest! {
    /// Whatever is pushed, in whatever order, nothing panics and every value
    /// given out is a unit quaternion.
    #[test]
    fn no_sequence_of_pushes_makes_the_resampler_panic(
        pushes in proptest::collection::vec((any::<f64>(), garbage_quat()), 0..60),
        queries in proptest::collection::vec(any::<f64>(), 0..20),
    ) {
        let mut r = Resampler::new(ResampleOptions { capacity: 16, ..ResampleOptions::default() });
        for (t, q) in pushes {
            let _ = r.push(t, q);
        }
        for t in queries {
            if let Some(q) = r.at(t) {
                prop_assert!((q.length() - 1.0).abs() < 1e-4);
            }
        }
    }
}

/// Three boards, each with its own clock (offsets of seconds, drifts of
/// tens of ppm), rate (100, 50 and 200 Hz) and Wi-Fi delay (1 to 4 ms,
/// jittered), with every 37th packet of board 1 lost, synchronised every
/// 250 ms and assembled at 60 Hz: every frame is within 0.05 degree of the
/// true motion (0.5 rad/s: a 1 ms clock error is 0.03 degree), the losses
/// are counted exactly, and the rates seen are the boards' own.
#[test]
fn many_boards_on_their_own_clocks_assemble_onto_the_host_clock() {
    struct Board {
        offset_us: f64,
        drift: f64,
        period_us: f64,
        delay_us: f64,
    }
    let boards = [
        Board {
            offset_us: 3.0e6,
            drift: 40e-6,
            period_us: 10_000.0,
            delay_us: 1_500.0,
        },
        Board {
            offset_us: 7.5e6,
            drift: -25e-6,
            period_us: 20_000.0,
            delay_us: 3_000.0,
        },
        Board {
            offset_us: 120.0e6,
            drift: 5e-6,
            period_us: 5_000.0,
            delay_us: 1_000.0,
        },
    ];
    let device = |b: &Board, host: f64| host * (1.0 + b.drift) + b.offset_us;
    let mut a = Assembler::new(3, 60.0, 0.03, ResampleOptions::default()).expect("valid");
    let mut events: Vec<(f64, usize, u32, f64)> = Vec::new(); // (arrival, board, seq, sample host time)
    let mut lost = 0u64;
    for (i, b) in boards.iter().enumerate() {
        let mut seq = 0u32;
        let mut t = 10_000.0 * (i as f64 + 1.0);
        while t < 5.0e6 {
            let jitter = 300.0 * ((f64::from(seq) * 0.7).sin() + 1.0);
            if !(i == 1 && seq % 37 == 5) {
                events.push((t + b.delay_us + jitter, i, seq, t));
            } else {
                lost += 1;
            }
            seq += 1;
            t += b.period_us;
        }
    }
    events.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut frame = [Quat::IDENTITY; 3];
    let mut frames = 0;
    let mut worst: f64 = 0.0;
    let mut next_sync = 0.0;
    for &(arrival, i, seq, t) in &events {
        while next_sync <= arrival {
            for (j, b) in boards.iter().enumerate() {
                let t1 = next_sync;
                let t2 = device(b, t1 + b.delay_us * 0.7);
                let t3 = t2 + 150.0;
                let t4 = t1 + b.delay_us * 1.2 + 150.0;
                #[allow(clippy::cast_possible_truncation)]
                let e = Exchange {
                    host_send_us: t1 as i64,
                    device_receive_us: t2 as i64,
                    device_send_us: t3 as i64,
                    host_receive_us: t4 as i64,
                };
                a.push_exchange(j, e).expect("possible");
            }
            next_sync += 250_000.0;
        }
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let device_time = device(&boards[i], t) as u64;
        a.push_sample(i, seq, device_time, truth(t), arrival)
            .expect("a board");
        while let Some(ft) = a.next_frame(arrival, &mut frame) {
            frames += 1;
            for q in frame {
                worst = worst.max(angle_deg(q, truth(ft)));
            }
        }
    }
    assert!(frames > 250, "{frames} frames");
    assert!(worst < 0.05, "worst {worst} degrees");
    assert_eq!(a.status(1).expect("board").lost, lost);
    assert_eq!(a.status(0).expect("board").lost, 0);
    for (i, hz) in [(0, 100.0), (1, 50.0 * 36.0 / 37.0), (2, 200.0)] {
        let rate = a.status(i).expect("board").rate_hz;
        assert!((rate - hz).abs() <= 3.0, "board {i}: {rate} Hz");
    }
}

/// A board that goes silent: frames wait for it until its hold runs out,
/// then are skipped and counted; its age grows; a sample that arrives after
/// its frame has gone out is counted late.
#[test]
fn a_silent_board_delays_then_skips_frames_and_late_samples_are_counted() {
    let mut a = Assembler::new(2, 100.0, 0.01, ResampleOptions::default()).expect("valid");
    for k in 0..100u32 {
        let t = f64::from(k) * 10_000.0;
        let device = u64::from(k) * 10_000; // the boards' clocks: the host's
        a.push_sample(0, k, device, truth(t), t).expect("board");
        if k < 50 {
            a.push_sample(1, k, device, truth(t), t).expect("board"); // then silence
        }
    }
    let mut frame = [Quat::IDENTITY; 2];
    let mut last = 0.0;
    while let Some(t) = a.next_frame(990_000.0, &mut frame) {
        last = t;
    }
    // the last sample at 490 ms is held for max_hold_s (50 ms), no longer
    assert!(
        (last - 540_000.0).abs() < 1.0,
        "frames past the silence: {last}"
    );
    assert!(a.frames_missed > 40, "{}", a.frames_missed);
    let status = a.status_at(1, 990_000.0).expect("board");
    assert!((status.age_s - 0.5).abs() < 1e-6);
    // a sample from long ago, after those frames went out
    a.push_sample(1, 50, 0, truth(0.0), 100_000.0)
        .expect("board");
    assert_eq!(a.status(1).expect("board").late, 1);
    assert!(a.push_sample(2, 0, 0, Quat::IDENTITY, 0.0).is_err()); // no such board
}
