//! Recordings as CSV files (feature `csv`), in the layout of the project's
//! test data: `t_s,sensor,w,x,y,z`, one row per sample (`glob_from_sensor`,
//! Hamilton, scalar first), rows in time order; and the phases of a
//! calibration session beside them, `t_start_s,t_end_s,phase`, so that a
//! session can be calibrated again offline.
//!
//! A malformed line is an error that names the line (1-based, the header
//! being line 1): never a panic, never a row skipped in silence.

use std::io::{Read, Write};
use std::string::{String, ToString};
use std::vec::Vec;

use glam::Quat;

use crate::error::Error;
use crate::{Calibrator, Phase};

/// A recorded phase: `[start_s, end_s)` in the recording's time.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PhaseMark {
    /// The phase; `None` for plain recording (after calibration).
    pub phase: Option<Phase>,
    /// Its start, seconds.
    pub start_s: f64,
    /// Its end, seconds (exclusive).
    pub end_s: f64,
}

fn phase_name(p: Option<Phase>) -> &'static str {
    match p {
        Some(Phase::NPose) => "npose",
        Some(Phase::Raise) => "raise",
        Some(Phase::TPose) => "tpose",
        None => "recording",
    }
}

/// A recording: samples of named sensors, frames in time order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Recording {
    /// The sensors, in the order of each frame.
    pub sensors: Vec<String>,
    /// Every frame: its time in seconds and every sensor's sample.
    pub frames: Vec<(f64, Vec<Quat>)>,
    /// The phases, if any.
    pub phases: Vec<PhaseMark>,
}

fn bad(line: usize, reason: impl ToString) -> Error {
    Error::BadCsvLine {
        line,
        reason: reason.to_string(),
    }
}

/// Reads CSV rows: checks the header (line 1), then hands every row with
/// exactly `header.len()` fields to `row` with its line number. Returns the
/// last line's number.
fn for_each_row(
    input: impl Read,
    header: &[&str],
    mut row: impl FnMut(usize, &csv::StringRecord) -> Result<(), Error>,
) -> Result<usize, Error> {
    let mut r = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(input);
    let mut record = csv::StringRecord::new();
    let mut line = 0usize;
    loop {
        match r.read_record(&mut record) {
            Ok(false) => return Ok(line),
            Ok(true) => line += 1,
            Err(e) => return Err(bad(line + 1, e)),
        }
        if line == 1 {
            if record.iter().collect::<Vec<_>>() != header {
                return Err(bad(
                    1,
                    format_args!("the header is not {}", header.join(",")),
                ));
            }
            continue;
        }
        if record.len() != header.len() {
            return Err(bad(
                line,
                format_args!("{} fields, expected {}", record.len(), header.len()),
            ));
        }
        row(line, &record)?;
    }
}

/// Field `i` of `record` (on `line`) as a finite number.
fn finite_field(record: &csv::StringRecord, i: usize, line: usize) -> Result<f64, Error> {
    let v: f64 = record[i].trim().parse().map_err(|_| {
        bad(
            line,
            format_args!("field {} ({:?}) is not a number", i + 1, &record[i]),
        )
    })?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(bad(line, format_args!("field {} is not finite", i + 1)))
    }
}

impl Recording {
    /// Writes the samples, `t_s,sensor,w,x,y,z`.
    ///
    /// # Errors
    ///
    /// [`Error::Io`] if writing fails.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Quat, record::Recording};
    ///
    /// let r = Recording { sensors: vec!["pelvis".into()], frames: vec![(0.0, vec![Quat::IDENTITY])], phases: vec![] };
    /// let mut csv = Vec::new();
    /// r.write_samples(&mut csv)?;
    /// assert_eq!(String::from_utf8(csv).expect("text"), "t_s,sensor,w,x,y,z\n0,pelvis,1,0,0,0\n");
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn write_samples(&self, out: impl Write) -> Result<(), Error> {
        let mut w = csv::Writer::from_writer(out);
        let io = |e: csv::Error| Error::Io {
            reason: e.to_string(),
        };
        w.write_record(["t_s", "sensor", "w", "x", "y", "z"])
            .map_err(io)?;
        for (t, frame) in &self.frames {
            for (name, q) in self.sensors.iter().zip(frame) {
                w.write_record([
                    t.to_string(),
                    name.clone(),
                    q.w.to_string(),
                    q.x.to_string(),
                    q.y.to_string(),
                    q.z.to_string(),
                ])
                .map_err(io)?;
            }
        }
        w.flush().map_err(|e| Error::Io {
            reason: e.to_string(),
        })
    }

