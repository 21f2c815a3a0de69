//! The heading corrector (issue 19's targets: live, under 1 % of one core
//! for ten sensors at 100 Hz, that is under 100 us a frame; offline, at
//! least 1000 times real time): a simulated minute of walking with drift,
//! ten sensors at 100 Hz.
//!
//! ```text
//! cargo bench --bench heading
//! ```
//!
//! And the functional calibration of 6-axis sensors (issue 29), whose
//! hinge fits search each knee's relative heading.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use mimu_calib::heading::{HeadingCorrector, HeadingOptions, correct_frames};
use mimu_calib::sim::{HeadingDrift, N_SEGMENTS, SEGMENT_NAMES, Session, SessionConfig};
use mimu_calib::skeleton::Skeleton;
use mimu_calib::{CalibrationOptions, Method, Quat};

fn bench(c: &mut Criterion) {
    let session = Session::generate(&SessionConfig {
        seed: 1,
        movement_s: 60.0,
        walk_turn_deg: 60.0,
        ..SessionConfig::default()
    });
    let calibration = session
        .calibrator(CalibrationOptions::default())
        .expect("a session")
        .finish(Method::Robust)
        .expect("calibrates");
    let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
    let rig = Skeleton::paper_ten_link()
        .bind(&calibration, &pairs)
        .expect("binds");
    let drifted = session.drifted(&HeadingDrift {
        seed: 1,
        max_rate_deg_s: 0.4,
        random_walk_deg_sqrt_s: 0.05,
        max_offset_deg: 0.0,
    });
    let frames: Vec<(f64, Vec<Quat>)> = drifted
        .readings
        .chunks_exact(N_SEGMENTS)
        .enumerate()
        .map(|(k, f)| (k as f64 / 100.0, f.to_vec()))
        .collect();
    let acc: Vec<_> = (0..session.n_frames())
        .map(|k| session.specific_force(k))
        .collect();
    let n = frames.len() as u64;

    let mut group = c.benchmark_group("heading");
    group.sample_size(10);
    group.throughput(Throughput::Elements(n));
    group.bench_function("live, 10 sensors, frames", |b| {
        b.iter(|| {
            let mut corrector =
                HeadingCorrector::new(&calibration, &rig, HeadingOptions::default())
                    .expect("valid");
            let mut out = vec![Quat::IDENTITY; N_SEGMENTS];
            for ((t, f), a) in frames.iter().zip(&acc) {
                corrector.correct(*t, f, a, &mut out).expect("valid");
            }
            black_box(out)
        });
    });
    group.bench_function("offline, 10 sensors, frames", |b| {
        b.iter(|| {
            black_box(
                correct_frames(
                    &calibration,
                    &rig,
                    &HeadingOptions::default(),
                    &frames,
                    &acc,
                )
                .expect("valid"),
            )
        });
    });
    group.finish();
}

/// The functional calibration of sensors each in a heading of their own
/// (issue 29): a minute of walking, both knees the hinges, every sensor's
/// world turned by its own offset (to 180 deg) and drifting.
fn functional(c: &mut Criterion) {
    use mimu_calib::Hinge;
    let session = Session::generate(&SessionConfig {
        seed: 2,
        noise_deg: 0.3,
        npose_s: 3.0,
        movement_s: 60.0,
        walk_turn_deg: 60.0,
        hip_adduction_deg: 6.0,
        hip_rotation_deg: 8.0,
        knee_laxity_deg: 3.0,
        ..SessionConfig::default()
    });
    let mut drifted = session.clone();
    drifted.readings = session
        .drifted(&HeadingDrift {
            seed: 2,
            max_rate_deg_s: 0.4,
            random_walk_deg_sqrt_s: 0.05,
            max_offset_deg: 180.0,
        })
        .readings;
    let mut group = c.benchmark_group("functional");
    group.sample_size(10);
    group.bench_function("own headings, 2 knees, 60 s at 100 Hz", |b| {
        b.iter(|| {
            let mut cal = drifted
                .calibrator(CalibrationOptions::default())
                .expect("a session");
            cal.add_hinge("r_thigh", "r_shank", Hinge::Knee)
                .expect("named");
            cal.add_hinge("l_thigh", "l_shank", Hinge::Knee)
                .expect("named");
            for f in drifted.frames(drifted.phases.movement.clone()) {
                cal.push_motion(f).expect("valid");
            }
            black_box(cal.finish(Method::Functional).expect("calibrates"))
        });
    });
    group.finish();
}

criterion_group!(benches, bench, functional);
criterion_main!(benches);
