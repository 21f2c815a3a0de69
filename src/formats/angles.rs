//! Joint angles over time, out: a table of named columns in degrees, one
//! row per frame, written as CSV or as an OpenSim motion file (`.mot`),
//! which OpenSim's GUI, `opensim-cmd` and its Python and MATLAB tools read.
//!
//! ```text
//! CSV                                   .mot (OpenSim Storage, version 1)
//! t_s,r_hip_flexion_deg,...             angles                 the table's name
//! 0,12.5,...                            version=1
//! 0.01,12.7,...                         nRows=2                rows of data
//!                                       nColumns=28            time included
//!                                       inDegrees=yes
//!                                       endheader
//!                                       time\tr_hip_flexion\t...  tab-separated
//!                                       0\t12.5\t...
//! ```
//!
//! The `.mot` columns drop the `_deg` suffix, as OpenSim's names do; the
//! angles follow the crate's [joints](crate::joints) (ISB, zero at the
//! calibration pose, flexion positive). [`AngleTable::named`] with
//! [`Names::OpenSim`] renames and signs them as the coordinates of
//! OpenSim's Rajagopal 2015 model, so that the `.mot` drives it.

use alloc::string::String;
use alloc::vec::Vec;
use core::fmt::Write;

use crate::Side;
use crate::body::error::SkeletonError;
use crate::calib::Calibration;
use crate::error::Error;
use crate::formats::FileError;
use crate::joints::{
    AnkleAngles, CardanAngles, LowerBodyAngles, PronationZero, ShoulderAngles, ShoulderSequence,
    TenLinkAngles, anatomical_pronation_deg, ankle_angles, elbow_angles, hip_angles, knee_angles,
    lumbar_angles, shoulder_angles,
};
use crate::rotation::canonical;
use crate::skeleton::{Rig, Skeleton, SkeletonPose};

/// A table of joint angles: named columns in degrees, a row per time.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AngleTable {
    /// The columns' names: the crate's, each ending in `_deg`, or another
    /// naming's ([`AngleTable::named`]).
    pub columns: Vec<String>,
    /// Every row: its time in seconds and one value per column.
    pub rows: Vec<(f64, Vec<f32>)>,
}

fn cardan(out: &mut Vec<String>, joint: &str) {
    for what in ["flexion", "abduction", "internal_rotation"] {
        out.push(alloc::format!("{joint}_{what}_deg"));
    }
}

fn cardan_values(out: &mut Vec<f32>, a: &CardanAngles) {
    out.extend([a.flexion_deg, a.abduction_deg, a.internal_rotation_deg]);
}

fn shoulder(out: &mut Vec<String>, joint: &str) {
    for what in ["plane_of_elevation", "elevation", "internal_rotation"] {
        out.push(alloc::format!("{joint}_{what}_deg"));
    }
}

fn shoulder_values(out: &mut Vec<f32>, a: &ShoulderAngles) {
    out.extend([
        a.plane_of_elevation_deg,
        a.elevation_deg,
        a.internal_rotation_deg,
    ]);
}

fn ankle(out: &mut Vec<String>, joint: &str) {
    for what in ["dorsiflexion", "inversion", "internal_rotation"] {
        out.push(alloc::format!("{joint}_{what}_deg"));
    }
}

fn ankle_values(out: &mut Vec<f32>, a: &AnkleAngles) {
    out.extend([a.dorsiflexion_deg, a.inversion_deg, a.internal_rotation_deg]);
}

/// A set of joint angles that is one row of an [`AngleTable`].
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

impl AngleRow for TenLinkAngles {
    fn columns() -> Vec<String> {
        let mut c = Vec::with_capacity(27);
        cardan(&mut c, "lumbar");
        for side in ["r", "l"] {
            cardan(&mut c, &alloc::format!("{side}_hip"));
            cardan(&mut c, &alloc::format!("{side}_knee"));
            shoulder(&mut c, &alloc::format!("{side}_shoulder"));
            cardan(&mut c, &alloc::format!("{side}_elbow"));
        }
        c
    }

