//! Joint angles by the ISB conventions (Wu et al. 2002 for the hip and knee,
//! the spine by the same Cardan sequence; Wu et al. 2005 for the shoulder
//! and elbow), for the joints of the paper's ten-link model.
//!
//! Every function takes a joint's `parent_from_child` rotation ((3.13)
//! applied to a parent segment instead of the body) for segment frames laid
//! out as the body frame in N-pose: x anterior, y superior (the segment's
//! long axis), z to the person's right, so that N-pose is the neutral
//! position (every angle zero). Frames follow the crate's
//! [conventions](crate#conventions).
//!
//! The decompositions are written for the right side. A left joint is
//! first mirrored onto the right through the sagittal plane (`z -> -z`,
//! which takes the quaternion `(w, x, y, z)` to `(w, -x, -y, z)`), so that
//! every angle has the same clinical sign on both sides: flexion,
//! abduction, internal rotation and elevation are positive on the left as
//! on the right.
//!
//! ```text
//! joint              parent -> child          sequence  angles (right side, from q = R1(a) R2(b) R3(c))
//! lumbar             pelvis -> thorax         Z-X-Y     flexion = -a, lateral bending (right) = b, axial rotation (left) = c
//! hip                pelvis -> thigh          Z-X-Y     flexion = a, abduction = -b, internal rotation = c
//! knee               thigh -> shank           Z-X-Y     flexion = -a, abduction (valgus) = -b, internal rotation = c
//! elbow              upper arm -> forearm     Z-X-Y     flexion = a, abduction = -b, pronation = c
//! ankle              shank -> foot            Z-X-Y     dorsiflexion = a, inversion = b, internal rotation = c
//! shoulder           thorax -> upper arm      Y-X-Y     on the mirrored (left-hand) rotation:
//!                                                       plane of elevation = -a, elevation = b, internal rotation = -c
//! shoulder, X-Z-Y    thorax -> upper arm      X-Z-Y     abduction = -a, flexion = b, internal rotation = c
//! shoulder, Z-X-Y    thorax -> upper arm      Z-X-Y     flexion = a, abduction = -b, internal rotation = c (OpenSim's)
//! ```
//!
//! The shoulder's sequence is chosen by [`ShoulderSequence`]; the elbow's
//! pronation is zero at the N-pose (palms on the thighs) or, by
//! [`PronationZero`], at ISB's anatomical position (palms forward).
//!
//! Gimbal lock: a Z-X-Y sequence locks at 90 degrees of its middle angle
//! (abduction, or lateral bending), far outside these joints' range; the
//! shoulder's Y-X-Y locks at zero elevation, the arm hanging down, where
//! the plane of elevation is not defined. Each result says when its
//! decomposition is within [`GIMBAL_LOCK_DEG`] of its lock. At exact lock
//! the first and last turns are about one axis and only their combination
//! is defined (their sum or difference, by the sign of the middle turn): a
//! Z-X-Y joint puts all of it into its first angle (flexion), with the
//! last (rotation) 0, so that `Rz(40) Rx(90) Ry(25)` gives a hip flexion
//! of 65; the shoulder's Y-X-Y puts it into its last (internal rotation),
//! with the plane of elevation 0.

use glam::Quat;

use crate::body::error::SkeletonError;
use crate::calib::phase::Side;
use crate::math::euler;

/// How close, in degrees, a decomposition may come to its gimbal lock
/// before the result is flagged (default decompositions stay exact; the
/// flag says the first and last angles are then mixed).
pub const GIMBAL_LOCK_DEG: f32 = 5.0;

/// Mirrors a right-side rotation onto the left or back (through the
/// sagittal plane, `z -> -z`).
#[inline(always)]
fn mirrored(q: [f32; 4]) -> [f32; 4] {
    let [x, y, z, w] = q;
    [-x, -y, z, w]
}

/// The rotation in right-side form.
#[inline(always)]
fn right_side(q: [f32; 4], side: Side) -> [f32; 4] {
    match side {
        Side::Right => q,
        Side::Left => mirrored(q),
    }
}

/// Three Cardan angles (degrees) of `q = Rz(a) Rx(b) Ry(c)`, and whether `b`
/// is within [`GIMBAL_LOCK_DEG`] of +-90 degrees.
#[inline(always)]
fn zxy_deg(q: [f32; 4]) -> ([f32; 3], bool) {
    let (a, b, c) = euler::zxy(q);
    let locked = 90.0 - b.to_degrees().abs() < GIMBAL_LOCK_DEG;
    ([a.to_degrees(), b.to_degrees(), c.to_degrees()], locked)
}

