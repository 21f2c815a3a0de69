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

use crate::body::joints::{PronationZero, ShoulderSequence};
use crate::formats::FileError;
/// Which angles a table's rows hold: the frame pipeline's, here where the
/// tables use them.
pub use crate::pipeline::{AngleOptions, AngleRow, AngleSet};

/// A table of joint angles: named columns in degrees, a row per time.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AngleTable {
    /// The columns' names: the crate's, each ending in `_deg`, or another
    /// naming's ([`AngleTable::named`]).
    pub columns: Vec<String>,
    /// Every row: its time in seconds and one value per column.
    pub rows: Vec<(f64, Vec<f32>)>,
}

impl AngleTable {
    /// An empty table with the columns of `R` (for example
    /// [`LowerBodyAngles`](crate::joints::LowerBodyAngles)).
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

impl Names {
    /// Every name it takes, in order: `isb`, `opensim`.
    pub const NAMES: [&'static str; 2] = ["isb", "opensim"];

    /// Its name ([`Names::NAMES`]).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::formats::angles::Names;
    ///
    /// assert_eq!(Names::OpenSim.name(), "opensim");
    /// assert_eq!("OpenSim".parse(), Ok(Names::OpenSim));
    /// ```
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Isb => "isb",
            Self::OpenSim => "opensim",
        }
    }

    /// The angle options these names need, with the shoulders' sequence
    /// and the pronation's zero a caller asked for (`None`: not asked):
    /// as asked (the defaults where not) for [`Names::Isb`];
    /// [`AngleOptions::OPENSIM`] for [`Names::OpenSim`], whose
    /// coordinates are the model's own. The one rule behind `mimu angles
    /// --names` and the Python package's `names=`.
    ///
    /// # Errors
    ///
    /// [`ModelsOwnCoordinates`] for OpenSim's names with a shoulder
    /// sequence or a pronation zero other than the model's.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::formats::angles::{AngleOptions, Names};
    /// use mimu_calib::joints::ShoulderSequence;
    ///
    /// assert_eq!(Names::OpenSim.angle_options(None, None), Ok(AngleOptions::OPENSIM));
    /// assert!(Names::OpenSim.angle_options(Some(ShoulderSequence::Xzy), None).is_err());
    /// let isb = Names::Isb.angle_options(Some(ShoulderSequence::Xzy), None).expect("any");
    /// assert_eq!(isb.shoulder, ShoulderSequence::Xzy);
    /// ```
    pub fn angle_options(
        self,
        shoulder: Option<ShoulderSequence>,
        pronation: Option<PronationZero>,
    ) -> Result<AngleOptions, ModelsOwnCoordinates> {
        match self {
            Self::Isb => Ok(AngleOptions {
                shoulder: shoulder.unwrap_or_default(),
                pronation_zero: pronation.unwrap_or_default(),
            }),
            Self::OpenSim => {
                let o = AngleOptions::OPENSIM;
                if shoulder.is_some_and(|s| s != o.shoulder)
                    || pronation.is_some_and(|p| p != o.pronation_zero)
                {
                    return Err(ModelsOwnCoordinates);
                }
                Ok(o)
            }
        }
    }
}

impl core::str::FromStr for Names {
    type Err = crate::math::names::UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let table = [("isb", Self::Isb), ("opensim", Self::OpenSim)];
        crate::math::names::parse(s, "names", &Self::NAMES, &table)
    }
}

/// OpenSim's names asked for with a shoulder sequence or a pronation zero
/// that is not the model's ([`Names::angle_options`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ModelsOwnCoordinates;

impl core::fmt::Display for ModelsOwnCoordinates {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(
            "opensim names write the model's own coordinates: its shoulders in Z-X-Y (arm_flex, \
             arm_add, arm_rot) and pronation from palms forward (pro_sup)",
        )
    }
}

impl core::error::Error for ModelsOwnCoordinates {}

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
    /// How many rows the table has.
    pub rows: usize,
}

impl core::fmt::Display for Clamped {
    /// What a program tells its user: the column, how many of the rows
    /// were outside its range, and by how much.
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let (lo, hi) = self.range_deg;
        write!(
            f,
            "{}: {} of {} frames outside the model's range ({lo:.0} to {hi:.0} deg; {} below, {} above), \
             by up to {:.1} deg: clamped to it, as OpenSim clamps the coordinate",
            self.column,
            self.below + self.above,
            self.rows,
            self.below,
            self.above,
            self.worst_deg
        )
    }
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
    /// assert!(clamped[0].to_string().starts_with("knee_angle_r: 1 of 2 frames outside the model's range (0 to 120 deg"));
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
                rows: self.rows.len(),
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
