//! Xsens MVN's own export, MVNX (XML, version 4; feature `xml`, with
//! quick-xml): the sensors' orientations, MVN's segment orientations, and
//! the model poses MVN calibrates against, read into [`Recording`]s; and
//! written, for tests and for tools that take MVNX.
//!
//! Written from the format's published schema (Xsens' `mvnx.xsd`,
//! version 4) as MVN Analyze exports it:
//!
//! ```text
//! <mvnx version="4">
//!   <subject label="..." frameRate="60" segmentCount="23" configuration="FullBody">
//!     <segments>  <segment label="Pelvis" id="1"> <points>...</points> </segment> ...  </segments>
//!     <sensors>   <sensor label="Pelvis"/> ...                                          </sensors>
//!     <frames segmentCount="23" sensorCount="17" jointCount="22">
//!       <frame time="0" type="identity"> <orientation>q0 q1 q2 q3 ...</orientation> ... </frame>
//!       <frame time="0" type="tpose"> ... </frame>          model poses: segments only
//!       <frame time="0" index="0" type="normal">            every sample:
//!         <orientation>...</orientation>                    4 per segment: glob_from_seg, w x y z
//!         <sensorOrientation>...</sensorOrientation>        4 per sensor: glob_from_sensor, w x y z
//!         <sensorFreeAcceleration>...</sensorFreeAcceleration>  3 per sensor: m/s2, global, gravity out
//!       </frame> ...
//! ```
//!
//! - **Time**: a frame's `time` is milliseconds from the recording's
//!   start; here it is seconds.
//! - **World**: MVN's global frame, z up, x along magnetic north or as
//!   MVN reset it. A recording read from MVNX is therefore z-up
//!   (calibrate with `World::Z_UP`).
//! - **Names**: segments and sensors carry MVN's segment names (`Pelvis`,
//!   `T8`, `RightUpperArm`, ...), which the crate knows
//!   ([`known_segment`](crate::skeleton::known_segment)).
//! - **Accelerations**: MVN exports free acceleration (global frame,
//!   gravity taken out); a [`Recording`] holds specific force in the
//!   sensor's frame, so the reader turns each into
//!   `sensor_from_glob * (a_free + 9.81 m/s2 up)`.
//!
//! Everything else (positions, velocities, joint angles, foot contacts,
//! magnetic field) is skipped. Every number is checked: a frame with too
//! few or too many values, a value that is not a finite number, a
//! quaternion that is not a rotation, times that do not increase, are
//! errors naming the line.

use std::format;
use std::string::String;
use std::vec::Vec;

use core::fmt::Write;

use glam::{Quat, Vec3};

use crate::formats::FileError;
use crate::formats::error::bad_line as bad;
use crate::formats::recording::Recording;
use crate::math::rotation::check_recorded_quat;

/// Standard gravity, m/s², which MVN takes out of its free acceleration.
pub const GRAVITY_M_S2: f32 = 9.81;

/// One of MVN's model poses: every segment's orientation in it.
#[derive(Debug, Clone, PartialEq)]
pub struct MvnxPose {
    /// The frame's `type`: `identity`, `tpose`, `tpose-isb`, `npose`, ...
    pub kind: String,
    /// `glob_from_seg` of every segment, in [`Mvnx::segments`]' order.
    pub glob_from_seg: Vec<Quat>,
}

/// What an MVNX file holds that the crate uses.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mvnx {
    /// The subject's `label`.
    pub subject: String,
    /// The suit's `configuration` (`FullBody`, `UpperBody`, ...), if given.
    pub configuration: String,
    /// The `frameRate`, Hz.
    pub frame_rate_hz: f64,
    /// The segments' labels, by their `id`'s order.
    pub segments: Vec<String>,
    /// MVN's model poses (the frames before the samples).
    pub poses: Vec<MvnxPose>,
    /// The sensors' orientations, `glob_from_sensor`, at every sample
    /// (`normal` frame), named by the sensors' labels; with their specific
    /// forces in [`Recording::acc`] where the file has free accelerations.
    pub sensors: Recording,
    /// MVN's own segment orientations, `glob_from_seg`, at the same
    /// samples, named by the segments' labels.
    pub segment_orientations: Recording,
}

