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

use crate::body::error::SkeletonError;
use crate::calib::Calibration;
use crate::error::Error;
use crate::formats::FileError;
use crate::joints::{AnkleAngles, CardanAngles, LowerBodyAngles, ShoulderAngles, TenLinkAngles};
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
/// `sign * column`. Left out: the knees' ab/adduction and rotation (the
/// model's knee has one degree of freedom), the ankles' inversion and
/// rotation (its subtalar joint is another axis), the shoulders (ISB's
/// Y-X-Y is not the model's `arm_flex`, `arm_add`, `arm_rot` sequence) and
/// the elbows' pronation (its zero is the N-pose's, palms on the thighs,
/// not the model's).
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
