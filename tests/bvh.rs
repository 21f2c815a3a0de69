//! BVH export: the written file parses back to the skeleton it describes
//! and to the rotations and positions of every frame.

mod common;

use common::angle_deg;
use mimu_calib::formats::bvh::{
    rest_from_child, write_frame, write_hierarchy, write_motion_header,
};
use mimu_calib::glam::EulerRot;
use mimu_calib::sim::{Session, SessionConfig};
use mimu_calib::skeleton::{Skeleton, SkeletonPose};
use mimu_calib::{Quat, Vec3};

/// A minimal BVH reader: joint names and offsets in file order, channel
/// counts, and the motion's values.
struct Parsed {
    joints: Vec<(String, Vec3, usize)>,
    end_sites: usize,
    frames: usize,
    frame_time: f32,
    motion: Vec<Vec<f32>>,
}

fn parse(text: &str) -> Parsed {
    let mut lines = text.lines().map(str::trim);
    assert_eq!(lines.next(), Some("HIERARCHY"));
    let (mut joints, mut end_sites, mut depth) = (Vec::new(), 0, 0i32);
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
                in_end = false;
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
                joints.push((name.clone(), offset, n));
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
        end_sites,
        frames,
        frame_time,
        motion,
    }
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
    }
    // each line: root position, then Z X Y degrees per joint in file order
    for (line, body) in p.motion.iter().zip(&poses) {
        assert_eq!(line.len(), 3 + 3 * 10);
        let root = skeleton.segment_index(names[0]).expect("root");
        assert!(Vec3::new(line[0], line[1], line[2]).abs_diff_eq(body.joint_m[root], 1e-5));
        for (j, name) in names.iter().enumerate() {
            let i = skeleton.segment_index(name).expect("a segment");
            let [z, x, y] =
                [line[3 + 3 * j], line[4 + 3 * j], line[5 + 3 * j]].map(f32::to_radians);
            let read_back = Quat::from_euler(EulerRot::ZXY, z, x, y);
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
