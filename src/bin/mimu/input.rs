//! Reading any supported recording, and which sensor is on which segment.

use std::collections::BTreeMap;
use std::path::Path;

use mimu_calib::formats::recording::{Incomplete, Recording};
use mimu_calib::live::assembly::ResampleOptions;

use crate::{Failure, io_at};

/// Reads a recording in any supported layout:
/// - a folder of Xsens MT Manager exports (`*.txt`, in it or in `IMUData/`):
///   named by OpenSense's `myIMUMappings.xml` (`xml`, else the one in the
///   folder), else by each file's device id (the part after its last `_`);
/// - a folder of device folders with `Quaternion.csv`: an x-IMU3 log;
/// - `.sto`: an OpenSim orientation table;
/// - `.csv`: the crate's CSV, with its phases (`<file>.phases.csv`) where
///   they are; sensors on their own clocks are resampled.
pub fn read_recording(path: &Path, xml: Option<&Path>) -> Result<Recording, Failure> {
    let recording = read_any(path, xml)?;
    if let Some(line) = recording.torn_line {
        eprintln!(
            "note: {}: line {line} is torn (the file ends inside it) and was dropped",
            path.display()
        );
    }
    if recording.frames.is_empty() {
        return Err(Failure::Input(format!(
            "{}: no complete frames",
            path.display()
        )));
    }
    Ok(recording)
}

/// A library error about the file at `path`, naming it (unless the
/// message already does).
pub fn in_file(path: &Path) -> impl Fn(mimu_calib::Error) -> Failure + '_ {
    move |e| {
        let text = e.to_string();
        let name = path.display().to_string();
        if text.contains(&name) {
            Failure::Input(text)
        } else {
            Failure::Input(format!("{name}: {text}"))
        }
    }
}

fn read_any(path: &Path, xml: Option<&Path>) -> Result<Recording, Failure> {
    // a path that is not there is bad input, named, as for any file
    std::fs::metadata(path).map_err(io_at(path))?;
    if path.is_dir() {
        let data = if path.join("IMUData").is_dir() {
            path.join("IMUData")
        } else {
            path.to_path_buf()
        };
        let has_txt = std::fs::read_dir(&data)
            .map_err(io_at(&data))?
            .filter_map(Result::ok)
            .any(|e| e.path().extension().is_some_and(|x| x == "txt"));
        if let Some(xml) = xml {
            return read_xsens_dir(&data, Some(xml));
        }
        // OpenSense keeps the mapping beside IMUData/, or in it
        let own = [
            path.join("myIMUMappings.xml"),
            path.join("../myIMUMappings.xml"),
        ]
        .into_iter()
        .find(|p| has_txt && p.is_file());
        if let Some(own) = own {
            return read_xsens_dir(&data, Some(&own));
        }
        if has_txt {
            return read_xsens_dir(&data, None);
        }
        return mimu_calib::formats::ximu3::read_ximu3_dir(
            path,
            rate_of_ximu3(path)?,
            ResampleOptions::default(),
        )
        .map_err(in_file(path));
    }
    let ext = extension(path);
    let file = || std::fs::File::open(path).map_err(io_at(path));
    let mut recording = match ext.as_str() {
        "sto" => {
            mimu_calib::formats::sto::read_sto(file()?)
                .map_err(in_file(path))?
                .1
        }
        "csv" => read_csv(path)?,
        other => {
            return Err(Failure::Input(format!(
                "{}: unknown kind of recording {other:?} (.csv, .sto, or a folder)",
                path.display()
            )));
        }
    };
    if ext == "csv" {
        let phases = mimu_calib::formats::recording::Recorder::phases_path(path);
        if phases.is_file() {
            recording
                .read_phases(std::fs::File::open(&phases).map_err(io_at(&phases))?)
                .map_err(in_file(&phases))?;
        }
    }
    Ok(recording)
}

/// The crate's CSV: shared timestamps, or (when most frames would be
/// incomplete) each sensor on its own clock, resampled at its own rate.
fn read_csv(path: &Path) -> Result<Recording, Failure> {
    let open = || std::fs::File::open(path).map_err(io_at(path));
    let shared = Recording::read_samples_with(open()?, Incomplete::Drop).map_err(in_file(path))?;
    if shared.dropped_frames <= shared.frames.len() {
        if shared.dropped_frames > 0 {
            eprintln!(
                "note: {} incomplete frames dropped (a sensor missing)",
                shared.dropped_frames
            );
        }
        return Ok(shared);
    }
    // own clocks: the median interval of the first sensor gives the rate
    let mut times = Vec::new();
    for row in mimu_calib::formats::recording::SampleReader::new(open()?).map_err(in_file(path))? {
        let row = row.map_err(in_file(path))?;
        if shared.sensors.first() == Some(&row.sensor) {
            times.push(row.t_s);
        }
    }
    let mut steps: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    steps.sort_by(f64::total_cmp);
    let step = steps.get(steps.len() / 2).copied().unwrap_or(0.01);
    let rate = (1.0 / step).round().max(1.0);
    eprintln!("note: each sensor has its own timestamps: resampled at {rate} Hz");
    Recording::read_samples_resampled(open()?, rate, ResampleOptions::default())
        .map_err(in_file(path))
}

