//! ISB joint angles: known rotations decompose back to their angles, the
//! signs mean what the clinic means on both sides, left mirrors right, and
//! a simulated movement gives the angles it was built from.

use crate::common;

use crate::common::{garbage_quat, unit_quat};
use mimu_calib::glam::EulerRot;
use mimu_calib::joints::{
    CardanAngles, anatomical_pronation_deg, ankle_angles, elbow_angles, hip_angles, knee_angles,
    lumbar_angles, shoulder_angles, shoulder_angles_xzy, shoulder_angles_zxy,
};
use mimu_calib::sim::{
    L_FOREARM, L_SHANK, L_THIGH, L_UPPER_ARM, PELVIS, R_FOREARM, R_SHANK, R_THIGH, R_UPPER_ARM,
    Session, SessionConfig, THORAX,
};
use mimu_calib::skeleton::SkeletonError;
use mimu_calib::{CalibrationOptions, Mat3, Method, Quat, Side, Vec3};
use proptest::prelude::*;

fn rad(d: f32) -> f32 {
    d.to_radians()
}

/// The mirror through the sagittal plane, as matrices: S R S with
/// S = diag(1, 1, -1), independent of the crate's quaternion shortcut.
fn mirror(q: Quat) -> Quat {
    let s = Mat3::from_diagonal(Vec3::new(1.0, 1.0, -1.0));
    Quat::from_mat3(&(s * Mat3::from_quat(q) * s))
}

fn close(a: f32, b: f32) -> bool {
    (a - b).abs() < 2e-3
}

fn cardan_close(got: CardanAngles, want: [f32; 3]) -> bool {
    close(got.flexion_deg, want[0])
        && close(got.abduction_deg, want[1])
        && close(got.internal_rotation_deg, want[2])
        && !got.gimbal_lock
}

// ---- clinical meaning, built from physical motions, not from the formulas ----

#[test]
fn hip_signs_mean_what_they_say_on_both_sides() {
    // Abduction moves the thigh outward: the right one toward +z, the left toward -z.
    let right_out = Quat::from_axis_angle(-Vec3::X, rad(20.0));
    assert!((right_out * -Vec3::Y).z > 0.0);
    assert!(close(
        hip_angles(right_out, Side::Right).abduction_deg,
        20.0
    ));
    let left_out = Quat::from_axis_angle(Vec3::X, rad(20.0));
    assert!((left_out * -Vec3::Y).z < 0.0);
    assert!(close(hip_angles(left_out, Side::Left).abduction_deg, 20.0));
    // Internal rotation turns the knee (anterior) inward: right toward -z.
    let right_in = Quat::from_rotation_y(rad(15.0));
    assert!((right_in * Vec3::X).z < 0.0);
    assert!(close(
        hip_angles(right_in, Side::Right).internal_rotation_deg,
        15.0
    ));
    assert!(close(
        hip_angles(right_in.inverse(), Side::Left).internal_rotation_deg,
        15.0
    ));
    // Flexion swings the thigh forward, on both sides.
    let forward = Quat::from_rotation_z(rad(40.0));
    assert!((forward * -Vec3::Y).x > 0.0);
    for side in [Side::Left, Side::Right] {
        assert!(cardan_close(hip_angles(forward, side), [40.0, 0.0, 0.0]));
    }
}

