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
    /// Where notes go (`<path>.notes.txt`), made at the first.
    notes_path: std::path::PathBuf,
    notes: Option<std::fs::File>,
    sensors: Vec<String>,
    last_t: Option<f64>,
    /// Each sensor's last sample's time ([`Recorder::sample`]).
    last_sample_t: Vec<Option<f64>>,
    /// Whether the samples have the accelerometer columns.
    with_acc: bool,
    flushed_t: Option<f64>,
}

impl Recorder {
    /// The longest stretch of recording time between two flushes, seconds.
    pub const FLUSH_S: f64 = 0.5;

    /// Where the notes of a recording at `path` go (a line each:
    /// [`Recorder::note`]), read back into [`Recording::notes`] by
    /// [`formats::open`](crate::formats::open::open).
    #[must_use]
    pub fn notes_path(path: &std::path::Path) -> std::path::PathBuf {
        let mut p = std::ffi::OsString::from(path.as_os_str());
        p.push(".notes.txt");
        p.into()
    }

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
        Self::create_as(path.as_ref(), sensors, false)
    }

    /// As [`Recorder::create`], with the accelerometer columns
    /// `ax,ay,az` (specific force in each sensor's frame, m/s²), written
    /// by [`Recorder::sample`] where a sample has one.
    ///
    /// # Errors
    ///
    /// As [`Recorder::create`].
    ///
    /// # Example
    ///
    /// See [`Recorder::sample`].
    pub fn create_with_acc(
        path: impl AsRef<std::path::Path>,
        sensors: &[impl AsRef<str>],
    ) -> Result<Self, FileError> {
        Self::create_as(path.as_ref(), sensors, true)
    }

    fn create_as(
        path: &std::path::Path,
        sensors: &[impl AsRef<str>],
        with_acc: bool,
    ) -> Result<Self, FileError> {
        let sensors: Vec<String> = sensors.iter().map(|s| s.as_ref().to_string()).collect();
        Recording {
            sensors: sensors.clone(),
            ..Recording::default()
        }
        .check()?;
        let open = |p: &std::path::Path| std::fs::File::create(p).map_err(FileError::from);
        // with the accelerometer columns, a sample without one has six
        // fields (the reader takes both)
        let mut samples = csv::WriterBuilder::new()
            .flexible(with_acc)
            .from_writer(open(path)?);
        let mut phases = csv::Writer::from_writer(open(&Self::phases_path(path))?);
        if with_acc {
            samples.write_record(SAMPLES_ACC_HEADER).map_err(csv_io)?;
        } else {
            samples.write_record(SAMPLES_HEADER).map_err(csv_io)?;
        }
        phases.write_record(PHASES_HEADER).map_err(csv_io)?;
        // notes from an earlier recording at this path are not this one's
        let notes_path = Self::notes_path(path);
        if notes_path.is_file() {
            std::fs::remove_file(&notes_path).map_err(FileError::from)?;
        }
        let mut r = Self {
            samples,
            phases,
            notes_path,
            notes: None,
            with_acc,
            last_sample_t: std::vec![None; sensors.len()],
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

    /// Writes one sample of sensor `sensor` (in [`Recorder::sensors`]'s
    /// order) at `t_s`, as it arrived, with its specific force where the
    /// recorder has the columns ([`Recorder::create_with_acc`]) and the
    /// sample one: each sample once, on the sensor's own clock. Times are
    /// in order over all sensors (equal ones allowed), and increase per
    /// sensor. Such a file reads back with each sensor resampled
    /// ([`formats::open`](crate::formats::open::open)).
    ///
    /// # Errors
    ///
    /// [`FileError::WrongLength`] for a sensor past the recorder's;
    /// [`FileError::BadCsvLine`] for a time before the last sample's (or
    /// not after this sensor's last), or a sample or acceleration that is
    /// not finite (nothing is written then); [`FileError::Io`].
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Quat, Vec3, formats::open::{open, OpenOptions}, formats::recording::Recorder};
    ///
    /// let path = std::env::temp_dir().join(format!("mimu-doc-sample-{}.csv", std::process::id()));
    /// let mut rec = Recorder::create_with_acc(&path, &["pelvis", "thorax"])?;
    /// for k in 0..100 {
    ///     let t = f64::from(k) * 0.01;
    ///     rec.sample(t, 0, Quat::IDENTITY, Some(Vec3::Z * 9.81))?;
    ///     rec.sample(t + 0.004, 1, Quat::IDENTITY, Some(Vec3::Z * 9.81))?; // its own clock
    /// }
    /// rec.note("pelvis: 6-axis")?;
    /// rec.finish()?;
    /// let back = open(&path, &OpenOptions::default())?;
    /// assert_eq!(back.sensors, ["pelvis", "thorax"]);
    /// assert_eq!(back.acc.len(), back.frames.len());
    /// assert!(back.notes.iter().any(|n| n == "pelvis: 6-axis"), "{:?}", back.notes);
    /// # let _ = std::fs::remove_file(&path); let _ = std::fs::remove_file(Recorder::phases_path(&path));
    /// # let _ = std::fs::remove_file(Recorder::notes_path(&path));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn sample(
        &mut self,
        t_s: f64,
        sensor: usize,
        glob_from_sensor: Quat,
        acc_sensor: Option<Vec3>,
    ) -> Result<(), FileError> {
        let n = self.sensors.len();
        let Some(last) = self.last_sample_t.get(sensor).copied() else {
            return Err(FileError::WrongLength {
                expected: n,
                got: sensor + 1,
            });
        };
        let name = &self.sensors[sensor];
        if !t_s.is_finite()
            || self.last_t.is_some_and(|l| t_s < l)
            || last.is_some_and(|l| !(t_s > l))
        {
            return Err(bad(
                0,
                format_args!(
                    "{name:?}'s sample at {t_s} is not finite, before the last sample or not \
                     after its own last"
                ),
            ));
        }
        if let Some((_, reason)) = frame_fault(
            &self.sensors,
            t_s,
            None,
            [(sensor, glob_from_sensor)].into_iter(),
        ) {
            return Err(bad(0, reason));
        }
        if acc_sensor.is_some_and(|a| !a.is_finite()) {
            return Err(bad(
                0,
                format_args!("{name:?}'s acceleration at {t_s} is not finite"),
            ));
        }
        let acc = acc_sensor.filter(|_| self.samples_have_acc());
        write_sample(&mut self.samples, t_s, name, glob_from_sensor, acc)?;
        self.last_sample_t[sensor] = Some(t_s);
        self.last_t = Some(t_s);
        if self.flushed_t.is_none_or(|f| t_s - f >= Self::FLUSH_S) {
            self.samples.flush().map_err(FileError::from)?;
            self.flushed_t = Some(t_s);
        }
        Ok(())
    }

    fn samples_have_acc(&self) -> bool {
        self.with_acc
    }

    /// Writes a note (a line of `<path>.notes.txt`): what a person should
    /// know of the recording, such as each sensor's 6- or 9-axis mode.
    /// Flushed and synced at once.
    ///
    /// # Errors
    ///
    /// [`FileError::Io`].
    ///
    /// # Example
    ///
    /// See [`Recorder::sample`].
    pub fn note(&mut self, text: &str) -> Result<(), FileError> {
        use std::io::Write as _;
        if self.notes.is_none() {
            self.notes = Some(std::fs::File::create(&self.notes_path).map_err(FileError::from)?);
        }
        if let Some(f) = self.notes.as_mut() {
            // one line per note: line breaks in it become spaces
            let line = text.replace(['\n', '\r'], " ");
            writeln!(f, "{line}").map_err(FileError::from)?;
            f.sync_data().map_err(FileError::from)?;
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
