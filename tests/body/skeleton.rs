//! Skeletons: the builder's checks, the paper's ten-link model, binding,
//! and forward kinematics against geometric truth.

use crate::common;

use crate::common::{all_sensors, angle_deg};
use mimu_calib::sim::{
    L_UPPER_ARM, PELVIS, R_FOREARM, R_SHANK, R_UPPER_ARM, SEGMENT_NAMES, Session, SessionConfig,
};
use mimu_calib::skeleton::SkeletonError;
use mimu_calib::skeleton::{SegmentSpec, Skeleton, SkeletonBuilder, winter};
use mimu_calib::{Calibration, Quat, Vec3};

fn spec<'a>(name: &'a str, parent: Option<&'a str>) -> SegmentSpec<'a> {
    SegmentSpec {
        name,
        parent,
        origin_m: Vec3::ZERO,
        direction: Vec3::Y,
        length_m: 0.3,
        seg_from_body_n: Quat::IDENTITY,
    }
}

#[test]
fn the_builder_refuses_duplicates_unknown_parents_second_roots_and_bad_numbers() {
    let mut b = SkeletonBuilder::new();
    assert_eq!(b.add(spec("root", None)), Ok(0));
    assert_eq!(
        b.add(spec("root", Some("root"))),
        Err(SkeletonError::DuplicateSegment {
            name: "root".into()
        })
    );
    assert_eq!(
        b.add(spec("a", Some("nowhere"))),
        Err(SkeletonError::UnknownSegment {
            name: "nowhere".into()
        })
    );
    assert_eq!(
        b.add(spec("other_root", None)),
        Err(SkeletonError::SecondRoot {
            name: "other_root".into()
        })
    );
    for bad in [
        SegmentSpec {
            origin_m: Vec3::new(f32::NAN, 0.0, 0.0),
            ..spec("x", Some("root"))
        },
        SegmentSpec {
            direction: Vec3::new(0.0, 2.0, 0.0),
            ..spec("x", Some("root"))
        },
        SegmentSpec {
            direction: Vec3::ZERO,
            ..spec("x", Some("root"))
        },
        SegmentSpec {
            length_m: -0.1,
            ..spec("x", Some("root"))
        },
        SegmentSpec {
            length_m: f32::INFINITY,
            ..spec("x", Some("root"))
        },
        SegmentSpec {
            seg_from_body_n: Quat::from_xyzw(0.0, 0.0, 0.0, 0.5),
            ..spec("x", Some("root"))
        },
    ] {
        assert!(
            matches!(b.add(bad), Err(SkeletonError::BadSegment { .. })),
            "{bad:?}"
        );
    }
    // a refused segment is not kept: "x" can still be added
    assert_eq!(b.add(spec("x", Some("root"))), Ok(1));
    assert!(SkeletonBuilder::new().build().is_err());
}

#[test]
fn the_ten_link_model_has_winters_proportions_at_any_height() {
    for h in [1.5f32, 1.75, 1.95] {
        let s = Skeleton::paper_ten_link_for_height(h).expect("valid height");
        let names: Vec<&str> = s.segments().iter().map(|g| g.name.as_str()).collect();
        assert_eq!(names, SEGMENT_NAMES);
        let len = |name: &str| s.segments()[s.segment_index(name).expect("there")].length_m;
        assert!((len("r_thigh") - winter::THIGH * h).abs() < 1e-6);
        assert!((len("l_shank") - winter::SHANK * h).abs() < 1e-6);
        assert!((len("r_upper_arm") - winter::UPPER_ARM * h).abs() < 1e-6);
        assert!((len("pelvis") + len("thorax") - winter::TRUNK * h).abs() < 1e-6);
    }
    assert!(matches!(
        Skeleton::paper_ten_link_for_height(f32::NAN),
        Err(SkeletonError::BadSegment { .. })
    ));
    assert!(Skeleton::paper_ten_link_for_height(-1.0).is_err());
}

fn calibrated(config: &SessionConfig) -> (Session, Calibration) {
    let s = Session::generate(config);
    let c = common::robust(&s);
    (s, c)
}

