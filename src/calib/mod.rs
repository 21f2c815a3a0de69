//! The calibration: sensors, phases and frames in, a [`Calibration`] out.
//!
//! | file | what |
//! |---|---|
//! | `options` | [`Role`], [`Method`], [`CalibrationOptions`], [`MetaValue`] |
//! | `calibrator` | the [`Calibrator`]: frames in, checked; `finish` |
//! | `method/` | one file per method: `paper`, `robust`, `static` |
//! | `calibration` | the finished [`Calibration`] and its checks |
//!
//! It uses the math (`math`, `rotation`, `average`, `axis_fit`), the
//! formulas and the report; nothing of the live system or the formats.
//!
//! Frames follow the crate's [conventions](crate#conventions).

pub(crate) mod calibration;
pub(crate) mod calibrator;
mod method;
pub(crate) mod options;

pub use calibration::{CalibratedSensor, Calibration, FORMAT_VERSION};
pub use calibrator::Calibrator;
pub use options::{CalibrationOptions, MetaValue, Metadata, Method, Role, SensorId};