#[test]
fn knee_elbow_and_lumbar_flexion_are_positive_the_clinical_way() {
    let shank_back = Quat::from_rotation_z(rad(-70.0));
    assert!((shank_back * -Vec3::Y).x < 0.0);
    let forearm_forward = Quat::from_rotation_z(rad(100.0));
    assert!((forearm_forward * -Vec3::Y).x > 0.0);
    for side in [Side::Left, Side::Right] {
        assert!(cardan_close(
            knee_angles(shank_back, side),
            [70.0, 0.0, 0.0]
        ));
        assert!(cardan_close(
            elbow_angles(forearm_forward, side),
            [100.0, 0.0, 0.0]
        ));
    }
    let bend_forward = Quat::from_rotation_z(rad(-25.0));
    assert!((bend_forward * Vec3::Y).x > 0.0);
    assert!(cardan_close(lumbar_angles(bend_forward), [25.0, 0.0, 0.0]));
    let bend_right = Quat::from_rotation_x(rad(10.0));
    assert!((bend_right * Vec3::Y).z > 0.0);
    assert!(close(lumbar_angles(bend_right).abduction_deg, 10.0));
    let turn_left = Quat::from_rotation_y(rad(30.0));
    assert!((turn_left * Vec3::X).z < 0.0); // facing toward the left
    assert!(close(lumbar_angles(turn_left).internal_rotation_deg, 30.0));
    // Pronation turns the right palm (facing -z in N-pose) backward (-x).
    let pronate = Quat::from_rotation_y(rad(60.0));
    assert!((pronate * -Vec3::Z).x < 0.0);
    assert!(close(
        elbow_angles(pronate, Side::Right).internal_rotation_deg,
        60.0
    ));
    assert!(close(
        elbow_angles(pronate.inverse(), Side::Left).internal_rotation_deg,
        60.0
    ));
}

#[test]
fn shoulder_plane_and_elevation_mean_abduction_and_forward_flexion() {
    // T-pose: both arms raised 90 degrees sideways, in the frontal plane (plane 0).
    let right_t = Quat::from_axis_angle(-Vec3::X, rad(90.0));
    assert!((right_t * -Vec3::Y).abs_diff_eq(Vec3::Z, 1e-6));
    let left_t = Quat::from_axis_angle(Vec3::X, rad(90.0));
    for (q, side) in [(right_t, Side::Right), (left_t, Side::Left)] {
        let a = shoulder_angles(q, side);
        assert!(
            close(a.elevation_deg, 90.0) && close(a.plane_of_elevation_deg, 0.0),
            "{a:?}"
        );
        assert!(close(a.internal_rotation_deg, 0.0) && !a.gimbal_lock);
    }
    // Forward flexion to 60 degrees: plane 90 on both sides.
    let forward = Quat::from_rotation_z(rad(60.0));
    for side in [Side::Left, Side::Right] {
        let a = shoulder_angles(forward, side);
        assert!(
            close(a.elevation_deg, 60.0) && close(a.plane_of_elevation_deg, 90.0),
            "{a:?}"
        );
    }
}

#[test]
fn zxy_gimbal_lock_puts_the_whole_turn_into_flexion() {
    // 90 degrees of the middle turn: the hip's flexion and rotation turn
    // about one axis; 40 of flexion and 25 of rotation come out as one
    // angle, 40 + 25 or 40 - 25 by the sign of the middle turn, and 0
    let zxy = |x_deg: f32| {
        Quat::from_rotation_z(rad(40.0))
            * Quat::from_rotation_x(rad(x_deg))
            * Quat::from_rotation_y(rad(25.0))
    };
    for (x_deg, flexion, abduction) in [(90.0, 65.0, -90.0), (-90.0, 15.0, 90.0)] {
        let a = hip_angles(zxy(x_deg), Side::Right);
        assert!(a.gimbal_lock, "{a:?}");
        assert!(
            (a.flexion_deg - flexion).abs() < 0.1 && a.internal_rotation_deg.abs() < 0.1,
            "{a:?}"
        );
        assert!((a.abduction_deg - abduction).abs() < 0.1, "{a:?}");
    }
}

