//! The presets: the paper's ten-link model, the lower body and the full
//! body, at any height, with Winter's proportions.

use alloc::string::String;
use alloc::vec::Vec;

use glam::{Quat, Vec3};

use super::{SegmentSpec, Skeleton, SkeletonBuilder, SkeletonError};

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
pub(super) fn full_body_names() -> impl Iterator<Item = &'static str> {
    TEN_LINK.into_iter().chain(FULL_BODY_EXTRAS)
}
