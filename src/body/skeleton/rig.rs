//! A calibration bound to a skeleton ([`Rig`]) and one frame of it
//! ([`SkeletonPose`]): every segment in the scene, relative to its parent,
//! and where its joints are.

use alloc::vec;
use alloc::vec::Vec;

use glam::{Quat, Vec3};

use super::{Skeleton, SkeletonError};
use crate::apply::Pose;
use crate::calib::SensorId;
use crate::calib::formulas::to_scene;
use crate::math::rotation::canonical;

/// A calibration bound to a skeleton: turns each [`Pose`] into a
/// [`SkeletonPose`].
#[derive(Debug, Clone, PartialEq)]
pub struct Rig {
    pub(super) skeleton: Skeleton,
    pub(super) sensor_of: Vec<Option<usize>>,
    pub(super) glob_from_body_n: Quat,
}

/// One frame of a skeleton: every segment's orientation in the scene and
/// relative to its parent, and where its joints are. Reusable.
#[derive(Debug, Clone, PartialEq)]
pub struct SkeletonPose {
    /// `scene_from_seg` of every segment, (4.2).
    pub scene_from_seg: Vec<Quat>,
    /// `parent_from_child` of every segment (for the root, `scene_from_seg`).
    pub parent_from_child: Vec<Quat>,
    /// Every segment's proximal joint, in metres in the scene frame.
    pub joint_m: Vec<Vec3>,
    /// Every segment's distal end, in metres in the scene frame.
    pub end_m: Vec<Vec3>,
}

impl Rig {
    /// The sensor on segment `segment` (its index in the skeleton), if
    /// any.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, sim::{Session, SessionConfig, SEGMENT_NAMES}};
    /// use mimu_calib::skeleton::Skeleton;
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let rig = Skeleton::paper_ten_link().bind(&calibration, &[("r_thigh", "r_thigh")])?;
    /// assert_eq!(rig.sensor_on(6), calibration.sensor_id("r_thigh"));
    /// assert_eq!(rig.sensor_on(7), None); // the shank's sensor was not bound
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn sensor_on(&self, segment: usize) -> Option<SensorId> {
        self.sensor_of.get(segment).copied().flatten().map(SensorId)
    }

    /// The skeleton.
    ///
    /// # Example
    ///
    /// See [`Rig::solve`].
    #[must_use]
    pub fn skeleton(&self) -> &Skeleton {
        &self.skeleton
    }

    /// Buffers for [`Rig::solve`]; allocates, `solve` does not.
    ///
    /// # Example
    ///
    /// See [`Rig::solve`].
    #[must_use]
    pub fn new_skeleton_pose(&self) -> SkeletonPose {
        let n = self.skeleton.segments.len();
        SkeletonPose {
            scene_from_seg: vec![Quat::IDENTITY; n],
            parent_from_child: vec![Quat::IDENTITY; n],
            joint_m: vec![Vec3::ZERO; n],
            end_m: vec![Vec3::ZERO; n],
        }
    }

    /// One frame: orientations from the calibrated `pose` (see
    /// [`Calibration::apply`](crate::Calibration::apply)), positions by forward kinematics from the
    /// root at `root_m` (metres, scene frame).
    ///
    /// ```text
    /// scene_from_seg   = glob_from_body(N)^-1 * glob_from_seg                (4.2)
    ///                    (no sensor: scene_from_parent * seg_p_from_seg_c(N))
    /// parent_from_child = scene_from_parent^-1 * scene_from_child          (3.13)
    /// joint   = joint_parent + scene_from_parent * seg_from_body_p(N) * origin
    /// end     = joint + scene_from_seg * seg_from_body(N) * direction * length
    /// ```
    ///
    /// No allocation.
    ///
    /// # Errors
    ///
    /// [`SkeletonError::WrongLength`] if `out` was made by another rig.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, Vec3, sim::{Session, SessionConfig, SEGMENT_NAMES}};
    /// use mimu_calib::skeleton::Skeleton;
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
    /// let rig = Skeleton::paper_ten_link().bind(&calibration, &pairs)?;
    /// let (mut pose, mut body) = (calibration.new_pose(), rig.new_skeleton_pose());
    /// calibration.apply(session.frame(0), &mut pose)?; // N-pose
    /// rig.solve(&pose, Vec3::ZERO, &mut body)?;
    /// let ankle = body.end_m[rig.skeleton().segment_index("r_shank").expect("there")];
    /// assert!((ankle.y + 0.491 * 1.75).abs() < 1e-3); // hip to ankle, straight down
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn solve(
        &self,
        pose: &Pose,
        root_m: Vec3,
        out: &mut SkeletonPose,
    ) -> Result<(), SkeletonError> {
        let n = self.skeleton.segments.len();
        for len in [
            out.scene_from_seg.len(),
            out.parent_from_child.len(),
            out.joint_m.len(),
            out.end_m.len(),
        ] {
            if len != n {
                return Err(SkeletonError::WrongLength {
                    expected: n,
                    got: len,
                });
            }
        }
        let glob_from_seg = pose.glob_from_seg_all();
        for (i, seg) in self.skeleton.segments.iter().enumerate() {
            let sensor = self.sensor_of[i].filter(|&s| s < glob_from_seg.len());
            let scene_from_seg = match (sensor, seg.parent) {
                (Some(s), _) => to_scene(self.glob_from_body_n, glob_from_seg[s]),
                (None, Some(p)) => {
                    // rigid to the parent, as in N-pose: seg_p_from_seg_c(N)
                    let parent = &self.skeleton.segments[p];
                    canonical(
                        out.scene_from_seg[p]
                            * parent.seg_from_body_n
                            * seg.seg_from_body_n.conjugate(),
                    )
                }
                (None, None) => to_scene(
                    self.glob_from_body_n,
                    pose.glob_from_body() * seg.seg_from_body_n.conjugate(),
                ),
            };
            out.scene_from_seg[i] = scene_from_seg;
            let (joint, parent_from_child) = match seg.parent {
                None => (
                    root_m + scene_from_seg * seg.seg_from_body_n * seg.origin_m,
                    scene_from_seg,
                ),
                Some(p) => {
                    let parent = &self.skeleton.segments[p];
                    let scene_from_parent = out.scene_from_seg[p];
                    (
                        out.joint_m[p] + scene_from_parent * parent.seg_from_body_n * seg.origin_m,
                        canonical(scene_from_parent.conjugate() * scene_from_seg),
                    )
                }
            };
            out.joint_m[i] = joint;
            out.parent_from_child[i] = parent_from_child;
            out.end_m[i] =
                joint + scene_from_seg * seg.seg_from_body_n * seg.direction * seg.length_m;
        }
        Ok(())
    }
}
