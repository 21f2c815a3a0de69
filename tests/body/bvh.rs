//! BVH export: the written file, read by a small reader written from the
//! BVH layout (test-only: channels in each joint's own order, forward
//! kinematics from the offsets), gives back the skeleton, every frame's
//! rotations and every joint's position; no common pose sits at a gimbal
//! lock; angles are unwrapped; the subject faces the front asked for.

use crate::common;

use crate::common::angle_deg;
use mimu_calib::formats::bvh::{
    BvhWriter, Front, rest_from_child, write_frame, write_hierarchy, write_motion_header,
};
use mimu_calib::sim::{Session, SessionConfig};
use mimu_calib::skeleton::{Skeleton, SkeletonPose};
use mimu_calib::{Quat, Vec3};

/// A minimal BVH reader: joint names, parents, offsets and channel names in
/// file order, and the motion's values.
struct Parsed {
    joints: Vec<(String, Vec3, usize)>,
    parents: Vec<Option<usize>>,
    channels: Vec<Vec<String>>,
    end_sites: usize,
    frames: usize,
    frame_time: f32,
    motion: Vec<Vec<f32>>,
}

fn parse(text: &str) -> Parsed {
    let mut lines = text.lines().map(str::trim);
    assert_eq!(lines.next(), Some("HIERARCHY"));
    let (mut joints, mut end_sites, mut depth) = (Vec::new(), 0, 0i32);
    let (mut parents, mut channels, mut stack): (Vec<Option<usize>>, Vec<Vec<String>>, Vec<usize>) =
        (Vec::new(), Vec::new(), Vec::new());
    let mut in_end = false;
    let mut name = String::new();
    let mut offset = Vec3::ZERO;
    for line in lines.by_ref() {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.first().copied() {
            Some("ROOT" | "JOINT") => name = words[1].to_string(),
            Some("End") => {
                in_end = true;
                end_sites += 1;
            }
            Some("{") => depth += 1,
            Some("}") => {
                depth -= 1;
                if in_end {
                    in_end = false;
                } else {
                    stack.pop();
                }
                if depth == 0 {
                    break;
                }
            }
            Some("OFFSET") => {
                let v: Vec<f32> = words[1..]
                    .iter()
                    .map(|w| w.parse().expect("number"))
                    .collect();
                offset = Vec3::new(v[0], v[1], v[2]);
            }
            Some("CHANNELS") if !in_end => {
                let n: usize = words[1].parse().expect("count");
                assert_eq!(words.len(), 2 + n);
                parents.push(stack.last().copied());
                stack.push(joints.len());
                joints.push((name.clone(), offset, n));
                channels.push(words[2..].iter().map(|w| (*w).to_string()).collect());
            }
            other => unreachable!("unexpected {other:?} in {line}"),
        }
    }
    assert_eq!(lines.next(), Some("MOTION"));
    let frames: usize = lines
        .next()
        .and_then(|l| l.strip_prefix("Frames: "))
        .expect("frames")
        .parse()
        .expect("n");
    let frame_time: f32 = lines
        .next()
        .and_then(|l| l.strip_prefix("Frame Time: "))
        .expect("time")
        .parse()
        .expect("t");
    let motion = lines
        .map(|l| {
            l.split_whitespace()
                .map(|w| w.parse().expect("number"))
                .collect()
        })
        .collect();
    Parsed {
        joints,
        parents,
        channels,
        end_sites,
        frames,
        frame_time,
        motion,
    }
}

/// Joint `j`'s rotation in a motion line: its three channels, composed in
/// the order its CHANNELS line names them (`Zrotation Yrotation Xrotation`
/// is `Rz Ry Rx`).
fn joint_rotation(p: &Parsed, line: &[f32], j: usize) -> Quat {
    let first = 3 + 3 * j; // after the root's position
    let rotations: Vec<&String> = p.channels[j]
        .iter()
        .filter(|c| c.ends_with("rotation"))
        .collect();
    assert_eq!(rotations.len(), 3);
    rotations
        .iter()
        .enumerate()
        .fold(Quat::IDENTITY, |q, (k, c)| {
            let a = line[first + k].to_radians();
            q * match c.as_str() {
                "Xrotation" => Quat::from_rotation_x(a),
                "Yrotation" => Quat::from_rotation_y(a),
                _ => Quat::from_rotation_z(a),
            }
        })
}

