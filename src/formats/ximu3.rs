//! x-io x-IMU3 logs in their folder layout (feature `csv`), as the x-IMU3
//! GUI writes them and x-io's IMU-Mocap examples ship them: one folder per
//! device, named `<device name> <serial> (<connection>)`, each holding
//! `Quaternion.csv` (`Timestamp (us),W,X,Y,Z`, `glob_from_sensor` in a
//! north-west-up world) among the other channels.
//!
//! ```text
//! logged_lower_body/
//!   pelvis 64F0EDBF (UDP)/Quaternion.csv       Timestamp (us),W,X,Y,Z
//!   Left Foot 64F0EBCE (UDP)/Quaternion.csv    917419171,0.87,-0.29,0.14,0.36
//!   ...
//! ```
//!
//! Every device has its own timestamps on one shared clock: the log is
//! resampled onto one clock with the live path's rules, as
//! [`Recording::read_samples_resampled`] does, times in seconds from the
//! first sample of any device.
//!
//! Where every device also has `Inertial.csv` (`Timestamp (us)`,
//! `Gyroscope X (deg/s)`, ..., `Accelerometer X (g)`, ...), the
//! accelerometer and gyroscope readings come too, in m/s^2 and rad/s,
//! interpolated onto the same clock ([`Recording::acc`], [`Recording::gyr`]),
//! so that the calibration can check the world's up against gravity; and
//! where every device has `Magnetometer.csv` (`X (a.u.)`, ...), its
//! readings ([`Recording::mag`]).
//!
//! A log of raw samples (no `Quaternion.csv`, or
//! [`OpenOptions::orientation`](crate::formats::open::OpenOptions::orientation)
//! `vqf6d`/`vqf9d`) gets its orientations from VQF (feature `fusion`),
//! each device's at its inertial samples' times, the magnetometer's joined
//! to the first inertial sample at or after each of its own.

use std::path::Path;
use std::string::{String, ToString};
use std::vec::Vec;

use glam::{Quat, Vec3};

use crate::formats::FileError;
#[cfg(feature = "fusion")]
use crate::formats::recording::fuse_rows;
use crate::formats::recording::{
    Holds, OrientationSource, Orienting, RawRow, Recording, choose, fused_note, repeated_name,
};
use crate::math::resample::{Pushed, ResampleOptions, Resampler};
use crate::math::rotation::check_recorded_quat;

/// The device's name from its folder's: `Left Foot 64F0EBCE (UDP)` is
/// `Left Foot`.
///
/// # Example
///
/// ```
/// use mimu_calib::formats::ximu3::device_name;
///
/// assert_eq!(device_name("Left Foot 64F0EBCE (UDP)"), "Left Foot");
/// assert_eq!(device_name("pelvis"), "pelvis");
/// ```
#[must_use]
pub fn device_name(folder: &str) -> &str {
    let mut name = folder.trim();
    if let Some(open) = name.rfind(" (")
        && name.ends_with(')')
    {
        name = &name[..open];
    }
    match name.rsplit_once(' ') {
        Some((rest, serial))
            if !serial.is_empty() && serial.chars().all(|c| c.is_ascii_hexdigit()) =>
        {
            rest
        }
        _ => name,
    }
}

