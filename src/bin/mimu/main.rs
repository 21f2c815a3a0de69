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

mod input;
mod live;
mod offline;
mod web;

use std::path::PathBuf;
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

#[derive(Subcommand)]
enum Command {
    /// Calibrate a recording (the crate's CSV, OpenSim .sto, an Xsens
    /// export folder with myIMUMappings.xml, or an x-IMU3 log folder) and
    /// print its quality report.
    Calibrate {
        /// The recording: a file or a folder.
        input: PathBuf,
        /// The method: static (the standing still window only; heading
        /// from the reference sensor's axis given by --forward, OpenSim
        /// IMU Placer's method), robust (N-pose, raise and T-pose windows:
        /// averaged, checked, both arms, the axis fitted to the whole
        /// raise) or paper (the paper's method, from single samples of the
        /// N- and T-pose).
        #[arg(long, default_value = "static",
              value_parser = clap::builder::PossibleValuesParser::new(mimu_calib::Method::NAMES))]
        method: String,
        /// For --method static: which axis of the reference sensor points
        /// forward: +x, -x, +y, -y, +z or -z.
        #[arg(long, allow_hyphen_values = true)]
        forward: Option<String>,
        /// The recording's world: enu, nwu, ned, bno055, opengl, steamvr,
        /// blender, or zup / yup.
        #[arg(long, default_value = "zup")]
        world: String,
        /// Which sensor is on which segment: a CSV file of `sensor,segment`
        /// lines (default: known names such as pelvis_imu, femur_r_imu,
        /// "Right Upper Leg", or sensors named after segments); or, for a
        /// folder of Xsens exports, OpenSense's myIMUMappings.xml, which
        /// names them. The sensor on the pelvis is the reference, those on
        /// the upper arms the arms.
        #[arg(long)]
        map: Option<PathBuf>,
        /// The N-pose (standing still) window, seconds: START:END (default
        /// the recording's phases file, else 0:1).
        #[arg(long)]
        npose: Option<String>,
        /// The raise window, seconds: START:END (robust, paper).
        #[arg(long)]
        raise: Option<String>,
        /// The T-pose window, seconds: START:END (robust, paper).
        #[arg(long)]
        tpose: Option<String>,
        /// The subject's height, metres, kept with the calibration.
        #[arg(long, default_value_t = 1.75)]
        height: f32,
        /// Where to write the calibration (JSON).
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Joint angles over a recording, as CSV (.csv) or OpenSim motion
    /// (.mot), in degrees.
    Angles {
        /// The calibration (JSON, from `mimu calibrate`).
        calibration: PathBuf,
        /// The recording.
        input: PathBuf,
        /// For a folder of Xsens exports: the myIMUMappings.xml that names
        /// them (as given to `mimu calibrate`).
        #[arg(long)]
        map: Option<PathBuf>,
        /// Where to write the angles: .csv or .mot.
        #[arg(short, long)]
        output: PathBuf,
    },
    /// A BVH animation of a recording (Blender, MotionBuilder).
    Bvh {
        /// The calibration (JSON, from `mimu calibrate`).
        calibration: PathBuf,
        /// The recording.
        input: PathBuf,
        /// For a folder of Xsens exports: the myIMUMappings.xml that names
        /// them (as given to `mimu calibrate`).
        #[arg(long)]
        map: Option<PathBuf>,
        /// Where to write the animation.
        #[arg(short, long)]
        output: PathBuf,
    },
    /// From one recording format to another: the crate's CSV (.csv) or
    /// OpenSim's .sto.
    Convert {
        /// The recording to read: a file or a folder.
        input: PathBuf,
        /// For a folder of Xsens exports: the myIMUMappings.xml that names
        /// them.
        #[arg(long)]
        map: Option<PathBuf>,
        /// Where to write it: .csv or .sto.
        output: PathBuf,
    },
    /// The quality report stored with a calibration.
    Report {
        /// The calibration (JSON).
        calibration: PathBuf,
    },
    /// The live system: boards on UDP, the guided calibration, joint
    /// angles; with --web, the paper's visualiser as a web page.
    Live(live::LiveArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse(); // a usage error exits with 2
    let result = match cli.command {
        Command::Calibrate {
            input,
            method,
            forward,
            world,
            map,
            npose,
            raise,
            tpose,
            height,
            output,
        } => offline::calibrate(&offline::CalibrateArgs {
            input,
            method,
            forward,
            world,
            map,
            npose,
            raise,
            tpose,
            height,
            output,
        }),
        Command::Angles {
            calibration,
            input,
            map,
            output,
        } => offline::angles(&calibration, &input, &output, map.as_deref()),
        Command::Bvh {
            calibration,
            input,
            map,
            output,
        } => offline::bvh(&calibration, &input, &output, map.as_deref()),
        Command::Convert { input, map, output } => {
            offline::convert(&input, &output, map.as_deref())
        }
        Command::Report { calibration } => offline::report(&calibration),
        Command::Live(args) => live::run(&args),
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

impl From<mimu_calib::Error> for Failure {
    fn from(e: mimu_calib::Error) -> Self {
        Self::Input(e.to_string())
    }
}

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
