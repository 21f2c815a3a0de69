//! The offline commands: calibrate, angles, bvh, convert, report.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use mimu_calib::formats::angles::{AngleRow, AngleTable};
use mimu_calib::formats::bvh::{BvhWriter, Front};
use mimu_calib::formats::recording::{PhaseMark, Recording};
use mimu_calib::joints::{LowerBodyAngles, TenLinkAngles};
use mimu_calib::skeleton::{Rig, Skeleton};
use mimu_calib::world::World;
use mimu_calib::{
    Calibration, CalibrationOptions, Calibrator, MetaValue, Method, Phase, Role, Vec3,
};

use crate::input::{read_recording, segment_map, window};
use crate::{Failure, io_at};

/// What `mimu calibrate` takes.
pub struct CalibrateArgs {
    pub input: PathBuf,
    pub method: String,
    pub forward: Option<String>,
    pub world: String,
    pub map: Option<PathBuf>,
    pub npose: Option<String>,
    pub raise: Option<String>,
    pub tpose: Option<String>,
    pub height: f32,
    pub output: PathBuf,
}

/// Whether `path` is an XML file (OpenSense's `myIMUMappings.xml`) rather
/// than a `sensor,segment` list.
pub fn is_xml(path: &Path) -> bool {
    crate::input::extension(path) == "xml"
}

/// An axis by name: `+x`, `-z`, ... ([`mimu_calib::world::Axis`]).
fn axis(text: &str) -> Result<Vec3, Failure> {
    text.parse::<mimu_calib::world::Axis>()
        .map(mimu_calib::world::Axis::unit)
        .map_err(|_| {
            Failure::Usage(format!(
                "--forward takes +x, -x, +y, -y, +z or -z, not {:?}",
                text.trim().to_ascii_lowercase()
            ))
        })
}

/// A calibrator for the world named `world` ([`World`]'s names), or for an
/// up only (`zup`, `yup`).
fn calibrator(world: &str) -> Result<Calibrator, Failure> {
    let options = CalibrationOptions::default();
    match world.trim().to_ascii_lowercase().as_str() {
        "zup" => return Ok(Calibrator::new(Vec3::Z, options)),
        "yup" => return Ok(Calibrator::new(Vec3::Y, options)),
        _ => {}
    }
    let named: World = world.parse().map_err(|_| {
        Failure::Usage(format!(
            "--world takes {}, zup or yup, not {:?}",
            World::ALL.map(World::name).join(", "),
            world.trim().to_ascii_lowercase()
        ))
    })?;
    Ok(Calibrator::in_world(named, options)?)
}

/// A phase and the window its flag gives, if it was given.
type FlagWindow = (Phase, Option<(f64, f64)>);

/// The phase windows given by flags, parsed before anything is read.
fn flag_windows(args: &CalibrateArgs) -> Result<Vec<FlagWindow>, Failure> {
    [
        (Phase::NPose, &args.npose, "npose"),
        (Phase::Raise, &args.raise, "raise"),
        (Phase::TPose, &args.tpose, "tpose"),
    ]
    .into_iter()
    .map(|(phase, flag, name)| Ok((phase, flag.as_deref().map(|t| window(t, name)).transpose()?)))
    .collect()
}

/// The phase windows: the flags, else the recording's own marks; the
/// N-pose defaults to the first second.
fn windows(flags: &[FlagWindow], recording: &Recording) -> Vec<PhaseMark> {
    let recorded = |phase: Phase| recording.phases.iter().find(|m| m.phase == Some(phase));
    let mut out = Vec::new();
    for &(phase, flag) in flags {
        match (flag, recorded(phase)) {
            (Some((a, b)), _) => out.push(PhaseMark::of(phase, a, b)),
            (None, Some(mark)) => out.push(*mark),
            (None, None) if phase == Phase::NPose => {
                let t0 = recording.frames[0].0;
                eprintln!(
                    "note: the N-pose window is the first second ({t0:.2} to {:.2} s); --npose START:END to change it",
                    t0 + 1.0
                );
                out.push(PhaseMark::of(phase, t0, t0 + 1.0));
            }
            (None, None) => {}
        }
    }
    out
}

