//! The application's recordings: where their samples, notes and phases
//! go ([`RecordSink`]), and the recording being made.

use alloc::boxed::Box;
use alloc::format;
use alloc::string::String;
use alloc::vec;
use alloc::vec::Vec;

use glam::{Quat, Vec3};

use crate::formats::FileError;
use crate::formats::recording::PhaseMark;

/// Where a recording's frames and phases go: a file for `mimu live`
/// ([`Recorder`](crate::formats::recording::Recorder), feature `csv`),
/// anything else for another shell or a test.
pub trait RecordSink {
    /// One frame at `t_s`: the samples whose `present` is set.
    ///
    /// # Errors
    ///
    /// Whatever the sink refuses (a time out of order, a failed write).
    fn frame(
        &mut self,
        t_s: f64,
        glob_from_sensor: &[Quat],
        present: &[bool],
    ) -> Result<(), FileError>;
    /// One sample as it arrived, at `t_s` (a protocol that stamps values
    /// by their arrival, SlimeVR's: [`Frame::arrivals`](crate::live::receiver::Frame::arrivals)), with its
    /// specific force where it came with one; sensor `sensor` of
    /// `n_sensors`: each sample once. The default writes it as a
    /// [`RecordSink::frame`] of that sensor alone, its acceleration
    /// dropped; [`Recorder`](crate::formats::recording::Recorder) writes
    /// the acceleration too.
    ///
    /// # Errors
    ///
    /// Whatever the sink refuses (a time out of order, a failed write).
    fn sample(
        &mut self,
        t_s: f64,
        sensor: usize,
        n_sensors: usize,
        glob_from_sensor: Quat,
        acc_sensor: Option<Vec3>,
    ) -> Result<(), FileError> {
        let _ = acc_sensor;
        let mut q = vec![Quat::IDENTITY; n_sensors];
        let mut present = vec![false; n_sensors];
        if let (Some(slot), Some(p)) = (q.get_mut(sensor), present.get_mut(sensor)) {
            *slot = glob_from_sensor;
            *p = true;
        }
        self.frame(t_s, &q, &present)
    }
    /// A note about the recording a person should know (each sensor's 6-
    /// or 9-axis mode); the default keeps none (notes are not samples).
    ///
    /// # Errors
    ///
    /// Whatever the sink refuses.
    fn note(&mut self, text: &str) -> Result<(), FileError> {
        let _ = text;
        Ok(())
    }
    /// A phase (or, `phase` `None`, the whole recording) over
    /// `[start_s, end_s)`.
    ///
    /// # Errors
    ///
    /// Whatever the sink refuses.
    fn mark(&mut self, mark: PhaseMark) -> Result<(), FileError>;
    /// The end: everything written.
    ///
    /// # Errors
    ///
    /// Whatever the sink refuses.
    fn finish(self: Box<Self>) -> Result<(), FileError>;
}

#[cfg(feature = "csv")]
impl RecordSink for crate::formats::recording::Recorder {
    fn frame(
        &mut self,
        t_s: f64,
        glob_from_sensor: &[Quat],
        present: &[bool],
    ) -> Result<(), FileError> {
        Self::frame(self, t_s, glob_from_sensor, present)
    }

    fn sample(
        &mut self,
        t_s: f64,
        sensor: usize,
        _: usize,
        glob_from_sensor: Quat,
        acc_sensor: Option<Vec3>,
    ) -> Result<(), FileError> {
        Self::sample(self, t_s, sensor, glob_from_sensor, acc_sensor)
    }

    fn note(&mut self, text: &str) -> Result<(), FileError> {
        Self::note(self, text)
    }

    fn mark(&mut self, mark: PhaseMark) -> Result<(), FileError> {
        Self::mark(self, mark)
    }

    fn finish(self: Box<Self>) -> Result<(), FileError> {
        Self::finish(*self)
    }
}

/// Opens a recording: given the path asked for (`None`: the shell's
/// default), the path it is at and its sink.
pub type OpenRecording =
    Box<dyn FnMut(Option<&str>, &[String]) -> Result<(String, Box<dyn RecordSink>), FileError>>;

/// A recording being made.
pub(super) struct Recording {
    pub(super) sink: Box<dyn RecordSink>,
    pub(super) path: String,
    pub(super) start_s: f64,
    /// Each sensor's 6-/9-axis mode as noted in it.
    pub(super) noted: Vec<Option<bool>>,
}

impl Recording {
    /// Opens one through `open` (the path asked for, the sensors' names)
    /// at `now_s`.
    pub(super) fn open(
        open: &mut OpenRecording,
        asked: Option<&str>,
        names: &[String],
        now_s: f64,
    ) -> Result<Self, FileError> {
        let (path, sink) = open(asked, names)?;
        Ok(Self {
            sink,
            path,
            start_s: now_s,
            noted: vec![None; names.len()],
        })
    }

    /// Notes each sensor's 6- or 9-axis mode (`shared`, as its tracker
    /// said), once known, and again if it changes.
    pub(super) fn note_modes(
        &mut self,
        names: &[String],
        shared: &[Option<bool>],
    ) -> Result<(), FileError> {
        for (i, shared) in shared.iter().enumerate() {
            if shared.is_some() && self.noted.get(i) != Some(shared) {
                let mode = if *shared == Some(true) {
                    "9-axis (a magnetometer: the heading shared)"
                } else {
                    "6-axis (no magnetometer: a heading of its own)"
                };
                if let Some(slot) = self.noted.get_mut(i) {
                    *slot = *shared;
                }
                let name = names.get(i).map_or("?", String::as_str);
                self.sink.note(&format!("{name}: {mode}"))?;
            }
        }
        Ok(())
    }

    /// One frame of the receiver's, at `t_s`: its present values; or,
    /// from a protocol that stamps values by their arrival (SlimeVR's,
    /// whose frames hold values interpolated at their times), each sample
    /// once, at its arrival.
    pub(super) fn frame(
        &mut self,
        t_s: f64,
        frame: &crate::live::receiver::Frame,
    ) -> Result<(), FileError> {
        if !frame.by_arrival {
            return self
                .sink
                .frame(t_s, &frame.glob_from_sensor, &frame.present);
        }
        let n = frame.glob_from_sensor.len();
        for a in &frame.arrivals {
            self.sink
                .sample(a.t_us * 1e-6, a.sensor, n, a.glob_from_sensor, a.acc_sensor)?;
        }
        Ok(())
    }

    /// Closes it at `now_s`: its whole span marked, everything written;
    /// its path and how long it was.
    pub(super) fn close(mut self, now_s: f64) -> Result<(String, f64), FileError> {
        let marked = self.sink.mark(PhaseMark {
            phase: None,
            start_s: self.start_s,
            end_s: now_s,
        });
        let finished = self.sink.finish();
        marked.and(finished)?;
        Ok((self.path, now_s - self.start_s))
    }
}
