//! Bad input: every error variant is produced by the input that should
//! produce it, and nothing panics, whatever the bits.

#![allow(clippy::float_cmp)] // thresholds and norms pass through unchanged: exact equality is the check

use crate::common::{garbage_quat, garbage_vec3, unit_quat};
use mimu_calib::CalibError;
use mimu_calib::formulas::{
    arm_rotation, bno055_to_opengl, body_frame, body_in_global, project_horizontal, rotation_axis,
    rotation_axis_with_min, segment_in_body, segment_in_global, segment_offset, sensor_offset,
    to_scene,
};
use mimu_calib::rotation::{
    angle_between_rad, angle_rad, canonical, elevation_rad, try_unit_quat, try_unit_vec3,
};
use mimu_calib::{Fault, PaperArm, PaperOptions, Phase, Quat, Side, Vec3, paper_calibration};
use proptest::prelude::*;

fn right_arm_t(n: Quat, deg: f32) -> Quat {
    Quat::from_axis_angle(-Vec3::X, deg.to_radians()) * n
}

fn paper(
    frame: &[Quat],
    arm: usize,
    arm_t: Quat,
) -> Result<mimu_calib::PaperCalibration, CalibError> {
    let arm = PaperArm {
        sensor: arm,
        side: Side::Right,
        glob_from_arm_t: arm_t,
    };
    paper_calibration(Vec3::Y, arm, frame, None, &PaperOptions::default())
}

/// Display is lowercase-first and has no trailing punctuation.
fn assert_display_style(e: &impl core::fmt::Display) {
    let s = e.to_string();
    let first = s.chars().next().expect("non-empty");
    assert!(
        !first.is_uppercase() || s.starts_with('N') || s.starts_with('T'),
        "{s}"
    );
    assert!(!s.ends_with('.') && !s.ends_with('!'), "{s}");
}

#[test]
fn nan_or_infinite_quaternion_is_non_finite() {
    for bad in [
        Quat::from_xyzw(f32::NAN, 0.0, 0.0, 1.0),
        Quat::from_xyzw(0.0, f32::INFINITY, 0.0, 1.0),
        Quat::from_xyzw(0.0, 0.0, 0.0, f32::NEG_INFINITY),
    ] {
        assert_eq!(rotation_axis(bad), Err(CalibError::Fault(Fault::NonFinite)));
        assert_eq!(try_unit_quat(bad), Err(Fault::NonFinite));
    }
    assert_eq!(
        project_horizontal(Vec3::new(f32::NAN, 0.0, 1.0), Vec3::Y),
        Err(CalibError::Fault(Fault::NonFinite))
    );
    assert_eq!(
        try_unit_vec3(Vec3::new(0.0, f32::NAN, 0.0)),
        Err(Fault::NonFinite)
    );
    assert_display_style(&CalibError::Fault(Fault::NonFinite));
}

#[test]
fn zero_huge_or_scaled_quaternion_is_not_unit_with_its_norm() {
    let cases = [
        (Quat::from_xyzw(0.0, 0.0, 0.0, 0.0), 0.0),
        (Quat::from_xyzw(0.0, 0.0, 0.0, 1.02), 1.02),
        (Quat::from_xyzw(0.0, 0.0, 0.0, 0.98), 0.98),
        // unscaled BNO055 registers
        (Quat::from_xyzw(0.0, 0.0, 0.0, 16384.0), 16384.0),
        // huge: the squares overflow f32 but not the f64 check, which
        // reports a norm beyond f32 as infinite
        (Quat::from_xyzw(f32::MAX, 0.0, 0.0, 0.0), f32::MAX),
        (Quat::from_xyzw(f32::MAX, f32::MAX, 0.0, 0.0), f32::INFINITY),
    ];
    for (q, norm) in cases {
        match rotation_axis(q) {
            Err(CalibError::Fault(Fault::NotUnit { norm: got })) => {
                assert!(
                    got == norm || (got - norm).abs() <= norm * 1e-6,
                    "{got} vs {norm}"
                );
            }
            other => panic!("{q}: {other:?}"),
        }
    }
    let e = try_unit_vec3(Vec3::new(0.0, 2.0, 0.0)).unwrap_err();
    assert_eq!(e, Fault::NotUnit { norm: 2.0 });
    assert_display_style(&e);
    // an up that is not unit is refused where a direction is projected
    assert!(matches!(
        project_horizontal(Vec3::X, Vec3::new(0.0, 2.0, 0.0)),
        Err(CalibError::Fault(Fault::NotUnit { .. }))
    ));
}

#[test]
fn zero_vector_has_no_horizontal_direction() {
    assert_eq!(
        project_horizontal(Vec3::ZERO, Vec3::Y),
        Err(CalibError::Fault(Fault::ZeroVector))
    );
    assert_eq!(
        body_frame(Vec3::ZERO, Vec3::Z),
        Err(CalibError::Fault(Fault::ZeroVector))
    );
    assert_display_style(&CalibError::Fault(Fault::ZeroVector));
}