    fn from_pose(skeleton: &Skeleton, pose: &SkeletonPose) -> Result<Self, SkeletonError> {
        Self::from_pose(skeleton, pose)
    }

    fn values(&self) -> Vec<f32> {
        let mut v = Vec::with_capacity(27);
        cardan_values(&mut v, &self.lumbar);
        for (hip, knee, sh, elbow) in [
            (&self.r_hip, &self.r_knee, &self.r_shoulder, &self.r_elbow),
            (&self.l_hip, &self.l_knee, &self.l_shoulder, &self.l_elbow),
        ] {
            cardan_values(&mut v, hip);
            cardan_values(&mut v, knee);
            shoulder_values(&mut v, sh);
            cardan_values(&mut v, elbow);
        }
        v
    }
}

impl AngleRow for LowerBodyAngles {
    fn columns() -> Vec<String> {
        let mut c = Vec::with_capacity(18);
        for side in ["r", "l"] {
            cardan(&mut c, &alloc::format!("{side}_hip"));
            cardan(&mut c, &alloc::format!("{side}_knee"));
            ankle(&mut c, &alloc::format!("{side}_ankle"));
        }
        c
    }

    fn from_pose(skeleton: &Skeleton, pose: &SkeletonPose) -> Result<Self, SkeletonError> {
        Self::from_pose(skeleton, pose)
    }

    fn values(&self) -> Vec<f32> {
        let mut v = Vec::with_capacity(18);
        for (hip, knee, ank) in [
            (&self.r_hip, &self.r_knee, &self.r_ankle),
            (&self.l_hip, &self.l_knee, &self.l_ankle),
        ] {
            cardan_values(&mut v, hip);
            cardan_values(&mut v, knee);
            ankle_values(&mut v, ank);
        }
        v
    }
}

impl AngleTable {
    /// An empty table with the columns of `R` (for example
    /// [`LowerBodyAngles`]).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{formats::angles::AngleTable, joints::LowerBodyAngles};
    ///
    /// let table = AngleTable::of::<LowerBodyAngles>();
    /// assert_eq!(table.columns[0], "r_hip_flexion_deg");
    /// assert_eq!(table.columns.len(), 18);
    /// ```
    #[must_use]
    pub fn of<R: AngleRow>() -> Self {
        Self {
            columns: R::columns(),
            rows: Vec::new(),
        }
    }

