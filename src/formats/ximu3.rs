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
//! Where every device also has `Inertial.csv` (`Timestamp (us)`, gyroscope,
//! `Accelerometer X (g)`, `Y`, `Z`), the accelerometer readings come too,
//! interpolated onto the same clock ([`Recording::acc`]), so that the
//! calibration can check the world's up against gravity.

use std::path::Path;
use std::string::{String, ToString};
use std::vec::Vec;

use glam::{Quat, Vec3};

use crate::formats::FileError;
use crate::formats::recording::{Recording, repeated_name};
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
    let mut rec = Recording::default();
    let mut streams = Vec::with_capacity(folders.len());
    let mut acc = Vec::with_capacity(folders.len());
    for (_, path) in &folders {
        let file = path.join("Quaternion.csv");
        let text = std::fs::read_to_string(&file).map_err(|e| bad(1, &file, e))?;
        let (header, lines) = header_and_rows(&text);
        if header != ["Timestamp (us)", "W", "X", "Y", "Z"] {
            return Err(bad(1, &file, "the header is not Timestamp (us),W,X,Y,Z"));
        }
        let mut stream = Resampler::new(options);
        for (k, row) in lines.enumerate() {
            let line = k + 2;
            if row.trim().is_empty() {
                continue;
            }
            let f: Vec<&str> = row.split(',').map(str::trim).collect();
            if f.len() != 5 {
                return Err(bad(
                    line,
                    &file,
                    std::format!("{} fields, expected 5", f.len()),
                ));
            }
            let t: u64 = f[0]
                .parse()
                .map_err(|_| bad(line, &file, "the timestamp is not a whole number"))?;
            let mut v = [0f32; 4];
            for (slot, x) in v.iter_mut().zip(&f[1..]) {
                *slot = x
                    .parse()
                    .map_err(|_| bad(line, &file, std::format!("{x:?} is not a number")))?;
            }
            // the crate's one rule, with the file's line in the error
            let q =
                check_recorded_quat(Quat::from_xyzw(v[1], v[2], v[3], v[0])).map_err(|fault| {
                    bad(line, &file, std::format!("the quaternion W,X,Y,Z: {fault}"))
                })?;
            #[allow(clippy::cast_precision_loss)]
            match stream.push(t as f64, q) {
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
        acc.push(read_accelerometer(&path.join("Inertial.csv"))?);
    }
    rec.sensors = unique_names(folders.iter().map(|(folder, _)| folder.as_str()));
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
    // accelerations only where every device has them
    if acc.iter().any(Option::is_none) {
        acc.clear();
    }
    let mut acc: Vec<Vec<(f64, Vec3)>> = acc.into_iter().flatten().collect();
    let t0 = streams
        .iter()
        .filter_map(Resampler::oldest_us)
        .fold(f64::INFINITY, f64::min);
    rec.resample_into_frames(&streams, &mut acc, rate_hz, t0)?;
    Ok(rec)
}

/// A device's accelerometer readings from its `Inertial.csv` (timestamp in
/// microseconds, `Accelerometer X (g)`, `Y`, `Z` found by name); `None`
/// where the device has no such file.
fn read_accelerometer(file: &Path) -> Result<Option<Vec<(f64, Vec3)>>, FileError> {
    let text = match std::fs::read_to_string(file) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(bad(1, file, e)),
    };
    let (header, lines) = header_and_rows(&text);
    let at = |name: &str| header.iter().position(|h| *h == name);
    let columns = [
        at("Timestamp (us)"),
        at("Accelerometer X (g)"),
        at("Accelerometer Y (g)"),
        at("Accelerometer Z (g)"),
    ];
    let [Some(t_at), Some(x_at), Some(y_at), Some(z_at)] = columns else {
        return Err(bad(
            1,
            file,
            "the header lacks Timestamp (us) or Accelerometer X/Y/Z (g)",
        ));
    };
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
        let mut a = [0f32; 3];
        for (slot, i) in a.iter_mut().zip([x_at, y_at, z_at]) {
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
        out.push((t as f64, Vec3::from_array(a)));
    }
    Ok(Some(out))
}