#[test]
fn shoulder_gimbal_lock_puts_the_whole_turn_into_rotation() {
    // The arm hanging, turned 25 degrees internally (right humerus: anterior toward -z).
    let twist = Quat::from_rotation_y(rad(25.0));
    let a = shoulder_angles(twist, Side::Right);
    assert!(a.gimbal_lock && a.plane_of_elevation_deg == 0.0, "{a:?}");
    assert!(close(a.internal_rotation_deg, 25.0), "{a:?}");
    // Barely raised (3 degrees in plane 40 with 10 of rotation): flagged; the
    // turn about the humerus is plane + rotation.
    let q = mirror(Quat::from_euler(
        EulerRot::YXY,
        rad(-40.0),
        rad(3.0),
        rad(-10.0),
    ));
    let a = shoulder_angles(q, Side::Right);
    assert!(
        a.gimbal_lock && (a.internal_rotation_deg - 50.0).abs() < 0.2,
        "{a:?}"
    );
    assert!(a.elevation_deg.is_finite());
}

// ---- round trips and symmetry ----

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1024))]

    /// Rotations built from the documented sequence decompose back to the
    /// same angles, per joint and side.
    #[test]
    fn cardan_joints_decompose_back_to_the_angles_they_were_built_from(
        flex in -120.0f32..120.0, abd in -60.0f32..60.0, rot in -80.0f32..80.0,
    ) {
        let build = |a: f32, b: f32, c: f32| Quat::from_euler(EulerRot::ZXY, rad(a), rad(b), rad(c));
        for side in [Side::Right, Side::Left] {
            let as_side = |q: Quat| if side == Side::Right { q } else { mirror(q) };
            prop_assert!(cardan_close(hip_angles(as_side(build(flex, -abd, rot)), side), [flex, abd, rot]));
            prop_assert!(cardan_close(knee_angles(as_side(build(-flex, -abd, rot)), side), [flex, abd, rot]));
            prop_assert!(cardan_close(elbow_angles(as_side(build(flex, -abd, rot)), side), [flex, abd, rot]));
        }
        prop_assert!(cardan_close(lumbar_angles(build(-flex, abd, rot)), [flex, abd, rot]));
    }

    #[test]
    fn shoulder_decomposes_back_to_plane_elevation_and_rotation(
        plane in -90.0f32..170.0, elevation in 6.0f32..174.0, rot in -170.0f32..170.0,
    ) {
        let left = Quat::from_euler(EulerRot::YXY, rad(-plane), rad(elevation), rad(-rot));
        for (q, side) in [(left, Side::Left), (mirror(left), Side::Right)] {
            let a = shoulder_angles(q, side);
            prop_assert!(close(a.plane_of_elevation_deg, plane), "{:?}", a);
            prop_assert!(close(a.elevation_deg, elevation), "{:?}", a);
            prop_assert!(close(a.internal_rotation_deg, rot), "{:?}", a);
            prop_assert!(!a.gimbal_lock);
        }
    }

    /// Left mirrors right: a left joint's angles equal the right joint's for
    /// the mirrored rotation.
    #[test]
    fn left_angles_equal_right_angles_of_the_mirrored_rotation(q in unit_quat()) {
        let m = mirror(q);
        let pairs = [
            (hip_angles(q, Side::Right), hip_angles(m, Side::Left)),
            (knee_angles(q, Side::Right), knee_angles(m, Side::Left)),
            (elbow_angles(q, Side::Right), elbow_angles(m, Side::Left)),
        ];
        for (r, l) in pairs {
            prop_assert!(close(r.flexion_deg, l.flexion_deg) || r.gimbal_lock);
            prop_assert!(close(r.abduction_deg, l.abduction_deg) || r.gimbal_lock);
        }
        let (r, l) = (shoulder_angles(q, Side::Right), shoulder_angles(m, Side::Left));
        prop_assert!(close(r.elevation_deg, l.elevation_deg));
        let (r, l) = (ankle_angles(q, Side::Right), ankle_angles(m, Side::Left));
        prop_assert!(r.gimbal_lock || (close(r.dorsiflexion_deg, l.dorsiflexion_deg)
            && close(r.inversion_deg, l.inversion_deg)
            && close(r.internal_rotation_deg, l.internal_rotation_deg)));
    }

    /// The ankle's documented sequence, Rz(dorsiflexion) Rx(inversion)
    /// Ry(internal rotation) on the right (mirrored on the left),
    /// decomposes back to the angles it was built from.
    #[test]
    fn ankle_decomposes_back_to_the_angles_it_was_built_from(
        dorsi in -50.0f32..30.0, inv in -30.0f32..40.0, rot in -40.0f32..40.0,
    ) {
        let right = Quat::from_euler(EulerRot::ZXY, rad(dorsi), rad(inv), rad(rot));
        for (q, side) in [(right, Side::Right), (mirror(right), Side::Left)] {
            let a = ankle_angles(q, side);
            prop_assert!(close(a.dorsiflexion_deg, dorsi) && close(a.inversion_deg, inv)
                && close(a.internal_rotation_deg, rot) && !a.gimbal_lock, "{:?}", a);
        }
    }

    /// No input makes a joint function panic.
    #[test]
    fn no_quaternion_makes_the_joint_functions_panic(q in garbage_quat()) {
        let _ = (lumbar_angles(q), hip_angles(q, Side::Left), knee_angles(q, Side::Right));
        let _ = (elbow_angles(q, Side::Left), shoulder_angles(q, Side::Right));
        let _ = ankle_angles(q, Side::Left);
    }
}

