//! A recording streamed to disk while it is made ([`Recorder`]).

use std::string::{String, ToString};
use std::vec::Vec;

use glam::Quat;

use crate::formats::FileError;

use super::*;

/// A recording streamed to disk while it is made: samples to one CSV file
/// and phases to another beside it (`<path>.phases.csv`), so that a crash,
/// `kill -9` or Ctrl-C loses at most the last half second.
///
/// - Every frame's present samples are written as they come; the files are
///   flushed to the operating system at least every [`Recorder::FLUSH_S`]
///   of recording time, and at every phase mark.
/// - At every phase mark and at [`Recorder::finish`] both files are also
///   synced to the disk (`fsync`).
/// - Dropped without `finish` (a panic, an early return), it still
///   flushes.
///
/// The files read back with [`Recording::read_samples`] and
/// [`Recording::read_phases`]; a line torn by a crash is dropped there
/// with [`Recording::torn_line`] saying so.
pub struct Recorder {
    samples: csv::Writer<std::fs::File>,
    phases: csv::Writer<std::fs::File>,
    sensors: Vec<String>,
    last_t: Option<f64>,
    flushed_t: Option<f64>,
}

impl Recorder {
    /// The longest stretch of recording time between two flushes, seconds.
    pub const FLUSH_S: f64 = 0.5;

    /// Where the phases of a recording at `path` go.
    #[must_use]
    pub fn phases_path(path: &std::path::Path) -> std::path::PathBuf {
        let mut p = std::ffi::OsString::from(path.as_os_str());
        p.push(".phases.csv");
        p.into()
    }

    /// Creates (or truncates) the files for `sensors`, writes and syncs
    /// their headers.
    ///
    /// # Errors
    ///
    /// [`FileError::BadCsvLine`] (line 1) for empty or repeated names;
    /// [`FileError::Io`] if a file cannot be made.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Phase, Quat, formats::recording::{PhaseMark, Recorder, Recording}};
    ///
    /// let path = std::env::temp_dir().join(format!("mimu-doc-{}.csv", std::process::id()));
    /// let mut rec = Recorder::create(&path, &["pelvis", "thorax"])?;
    /// rec.frame(0.00, &[Quat::IDENTITY; 2], &[true, true])?;
    /// rec.frame(0.01, &[Quat::IDENTITY; 2], &[true, true])?;
    /// rec.mark(PhaseMark { phase: Some(Phase::NPose), start_s: 0.0, end_s: 0.02 })?;
    /// rec.finish()?;
    /// let mut back = Recording::read_samples(std::fs::File::open(&path)?)?;
    /// assert_eq!((back.sensors.len(), back.frames.len(), back.torn_line), (2, 2, None));
    /// # let _ = std::fs::remove_file(&path); let _ = std::fs::remove_file(Recorder::phases_path(&path));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn create(
        path: impl AsRef<std::path::Path>,
        sensors: &[impl AsRef<str>],
    ) -> Result<Self, FileError> {
        let path = path.as_ref();
        let sensors: Vec<String> = sensors.iter().map(|s| s.as_ref().to_string()).collect();
        Recording {
            sensors: sensors.clone(),
            ..Recording::default()
        }
        .check()?;
        let open = |p: &std::path::Path| std::fs::File::create(p).map_err(FileError::from);
        let mut samples = csv::Writer::from_writer(open(path)?);
        let mut phases = csv::Writer::from_writer(open(&Self::phases_path(path))?);
        samples.write_record(SAMPLES_HEADER).map_err(csv_io)?;
        phases.write_record(PHASES_HEADER).map_err(csv_io)?;
        let mut r = Self {
            samples,
            phases,
            sensors,
            last_t: None,
            flushed_t: None,
        };
        r.sync()?;
        Ok(r)
    }

    /// The sensors, in frame order.
    #[must_use]
    pub fn sensors(&self) -> &[String] {
        &self.sensors
    }

    /// Writes one frame at time `t_s`: the samples whose `present` is set.
    ///
    /// # Errors
    ///
    /// [`FileError::WrongLength`] for slices not one per sensor;
    /// [`FileError::BadCsvLine`] for a time not after the last frame's or a
    /// sample that is not finite (nothing is written then);
    /// [`FileError::Io`] if writing fails.
    ///
    /// # Example
    ///
    /// See [`Recorder::create`].
    pub fn frame(
        &mut self,
        t_s: f64,
        glob_from_sensor: &[Quat],
        present: &[bool],
    ) -> Result<(), FileError> {
        for len in [glob_from_sensor.len(), present.len()] {
            if len != self.sensors.len() {
                return Err(FileError::WrongLength {
                    expected: self.sensors.len(),
                    got: len,
                });
            }
        }
        let written = (0..self.sensors.len())
            .filter(|&i| present[i])
            .map(|i| (i, glob_from_sensor[i]));
        if let Some((_, reason)) = frame_fault(&self.sensors, t_s, self.last_t, written) {
            return Err(bad(0, reason));
        }
        for i in 0..self.sensors.len() {
            if present[i] {
                write_sample(
                    &mut self.samples,
                    t_s,
                    &self.sensors[i],
                    glob_from_sensor[i],
                    None,
                )?;
            }
        }
        self.last_t = Some(t_s);
        if self.flushed_t.is_none_or(|f| t_s - f >= Self::FLUSH_S) {
            self.samples.flush().map_err(FileError::from)?;
            self.flushed_t = Some(t_s);
        }
        Ok(())
    }

    /// Writes a phase mark; flushes and syncs both files.
    ///
    /// # Errors
    ///
    /// [`FileError::Io`] if writing or syncing fails.
    ///
    /// # Example
    ///
    /// See [`Recorder::create`].
    pub fn mark(&mut self, mark: PhaseMark) -> Result<(), FileError> {
        write_phase(&mut self.phases, &mark)?;
        self.sync()
    }

    fn sync(&mut self) -> Result<(), FileError> {
        self.samples.flush().map_err(FileError::from)?;
        self.phases.flush().map_err(FileError::from)?;
        self.samples
            .get_ref()
            .sync_data()
            .map_err(FileError::from)?;
        self.phases.get_ref().sync_data().map_err(FileError::from)?;
        self.flushed_t = self.last_t.or(self.flushed_t);
        Ok(())
    }

    /// Flushes and syncs both files, and closes them.
    ///
    /// # Errors
    ///
    /// [`FileError::Io`] if flushing or syncing fails.
    ///
    /// # Example
    ///
    /// See [`Recorder::create`].
    pub fn finish(mut self) -> Result<(), FileError> {
        self.sync()
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        // best effort: `finish` reports errors, a drop cannot
        let _ = self.samples.flush();
        let _ = self.phases.flush();
    }
}
