//! The crate's CSV (feature `csv`): samples `t_s,sensor,w,x,y,z` (then
//! `ax,ay,az`, `gx,gy,gz`, `mx,my,mz`) and phases `t_start_s,t_end_s,phase`, written and read back
//! ([`Recording::write_samples`], [`Recording::read_samples`], ...), row by
//! row ([`SampleReader`]), and streamed to disk ([`Recorder`]).

use std::collections::HashMap;
use std::io::{Read, Write};
use std::string::ToString;
use std::vec::Vec;

use glam::{Quat, Vec3};

use super::*;
use crate::formats::FileError;

/// A frame being read: its time, every sensor's sample and raw readings
/// (accelerometer, gyroscope, magnetometer) so far, and its last line.
pub(crate) type Held = (f64, Vec<Option<(Quat, [Option<Vec3>; 3])>>, usize);

/// Each raw group's name in a note.
const RAW_WORDS: [&str; 3] = ["accelerometer", "gyroscope", "magnetometer"];

/// How to read a recording whose frames are not all complete.
pub(crate) const DROP_HINT: &str = "Incomplete::Drop reads past incomplete frames";

pub(crate) const PHASES_HEADER: [&str; 3] = ["t_start_s", "t_end_s", "phase"];

#[allow(clippy::needless_pass_by_value)]
pub(crate) fn csv_io(e: csv::Error) -> FileError {
    let reason = e.to_string();
    match e.into_kind() {
        csv::ErrorKind::Io(e) => FileError::io(reason, e),
        // a record the csv crate cannot parse or write: no io::Error behind it
        _ => FileError::Io {
            kind: std::io::ErrorKind::InvalidData,
            reason,
            source: crate::formats::IoSource::default(),
        },
    }
}

pub(crate) fn write_sample<W: Write>(
    w: &mut csv::Writer<W>,
    t: f64,
    name: &str,
    q: Quat,
    acc: Option<Vec3>,
) -> Result<(), FileError> {
    match acc {
        Some(a) => write_sample_raw(w, t, name, q, &[Some(a)]),
        None => write_sample_raw(w, t, name, q, &[]),
    }
}

/// A row: time, name, orientation, then each raw group of `raw` in turn
/// (a group's fields empty where `None`).
pub(crate) fn write_sample_raw<W: Write>(
    w: &mut csv::Writer<W>,
    t: f64,
    name: &str,
    q: Quat,
    raw: &[Option<Vec3>],
) -> Result<(), FileError> {
    let mut fields: Vec<String> = std::vec![t.to_string(), name.to_string()];
    fields.extend([q.w, q.x, q.y, q.z].map(|v| v.to_string()));
    for r in raw {
        match r {
            Some(a) => fields.extend([a.x, a.y, a.z].map(|v| v.to_string())),
            None => fields.extend([String::new(), String::new(), String::new()]),
        }
    }
    w.write_record(&fields).map_err(csv_io)
}

pub(crate) fn write_phase<W: Write>(
    w: &mut csv::Writer<W>,
    m: &PhaseMark,
) -> Result<(), FileError> {
    w.write_record([
        m.start_s.to_string().as_str(),
        m.end_s.to_string().as_str(),
        phase_name(m.phase),
    ])
    .map_err(csv_io)
}

pub(crate) fn phase_name(p: Option<Phase>) -> &'static str {
    p.map_or("recording", Phase::key)
}

