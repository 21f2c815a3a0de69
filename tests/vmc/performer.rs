//! The performer's bundles, decoded as a marionette decodes them, against
//! the crate's own segment orientations.

use std::collections::HashMap;

use mimu_calib::glam::{Mat3, Quat, Vec3};
use mimu_calib::sim::{SEGMENT_NAMES, Session, SessionConfig};
use mimu_calib::skeleton::{Skeleton, SkeletonPose};
use mimu_calib::vmc::{CalibrationState, MAX_BUNDLE_BYTES, Performer};

use crate::common::robust;

/// What a marionette read from one frame's bundles.
#[derive(Debug, Default)]
struct Received {
    /// Each bone's local position and rotation, in Unity's frame.
    bones: HashMap<String, (Vec3, Quat)>,
    root: Option<(Vec3, Quat)>,
    time_s: Option<f32>,
    /// `/VMC/Ext/OK`'s loaded and calibration state.
    state: Option<(bool, i32)>,
}

fn decode(bundles: &[Vec<u8>]) -> Received {
    let mut r = Received::default();
    for bytes in bundles {
        assert!(bytes.len() <= MAX_BUNDLE_BYTES, "{} bytes", bytes.len());
        let (rest, packet) = rosc::decoder::decode_udp(bytes).expect("OSC");
        assert!(rest.is_empty(), "one packet per datagram");
        for message in vmc::parse(packet).expect("VMC") {
            match message {
                vmc::Message::BoneTransform(t) => {
                    let p = Vec3::new(t.position.x, t.position.y, t.position.z);
                    let q = Quat::from_xyzw(t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w);
                    assert!(
                        r.bones.insert(t.bone.clone(), (p, q)).is_none(),
                        "{} twice",
                        t.bone
                    );
                }
                vmc::Message::RootTransform(t) => {
                    let p = Vec3::new(t.position.x, t.position.y, t.position.z);
                    let q = Quat::from_xyzw(t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w);
                    r.root = Some((p, q));
                }
                vmc::Message::Time(t) => r.time_s = Some(t.0),
                vmc::Message::State(s) => {
                    let state = s.calibration_state.map_or(-1, |(_, c)| c as i32);
                    r.state = Some((s.model_state == vmc::ModelState::Loaded, state));
                }
                other => unreachable!("not sent: {other:?}"),
            }
        }
    }
    r
}

/// Unity's humanoid hierarchy (`HumanBodyBones`), as a receiver has it;
/// a bone not sent stays at rest (identity, the normalised bones' rest).
fn unity_parent(bone: &str) -> Option<&'static str> {
    Some(match bone {
        "Hips" => return None,
        "Spine" | "LeftUpperLeg" | "RightUpperLeg" => "Hips",
        "Chest" => "Spine",
        "UpperChest" => "Chest",
        "Neck" | "LeftShoulder" | "RightShoulder" => "Chest",
        "Head" => "Neck",
        "LeftUpperArm" => "LeftShoulder",
        "RightUpperArm" => "RightShoulder",
        "LeftLowerArm" => "LeftUpperArm",
        "RightLowerArm" => "RightUpperArm",
        "LeftHand" => "LeftLowerArm",
        "RightHand" => "RightLowerArm",
        "LeftLowerLeg" => "LeftUpperLeg",
        "RightLowerLeg" => "RightUpperLeg",
        "LeftFoot" => "LeftLowerLeg",
        "RightFoot" => "RightLowerLeg",
        "LeftToes" => "LeftFoot",
        "RightToes" => "RightFoot",
        other => unreachable!("an unknown bone {other}"),
    })
}

/// The bone's rotation in Unity's world as a receiver applies it: the
/// local rotations composed from the hips down (the root unturned).
fn unity_world(r: &Received, bone: &str) -> Quat {
    let local = r.bones.get(bone).map_or(Quat::IDENTITY, |b| b.1);
    match unity_parent(bone) {
        None => r.root.map_or(Quat::IDENTITY, |x| x.1) * local,
        Some(p) => unity_world(r, p) * local,
    }
}