/// Forward kinematics from the file alone: every joint's position.
fn positions(p: &Parsed, line: &[f32]) -> Vec<Vec3> {
    let mut world: Vec<(Quat, Vec3)> = Vec::with_capacity(p.joints.len());
    for j in 0..p.joints.len() {
        let local = joint_rotation(p, line, j);
        let (q, at) = match p.parents[j] {
            None => (local, Vec3::new(line[0], line[1], line[2])),
            Some(parent) => {
                let (pq, pat) = world[parent];
                (pq * local, pat + pq * p.joints[j].1)
            }
        };
        world.push((q, at));
    }
    world.into_iter().map(|(_, at)| at).collect()
}

#[test]
fn a_written_bvh_parses_back_to_its_skeleton_and_every_frames_rotations() {
    let s = Session::generate(&SessionConfig {
        movement_s: 2.0,
        ..SessionConfig::default()
    });
    let cal = common::robust(&s);
    let pairs = common::all_sensors();
    let skeleton = Skeleton::paper_ten_link();
    let rig = skeleton.bind(&cal, &pairs).expect("binds");
    let (mut pose, mut body) = (cal.new_pose(), rig.new_skeleton_pose());
    let frames: Vec<usize> = (0..s.n_frames()).step_by(25).collect();
    let mut poses: Vec<SkeletonPose> = Vec::new();
    let mut text = String::new();
    write_hierarchy(&mut text, &skeleton).expect("string");
    write_motion_header(&mut text, frames.len(), 0.25).expect("string");
    for &k in &frames {
        cal.apply(s.frame(k), &mut pose).expect("valid");
        rig.solve(&pose, Vec3::new(0.1, 0.9, -0.2), &mut body)
            .expect("same rig");
        write_frame(&mut text, &skeleton, &body).expect("string");
        poses.push(body.clone());
    }

    let p = parse(&text);
    assert_eq!(
        (p.frames, p.frame_time, p.motion.len()),
        (frames.len(), 0.25, frames.len())
    );
    assert_eq!(p.end_sites, 4);
    // every segment once, depth first: each parent before its children
    let names: Vec<&str> = p.joints.iter().map(|(n, _, _)| n.as_str()).collect();
    assert_eq!(names.len(), 10);
    for (i, name) in names.iter().enumerate() {
        let seg = &skeleton.segments()[skeleton.segment_index(name).expect("a segment")];
        if let Some(parent) = seg.parent {
            let parent_pos = names
                .iter()
                .position(|n| *n == skeleton.segments()[parent].name)
                .expect("there");
            assert!(parent_pos < i, "{name} before its parent");
            assert!(
                p.joints[i].1.abs_diff_eq(seg.origin_m, 1e-5),
                "{name} offset"
            );
        }
        assert_eq!(p.joints[i].2, if seg.parent.is_none() { 6 } else { 3 });
        if let Some(parent) = seg.parent {
            assert_eq!(
                p.parents[i].map(|k| names[k]),
                Some(skeleton.segments()[parent].name.as_str())
            );
        }
    }
    // each line: root position, then each joint's angles in its channel order
    for (line, body) in p.motion.iter().zip(&poses) {
        // forward kinematics from the file alone lands every joint where the rig put it
        for (j, at) in positions(&p, line).into_iter().enumerate() {
            let i = skeleton.segment_index(names[j]).expect("a segment");
            assert!(
                at.abs_diff_eq(body.joint_m[i], 1e-4),
                "{} at {at}, rig {}",
                names[j],
                body.joint_m[i]
            );
        }
        assert_eq!(line.len(), 3 + 3 * 10);
        let root = skeleton.segment_index(names[0]).expect("root");
        assert!(Vec3::new(line[0], line[1], line[2]).abs_diff_eq(body.joint_m[root], 1e-5));
        for (j, name) in names.iter().enumerate() {
            let i = skeleton.segment_index(name).expect("a segment");
            let read_back = joint_rotation(&p, line, j);
            // 6 decimals of a degree
            assert!(
                angle_deg(read_back, rest_from_child(&skeleton, body, i)) < 1e-4,
                "{name}"
            );
            // for this model (segment frames = body frame in N-pose) it is parent_from_child
            if skeleton.segments()[i].parent.is_some() {
                assert!(
                    angle_deg(read_back, body.parent_from_child[i]) < 1e-4,
                    "{name}"
                );
            }
        }
    }
}

#[test]
fn the_n_pose_frame_is_all_zero_angles() {
    let s = Session::generate(&SessionConfig::default());
    let cal = common::robust(&s);
    let pairs = common::all_sensors();
    let skeleton = Skeleton::paper_ten_link();
    let rig = skeleton.bind(&cal, &pairs).expect("binds");
    let (mut pose, mut body) = (cal.new_pose(), rig.new_skeleton_pose());
    cal.apply(s.frame(0), &mut pose).expect("valid");
    rig.solve(&pose, Vec3::ZERO, &mut body).expect("same rig");
    let mut line = String::new();
    write_frame(&mut line, &skeleton, &body).expect("string");
    for v in line
        .split_whitespace()
        .map(|w| w.parse::<f32>().expect("number"))
    {
        assert!(v.abs() < 0.01, "{v} in {line}");
    }
    // a pose of another skeleton is refused, not misread
    let mut short = body.clone();
    short.scene_from_seg.pop();
    assert!(write_frame(&mut String::new(), &skeleton, &short).is_err());
}

