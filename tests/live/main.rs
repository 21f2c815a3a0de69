//! The live system: wire format, clock sync, the sans-IO receiver under every fault, assembly, the guided session, crash-safe recordings, and the end-to-end tests on loopback.
//!
//! One test binary per subsystem (issue 17): each file here is a module.

#[path = "../common/mod.rs"]
mod common;

mod app;
mod assembly;
mod chaos;
mod clock;
mod crash;
mod end_to_end;
mod net;
mod raw_boards;
mod receiver;
mod session;
mod slimevr;
mod slimevr_heading;
mod slimevr_loopback;
mod wire;
