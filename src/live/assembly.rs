//! One sensor's timestamped samples, and its orientation at any time: the
//! resampling by slerp that [`Receiver`](super::receiver::Receiver) uses to
//! put every board onto the frame times of the host clock, and that the
//! readers of recordings whose sensors have their own clocks use too.
//!
//! Frames follow the crate's [conventions](crate#conventions). Times are
//! microseconds of whichever clock the caller keeps the samples on (the
//! receiver keeps each board's on the board's own clock, which never runs
//! backwards, so that a change of the clock estimate never reorders them).
//!
//! The code lives with the math (`src/math/resample.rs`): the offline
//! formats use it without the live system.

pub use crate::math::resample::{Pushed, ResampleOptions, Resampler};
