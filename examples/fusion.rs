//! Raw samples to orientations with VQF (`mimu_calib::fusion`), against
//! optical truth: 25 s of BROAD (tests/data/broad: one IMU's gyroscope,
//! accelerometer and magnetometer at 285.7 Hz, with motion capture)
//! through `fuse`, 9D and 6D, and the errors as BROAD defines them over
//! its movement phase (Laidig et al., Data 2021: the error quaternion
//! `q_imu * q_opt^-1` in the world; total, heading and inclination RMSE).
//! The filter starts cold at the excerpt's first sample.
//!
//! ```text
//! cargo run --release --example fusion
//! ```
//!
//! `tools/vqf_accuracy.py` gives the official VQF's figures on the same
//! samples (they are the same: the crate's outputs are within 1e-16 of
//! the official's).

use mimu_calib::fusion::{FusionOptions, RawSample, fuse};
use mimu_calib::glam::{DQuat, DVec3};

const RATE_HZ: f64 = 285.714_285_714_285_7;

fn rows(name: &str) -> Vec<Vec<f64>> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/broad")
        .join(name);
    std::fs::read_to_string(&path)
        .expect("the BROAD excerpt")
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .filter(|f| *f != "imu")
                .map(|f| f.parse().expect("a number"))
                .collect()
        })
        .collect()
}

/// BROAD's RMSE over the movement phase: (total, heading, inclination),
/// degrees.
fn rmse(fused: &[DQuat], truth: &[(DQuat, bool)]) -> (f64, f64, f64) {
    let (mut total, mut heading, mut incl, mut n) = (0.0, 0.0, 0.0, 0.0);
    for (q, (t, moving)) in fused.iter().zip(truth) {
        if !moving {
            continue;
        }
        // the error in the world's coordinates: q_imu * q_opt^-1
        let e = (*q * t.conjugate()).normalize();
        let a = 2.0 * e.w.abs().clamp(0.0, 1.0).acos();
        let h = 2.0 * (e.z / e.w).abs().atan();
        let i = 2.0 * (e.w * e.w + e.z * e.z).sqrt().clamp(0.0, 1.0).acos();
        total += a * a;
        heading += h * h;
        incl += i * i;
        n += 1.0;
    }
    let deg = |s: f64| (s / n).sqrt().to_degrees();
    (deg(total), deg(heading), deg(incl))
}

fn main() -> Result<(), mimu_calib::fusion::FusionError> {
    let samples: Vec<RawSample> = rows("30_disturbed_stationary_magnet_C_25s.csv")
        .into_iter()
        .map(|v| RawSample {
            t_s: v[0],
            acc_m_s2: DVec3::new(v[1], v[2], v[3]),
            gyr_rad_s: DVec3::new(v[4], v[5], v[6]),
            mag: Some(DVec3::new(v[7], v[8], v[9])),
        })
        .collect();
    let truth: Vec<(DQuat, bool)> = rows("30_disturbed_stationary_magnet_C_25s_truth.csv")
        .into_iter()
        .map(|v| {
            (
                DQuat::from_xyzw(v[1], v[2], v[3], v[0]).normalize(),
                v[4] > 0.5,
            )
        })
        .collect();
    let moving = truth.iter().filter(|t| t.1).count();
    println!(
        "BROAD 30_disturbed_stationary_magnet_C, 25 s from 25 s: {} samples, {moving} in motion",
        samples.len()
    );
    let options = FusionOptions::default();
    for nine_d in [true, false] {
        let (fused, report) = fuse("imu", &samples, nine_d, Some(RATE_HZ), &options)?;
        let q: Vec<DQuat> = fused.iter().map(|f| f.glob_from_sensor).collect();
        let (total, heading, incl) = rmse(&q, &truth);
        let rest = fused.iter().filter(|f| f.rest).count();
        let disturbed = fused.iter().filter(|f| f.magnetic_disturbance).count();
        if nine_d {
            println!(
                "VQF 9D: RMSE total {total:.2} deg, heading {heading:.2}, inclination {incl:.2} \
                 (rest {rest} samples, magnetic disturbance {disturbed}; {} steps at {:.4} Hz)",
                report.steps, report.rate_hz
            );
        } else {
            // 6D: the heading is the sensor's own, so only the inclination
            // is comparable
            println!("VQF 6D: RMSE inclination {incl:.2} deg (the heading is its own)");
        }
    }
    Ok(())
}