    /// The angles `R` of every frame (time in seconds, every sensor's
    /// `glob_from_sensor` in the calibration's order) through
    /// `calibration` and `rig`: a recording's joint angles in one call.
    ///
    /// # Errors
    ///
    /// Whatever [`Calibration::apply`], [`Rig::solve`] or `R::from_pose`
    /// refuse (a frame of another size, a bad sample, a skeleton without
    /// `R`'s segments), a bad sample named by its index in `frames` and
    /// its sensor's name; [`AngleTable::push_row`]'s for times out of
    /// order.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, sim::{Session, SessionConfig, SEGMENT_NAMES}};
    /// use mimu_calib::{formats::angles::AngleTable, joints::TenLinkAngles, skeleton::Skeleton};
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
    /// let rig = Skeleton::paper_ten_link().bind(&calibration, &pairs)?;
    /// let frames: Vec<(f64, Vec<_>)> = (0..50).map(|k| (f64::from(k) * 0.01, session.frame(k as usize).to_vec())).collect();
    /// let table = AngleTable::of_frames::<TenLinkAngles>(&calibration, &rig, &frames)?;
    /// assert_eq!(table.rows.len(), 50);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn of_frames<R: AngleRow>(
        calibration: &Calibration,
        rig: &Rig,
        frames: &[(f64, Vec<glam::Quat>)],
    ) -> Result<Self, Error> {
        let mut table = Self::of::<R>();
        let (mut pose, mut body) = (calibration.new_pose(), rig.new_skeleton_pose());
        for (k, (t, frame)) in frames.iter().enumerate() {
            calibration
                .apply(frame, &mut pose)
                .map_err(|e| calibration.named(e).in_frame(k))?;
            rig.solve(&pose, glam::Vec3::ZERO, &mut body)?;
            table.push(*t, &R::from_pose(rig.skeleton(), &body)?)?;
        }
        Ok(table)
    }

    /// The angles `R` of every frame of `recording`, its sensors matched
    /// to `calibration`'s by name ([`Recording::matched_to`](crate::formats::recording::Recording::matched_to)):
    /// a recording's joint angles in one call (feature `csv`).
    ///
    /// # Errors
    ///
    /// [`FileError::SensorsMismatch`] (both lists) unless the recording has
    /// exactly the calibration's sensors; then as
    /// [`AngleTable::of_frames`].
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, sim::{Session, SessionConfig, SEGMENT_NAMES}};
    /// use mimu_calib::{formats::{angles::AngleTable, recording::Recording}, joints::TenLinkAngles, skeleton::Skeleton};
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
    /// let rig = Skeleton::paper_ten_link().bind(&calibration, &pairs)?;
    /// // the recording's sensors in another order: matched by name
    /// let mut sensors: Vec<String> = SEGMENT_NAMES.iter().map(|n| n.to_string()).collect();
    /// sensors.reverse();
    /// let frames = (0..50).map(|k| (f64::from(k) * 0.01, session.frame(k as usize).iter().rev().copied().collect())).collect();
    /// let recording = Recording { sensors, frames, ..Recording::default() };
    /// let table = AngleTable::of_recording::<TenLinkAngles>(&calibration, &rig, &recording)?;
    /// let direct = AngleTable::of_frames::<TenLinkAngles>(&calibration, &rig, &(0..50).map(|k| (f64::from(k) * 0.01, session.frame(k as usize).to_vec())).collect::<Vec<_>>())?;
    /// assert_eq!(table, direct);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[cfg(feature = "csv")]
    #[cfg_attr(docsrs, doc(cfg(feature = "csv")))]
    pub fn of_recording<R: AngleRow>(
        calibration: &Calibration,
        rig: &Rig,
        recording: &crate::formats::recording::Recording,
    ) -> Result<Self, Error> {
        Self::of_frames::<R>(calibration, rig, &recording.matched_to(calibration)?.frames)
    }

    /// Adds a row: `angles` at time `t_s`.
    ///
    /// # Errors
    ///
    /// [`FileError::BadCsvLine`] (naming the row it would be) for a time that
    /// is not finite or not after the last row's, or a value that is not
    /// finite; [`FileError::WrongLength`] for a row of another length.
    ///
    /// # Example
    ///
    /// See [`AngleTable::write_mot`].
    pub fn push_row(&mut self, t_s: f64, values: Vec<f32>) -> Result<(), FileError> {
        let line = self.rows.len() + 2;
        if values.len() != self.columns.len() {
            return Err(FileError::WrongLength {
                expected: self.columns.len(),
                got: values.len(),
            });
        }
        if !t_s.is_finite() || self.rows.last().is_some_and(|(t, _)| !(t_s > *t)) {
            return Err(FileError::BadCsvLine {
                line,
                reason: alloc::format!("time {t_s} is not finite or not after the last row's"),
            });
        }
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(FileError::BadCsvLine {
                line,
                reason: alloc::format!("{} at {t_s} is not finite", self.columns[i]),
            });
        }
        self.rows.push((t_s, values));
        Ok(())
    }

    /// Adds `angles` at time `t_s`; see [`AngleTable::push_row`].
    ///
    /// # Errors
    ///
    /// As [`AngleTable::push_row`] (a table of other columns is
    /// [`FileError::WrongLength`]).
    pub fn push<R: AngleRow>(&mut self, t_s: f64, angles: &R) -> Result<(), FileError> {
        self.push_row(t_s, angles.values())
    }

    /// Writes the table as CSV: `t_s` and the columns, a header line, then
    /// a line per row.
    ///
    /// # Errors
    ///
    /// [`FileError::Io`] if `out` fails.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::formats::angles::AngleTable;
    ///
    /// let mut t = AngleTable { columns: vec!["knee_flexion_deg".into()], rows: vec![] };
    /// t.push_row(0.0, vec![5.5])?;
    /// let mut csv = String::new();
    /// t.write_csv(&mut csv)?;
    /// assert_eq!(csv, "t_s,knee_flexion_deg\n0,5.5\n");
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn write_csv(&self, out: &mut impl Write) -> Result<(), FileError> {
        out.write_str("t_s").map_err(FileError::from)?;
        for c in &self.columns {
            write!(out, ",{c}").map_err(FileError::from)?;
        }
        out.write_char('\n').map_err(FileError::from)?;
        for (t, values) in &self.rows {
            write!(out, "{t}").map_err(FileError::from)?;
            for v in values {
                write!(out, ",{v}").map_err(FileError::from)?;
            }
            out.write_char('\n').map_err(FileError::from)?;
        }
        Ok(())
    }

    /// Writes the table as an OpenSim motion file (Storage version 1, the
    /// layout in the [module docs](self)), named `name`.
    ///
    /// # Errors
    ///
    /// [`FileError::Io`] if `out` fails.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::formats::angles::AngleTable;
    ///
    /// let mut t = AngleTable { columns: vec!["r_knee_flexion_deg".into()], rows: vec![] };
    /// t.push_row(0.0, vec![5.5])?;
    /// t.push_row(0.01, vec![6.0])?;
    /// let mut mot = String::new();
    /// t.write_mot(&mut mot, "walk")?;
    /// assert_eq!(mot, "walk\nversion=1\nnRows=2\nnColumns=2\ninDegrees=yes\nendheader\n\
    ///                  time\tr_knee_flexion\n0\t5.5\n0.01\t6\n");
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn write_mot(&self, out: &mut impl Write, name: &str) -> Result<(), FileError> {
        writeln!(out, "{}", name.lines().next().unwrap_or("angles")).map_err(FileError::from)?;
        writeln!(out, "version=1").map_err(FileError::from)?;
        writeln!(out, "nRows={}", self.rows.len()).map_err(FileError::from)?;
        writeln!(out, "nColumns={}", self.columns.len() + 1).map_err(FileError::from)?;
        writeln!(out, "inDegrees=yes").map_err(FileError::from)?;
        writeln!(out, "endheader").map_err(FileError::from)?;
        out.write_str("time").map_err(FileError::from)?;
        for c in &self.columns {
            write!(out, "\t{}", c.strip_suffix("_deg").unwrap_or(c)).map_err(FileError::from)?;
        }
        out.write_char('\n').map_err(FileError::from)?;
        for (t, values) in &self.rows {
            write!(out, "{t}").map_err(FileError::from)?;
            for v in values {
                write!(out, "\t{v}").map_err(FileError::from)?;
            }
            out.write_char('\n').map_err(FileError::from)?;
        }
        Ok(())
    }
}

