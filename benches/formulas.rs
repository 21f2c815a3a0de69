//! The per-frame path (3.11)–(3.13) for ten sensors.
//!
//! Run with `cargo bench --bench formulas`.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use mimu_calib::formulas::{body_in_global, segment_in_body, segment_in_global};
use mimu_calib::sim::{PELVIS, R_UPPER_ARM, Session, SessionConfig};
use mimu_calib::{PaperArm, PaperOptions, Quat, Side, paper_calibration};

fn per_frame(c: &mut Criterion) {
    let session = Session::generate(&SessionConfig {
        seed: 11,
        noise_deg: 0.5,
        ..SessionConfig::default()
    });
    let arm = PaperArm {
        sensor: R_UPPER_ARM,
        side: Side::Right,
        glob_from_arm_t: session.frame(session.phases.tpose.start)[R_UPPER_ARM],
    };
    let cal = paper_calibration(
        session.config.up_glob,
        arm,
        session.frame(0),
        None,
        &PaperOptions::default(),
    )
    .expect("the simulated session calibrates");
    let frame: Vec<Quat> = session.frame(session.n_frames() - 1).to_vec();
    let mut out = vec![Quat::IDENTITY; frame.len()];

    let mut group = c.benchmark_group("formulas");
    group.throughput(Throughput::Elements(frame.len() as u64));
    group.bench_function("frame_3_11_to_3_13_ten_sensors", |b| {
        b.iter(|| {
            let frame = black_box(&frame);
            let glob_from_body = body_in_global(frame[PELVIS], cal.body_from_sensor[PELVIS]);
            for ((o, &q), &seg_from_sensor) in out.iter_mut().zip(frame).zip(&cal.seg_from_sensor) {
                *o = segment_in_body(glob_from_body, segment_in_global(q, seg_from_sensor));
            }
            black_box(&out);
        });
    });
    group.finish();
}

criterion_group!(benches, per_frame);
criterion_main!(benches);
