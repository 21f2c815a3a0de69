//! Joint angles over frames: a table filled through the frame pipeline.

use alloc::vec::Vec;

use crate::body::skeleton::Rig;
use crate::calib::Calibration;
use crate::error::Error;
use crate::formats::angles::{AngleRow, AngleSet, AngleTable};
use crate::pipeline::Pipeline;

impl AngleTable {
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
        let mut pipeline = Pipeline::new(calibration.clone(), rig.clone()).with_angle_set(None);
        for (t, frame) in frames {
            pipeline.push(*t, frame)?;
            table.push(*t, &R::from_pose(pipeline.skeleton(), pipeline.body())?)?;
        }
        Ok(table)
    }

    /// The angles `R` of every frame of `recording`, its sensors matched
    /// to `calibration`'s by name ([`Recording::matched_to`](crate::formats::recording::Recording::matched_to)):
    /// a recording's joint angles in one call (feature `csv`).
    ///
    /// # Errors
    ///
    /// [`FileError::SensorsMismatch`](crate::formats::FileError::SensorsMismatch) (both lists) unless the recording has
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

    /// Adds the angles of one frame (`glob_from_sensor` of every sensor,
    /// at `t_s`) through `pipeline`, whose angle set must have the table's
    /// columns: a table filled frame by frame, as a live program or a
    /// reader that streams gives them.
    ///
    /// # Errors
    ///
    /// As [`Pipeline::push`]; as [`AngleTable::push_row`] (a pipeline
    /// with other columns is [`FileError::WrongLength`](crate::formats::FileError::WrongLength)).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, sim::{Session, SessionConfig}};
    /// use mimu_calib::{formats::angles::AngleTable, pipeline::Pipeline};
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let mut pipeline = Pipeline::for_calibration(calibration)?;
    /// let mut table = AngleTable { columns: pipeline.columns().to_vec(), rows: vec![] };
    /// for k in 0..50 {
    ///     table.push_frame(&mut pipeline, k as f64 / 100.0, session.frame(k))?;
    /// }
    /// assert_eq!(table.rows.len(), 50);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn push_frame(
        &mut self,
        pipeline: &mut Pipeline,
        t_s: f64,
        glob_from_sensor: &[glam::Quat],
    ) -> Result<(), Error> {
        pipeline.push(t_s, glob_from_sensor)?;
        self.push_row(t_s, pipeline.angles_deg().to_vec())?;
        Ok(())
    }

    /// Many frames at once through `pipeline`'s
    /// [`push_batch`](Pipeline::push_batch): the table and its errors are
    /// those of [`push_frame`](AngleTable::push_frame) for each frame in
    /// turn (to the batch's float rounding), several times faster.
    ///
    /// # Errors
    ///
    /// As [`push_frame`](AngleTable::push_frame), for the first frame that
    /// has one.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, sim::{Session, SessionConfig}};
    /// use mimu_calib::{formats::angles::AngleTable, pipeline::Pipeline};
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let mut pipeline = Pipeline::for_calibration(calibration)?;
    /// let mut table = AngleTable { columns: pipeline.columns().to_vec(), rows: vec![] };
    /// let frames: Vec<(f64, Vec<_>)> = (0..500).map(|k| (k as f64 / 100.0, session.frame(k).to_vec())).collect();
    /// table.push_frames(&mut pipeline, &frames)?;
    /// assert_eq!(table.rows.len(), 500);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn push_frames(
        &mut self,
        pipeline: &mut Pipeline,
        frames: &[(f64, Vec<glam::Quat>)],
    ) -> Result<(), Error> {
        let n = pipeline.calibration().sensors().len();
        let width = pipeline.columns().len();
        if width != self.columns.len() {
            // push_row's refusal, as push_frame gives it
            if let Some((t_s, frame)) = frames.first() {
                return self.push_frame(pipeline, *t_s, frame);
            }
            return Ok(());
        }
        // Up to the first frame whose time or size push_frame refuses in
        // any case, in one batch; that frame then by itself, for its error.
        let mut last = self.rows.last().map(|(t, _)| *t);
        let good = frames
            .iter()
            .position(|(t_s, frame)| {
                let refused =
                    frame.len() != n || !t_s.is_finite() || last.is_some_and(|l| !(*t_s > l));
                last = Some(*t_s);
                refused
            })
            .unwrap_or(frames.len());
        let t_s: Vec<f64> = frames[..good].iter().map(|(t, _)| *t).collect();
        let flat: Vec<glam::Quat> = frames[..good]
            .iter()
            .flat_map(|(_, frame)| frame.iter().copied())
            .collect();
        let mut columns = alloc::vec![0.0f32; good * width];
        pipeline.push_batch(&t_s, &flat, &mut columns)?;
        self.rows.reserve(good);
        for (f, t) in t_s.iter().enumerate() {
            let row = (0..width).map(|c| columns[c * good + f]).collect();
            self.push_row(*t, row)?;
        }
        if let Some((t_s, frame)) = frames.get(good) {
            self.push_frame(pipeline, *t_s, frame)?;
            return self.push_frames(pipeline, &frames[good + 1..]);
        }
        Ok(())
    }

    /// The angles of `set` for every frame (time in seconds, every
    /// sensor's `glob_from_sensor` in the calibration's order) through
    /// `calibration` and `rig`: as [`AngleTable::of_frames`], with the
    /// joints and options of an [`AngleSet`] (made for `rig`'s skeleton).
    ///
    /// # Errors
    ///
    /// As [`AngleTable::of_frames`]; [`SkeletonError::WrongLength`](crate::skeleton::SkeletonError::WrongLength) if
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
        let mut pipeline =
            Pipeline::new(calibration.clone(), rig.clone()).with_angle_set(set.clone());
        let mut table = AngleTable {
            columns: set.columns().to_vec(),
            rows: Vec::with_capacity(frames.len()),
        };
        table.push_frames(&mut pipeline, frames)?;
        Ok(table)
    }
}
