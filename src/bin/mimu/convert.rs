//! `mimu convert`: a recording from one format to another.

use std::path::PathBuf;

use crate::input::RecordingArgs;
use crate::{Failure, io_at};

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
            let mut text = String::new();
            mimu_calib::formats::sto::write_sto(&mut text, &recording, recording.mean_rate_hz())?;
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