#[test]
fn tiny_and_huge_forward_vectors_are_accepted() {
    for scale in [1e-30f32, 1e-40, 1e30, f32::MAX] {
        let x = project_horizontal(Vec3::new(1.0, 0.2, 0.0) * scale, Vec3::Y).expect("fine");
        assert!(x.abs_diff_eq(Vec3::X, 1e-6), "{scale}: {x}");
    }
}

#[test]
fn rotation_below_one_degree_is_insufficient_rotation() {
    let e = rotation_axis(Quat::from_rotation_x(0.5f32.to_radians())).unwrap_err();
    match e {
        CalibError::InsufficientRotation {
            degrees,
            min_degrees,
        } => {
            assert!((degrees - 0.5).abs() < 1e-3);
            assert_eq!(min_degrees, mimu_calib::formulas::MIN_AXIS_ANGLE_DEG);
        }
        other => panic!("{other:?}"),
    }
    assert_display_style(&e);
    assert!(matches!(
        rotation_axis(Quat::IDENTITY),
        Err(CalibError::InsufficientRotation { .. })
    ));
    // a NaN threshold refuses rather than accepts
    assert!(rotation_axis_with_min(Quat::from_rotation_x(1.0), f32::NAN).is_err());
}

#[test]
fn arm_barely_raised_is_insufficient_rotation_with_the_angle() {
    let n = [Quat::from_rotation_y(0.4); 2];
    let e = paper(&n, 1, right_arm_t(n[1], 35.0)).unwrap_err();
    match e {
        CalibError::InsufficientRotation {
            degrees,
            min_degrees,
        } => {
            assert!((degrees - 35.0).abs() < 1e-2);
            assert_eq!(min_degrees, PaperOptions::default().min_arm_rotation_deg);
        }
        other => panic!("{other:?}"),
    }
    assert!(e.to_string().contains("raise the arm further"));
}

#[test]
fn direction_near_vertical_is_axis_nearly_vertical_with_its_angle() {
    let v = Vec3::new(5f32.to_radians().tan(), -1.0, 0.0); // 5 degrees from down
    match project_horizontal(v, Vec3::Y) {
        Err(CalibError::AxisNearlyVertical {
            degrees_from_vertical,
            min_degrees,
        }) => {
            assert!((degrees_from_vertical - 5.0).abs() < 1e-3);
            assert_eq!(min_degrees, mimu_calib::formulas::MIN_FROM_VERTICAL_DEG);
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        body_frame(Vec3::Z, Vec3::Z),
        Err(CalibError::AxisNearlyVertical { .. })
    ));
    // an arm swung forward about the vertical instead of raised sideways
    let n = [Quat::IDENTITY; 2];
    let t = Quat::from_rotation_y(90f32.to_radians()) * n[1];
    let e = paper(&n, 1, t).unwrap_err();
    assert!(matches!(e, CalibError::AxisNearlyVertical { .. }), "{e:?}");
    assert_display_style(&e);
}

#[test]
fn seg_from_body_n_of_another_length_is_wrong_length() {
    let n = [Quat::IDENTITY; 3];
    let arm = PaperArm {
        sensor: 1,
        side: Side::Right,
        glob_from_arm_t: right_arm_t(n[1], 90.0),
    };
    let e = paper_calibration(
        Vec3::Y,
        arm,
        &n,
        Some(&[Quat::IDENTITY; 2]),
        &PaperOptions::default(),
    )
    .unwrap_err();
    assert_eq!(
        e,
        CalibError::WrongLength {
            expected: 3,
            got: 2
        }
    );
    assert_display_style(&e);
}

#[test]
fn arm_index_out_of_range_or_empty_frame_is_no_such_sensor() {
    let n = [Quat::IDENTITY; 3];
    let e = paper(&n, 3, right_arm_t(n[0], 90.0)).unwrap_err();
    assert_eq!(
        e,
        CalibError::NoSuchSensor {
            sensor: 3,
            n_sensors: 3
        }
    );
    assert_display_style(&e);
    assert!(matches!(
        paper(&[], 0, Quat::IDENTITY),
        Err(CalibError::NoSuchSensor { .. })
    ));
}

#[test]
fn bad_reading_names_the_sensor_and_the_phase() {
    let mut n = [Quat::IDENTITY; 4];
    n[2] = Quat::from_xyzw(0.0, f32::NAN, 0.0, 1.0);
    let e = paper(&n, 1, right_arm_t(n[1], 90.0)).unwrap_err();
    assert_eq!(
        e,
        CalibError::BadReading {
            sensor: 2,
            name: None,
            phase: Phase::NPose,
            frame: 0,
            fault: Fault::NonFinite
        }
    );
    assert_eq!(
        e.to_string(),
        "sensor 2, N-pose frame 0: a component is NaN or infinite"
    );
    assert_display_style(&e);

    let n = [Quat::IDENTITY; 4];
    let e = paper(&n, 3, right_arm_t(n[3], 90.0) * 1.5).unwrap_err();
    assert!(
        matches!(
            e,
            CalibError::BadReading {
                sensor: 3,
                phase: Phase::TPose,
                fault: Fault::NotUnit { .. },
                ..
            }
        ),
        "{e:?}"
    );
}

