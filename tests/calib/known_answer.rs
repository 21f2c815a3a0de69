//! Known answers: noiseless simulated sessions with known heading, mounting
//! and raise-plane tilt are recovered by the paper's pipeline.

#![allow(clippy::needless_range_loop)] // sensor i of several parallel slices

use crate::common;

use crate::common::{ARMS, angle_deg, calibrate_paper, world_up};
use approx::assert_abs_diff_eq;
use mimu_calib::formulas::{body_in_global, segment_in_body, segment_in_global, to_scene};
use mimu_calib::sim::{Mounting, N_SEGMENTS, PELVIS, Session, SessionConfig};
use mimu_calib::{Quat, Vec3};
use proptest::prelude::*;

/// Recovery to 0.01 degree: what f32 arithmetic allows with a wide margin
/// (the errors seen are below 0.001 degree).
const TOL_DEG: f64 = 0.01;

fn noiseless(seed: u64, up_glob: Vec3, tilt_deg: f32) -> SessionConfig {
    SessionConfig {
        seed,
        up_glob,
        raise_tilt_deg: tilt_deg,
        ..SessionConfig::default()
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// heading and every seg_from_sensor recovered within 0.01 degree, for
    /// random heading, mounting and raise-plane tilt, both arms, any up.
    #[test]
    fn paper_pipeline_recovers_heading_and_mounting_for_any_tilt_side_and_up(
        seed in any::<u64>(),
        up_glob in world_up(),
        tilt_deg in -60.0f32..60.0,
        arm in 0usize..2,
    ) {
        let session = Session::generate(&noiseless(seed, up_glob, tilt_deg));
        let (sensor, side) = ARMS[arm];
        let cal = calibrate_paper(&session, sensor, side, None).expect("calibrates");
        let truth = &session.truth;
        prop_assert!(angle_deg(cal.glob_from_body_n, truth.glob_from_body_n) < TOL_DEG);
        for i in 0..N_SEGMENTS {
            let err = angle_deg(cal.seg_from_sensor[i], truth.seg_from_sensor[i]);
            prop_assert!(err < TOL_DEG, "sensor {i}: {err} degrees");
        }
        // The tilt only adds a vertical part to the axis: it is what is reported.
        prop_assert!((f64::from(cal.forward_elevation_deg) - f64::from(tilt_deg)).abs() < 0.01);
        prop_assert!((cal.arm_rotation_deg - 90.0).abs() < 0.01);
    }

    /// (3.10) with a model whose segment frames are not the body frame in
    /// N-pose: seg_from_sensor = seg_from_body(N) * body_from_sensor is
    /// still the true mounting.
    #[test]
    fn paper_pipeline_recovers_mounting_for_segments_not_aligned_with_the_body(
        seed in any::<u64>(),
        up_glob in world_up(),
        seg_from_body_n in proptest::array::uniform10(common::unit_quat()),
    ) {
        let session = Session::generate(&SessionConfig {
            seg_from_body_n,
            ..noiseless(seed, up_glob, 10.0)
        });
        let truth = &session.truth;
        for (sensor, side) in ARMS {
            let cal = calibrate_paper(&session, sensor, side, Some(&truth.seg_from_body_n))
                .expect("calibrates");
            for i in 0..N_SEGMENTS {
                prop_assert!(angle_deg(cal.seg_from_sensor[i], truth.seg_from_sensor[i]) < TOL_DEG);
            }
        }
    }

    /// (3.11)-(3.13) on every frame of the session, the movement (with its
    /// trunk turns) included, give the true
    /// body_from_seg = glob_from_body^-1 * glob_from_seg, and (3.11) gives
    /// the true body frame.
    #[test]
    fn formulas_3_11_to_3_13_give_true_body_from_seg_on_every_frame(
        seed in any::<u64>(),
        up_glob in world_up(),
        tilt_deg in -30.0f32..30.0,
    ) {
        let session = Session::generate(&SessionConfig {
            movement_s: 2.0,
            ..noiseless(seed, up_glob, tilt_deg)
        });
        let truth = &session.truth;
        let cal = calibrate_paper(&session, ARMS[0].0, ARMS[0].1, None).expect("calibrates");
        for k in (0..session.n_frames()).step_by(7) {
            let frame = session.frame(k);
            let glob_from_body = body_in_global(frame[PELVIS], cal.body_from_sensor[PELVIS]);
            prop_assert!(angle_deg(glob_from_body, truth.glob_from_body[k]) < TOL_DEG);
            for i in 0..N_SEGMENTS {
                let glob_from_seg = segment_in_global(frame[i], cal.seg_from_sensor[i]);
                prop_assert!(angle_deg(glob_from_seg, truth.glob_from_seg(k)[i]) < TOL_DEG);
                let body_from_seg = segment_in_body(glob_from_body, glob_from_seg);
                let expected = truth.glob_from_body[k].inverse() * truth.glob_from_seg(k)[i];
                prop_assert!(angle_deg(body_from_seg, expected) < TOL_DEG);
            }
        }
    }
}

/// A case worked by hand, independent of the simulator: a y-up world, the
/// person facing -z (heading +90 degrees about y), sensors aligned with
/// their segments. Raising the right arm 90 degrees sideways turns it about
/// the body's backward axis, +z in the world; so D's axis is +z, the
/// forward axis is -z, and the body frame's columns are forward (0,0,-1),
/// up (0,1,0) and right cross(forward, up) = (1,0,0).
#[test]
fn right_arm_raised_facing_minus_z_gives_forward_minus_z_and_right_plus_x() {
    let glob_from_body = Quat::from_rotation_y(std::f32::consts::FRAC_PI_2);
    assert_abs_diff_eq!(glob_from_body * Vec3::X, -Vec3::Z, epsilon = 1e-6); // facing -z
    let n_frame = [glob_from_body; 3];
    let arm_t = Quat::from_axis_angle(Vec3::Z, std::f32::consts::FRAC_PI_2) * glob_from_body;
    let arm = mimu_calib::PaperArm {
        sensor: 1,
        side: mimu_calib::Side::Right,
        glob_from_arm_t: arm_t,
    };
    let cal = mimu_calib::paper_calibration(
        Vec3::Y,
        arm,
        &n_frame,
        None,
        &mimu_calib::PaperOptions::default(),
    )
    .expect("calibrates");
    let g = cal.glob_from_body_n;
    assert_abs_diff_eq!(g * Vec3::X, -Vec3::Z, epsilon = 1e-6);
    assert_abs_diff_eq!(g * Vec3::Y, Vec3::Y, epsilon = 1e-6);
    assert_abs_diff_eq!(g * Vec3::Z, Vec3::X, epsilon = 1e-6);
    for offset in &cal.seg_from_sensor {
        assert!(angle_deg(*offset, Quat::IDENTITY) < 1e-4);
    }
}

/// The same by hand for the left arm in a z-up (BNO055) world, facing
/// north (+y): the left arm turns about the forward axis, +y.
#[test]
fn left_arm_raised_facing_north_in_z_up_world_gives_forward_north_and_right_east() {
    // Body x (forward) -> +y (north), body y (up) -> +z, body z (right) -> +x (east).
    let glob_from_body = Quat::from_mat3(&mimu_calib::Mat3::from_cols(Vec3::Y, Vec3::Z, Vec3::X));
    let mount = Quat::from_rotation_x(0.7);
    let n = glob_from_body * mount;
    let arm_t = Quat::from_axis_angle(Vec3::Y, 85f32.to_radians()) * n;
    let arm = mimu_calib::PaperArm {
        sensor: 0,
        side: mimu_calib::Side::Left,
        glob_from_arm_t: arm_t,
    };
    let cal = mimu_calib::paper_calibration(
        Vec3::Z,
        arm,
        &[n],
        None,
        &mimu_calib::PaperOptions::default(),
    )
    .expect("calibrates");
    assert_abs_diff_eq!(cal.glob_from_body_n * Vec3::X, Vec3::Y, epsilon = 1e-6);
    assert_abs_diff_eq!(cal.glob_from_body_n * Vec3::Z, Vec3::X, epsilon = 1e-6);
    assert!(angle_deg(cal.seg_from_sensor[0], mount) < 1e-3);
    assert!((cal.arm_rotation_deg - 85.0).abs() < 1e-3);
}

/// (4.2): in the scene frame the figure starts facing +x with y up, whatever
/// its heading in the world.
#[test]
fn to_scene_of_the_n_pose_body_frame_is_identity_for_any_heading() {
    for seed in 0..20 {
        let session = Session::generate(&SessionConfig {
            seed,
            mounting: Mounting::Random,
            up_glob: Vec3::Z,
            ..SessionConfig::default()
        });
        let cal = calibrate_paper(&session, ARMS[1].0, ARMS[1].1, None).expect("calibrates");
        let frame = session.frame(0);
        let glob_from_body = body_in_global(frame[PELVIS], cal.body_from_sensor[PELVIS]);
        assert!(
            angle_deg(
                to_scene(cal.glob_from_body_n, glob_from_body),
                Quat::IDENTITY
            ) < TOL_DEG
        );
    }
}

/// The paper's method takes the trunk's turn during the raise for part of
/// the arm's rotation: with a 20 degree turn its heading is off by degrees.
/// (Trunk compensation, which removes this, is not the paper's.)
#[test]
fn paper_pipeline_heading_is_biased_by_a_trunk_turn_during_the_raise() {
    let session = Session::generate(&SessionConfig {
        trunk_turn_deg: 20.0,
        ..noiseless(5, Vec3::Y, 0.0)
    });
    let cal = calibrate_paper(&session, ARMS[0].0, ARMS[0].1, None).expect("calibrates");
    let err = angle_deg(cal.glob_from_body_n, session.truth.glob_from_body_n);
    assert!(err > 2.0, "heading error {err} degrees");
}

/// The same recovery, enumerated rather than sampled, so that both arm
/// sides in both the y-up and the z-up world are always covered.
#[test]
fn paper_pipeline_recovers_truth_for_both_sides_in_y_up_and_z_up_worlds() {
    let mut worst: f64 = 0.0;
    for up_glob in [Vec3::Y, Vec3::Z] {
        for (sensor, side) in ARMS {
            for seed in 0..25u64 {
                #[allow(clippy::cast_precision_loss)]
                let tilt_deg = -30.0 + 2.5 * seed as f32;
                let session = Session::generate(&noiseless(seed, up_glob, tilt_deg));
                let cal = calibrate_paper(&session, sensor, side, None).expect("calibrates");
                let truth = &session.truth;
                worst = worst.max(angle_deg(cal.glob_from_body_n, truth.glob_from_body_n));
                for i in 0..N_SEGMENTS {
                    worst = worst.max(angle_deg(cal.seg_from_sensor[i], truth.seg_from_sensor[i]));
                }
            }
        }
    }
    // seen: 2e-5 degree
    assert!(worst < TOL_DEG, "worst error {worst} degrees");
}
