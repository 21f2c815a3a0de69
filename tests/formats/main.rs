//! Recordings in and out: the crate's CSV, OpenSim tables, Xsens and x-IMU3 exports, angle tables, the real recordings, and every reader under hostile input.
//!
//! One test binary per subsystem (issue 17): each file here is a module.

#[path = "../common/mod.rs"]
mod common;

mod angles;
mod hostile_files;
mod mvnx;
mod open;
mod opensense;
mod opensim_names;
mod recording;
mod sto;
mod xsens;
