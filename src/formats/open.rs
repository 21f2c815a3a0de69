//! Any supported recording, by its path: [`open`] detects the layout and
//! reads it, so that a program (the `mimu` command, a notebook) needs to
//! know none of them.
//!
//! | path | read as |
//! |---|---|
//! | a folder of `*.txt` (in it, or in its `IMUData/`) | Xsens MT Manager exports, named by OpenSense's `myIMUMappings.xml` ([`OpenOptions::mappings`], else the one beside `IMUData/` or in the folder; feature `xml`), else by each file's device id |
//! | a folder of device folders with `Quaternion.csv` or `Inertial.csv` | an x-IMU3 log, at its rate (with its `Inertial.csv` and `Magnetometer.csv` where they are) |
//! | `*.sto` | an OpenSim orientation table |
//! | `*.mvnx` | an Xsens MVN export's sensor orientations (and accelerations), MVN's z-up world; feature `xml` |
//! | `*.csv` | the crate's CSV, with its phases (`<file>.phases.csv`) where they are; sensors on their own clocks are resampled at their rate |
//!
//! Where the orientations come from is [`OpenOptions::orientation`]: as
//! recorded, or from the raw gyroscope, accelerometer (and magnetometer)
//! samples through VQF (feature `fusion`; the crate's CSV with `gx,gy,gz`
//! columns, Xsens exports with `Gyr_*`, x-IMU3's `Inertial.csv`). The
//! default is recorded where the file has orientations, else `vqf9d`
//! with a magnetometer and `vqf6d` without.
//!
//! What the reading did that a person should know (frames dropped,
//! resampled, named by device ids, the orientation source chosen by
//! default, what the filter did) is in [`Recording::notes`].

use std::format;
use std::path::{Path, PathBuf};
use std::string::{String, ToString};
use std::vec::Vec;

use crate::formats::FileError;
use crate::formats::recording::{
    Holds, Incomplete, Layout, OrientationSource, Orienting, Recorder, Recording, Sample,
    SampleReader, choose, fused_note,
};
#[cfg(feature = "fusion")]
use crate::formats::recording::{RawRow, fuse_rows};
pub use crate::formats::{FORMATS, FileFormat, format_of};
use crate::math::resample::ResampleOptions;

/// How [`open`] reads a recording.
#[derive(Debug, Clone, Default)]
#[non_exhaustive]
pub struct OpenOptions {
    /// For a folder of Xsens exports: OpenSense's `myIMUMappings.xml` that
    /// names them (default: the one beside `IMUData/` or in the folder).
    pub mappings: Option<PathBuf>,
    /// How sensors on their own clocks are resampled onto one.
    pub resample: ResampleOptions,
    /// Where the orientations come from: as recorded, or from the raw
    /// samples through VQF; `None` for the default (recorded where there
    /// are some, else `vqf9d` with a magnetometer, else `vqf6d`), which a
    /// note says where the file has raw samples
    /// ([`OrientationSource::default_for`]).
    pub orientation: Option<OrientationSource>,
    /// The filter's options, where the orientations are fused.
    #[cfg(feature = "fusion")]
    #[cfg_attr(docsrs, doc(cfg(feature = "fusion")))]
    pub fusion: crate::fusion::FusionOptions,
}

impl OpenOptions {
    /// The default options with the mapping file `mappings`.
    ///
    /// # Example
    ///
    /// See [`open`].
    #[must_use]
    pub fn with_mappings(mappings: impl Into<PathBuf>) -> Self {
        Self {
            mappings: Some(mappings.into()),
            ..Self::default()
        }
    }

    /// The default options with the orientations from `source`.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::formats::open::{OpenOptions, open};
    /// use mimu_calib::formats::recording::OrientationSource;
    ///
    /// let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    /// // BROAD's raw samples through VQF 9D: one orientation per sample
    /// let raw = open(&data.join("broad/30_disturbed_stationary_magnet_C_25s.csv"), &OpenOptions::with_orientation(OrientationSource::Vqf9d))?;
    /// assert!(raw.notes.iter().any(|n| n.starts_with("orientations from VQF (vqf9d")));
    /// assert!(!raw.gyr.is_empty() && !raw.mag.is_empty()); // the raw samples kept
    /// // a table of orientations alone has nothing to fuse
    /// let sto = open(&data.join("opensense/orientations_0_2s.csv"), &OpenOptions::with_orientation(OrientationSource::Vqf6d));
    /// assert!(sto.is_err());
    /// # Ok::<(), mimu_calib::Error>(())
    /// ```
    #[must_use]
    pub fn with_orientation(source: OrientationSource) -> Self {
        Self {
            orientation: Some(source),
            ..Self::default()
        }
    }