/// Every device folder's sensor name: its [`device_name`], or where two
/// folders give the same one (x-IMU3 names every device `x-IMU3` until it
/// is renamed), the name with its serial number, as the folder has it
/// (`x-IMU3 AAAA0001`), and the whole folder name if that is not unique
/// either. Folder names are unique, so these are.
fn unique_names<'a>(folders: impl Iterator<Item = &'a str> + Clone) -> Vec<String> {
    let with_serial = |folder: &'a str| -> &'a str {
        let name = folder.trim();
        match name.rfind(" (") {
            Some(open) if name.ends_with(')') => &name[..open],
            _ => name,
        }
    };
    let count = |f: &dyn Fn(&'a str) -> &'a str, name: &str| {
        folders.clone().filter(|other| f(other) == name).count()
    };
    folders
        .clone()
        .map(|folder| {
            let short = device_name(folder);
            if count(&device_name, short) == 1 {
                return short.to_string();
            }
            let serial = with_serial(folder);
            if count(&with_serial, serial) == 1 {
                serial.to_string()
            } else {
                folder.to_string()
            }
        })
        .collect()
}

/// A file's first line split into trimmed column names, and the lines
/// after it.
fn header_and_rows(text: &str) -> (Vec<&str>, core::str::Lines<'_>) {
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap_or("")
        .split(',')
        .map(str::trim)
        .collect();
    (header, lines)
}

fn bad(line: usize, file: &Path, reason: impl ToString) -> FileError {
    FileError::BadCsvLine {
        line,
        reason: std::format!("{}: {}", file.display(), reason.to_string()),
    }
}

/// Reads every device folder under `dir` (sorted by name) and resamples
/// their quaternions onto one clock at `rate_hz`. Each sensor is named by
/// its [`device_name`], unless two folders give the same name: then both
/// keep their serial numbers (`x-IMU3 AAAA0001`), so names are unique.
///
/// # Errors
///
/// [`FileError::Io`] if `dir` cannot be listed or a file read;
/// [`FileError::BadCsvLine`] (naming the file and line) for a device folder
/// without `Quaternion.csv`, a wrong header, a malformed row, a quaternion
/// the crate's rule refuses (not finite or not unit), a timestamp repeated,
/// or no samples; line 1 for a rate that is not positive and finite;
/// [`FileError::SpanTooLong`] for timestamps that span far more frames than the
/// samples can fill.
///
/// # Example
///
/// ```
/// use mimu_calib::formats::ximu3::read_ximu3_dir;
/// use mimu_calib::resample::ResampleOptions;
///
/// let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/ximu3/logged_lower_body");
/// let r = read_ximu3_dir(&dir, 50.0, ResampleOptions::default())?;
/// assert_eq!(r.sensors.len(), 7);
/// assert!(r.sensors.contains(&"Left Foot".to_string()));
/// # Ok::<(), mimu_calib::Error>(())
/// ```
pub fn read_ximu3_dir(
    dir: &Path,
    rate_hz: f64,
    options: ResampleOptions,
) -> Result<Recording, FileError> {
    read_ximu3(dir, rate_hz, options, &Orienting::default())
}

/// Quaternions as read: each one's file line, time (us) and value.
type Quats = Vec<(usize, f64, Quat)>;

/// Inertial samples as read: each one's file line, time (us), gyroscope
/// (rad/s) and accelerometer (m/s^2).
type Inertial = Vec<(usize, f64, Vec3, Vec3)>;

/// A file's rows as read: each one's line, time (us) and `N` columns.
type Columns<const N: usize> = Vec<(usize, f64, [f32; N])>;

/// One device's files, as read: its quaternions (file line, time in
/// microseconds, `glob_from_sensor`), its inertial samples (line, time,
/// gyroscope in rad/s, accelerometer in m/s^2) and its magnetometer's
/// (time, field), each where the device has the file.
#[derive(Default)]
struct Device {
    quat: Option<Quats>,
    inertial: Option<Inertial>,
    mag: Option<Vec<(f64, Vec3)>>,
}

/// As [`read_ximu3_dir`], the orientations from where `orienting` says
/// (recorded: `Quaternion.csv`; VQF: `Inertial.csv` and
/// `Magnetometer.csv`).
pub(crate) fn read_ximu3(
    dir: &Path,
    rate_hz: f64,
    options: ResampleOptions,
    orienting: &Orienting,
) -> Result<Recording, FileError> {
    let io = |e: std::io::Error| FileError::io(std::format!("{}: {e}", dir.display()), e);
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(bad(
            1,
            dir,
            std::format!("the rate {rate_hz} Hz is not positive and finite"),
        ));
    }
    let mut folders: Vec<(String, std::path::PathBuf)> = std::fs::read_dir(dir)
        .map_err(io)?
        .filter_map(Result::ok)
        .filter(|e| e.path().is_dir())
        .map(|e| (e.file_name().to_string_lossy().into_owned(), e.path()))
        .collect();
    folders.sort();
    let options = ResampleOptions {
        capacity: usize::MAX,
        ..options
    };
    let mut rec = Recording {
        sensors: unique_names(folders.iter().map(|(folder, _)| folder.as_str())),
        ..Recording::default()
    };
    if let Some((j, k)) = repeated_name(rec.sensors.iter().map(String::as_str)) {
        return Err(FileError::DuplicateSensor {
            name: std::format!(
                "{} (folders {:?} and {:?})",
                rec.sensors[k],
                folders[j].0,
                folders[k].0
            ),
        });
    }
    let mut devices = Vec::with_capacity(folders.len());
    for (_, path) in &folders {
        let quat = path.join("Quaternion.csv");
        let inertial = path.join("Inertial.csv");
        let device = Device {
            quat: quat
                .is_file()
                .then(|| read_quaternions(&quat))
                .transpose()?,
            inertial: read_inertial(&inertial)?,
            mag: read_magnetometer(&path.join("Magnetometer.csv"))?,
        };
        if device.quat.is_none() && device.inertial.is_none() {
            return Err(bad(1, &quat, "no Quaternion.csv nor Inertial.csv"));
        }
        devices.push(device);
    }
    let holds = Holds {
        orientation: devices.iter().all(|d| d.quat.is_some()),
        gyr_and_acc: devices.iter().all(|d| d.inertial.is_some()),
        mag: devices.iter().all(|d| d.mag.is_some()),
    };
    let (source, note) = choose(orienting.asked, holds).map_err(|e| match e {
        FileError::OrientationUnavailable { asked, reason } => FileError::OrientationUnavailable {
            asked,
            reason: reason
                .replace("(w,x,y,z)", "(Quaternion.csv)")
                .replace("(gx,gy,gz and ax,ay,az)", "(Inertial.csv)")
                .replace("(mx,my,mz)", "(Magnetometer.csv)"),
        },
        e => e,
    })?;
    rec.notes.extend(note);
    let mut streams = Vec::with_capacity(devices.len());
    let mut said = Vec::new();
    for ((_, path), (device, name)) in folders.iter().zip(devices.iter().zip(&rec.sensors)) {
        let file;
        let samples: Quats = if source.fuses() {
            file = path.join("Inertial.csv");
            let (quats, sentence) = fuse_device(name, device, source, orienting, &file)?;
            said.push(sentence);
            quats
        } else {
            file = path.join("Quaternion.csv");
            device.quat.clone().unwrap_or_default()
        };
        let mut stream = Resampler::new(options);
        for (line, t, q) in samples {
            match stream.push(t, q) {
                Pushed::Accepted | Pushed::Reordered => {}
                Pushed::Duplicate => {
                    return Err(bad(line, &file, std::format!("timestamp {t} twice")));
                }
                Pushed::OutOfOrder | Pushed::Invalid => {
                    return Err(bad(
                        line,
                        &file,
                        "a sample before the first, or not a quaternion",
                    ));
                }
            }
        }
        if stream.is_empty() {
            return Err(bad(1, &file, "no samples after the header"));
        }
        streams.push(stream);
    }
    if source.fuses() {
        rec.notes.push(fused_note(source, &said));
    }
    // each group of readings only where every device has it
    let mut raw: [Vec<Vec<(f64, Vec3)>>; 3] = Default::default();
    for d in &devices {
        if let Some(inertial) = &d.inertial {
            raw[0].push(inertial.iter().map(|s| (s.1, s.3)).collect());
            raw[1].push(inertial.iter().map(|s| (s.1, s.2)).collect());
        }
        if let Some(mag) = &d.mag {
            raw[2].push(mag.clone());
        }
    }
    let t0 = streams
        .iter()
        .filter_map(Resampler::oldest_us)
        .fold(f64::INFINITY, f64::min);
    rec.resample_into_frames(&streams, &mut raw, rate_hz, t0)?;
    Ok(rec)
}

