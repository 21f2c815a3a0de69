//! The crate's VQF against the official one (`vqf` 2.1.2, the authors'
//! C++) on 25 s of BROAD (`tests/data/broad`, made by
//! `tools/vqf_reference.py`): every sample's 6D and 9D quaternion and bias
//! within 1e-9, its rest and magnetic disturbance flags exactly.

use mimu_calib::fusion::{Fusion, FusionOptions, RawSample, fuse};
use mimu_calib::glam::{DQuat, DVec3};

/// BROAD's `sampling_rate`, Hz.
const RATE_HZ: f64 = 285.714_285_714_285_7;

fn data(name: &str) -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/broad")
        .join(name);
    std::fs::read_to_string(&path).expect("the excerpt in tests/data/broad")
}

fn numbers(line: &str) -> Vec<f64> {
    line.split(',')
        .filter(|f| *f != "imu")
        .map(|f| f.parse().expect("a number"))
        .collect()
}

fn samples() -> Vec<RawSample> {
    data("30_disturbed_stationary_magnet_C_25s.csv")
        .lines()
        .skip(1)
        .map(|l| {
            let v = numbers(l);
            RawSample {
                t_s: v[0],
                acc_m_s2: DVec3::new(v[1], v[2], v[3]),
                gyr_rad_s: DVec3::new(v[4], v[5], v[6]),
                mag: Some(DVec3::new(v[7], v[8], v[9])),
            }
        })
        .collect()
}

/// The official outputs: (quat6D, quat9D, bias, biasSigma, rest, magDist).
fn reference() -> Vec<(DQuat, DQuat, DVec3, f64, bool, bool)> {
    data("30_disturbed_stationary_magnet_C_25s_vqf.csv")
        .lines()
        .skip(1)
        .map(|l| {
            let v = numbers(l);
            (
                DQuat::from_xyzw(v[1], v[2], v[3], v[0]),
                DQuat::from_xyzw(v[5], v[6], v[7], v[4]),
                DVec3::new(v[8], v[9], v[10]),
                v[11],
                v[12] > 0.5,
                v[13] > 0.5,
            )
        })
        .collect()
}

fn component_diff(a: DQuat, b: DQuat) -> f64 {
    (a.to_array().iter().zip(b.to_array()))
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn every_sample_matches_the_official_vqf_to_1e_9_and_its_flags_exactly() {
    let (samples, reference) = (samples(), reference());
    assert_eq!(samples.len(), 7143);
    assert_eq!(samples.len(), reference.len());
    let mut f = Fusion::new("imu", RATE_HZ, &FusionOptions::default()).expect("a rate");
    let (mut worst6, mut worst9, mut worst_bias) = (0.0f64, 0.0f64, 0.0f64);
    let (mut rest_changes, mut dist_changes) = (0, 0);
    let mut last = (false, true);
    for (k, (s, r)) in samples.iter().zip(&reference).enumerate() {
        f.update(s.t_s, s.gyr_rad_s, s.acc_m_s2, s.mag)
            .expect("good");
        worst6 = worst6.max(component_diff(f.quat_6d(), r.0));
        worst9 = worst9.max(component_diff(f.quat_9d(), r.1));
        let (bias, sigma) = f.bias_rad_s();
        worst_bias = worst_bias
            .max((bias - r.2).abs().max_element())
            .max((sigma - r.3).abs());
        assert_eq!(f.rest(), r.4, "rest at sample {k}");
        assert_eq!(
            f.magnetic_disturbance(),
            r.5,
            "magnetic disturbance at sample {k}"
        );
        rest_changes += usize::from(r.4 != last.0);
        dist_changes += usize::from(r.5 != last.1);
        last = (r.4, r.5);
    }
    eprintln!("parity: 6D {worst6:.1e}, 9D {worst9:.1e}, bias {worst_bias:.1e}");
    assert!(worst6 < 1e-9, "6D {worst6}");
    assert!(worst9 < 1e-9, "9D {worst9}");
    assert!(worst_bias < 1e-9, "bias {worst_bias}");
    // the excerpt exercises both flags, both ways
    assert!(
        rest_changes >= 2 && dist_changes >= 4,
        "{rest_changes} {dist_changes}"
    );
}

#[test]
fn fuse_gives_the_filters_own_orientations_for_samples_on_its_grid() {
    let (samples, reference) = (samples(), reference());
    let options = FusionOptions::default();
    for nine_d in [false, true] {
        let (fused, report) = fuse("imu", &samples, nine_d, Some(RATE_HZ), &options).expect("good");
        assert!(!report.resampled && report.gaps_s.is_empty(), "{report:?}");
        assert_eq!(fused.len(), samples.len());
        let worst = fused
            .iter()
            .zip(&reference)
            .map(|(f, r)| component_diff(f.glob_from_sensor, if nine_d { r.1 } else { r.0 }))
            .fold(0.0, f64::max);
        assert!(worst < 1e-9, "9D {nine_d}: {worst}");
        assert!(fused.iter().zip(&reference).all(|(f, r)| f.rest == r.4));
        if nine_d {
            assert!(
                fused
                    .iter()
                    .zip(&reference)
                    .all(|(f, r)| f.magnetic_disturbance == r.5)
            );
        }
    }
}
