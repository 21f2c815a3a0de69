//! The frame pipeline: one frame of sensor readings in, the body out. Every
//! program that turns readings into a body goes through [`Pipeline`]: the
//! angle tables ([`AngleTable`](crate::formats::angles::AngleTable)), the
//! BVH writer, `mimu live` and the Python package.
//!
//! ```text
//! t_s, glob_from_sensor (and the accelerations)
//!   -> heading through the joints (optional)    heading::HeadingCorrector, (H.1)-(H.5)
//!   -> glob_from_seg, body_from_seg              Calibration::apply, (3.11)-(3.13)
//!   -> scene_from_seg, parent_from_child, joints Rig::solve, (4.2), (3.13)
//!   -> the joint angles of the AngleSet          angles, ISB
//! ```
//!
//! It uses the calibration, the hot loop and the body; nothing of the
//! formats or the live system, which use it.
//!
//! # Example
//!
//! ```
//! use mimu_calib::{CalibrationOptions, Method, Side, joints::knee_angles};
//! use mimu_calib::sim::{Session, SessionConfig, R_SHANK, R_THIGH};
//! use mimu_calib::pipeline::Pipeline;
//!
//! let session = Session::generate(&SessionConfig::default());
//! let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
//! let mut pipeline = Pipeline::for_calibration(calibration)?;
//! let knee = pipeline.angle_set().and_then(|s| s.column("r_knee_flexion_deg")).expect("a knee");
//! for k in 0..session.n_frames() {
//!     pipeline.push(k as f64 / 100.0, session.frame(k))?;
//! }
//! // the truth: the right shank relative to the right thigh
//! let glob_from_seg = session.truth.glob_from_seg(session.n_frames() - 1);
//! let truth = knee_angles(glob_from_seg[R_THIGH].conjugate() * glob_from_seg[R_SHANK], Side::Right);
//! assert!((pipeline.angles_deg()[knee] - truth.flexion_deg).abs() < 2.0);
//! # Ok::<(), mimu_calib::Error>(())
//! ```

mod angles;
mod batch;
mod error;

pub use angles::{AngleOptions, AngleRow, AngleSet};
pub use error::PipelineError;

use alloc::vec::Vec;

use glam::{Quat, Vec3};

use crate::apply::Pose;
use crate::body::heading::{HeadingCorrector, HeadingOptions, SensorHeading};
use crate::body::rig_for::rig_for;
use crate::body::skeleton::{Rig, Skeleton, SkeletonPose};
use crate::calib::Calibration;

/// Whether the heading through the joints is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Heading {
    /// The sensors' headings as they report them.
    #[default]
    AsIs,
    /// Every sensor's heading error estimated through the joints and
    /// taken out ([`HeadingCorrector`]).
    Joints,
}

impl Heading {
    /// Every name it takes, in order: `as-is`, `joints` (`asis` too).
    pub const NAMES: [&'static str; 2] = ["as-is", "joints"];

    /// Its name on the command line and the page: `as-is` or `joints`.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::pipeline::Heading;
    ///
    /// assert_eq!(Heading::Joints.name(), "joints");
    /// assert_eq!("as-is".parse(), Ok(Heading::AsIs));
    /// ```
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::AsIs => "as-is",
            Self::Joints => "joints",
        }
    }

    /// The heading for `calibration` when none is asked: through the
    /// joints where it says its sensors each have their own heading
    /// ([`SensorHeadings::Own`](crate::SensorHeadings::Own): 6-axis), else
    /// as-is. The one rule behind `mimu angles` and `bvh` without
    /// `--heading` and the Python package's `heading=None`.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Calibration, Quat, Role, Vec3};
    /// use mimu_calib::pipeline::Heading;
    ///
    /// let cal = Calibration::from_offsets(Vec3::Y, Quat::IDENTITY, "pelvis", &[
    ///     ("pelvis", Role::Reference, Quat::IDENTITY, Quat::IDENTITY),
    /// ])?;
    /// assert_eq!(Heading::for_calibration(&cal), Heading::AsIs);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn for_calibration(calibration: &Calibration) -> Self {
        if calibration.sensor_headings() == crate::calib::SensorHeadings::Own {
            Self::Joints
        } else {
            Self::AsIs
        }
    }
}

