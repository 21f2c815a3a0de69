//! `mimu calibrate`: a recording in, a calibration (JSON) and its report
//! out.

use std::path::PathBuf;

use mimu_calib::formats::recording::{
    CalibrateSpec, NPoseWindow, PhaseMark, Recording, SpecRequest,
};
use mimu_calib::{CalibError, CalibrationOptions, Phase, QualityError, Vec3};

use crate::input::{RecordingArgs, segment_map, window};
use crate::{Failure, io_at};

/// Calibrate a recording (the crate's CSV, OpenSim .sto, an Xsens export
/// folder with myIMUMappings.xml, an Xsens MVN .mvnx, or an x-IMU3 log folder) and print its
/// quality report.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub recording: RecordingArgs,
    /// The method: static (the standing still window only; heading
    /// from the reference sensor's axis given by --forward, OpenSim
    /// IMU Placer's method), robust (N-pose, raise and T-pose windows:
    /// averaged, checked, both arms, the axis fitted to the whole
    /// raise), paper (the paper's method, from single samples of the
    /// N- and T-pose) or functional (the N-pose and the motion after it:
    /// each knee's and elbow's hinge axis gives its segments' heading, the
    /// knees' the body's; no --forward, no T-pose).
    #[arg(long, default_value = "static",
          value_parser = clap::builder::PossibleValuesParser::new(mimu_calib::Method::NAMES))]
    pub method: String,
    /// For --method static: which axis of the reference sensor points
    /// forward: +x, -x, +y, -y, +z or -z.
    #[arg(long, allow_hyphen_values = true)]
    pub forward: Option<String>,
    /// The recording's world: enu, nwu, ned, bno055, opengl, steamvr,
    /// blender, or zup / yup.
    #[arg(long, default_value = "zup")]
    pub world: String,
    /// The N-pose (standing still) window, seconds: START:END, or auto
    /// (the first window of at least 1 s in which every sensor stays
    /// within 1 deg of its mean, on for as long as it does). Default: the
    /// recording's phases file, else 0:1.
    #[arg(long)]
    pub npose: Option<String>,
    /// The raise window, seconds: START:END (robust, paper).
    #[arg(long)]
    pub raise: Option<String>,
    /// The T-pose window, seconds: START:END (robust, paper).
    #[arg(long)]
    pub tpose: Option<String>,
    /// The motion window, seconds: START:END (functional; default the
    /// phases file's `motion`, as `mimu live` records it, else the whole
    /// recording after the N-pose).
    #[arg(long)]
    pub motion: Option<String>,
    /// The largest spread of a still window, degrees RMS to its mean
    /// (default 2): above it a sensor moved.
    #[arg(long, value_name = "DEG")]
    pub still_limit: Option<f32>,
    /// Hold only these sensors (comma-separated names) to the stillness
    /// limit; the others' still windows are taken as they are, with a
    /// warning (for a recording whose hands moved while the body stood).
    #[arg(long, value_name = "SENSOR,...", value_delimiter = ',')]
    pub still: Option<Vec<String>>,
    /// The subject's height, metres, kept with the calibration.
    #[arg(long, default_value_t = 1.75)]
    pub height: f32,
    /// Where to write the calibration (JSON).
    #[arg(short, long)]
    pub output: PathBuf,
}

/// An axis by name: `+x`, `-z`, ... ([`mimu_calib::world::Axis`]).
pub fn axis(text: &str) -> Result<Vec3, Failure> {
    text.parse::<mimu_calib::world::Axis>()
        .map(mimu_calib::world::Axis::unit)
        .map_err(|_| {
            Failure::Usage(format!(
                "--forward takes +x, -x, +y, -y, +z or -z, not {:?}",
                text.trim().to_ascii_lowercase()
            ))
        })
}

/// A phase and the window its flag gives, if it was given.
type FlagWindow = (Phase, Option<(f64, f64)>);

/// Whether `--npose auto` asks for the N-pose found by itself (the
/// default for the functional method, unless a phases file beside the
/// recording marks it, as `mimu live` records it).
fn npose_auto(args: &Args) -> bool {
    match args.npose.as_deref() {
        Some(t) => t.trim().eq_ignore_ascii_case("auto"),
        None => args.method.trim().eq_ignore_ascii_case("functional") && !phases_mark_npose(args),
    }
}

/// Whether a phases file beside the recording marks an N-pose.
fn phases_mark_npose(args: &Args) -> bool {
    let input = &args.recording.input;
    if crate::input::extension(input) != "csv" {
        return false;
    }
    let path = mimu_calib::formats::recording::Recorder::phases_path(input);
    let Ok(file) = std::fs::File::open(path) else {
        return false;
    };
    let mut phases = Recording::default();
    phases.read_phases(file).is_ok() && phases.phases.iter().any(|m| m.phase == Some(Phase::NPose))
}

/// The phase windows given by flags, parsed before anything is read
/// (`--npose auto` is found after).
fn flag_windows(args: &Args) -> Result<Vec<FlagWindow>, Failure> {
    let npose = if npose_auto(args) { &None } else { &args.npose };
    [
        (Phase::NPose, npose, "npose"),
        (Phase::Raise, &args.raise, "raise"),
        (Phase::TPose, &args.tpose, "tpose"),
    ]
    .into_iter()
    .map(|(phase, flag, name)| Ok((phase, flag.as_deref().map(|t| window(t, name)).transpose()?)))
    .collect()
}

