//! `mimu bvh`: a recording as a BVH animation.

use std::path::PathBuf;

use mimu_calib::Vec3;
use mimu_calib::formats::bvh::{BvhWriter, Front};

use mimu_calib::joints::ShoulderSequence;

use crate::calibrated::{CalibratedArgs, named};
use crate::{Failure, io_at};

/// A BVH animation of a recording (Blender, MotionBuilder).
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub input: CalibratedArgs,
    /// The upper arms' channel order: isb (the default order, flexion
    /// first: a BVH cannot hold ISB's Y-X-Y, which turns about one axis
    /// twice), xzy (abduction, flexion, rotation: locked only with an arm
    /// straight forward) or zxy (OpenSim's).
    #[arg(long, default_value = "isb", value_parser = named::<ShoulderSequence>(&ShoulderSequence::NAMES))]
    pub shoulder: ShoulderSequence,
    /// Where to write the animation.
    #[arg(short, long)]
    pub output: PathBuf,
}

/// Writes the recording's animation.
pub fn exec(args: &Args) -> Result<(), Failure> {
    let output = args.output.as_path();
    let (calibration, rig, height, recording) = args.input.load()?;
    let bar = indicatif::ProgressBar::new_spinner();
    bar.set_message("bvh");
    let mut text = String::new();
    // facing +z: Blender's default import shows the subject from the front
    BvhWriter::new(rig.skeleton(), Front::PlusZ)
        .with_shoulder(args.shoulder)
        .write_recording(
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
