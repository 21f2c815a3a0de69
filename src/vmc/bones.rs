//! The humanoid's bones (Unity's `HumanBodyBones`, as VRM 0.x names
//! them), the crate's segments they follow, and their rest in the T-pose.

use alloc::vec::Vec;
use core::f32::consts::FRAC_PI_2;

use glam::{Quat, Vec3};

use super::{Bone, UNITY_FROM_SCENE, VmcError};
use crate::body::skeleton::Skeleton;

/// One bone of the humanoid: its name, its parent's, and the segment of
/// the crate's presets it follows (`None`: a bone between segments, sent
/// where a child is, at its parent's orientation).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HumanoidBone {
    /// Unity's `HumanBodyBones` name, as the protocol sends it.
    pub name: &'static str,
    /// Its parent bone.
    pub parent: Option<&'static str>,
    /// The segment it follows (see [`Skeleton::full_body_for_height`]).
    pub segment: Option<&'static str>,
}

const fn bone(
    name: &'static str,
    parent: Option<&'static str>,
    segment: Option<&'static str>,
) -> HumanoidBone {
    HumanoidBone {
        name,
        parent,
        segment,
    }
}

/// The bone map: every humanoid bone this crate can drive, parents first,
/// and the segment each follows. `Chest` and `Neck` have no segment of
/// their own: they keep the spine's orientation (the thorax is one rigid
/// segment from the pelvis to the shoulders). The shoulders follow the
/// clavicles where the skeleton has them, else the chest.
///
/// | bone | segment |
/// |---|---|
/// | `Hips` | `pelvis` |
/// | `Spine` | `thorax` |
/// | `Chest`, `Neck` | (the spine's) |
/// | `Head` | `head` |
/// | `RightShoulder`, `LeftShoulder` | `r_clavicle`, `l_clavicle` |
/// | `RightUpperArm`, `RightLowerArm`, `RightHand` | `r_upper_arm`, `r_forearm`, `r_hand` |
/// | `RightUpperLeg`, `RightLowerLeg`, `RightFoot` | `r_thigh`, `r_shank`, `r_foot` |
/// | (left likewise) | (`l_...`) |
///
/// # Example
///
/// ```
/// use mimu_calib::vmc::HUMANOID;
///
/// let knee = HUMANOID.iter().find(|b| b.name == "RightLowerLeg").unwrap();
/// assert_eq!((knee.parent, knee.segment), (Some("RightUpperLeg"), Some("r_shank")));
/// ```
pub const HUMANOID: [HumanoidBone; 21] = [
    bone("Hips", None, Some("pelvis")),
    bone("Spine", Some("Hips"), Some("thorax")),
    bone("Chest", Some("Spine"), None),
    bone("Neck", Some("Chest"), None),
    bone("Head", Some("Neck"), Some("head")),
    bone("RightShoulder", Some("Chest"), Some("r_clavicle")),
    bone("RightUpperArm", Some("RightShoulder"), Some("r_upper_arm")),
    bone("RightLowerArm", Some("RightUpperArm"), Some("r_forearm")),
    bone("RightHand", Some("RightLowerArm"), Some("r_hand")),
    bone("LeftShoulder", Some("Chest"), Some("l_clavicle")),
    bone("LeftUpperArm", Some("LeftShoulder"), Some("l_upper_arm")),
    bone("LeftLowerArm", Some("LeftUpperArm"), Some("l_forearm")),
    bone("LeftHand", Some("LeftLowerArm"), Some("l_hand")),
    bone("RightUpperLeg", Some("Hips"), Some("r_thigh")),
    bone("RightLowerLeg", Some("RightUpperLeg"), Some("r_shank")),
    bone("RightFoot", Some("RightLowerLeg"), Some("r_foot")),
    bone("LeftUpperLeg", Some("Hips"), Some("l_thigh")),
    bone("LeftLowerLeg", Some("LeftUpperLeg"), Some("l_shank")),
    bone("LeftFoot", Some("LeftLowerLeg"), Some("l_foot")),
    // the toes and the eyes are not driven; the upper chest, where an
    // avatar has one, stays at rest
    bone("RightToes", Some("RightFoot"), None),
    bone("LeftToes", Some("LeftFoot"), None),
];