/// The angles of a hip, a knee, an elbow or the lumbar joint (degrees).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct CardanAngles {
    /// About the parent's mediolateral axis (z): flexion positive (for the
    /// lumbar joint, forward bending; for the knee, the shank moving back).
    pub flexion_deg: f32,
    /// About the floating anterior axis: abduction positive (for the knee,
    /// valgus; for the lumbar joint, bending toward the right).
    pub abduction_deg: f32,
    /// About the child's long axis: internal rotation positive (for the
    /// elbow, pronation; for the lumbar joint, rotation toward the left).
    pub internal_rotation_deg: f32,
    /// Within [`GIMBAL_LOCK_DEG`] of the sequence's lock (abduction of 90
    /// degrees): the flexion and rotation are then mixed.
    pub gimbal_lock: bool,
}

/// The lumbar joint (thorax relative to pelvis), Z-X-Y: forward flexion,
/// lateral bending toward the right (in `abduction_deg`), and axial rotation
/// toward the left (in `internal_rotation_deg`).
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Example
///
/// ```
/// use mimu_calib::{Quat, joints::lumbar_angles};
///
/// // bending forward 20 degrees: the thorax turns about -z (its top moves forward)
/// let a = lumbar_angles(Quat::from_rotation_z(-20f32.to_radians()));
/// assert!((a.flexion_deg - 20.0).abs() < 1e-3);
/// ```
#[must_use]
#[inline(always)]
pub fn lumbar_angles(pelvis_from_thorax: Quat) -> CardanAngles {
    lumbar_angles_of(pelvis_from_thorax.to_array())
}

/// [`lumbar_angles`] of a rotation given as `[x, y, z, w]` (either sign), in
/// scalars only, so that a loop over frames vectorises.
#[inline(always)]
pub(crate) fn lumbar_angles_of(pelvis_from_thorax: [f32; 4]) -> CardanAngles {
    let ([a, b, c], gimbal_lock) = zxy_deg(pelvis_from_thorax);
    CardanAngles {
        flexion_deg: -a,
        abduction_deg: b,
        internal_rotation_deg: c,
        gimbal_lock,
    }
}

/// The hip (thigh relative to pelvis), Z-X-Y after Wu et al. (2002):
/// flexion, abduction, internal rotation.
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Example
///
/// ```
/// use mimu_calib::{Quat, Side, joints::hip_angles};
///
/// // the thigh swung forward 30 degrees: a turn about +z, on either side
/// let q = Quat::from_rotation_z(30f32.to_radians());
/// assert!((hip_angles(q, Side::Right).flexion_deg - 30.0).abs() < 1e-3);
/// assert!((hip_angles(q, Side::Left).flexion_deg - 30.0).abs() < 1e-3);
/// ```
#[must_use]
#[inline(always)]
pub fn hip_angles(pelvis_from_thigh: Quat, side: Side) -> CardanAngles {
    hip_angles_of(pelvis_from_thigh.to_array(), side)
}

/// [`hip_angles`] of a rotation given as `[x, y, z, w]` (either sign), in
/// scalars only, so that a loop over frames vectorises.
#[inline(always)]
pub(crate) fn hip_angles_of(pelvis_from_thigh: [f32; 4], side: Side) -> CardanAngles {
    let ([a, b, c], gimbal_lock) = zxy_deg(right_side(pelvis_from_thigh, side));
    CardanAngles {
        flexion_deg: a,
        abduction_deg: -b,
        internal_rotation_deg: c,
        gimbal_lock,
    }
}

/// The knee (shank relative to thigh), Z-X-Y after Wu et al. (2002) and
/// Grood and Suntay: flexion (the shank moving back) positive, abduction
/// (valgus), internal rotation.
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Example
///
/// ```
/// use mimu_calib::{Quat, Side, joints::knee_angles};
///
/// let bent = Quat::from_rotation_z(-60f32.to_radians()); // the shank swings back
/// assert!((knee_angles(bent, Side::Left).flexion_deg - 60.0).abs() < 1e-3);
/// ```
#[must_use]
#[inline(always)]
pub fn knee_angles(thigh_from_shank: Quat, side: Side) -> CardanAngles {
    knee_angles_of(thigh_from_shank.to_array(), side)
}

