//! BVH export of a skeleton animation (Biovision hierarchy, as Blender,
//! Autodesk MotionBuilder and SlimeVR read it).
//!
//! ```text
//! HIERARCHY                       the skeleton at rest (N-pose), depth first:
//! ROOT pelvis                     OFFSET    a segment's origin from its parent's joint,
//! {                                         in metres
//!   OFFSET 0 0 0                  CHANNELS  root: Xposition Yposition Zposition and its
//!   CHANNELS 6 Xposition ...                rotation channels; every joint: three
//!   JOINT thorax { ... }                    rotation channels, in its own order
//! }                               End Site  a leaf segment's end (direction * length)
//! MOTION
//! Frames: 2                       one line per frame: the root's position (metres),
//! Frame Time: 0.010000            then every joint's angles (degrees), in the order
//! 0.0 0.9 0.0 0.0 0.0 0.0 ...     its CHANNELS line names them
//! ```
//!
//! A joint's rotation is its segment's, relative to its parent's, about
//! the rest pose: `rest_from_child = A_parent^-1 * A_child` with
//! `A = scene_from_seg * seg_from_body(N)` (the segment's frame turned back
//! to the body frame it had in N-pose, so that N-pose is all zeros). The
//! channels `Zrotation Yrotation Xrotation` mean `rest_from_child = Rz(z)
//! Ry(y) Rx(x)`, glam's [`EulerRot::ZYX`].
//!
//! **Channel orders** are chosen per joint so that no common pose sits at a
//! gimbal lock (the middle angle at 90 degrees, where the first and last
//! mix and jump): the middle axis is the segment's own long axis, about
//! which no joint turns 90 degrees (arms, legs, trunk, head: `Z Y X`, with
//! flexion first; the feet, along the forward axis: `Z X Y`); the root
//! turns about up first (`Y Z X`), so that turning around is its first
//! angle. A T-pose, arms raised forward, walking and turning are all far
//! from a lock (tested).
//!
//! **Angles are unwrapped** by [`BvhWriter`]: each is written within 180
//! degrees of its value in the frame before, so that nothing interpolating
//! channels sees a jump of 360.
//!
//! **Front.** The scene is y up; [`Front`] says where the subject faces:
//! `+x` (the crate's body frame as it is) or `+z` (the convention of most
//! mocap BVH files, and what Blender's default import shows from the front,
//! facing the viewer at -y).

use alloc::vec::Vec;
use core::fmt::{self, Write};

use glam::{EulerRot, Quat};

use crate::body::joints::ShoulderSequence;
use crate::body::skeleton::{Skeleton, SkeletonPose};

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

/// Where the subject faces in the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Front {
    /// Facing +x, right toward +z: the crate's body frame as it is.
    #[default]
    PlusX,
    /// Facing +z, right toward -x: most mocap BVH files; Blender's default
    /// import then shows the subject from the front (facing -y).
    PlusZ,
}

impl Front {
    /// `file_from_scene`: the turn about up from the scene to the file.
    fn file_from_scene(self) -> Quat {
        match self {
            Self::PlusX => Quat::IDENTITY,
            Self::PlusZ => Quat::from_rotation_y(-core::f32::consts::FRAC_PI_2),
        }
    }
}

/// An axis of the file's frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Axis {
    X,
    Y,
    Z,
}

impl Axis {
    /// The file-frame axis closest to `v`.
    fn of(v: glam::Vec3) -> Self {
        let a = v.abs();
        if a.y >= a.x && a.y >= a.z {
            Self::Y
        } else if a.x >= a.z {
            Self::X
        } else {
            Self::Z
        }
    }
    fn name(self) -> &'static str {
        match self {
            Self::X => "Xrotation",
            Self::Y => "Yrotation",
            Self::Z => "Zrotation",
        }
    }
}

/// The Euler sequence of three distinct axes.
fn euler(order: [Axis; 3]) -> EulerRot {
    use Axis::{X, Y, Z};
    match order {
        [X, Y, Z] => EulerRot::XYZ,
        [X, Z, Y] => EulerRot::XZY,
        [Y, X, Z] => EulerRot::YXZ,
        [Y, Z, X] => EulerRot::YZX,
        [Z, X, Y] => EulerRot::ZXY,
        _ => EulerRot::ZYX,
    }
}

