//! Recordings as CSV files (feature `csv`), in the layout of the project's
//! test data: `t_s,sensor,w,x,y,z`, one row per sample (`glob_from_sensor`,
//! Hamilton, scalar first), rows in time order; and the phases of a
//! calibration session beside them, `t_start_s,t_end_s,phase`, so that a
//! session can be calibrated again offline.
//!
//! Where the sensors' accelerometers were recorded too, three more columns
//! hold each sample's specific force in the sensor's frame (any unit; only
//! its direction is used): `t_s,sensor,w,x,y,z,ax,ay,az`. Then every row
//! has them, and the calibration checks the world's up against gravity
//! ([`Calibrator::push_with_acc`]).
//!
//! Two layouts are read:
//! - **shared timestamps**: every sensor has a row at each frame's `t_s`
//!   ([`Recording::read_samples`], [`Recording::read_samples_with`], with
//!   [`Incomplete`] saying what becomes of frames lacking a sensor);
//! - **a clock per sensor**: each sensor's rows have their own times
//!   ([`Recording::read_samples_resampled`] puts them onto one clock, with
//!   the live path's resampler).
//!
//! **Time** is in seconds (`t_s`), as in every file and recording of the
//! crate.
//!
//! A malformed line is an error that names the line (1-based, the header
//! being line 1): never a panic, never a row skipped in silence.

use std::collections::HashMap;
use std::io::{Read, Write};
use std::string::{String, ToString};
use std::vec::Vec;

use glam::{Quat, Vec3};

use crate::error::Error;
use crate::rotation::check_recorded_quat;
use crate::{Calibrator, Phase};

/// A frame being read: its time, every sensor's sample and accelerometer
/// reading so far, and its last line.
type Held = (f64, Vec<Option<(Quat, Option<Vec3>)>>, usize);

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

impl PhaseMark {
    /// The phase `phase` over `[start_s, end_s)`.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Phase, formats::recording::PhaseMark};
    ///
    /// let standing = PhaseMark::of(Phase::NPose, 0.0, 2.0);
    /// assert_eq!(standing.phase, Some(Phase::NPose));
    /// ```
    #[must_use]
    pub fn of(phase: Phase, start_s: f64, end_s: f64) -> Self {
        Self {
            phase: Some(phase),
            start_s,
            end_s,
        }
    }
}

fn phase_name(p: Option<Phase>) -> &'static str {
    match p {
        Some(Phase::NPose) => "npose",
        Some(Phase::Raise) => "raise",
        Some(Phase::TPose) => "tpose",
        None => "recording",
    }
}

/// The most frames a resampling reader makes per sample it read (plus
/// 100 000): upsampling a 1 Hz log to 100 Hz, or a long pause in one, stays
/// far below it; a time off by years does not, and is refused
/// ([`Error::SpanTooLong`]) rather than walked.
pub const MAX_FRAMES_PER_SAMPLE: f64 = 100.0;

/// A recording: samples of named sensors, frames in time order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Recording {
    /// The sensors, in the order of each frame.
    pub sensors: Vec<String>,
    /// Every frame: its time in seconds and every sensor's sample.
    pub frames: Vec<(f64, Vec<Quat>)>,
    /// Every frame's accelerometer readings (specific force in each
    /// sensor's frame, any unit), in the order of `sensors`, where the
    /// recording has them: then one entry per frame; otherwise empty.
    pub acc: Vec<Vec<Vec3>>,
    /// The phases, if any.
    pub phases: Vec<PhaseMark>,
    /// The line dropped on reading because the file ends inside it (a
    /// recording cut while it was written); `None` for a whole file.
    pub torn_line: Option<usize>,
    /// Frames dropped on reading for lacking a sensor
    /// ([`Incomplete::Drop`]).
    pub dropped_frames: usize,
}

/// What [`Recording::read_samples_with`] does with a frame that lacks a
/// sensor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Incomplete {
    /// Refuse the file, naming the frame's last line.
    Refuse,
    /// Drop the frame, and count it.
    Drop,
}

/// How to read a recording whose frames are not all complete.
const DROP_HINT: &str = "Incomplete::Drop reads past incomplete frames";

const SAMPLES_HEADER: [&str; 6] = ["t_s", "sensor", "w", "x", "y", "z"];
const SAMPLES_ACC_HEADER: [&str; 9] = ["t_s", "sensor", "w", "x", "y", "z", "ax", "ay", "az"];
const PHASES_HEADER: [&str; 3] = ["t_start_s", "t_end_s", "phase"];

fn io(e: &std::io::Error) -> Error {
    Error::Io {
        reason: e.to_string(),
    }
}

