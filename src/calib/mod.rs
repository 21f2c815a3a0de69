//! The calibration: sensors, phases and frames in, a [`Calibration`] out.
//!
//! | file | what |
//! |---|---|
//! | `error` | [`CalibError`], what goes wrong in a calibration, and its kinds: [`SetupError`], [`QualityError`], [`SavedError`] |
//! | `phase` | [`Side`](crate::Side) and [`Phase`](crate::Phase), the session's words |
//! | `options` | [`Role`], [`Method`], [`CalibrationOptions`], [`MetaValue`] |
//! | `calibrator` | the [`Calibrator`]: frames in, checked; `finish` |
//! | `method/` | one file per method: `paper`, `robust`, `static`, `functional` |
//! | `calibration` | the finished [`Calibration`] and its checks |
//! | `formulas` | the paper's formulas (3.1)-(3.13), (4.1)-(4.3), one function each |
//! | `paper` | the paper's whole calibration from single samples, as a pure function |
//! | `report` | the quality report: what was measured, what to redo |
//! | `still` | the N-pose found by itself: [`find_still_window`] |
//! | `saved` | saved calibrations (JSON, feature `serde`) |
//!
//! It uses the math (`math`, `rotation`, `average`, `axis_fit`), the
//! formulas and the report; nothing of the live system or the formats.
//!
//! Frames follow the crate's [conventions](crate#conventions).

pub(crate) mod calibration;
pub(crate) mod calibrator;
pub(crate) mod error;
pub mod formulas;
mod method;
pub(crate) mod options;
pub(crate) mod paper;
pub(crate) mod phase;
pub(crate) mod report;
#[cfg(feature = "serde")]
pub(crate) mod saved;
pub(crate) mod still;

pub use calibration::{CalibratedSensor, Calibration, FORMAT_VERSION};
pub use calibrator::Calibrator;
pub use error::{CalibError, QualityError, Redo, SavedError, SetupError};
pub use method::Method;
pub use options::{
    CalibrationOptions, HeadingSource, Hinge, MetaValue, Metadata, MountingHeading, Role,
    SensorHeadings, SensorId,
};
pub use still::{StillWindow, find_still_window};