/// The ankle's signs from what the foot does, not from the formula: each
/// motion built from its geometric description, on both feet (z is the
/// body's right for both; the other foot is toward -z for the right foot
/// and +z for the left).
#[test]
fn ankle_signs_follow_the_clinical_conventions_on_both_sides() {
    let deg = 12.0;
    // the foot frame: x to the toes, y up, z to the right
    // the turn that takes unit `from` by `deg` toward the perpendicular `to`
    let turn = |from: Vec3, to: Vec3| {
        Quat::from_rotation_arc(from, from * rad(deg).cos() + to * rad(deg).sin())
    };
    for side in [Side::Right, Side::Left] {
        let medial = if side == Side::Right {
            -Vec3::Z
        } else {
            Vec3::Z
        };
        // toes up: x toward y
        let dorsi = ankle_angles(turn(Vec3::X, Vec3::Y), side);
        // sole toward the other foot: the sole's normal (-y) toward medial
        let inversion = ankle_angles(turn(-Vec3::Y, medial), side);
        // toes toward the other foot: x toward medial
        let internal = ankle_angles(turn(Vec3::X, medial), side);
        assert!(close(dorsi.dorsiflexion_deg, deg), "{side:?} {dorsi:?}");
        assert!(
            close(inversion.inversion_deg, deg),
            "{side:?} {inversion:?}"
        );
        assert!(
            close(internal.internal_rotation_deg, deg),
            "{side:?} {internal:?}"
        );
        for a in [dorsi, inversion, internal] {
            let nonzero = [a.dorsiflexion_deg, a.inversion_deg, a.internal_rotation_deg]
                .iter()
                .filter(|v| v.abs() > 1e-3)
                .count();
            assert_eq!(nonzero, 1, "{side:?} {a:?}");
        }
    }
}