    /// Where a reader takes its orientations from.
    fn orienting(&self) -> Orienting {
        Orienting {
            asked: self.orientation,
            #[cfg(feature = "fusion")]
            fusion: self.fusion,
        }
    }
}

/// `error`, naming the file `path` unless its message already does.
fn named(path: &Path, error: FileError) -> FileError {
    let name = path.display().to_string();
    if error.to_string().contains(&name) {
        error
    } else {
        FileError::InFile {
            path: name,
            error: std::boxed::Box::new(error),
        }
    }
}

/// An I/O error on `path`, named.
fn io(path: &Path) -> impl Fn(std::io::Error) -> FileError + '_ {
    move |e| FileError::io(format!("{}: {e}", path.display()), e)
}

/// The rate of samples at `times_s` (seconds, in order): one over their
/// mean interval, pauses left out (intervals over four times the mean of
/// the others, found in three passes), rounded to a whole Hz (at least 1); `None` for fewer than two
/// distinct times. The one rate estimate of the readers that resample.
/// The mean, not the median: samples stamped at their arrival come in
/// bunches (two read at once, then a longer wait), whose median interval
/// is off (a 100 Hz SlimeVR recording's was 11.6 ms: 86 Hz).
///
/// # Example
///
/// ```
/// use mimu_calib::formats::open::rate_hz;
///
/// let times: Vec<f64> = (0..50).map(|k| f64::from(k) * 0.0101).collect();
/// assert_eq!(rate_hz(&times), Some(99.0));
/// // 100 Hz stamped at arrival, read two at a time: every other sample
/// // 9.999 ms late, so the intervals are 1 us, 19.999 ms, 1 us, ...
/// let bunched: Vec<f64> = (0..1000)
///     .map(|k| f64::from(k) * 0.01 + if k % 2 == 0 { 0.009_999 } else { 0.0 })
///     .collect();
/// assert_eq!(rate_hz(&bunched), Some(100.0));
/// assert_eq!(rate_hz(&[1.0]), None);
/// ```
#[must_use]
pub fn rate_hz(times_s: &[f64]) -> Option<f64> {
    crate::math::resample::mean_rate_hz(times_s).map(|r| r.round().max(1.0))
}

/// Reads the recording at `path`, whatever its layout (see the
/// [module docs](self)).
///
/// # Errors
///
/// [`FileError::Io`] naming the path when it cannot be read;
/// [`FileError::InFile`] naming the file around the reader's own error (a
/// malformed line, a quaternion the crate's rule refuses, ...); the same
/// for a path of an unknown kind, a folder that is neither layout, Xsens
/// exports of which none says its rate, or a recording without a complete
/// frame.
///
/// # Example
///
/// ```
/// use mimu_calib::formats::open::{OpenOptions, open};
///
/// let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
/// let csv = open(&data.join("opensense/orientations_0_2s.csv"), &OpenOptions::default())?;
/// let xsens = open(&data.join("opensense"), &OpenOptions::default())?; // IMUData/, named by its mapping file
/// assert!(xsens.sensors.iter().all(|s| csv.sensors.contains(s)));
/// let ximu3 = open(&data.join("ximu3/logged_lower_body"), &OpenOptions::default())?;
/// assert_eq!(ximu3.sensors.len(), 7);
/// # Ok::<(), mimu_calib::Error>(())
/// ```
pub fn open(path: &Path, options: &OpenOptions) -> Result<Recording, FileError> {
    std::fs::metadata(path).map_err(io(path))?;
    let recording = if path.is_dir() {
        open_dir(path, options)?
    } else {
        match format_of(path).and_then(|f| f.read) {
            Some(read) => read(path, options)?,
            None => {
                return Err(named(
                    path,
                    FileError::UnknownName {
                        name: extension(path),
                        known: format!(
                            "kinds of recording are {}, or a folder",
                            known(FileFormat::reads)
                        ),
                    },
                ));
            }
        }
    };
    if recording.frames.is_empty() {
        return Err(named(path, FileError::NoFrames));
    }
    Ok(recording)
}

