//! `mimu bvh`: a recording as a BVH animation.

use std::path::PathBuf;

use mimu_calib::Vec3;
use mimu_calib::formats::bvh::{BvhWriter, Front};

use mimu_calib::joints::ShoulderSequence;
use mimu_calib::pipeline::Heading;

use crate::calibrated::{load_calibration, named, rig, with_heading};
use crate::input::RecordingArgs;
use crate::{Failure, io_at};

/// A BVH animation of a recording (Blender, MotionBuilder).
#[derive(clap::Args)]
pub struct Args {
    /// The calibration (JSON, from `mimu calibrate`).
    pub calibration: PathBuf,
    #[command(flatten)]
    pub recording: RecordingArgs,
    /// The sensors' headings: as-is, or through the joints (6-axis
    /// sensors, disturbed magnetometers; needs the accelerometers).
    /// [default: joints where the calibration says its sensors each have
    /// their own heading, else as-is]
    #[arg(long, value_parser = named::<Heading>(&Heading::NAMES))]
    pub heading: Option<Heading>,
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
    let calibration = load_calibration(&args.calibration)?;
    let recording = args.recording.read()?;
    let (rig, height) = rig(&calibration)?;
    let recording = with_heading(
        args.heading,
        &calibration,
        &rig,
        recording,
        &args.recording.input,
    )?;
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
