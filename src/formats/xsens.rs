//! Xsens MT Manager text exports (feature `csv`): one file per sensor, as
//! OpenSense's example has them (`IMUData/*.txt`), combined into one
//! recording by their packet counters and a name per sensor; and, with the
//! feature `xml`, OpenSense's `myIMUMappings.xml`, which gives those names.
//!
//! ```text
//! // Update Rate: 100.0Hz                       comment lines: the rate is read
//! PacketCounter\tSampleTimeFine\t...\tMat[1][1]\tMat[2][1]\tMat[3][1]\tMat[1][2]\t...
//! 00472\t\t...\t-0.938789\t0.344369\t0.009194\t0.303103\t...
//! ```
//!
//! Columns are tab-separated, empty fields allowed. The orientation is
//! `glob_from_sensor`, from the quaternion columns `Quat_q0 .. Quat_q3`
//! (w x y z) or from the rotation matrix `Mat[r][c]` (row `r`, column `c`;
//! Xsens lists it column by column). Times come from the packet counter
//! (which wraps at 65536) and the rate.

use std::io::{BufRead, Read};
#[cfg(any(feature = "xml", all(feature = "fusion", feature = "csv")))]
use std::string::String;
use std::string::ToString;
use std::vec::Vec;

use glam::{Mat3, Quat, Vec3};

use crate::formats::FileError;
#[cfg(feature = "csv")]
use crate::formats::recording::Holds;
#[cfg(all(feature = "fusion", feature = "csv"))]
use crate::formats::recording::{OrientationSource, RawRow, fuse_rows};
use crate::formats::recording::{Recording, repeated_name};
use crate::math::rotation::{canonical, check_recorded_quat};

fn bad(line: usize, reason: impl ToString) -> FileError {
    FileError::BadCsvLine {
        line,
        reason: reason.to_string(),
    }
}

/// One sensor's text export.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct XsensText {
    /// The `// Update Rate: ...Hz` comment, if there is one.
    pub rate_hz: Option<f64>,
    /// Every row's packet counter, unwrapped (it counts on past 65535).
    pub packet_counter: Vec<u64>,
    /// Every row's `glob_from_sensor`; empty for a file of raw samples
    /// only (no orientation columns), whose orientations come from VQF
    /// ([`formats::open`](crate::formats::open::open)).
    pub glob_from_sensor: Vec<Quat>,
    /// Every row's specific force (`Acc_X`, `Acc_Y`, `Acc_Z`, m/s²), where
    /// the file has it.
    pub acc: Vec<Option<Vec3>>,
    /// Every row's angular rate (`Gyr_X`, `Gyr_Y`, `Gyr_Z`, rad/s), where
    /// the file has it.
    pub gyr: Vec<Option<Vec3>>,
    /// Every row's magnetic field (`Mag_X`, `Mag_Y`, `Mag_Z`, arbitrary
    /// units), where the file has it.
    pub mag: Vec<Option<Vec3>>,
}

/// Where a row's values are: its width, the counter, the orientation
/// (none for raw samples only), the accelerometer, gyroscope and
/// magnetometer.
type Layout = (usize, usize, Option<Columns>, [Option<[usize; 3]>; 3]);

/// Where the orientation is in a row.
enum Columns {
    Quat([usize; 4]),
    /// `Mat[r][c]` at `[r][c]` (0-based).
    Matrix([[usize; 3]; 3]),
}