/// Writes `recording` to `path` by its extension, as [`open`] reads it
/// back: `.csv` (the crate's layout, with its phases beside it in
/// `<file>.phases.csv` when it has any) or `.sto` (an OpenSim orientation
/// table at [`Recording::mean_rate_hz`]).
///
/// # Errors
///
/// [`FileError::UnknownName`] for another extension; [`FileError::Io`],
/// naming the file, if it cannot be written; what the writers refuse (a
/// sample that is no rotation, a frame of another width).
///
/// # Example
///
/// ```
/// use mimu_calib::Quat;
/// use mimu_calib::formats::open::{OpenOptions, open, save};
/// use mimu_calib::formats::recording::Recording;
///
/// let r = Recording {
///     sensors: vec!["pelvis".into()],
///     frames: (0..3).map(|k| (f64::from(k) * 0.01, vec![Quat::IDENTITY])).collect(),
///     ..Recording::default()
/// };
/// let path = std::env::temp_dir().join(format!("mimu_save_doc_{}.sto", std::process::id()));
/// save(&r, &path)?;
/// assert_eq!(open(&path, &OpenOptions::default())?.frames, r.frames);
/// assert!(save(&r, std::path::Path::new("walk.txt")).is_err());
/// # std::fs::remove_file(&path).ok();
/// # Ok::<(), mimu_calib::Error>(())
/// ```
pub fn save(recording: &Recording, path: &Path) -> Result<(), FileError> {
    match format_of(path).and_then(|f| f.write) {
        Some(write) => write(recording, path),
        None => Err(named(
            path,
            FileError::UnknownName {
                name: extension(path),
                known: format!("recordings are written as {}", known(FileFormat::writes)),
            },
        )),
    }
}

/// `path`'s extension, lower case (empty without one).
pub(crate) fn extension(path: &Path) -> String {
    path.extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase()
}

/// The extensions of the formats that `can`, as a phrase: `.csv or .sto`.
fn known(can: fn(&FileFormat) -> bool) -> String {
    let list: Vec<String> = FORMATS
        .iter()
        .filter(|f| can(f))
        .map(|f| format!(".{}", f.extension))
        .collect();
    match list.split_last() {
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        None => String::new(),
    }
}

/// Refuses a fusing orientation source for a kind of file that holds
/// orientations only (`what`).
fn recorded_only(path: &Path, options: &OpenOptions, what: &str) -> Result<(), FileError> {
    let holds = Holds {
        orientation: true,
        ..Holds::default()
    };
    choose(options.orientation, holds)
        .map(|_| ())
        .map_err(|e| match e {
            FileError::OrientationUnavailable { asked, .. } => named(
                path,
                FileError::OrientationUnavailable {
                    asked,
                    reason: format!("{what} holds orientations, no raw samples to fuse"),
                },
            ),
            e => named(path, e),
        })
}

pub(crate) fn open_sto(path: &Path, options: &OpenOptions) -> Result<Recording, FileError> {
    recorded_only(path, options, "an OpenSim table")?;
    let file = std::fs::File::open(path).map_err(io(path))?;
    Ok(crate::formats::sto::read_sto(file)
        .map_err(|e| named(path, e))?
        .1)
}

#[cfg(feature = "xml")]
pub(crate) fn open_mvnx(path: &Path, options: &OpenOptions) -> Result<Recording, FileError> {
    // MVNX's sensors have orientations and free accelerations (gravity
    // out, in the world): no gyroscope to fuse
    recorded_only(path, options, "an MVNX export")?;
    let text = std::fs::read_to_string(path).map_err(io(path))?;
    Ok(crate::formats::mvnx::read_mvnx(&text)
        .map_err(|e| named(path, e))?
        .into_sensors())
}

