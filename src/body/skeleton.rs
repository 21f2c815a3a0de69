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

pub use crate::body::rig_for::{rig_for, segments_of};

use glam::{Quat, Vec3};

use crate::apply::Pose;
pub use crate::body::error::SkeletonError;
use crate::calib::formulas::to_scene;
use crate::calib::{Calibration, SensorId};
use crate::math::rotation::{angle_between_rad, canonical, check_quat, check_unit_vec3};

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

/// Proportions of the paper's ten-link model as fractions of body height,
/// after Winter, *Biomechanics and Motor Control of Human Movement* (4th
/// ed., 2009), figure 4.1 (segment lengths from the heights of the joints):
/// shoulder 0.818, hip 0.530, knee 0.285, ankle 0.039, elbow 0.630, wrist
/// 0.485 of the height; shoulder width 0.259, hip width 0.191.
pub mod winter {
    /// Upper arm: shoulder to elbow, 0.186 of the height as Winter's figure
    /// gives it (his joint heights, 0.818 - 0.630, would give 0.188).
    pub const UPPER_ARM: f32 = 0.186;
    /// Forearm: elbow to wrist, 0.146 of the height as Winter's figure gives
    /// it (his joint heights, 0.630 - 0.485, would give 0.145).
    pub const FOREARM: f32 = 0.146;
    /// Thigh: hip to knee, 0.530 - 0.285.
    pub const THIGH: f32 = 0.245;
    /// Shank: knee to ankle, 0.285 - 0.039.
    pub const SHANK: f32 = 0.246;
    /// Trunk: hip joints to shoulder joints, 0.818 - 0.530.
    pub const TRUNK: f32 = 0.288;
    /// The pelvis link's share of the trunk (hip joints to the lumbar
    /// joint): not in Winter; taken as about the L5/S1-to-L1 height.
    pub const PELVIS: f32 = 0.100;
    /// Shoulder width (between the shoulder joints).
    pub const SHOULDER_WIDTH: f32 = 0.259;
    /// Hip width (between the hip joints).
    pub const HIP_WIDTH: f32 = 0.191;
    /// Head and neck: the shoulder joints' height to the top of the head,
    /// 1.000 - 0.818.
    pub const HEAD: f32 = 0.182;
    /// Hand: wrist to fingertip, 0.485 - 0.377.
    pub const HAND: f32 = 0.108;
    /// Foot: heel to toe (Winter's foot length).
    pub const FOOT: f32 = 0.152;
    /// The ankle joint's height above the floor.
    pub const ANKLE_HEIGHT: f32 = 0.039;
    /// How far the ankle joint is from the heel, as a share of the foot's
    /// length: about a quarter (not in Winter's figure).
    pub const ANKLE_FROM_HEEL: f32 = 0.25;
}

impl Skeleton {
    /// The paper's ten-link model for a person 1.75 m tall: see
    /// [`Skeleton::paper_ten_link_for_height`].
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::skeleton::Skeleton;
    ///
    /// let s = Skeleton::paper_ten_link();
    /// assert_eq!(s.segments().len(), 10);
    /// assert_eq!(s.segment_index("r_shank"), Some(7));
    /// ```
    #[must_use]
    pub fn paper_ten_link() -> Self {
        // 1.75 is a valid height: the model builds.
        Self::paper_ten_link_for_height(1.75).unwrap_or(Self {
            segments: Vec::new(),
        })
    }