impl core::str::FromStr for Heading {
    type Err = crate::math::names::UnknownName;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let table = [
            ("as-is", Self::AsIs),
            ("joints", Self::Joints),
            ("asis", Self::AsIs),
        ];
        crate::math::names::parse(s, "heading", &Self::NAMES, &table)
    }
}

/// A calibration bound to its skeleton, with the joint angles asked for
/// and, optionally, the heading through the joints: every frame in, the
/// segments, the body and the angles out ([module docs](self)).
///
/// Built once (it allocates every buffer then); [`Pipeline::push`] and
/// [`Pipeline::push_with_acc`] allocate nothing. After a frame, the
/// accessors give what it became: [`Pipeline::pose`] (every segment in the
/// world and in the body, (3.11)–(3.13)), [`Pipeline::body`] (every segment
/// in the scene, relative to its parent, and where its joints are) and
/// [`Pipeline::angles_deg`] (the [`AngleSet`]'s columns).
///
/// # Example
///
/// See the [module docs](self).
#[derive(Debug, Clone)]
pub struct Pipeline {
    calibration: Calibration,
    rig: Rig,
    angles: Option<AngleSet>,
    corrector: Option<HeadingCorrector>,
    root_m: Vec3,
    corrected: Vec<Quat>,
    pose: Pose,
    body: SkeletonPose,
    angles_deg: Vec<f32>,
    frames: usize,
    t_s: Option<f64>,
    /// The buffers of [`push_batch`](Self::push_batch), made at its first call.
    batch: Option<batch::Batch>,
}

