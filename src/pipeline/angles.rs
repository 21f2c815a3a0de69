//! Which joint angles a frame gives, and what each column is called: the
//! [`AngleSet`] of a skeleton, the fixed rows [`TenLinkAngles`] and
//! [`LowerBodyAngles`] ([`AngleRow`]), and the one field table per joint
//! kind that names every column and reads every value, so that a column's
//! name and its value can never fall out of step.

use alloc::string::String;
use alloc::vec::Vec;

use crate::body::error::SkeletonError;
use crate::body::joints::{
    AnkleAngles, CardanAngles, LowerBodyAngles, PronationZero, ShoulderAngles,
    ShoulderCardanAngles, ShoulderSequence, TenLinkAngles, anatomical_pronation_deg, ankle_angles,
    ankle_angles_of, elbow_angles, elbow_angles_of, hip_angles, hip_angles_of, knee_angles,
    knee_angles_of, lumbar_angles, lumbar_angles_of, shoulder_angles, shoulder_angles_of,
    shoulder_angles_xzy_of, shoulder_angles_zxy_of,
};
use crate::body::skeleton::{Skeleton, SkeletonPose};
use crate::calib::phase::Side;
use crate::math::rotation::canonical;

/// One angle of a joint's angle struct: the column's last part (before
/// `_deg`) and the field it reads.
type Field<A> = (&'static str, fn(&A) -> f32);

/// A field table: each column's name and its getter, marked to inline
/// (see [`fill`]).
macro_rules! fields {
    ($($name:literal => |$a:ident| $get:expr),* $(,)?) => {
        [$(($name, #[inline(always)] |$a| $get)),*]
    };
}

/// A hip's, a knee's, an elbow's and the lumbar joint's angles.
const CARDAN: [Field<CardanAngles>; 3] = fields![
    "flexion" => |a| a.flexion_deg,
    "abduction" => |a| a.abduction_deg,
    "internal_rotation" => |a| a.internal_rotation_deg,
];

/// An elbow with its pronation from the anatomical position
/// ([`PronationZero::Anatomical`]).
const ELBOW_ANATOMICAL: [Field<CardanAngles>; 3] = [
    CARDAN[0],
    CARDAN[1],
    (
        "pronation_anatomical",
        #[inline(always)]
        |a| anatomical_pronation_deg(a.internal_rotation_deg),
    ),
];

/// A shoulder in ISB's Y-X-Y.
const SHOULDER: [Field<ShoulderAngles>; 3] = fields![
    "plane_of_elevation" => |a| a.plane_of_elevation_deg,
    "elevation" => |a| a.elevation_deg,
    "internal_rotation" => |a| a.internal_rotation_deg,
];

/// A shoulder in X-Z-Y or Z-X-Y.
const SHOULDER_CARDAN: [Field<ShoulderCardanAngles>; 3] = fields![
    "flexion" => |a| a.flexion_deg,
    "abduction" => |a| a.abduction_deg,
    "internal_rotation" => |a| a.internal_rotation_deg,
];

/// An ankle.
const ANKLE: [Field<AnkleAngles>; 3] = fields![
    "dorsiflexion" => |a| a.dorsiflexion_deg,
    "inversion" => |a| a.inversion_deg,
    "internal_rotation" => |a| a.internal_rotation_deg,
];

/// One column of a joint: its last part, its value, and whether it is in
/// degrees (`_deg` at the end of its name) or a flag.
struct Column {
    what: &'static str,
    value: f32,
    deg: bool,
}

fn each<A>(fields: &[Field<A>; 3], angles: &A, out: &mut impl FnMut(Column)) {
    for (what, get) in fields {
        out(Column {
            what,
            value: get(angles),
            deg: true,
        });
    }
}

fn lock_flag(locked: bool, out: &mut impl FnMut(Column)) {
    out(Column {
        what: "near_lock",
        value: if locked { 1.0 } else { 0.0 },
        deg: false,
    });
}

/// Many frames' parent and child segment orientations (in any one frame,
/// the body's), one slice per component: x, y, z, w.
pub(super) struct Soa<'a> {
    pub(super) parent: [&'a [f32]; 4],
    pub(super) child: [&'a [f32]; 4],
}

/// `conj(p) * c` of quaternions given as `[x, y, z, w]`, in scalars:
/// `parent_from_child` from two segments' orientations.
#[inline(always)]
fn parent_from_child(p: [f32; 4], c: [f32; 4]) -> [f32; 4] {
    let [px, py, pz, pw] = [-p[0], -p[1], -p[2], p[3]];
    let [cx, cy, cz, cw] = c;
    [
        pw * cx + px * cw + py * cz - pz * cy,
        pw * cy - px * cz + py * cw + pz * cx,
        pw * cz + px * cy - py * cx + pz * cw,
        pw * cw - px * cx - py * cy - pz * cz,
    ]
}

/// The loop of [`Joint::columns_batch`]: `parent_from_child` and `angles`
/// of every frame (the product written out in each loop: a closure for it
/// was not inlined under AVX2, and the loop went scalar), its
/// three `fields` into `out[0..3]` and, with `lock`, the near-lock flag
/// into `out[3]` (as [`lock_flag`] gives it).
#[inline(always)]
fn fill<A>(
    rel: &Soa<'_>,
    angles: impl Fn([f32; 4]) -> A,
    fields: &[Field<A>; 3],
    lock: Option<fn(&A) -> bool>,
    out: &mut [&mut [f32]],
) {
    let n = rel.parent[0].len();
    let [px, py, pz, pw] = rel.parent.map(|c| &c[..n]);
    let [cx, cy, cz, cw] = rel.child.map(|c| &c[..n]);
    let [c0, c1, c2, rest @ ..] = out else {
        return;
    };
    let (c0, c1, c2) = (&mut c0[..n], &mut c1[..n], &mut c2[..n]);
    let [get0, get1, get2] = [fields[0].1, fields[1].1, fields[2].1];
    match (lock, rest) {
        (Some(locked), [c3, ..]) => {
            let c3 = &mut c3[..n];
            for i in 0..n {
                let q =
                    parent_from_child([px[i], py[i], pz[i], pw[i]], [cx[i], cy[i], cz[i], cw[i]]);
                let a = angles(q);
                (c0[i], c1[i], c2[i]) = (get0(&a), get1(&a), get2(&a));
                c3[i] = if locked(&a) { 1.0 } else { 0.0 };
            }
        }
        _ => {
            for i in 0..n {
                let q =
                    parent_from_child([px[i], py[i], pz[i], pw[i]], [cx[i], cy[i], cz[i], cw[i]]);
                let a = angles(q);
                (c0[i], c1[i], c2[i]) = (get0(&a), get1(&a), get2(&a));
            }
        }
    }
}

/// A set's joint: what it computes from `parent_from_child`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Joint {
    Lumbar,
    Hip(Side),
    Knee(Side),
    Ankle(Side),
    Shoulder(Side, ShoulderSequence),
    Elbow(Side, PronationZero),
}

impl Joint {
    /// The joint's columns for `parent_from_child`, each to `out`: the one
    /// place where both a column's name and its value come from.
    fn columns(self, parent_from_child: glam::Quat, out: &mut impl FnMut(Column)) {
        let q = parent_from_child;
        match self {
            Self::Lumbar => each(&CARDAN, &lumbar_angles(q), out),
            Self::Hip(side) => each(&CARDAN, &hip_angles(q, side), out),
            Self::Knee(side) => each(&CARDAN, &knee_angles(q, side), out),
            Self::Ankle(side) => each(&ANKLE, &ankle_angles(q, side), out),
            Self::Shoulder(side, sequence) => match sequence.cardan(q, side) {
                Some(a) => {
                    each(&SHOULDER_CARDAN, &a, out);
                    lock_flag(a.gimbal_lock, out);
                }
                None => {
                    let a = shoulder_angles(q, side);
                    each(&SHOULDER, &a, out);
                    lock_flag(a.gimbal_lock, out);
                }
            },
            Self::Elbow(side, zero) => {
                let fields = match zero {
                    PronationZero::NPose => &CARDAN,
                    PronationZero::Anatomical => &ELBOW_ANATOMICAL,
                };
                each(fields, &elbow_angles(q, side), out);
            }
        }
    }

    /// The joint's columns for many frames' `parent_from_child` at once:
    /// column `k`'s value of frame `f` into `out[k][f]`. The same numbers as
    /// [`columns`](Self::columns) gives frame by frame (the same functions
    /// and field tables), in a loop over frames that the compiler
    /// vectorises: every function it calls is branch-free and inlined.
    #[inline(always)]
    fn columns_batch(self, rel: &Soa<'_>, out: &mut [&mut [f32]]) {
        /// One loop per side, each with its side a constant, so that no
        /// loop tests it per frame; the closure marked to inline (a fn
        /// item's `Fn::call` shim is not inlined under AVX2, and a loop
        /// that calls it goes scalar).
        macro_rules! per_side {
            ($side:expr, $angles:ident, $fields:expr, $lock:expr) => {
                match $side {
                    Side::Right => fill(
                        rel,
                        #[inline(always)]
                        |q| $angles(q, Side::Right),
                        $fields,
                        $lock,
                        out,
                    ),
                    Side::Left => fill(
                        rel,
                        #[inline(always)]
                        |q| $angles(q, Side::Left),
                        $fields,
                        $lock,
                        out,
                    ),
                }
            };
        }
        const LOCK: Option<fn(&ShoulderAngles) -> bool> = Some(
            #[inline(always)]
            |a| a.gimbal_lock,
        );
        const CARDAN_LOCK: Option<fn(&ShoulderCardanAngles) -> bool> = Some(
            #[inline(always)]
            |a| a.gimbal_lock,
        );
        match self {
            #[allow(clippy::redundant_closure)] // see per_side
            Self::Lumbar => fill(
                rel,
                #[inline(always)]
                |q| lumbar_angles_of(q),
                &CARDAN,
                None,
                out,
            ),
            Self::Hip(side) => per_side!(side, hip_angles_of, &CARDAN, None),
            Self::Knee(side) => per_side!(side, knee_angles_of, &CARDAN, None),
            Self::Ankle(side) => per_side!(side, ankle_angles_of, &ANKLE, None),
            Self::Shoulder(side, ShoulderSequence::Isb) => {
                per_side!(side, shoulder_angles_of, &SHOULDER, LOCK);
            }
            Self::Shoulder(side, ShoulderSequence::Xzy) => {
                per_side!(side, shoulder_angles_xzy_of, &SHOULDER_CARDAN, CARDAN_LOCK);
            }
            Self::Shoulder(side, ShoulderSequence::Zxy) => {
                per_side!(side, shoulder_angles_zxy_of, &SHOULDER_CARDAN, CARDAN_LOCK);
            }
            // the fields known to the compiler in each loop, as the sides
            Self::Elbow(side, PronationZero::NPose) => {
                per_side!(side, elbow_angles_of, &CARDAN, None);
            }
            Self::Elbow(side, PronationZero::Anatomical) => {
                per_side!(side, elbow_angles_of, &ELBOW_ANATOMICAL, None);
            }
        }
    }

    /// The sequence's part of a shoulder's column names (`xzy_`), if any.
    fn infix(self) -> &'static str {
        match self {
            Self::Shoulder(_, ShoulderSequence::Xzy) => "xzy_",
            Self::Shoulder(_, ShoulderSequence::Zxy) => "zxy_",
            _ => "",
        }
    }
}

/// A column's whole name: `{joint}_{infix}{what}_deg`, or
/// `{joint}_{what}` for a flag.
fn column_name(joint: &str, infix: &str, column: &Column) -> String {
    if column.deg {
        alloc::format!("{joint}_{infix}{}_deg", column.what)
    } else {
        alloc::format!("{joint}_{}", column.what)
    }
}

/// A set of joint angles that is one row of an
/// [`AngleTable`](crate::formats::angles::AngleTable).
pub trait AngleRow: Sized {
    /// The columns, in order.
    fn columns() -> Vec<String>;
    /// The values, in the columns' order.
    fn values(&self) -> Vec<f32>;
    /// The angles of one solved skeleton pose.
    ///
    /// # Errors
    ///
    /// As the type's own `from_pose`.
    fn from_pose(skeleton: &Skeleton, pose: &SkeletonPose) -> Result<Self, SkeletonError>;
}

/// One joint of a fixed row: its name in the columns and its angles.
enum Part<R> {
    Cardan(&'static str, fn(&R) -> &CardanAngles),
    Shoulder(&'static str, fn(&R) -> &ShoulderAngles),
    Ankle(&'static str, fn(&R) -> &AnkleAngles),
}

/// Every column of `row`, or (`row` `None`) only their names, through the
/// field tables: what a fixed row's `columns` and `values` both read.
fn row_columns<R>(parts: &[Part<R>], row: Option<&R>, out: &mut impl FnMut(&str, Column)) {
    for part in parts {
        let (Part::Cardan(joint, _) | Part::Shoulder(joint, _) | Part::Ankle(joint, _)) = part;
        let mut sink = |c: Column| out(joint, c);
        match (part, row) {
            (Part::Cardan(_, get), Some(r)) => each(&CARDAN, get(r), &mut sink),
            (Part::Shoulder(_, get), Some(r)) => each(&SHOULDER, get(r), &mut sink),
            (Part::Ankle(_, get), Some(r)) => each(&ANKLE, get(r), &mut sink),
            (Part::Cardan(..), None) => names_of(&CARDAN, &mut sink),
            (Part::Shoulder(..), None) => names_of(&SHOULDER, &mut sink),
            (Part::Ankle(..), None) => names_of(&ANKLE, &mut sink),
        }
    }
}

fn names_of<A>(fields: &[Field<A>; 3], out: &mut impl FnMut(Column)) {
    for (what, _) in fields {
        out(Column {
            what,
            value: 0.0,
            deg: true,
        });
    }
}

fn names_of_row<R>(parts: &[Part<R>]) -> Vec<String> {
    let mut names = Vec::with_capacity(parts.len() * 3);
    row_columns(parts, None, &mut |joint, c| {
        names.push(column_name(joint, "", &c));
    });
    names
}

fn values_of_row<R>(parts: &[Part<R>], row: &R) -> Vec<f32> {
    let mut values = Vec::with_capacity(parts.len() * 3);
    row_columns(parts, Some(row), &mut |_, c| values.push(c.value));
    values
}

/// [`TenLinkAngles`]' columns: the lumbar joint, then per side hip, knee,
/// shoulder (ISB) and elbow.
const TEN_LINK: [Part<TenLinkAngles>; 9] = [
    Part::Cardan("lumbar", |a| &a.lumbar),
    Part::Cardan("r_hip", |a| &a.r_hip),
    Part::Cardan("r_knee", |a| &a.r_knee),
    Part::Shoulder("r_shoulder", |a| &a.r_shoulder),
    Part::Cardan("r_elbow", |a| &a.r_elbow),
    Part::Cardan("l_hip", |a| &a.l_hip),
    Part::Cardan("l_knee", |a| &a.l_knee),
    Part::Shoulder("l_shoulder", |a| &a.l_shoulder),
    Part::Cardan("l_elbow", |a| &a.l_elbow),
];

/// [`LowerBodyAngles`]' columns: per side hip, knee and ankle.
const LOWER_BODY: [Part<LowerBodyAngles>; 6] = [
    Part::Cardan("r_hip", |a| &a.r_hip),
    Part::Cardan("r_knee", |a| &a.r_knee),
    Part::Ankle("r_ankle", |a| &a.r_ankle),
    Part::Cardan("l_hip", |a| &a.l_hip),
    Part::Cardan("l_knee", |a| &a.l_knee),
    Part::Ankle("l_ankle", |a| &a.l_ankle),
];

impl AngleRow for TenLinkAngles {
    fn columns() -> Vec<String> {
        names_of_row(&TEN_LINK)
    }

    fn values(&self) -> Vec<f32> {
        values_of_row(&TEN_LINK, self)
    }

    fn from_pose(skeleton: &Skeleton, pose: &SkeletonPose) -> Result<Self, SkeletonError> {
        Self::from_pose(skeleton, pose)
    }
}

impl AngleRow for LowerBodyAngles {
    fn columns() -> Vec<String> {
        names_of_row(&LOWER_BODY)
    }

    fn values(&self) -> Vec<f32> {
        values_of_row(&LOWER_BODY, self)
    }

    fn from_pose(skeleton: &Skeleton, pose: &SkeletonPose) -> Result<Self, SkeletonError> {
        Self::from_pose(skeleton, pose)
    }
}

/// The options of an [`AngleSet`]: the shoulders' sequence and where the
/// forearms' pronation is zero.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct AngleOptions {
    /// The shoulders' Euler sequence (default ISB's Y-X-Y).
    pub shoulder: ShoulderSequence,
    /// The elbows' pronation zero (default the N-pose's).
    pub pronation_zero: PronationZero,
}

impl AngleOptions {
    /// What the coordinates of OpenSim's Rajagopal 2015 model need
    /// ([`Names::OpenSim`](crate::formats::angles::Names::OpenSim)): Z-X-Y
    /// shoulders (`arm_flex`, `arm_add`, `arm_rot`) and pronation from the
    /// anatomical position (`pro_sup`).
    pub const OPENSIM: Self = Self {
        shoulder: ShoulderSequence::Zxy,
        pronation_zero: PronationZero::Anatomical,
    };
}

/// A joint of an [`AngleSet`], bound to its segments.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct SetJoint {
    joint: Joint,
    pub(super) parent: usize,
    pub(super) child: usize,
    /// Its first column in the set.
    pub(super) first: usize,
    /// How many columns it has.
    n: usize,
}

impl SetJoint {
    /// Its columns of many frames: see [`Joint::columns_batch`]. `columns`
    /// holds every column of the set, one after another, each `n_frames`
    /// long; frame `start + f` gets `rel[f]`'s values.
    #[inline(always)]
    pub(super) fn columns_batch(
        &self,
        rel: &Soa<'_>,
        columns: &mut [f32],
        n_frames: usize,
        start: usize,
    ) {
        let (first, n) = (self.first, self.n);
        let mut mine = columns[first * n_frames..(first + n) * n_frames]
            .chunks_exact_mut(n_frames)
            .map(|c| &mut c[start..start + rel.parent[0].len()]);
        let mut out: [&mut [f32]; 4] = core::array::from_fn(|_| mine.next().unwrap_or_default());
        self.joint.columns_batch(rel, &mut out);
    }
}

/// The joint angles of every joint a skeleton has, by [`AngleOptions`]:
/// the lumbar joint, then per side (right, then left) hip, knee, ankle,
/// shoulder and elbow, each where the skeleton has both its segments. The
/// columns are those of [`TenLinkAngles`] and [`LowerBodyAngles`] (in the
/// same order, where the joints are the same), with two differences:
///
/// - each shoulder adds a column `{side}_shoulder_near_lock`, 1 where its
///   sequence is within [`GIMBAL_LOCK_DEG`](crate::joints::GIMBAL_LOCK_DEG)
///   of its gimbal lock (its first and last angles then mixed), else 0;
/// - a shoulder in another sequence than ISB's, and a pronation from the
///   anatomical position, are named so: `r_shoulder_xzy_flexion_deg`,
///   `r_shoulder_xzy_abduction_deg`, `r_shoulder_xzy_internal_rotation_deg`
///   (`zxy` likewise), and `r_elbow_pronation_anatomical_deg`.
///
/// Each shoulder is the upper arm relative to the thorax (humerothoracic),
/// whether or not the skeleton has a clavicle.
///
/// # Example
///
/// ```
/// use mimu_calib::pipeline::{AngleOptions, AngleSet};
/// use mimu_calib::joints::ShoulderSequence;
/// use mimu_calib::skeleton::Skeleton;
///
/// let options = AngleOptions { shoulder: ShoulderSequence::Xzy, ..AngleOptions::default() };
/// let set = AngleSet::new(&Skeleton::paper_ten_link(), options);
/// assert_eq!(set.columns()[9..13], ["r_shoulder_xzy_flexion_deg", "r_shoulder_xzy_abduction_deg",
///                                   "r_shoulder_xzy_internal_rotation_deg", "r_shoulder_near_lock"]);
/// // a lower body has no lumbar joint, shoulders or elbows
/// let lower = AngleSet::new(&Skeleton::lower_body_for_height(1.75)?, options);
/// assert_eq!(lower.columns().len(), 18);
/// # Ok::<(), mimu_calib::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct AngleSet {
    pub(super) joints: Vec<SetJoint>,
    columns: Vec<String>,
    options: AngleOptions,
    segments: usize,
}

impl AngleSet {
    /// The angles of every joint of `skeleton` (see [`AngleSet`]).
    ///
    /// # Example
    ///
    /// See [`AngleSet`].
    #[must_use]
    pub fn new(skeleton: &Skeleton, options: AngleOptions) -> Self {
        let mut set = Self {
            joints: Vec::new(),
            columns: Vec::new(),
            options,
            segments: skeleton.segments().len(),
        };
        let mut add = |joint: Joint, name: String, parent: &str, child: &str| {
            let (Some(parent), Some(child)) = (
                skeleton.segment_index(parent),
                skeleton.segment_index(child),
            ) else {
                return;
            };
            let infix = joint.infix();
            let first = set.columns.len();
            joint.columns(glam::Quat::IDENTITY, &mut |c| {
                set.columns.push(column_name(&name, infix, &c));
            });
            set.joints.push(SetJoint {
                joint,
                parent,
                child,
                first,
                n: set.columns.len() - first,
            });
        };
        add(Joint::Lumbar, "lumbar".into(), "pelvis", "thorax");
        for (side, s) in [(Side::Right, "r"), (Side::Left, "l")] {
            let seg = |name: &str| alloc::format!("{s}_{name}");
            let joint = |name: &str| alloc::format!("{s}_{name}");
            add(Joint::Hip(side), joint("hip"), "pelvis", &seg("thigh"));
            add(
                Joint::Knee(side),
                joint("knee"),
                &seg("thigh"),
                &seg("shank"),
            );
            add(
                Joint::Ankle(side),
                joint("ankle"),
                &seg("shank"),
                &seg("foot"),
            );
            add(
                Joint::Shoulder(side, options.shoulder),
                joint("shoulder"),
                "thorax",
                &seg("upper_arm"),
            );
            add(
                Joint::Elbow(side, options.pronation_zero),
                joint("elbow"),
                &seg("upper_arm"),
                &seg("forearm"),
            );
        }
        set
    }

    /// The columns, in order.
    ///
    /// # Example
    ///
    /// See [`AngleSet`].
    #[must_use]
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// Where the column `name` is, if the set has it.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::pipeline::{AngleOptions, AngleSet};
    /// use mimu_calib::skeleton::Skeleton;
    ///
    /// let set = AngleSet::new(&Skeleton::paper_ten_link(), AngleOptions::default());
    /// assert_eq!(set.column("lumbar_flexion_deg"), Some(0));
    /// assert_eq!(set.column("r_ankle_dorsiflexion_deg"), None); // the ten links have no feet
    /// ```
    #[must_use]
    pub fn column(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// The options the set was made with.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::pipeline::{AngleOptions, AngleSet};
    /// use mimu_calib::skeleton::Skeleton;
    ///
    /// let set = AngleSet::new(&Skeleton::paper_ten_link(), AngleOptions::OPENSIM);
    /// assert_eq!(set.options(), AngleOptions::OPENSIM);
    /// ```
    #[must_use]
    pub fn options(&self) -> AngleOptions {
        self.options
    }

    /// The angles of one solved skeleton pose, in the columns' order, into
    /// `out` (cleared first; no allocation once it has the room).
    ///
    /// # Errors
    ///
    /// [`SkeletonError::WrongLength`] if `pose` is of a skeleton with
    /// another number of segments than the set's.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, Vec3, sim::{Session, SessionConfig, SEGMENT_NAMES}};
    /// use mimu_calib::pipeline::{AngleOptions, AngleSet};
    /// use mimu_calib::skeleton::Skeleton;
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
    /// let rig = Skeleton::paper_ten_link().bind(&calibration, &pairs)?;
    /// let set = AngleSet::new(rig.skeleton(), AngleOptions::default());
    /// let (mut pose, mut body, mut row) = (calibration.new_pose(), rig.new_skeleton_pose(), Vec::new());
    /// calibration.apply(session.frame(0), &mut pose)?; // N-pose: the ISB shoulders are locked
    /// rig.solve(&pose, Vec3::ZERO, &mut body)?;
    /// set.values(&body, &mut row)?;
    /// let lock = set.column("r_shoulder_near_lock").expect("a column");
    /// assert_eq!(row[lock], 1.0);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn values(&self, pose: &SkeletonPose, out: &mut Vec<f32>) -> Result<(), SkeletonError> {
        if pose.scene_from_seg.len() != self.segments {
            return Err(SkeletonError::WrongLength {
                expected: self.segments,
                got: pose.scene_from_seg.len(),
            });
        }
        out.clear();
        for j in &self.joints {
            let parent_from_child =
                canonical(pose.scene_from_seg[j.parent].conjugate() * pose.scene_from_seg[j.child]);
            j.joint
                .columns(parent_from_child, &mut |c| out.push(c.value));
        }
        Ok(())
    }
}