/// In N-pose every joint is where the model puts it, and every joint
/// rotation is the identity; in T-pose the arms point sideways.
#[test]
fn forward_kinematics_places_the_n_pose_and_the_t_pose_where_they_belong() {
    let (s, cal) = calibrated(&SessionConfig::default());
    let h = 1.75;
    let rig = Skeleton::paper_ten_link()
        .bind(&cal, &all_sensors())
        .expect("binds");
    let (mut pose, mut body) = (cal.new_pose(), rig.new_skeleton_pose());
    let root = Vec3::new(0.0, 0.9, 0.0);

    cal.apply(s.frame(0), &mut pose).expect("valid");
    rig.solve(&pose, root, &mut body).expect("same rig");
    let shoulder = root + Vec3::new(0.0, winter::TRUNK * h, winter::SHOULDER_WIDTH / 2.0 * h);
    assert!(body.joint_m[R_UPPER_ARM].abs_diff_eq(shoulder, 1e-4));
    let wrist = shoulder - Vec3::Y * (winter::UPPER_ARM + winter::FOREARM) * h;
    assert!(body.end_m[R_FOREARM].abs_diff_eq(wrist, 1e-4));
    let ankle = root
        + Vec3::new(
            0.0,
            -(winter::THIGH + winter::SHANK) * h,
            winter::HIP_WIDTH / 2.0 * h,
        );
    assert!(body.end_m[R_SHANK].abs_diff_eq(ankle, 1e-4));
    for q in &body.parent_from_child[1..] {
        assert!(angle_deg(*q, Quat::IDENTITY) < 0.01);
    }

    cal.apply(s.frame(s.phases.tpose.start), &mut pose)
        .expect("valid");
    rig.solve(&pose, root, &mut body).expect("same rig");
    let arm = (winter::UPPER_ARM + winter::FOREARM) * h;
    assert!(body.end_m[R_FOREARM].abs_diff_eq(shoulder + Vec3::Z * arm, 1e-3));
    let l_shoulder = root + Vec3::new(0.0, winter::TRUNK * h, -winter::SHOULDER_WIDTH / 2.0 * h);
    assert!(body.joint_m[L_UPPER_ARM].abs_diff_eq(l_shoulder, 1e-4));
}

/// Through a simulated movement: every segment keeps its length, each
/// child starts where the model attaches it, and the positions equal those
/// of the simulator's true segments, computed here by hand.
#[test]
fn forward_kinematics_follows_the_simulated_movement() {
    let (s, cal) = calibrated(&SessionConfig {
        movement_s: 3.0,
        heading_deg: Some(70.0),
        ..SessionConfig::default()
    });
    let skeleton = Skeleton::paper_ten_link();
    let rig = skeleton.bind(&cal, &all_sensors()).expect("binds");
    let (mut pose, mut body) = (cal.new_pose(), rig.new_skeleton_pose());
    for k in s.phases.movement.clone().step_by(5) {
        cal.apply(s.frame(k), &mut pose).expect("valid");
        rig.solve(&pose, Vec3::ZERO, &mut body).expect("same rig");
        // the truth, by hand: scene = body frame at N-pose
        let scene_from_body_n = s.truth.glob_from_body_n.inverse();
        let truth: Vec<Quat> = s
            .truth
            .glob_from_seg(k)
            .iter()
            .map(|&g| scene_from_body_n * g)
            .collect();
        let mut joint = [Vec3::ZERO; 10];
        for (i, seg) in skeleton.segments().iter().enumerate() {
            if let Some(p) = seg.parent {
                joint[i] = joint[p] + truth[p] * seg.origin_m;
            }
            let end = joint[i] + truth[i] * seg.direction * seg.length_m;
            assert!(
                body.joint_m[i].abs_diff_eq(joint[i], 1e-4),
                "frame {k} segment {i}"
            );
            assert!(
                body.end_m[i].abs_diff_eq(end, 1e-4),
                "frame {k} segment {i}"
            );
            assert!(((body.end_m[i] - body.joint_m[i]).length() - seg.length_m).abs() < 1e-5);
        }
        // the shank hangs from the thigh's end
        assert!(body.joint_m[R_SHANK].abs_diff_eq(body.end_m[R_SHANK - 1], 1e-5));
    }
}

/// A segment without a sensor follows its parent as it did in N-pose.
#[test]
fn a_segment_without_a_sensor_follows_its_parent() {
    let (s, cal) = calibrated(&SessionConfig::default());
    let pairs: Vec<(&str, &str)> = all_sensors()
        .into_iter()
        .filter(|(n, _)| *n != "r_forearm")
        .collect();
    let rig = Skeleton::paper_ten_link()
        .bind(&cal, &pairs)
        .expect("binds");
    let (mut pose, mut body) = (cal.new_pose(), rig.new_skeleton_pose());
    cal.apply(s.frame(s.phases.movement.end - 1), &mut pose)
        .expect("valid");
    rig.solve(&pose, Vec3::ZERO, &mut body).expect("same rig");
    assert!(angle_deg(body.parent_from_child[R_FOREARM], Quat::IDENTITY) < 0.01);
    assert!(
        angle_deg(
            body.scene_from_seg[R_FOREARM],
            body.scene_from_seg[R_UPPER_ARM]
        ) < 0.01
    );
    // and the root without its sensor follows the body frame
    let pairs: Vec<(&str, &str)> = all_sensors()
        .into_iter()
        .filter(|(n, _)| *n != "pelvis")
        .collect();
    let rig = Skeleton::paper_ten_link()
        .bind(&cal, &pairs)
        .expect("binds");
    rig.solve(&pose, Vec3::ZERO, &mut body).expect("same rig");
    let expected = cal.glob_from_body_n().inverse() * pose.glob_from_body();
    assert!(angle_deg(body.scene_from_seg[PELVIS], expected) < 0.01);
}

