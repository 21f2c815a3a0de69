//! CSV rows after a checked header, each with its file line, and the
//! samples file's rows one at a time ([`SampleReader`]): a torn last
//! line is dropped, never misread.

use std::io::Read;
use std::string::{String, ToString};
use std::vec::Vec;

use glam::{Quat, Vec3};

use crate::formats::FileError;
use crate::math::rotation::check_recorded_quat;

/// The samples file's header, without and with accelerations.
pub(crate) const SAMPLES_HEADER: [&str; 6] = ["t_s", "sensor", "w", "x", "y", "z"];
pub(crate) const SAMPLES_ACC_HEADER: [&str; 9] =
    ["t_s", "sensor", "w", "x", "y", "z", "ax", "ay", "az"];

pub(crate) use crate::formats::error::bad_line as bad;

/// Remembers the last byte read, so that a file ending inside a line
/// shows, and where the newlines are in what the CSV reader has read ahead
/// (at most its buffer), so that rows get their file lines.
pub(crate) struct TailCheck<R> {
    pub(crate) inner: R,
    pub(crate) last: Option<u8>,
    pub(crate) read: u64,
    pub(crate) newlines: std::collections::VecDeque<u64>,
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
pub(crate) struct Rows<R: Read> {
    pub(crate) reader: csv::Reader<TailCheck<R>>,
    /// Which of the headers offered the file has.
    pub(crate) header: usize,
    pub(crate) width: usize,
    /// A narrower row also taken (a sample without its accelerometer
    /// reading in a file with the columns).
    pub(crate) narrow: Option<usize>,
    pub(crate) ahead: Option<(usize, csv::StringRecord)>,
    pub(crate) torn_line: Option<usize>,
    pub(crate) done: bool,
    /// The file line at byte `line_at`: 1 + the newlines before it.
    pub(crate) line: usize,
    pub(crate) line_at: u64,
}

impl<R: Read> Rows<R> {
    /// Counts the newlines before byte `end` (offsets only grow); returns
    /// whether the byte before `end` is one.
    pub(crate) fn lines_to(&mut self, end: u64) -> bool {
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
    pub(crate) fn new(input: R, headers: &[&[&str]]) -> Result<Self, FileError> {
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
            narrow: None,
            ahead: None,
            torn_line: None,
            done: false,
            line: 1,
            line_at: 0,
        };
        rows.ahead = rows.read_one()?;
        Ok(rows)
    }

    pub(crate) fn read_one(&mut self) -> Result<Option<(usize, csv::StringRecord)>, FileError> {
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
    pub(crate) fn next_row(&mut self) -> Result<Option<(usize, csv::StringRecord)>, FileError> {
        let Some((line, record)) = self.ahead.take() else {
            return Ok(None);
        };
        self.ahead = self.read_one()?;
        if self.ahead.is_none() && self.reader.get_ref().last != Some(b'\n') {
            self.torn_line = Some(line);
            return Ok(None);
        }
        if record.len() != self.width && Some(record.len()) != self.narrow {
            return Err(bad(
                line,
                format_args!("{} fields, expected {}", record.len(), self.width),
            ));
        }
        Ok(Some((line, record)))
    }
}

/// Field `i` of `record` (on `line`) as a finite number.
pub(crate) fn finite_field(
    record: &csv::StringRecord,
    i: usize,
    line: usize,
) -> Result<f64, FileError> {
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
/// are checked (six, or nine, numbers, finite, the quaternion unit by the
/// crate's rule and normalised; under the `ax,ay,az` header a row of six
/// is a sample without its reading); frames are not assembled
/// ([`Recording::read_samples`](crate::formats::recording::Recording::read_samples) does that).
pub struct SampleReader<R: Read> {
    rows: Rows<R>,
}

impl<R: Read> SampleReader<R> {
    /// A reader over `input`; reads and checks the header.
    ///
    /// # Errors
    ///
    /// [`FileError::BadCsvLine`] at line 1 for a wrong header.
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
    pub fn new(input: R) -> Result<Self, FileError> {
        let mut rows = Rows::new(input, &[&SAMPLES_HEADER, &SAMPLES_ACC_HEADER])?;
        // with the accelerometer columns, a sample may lack its reading
        // (a tracker's first rotations, before its first acceleration)
        if rows.header == 1 {
            rows.narrow = Some(SAMPLES_HEADER.len());
        }
        Ok(Self { rows })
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
    type Item = Result<Sample, FileError>;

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
