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
    "A calibration that failed: how it was set up (SetupError), what the person did \
     (QualityError), or a formula's refusal (an axis straight up)."
);
create_exception!(
    _mimu_calib,
    SetupError,
    CalibrationError,
    "A calibration set up wrong: the sensors and their roles, the method, the world's up, \
     offsets given by hand. Nothing the person being calibrated does fixes it."
);
create_exception!(
    _mimu_calib,
    QualityError,
    CalibrationError,
    "What the person did does not calibrate: an arm barely raised, a knee that never bent. \
     `redo` is the tuple of poses to record again ('N-pose', 'raise', 'T-pose'), `motion` \
     whether the motion is to be recorded again."
);
create_exception!(
    _mimu_calib,
    NotStill,
    QualityError,
    "A sensor moved during a pose that should be still (the N-pose, the T-pose)."
);
create_exception!(
    _mimu_calib,
    BodyError,
    Error,
    "A skeleton, a joint angle or the heading corrector refused its input."
);

/// A quality error as `QualityError` (or `NotStill`), with what to redo
/// as its `redo` and `motion` attributes.
fn quality(q: &mimu_calib::QualityError, text: String) -> PyErr {
    let err = match q {
        mimu_calib::QualityError::NotStill { .. } => NotStill::new_err(text),
        _ => QualityError::new_err(text),
    };
    let redo = q.redo();
    Python::attach(|py| {
        let value = err.value(py);
        let phases: Vec<String> = redo.phases.iter().map(ToString::to_string).collect();
        // Setting an attribute on a fresh exception instance does not fail.
        let _ = value.setattr("redo", pyo3::types::PyTuple::new(py, phases).ok());
        let _ = value.setattr("motion", redo.motion);
    });
    err
}

/// The crate's error as the Python exception of its kind.
pub(crate) fn py_err(e: impl Into<mimu_calib::Error>) -> PyErr {
    use mimu_calib::Error as E;
    let e = e.into();
    let text = e.to_string();
    match e {
        E::Fault(_) => BadSample::new_err(text),
        E::Calib(c) => match c {
            CalibError::Quality(q) => quality(&q, text),
            CalibError::Fault(_)
            | CalibError::BadReading { .. }
            | CalibError::BadMotionReading { .. } => BadSample::new_err(text),
            CalibError::Setup(mimu_calib::SetupError::BadOption { .. })
            | CalibError::Setup(mimu_calib::SetupError::UnknownName { .. })
            | CalibError::Setup(mimu_calib::SetupError::NoForwardAxis)
            | CalibError::NoSuchSensor { .. }
            | CalibError::Setup(mimu_calib::SetupError::SensorNotInCalibration { .. }) => {
                BadOption::new_err(text)
            }
            CalibError::WrongLength { .. } => ShapeError::new_err(text),
            CalibError::Saved(_) => BadCalibrationFile::new_err(text),
            CalibError::Setup(_) => SetupError::new_err(text),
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
