//! `mimu report`: the quality report stored with a calibration.

use std::path::PathBuf;

use mimu_calib::MetaValue;

use crate::Failure;
use crate::calibrated::load_calibration;

/// The quality report stored with a calibration.
#[derive(clap::Args)]
pub struct Args {
    /// The calibration (JSON).
    pub calibration: PathBuf,
}

/// Prints the stored report.
pub fn exec(args: &Args) -> Result<(), Failure> {
    let calibration = load_calibration(&args.calibration)?;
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
