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

use std::path::Path;
use std::string::{String, ToString};
use std::vec::Vec;

use glam::Quat;

use crate::error::Error;
use crate::live::assembly::{Pushed, ResampleOptions, Resampler};
use crate::live::recording::Recording;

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
    if let Some(open) = name.rfind(" (") {
        if name.ends_with(')') {
            name = &name[..open];
        }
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

fn bad(line: usize, file: &Path, reason: impl ToString) -> Error {
    Error::BadCsvLine {
        line,
        reason: std::format!("{}: {}", file.display(), reason.to_string()),
    }
}

/// Reads every device folder under `dir` (sorted by name) and resamples
/// their quaternions onto one clock at `rate_hz`.
///
/// # Errors
///
/// [`Error::Io`] if `dir` cannot be listed or a file read;
/// [`Error::BadCsvLine`] (naming the file and line) for a device folder
/// without `Quaternion.csv`, a wrong header, a malformed row, or a
/// timestamp repeated; line 1 for a rate that is not positive and finite.
///
/// # Example
///
/// ```
/// use mimu_calib::formats::ximu3::read_ximu3_dir;
/// use mimu_calib::live::assembly::ResampleOptions;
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
) -> Result<Recording, Error> {
    let io = |e: std::io::Error| Error::Io {
        reason: std::format!("{}: {e}", dir.display()),
    };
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
    for (folder, path) in &folders {
        let file = path.join("Quaternion.csv");
        let text = std::fs::read_to_string(&file).map_err(|e| bad(1, &file, e))?;
        let mut lines = text.lines();
        let header: Vec<&str> = lines
            .next()
            .unwrap_or("")
            .split(',')
            .map(str::trim)
            .collect();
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
            #[allow(clippy::cast_precision_loss)]
            match stream.push(t as f64, Quat::from_xyzw(v[1], v[2], v[3], v[0])) {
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
        rec.sensors.push(device_name(folder).to_string());
        streams.push(stream);
    }
    let t0 = streams
        .iter()
        .filter_map(Resampler::oldest_us)
        .fold(f64::INFINITY, f64::min);
    rec.resample_into_frames(&streams, rate_hz, t0);
    Ok(rec)
}