/// Whose names (and signs) an angle table's columns use
/// ([`AngleTable::named`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Names {
    /// The crate's: ISB's joint coordinate systems, `r_hip_flexion_deg`,
    /// ... (the default).
    #[default]
    Isb,
    /// The coordinates of OpenSim's Rajagopal 2015 model (`hip_flexion_r`,
    /// `hip_adduction_r`, `knee_angle_r`, ...) with its signs, so that a
    /// `.mot` drives the model. Angles the model has no coordinate for are
    /// left out ([`OPENSIM_COORDINATES`]).
    OpenSim,
}

/// The crate's angle columns that are coordinates of OpenSim's Rajagopal
/// 2015 model: `(column, coordinate, sign)`, the coordinate's value being
/// `sign * column`, checked against the model's joints coordinate by
/// coordinate (`tests/formats/opensim_names.rs`). The shoulders' and the
/// forearms' need the columns of [`AngleOptions::OPENSIM`] (Z-X-Y
/// shoulders, as the model's `acromial` joints turn; pronation from the
/// anatomical position, the model's `pro_sup` zero). Left out: the knees'
/// ab/adduction and rotation (the model's knee has one degree of freedom),
/// the ankles' inversion and rotation (its subtalar joint is another
/// axis), the elbows' carrying angle (fixed in the model), and the
/// shoulders in another sequence.
pub const OPENSIM_COORDINATES: &[(&str, &str, f32)] = &[
    ("lumbar_flexion_deg", "lumbar_extension", -1.0),
    ("lumbar_abduction_deg", "lumbar_bending", 1.0),
    ("lumbar_internal_rotation_deg", "lumbar_rotation", 1.0),
    ("r_hip_flexion_deg", "hip_flexion_r", 1.0),
    ("r_hip_abduction_deg", "hip_adduction_r", -1.0),
    ("r_hip_internal_rotation_deg", "hip_rotation_r", 1.0),
    ("r_knee_flexion_deg", "knee_angle_r", 1.0),
    ("r_ankle_dorsiflexion_deg", "ankle_angle_r", 1.0),
    ("r_elbow_flexion_deg", "elbow_flex_r", 1.0),
    ("l_hip_flexion_deg", "hip_flexion_l", 1.0),
    ("l_hip_abduction_deg", "hip_adduction_l", -1.0),
    ("l_hip_internal_rotation_deg", "hip_rotation_l", 1.0),
    ("l_knee_flexion_deg", "knee_angle_l", 1.0),
    ("l_ankle_dorsiflexion_deg", "ankle_angle_l", 1.0),
    ("l_elbow_flexion_deg", "elbow_flex_l", 1.0),
    ("r_shoulder_zxy_flexion_deg", "arm_flex_r", 1.0),
    ("r_shoulder_zxy_abduction_deg", "arm_add_r", -1.0),
    ("r_shoulder_zxy_internal_rotation_deg", "arm_rot_r", 1.0),
    ("r_elbow_pronation_anatomical_deg", "pro_sup_r", 1.0),
    ("l_shoulder_zxy_flexion_deg", "arm_flex_l", 1.0),
    ("l_shoulder_zxy_abduction_deg", "arm_add_l", -1.0),
    ("l_shoulder_zxy_internal_rotation_deg", "arm_rot_l", 1.0),
    ("l_elbow_pronation_anatomical_deg", "pro_sup_l", 1.0),
];

