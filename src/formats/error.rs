//! The readers' and writers' error. It uses nothing else of the crate, so
//! that every format can return it.

use alloc::boxed::Box;
use alloc::string::String;
use alloc::vec::Vec;
use core::fmt;

#[cfg(feature = "std")]
use crate::math::io::IoSource;

/// What can go wrong reading or writing a recording, a table of angles or
/// a BVH file: the readers of [`formats`](crate::formats) and
/// [`open`](crate::formats::open::open) return it.
///
/// A failed read or write keeps the [`std::io::Error`]: its
/// [`kind`](std::io::ErrorKind) as a field, the error itself as the
/// [`source`](core::error::Error::source). `?` turns it into the crate's
/// [`Error`](crate::Error) ([`Error::File`](crate::Error::File)), with the
/// same text.
///
/// # Example
///
/// ```
/// use mimu_calib::formats::FileError;
///
/// let e = FileError::from(std::fs::File::open("no/such/file.csv").unwrap_err());
/// let FileError::Io { kind, .. } = &e else { unreachable!("{e:?}") };
/// assert_eq!(*kind, std::io::ErrorKind::NotFound);
/// assert!(e.to_string().starts_with("input/output failed: "));
/// assert!(core::error::Error::source(&e).is_some()); // the io::Error
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum FileError {
    /// Reading or writing a file (or a socket) failed.
    #[cfg(feature = "std")]
    #[cfg_attr(docsrs, doc(cfg(feature = "std")))]
    Io {
        /// The kind of the underlying error.
        #[cfg_attr(feature = "serde", serde(with = "crate::math::io::io_kind"))]
        kind: std::io::ErrorKind,
        /// The underlying error, as text, after what was being read or
        /// written where the reader knows it (`path: ...`).
        reason: String,
        /// The underlying error itself, where there is one (not
        /// serialized: empty after a round trip through serde).
        #[cfg_attr(feature = "serde", serde(skip))]
        source: IoSource,
    },
    /// Writing into a [`core::fmt::Write`] failed.
    Write {
        /// The writer's error, as text.
        reason: String,
    },
    /// A malformed line of a recording (CSV, or an OpenSim table) or a
    /// table of angles.
    BadCsvLine {
        /// The line, 1-based (the header is line 1).
        line: usize,
        /// What is wrong with it.
        reason: String,
    },
    /// A recording whose times span far more frames than its samples can
    /// fill (a time off by years, or a wrong rate): refused rather than
    /// walked, so that reading takes time bounded by the input's size.
    SpanTooLong {
        /// The span of the sensors' common times, seconds.
        span_s: f64,
        /// The rate asked for, Hz.
        rate_hz: f64,
        /// The frames the span would make.
        frames: f64,
        /// The samples read.
        samples: usize,
    },
    /// Two sensors of a recording have the same name.
    DuplicateSensor {
        /// The name.
        name: String,
    },
    /// A recording's sensors are not the ones expected (by a calibrator or
    /// a calibration): both lists, so that the missing and the extra names
    /// show.
    SensorsMismatch {
        /// The names expected, in their order.
        expected: Vec<String>,
        /// The names the recording has, in its order.
        got: Vec<String>,
    },
    /// A frame or row with the wrong number of values.
    WrongLength {
        /// The number of elements expected.
        expected: usize,
        /// The number of elements received.
        got: usize,
    },
    /// A name (of a kind of recording) that is not one of those known.
    UnknownName {
        /// The name given.
        name: String,
        /// What is known instead, as a phrase.
        known: String,
    },
    /// An error about one file, naming it (from
    /// [`formats::open`](crate::formats::open::open)): the reader's own
    /// error is its [`source`](core::error::Error::source).
    InFile {
        /// The file's path.
        path: String,
        /// What is wrong with it.
        error: Box<FileError>,
    },
    /// A recording without one complete frame.
    NoFrames,
    /// A folder of Xsens exports none of which says its update rate.
    NoRate,
    /// A folder that is no recording this crate reads.
    UnknownLayout,
    /// The orientations asked for
    /// ([`OrientationSource`](crate::formats::recording::OrientationSource))
    /// cannot be had from this recording: recorded ones where it has
    /// only raw samples, VQF's without a gyroscope and accelerometer (or,
    /// for 9D, a magnetometer), VQF's in a build without the feature
    /// `fusion`.
    OrientationUnavailable {
        /// The source asked for, by its name (`recorded`, `vqf6d`,
        /// `vqf9d`).
        asked: String,
        /// Why not, and what would do.
        reason: String,
    },
    /// What the orientation filter refused in a recording's raw samples
    /// (serialized, not deserialized: its names are the crate's own).
    #[cfg(feature = "fusion")]
    #[cfg_attr(feature = "serde", serde(skip_deserializing))]
    #[cfg_attr(docsrs, doc(cfg(feature = "fusion")))]
    Fusion(crate::fusion::FusionError),
}