#[test]
fn binding_errors_are_typed() {
    let (_, cal) = calibrated(&SessionConfig::default());
    let skeleton = Skeleton::paper_ten_link();
    let names: Vec<String> = SEGMENT_NAMES.iter().map(|n| (*n).to_string()).collect();
    // each error lists the names there are
    assert_eq!(
        skeleton.bind(&cal, &[("no_such_sensor", "pelvis")]),
        Err(SkeletonError::SensorNotInCalibration {
            name: "no_such_sensor".into(),
            sensors: names.clone(),
        })
    );
    let e = skeleton
        .bind(&cal, &[("calcn_r_imu", "r_foot")])
        .unwrap_err();
    assert!(matches!(&e, SkeletonError::SensorNotInCalibration { .. }));
    let e = skeleton.bind(&cal, &[("pelvis", "r_foot")]).unwrap_err();
    assert_eq!(
        e,
        SkeletonError::SegmentNotInSkeleton {
            name: "r_foot".into(),
            segments: names,
        }
    );
    assert!(
        e.to_string()
            .starts_with("the skeleton has no segment \"r_foot\"; it has pelvis, thorax, ")
    );
    assert_eq!(
        skeleton.bind(&cal, &[("r_thigh", "r_thigh"), ("r_shank", "r_thigh")]),
        Err(SkeletonError::SegmentHasTwoSensors {
            segment: "r_thigh".into()
        })
    );
    // calibrated with another segment frame than the skeleton's
    let mut seg_from_body_n = [Quat::IDENTITY; 10];
    seg_from_body_n[R_FOREARM] = Quat::from_rotation_y(1.0);
    let (_, other) = calibrated(&SessionConfig {
        seg_from_body_n,
        ..SessionConfig::default()
    });
    assert_eq!(
        skeleton.bind(&other, &[("r_forearm", "r_forearm")]),
        Err(SkeletonError::ModelMismatch {
            sensor: "r_forearm".into()
        })
    );
    // a pose from another rig
    let rig = skeleton.bind(&cal, &all_sensors()).expect("binds");
    let mut wrong = rig.new_skeleton_pose();
    wrong.end_m.pop();
    assert!(matches!(
        rig.solve(&cal.new_pose(), Vec3::ZERO, &mut wrong),
        Err(SkeletonError::WrongLength { .. })
    ));
}

#[test]
fn solve_does_not_allocate() {
    let (s, cal) = calibrated(&SessionConfig::default());
    let rig = Skeleton::paper_ten_link()
        .bind(&cal, &all_sensors())
        .expect("binds");
    let (mut pose, mut body) = (cal.new_pose(), rig.new_skeleton_pose());
    let info = allocation_counter::measure(|| {
        for k in 0..50 {
            cal.apply(s.frame(k), &mut pose).expect("valid");
            rig.solve(&pose, Vec3::ZERO, &mut body).expect("same rig");
        }
    });
    assert_eq!(info.count_total, 0, "{info:?}");
}

/// The presets against Winter's heights, by forward kinematics in N-pose:
/// the toes reach the floor (the hips are 0.530 of the height above it),
/// the top of the head is at the full height, the hands' tips at 0.377.
#[test]
fn preset_skeletons_stand_as_tall_as_winter_says() {
    let (session, cal) = calibrated(&SessionConfig::default());
    let h = 1.80;
    let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
    let full = Skeleton::full_body_for_height(h).expect("valid height");
    let rig = full.bind(&cal, &pairs).expect("binds");
    let (mut pose, mut body) = (cal.new_pose(), rig.new_skeleton_pose());
    cal.apply(session.frame(0), &mut pose).expect("valid frame");
    rig.solve(&pose, Vec3::ZERO, &mut body).expect("same rig");
    let end = |name: &str| body.end_m[full.segment_index(name).expect("there")];
    let floor = -0.530 * h; // the root is at the hips' height
    for foot in ["r_foot", "l_foot"] {
        let toe = end(foot);
        assert!((toe.y - floor).abs() < 2e-3, "{foot}: {toe}");
        assert!(toe.x > 0.1 * h, "{foot} points forward: {toe}");
    }
    assert!((end("head").y - (1.0 - 0.530) * h).abs() < 2e-3);
    for hand in ["r_hand", "l_hand"] {
        assert!((end(hand).y - (0.377 - 0.530) * h).abs() < 2e-3, "{hand}");
    }
    // the lower body's feet are the full body's
    let lower = Skeleton::lower_body_for_height(h).expect("valid height");
    let foot = |s: &Skeleton| s.segments()[s.segment_index("r_foot").expect("there")].clone();
    assert_eq!(foot(&lower).direction, foot(&full).direction);
    assert!((foot(&lower).length_m - foot(&full).length_m).abs() < 1e-9);
    assert!(Skeleton::lower_body_for_height(f32::NAN).is_err());
}