impl AngleTable {
    /// The table in `names`' naming: the same table for [`Names::Isb`];
    /// for [`Names::OpenSim`], the columns that are coordinates of the
    /// Rajagopal 2015 model, renamed and signed as its coordinates
    /// ([`OPENSIM_COORDINATES`]), the others left out.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::formats::angles::{AngleTable, Names};
    ///
    /// let mut t = AngleTable {
    ///     columns: vec!["r_hip_abduction_deg".into(), "r_knee_abduction_deg".into()],
    ///     rows: vec![],
    /// };
    /// t.push_row(0.0, vec![4.0, 2.0])?;
    /// let o = t.named(Names::OpenSim);
    /// assert_eq!(o.columns, ["hip_adduction_r"]);
    /// assert_eq!(o.rows[0].1, [-4.0]);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn named(&self, names: Names) -> AngleTable {
        match names {
            Names::Isb => self.clone(),
            Names::OpenSim => {
                let kept: Vec<(usize, &str, f32)> = self
                    .columns
                    .iter()
                    .enumerate()
                    .filter_map(|(i, c)| {
                        OPENSIM_COORDINATES
                            .iter()
                            .find(|(ours, _, _)| ours == c)
                            .map(|(_, theirs, sign)| (i, *theirs, *sign))
                    })
                    .collect();
                AngleTable {
                    columns: kept.iter().map(|(_, n, _)| (*n).into()).collect(),
                    rows: self
                        .rows
                        .iter()
                        .map(|(t, v)| (*t, kept.iter().map(|(i, _, s)| s * v[*i]).collect()))
                        .collect(),
                }
            }
        }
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
    /// ([`Names::OpenSim`]): Z-X-Y shoulders (`arm_flex`, `arm_add`,
    /// `arm_rot`) and pronation from the anatomical position (`pro_sup`).
    pub const OPENSIM: Self = Self {
        shoulder: ShoulderSequence::Zxy,
        pronation_zero: PronationZero::Anatomical,
    };
}