/// A device's orientations from its inertial samples (and magnetometer's,
/// each joined to the first inertial sample at or after it), at the
/// inertial samples' times and lines.
#[cfg_attr(
    not(feature = "fusion"),
    allow(unused_variables, clippy::unnecessary_wraps)
)]
fn fuse_device(
    name: &str,
    device: &Device,
    source: OrientationSource,
    orienting: &Orienting,
    file: &Path,
) -> Result<(Quats, String), FileError> {
    let inertial = device.inertial.as_deref().unwrap_or_default();
    let mut rows: Vec<RawRow> = inertial
        .iter()
        .map(|&(_, t, gyr, acc)| (t / 1e6, Some(gyr), Some(acc), None))
        .collect();
    for &(t, m) in device.mag.as_deref().unwrap_or_default() {
        let k = inertial.partition_point(|s| s.1 < t);
        if let Some(row) = rows.get_mut(k) {
            row.3 = Some(m);
        }
    }
    #[cfg(feature = "fusion")]
    {
        let (quats, said) = fuse_rows(name, &rows, source, &orienting.fusion, |k, reason| {
            bad(inertial.get(k).map_or(1, |s| s.0), file, reason)
        })?;
        Ok((
            inertial
                .iter()
                .zip(quats)
                .map(|(s, q)| (s.0, s.1, q))
                .collect(),
            said,
        ))
    }
    #[cfg(not(feature = "fusion"))]
    {
        // `choose` refuses a fusing source without the feature
        drop(rows);
        Ok((Vec::new(), String::new()))
    }
}