/// [`knee_angles`] of a rotation given as `[x, y, z, w]` (either sign), in
/// scalars only, so that a loop over frames vectorises.
#[inline(always)]
pub(crate) fn knee_angles_of(thigh_from_shank: [f32; 4], side: Side) -> CardanAngles {
    let ([a, b, c], gimbal_lock) = zxy_deg(right_side(thigh_from_shank, side));
    CardanAngles {
        flexion_deg: -a,
        abduction_deg: -b,
        internal_rotation_deg: c,
        gimbal_lock,
    }
}

/// The elbow (forearm relative to upper arm), Z-X-Y after Wu et al.
/// (2005): flexion, abduction (the carrying angle), and pronation (in
/// `internal_rotation_deg`; from the N-pose's palms-on-thighs neutral).
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Example
///
/// ```
/// use mimu_calib::{Quat, Side, joints::elbow_angles};
///
/// let bent = Quat::from_rotation_z(90f32.to_radians()); // the forearm swings forward
/// assert!((elbow_angles(bent, Side::Right).flexion_deg - 90.0).abs() < 1e-3);
/// ```
#[must_use]
#[inline(always)]
pub fn elbow_angles(upper_arm_from_forearm: Quat, side: Side) -> CardanAngles {
    elbow_angles_of(upper_arm_from_forearm.to_array(), side)
}

/// [`elbow_angles`] of a rotation given as `[x, y, z, w]` (either sign), in
/// scalars only, so that a loop over frames vectorises.
#[inline(always)]
pub(crate) fn elbow_angles_of(upper_arm_from_forearm: [f32; 4], side: Side) -> CardanAngles {
    let ([a, b, c], gimbal_lock) = zxy_deg(right_side(upper_arm_from_forearm, side));
    CardanAngles {
        flexion_deg: a,
        abduction_deg: -b,
        internal_rotation_deg: c,
        gimbal_lock,
    }
}

/// The shoulder's angles (degrees), Y-X-Y after Wu et al. (2005).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ShoulderAngles {
    /// The plane in which the arm is raised: 0 is abduction (the frontal
    /// plane), 90 is forward flexion. 0 under gimbal lock.
    pub plane_of_elevation_deg: f32,
    /// How far the arm is raised from hanging down, 0 to 180.
    pub elevation_deg: f32,
    /// The turn about the humerus, internal rotation positive.
    pub internal_rotation_deg: f32,
    /// The elevation is within [`GIMBAL_LOCK_DEG`] of 0 (or 180): the plane
    /// of elevation is not defined, and the whole turn about the humerus is
    /// in `internal_rotation_deg`.
    pub gimbal_lock: bool,
}

/// The angles of an ankle (degrees), after Wu et al. (2002), the ISB's
/// joint coordinate system of the ankle complex, signed the clinical way on
/// both sides.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct AnkleAngles {
    /// About the shank's mediolateral axis: dorsiflexion (toes up)
    /// positive, plantarflexion negative.
    pub dorsiflexion_deg: f32,
    /// About the floating anterior axis: inversion (the sole turned toward
    /// the other foot) positive, eversion negative.
    pub inversion_deg: f32,
    /// About the foot's vertical axis: internal rotation (toes toward the
    /// other foot) positive, external negative.
    pub internal_rotation_deg: f32,
    /// Within [`GIMBAL_LOCK_DEG`] of the sequence's lock (90 degrees of
    /// inversion): dorsiflexion and rotation are then mixed.
    pub gimbal_lock: bool,
}

/// The ankle (foot relative to shank), Z-X-Y after Wu et al. (2002):
/// dorsi/plantarflexion, inversion/eversion, internal/external rotation.
///
/// Frames and signs follow the crate's [conventions](crate#conventions);
/// the foot's frame is the body frame at N-pose (x toward the toes, y up,
/// z to the right), as ISB's calcaneus frame is, standing.
///
/// # Example
///
/// ```
/// use mimu_calib::{Quat, Side, joints::ankle_angles};
///
/// // toes up 15 degrees: the foot turns about +z (x toward y), either side
/// let a = ankle_angles(Quat::from_rotation_z(15f32.to_radians()), Side::Left);
/// assert!((a.dorsiflexion_deg - 15.0).abs() < 1e-3);
/// // the right sole turned toward the left foot: about +x
/// let b = ankle_angles(Quat::from_rotation_x(10f32.to_radians()), Side::Right);
/// assert!((b.inversion_deg - 10.0).abs() < 1e-3);
/// ```
#[must_use]
#[inline(always)]
pub fn ankle_angles(shank_from_foot: Quat, side: Side) -> AnkleAngles {
    ankle_angles_of(shank_from_foot.to_array(), side)
}