/// Reads one sensor's text export.
///
/// # Errors
///
/// [`FileError::BadCsvLine`] naming the line for: no column line, no
/// `PacketCounter`, no orientation columns, a row of another width, a
/// number that does not parse, a quaternion that the crate's rule refuses
/// (not finite, or not unit; it is normalised), a matrix that is not a
/// rotation, a counter that goes back or is above 65535 (it has 16 bits),
/// an update rate that is not a positive, finite number; [`FileError::Io`] if
/// reading fails.
///
/// # Example
///
/// ```
/// use mimu_calib::formats::xsens::read_xsens_txt;
///
/// let file = "// Update Rate: 100.0Hz\nPacketCounter\tQuat_q0\tQuat_q1\tQuat_q2\tQuat_q3\n00001\t1\t0\t0\t0\n00002\t0.6\t0.8\t0\t0\n";
/// let x = read_xsens_txt(file.as_bytes())?;
/// assert_eq!((x.rate_hz, x.packet_counter.clone()), (Some(100.0), vec![1, 2]));
/// assert_eq!(x.glob_from_sensor[1].x, 0.8);
/// # Ok::<(), mimu_calib::Error>(())
/// ```
pub fn read_xsens_txt(input: impl Read) -> Result<XsensText, FileError> {
    let reader = std::io::BufReader::new(input);
    let mut out = XsensText::default();
    let mut columns: Option<Layout> = None;
    let mut last_raw: Option<u64> = None;
    let mut wraps = 0u64;
    for (k, text) in reader.lines().enumerate() {
        let line = k + 1;
        let text = text.map_err(FileError::from)?;
        let text = text.trim_end_matches('\r');
        if let Some(comment) = text.strip_prefix("//") {
            if let Some(rate) = comment.trim().strip_prefix("Update Rate:") {
                let text = rate.trim().trim_end_matches("Hz").trim();
                let rate: f64 = text.parse().map_err(|_| {
                    bad(
                        line,
                        std::format!("the update rate {text:?} is not a number"),
                    )
                })?;
                if !(rate.is_finite() && rate > 0.0) {
                    return Err(bad(
                        line,
                        std::format!("the update rate {text} Hz is not positive and finite"),
                    ));
                }
                out.rate_hz = Some(rate);
            }
            continue;
        }
        if text.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = text.split('\t').collect();
        let Some((width, counter, orientation, raw)) = &columns else {
            let at = |name: &str| fields.iter().position(|f| f.trim() == name);
            let counter =
                at("PacketCounter").ok_or_else(|| bad(line, "no PacketCounter column"))?;
            let quat = ["Quat_q0", "Quat_q1", "Quat_q2", "Quat_q3"].map(at);
            let triple = |names: [&str; 3]| match names.map(at) {
                [Some(x), Some(y), Some(z)] => Some([x, y, z]),
                _ => None,
            };
            let raw = [
                triple(["Acc_X", "Acc_Y", "Acc_Z"]),
                triple(["Gyr_X", "Gyr_Y", "Gyr_Z"]),
                triple(["Mag_X", "Mag_Y", "Mag_Z"]),
            ];
            let mut m = [[None; 3]; 3];
            for (r, row) in m.iter_mut().enumerate() {
                for (c, slot) in row.iter_mut().enumerate() {
                    *slot = at(&std::format!("Mat[{}][{}]", r + 1, c + 1));
                }
            }
            let orientation = if let [Some(w), Some(x), Some(y), Some(z)] = quat {
                Some(Columns::Quat([w, x, y, z]))
            } else if m.iter().flatten().all(Option::is_some) {
                Some(Columns::Matrix(
                    m.map(|row| row.map(Option::unwrap_or_default)),
                ))
            } else if raw[0].is_some() && raw[1].is_some() {
                // raw samples only: fused on opening
                None
            } else {
                return Err(bad(
                    line,
                    "no orientation columns (Quat_q0..Quat_q3 or Mat[r][c]) nor raw ones                      (Acc_X..Z with Gyr_X..Z)",
                ));
            };
            columns = Some((fields.len(), counter, orientation, raw));
            continue;
        };
        if fields.len() != *width {
            return Err(bad(
                line,
                std::format!("{} fields, expected {width}", fields.len()),
            ));
        }
        let number = |i: usize| -> Result<f32, FileError> {
            let f = fields[i].trim();
            let v: f32 = f.parse().map_err(|_| {
                bad(
                    line,
                    std::format!("field {} ({f:?}) is not a number", i + 1),
                )
            })?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(bad(line, std::format!("field {} is not finite", i + 1)))
            }
        };
        let count: u64 = fields[*counter]
            .trim()
            .parse()
            .map_err(|_| bad(line, "the PacketCounter is not a whole number"))?;
        if count > 65_535 {
            return Err(bad(
                line,
                std::format!("PacketCounter {count} is above 65535: not a 16-bit counter"),
            ));
        }
        // 16 bits that wrap: a step back of more than half the range is a wrap
        if let Some(last) = last_raw {
            if count < last && last - count > 32_768 {
                wraps += 1;
            } else if count <= last {
                return Err(bad(
                    line,
                    std::format!("PacketCounter {count} does not increase from {last}"),
                ));
            }
        }
        last_raw = Some(count);
        out.packet_counter.push(count + wraps * 65_536);
        let q = match orientation {
            None => None,
            Some(Columns::Quat([w, x, y, z])) => {
                let q = Quat::from_xyzw(number(*x)?, number(*y)?, number(*z)?, number(*w)?);
                // the crate's one rule: finite, unit, then normalised
                Some(check_recorded_quat(q).map_err(|fault| {
                    bad(line, std::format!("the quaternion Quat_q0..q3: {fault}"))
                })?)
            }
            Some(Columns::Matrix(m)) => {
                let mut cols = [Vec3::ZERO; 3];
                for (c, col) in cols.iter_mut().enumerate() {
                    *col = Vec3::new(number(m[0][c])?, number(m[1][c])?, number(m[2][c])?);
                }
                let mat = Mat3::from_cols(cols[0], cols[1], cols[2]);
                let orthonormal = (mat.transpose() * mat).abs_diff_eq(Mat3::IDENTITY, 1e-3);
                if !(orthonormal && mat.determinant() > 0.0) {
                    return Err(bad(line, "the rotation matrix is not a rotation"));
                }
                Some(Quat::from_mat3(&mat).normalize())
            }
        };
        out.glob_from_sensor.extend(q.map(canonical));
        let [acc, gyr, mag] = raw;
        for (out, at) in [&mut out.acc, &mut out.gyr, &mut out.mag]
            .into_iter()
            .zip([acc, gyr, mag])
        {
            out.push(match at {
                Some([x, y, z]) => Some(Vec3::new(number(*x)?, number(*y)?, number(*z)?)),
                None => None,
            });
        }
    }
    if columns.is_none() {
        return Err(bad(1, "no column line: not an Xsens text export"));
    }
    Ok(out)
}