/// A device's `Quaternion.csv` (`Timestamp (us),W,X,Y,Z`): each row's
/// line, timestamp (us) and quaternion, checked by the crate's rule.
fn read_quaternions(file: &Path) -> Result<Quats, FileError> {
    let rows = read_columns(file, ["W", "X", "Y", "Z"])?.unwrap_or_default();
    rows.into_iter()
        .map(|(line, t, [w, x, y, z])| {
            // the crate's one rule, with the file's line in the error
            let q = check_recorded_quat(Quat::from_xyzw(x, y, z, w)).map_err(|fault| {
                bad(line, file, std::format!("the quaternion W,X,Y,Z: {fault}"))
            })?;
            Ok((line, t, q))
        })
        .collect()
}

/// The rows of a device's file `file` (`None` where there is none): each
/// row's line, timestamp (us, from `Timestamp (us)`) and the columns
/// `names` (found by name), finite numbers.
fn read_columns<const N: usize>(
    file: &Path,
    names: [&str; N],
) -> Result<Option<Columns<N>>, FileError> {
    let text = match std::fs::read_to_string(file) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(bad(1, file, e)),
    };
    let (header, lines) = header_and_rows(&text);
    let at = |name: &str| header.iter().position(|h| *h == name);
    let Some(t_at) = at("Timestamp (us)") else {
        return Err(bad(1, file, "the header lacks Timestamp (us)"));
    };
    let mut columns = [0usize; N];
    for (slot, name) in columns.iter_mut().zip(names) {
        *slot = at(name).ok_or_else(|| bad(1, file, std::format!("the header lacks {name}")))?;
    }
    let mut out = Vec::new();
    for (k, row) in lines.enumerate() {
        let line = k + 2;
        if row.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = row.split(',').map(str::trim).collect();
        if f.len() != header.len() {
            return Err(bad(
                line,
                file,
                std::format!("{} fields, expected {}", f.len(), header.len()),
            ));
        }
        let t: u64 = f[t_at]
            .parse()
            .map_err(|_| bad(line, file, "the timestamp is not a whole number"))?;
        let mut v = [0f32; N];
        for (slot, &i) in v.iter_mut().zip(&columns) {
            *slot = f[i]
                .parse()
                .ok()
                .filter(|v: &f32| v.is_finite())
                .ok_or_else(|| {
                    bad(
                        line,
                        file,
                        std::format!("{:?} is not a finite number", f[i]),
                    )
                })?;
        }
        #[allow(clippy::cast_precision_loss)]
        out.push((line, t as f64, v));
    }
    Ok(Some(out))
}

/// Standard gravity, m/s^2 per g: x-IMU3's accelerometer is in g.
const G_M_S2: f32 = 9.806_65;

/// A device's `Inertial.csv` (gyroscope in deg/s, accelerometer in g,
/// found by name): each row's line, time (us), gyroscope (rad/s) and
/// accelerometer (m/s^2); `None` where the device has no such file.
fn read_inertial(file: &Path) -> Result<Option<Inertial>, FileError> {
    let names = [
        "Gyroscope X (deg/s)",
        "Gyroscope Y (deg/s)",
        "Gyroscope Z (deg/s)",
        "Accelerometer X (g)",
        "Accelerometer Y (g)",
        "Accelerometer Z (g)",
    ];
    Ok(read_columns(file, names)?.map(|rows| {
        rows.into_iter()
            .map(|(line, t, v)| {
                let gyr = Vec3::new(v[0], v[1], v[2]) * core::f32::consts::PI / 180.0;
                (line, t, gyr, Vec3::new(v[3], v[4], v[5]) * G_M_S2)
            })
            .collect()
    }))
}

/// A device's `Magnetometer.csv` (`X (a.u.)`, `Y`, `Z`): each row's time
/// (us) and field; `None` where the device has no such file.
fn read_magnetometer(file: &Path) -> Result<Option<Vec<(f64, Vec3)>>, FileError> {
    let names = ["X (a.u.)", "Y (a.u.)", "Z (a.u.)"];
    Ok(read_columns(file, names)?.map(|rows| {
        rows.into_iter()
            .map(|(_, t, v)| (t, Vec3::from_array(v)))
            .collect()
    }))
}
