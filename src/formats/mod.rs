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
//! | `recording` | recordings of named sensors' orientations (and optionally their raw accelerometer, gyroscope and magnetometer samples), feature `std`; in the crate's CSV, `t_s,sensor,w,x,y,z`, both layouts, and streamed to disk as they arrive, feature `csv` | in and out |
//! | `sto` | OpenSim orientation tables (`.sto`, OpenSense's input), feature `std` | in and out |
//! | `ximu3` | x-io x-IMU3 logs in their folder-per-device layout, resampled onto one clock; feature `std` | in |
//! | [`FORMATS`] | the table of recording files by extension (what each holds, whether it is read and written), which `open`, `save`, `mimu convert` and the Python package read; feature `csv` | |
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

// The table of recording formats: a new one is its file above and its
// line here.
/// One kind of recording file: its extension, what it holds, and how it
/// is read and written (if it is). [`FORMATS`] lists them; [`open`](open::open),
/// [`save`](open::save), `mimu convert` and the Python package all read that list, so
/// that a new format is its reader's file and its line there.
#[cfg(feature = "csv")]
#[cfg_attr(docsrs, doc(cfg(feature = "csv")))]
#[derive(Debug, Clone, Copy)]
pub struct FileFormat {
    /// The file name's ending, without the dot, lower case.
    pub extension: &'static str,
    /// What it holds, in a phrase.
    pub holds: &'static str,
    /// How [`open`](open::open) reads it.
    read: Option<ReadFn>,
    /// How [`save`](open::save) writes it.
    write: Option<WriteFn>,
}

/// A format's reader: a path in, a recording out.
#[cfg(feature = "csv")]
type ReadFn = fn(&std::path::Path, &open::OpenOptions) -> Result<recording::Recording, FileError>;

/// A format's writer: a recording to a path.
#[cfg(feature = "csv")]
type WriteFn = fn(&recording::Recording, &std::path::Path) -> Result<(), FileError>;

#[cfg(feature = "csv")]
impl FileFormat {
    /// Whether [`open`](open::open) reads it.
    ///
    /// # Example
    ///
    /// ```
    /// use mimu_calib::formats::open::FORMATS;
    ///
    /// let written: Vec<&str> = FORMATS.iter().filter(|f| f.writes()).map(|f| f.extension).collect();
    /// assert_eq!(written, ["csv", "sto"]);
    /// assert!(FORMATS.iter().all(|f| f.reads()));
    /// ```
    #[must_use]
    pub fn reads(&self) -> bool {
        self.read.is_some()
    }

    /// Whether [`save`](open::save) writes it.
    ///
    /// # Example
    ///
    /// See [`FileFormat::reads`].
    #[must_use]
    pub fn writes(&self) -> bool {
        self.write.is_some()
    }
}

/// Every kind of recording file the crate reads or writes by its
/// extension (folders, Xsens's and x-IMU3's, are told by what they hold).
#[cfg(feature = "csv")]
#[cfg_attr(docsrs, doc(cfg(feature = "csv")))]
pub const FORMATS: &[FileFormat] = &[
    FileFormat {
        extension: "csv",
        holds: "the crate's recording (t_s,sensor,w,x,y,z; accelerometer, gyroscope and magnetometer optional, or raw samples alone), its phases beside it",
        read: Some(open::open_csv),
        write: Some(open::save_csv),
    },
    FileFormat {
        extension: "sto",
        holds: "an OpenSim orientation table (OpenSense's input)",
        read: Some(open::open_sto),
        write: Some(open::save_sto),
    },
    #[cfg(feature = "xml")]
    FileFormat {
        extension: "mvnx",
        holds: "an Xsens MVN export: its sensors' orientations",
        read: Some(open::open_mvnx),
        write: None,
    },
];

/// The format of `path`, by its extension (any case).
///
/// # Example
///
/// ```
/// use mimu_calib::formats::open::format_of;
///
/// assert_eq!(format_of("walk.STO".as_ref()).map(|f| f.extension), Some("sto"));
/// assert!(format_of("walk.txt".as_ref()).is_none());
/// ```
#[cfg(feature = "csv")]
#[cfg_attr(docsrs, doc(cfg(feature = "csv")))]
#[must_use]
pub fn format_of(path: &std::path::Path) -> Option<&'static FileFormat> {
    let ext = open::extension(path);
    FORMATS.iter().find(|f| f.extension == ext)
}

#[cfg(feature = "std")]
#[cfg_attr(docsrs, doc(cfg(feature = "std")))]
pub use crate::math::io::IoSource;