/// One recording from several sensors' exports, each with its name: the
/// frames whose packet counter every sensor has (others dropped and
/// counted in [`Recording::dropped_frames`], as a ragged end is), times in
/// seconds from the first such counter at `rate_hz`.
///
/// # Errors
///
/// [`FileError::BadCsvLine`] (line 1) for a rate that is not positive and
/// finite, or no sensors; [`FileError::DuplicateSensor`] for a name given
/// twice (or empty); [`FileError::OrientationUnavailable`] for an export
/// without orientations (raw samples only, which [`formats::open`](crate::formats::open::open) fuses).
///
/// # Example
///
/// ```
/// use mimu_calib::formats::xsens::{combine, read_xsens_txt};
///
/// let a = "PacketCounter\tQuat_q0\tQuat_q1\tQuat_q2\tQuat_q3\n1\t1\t0\t0\t0\n2\t1\t0\t0\t0\n3\t1\t0\t0\t0\n";
/// let b = "PacketCounter\tQuat_q0\tQuat_q1\tQuat_q2\tQuat_q3\n1\t1\t0\t0\t0\n2\t1\t0\t0\t0\n";
/// let r = combine(&[("a", read_xsens_txt(a.as_bytes())?), ("b", read_xsens_txt(b.as_bytes())?)], 100.0)?;
/// assert_eq!((r.frames.len(), r.dropped_frames, r.frames[1].0), (2, 1, 0.01));
/// # Ok::<(), mimu_calib::Error>(())
/// ```
pub fn combine(sensors: &[(&str, XsensText)], rate_hz: f64) -> Result<Recording, FileError> {
    if !(rate_hz.is_finite() && rate_hz > 0.0) || sensors.is_empty() {
        return Err(bad(
            1,
            "no sensors, or a rate that is not positive and finite",
        ));
    }
    if let Some(k) = sensors
        .iter()
        .position(|(n, _)| n.is_empty())
        .or_else(|| repeated_name(sensors.iter().map(|(n, _)| *n)).map(|(_, k)| k))
    {
        return Err(FileError::DuplicateSensor {
            name: sensors[k].0.to_string(),
        });
    }
    if let Some((name, _)) = sensors
        .iter()
        .find(|(_, x)| x.glob_from_sensor.len() != x.packet_counter.len())
    {
        return Err(FileError::OrientationUnavailable {
            asked: "recorded".into(),
            reason: std::format!(
                "{name:?}'s export has no orientations (Quat_q0..q3 or Mat[r][c]), only raw \
                 samples: read it with the orientation vqf6d or vqf9d (formats::open)"
            ),
        });
    }
    let mut rec = Recording {
        sensors: sensors.iter().map(|(n, _)| (*n).to_string()).collect(),
        ..Recording::default()
    };
    // every file's counters are increasing: walk them together
    let mut at = std::vec![0usize; sensors.len()];
    let mut first = None;
    let all: std::collections::BTreeSet<u64> = sensors
        .iter()
        .flat_map(|(_, x)| x.packet_counter.iter().copied())
        .collect();
    // each group of readings only where every row of every file has it
    let with: [bool; 3] = core::array::from_fn(|g| {
        sensors
            .iter()
            .all(|(_, x)| groups(x)[g].iter().all(Option::is_some))
    });
    for counter in all {
        let mut frame = Vec::with_capacity(sensors.len());
        let mut raw: [Vec<Vec3>; 3] = Default::default();
        for (i, (_, x)) in sensors.iter().enumerate() {
            while at[i] < x.packet_counter.len() && x.packet_counter[at[i]] < counter {
                at[i] += 1;
            }
            if x.packet_counter.get(at[i]) == Some(&counter) {
                frame.push(x.glob_from_sensor[at[i]]);
                for (out, group) in raw.iter_mut().zip(groups(x)) {
                    out.extend(group.get(at[i]).copied().flatten());
                }
            }
        }
        if frame.len() == sensors.len() {
            let first = *first.get_or_insert(counter);
            #[allow(clippy::cast_precision_loss)]
            rec.frames.push(((counter - first) as f64 / rate_hz, frame));
            for ((out, group), with) in rec.raw_mut().into_iter().zip(raw).zip(with) {
                if with {
                    out.push(group);
                }
            }
        } else {
            rec.dropped_frames += 1;
        }
    }
    Ok(rec)
}