pub(crate) fn save_csv(recording: &Recording, path: &Path) -> Result<(), FileError> {
    let file = std::fs::File::create(path).map_err(io(path))?;
    recording
        .write_samples(std::io::BufWriter::new(file))
        .map_err(|e| named(path, e))?;
    if !recording.phases.is_empty() {
        let phases = Recorder::phases_path(path);
        let file = std::fs::File::create(&phases).map_err(io(&phases))?;
        recording
            .write_phases(file)
            .map_err(|e| named(&phases, e))?;
    }
    Ok(())
}

pub(crate) fn save_sto(recording: &Recording, path: &Path) -> Result<(), FileError> {
    let mut text = String::new();
    crate::formats::sto::write_sto(&mut text, recording, recording.mean_rate_hz())
        .map_err(|e| named(path, e))?;
    std::fs::write(path, text).map_err(io(path))
}

/// A folder: Xsens exports, else an x-IMU3 log.
fn open_dir(path: &Path, options: &OpenOptions) -> Result<Recording, FileError> {
    let data = if path.join("IMUData").is_dir() {
        path.join("IMUData")
    } else {
        path.to_path_buf()
    };
    let has_txt = std::fs::read_dir(&data)
        .map_err(io(&data))?
        .filter_map(Result::ok)
        .any(|e| e.path().extension().is_some_and(|x| x == "txt"));
    if let Some(xml) = &options.mappings {
        return open_xsens(&data, Some(xml), options);
    }
    // OpenSense keeps the mapping beside IMUData/, or in it
    let own = [
        path.join("myIMUMappings.xml"),
        path.join("../myIMUMappings.xml"),
    ]
    .into_iter()
    .find(|p| has_txt && p.is_file());
    if let Some(own) = own {
        return open_xsens(&data, Some(&own), options);
    }
    if has_txt {
        return open_xsens(&data, None, options);
    }
    let rate = ximu3_rate(path)?;
    crate::formats::ximu3::read_ximu3(path, rate, options.resample, &options.orienting())
        .map_err(|e| named(path, e))
}

/// The samples of a file for framing: read as they go, or held (fused
/// in memory).
enum SampleRows {
    File(std::boxed::Box<SampleReader<std::fs::File>>),
    Held(std::vec::IntoIter<Sample>, Option<usize>),
}

impl Iterator for SampleRows {
    type Item = Result<Sample, FileError>;

    fn next(&mut self) -> Option<Self::Item> {
        match self {
            Self::File(rows) => rows.next(),
            Self::Held(rows, _) => rows.next().map(Ok),
        }
    }
}

impl SampleRows {
    fn torn_line(&self) -> Option<usize> {
        match self {
            Self::File(rows) => rows.torn_line(),
            Self::Held(_, torn) => *torn,
        }
    }
}

/// The crate's CSV: shared timestamps, or (when most frames would be
/// incomplete) each sensor on its own clock, resampled at its rate; the
/// orientations as recorded or fused ([`OpenOptions::orientation`]); its
/// phases file where there is one.
pub(crate) fn open_csv(path: &Path, options: &OpenOptions) -> Result<Recording, FileError> {
    let file = || std::fs::File::open(path).map_err(io(path));
    let reader = SampleReader::new(file()?).map_err(|e| named(path, e))?;
    let layout = reader.layout();
    let holds = Holds {
        orientation: layout.has_orientation(),
        gyr_and_acc: layout.has_raw(0) && layout.has_raw(1),
        mag: layout.has_raw(2),
    };
    let (source, note) = choose(options.orientation, holds).map_err(|e| named(path, e))?;
    let (held, said) = if source.fuses() {
        let h = fuse_csv(reader, source, options).map_err(|e| named(path, e))?;
        (Some((h.samples, h.torn)), h.said)
    } else {
        drop(reader);
        (None, Vec::new())
    };
    let rows = || -> Result<SampleRows, FileError> {
        Ok(match &held {
            Some((samples, torn)) => SampleRows::Held(samples.clone().into_iter(), *torn),
            None => SampleRows::File(std::boxed::Box::new(SampleReader::new(file()?)?)),
        })
    };
    let mut recording = frame_rows(rows, layout, options).map_err(|e| named(path, e))?;
    recording.notes.splice(0..0, note);
    if source.fuses() {
        recording.notes.push(fused_note(source, &said));
    }
    let phases = Recorder::phases_path(path);
    if phases.is_file() {
        let file = std::fs::File::open(&phases).map_err(io(&phases))?;
        recording.read_phases(file).map_err(|e| named(&phases, e))?;
    }
    // the recorder's notes (each sensor's 6- or 9-axis mode), a line each
    let notes = Recorder::notes_path(path);
    if notes.is_file() {
        let text = std::fs::read_to_string(&notes).map_err(io(&notes))?;
        recording.notes.extend(
            text.lines()
                .map(str::trim)
                .filter(|l| !l.is_empty())
                .map(str::to_string),
        );
    }
    Ok(recording)
}