/// Xsens exports in `data`, combined by OpenSense's mapping file, or named
/// by their device ids without one.
fn read_xsens_dir(data: &Path, xml: Option<&Path>) -> Result<Recording, Failure> {
    use mimu_calib::formats::xsens::{combine, read_imu_mappings, read_xsens_txt};
    // (file, sensor name)
    let mut named: Vec<(std::path::PathBuf, String)> = Vec::new();
    if let Some(xml_path) = xml {
        let text = std::fs::read_to_string(xml_path).map_err(io_at(xml_path))?;
        let mappings = read_imu_mappings(&text)
            .map_err(|e| Failure::Input(format!("{}: {e}", xml_path.display())))?;
        for (suffix, name) in &mappings.sensors {
            named.push((
                data.join(format!("{}{suffix}.txt", mappings.trial_prefix)),
                name.clone(),
            ));
        }
    } else {
        let mut files: Vec<_> = std::fs::read_dir(data)
            .map_err(io_at(data))?
            .filter_map(Result::ok)
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|x| x == "txt"))
            .collect();
        files.sort();
        for f in files {
            let stem = f.file_stem().and_then(|s| s.to_str()).unwrap_or("");
            let id = stem.rsplit('_').next().unwrap_or(stem).to_string();
            named.push((f, id));
        }
        eprintln!(
            "note: no myIMUMappings.xml: the sensors are named by their device ids ({}); give --map with `id,segment` lines, or --map myIMUMappings.xml",
            named
                .iter()
                .map(|(_, n)| n.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let mut files = Vec::new();
    let mut rate = None;
    for (path, name) in &named {
        let x = read_xsens_txt(std::fs::File::open(path).map_err(io_at(path))?)
            .map_err(|e| Failure::Input(format!("{}: {e}", path.display())))?;
        rate = rate.or(x.rate_hz);
        files.push((name.as_str(), x));
    }
    let rate = rate.ok_or_else(|| {
        Failure::Input(format!("{}: no file says its update rate", data.display()))
    })?;
    combine(&files, rate).map_err(in_file(data))
}

/// An x-IMU3 log's rate: its first device's median interval, rounded.
fn rate_of_ximu3(dir: &Path) -> Result<f64, Failure> {
    let mut folders: Vec<_> = std::fs::read_dir(dir)
        .map_err(io_at(dir))?
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.join("Quaternion.csv").is_file())
        .collect();
    folders.sort();
    let Some(first) = folders.first() else {
        return Err(Failure::Input(format!(
            "{}: neither myIMUMappings.xml (Xsens) nor device folders with Quaternion.csv (x-IMU3)",
            dir.display()
        )));
    };
    let path = first.join("Quaternion.csv");
    let text = std::fs::read_to_string(&path).map_err(io_at(&path))?;
    let times: Vec<f64> = text
        .lines()
        .skip(1)
        .filter_map(|l| l.split(',').next()?.trim().parse().ok())
        .collect();
    let mut steps: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    steps.sort_by(f64::total_cmp);
    let step_us = steps.get(steps.len() / 2).copied().unwrap_or(10_000.0);
    Ok((1e6 / step_us).round().max(1.0))
}

/// Which sensor is on which segment: from `map` (`sensor,segment` lines),
/// else by known names ([`mimu_calib::skeleton::segment_map`]).
pub fn segment_map(
    sensors: &[String],
    map: Option<&Path>,
) -> Result<BTreeMap<String, String>, Failure> {
    let text = match map {
        Some(path) => Some(std::fs::read_to_string(path).map_err(io_at(path))?),
        None => None,
    };
    mimu_calib::skeleton::segment_map(sensors, text.as_deref()).map_err(|e| match (map, &e) {
        // a map's error names its file and line
        (Some(path), mimu_calib::Error::BadCsvLine { line, reason }) => {
            Failure::Input(format!("{} line {line}: {reason}", path.display()))
        }
        (_, mimu_calib::Error::NoPelvisSensor { sensors }) => Failure::Input(format!(
            "no sensor is known to be on the pelvis (sensors: {}): give --map with `sensor,segment` lines",
            sensors.join(", ")
        )),
        _ => Failure::Input(e.to_string()),
    })
}

/// A file's extension, lower case ("" for none).
pub fn extension(path: &Path) -> String {
    path.extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase()
}

/// `START:END` seconds.
pub fn window(text: &str, what: &str) -> Result<(f64, f64), Failure> {
    let bad = || Failure::Usage(format!("--{what} takes START:END in seconds, not {text:?}"));
    let (a, b) = text.split_once(':').ok_or_else(bad)?;
    let (a, b): (f64, f64) = (
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    );
    if !(a.is_finite() && b.is_finite() && b > a) {
        return Err(bad());
    }
    Ok((a, b))
}