pub fn calibrate(args: &CalibrateArgs) -> Result<(), Failure> {
    // Every usage error is found before the recording is read.
    let forward = args.forward.as_deref().map(axis).transpose()?;
    let method = Method::from_name(&args.method, forward).map_err(|e| match e {
        mimu_calib::Error::NoForwardAxis => Failure::Usage(
            "--method static needs --forward: the reference sensor's axis that points forward (+x, -z, ...)"
                .into(),
        ),
        other => Failure::Usage(other.to_string()),
    })?;
    let mut calibrator = calibrator(&args.world)?;
    let flags = flag_windows(args)?;
    let phases_file = crate::input::extension(&args.input) == "csv"
        && mimu_calib::formats::recording::Recorder::phases_path(&args.input).is_file();
    if method.uses_arms() && !phases_file && flags.iter().any(|(_, w)| w.is_none()) {
        return Err(Failure::Usage(
            "--method robust and paper need the N-pose, raise and T-pose windows: a phases file beside the recording, or --npose, --raise and --tpose".into(),
        ));
    }
    let xml = args.map.as_deref().filter(|m| is_xml(m));
    let mut recording = read_recording(&args.input, xml)?;
    let segments = segment_map(
        &recording.sensors,
        args.map.as_deref().filter(|m| !is_xml(m)),
    )?;
    recording.phases = windows(&flags, &recording);
    if method.uses_arms() && recording.phases.len() < 3 {
        return Err(Failure::Input(format!(
            "{}: its phases file lacks the N-pose, raise or T-pose window: give --npose, --raise and --tpose",
            args.input.display()
        )));
    }
    let arms = method.uses_arms();
    for name in &recording.sensors {
        let role = segments
            .get(name)
            .map_or(Role::Segment, |segment| Role::for_segment(segment, arms));
        calibrator.add_sensor(name, role)?;
    }
    recording.replay_into(&mut calibrator)?;
    let mut calibration = calibrator.finish(method)?;
    let meta = calibration.metadata_mut();
    meta.insert(
        "segments".into(),
        MetaValue::Map(
            segments
                .iter()
                .map(|(k, v)| (k.clone(), MetaValue::Text(v.clone())))
                .collect(),
        ),
    );
    meta.insert("height_m".into(), MetaValue::Number(f64::from(args.height)));
    meta.insert(
        "source".into(),
        MetaValue::Text(args.input.display().to_string()),
    );
    println!("{}", calibration.report());
    std::fs::write(&args.output, calibration.to_json()?).map_err(io_at(&args.output))?;
    println!("calibration written to {}", args.output.display());
    Ok(())
}

fn load_calibration(path: &Path) -> Result<Calibration, Failure> {
    let text = std::fs::read_to_string(path).map_err(io_at(path))?;
    Calibration::from_json(&text).map_err(|e| Failure::Input(format!("{}: {e}", path.display())))
}

/// Which segments the calibration's sensors are on: its metadata, else
/// the known names.
fn segments_of(calibration: &Calibration) -> Result<BTreeMap<String, String>, Failure> {
    if let Some(MetaValue::Map(m)) = calibration.metadata().get("segments") {
        return Ok(m
            .iter()
            .filter_map(|(k, v)| match v {
                MetaValue::Text(s) => Some((k.clone(), s.clone())),
                _ => None,
            })
            .collect());
    }
    let names: Vec<String> = calibration
        .sensors()
        .iter()
        .map(|s| s.name.clone())
        .collect();
    segment_map(&names, None)
}

/// Which angles a rig gives.
#[derive(Clone, Copy)]
enum Body {
    Lower,
    TenLink,
}

/// The skeleton the calibration's segments need, bound.
fn rig(calibration: &Calibration) -> Result<(Rig, Body, f32), Failure> {
    let segments = segments_of(calibration)?;
    let height = match calibration.metadata().get("height_m") {
        #[allow(clippy::cast_possible_truncation)]
        Some(MetaValue::Number(h)) => *h as f32,
        _ => 1.75,
    };
    // the smallest preset that has every segment a sensor is on
    let covers = |s: &Skeleton| segments.values().all(|v| s.segment_index(v).is_some());
    let lower = Skeleton::lower_body_for_height(height)?;
    let ten = Skeleton::paper_ten_link_for_height(height)?;
    let (skeleton, body) = if covers(&lower) {
        (lower, Body::Lower)
    } else if covers(&ten) {
        (ten, Body::TenLink)
    } else {
        // the ten-link angles where its segments are all worn
        let worn = ten
            .segments()
            .iter()
            .all(|g| segments.values().any(|v| *v == g.name));
        let body = if worn { Body::TenLink } else { Body::Lower };
        (Skeleton::full_body_for_height(height)?, body)
    };
    let pairs: Vec<(&str, &str)> = segments
        .iter()
        .map(|(k, v)| (k.as_str(), v.as_str()))
        .collect();
    // only the segments worn (and those they hang from): no arms or head
    // in a lower body's animation
    let worn: Vec<&str> = segments.values().map(String::as_str).collect();
    let skeleton = skeleton.pruned(&worn)?;
    Ok((skeleton.bind(calibration, &pairs)?, body, height))
}

/// A progress bar on standard error for `n` frames (hidden when it is not
/// a terminal).
fn progress(n: usize, what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(n as u64);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} frames ({eta})")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(what.to_string());
    bar
}