/// Frames from a file's samples (`rows` opens them again as often as
/// needed): shared timestamps, or (when most frames would be incomplete)
/// each sensor on its own clock, resampled at its rate.
fn frame_rows(
    rows: impl Fn() -> Result<SampleRows, FileError>,
    layout: Layout,
    options: &OpenOptions,
) -> Result<Recording, FileError> {
    let shared =
        Recording::frames_from_rows(&mut rows()?, SampleRows::torn_line, Incomplete::Drop)?;
    if shared.dropped_frames <= shared.frames.len() {
        let mut shared = shared;
        if shared.dropped_frames > 0 {
            let note = format!(
                "{} incomplete frames dropped (a sensor missing)",
                shared.dropped_frames
            );
            shared.notes.push(note);
        }
        return Ok(shared);
    }
    // own clocks: the first sensor's times give the rate
    let mut times = Vec::new();
    for row in rows()? {
        let row = row?;
        if shared.sensors.first() == Some(&row.sensor) {
            times.push(row.t_s);
        }
    }
    let rate = rate_hz(&times).unwrap_or(100.0);
    let mut r = Recording::resampled_from_rows(
        &mut rows()?,
        SampleRows::torn_line,
        layout,
        rate,
        options.resample,
    )?;
    r.notes.push(format!(
        "each sensor has its own timestamps: resampled at {rate} Hz"
    ));
    Ok(r)
}

/// A file's samples, held with their fused orientations; its torn line;
/// each sensor's sentence of what the filter did.
struct HeldSamples {
    samples: Vec<Sample>,
    torn: Option<usize>,
    said: Vec<String>,
}

/// Every sample of `reader`, held, with its orientation from VQF (each
/// sensor's samples through the filter in turn); the torn line; each
/// sensor's sentence of what the filter did.
#[cfg_attr(not(feature = "fusion"), allow(unused_variables, unused_mut))]
fn fuse_csv(
    mut reader: SampleReader<std::fs::File>,
    source: OrientationSource,
    options: &OpenOptions,
) -> Result<HeldSamples, FileError> {
    let mut samples: Vec<Sample> = reader.by_ref().collect::<Result<_, _>>()?;
    let torn = reader.torn_line();
    let mut said = Vec::new();
    #[cfg(feature = "fusion")]
    {
        // each sensor's rows, in the order the sensors first appear
        let mut index: std::collections::HashMap<&str, usize> = std::collections::HashMap::new();
        let mut of_sensor: Vec<Vec<usize>> = Vec::new();
        for (k, s) in samples.iter().enumerate() {
            let i = *index.entry(s.sensor.as_str()).or_insert_with(|| {
                of_sensor.push(Vec::new());
                of_sensor.len() - 1
            });
            of_sensor[i].push(k);
        }
        let mut fused = Vec::with_capacity(of_sensor.len());
        for at in &of_sensor {
            let rows: Vec<RawRow> = at
                .iter()
                .map(|&k| {
                    let s = &samples[k];
                    (s.t_s, s.gyr_rad_s, s.acc_sensor, s.mag_sensor)
                })
                .collect();
            let name = &samples[at[0]].sensor;
            let line = |k: usize| samples[at[k]].line;
            fused.push(fuse_rows(
                name,
                &rows,
                source,
                &options.fusion,
                |k, reason| crate::formats::error::bad_line(line(k), reason),
            )?);
        }
        for (at, (quats, sentence)) in of_sensor.iter().zip(fused) {
            for (&k, q) in at.iter().zip(quats) {
                samples[k].glob_from_sensor = Some(q);
            }
            said.push(sentence);
        }
    }
    Ok(HeldSamples {
        samples,
        torn,
        said,
    })
}