#[allow(clippy::needless_pass_by_value)]
fn csv_io(e: csv::Error) -> Error {
    Error::Io {
        reason: e.to_string(),
    }
}

fn write_sample<W: Write>(
    w: &mut csv::Writer<W>,
    t: f64,
    name: &str,
    q: Quat,
    acc: Option<Vec3>,
) -> Result<(), Error> {
    let (t, qw, qx, qy, qz) = (
        t.to_string(),
        q.w.to_string(),
        q.x.to_string(),
        q.y.to_string(),
        q.z.to_string(),
    );
    let head = [t.as_str(), name, &qw, &qx, &qy, &qz];
    match acc {
        None => w.write_record(head),
        Some(a) => {
            let (ax, ay, az) = (a.x.to_string(), a.y.to_string(), a.z.to_string());
            w.write_record(head.iter().copied().chain([ax.as_str(), &ay, &az]))
        }
    }
    .map_err(csv_io)
}

fn write_phase<W: Write>(w: &mut csv::Writer<W>, m: &PhaseMark) -> Result<(), Error> {
    w.write_record([
        m.start_s.to_string().as_str(),
        m.end_s.to_string().as_str(),
        phase_name(m.phase),
    ])
    .map_err(csv_io)
}

/// What makes a frame unreadable for [`Recording::read_samples`]: a time
/// not finite or not after `previous` (then `0`), or a sample (`(i, q)`,
/// sensor `i`) that the crate's rule refuses (not finite, or not unit: then
/// `i`), with the reason. The one rule
/// behind [`Recording::check`] and [`Recorder::frame`].
fn frame_fault(
    sensors: &[String],
    t: f64,
    previous: Option<f64>,
    mut samples: impl Iterator<Item = (usize, Quat)>,
) -> Option<(usize, String)> {
    if !t.is_finite() || previous.is_some_and(|p| !(t > p)) {
        return Some((
            0,
            std::format!("time {t} is not finite or not after the one before"),
        ));
    }
    samples.find_map(|(i, q)| {
        check_recorded_quat(q).err().map(|fault| {
            (
                i,
                std::format!("the sample of {:?} at {t}: {fault}", sensors[i]),
            )
        })
    })
}

/// The linear interpolation at `t` of `samples` (sorted by time, not
/// empty); the nearest end outside them.
fn lerp_at(samples: &[(f64, Vec3)], t: f64) -> Vec3 {
    let k = samples.partition_point(|s| s.0 <= t);
    match (k.checked_sub(1).map(|j| samples[j]), samples.get(k)) {
        (Some((t0, a0)), Some(&(t1, a1))) if t1 > t0 => {
            #[allow(clippy::cast_possible_truncation)]
            let u = ((t - t0) / (t1 - t0)) as f32;
            a0.lerp(a1, u)
        }
        (Some((_, a)), _) | (None, Some(&(_, a))) => a,
        (None, None) => Vec3::ZERO,
    }
}

fn bad(line: usize, reason: impl ToString) -> Error {
    Error::BadCsvLine {
        line,
        reason: reason.to_string(),
    }
}

/// Remembers the last byte read, so that a file ending inside a line
/// shows, and where the newlines are in what the CSV reader has read ahead
/// (at most its buffer), so that rows get their file lines.
struct TailCheck<R> {
    inner: R,
    last: Option<u8>,
    read: u64,
    newlines: std::collections::VecDeque<u64>,
}

impl<R: Read> Read for TailCheck<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        loop {
            match self.inner.read(buf) {
                Ok(n) => {
                    if n > 0 {
                        self.last = Some(buf[n - 1]);
                    }
                    for (i, &b) in buf[..n].iter().enumerate() {
                        if b == b'\n' {
                            self.newlines.push_back(self.read + i as u64);
                        }
                    }
                    self.read += n as u64;
                    return Ok(n);
                }
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(e),
            }
        }
    }
}

/// CSV rows after a checked header, one at a time, each with its file line
/// (1-based, blank lines and quoted newlines counted). One row is read
/// ahead, so that the last is known: a last line without its newline is
/// torn (the file was cut while it was written) and is dropped, never read
/// as a shorter value.
struct Rows<R: Read> {
    reader: csv::Reader<TailCheck<R>>,
    /// Which of the headers offered the file has.
    header: usize,
    width: usize,
    ahead: Option<(usize, csv::StringRecord)>,
    torn_line: Option<usize>,
    done: bool,
    /// The file line at byte `line_at`: 1 + the newlines before it.
    line: usize,
    line_at: u64,
}