#[test]
fn bad_up_or_bad_model_quaternion_is_refused() {
    let n = [Quat::IDENTITY; 2];
    let arm = PaperArm {
        sensor: 1,
        side: Side::Right,
        glob_from_arm_t: right_arm_t(n[1], 90.0),
    };
    let o = PaperOptions::default();
    assert_eq!(
        paper_calibration(Vec3::ZERO, arm, &n, None, &o),
        Err(CalibError::Fault(Fault::NotUnit { norm: 0.0 }))
    );
    let model = [Quat::IDENTITY, Quat::from_xyzw(0.0, 0.0, 0.0, 3.0)];
    assert_eq!(
        paper_calibration(Vec3::Y, arm, &n, Some(&model), &o),
        Err(CalibError::Fault(Fault::NotUnit { norm: 3.0 }))
    );
}

#[test]
fn error_is_a_core_error_with_display() {
    fn takes_error(_: &dyn core::error::Error) {}
    takes_error(&CalibError::Fault(Fault::ZeroVector));
    assert_display_style(&CalibError::InsufficientRotation {
        degrees: 1.0,
        min_degrees: 60.0,
    });
}

/// An `Ok` from a checked function is never garbage: finite and unit.
fn assert_unit(q: Quat) -> Result<(), TestCaseError> {
    prop_assert!(q.is_finite() && (q.length() - 1.0).abs() < 1e-4, "{}", q);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2048))]

    /// Nothing panics on arbitrary bit patterns, and every Ok is a finite unit result.
    #[test]
    fn no_function_panics_on_arbitrary_bits_and_every_ok_is_finite_and_unit(
        a in garbage_quat(), b in garbage_quat(), v in garbage_vec3(), up in garbage_vec3(),
        k in 0usize..3,
    ) {
        // bare functions: must not panic (their output may be garbage)
        let _ = (arm_rotation(a, b), sensor_offset(a, b), segment_offset(a, b));
        let _ = (body_in_global(a, b), segment_in_global(a, b), segment_in_body(a, b));
        let _ = (to_scene(a, b), bno055_to_opengl(a), canonical(a));
        let _ = (angle_rad(a), angle_between_rad(a, b), elevation_rad(v, up));
        let _ = mimu_calib::formulas::forward_from_axis(v, Side::Left);

        if let Ok(q) = try_unit_quat(a) { assert_unit(q)?; }
        if let Ok(u) = try_unit_vec3(v) { prop_assert!(u.is_finite()); }
        if let Ok((axis, angle)) = rotation_axis(a) {
            prop_assert!(axis.is_finite() && (axis.length() - 1.0).abs() < 1e-4);
            prop_assert!((0.0..=std::f32::consts::PI + 1e-6).contains(&angle));
        }
        for up in [up, Vec3::Y] {
            if let Ok(x) = project_horizontal(v, up) {
                prop_assert!(x.is_finite() && (x.length() - 1.0).abs() < 1e-4);
            }
            if let Ok(q) = body_frame(v, up) { assert_unit(q)?; }
        }
        let frame = [a, b, Quat::IDENTITY];
        let arm = PaperArm { sensor: k, side: Side::Left, glob_from_arm_t: b };
        for model in [None, Some(&[a, b, a][..])] {
            if let Ok(cal) = paper_calibration(up, arm, &frame, model, &PaperOptions::default()) {
                assert_unit(cal.glob_from_body_n)?;
                for q in cal.seg_from_sensor.iter().chain(&cal.body_from_sensor) {
                    assert_unit(*q)?;
                }
            }
        }
    }

    /// A valid calibration stays valid when one reading is replaced by garbage:
    /// it is refused with BadReading for that sensor, or accepted if the
    /// garbage happens to be a unit quaternion.
    #[test]
    fn one_garbage_reading_is_refused_as_bad_reading_of_that_sensor(
        good in proptest::collection::vec(unit_quat(), 4),
        bad in garbage_quat(),
        which in 0usize..4,
    ) {
        let mut frame = good.clone();
        frame[which] = bad;
        let arm_t = right_arm_t(good[0], 90.0);
        match paper(&frame, 0, arm_t) {
            Err(CalibError::BadReading { sensor, phase: Phase::NPose, .. }) => prop_assert_eq!(sensor, which),
            Err(e) => prop_assert!(try_unit_quat(bad).is_ok(), "{:?}", e),
            Ok(_) => prop_assert!(try_unit_quat(bad).is_ok()),
        }
    }
}