/// A segment's channels by the module's rule: the root about up first,
/// every other joint with its own long axis in the middle.
fn default_channels(seg: &crate::body::skeleton::Segment, front: Front) -> [Axis; 3] {
    let r = front.file_from_scene();
    let right = Axis::of(r * glam::Vec3::Z);
    let forward = Axis::of(r * glam::Vec3::X);
    if seg.parent.is_none() {
        return [Axis::Y, right, forward];
    }
    let along = Axis::of(r * seg.seg_from_body_n.conjugate() * seg.direction);
    match along {
        Axis::Y => [right, Axis::Y, forward],
        a if a == forward => [right, forward, Axis::Y],
        _ => [forward, right, Axis::Y],
    }
}

/// Writes a skeleton's animation as BVH: the hierarchy, the motion header,
/// then a frame at a time, each joint in its own channel order and every
/// angle unwrapped against the frame before (see the [module docs](self)).
#[derive(Debug, Clone)]
pub struct BvhWriter {
    skeleton: Skeleton,
    front: Front,
    order: Vec<usize>,
    channels: Vec<[Axis; 3]>,
    previous: Option<Vec<f32>>,
    /// Where the root's joint is in the file, from its segment's origin at
    /// rest: the origin, or the root's far end when its children's origins
    /// average to the origin (see [`root_pivot`]).
    root_pivot: glam::Vec3,
}

/// The root's joint in the file, from its segment's origin at rest: its far
/// end (`direction * length`) when its children's origins average to
/// within a millimetre of its origin (a lower body: the hips either side of
/// the pelvis), else the origin. Blender gives a joint with children the
/// mean of their offsets as its bone, and warns of a zero-length bone
/// there ("zero length node found"); with the joint at the pelvis's top
/// the bone is the pelvis. Every position in the file is the same either
/// way: the root's position channels follow the joint.
fn root_pivot(skeleton: &Skeleton) -> glam::Vec3 {
    let segments = skeleton.segments();
    let Some(root) = segments.iter().position(|s| s.parent.is_none()) else {
        return glam::Vec3::ZERO;
    };
    let children: Vec<glam::Vec3> = segments
        .iter()
        .filter(|s| s.parent == Some(root))
        .map(|s| s.origin_m)
        .collect();
    #[allow(clippy::cast_precision_loss)]
    let mean = children.iter().copied().sum::<glam::Vec3>() / children.len().max(1) as f32;
    let far = segments[root].direction * segments[root].length_m;
    if children.len() > 1 && mean.length() < 1e-3 && far.length() >= 1e-3 {
        far
    } else {
        glam::Vec3::ZERO
    }
}

impl BvhWriter {
    /// A writer for `skeleton`, the subject facing `front` in the file.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::formats::bvh::{BvhWriter, Front};
    /// use mimu_calib::skeleton::Skeleton;
    ///
    /// let w = BvhWriter::new(&Skeleton::paper_ten_link(), Front::PlusZ);
    /// let mut text = String::new();
    /// w.write_hierarchy(&mut text)?;
    /// assert!(text.contains("JOINT r_upper_arm"));
    /// // facing +z, the right shoulder is toward -x
    /// assert!(text.contains("OFFSET -0.226625 0.329000 0.000000"));
    /// # Ok::<(), core::fmt::Error>(())
    /// ```
    #[must_use]
    pub fn new(skeleton: &Skeleton, front: Front) -> Self {
        let order = depth_first(skeleton);
        let channels = order
            .iter()
            .map(|&i| default_channels(&skeleton.segments()[i], front))
            .collect();
        Self {
            skeleton: skeleton.clone(),
            front,
            order,
            channels,
            previous: None,
            root_pivot: root_pivot(skeleton),
        }
    }

