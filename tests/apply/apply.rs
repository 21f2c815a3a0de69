//! The run-time path: `apply` and `apply_batch` against the pure formulas,
//! their input checks, what they write on error, and that they do not
//! allocate.

use crate::common;

use crate::common::{garbage_quat, unit_quat};
use mimu_calib::ApplyError;
use mimu_calib::formulas::{body_in_global, segment_in_body, segment_in_global};
use mimu_calib::glam;
use mimu_calib::rotation::try_unit_quat;
use mimu_calib::sim::{Session, SessionConfig};
use mimu_calib::{Calibration, CalibrationOptions, Error, Fault, Method, Quat};
use proptest::prelude::*;

fn calibration(seed: u64) -> (Session, Calibration) {
    let s = Session::generate(&SessionConfig {
        seed,
        npose_s: 0.5,
        raise_s: 0.5,
        tpose_s: 0.5,
        movement_s: 0.5,
        noise_deg: 0.3,
        ..SessionConfig::default()
    });
    let c = s
        .calibrator(CalibrationOptions::default())
        .expect("valid")
        .finish(Method::Robust)
        .expect("calibrates");
    (s, c)
}

/// The pure formulas, one by one, on the normalised inputs.
fn expected(cal: &Calibration, frame: &[Quat]) -> (Quat, Vec<Quat>, Vec<Quat>) {
    let unit: Vec<Quat> = frame
        .iter()
        .map(|&q| try_unit_quat(q).expect("valid"))
        .collect();
    let r = cal.reference();
    let glob_from_body = body_in_global(unit[r.index()], cal.body_from_sensor(r));
    let glob_from_seg: Vec<Quat> = cal
        .sensors()
        .iter()
        .zip(&unit)
        .map(|(s, &q)| segment_in_global(q, s.seg_from_sensor))
        .collect();
    let body_from_seg = glob_from_seg
        .iter()
        .map(|&g| segment_in_body(glob_from_body, g))
        .collect();
    (glob_from_body, glob_from_seg, body_from_seg)
}

/// Both canonical and within `tol` component by component (either sign
/// when `w` is within `tol` of zero, where the canonical sign is a tie).
fn agree(a: Quat, b: Quat, tol: f32) -> bool {
    let close = |b: Quat| {
        (glam::Vec4::from(a) - glam::Vec4::from(b))
            .abs()
            .max_element()
            <= tol
    };
    a.w >= 0.0 && (close(b) || (a.w.abs() <= tol && close(-b)))
}