impl Recording {
    /// Writes the samples, `t_s,sensor,w,x,y,z`, then `ax,ay,az`,
    /// `gx,gy,gz` and `mx,my,mz` where the recording has accelerometer,
    /// gyroscope and magnetometer readings, after [`Recording::check`]: it
    /// writes nothing its reader would refuse.
    ///
    /// # Errors
    ///
    /// Whatever [`Recording::check`] refuses (nothing is written then);
    /// [`FileError::Io`] if writing fails.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Quat, formats::recording::Recording};
    ///
    /// let r = Recording { sensors: vec!["pelvis".into()], frames: vec![(0.0, vec![Quat::IDENTITY])], ..Recording::default() };
    /// let mut csv = Vec::new();
    /// r.write_samples(&mut csv)?;
    /// assert_eq!(String::from_utf8(csv).expect("text"), "t_s,sensor,w,x,y,z\n0,pelvis,1,0,0,0\n");
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn write_samples(&self, out: impl Write) -> Result<(), FileError> {
        self.check()?;
        let mut w = csv::Writer::from_writer(out);
        let groups: Vec<&Vec<Vec<Vec3>>> = self
            .raw()
            .into_iter()
            .map(|(_, g)| g)
            .filter(|g| !g.is_empty())
            .collect();
        let has = self.raw().map(|(_, g)| !g.is_empty());
        let layout = Layout::with([true, has[0], has[1], has[2]]);
        w.write_record(layout.header()).map_err(csv_io)?;
        let mut raw = Vec::with_capacity(groups.len());
        for (k, (t, frame)) in self.frames.iter().enumerate() {
            for (i, (name, q)) in self.sensors.iter().zip(frame).enumerate() {
                raw.clear();
                raw.extend(groups.iter().map(|g| Some(g[k][i])));
                write_sample_raw(&mut w, *t, name, *q, &raw)?;
            }
        }
        w.flush().map_err(FileError::from)
    }

    /// Writes the phases, `t_start_s,t_end_s,phase` (`npose`, `raise`,
    /// `tpose`, `recording`).
    ///
    /// # Errors
    ///
    /// [`FileError::Io`] if writing fails.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Phase, formats::recording::{PhaseMark, Recording}};
    ///
    /// let r = Recording { phases: vec![PhaseMark { phase: Some(Phase::NPose), start_s: 0.0, end_s: 2.0 }], ..Recording::default() };
    /// let mut csv = Vec::new();
    /// r.write_phases(&mut csv)?;
    /// assert_eq!(String::from_utf8(csv).expect("text"), "t_start_s,t_end_s,phase\n0,2,npose\n");
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn write_phases(&self, out: impl Write) -> Result<(), FileError> {
        let mut w = csv::Writer::from_writer(out);
        w.write_record(PHASES_HEADER).map_err(csv_io)?;
        for m in &self.phases {
            write_phase(&mut w, m)?;
        }
        w.flush().map_err(FileError::from)
    }

    /// Reads samples written by [`Recording::write_samples`] (or any file of
    /// that layout). Sensors are taken in the order of the first frame;
    /// every frame must have every sensor once.
    ///
    /// # Errors
    ///
    /// [`FileError::BadCsvLine`], naming the line, for: a wrong header, a row
    /// without six fields, a number that does not parse or is not finite, a
    /// time that goes back, a sensor twice in a frame, an unknown sensor or
    /// a frame missing one; [`FileError::Io`] if reading fails.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::formats::{FileError, recording::Recording};
    ///
    /// let r = Recording::read_samples("t_s,sensor,w,x,y,z\n0,a,1,0,0,0\n0.01,a,1,0,0,0\n".as_bytes())?;
    /// assert_eq!((r.sensors.len(), r.frames.len()), (1, 2));
    /// let bad = Recording::read_samples("t_s,sensor,w,x,y,z\n0,a,1,0,zero,0\n".as_bytes());
    /// assert!(matches!(bad, Err(FileError::BadCsvLine { line: 2, .. })));
    /// # Ok::<(), FileError>(())
    /// ```
    pub fn read_samples(input: impl Read) -> Result<Self, FileError> {
        Self::read_samples_with(input, Incomplete::Refuse)
    }

    /// As [`Recording::read_samples`], with a choice for frames that lack
    /// a sensor. With [`Incomplete::Drop`], the sensors are every name in
    /// the file, in the order they first appear, a frame that lacks any of
    /// them is dropped and counted in [`Recording::dropped_frames`], and an
    /// unknown sensor is no error: a live recording made while some boards
    /// were not yet live reads this way.
    ///
    /// # Errors
    ///
    /// As [`Recording::read_samples`], less the incomplete frames and
    /// unknown sensors with [`Incomplete::Drop`].
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::formats::recording::{Incomplete, Recording};
    ///
    /// // board b came up after the first frame
    /// let file = "t_s,sensor,w,x,y,z\n0,a,1,0,0,0\n0.01,a,1,0,0,0\n0.01,b,1,0,0,0\n";
    /// let r = Recording::read_samples_with(file.as_bytes(), Incomplete::Drop)?;
    /// assert_eq!((r.sensors.len(), r.frames.len(), r.dropped_frames), (2, 1, 1));
    /// assert!(Recording::read_samples(file.as_bytes()).is_err());
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn read_samples_with(input: impl Read, incomplete: Incomplete) -> Result<Self, FileError> {
        let mut rows = SampleReader::new(input)?;
        refuse_raw_only(&rows)?;
        Self::frames_from_rows(&mut rows, SampleReader::torn_line, incomplete)
    }

