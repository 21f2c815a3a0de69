//! The run-time path: the hot loop, every SIMD path against the portable one, and the allocation-free contract.
//!
//! One test binary per subsystem (issue 17): each file here is a module.

#[path = "../common/mod.rs"]
mod common;

mod apply;
mod simd_paths;
