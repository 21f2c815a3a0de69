//! `mimu convert`: a recording from one format to another.

use std::path::PathBuf;

use mimu_calib::formats::open::{FORMATS, FileFormat, format_of};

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
    // the library's table of formats says which it writes
    if !format_of(output).is_some_and(FileFormat::writes) {
        let written: Vec<String> = FORMATS
            .iter()
            .filter(|f| f.writes())
            .map(|f| format!(".{}", f.extension))
            .collect();
        return Err(Failure::Usage(format!(
            "{}: recordings are written as {}, not {:?}",
            output.display(),
            written.join(" or "),
            crate::input::extension(output)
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