impl<R: Read> Rows<R> {
    /// Counts the newlines before byte `end` (offsets only grow); returns
    /// whether the byte before `end` is one.
    fn lines_to(&mut self, end: u64) -> bool {
        let newlines = &mut self.reader.get_mut().newlines;
        let mut last = None;
        while newlines.front().is_some_and(|&n| n < end) {
            last = newlines.pop_front();
            self.line += 1;
        }
        self.line_at = end;
        last.is_some_and(|n| n + 1 == end)
    }

    /// Rows after the header, which must be one of `headers`; which one it
    /// is, is in `header`.
    fn new(input: R, headers: &[&[&str]]) -> Result<Self, Error> {
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .from_reader(TailCheck {
                inner: input,
                last: None,
                read: 0,
                newlines: std::collections::VecDeque::new(),
            });
        let mut first = csv::StringRecord::new();
        let header = match reader.read_record(&mut first) {
            Ok(true) => headers
                .iter()
                .position(|h| first.iter().eq(h.iter().copied())),
            Ok(false) => None,
            Err(e) => return Err(bad(1, e)),
        };
        let Some(header) = header else {
            let names: Vec<String> = headers.iter().map(|h| h.join(",")).collect();
            return Err(bad(
                1,
                format_args!("the header is not {}", names.join(" or ")),
            ));
        };
        let mut rows = Self {
            reader,
            header,
            width: headers[header].len(),
            ahead: None,
            torn_line: None,
            done: false,
            line: 1,
            line_at: 0,
        };
        rows.ahead = rows.read_one()?;
        Ok(rows)
    }

    fn read_one(&mut self) -> Result<Option<(usize, csv::StringRecord)>, Error> {
        if self.done {
            return Ok(None);
        }
        let mut record = csv::StringRecord::new();
        match self.reader.read_record(&mut record) {
            Ok(true) => {
                // The row's line: the lines up to its end, less its own
                // terminator and the newlines quoted inside it.
                let end = self.reader.position().byte();
                let terminated = self.lines_to(end);
                let inside: usize = record.iter().map(|f| f.matches('\n').count()).sum();
                let at = self.line - usize::from(terminated) - inside;
                Ok(Some((at, record)))
            }
            Ok(false) => {
                self.done = true;
                Ok(None)
            }
            Err(e) => {
                let byte = e.position().map_or(self.line_at, csv::Position::byte);
                self.lines_to(byte + 1);
                Err(bad(self.line, e))
            }
        }
    }

    /// The next row with exactly `width` fields, and its line.
    fn next_row(&mut self) -> Result<Option<(usize, csv::StringRecord)>, Error> {
        let Some((line, record)) = self.ahead.take() else {
            return Ok(None);
        };
        self.ahead = self.read_one()?;
        if self.ahead.is_none() && self.reader.get_ref().last != Some(b'\n') {
            self.torn_line = Some(line);
            return Ok(None);
        }
        if record.len() != self.width {
            return Err(bad(
                line,
                format_args!("{} fields, expected {}", record.len(), self.width),
            ));
        }
        Ok(Some((line, record)))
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

/// One row of a samples file.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Its line in the file (1-based, the header being line 1).
    pub line: usize,
    /// Its time, seconds.
    pub t_s: f64,
    /// The sensor's name.
    pub sensor: String,
    /// The sample, `glob_from_sensor`: checked by the crate's rule (finite,
    /// norm within [`NORM_TOLERANCE`](crate::rotation::NORM_TOLERANCE) of
    /// 1) and normalised, with the sign it was written with.
    pub glob_from_sensor: Quat,
    /// The accelerometer's reading in the sensor's frame, in a file with
    /// the `ax,ay,az` columns.
    pub acc_sensor: Option<Vec3>,
}

/// The rows of a samples file (`t_s,sensor,w,x,y,z`, or with
/// `ax,ay,az` after them), one at a time, in constant memory: for files
/// too large to hold, or to read while they are written. Each row's fields
/// are checked (six or nine, numbers, finite, the quaternion unit by the
/// crate's rule and normalised); frames are not assembled
/// ([`Recording::read_samples`] does that).
pub struct SampleReader<R: Read> {
    rows: Rows<R>,
}

impl<R: Read> SampleReader<R> {
    /// A reader over `input`; reads and checks the header.
    ///
    /// # Errors
    ///
    /// [`Error::BadCsvLine`] at line 1 for a wrong header.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::formats::recording::SampleReader;
    ///
    /// let file = "t_s,sensor,w,x,y,z\n0,a,1,0,0,0\n\n0.01,a,1,0,0,0\n0.02,a,1,0,0,0.7";
    /// let mut rows = SampleReader::new(file.as_bytes())?;
    /// let lines: Vec<usize> = rows.by_ref().map(|r| r.map(|s| s.line)).collect::<Result<_, _>>()?;
    /// assert_eq!(lines, [2, 4]); // the blank line 3 is counted
    /// assert_eq!(rows.torn_line(), Some(5)); // cut while written: dropped, not misread
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn new(input: R) -> Result<Self, Error> {
        Ok(Self {
            rows: Rows::new(input, &[&SAMPLES_HEADER, &SAMPLES_ACC_HEADER])?,
        })
    }

