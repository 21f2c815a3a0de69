//! What `angles`, `bvh` and `report` share: a saved calibration, the
//! segments its sensors are on, and the skeleton they need.

use std::path::Path;

use mimu_calib::formats::angles::{AngleSet, AngleTable};
use mimu_calib::formats::recording::Recording;
use mimu_calib::heading::{CalibratedAt, HeadingOptions, Rating};
use mimu_calib::pipeline::{Heading, Pipeline};
use mimu_calib::skeleton::Rig;
use mimu_calib::{Calibration, SensorHeadings};

pub use crate::input::named;
use crate::{Failure, io_at};

pub fn load_calibration(path: &Path) -> Result<Calibration, Failure> {
    let text = std::fs::read_to_string(path).map_err(io_at(path))?;
    Calibration::from_json(&text).map_err(|e| Failure::Input(format!("{}: {e}", path.display())))
}

/// The skeleton the calibration's segments need, bound, and the height it
/// was made for ([`mimu_calib::skeleton::rig_for`]).
pub fn rig(calibration: &Calibration) -> Result<(Rig, f32), Failure> {
    mimu_calib::skeleton::rig_for(calibration).map_err(|e| match e {
        mimu_calib::skeleton::SkeletonError::NoPelvisSensor { sensors } => Failure::Input(format!(
            "no sensor is known to be on the pelvis (sensors: {}): give --map with `sensor,segment` lines",
            sensors.join(", ")
        )),
        other => other.into(),
    })
}

/// A progress bar on standard error for `n` frames (hidden when it is not
/// a terminal).
pub fn progress(n: usize, what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(n as u64);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} frames ({eta})")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(what.to_string());
    bar
}

/// The angles of `set` for every frame, with a progress bar.
pub fn table_of(
    set: &AngleSet,
    calibration: &Calibration,
    rig: &Rig,
    recording: &Recording,
) -> Result<AngleTable, Failure> {
    let matched = recording.matched_to(calibration)?;
    let bar = progress(matched.frames.len(), "angles");
    let mut pipeline = Pipeline::new(calibration.clone(), rig.clone()).with_angle_set(set.clone());
    let mut table = AngleTable {
        columns: set.columns().to_vec(),
        rows: Vec::with_capacity(matched.frames.len()),
    };
    for chunk in matched.frames.chunks(4096) {
        table.push_frames(&mut pipeline, chunk)?;
        bar.inc(chunk.len() as u64);
    }
    bar.finish_and_clear();
    Ok(table)
}

/// What `angles` and `bvh` both take: a calibration, a recording, and
/// what becomes of its headings.
#[derive(clap::Args)]
pub struct CalibratedArgs {
    /// The calibration (JSON, from `mimu calibrate`).
    pub calibration: std::path::PathBuf,
    #[command(flatten)]
    pub recording: crate::input::RecordingArgs,
    /// The sensors' headings: as-is, or through the joints (6-axis
    /// sensors, disturbed magnetometers; needs the accelerometers).
    /// [default: joints where the calibration says its sensors each have
    /// their own heading, else as-is]
    #[arg(long, value_parser = named::<Heading>(&Heading::NAMES))]
    pub heading: Option<Heading>,
}

impl CalibratedArgs {
    /// The calibration, the skeleton it needs (and its height), and the
    /// recording with its headings as asked ([`with_heading`]).
    pub fn load(&self) -> Result<(Calibration, Rig, f32, Recording), Failure> {
        let calibration = load_calibration(&self.calibration)?;
        let recording = self.recording.read()?;
        let (rig, height) = rig(&calibration)?;
        let recording = with_heading(
            self.heading,
            &calibration,
            &rig,
            recording,
            &self.recording.input,
        )?;
        Ok((calibration, rig, height, recording))
    }
}

/// The corrector's options for `input`: the defaults, with the time of
/// the calibration's N-pose if it was taken from `input`.
fn heading_options(calibration: &Calibration, input: &Path) -> HeadingOptions {
    HeadingOptions {
        calibrated_at: calibrated_at(calibration, input),
        ..HeadingOptions::default()
    }
}

/// When the calibration's N-pose was, if it was taken from `input`.
fn calibrated_at(calibration: &Calibration, input: &Path) -> CalibratedAt {
    CalibratedAt::for_source(calibration, Some(&input.display().to_string()))
}

/// After a calibration: if the recording has accelerometers and its
/// joints say the sensors' headings moved apart after the N-pose by more
/// than 2 deg, a note naming them and the flag that takes it out.
pub fn heading_note(calibration: &Calibration, recording: &Recording, input: &Path) {
    if recording.acc.is_empty() {
        return;
    }
    let Ok((rig, _)) = rig(calibration) else {
        return;
    };
    let options = heading_options(calibration, input);
    let Ok((_, summary)) = recording.heading_corrected(calibration, &rig, &options) else {
        return;
    };
    let moved: Vec<String> = calibration
        .sensors()
        .iter()
        .zip(&summary.max_drift_deg)
        .filter(|(_, d)| **d > 2.0)
        .map(|(s, d)| format!("{} {d:.1}", s.name))
        .collect();
    if !moved.is_empty() {
        eprintln!(
            "note: by the joints, these sensors' headings moved away from their N-pose headings by up to (deg): {}; \
             --heading joints on angles and bvh takes that out",
            moved.join(", ")
        );
    }
}

/// The heading to use: `asked`, else through the joints where the
/// calibration says its sensors each have their own heading (said on
/// standard error), else as-is.
fn heading_for(asked: Option<Heading>, calibration: &Calibration) -> Heading {
    asked.unwrap_or_else(|| {
        let h = Heading::for_calibration(calibration);
        if h == Heading::Joints {
            eprintln!(
                "note: the calibration says its sensors each have their own heading (6-axis): \
                 taking them through the joints (--heading joints); --heading as-is keeps them"
            );
        }
        h
    })
}

/// The recording with its headings through the joints taken out, if
/// `heading` says so (or, not given, the calibration: [`heading_for`]);
/// every sensor's estimate on standard error.
pub fn with_heading(
    heading: Option<Heading>,
    calibration: &Calibration,
    rig: &Rig,
    recording: Recording,
    input: &Path,
) -> Result<Recording, Failure> {
    let heading = heading_for(heading, calibration);
    if heading == Heading::AsIs {
        return Ok(recording);
    }
    if recording.acc.is_empty() {
        let why = if calibration.sensor_headings() == SensorHeadings::Own {
            " (the calibration says its sensors each have their own heading; --heading as-is \
             writes them as they are, wrong at every joint between two sensors' worlds)"
        } else {
            ""
        };
        return Err(Failure::Input(format!(
            "{}: --heading joints needs the sensors' accelerometers, and the recording has none{why}",
            input.display()
        )));
    }
    let options = heading_options(calibration, input);
    let (corrected, summary) = recording.heading_corrected(calibration, rig, &options)?;
    eprintln!("note: heading through the joints, at the end (relative to the reference):");
    for (sensor, h) in calibration.sensors().iter().zip(&summary.headings) {
        match h.rating {
            Rating::Reference => eprintln!("  {:<14} reference", sensor.name),
            Rating::NoJoint | Rating::Unknown => {
                eprintln!("  {:<14} left as it is ({})", sensor.name, h.rating.name());
            }
            _ => eprintln!(
                "  {:<14} {:+7.1} deg +- {:.1} ({}, joint centre {:.1} m/s2)",
                sensor.name,
                h.delta_deg,
                h.uncertainty_deg,
                h.rating.name(),
                h.excitation_m_s2
            ),
        }
    }
    Ok(corrected)
}