    /// Frames from samples that share timestamps ([`Recording::read_samples_with`]),
    /// from any source of rows; `torn` says, once they are read, which line
    /// was torn. A row without an orientation is refused.
    pub(crate) fn frames_from_rows<I: Iterator<Item = Result<Sample, FileError>>>(
        rows: &mut I,
        torn: impl FnOnce(&I) -> Option<usize>,
        incomplete: Incomplete,
    ) -> Result<Self, FileError> {
        let drop = incomplete == Incomplete::Drop;
        let mut rec = Self::default();
        let mut index: HashMap<String, usize> = HashMap::new();
        // Frames being read: their time, samples and last line. Refusing,
        // one is held; dropping, all are (a later name may complete none).
        let mut held: Vec<Held> = Vec::new();
        let mut first_frame = true;
        for row in rows.by_ref() {
            let row = row?;
            let (line, t, q) = (row.line, row.t_s, oriented(&row)?);
            let raw = [row.acc_sensor, row.gyr_rad_s, row.mag_sensor];
            let name = row.sensor;
            let new_frame = match held.last() {
                None => true,
                Some((ct, _, _)) => {
                    if t < *ct {
                        return Err(bad(line, format_args!("time {t} goes back from {ct}")));
                    }
                    t > *ct
                }
            };
            if new_frame && !held.is_empty() {
                first_frame = false;
                if !drop {
                    for done in held.drain(..) {
                        rec.push_frame(done)?;
                    }
                }
            }
            if new_frame {
                held.push((t, Vec::new(), line));
            }
            let i = match index.get(&name) {
                Some(&i) => i,
                None if first_frame || drop => {
                    let i = rec.sensors.len();
                    index.insert(name.clone(), i);
                    rec.sensors.push(name.clone());
                    i
                }
                None => {
                    return Err(bad(
                        line,
                        format_args!(
                            "unknown sensor {name:?} (not in the first frame; {DROP_HINT})"
                        ),
                    ));
                }
            };
            let Some((_, slots, last_line)) = held.last_mut() else {
                continue;
            };
            *last_line = line;
            if slots.len() <= i {
                slots.resize(i + 1, None);
            }
            if slots[i].replace((q, raw)).is_some() {
                return Err(bad(line, format_args!("sensor {name:?} twice at time {t}")));
            }
        }
        rec.torn_line = torn(rows);
        let n = rec.sensors.len();
        // The frame being written when the file was cut is dropped whole;
        // a complete frame before a torn first row of the next is kept. In
        // the first frame, which names the sensors, completeness cannot be
        // seen: it is dropped.
        if rec.torn_line.is_some()
            && held.last().is_some_and(|(_, slots, _)| {
                first_frame || !(slots.len() == n && slots.iter().all(Option::is_some))
            })
        {
            held.pop();
        }
        for frame in held {
            let complete = frame.1.len() == n && frame.1.iter().all(Option::is_some);
            if drop && !complete {
                rec.dropped_frames += 1;
            } else {
                rec.push_frame(frame)?;
            }
        }
        if rec.frames.is_empty() && rec.torn_line.is_some() && !drop {
            rec.sensors.clear();
        }
        // each group of readings is one per frame or none
        let frames = rec.frames.len();
        let mut notes = Vec::new();
        for (group, word) in rec.raw_mut().into_iter().zip(RAW_WORDS) {
            if !group.is_empty() && group.len() != frames {
                let lacking = frames - group.len();
                group.clear();
                notes.push(std::format!(
                    "{lacking} frames lack a sensor's {word} reading: the {word} readings are \
                     not used"
                ));
            }
        }
        rec.notes.extend(notes);
        Ok(rec)
    }

