//! The run-time path: `apply_batch` and `apply` against the straightforward
//! glam loop (baseline (a) of issue 4) and against a plain copy of the same
//! bytes.
//!
//! ```text
//! cargo bench --bench apply
//! ```

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use mimu_calib::sim::{Session, SessionConfig};
use mimu_calib::{Calibration, CalibrationOptions, Method, Quat};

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
    group.bench_function("baseline_glam", |b| {
        b.iter(|| baseline.run(black_box(&frames), black_box(&mut out)));
    });
    group.finish();
}

criterion_group!(benches, batch, single);
criterion_main!(benches);
