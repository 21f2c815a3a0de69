//! `mimu angles`: joint angles over a recording, as CSV or OpenSim motion.

use std::path::PathBuf;

use mimu_calib::formats::angles::{AngleOptions, AngleSet, Names, OPENSIM_RANGES_DEG};
use mimu_calib::joints::{PronationZero, ShoulderSequence};

use crate::calibrated::{CalibratedArgs, named, table_of};
use crate::{Failure, io_at};

/// Joint angles over a recording, as CSV (.csv) or OpenSim motion (.mot),
/// in degrees.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub input: CalibratedArgs,
    /// The columns' names: isb (the crate's, `r_hip_flexion_deg`, ...) or
    /// opensim (the coordinates of OpenSim's Rajagopal 2015 model, with
    /// its signs, so that the .mot drives the model; angles it has no
    /// coordinate for are left out).
    #[arg(long, default_value = "isb", value_parser = named::<Names>(&Names::NAMES))]
    pub names: Names,
    /// The shoulders' sequence: isb (Y-X-Y: plane of elevation, elevation,
    /// rotation; locked with the arm hanging), xzy (flexion, abduction,
    /// rotation; locked with the arm straight forward) or zxy (OpenSim's).
    /// Each shoulder also gets a column `..._near_lock`, 1 where its
    /// sequence is within 5 deg of its lock. [default: isb; zxy with
    /// --names opensim]
    #[arg(long, value_parser = named::<ShoulderSequence>(&ShoulderSequence::NAMES))]
    pub shoulder: Option<ShoulderSequence>,
    /// Where the forearms' pronation is zero: npose (palms on the thighs)
    /// or anatomical (ISB's, palms forward: 90 deg more). [default: npose;
    /// anatomical with --names opensim]
    #[arg(long, value_parser = named::<PronationZero>(&PronationZero::NAMES))]
    pub pronation: Option<PronationZero>,
    /// Where to write the angles: .csv or .mot.
    #[arg(short, long)]
    pub output: PathBuf,
}

/// The angles' options: the flags', or what OpenSim's names need (the
/// library's rule).
fn options(args: &Args) -> Result<AngleOptions, Failure> {
    args.names
        .angle_options(args.shoulder, args.pronation)
        .map_err(|e| {
            Failure::Usage(format!(
                "--names {e}; leave out --shoulder and --pronation, or use --names isb"
            ))
        })
}

pub fn exec(args: &Args) -> Result<(), Failure> {
    let output = args.output.as_path();
    let ext = crate::input::extension(output);
    if ext != "csv" && ext != "mot" {
        return Err(Failure::Usage(format!(
            "{}: angles are written as .csv or .mot",
            output.display()
        )));
    }
    let options = options(args)?;
    let (calibration, rig, _, recording) = args.input.load()?;
    let set = AngleSet::new(rig.skeleton(), options);
    let mut table = table_of(&set, &calibration, &rig, &recording)?;
    if args.names == Names::OpenSim {
        table = table.named(Names::OpenSim);
        // the model's coordinates are clamped to their ranges (it cannot
        // assemble a knee beyond straight): so are these, said
        for c in table.clamp_to(OPENSIM_RANGES_DEG) {
            eprintln!("note: {c}; --names isb keeps them");
        }
    }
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