/// A joint of an [`AngleSet`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum JointKind {
    Lumbar,
    Hip,
    Knee,
    Ankle,
    Shoulder,
    Elbow,
}

impl JointKind {
    /// The joint's name in the columns, and its parent and child segments
    /// (`{s}` the side's prefix).
    fn names(self) -> (&'static str, &'static str, &'static str) {
        match self {
            Self::Lumbar => ("lumbar", "pelvis", "thorax"),
            Self::Hip => ("hip", "pelvis", "thigh"),
            Self::Knee => ("knee", "thigh", "shank"),
            Self::Ankle => ("ankle", "shank", "foot"),
            Self::Shoulder => ("shoulder", "thorax", "upper_arm"),
            Self::Elbow => ("elbow", "upper_arm", "forearm"),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
struct SetJoint {
    kind: JointKind,
    side: Side,
    parent: usize,
    child: usize,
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
/// use mimu_calib::formats::angles::{AngleOptions, AngleSet};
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
    joints: Vec<SetJoint>,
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
        use JointKind::{Ankle, Elbow, Hip, Knee, Lumbar, Shoulder};
        let mut joints = Vec::new();
        let mut columns = Vec::new();
        let mut add = |kind: JointKind, side: Side, prefix: &str| {
            let (joint, parent, child) = kind.names();
            let segment = |name: &str| {
                if kind == Lumbar || name == "pelvis" || name == "thorax" {
                    skeleton.segment_index(name)
                } else {
                    skeleton.segment_index(&alloc::format!("{prefix}_{name}"))
                }
            };
            let (Some(parent), Some(child)) = (segment(parent), segment(child)) else {
                return;
            };
            joints.push(SetJoint {
                kind,
                side,
                parent,
                child,
            });
            let joint = if kind == Lumbar {
                String::from(joint)
            } else {
                alloc::format!("{prefix}_{joint}")
            };
            match (kind, options.shoulder, options.pronation_zero) {
                (Ankle, _, _) => ankle(&mut columns, &joint),
                (Shoulder, ShoulderSequence::Isb, _) => shoulder(&mut columns, &joint),
                (Shoulder, sequence, _) => {
                    let s = if sequence == ShoulderSequence::Xzy {
                        "xzy"
                    } else {
                        "zxy"
                    };
                    for what in ["flexion", "abduction", "internal_rotation"] {
                        columns.push(alloc::format!("{joint}_{s}_{what}_deg"));
                    }
                }
                (Elbow, _, PronationZero::Anatomical) => {
                    for what in ["flexion", "abduction", "pronation_anatomical"] {
                        columns.push(alloc::format!("{joint}_{what}_deg"));
                    }
                }
                _ => cardan(&mut columns, &joint),
            }
            if kind == Shoulder {
                columns.push(alloc::format!("{joint}_near_lock"));
            }
        };
        add(Lumbar, Side::Right, "");
        for (side, prefix) in [(Side::Right, "r"), (Side::Left, "l")] {
            for kind in [Hip, Knee, Ankle, Shoulder, Elbow] {
                add(kind, side, prefix);
            }
        }
        Self {
            joints,
            columns,
            options,
            segments: skeleton.segments().len(),
        }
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

    /// The options the set was made with.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::formats::angles::{AngleOptions, AngleSet};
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
    /// use mimu_calib::formats::angles::{AngleOptions, AngleSet};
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
    /// let lock = set.columns().iter().position(|c| c == "r_shoulder_near_lock").expect("a column");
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
            let q =
                canonical(pose.scene_from_seg[j.parent].conjugate() * pose.scene_from_seg[j.child]);
            match j.kind {
                JointKind::Lumbar => cardan_values(out, &lumbar_angles(q)),
                JointKind::Hip => cardan_values(out, &hip_angles(q, j.side)),
                JointKind::Knee => cardan_values(out, &knee_angles(q, j.side)),
                JointKind::Ankle => ankle_values(out, &ankle_angles(q, j.side)),
                JointKind::Shoulder => {
                    let locked = match self.options.shoulder.cardan(q, j.side) {
                        Some(a) => {
                            out.extend([a.flexion_deg, a.abduction_deg, a.internal_rotation_deg]);
                            a.gimbal_lock
                        }
                        None => {
                            let a = shoulder_angles(q, j.side);
                            shoulder_values(out, &a);
                            a.gimbal_lock
                        }
                    };
                    out.push(if locked { 1.0 } else { 0.0 });
                }
                JointKind::Elbow => {
                    let mut a = elbow_angles(q, j.side);
                    if self.options.pronation_zero == PronationZero::Anatomical {
                        a.internal_rotation_deg = anatomical_pronation_deg(a.internal_rotation_deg);
                    }
                    cardan_values(out, &a);
                }
            }
        }
        Ok(())
    }
}

impl AngleTable {
    /// The angles of `set` for every frame (time in seconds, every
    /// sensor's `glob_from_sensor` in the calibration's order) through
    /// `calibration` and `rig`: as [`AngleTable::of_frames`], with the
    /// joints and options of an [`AngleSet`] (made for `rig`'s skeleton).
    ///
    /// # Errors
    ///
    /// As [`AngleTable::of_frames`]; [`SkeletonError::WrongLength`] if
    /// `set` was made for another skeleton.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, sim::{Session, SessionConfig, SEGMENT_NAMES}};
    /// use mimu_calib::formats::angles::{AngleOptions, AngleSet, AngleTable, Names};
    /// use mimu_calib::skeleton::Skeleton;
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
    /// let rig = Skeleton::paper_ten_link().bind(&calibration, &pairs)?;
    /// let frames: Vec<(f64, Vec<_>)> = (0..50).map(|k| (f64::from(k) * 0.01, session.frame(k as usize).to_vec())).collect();
    /// let set = AngleSet::new(rig.skeleton(), AngleOptions::OPENSIM);
    /// let table = AngleTable::of_frames_in(&set, &calibration, &rig, &frames)?.named(Names::OpenSim);
    /// assert!(table.columns.iter().any(|c| c == "arm_flex_r"));
    /// assert!(table.columns.iter().any(|c| c == "pro_sup_l"));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn of_frames_in(
        set: &AngleSet,
        calibration: &Calibration,
        rig: &Rig,
        frames: &[(f64, Vec<glam::Quat>)],
    ) -> Result<Self, Error> {
        let mut table = AngleTable {
            columns: set.columns.clone(),
            rows: Vec::with_capacity(frames.len()),
        };
        let (mut pose, mut body) = (calibration.new_pose(), rig.new_skeleton_pose());
        for (k, (t, frame)) in frames.iter().enumerate() {
            calibration
                .apply(frame, &mut pose)
                .map_err(|e| calibration.named(e).in_frame(k))?;
            rig.solve(&pose, glam::Vec3::ZERO, &mut body)?;
            let mut row = Vec::with_capacity(set.columns.len());
            set.values(&body, &mut row)?;
            table.push_row(*t, row)?;
        }
        Ok(table)
    }
}

