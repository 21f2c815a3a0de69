//! The live application's error: the part that refused.

use core::fmt;

use crate::calib::CalibError;
use crate::formats::FileError;
use crate::live::LiveError;
use crate::pipeline::PipelineError;

/// What [`LiveApp`](super::LiveApp) refuses, by the part that refused.
/// `Display` and [`source`](core::error::Error::source) are that part's
/// own, as for the crate's [`Error`](crate::Error), which `?` turns it
/// into (into that part's variant).
///
/// # Example
///
/// ```
/// use mimu_calib::live::LiveError;
/// use mimu_calib::live::app::{AppError, LiveApp, LiveOptions};
/// use mimu_calib::Vec3;
///
/// let names = vec!["pelvis".to_string()];
/// let mut app = LiveApp::new(Vec3::Y, names, LiveOptions { record: Some("x.csv".into()), ..LiveOptions::default() })?;
/// // a recording asked for, with no way to open one
/// assert_eq!(app.start(0.0), Err(AppError::Live(LiveError::NoRecording)));
/// # Ok::<(), mimu_calib::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum AppError {
    /// The session could not be set up (a sensor named twice): see
    /// [`CalibError`].
    Setup(CalibError),
    /// The recording could not be opened or written: see
    /// [`FileError`](crate::formats::FileError).
    Recording(FileError),
    /// The pipeline could not be made for the calibration, or refused a
    /// frame: see [`PipelineError`](crate::pipeline::PipelineError).
    Pipeline(PipelineError),
    /// The host's socket failed, or a recording was asked of an
    /// application that records nowhere: see
    /// [`LiveError`](crate::live::LiveError).
    Live(LiveError),
}

impl From<CalibError> for AppError {
    fn from(e: CalibError) -> Self {
        Self::Setup(e)
    }
}

impl From<FileError> for AppError {
    fn from(e: FileError) -> Self {
        Self::Recording(e)
    }
}

impl From<PipelineError> for AppError {
    fn from(e: PipelineError) -> Self {
        Self::Pipeline(e)
    }
}

impl From<crate::body::error::SkeletonError> for AppError {
    fn from(e: crate::body::error::SkeletonError) -> Self {
        Self::Pipeline(PipelineError::Skeleton(e))
    }
}

impl From<LiveError> for AppError {
    fn from(e: LiveError) -> Self {
        Self::Live(e)
    }
}

impl fmt::Display for AppError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Setup(e) => e.fmt(f),
            Self::Recording(e) => e.fmt(f),
            Self::Pipeline(e) => e.fmt(f),
            Self::Live(e) => e.fmt(f),
        }
    }
}

impl core::error::Error for AppError {
    fn source(&self) -> Option<&(dyn core::error::Error + 'static)> {
        match self {
            Self::Setup(e) => e.source(),
            Self::Recording(e) => e.source(),
            Self::Pipeline(e) => e.source(),
            Self::Live(e) => e.source(),
        }
    }
}
