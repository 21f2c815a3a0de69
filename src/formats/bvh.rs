//! BVH export of a skeleton animation (Biovision hierarchy, as Blender,
//! Autodesk MotionBuilder and SlimeVR read it).
//!
//! ```text
//! HIERARCHY                       the skeleton at rest (N-pose), depth first:
//! ROOT pelvis                     OFFSET    a segment's origin from its parent's joint,
//! {                                         in metres, body frame at N-pose
//!   OFFSET 0 0 0                  CHANNELS  root: Xposition Yposition Zposition, then
//!   CHANNELS 6 Xposition ...                every joint: Zrotation Xrotation Yrotation
//!   JOINT thorax { ... }          End Site  a leaf segment's end (direction * length)
//! }
//! MOTION
//! Frames: 2                       one line per frame: the root's position (metres),
//! Frame Time: 0.010000            then every joint's Z, X, Y angles (degrees)
//! 0.0 0.9 0.0 0.0 0.0 0.0 ...
//! ```
//!
//! A joint's rotation is its segment's, relative to its parent's, about
//! the rest pose: `rest_from_child = A_parent^-1 * A_child` with
//! `A = scene_from_seg * seg_from_body(N)` (the segment's frame turned back
//! to the body frame it had in N-pose, so that N-pose is all zeros). The
//! channel order Z X Y means `rest_from_child = Rz(z) * Rx(x) * Ry(y)`,
//! glam's [`EulerRot::ZXY`]. The scene frame is y up
//! (x forward, z right), as BVH expects.

use alloc::vec::Vec;
use core::fmt::{self, Write};

use glam::{EulerRot, Quat};

use crate::skeleton::{Skeleton, SkeletonPose};

/// Segments in depth-first order (the order of the channels), from the
/// root.
fn depth_first(skeleton: &Skeleton) -> Vec<usize> {
    let segments = skeleton.segments();
    let mut order = Vec::with_capacity(segments.len());
    let mut stack = Vec::with_capacity(segments.len());
    stack.extend(segments.iter().position(|s| s.parent.is_none()));
    while let Some(i) = stack.pop() {
        order.push(i);
        // children pushed in reverse so that they come out in order
        for c in (0..segments.len()).rev() {
            if segments[c].parent == Some(i) {
                stack.push(c);
            }
        }
    }
    order
}

/// Writes the `HIERARCHY` section: every segment as a joint, leaves with an
/// `End Site`.
///
/// # Errors
///
/// Whatever `out` returns.
///
/// # Example
///
/// ```
/// use mimu_calib::{formats::bvh, skeleton::Skeleton};
///
/// let mut text = String::new();
/// bvh::write_hierarchy(&mut text, &Skeleton::paper_ten_link())?;
/// assert!(text.starts_with("HIERARCHY\nROOT pelvis\n"));
/// assert_eq!(text.matches("End Site").count(), 4); // forearms and shanks
/// # Ok::<(), core::fmt::Error>(())
/// ```
pub fn write_hierarchy(out: &mut impl Write, skeleton: &Skeleton) -> fmt::Result {
    let segments = skeleton.segments();
    writeln!(out, "HIERARCHY")?;
    // Depth first, closing braces as the depth falls.
    let order = depth_first(skeleton);
    let depth = |mut i: usize| {
        let mut d = 0;
        while let Some(p) = segments[i].parent {
            i = p;
            d += 1;
        }
        d
    };
    let pad = |out: &mut dyn Write, d: usize| -> fmt::Result {
        for _ in 0..d {
            out.write_str("  ")?;
        }
        Ok(())
    };
    let mut open: Vec<usize> = Vec::new();
    for &i in &order {
        let seg = &segments[i];
        let d = depth(i);
        while open.len() > d {
            open.pop();
            pad(out, open.len())?;
            writeln!(out, "}}")?;
        }
        pad(out, d)?;
        if seg.parent.is_none() {
            writeln!(out, "ROOT {}", seg.name)?;
        } else {
            writeln!(out, "JOINT {}", seg.name)?;
        }
        pad(out, d)?;
        writeln!(out, "{{")?;
        let o = if seg.parent.is_none() {
            glam::Vec3::ZERO
        } else {
            seg.origin_m
        };
        pad(out, d + 1)?;
        writeln!(out, "OFFSET {:.6} {:.6} {:.6}", o.x, o.y, o.z)?;
        pad(out, d + 1)?;
        if seg.parent.is_none() {
            writeln!(
                out,
                "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"
            )?;
        } else {
            writeln!(out, "CHANNELS 3 Zrotation Xrotation Yrotation")?;
        }
        if !segments.iter().any(|s| s.parent == Some(i)) {
            let e = seg.direction * seg.length_m;
            pad(out, d + 1)?;
            writeln!(out, "End Site")?;
            pad(out, d + 1)?;
            writeln!(out, "{{")?;
            pad(out, d + 2)?;
            writeln!(out, "OFFSET {:.6} {:.6} {:.6}", e.x, e.y, e.z)?;
            pad(out, d + 1)?;
            writeln!(out, "}}")?;
        }
        open.push(i);
    }
    while open.pop().is_some() {
        pad(out, open.len())?;
        writeln!(out, "}}")?;
    }
    Ok(())
}

