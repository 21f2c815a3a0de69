//! Orientations from raw samples (`mimu_calib::fusion`, VQF): parity with
//! the official implementation on real data, and bad input.

mod bad_input;
mod parity;
mod recordings;
