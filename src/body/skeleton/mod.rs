//! Skeletons: a tree of named segments with lengths and rest directions, the
//! paper's ten-link model, a calibration bound to a skeleton, and per frame
//! every joint's rotation and every joint's position by forward kinematics.
//!
//! Frames follow the crate's [conventions](crate#conventions). Every length
//! and direction is given in the body frame at N-pose (x forward, y up,
//! z right); positions come out in the scene frame of (4.2), the body frame
//! as it was at N-pose, in metres.

use alloc::string::{String, ToString};
use alloc::vec;
use alloc::vec::Vec;

mod names;
mod presets;
mod rig;

pub use crate::body::rig_for::{rig_for, segments_of};
pub use names::{KNOWN_SENSOR_NAMES, known_segment, segment_map};
#[cfg(feature = "sim")]
pub(crate) use presets::TEN_LINK;
pub use presets::winter;
pub use rig::{Rig, SkeletonPose};

use glam::{Quat, Vec3};

pub use crate::body::error::SkeletonError;
use crate::calib::Calibration;
use crate::math::rotation::{angle_between_rad, check_quat, check_unit_vec3};

/// One segment of a [`Skeleton`].
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Segment {
    /// Its name.
    pub name: String,
    /// Its parent's index (`None` for the root).
    pub parent: Option<usize>,
    /// Where its proximal joint is, from its parent's proximal joint (for
    /// the root: from the root position), in metres, body frame at N-pose.
    pub origin_m: Vec3,
    /// The unit direction in which it extends from its proximal joint, body
    /// frame at N-pose.
    pub direction: Vec3,
    /// Its length in metres.
    pub length_m: f32,
    /// `seg_from_body(N)`: the body frame seen from the segment's frame at
    /// N-pose (identity where the two coincide, as in the paper's model).
    pub seg_from_body_n: Quat,
}

/// What to add to a [`SkeletonBuilder`]: a segment, naming its parent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentSpec<'a> {
    /// The segment's name, unique in the skeleton.
    pub name: &'a str,
    /// Its parent's name, already added; `None` for the root.
    pub parent: Option<&'a str>,
    /// See [`Segment::origin_m`].
    pub origin_m: Vec3,
    /// See [`Segment::direction`] (unit).
    pub direction: Vec3,
    /// See [`Segment::length_m`] (finite, not negative).
    pub length_m: f32,
    /// See [`Segment::seg_from_body_n`] (unit).
    pub seg_from_body_n: Quat,
}

/// Builds a [`Skeleton`] segment by segment. A parent must be added before
/// its children, so no cycle can form; every number is checked.
#[derive(Debug, Clone, Default)]
pub struct SkeletonBuilder {
    segments: Vec<Segment>,
}