    /// The line dropped because the file ends inside it, once the end is
    /// reached.
    #[must_use]
    pub fn torn_line(&self) -> Option<usize> {
        self.rows.torn_line
    }

    /// Whether the file has accelerometer columns (`ax,ay,az`).
    #[must_use]
    pub fn has_acc(&self) -> bool {
        self.rows.header == 1
    }
}

impl<R: Read> Iterator for SampleReader<R> {
    type Item = Result<Sample, Error>;

    fn next(&mut self) -> Option<Self::Item> {
        let (line, record) = match self.rows.next_row() {
            Ok(Some(r)) => r,
            Ok(None) => return None,
            Err(e) => {
                self.rows.done = true;
                self.rows.ahead = None;
                return Some(Err(e));
            }
        };
        let num = |i: usize| finite_field(&record, i, line);
        let parsed = (|| {
            #[allow(clippy::cast_possible_truncation)]
            let q = Quat::from_xyzw(
                num(3)? as f32,
                num(4)? as f32,
                num(5)? as f32,
                num(2)? as f32,
            );
            // the crate's one rule: finite (in f32 too), unit, normalised
            let q = check_recorded_quat(q).map_err(|fault| {
                bad(
                    line,
                    format_args!("the quaternion w,x,y,z of {:?}: {fault}", &record[1]),
                )
            })?;
            #[allow(clippy::cast_possible_truncation)]
            let acc_sensor = if record.len() == SAMPLES_ACC_HEADER.len() {
                let a = Vec3::new(num(6)? as f32, num(7)? as f32, num(8)? as f32);
                if !a.is_finite() {
                    return Err(bad(
                        line,
                        "the accelerometer reading ax,ay,az is not finite in f32",
                    ));
                }
                Some(a)
            } else {
                None
            };
            if record[1].is_empty() {
                return Err(bad(line, "the sensor's name is empty"));
            }
            Ok(Sample {
                line,
                t_s: num(0)?,
                sensor: record[1].to_string(),
                glob_from_sensor: q,
                acc_sensor,
            })
        })();
        if parsed.is_err() {
            self.rows.done = true;
            self.rows.ahead = None;
        }
        Some(parsed)
    }
}

impl Recording {
    /// Checks that [`Recording::read_samples`] will read back what
    /// [`Recording::write_samples`] writes: distinct, non-empty sensor
    /// names; every frame with one finite sample per sensor; finite times,
    /// each later than the one before.
    ///
    /// # Errors
    ///
    /// [`Error::BadCsvLine`] naming the line the bad value would have been
    /// written on.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Error, Quat, formats::recording::Recording};
    ///
    /// let r = Recording { sensors: vec!["a".into()], frames: vec![(0.0, vec![])], ..Recording::default() };
    /// assert!(matches!(r.check(), Err(Error::BadCsvLine { line: 2, .. })));
    /// ```
    pub fn check(&self) -> Result<(), Error> {
        let mut seen: HashMap<&str, ()> = HashMap::new();
        for name in &self.sensors {
            if name.is_empty() || seen.insert(name.as_str(), ()).is_some() {
                return Err(bad(
                    1,
                    format_args!("sensor name {name:?} is empty or repeated"),
                ));
            }
        }
        let n = self.sensors.len().max(1);
        let mut previous: Option<f64> = None;
        for (k, (t, frame)) in self.frames.iter().enumerate() {
            let line = 2 + k * n;
            if frame.len() != self.sensors.len() {
                return Err(bad(
                    line,
                    format_args!(
                        "the frame at {t} has {} samples for {} sensors",
                        frame.len(),
                        self.sensors.len()
                    ),
                ));
            }
            if let Some((i, reason)) = frame_fault(
                &self.sensors,
                *t,
                previous,
                frame.iter().copied().enumerate(),
            ) {
                return Err(bad(line + i, reason));
            }
            if let Some(acc) = self.acc.get(k)
                && let Some(i) = (acc.len() != frame.len())
                    .then_some(0)
                    .or_else(|| acc.iter().position(|a| !a.is_finite()))
            {
                return Err(bad(
                    line + i,
                    format_args!(
                        "the accelerometer readings of the frame at {t} are not one finite vector per sensor"
                    ),
                ));
            }
            previous = Some(*t);
        }
        if !self.acc.is_empty() && self.acc.len() != self.frames.len() {
            return Err(bad(
                2 + self.frames.len().min(self.acc.len()) * n,
                format_args!(
                    "{} frames of accelerometer readings for {} frames",
                    self.acc.len(),
                    self.frames.len()
                ),
            ));
        }
        Ok(())
    }

