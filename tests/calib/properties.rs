//! Property tests of the formulas: each test's name states the identity it
//! checks.

#![allow(clippy::float_cmp)] // sign invariance is checked bit for bit, on purpose
#![allow(clippy::needless_range_loop)] // sensor i of several parallel slices

use crate::common::{angle_deg, unit_quat, unit_vec3, vec_angle_deg, world_up};
use mimu_calib::formulas::{
    arm_rotation, bno055_to_opengl, body_frame, body_in_global, forward_from_axis,
    opengl_from_bno055, project_horizontal, rotation_axis, segment_in_body, segment_in_global,
    segment_offset, sensor_offset, to_scene,
};
use mimu_calib::rotation::{
    angle_between_rad, angle_rad, canonical, elevation_rad, try_unit_quat, try_unit_vec3,
};
use mimu_calib::{Mat3, PaperArm, PaperOptions, Quat, Side, Vec3, paper_calibration};
use proptest::prelude::*;

fn side() -> impl Strategy<Value = Side> {
    prop_oneof![Just(Side::Left), Just(Side::Right)]
}

/// A direction at least 15 degrees from the vertical `up`.
fn not_vertical(up: Vec3) -> impl Strategy<Value = Vec3> {
    unit_vec3().prop_filter("near vertical", move |v| {
        elevation_rad(*v, up).abs().to_degrees() < 75.0
    })
}

/// A valid N/T-pose for the paper's pipeline: `n` sensors at random
/// orientations, the arm (sensor `arm`) lifted by 60 to 180 degrees about
/// an axis at least 20 degrees from vertical.
fn pipeline_inputs() -> impl Strategy<Value = (Vec3, Vec<Quat>, usize, Side, Quat)> {
    (world_up(), 1usize..12).prop_flat_map(|(up, n)| {
        (
            Just(up),
            proptest::collection::vec(unit_quat(), n),
            0..n,
            side(),
            unit_vec3().prop_filter("axis near vertical", move |a| {
                elevation_rad(*a, up).abs().to_degrees() < 70.0
            }),
            60.5f32..179.5,
        )
            .prop_map(|(up, frame, arm, side, axis, deg)| {
                let lift = Quat::from_axis_angle(axis, deg.to_radians());
                let arm_t = lift * frame[arm];
                (up, frame, arm, side, arm_t)
            })
    })
}

fn run_pipeline(
    up: Vec3,
    frame: &[Quat],
    arm: usize,
    side: Side,
    arm_t: Quat,
) -> mimu_calib::PaperCalibration {
    let arm = PaperArm {
        sensor: arm,
        side,
        glob_from_arm_t: arm_t,
    };
    paper_calibration(up, arm, frame, None, &PaperOptions::default()).expect("valid inputs")
}