/// A frame near the calibration's sensors' readings or anywhere: any
/// rotation, either sign, norm anywhere in the accepted 1 +- 0.009.
fn frame(n: usize) -> impl Strategy<Value = Vec<Quat>> {
    proptest::collection::vec((unit_quat(), 0.991f32..1.009), n)
        .prop_map(|v| v.into_iter().map(|(q, k)| q * k).collect())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// apply = (3.11), (3.12), (3.13) composed from the pure formulas, to
    /// 1e-6 rad of rotation (measured in f64), for random calibrations and
    /// frames (w < 0 and slightly non-unit inputs included); every result
    /// unit and canonical. Seen over 20 000 cases: at most 6e-7 rad; per
    /// component at most 1.1e-6 (two f32 products rounded in another order
    /// on each side, at the tolerance's edge), checked to 2e-6.
    #[test]
    fn apply_equals_the_pure_formulas_composed(seed in 0u64..32, f in frame(10)) {
        let (_, cal) = calibration(seed);
        let mut pose = cal.new_pose();
        cal.apply(&f, &mut pose).expect("valid frame");
        let (gfb, gfs, bfs) = expected(&cal, &f);
        prop_assert!(common::angle_deg(pose.glob_from_body(), gfb).to_radians() < 1e-6);
        prop_assert!(agree(pose.glob_from_body(), gfb, 2e-6), "{} vs {}", pose.glob_from_body(), gfb);
        for i in 0..10 {
            let a = pose.glob_from_seg_all()[i];
            let b = pose.body_from_seg_all()[i];
            prop_assert!(common::angle_deg(a, gfs[i]).to_radians() < 1e-6, "glob_from_seg {}: {} vs {}", i, a, gfs[i]);
            prop_assert!(common::angle_deg(b, bfs[i]).to_radians() < 1e-6, "body_from_seg {}: {} vs {}", i, b, bfs[i]);
            prop_assert!(agree(a, gfs[i], 2e-6), "glob_from_seg {}: {} vs {}", i, a, gfs[i]);
            prop_assert!(agree(b, bfs[i], 2e-6), "body_from_seg {}: {} vs {}", i, b, bfs[i]);
            prop_assert!((a.length() - 1.0).abs() < 1e-6 && (b.length() - 1.0).abs() < 1e-6);
        }
    }

    /// apply_batch writes, for every frame, exactly what apply gives.
    #[test]
    fn apply_batch_equals_apply_frame_by_frame(
        seed in 0u64..32,
        frames in proptest::collection::vec(frame(10), 1..12),
    ) {
        let (_, cal) = calibration(seed);
        let flat: Vec<Quat> = frames.concat();
        let mut out = vec![Quat::NAN; flat.len()];
        cal.apply_batch(&flat, &mut out).expect("valid frames");
        let mut pose = cal.new_pose();
        for (f, frame) in frames.iter().enumerate() {
            cal.apply(frame, &mut pose).expect("valid");
            prop_assert_eq!(&out[f * 10..(f + 1) * 10], pose.body_from_seg_all());
        }
    }

    /// One bad sample anywhere: the error names its frame and sensor; every
    /// frame before it is written, that frame and later ones are untouched.
    #[test]
    fn a_bad_sample_is_named_and_only_frames_before_it_are_written(
        seed in 0u64..8,
        frames in proptest::collection::vec(frame(10), 1..10),
        at in any::<proptest::sample::Index>(),
        bad in garbage_quat(),
    ) {
        prop_assume!(try_unit_quat(bad).is_err());
        let (_, cal) = calibration(seed);
        let mut flat: Vec<Quat> = frames.concat();
        let s = at.index(flat.len());
        flat[s] = bad;
        let sentinel = Quat::from_xyzw(9.0, 9.0, 9.0, 9.0);
        let mut out = vec![sentinel; flat.len()];
        match cal.apply_batch(&flat, &mut out) {
            Err(ApplyError::BadSample { frame, sensor, name: None, fault }) => {
                prop_assert_eq!((frame, sensor), (s / 10, s % 10));
                prop_assert_eq!(Err(fault), try_unit_quat(bad).map(|_| ()));
            }
            other => prop_assert!(false, "{:?}", other),
        }
        let mut pose = cal.new_pose();
        for (f, frame) in frames.iter().enumerate() {
            let got = &out[f * 10..(f + 1) * 10];
            if f < s / 10 {
                cal.apply(frame, &mut pose).expect("valid");
                prop_assert_eq!(got, pose.body_from_seg_all());
            } else {
                prop_assert!(got.iter().all(|&q| q == sentinel), "frame {} was written", f);
            }
        }
        // apply on the bad frame: refused, and the pose keeps its results
        let before = pose.body_from_seg_all().to_vec();
        let bad_frame = &flat[s / 10 * 10..s / 10 * 10 + 10];
        let refused = matches!(cal.apply(bad_frame, &mut pose), Err(ApplyError::BadSample { frame: 0, .. }));
        prop_assert!(refused);
        prop_assert_eq!(pose.body_from_seg_all(), &before[..]);
    }
}

#[test]
fn apply_recovers_every_segment_of_a_simulated_movement() {
    let (s, cal) = calibration(3);
    let mut pose = cal.new_pose();
    let mut worst: f64 = 0.0;
    for k in 0..s.n_frames() {
        cal.apply(s.frame(k), &mut pose).expect("valid");
        worst = worst.max(common::angle_deg(
            pose.glob_from_body(),
            s.truth.glob_from_body[k],
        ));
        for i in 0..10 {
            let truth = s.truth.glob_from_body[k].inverse() * s.truth.glob_from_seg(k)[i];
            worst = worst.max(common::angle_deg(pose.body_from_seg_all()[i], truth));
        }
    }
    // 0.3° noise per sample: each result carries a sample's noise (and the
    // reference's), about 0.4° RMS, well under 2°.
    assert!(worst < 2.0, "{worst}");
}

#[test]
fn wrong_lengths_are_refused_with_expected_and_got() {
    let (_, cal) = calibration(1);
    let mut pose = cal.new_pose();
    assert_eq!(
        cal.apply(&[Quat::IDENTITY; 9], &mut pose),
        Err(ApplyError::WrongLength {
            expected: 10,
            got: 9
        })
    );
    let flat = vec![Quat::IDENTITY; 30];
    let mut out = vec![Quat::IDENTITY; 29];
    assert_eq!(
        cal.apply_batch(&flat, &mut out),
        Err(ApplyError::WrongLength {
            expected: 30,
            got: 29
        })
    );
    let mut out = vec![Quat::IDENTITY; 25];
    assert_eq!(
        cal.apply_batch(&flat[..25], &mut out),
        Err(ApplyError::NotWholeFrames {
            len: 25,
            n_sensors: 10
        })
    );
    // a pose made for a calibration with another number of sensors
    let mut c = mimu_calib::Calibrator::new(mimu_calib::Vec3::Y, CalibrationOptions::default());
    c.add_sensor("pelvis", mimu_calib::Role::Reference)
        .expect("new");
    c.begin(mimu_calib::Phase::NPose);
    c.push(&[Quat::IDENTITY]).expect("valid");
    let one = c
        .finish(Method::Static {
            forward_in_reference: mimu_calib::Vec3::X,
        })
        .expect("ok");
    let mut small = one.new_pose();
    assert_eq!(
        cal.apply(&[Quat::IDENTITY; 10], &mut small),
        Err(ApplyError::WrongLength {
            expected: 10,
            got: 1
        })
    );
    // an empty batch is fine
    assert_eq!(cal.apply_batch(&[], &mut []), Ok(()));
}