/// [`ankle_angles`] of a rotation given as `[x, y, z, w]` (either sign), in
/// scalars only, so that a loop over frames vectorises.
#[inline(always)]
pub(crate) fn ankle_angles_of(shank_from_foot: [f32; 4], side: Side) -> AnkleAngles {
    let ([a, b, c], gimbal_lock) = zxy_deg(right_side(shank_from_foot, side));
    AnkleAngles {
        dorsiflexion_deg: a,
        inversion_deg: b,
        internal_rotation_deg: c,
        gimbal_lock,
    }
}

/// The shoulder (upper arm relative to thorax), Y-X-Y after Wu et al.
/// (2005): plane of elevation, elevation, internal rotation; with the
/// gimbal-lock flag of the arm hanging down.
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Example
///
/// ```
/// use mimu_calib::{Quat, Side, Vec3, joints::shoulder_angles};
///
/// // T-pose: the right arm raised 90 degrees sideways (about -x)
/// let t = shoulder_angles(Quat::from_axis_angle(-Vec3::X, 90f32.to_radians()), Side::Right);
/// assert!((t.elevation_deg - 90.0).abs() < 1e-3 && t.plane_of_elevation_deg.abs() < 1e-3);
/// // arm hanging down: the plane of elevation is undefined
/// assert!(shoulder_angles(Quat::IDENTITY, Side::Right).gimbal_lock);
/// ```
#[must_use]
#[inline(always)]
pub fn shoulder_angles(thorax_from_upper_arm: Quat, side: Side) -> ShoulderAngles {
    shoulder_angles_of(thorax_from_upper_arm.to_array(), side)
}

/// [`shoulder_angles`] of a rotation given as `[x, y, z, w]` (either sign), in
/// scalars only, so that a loop over frames vectorises.
#[inline(always)]
pub(crate) fn shoulder_angles_of(thorax_from_upper_arm: [f32; 4], side: Side) -> ShoulderAngles {
    // Written on the left-hand form, where raising the arm is a positive
    // turn about x, so that the elevation lands in the sequence's [0, 180].
    let q = match side {
        Side::Left => thorax_from_upper_arm,
        Side::Right => mirrored(thorax_from_upper_arm),
    };
    let (a, b, c) = euler::yxy(q);
    let elevation_deg = b.to_degrees();
    // `|` and selects, not `||` and a return: no branch, for the batch
    let gimbal_lock = (elevation_deg < GIMBAL_LOCK_DEG) | (180.0 - elevation_deg < GIMBAL_LOCK_DEG);
    // Near the lock only the sum (at 0) or the difference (at 180) of the
    // two turns about y is defined: all of it into the rotation.
    let turn = if elevation_deg < 90.0 { a + c } else { c - a };
    let turn = wrap_deg(-turn.to_degrees());
    ShoulderAngles {
        plane_of_elevation_deg: if gimbal_lock { 0.0 } else { -a.to_degrees() },
        elevation_deg,
        internal_rotation_deg: if gimbal_lock { turn } else { -c.to_degrees() },
        gimbal_lock,
    }
}

/// Which Euler sequence the shoulder's angles (thorax to upper arm) use.
///
/// ```text
/// sequence  angles (right side; the left mirrored, same clinical signs)   gimbal lock
/// Isb       Y-X-Y: plane of elevation, elevation, internal rotation      elevation 0 or 180: the arm hanging (N-pose)
/// Xzy       X-Z-Y: abduction, flexion, internal rotation                 flexion +-90: the arm straight forward or up behind
/// Zxy       Z-X-Y: flexion, abduction, internal rotation                 abduction +-90: the arm straight out sideways (T-pose)
/// ```
///
/// `Isb` is Wu et al. (2005)'s recommendation and the default; it is
/// undefined with the arm hanging, where every recording's N-pose is.
/// `Xzy` is what Šenk and Chèze (2006) and Phadke et al. (2011) found
/// best for humerothoracic motion (and what Xsens MVN exports as
/// `jointAngleXZY`); `Zxy` is the sequence of OpenSim's Rajagopal 2015
/// model (`arm_flex`, `arm_add`, `arm_rot`) and of the hip.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum ShoulderSequence {
    /// ISB's Y-X-Y ([`shoulder_angles`]).
    #[default]
    Isb,
    /// X-Z-Y ([`shoulder_angles_xzy`]).
    Xzy,
    /// Z-X-Y ([`shoulder_angles_zxy`]).
    Zxy,
}