impl Pipeline {
    /// The pipeline of `calibration` bound to `rig` (see
    /// [`Skeleton::bind`]), with every joint angle of the rig's skeleton
    /// ([`AngleSet::new`] with the default [`AngleOptions`]), no heading
    /// correction and the root at the origin.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, sim::{Session, SessionConfig, SEGMENT_NAMES}};
    /// use mimu_calib::{pipeline::Pipeline, skeleton::Skeleton};
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
    /// let rig = Skeleton::paper_ten_link().bind(&calibration, &pairs)?;
    /// let mut pipeline = Pipeline::new(calibration, rig);
    /// pipeline.push(0.0, session.frame(0))?;
    /// assert_eq!(pipeline.angles_deg().len(), 29);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn new(calibration: Calibration, rig: Rig) -> Self {
        let angles = AngleSet::new(rig.skeleton(), AngleOptions::default());
        Self {
            corrected: Vec::with_capacity(calibration.sensors().len()),
            pose: calibration.new_pose(),
            body: rig.new_skeleton_pose(),
            angles_deg: Vec::with_capacity(angles.columns().len()),
            angles: Some(angles),
            corrector: None,
            root_m: Vec3::ZERO,
            frames: 0,
            t_s: None,
            batch: None,
            calibration,
            rig,
        }
    }

    /// The pipeline of `calibration` on the skeleton its segments need
    /// ([`rig_for`]: the ten links, the lower
    /// body or the full body, at the calibration's height), as
    /// [`Pipeline::new`].
    ///
    /// # Errors
    ///
    /// As [`rig_for`]: a
    /// [`SkeletonError`](crate::skeleton::SkeletonError) if no sensor is
    /// known to be on the pelvis or a segment is unknown.
    ///
    /// # Example
    ///
    /// See the [module docs](self).
    pub fn for_calibration(calibration: Calibration) -> Result<Self, PipelineError> {
        let (rig, _) = rig_for(&calibration)?;
        Ok(Self::new(calibration, rig))
    }

    /// The same pipeline with the angles of `options` (the shoulders'
    /// sequence, the pronation's zero).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, sim::{Session, SessionConfig}};
    /// use mimu_calib::pipeline::{AngleOptions, Pipeline};
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let pipeline = Pipeline::for_calibration(calibration)?.with_angles(AngleOptions::OPENSIM);
    /// assert!(pipeline.columns().iter().any(|c| c == "r_shoulder_zxy_flexion_deg"));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn with_angles(self, options: AngleOptions) -> Self {
        let set = AngleSet::new(self.rig.skeleton(), options);
        self.with_angle_set(set)
    }

    /// The same pipeline with the angles of `set`, or none (`None`: the
    /// body only, as a BVH writer needs).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, sim::{Session, SessionConfig}};
    /// use mimu_calib::pipeline::Pipeline;
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let mut pipeline = Pipeline::for_calibration(calibration)?.with_angle_set(None);
    /// pipeline.push(0.0, session.frame(0))?;
    /// assert!(pipeline.angles_deg().is_empty());
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn with_angle_set(mut self, set: impl Into<Option<AngleSet>>) -> Self {
        self.angles = set.into();
        let n = self.angles.as_ref().map_or(0, |s| s.columns().len());
        self.angles_deg = Vec::with_capacity(n);
        self
    }

    /// The same pipeline with every sensor's heading taken through the
    /// joints as the frames arrive ([`HeadingCorrector`], live: one pass,
    /// forward in time), by `options`.
    ///
    /// # Errors
    ///
    /// As [`HeadingCorrector::new`]: an option out of range, a rig that
    /// names a sensor the calibration lacks.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, sim::{HeadingDrift, Session, SessionConfig}};
    /// use mimu_calib::{heading::{CalibratedAt, HeadingOptions}, pipeline::Pipeline};
    ///
    /// let session = Session::generate(&SessionConfig { movement_s: 30.0, ..SessionConfig::default() });
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let options = HeadingOptions { calibrated_at: CalibratedAt::Start, ..HeadingOptions::default() };
    /// let mut pipeline = Pipeline::for_calibration(calibration)?.with_heading(options)?;
    /// let drift = HeadingDrift { seed: 3, max_rate_deg_s: 0.4, random_walk_deg_sqrt_s: 0.0, max_offset_deg: 0.0 };
    /// let drifted = session.drifted(&drift);
    /// let start = session.phases.tpose.end;
    /// for k in start..session.n_frames() {
    ///     let frame = &drifted.readings[k * 10..(k + 1) * 10];
    ///     pipeline.push_with_acc(k as f64 / 100.0, frame, &session.specific_force(k))?;
    /// }
    /// assert_eq!(pipeline.headings().map(<[_]>::len), Some(10));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn with_heading(mut self, options: HeadingOptions) -> Result<Self, PipelineError> {
        self.corrector = Some(HeadingCorrector::new(
            &self.calibration,
            &self.rig,
            options,
        )?);
        Ok(self)
    }

    /// The same pipeline with the skeleton's root at `root_m` (metres, in
    /// the scene frame: y up) rather than at the origin.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, Vec3, sim::{Session, SessionConfig}};
    /// use mimu_calib::pipeline::Pipeline;
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let mut pipeline = Pipeline::for_calibration(calibration)?.with_root_m(Vec3::new(0.0, 0.9, 0.0));
    /// pipeline.push(0.0, session.frame(0))?;
    /// assert!(pipeline.body().joint_m.iter().all(|p| p.y > 0.0)); // every joint above the floor
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn with_root_m(mut self, root_m: Vec3) -> Self {
        self.root_m = root_m;
        self
    }

    /// One frame without accelerations: `glob_from_sensor` of every
    /// sensor in the calibration's order, at `t_s` (seconds). With the
    /// heading through the joints, each sensor keeps its last estimate
    /// ([`HeadingCorrector::correct_held`]). No allocation.
    ///
    /// # Errors
    ///
    /// [`PipelineError::Apply`] for a frame of another size or a bad
    /// sample, named by its sensor's name and by the frame's number among
    /// those this pipeline took (0 first, see [`Pipeline::frames`]);
    /// [`PipelineError::Heading`] where the corrector refuses the frame
    /// (it checks the samples first). The pipeline's outputs are then
    /// those of the last frame it took.
    ///
    /// # Example
    ///
    /// See the [module docs](self).
    pub fn push(&mut self, t_s: f64, glob_from_sensor: &[Quat]) -> Result<(), PipelineError> {
        self.take(t_s, glob_from_sensor, None, None)
    }

    /// One frame with every sensor's specific force in its own frame
    /// (`acc_sensor`, m/s², the calibration's order): as
    /// [`Pipeline::push`], the heading through the joints learning from
    /// the accelerations ([`HeadingCorrector::correct`]); without the
    /// heading correction, the accelerations are not used.
    ///
    /// # Errors
    ///
    /// As [`Pipeline::push`]; [`PipelineError::Heading`] for
    /// accelerations of another count or not finite.
    ///
    /// # Example
    ///
    /// See [`Pipeline::with_heading`].
    pub fn push_with_acc(
        &mut self,
        t_s: f64,
        glob_from_sensor: &[Quat],
        acc_sensor: &[Vec3],
    ) -> Result<(), PipelineError> {
        self.take(t_s, glob_from_sensor, Some(acc_sensor), None)
    }

    /// As [`Pipeline::push_with_acc`], with every sensor's gyroscope rate
    /// too (`gyr_rad_s`, rad/s, its own frame, the calibration's order):
    /// the heading through the joints then takes the orientations'
    /// derivatives from the rates ([`HeadingCorrector::correct_with_rates`]);
    /// without the heading correction, the accelerations and rates are
    /// not used.
    ///
    /// # Errors
    ///
    /// As [`Pipeline::push_with_acc`]; [`PipelineError::Heading`] for
    /// rates of another count or not finite.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, Vec3, sim::{Session, SessionConfig}};
    /// use mimu_calib::{heading::HeadingOptions, pipeline::{Pipeline, PipelineError}};
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let mut p = Pipeline::for_calibration(calibration)?.with_heading(HeadingOptions::default())?;
    /// let rates = [Vec3::ZERO; 10];
    /// p.push_with_rates(0.0, session.frame(0), &session.specific_force(0), &rates)?;
    /// let e = p.push_with_rates(0.01, session.frame(1), &session.specific_force(1), &rates[..9]);
    /// assert!(matches!(e, Err(PipelineError::Heading(_))));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn push_with_rates(
        &mut self,
        t_s: f64,
        glob_from_sensor: &[Quat],
        acc_sensor: &[Vec3],
        gyr_rad_s: &[Vec3],
    ) -> Result<(), PipelineError> {
        self.take(t_s, glob_from_sensor, Some(acc_sensor), Some(gyr_rad_s))
    }

    /// Many frames at once: `t_s[f]` and the `n` quaternions of frame `f`
    /// at `glob_from_sensor[f * n..(f + 1) * n]`; every frame's angles into
    /// `angles_deg`, **column by column**: column `c` of frame `f` at
    /// `angles_deg[c * t_s.len() + f]` (the layout of a table of columns, and
    /// of numpy's `(columns, frames)`).
    ///
    /// The numbers are those of [`push`](Self::push) frame by frame, to
    /// float rounding (the joints' rotations are taken in the body frame,
    /// not the scene's: within 1e-3 degree). Afterwards the pipeline is as
    /// if each frame had been pushed: [`pose`](Self::pose), [`body`](Self::body)
    /// and [`angles_deg`](Self::angles_deg) are the last frame's. Blocks of
    /// frames go through [`Calibration::apply_batch`] and the angles in
    /// loops over frames that compile to SIMD; the skeleton's positions are
    /// solved for the last frame only. With the heading through the joints
    /// on ([`with_heading`](Self::with_heading)), whose corrector runs frame
    /// after frame, or no angle set, it pushes the frames one by one.
    /// Allocates only at its first call.
    ///
    /// # Errors
    ///
    /// [`ApplyError::WrongLength`](crate::ApplyError::WrongLength) (in
    /// [`PipelineError::Apply`]) if `glob_from_sensor` is not `t_s.len()`
    /// frames or `angles_deg` not `t_s.len()` rows of
    /// [`columns`](Self::columns); a bad sample as [`push`](Self::push)
    /// names it, after every frame before it was pushed.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, sim::{Session, SessionConfig}};
    /// use mimu_calib::pipeline::Pipeline;
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let mut batch = Pipeline::for_calibration(calibration.clone())?;
    /// let n = session.n_frames();
    /// let t_s: Vec<f64> = (0..n).map(|k| k as f64 / 100.0).collect();
    /// let frames: Vec<_> = session.frames(0..n).flatten().copied().collect();
    /// let mut angles = vec![0.0; n * batch.columns().len()];
    /// batch.push_batch(&t_s, &frames, &mut angles)?;
    /// // as frame by frame
    /// let mut one = Pipeline::for_calibration(calibration)?;
    /// let knee = one.angle_set().and_then(|s| s.column("r_knee_flexion_deg")).expect("a knee");
    /// for k in 0..n {
    ///     one.push(t_s[k], session.frame(k))?;
    ///     assert!((angles[knee * n + k] - one.angles_deg()[knee]).abs() < 1e-3);
    /// }
    /// assert_eq!(batch.frames(), n);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn push_batch(
        &mut self,
        t_s: &[f64],
        glob_from_sensor: &[Quat],
        angles_deg: &mut [f32],
    ) -> Result<(), PipelineError> {
        use crate::apply::error::ApplyError;
        let n = self.calibration.sensors().len();
        let n_frames = t_s.len();
        let n_columns = self.columns().len();
        for (expected, got) in [
            (n_frames * n, glob_from_sensor.len()),
            (n_frames * n_columns, angles_deg.len()),
        ] {
            if expected != got {
                return Err(ApplyError::WrongLength { expected, got }.into());
            }
        }
        let Some(last) = n_frames.checked_sub(1) else {
            return Ok(());
        };
        let frame = |f: usize| &glob_from_sensor[f * n..(f + 1) * n];
        if self.corrector.is_some() || self.angles.is_none() {
            for (f, &t) in t_s.iter().enumerate() {
                self.take(t, frame(f), None, None)?;
                self.copy_angles(angles_deg, n_frames, f);
            }
            return Ok(());
        }
        let mut batch = match self.batch.take() {
            Some(b) => b,
            None => batch::Batch::new(&self.rig, n),
        };
        let mut start = 0;
        while start < n_frames {
            let len = batch::BLOCK.min(n_frames - start);
            let block = &glob_from_sensor[start * n..(start + len) * n];
            if let Err(e) = batch.apply(&self.calibration, block) {
                // the frames before the bad one, pushed one by one, then it
                // (whose push names it)
                self.batch = Some(batch);
                self.frames += start;
                let bad = match e {
                    ApplyError::BadSample { frame, .. } => frame,
                    _ => 0,
                };
                for (f, &t) in t_s.iter().enumerate().skip(start).take(bad + 1) {
                    self.take(t, frame(f), None, None)?;
                    self.copy_angles(angles_deg, n_frames, f);
                }
                return Err(self.calibration.named(e).into());
            }
            if let Some(set) = &self.angles {
                batch.angles(batch::Block {
                    set,
                    len,
                    columns: angles_deg,
                    n_frames,
                    start,
                });
            }
            start += len;
        }
        self.batch = Some(batch);
        // the last frame through the whole path: the pose, the skeleton
        self.frames += last;
        self.take(t_s[last], frame(last), None, None)
    }

    /// This frame's angles into column-major `angles_deg` at frame `f`.
    fn copy_angles(&self, angles_deg: &mut [f32], n_frames: usize, f: usize) {
        for (c, v) in self.angles_deg.iter().enumerate() {
            angles_deg[c * n_frames + f] = *v;
        }
    }

    fn take(
        &mut self,
        t_s: f64,
        frame: &[Quat],
        acc: Option<&[Vec3]>,
        gyr: Option<&[Vec3]>,
    ) -> Result<(), PipelineError> {
        let input = match self.corrector.as_mut() {
            None => frame,
            Some(c) => {
                self.corrected.resize(frame.len(), Quat::IDENTITY);
                match (acc, gyr) {
                    (Some(acc), Some(gyr)) => {
                        c.correct_with_rates(t_s, frame, acc, gyr, &mut self.corrected)?;
                    }
                    (Some(acc), None) => c.correct(t_s, frame, acc, &mut self.corrected)?,
                    (None, _) => c.correct_held(t_s, frame, &mut self.corrected)?,
                }
                &self.corrected
            }
        };
        let calibration = &self.calibration;
        calibration
            .apply(input, &mut self.pose)
            .map_err(|e| calibration.named(e).in_frame(self.frames))?;
        self.rig.solve(&self.pose, self.root_m, &mut self.body)?;
        if let Some(set) = &self.angles {
            set.values(&self.body, &mut self.angles_deg)?;
        }
        self.frames += 1;
        self.t_s = Some(t_s);
        Ok(())
    }

    /// The calibration.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, sim::{Session, SessionConfig}};
    /// use mimu_calib::pipeline::Pipeline;
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let pipeline = Pipeline::for_calibration(calibration.clone())?;
    /// assert_eq!(pipeline.calibration(), &calibration);
    /// assert_eq!(pipeline.skeleton().segments().len(), 10);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn calibration(&self) -> &Calibration {
        &self.calibration
    }

    /// The rig: the calibration bound to its skeleton.
    ///
    /// # Example
    ///
    /// See [`Pipeline::calibration`].
    #[must_use]
    pub fn rig(&self) -> &Rig {
        &self.rig
    }

    /// The skeleton.
    ///
    /// # Example
    ///
    /// See [`Pipeline::calibration`].
    #[must_use]
    pub fn skeleton(&self) -> &Skeleton {
        self.rig.skeleton()
    }

    /// The angles it gives, if any.
    ///
    /// # Example
    ///
    /// See the [module docs](self).
    #[must_use]
    pub fn angle_set(&self) -> Option<&AngleSet> {
        self.angles.as_ref()
    }

    /// The angles' columns (none without an angle set).
    ///
    /// # Example
    ///
    /// See [`Pipeline::with_angles`].
    #[must_use]
    pub fn columns(&self) -> &[alloc::string::String] {
        self.angles.as_ref().map_or(&[], |s| s.columns())
    }

    /// The last frame's segments: in the world and in the body,
    /// (3.11)–(3.13).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, sim::{Session, SessionConfig}};
    /// use mimu_calib::pipeline::Pipeline;
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let mut pipeline = Pipeline::for_calibration(calibration.clone())?;
    /// pipeline.push(0.0, session.frame(5))?;
    /// let mut pose = calibration.new_pose();
    /// calibration.apply(session.frame(5), &mut pose)?;
    /// assert_eq!(pipeline.pose().glob_from_seg_all(), pose.glob_from_seg_all());
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn pose(&self) -> &Pose {
        &self.pose
    }

    /// The last frame's body: every segment in the scene and relative to
    /// its parent, and where its joints are.
    ///
    /// # Example
    ///
    /// See [`Pipeline::with_root_m`].
    #[must_use]
    pub fn body(&self) -> &SkeletonPose {
        &self.body
    }

    /// The last frame's angles, degrees (flags 0 or 1), in
    /// [`Pipeline::columns`]' order; empty before the first frame.
    ///
    /// # Example
    ///
    /// See the [module docs](self).
    #[must_use]
    pub fn angles_deg(&self) -> &[f32] {
        &self.angles_deg
    }

    /// The last frame's angle in column `name`, if the set has it and a
    /// frame was taken.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, sim::{Session, SessionConfig}};
    /// use mimu_calib::pipeline::Pipeline;
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let mut pipeline = Pipeline::for_calibration(calibration)?;
    /// assert_eq!(pipeline.angle_deg("r_knee_flexion_deg"), None);
    /// pipeline.push(0.0, session.frame(0))?; // the N-pose: straight knees
    /// assert!(pipeline.angle_deg("r_knee_flexion_deg").is_some_and(|a| a.abs() < 2.0));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn angle_deg(&self, name: &str) -> Option<f32> {
        let i = self.angles.as_ref()?.column(name)?;
        self.angles_deg.get(i).copied()
    }

    /// The heading through the joints' estimate of every sensor, if the
    /// pipeline has it ([`Pipeline::with_heading`]).
    ///
    /// # Example
    ///
    /// See [`Pipeline::with_heading`].
    #[must_use]
    pub fn headings(&self) -> Option<&[SensorHeading]> {
        self.corrector.as_ref().map(HeadingCorrector::headings)
    }

    /// How many frames it has taken.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, sim::{Session, SessionConfig}};
    /// use mimu_calib::pipeline::Pipeline;
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let mut pipeline = Pipeline::for_calibration(calibration)?;
    /// pipeline.push(0.0, session.frame(0))?;
    /// pipeline.push(0.01, session.frame(1))?;
    /// assert_eq!((pipeline.frames(), pipeline.t_s()), (2, Some(0.01)));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// The last frame's time, seconds.
    ///
    /// # Example
    ///
    /// See [`Pipeline::frames`].
    #[must_use]
    pub fn t_s(&self) -> Option<f64> {
        self.t_s
    }
}
