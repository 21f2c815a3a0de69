//! The package's exceptions, one per kind of refusal, and the crate's
//! errors as them.

use mimu_calib::{ApplyError, CalibError};
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

create_exception!(
    _mimu_calib,
    Error,
    PyValueError,
    "What mimu_calib refuses, with the crate's message (a ValueError)."
);
create_exception!(
    _mimu_calib,
    NotStill,
    Error,
    "A sensor moved during a pose that should be still (the N-pose, the T-pose)."
);
create_exception!(
    _mimu_calib,
    BadSample,
    Error,
    "A quaternion or a reading that is no rotation: not finite, not unit, zero."
);
create_exception!(
    _mimu_calib,
    BadOption,
    Error,
    "An option out of its range or of no known name: a method, a world, a window."
);
create_exception!(
    _mimu_calib,
    ShapeError,
    Error,
    "An array of the wrong shape: quaternions not (..., 4), frames of another number of sensors."
);
create_exception!(
    _mimu_calib,
    FileError,
    Error,
    "A file that cannot be read or written, or does not follow its format (the line named)."
);
create_exception!(
    _mimu_calib,
    BadCalibrationFile,
    Error,
    "A saved calibration that is malformed or of an unknown format version."
);
create_exception!(
    _mimu_calib,
    CalibrationError,
    Error,
    "A calibration that failed for what the person did or the sensors say: an arm barely raised, \
     an axis straight up, a wrong world's up, a hinge that never bent."
);
create_exception!(
    _mimu_calib,
    BodyError,
    Error,
    "A skeleton, a joint angle or the heading corrector refused its input."
);

/// The crate's error as the Python exception of its kind.
pub(crate) fn py_err(e: impl Into<mimu_calib::Error>) -> PyErr {
    use mimu_calib::Error as E;
    let e = e.into();
    let text = e.to_string();
    match e {
        E::Fault(_) => BadSample::new_err(text),
        E::Calib(c) => match c {
            CalibError::NotStill { .. } => NotStill::new_err(text),
            CalibError::Fault(_)
            | CalibError::BadReading { .. }
            | CalibError::BadMotionReading { .. } => BadSample::new_err(text),
            CalibError::BadOption { .. }
            | CalibError::UnknownName { .. }
            | CalibError::NoForwardAxis
            | CalibError::NoSuchSensor { .. }
            | CalibError::SensorNotInCalibration { .. } => BadOption::new_err(text),
            CalibError::WrongLength { .. } => ShapeError::new_err(text),
            CalibError::UnsupportedFormatVersion { .. }
            | CalibError::BadSavedCalibration { .. }
            | CalibError::BadSavedFile { .. }
            | CalibError::BadSavedValue { .. }
            | CalibError::BadOffset { .. } => BadCalibrationFile::new_err(text),
            _ => CalibrationError::new_err(text),
        },
        E::Apply(a) => match a {
            ApplyError::WrongLength { .. } | ApplyError::NotWholeFrames { .. } => {
                ShapeError::new_err(text)
            }
            ApplyError::BadSample { .. } => BadSample::new_err(text),
            _ => Error::new_err(text),
        },
        E::World(_) => BadOption::new_err(text),
        E::File(f) => match f {
            mimu_calib::formats::FileError::WrongLength { .. } => ShapeError::new_err(text),
            _ => FileError::new_err(text),
        },
        E::Skeleton(_) | E::Heading(_) => BodyError::new_err(text),
        _ => Error::new_err(text),
    }
}