    /// The paper's ten-link model scaled to `height_m`, with [`winter`]'s
    /// proportions: pelvis (the root, at the midpoint of the hip joints,
    /// pointing up), thorax, and per side upper arm, forearm (hanging from
    /// the shoulders), thigh and shank (hanging from the hips). Segment
    /// frames coincide with the body frame in N-pose. Indices follow
    /// [`sim::SEGMENT_NAMES`](crate::sim) order: `pelvis`, `thorax`,
    /// `r_upper_arm`, `r_forearm`, `l_upper_arm`, `l_forearm`, `r_thigh`,
    /// `r_shank`, `l_thigh`, `l_shank`.
    ///
    /// # Errors
    ///
    /// [`SkeletonError::BadSegment`] if `height_m` is negative or not finite.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::skeleton::Skeleton;
    ///
    /// let s = Skeleton::paper_ten_link_for_height(1.60)?;
    /// assert!((s.segments()[6].length_m - 0.245 * 1.60).abs() < 1e-6); // r_thigh
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn paper_ten_link_for_height(height_m: f32) -> Result<Self, SkeletonError> {
        Self::preset(height_m, TEN_LINK)
    }

    /// The lower body for a person `height_m` tall, with [`winter`]'s
    /// proportions: `pelvis` (the root), and per side `thigh`, `shank` and
    /// `foot` (`r_` and `l_`), in that order. A foot runs from its ankle
    /// joint (the shank's end) to the toe: forward by three quarters of the
    /// foot's length and down by the ankle's height. Segment frames
    /// coincide with the body frame at N-pose (ISB's foot frame, standing,
    /// is the body frame too).
    ///
    /// # Errors
    ///
    /// [`SkeletonError::BadSegment`] if `height_m` is negative or not finite.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::skeleton::Skeleton;
    ///
    /// let s = Skeleton::lower_body_for_height(1.75)?;
    /// let names: Vec<&str> = s.segments().iter().map(|g| g.name.as_str()).collect();
    /// assert_eq!(names, ["pelvis", "r_thigh", "r_shank", "r_foot", "l_thigh", "l_shank", "l_foot"]);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn lower_body_for_height(height_m: f32) -> Result<Self, SkeletonError> {
        Self::preset(height_m, LOWER_BODY)
    }

    /// The full body for a person `height_m` tall: the ten-link model
    /// ([`Skeleton::paper_ten_link_for_height`], the same indices 0 to 9),
    /// then `head` (on the thorax, up to the top of the head), `r_hand` and
    /// `l_hand` (on the forearms), `r_foot` and `l_foot` (on the shanks, as
    /// in [`Skeleton::lower_body_for_height`]), `r_clavicle` and
    /// `l_clavicle` (on the thorax, from the top of the sternum out to the
    /// shoulder joints: the shoulder girdle, where Xsens MVN's `Shoulder`
    /// sensors are): seventeen segments, the ones a full-body IMU suit
    /// commonly carries sensors on. The upper arms hang from the thorax, as
    /// in the ten-link model, so that a shoulder's angles are the arm's
    /// relative to the thorax (humerothoracic) with or without a clavicle
    /// sensor.
    ///
    /// # Errors
    ///
    /// [`SkeletonError::BadSegment`] if `height_m` is negative or not finite.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::skeleton::Skeleton;
    ///
    /// let s = Skeleton::full_body_for_height(1.75)?;
    /// assert_eq!(s.segments().len(), 17);
    /// assert_eq!(s.segment_index("r_shank"), Some(7)); // as in the ten-link model
    /// assert_eq!(s.segment_index("l_foot"), Some(14));
    /// assert_eq!(s.segment_index("l_clavicle"), Some(16));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn full_body_for_height(height_m: f32) -> Result<Self, SkeletonError> {
        Self::preset(height_m, full_body_names())
    }

    /// The segments `names` of the whole-body table, scaled to `height_m`.
    fn preset<'a>(
        height_m: f32,
        names: impl IntoIterator<Item = &'a str>,
    ) -> Result<Self, SkeletonError> {
        use winter::{
            ANKLE_FROM_HEEL, ANKLE_HEIGHT, FOOT, FOREARM, HAND, HEAD, HIP_WIDTH, PELVIS, SHANK,
            SHOULDER_WIDTH, THIGH, TRUNK, UPPER_ARM,
        };
        let up = Vec3::Y;
        let down = -Vec3::Y;
        let thorax = TRUNK - PELVIS;
        // ankle to toe: forward by the foot's front part, down to the floor
        let toe = Vec3::new(FOOT * (1.0 - ANKLE_FROM_HEEL), -ANKLE_HEIGHT, 0.0);
        // (name, parent, origin, direction, length), as fractions of height
        let table: [(&str, Option<&str>, Vec3, Vec3, f32); 17] = [
            ("pelvis", None, Vec3::ZERO, up, PELVIS),
            ("thorax", Some("pelvis"), up * PELVIS, up, thorax),
            (
                "r_upper_arm",
                Some("thorax"),
                Vec3::new(0.0, thorax, SHOULDER_WIDTH / 2.0),
                down,
                UPPER_ARM,
            ),
            (
                "r_forearm",
                Some("r_upper_arm"),
                down * UPPER_ARM,
                down,
                FOREARM,
            ),
            (
                "l_upper_arm",
                Some("thorax"),
                Vec3::new(0.0, thorax, -SHOULDER_WIDTH / 2.0),
                down,
                UPPER_ARM,
            ),
            (
                "l_forearm",
                Some("l_upper_arm"),
                down * UPPER_ARM,
                down,
                FOREARM,
            ),
            (
                "r_thigh",
                Some("pelvis"),
                Vec3::new(0.0, 0.0, HIP_WIDTH / 2.0),
                down,
                THIGH,
            ),
            ("r_shank", Some("r_thigh"), down * THIGH, down, SHANK),
            (
                "l_thigh",
                Some("pelvis"),
                Vec3::new(0.0, 0.0, -HIP_WIDTH / 2.0),
                down,
                THIGH,
            ),
            ("l_shank", Some("l_thigh"), down * THIGH, down, SHANK),
            ("head", Some("thorax"), up * thorax, up, HEAD),
            ("r_hand", Some("r_forearm"), down * FOREARM, down, HAND),
            ("l_hand", Some("l_forearm"), down * FOREARM, down, HAND),
            (
                "r_foot",
                Some("r_shank"),
                down * SHANK,
                toe.normalize(),
                toe.length(),
            ),
            (
                "l_foot",
                Some("l_shank"),
                down * SHANK,
                toe.normalize(),
                toe.length(),
            ),
            // the shoulder girdle, from the top of the sternum out to the
            // shoulder joint (the arms hang from the thorax all the same)
            (
                "r_clavicle",
                Some("thorax"),
                up * thorax,
                Vec3::Z,
                SHOULDER_WIDTH / 2.0,
            ),
            (
                "l_clavicle",
                Some("thorax"),
                up * thorax,
                -Vec3::Z,
                SHOULDER_WIDTH / 2.0,
            ),
        ];
        let h = height_m;
        if !(h.is_finite() && h >= 0.0) {
            return Err(SkeletonError::BadSegment {
                name: String::from("(all)"),
                what: String::from("the height is negative or not finite"),
            });
        }
        let mut b = SkeletonBuilder::new();
        for name in names {
            let Some(&(name, parent, origin, direction, length)) =
                table.iter().find(|row| row.0 == name)
            else {
                return Err(SkeletonError::UnknownSegment {
                    name: String::from(name),
                });
            };
            b.add(SegmentSpec {
                name,
                parent,
                origin_m: origin * h,
                direction,
                length_m: length * h,
                seg_from_body_n: Quat::IDENTITY,
            })?;
        }
        b.build()
    }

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