#[test]
fn bad_sample_errors_say_which_frame_and_sensor() {
    let (s, cal) = calibration(2);
    let mut flat: Vec<Quat> = s.readings[..50].to_vec();
    flat[37] = Quat::from_xyzw(0.0, 0.0, 0.0, 1.5);
    let mut out = vec![Quat::IDENTITY; 50];
    let e = cal.apply_batch(&flat, &mut out).expect_err("bad");
    assert_eq!(
        e,
        ApplyError::BadSample {
            frame: 3,
            sensor: 7,
            name: None,
            fault: Fault::NotUnit { norm: 1.5 }
        }
    );
    assert_eq!(
        e.to_string(),
        "frame 3, sensor 7: norm 1.5 is not 1 (tolerance 0.01)"
    );
}

/// More sensors than one kernel chunk (32): frames straddle chunks.
#[test]
fn a_calibration_with_forty_sensors_gives_the_pure_formulas_results() {
    let mut c = mimu_calib::Calibrator::new(mimu_calib::Vec3::Z, CalibrationOptions::default());
    for i in 0..40 {
        let role = if i == 5 {
            mimu_calib::Role::Reference
        } else {
            mimu_calib::Role::Segment
        };
        c.add_sensor(&format!("s{i}"), role).expect("new");
    }
    let n_frame: Vec<Quat> = (0..40)
        .map(|i| Quat::from_rotation_z(i as f32 * 0.1) * Quat::from_rotation_x(0.3 * i as f32))
        .collect();
    c.begin(mimu_calib::Phase::NPose);
    c.push(&n_frame).expect("valid");
    let cal = c
        .finish(Method::Static {
            forward_in_reference: mimu_calib::Vec3::X,
        })
        .expect("ok");
    let frames: Vec<Quat> = (0..40 * 7)
        .map(|k| -Quat::from_rotation_y(k as f32 * 0.37) * Quat::from_rotation_x(k as f32 * 0.11))
        .collect();
    let mut out = vec![Quat::IDENTITY; frames.len()];
    cal.apply_batch(&frames, &mut out).expect("valid");
    let mut pose = cal.new_pose();
    for f in 0..7 {
        let frame = &frames[f * 40..(f + 1) * 40];
        cal.apply(frame, &mut pose).expect("valid");
        let (_, _, bfs) = expected(&cal, frame);
        for i in 0..40 {
            assert!(agree(out[f * 40 + i], bfs[i], 2e-6), "{f} {i}");
            assert!(
                common::angle_deg(out[f * 40 + i], bfs[i]).to_radians() < 1e-6,
                "{f} {i}"
            );
            assert_eq!(out[f * 40 + i], pose.body_from_seg_all()[i]);
        }
    }
}

/// No allocation inside `apply` or `apply_batch`: counted by a counting
/// global allocator (the `allocation-counter` crate) around the calls.
#[test]
fn apply_and_apply_batch_do_not_allocate() {
    let (s, cal) = calibration(4);
    let mut pose = cal.new_pose();
    let mut out = vec![Quat::IDENTITY; s.readings.len()];
    let frame = s.frame(3).to_vec();
    let mut bad = frame.clone();
    bad[2] = Quat::NAN;
    let info = allocation_counter::measure(|| {
        for _ in 0..10 {
            cal.apply(&frame, &mut pose).expect("valid");
            cal.apply_batch(&s.readings, &mut out).expect("valid");
            // the error paths too
            let _ = cal.apply(&bad, &mut pose);
            let _ = cal.apply(&frame[..3], &mut pose);
            let _ = cal.apply_batch(&bad, &mut out[..10]);
        }
    });
    assert_eq!(info.count_total, 0, "{info:?}");
    // and the counter does count
    let probe = allocation_counter::measure(|| {
        std::hint::black_box(vec![1u8; 4]);
    });
    assert!(probe.count_total >= 1, "{probe:?}");
}

/// The hot loop returns `Result<(), ApplyError>`: a larger error costs
/// every call (one frame's `apply` went from 53 to 58 ns when a variant
/// with three `String`s made the crate's one error 72 bytes). It stays at
/// most the 56 bytes the umbrella `Error` had when the hot loop returned it.
#[test]
fn the_error_the_hot_loop_returns_stays_at_most_56_bytes() {
    let bytes = size_of::<ApplyError>();
    assert!(bytes <= 56, "{bytes} bytes");
    eprintln!(
        "ApplyError {bytes} bytes, Error {} bytes",
        size_of::<Error>()
    );
}
