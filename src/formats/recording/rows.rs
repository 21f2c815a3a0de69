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

/// The column groups a samples file may have after `t_s,sensor`, in their
/// order: the orientation, then the accelerometer, gyroscope and
/// magnetometer.
pub(crate) const GROUPS: [&[&str]; 4] = [
    &["w", "x", "y", "z"],
    &["ax", "ay", "az"],
    &["gx", "gy", "gz"],
    &["mx", "my", "mz"],
];

/// Which groups of [`GROUPS`] a samples file has, and where each starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(crate) struct Layout {
    /// Each group's first column, where the file has it.
    pub(crate) at: [Option<usize>; 4],
    /// The number of columns.
    pub(crate) width: usize,
}

impl Layout {
    /// The layout of a header `t_s,sensor` then any of [`GROUPS`] (at
    /// least one), in their order; `None` for any other.
    pub(crate) fn of(header: &csv::StringRecord) -> Option<Self> {
        let names: Vec<&str> = header.iter().collect();
        let (head, mut rest) = names.split_at_checked(2)?;
        if head != ["t_s", "sensor"] {
            return None;
        }
        let mut layout = Self::default();
        let mut column = 2;
        for (slot, group) in layout.at.iter_mut().zip(GROUPS) {
            if let Some(tail) = rest.strip_prefix(group) {
                *slot = Some(column);
                column += group.len();
                rest = tail;
            }
        }
        (rest.is_empty() && column > 2).then_some(Self {
            width: column,
            ..layout
        })
    }

    /// The layout with the groups `has` (orientation, acc, gyr, mag).
    pub(crate) fn with(has: [bool; 4]) -> Self {
        let mut layout = Self::default();
        let mut column = 2;
        for ((slot, group), has) in layout.at.iter_mut().zip(GROUPS).zip(has) {
            if has {
                *slot = Some(column);
                column += group.len();
            }
        }
        layout.width = column;
        layout
    }

    /// Its header.
    pub(crate) fn header(&self) -> Vec<&'static str> {
        let mut names = std::vec!["t_s", "sensor"];
        for (at, group) in self.at.iter().zip(GROUPS) {
            if at.is_some() {
                names.extend_from_slice(group);
            }
        }
        names
    }

    /// Whether it has the orientation group.
    pub(crate) fn has_orientation(&self) -> bool {
        self.at[0].is_some()
    }

    /// Whether it has group `g` of the raw ones (0 acc, 1 gyr, 2 mag).
    pub(crate) fn has_raw(&self, g: usize) -> bool {
        self.at[1 + g].is_some()
    }
}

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

    /// Rows after the header, which must be one of `headers`.
    pub(crate) fn new(input: R, headers: &[&[&str]]) -> Result<Self, FileError> {
        let describe = || {
            let names: Vec<String> = headers.iter().map(|h| h.join(",")).collect();
            std::format!("the header is not {}", names.join(" or "))
        };
        Self::new_with(input, describe, |first| {
            headers
                .iter()
                .find(|h| first.iter().eq(h.iter().copied()))
                .map(|h| h.len())
        })
    }

    /// Rows after the header that `accept` takes (giving the rows' width);
    /// `refused` says what it should have been.
    pub(crate) fn new_with(
        input: R,
        refused: impl FnOnce() -> String,
        accept: impl FnOnce(&csv::StringRecord) -> Option<usize>,
    ) -> Result<Self, FileError> {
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
            Ok(true) => accept(&first),
            Ok(false) => None,
            Err(e) => return Err(bad(1, e)),
        };
        let Some(width) = header else {
            return Err(bad(1, refused()));
        };
        let mut rows = Self {
            reader,
            width,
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
    /// The recorded orientation, `glob_from_sensor`, in a file with the
    /// `w,x,y,z` columns: checked by the crate's rule (finite, norm within
    /// [`NORM_TOLERANCE`](crate::rotation::NORM_TOLERANCE) of 1) and
    /// normalised, with the sign it was written with. `None` in a file of
    /// raw samples only, or a row whose four fields are empty.
    pub glob_from_sensor: Option<Quat>,
    /// The accelerometer's reading in the sensor's frame (`ax,ay,az`,
    /// m/s^2, specific force: +9.81 upward at rest).
    pub acc_sensor: Option<Vec3>,
    /// The gyroscope's angular rate in the sensor's frame (`gx,gy,gz`,
    /// rad/s).
    pub gyr_rad_s: Option<Vec3>,
    /// The magnetometer's field in the sensor's frame (`mx,my,mz`, any
    /// unit).
    pub mag_sensor: Option<Vec3>,
}