/// An export's raw groups: accelerometer, gyroscope, magnetometer.
fn groups(x: &XsensText) -> [&Vec<Option<Vec3>>; 3] {
    [&x.acc, &x.gyr, &x.mag]
}

/// What `files` hold, for the choice of their orientations: orientations
/// in every one, a gyroscope and accelerometer in every row, a
/// magnetometer in every row.
#[cfg(feature = "csv")]
pub(crate) fn holds(files: &[(&str, XsensText)]) -> Holds {
    let every = |g: fn(&XsensText) -> &Vec<Option<Vec3>>| {
        files.iter().all(|(_, x)| g(x).iter().all(Option::is_some))
    };
    Holds {
        orientation: files
            .iter()
            .all(|(_, x)| x.glob_from_sensor.len() == x.packet_counter.len()),
        gyr_and_acc: every(|x| &x.gyr) && every(|x| &x.acc),
        mag: every(|x| &x.mag),
    }
}

/// Fills `x`'s orientations from its raw samples with VQF, at the times
/// its packet counters give at `rate_hz`; the sentence of what the filter
/// did.
#[cfg(all(feature = "fusion", feature = "csv"))]
pub(crate) fn fuse_text(
    name: &str,
    x: &mut XsensText,
    rate_hz: f64,
    source: OrientationSource,
    options: &crate::fusion::FusionOptions,
) -> Result<String, FileError> {
    let first = x.packet_counter.first().copied().unwrap_or(0);
    #[allow(clippy::cast_precision_loss)]
    let rows: Vec<RawRow> = (0..x.packet_counter.len())
        .map(|k| {
            (
                (x.packet_counter[k] - first) as f64 / rate_hz,
                x.gyr[k],
                x.acc[k],
                x.mag[k],
            )
        })
        .collect();
    let counters = x.packet_counter.clone();
    let (quats, said) = fuse_rows(name, &rows, source, options, |k, reason| {
        bad(
            0,
            std::format!("PacketCounter {}: {reason}", counters.get(k).unwrap_or(&0)),
        )
    })?;
    x.glob_from_sensor = quats;
    Ok(said)
}

