//! The calibration's math and its checks: the paper's formulas against known answers and identities, bad input, the calibrator and its methods, the simulator, worlds, saved calibrations and serde.
//!
//! One test binary per subsystem (issue 17): each file here is a module.

#[path = "../common/mod.rs"]
mod common;

mod bad_input;
mod calibrator;
mod error_sources;
mod functional;
mod known_answer;
mod own_heading;
mod properties;
mod raw_fusion;
mod saved;
mod serde_round_trip;
mod simulator;
mod world;