/// A whole simulated session: the angles from the calibrated sensors equal
/// those of the simulator's true segments to 0.01 degree at every frame;
/// and the walking the simulator built (hips, knees and elbows turning only
/// about the mediolateral axis) shows as flexion alone: abduction and
/// rotation stay at zero, knee flexion never goes negative, and the hips
/// and knees move through tens of degrees.
#[test]
fn a_simulated_movement_gives_the_angles_it_was_built_from() {
    let s = Session::generate(&SessionConfig {
        movement_s: 4.0,
        ..SessionConfig::default()
    });
    let cal = s
        .calibrator(CalibrationOptions::default())
        .expect("valid")
        .finish(Method::Robust)
        .expect("calibrates");
    let mut pose = cal.new_pose();
    let (mut hip_range, mut knee_max): (f32, f32) = (0.0, 0.0);
    let (mut hip_min, mut hip_max) = (f32::MAX, f32::MIN);
    for k in s.phases.movement.clone() {
        cal.apply(s.frame(k), &mut pose).expect("valid");
        let est = pose.glob_from_seg_all();
        let truth = s.truth.glob_from_seg(k);
        let rel = |g: &[Quat], p: usize, c: usize| g[p].inverse() * g[c];
        for (g, is_truth) in [(est, false), (truth, true)] {
            let hip = hip_angles(rel(g, PELVIS, R_THIGH), Side::Right);
            let knee = knee_angles(rel(g, R_THIGH, R_SHANK), Side::Right);
            let l_knee = knee_angles(rel(g, L_THIGH, L_SHANK), Side::Left);
            let elbow = elbow_angles(rel(g, R_UPPER_ARM, R_FOREARM), Side::Right);
            let l_elbow = elbow_angles(rel(g, L_UPPER_ARM, L_FOREARM), Side::Left);
            if is_truth {
                for a in [hip, knee, l_knee, elbow, l_elbow] {
                    assert!(
                        a.abduction_deg.abs() < 0.01 && a.internal_rotation_deg.abs() < 0.01,
                        "{a:?}"
                    );
                }
                assert!(knee.flexion_deg > -0.01 && l_knee.flexion_deg > -0.01);
                hip_min = hip_min.min(hip.flexion_deg);
                hip_max = hip_max.max(hip.flexion_deg);
                knee_max = knee_max.max(knee.flexion_deg);
            }
        }
        // estimate and truth agree
        for (p, c, side) in [
            (PELVIS, R_THIGH, Side::Right),
            (PELVIS, L_THIGH, Side::Left),
            (R_THIGH, R_SHANK, Side::Right),
        ] {
            let e = hip_angles(rel(est, p, c), side);
            let t = hip_angles(rel(truth, p, c), side);
            assert!(close(e.flexion_deg, t.flexion_deg) && close(e.abduction_deg, t.abduction_deg));
        }
        // the shoulders: elevation (the other two are ill-defined near the
        // hanging arm's gimbal lock, where the walking keeps them)
        for (c, side) in [(R_UPPER_ARM, Side::Right), (L_UPPER_ARM, Side::Left)] {
            let e = shoulder_angles(rel(est, THORAX, c), side);
            let t = shoulder_angles(rel(truth, THORAX, c), side);
            assert!(close(e.elevation_deg, t.elevation_deg), "{e:?} {t:?}");
        }
        let e = lumbar_angles(rel(est, PELVIS, THORAX));
        let t = lumbar_angles(rel(truth, PELVIS, THORAX));
        assert!(close(e.flexion_deg, t.flexion_deg));
    }
    hip_range = hip_range.max(hip_max - hip_min);
    assert!(hip_range > 20.0, "hip flexion range {hip_range}");
    assert!(knee_max > 15.0, "knee flexion max {knee_max}");
}