/// Xsens exports in `data`, combined by OpenSense's mapping file, or named
/// by their device ids without one.
fn open_xsens(
    data: &Path,
    xml: Option<&Path>,
    options: &OpenOptions,
) -> Result<Recording, FileError> {
    use crate::formats::xsens::{combine, holds, read_xsens_txt};
    // (file, sensor name)
    let mut named_files: Vec<(PathBuf, String)> = Vec::new();
    let mut notes = Vec::new();
    match xml {
        #[cfg(feature = "xml")]
        Some(xml_path) => {
            let text = std::fs::read_to_string(xml_path).map_err(io(xml_path))?;
            let mappings =
                crate::formats::xsens::read_imu_mappings(&text).map_err(|e| named(xml_path, e))?;
            for (suffix, name) in &mappings.sensors {
                named_files.push((
                    data.join(format!("{}{suffix}.txt", mappings.trial_prefix)),
                    name.clone(),
                ));
            }
        }
        #[cfg(not(feature = "xml"))]
        Some(xml_path) => {
            return Err(named(
                xml_path,
                FileError::UnknownName {
                    name: xml_path.display().to_string(),
                    known: "mapping files are read with the `xml` feature, not on in this build"
                        .into(),
                },
            ));
        }
        None => {
            let mut files: Vec<PathBuf> = std::fs::read_dir(data)
                .map_err(io(data))?
                .filter_map(Result::ok)
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|x| x == "txt"))
                .collect();
            files.sort();
            for f in files {
                let stem = f.file_stem().and_then(|s| s.to_str()).unwrap_or("");
                let id = stem.rsplit('_').next().unwrap_or(stem).to_string();
                named_files.push((f, id));
            }
            notes.push(format!(
                "no myIMUMappings.xml: the sensors are named by their device ids ({}); give a map of `id,segment` lines, or the mapping file",
                named_files
                    .iter()
                    .map(|(_, n)| n.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
    }
    let mut files = Vec::new();
    let mut rate = None;
    for (path, name) in &named_files {
        let file = std::fs::File::open(path).map_err(io(path))?;
        let x = read_xsens_txt(file).map_err(|e| named(path, e))?;
        rate = rate.or(x.rate_hz);
        files.push((name.as_str(), x));
    }
    let rate = rate.ok_or_else(|| named(data, FileError::NoRate))?;
    let (source, note) = choose(options.orientation, holds(&files)).map_err(|e| named(data, e))?;
    notes.splice(0..0, note);
    if source.fuses() {
        #[cfg_attr(not(feature = "fusion"), allow(unused_mut))]
        let mut said = Vec::new();
        #[cfg(feature = "fusion")]
        for ((path, _), (name, x)) in named_files.iter().zip(files.iter_mut()) {
            let sentence = crate::formats::xsens::fuse_text(name, x, rate, source, &options.fusion)
                .map_err(|e| named(path, e))?;
            said.push(sentence);
        }
        notes.push(fused_note(source, &said));
    }
    let mut recording = combine(&files, rate).map_err(|e| named(data, e))?;
    recording.notes.extend(notes);
    Ok(recording)
}

/// An x-IMU3 log's rate: its first device's ([`rate_hz`]).
fn ximu3_rate(dir: &Path) -> Result<f64, FileError> {
    let mut folders: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(io(dir))?
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.join("Quaternion.csv").is_file() || p.join("Inertial.csv").is_file())
        .collect();
    folders.sort();
    let Some(first) = folders.first() else {
        return Err(named(dir, FileError::UnknownLayout));
    };
    let path = if first.join("Quaternion.csv").is_file() {
        first.join("Quaternion.csv")
    } else {
        first.join("Inertial.csv")
    };
    let text = std::fs::read_to_string(&path).map_err(io(&path))?;
    let times: Vec<f64> = text
        .lines()
        .skip(1)
        .filter_map(|l| l.split(',').next()?.trim().parse::<f64>().ok())
        .map(|us| us / 1e6)
        .collect();
    Ok(rate_hz(&times).unwrap_or(100.0))
}
