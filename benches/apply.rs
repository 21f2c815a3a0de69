//! The run-time path: `apply_batch` and `apply` on every path this CPU has
//! (forced one by one, and the one `SimdPath::detected` picks) against the
//! straightforward glam loop (baseline (a) of issue 4) and against a plain
//! copy of the same bytes; and a whole recording the size of OpenSense's
//! walking trial, from frames to joint angles.
//!
//! ```text
//! cargo bench --bench apply
//! ```

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use mimu_calib::sim::{Session, SessionConfig};
use mimu_calib::{Calibration, CalibrationOptions, Method, Quat, SimdPath};

const N_SENSORS: usize = 10;

fn setup(n_frames: usize) -> (Calibration, Vec<Quat>) {
    let session = Session::generate(&SessionConfig {
        seed: 1,
        noise_deg: 0.5,
        ..SessionConfig::default()
    });
    let cal = session
        .calibrator(CalibrationOptions::default())
        .expect("valid")
        .finish(Method::Robust)
        .expect("calibrates");
    // Recycle the session's frames into a recording of `n_frames` (built
    // outside the timed loops).
    let available = session.n_frames();
    let mut frames = Vec::with_capacity(n_frames * N_SENSORS);
    for f in 0..n_frames {
        frames.extend_from_slice(session.frame(f % available));
    }
    (cal, frames)
}

/// Baseline (a): the straightforward per-sample glam loop, no validation,
/// no normalisation, no canonical sign.
struct Baseline {
    reference: usize,
    ref_offset_inv: Quat,
    offset_inv: Vec<Quat>,
}

impl Baseline {
    fn new(cal: &Calibration) -> Self {
        Self {
            reference: cal.reference().index(),
            ref_offset_inv: cal.body_from_sensor(cal.reference()).inverse(),
            offset_inv: cal
                .sensors()
                .iter()
                .map(|s| s.seg_from_sensor.inverse())
                .collect(),
        }
    }

    fn run(&self, frames: &[Quat], out: &mut [Quat]) {
        let n = self.offset_inv.len();
        for (f, o) in frames.chunks_exact(n).zip(out.chunks_exact_mut(n)) {
            let gfb = f[self.reference] * self.ref_offset_inv;
            let gfb_inv = gfb.conjugate();
            for ((out, &q), &off) in o.iter_mut().zip(f).zip(&self.offset_inv) {
                *out = gfb_inv * (q * off);
            }
        }
    }
}

fn batch(c: &mut Criterion) {
    let mut group = c.benchmark_group("apply_batch");
    for n_frames in [1024usize, 1 << 20] {
        let (cal, frames) = setup(n_frames);
        let baseline = Baseline::new(&cal);
        let mut out = vec![Quat::IDENTITY; frames.len()];
        group.throughput(Throughput::Elements(frames.len() as u64));
        if n_frames > 1024 {
            group.sample_size(20);
        }
        group.bench_function(BenchmarkId::new("mimu_calib", n_frames), |b| {
            b.iter(|| cal.apply_batch(black_box(&frames), black_box(&mut out)));
        });
        for path in SimdPath::ALL.into_iter().filter(|p| p.is_available()) {
            group.bench_function(BenchmarkId::new(format!("path_{path}"), n_frames), |b| {
                b.iter(|| cal.apply_batch_on(path, black_box(&frames), black_box(&mut out)));
            });
        }
        group.bench_function(BenchmarkId::new("baseline_glam", n_frames), |b| {
            b.iter(|| baseline.run(black_box(&frames), black_box(&mut out)));
        });
        group.bench_function(BenchmarkId::new("copy", n_frames), |b| {
            b.iter(|| black_box(&mut out).copy_from_slice(black_box(&frames)));
        });
    }
    group.finish();
}

fn single(c: &mut Criterion) {
    let (cal, frames) = setup(1);
    let baseline = Baseline::new(&cal);
    let mut pose = cal.new_pose();
    let mut out = vec![Quat::IDENTITY; N_SENSORS];
    let mut group = c.benchmark_group("apply_one_frame");
    group.throughput(Throughput::Elements(N_SENSORS as u64));
    group.bench_function("mimu_calib", |b| {
        b.iter(|| cal.apply(black_box(&frames), black_box(&mut pose)));
    });
    for path in SimdPath::ALL.into_iter().filter(|p| p.is_available()) {
        group.bench_function(format!("path_{path}"), |b| {
            b.iter(|| cal.apply_on(path, black_box(&frames), black_box(&mut pose)));
        });
    }
    group.bench_function("baseline_glam", |b| {
        b.iter(|| baseline.run(black_box(&frames), black_box(&mut out)));
    });
    group.finish();
}

