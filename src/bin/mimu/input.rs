//! Reading any supported recording, and which sensor is on which segment.

use mimu_calib::skeleton::SkeletonError;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use mimu_calib::formats::open::{OpenOptions, open};
use mimu_calib::formats::recording::{OrientationSource, Recording};

use crate::{Failure, io_at};

/// The recording a subcommand reads, and how its sensors are named or
/// put on segments.
#[derive(clap::Args)]
pub struct RecordingArgs {
    /// The recording: a file or a folder.
    pub input: PathBuf,
    /// Which sensor is on which segment: a CSV file of `sensor,segment`
    /// lines (for calibrate; default: known names such as pelvis_imu,
    /// femur_r_imu, "Right Upper Leg", or sensors named after segments);
    /// or, for a folder of Xsens exports, OpenSense's myIMUMappings.xml,
    /// which names them (give the same to every subcommand). The sensor on
    /// the pelvis is the reference, those on the upper arms the arms.
    #[arg(long)]
    pub map: Option<PathBuf>,
    /// Where the orientations come from: `recorded` (the file's own),
    /// `vqf6d` (VQF from the gyroscope and accelerometer: each sensor's
    /// heading its own) or `vqf9d` (with the magnetometer: east-north-up,
    /// `--world enu`). Default: recorded where the file has orientations,
    /// else vqf9d with a magnetometer, else vqf6d (said on stderr).
    #[arg(long, value_name = "SOURCE", value_parser = named::<OrientationSource>(&OrientationSource::NAMES))]
    pub orientation: Option<OrientationSource>,
}

impl RecordingArgs {
    /// The recording, read ([`read_recording`]), named by the mapping
    /// file if `--map` is one.
    pub fn read(&self) -> Result<Recording, Failure> {
        read_recording(
            &self.input,
            self.map.as_deref().filter(|m| is_xml(m)),
            self.orientation,
        )
    }

    /// The `sensor,segment` map, if `--map` is one.
    pub fn segment_map(&self) -> Option<&Path> {
        self.map.as_deref().filter(|m| !is_xml(m))
    }
}

/// Whether `path` is an XML file (OpenSense's `myIMUMappings.xml`) rather
/// than a `sensor,segment` list.
pub fn is_xml(path: &Path) -> bool {
    extension(path) == "xml"
}

/// Reads a recording in any supported layout
/// ([`mimu_calib::formats::open`]), saying on stderr what the reading did
/// (frames dropped, resampled, names by device id, a torn last line).
pub fn read_recording(
    path: &Path,
    xml: Option<&Path>,
    orientation: Option<OrientationSource>,
) -> Result<Recording, Failure> {
    // a path that is not there is bad input, named, as for any file
    std::fs::metadata(path).map_err(io_at(path))?;
    let mut options = match xml {
        Some(xml) => OpenOptions::with_mappings(xml),
        None => OpenOptions::default(),
    };
    options.orientation = orientation;
    let recording = open(path, &options).map_err(|e| Failure::Input(e.to_string()))?;
    for note in &recording.notes {
        eprintln!("note: {note}");
    }
    if let Some(line) = recording.torn_line {
        eprintln!(
            "note: {}: line {line} is torn (the file ends inside it) and was dropped",
            path.display()
        );
    }
    Ok(recording)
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
        (Some(path), SkeletonError::BadCsvLine { line, reason }) => {
            Failure::Input(format!("{} line {line}: {reason}", path.display()))
        }
        (_, SkeletonError::NoPelvisSensor { sensors }) => Failure::Input(format!(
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

/// `START:END` seconds ([`mimu_calib::formats::recording::parse_window`]).
pub fn window(text: &str, what: &str) -> Result<(f64, f64), Failure> {
    mimu_calib::formats::recording::parse_window(text, what)
        .map_err(|_| Failure::Usage(format!("--{what} takes START:END in seconds, not {text:?}")))
}

/// A clap parser for one of the library's options: its names listed in
/// the help, each parsed by the option's own `FromStr`.
pub fn named<T>(names: &'static [&'static str]) -> impl clap::builder::TypedValueParser<Value = T>
where
    T: std::str::FromStr<Err = mimu_calib::UnknownName> + Clone + Send + Sync + 'static,
{
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(names).try_map(|s| s.parse::<T>())
}
