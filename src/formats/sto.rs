//! OpenSim orientation tables (`.sto`, as OpenSense writes and reads
//! them): sensor orientations over time, one column per IMU, each cell a
//! quaternion `w,x,y,z` (`glob_from_sensor`, scalar first).
//!
//! ```text
//!                                       a name line (OpenSense leaves it empty)
//! DataRate=100.000000                   header: key=value lines
//! DataType=Quaternion
//! version=3
//! OpenSimVersion=4.1
//! endheader
//! time\tpelvis_imu\ttorso_imu ...       tab-separated: time, then one column per IMU
//! 0.01\t0.51,0.45,-0.66,0.31\t...       seconds, then w,x,y,z per IMU
//! ```
//!
//! The reader streams line by line, gives the file's line (1-based) in
//! every error, refuses a `DataType` other than `Quaternion`, and drops a
//! torn last line (a file cut while written), saying so in
//! [`Recording::torn_line`].

use std::io::{BufRead, Read};
use std::string::{String, ToString};
use std::vec::Vec;

use glam::Quat;

use crate::formats::FileError;
use crate::formats::recording::{Recording, repeated_name};
use crate::math::rotation::check_recorded_quat;

fn bad(line: usize, reason: impl ToString) -> FileError {
    FileError::BadCsvLine {
        line,
        reason: reason.to_string(),
    }
}

/// What a `.sto` file's header says.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StoHeader {
    /// The table's name (the first line; often empty).
    pub name: String,
    /// `DataRate`, Hz, if given.
    pub data_rate_hz: Option<f64>,
    /// Every `key=value` line, in order.
    pub entries: Vec<(String, String)>,
}

/// Reads an orientation table: the header, then every row as a frame of
/// the recording (sensors in column order, times in seconds).
///
/// # Errors
///
/// [`FileError::BadCsvLine`] naming the line for: no `endheader`, a
/// `DataType` other than `Quaternion`, a `DataRate` that is not a positive,
/// finite number, a column line that does not start with `time`, a column
/// without a name or with another's, a row of another width, a cell that
/// is not four numbers or not a quaternion by the crate's rule (finite,
/// unit; it is normalised), or a time that does not increase; [`FileError::Io`]
/// if reading fails.
///
/// # Example
///
/// ```
/// use mimu_calib::formats::sto::read_sto;
///
/// let file = "\nDataRate=100\nDataType=Quaternion\nendheader\ntime\tpelvis_imu\n0\t1,0,0,0\n0.01\t0.6,0.8,0,0\n";
/// let (header, r) = read_sto(file.as_bytes())?;
/// assert_eq!((header.data_rate_hz, r.sensors.len(), r.frames.len()), (Some(100.0), 1, 2));
/// assert_eq!(r.frames[1].1[0].x, 0.8); // w first in the file
/// # Ok::<(), mimu_calib::Error>(())
/// ```
pub fn read_sto(input: impl Read) -> Result<(StoHeader, Recording), FileError> {
    let mut reader = std::io::BufReader::new(input);
    let mut header = StoHeader::default();
    let mut text = String::new();
    let mut line = 0usize;
    // one line at a time, with whether it ended in a newline
    let mut next = |text: &mut String| -> Result<Option<bool>, FileError> {
        text.clear();
        let n = reader.read_line(text).map_err(FileError::from)?;
        if n == 0 {
            return Ok(None);
        }
        let whole = text.ends_with('\n');
        while text.ends_with('\n') || text.ends_with('\r') {
            text.pop();
        }
        Ok(Some(whole))
    };
    loop {
        line += 1;
        if next(&mut text)?.is_none() {
            return Err(bad(line, "no endheader line: not an OpenSim table"));
        }
        let l = text.trim();
        if l == "endheader" {
            break;
        }
        match l.split_once('=') {
            Some((k, v)) => {
                let (k, v) = (k.trim(), v.trim());
                if k == "DataRate" {
                    let rate: f64 = v
                        .parse()
                        .map_err(|_| bad(line, format_args!("DataRate {v:?} is not a number")))?;
                    if !(rate.is_finite() && rate > 0.0) {
                        return Err(bad(
                            line,
                            format_args!("DataRate {v} is not a positive, finite rate"),
                        ));
                    }
                    header.data_rate_hz = Some(rate);
                }
                if k == "DataType" && v != "Quaternion" {
                    return Err(bad(
                        line,
                        format_args!("DataType {v}: only Quaternion tables are orientations"),
                    ));
                }
                header.entries.push((k.to_string(), v.to_string()));
            }
            None if line == 1 => header.name = l.to_string(),
            None if l.is_empty() => {}
            None => {
                return Err(bad(
                    line,
                    format_args!(
                        "{l:?} is not a key=value header line, and no endheader came before it"
                    ),
                ));
            }
        }
    }
    line += 1;
    if next(&mut text)?.is_none() {
        return Err(bad(line, "no column line after endheader"));
    }
    let mut columns = text.split('\t');
    if columns.next().map(str::trim) != Some("time") {
        return Err(bad(line, "the column line does not start with time"));
    }
    let mut rec = Recording {
        sensors: columns.map(|c| c.trim().to_string()).collect(),
        ..Recording::default()
    };
    if let Some(k) = rec.sensors.iter().position(String::is_empty) {
        return Err(bad(line, format_args!("column {} has no name", k + 2)));
    }
    if let Some((j, k)) = repeated_name(rec.sensors.iter().map(String::as_str)) {
        return Err(bad(
            line,
            format_args!(
                "columns {} and {} are both {:?}",
                j + 2,
                k + 2,
                rec.sensors[k]
            ),
        ));
    }
    let n = rec.sensors.len();
    loop {
        line += 1;
        let Some(whole) = next(&mut text)? else {
            break;
        };
        if !whole {
            rec.torn_line = Some(line);
            break;
        }
        if text.trim().is_empty() {
            continue;
        }
        let cells: Vec<&str> = text.split('\t').collect();
        if cells.len() != n + 1 {
            return Err(bad(
                line,
                format_args!("{} cells, expected {}", cells.len(), n + 1),
            ));
        }
        let t: f64 = cells[0]
            .trim()
            .parse()
            .map_err(|_| bad(line, format_args!("time {:?} is not a number", cells[0])))?;
        if !t.is_finite() || rec.frames.last().is_some_and(|(last, _)| !(t > *last)) {
            return Err(bad(
                line,
                format_args!("time {t} is not finite or does not increase"),
            ));
        }
        let mut frame = Vec::with_capacity(n);
        for (cell, name) in cells[1..].iter().zip(&rec.sensors) {
            let v: Vec<f32> = cell
                .split(',')
                .filter_map(|x| x.trim().parse().ok())
                .collect();
            if v.len() != 4 || cell.split(',').count() != 4 {
                return Err(bad(line, format_args!("{name}: {cell:?} is not w,x,y,z")));
            }
            // the crate's one rule: finite, unit, then normalised
            let q = check_recorded_quat(Quat::from_xyzw(v[1], v[2], v[3], v[0]))
                .map_err(|fault| bad(line, format_args!("{name}: {cell:?}: {fault}")))?;
            frame.push(q);
        }
        rec.frames.push((t, frame));
    }
    Ok((header, rec))
}