/// A recording the size of OpenSense's walking trial (8 sensors, 25 s at
/// 100 Hz): frames to hip, knee and ankle angles of both legs, in frames
/// per second; and its parts, to show what dominates.
fn recording(c: &mut Criterion) {
    use mimu_calib::formats::angles::AngleTable;
    use mimu_calib::joints::LowerBodyAngles;
    use mimu_calib::skeleton::Skeleton;
    use mimu_calib::{Role, Vec3};
    const NAMES: [&str; 8] = [
        "pelvis_imu",
        "torso_imu",
        "femur_r_imu",
        "tibia_r_imu",
        "calcn_r_imu",
        "femur_l_imu",
        "tibia_l_imu",
        "calcn_l_imu",
    ];
    const ON: [(&str, &str); 7] = [
        ("pelvis_imu", "pelvis"),
        ("femur_r_imu", "r_thigh"),
        ("tibia_r_imu", "r_shank"),
        ("calcn_r_imu", "r_foot"),
        ("femur_l_imu", "l_thigh"),
        ("tibia_l_imu", "l_shank"),
        ("calcn_l_imu", "l_foot"),
    ];
    let offsets: Vec<(&str, Role, Quat, Quat)> = NAMES
        .iter()
        .enumerate()
        .map(|(i, n)| {
            let role = if i == 0 {
                Role::Reference
            } else {
                Role::Segment
            };
            (
                *n,
                role,
                Quat::IDENTITY,
                Quat::from_rotation_x(0.1 * i as f32),
            )
        })
        .collect();
    let cal =
        Calibration::from_offsets(Vec3::Y, Quat::IDENTITY, "pelvis_imu", &offsets).expect("valid");
    let rig = Skeleton::lower_body_for_height(1.75)
        .expect("valid")
        .bind(&cal, &ON)
        .expect("binds");
    // walking-like: every segment swinging about its own axis
    let frames: Vec<(f64, Vec<Quat>)> = (0..2500)
        .map(|k| {
            let t = k as f32 / 100.0;
            let f = (0..8)
                .map(|i| {
                    Quat::from_rotation_z(0.5 * (6.0 * t + i as f32).sin()) * offsets[i].3.inverse()
                })
                .collect();
            (f64::from(k) / 100.0, f)
        })
        .collect();
    let mut group = c.benchmark_group("recording_2500_frames_8_sensors");
    group.throughput(Throughput::Elements(2500));
    group.sample_size(20);
    group.bench_function("angles_every_joint", |b| {
        b.iter(|| AngleTable::of_frames::<LowerBodyAngles>(&cal, &rig, black_box(&frames)));
    });
    let (mut pose, mut body) = (cal.new_pose(), rig.new_skeleton_pose());
    group.bench_function("apply_only", |b| {
        b.iter(|| {
            for (_, f) in black_box(&frames) {
                cal.apply(f, &mut pose).expect("valid");
            }
        });
    });
    group.bench_function("apply_and_solve", |b| {
        b.iter(|| {
            for (_, f) in black_box(&frames) {
                cal.apply(f, &mut pose).expect("valid");
                rig.solve(&pose, Vec3::ZERO, &mut body).expect("valid");
            }
        });
    });
    group.finish();
}

/// The whole frame pipeline (`pipeline::Pipeline`: apply, the skeleton,
/// every joint angle of the ten links) against `apply_batch` and a copy
/// of the same frames, in the same run: what a frame costs beyond the hot
/// loop (issue 30 asks for at most 3x `apply_batch`).
fn pipeline(c: &mut Criterion) {
    use mimu_calib::pipeline::Pipeline;
    use mimu_calib::skeleton::Skeleton;
    let n_frames = 1 << 16;
    let (cal, frames) = setup(n_frames);
    let pairs: Vec<(&str, &str)> = cal
        .sensors()
        .iter()
        .map(|s| (s.name.as_str(), s.name.as_str()))
        .collect();
    let rig = Skeleton::paper_ten_link()
        .bind(&cal, &pairs)
        .expect("binds");
    let mut pipeline = Pipeline::new(cal.clone(), rig);
    let mut out = vec![Quat::IDENTITY; frames.len()];
    let mut group = c.benchmark_group("pipeline_65536_frames");
    group.throughput(Throughput::Elements(frames.len() as u64));
    group.sample_size(20);
    group.bench_function("push_every_angle", |b| {
        b.iter(|| {
            for (k, f) in black_box(&frames).chunks_exact(N_SENSORS).enumerate() {
                pipeline.push(k as f64 * 0.01, f).expect("valid");
            }
            black_box(pipeline.angles_deg()[0])
        });
    });
    let n = frames.len() / N_SENSORS;
    let t_s: Vec<f64> = (0..n).map(|k| k as f64 * 0.01).collect();
    let mut angles = vec![0.0f32; n * pipeline.columns().len()];
    group.bench_function("push_batch_every_angle", |b| {
        b.iter(|| {
            pipeline
                .push_batch(&t_s, black_box(&frames), black_box(&mut angles))
                .expect("valid");
            black_box(angles[0])
        });
    });
    group.bench_function("apply_batch", |b| {
        b.iter(|| cal.apply_batch(black_box(&frames), black_box(&mut out)));
    });
    group.bench_function("copy", |b| {
        b.iter(|| black_box(&mut out).copy_from_slice(black_box(&frames)));
    });
    group.finish();
}

criterion_group!(benches, batch, single, recording, pipeline);
criterion_main!(benches);
