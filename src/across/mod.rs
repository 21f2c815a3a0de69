//! Where the parts meet: the functions that cross them, and so may fail
//! in more than one part's way and return the crate's umbrella
//! [`Error`](crate::Error). They are methods of the parts' types (their
//! paths are the types'), kept here so that every part below stays within
//! its own error.
//!
//! | file | what | crosses |
//! |---|---|---|
//! | `angles` | [`AngleTable::of_frames`](crate::formats::angles::AngleTable::of_frames), `of_frames_in`, `of_recording`, `push_frame` | the pipeline, the formats |
//! | `bvh` | [`BvhWriter::write_animation`](crate::formats::bvh::BvhWriter::write_animation), `write_recording` | the pipeline, the formats |
//! | `calibrate` | [`Recording::calibrate`](crate::formats::recording::Recording::calibrate) and what it takes | the calibration, the formats |
//! | `heading` | [`Recording::heading_corrected`](crate::formats::recording::Recording::heading_corrected) | the heading, the formats |
//! | `recording` | [`Recording::replay_into`](crate::formats::recording::Recording::replay_into) | the calibration, the formats |

mod angles;
mod bvh;
#[cfg(feature = "std")]
pub(crate) mod calibrate;
#[cfg(feature = "std")]
pub(crate) mod heading;
#[cfg(feature = "std")]
mod recording;