/// The whole ten-link set from a solved skeleton equals the joint functions
/// applied to each segment's `parent_from_child`, and refuses a skeleton
/// without the ten-link names.
#[test]
fn ten_link_angles_collect_every_joint_of_the_model() {
    use mimu_calib::joints::TenLinkAngles;
    use mimu_calib::skeleton::{SegmentSpec, Skeleton, SkeletonBuilder};
    let s = Session::generate(&SessionConfig {
        movement_s: 2.0,
        ..SessionConfig::default()
    });
    let cal = common::robust(&s);
    let pairs = common::all_sensors();
    let rig = Skeleton::paper_ten_link()
        .bind(&cal, &pairs)
        .expect("binds");
    let (mut pose, mut body) = (cal.new_pose(), rig.new_skeleton_pose());
    cal.apply(s.frame(s.phases.movement.end - 1), &mut pose)
        .expect("valid");
    rig.solve(&pose, Vec3::ZERO, &mut body).expect("same rig");
    let a = TenLinkAngles::from_pose(rig.skeleton(), &body).expect("ten-link names");
    assert_eq!(
        a.r_knee,
        knee_angles(body.parent_from_child[R_SHANK], Side::Right)
    );
    assert_eq!(
        a.l_hip,
        hip_angles(body.parent_from_child[L_THIGH], Side::Left)
    );
    assert_eq!(
        a.l_shoulder,
        shoulder_angles(body.parent_from_child[L_UPPER_ARM], Side::Left)
    );
    let mut b = SkeletonBuilder::new();
    b.add(SegmentSpec {
        name: "pelvis",
        parent: None,
        origin_m: Vec3::ZERO,
        direction: Vec3::Y,
        length_m: 0.1,
        seg_from_body_n: Quat::IDENTITY,
    })
    .expect("valid");
    let tiny = b.build().expect("one segment");
    let one = mimu_calib::skeleton::SkeletonPose {
        scene_from_seg: vec![Quat::IDENTITY],
        parent_from_child: vec![Quat::IDENTITY],
        joint_m: vec![Vec3::ZERO],
        end_m: vec![Vec3::ZERO],
    };
    assert!(matches!(
        TenLinkAngles::from_pose(&tiny, &one),
        Err(SkeletonError::UnknownSegment { .. })
    ));
}

// ---- the shoulder in X-Z-Y and Z-X-Y (issue 21, item 4) ----