/// The ten-link model's segments, in their order (the simulator's too).
pub(crate) const TEN_LINK: [&str; 10] = [
    "pelvis",
    "thorax",
    "r_upper_arm",
    "r_forearm",
    "l_upper_arm",
    "l_forearm",
    "r_thigh",
    "r_shank",
    "l_thigh",
    "l_shank",
];

/// The lower body's segments.
const LOWER_BODY: [&str; 7] = [
    "pelvis", "r_thigh", "r_shank", "r_foot", "l_thigh", "l_shank", "l_foot",
];

/// What the full body adds to the ten-link model, in order.
const FULL_BODY_EXTRAS: [&str; 7] = [
    "head",
    "r_hand",
    "l_hand",
    "r_foot",
    "l_foot",
    "r_clavicle",
    "l_clavicle",
];

/// The full body's segment names, in its order
/// ([`Skeleton::full_body_for_height`]).
fn full_body_names() -> impl Iterator<Item = &'static str> {
    TEN_LINK.into_iter().chain(FULL_BODY_EXTRAS)
}

/// A calibration bound to a skeleton: turns each [`Pose`] into a
/// [`SkeletonPose`].
#[derive(Debug, Clone, PartialEq)]
pub struct Rig {
    skeleton: Skeleton,
    sensor_of: Vec<Option<usize>>,
    glob_from_body_n: Quat,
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
    /// [`Calibration::apply`]), positions by forward kinematics from the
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

/// Sensor names that the data sets this crate reads use, with the segment
/// (of [`Skeleton::full_body_for_height`]) each is on: OpenSim/OpenSense
/// (`pelvis_imu`, `femur_r_imu`, ...), x-io's x-IMU3 IMU-Mocap (`Pelvis`,
/// `Right Upper Leg`, ...) and Xsens MVN's segment names (`Pelvis`, `T8`,
/// `Head`, `RightShoulder`, `RightUpperArm`, `RightForeArm`, `RightHand`,
/// `RightUpperLeg`, `RightLowerLeg`, `RightFoot` and Left: the seventeen
/// an MVN suit carries sensors on; its `L5`, `L3`, `T12`, `Neck` and toes
/// carry none and have no segment here). A sensor named after a segment
/// (`pelvis`, `r_thigh`, ...) is on that segment too; see
/// [`known_segment`].
pub const KNOWN_SENSOR_NAMES: [(&str, &str); 43] = [
    // OpenSim / OpenSense
    ("pelvis_imu", "pelvis"),
    ("torso_imu", "thorax"),
    ("femur_r_imu", "r_thigh"),
    ("tibia_r_imu", "r_shank"),
    ("calcn_r_imu", "r_foot"),
    ("femur_l_imu", "l_thigh"),
    ("tibia_l_imu", "l_shank"),
    ("calcn_l_imu", "l_foot"),
    ("humerus_r_imu", "r_upper_arm"),
    ("radius_r_imu", "r_forearm"),
    ("humerus_l_imu", "l_upper_arm"),
    ("radius_l_imu", "l_forearm"),
    ("head_imu", "head"),
    ("hand_r_imu", "r_hand"),
    ("hand_l_imu", "l_hand"),
    // x-io x-IMU3 IMU-Mocap
    ("Pelvis", "pelvis"),
    ("Torso", "thorax"),
    ("Right Upper Leg", "r_thigh"),
    ("Right Lower Leg", "r_shank"),
    ("Right Foot", "r_foot"),
    ("Left Upper Leg", "l_thigh"),
    ("Left Lower Leg", "l_shank"),
    ("Left Foot", "l_foot"),
    ("Right Upper Arm", "r_upper_arm"),
    ("Right Forearm", "r_forearm"),
    ("Left Upper Arm", "l_upper_arm"),
    ("Left Forearm", "l_forearm"),
    ("Head", "head"),
    // Xsens MVN segment names (Pelvis and Head as x-io's)
    ("T8", "thorax"),
    ("RightShoulder", "r_clavicle"),
    ("LeftShoulder", "l_clavicle"),
    ("RightHand", "r_hand"),
    ("LeftHand", "l_hand"),
    ("LeftForeArm", "l_forearm"),
    ("RightUpperLeg", "r_thigh"),
    ("RightLowerLeg", "r_shank"),
    ("RightFoot", "r_foot"),
    ("LeftUpperLeg", "l_thigh"),
    ("LeftLowerLeg", "l_shank"),
    ("LeftFoot", "l_foot"),
    ("RightUpperArm", "r_upper_arm"),
    ("RightForeArm", "r_forearm"),
    ("LeftUpperArm", "l_upper_arm"),
];

/// The segment a sensor called `name` is known to be on: by
/// [`KNOWN_SENSOR_NAMES`], or a segment's own name (of
/// [`Skeleton::full_body_for_height`]).
///
/// # Example
///
/// ```
/// use mimu_calib::skeleton::known_segment;
///
/// assert_eq!(known_segment("femur_r_imu"), Some("r_thigh"));    // OpenSense
/// assert_eq!(known_segment("Right Lower Leg"), Some("r_shank")); // x-io
/// assert_eq!(known_segment("l_forearm"), Some("l_forearm"));     // the crate's own
/// assert_eq!(known_segment("sensor 7"), None);
/// ```
#[must_use]
pub fn known_segment(name: &str) -> Option<&'static str> {
    KNOWN_SENSOR_NAMES
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, seg)| *seg)
        .or_else(|| full_body_names().find(|seg| *seg == name))
}