/// A pose built by hand: every segment as in N-pose but `turned` (scene
/// orientations), positions by the rig's own forward kinematics.
fn pose_of(skeleton: &Skeleton, turned: &[(&str, Quat)], root_turn: Quat) -> SkeletonPose {
    let n = skeleton.segments().len();
    let mut scene_from_seg = vec![root_turn; n];
    for (name, q) in turned {
        let i = skeleton.segment_index(name).expect("a segment");
        scene_from_seg[i] = root_turn * *q;
    }
    // positions: parent's joint + parent's turn * origin
    let mut joint_m = vec![Vec3::ZERO; n];
    let mut end_m = vec![Vec3::ZERO; n];
    for (i, seg) in skeleton.segments().iter().enumerate() {
        joint_m[i] = seg.parent.map_or(Vec3::new(0.0, 0.9, 0.0), |p| {
            joint_m[p] + scene_from_seg[p] * seg.origin_m
        });
        end_m[i] = joint_m[i] + scene_from_seg[i] * seg.direction * seg.length_m;
    }
    let parent_from_child = (0..n)
        .map(|i| {
            skeleton.segments()[i]
                .parent
                .map_or(scene_from_seg[i], |p| {
                    scene_from_seg[p].conjugate() * scene_from_seg[i]
                })
        })
        .collect();
    SkeletonPose {
        scene_from_seg,
        parent_from_child,
        joint_m,
        end_m,
    }
}

/// The middle angle of every joint's channels, degrees.
fn middle_angles(line: &str) -> Vec<f32> {
    let v: Vec<f32> = line
        .split_whitespace()
        .map(|w| w.parse().expect("number"))
        .collect();
    v[3..].chunks(3).map(|c| c[1]).collect()
}

