//! Files in and out: what other tools read and write. Each writer streams
//! into any [`core::fmt::Write`] (a `String`, or a file through a small
//! adapter), and each states its layout.
//!
//! | module | what | direction |
//! |---|---|---|
//! | [`bvh`] | Biovision hierarchy: a skeleton and its animation (Blender, MotionBuilder, SlimeVR) | out |
//! | [`angles`] | joint angles over time, as CSV and as OpenSim `.mot` (degrees) | out |
//! | `mvnx` | Xsens MVN's MVNX export: sensor and segment orientations, MVN's model poses; feature `xml` | in and out |
//! | `error` | [`FileError`], what goes wrong reading or writing, with the `io::Error` kept | in and out |
//! | `open` | any supported recording by its path: the layout detected, the file named in every error; feature `csv` | in |
//! | `recording` | recordings of named sensors' orientations (and optionally accelerations), feature `std`; in the crate's CSV, `t_s,sensor,w,x,y,z`, both layouts, and streamed to disk as they arrive, feature `csv` | in and out |
//! | `sto` | OpenSim orientation tables (`.sto`, OpenSense's input), feature `std` | in and out |
//! | `ximu3` | x-io x-IMU3 logs in their folder-per-device layout, resampled onto one clock; feature `std` | in |
//! | `xsens` | Xsens MT Manager text exports, one file per sensor, and (feature `xml`) OpenSense's `myIMUMappings.xml`; feature `std` | in |
//!
//! Every reader gives a `recording::Recording`: named sensors, frames in
//! time order, seconds. Applying a calibration to one matches sensors by
//! name (`Recording::matched_to`).
//!
//! **Time** is in seconds in every file, as the files' own conventions
//! have it.

pub mod angles;
pub mod bvh;
pub(crate) mod error;
#[cfg(feature = "xml")]
#[cfg_attr(docsrs, doc(cfg(feature = "xml")))]
pub mod mvnx;
#[cfg(feature = "csv")]
#[cfg_attr(docsrs, doc(cfg(feature = "csv")))]
pub mod open;
#[cfg(feature = "std")]
#[cfg_attr(docsrs, doc(cfg(feature = "std")))]
pub mod recording;
#[cfg(feature = "std")]
#[cfg_attr(docsrs, doc(cfg(feature = "std")))]
pub mod sto;
#[cfg(feature = "std")]
#[cfg_attr(docsrs, doc(cfg(feature = "std")))]
pub mod ximu3;
#[cfg(feature = "std")]
#[cfg_attr(docsrs, doc(cfg(feature = "std")))]
pub mod xsens;

pub use error::FileError;
#[cfg(feature = "std")]
#[cfg_attr(docsrs, doc(cfg(feature = "std")))]
pub use error::IoSource;