/// Angles of every frame, in chunks, with a progress bar.
fn table_of<R: AngleRow>(
    calibration: &Calibration,
    rig: &Rig,
    recording: &Recording,
) -> Result<AngleTable, Failure> {
    let matched = recording.matched_to(calibration)?;
    let bar = progress(matched.frames.len(), "angles");
    let mut table = AngleTable::of::<R>();
    for chunk in matched.frames.chunks(500) {
        let part = AngleTable::of_frames::<R>(calibration, rig, chunk)?;
        table.rows.extend(part.rows);
        bar.inc(chunk.len() as u64);
    }
    bar.finish_and_clear();
    Ok(table)
}

pub fn angles(
    calibration: &Path,
    input: &Path,
    output: &Path,
    xml: Option<&Path>,
) -> Result<(), Failure> {
    let ext = crate::input::extension(output);
    if ext != "csv" && ext != "mot" {
        return Err(Failure::Usage(format!(
            "{}: angles are written as .csv or .mot",
            output.display()
        )));
    }
    let calibration = load_calibration(calibration)?;
    let recording = read_recording(input, xml)?;
    let (rig, body, _) = rig(&calibration)?;
    let table = match body {
        Body::Lower => table_of::<LowerBodyAngles>(&calibration, &rig, &recording)?,
        Body::TenLink => table_of::<TenLinkAngles>(&calibration, &rig, &recording)?,
    };
    let mut text = String::new();
    if ext == "csv" {
        table.write_csv(&mut text)?;
    } else {
        let name = output
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("angles");
        table.write_mot(&mut text, name)?;
    }
    std::fs::write(output, text).map_err(io_at(output))?;
    println!(
        "{} frames, {} angles each, written to {}",
        table.rows.len(),
        table.columns.len(),
        output.display()
    );
    Ok(())
}

pub fn bvh(
    calibration: &Path,
    input: &Path,
    output: &Path,
    xml: Option<&Path>,
) -> Result<(), Failure> {
    let calibration = load_calibration(calibration)?;
    let recording = read_recording(input, xml)?;
    let (rig, _, height) = rig(&calibration)?;
    let bar = indicatif::ProgressBar::new_spinner();
    bar.set_message("bvh");
    let mut text = String::new();
    // facing +z: Blender's default import shows the subject from the front
    BvhWriter::new(rig.skeleton(), Front::PlusZ).write_recording(
        &mut text,
        &calibration,
        &rig,
        &recording,
        Vec3::new(0.0, 0.53 * height, 0.0),
    )?;
    bar.finish_and_clear();
    std::fs::write(output, text).map_err(io_at(output))?;
    println!(
        "{} frames written to {}",
        recording.frames.len(),
        output.display()
    );
    Ok(())
}

pub fn convert(input: &Path, output: &Path, xml: Option<&Path>) -> Result<(), Failure> {
    let ext = crate::input::extension(output);
    if ext != "csv" && ext != "sto" {
        return Err(Failure::Usage(format!(
            "{}: recordings are written as .csv or .sto, not {ext:?}",
            output.display()
        )));
    }
    let recording = read_recording(input, xml)?;
    match ext.as_str() {
        "csv" => {
            let file = std::fs::File::create(output).map_err(io_at(output))?;
            recording.write_samples(std::io::BufWriter::new(file))?;
            if !recording.phases.is_empty() {
                let path = mimu_calib::formats::recording::Recorder::phases_path(output);
                let file = std::fs::File::create(&path).map_err(io_at(&path))?;
                recording.write_phases(file)?;
            }
        }
        "sto" => {
            let rate = match (recording.frames.first(), recording.frames.last()) {
                (Some(a), Some(b)) if recording.frames.len() > 1 => {
                    ((recording.frames.len() - 1) as f64 / (b.0 - a.0) * 1e3).round() / 1e3
                }
                _ => 100.0,
            };
            let mut text = String::new();
            mimu_calib::formats::sto::write_sto(&mut text, &recording, rate)?;
            std::fs::write(output, text).map_err(io_at(output))?;
        }
        other => {
            return Err(Failure::Usage(format!(
                "{}: recordings are written as .csv or .sto, not {other:?}",
                output.display()
            )));
        }
    }
    println!(
        "{} sensors, {} frames written to {}",
        recording.sensors.len(),
        recording.frames.len(),
        output.display()
    );
    Ok(())
}

pub fn report(calibration: &Path) -> Result<(), Failure> {
    let calibration = load_calibration(calibration)?;
    println!("{}", calibration.report());
    for (key, value) in calibration.metadata() {
        if let MetaValue::Text(v) = value {
            println!("{key}: {v}");
        } else if let MetaValue::Number(v) = value {
            println!("{key}: {v}");
        }
    }
    Ok(())
}