    /// Reads a samples file whose sensors each have their own timestamps
    /// (as x-IMU3 exports and many loggers write them) onto one clock:
    /// frames at `rate_hz` from the time every sensor has begun to the time
    /// the first one ends, each sensor resampled with the live path's rules
    /// ([`Resampler`](crate::resample::Resampler): slerp between
    /// neighbours at most `options.max_gap_s` apart, no value across a
    /// longer gap). A frame in which a sensor has no value is dropped and
    /// counted in [`Recording::dropped_frames`]. Sensors are in the order
    /// they first appear; `capacity` is not used (the whole file is kept).
    ///
    /// # Errors
    ///
    /// [`FileError::BadCsvLine`] naming the line for a malformed row or a
    /// sensor's sample repeated at the same time (line 1 for a rate that is
    /// not positive and finite); [`FileError::Io`].
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{formats::recording::Recording, resample::ResampleOptions};
    ///
    /// // two sensors on their own clocks, 100 Hz each, 3 ms apart
    /// let mut file = String::from("t_s,sensor,w,x,y,z\n");
    /// for k in 0..50 {
    ///     let t = f64::from(k) * 0.01;
    ///     file += &format!("{t},a,1,0,0,0\n{},b,0,1,0,0\n", t + 0.003);
    /// }
    /// let r = Recording::read_samples_resampled(file.as_bytes(), 100.0, ResampleOptions::default())?;
    /// assert_eq!(r.sensors, ["a", "b"]);
    /// assert!(r.frames.len() >= 48 && r.frames[0].0 >= 0.003);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn read_samples_resampled(
        input: impl Read,
        rate_hz: f64,
        options: crate::math::resample::ResampleOptions,
    ) -> Result<Self, FileError> {
        let mut rows = SampleReader::new(input)?;
        refuse_raw_only(&rows)?;
        let layout = rows.layout();
        Self::resampled_from_rows(&mut rows, SampleReader::torn_line, layout, rate_hz, options)
    }

    /// Frames from samples on their own clocks
    /// ([`Recording::read_samples_resampled`]), from any source of rows
    /// of `layout`; `torn` as for [`Recording::frames_from_rows`].
    pub(crate) fn resampled_from_rows<I: Iterator<Item = Result<Sample, FileError>>>(
        rows: &mut I,
        torn: impl FnOnce(&I) -> Option<usize>,
        layout: Layout,
        rate_hz: f64,
        options: crate::math::resample::ResampleOptions,
    ) -> Result<Self, FileError> {
        use crate::math::resample::{Pushed, Resampler};
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            return Err(bad(
                1,
                format_args!("the rate {rate_hz} Hz is not positive and finite"),
            ));
        }
        let options = crate::math::resample::ResampleOptions {
            capacity: usize::MAX,
            ..options
        };
        let mut rec = Self::default();
        let mut index: HashMap<String, usize> = HashMap::new();
        let mut streams: Vec<Resampler> = Vec::new();
        let mut raw: [Vec<Vec<(f64, Vec3)>>; 3] = Default::default();
        for row in rows.by_ref() {
            let row = row?;
            let glob_from_sensor = oriented(&row)?;
            let Sample {
                line, t_s, sensor, ..
            } = row;
            let i = match index.get(&sensor) {
                Some(&i) => i,
                None => {
                    index.insert(sensor.clone(), streams.len());
                    rec.sensors.push(sensor.clone());
                    streams.push(Resampler::new(options));
                    for group in &mut raw {
                        group.push(Vec::new());
                    }
                    streams.len() - 1
                }
            };
            let readings = [row.acc_sensor, row.gyr_rad_s, row.mag_sensor];
            for (group, reading) in raw.iter_mut().zip(readings) {
                if let Some(a) = reading {
                    group[i].push((t_s * 1e6, a));
                }
            }
            // the resampler's clock is in microseconds
            match streams[i].push(t_s * 1e6, glob_from_sensor) {
                Pushed::Accepted | Pushed::Reordered => {}
                Pushed::Duplicate => {
                    return Err(bad(
                        line,
                        format_args!("sensor {sensor:?} twice at time {t_s}"),
                    ));
                }
                Pushed::OutOfOrder | Pushed::Invalid => {
                    return Err(bad(
                        line,
                        format_args!(
                            "sensor {sensor:?}: a sample before its first, or not a quaternion"
                        ),
                    ));
                }
            }
        }
        rec.torn_line = torn(rows);
        for (g, group) in raw.iter_mut().enumerate() {
            if !layout.has_raw(g) {
                group.clear();
            }
        }
        rec.resample_into_frames(&streams, &mut raw, rate_hz, 0.0)?;
        Ok(rec)
    }

    /// Adds a frame being read (its raw readings too, where every sensor
    /// has them).
    fn push_frame(&mut self, (t, slots, line): Held) -> Result<(), FileError> {
        let mut frame = Vec::with_capacity(self.sensors.len());
        let mut raw: [Vec<Vec3>; 3] = Default::default();
        for (i, name) in self.sensors.iter().enumerate() {
            match slots.get(i).copied().flatten() {
                Some((q, readings)) => {
                    frame.push(q);
                    for (group, r) in raw.iter_mut().zip(readings) {
                        group.extend(r);
                    }
                }
                // an incomplete frame is named by its last line
                None => {
                    return Err(bad(
                        line,
                        format_args!("the frame at {t} lacks sensor {name:?} ({DROP_HINT})"),
                    ));
                }
            }
        }
        // a frame lacking a sensor's reading has none (the readings are
        // one per sensor in every frame, or none: see `frames_from_rows`)
        let n = self.sensors.len();
        for (out, group) in self.raw_mut().into_iter().zip(raw) {
            if group.len() == n {
                out.push(group);
            }
        }
        self.frames.push((t, frame));
        Ok(())
    }

    /// Reads phases written by [`Recording::write_phases`] into this
    /// recording.
    ///
    /// # Errors
    ///
    /// [`FileError::BadCsvLine`], naming the line, for a wrong header, a row
    /// without three fields, a bad number, an end before its start or an
    /// unknown phase name; [`FileError::Io`] if reading fails.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Phase, formats::recording::Recording};
    ///
    /// let mut r = Recording::default();
    /// r.read_phases("t_start_s,t_end_s,phase\n0,2,npose\n2,3.5,raise\n".as_bytes())?;
    /// assert_eq!(r.phases[1].phase, Some(Phase::Raise));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn read_phases(&mut self, input: impl Read) -> Result<(), FileError> {
        let mut phases = Vec::new();
        let mut rows = Rows::new(input, &[&PHASES_HEADER])?;
        while let Some((line, record)) = rows.next_row()? {
            let (start_s, end_s) = (
                finite_field(&record, 0, line)?,
                finite_field(&record, 1, line)?,
            );
            if end_s < start_s {
                return Err(bad(line, "the phase ends before it starts"));
            }
            let phase = match record[2].trim() {
                "recording" => None,
                key => Some(
                    Phase::ALL
                        .into_iter()
                        .find(|p| p.key() == key)
                        .ok_or_else(|| bad(line, format_args!("unknown phase {key:?}")))?,
                ),
            };
            phases.push(PhaseMark {
                phase,
                start_s,
                end_s,
            });
        }
        self.phases = phases;
        Ok(())
    }
}

/// A row's orientation, or the error that it has none.
fn oriented(row: &Sample) -> Result<Quat, FileError> {
    row.glob_from_sensor.ok_or_else(|| {
        bad(
            row.line,
            format_args!(
                "the sample of {:?} at {} has no orientation (w,x,y,z); its raw samples are \
                 fused with the orientation vqf6d or vqf9d (formats::open)",
                row.sensor, row.t_s
            ),
        )
    })
}

/// [`FileError::OrientationUnavailable`] for a file of raw samples only,
/// which the readers without fusion cannot frame.
fn refuse_raw_only<R: Read>(rows: &SampleReader<R>) -> Result<(), FileError> {
    if rows.has_orientation() {
        return Ok(());
    }
    choose(
        Some(OrientationSource::Recorded),
        Holds {
            orientation: false,
            gyr_and_acc: rows.has_gyr() && rows.has_acc(),
            mag: rows.has_mag(),
        },
    )
    .map(|_| ())
}
