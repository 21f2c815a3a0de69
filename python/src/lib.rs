//! `mimu_calib._mimu_calib`: the crate's recordings, calibrations, hot loop
//! and joint angles for Python, with numpy arrays in and out. It wraps the
//! library and never re-implements it: every number comes from the same
//! functions `mimu` calls. The package `mimu_calib` (`mimu_calib/__init__.py`)
//! re-exports it.
//!
//! Conventions, as the crate's: quaternions Hamilton, `glob_from_sensor`
//! (a sensor's orientation in its world), scalar first (`wxyz`) unless
//! `order="xyzw"` (scipy's `Rotation.from_quat` default); time in seconds;
//! angles in degrees.
//!
//! | file | what |
//! |---|---|
//! | `errors` | the exceptions, one per kind of refusal, and the crate's errors as them |
//! | `arrays` | numpy arrays in and out, quaternions in either order |
//! | `recording` | `Recording` and `read` |
//! | `calibration` | `Calibration` (its `apply` split over the cores) and `load` |
//! | `calibrate` | `calibrate`, through the library's one check of what is asked |
//! | `angles` | `angles`, through the library's frame pipeline |

mod angles;
mod arrays;
mod calibrate;
mod calibration;
mod errors;
mod recording;

use pyo3::prelude::*;

use calibration::Calibration;
use errors::*;
use recording::Recording;

/// The extension module.
#[pymodule]
fn _mimu_calib(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<Recording>()?;
    m.add_class::<Calibration>()?;
    m.add_function(wrap_pyfunction!(recording::read, m)?)?;
    m.add_function(wrap_pyfunction!(calibration::load, m)?)?;
    m.add_function(wrap_pyfunction!(calibrate::calibrate, m)?)?;
    m.add_function(wrap_pyfunction!(angles::angles, m)?)?;
    m.add("Error", py.get_type::<Error>())?;
    m.add("NotStill", py.get_type::<NotStill>())?;
    m.add("BadSample", py.get_type::<BadSample>())?;
    m.add("BadOption", py.get_type::<BadOption>())?;
    m.add("ShapeError", py.get_type::<ShapeError>())?;
    m.add("FileError", py.get_type::<FileError>())?;
    m.add("BadCalibrationFile", py.get_type::<BadCalibrationFile>())?;
    m.add("CalibrationError", py.get_type::<CalibrationError>())?;
    m.add("SetupError", py.get_type::<SetupError>())?;
    m.add("QualityError", py.get_type::<QualityError>())?;
    m.add("BodyError", py.get_type::<BodyError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