/// Writes the `MOTION` header: the number of frames and the frame time in
/// seconds.
///
/// # Errors
///
/// Whatever `out` returns.
///
/// # Example
///
/// ```
/// let mut text = String::new();
/// mimu_calib::formats::bvh::write_motion_header(&mut text, 3, 0.01)?;
/// assert_eq!(text, "MOTION\nFrames: 3\nFrame Time: 0.010000\n");
/// # Ok::<(), core::fmt::Error>(())
/// ```
pub fn write_motion_header(out: &mut impl Write, frames: usize, frame_time_s: f32) -> fmt::Result {
    writeln!(out, "MOTION")?;
    writeln!(out, "Frames: {frames}")?;
    writeln!(out, "Frame Time: {frame_time_s:.6}")
}

/// The joint rotation written for segment `i`: `A_parent^-1 * A_child`,
/// `A = scene_from_seg * seg_from_body(N)` (for the root, `A_root`).
///
/// # Panics
///
/// If `i` or `pose` do not fit `skeleton`.
///
/// # Example
///
/// ```
/// use mimu_calib::{Quat, Vec3, formats::bvh::rest_from_child, skeleton::{Skeleton, SkeletonPose}};
///
/// let skeleton = Skeleton::paper_ten_link();
/// let n = skeleton.segments().len();
/// let mut pose = SkeletonPose {
///     scene_from_seg: vec![Quat::IDENTITY; n],
///     parent_from_child: vec![Quat::IDENTITY; n],
///     joint_m: vec![Vec3::ZERO; n],
///     end_m: vec![Vec3::ZERO; n],
/// };
/// pose.scene_from_seg[7] = Quat::from_rotation_z(-0.5); // the right shank, bent back
/// assert_eq!(rest_from_child(&skeleton, &pose, 7), Quat::from_rotation_z(-0.5));
/// ```
#[must_use]
pub fn rest_from_child(skeleton: &Skeleton, pose: &SkeletonPose, i: usize) -> Quat {
    let segments = skeleton.segments();
    let a = |k: usize| pose.scene_from_seg[k] * segments[k].seg_from_body_n;
    match segments[i].parent {
        None => crate::rotation::canonical(a(i)),
        Some(p) => crate::rotation::canonical(a(p).conjugate() * a(i)),
    }
}

/// Writes one `MOTION` line: the root's position, then every joint's Z, X,
/// Y angles in degrees, depth first.
///
/// # Errors
///
/// Whatever `out` returns; [`fmt::Error`] if `pose` has another number of
/// segments than `skeleton`.
///
/// # Example
///
/// ```
/// use mimu_calib::{CalibrationOptions, Method, Vec3, formats::bvh, sim::{Session, SessionConfig, SEGMENT_NAMES}};
/// use mimu_calib::skeleton::Skeleton;
///
/// let session = Session::generate(&SessionConfig::default());
/// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
/// let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
/// let rig = Skeleton::paper_ten_link().bind(&calibration, &pairs)?;
/// let (mut pose, mut body) = (calibration.new_pose(), rig.new_skeleton_pose());
///
/// let mut text = String::new();
/// bvh::write_hierarchy(&mut text, rig.skeleton()).expect("a String takes all");
/// bvh::write_motion_header(&mut text, 1, 0.01).expect("a String takes all");
/// calibration.apply(session.frame(0), &mut pose)?;
/// rig.solve(&pose, Vec3::new(0.0, 0.9, 0.0), &mut body)?;
/// bvh::write_frame(&mut text, rig.skeleton(), &body).expect("a String takes all");
/// assert!(text.lines().last().expect("a frame").starts_with("0.000000 0.900000 0.000000"));
/// # Ok::<(), mimu_calib::Error>(())
/// ```
pub fn write_frame(out: &mut impl Write, skeleton: &Skeleton, pose: &SkeletonPose) -> fmt::Result {
    let n = skeleton.segments().len();
    if pose.scene_from_seg.len() != n || pose.joint_m.len() != n {
        return Err(fmt::Error);
    }
    let order = depth_first(skeleton);
    let mut first = true;
    let mut value = |out: &mut dyn Write, v: f32| -> fmt::Result {
        if !first {
            out.write_char(' ')?;
        }
        first = false;
        write!(out, "{v:.6}")
    };
    if let Some(&root) = order.first() {
        let p = pose.joint_m[root];
        for v in [p.x, p.y, p.z] {
            value(out, v)?;
        }
    }
    for &i in &order {
        let (z, x, y) = rest_from_child(skeleton, pose, i).to_euler(EulerRot::ZXY);
        for v in [z, x, y] {
            value(out, v.to_degrees())?;
        }
    }
    writeln!(out)
}