/// Calibrates the recording and writes the calibration.
pub fn exec(args: &Args) -> Result<(), Failure> {
    // Every usage error is found before the recording is read, by the
    // library's one check of a calibration asked for.
    let forward = args.forward.as_deref().map(axis).transpose()?;
    let flags = flag_windows(args)?;
    let given = |phase: Phase| {
        flags
            .iter()
            .find(|(p, _)| *p == phase)
            .and_then(|(_, w)| *w)
    };
    let auto = npose_auto(args);
    let request = SpecRequest {
        method: args.method.clone(),
        forward,
        world: args.world.clone(),
        npose: Some(match (auto, given(Phase::NPose)) {
            (true, _) => NPoseWindow::Auto,
            (false, Some((a, b))) => NPoseWindow::Given(a, b),
            (false, None) => NPoseWindow::Recorded,
        }),
        raise: given(Phase::Raise),
        tpose: given(Phase::TPose),
        motion: args
            .motion
            .as_deref()
            .map(|t| window(t, "motion"))
            .transpose()?,
        still_limit_deg: args.still_limit,
        still: args.still.clone().unwrap_or_default(),
        height_m: args.height,
    };
    let mut spec = CalibrateSpec::from_request(&request)
        .map_err(|e| Failure::Usage(e.text(|o| format!("--{}", o.replace('_', "-")))))?;
    let (method, options) = (spec.method, spec.options);
    let phases_file = crate::input::extension(&args.recording.input) == "csv"
        && mimu_calib::formats::recording::Recorder::phases_path(&args.recording.input).is_file();
    let missing = flags
        .iter()
        .any(|(phase, w)| w.is_none() && !(auto && *phase == Phase::NPose));
    if method.uses_arms() && !phases_file && missing {
        return Err(Failure::Usage(
            "--method robust and paper need the N-pose, raise and T-pose windows: a phases file beside the recording, or --npose, --raise and --tpose".into(),
        ));
    }
    let recording = args.recording.read()?;
    let segments = segment_map(&recording.sensors, args.recording.segment_map())?;
    spec.segments = Some(segments);
    spec.source = Some(args.recording.input.display().to_string());
    let done = recording.calibrate(&spec).map_err(|e| match e {
        mimu_calib::Error::Calib(CalibError::Quality(QualityError::EmptyPhase { phase })) if phase != Phase::NPose => {
            Failure::Input(format!(
                "{}: its phases file lacks the N-pose, raise or T-pose window: give --npose, --raise and --tpose",
                args.recording.input.display()
            ))
        }
        mimu_calib::Error::Calib(e @ CalibError::Quality(QualityError::NotStill { .. })) => {
            let windows = recording
                .calibration_windows(&spec, &mut Vec::new())
                .unwrap_or_default();
            not_still_advice(e, &recording, &windows, &options)
        }
        other => other.into(),
    })?;
    for note in &done.notes {
        eprintln!("note: {note}");
    }
    let mut recording = recording;
    recording.phases = done.phases;
    let calibration = done.calibration;
    println!("{}", calibration.report());
    crate::calibrated::heading_note(&calibration, &recording, &args.recording.input);
    std::fs::write(&args.output, calibration.to_json()?).map_err(io_at(&args.output))?;
    println!("calibration written to {}", args.output.display());
    Ok(())
}

/// A sensor that moved in a still window of a recording that exists: what
/// to try instead of recording again (another window, a wider limit,
/// leaving the sensor out of the check).
fn not_still_advice(
    e: CalibError,
    recording: &Recording,
    windows: &[PhaseMark],
    options: &CalibrationOptions,
) -> Failure {
    let CalibError::Quality(QualityError::NotStill {
        name,
        phase,
        rms_deg,
        max_rms_deg,
        ..
    }) = &e
    else {
        return e.into();
    };
    let window = windows
        .iter()
        .find(|m| m.phase == Some(*phase))
        .map_or(String::new(), |m| {
            format!(" ({:.2}:{:.2} s)", m.start_s, m.end_s)
        });
    let mut tries = Vec::new();
    if *phase == Phase::NPose
        && let Ok(w) =
            mimu_calib::find_still_window(&recording.frames, &recording.sensors, &[], options)
    {
        tries.push(format!(
            "--npose {:.2}:{:.2} (the first window in which every sensor stays within {} deg of its mean)",
            w.start_s, w.end_s, options.npose_band_deg
        ));
    }
    tries.push(format!(
        "--still-limit {:.0} (to accept this spread)",
        rms_deg.ceil()
    ));
    let others: Vec<&str> = recording
        .sensors
        .iter()
        .map(String::as_str)
        .filter(|s| s != name)
        .collect();
    tries.push(format!(
        "--still {} (every sensor but {name:?} held to the limit)",
        others.join(",")
    ));
    Failure::Input(format!(
        "{name:?} moved during the {phase}{window}: spread {rms_deg:.2} degrees RMS, above the \
         limit of {max_rms_deg:.2}; try {}",
        tries.join(", or ")
    ))
}