impl ShoulderSequence {
    /// Every name it takes, in order: `isb`, `xzy`, `zxy`.
    pub const NAMES: [&'static str; 3] = ["isb", "xzy", "zxy"];

    /// Its name ([`ShoulderSequence::NAMES`]).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::joints::ShoulderSequence;
    ///
    /// assert_eq!(ShoulderSequence::Zxy.name(), "zxy");
    /// assert_eq!(" ZXY ".parse(), Ok(ShoulderSequence::Zxy));
    /// ```
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Isb => "isb",
            Self::Xzy => "xzy",
            Self::Zxy => "zxy",
        }
    }

    /// The shoulder in this sequence when it is X-Z-Y or Z-X-Y
    /// ([`shoulder_angles_xzy`], [`shoulder_angles_zxy`]); `None` for ISB's
    /// Y-X-Y, whose angles are [`shoulder_angles`]'.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Quat, Side, joints::ShoulderSequence};
    ///
    /// let q = Quat::from_rotation_z(20f32.to_radians());
    /// let a = ShoulderSequence::Xzy.cardan(q, Side::Right).expect("a Cardan sequence");
    /// assert!((a.flexion_deg - 20.0).abs() < 1e-3);
    /// assert!(ShoulderSequence::Isb.cardan(q, Side::Right).is_none());
    /// ```
    #[must_use]
    pub fn cardan(self, thorax_from_upper_arm: Quat, side: Side) -> Option<ShoulderCardanAngles> {
        match self {
            Self::Isb => None,
            Self::Xzy => Some(shoulder_angles_xzy(thorax_from_upper_arm, side)),
            Self::Zxy => Some(shoulder_angles_zxy(thorax_from_upper_arm, side)),
        }
    }
}

/// Where the forearm's pronation is zero (the elbow's third angle).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum PronationZero {
    /// At the calibration's N-pose, the palms on the thighs (thumbs
    /// forward): the default, as every angle is zero at the N-pose.
    #[default]
    NPose,
    /// At ISB's anatomical position (Wu et al. 2005), the palms facing
    /// forward: [`anatomical_pronation_deg`], 90 degrees more than from
    /// the N-pose. OpenSim's `pro_sup` has this zero.
    Anatomical,
}

impl PronationZero {
    /// Every name it takes, in order: `npose`, `anatomical`.
    pub const NAMES: [&'static str; 2] = ["npose", "anatomical"];

    /// Its name ([`PronationZero::NAMES`]).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::joints::PronationZero;
    ///
    /// assert_eq!(PronationZero::Anatomical.name(), "anatomical");
    /// assert_eq!("npose".parse(), Ok(PronationZero::NPose));
    /// ```
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::NPose => "npose",
            Self::Anatomical => "anatomical",
        }
    }
}

impl core::str::FromStr for ShoulderSequence {
    type Err = crate::math::names::UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let table = [("isb", Self::Isb), ("xzy", Self::Xzy), ("zxy", Self::Zxy)];
        crate::math::names::parse(s, "shoulder", &Self::NAMES, &table)
    }
}

impl core::str::FromStr for PronationZero {
    type Err = crate::math::names::UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let table = [("npose", Self::NPose), ("anatomical", Self::Anatomical)];
        crate::math::names::parse(s, "pronation", &Self::NAMES, &table)
    }
}