/// A rotation in Unity's frame as a rotation in the scene: the matrix
/// conjugated by the swap of x and z.
fn scene_from_unity(q: Quat) -> Quat {
    let swap = Mat3::from_cols(Vec3::Z, Vec3::Y, Vec3::X);
    Quat::from_mat3(&(swap * Mat3::from_quat(q) * swap))
}

/// The humanoid's T-pose in the scene: the arms raised sideways (the
/// right about -x, the left about +x), the rest as the body.
fn t_pose(bone: &str) -> Quat {
    if bone.starts_with("Right") && (bone.contains("Arm") || bone.ends_with("Hand")) {
        Quat::from_rotation_x(-90f32.to_radians())
    } else if bone.starts_with("Left") && (bone.contains("Arm") || bone.ends_with("Hand")) {
        Quat::from_rotation_x(90f32.to_radians())
    } else {
        Quat::IDENTITY
    }
}

/// The crate's segment each bone shows, by the README's bone map.
const SHOWN: [(&str, &str); 13] = [
    ("Hips", "pelvis"),
    ("Spine", "thorax"),
    ("RightUpperArm", "r_upper_arm"),
    ("RightLowerArm", "r_forearm"),
    ("LeftUpperArm", "l_upper_arm"),
    ("LeftLowerArm", "l_forearm"),
    ("RightUpperLeg", "r_thigh"),
    ("RightLowerLeg", "r_shank"),
    ("LeftUpperLeg", "l_thigh"),
    ("LeftLowerLeg", "l_shank"),
    ("Head", "head"),
    ("RightFoot", "r_foot"),
    ("LeftFoot", "l_foot"),
];

fn degrees(a: Quat, b: Quat) -> f32 {
    a.angle_between(b).to_degrees()
}

/// Every segment the receiver shows, where the crate's own
/// `scene_from_seg` has it: the receiver's bone orientation, back in the
/// scene, turned from the T-pose (the bone's rest) to the segment's frame.
/// The worst angle, degrees.
fn worst_against_the_crate(r: &Received, skeleton: &Skeleton, body: &SkeletonPose) -> f32 {
    let mut worst = 0.0f32;
    for (bone, segment) in SHOWN {
        let Some(s) = skeleton.segment_index(segment) else {
            continue;
        };
        assert!(r.bones.contains_key(bone), "{bone} not sent");
        let seg_from_body_n = skeleton.segments()[s].seg_from_body_n;
        let shown =
            scene_from_unity(unity_world(r, bone)) * t_pose(bone) * seg_from_body_n.conjugate();
        worst = worst.max(degrees(shown, body.scene_from_seg[s]));
    }
    worst
}

fn walk() -> Session {
    Session::generate(&SessionConfig {
        seed: 3,
        noise_deg: 0.5,
        movement_s: 6.0,
        ..SessionConfig::default()
    })
}

