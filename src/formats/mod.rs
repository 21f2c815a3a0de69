//! Files in and out: what other tools read and write. Each writer streams
//! into any [`core::fmt::Write`] (a `String`, or a file through a small
//! adapter), and each states its layout.
//!
//! | module | what | direction |
//! |---|---|---|
//! | [`bvh`] | Biovision hierarchy: a skeleton and its animation (Blender, MotionBuilder, SlimeVR) | out |
//! | [`angles`] | joint angles over time, as CSV and as OpenSim `.mot` (degrees) | out |
//! | `open` | any supported recording by its path: the layout detected, the file named in every error; feature `csv` | in |
//! | `recording` | recordings of named sensors' orientations (and optionally accelerations) in the crate's CSV, `t_s,sensor,w,x,y,z`, both layouts; streamed to disk as they arrive; feature `csv` | in and out |
//! | `sto` | OpenSim orientation tables (`.sto`, OpenSense's input), feature `csv` | in and out |
//! | `ximu3` | x-io x-IMU3 logs in their folder-per-device layout, resampled onto one clock; feature `csv` | in |
//! | `xsens` | Xsens MT Manager text exports, one file per sensor, and (feature `xml`) OpenSense's `myIMUMappings.xml`; feature `csv` | in |
//!
//! Every reader gives a `recording::Recording`: named sensors, frames in
//! time order, seconds. Applying a calibration to one matches sensors by
//! name (`Recording::matched_to`).
//!
//! **Time** is in seconds in every file, as the files' own conventions
//! have it.

pub mod angles;
pub mod bvh;
#[cfg(feature = "csv")]
#[cfg_attr(docsrs, doc(cfg(feature = "csv")))]
pub mod open;
#[cfg(feature = "csv")]
#[cfg_attr(docsrs, doc(cfg(feature = "csv")))]
pub mod recording;
#[cfg(feature = "csv")]
#[cfg_attr(docsrs, doc(cfg(feature = "csv")))]
pub mod sto;
#[cfg(feature = "csv")]
#[cfg_attr(docsrs, doc(cfg(feature = "csv")))]
pub mod ximu3;
#[cfg(feature = "csv")]
#[cfg_attr(docsrs, doc(cfg(feature = "csv")))]
pub mod xsens;
