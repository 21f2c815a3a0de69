//! Samples are checked before they reach the filter: a NaN would corrupt
//! its state for good. Real magnitudes pass; gaps and jitter are
//! resampled, and said.

use mimu_calib::fusion::{Fusion, FusionError, FusionOptions, RawSample, fuse};
use mimu_calib::glam::{DQuat, DVec3};

fn still(n: usize) -> Vec<RawSample> {
    (0..n)
        .map(|k| RawSample {
            t_s: k as f64 * 0.01,
            gyr_rad_s: DVec3::new(0.0, 0.0, 0.1),
            acc_m_s2: DVec3::new(0.0, 0.0, 9.81),
            mag: Some(DVec3::new(0.0, 20.0, -40.0)),
        })
        .collect()
}

#[test]
fn a_value_or_time_not_finite_or_a_time_back_is_named_by_sensor_and_time() {
    let options = FusionOptions::default();
    type Spoil = fn(&mut RawSample);
    let cases: [(usize, Spoil, &str); 5] = [
        (
            37,
            |s| s.gyr_rad_s.y = f64::NAN,
            "\"r_thigh\" at 0.370000 s: the gyroscope's",
        ),
        (
            38,
            |s| s.acc_m_s2.z = f64::INFINITY,
            "\"r_thigh\" at 0.380000 s: the accelerometer's",
        ),
        (
            39,
            |s| s.mag = Some(DVec3::new(f64::NAN, 0.0, 0.0)),
            "at 0.390000 s: the magnetometer's",
        ),
        (40, |s| s.t_s = f64::NAN, "a sample's time is not finite"),
        (
            41,
            |s| s.t_s = 0.2,
            "at 0.200000 s: the time goes back (the last sample was at 0.400000 s)",
        ),
    ];
    for (k, spoil, said) in cases {
        let mut samples = still(100);
        spoil(&mut samples[k]);
        let e = fuse("r_thigh", &samples, true, None, &options).expect_err("refused");
        assert!(e.to_string().contains(said), "{e}");
    }
    assert_eq!(
        fuse("r_thigh", &[], true, None, &options).unwrap_err(),
        FusionError::NoSamples {
            sensor: "r_thigh".into()
        }
    );
    let one_time: Vec<RawSample> = still(5)
        .into_iter()
        .map(|s| RawSample { t_s: 1.0, ..s })
        .collect();
    assert!(matches!(
        fuse("x", &one_time, true, None, &options),
        Err(FusionError::BadRate { .. })
    ));
    assert!(matches!(
        fuse("x", &still(5), true, Some(-1.0), &options),
        Err(FusionError::BadRate { .. })
    ));
    let bad = FusionOptions {
        tau_acc_s: 0.0,
        ..options
    };
    assert!(matches!(
        Fusion::new("x", 100.0, &bad),
        Err(FusionError::BadOption {
            name: "tau_acc_s",
            ..
        })
    ));
}

#[test]
fn a_refused_sample_leaves_the_filter_as_if_it_never_came() {
    let options = FusionOptions::default();
    let samples = still(300);
    let (mut a, mut b) = (
        Fusion::new("x", 100.0, &options).expect("rate"),
        Fusion::new("x", 100.0, &options).expect("rate"),
    );
    for (k, s) in samples.iter().enumerate() {
        a.update(s.t_s, s.gyr_rad_s, s.acc_m_s2, s.mag)
            .expect("good");
        if k == 150 {
            let nan = DVec3::new(f64::NAN, 0.0, 0.0);
            assert!(b.update(s.t_s, nan, s.acc_m_s2, s.mag).is_err());
            assert!(b.update(s.t_s, s.gyr_rad_s, nan, s.mag).is_err());
        }
        b.update(s.t_s, s.gyr_rad_s, s.acc_m_s2, s.mag)
            .expect("good");
    }
    assert_eq!(a.quat_9d(), b.quat_9d());
    assert_eq!(a.bias_rad_s(), b.bias_rad_s());
}

#[test]
fn real_magnitudes_pass_16_g_and_21_rad_s() {
    let mut samples = still(500);
    for s in &mut samples[200..210] {
        s.acc_m_s2 = DVec3::new(16.0 * 9.81, -9.0, 30.0);
        s.gyr_rad_s = DVec3::new(21.0, -21.0, 5.0);
    }
    let (fused, _) =
        fuse("wrist", &samples, true, None, &FusionOptions::default()).expect("real data");
    assert!(
        fused
            .iter()
            .all(|f| f.glob_from_sensor.is_finite() && f.glob_from_sensor.is_normalized())
    );
}

#[test]
fn jittered_times_and_a_gap_are_resampled_onto_the_rate_and_said() {
    // a steady turn about up, 0.5 rad/s, at 100 Hz with 1 ms of jitter and
    // 0.3 s missing
    let w = 0.5;
    let mut samples: Vec<RawSample> = (0..3000)
        .filter(|k| !(1000..1030).contains(k))
        .map(|k| {
            let jitter = [0.0, 0.001, -0.0008, 0.0005][k % 4];
            RawSample {
                t_s: k as f64 * 0.01 + jitter,
                gyr_rad_s: DVec3::new(0.0, 0.0, w),
                acc_m_s2: DVec3::new(0.0, 0.0, 9.81),
                mag: None,
            }
        })
        .collect();
    samples.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
    let (fused, report) =
        fuse("shank", &samples, false, None, &FusionOptions::default()).expect("good");
    assert!(report.resampled);
    assert!((report.rate_hz - 100.0).abs() < 0.05, "{}", report.rate_hz);
    assert_eq!(report.gaps_s.len(), 1, "{:?}", report.gaps_s);
    let (a, b) = report.gaps_s[0];
    assert!(
        (a - 9.99).abs() < 0.002 && (b - 10.3).abs() < 0.002,
        "{a} {b}"
    );
    assert_eq!(fused.len(), samples.len());
    // before the gap, the heading turned as the gyroscope says, at each
    // sample's own time (VQF's estimate after a sample has integrated it
    // over one step, 10 ms)
    for (s, f) in samples.iter().zip(&fused).take(900).skip(10) {
        let truth = DQuat::from_rotation_z(w * (s.t_s - samples[0].t_s + 0.01));
        let e = f.glob_from_sensor.angle_between(truth).to_degrees();
        assert!(e < 0.05, "at {} s: {e} deg", s.t_s);
    }
}