#[test]
fn t_pose_raised_arms_walking_and_turning_are_far_from_gimbal_lock() {
    let deg = |d: f32| d.to_radians();
    for skeleton in [
        Skeleton::paper_ten_link(),
        Skeleton::full_body_for_height(1.75).expect("valid"),
    ] {
        let arms_out = [
            ("r_upper_arm", Quat::from_rotation_x(deg(-90.0))),
            ("r_forearm", Quat::from_rotation_x(deg(-90.0))),
            ("l_upper_arm", Quat::from_rotation_x(deg(90.0))),
            ("l_forearm", Quat::from_rotation_x(deg(90.0))),
        ];
        let arms_forward = [
            ("r_upper_arm", Quat::from_rotation_z(deg(90.0))),
            ("r_forearm", Quat::from_rotation_z(deg(90.0))),
            ("l_upper_arm", Quat::from_rotation_z(deg(90.0))),
            ("l_forearm", Quat::from_rotation_z(deg(90.0))),
        ];
        let stride = [
            ("r_thigh", Quat::from_rotation_z(deg(30.0))),
            ("r_shank", Quat::from_rotation_z(deg(-30.0))),
            ("l_thigh", Quat::from_rotation_z(deg(-20.0))),
            ("l_shank", Quat::from_rotation_z(deg(-60.0))),
        ];
        for front in [Front::PlusX, Front::PlusZ] {
            for heading in [0.0, 90.0, 179.0, -135.0] {
                let turn = Quat::from_rotation_y(deg(heading));
                for (what, turned) in [
                    ("T-pose", &arms_out[..]),
                    ("arms forward", &arms_forward[..]),
                    ("walking", &stride[..]),
                ] {
                    let pose = pose_of(&skeleton, turned, turn);
                    let mut line = String::new();
                    BvhWriter::new(&skeleton, front)
                        .write_frame(&mut line, &pose)
                        .expect("string");
                    for (j, m) in middle_angles(&line).iter().enumerate() {
                        assert!(
                            m.abs() < 60.0,
                            "{front:?} {what} heading {heading}: joint {j} middle {m}"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn angles_are_unwrapped_from_frame_to_frame() {
    let skeleton = Skeleton::paper_ten_link();
    let mut bvh = BvhWriter::new(&skeleton, Front::PlusZ);
    let (mut unwrapped, mut raw) = (Vec::new(), Vec::new());
    // two whole turns about up, 5 degrees a frame
    for k in 0..144 {
        let pose = pose_of(
            &skeleton,
            &[],
            Quat::from_rotation_y((5.0 * k as f32).to_radians()),
        );
        let (mut a, mut b) = (String::new(), String::new());
        bvh.write_frame(&mut a, &pose).expect("string");
        BvhWriter::new(&skeleton, Front::PlusZ)
            .write_frame(&mut b, &pose)
            .expect("string");
        let first_angle = |l: &str| {
            l.split_whitespace()
                .nth(3)
                .expect("a value")
                .parse::<f32>()
                .expect("number")
        };
        unwrapped.push(first_angle(&a));
        raw.push(first_angle(&b));
    }
    let biggest_step = |v: &[f32]| {
        v.windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .fold(0.0f32, f32::max)
    };
    assert!(
        biggest_step(&unwrapped) < 5.1,
        "{}",
        biggest_step(&unwrapped)
    );
    assert!(biggest_step(&raw) > 300.0, "each frame on its own wraps");
    assert!(
        (unwrapped[143] - unwrapped[0] - 715.0).abs() < 0.1,
        "{}",
        unwrapped[143]
    );
}

#[test]
fn the_subject_faces_the_front_asked_for() {
    // arms raised forward: the hands are in front of the shoulders
    let skeleton = Skeleton::paper_ten_link();
    let pose = pose_of(
        &skeleton,
        &[
            ("r_upper_arm", Quat::from_rotation_z(90f32.to_radians())),
            ("r_forearm", Quat::from_rotation_z(90f32.to_radians())),
        ],
        Quat::IDENTITY,
    );
    for (front, forward, right) in [
        (Front::PlusX, Vec3::X, Vec3::Z),
        (Front::PlusZ, Vec3::Z, -Vec3::X),
    ] {
        let mut w = BvhWriter::new(&skeleton, front);
        let mut text = String::new();
        w.write_hierarchy(&mut text).expect("string");
        w.write_motion_header(&mut text, 1, 0.01).expect("string");
        w.write_frame(&mut text, &pose).expect("string");
        let p = parse(&text);
        let at = positions(&p, &p.motion[0]);
        let joint = |name: &str| {
            at[p.joints
                .iter()
                .position(|(n, _, _)| n == name)
                .expect("there")]
        };
        let elbow_from_shoulder = joint("r_forearm") - joint("r_upper_arm");
        assert!(
            elbow_from_shoulder.normalize().abs_diff_eq(forward, 1e-4),
            "{front:?}: {elbow_from_shoulder}"
        );
        let shoulder_from_thorax = joint("r_upper_arm") - joint("thorax");
        assert!(
            shoulder_from_thorax.dot(right) > 0.1,
            "{front:?}: the right shoulder is to the right"
        );
    }
}

/// Issue 16, item 22: Blender warned "zero length node found: pelvis" on a
/// lower body's BVH: it gives a joint with children the mean of their
/// offsets as its bone, and the hips either side of the pelvis average to
/// nothing. The root's joint is now the pelvis's top there; every joint
/// below it is where the rig puts it, as before.
#[test]
fn a_lower_body_bvh_has_no_zero_length_bone_and_its_joints_are_where_the_rig_puts_them() {
    let skeleton = Skeleton::lower_body_for_height(1.75).expect("preset");
    let poses = [
        pose_of(&skeleton, &[], Quat::IDENTITY),
        pose_of(
            &skeleton,
            &[
                ("r_thigh", Quat::from_rotation_z(0.6)),
                ("r_shank", Quat::from_rotation_z(-0.3)),
                ("l_foot", Quat::from_rotation_x(0.2)),
            ],
            Quat::from_rotation_y(1.1) * Quat::from_rotation_z(0.2),
        ),
    ];
    let mut w = BvhWriter::new(&skeleton, Front::PlusX);
    let mut text = String::new();
    w.write_hierarchy(&mut text).expect("string");
    w.write_motion_header(&mut text, poses.len(), 0.01)
        .expect("string");
    for pose in &poses {
        w.write_frame(&mut text, pose).expect("string");
    }
    let p = parse(&text);
    // Blender's rule: every joint with children gets their mean offset as its bone
    for j in 0..p.joints.len() {
        let children: Vec<Vec3> = (0..p.joints.len())
            .filter(|&c| p.parents[c] == Some(j))
            .map(|c| p.joints[c].1)
            .collect();
        if children.is_empty() {
            continue;
        }
        let mean = children.iter().copied().sum::<Vec3>() / children.len() as f32;
        assert!(
            mean.length() > 0.01,
            "{}: a zero-length bone",
            p.joints[j].0
        );
    }
    let names: Vec<&str> = p.joints.iter().map(|(n, _, _)| n.as_str()).collect();
    for (line, body) in p.motion.iter().zip(&poses) {
        for (j, at) in positions(&p, line).into_iter().enumerate() {
            let i = skeleton.segment_index(names[j]).expect("a segment");
            // the root's joint in the file is the pelvis's top
            let expected = if j == 0 {
                body.end_m[i]
            } else {
                body.joint_m[i]
            };
            assert!(
                at.abs_diff_eq(expected, 1e-4),
                "{} at {at}, rig {expected}",
                names[j]
            );
        }
    }
    // the ten-link model's root (its children do not cancel) is unchanged
    let mut ten = String::new();
    let tw = BvhWriter::new(&Skeleton::paper_ten_link(), Front::PlusX);
    tw.write_hierarchy(&mut ten).expect("string");
    tw.write_motion_header(&mut ten, 0, 0.01).expect("string");
    let tp = parse(&ten);
    let thorax = tp.joints.iter().find(|j| j.0 == "thorax").expect("thorax");
    let thorax_origin = Skeleton::paper_ten_link().segments()[1].origin_m;
    assert!(thorax.1.abs_diff_eq(thorax_origin, 1e-5));
}

/// `with_shoulder(Xzy)` (issue 21, item 4): the upper arms' channels are
/// forward, right, along the arm; each frame's three read back compose to
/// the joint's rotation; the right arm's values are the crate's X-Z-Y
/// angles (abduction negated about +x, flexion about +z, rotation); and
/// the middle angle never comes near its lock in a session whose arms
/// hang, raise sideways and swing.
#[test]
fn xzy_shoulders_write_the_crates_xzy_angles_in_their_channels() {
    use mimu_calib::Side;
    use mimu_calib::joints::{ShoulderSequence, shoulder_angles_xzy};
    let s = Session::generate(&SessionConfig::default());
    let cal = common::robust(&s);
    let pairs = common::all_sensors();
    let skeleton = Skeleton::paper_ten_link();
    let rig = skeleton.bind(&cal, &pairs).expect("binds");
    let frames: Vec<(f64, Vec<Quat>)> = (0..s.n_frames())
        .step_by(5)
        .map(|k| (k as f64 / 100.0, s.frame(k).to_vec()))
        .collect();
    let mut text = String::new();
    BvhWriter::new(&skeleton, Front::PlusX)
        .with_shoulder(ShoulderSequence::Xzy)
        .write_animation(&mut text, &cal, &rig, &frames, Vec3::ZERO)
        .expect("writes");
    let p = parse(&text);
    let names: Vec<&str> = p.joints.iter().map(|(n, _, _)| n.as_str()).collect();
    let r = names
        .iter()
        .position(|n| *n == "r_upper_arm")
        .expect("the arm");
    let l = names
        .iter()
        .position(|n| *n == "l_upper_arm")
        .expect("the arm");
    for j in [r, l] {
        assert_eq!(
            p.channels[j],
            ["Xrotation", "Zrotation", "Yrotation"],
            "{}",
            names[j]
        );
    }
    let (mut pose, mut body) = (cal.new_pose(), rig.new_skeleton_pose());
    let thorax = skeleton.segment_index("thorax").expect("a segment");
    let arm = skeleton.segment_index("r_upper_arm").expect("a segment");
    let mut largest_middle: f32 = 0.0;
    for (line, (_, frame)) in p.motion.iter().zip(&frames) {
        cal.apply(frame, &mut pose).expect("valid");
        rig.solve(&pose, Vec3::ZERO, &mut body).expect("same rig");
        let q = body.scene_from_seg[thorax].conjugate() * body.scene_from_seg[arm];
        assert!(angle_deg(joint_rotation(&p, line, r), q) < 1e-3);
        let a = shoulder_angles_xzy(q, Side::Right);
        let first = 3 + 3 * r;
        let wrap = |d: f32| (d + 540.0) % 360.0 - 180.0;
        assert!(
            wrap(line[first] + a.abduction_deg).abs() < 1e-3,
            "{} vs {a:?}",
            line[first]
        );
        assert!(
            wrap(line[first + 1] - a.flexion_deg).abs() < 1e-3,
            "{} vs {a:?}",
            line[first + 1]
        );
        assert!(wrap(line[first + 2] - a.internal_rotation_deg).abs() < 1e-3);
        for j in [r, l] {
            largest_middle = largest_middle.max(line[3 + 3 * j + 1].abs());
        }
    }
    assert!(largest_middle < 60.0, "{largest_middle}");
}
