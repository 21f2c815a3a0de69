//! The frame pipeline: one frame of readings in, the body and its angles
//! out (`mimu_calib::pipeline`).
//!
//! One test binary per subsystem (issue 17): each file here is a module.
//! This binary counts each thread's allocations (`allocation-counter`
//! replaces its global allocator), so that "a frame allocates nothing" is
//! a test, not a promise.

#[path = "../common/mod.rs"]
mod common;

mod batch;
mod frames;