impl SkeletonBuilder {
    /// An empty builder.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Quat, Vec3, skeleton::{SegmentSpec, SkeletonBuilder}};
    ///
    /// let mut b = SkeletonBuilder::new();
    /// b.add(SegmentSpec { name: "thigh", parent: None, origin_m: Vec3::ZERO,
    ///     direction: -Vec3::Y, length_m: 0.43, seg_from_body_n: Quat::IDENTITY })?;
    /// b.add(SegmentSpec { name: "shank", parent: Some("thigh"), origin_m: Vec3::new(0.0, -0.43, 0.0),
    ///     direction: -Vec3::Y, length_m: 0.43, seg_from_body_n: Quat::IDENTITY })?;
    /// let leg = b.build()?;
    /// assert_eq!(leg.segments()[1].parent, Some(0));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a segment; returns its index.
    ///
    /// # Errors
    ///
    /// [`SkeletonError::DuplicateSegment`] for a name already used;
    /// [`SkeletonError::UnknownSegment`] for a parent not yet added;
    /// [`SkeletonError::SecondRoot`] for a second segment without a parent;
    /// [`SkeletonError::BadSegment`] for a non-finite origin, a non-unit direction
    /// or rotation, or a length that is negative or not finite.
    ///
    /// # Example
    ///
    /// See [`SkeletonBuilder::new`].
    pub fn add(&mut self, spec: SegmentSpec<'_>) -> Result<usize, SkeletonError> {
        if self.segments.iter().any(|s| s.name == spec.name) {
            return Err(SkeletonError::DuplicateSegment {
                name: spec.name.to_string(),
            });
        }
        let parent =
            match spec.parent {
                None => {
                    if self.segments.iter().any(|s| s.parent.is_none()) {
                        return Err(SkeletonError::SecondRoot {
                            name: spec.name.to_string(),
                        });
                    }
                    None
                }
                Some(p) => Some(self.segments.iter().position(|s| s.name == p).ok_or_else(
                    || SkeletonError::UnknownSegment {
                        name: p.to_string(),
                    },
                )?),
            };
        let bad = |what: &str| SkeletonError::BadSegment {
            name: spec.name.to_string(),
            what: what.to_string(),
        };
        if !spec.origin_m.is_finite() {
            return Err(bad("origin_m is not finite"));
        }
        let direction =
            check_unit_vec3(spec.direction).map_err(|_| bad("direction is not a unit vector"))?;
        let seg_from_body_n = check_quat(spec.seg_from_body_n)
            .map_err(|_| bad("seg_from_body_n is not a unit quaternion"))?;
        if !(spec.length_m.is_finite() && spec.length_m >= 0.0) {
            return Err(bad("length_m is negative or not finite"));
        }
        self.segments.push(Segment {
            name: spec.name.to_string(),
            parent,
            origin_m: spec.origin_m,
            direction,
            length_m: spec.length_m,
            seg_from_body_n,
        });
        Ok(self.segments.len() - 1)
    }

    /// The skeleton.
    ///
    /// # Errors
    ///
    /// [`SkeletonError::UnknownSegment`] if no segment was added (there is no root).
    ///
    /// # Example
    ///
    /// See [`SkeletonBuilder::new`].
    pub fn build(self) -> Result<Skeleton, SkeletonError> {
        if self.segments.is_empty() {
            return Err(SkeletonError::UnknownSegment {
                name: String::from("(root)"),
            });
        }
        Ok(Skeleton {
            segments: self.segments,
        })
    }
}

impl From<&Skeleton> for SkeletonBuilder {
    /// A builder holding `skeleton`'s segments, to extend it.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Quat, Vec3, skeleton::{SegmentSpec, Skeleton, SkeletonBuilder}};
    ///
    /// let mut b = SkeletonBuilder::from(&Skeleton::paper_ten_link());
    /// b.add(SegmentSpec { name: "r_hand", parent: Some("r_forearm"), origin_m: Vec3::new(0.0, -0.255, 0.0),
    ///     direction: -Vec3::Y, length_m: 0.19, seg_from_body_n: Quat::IDENTITY })?;
    /// let s = b.build()?;
    /// assert_eq!((s.segments().len(), s.segment_index("r_hand")), (11, Some(10)));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    fn from(skeleton: &Skeleton) -> Self {
        Self {
            segments: skeleton.segments.clone(),
        }
    }
}

/// A tree of segments, parents before children, the root first.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Skeleton {
    segments: Vec<Segment>,
}