/// Writes `recording` as an orientation table at `data_rate_hz`, as
/// OpenSense writes one (the layout in the [module docs](self)); after
/// [`Recording::check`], so nothing its reader refuses is written.
///
/// # Errors
///
/// Whatever [`Recording::check`] refuses (nothing is written then);
/// [`FileError::Io`] if `out` fails.
///
/// # Example
///
/// ```
/// use mimu_calib::{Quat, formats::sto::{read_sto, write_sto}, formats::recording::Recording};
///
/// let r = Recording { sensors: vec!["pelvis_imu".into()], frames: vec![(0.0, vec![Quat::IDENTITY])], ..Recording::default() };
/// let mut text = String::new();
/// write_sto(&mut text, &r, 100.0)?;
/// assert!(text.ends_with("time\tpelvis_imu\n0\t1,0,0,0\n"));
/// assert_eq!(read_sto(text.as_bytes())?.1, r);
/// # Ok::<(), mimu_calib::Error>(())
/// ```
pub fn write_sto(
    out: &mut impl core::fmt::Write,
    recording: &Recording,
    data_rate_hz: f64,
) -> Result<(), FileError> {
    use core::fmt::Write as _;
    recording.check()?;
    let io = FileError::from;
    let mut text = String::new();
    writeln!(text).map_err(io)?;
    writeln!(text, "DataRate={data_rate_hz:.6}").map_err(io)?;
    writeln!(text, "DataType=Quaternion").map_err(io)?;
    writeln!(text, "version=3").map_err(io)?;
    writeln!(text, "OpenSimVersion=4.1").map_err(io)?;
    writeln!(text, "endheader").map_err(io)?;
    text.push_str("time");
    for s in &recording.sensors {
        write!(text, "\t{s}").map_err(io)?;
    }
    text.push('\n');
    out.write_str(&text).map_err(io)?;
    for (t, frame) in &recording.frames {
        text.clear();
        write!(text, "{t}").map_err(io)?;
        for q in frame {
            write!(text, "\t{},{},{},{}", q.w, q.x, q.y, q.z).map_err(io)?;
        }
        text.push('\n');
        out.write_str(&text).map_err(io)?;
    }
    Ok(())
}