/// The ranges (degrees) of the coordinates of OpenSim's Rajagopal 2015
/// model that [`OPENSIM_COORDINATES`] writes, as its file gives them
/// (`<range>`, every one `clamped` there): `(coordinate, min, max)`.
/// Checked against the model file (`tests/formats/opensim_names.rs`).
pub const OPENSIM_RANGES_DEG: &[(&str, f32, f32)] = &[
    ("lumbar_extension", -90.0, 90.0),
    ("lumbar_bending", -90.0, 90.0),
    ("lumbar_rotation", -90.0, 90.0),
    ("hip_flexion_r", -30.0, 120.0),
    ("hip_adduction_r", -50.0, 30.0),
    ("hip_rotation_r", -40.0, 40.0),
    ("knee_angle_r", 0.0, 120.0003),
    ("ankle_angle_r", -40.0, 30.0),
    ("arm_flex_r", -90.0, 90.0),
    ("arm_add_r", -120.0, 90.0),
    ("arm_rot_r", -90.0, 90.0),
    ("elbow_flex_r", 0.0, 150.0004),
    ("pro_sup_r", 0.0, 90.0),
    ("hip_flexion_l", -30.0, 120.0),
    ("hip_adduction_l", -50.0, 30.0),
    ("hip_rotation_l", -40.0, 40.0),
    ("knee_angle_l", 0.0, 120.0003),
    ("ankle_angle_l", -40.0, 30.0),
    ("arm_flex_l", -90.0, 90.0),
    ("arm_add_l", -120.0, 90.0),
    ("arm_rot_l", -90.0, 90.0),
    ("elbow_flex_l", 0.0, 150.0004),
    ("pro_sup_l", 0.0, 90.0),
];

