//! `mimu angles`: joint angles over a recording, as CSV or OpenSim motion.

use std::path::PathBuf;

use mimu_calib::joints::{LowerBodyAngles, TenLinkAngles};

use crate::calibrated::{Body, Heading, load_calibration, rig, table_of, with_heading};
use crate::input::RecordingArgs;
use crate::{Failure, io_at};

/// Joint angles over a recording, as CSV (.csv) or OpenSim motion (.mot),
/// in degrees.
#[derive(clap::Args)]
pub struct Args {
    /// The calibration (JSON, from `mimu calibrate`).
    pub calibration: PathBuf,
    #[command(flatten)]
    pub recording: RecordingArgs,
    /// The sensors' headings: as-is, or through the joints (6-axis
    /// sensors, disturbed magnetometers; needs the accelerometers).
    #[arg(long, value_enum, default_value_t = Heading::AsIs)]
    pub heading: Heading,
    /// The columns' names: isb (the crate's, `r_hip_flexion_deg`, ...) or
    /// opensim (the coordinates of OpenSim's Rajagopal 2015 model, with
    /// its signs, so that the .mot drives the model; angles it has no
    /// coordinate for are left out).
    #[arg(long, value_enum, default_value = "isb")]
    pub names: NameSet,
    /// Where to write the angles: .csv or .mot.
    #[arg(short, long)]
    pub output: PathBuf,
}

/// The columns' names (`--names`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum NameSet {
    /// The crate's (ISB).
    Isb,
    /// OpenSim's Rajagopal 2015 model's coordinates.
    Opensim,
}

/// Writes the recording's joint angles.
pub fn exec(args: &Args) -> Result<(), Failure> {
    let output = args.output.as_path();
    let ext = crate::input::extension(output);
    if ext != "csv" && ext != "mot" {
        return Err(Failure::Usage(format!(
            "{}: angles are written as .csv or .mot",
            output.display()
        )));
    }
    let calibration = load_calibration(&args.calibration)?;
    let recording = args.recording.read()?;
    let (rig, body, _) = rig(&calibration)?;
    let recording = with_heading(
        args.heading,
        &calibration,
        &rig,
        recording,
        &args.recording.input,
    )?;
    let table = match body {
        Body::Lower => table_of::<LowerBodyAngles>(&calibration, &rig, &recording)?,
        Body::TenLink => table_of::<TenLinkAngles>(&calibration, &rig, &recording)?,
    };
    let table = table.named(match args.names {
        NameSet::Isb => mimu_calib::formats::angles::Names::Isb,
        NameSet::Opensim => mimu_calib::formats::angles::Names::OpenSim,
    });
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