/// The forearm's pronation from ISB's anatomical position (palms
/// forward), given its pronation from the N-pose (palms on the thighs),
/// wrapped to `(-180, 180]`: the anatomical forearm frame is the N-pose's
/// turned back by 90 degrees of supination about the forearm's long axis
/// (`q_anat = q_N * Ry(90)` in right-side form), which adds 90 to the
/// Z-X-Y sequence's last angle and leaves the first two as they are.
///
/// This takes the N-pose to be palms on the thighs; a person who held
/// them otherwise moves this zero with them.
///
/// # Example
///
/// ```
/// use mimu_calib::joints::anatomical_pronation_deg;
///
/// assert_eq!(anatomical_pronation_deg(0.0), 90.0); // N-pose: 90 deg pronated from palms forward
/// assert_eq!(anatomical_pronation_deg(-90.0), 0.0); // palms forward
/// assert_eq!(anatomical_pronation_deg(120.0), -150.0); // wrapped
/// ```
#[must_use]
#[inline(always)]
pub fn anatomical_pronation_deg(from_npose_deg: f32) -> f32 {
    wrap_deg(from_npose_deg + 90.0)
}

/// The shoulder in an X-Z-Y or Z-X-Y sequence (degrees).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ShoulderCardanAngles {
    /// The sequence: [`ShoulderSequence::Xzy`] or [`ShoulderSequence::Zxy`].
    pub sequence: ShoulderSequence,
    /// About the thorax's mediolateral axis (z): the arm forward positive.
    pub flexion_deg: f32,
    /// About the anterior axis (x): the arm out sideways positive.
    pub abduction_deg: f32,
    /// About the humerus: internal rotation positive.
    pub internal_rotation_deg: f32,
    /// Within [`GIMBAL_LOCK_DEG`] of the sequence's lock (the middle angle
    /// at 90 degrees: flexion for X-Z-Y, abduction for Z-X-Y), where the
    /// first and last angles mix.
    pub gimbal_lock: bool,
}

/// The shoulder (upper arm relative to thorax) in X-Z-Y: abduction about
/// the thorax's anterior axis first, then flexion, then internal rotation
/// about the humerus (Šenk and Chèze 2006). Defined with the arm hanging;
/// locked with it straight forward (flexion 90).
///
/// Frames and signs follow the crate's [conventions](crate#conventions);
/// the left side is mirrored, so that signs are the same on both sides.
///
/// # Example
///
/// ```
/// use mimu_calib::{Quat, Side, Vec3, joints::shoulder_angles_xzy};
///
/// // the N-pose: every angle 0, and far from the lock
/// let n = shoulder_angles_xzy(Quat::IDENTITY, Side::Right);
/// assert!(n.flexion_deg.abs() < 1e-3 && !n.gimbal_lock);
/// // the right arm raised 40 degrees forward (about +z), then turned in 10
/// let q = Quat::from_rotation_z(40f32.to_radians()) * Quat::from_rotation_y(10f32.to_radians());
/// let a = shoulder_angles_xzy(q, Side::Right);
/// assert!((a.flexion_deg - 40.0).abs() < 1e-3 && (a.internal_rotation_deg - 10.0).abs() < 1e-3);
/// // the left arm out sideways 30 degrees (about +x on the left)
/// let l = shoulder_angles_xzy(Quat::from_axis_angle(Vec3::X, 30f32.to_radians()), Side::Left);
/// assert!((l.abduction_deg - 30.0).abs() < 1e-3);
/// ```
#[must_use]
#[inline(always)]
pub fn shoulder_angles_xzy(thorax_from_upper_arm: Quat, side: Side) -> ShoulderCardanAngles {
    shoulder_angles_xzy_of(thorax_from_upper_arm.to_array(), side)
}

/// [`shoulder_angles_xzy`] of a rotation given as `[x, y, z, w]` (either sign), in
/// scalars only, so that a loop over frames vectorises.
#[inline(always)]
pub(crate) fn shoulder_angles_xzy_of(
    thorax_from_upper_arm: [f32; 4],
    side: Side,
) -> ShoulderCardanAngles {
    let (a, b, c) = euler::xzy(right_side(thorax_from_upper_arm, side));
    let (a, b, c) = (a.to_degrees(), b.to_degrees(), c.to_degrees());
    ShoulderCardanAngles {
        sequence: ShoulderSequence::Xzy,
        flexion_deg: b,
        abduction_deg: -a,
        internal_rotation_deg: c,
        gimbal_lock: 90.0 - b.abs() < GIMBAL_LOCK_DEG,
    }
}