fn flip(q: Quat, neg: bool) -> Quat {
    if neg { -q } else { q }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    // ---- sign invariance: f(.., -q, ..) == f(.., q, ..), bit for bit ----

    #[test]
    fn every_formula_gives_the_same_output_for_q_and_minus_q(
        a in unit_quat(), b in unit_quat(), na in any::<bool>(), nb in any::<bool>(),
    ) {
        let (fa, fb) = (flip(a, na), flip(b, nb));
        type Formula = fn(Quat, Quat) -> Quat;
        let pairs: [(Formula, &str); 7] = [
            (arm_rotation, "arm_rotation"),
            (sensor_offset, "sensor_offset"),
            (segment_offset, "segment_offset"),
            (body_in_global, "body_in_global"),
            (segment_in_global, "segment_in_global"),
            (segment_in_body, "segment_in_body"),
            (to_scene, "to_scene"),
        ];
        for (f, name) in pairs {
            prop_assert_eq!(f(fa, fb).to_array(), f(a, b).to_array(), "{}", name);
            prop_assert!(f(a, b).w >= 0.0, "{} not canonical", name);
        }
        prop_assert_eq!(bno055_to_opengl(fa).to_array(), bno055_to_opengl(a).to_array());
        prop_assert_eq!(canonical(fa).to_array(), canonical(a).to_array());
        prop_assert_eq!(try_unit_quat(fa), try_unit_quat(a));
        prop_assert_eq!(rotation_axis(fa), rotation_axis(a));
    }

    #[test]
    fn paper_calibration_gives_the_same_output_when_any_input_sign_flips(
        (up, frame, arm, side, arm_t) in pipeline_inputs(),
        flips in proptest::collection::vec(any::<bool>(), 13),
    ) {
        let flipped: Vec<Quat> = frame.iter().zip(&flips).map(|(&q, &n)| flip(q, n)).collect();
        let a = run_pipeline(up, &frame, arm, side, arm_t);
        let b = run_pipeline(up, &flipped, arm, side, flip(arm_t, flips[12]));
        prop_assert_eq!(a, b);
    }

    // ---- the identities of ALGORITHM.md ----

    /// At C = N, body_from_seg_i(N) = seg_from_body_i(N)^-1 for every sensor,
    /// whatever the readings and the model.
    #[test]
    fn segment_in_body_at_n_pose_is_the_inverse_of_seg_from_body_n(
        (up, frame, arm, side, arm_t) in pipeline_inputs(),
        seg_from_body_n in proptest::collection::vec(unit_quat(), 12),
        reference in 0usize..12,
    ) {
        let n = frame.len();
        let reference = reference % n;
        let seg_from_body_n = &seg_from_body_n[..n];
        let arm = PaperArm { sensor: arm, side, glob_from_arm_t: arm_t };
        let cal = paper_calibration(up, arm, &frame, Some(seg_from_body_n), &PaperOptions::default())
            .expect("valid inputs");
        let glob_from_body = body_in_global(frame[reference], cal.body_from_sensor[reference]);
        for i in 0..n {
            let glob_from_seg = segment_in_global(frame[i], cal.seg_from_sensor[i]);
            let body_from_seg = segment_in_body(glob_from_body, glob_from_seg);
            prop_assert!(angle_deg(body_from_seg, seg_from_body_n[i].inverse()) < 1e-3);
        }
    }

    /// Left-multiplying every reading by one rotation H about up leaves
    /// every offset and every body_from_seg unchanged, and turns
    /// glob_from_body(N) into H * glob_from_body(N).
    #[test]
    fn common_heading_change_leaves_offsets_and_body_from_seg_unchanged(
        (up, frame, arm, side, arm_t) in pipeline_inputs(),
        later in proptest::collection::vec(unit_quat(), 12),
        heading in -std::f32::consts::PI..std::f32::consts::PI,
    ) {
        let h = Quat::from_axis_angle(up, heading);
        let turned: Vec<Quat> = frame.iter().map(|&q| h * q).collect();
        let a = run_pipeline(up, &frame, arm, side, arm_t);
        let b = run_pipeline(up, &turned, arm, side, h * arm_t);
        prop_assert!(angle_deg(b.glob_from_body_n, h * a.glob_from_body_n) < 1e-3);
        for i in 0..frame.len() {
            prop_assert!(angle_deg(a.seg_from_sensor[i], b.seg_from_sensor[i]) < 1e-3);
            prop_assert!(angle_deg(a.body_from_sensor[i], b.body_from_sensor[i]) < 1e-3);
        }
        let later = &later[..frame.len()];
        let gfb_a = body_in_global(later[0], a.body_from_sensor[0]);
        let gfb_b = body_in_global(h * later[0], b.body_from_sensor[0]);
        for i in 0..frame.len() {
            let bfs_a = segment_in_body(gfb_a, segment_in_global(later[i], a.seg_from_sensor[i]));
            let bfs_b = segment_in_body(gfb_b, segment_in_global(h * later[i], b.seg_from_sensor[i]));
            prop_assert!(angle_deg(bfs_a, bfs_b) < 1e-3);
        }
    }

    /// body_frame is orthonormal with det +1, maps body y onto up, and its
    /// x axis is the horizontal part of forward.
    #[test]
    fn body_frame_is_a_proper_rotation_mapping_y_to_up_and_x_to_horizontal_forward(
        (up, forward) in world_up().prop_flat_map(|up| (Just(up), not_vertical(up))),
        scale in 0.01f32..100.0,
    ) {
        let q = body_frame(forward * scale, up).expect("not vertical");
        prop_assert!(q.w >= 0.0 && (q.length() - 1.0).abs() < 1e-6);
        let m = Mat3::from_quat(q);
        let mtm = m.transpose() * m;
        prop_assert!(mtm.abs_diff_eq(Mat3::IDENTITY, 1e-5));
        prop_assert!((m.determinant() - 1.0).abs() < 1e-5);
        prop_assert!(vec_angle_deg(q * Vec3::Y, up) < 1e-3);
        let horizontal = (forward - up * forward.dot(up)).normalize();
        prop_assert!(vec_angle_deg(q * Vec3::X, horizontal) < 1e-3);
        // right = forward x up
        prop_assert!(vec_angle_deg(q * Vec3::Z, horizontal.cross(up)) < 1e-3);
    }

    /// project_horizontal(v, up) is unit, perpendicular to up, and
    /// v = |h| x + dot(v, up) up with x in the direction of v's horizontal part.
    #[test]
    fn project_horizontal_is_unit_perpendicular_to_up_and_along_the_horizontal_part(
        (up, v) in world_up().prop_flat_map(|up| (Just(up), not_vertical(up))),
    ) {
        let x = project_horizontal(v, up).expect("not vertical");
        prop_assert!((x.length() - 1.0).abs() < 1e-6);
        prop_assert!(x.dot(up).abs() < 1e-6);
        let h = v - up * v.dot(up);
        prop_assert!(vec_angle_deg(x, h) < 1e-3);
    }

    /// (3.1): arm_rotation(n, t) * n = t (as rotations), and
    /// arm_rotation(n, n) = identity.
    #[test]
    fn arm_rotation_times_n_is_t_and_of_n_with_itself_is_identity(n in unit_quat(), t in unit_quat()) {
        prop_assert!(angle_deg(arm_rotation(n, t) * n, t) < 1e-3);
        prop_assert!(angle_deg(arm_rotation(n, n), Quat::IDENTITY) < 1e-3);
    }

    /// (3.2): rotation_axis(from_axis_angle(a, theta)) = (a, theta) for
    /// theta in [1 degree, 180 degrees).
    #[test]
    fn rotation_axis_of_from_axis_angle_returns_that_axis_and_angle(
        axis in unit_vec3(), angle in 1.001f32.to_radians()..(std::f32::consts::PI - 0.002),
    ) {
        let (got_axis, got_angle) = rotation_axis(Quat::from_axis_angle(axis, angle)).expect("big enough");
        prop_assert!(vec_angle_deg(got_axis, axis) < 1e-2);
        prop_assert!((got_angle - angle).abs() < 1e-4);
        // and the other way round, about -axis by 2 pi - angle
        let (back_axis, back_angle) =
            rotation_axis(Quat::from_axis_angle(-axis, std::f32::consts::TAU - angle)).expect("big enough");
        prop_assert!(vec_angle_deg(back_axis, axis) < 1e-2);
        prop_assert!((back_angle - angle).abs() < 1e-3);
    }

    /// (3.3): forward_from_axis for the left and the right arm are opposite,
    /// and the right arm's is -axis.
    #[test]
    fn forward_from_axis_of_left_is_minus_that_of_right(axis in unit_vec3()) {
        prop_assert_eq!(forward_from_axis(axis, Side::Left), -forward_from_axis(axis, Side::Right));
        prop_assert_eq!(forward_from_axis(axis, Side::Right), -axis);
    }

    /// (3.8)-(3.13) compose back: body_in_global(q_p, sensor_offset(g, q_p)) = g,
    /// segment_in_global(q, segment_offset(s, b)) with q = g * b gives g * s^-1,
    /// segment_in_body(g, g * x) = x.
    #[test]
    fn offsets_then_run_time_formulas_compose_back_to_the_inputs(
        g in unit_quat(), q in unit_quat(), s in unit_quat(), x in unit_quat(),
    ) {
        prop_assert!(angle_deg(body_in_global(q, sensor_offset(g, q)), g) < 1e-3);
        let b = sensor_offset(g, q);
        prop_assert!(angle_deg(segment_in_global(q, segment_offset(s, b)), g * s.inverse()) < 1e-3);
        prop_assert!(angle_deg(segment_in_body(g, g * x), x) < 1e-3);
        prop_assert!(angle_deg(to_scene(g, g), Quat::IDENTITY) < 1e-3);
    }

    // ---- helpers ----

    /// canonical(q) is the same rotation as q, has w >= 0, and is idempotent.
    #[test]
    fn canonical_is_the_same_rotation_with_w_nonnegative_and_idempotent(q in unit_quat(), v in unit_vec3()) {
        let c = canonical(q);
        prop_assert!(c.w >= 0.0);
        prop_assert!((c * v).abs_diff_eq(q * v, 1e-6));
        prop_assert_eq!(canonical(c).to_array(), c.to_array());
    }

    /// angle_between_rad is symmetric, zero on equal rotations, obeys the
    /// triangle inequality, and angle_rad(q) = angle_rad(q^-1).
    #[test]
    fn angle_between_is_a_metric_on_rotations(a in unit_quat(), b in unit_quat(), c in unit_quat()) {
        prop_assert!((angle_between_rad(a, b) - angle_between_rad(b, a)).abs() < 1e-5);
        prop_assert!(angle_between_rad(a, -a) < 1e-3);
        prop_assert!(angle_between_rad(a, c) <= angle_between_rad(a, b) + angle_between_rad(b, c) + 1e-4);
        prop_assert!((angle_rad(a) - angle_rad(a.inverse())).abs() < 1e-6);
        prop_assert!((f64::from(angle_between_rad(a, b)).to_degrees() - angle_deg(a, b)).abs() < 1e-2);
    }

    /// try_unit_quat(k q) rotates like q for any scale within tolerance.
    #[test]
    fn try_unit_quat_of_a_slightly_scaled_q_rotates_like_q(q in unit_quat(), k in 0.991f32..1.009, v in unit_vec3()) {
        let u = try_unit_quat(q * k).expect("within tolerance");
        prop_assert!((u.length() - 1.0).abs() < 1e-6);
        prop_assert!((u * v).abs_diff_eq(q * v, 1e-5));
        let w = try_unit_vec3(v * k).expect("within tolerance");
        prop_assert!(w.abs_diff_eq(v, 1e-6));
    }

    /// (4.1): bno055_to_opengl(q) * v = M * (q * v), with
    /// M = [[1,0,0],[0,0,1],[0,-1,0]] (rows): the converted orientation turns
    /// every sensor-frame vector to the converted world vector.
    #[test]
    fn bno055_to_opengl_rotates_vectors_into_the_opengl_world(q in unit_quat(), v in unit_vec3()) {
        let m = Mat3::from_cols(Vec3::X, -Vec3::Z, Vec3::Y); // rows [1,0,0],[0,0,1],[0,-1,0]
        prop_assert!((bno055_to_opengl(q) * v).abs_diff_eq(m * (q * v), 1e-5));
    }
}

/// (4.1): BNO055 up (+z) goes to OpenGL up (+y), north (+y) to -z, east
/// (+x) stays; M has det +1 and is the paper's matrix row by row.
#[test]
fn opengl_from_bno055_sends_up_to_plus_y_and_north_to_minus_z() {
    let q = opengl_from_bno055();
    assert!((q * Vec3::Z).abs_diff_eq(Vec3::Y, 1e-6));
    assert!((q * Vec3::Y).abs_diff_eq(-Vec3::Z, 1e-6));
    assert!((q * Vec3::X).abs_diff_eq(Vec3::X, 1e-6));
    let m = Mat3::from_quat(q);
    let rows = [m.row(0), m.row(1), m.row(2)];
    let expected = [
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(0.0, 0.0, 1.0),
        Vec3::new(0.0, -1.0, 0.0),
    ];
    for (r, e) in rows.iter().zip(expected) {
        assert!(r.abs_diff_eq(e, 1e-6), "row {r} != {e}");
    }
    assert!((m.determinant() - 1.0).abs() < 1e-6);
    assert!((q.length() - 1.0).abs() < 1e-7);
}
