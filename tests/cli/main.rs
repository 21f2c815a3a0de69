//! The `mimu` program, run as a person would.
//!
//! One test binary per subsystem (issue 17): each file here is a module.

#[path = "../common/mod.rs"]
mod common;

mod layout;
mod mvn;
mod program;
mod raw;
mod vmc;