impl Skeleton {
    /// The segments, parents before children, the root first.
    ///
    /// # Example
    ///
    /// See [`Skeleton::paper_ten_link`].
    #[must_use]
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// The skeleton of the segments `keep` and every one of their
    /// ancestors (so that it stays one tree from the root), in this
    /// skeleton's order: for a file or a view of only the segments worn
    /// (a BVH of a lower-body recording has no arms and no head).
    ///
    /// # Errors
    ///
    /// [`SkeletonError::UnknownSegment`] for a name that is not a segment here.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::skeleton::Skeleton;
    ///
    /// let full = Skeleton::full_body_for_height(1.75)?;
    /// let worn = full.pruned(&["pelvis", "thorax", "r_shank", "l_foot"])?;
    /// let names: Vec<&str> = worn.segments().iter().map(|g| g.name.as_str()).collect();
    /// // the thighs and the left shank stay: the worn segments hang from them
    /// assert_eq!(names, ["pelvis", "thorax", "r_thigh", "r_shank", "l_thigh", "l_shank", "l_foot"]);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn pruned(&self, keep: &[&str]) -> Result<Self, SkeletonError> {
        let mut kept = alloc::vec![false; self.segments.len()];
        for name in keep {
            let mut i = self
                .segment_index(name)
                .ok_or_else(|| SkeletonError::UnknownSegment {
                    name: String::from(*name),
                })?;
            loop {
                kept[i] = true;
                match self.segments[i].parent {
                    Some(p) => i = p,
                    None => break,
                }
            }
        }
        let mut b = SkeletonBuilder::new();
        for (seg, _) in self.segments.iter().zip(&kept).filter(|(_, k)| **k) {
            b.add(SegmentSpec {
                name: &seg.name,
                parent: seg.parent.map(|p| self.segments[p].name.as_str()),
                origin_m: seg.origin_m,
                direction: seg.direction,
                length_m: seg.length_m,
                seg_from_body_n: seg.seg_from_body_n,
            })?;
        }
        b.build()
    }

    /// The index of the segment called `name`.
    ///
    /// # Example
    ///
    /// See [`Skeleton::paper_ten_link`].
    #[must_use]
    pub fn segment_index(&self, name: &str) -> Option<usize> {
        self.segments.iter().position(|s| s.name == name)
    }

    /// Binds a calibration to this skeleton: `sensor_on_segment` pairs
    /// each sensor's name with its segment's name. Segments without a
    /// sensor follow their parent rigidly (as they were in N-pose); a root
    /// without one follows the body frame of (3.11).
    ///
    /// # Errors
    ///
    /// [`SkeletonError::SegmentNotInSkeleton`] / [`SkeletonError::SensorNotInCalibration`]
    /// for a name that is not there (each lists the names that are);
    /// [`SkeletonError::SegmentHasTwoSensors`] for a segment
    /// named twice; [`SkeletonError::ModelMismatch`] if a sensor was calibrated with
    /// another `seg_from_body_n` than its segment has here (more than 0.01
    /// degree apart).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, sim::{Session, SessionConfig, SEGMENT_NAMES}};
    /// use mimu_calib::skeleton::Skeleton;
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
    /// let rig = Skeleton::paper_ten_link().bind(&calibration, &pairs)?;
    /// # let _ = rig;
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn bind(
        &self,
        calibration: &Calibration,
        sensor_on_segment: &[(&str, &str)],
    ) -> Result<Rig, SkeletonError> {
        let mut sensor_of: Vec<Option<usize>> = vec![None; self.segments.len()];
        for &(sensor, segment) in sensor_on_segment {
            let s = calibration.sensor_id(sensor).ok_or_else(|| {
                SkeletonError::SensorNotInCalibration {
                    name: sensor.to_string(),
                    sensors: calibration
                        .sensors()
                        .iter()
                        .map(|s| s.name.clone())
                        .collect(),
                }
            })?;
            let g =
                self.segment_index(segment)
                    .ok_or_else(|| SkeletonError::SegmentNotInSkeleton {
                        name: segment.to_string(),
                        segments: self.segments.iter().map(|s| s.name.clone()).collect(),
                    })?;
            if sensor_of[g].is_some() {
                return Err(SkeletonError::SegmentHasTwoSensors {
                    segment: segment.to_string(),
                });
            }
            let calibrated = calibration.sensors()[s.index()].seg_from_body_n;
            if angle_between_rad(calibrated, self.segments[g].seg_from_body_n).to_degrees() > 0.01 {
                return Err(SkeletonError::ModelMismatch {
                    sensor: sensor.to_string(),
                });
            }
            sensor_of[g] = Some(s.index());
        }
        Ok(Rig {
            skeleton: self.clone(),
            sensor_of,
            glob_from_body_n: calibration.glob_from_body_n(),
        })
    }
}