/// Reads an MVNX file's text.
///
/// # Errors
///
/// [`FileError::BadCsvLine`] naming the line for XML that does not parse,
/// a file with no `subject`, no segments or no sensors, a segment or
/// sensor without a label or given twice, a `frameRate` that is no rate, a frame whose
/// `time` is missing, not a number or not after the one before, a list of
/// another length than its frame's segments or sensors, a value that is
/// not a finite number, a quaternion that is not a rotation, or a sample
/// without a `sensorOrientation`.
///
/// # Example
///
/// ```
/// use mimu_calib::formats::mvnx::read_mvnx;
///
/// let xml = r#"<mvnx version="4"><subject label="s" frameRate="60" segmentCount="1">
///   <segments><segment label="Pelvis" id="1"/></segments>
///   <sensors><sensor label="Pelvis"/></sensors>
///   <frames segmentCount="1" sensorCount="1">
///     <frame time="0" type="identity"><orientation>1 0 0 0</orientation></frame>
///     <frame time="0" index="0" type="normal"><orientation>1 0 0 0</orientation>
///       <sensorOrientation>0 1 0 0</sensorOrientation></frame>
///     <frame time="17" index="1" type="normal"><orientation>1 0 0 0</orientation>
///       <sensorOrientation>0 0 1 0</sensorOrientation></frame>
///   </frames></subject></mvnx>"#;
/// let m = read_mvnx(xml)?;
/// assert_eq!(m.sensors.sensors, ["Pelvis"]);
/// assert_eq!(m.sensors.frames[1].0, 0.017);
/// assert_eq!(m.sensors.frames[1].1[0], mimu_calib::Quat::from_xyzw(0.0, 1.0, 0.0, 0.0));
/// assert_eq!(m.poses[0].kind, "identity");
/// # Ok::<(), mimu_calib::Error>(())
/// ```
pub fn read_mvnx(xml: &str) -> Result<Mvnx, FileError> {
    use quick_xml::events::Event;
    // lines counted as the reader goes (positions only grow): linear in
    // the file, not quadratic
    let counted = core::cell::Cell::new((0usize, 1usize));
    let line_at = |pos: u64| {
        let pos = usize::try_from(pos).unwrap_or(usize::MAX).min(xml.len());
        let (from, line) = counted.get();
        if pos < from {
            return 1 + xml.as_bytes()[..pos]
                .iter()
                .filter(|&&b| b == b'\n')
                .count();
        }
        let line = line
            + xml.as_bytes()[from..pos]
                .iter()
                .filter(|&&b| b == b'\n')
                .count();
        counted.set((pos, line));
        line
    };
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut out = Mvnx::default();
    let mut subject = false;
    let mut segments: Vec<(u64, String)> = Vec::new();
    let mut sensors: Vec<String> = Vec::new();
    let mut path: Vec<String> = Vec::new();
    let mut frame: Option<Frame> = None;
    let mut frames_seen = false;
    loop {
        let pos = reader.buffer_position();
        let event = reader
            .read_event()
            .map_err(|e| bad(line_at(reader.error_position()), format!("not XML: {e}")))?;
        let line = line_at(pos);
        match event {
            Event::Start(ref e) | Event::Empty(ref e) => {
                let name = String::from_utf8_lossy(e.local_name().as_ref()).into_owned();
                let attr = |key: &str| {
                    e.attributes()
                        .filter_map(Result::ok)
                        .find(|a| a.key.local_name().as_ref() == key.as_bytes())
                        .and_then(|a| {
                            a.normalized_value(quick_xml::XmlVersion::Implicit1_0)
                                .ok()
                                .map(std::borrow::Cow::into_owned)
                        })
                };
                match name.as_str() {
                    "subject" => {
                        subject = true;
                        out.subject = attr("label").unwrap_or_default();
                        out.configuration = attr("configuration").unwrap_or_default();
                        out.frame_rate_hz = match attr("frameRate") {
                            Some(r) => r
                                .trim()
                                .parse::<f64>()
                                .ok()
                                .filter(|r| r.is_finite() && *r > 0.0)
                                .ok_or_else(|| bad(line, format!("frameRate {r:?} is no rate")))?,
                            None => 0.0,
                        };
                    }
                    "segment" | "sensor" | "segments" | "sensors" if frames_seen => {
                        return Err(bad(
                            line,
                            format!("<{name}> after the frames: segments and sensors come first"),
                        ));
                    }
                    "segment" if path.last().map(String::as_str) == Some("segments") => {
                        let label = attr("label")
                            .filter(|l| !l.trim().is_empty())
                            .ok_or_else(|| bad(line, "a segment without a label"))?;
                        let id = attr("id")
                            .and_then(|i| i.trim().parse::<u64>().ok())
                            .unwrap_or(segments.len() as u64 + 1);
                        if segments.iter().any(|(i, l)| *i == id || *l == label) {
                            return Err(bad(
                                line,
                                format!("segment {label:?} (id {id}) given twice"),
                            ));
                        }
                        segments.push((id, label));
                    }
                    "sensor" if path.last().map(String::as_str) == Some("sensors") => {
                        let label = attr("label")
                            .filter(|l| !l.trim().is_empty())
                            .ok_or_else(|| bad(line, "a sensor without a label"))?;
                        if sensors.contains(&label) {
                            return Err(bad(line, format!("sensor {label:?} given twice")));
                        }
                        sensors.push(label);
                    }
                    "frame" => {
                        if !frames_seen && (segments.is_empty() || sensors.is_empty()) {
                            return Err(bad(
                                line,
                                "a frame before the segments and sensors it lists values for",
                            ));
                        }
                        frames_seen = true;
                        let time =
                            attr("time").ok_or_else(|| bad(line, "a frame without a time"))?;
                        let time_ms = time
                            .trim()
                            .parse::<f64>()
                            .ok()
                            .filter(|t| t.is_finite())
                            .ok_or_else(|| {
                                bad(line, format!("frame time {time:?} is no number"))
                            })?;
                        frame = Some(Frame {
                            line,
                            kind: attr("type").unwrap_or_else(|| "normal".into()),
                            time_ms,
                            ..Frame::default()
                        });
                    }
                    _ => {}
                }
                if matches!(event, Event::Start(_)) {
                    path.push(name);
                } else if name == "frame"
                    && let Some(f) = frame.take()
                {
                    finish_frame(&mut out, &segments, &sensors, f)?;
                }
            }
            Event::End(_) => {
                let closed = path.pop();
                if closed.as_deref() == Some("segments") {
                    segments.sort_by_key(|(id, _)| *id);
                }
                if closed.as_deref() == Some("frame")
                    && let Some(f) = frame.take()
                {
                    finish_frame(&mut out, &segments, &sensors, f)?;
                }
            }
            Event::Text(t) => {
                let Some(f) = frame.as_mut() else { continue };
                let what = match path.last().map(String::as_str) {
                    Some("orientation") => &mut f.orientation,
                    Some("sensorOrientation") => &mut f.sensor_orientation,
                    Some("sensorFreeAcceleration") => &mut f.free_acceleration,
                    _ => continue,
                };
                let text = t
                    .decode()
                    .map_err(|e| bad(line, format!("not text: {e}")))?;
                let mut values = Vec::new();
                for v in text.split_whitespace() {
                    let x = v
                        .parse::<f32>()
                        .ok()
                        .filter(|x| x.is_finite())
                        .ok_or_else(|| bad(line, format!("{v:?} is not a finite number")))?;
                    values.push(x);
                }
                *what = Some((values, line));
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if !subject {
        return Err(bad(1, "no <subject>: not an MVNX file"));
    }
    if segments.is_empty() || sensors.is_empty() {
        return Err(bad(
            1,
            format!(
                "an MVNX file lists its segments and sensors; this one has {} segments and {} sensors",
                segments.len(),
                sensors.len()
            ),
        ));
    }
    out.segments = segments.into_iter().map(|(_, l)| l).collect();
    out.sensors.sensors = sensors;
    out.segment_orientations.sensors = out.segments.clone();
    Ok(out)
}

/// A frame being read.
#[derive(Default)]
struct Frame {
    line: usize,
    kind: String,
    time_ms: f64,
    orientation: Option<(Vec<f32>, usize)>,
    sensor_orientation: Option<(Vec<f32>, usize)>,
    free_acceleration: Option<(Vec<f32>, usize)>,
}

/// `values` as `n` quaternions (w x y z each), checked.
fn quats(values: &[f32], n: usize, line: usize, what: &str) -> Result<Vec<Quat>, FileError> {
    if values.len() != 4 * n {
        return Err(bad(
            line,
            format!("{what}: {} values, 4 for each of {n}", values.len()),
        ));
    }
    values
        .chunks_exact(4)
        .enumerate()
        .map(|(k, v)| {
            check_recorded_quat(Quat::from_xyzw(v[1], v[2], v[3], v[0]))
                .map_err(|fault| bad(line, format!("{what}: quaternion {}: {fault}", k + 1)))
        })
        .collect()
}

/// Adds a finished frame to `out`.
fn finish_frame(
    out: &mut Mvnx,
    segments: &[(u64, String)],
    sensors: &[String],
    f: Frame,
) -> Result<(), FileError> {
    let segment_orientations = match &f.orientation {
        Some((v, line)) => Some(quats(v, segments.len(), *line, "orientation")?),
        None => None,
    };
    if f.kind != "normal" {
        // a model pose: its segments only
        if let Some(glob_from_seg) = segment_orientations {
            out.poses.push(MvnxPose {
                kind: f.kind,
                glob_from_seg,
            });
        }
        return Ok(());
    }
    let t_s = f.time_ms / 1000.0;
    if let Some((last, _)) = out.sensors.frames.last()
        && !(t_s > *last)
    {
        return Err(bad(
            f.line,
            format!("frame time {} ms is not after the one before", f.time_ms),
        ));
    }
    let (values, line) = f
        .sensor_orientation
        .ok_or_else(|| bad(f.line, "a sample (type normal) without a sensorOrientation"))?;
    let glob_from_sensor = quats(&values, sensors.len(), line, "sensorOrientation")?;
    if let Some((acc, line)) = f.free_acceleration {
        if acc.len() != 3 * sensors.len() {
            return Err(bad(
                line,
                format!(
                    "sensorFreeAcceleration: {} values, 3 for each of {} sensors",
                    acc.len(),
                    sensors.len()
                ),
            ));
        }
        if out.sensors.acc.len() != out.sensors.frames.len() {
            return Err(bad(
                line,
                "sensorFreeAcceleration in some samples and not in others",
            ));
        }
        let specific = acc
            .chunks_exact(3)
            .zip(&glob_from_sensor)
            .map(|(a, q)| q.conjugate() * (Vec3::new(a[0], a[1], a[2]) + Vec3::Z * GRAVITY_M_S2))
            .collect::<Vec<Vec3>>();
        if specific.iter().any(|a| !a.is_finite()) {
            return Err(bad(
                line,
                "sensorFreeAcceleration: a value too large to be one",
            ));
        }
        out.sensors.acc.push(specific);
    } else if !out.sensors.acc.is_empty() {
        return Err(bad(
            f.line,
            "sensorFreeAcceleration in some samples and not in others",
        ));
    }
    out.sensors.frames.push((t_s, glob_from_sensor));
    if let Some(q) = segment_orientations {
        out.segment_orientations.frames.push((t_s, q));
    }
    Ok(())
}

/// Writes `mvnx` as an MVNX (version 4) file: the subject, its segments
/// (without points) and sensors, the model poses, then a `normal` frame
/// for every sample, with MVN's segment orientations where
/// [`Mvnx::segment_orientations`] has the sample, the sensors'
/// orientations, and their free accelerations where the recording has
/// accelerations (the reader's turn undone). What [`read_mvnx`] reads
/// back, to the six decimals written.
///
/// # Errors
///
/// [`FileError::WrongLength`] for a pose, frame or acceleration of another
/// length than the segments or sensors; [`FileError::Io`] if `out` fails.
///
/// # Example
///
/// ```
/// use mimu_calib::Quat;
/// use mimu_calib::formats::mvnx::{Mvnx, read_mvnx, write_mvnx};
/// use mimu_calib::formats::recording::Recording;
///
/// let sensors = Recording {
///     sensors: vec!["Pelvis".into(), "T8".into()],
///     frames: vec![(0.0, vec![Quat::IDENTITY, Quat::from_rotation_z(0.5)])],
///     ..Recording::default()
/// };
/// let m = Mvnx { subject: "s".into(), frame_rate_hz: 60.0, segments: vec!["Pelvis".into(), "T8".into()], sensors, ..Mvnx::default() };
/// let mut xml = String::new();
/// write_mvnx(&mut xml, &m)?;
/// let back = read_mvnx(&xml)?;
/// assert_eq!(back.sensors.sensors, m.sensors.sensors);
/// assert!(back.sensors.frames[0].1[1].abs_diff_eq(Quat::from_rotation_z(0.5), 1e-6));
/// # Ok::<(), mimu_calib::Error>(())
/// ```
pub fn write_mvnx(out: &mut impl Write, mvnx: &Mvnx) -> Result<(), FileError> {
    let (n_seg, n_sen) = (mvnx.segments.len(), mvnx.sensors.sensors.len());
    let wrong = |expected: usize, got: usize| FileError::WrongLength { expected, got };
    let esc = |s: &str| quick_xml::escape::escape(s).into_owned();
    let quats = |out: &mut String, qs: &[Quat]| {
        for (k, q) in qs.iter().enumerate() {
            let sep = if k == 0 { "" } else { " " };
            let _ = write!(out, "{sep}{:.6} {:.6} {:.6} {:.6}", q.w, q.x, q.y, q.z);
        }
    };
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    s.push_str("<mvnx xmlns=\"http://www.xsens.com/mvn/mvnx\" version=\"4\">\n");
    s.push_str("\t<mvn version=\"mimu-calib\" build=\"mimu-calib\"/>\n");
    let _ = writeln!(
        s,
        "\t<subject label=\"{}\" frameRate=\"{}\" segmentCount=\"{n_seg}\" configuration=\"{}\">",
        esc(&mvnx.subject),
        mvnx.frame_rate_hz,
        esc(&mvnx.configuration)
    );
    s.push_str("\t\t<segments>\n");
    for (k, g) in mvnx.segments.iter().enumerate() {
        let _ = writeln!(s, "\t\t\t<segment label=\"{}\" id=\"{}\"/>", esc(g), k + 1);
    }
    s.push_str("\t\t</segments>\n\t\t<sensors>\n");
    for n in &mvnx.sensors.sensors {
        let _ = writeln!(s, "\t\t\t<sensor label=\"{}\"/>", esc(n));
    }
    s.push_str("\t\t</sensors>\n");
    let _ = writeln!(
        s,
        "\t\t<frames segmentCount=\"{n_seg}\" sensorCount=\"{n_sen}\" jointCount=\"0\">"
    );
    for p in &mvnx.poses {
        if p.glob_from_seg.len() != n_seg {
            return Err(wrong(n_seg, p.glob_from_seg.len()));
        }
        let _ = write!(
            s,
            "\t\t\t<frame time=\"0\" type=\"{}\">\n\t\t\t\t<orientation>",
            esc(&p.kind)
        );
        quats(&mut s, &p.glob_from_seg);
        s.push_str("</orientation>\n\t\t\t</frame>\n");
    }
    let has_acc = !mvnx.sensors.acc.is_empty();
    if has_acc && mvnx.sensors.acc.len() != mvnx.sensors.frames.len() {
        return Err(wrong(mvnx.sensors.frames.len(), mvnx.sensors.acc.len()));
    }
    let mut segment_frames = mvnx.segment_orientations.frames.iter().peekable();
    for (k, (t, glob_from_sensor)) in mvnx.sensors.frames.iter().enumerate() {
        if glob_from_sensor.len() != n_sen {
            return Err(wrong(n_sen, glob_from_sensor.len()));
        }
        let _ = writeln!(
            s,
            "\t\t\t<frame time=\"{}\" index=\"{k}\" type=\"normal\">",
            t * 1000.0
        );
        if let Some((_, glob_from_seg)) = segment_frames.next_if(|(ts, _)| (ts - t).abs() < 1e-9) {
            if glob_from_seg.len() != n_seg {
                return Err(wrong(n_seg, glob_from_seg.len()));
            }
            s.push_str("\t\t\t\t<orientation>");
            quats(&mut s, glob_from_seg);
            s.push_str("</orientation>\n");
        }
        s.push_str("\t\t\t\t<sensorOrientation>");
        quats(&mut s, glob_from_sensor);
        s.push_str("</sensorOrientation>\n");
        if has_acc {
            let acc = &mvnx.sensors.acc[k];
            if acc.len() != n_sen {
                return Err(wrong(n_sen, acc.len()));
            }
            s.push_str("\t\t\t\t<sensorFreeAcceleration>");
            for (j, (f, q)) in acc.iter().zip(glob_from_sensor).enumerate() {
                let a = *q * *f - Vec3::Z * GRAVITY_M_S2;
                let sep = if j == 0 { "" } else { " " };
                let _ = write!(s, "{sep}{:.6} {:.6} {:.6}", a.x, a.y, a.z);
            }
            s.push_str("</sensorFreeAcceleration>\n");
        }
        s.push_str("\t\t\t</frame>\n");
    }
    s.push_str("\t\t</frames>\n\t</subject>\n</mvnx>\n");
    out.write_str(&s).map_err(FileError::from)?;
    Ok(())
}

impl Mvnx {
    /// The sensors' recording ([`Mvnx::sensors`]), as
    /// [`open`](crate::formats::open) gives it, with a note saying what
    /// it is: for calibrating, and for every tool that takes a
    /// [`Recording`].
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::formats::mvnx::Mvnx;
    ///
    /// let r = Mvnx { frame_rate_hz: 60.0, ..Mvnx::default() }.into_sensors();
    /// assert!(r.notes[0].contains("Xsens MVN export"));
    /// ```
    #[must_use]
    pub fn into_sensors(self) -> Recording {
        let mut r = self.sensors;
        r.notes.push(format!(
            "Xsens MVN export ({} sensors{}, {} Hz): the sensors' orientations, in MVN's z-up world",
            r.sensors.len(),
            if self.configuration.is_empty() {
                String::new()
            } else {
                format!(", {}", self.configuration)
            },
            self.frame_rate_hz
        ));
        r
    }
}