    /// Writes the phases, `t_start_s,t_end_s,phase` (`npose`, `raise`,
    /// `tpose`, `recording`).
    ///
    /// # Errors
    ///
    /// [`Error::Io`] if writing fails.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Phase, record::{PhaseMark, Recording}};
    ///
    /// let r = Recording { phases: vec![PhaseMark { phase: Some(Phase::NPose), start_s: 0.0, end_s: 2.0 }], ..Recording::default() };
    /// let mut csv = Vec::new();
    /// r.write_phases(&mut csv)?;
    /// assert_eq!(String::from_utf8(csv).expect("text"), "t_start_s,t_end_s,phase\n0,2,npose\n");
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn write_phases(&self, out: impl Write) -> Result<(), Error> {
        let mut w = csv::Writer::from_writer(out);
        let io = |e: csv::Error| Error::Io {
            reason: e.to_string(),
        };
        w.write_record(["t_start_s", "t_end_s", "phase"])
            .map_err(io)?;
        for m in &self.phases {
            w.write_record([
                m.start_s.to_string(),
                m.end_s.to_string(),
                phase_name(m.phase).to_string(),
            ])
            .map_err(io)?;
        }
        w.flush().map_err(|e| Error::Io {
            reason: e.to_string(),
        })
    }

    /// Reads samples written by [`Recording::write_samples`] (or any file of
    /// that layout). Sensors are taken in the order of the first frame;
    /// every frame must have every sensor once.
    ///
    /// # Errors
    ///
    /// [`Error::BadCsvLine`], naming the line, for: a wrong header, a row
    /// without six fields, a number that does not parse or is not finite, a
    /// time that goes back, a sensor twice in a frame, an unknown sensor or
    /// a frame missing one; [`Error::Io`] if reading fails.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Error, record::Recording};
    ///
    /// let r = Recording::read_samples("t_s,sensor,w,x,y,z\n0,a,1,0,0,0\n0.01,a,1,0,0,0\n".as_bytes())?;
    /// assert_eq!((r.sensors.len(), r.frames.len()), (1, 2));
    /// let bad = Recording::read_samples("t_s,sensor,w,x,y,z\n0,a,1,0,zero,0\n".as_bytes());
    /// assert!(matches!(bad, Err(Error::BadCsvLine { line: 2, .. })));
    /// # Ok::<(), Error>(())
    /// ```
    pub fn read_samples(input: impl Read) -> Result<Self, Error> {
        let mut rec = Self::default();
        let mut current: Option<(f64, Vec<Option<Quat>>)> = None;
        let mut first_frame_done = false;
        let mut names_first: Vec<String> = Vec::new();
        let last = for_each_row(
            input,
            &["t_s", "sensor", "w", "x", "y", "z"],
            |line, record| {
                let num = |i: usize| finite_field(record, i, line);
                let t = num(0)?;
                let name = record[1].to_string();
                #[allow(clippy::cast_possible_truncation)]
                let q = Quat::from_xyzw(
                    num(3)? as f32,
                    num(4)? as f32,
                    num(5)? as f32,
                    num(2)? as f32,
                );
                // A new frame at a new time.
                let new_frame = match &current {
                    None => true,
                    Some((ct, _)) => {
                        if t < *ct {
                            return Err(bad(line, format_args!("time {t} goes back from {ct}")));
                        }
                        t > *ct
                    }
                };
                if new_frame {
                    if let Some(done) = current.take() {
                        if !first_frame_done {
                            rec.sensors = core::mem::take(&mut names_first);
                            first_frame_done = true;
                        }
                        // an incomplete frame is named by its last line
                        rec.push_frame(done, line - 1)?;
                    }
                    current = Some((t, Vec::new()));
                }
                let Some((_, slots)) = current.as_mut() else {
                    return Ok(());
                };
                if first_frame_done {
                    let i = rec
                        .sensors
                        .iter()
                        .position(|n| *n == name)
                        .ok_or_else(|| bad(line, format_args!("unknown sensor {name:?}")))?;
                    if slots.len() < rec.sensors.len() {
                        slots.resize(rec.sensors.len(), None);
                    }
                    if slots[i].replace(q).is_some() {
                        return Err(bad(line, format_args!("sensor {name:?} twice at time {t}")));
                    }
                } else {
                    if names_first.contains(&name) {
                        return Err(bad(line, format_args!("sensor {name:?} twice at time {t}")));
                    }
                    names_first.push(name);
                    slots.push(Some(q));
                }
                Ok(())
            },
        )?;
        if let Some(done) = current.take() {
            if !first_frame_done {
                rec.sensors = names_first;
            }
            rec.push_frame(done, last)?;
        }
        Ok(rec)
    }