/// Which sensor is on which segment (sensor name to segment name), for the
/// sensors `sensors`: from `map`, the text of a `sensor,segment` file (a
/// line each; blank lines and `#` comments allowed), else by
/// [`known_segment`]; sensors on no known segment are left out. Segments
/// are those of [`Skeleton::full_body_for_height`].
///
/// # Errors
///
/// [`SkeletonError::BadCsvLine`] naming the map's line for a line that is not
/// `sensor,segment`, a sensor the recording does not have, or a segment
/// there is not; [`SkeletonError::NoPelvisSensor`] when no sensor is on the pelvis
/// (the reference) by known names.
///
/// # Example
///
/// ```
/// use mimu_calib::skeleton::segment_map;
///
/// let sensors = ["pelvis_imu".to_string(), "femur_r_imu".into(), "box".into()];
/// let known = segment_map(&sensors, None)?;
/// assert_eq!(known["femur_r_imu"], "r_thigh");
/// assert!(!known.contains_key("box")); // on no known segment
/// let mapped = segment_map(&sensors, Some("# mine\nbox,r_shank\npelvis_imu,pelvis\n"))?;
/// assert_eq!((mapped["box"].as_str(), mapped.len()), ("r_shank", 2));
/// assert!(segment_map(&sensors, Some("box,elbow")).is_err());
/// # Ok::<(), mimu_calib::Error>(())
/// ```
pub fn segment_map(
    sensors: &[String],
    map: Option<&str>,
) -> Result<alloc::collections::BTreeMap<String, String>, SkeletonError> {
    let segments: Vec<&str> = full_body_names().collect();
    let mut out = alloc::collections::BTreeMap::new();
    if let Some(text) = map {
        let bad = |k: usize, reason: String| SkeletonError::BadCsvLine {
            line: k + 1,
            reason,
        };
        for (k, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let Some((sensor, segment)) = line.split_once(',') else {
                return Err(bad(k, "not `sensor,segment`".into()));
            };
            let (sensor, segment) = (sensor.trim(), segment.trim());
            if !sensors.iter().any(|s| s == sensor) {
                return Err(bad(
                    k,
                    alloc::format!(
                        "the recording has no sensor {sensor:?}; it has {}",
                        sensors.join(", ")
                    ),
                ));
            }
            if !segments.contains(&segment) {
                return Err(bad(
                    k,
                    alloc::format!("no segment {segment:?}; there are {}", segments.join(", ")),
                ));
            }
            out.insert(sensor.to_string(), segment.to_string());
        }
        return Ok(out);
    }
    for s in sensors {
        if let Some(segment) = known_segment(s) {
            out.insert(s.clone(), segment.to_string());
        }
    }
    if !out.values().any(|s| s == "pelvis") {
        return Err(SkeletonError::NoPelvisSensor {
            sensors: sensors.to_vec(),
        });
    }
    Ok(out)
}