/// The bodies of a simulated session's N-pose, T-pose and a walk frame,
/// through the crate's own calibration and rig.
fn bodies(skeleton: Skeleton) -> (Skeleton, Vec<(&'static str, SkeletonPose)>) {
    let session = walk();
    let calibration = robust(&session);
    let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
    let rig = skeleton.bind(&calibration, &pairs).expect("binds");
    let mut out = Vec::new();
    let p = &session.phases;
    for (what, k) in [
        ("N-pose", p.npose.start + 20),
        ("T-pose", p.tpose.start + 20),
        (
            "walk",
            p.movement.start + (p.movement.end - p.movement.start) / 2,
        ),
    ] {
        let (mut pose, mut body) = (calibration.new_pose(), rig.new_skeleton_pose());
        calibration
            .apply(session.frame(k), &mut pose)
            .expect("good");
        rig.solve(&pose, Vec3::ZERO, &mut body).expect("its own");
        out.push((what, body));
    }
    (rig.skeleton().clone(), out)
}

#[test]
fn a_receiver_puts_every_segment_where_the_crates_scene_from_seg_is_within_0_1_deg() {
    for skeleton in [
        Skeleton::paper_ten_link(),
        Skeleton::full_body_for_height(1.8).expect("a height"),
    ] {
        let (skeleton, bodies) = bodies(skeleton);
        let mut performer = Performer::new(&skeleton).expect("has a pelvis");
        performer.set_state(CalibrationState::Calibrated);
        for (k, (what, body)) in bodies.iter().enumerate() {
            let r = decode(performer.frame(k as f64 * 0.01, body).expect("its body"));
            let worst = worst_against_the_crate(&r, &skeleton, body);
            assert!(worst < 0.1, "{what}: {worst} deg");
            assert_eq!(r.state, Some((true, 3)), "{what}");
            assert_eq!(r.root, Some((Vec3::ZERO, Quat::IDENTITY)));
        }
    }
}

/// The direction a bone points, in Unity's world, as a receiver shows it:
/// its rest direction (the T-pose's) turned by its world rotation.
fn points(r: &Received, bone: &str, rest: Vec3) -> Vec3 {
    unity_world(r, bone) * rest
}

#[test]
fn the_known_poses_arms_down_in_the_n_pose_out_in_the_t_pose_a_bent_knee_backwards() {
    let (skeleton, bodies) = bodies(Skeleton::paper_ten_link());
    let mut performer = Performer::new(&skeleton).expect("has a pelvis");
    // Unity: x right, y up, z forward; the right arm rests along +x
    let (right, left, down, back) = (Vec3::X, -Vec3::X, -Vec3::Y, -Vec3::Z);
    let npose = decode(performer.frame(0.0, &bodies[0].1).expect("good"));
    for (bone, rest) in [
        ("RightUpperArm", right),
        ("RightLowerArm", right),
        ("LeftUpperArm", left),
        ("LeftLowerArm", left),
    ] {
        let d = points(&npose, bone, rest);
        assert!(
            d.angle_between(down).to_degrees() < 5.0,
            "N-pose {bone}: {d}"
        );
    }
    let tpose = decode(performer.frame(1.0, &bodies[1].1).expect("good"));
    for (bone, rest) in [
        ("RightUpperArm", right),
        ("LeftUpperArm", left),
        ("RightLowerArm", right),
    ] {
        let d = points(&tpose, bone, rest);
        assert!(
            d.angle_between(rest).to_degrees() < 5.0,
            "T-pose {bone}: {d}"
        );
    }
    // a 90 degree knee flexion: the shank swings back (crate: about -z)
    let mut bent = bodies[0].1.clone();
    bent.scene_from_seg.fill(Quat::IDENTITY);
    let shank = skeleton.segment_index("r_shank").expect("a shank");
    bent.scene_from_seg[shank] = Quat::from_rotation_z(-90f32.to_radians());
    let r = decode(performer.frame(2.0, &bent).expect("good"));
    let d = points(&r, "RightLowerLeg", down);
    assert!(d.angle_between(back).to_degrees() < 1e-3, "bent knee: {d}");
    assert!(
        points(&r, "LeftLowerLeg", down)
            .angle_between(down)
            .to_degrees()
            < 1e-3
    );
    let (_, q) = r.bones["RightLowerLeg"];
    assert!(
        (degrees(q, Quat::IDENTITY) - 90.0).abs() < 1e-3,
        "the knee's local turn"
    );
}

#[test]
fn a_full_body_goes_out_in_bundles_under_1472_bytes_with_every_bone_once_and_the_time() {
    let (skeleton, bodies) = bodies(Skeleton::full_body_for_height(1.75).expect("a height"));
    let mut performer = Performer::new(&skeleton).expect("has a pelvis");
    let names: Vec<&str> = performer.bone_names().collect();
    for bone in [
        "Hips",
        "Spine",
        "Chest",
        "Neck",
        "Head",
        "RightShoulder",
        "RightUpperArm",
        "RightLowerArm",
        "RightHand",
        "LeftShoulder",
        "LeftUpperArm",
        "LeftLowerArm",
        "LeftHand",
        "RightUpperLeg",
        "RightLowerLeg",
        "RightFoot",
        "LeftUpperLeg",
        "LeftLowerLeg",
        "LeftFoot",
    ] {
        assert!(names.contains(&bone), "{bone} missing from {names:?}");
    }
    let bundles = performer.frame(5.0, &bodies[2].1).expect("good").to_vec();
    assert!(
        bundles.len() > 1,
        "a full body fills more than one datagram"
    );
    let r = decode(&bundles);
    assert_eq!(r.bones.len(), names.len());
    assert_eq!(r.time_s, Some(0.0), "seconds since the first frame");
    assert_eq!(r.state, Some((true, 0)), "not said to be calibrated");
    let later = decode(performer.frame(7.5, &bodies[2].1).expect("good"));
    assert_eq!(later.time_s, Some(2.5));
    // the positions: the hips at the legs' length, the knee below the hip
    let (hips, _) = r.bones["Hips"];
    assert!(
        (0.8..1.0).contains(&hips.y) && hips.x == 0.0 && hips.z == 0.0,
        "{hips}"
    );
    let (knee, _) = r.bones["RightLowerLeg"];
    assert!(
        (knee - Vec3::new(0.0, -0.245 * 1.75, 0.0)).length() < 1e-5,
        "{knee}"
    );
    let (thigh, _) = r.bones["RightUpperLeg"];
    assert!(
        thigh.x > 0.05 && thigh.y.abs() < 1e-6,
        "the right hip is to the right: {thigh}"
    );
    let (elbow, _) = r.bones["RightLowerArm"];
    assert!(
        elbow.x > 0.3 && elbow.y.abs() < 1e-5,
        "the T-pose's elbow out to the right: {elbow}"
    );
}

#[test]
fn before_the_calibration_the_state_alone_goes_out_once_a_second() {
    let mut performer = Performer::new(&Skeleton::paper_ten_link()).expect("has a pelvis");
    performer.set_state(CalibrationState::Waiting);
    let first = decode(&[performer.status(100.0).expect("said at once").to_vec()]);
    assert_eq!(
        (first.state, first.time_s, first.bones.len()),
        (Some((true, 1)), Some(0.0), 0)
    );
    let mut said = 0;
    for k in 1..300 {
        if performer.status(100.0 + f64::from(k) * 0.01).is_some() {
            said += 1;
        }
    }
    assert_eq!(said, 2, "at 101 and 102 s");
    performer.set_state(CalibrationState::Calibrating);
    let now = decode(&[performer
        .status(102.5)
        .expect("a change is said at once")
        .to_vec()]);
    assert_eq!(now.state, Some((true, 2)));
    assert!(performer.status(f64::NAN).is_none());
}

#[test]
fn a_frame_after_the_first_allocates_nothing() {
    let (skeleton, bodies) = bodies(Skeleton::full_body_for_height(1.75).expect("a height"));
    let mut performer = Performer::new(&skeleton).expect("has a pelvis");
    performer.frame(0.0, &bodies[0].1).expect("good");
    let info = allocation_counter::measure(|| {
        for k in 1..100 {
            let b = &bodies[k % 3].1;
            std::hint::black_box(performer.frame(k as f64 * 0.01, b).expect("good"));
        }
    });
    assert_eq!(info.count_total, 0);
}

#[test]
fn a_body_of_another_skeleton_or_a_time_that_is_not_finite_is_refused() {
    let (_, bodies) = bodies(Skeleton::paper_ten_link());
    let mut performer =
        Performer::new(&Skeleton::full_body_for_height(1.75).expect("a height")).expect("pelvis");
    let e = performer
        .frame(0.0, &bodies[0].1)
        .expect_err("ten segments, not seventeen");
    assert!(e.to_string().contains("segments"), "{e}");
    let mut ten = Performer::new(&Skeleton::paper_ten_link()).expect("pelvis");
    assert_eq!(
        ten.frame(f64::INFINITY, &bodies[0].1).unwrap_err(),
        mimu_calib::vmc::VmcError::BadTime
    );
}