    fn push_frame(
        &mut self,
        (t, slots): (f64, Vec<Option<Quat>>),
        line: usize,
    ) -> Result<(), Error> {
        let mut frame = Vec::with_capacity(self.sensors.len());
        for (i, q) in slots.iter().enumerate().take(self.sensors.len()) {
            frame.push(q.ok_or_else(|| {
                bad(
                    line,
                    format_args!("the frame at {t} lacks sensor {:?}", self.sensors[i]),
                )
            })?);
        }
        if frame.len() < self.sensors.len() {
            return Err(bad(
                line,
                format_args!(
                    "the frame at {t} lacks sensor {:?}",
                    self.sensors[frame.len()]
                ),
            ));
        }
        self.frames.push((t, frame));
        Ok(())
    }

    /// Reads phases written by [`Recording::write_phases`] into this
    /// recording.
    ///
    /// # Errors
    ///
    /// [`Error::BadCsvLine`], naming the line, for a wrong header, a row
    /// without three fields, a bad number, an end before its start or an
    /// unknown phase name; [`Error::Io`] if reading fails.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Phase, record::Recording};
    ///
    /// let mut r = Recording::default();
    /// r.read_phases("t_start_s,t_end_s,phase\n0,2,npose\n2,3.5,raise\n".as_bytes())?;
    /// assert_eq!(r.phases[1].phase, Some(Phase::Raise));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn read_phases(&mut self, input: impl Read) -> Result<(), Error> {
        let mut phases = Vec::new();
        for_each_row(input, &["t_start_s", "t_end_s", "phase"], |line, record| {
            let (start_s, end_s) = (
                finite_field(record, 0, line)?,
                finite_field(record, 1, line)?,
            );
            if end_s < start_s {
                return Err(bad(line, "the phase ends before it starts"));
            }
            let phase = match record[2].trim() {
                "npose" => Some(Phase::NPose),
                "raise" => Some(Phase::Raise),
                "tpose" => Some(Phase::TPose),
                "recording" => None,
                other => return Err(bad(line, format_args!("unknown phase {other:?}"))),
            };
            phases.push(PhaseMark {
                phase,
                start_s,
                end_s,
            });
            Ok(())
        })?;
        self.phases = phases;
        Ok(())
    }

    /// Feeds the recorded phases' frames into `calibrator` (whose sensors
    /// must be this recording's, in its order): calibrate again offline.
    ///
    /// # Errors
    ///
    /// Whatever [`Calibrator::push`] refuses.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Calibrator, Method, Phase, Quat, Role, Vec3};
    /// use mimu_calib::record::{PhaseMark, Recording};
    ///
    /// let r = Recording {
    ///     sensors: vec!["pelvis".into()],
    ///     frames: (0..10).map(|k| (f64::from(k) * 0.01, vec![Quat::IDENTITY])).collect(),
    ///     phases: vec![PhaseMark { phase: Some(Phase::NPose), start_s: 0.0, end_s: 1.0 }],
    /// };
    /// let mut cal = Calibrator::new(Vec3::Z, CalibrationOptions::default());
    /// cal.add_sensor("pelvis", Role::Reference)?;
    /// r.replay_into(&mut cal)?;
    /// assert_eq!(cal.frames_in(Phase::NPose), 10);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn replay_into(&self, calibrator: &mut Calibrator) -> Result<(), Error> {
        for mark in &self.phases {
            let Some(phase) = mark.phase else { continue };
            calibrator.begin(phase);
            for (t, frame) in &self.frames {
                if *t >= mark.start_s && *t < mark.end_s {
                    calibrator.push(frame)?;
                }
            }
        }
        Ok(())
    }
}