/// The shoulder (upper arm relative to thorax) in Z-X-Y, as the hip:
/// flexion, abduction, internal rotation; the sequence of OpenSim's
/// Rajagopal 2015 model (`arm_flex` about z, `arm_add` about x, the
/// negative of abduction, `arm_rot` about y). Locked with the arm straight
/// out sideways (abduction 90, the T-pose).
///
/// Frames and signs follow the crate's [conventions](crate#conventions).
///
/// # Example
///
/// ```
/// use mimu_calib::{Quat, Side, joints::shoulder_angles_zxy};
///
/// let q = Quat::from_rotation_z(30f32.to_radians()); // forward 30
/// assert!((shoulder_angles_zxy(q, Side::Left).flexion_deg - 30.0).abs() < 1e-3);
/// ```
#[must_use]
#[inline(always)]
pub fn shoulder_angles_zxy(thorax_from_upper_arm: Quat, side: Side) -> ShoulderCardanAngles {
    shoulder_angles_zxy_of(thorax_from_upper_arm.to_array(), side)
}

/// [`shoulder_angles_zxy`] of a rotation given as `[x, y, z, w]` (either sign), in
/// scalars only, so that a loop over frames vectorises.
#[inline(always)]
pub(crate) fn shoulder_angles_zxy_of(
    thorax_from_upper_arm: [f32; 4],
    side: Side,
) -> ShoulderCardanAngles {
    let ([a, b, c], gimbal_lock) = zxy_deg(right_side(thorax_from_upper_arm, side));
    ShoulderCardanAngles {
        sequence: ShoulderSequence::Zxy,
        flexion_deg: a,
        abduction_deg: -b,
        internal_rotation_deg: c,
        gimbal_lock,
    }
}

/// An angle in degrees wrapped to `(-180, 180]`.
#[inline(always)]
fn wrap_deg(d: f32) -> f32 {
    // Every caller's angle is within (-540, 540): a sum of two of
    // (-180, 180] and 90, or of two turns. Without `%`, which is a library
    // call, so that a loop over frames vectorises.
    let w = if d > 180.0 { d - 360.0 } else { d };
    if w <= -180.0 { w + 360.0 } else { w }
}

/// Each named segment's `parent_from_child` in `pose`, once `pose` is
/// checked to be of `skeleton`.
fn joint_rotations<'a>(
    skeleton: &'a crate::body::skeleton::Skeleton,
    pose: &'a crate::body::skeleton::SkeletonPose,
) -> Result<impl Fn(&str) -> Result<Quat, SkeletonError> + 'a, SkeletonError> {
    let n = skeleton.segments().len();
    if pose.parent_from_child.len() != n {
        return Err(SkeletonError::WrongLength {
            expected: n,
            got: pose.parent_from_child.len(),
        });
    }
    Ok(move |name: &str| {
        skeleton
            .segment_index(name)
            .map(|i| pose.parent_from_child[i])
            .ok_or_else(|| SkeletonError::UnknownSegment {
                name: alloc::string::String::from(name),
            })
    })
}

/// Every joint angle of the paper's ten-link model, in degrees, from one
/// [`SkeletonPose`](crate::skeleton::SkeletonPose).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TenLinkAngles {
    /// Thorax relative to pelvis.
    pub lumbar: CardanAngles,
    /// Right hip.
    pub r_hip: CardanAngles,
    /// Left hip.
    pub l_hip: CardanAngles,
    /// Right knee.
    pub r_knee: CardanAngles,
    /// Left knee.
    pub l_knee: CardanAngles,
    /// Right shoulder.
    pub r_shoulder: ShoulderAngles,
    /// Left shoulder.
    pub l_shoulder: ShoulderAngles,
    /// Right elbow.
    pub r_elbow: CardanAngles,
    /// Left elbow.
    pub l_elbow: CardanAngles,
}