/// The shoulders' X-Z-Y and Z-X-Y signs from what the arm does, on both
/// sides: the arm (hanging along -y) swung forward (toward +x), out
/// sideways (toward the side: +z on the right, -z on the left), and the
/// humerus turned in (its front, +x, toward the body's midline).
#[test]
fn shoulder_xzy_and_zxy_signs_follow_what_the_arm_does_on_both_sides() {
    let deg = 25.0;
    let turn = |from: Vec3, to: Vec3| {
        Quat::from_rotation_arc(from, from * rad(deg).cos() + to * rad(deg).sin())
    };
    for side in [Side::Right, Side::Left] {
        let (lateral, medial) = if side == Side::Right {
            (Vec3::Z, -Vec3::Z)
        } else {
            (-Vec3::Z, Vec3::Z)
        };
        let forward = turn(-Vec3::Y, Vec3::X);
        let sideways = turn(-Vec3::Y, lateral);
        let inward = turn(Vec3::X, medial);
        for f in [shoulder_angles_xzy, shoulder_angles_zxy] {
            let (a, b, c) = (f(forward, side), f(sideways, side), f(inward, side));
            assert!(
                close(a.flexion_deg, deg) && close(a.abduction_deg, 0.0),
                "{side:?} {a:?}"
            );
            assert!(
                close(b.abduction_deg, deg) && close(b.flexion_deg, 0.0),
                "{side:?} {b:?}"
            );
            assert!(close(c.internal_rotation_deg, deg), "{side:?} {c:?}");
            assert!(!(a.gimbal_lock || b.gimbal_lock || c.gimbal_lock));
        }
        // each sequence's lock: X-Z-Y with the arm straight forward, Z-X-Y
        // straight out sideways; ISB's with the arm hanging
        let straight_forward = Quat::from_rotation_arc(-Vec3::Y, Vec3::X);
        let straight_out = Quat::from_rotation_arc(-Vec3::Y, lateral);
        assert!(shoulder_angles_xzy(straight_forward, side).gimbal_lock);
        assert!(!shoulder_angles_xzy(straight_out, side).gimbal_lock);
        assert!(shoulder_angles_zxy(straight_out, side).gimbal_lock);
        assert!(!shoulder_angles_zxy(straight_forward, side).gimbal_lock);
        assert!(!shoulder_angles_xzy(Quat::IDENTITY, side).gimbal_lock);
        assert!(shoulder_angles(Quat::IDENTITY, side).gimbal_lock);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1024))]

    /// X-Z-Y: the product Rx(-abduction) Rz(flexion) Ry(rotation) (right
    /// side; mirrored for the left), built from axis-angle turns, not from
    /// an Euler routine, decomposes back to those angles.
    #[test]
    fn shoulder_xzy_decomposes_back_to_the_turns_it_was_built_from(
        flex in -80.0f32..80.0, abd in -170.0f32..170.0, rot in -170.0f32..170.0,
    ) {
        let right = Quat::from_axis_angle(Vec3::X, rad(-abd))
            * Quat::from_axis_angle(Vec3::Z, rad(flex))
            * Quat::from_axis_angle(Vec3::Y, rad(rot));
        for (q, side) in [(right, Side::Right), (mirror(right), Side::Left)] {
            let a = shoulder_angles_xzy(q, side);
            prop_assert!(close(a.flexion_deg, flex) && close(a.abduction_deg, abd)
                && close(a.internal_rotation_deg, rot) && !a.gimbal_lock, "{side:?} {a:?}");
        }
    }

    /// Z-X-Y: Rz(flexion) Rx(-abduction) Ry(rotation) decomposes back, as
    /// the hip's sequence does.
    #[test]
    fn shoulder_zxy_decomposes_back_to_the_turns_it_was_built_from(
        flex in -170.0f32..170.0, abd in -80.0f32..80.0, rot in -170.0f32..170.0,
    ) {
        let right = Quat::from_axis_angle(Vec3::Z, rad(flex))
            * Quat::from_axis_angle(Vec3::X, rad(-abd))
            * Quat::from_axis_angle(Vec3::Y, rad(rot));
        for (q, side) in [(right, Side::Right), (mirror(right), Side::Left)] {
            let a = shoulder_angles_zxy(q, side);
            prop_assert!(close(a.flexion_deg, flex) && close(a.abduction_deg, abd)
                && close(a.internal_rotation_deg, rot) && !a.gimbal_lock, "{side:?} {a:?}");
        }
    }

    /// The pronation from palms forward is the pronation from the N-pose
    /// plus 90 degrees, by the geometry of the anatomical forearm frame:
    /// the N-pose frame turned back (supinated) 90 degrees about the
    /// forearm's long axis, `q_anat = q_N Ry(90)`, decomposed the same way.
    #[test]
    fn anatomical_pronation_is_the_npose_pronation_of_the_frame_turned_back_90(
        flex in 0.0f32..140.0, abd in -20.0f32..20.0, pro in -80.0f32..80.0,
    ) {
        let right = Quat::from_euler(EulerRot::ZXY, rad(flex), rad(-abd), rad(pro));
        for (q, side) in [(right, Side::Right), (mirror(right), Side::Left)] {
            let npose = elbow_angles(q, side);
            let anatomical_frame = if side == Side::Right {
                q * Quat::from_rotation_y(rad(90.0))
            } else {
                q * mirror(Quat::from_rotation_y(rad(90.0)))
            };
            let anat = elbow_angles(anatomical_frame, side);
            prop_assert!(close(anatomical_pronation_deg(npose.internal_rotation_deg), anat.internal_rotation_deg),
                "{side:?} {npose:?} {anat:?}");
            prop_assert!(close(anat.flexion_deg, npose.flexion_deg) && close(anat.abduction_deg, npose.abduction_deg));
        }
    }

    /// No input makes the shoulder's other sequences panic.
    #[test]
    fn no_quaternion_makes_the_other_shoulder_sequences_panic(q in garbage_quat()) {
        let _ = (shoulder_angles_xzy(q, Side::Left), shoulder_angles_zxy(q, Side::Right));
    }
}
