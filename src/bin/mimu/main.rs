//! `mimu`: the crate's programs for people who do not write Rust.
//!
//! ```text
//! mimu calibrate INPUT --method static --forward +z -o cal.json
//! mimu angles cal.json INPUT -o angles.mot
//! mimu bvh cal.json INPUT -o motion.bvh
//! mimu convert IN OUT
//! mimu report cal.json
//! mimu live --simulate 10 --web 127.0.0.1:8080
//! ```
//!
//! Exit status: 0 on success, 1 when the input is bad (with the crate's
//! error message), 2 on a usage error.

#![allow(unreachable_pub)] // a program: nothing here is exported
#![allow(clippy::doc_markdown)] // doc comments are --help text, read in a terminal

mod angles;
mod bvh;
mod calibrate;
mod calibrated;
mod convert;
mod input;
mod live;
mod report;
mod vmc;
mod web;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Calibrate wearable motion sensors to body segments, and turn recordings
/// into joint angles and animations.
#[derive(Parser)]
#[command(name = "mimu", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// One subcommand each, in its own file: its arguments and its `exec`,
/// which turns them into library options and calls the library.
#[derive(Subcommand)]
enum Command {
    Calibrate(calibrate::Args),
    Angles(angles::Args),
    Bvh(bvh::Args),
    Convert(convert::Args),
    Report(report::Args),
    /// The live system: boards on UDP, the guided calibration, joint
    /// angles; with --web, the paper's visualiser as a web page.
    Live(live::LiveArgs),
    Vmc(vmc::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse(); // a usage error exits with 2
    let result = match cli.command {
        Command::Calibrate(args) => calibrate::exec(&args),
        Command::Angles(args) => angles::exec(&args),
        Command::Bvh(args) => bvh::exec(&args),
        Command::Convert(args) => convert::exec(&args),
        Command::Report(args) => report::exec(&args),
        Command::Live(args) => live::exec(&args),
        Command::Vmc(args) => vmc::exec(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Usage(message)) => {
            eprintln!("error: {message}");
            ExitCode::from(2)
        }
        Err(Failure::Input(message)) => {
            eprintln!("error: {message}");
            ExitCode::from(1)
        }
    }
}

/// Why a command stopped.
#[derive(Debug)]
pub enum Failure {
    /// The arguments make no sense together (exit status 2).
    Usage(String),
    /// The input is bad, or could not be read or written (exit status 1).
    Input(String),
}

/// Every error of the library is bad input, said in its own words.
macro_rules! input_failure {
    ($($error:ty),*) => {$(
        impl From<$error> for Failure {
            fn from(e: $error) -> Self {
                Self::Input(e.to_string())
            }
        }
    )*};
}

input_failure!(
    mimu_calib::Error,
    mimu_calib::CalibError,
    mimu_calib::ApplyError,
    mimu_calib::Fault,
    mimu_calib::skeleton::SkeletonError,
    mimu_calib::world::WorldError,
    mimu_calib::formats::FileError,
    mimu_calib::live::LiveError,
    mimu_calib::heading::HeadingError,
    mimu_calib::pipeline::PipelineError,
    mimu_calib::live::app::AppError,
    mimu_calib::vmc::VmcError
);

impl From<std::io::Error> for Failure {
    fn from(e: std::io::Error) -> Self {
        Self::Input(e.to_string())
    }
}

impl From<std::fmt::Error> for Failure {
    fn from(e: std::fmt::Error) -> Self {
        Self::Input(e.to_string())
    }
}

/// `path: error` for a file that cannot be read or written.
pub fn io_at(path: &std::path::Path) -> impl Fn(std::io::Error) -> Failure + '_ {
    move |e| Failure::Input(format!("{}: {e}", path.display()))
}