/// A bone's orientation in the T-pose, in the scene (x forward, y up, z
/// right): the arms raised sideways, the right one turned 90 degrees
/// about -x (backward), the left about +x ((3.3)'s signs); every other
/// bone as the body.
fn t_pose(name: &str) -> Quat {
    match name {
        "RightUpperArm" | "RightLowerArm" | "RightHand" => Quat::from_rotation_x(-FRAC_PI_2),
        "LeftUpperArm" | "LeftLowerArm" | "LeftHand" => Quat::from_rotation_x(FRAC_PI_2),
        _ => Quat::IDENTITY,
    }
}

/// The bones to send for `skeleton`: those whose segment it has, and the
/// bones between them and the hips.
pub(super) fn bones_for(skeleton: &Skeleton) -> Result<Vec<Bone>, VmcError> {
    let segments = skeleton.segments();
    let segment_of = |b: &HumanoidBone| b.segment.and_then(|s| skeleton.segment_index(s));
    let hips = segment_of(&HUMANOID[0]).filter(|&s| segments[s].parent.is_none());
    if hips.is_none() {
        return Err(VmcError::NoHips);
    }
    // a bone is sent when its segment is there or a child bone is sent
    let mut sent = HUMANOID.map(|b| segment_of(&b).is_some());
    for (i, b) in HUMANOID.iter().enumerate().rev() {
        if sent[i]
            && let Some(p) = HUMANOID.iter().position(|q| Some(q.name) == b.parent)
        {
            sent[p] = true;
        }
    }
    // each segment's proximal joint in the T-pose (the scene's frame,
    // the pelvis at the origin), and in the N-pose, for the hips' height
    let mut rest = alloc::vec![Quat::IDENTITY; segments.len()];
    for (i, seg) in segments.iter().enumerate() {
        let mapped = HUMANOID
            .iter()
            .find(|b| b.segment == Some(seg.name.as_str()))
            .map(|b| t_pose(b.name));
        rest[i] = mapped
            .or(seg.parent.map(|p| rest[p]))
            .unwrap_or(Quat::IDENTITY);
    }
    let mut joint_t = alloc::vec![Vec3::ZERO; segments.len()];
    let mut joint_n = alloc::vec![Vec3::ZERO; segments.len()];
    let mut lowest = 0.0f32;
    for (i, seg) in segments.iter().enumerate() {
        if let Some(p) = seg.parent {
            joint_t[i] = joint_t[p] + rest[p] * seg.origin_m;
            joint_n[i] = joint_n[p] + seg.origin_m;
        }
        let end = joint_n[i] + seg.direction * seg.length_m;
        lowest = lowest.min(joint_n[i].y).min(end.y);
    }
    let mut bones: Vec<Bone> = Vec::new();
    let mut at_m: Vec<Vec3> = Vec::new();
    for (i, b) in HUMANOID.iter().enumerate() {
        if !sent[i] {
            continue;
        }
        let parent = b
            .parent
            .and_then(|p| bones.iter().position(|q: &Bone| q.name == p));
        let segment = segment_of(b);
        let here_m = match (segment, parent) {
            (Some(s), _) => joint_t[s],
            (None, Some(p)) => at_m[p],
            (None, None) => Vec3::ZERO,
        };
        let local_m = match parent {
            Some(p) => UNITY_FROM_SCENE * (here_m - at_m[p]),
            // the hips at the pelvis's height above the feet
            None => Vec3::new(0.0, -lowest, 0.0),
        };
        // seg_from_bone: the segment's frame in the T-pose is the bone's,
        // so scene_from_seg(T) = t_pose * seg_from_body_n^-1 and
        // seg_from_bone = scene_from_seg(T)^-1
        let seg_from_bone = segment.map_or(Quat::IDENTITY, |s| {
            segments[s].seg_from_body_n * t_pose(b.name).conjugate()
        });
        bones.push(Bone {
            name: b.name,
            parent,
            segment,
            seg_from_bone,
            local_m,
        });
        at_m.push(here_m);
    }
    Ok(bones)
}
