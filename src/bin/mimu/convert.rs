//! `mimu convert`: a recording from one format to another.

use std::path::PathBuf;

use crate::Failure;
use crate::input::RecordingArgs;

/// From one recording format to another: the crate's CSV (.csv) or
/// OpenSim's .sto.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub recording: RecordingArgs,
    /// Where to write it: .csv or .sto.
    pub output: PathBuf,
}

/// Converts the recording.
pub fn exec(args: &Args) -> Result<(), Failure> {
    let output = args.output.as_path();
    let ext = crate::input::extension(output);
    if ext != "csv" && ext != "sto" {
        return Err(Failure::Usage(format!(
            "{}: recordings are written as .csv or .sto, not {ext:?}",
            output.display()
        )));
    }
    let recording = args.recording.read()?;
    mimu_calib::formats::open::save(&recording, output)?;
    println!(
        "{} sensors, {} frames written to {}",
        recording.sensors.len(),
        recording.frames.len(),
        output.display()
    );
    Ok(())
}