impl TenLinkAngles {
    /// The angles of every joint of a skeleton that has the ten-link
    /// model's segment names (see
    /// [`Skeleton::paper_ten_link`](crate::skeleton::Skeleton::paper_ten_link)),
    /// from each segment's `parent_from_child`. The shoulders are measured
    /// against the thorax, the hips against the pelvis.
    ///
    /// # Errors
    ///
    /// [`SkeletonError::UnknownSegment`](SkeletonError::UnknownSegment) for a segment
    /// name the skeleton lacks; [`SkeletonError::WrongLength`](SkeletonError::WrongLength)
    /// if `pose` has another number of segments.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, Vec3, sim::{Session, SessionConfig, SEGMENT_NAMES}};
    /// use mimu_calib::{joints::TenLinkAngles, skeleton::Skeleton};
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
    /// let rig = Skeleton::paper_ten_link().bind(&calibration, &pairs)?;
    /// let (mut pose, mut body) = (calibration.new_pose(), rig.new_skeleton_pose());
    /// calibration.apply(session.frame(session.phases.tpose.start), &mut pose)?;
    /// rig.solve(&pose, Vec3::ZERO, &mut body)?;
    /// let angles = TenLinkAngles::from_pose(rig.skeleton(), &body)?;
    /// assert!((angles.r_shoulder.elevation_deg - 90.0).abs() < 0.1); // T-pose
    /// assert!(angles.r_knee.flexion_deg.abs() < 0.1);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn from_pose(
        skeleton: &crate::body::skeleton::Skeleton,
        pose: &crate::body::skeleton::SkeletonPose,
    ) -> Result<Self, SkeletonError> {
        let rel = joint_rotations(skeleton, pose)?;
        Ok(Self {
            lumbar: lumbar_angles(rel("thorax")?),
            r_hip: hip_angles(rel("r_thigh")?, Side::Right),
            l_hip: hip_angles(rel("l_thigh")?, Side::Left),
            r_knee: knee_angles(rel("r_shank")?, Side::Right),
            l_knee: knee_angles(rel("l_shank")?, Side::Left),
            r_shoulder: shoulder_angles(rel("r_upper_arm")?, Side::Right),
            l_shoulder: shoulder_angles(rel("l_upper_arm")?, Side::Left),
            r_elbow: elbow_angles(rel("r_forearm")?, Side::Right),
            l_elbow: elbow_angles(rel("l_forearm")?, Side::Left),
        })
    }
}

/// Every lower-body joint angle, in degrees, from one
/// [`SkeletonPose`](crate::skeleton::SkeletonPose) of a skeleton with the
/// lower body's segment names (see
/// [`Skeleton::lower_body_for_height`](crate::skeleton::Skeleton::lower_body_for_height)
/// and [`Skeleton::full_body_for_height`](crate::skeleton::Skeleton::full_body_for_height)).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct LowerBodyAngles {
    /// Right hip.
    pub r_hip: CardanAngles,
    /// Left hip.
    pub l_hip: CardanAngles,
    /// Right knee.
    pub r_knee: CardanAngles,
    /// Left knee.
    pub l_knee: CardanAngles,
    /// Right ankle.
    pub r_ankle: AnkleAngles,
    /// Left ankle.
    pub l_ankle: AnkleAngles,
}

impl LowerBodyAngles {
    /// The angles, from each segment's `parent_from_child`.
    ///
    /// # Errors
    ///
    /// [`SkeletonError::UnknownSegment`](SkeletonError::UnknownSegment) for a segment
    /// name the skeleton lacks; [`SkeletonError::WrongLength`](SkeletonError::WrongLength)
    /// if `pose` has another number of segments.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, Vec3, sim::{Session, SessionConfig, SEGMENT_NAMES}};
    /// use mimu_calib::{joints::LowerBodyAngles, skeleton::Skeleton};
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
    /// // the simulator has no foot sensors: the feet follow the shanks
    /// let rig = Skeleton::full_body_for_height(1.75)?.bind(&calibration, &pairs)?;
    /// let (mut pose, mut body) = (calibration.new_pose(), rig.new_skeleton_pose());
    /// calibration.apply(session.frame(session.n_frames() - 1), &mut pose)?;
    /// rig.solve(&pose, Vec3::ZERO, &mut body)?;
    /// let angles = LowerBodyAngles::from_pose(rig.skeleton(), &body)?;
    /// assert!(angles.r_ankle.dorsiflexion_deg.abs() < 1e-3);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn from_pose(
        skeleton: &crate::body::skeleton::Skeleton,
        pose: &crate::body::skeleton::SkeletonPose,
    ) -> Result<Self, SkeletonError> {
        let rel = joint_rotations(skeleton, pose)?;
        Ok(Self {
            r_hip: hip_angles(rel("r_thigh")?, Side::Right),
            l_hip: hip_angles(rel("l_thigh")?, Side::Left),
            r_knee: knee_angles(rel("r_shank")?, Side::Right),
            l_knee: knee_angles(rel("l_shank")?, Side::Left),
            r_ankle: ankle_angles(rel("r_foot")?, Side::Right),
            l_ankle: ankle_angles(rel("l_foot")?, Side::Left),
        })
    }
}