    /// The upper arms' channels in the shoulder's `sequence`, in the body
    /// frame's axes (as [`joints`](crate::joints) decomposes it):
    /// [`ShoulderSequence::Xzy`] writes forward, right, along the arm
    /// (`Xrotation Zrotation Yrotation` facing +x), so that the file's
    /// angles lock only with an arm straight forward;
    /// [`ShoulderSequence::Zxy`] right, forward, along (OpenSim's, locked
    /// with an arm straight out sideways). A BVH channel list cannot turn
    /// about one axis twice, so [`ShoulderSequence::Isb`]'s Y-X-Y keeps
    /// the default order (right, along, forward: flexion first, locked
    /// only with the humerus turned 90 degrees about itself).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::formats::bvh::{BvhWriter, Front};
    /// use mimu_calib::joints::ShoulderSequence;
    /// use mimu_calib::skeleton::Skeleton;
    ///
    /// let w = BvhWriter::new(&Skeleton::paper_ten_link(), Front::PlusX).with_shoulder(ShoulderSequence::Xzy);
    /// let mut text = String::new();
    /// w.write_hierarchy(&mut text)?;
    /// let arm = text.split("JOINT r_upper_arm").nth(1).expect("the arm");
    /// assert!(arm.lines().find(|l| l.contains("CHANNELS")).expect("channels").contains("Xrotation Zrotation Yrotation"));
    /// # Ok::<(), core::fmt::Error>(())
    /// ```
    #[must_use]
    pub fn with_shoulder(mut self, sequence: ShoulderSequence) -> Self {
        let r = self.front.file_from_scene();
        let (right, forward) = (Axis::of(r * glam::Vec3::Z), Axis::of(r * glam::Vec3::X));
        for (k, &i) in self.order.iter().enumerate() {
            let seg = &self.skeleton.segments()[i];
            if seg.name != "r_upper_arm" && seg.name != "l_upper_arm" {
                continue;
            }
            self.channels[k] = match sequence {
                ShoulderSequence::Isb => default_channels(seg, self.front),
                ShoulderSequence::Xzy => [forward, right, Axis::Y],
                ShoulderSequence::Zxy => [right, forward, Axis::Y],
            };
        }
        self
    }