/// What OpenSense's `myIMUMappings.xml` says: the files' common prefix and
/// each sensor's id suffix with its name in the model.
#[cfg(feature = "xml")]
#[cfg_attr(docsrs, doc(cfg(feature = "xml")))]
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ImuMappings {
    /// `trial_prefix`: the files are `<prefix><suffix>.txt`.
    pub trial_prefix: String,
    /// Every `ExperimentalSensor`: its `name` (the file's suffix, e.g.
    /// `_00B42268`) and its `name_in_model` (e.g. `torso_imu`), in order.
    pub sensors: Vec<(String, String)>,
}

/// Reads OpenSense's `myIMUMappings.xml` (feature `xml`, with quick-xml).
///
/// # Errors
///
/// [`FileError::BadCsvLine`] naming the line for XML that does not parse, an
/// `ExperimentalSensor` without a `name` or a `name_in_model`, a sensor
/// or a `name_in_model` given twice, or no `trial_prefix`.
///
/// # Example
///
/// ```
/// use mimu_calib::formats::xsens::read_imu_mappings;
///
/// let xml = r#"<OpenSimDocument><XsensDataReaderSettings><trial_prefix>MT_01-</trial_prefix>
///   <ExperimentalSensors><ExperimentalSensor name="_00B42268"><name_in_model>torso_imu</name_in_model>
///   </ExperimentalSensor></ExperimentalSensors></XsensDataReaderSettings></OpenSimDocument>"#;
/// let m = read_imu_mappings(xml)?;
/// assert_eq!(m.trial_prefix, "MT_01-");
/// assert_eq!(m.sensors, [("_00B42268".to_string(), "torso_imu".to_string())]);
/// # Ok::<(), mimu_calib::Error>(())
/// ```
#[cfg(feature = "xml")]
#[cfg_attr(docsrs, doc(cfg(feature = "xml")))]
pub fn read_imu_mappings(xml: &str) -> Result<ImuMappings, FileError> {
    use quick_xml::events::Event;
    let line_at = |pos: u64| {
        let pos = usize::try_from(pos).unwrap_or(usize::MAX).min(xml.len());
        1 + xml.as_bytes()[..pos]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
    };
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut out = ImuMappings::default();
    let mut path: Vec<String> = Vec::new();
    let mut sensor: Option<(String, Option<String>, usize)> = None;
    let mut prefix = None;
    loop {
        let pos = reader.buffer_position();
        let event = reader.read_event().map_err(|e| {
            bad(
                line_at(reader.error_position()),
                std::format!("not XML: {e}"),
            )
        })?;
        match event {
            Event::Start(e) => {
                let name = String::from_utf8_lossy(e.local_name().as_ref()).into_owned();
                if name == "ExperimentalSensor" {
                    let id = e
                        .attributes()
                        .filter_map(Result::ok)
                        .find(|a| a.key.local_name().as_ref() == b"name")
                        .and_then(|a| {
                            a.normalized_value(quick_xml::XmlVersion::Implicit1_0)
                                .ok()
                                .map(std::borrow::Cow::into_owned)
                        })
                        .ok_or_else(|| bad(line_at(pos), "an ExperimentalSensor without a name"))?;
                    sensor = Some((id, None, line_at(pos)));
                }
                path.push(name);
            }
            Event::End(_) => {
                let closed = path.pop();
                if let Some((id, name, line)) =
                    sensor.take_if(|_| closed.as_deref() == Some("ExperimentalSensor"))
                {
                    let name = name.ok_or_else(|| {
                        bad(line, std::format!("sensor {id:?} has no name_in_model"))
                    })?;
                    if let Some((other, _)) =
                        out.sensors.iter().find(|(o, n)| *o == id || *n == name)
                    {
                        return Err(bad(
                            line,
                            std::format!(
                                "sensor {id:?} ({name}) repeats sensor {other:?}: each sensor and each name_in_model once"
                            ),
                        ));
                    }
                    out.sensors.push((id, name));
                }
            }
            Event::Text(t) => {
                let text = t
                    .decode()
                    .map_err(|e| bad(line_at(pos), std::format!("not text: {e}")))?
                    .trim()
                    .to_string();
                match path.last().map(String::as_str) {
                    Some("trial_prefix") => prefix = Some(text),
                    Some("name_in_model") => {
                        if let Some((_, name, _)) = sensor.as_mut() {
                            *name = Some(text);
                        }
                    }
                    _ => {}
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    out.trial_prefix = prefix.ok_or_else(|| bad(1, "no trial_prefix"))?;
    Ok(out)
}
