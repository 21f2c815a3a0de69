//! Orientations from raw samples (issue 33's target: at least 3 M samples
//! per second per core for 9D, the crate's checks and resampling
//! included): BROAD's 25 s excerpt (7143 samples at 285.7 Hz) through
//! `fuse`, 6D and 9D, on the rate's grid and with jittered times (which
//! `fuse` resamples); and `vqf-rs` alone, as the port's own figure, with
//! and without each sample's quaternion taken out. For the official C++
//! through its Python batch call on the same samples, see the note in
//! `tools/vqf_reference.py`'s header. And the whole path from a file:
//! `formats::open` of the excerpt as the crate's CSV of raw samples
//! (parsing, checks, VQF 9D, framing), per sample.
//!
//! ```text
//! cargo bench --bench fusion
//! ```

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use mimu_calib::formats::open::{OpenOptions, open};
use mimu_calib::formats::recording::OrientationSource;
use mimu_calib::fusion::{FusionOptions, RawSample, fuse};
use mimu_calib::glam::DVec3;

fn samples() -> Vec<RawSample> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/broad/30_disturbed_stationary_magnet_C_25s.csv"
    );
    std::fs::read_to_string(path)
        .expect("the excerpt")
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l
                .split(',')
                .filter(|f| *f != "imu")
                .map(|f| f.parse().expect("a number"))
                .collect();
            RawSample {
                t_s: v[0],
                acc_m_s2: DVec3::new(v[1], v[2], v[3]),
                gyr_rad_s: DVec3::new(v[4], v[5], v[6]),
                mag: Some(DVec3::new(v[7], v[8], v[9])),
            }
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let on_grid = samples();
    let jittered: Vec<RawSample> = on_grid
        .iter()
        .enumerate()
        .map(|(k, s)| RawSample {
            t_s: s.t_s + [0.0, 2e-4, -1e-4, 1.5e-4][k % 4],
            ..*s
        })
        .collect();
    let rate = 285.714_285_714_285_7;
    let options = FusionOptions::default();
    let mut g = c.benchmark_group("fusion");
    g.throughput(Throughput::Elements(on_grid.len() as u64));
    for (name, samples, nine_d) in [
        ("fuse 9D, on the grid", &on_grid, true),
        ("fuse 6D, on the grid", &on_grid, false),
        ("fuse 9D, jittered (resampled)", &jittered, true),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| black_box(fuse("imu", samples, nine_d, Some(rate), &options).expect("good")));
        });
    }
    g.bench_function("vqf-rs alone, 9D, every sample's quaternion", |b| {
        b.iter(|| {
            let mut v = vqf_rs::VQF::new(1.0 / rate, None, None, None);
            let mut out = Vec::with_capacity(on_grid.len());
            for s in &on_grid {
                v.update(
                    s.gyr_rad_s.to_array(),
                    s.acc_m_s2.to_array(),
                    s.mag.map(|m| m.to_array()),
                );
                out.push(v.quat_9d());
            }
            black_box(out.len())
        });
    });
    g.bench_function("vqf-rs alone, 9D", |b| {
        b.iter(|| {
            let mut v = vqf_rs::VQF::new(1.0 / rate, None, None, None);
            for s in &on_grid {
                v.update(
                    s.gyr_rad_s.to_array(),
                    s.acc_m_s2.to_array(),
                    s.mag.map(|m| m.to_array()),
                );
            }
            black_box(v.quat_9d())
        });
    });
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/broad/30_disturbed_stationary_magnet_C_25s.csv");
    let open_options = OpenOptions::with_orientation(OrientationSource::Vqf9d);
    g.bench_function("formats::open, raw CSV through VQF 9D", |b| {
        b.iter(|| black_box(open(&path, &open_options).expect("opens").frames.len()));
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