/// The rows of a samples file, one at a time, in constant memory: for
/// files too large to hold, or to read while they are written.
///
/// The header is `t_s,sensor`, then any of the groups `w,x,y,z` (the
/// orientation), `ax,ay,az` (accelerometer, m/s^2), `gx,gy,gz` (gyroscope,
/// rad/s), `mx,my,mz` (magnetometer, any unit), in that order, at least
/// one. Each row's fields are checked: numbers, finite (in `f32` too), the
/// quaternion unit by the crate's rule and normalised. A group whose
/// fields are all empty is a sample without it (a magnetometer slower than
/// the rest); in a file with the orientation and raw groups, a row of the
/// orientation alone (six fields) is one too. Frames are not assembled
/// ([`Recording::read_samples`](crate::formats::recording::Recording::read_samples) does that).
pub struct SampleReader<R: Read> {
    rows: Rows<R>,
    layout: Layout,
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
    ///
    /// // raw samples only: no orientation, the magnetometer in one row of two
    /// let raw = "t_s,sensor,ax,ay,az,gx,gy,gz,mx,my,mz\n0,a,0,0,9.8,0,0,0.1,20,0,-40\n0.01,a,0,0,9.8,0,0,0.1,,,\n";
    /// let rows: Vec<_> = SampleReader::new(raw.as_bytes())?.collect::<Result<_, _>>()?;
    /// assert_eq!(rows[0].glob_from_sensor, None);
    /// assert_eq!(rows[0].gyr_rad_s, Some(mimu_calib::Vec3::new(0.0, 0.0, 0.1)));
    /// assert!(rows[0].mag_sensor.is_some() && rows[1].mag_sensor.is_none());
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    pub fn new(input: R) -> Result<Self, FileError> {
        let mut layout = None;
        let refused = || {
            std::format!(
                "the header is not t_s,sensor then any of w,x,y,z / ax,ay,az / gx,gy,gz / \
                 mx,my,mz, in that order ({})",
                SAMPLES_ACC_HEADER.join(",")
            )
        };
        let mut rows = Rows::new_with(input, refused, |first| {
            layout = Layout::of(first);
            layout.map(|l| l.width)
        })?;
        let layout = layout.unwrap_or_default();
        // with raw columns, a sample may be the orientation alone (a
        // tracker's first rotations, before its first acceleration)
        if layout.has_orientation() && layout.width > SAMPLES_HEADER.len() {
            rows.narrow = Some(SAMPLES_HEADER.len());
        }
        Ok(Self { rows, layout })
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
        self.layout.has_raw(0)
    }

    /// Whether the file has gyroscope columns (`gx,gy,gz`).
    #[must_use]
    pub fn has_gyr(&self) -> bool {
        self.layout.has_raw(1)
    }

    /// Whether the file has magnetometer columns (`mx,my,mz`).
    #[must_use]
    pub fn has_mag(&self) -> bool {
        self.layout.has_raw(2)
    }

    /// Whether the file has orientation columns (`w,x,y,z`).
    #[must_use]
    pub fn has_orientation(&self) -> bool {
        self.layout.has_orientation()
    }

    /// Its groups.
    pub(crate) fn layout(&self) -> Layout {
        self.layout
    }

    /// Row `record` (on `line`) as a sample.
    fn parse(&self, line: usize, record: &csv::StringRecord) -> Result<Sample, FileError> {
        let num = |i: usize| finite_field(record, i, line);
        // a group whose fields are all empty (or beyond a narrow row) is absent
        let present = |at: Option<usize>, n: usize| {
            at.filter(|&a| (a..a + n).any(|i| record.get(i).is_some_and(|f| !f.trim().is_empty())))
        };
        #[allow(clippy::cast_possible_truncation)]
        let glob_from_sensor = match present(self.layout.at[0], 4) {
            Some(a) => {
                let q = Quat::from_xyzw(
                    num(a + 1)? as f32,
                    num(a + 2)? as f32,
                    num(a + 3)? as f32,
                    num(a)? as f32,
                );
                // the crate's one rule: finite (in f32 too), unit, normalised
                Some(check_recorded_quat(q).map_err(|fault| {
                    bad(
                        line,
                        format_args!("the quaternion w,x,y,z of {:?}: {fault}", &record[1]),
                    )
                })?)
            }
            None => None,
        };
        let mut raw = [None; 3];
        for (g, slot) in raw.iter_mut().enumerate() {
            if let Some(a) = present(self.layout.at[1 + g], 3) {
                #[allow(clippy::cast_possible_truncation)]
                let v = Vec3::new(num(a)? as f32, num(a + 1)? as f32, num(a + 2)? as f32);
                if !v.is_finite() {
                    let names = GROUPS[1 + g].join(",");
                    return Err(bad(
                        line,
                        format_args!("the reading {names} is not finite in f32"),
                    ));
                }
                *slot = Some(v);
            }
        }
        if record[1].is_empty() {
            return Err(bad(line, "the sensor's name is empty"));
        }
        Ok(Sample {
            line,
            t_s: num(0)?,
            sensor: record[1].to_string(),
            glob_from_sensor,
            acc_sensor: raw[0],
            gyr_rad_s: raw[1],
            mag_sensor: raw[2],
        })
    }
}

impl<R: Read> Iterator for SampleReader<R> {
    type Item = Result<Sample, FileError>;

    fn next(&mut self) -> Option<Self::Item> {
        let parsed = match self.rows.next_row() {
            Ok(Some((line, record))) => self.parse(line, &record),
            Ok(None) => return None,
            Err(e) => Err(e),
        };
        if parsed.is_err() {
            self.rows.done = true;
            self.rows.ahead = None;
        }
        Some(parsed)
    }
}