#[cfg(feature = "fusion")]
impl From<crate::fusion::FusionError> for FileError {
    fn from(e: crate::fusion::FusionError) -> Self {
        Self::Fusion(e)
    }
}

#[cfg(feature = "std")]
impl FileError {
    /// A failed read or write, with `reason` as its text (which names what
    /// was read where the caller knows it), keeping `e`.
    pub(crate) fn io(reason: String, e: std::io::Error) -> Self {
        Self::Io {
            kind: e.kind(),
            reason,
            source: IoSource::of(e),
        }
    }
}

#[cfg(feature = "std")]
impl From<std::io::Error> for FileError {
    /// A failed read or write, its text the error's own.
    fn from(e: std::io::Error) -> Self {
        Self::io(alloc::string::ToString::to_string(&e), e)
    }
}

/// A malformed line: [`FileError::BadCsvLine`].
#[cfg(feature = "std")]
pub(crate) fn bad_line(line: usize, reason: impl alloc::string::ToString) -> FileError {
    FileError::BadCsvLine {
        line,
        reason: reason.to_string(),
    }
}

impl From<fmt::Error> for FileError {
    fn from(e: fmt::Error) -> Self {
        Self::Write {
            reason: alloc::string::ToString::to_string(&e),
        }
    }
}

impl fmt::Display for FileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            #[cfg(feature = "std")]
            Self::Io { reason, .. } => write!(f, "input/output failed: {reason}"),
            Self::Write { reason } => write!(f, "input/output failed: {reason}"),
            Self::BadCsvLine { line, reason } => write!(f, "line {line}: {reason}"),
            Self::SpanTooLong {
                span_s,
                rate_hz,
                frames,
                samples,
            } => write!(
                f,
                "the recording spans {span_s:.6e} s: {frames:.3e} frames at {rate_hz} Hz from \
                 {samples} samples is absurd (a time is wrong, or the rate)"
            ),
            Self::DuplicateSensor { name } => write!(f, "sensor name {name:?} is used twice"),
            Self::SensorsMismatch { expected, got } => sensors_mismatch(f, expected, got),
            Self::WrongLength { expected, got } => {
                write!(f, "expected {expected} elements, got {got}")
            }
            Self::UnknownName { name, known } => {
                write!(f, "{name:?} is not known: the {known}")
            }
            Self::InFile { path, error } => write!(f, "{path}: {error}"),
            Self::NoFrames => f.write_str("no complete frames"),
            Self::NoRate => f.write_str("no file says its update rate"),
            Self::UnknownLayout => f.write_str(
                "neither myIMUMappings.xml (Xsens) nor device folders with Quaternion.csv or Inertial.csv (x-IMU3)",
            ),
            Self::OrientationUnavailable { asked, reason } => {
                write!(f, "no {asked} orientations: {reason}")
            }
            #[cfg(feature = "fusion")]
            Self::Fusion(e) => write!(f, "fusing the raw samples: {e}"),
        }
    }
}

/// The text of [`FileError::SensorsMismatch`]: the missing and the extra
/// names first, then both lists.
fn sensors_mismatch(
    f: &mut fmt::Formatter<'_>,
    expected: &[String],
    got: &[String],
) -> fmt::Result {
    let missing: Vec<&str> = expected
        .iter()
        .filter(|e| !got.contains(e))
        .map(String::as_str)
        .collect();
    let extra: Vec<&str> = got
        .iter()
        .filter(|g| !expected.contains(g))
        .map(String::as_str)
        .collect();
    write!(
        f,
        "the recording's sensors are not the ones expected: missing [{}], extra [{}] \
         (expected {}; the recording has {})",
        missing.join(", "),
        extra.join(", "),
        expected.join(", "),
        got.join(", ")
    )
}

impl core::error::Error for FileError {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            #[cfg(feature = "std")]
            Self::Io { source, .. } => source.as_source(),
            Self::InFile { error, .. } => Some(error.as_ref()),
            #[cfg(feature = "fusion")]
            Self::Fusion(e) => Some(e),
            _ => None,
        }
    }
}