/// What [`AngleTable::clamp_to`] did to one column.
#[derive(Debug, Clone, PartialEq)]
pub struct Clamped {
    /// The column.
    pub column: String,
    /// Its range, degrees.
    pub range_deg: (f32, f32),
    /// How many rows were below the range.
    pub below: usize,
    /// How many rows were above it.
    pub above: usize,
    /// The farthest a value was outside it, degrees.
    pub worst_deg: f32,
}

impl AngleTable {
    /// Clamps every column named in `ranges` (`(column, min, max)`,
    /// degrees) to its range, as a model with clamped coordinates would
    /// (OpenSim's Rajagopal 2015 model cannot assemble with a knee beyond
    /// straight: [`OPENSIM_RANGES_DEG`]); what was clamped, a column each,
    /// so that a program can say so. Columns not in `ranges` are left as
    /// they are.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::formats::angles::{AngleTable, OPENSIM_RANGES_DEG};
    ///
    /// let mut t = AngleTable { columns: vec!["knee_angle_r".into(), "other".into()], rows: vec![] };
    /// t.push_row(0.0, vec![-8.0, -8.0])?;
    /// t.push_row(0.01, vec![30.0, 30.0])?;
    /// let clamped = t.clamp_to(OPENSIM_RANGES_DEG);
    /// assert_eq!(t.rows[0].1, [0.0, -8.0]);
    /// assert_eq!((clamped[0].below, clamped[0].worst_deg), (1, 8.0));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn clamp_to(&mut self, ranges: &[(&str, f32, f32)]) -> Vec<Clamped> {
        let mut out = Vec::new();
        for (i, c) in self.columns.iter().enumerate() {
            let Some(&(_, lo, hi)) = ranges.iter().find(|(name, _, _)| name == c) else {
                continue;
            };
            let mut clamped = Clamped {
                column: c.clone(),
                range_deg: (lo, hi),
                below: 0,
                above: 0,
                worst_deg: 0.0,
            };
            for (_, values) in &mut self.rows {
                let v = values[i];
                if v < lo {
                    clamped.below += 1;
                    clamped.worst_deg = clamped.worst_deg.max(lo - v);
                } else if v > hi {
                    clamped.above += 1;
                    clamped.worst_deg = clamped.worst_deg.max(v - hi);
                }
                values[i] = v.clamp(lo, hi);
            }
            if clamped.below + clamped.above > 0 {
                out.push(clamped);
            }
        }
        out
    }
}