    /// Writes the `HIERARCHY` section: every segment as a joint, leaves
    /// with an `End Site`.
    ///
    /// # Errors
    ///
    /// Whatever `out` returns.
    ///
    /// # Example
    ///
    /// See [`BvhWriter::new`].
    pub fn write_hierarchy(&self, out: &mut impl Write) -> fmt::Result {
        let segments = self.skeleton.segments();
        let r = self.front.file_from_scene();
        writeln!(out, "HIERARCHY")?;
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
        for (k, &i) in self.order.iter().enumerate() {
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
            let o = match seg.parent {
                None => glam::Vec3::ZERO,
                Some(p) if segments[p].parent.is_none() => r * (seg.origin_m - self.root_pivot),
                Some(_) => r * seg.origin_m,
            };
            pad(out, d + 1)?;
            writeln!(out, "OFFSET {:.6} {:.6} {:.6}", o.x, o.y, o.z)?;
            pad(out, d + 1)?;
            let [a, b, c] = self.channels[k].map(Axis::name);
            if seg.parent.is_none() {
                writeln!(out, "CHANNELS 6 Xposition Yposition Zposition {a} {b} {c}")?;
            } else {
                writeln!(out, "CHANNELS 3 {a} {b} {c}")?;
            }
            if !segments.iter().any(|s| s.parent == Some(i)) {
                let e = r * (seg.direction * seg.length_m);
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

    /// Writes the `MOTION` header: the number of frames and the frame time
    /// in seconds.
    ///
    /// # Errors
    ///
    /// Whatever `out` returns.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{formats::bvh::{BvhWriter, Front}, skeleton::Skeleton};
    ///
    /// let mut text = String::new();
    /// BvhWriter::new(&Skeleton::paper_ten_link(), Front::PlusX).write_motion_header(&mut text, 3, 0.01)?;
    /// assert_eq!(text, "MOTION\nFrames: 3\nFrame Time: 0.010000\n");
    /// # Ok::<(), core::fmt::Error>(())
    /// ```
    pub fn write_motion_header(
        &self,
        out: &mut impl Write,
        frames: usize,
        frame_time_s: f32,
    ) -> fmt::Result {
        write_motion_header(out, frames, frame_time_s)
    }

    /// Writes one `MOTION` line for `pose`: the root's position, then every
    /// joint's angles in degrees, depth first, each unwrapped against the
    /// frame before.
    ///
    /// # Errors
    ///
    /// Whatever `out` returns; [`fmt::Error`] if `pose` has another number
    /// of segments than the skeleton.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, Vec3, sim::{Session, SessionConfig, SEGMENT_NAMES}};
    /// use mimu_calib::formats::bvh::{BvhWriter, Front};
    /// use mimu_calib::skeleton::Skeleton;
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
    /// let rig = Skeleton::paper_ten_link().bind(&calibration, &pairs)?;
    /// let (mut pose, mut body) = (calibration.new_pose(), rig.new_skeleton_pose());
    /// let mut bvh = BvhWriter::new(rig.skeleton(), Front::PlusZ);
    /// let mut text = String::new();
    /// bvh.write_hierarchy(&mut text).expect("a String takes all");
    /// bvh.write_motion_header(&mut text, session.n_frames(), 0.01).expect("a String takes all");
    /// for k in 0..session.n_frames() {
    ///     calibration.apply(session.frame(k), &mut pose)?;
    ///     rig.solve(&pose, Vec3::new(0.0, 0.9, 0.0), &mut body)?;
    ///     bvh.write_frame(&mut text, &body).expect("a String takes all");
    /// }
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn write_frame(&mut self, out: &mut impl Write, pose: &SkeletonPose) -> fmt::Result {
        let values = self.values(pose)?;
        let line = match self.previous.take() {
            Some(previous) if previous.len() == values.len() => values
                .iter()
                .zip(&previous)
                .enumerate()
                .map(|(k, (&v, &p))| if k < 3 { v } else { unwrap_deg(v, p) })
                .collect(),
            _ => values,
        };
        let mut first = true;
        for v in &line {
            if !first {
                out.write_char(' ')?;
            }
            first = false;
            write!(out, "{v:.6}")?;
        }
        self.previous = Some(line);
        writeln!(out)
    }

    /// The frame's values, before unwrapping.
    fn values(&self, pose: &SkeletonPose) -> Result<Vec<f32>, fmt::Error> {
        let n = self.skeleton.segments().len();
        if pose.scene_from_seg.len() != n || pose.joint_m.len() != n {
            return Err(fmt::Error);
        }
        let r = self.front.file_from_scene();
        let mut v = Vec::with_capacity(3 + 3 * n);
        if let Some(&root) = self.order.first() {
            let joint = if self.root_pivot == glam::Vec3::ZERO {
                pose.joint_m[root]
            } else {
                pose.end_m[root]
            };
            let p = r * joint;
            v.extend([p.x, p.y, p.z]);
        }
        for (k, &i) in self.order.iter().enumerate() {
            // the rotation seen in the file's frame
            let q = crate::math::rotation::canonical(
                r * rest_from_child(&self.skeleton, pose, i) * r.conjugate(),
            );
            let (a, b, c) = q.to_euler(euler(self.channels[k]));
            v.extend([a, b, c].map(f32::to_degrees));
        }
        Ok(v)
    }
}

/// `v` moved by whole turns to within 180 degrees of `previous`.
fn unwrap_deg(v: f32, previous: f32) -> f32 {
    let turns = crate::math::floor_f64(f64::from((previous - v + 180.0) / 360.0));
    #[allow(clippy::cast_possible_truncation)]
    let shifted = v + (turns * 360.0) as f32;
    shifted
}

/// Writes the `HIERARCHY` section, the subject facing +x ([`Front::PlusX`]);
/// see [`BvhWriter::write_hierarchy`].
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
    BvhWriter::new(skeleton, Front::PlusX).write_hierarchy(out)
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
/// `A = scene_from_seg * seg_from_body(N)` (for the root, `A_root`), in the
/// scene's frame ([`Front::PlusX`]).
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
        None => crate::math::rotation::canonical(a(i)),
        Some(p) => crate::math::rotation::canonical(a(p).conjugate() * a(i)),
    }
}

/// Writes one `MOTION` line, the subject facing +x, without unwrapping
/// (each frame on its own; [`BvhWriter`] unwraps a whole animation).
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
    BvhWriter::new(skeleton, Front::PlusX).write_frame(out, pose)
}
