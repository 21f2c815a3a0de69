//! A BVH animation of frames: each frame through the frame pipeline, then
//! written.

use core::fmt::Write;

use alloc::vec::Vec;

use glam::Quat;

use crate::formats::bvh::BvhWriter;

impl BvhWriter {
    /// A whole animation: the hierarchy, the motion header and one line per
    /// frame (time in seconds, every sensor's `glob_from_sensor` in the
    /// calibration's order) through `calibration` and the writer's `rig`,
    /// the root at `root_m` (metres, y up).
    ///
    /// # Errors
    ///
    /// [`FileError::Io`](crate::formats::FileError::Io) if `out` fails; whatever
    /// [`Calibration::apply`](crate::Calibration::apply) or
    /// [`Rig::solve`](crate::skeleton::Rig::solve) refuse.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, Vec3, sim::{Session, SessionConfig, SEGMENT_NAMES}};
    /// use mimu_calib::formats::bvh::{BvhWriter, Front};
    /// use mimu_calib::skeleton::Skeleton;
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
    /// let rig = Skeleton::paper_ten_link().bind(&calibration, &pairs)?;
    /// let frames: Vec<(f64, Vec<_>)> = (0..50).map(|k| (f64::from(k) * 0.01, session.frame(k as usize).to_vec())).collect();
    /// let mut text = String::new();
    /// BvhWriter::new(rig.skeleton(), Front::PlusZ).write_animation(&mut text, &calibration, &rig, &frames, Vec3::new(0.0, 0.9, 0.0))?;
    /// assert!(text.contains("Frames: 50"));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn write_animation(
        &mut self,
        out: &mut impl Write,
        calibration: &crate::calib::Calibration,
        rig: &crate::body::skeleton::Rig,
        frames: &[(f64, Vec<Quat>)],
        root_m: glam::Vec3,
    ) -> Result<(), crate::error::Error> {
        let io = crate::formats::FileError::from;
        // the frame time from the frames' own spacing
        #[allow(clippy::cast_possible_truncation)]
        let frame_time_s = match (frames.first(), frames.last()) {
            (Some(a), Some(b)) if frames.len() > 1 => {
                ((b.0 - a.0) / (frames.len() - 1) as f64) as f32
            }
            _ => 0.01,
        };
        self.write_hierarchy(out).map_err(io)?;
        self.write_motion_header(out, frames.len(), frame_time_s)
            .map_err(io)?;
        let mut pipeline = crate::pipeline::Pipeline::new(calibration.clone(), rig.clone())
            .with_angle_set(None)
            .with_root_m(root_m);
        for (t_s, frame) in frames {
            pipeline.push(*t_s, frame)?;
            self.write_frame(out, pipeline.body()).map_err(io)?;
        }
        Ok(())
    }

    /// As [`BvhWriter::write_animation`], for a recording: its sensors are
    /// matched to `calibration`'s by name
    /// ([`Recording::matched_to`](crate::formats::recording::Recording::matched_to)),
    /// feature `csv`.
    ///
    /// # Errors
    ///
    /// [`FileError::SensorsMismatch`](crate::formats::FileError::SensorsMismatch) (both
    /// lists) unless the recording has exactly the calibration's sensors;
    /// then as [`BvhWriter::write_animation`].
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Method, Vec3, sim::{Session, SessionConfig, SEGMENT_NAMES}};
    /// use mimu_calib::formats::{bvh::{BvhWriter, Front}, recording::Recording};
    /// use mimu_calib::skeleton::Skeleton;
    ///
    /// let session = Session::generate(&SessionConfig::default());
    /// let calibration = session.calibrator(CalibrationOptions::default())?.finish(Method::Robust)?;
    /// let pairs: Vec<(&str, &str)> = SEGMENT_NAMES.iter().map(|n| (*n, *n)).collect();
    /// let rig = Skeleton::paper_ten_link().bind(&calibration, &pairs)?;
    /// let sensors = SEGMENT_NAMES.iter().map(|n| n.to_string()).collect();
    /// let frames = (0..50).map(|k| (f64::from(k) * 0.01, session.frame(k as usize).to_vec())).collect();
    /// let recording = Recording { sensors, frames, ..Recording::default() };
    /// let mut text = String::new();
    /// BvhWriter::new(rig.skeleton(), Front::PlusZ).write_recording(&mut text, &calibration, &rig, &recording, Vec3::new(0.0, 0.9, 0.0))?;
    /// assert!(text.contains("Frames: 50"));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[cfg(feature = "csv")]
    #[cfg_attr(docsrs, doc(cfg(feature = "csv")))]
    pub fn write_recording(
        &mut self,
        out: &mut impl Write,
        calibration: &crate::calib::Calibration,
        rig: &crate::body::skeleton::Rig,
        recording: &crate::formats::recording::Recording,
        root_m: glam::Vec3,
    ) -> Result<(), crate::error::Error> {
        let matched = recording.matched_to(calibration)?;
        self.write_animation(out, calibration, rig, &matched.frames, root_m)
    }
}