    /// Writes the samples, `t_s,sensor,w,x,y,z` (then `ax,ay,az` where the
    /// recording has accelerometer readings), after [`Recording::check`]:
    /// it writes nothing its reader would refuse.
    ///
    /// # Errors
    ///
    /// Whatever [`Recording::check`] refuses (nothing is written then);
    /// [`Error::Io`] if writing fails.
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
    pub fn write_samples(&self, out: impl Write) -> Result<(), Error> {
        self.check()?;
        let mut w = csv::Writer::from_writer(out);
        if self.acc.is_empty() {
            w.write_record(SAMPLES_HEADER).map_err(csv_io)?;
        } else {
            w.write_record(SAMPLES_ACC_HEADER).map_err(csv_io)?;
        }
        for (k, (t, frame)) in self.frames.iter().enumerate() {
            for (i, (name, q)) in self.sensors.iter().zip(frame).enumerate() {
                let acc = self.acc.get(k).map(|a| a[i]);
                write_sample(&mut w, *t, name, *q, acc)?;
            }
        }
        w.flush().map_err(|e| io(&e))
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
    /// use mimu_calib::{Phase, formats::recording::{PhaseMark, Recording}};
    ///
    /// let r = Recording { phases: vec![PhaseMark { phase: Some(Phase::NPose), start_s: 0.0, end_s: 2.0 }], ..Recording::default() };
    /// let mut csv = Vec::new();
    /// r.write_phases(&mut csv)?;
    /// assert_eq!(String::from_utf8(csv).expect("text"), "t_start_s,t_end_s,phase\n0,2,npose\n");
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn write_phases(&self, out: impl Write) -> Result<(), Error> {
        let mut w = csv::Writer::from_writer(out);
        w.write_record(PHASES_HEADER).map_err(csv_io)?;
        for m in &self.phases {
            write_phase(&mut w, m)?;
        }
        w.flush().map_err(|e| io(&e))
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
    /// use mimu_calib::{Error, formats::recording::Recording};
    ///
    /// let r = Recording::read_samples("t_s,sensor,w,x,y,z\n0,a,1,0,0,0\n0.01,a,1,0,0,0\n".as_bytes())?;
    /// assert_eq!((r.sensors.len(), r.frames.len()), (1, 2));
    /// let bad = Recording::read_samples("t_s,sensor,w,x,y,z\n0,a,1,0,zero,0\n".as_bytes());
    /// assert!(matches!(bad, Err(Error::BadCsvLine { line: 2, .. })));
    /// # Ok::<(), Error>(())
    /// ```
    pub fn read_samples(input: impl Read) -> Result<Self, Error> {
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
    pub fn read_samples_with(input: impl Read, incomplete: Incomplete) -> Result<Self, Error> {
        let drop = incomplete == Incomplete::Drop;
        let mut rec = Self::default();
        let mut rows = SampleReader::new(input)?;
        let mut index: HashMap<String, usize> = HashMap::new();
        // Frames being read: their time, samples and last line. Refusing,
        // one is held; dropping, all are (a later name may complete none).
        let mut held: Vec<Held> = Vec::new();
        let mut first_frame = true;
        for row in rows.by_ref() {
            let Sample {
                line,
                t_s: t,
                sensor: name,
                glob_from_sensor: q,
                acc_sensor,
            } = row?;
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
            if slots[i].replace((q, acc_sensor)).is_some() {
                return Err(bad(line, format_args!("sensor {name:?} twice at time {t}")));
            }
        }
        rec.torn_line = rows.torn_line();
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
        Ok(rec)
    }

    /// Reads a samples file whose sensors each have their own timestamps
    /// (as x-IMU3 exports and many loggers write them) onto one clock:
    /// frames at `rate_hz` from the time every sensor has begun to the time
    /// the first one ends, each sensor resampled with the live path's rules
    /// ([`Resampler`](crate::live::assembly::Resampler): slerp between
    /// neighbours at most `options.max_gap_s` apart, no value across a
    /// longer gap). A frame in which a sensor has no value is dropped and
    /// counted in [`Recording::dropped_frames`]. Sensors are in the order
    /// they first appear; `capacity` is not used (the whole file is kept).
    ///
    /// # Errors
    ///
    /// [`Error::BadCsvLine`] naming the line for a malformed row or a
    /// sensor's sample repeated at the same time (line 1 for a rate that is
    /// not positive and finite); [`Error::Io`].
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::live::{assembly::ResampleOptions, recording::Recording};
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
    ) -> Result<Self, Error> {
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
        let mut acc: Vec<Vec<(f64, Vec3)>> = Vec::new();
        let mut rows = SampleReader::new(input)?;
        for row in rows.by_ref() {
            let Sample {
                line,
                t_s,
                sensor,
                glob_from_sensor,
                acc_sensor,
            } = row?;
            let i = match index.get(&sensor) {
                Some(&i) => i,
                None => {
                    index.insert(sensor.clone(), streams.len());
                    rec.sensors.push(sensor.clone());
                    streams.push(Resampler::new(options));
                    acc.push(Vec::new());
                    streams.len() - 1
                }
            };
            if let Some(a) = acc_sensor {
                acc[i].push((t_s * 1e6, a));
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
        rec.torn_line = rows.torn_line();
        if !rows.has_acc() {
            acc.clear();
        }
        rec.resample_into_frames(&streams, &mut acc, rate_hz, 0.0)?;
        Ok(rec)
    }

    /// Frames at `rate_hz` from every sensor's resampler (their clock in
    /// microseconds), from the time all have begun to the time the first
    /// ends; frame times in seconds from `t0_us`. A frame in which a sensor
    /// has no value is dropped and counted. `acc` is empty, or every
    /// sensor's accelerometer readings (time in microseconds, any order):
    /// each is interpolated linearly between the readings either side of
    /// the frame's time (the orientation's neighbours, so within its gap
    /// rule).
    ///
    /// The work is bounded by the input's size: a span that would make more
    /// than [`MAX_FRAMES_PER_SAMPLE`] frames per sample read (plus 100 000)
    /// is refused with [`Error::SpanTooLong`], before any frame is made.
    pub(crate) fn resample_into_frames(
        &mut self,
        streams: &[crate::math::resample::Resampler],
        acc: &mut [Vec<(f64, Vec3)>],
        rate_hz: f64,
        t0_us: f64,
    ) -> Result<(), Error> {
        for a in acc.iter_mut() {
            a.sort_by(|p, q| p.0.total_cmp(&q.0));
        }
        let with_acc = !acc.is_empty() && acc.iter().all(|a| !a.is_empty());
        use crate::math::resample::Resampler;
        let start = streams
            .iter()
            .filter_map(Resampler::oldest_us)
            .fold(f64::MIN, f64::max);
        let end = streams
            .iter()
            .filter_map(Resampler::newest_us)
            .fold(f64::MAX, f64::min);
        let period_us = 1e6 / rate_hz;
        if streams.is_empty() || streams.iter().any(Resampler::is_empty) || !(end >= start) {
            return Ok(());
        }
        let samples: usize = streams.iter().map(Resampler::len).sum();
        let frames = ((end - start) / period_us).floor() + 1.0;
        #[allow(clippy::cast_precision_loss)]
        let limit = (samples as f64) * MAX_FRAMES_PER_SAMPLE + 100_000.0;
        if !(frames <= limit) {
            return Err(Error::SpanTooLong {
                span_s: (end - start) / 1e6,
                rate_hz,
                frames,
                samples,
            });
        }
        let mut frame = alloc::vec![Quat::IDENTITY; streams.len()];
        #[allow(clippy::cast_precision_loss)]
        for k in 0u64.. {
            let t = start + k as f64 * period_us;
            if streams.is_empty() || !(t <= end) {
                break;
            }
            let mut complete = true;
            for (slot, s) in frame.iter_mut().zip(streams) {
                match s.at(t) {
                    Some(q) => *slot = q,
                    None => complete = false,
                }
            }
            if complete {
                self.frames.push(((t - t0_us) / 1e6, frame.clone()));
                if with_acc {
                    self.acc.push(acc.iter().map(|a| lerp_at(a, t)).collect());
                }
            } else {
                self.dropped_frames += 1;
            }
        }
        Ok(())
    }

    /// Adds a frame being read (its accelerometer readings too, where the
    /// file has them).
    fn push_frame(&mut self, (t, slots, line): Held) -> Result<(), Error> {
        let mut frame = Vec::with_capacity(self.sensors.len());
        let mut acc = Vec::new();
        for (i, name) in self.sensors.iter().enumerate() {
            match slots.get(i).copied().flatten() {
                Some((q, a)) => {
                    frame.push(q);
                    acc.extend(a);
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
        if !acc.is_empty() {
            self.acc.push(acc);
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
    /// use mimu_calib::{Phase, formats::recording::Recording};
    ///
    /// let mut r = Recording::default();
    /// r.read_phases("t_start_s,t_end_s,phase\n0,2,npose\n2,3.5,raise\n".as_bytes())?;
    /// assert_eq!(r.phases[1].phase, Some(Phase::Raise));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn read_phases(&mut self, input: impl Read) -> Result<(), Error> {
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
        }
        self.phases = phases;
        Ok(())
    }

    /// Feeds the recorded phases' frames into `calibrator`: calibrate
    /// again offline. Sensors are matched by name, in whatever order each
    /// side has them. Where the recording has accelerometer readings, they
    /// go in too ([`Calibrator::push_with_acc`]), so that the world's up is
    /// checked against gravity.
    ///
    /// # Errors
    ///
    /// [`Error::SensorsMismatch`] (both lists) unless the recording has
    /// exactly the calibrator's sensors; whatever [`Calibrator::push`]
    /// refuses.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{CalibrationOptions, Calibrator, Method, Phase, Quat, Role, Vec3};
    /// use mimu_calib::formats::recording::{PhaseMark, Recording};
    ///
    /// let r = Recording {
    ///     sensors: vec!["pelvis".into()],
    ///     frames: (0..10).map(|k| (f64::from(k) * 0.01, vec![Quat::IDENTITY])).collect(),
    ///     phases: vec![PhaseMark { phase: Some(Phase::NPose), start_s: 0.0, end_s: 1.0 }],
    ///     ..Recording::default()
    /// };
    /// let mut cal = Calibrator::new(Vec3::Z, CalibrationOptions::default());
    /// cal.add_sensor("pelvis", Role::Reference)?;
    /// r.replay_into(&mut cal)?;
    /// assert_eq!(cal.frames_in(Phase::NPose), 10);
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn replay_into(&self, calibrator: &mut Calibrator) -> Result<(), Error> {
        let expected: Vec<&str> = calibrator.sensor_names().collect();
        let order = self.order_of(&expected)?;
        let (mut frame, mut acc_frame) = (Vec::with_capacity(order.len()), Vec::new());
        for mark in &self.phases {
            let Some(phase) = mark.phase else { continue };
            calibrator.begin(phase);
            for (k, (t, recorded)) in self.frames.iter().enumerate() {
                if *t >= mark.start_s && *t < mark.end_s {
                    frame.clear();
                    frame.extend(order.iter().map(|&i| recorded[i]));
                    if let Some(acc) = self.acc.get(k) {
                        acc_frame.clear();
                        acc_frame.extend(order.iter().map(|&i| acc[i]));
                        calibrator.push_with_acc(&frame, &acc_frame)?;
                    } else {
                        calibrator.push(&frame)?;
                    }
                }
            }
        }
        Ok(())
    }

    /// This recording with its sensors in `calibration`'s order, matched
    /// by name: what [`Calibration::apply`](crate::Calibration::apply)
    /// takes, frame by frame. The accelerometer readings, phases and counts
    /// come along.
    ///
    /// # Errors
    ///
    /// [`Error::SensorsMismatch`], with both lists, unless the recording
    /// has exactly the calibration's sensors (in any order).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Calibration, Error, Quat, Role, Vec3, formats::recording::Recording};
    ///
    /// let i = Quat::IDENTITY;
    /// let offsets = [("pelvis", Role::Reference, i, i), ("r_thigh", Role::Segment, i, i)];
    /// let cal = Calibration::from_offsets(Vec3::Y, i, "pelvis", &offsets)?;
    /// let a = Quat::from_rotation_x(0.5);
    /// let r = Recording { sensors: vec!["r_thigh".into(), "pelvis".into()], frames: vec![(0.0, vec![a, Quat::IDENTITY])], ..Recording::default() };
    /// assert_eq!(r.matched_to(&cal)?.frames[0].1, [Quat::IDENTITY, a]);
    /// let other = Recording { sensors: vec!["pelvis".into(), "l_thigh".into()], ..Recording::default() };
    /// assert!(matches!(other.matched_to(&cal), Err(Error::SensorsMismatch { .. })));
    /// # Ok::<(), Error>(())
    /// ```
    pub fn matched_to(&self, calibration: &crate::Calibration) -> Result<Recording, Error> {
        let names: Vec<&str> = calibration
            .sensors()
            .iter()
            .map(|s| s.name.as_str())
            .collect();
        let order = self.order_of(&names)?;
        let pick = |v: &Vec<Quat>| order.iter().map(|&i| v[i]).collect::<Vec<_>>();
        Ok(Recording {
            sensors: names.iter().map(|n| (*n).to_string()).collect(),
            frames: self.frames.iter().map(|(t, f)| (*t, pick(f))).collect(),
            acc: self
                .acc
                .iter()
                .map(|a| order.iter().map(|&i| a[i]).collect())
                .collect(),
            phases: self.phases.clone(),
            torn_line: self.torn_line,
            dropped_frames: self.dropped_frames,
        })
    }

    /// Where each of `expected` is in this recording's frames.
    ///
    /// # Errors
    ///
    /// [`Error::SensorsMismatch`] unless the recording has exactly the
    /// `expected` names (in any order).
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::{Error, formats::recording::Recording};
    ///
    /// let r = Recording { sensors: vec!["b".into(), "a".into()], ..Recording::default() };
    /// assert_eq!(r.order_of(&["a", "b"])?, [1, 0]);
    /// assert!(matches!(r.order_of(&["a", "c"]), Err(Error::SensorsMismatch { .. })));
    /// # Ok::<(), Error>(())
    /// ```
    pub fn order_of(&self, expected: &[&str]) -> Result<Vec<usize>, Error> {
        let index: HashMap<&str, usize> = self
            .sensors
            .iter()
            .enumerate()
            .map(|(i, s)| (s.as_str(), i))
            .collect();
        let mismatch = || Error::SensorsMismatch {
            expected: expected.iter().map(|s| (*s).to_string()).collect(),
            got: self.sensors.clone(),
        };
        if expected.len() != self.sensors.len() {
            return Err(mismatch());
        }
        expected
            .iter()
            .map(|name| index.get(name).copied().ok_or_else(mismatch))
            .collect()
    }
}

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
    /// [`Error::BadCsvLine`] (line 1) for empty or repeated names;
    /// [`Error::Io`] if a file cannot be made.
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
    /// let mut back = Recording::read_samples(std::fs::File::open(&path).map_err(|e| mimu_calib::Error::Io { reason: e.to_string() })?)?;
    /// assert_eq!((back.sensors.len(), back.frames.len(), back.torn_line), (2, 2, None));
    /// # let _ = std::fs::remove_file(&path); let _ = std::fs::remove_file(Recorder::phases_path(&path));
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn create(
        path: impl AsRef<std::path::Path>,
        sensors: &[impl AsRef<str>],
    ) -> Result<Self, Error> {
        let path = path.as_ref();
        let sensors: Vec<String> = sensors.iter().map(|s| s.as_ref().to_string()).collect();
        Recording {
            sensors: sensors.clone(),
            ..Recording::default()
        }
        .check()?;
        let open = |p: &std::path::Path| std::fs::File::create(p).map_err(|e| io(&e));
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
    /// [`Error::WrongLength`] for slices not one per sensor;
    /// [`Error::BadCsvLine`] for a time not after the last frame's or a
    /// sample that is not finite (nothing is written then);
    /// [`Error::Io`] if writing fails.
    ///
    /// # Example
    ///
    /// See [`Recorder::create`].
    pub fn frame(
        &mut self,
        t_s: f64,
        glob_from_sensor: &[Quat],
        present: &[bool],
    ) -> Result<(), Error> {
        for len in [glob_from_sensor.len(), present.len()] {
            if len != self.sensors.len() {
                return Err(Error::WrongLength {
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
            self.samples.flush().map_err(|e| io(&e))?;
            self.flushed_t = Some(t_s);
        }
        Ok(())
    }

    /// Writes a phase mark; flushes and syncs both files.
    ///
    /// # Errors
    ///
    /// [`Error::Io`] if writing or syncing fails.
    ///
    /// # Example
    ///
    /// See [`Recorder::create`].
    pub fn mark(&mut self, mark: PhaseMark) -> Result<(), Error> {
        write_phase(&mut self.phases, &mark)?;
        self.sync()
    }

    fn sync(&mut self) -> Result<(), Error> {
        self.samples.flush().map_err(|e| io(&e))?;
        self.phases.flush().map_err(|e| io(&e))?;
        self.samples.get_ref().sync_data().map_err(|e| io(&e))?;
        self.phases.get_ref().sync_data().map_err(|e| io(&e))?;
        self.flushed_t = self.last_t.or(self.flushed_t);
        Ok(())
    }

    /// Flushes and syncs both files, and closes them.
    ///
    /// # Errors
    ///
    /// [`Error::Io`] if flushing or syncing fails.
    ///
    /// # Example
    ///
    /// See [`Recorder::create`].
    pub fn finish(mut self) -> Result<(), Error> {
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
