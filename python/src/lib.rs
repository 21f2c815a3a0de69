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

use std::collections::BTreeMap;
use std::path::Path;

use mimu_calib::formats::angles::{AngleSet, AngleTable, Names, OPENSIM_RANGES_DEG};
use mimu_calib::formats::open::{OpenOptions, open};
use mimu_calib::formats::recording::{
    CalibrateSpec, NPoseWindow, Recording as Rec, RecordingFault, SpecRequest,
};
use mimu_calib::heading::{CalibratedAt, HeadingOptions};
use mimu_calib::joints::{PronationZero, ShoulderSequence};
use mimu_calib::pipeline::Heading;
use mimu_calib::{ApplyError, CalibError, Quat, Vec3};
use numpy::ndarray::{Array1, Array2, Array3, ArrayD};
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods,
};
use pyo3::create_exception;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyBytes, PyDict, PyTuple};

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
fn py_err(e: impl Into<mimu_calib::Error>) -> PyErr {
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

/// `obj` as an owned float64 array: anything numpy takes (lists, arrays of
/// any integer or float dtype), refused with `TypeError` for other dtypes
/// (bool, complex, strings, objects).
fn float_array(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<ArrayD<f64>> {
    Ok(float_array_bound(obj, name)?
        .readonly()
        .as_array()
        .to_owned())
}

/// `obj` as a C-contiguous float64 numpy array (no copy when it is one
/// already), refused as [`float_array`] refuses.
fn float_array_bound<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let np = obj.py().import("numpy")?;
    let arr = np.call_method1("asarray", (obj,))?;
    let dtype = arr.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "f" | "i" | "u") {
        return Err(PyTypeError::new_err(format!(
            "{name} must be an array of real numbers, not of dtype {}",
            dtype.str()?
        )));
    }
    Ok(np
        .call_method1("ascontiguousarray", (arr, "float64"))?
        .cast_into::<PyArrayDyn<f64>>()?)
}

/// Whether quaternions are `wxyz` (the crate's) or `xyzw` (scipy's).
fn scalar_first(order: &str) -> PyResult<bool> {
    match order.trim().to_ascii_lowercase().as_str() {
        "wxyz" => Ok(true),
        "xyzw" => Ok(false),
        other => Err(BadOption::new_err(format!(
            "order must be \"wxyz\" (scalar first, the crate's) or \"xyzw\" (scalar last, scipy's), not {other:?}"
        ))),
    }
}

/// Four numbers as a quaternion in `order` (f64 to the crate's f32).
#[allow(clippy::cast_possible_truncation)]
fn quat_of(v: &[f64], wxyz: bool) -> Quat {
    let f = |k: usize| v[k] as f32;
    if wxyz {
        Quat::from_xyzw(f(1), f(2), f(3), f(0))
    } else {
        Quat::from_xyzw(f(0), f(1), f(2), f(3))
    }
}

/// A quaternion's four numbers in `order`.
fn quat_out(q: Quat, wxyz: bool) -> [f64; 4] {
    let (w, x, y, z) = (
        f64::from(q.w),
        f64::from(q.x),
        f64::from(q.y),
        f64::from(q.z),
    );
    if wxyz { [w, x, y, z] } else { [x, y, z, w] }
}

/// A recording: named sensors' orientations over time, and optionally
/// their accelerometers.
///
/// `t` (N,) seconds; `names` the S sensors; `quat` (N, S, 4) float64,
/// `glob_from_sensor` scalar first; `acc` (N, S, 3) specific force in each
/// sensor's frame, or None. Read one with `mimu_calib.read`, or make one
/// with `Recording.from_arrays`.
#[pyclass(module = "mimu_calib", name = "Recording", frozen)]
struct Recording {
    inner: Rec,
    /// The file it was read from.
    source: Option<String>,
    /// The `sensor,segment` map it was read with, as text.
    map: Option<String>,
    /// `t`, `quat` and `acc` as numpy arrays, made on the first access and
    /// read-only: the same array every time.
    arrays: Arrays,
}

/// A recording's arrays, each made once.
struct Arrays {
    t: PyOnceLock<Py<PyArray1<f64>>>,
    quat: PyOnceLock<Py<PyArray3<f64>>>,
    acc: PyOnceLock<Option<Py<PyArray3<f64>>>>,
}

impl Default for Arrays {
    fn default() -> Self {
        Self {
            t: PyOnceLock::new(),
            quat: PyOnceLock::new(),
            acc: PyOnceLock::new(),
        }
    }
}

/// `array`, made read-only (a write raises numpy's `ValueError`).
fn read_only<'py, T>(array: Bound<'py, T>) -> PyResult<Bound<'py, T>> {
    array
        .as_any()
        .getattr("flags")?
        .setattr("writeable", false)?;
    Ok(array)
}

/// What `Recording.from_arrays` refuses, named by the array and index
/// the caller gave (not by the line of a file they never wrote).
fn array_fault(rec: &Rec, fault: RecordingFault) -> PyErr {
    let name = |i: usize| rec.sensors.get(i).map_or("", String::as_str).to_owned();
    match fault {
        RecordingFault::EmptyName { sensor } => BadOption::new_err(format!(
            "names[{sensor}] is empty: every sensor needs a name"
        )),
        RecordingFault::RepeatedName { sensor, first } => BadOption::new_err(format!(
            "names[{sensor}] ({:?}) repeats names[{first}]: sensor names must be distinct",
            name(sensor)
        )),
        RecordingFault::Time {
            frame,
            t_s,
            previous_s: Some(p),
        } if t_s.is_finite() => BadSample::new_err(format!(
            "t[{frame}] = {t_s} is not after t[{}] = {p}: times must increase",
            frame - 1
        )),
        RecordingFault::Time { frame, t_s, .. } => {
            BadSample::new_err(format!("t[{frame}] = {t_s} is not finite"))
        }
        RecordingFault::Sample {
            frame,
            sensor,
            fault,
        } => BadSample::new_err(format!(
            "quat[{frame}, {sensor}] (sensor {:?}): {fault}",
            name(sensor)
        )),
        RecordingFault::Acc { frame, sensor } => BadSample::new_err(format!(
            "acc[{frame}, {sensor}] (sensor {:?}) is not finite",
            name(sensor)
        )),
        RecordingFault::FrameSize { frame, got } => ShapeError::new_err(format!(
            "quat[{frame}] has {got} sensors for {} names",
            rec.sensors.len()
        )),
        RecordingFault::AccFrames { got } => ShapeError::new_err(format!(
            "acc has {got} frames for {} times",
            rec.frames.len()
        )),
        other => Error::new_err(format!("{other:?}")),
    }
}

impl Recording {
    /// A recording of `inner`, its arrays not made yet.
    fn new(inner: Rec, source: Option<String>, map: Option<String>) -> Self {
        Self {
            inner,
            source,
            map,
            arrays: Arrays::default(),
        }
    }

    /// The orientations as a new array.
    fn quat_array<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        let (n, s) = (self.inner.frames.len(), self.inner.sensors.len());
        let mut out = Array3::<f64>::zeros((n, s, 4));
        for (k, (_, frame)) in self.inner.frames.iter().enumerate() {
            for (i, q) in frame.iter().enumerate() {
                for (c, v) in quat_out(*q, true).into_iter().enumerate() {
                    out[[k, i, c]] = v;
                }
            }
        }
        out.into_pyarray(py)
    }

    /// The accelerometers as a new array, if any.
    fn acc_array<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray3<f64>>> {
        if self.inner.acc.is_empty() {
            return None;
        }
        let (n, s) = (self.inner.acc.len(), self.inner.sensors.len());
        let mut out = Array3::<f64>::zeros((n, s, 3));
        for (k, frame) in self.inner.acc.iter().enumerate() {
            for (i, a) in frame.iter().enumerate() {
                for (c, v) in [a.x, a.y, a.z].into_iter().enumerate() {
                    out[[k, i, c]] = f64::from(v);
                }
            }
        }
        Some(out.into_pyarray(py))
    }
}

#[pymethods]
impl Recording {
    /// Frame times, seconds: (N,) float64, read-only (the same array at
    /// every access; `.copy()` it to change it).
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let t = self.arrays.t.get_or_try_init(py, || {
            let a = Array1::from_iter(self.inner.frames.iter().map(|(t, _)| *t)).into_pyarray(py);
            read_only(a).map(Bound::unbind)
        })?;
        Ok(t.bind(py).clone())
    }

    /// The sensors' names, in the arrays' order.
    #[getter]
    fn names(&self) -> Vec<String> {
        self.inner.sensors.clone()
    }

    /// Every sensor's orientation, `glob_from_sensor`: (N, S, 4) float64,
    /// scalar first (w, x, y, z); read-only, the same array at every
    /// access.
    #[getter]
    fn quat<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let q = self
            .arrays
            .quat
            .get_or_try_init(py, || read_only(self.quat_array(py)).map(Bound::unbind))?;
        Ok(q.bind(py).clone())
    }

    /// Every sensor's accelerometer (specific force in its own frame, as
    /// recorded): (N, S, 3) float64, or None when the recording has none;
    /// read-only, the same array at every access.
    #[getter]
    fn acc<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray3<f64>>>> {
        let a = self.arrays.acc.get_or_try_init(py, || {
            self.acc_array(py)
                .map(|a| read_only(a).map(Bound::unbind))
                .transpose()
        })?;
        Ok(a.as_ref().map(|a| a.bind(py).clone()))
    }

    /// The file the recording was read from, if it was.
    #[getter]
    fn source(&self) -> Option<String> {
        self.source.clone()
    }

    /// What the reading did that a person should know (frames dropped,
    /// resampled, named by device ids), a line each.
    #[getter]
    fn notes(&self) -> Vec<String> {
        self.inner.notes.clone()
    }

    /// The recorded phases: (phase, start_s, end_s) tuples, phase one of
    /// "npose", "raise", "tpose" or None for a plain recording mark.
    #[getter]
    fn phases(&self) -> Vec<(Option<String>, f64, f64)> {
        self.inner
            .phases
            .iter()
            .map(|m| (m.phase.map(|p| p.to_string()), m.start_s, m.end_s))
            .collect()
    }

    /// A recording from arrays: `t` (N,) seconds, increasing; `names` S
    /// distinct sensor names; `quat` (N, S, 4) orientations
    /// (`glob_from_sensor`) in `order` ("wxyz", scalar first, or "xyzw",
    /// scipy's); `acc` (N, S, 3) accelerometers or None.
    ///
    /// Every value is checked as the crate's readers check a file: finite,
    /// unit quaternions (normalised when within the crate's tolerance),
    /// times finite and increasing, names distinct; else an Error naming
    /// the frame and sensor.
    #[staticmethod]
    #[pyo3(signature = (t, names, quat, acc=None, order="wxyz"))]
    fn from_arrays(
        t: &Bound<'_, PyAny>,
        names: Vec<String>,
        quat: &Bound<'_, PyAny>,
        acc: Option<&Bound<'_, PyAny>>,
        order: &str,
    ) -> PyResult<Self> {
        let wxyz = scalar_first(order)?;
        let t = float_array(t, "t")?;
        let quat = float_array(quat, "quat")?;
        let (n, s) = (t.len(), names.len());
        if t.ndim() != 1 {
            return Err(ShapeError::new_err(format!(
                "t must be (N,) seconds, not of shape {:?}",
                t.shape()
            )));
        }
        if quat.shape() != [n, s, 4] {
            return Err(ShapeError::new_err(format!(
                "quat must be (N, S, 4) = ({n}, {s}, 4) for {n} times and {s} names, not {:?}",
                quat.shape()
            )));
        }
        let quat = quat
            .as_slice()
            .ok_or_else(|| Error::new_err("quat: not contiguous"))?;
        let frames = (0..n)
            .map(|k| {
                (
                    t[k],
                    (0..s)
                        .map(|i| quat_of(&quat[(k * s + i) * 4..(k * s + i) * 4 + 4], wxyz))
                        .collect(),
                )
            })
            .collect();
        let acc = match acc {
            None => Vec::new(),
            Some(a) if a.is_none() => Vec::new(),
            Some(a) => {
                let a = float_array(a, "acc")?;
                if a.shape() != [n, s, 3] {
                    return Err(ShapeError::new_err(format!(
                        "acc must be (N, S, 3) = ({n}, {s}, 3), not {:?}",
                        a.shape()
                    )));
                }
                let a = a
                    .as_slice()
                    .ok_or_else(|| Error::new_err("acc: not contiguous"))?;
                #[allow(clippy::cast_possible_truncation)]
                (0..n)
                    .map(|k| {
                        (0..s)
                            .map(|i| {
                                let v = &a[(k * s + i) * 3..(k * s + i) * 3 + 3];
                                Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32)
                            })
                            .collect()
                    })
                    .collect()
            }
        };
        let mut inner = Rec {
            sensors: names,
            frames,
            acc,
            ..Rec::default()
        };
        // the crate's rule for recorded samples (its readers' own): finite,
        // unit within its tolerance, normalised, the sign kept
        for (k, (_, frame)) in inner.frames.iter_mut().enumerate() {
            for (i, q) in frame.iter_mut().enumerate() {
                *q = mimu_calib::rotation::check_recorded_quat(*q).map_err(|fault| {
                    BadSample::new_err(format!(
                        "quat[{k}, {i}] (sensor {:?}): {fault}",
                        inner.sensors.get(i).map_or("", String::as_str)
                    ))
                })?;
            }
        }
        if let Some(fault) = inner.first_fault() {
            return Err(array_fault(&inner, fault));
        }
        Ok(Self::new(inner, None, None))
    }

    /// Writes the recording: `.csv` (the crate's layout, with its phases
    /// beside it) or `.sto` (an OpenSim orientation table), as `mimu
    /// convert` does.
    fn write(&self, path: &str) -> PyResult<()> {
        mimu_calib::formats::open::save(&self.inner, Path::new(path)).map_err(|e| match e {
            // the library's table of formats says which it writes
            mimu_calib::formats::FileError::InFile { error, .. }
                if matches!(*error, mimu_calib::formats::FileError::UnknownName { .. }) =>
            {
                BadOption::new_err(format!("{path}: {error}"))
            }
            other => py_err(other),
        })
    }

    fn __len__(&self) -> usize {
        self.inner.frames.len()
    }

    fn __repr__(&self) -> String {
        let span = match (self.inner.frames.first(), self.inner.frames.last()) {
            (Some(a), Some(b)) => format!("{:.2} to {:.2} s", a.0, b.0),
            _ => "empty".into(),
        };
        format!(
            "<mimu_calib.Recording: {} frames of {} sensors ({}), {span}{}>",
            self.inner.frames.len(),
            self.inner.sensors.len(),
            self.inner.sensors.join(", "),
            if self.inner.acc.is_empty() {
                ""
            } else {
                ", with accelerometers"
            }
        )
    }
}

/// Reads any recording the crate reads: the crate's CSV, an OpenSim
/// `.sto`, an Xsens MVN `.mvnx`, a folder of Xsens MT Manager exports (its
/// sensors named by OpenSense's `myIMUMappings.xml`: `mappings`, else the
/// one beside them), or an x-IMU3 log folder.
///
/// - `mappings`: for an Xsens folder, the `myIMUMappings.xml` that names
///   its sensors.
/// - `segments`: which sensor is on which segment, a `sensor,segment` CSV
///   file that `calibrate` then uses (as `mimu --map`), unless it is given
///   its own.
/// - `map`: the old spelling of both: an `.xml` file is `mappings`,
///   anything else `segments`.
#[pyfunction]
#[pyo3(signature = (path, map=None, *, mappings=None, segments=None))]
fn read(
    path: &str,
    map: Option<&str>,
    mappings: Option<&str>,
    segments: Option<&str>,
) -> PyResult<Recording> {
    let old_xml = map.filter(|m| m.to_ascii_lowercase().ends_with(".xml"));
    let (mappings, segments) = match (map, old_xml) {
        (None, _) => (mappings, segments),
        (Some(_), Some(_)) if mappings.is_some() => {
            return Err(BadOption::new_err(
                "give the Xsens mappings once: map (the old spelling) or mappings",
            ));
        }
        (Some(_), Some(x)) => (Some(x), segments),
        (Some(_), None) if segments.is_some() => {
            return Err(BadOption::new_err(
                "give the sensor,segment map once: map (the old spelling) or segments",
            ));
        }
        (Some(m), None) => (mappings, Some(m)),
    };
    let p = Path::new(path);
    let options = match mappings {
        Some(x) => OpenOptions::with_mappings(x),
        None => OpenOptions::default(),
    };
    std::fs::metadata(p).map_err(|e| FileError::new_err(format!("{path}: {e}")))?;
    let inner = open(p, &options).map_err(py_err)?;
    let map = match segments {
        Some(m) => {
            Some(std::fs::read_to_string(m).map_err(|e| FileError::new_err(format!("{m}: {e}")))?)
        }
        None => None,
    };
    Ok(Recording::new(inner, Some(p.display().to_string()), map))
}

/// A calibration: every sensor's fixed rotation to its segment, the
/// body's heading at the N-pose, its quality report and metadata.
#[pyclass(module = "mimu_calib", name = "Calibration", frozen)]
struct Calibration {
    inner: mimu_calib::Calibration,
    notes: Vec<String>,
}

impl Calibration {
    /// A number in the calibration's metadata.
    fn number(&self, key: &str) -> Option<f64> {
        match self.inner.metadata().get(key) {
            Some(mimu_calib::MetaValue::Number(v)) => Some(*v),
            _ => None,
        }
    }
}

#[pymethods]
impl Calibration {
    /// The quality report, as `mimu calibrate` prints it.
    #[getter]
    fn report(&self) -> String {
        self.inner.report().to_string()
    }

    /// Whether the report has no warning.
    #[getter]
    fn is_clean(&self) -> bool {
        self.inner.report().is_clean()
    }

    /// The sensors' names, in the calibration's order (the order `apply`
    /// takes).
    #[getter]
    fn names(&self) -> Vec<String> {
        self.inner
            .sensors()
            .iter()
            .map(|s| s.name.clone())
            .collect()
    }

    /// Every sensor's `seg_from_sensor`: (S, 4) float64, scalar first.
    #[getter]
    fn seg_from_sensor<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let s = self.inner.sensors();
        let mut out = Array2::<f64>::zeros((s.len(), 4));
        for (i, c) in s.iter().enumerate() {
            for (k, v) in quat_out(c.seg_from_sensor, true).into_iter().enumerate() {
                out[[i, k]] = v;
            }
        }
        out.into_pyarray(py)
    }

    /// Which segment each sensor is on (`sensor: segment`).
    #[getter]
    fn segments(&self) -> PyResult<BTreeMap<String, String>> {
        mimu_calib::skeleton::segments_of(&self.inner).map_err(py_err)
    }

    /// What the calibration chose without being asked (the N-pose found,
    /// or taken as the first second), a line each.
    #[getter]
    fn notes(&self) -> Vec<String> {
        self.notes.clone()
    }

    /// The calibration as JSON (the crate's saved format, as `mimu
    /// calibrate -o` writes it).
    fn to_json(&self) -> PyResult<String> {
        self.inner.to_json().map_err(py_err)
    }

    /// A calibration from its JSON (`str`, or `bytes` of UTF-8, as a file
    /// opened in binary mode gives), every value checked.
    #[staticmethod]
    fn from_json(text: &Bound<'_, PyAny>) -> PyResult<Self> {
        let owned: String;
        let text: &str = if let Ok(b) = text.cast::<PyBytes>() {
            owned = String::from_utf8(b.as_bytes().to_vec()).map_err(|e| {
                BadCalibrationFile::new_err(format!("the calibration's bytes are not UTF-8: {e}"))
            })?;
            &owned
        } else {
            owned = text
                .extract()
                .map_err(|_| PyTypeError::new_err("from_json takes the JSON as str or bytes"))?;
            &owned
        };
        Ok(Self {
            inner: mimu_calib::Calibration::from_json(text).map_err(py_err)?,
            notes: Vec::new(),
        })
    }

    /// The subject's height, metres, as the calibration was made for
    /// (`calibrate(height=)`, kept in the saved file), or None if it does
    /// not say.
    #[getter]
    fn height_m(&self) -> Option<f64> {
        self.number("height_m")
    }

    /// The N-pose window the calibration used, (start, end) seconds in
    /// its recording (given, found by itself, or the first second: `notes`
    /// says which), or None if it does not say.
    #[getter]
    fn npose(&self) -> Option<(f64, f64)> {
        Some((self.number("npose_start_s")?, self.number("npose_end_s")?))
    }

    /// Writes the calibration's JSON to `path`.
    fn save(&self, path: &str) -> PyResult<()> {
        let json = self.to_json()?;
        std::fs::write(path, json).map_err(|e| FileError::new_err(format!("{path}: {e}")))
    }

    /// Every sensor's segment orientation, `glob_from_seg`, for readings
    /// `quat` of `glob_from_sensor`: (N, S, 4) frames or one (S, 4) frame,
    /// the sensors in `names`' order, in `order` ("wxyz" or scipy's
    /// "xyzw"); the result has the same shape and order, every quaternion
    /// normalised and canonical (w >= 0: of `q` and `-q`, the same
    /// rotation, the one with a non-negative scalar part). Formula (3.13)
    /// through (3.11) and (3.12): the crate's hot loop, run with the GIL
    /// released, split over `threads` threads (default: one per core for
    /// batches of 20 000 frames or more, else one). A quaternion that is
    /// not finite or not unit is an error naming its frame and sensor (the
    /// first such frame, whatever the threads).
    #[pyo3(signature = (quat, order="wxyz", *, threads=None))]
    fn apply<'py>(
        &self,
        py: Python<'py>,
        quat: &Bound<'py, PyAny>,
        order: &str,
        threads: Option<usize>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let wxyz = scalar_first(order)?;
        let arr = float_array_bound(quat, "quat")?;
        let s = self.inner.sensors().len();
        let shape = arr.shape().to_vec();
        let frames = match shape.as_slice() {
            [n, ss, 4] if *ss == s => *n,
            [ss, 4] if *ss == s => 1,
            _ => {
                return Err(ShapeError::new_err(format!(
                    "quat must be (N, {s}, 4) or ({s}, 4) for this calibration's {s} sensors, not {shape:?}"
                )));
            }
        };
        let threads = match threads {
            Some(0) => return Err(BadOption::new_err("threads takes 1 or more, not 0")),
            Some(t) => t,
            None if frames >= 20_000 => {
                std::thread::available_parallelism().map_or(1, std::num::NonZero::get)
            }
            None => 1,
        };
        let input = arr.readonly();
        let src = input
            .as_slice()
            .map_err(|e| Error::new_err(format!("quat: {e}")))?;
        let out = PyArrayDyn::<f64>::zeros(py, shape.as_slice(), false);
        let mut output = out.readwrite();
        let dst = output
            .as_slice_mut()
            .map_err(|e| Error::new_err(format!("result: {e}")))?;
        let cal = &self.inner;
        // the hot loop, with the GIL released: no Python object is touched
        let done: Result<(), mimu_calib::Error> = py.detach(move || {
            let per = frames.div_ceil(threads.min(frames).max(1)).max(1) * 4 * s;
            if threads <= 1 || frames < 2 {
                return apply_frames(cal, src, dst, 0, wxyz);
            }
            // each thread its own frames; the first error by frame wins
            std::thread::scope(|scope| {
                let parts: Vec<_> = src
                    .chunks(per)
                    .zip(dst.chunks_mut(per))
                    .enumerate()
                    .map(|(k, (from, to))| {
                        scope.spawn(move || apply_frames(cal, from, to, k * per / (4 * s), wxyz))
                    })
                    .collect();
                parts
                    .into_iter()
                    .map(|p| p.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
                    .collect::<Vec<_>>()
                    .into_iter()
                    .find(Result::is_err)
                    .unwrap_or(Ok(()))
            })
        });
        done.map_err(py_err)?;
        drop(output);
        Ok(out)
    }

    fn __repr__(&self) -> String {
        format!(
            "<mimu_calib.Calibration: {} sensors ({}), {}>",
            self.inner.sensors().len(),
            self.names().join(", "),
            if self.inner.report().is_clean() {
                "clean"
            } else {
                "with warnings"
            }
        )
    }
}

/// `glob_from_seg` of whole frames `src` (4 numbers per sensor, in
/// `order`) into `dst`, the first frame being frame `first` of the batch
/// (for the errors' names).
fn apply_frames(
    cal: &mimu_calib::Calibration,
    src: &[f64],
    dst: &mut [f64],
    first: usize,
    wxyz: bool,
) -> Result<(), mimu_calib::Error> {
    let s = cal.sensors().len();
    let mut pose = cal.new_pose();
    let mut frame = vec![Quat::IDENTITY; s];
    for (k, (from, to)) in src
        .chunks_exact(4 * s)
        .zip(dst.chunks_exact_mut(4 * s))
        .enumerate()
    {
        for (q, v) in frame.iter_mut().zip(from.chunks_exact(4)) {
            *q = quat_of(v, wxyz);
        }
        cal.apply(&frame, &mut pose)
            .map_err(|e| mimu_calib::Error::from(cal.named(e).in_frame(first + k)))?;
        for (q, v) in pose.glob_from_seg_all().iter().zip(to.chunks_exact_mut(4)) {
            v.copy_from_slice(&quat_out(*q, wxyz));
        }
    }
    Ok(())
}

/// Reads a calibration saved as JSON (`mimu calibrate -o`, `Calibration.save`).
#[pyfunction]
fn load(path: &str) -> PyResult<Calibration> {
    let text =
        std::fs::read_to_string(path).map_err(|e| FileError::new_err(format!("{path}: {e}")))?;
    let inner = mimu_calib::Calibration::from_json(&text)
        .map_err(|e| BadCalibrationFile::new_err(format!("{path}: {e}")))?;
    Ok(Calibration {
        inner,
        notes: Vec::new(),
    })
}

/// A window from Python: None, "auto" (the N-pose only), "START:END", or
/// a (start, end) pair.
fn window_of(obj: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<Option<NPoseWindow>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(None);
    };
    if let Ok(text) = obj.extract::<String>() {
        if text.trim().eq_ignore_ascii_case("auto") && what != "npose" {
            return Err(BadOption::new_err(format!(
                "{what}: only the N-pose is found by itself (\"auto\")"
            )));
        }
        let w: NPoseWindow = text.parse().map_err(|e: mimu_calib::Error| {
            BadOption::new_err(
                e.to_string()
                    .replace("option npose", &format!("option {what}")),
            )
        })?;
        return Ok(Some(w));
    }
    if let Ok(pair) = obj.cast::<PyTuple>()
        && pair.len() == 2
    {
        let (a, b): (f64, f64) = pair.extract()?;
        if !(a.is_finite() && b.is_finite() && b > a) {
            return Err(BadOption::new_err(format!(
                "{what}: (start, end) in seconds, end after start, not ({a}, {b})"
            )));
        }
        return Ok(Some(NPoseWindow::Given(a, b)));
    }
    Err(BadOption::new_err(format!(
        "{what} takes \"START:END\" or (start, end) in seconds{}",
        if what == "npose" { ", or \"auto\"" } else { "" }
    )))
}

/// A window that is not the N-pose: (start, end).
fn pair_of(obj: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<Option<(f64, f64)>> {
    Ok(match window_of(obj, what)? {
        Some(NPoseWindow::Given(a, b)) => Some((a, b)),
        _ => None,
    })
}

/// The reference sensor's forward axis: "+x", "-z", ... or three numbers.
fn forward_of(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Vec3>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(None);
    };
    if let Ok(text) = obj.extract::<String>() {
        let axis: mimu_calib::world::Axis = text.parse().map_err(|_| {
            BadOption::new_err(format!(
                "forward takes +x, -x, +y, -y, +z or -z (or three numbers), not {text:?}"
            ))
        })?;
        return Ok(Some(axis.unit()));
    }
    let v = float_array(obj, "forward")?;
    if v.shape() != [3] {
        return Err(ShapeError::new_err(format!(
            "forward must be an axis name or 3 numbers, not of shape {:?}",
            v.shape()
        )));
    }
    #[allow(clippy::cast_possible_truncation)]
    let v = Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32);
    if !(v.is_finite() && v.length() > 1e-6) {
        return Err(BadOption::new_err(format!(
            "forward must be a finite, non-zero vector, not {v}"
        )));
    }
    Ok(Some(v.normalize()))
}

/// The `sensor,segment` map: a CSV file's path, or a dict.
fn map_of(
    obj: Option<&Bound<'_, PyAny>>,
    rec: &Recording,
) -> PyResult<Option<BTreeMap<String, String>>> {
    let text = match obj.filter(|o| !o.is_none()) {
        None => match &rec.map {
            Some(t) => t.clone(),
            None => return Ok(None),
        },
        Some(o) => {
            if let Ok(d) = o.cast::<PyDict>() {
                let mut t = String::new();
                for (k, v) in d.iter() {
                    let (k, v): (String, String) = (k.extract()?, v.extract()?);
                    t.push_str(&format!("{k},{v}\n"));
                }
                t
            } else {
                let path: String = o.extract().map_err(|_| {
                    PyTypeError::new_err("segments is a sensor,segment CSV file's path, or a dict")
                })?;
                std::fs::read_to_string(&path)
                    .map_err(|e| FileError::new_err(format!("{path}: {e}")))?
            }
        }
    };
    mimu_calib::skeleton::segment_map(&rec.inner.sensors, Some(&text))
        .map(Some)
        .map_err(py_err)
}

/// Calibrates a recording, as `mimu calibrate` does, with the same
/// meanings.
///
/// - `method`: "static" (the N-pose only; heading from the reference
///   sensor's `forward` axis, OpenSim IMU Placer's method), "robust"
///   (N-pose, raise and T-pose windows), "paper" (the paper's, from single
///   samples), or "functional" (the N-pose and the motion after it: the
///   knees' and elbows' hinge axes give the heading).
/// - `forward`: for "static", the reference (pelvis) sensor's axis that
///   points forward: "+x", "-z", ... or three numbers.
/// - `world`: "zup", "yup", or a world's name ("enu", "nwu", "ned",
///   "bno055", "opengl", "steamvr", "blender", ...).
/// - `npose`, `raise_`, `tpose`, `motion`: windows, "START:END" or
///   (start, end) seconds; `npose="auto"` finds it (the default for
///   "functional"); else the recording's phases, else its first second.
/// - `segments`: which sensor is on which segment (a `sensor,segment` CSV
///   file or a dict), else the one `read` was given, else the known names
///   (pelvis_imu, "Right Upper Leg", RightUpperArm, ...); `map` is its old
///   spelling.
/// - `height`: metres, kept with the calibration.
/// - `still`: the sensors held to the stillness limit (default all);
///   `still_limit`: that limit, degrees RMS (default 2).
///
/// Returns a `Calibration`; raises `NotStill`, `CalibrationError`,
/// `BadOption`, `BadSample`, ... with the crate's message.
#[pyfunction]
#[pyo3(signature = (rec, method="static", *, forward=None, world="zup", npose=None, raise_=None, tpose=None, motion=None, segments=None, map=None, height=1.75, still=None, still_limit=None))]
#[allow(clippy::too_many_arguments)]
fn calibrate(
    rec: &Recording,
    method: &str,
    forward: Option<&Bound<'_, PyAny>>,
    world: &str,
    npose: Option<&Bound<'_, PyAny>>,
    raise_: Option<&Bound<'_, PyAny>>,
    tpose: Option<&Bound<'_, PyAny>>,
    motion: Option<&Bound<'_, PyAny>>,
    segments: Option<&Bound<'_, PyAny>>,
    map: Option<&Bound<'_, PyAny>>,
    height: f32,
    still: Option<Vec<String>>,
    still_limit: Option<f32>,
) -> PyResult<Calibration> {
    // the library's one check of a calibration asked for, as `mimu
    // calibrate` makes it, its options named as this function's
    let request = SpecRequest {
        method: method.to_string(),
        forward: forward_of(forward)?,
        world: world.to_string(),
        npose: window_of(npose, "npose")?,
        raise: pair_of(raise_, "raise_")?,
        tpose: pair_of(tpose, "tpose")?,
        motion: pair_of(motion, "motion")?,
        still_limit_deg: still_limit,
        still: still.unwrap_or_default(),
        height_m: height,
    };
    let mut spec = CalibrateSpec::from_request(&request)
        .map_err(|e| BadOption::new_err(e.text(|o| o.to_string())))?;
    let segments = match (
        segments.filter(|o| !o.is_none()),
        map.filter(|o| !o.is_none()),
    ) {
        (Some(_), Some(_)) => {
            return Err(BadOption::new_err(
                "give the sensor,segment map once: segments, or map (its old spelling)",
            ));
        }
        (s, m) => s.or(m),
    };
    spec.segments = map_of(segments, rec)?;
    spec.source = rec.source.clone();
    let done = rec.inner.calibrate(&spec).map_err(py_err)?;
    Ok(Calibration {
        inner: done.calibration,
        notes: done.notes,
    })
}

/// Joint angles of a recording through a calibration, as `mimu angles`
/// computes them: a dict of (N,) float64 arrays in degrees, one per
/// column, and "t" (seconds).
///
/// - `names`: "isb" (the crate's columns, `r_hip_flexion_deg`, ...) or
///   "opensim" (the coordinates of OpenSim's Rajagopal 2015 model, signed
///   as its, clamped to its ranges).
/// - `shoulder`: "isb" (Y-X-Y), "xzy" or "zxy"; `pronation`: "npose" or
///   "anatomical" (default "isb"/"npose"; OpenSim's own with "opensim").
/// - `heading`: "as-is", or "joints" (every sensor's heading error taken
///   out through the joints; needs the accelerometers). Not given: joints
///   where the calibration says its sensors each have their own heading
///   (6-axis; with a `UserWarning` saying so), else as-is.
///
/// Every joint whose two segments carry sensors is in it; each shoulder
/// has a `*_near_lock` column, 1.0 near its sequence's gimbal lock.
#[pyfunction]
#[pyo3(signature = (cal, rec, names="isb", *, shoulder=None, pronation=None, heading=None))]
fn angles<'py>(
    py: Python<'py>,
    cal: &Calibration,
    rec: &Recording,
    names: &str,
    shoulder: Option<&str>,
    pronation: Option<&str>,
    heading: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    // the library's names and rules, as `mimu angles` reads them
    let bad = |e: mimu_calib::UnknownName| BadOption::new_err(e.to_string());
    let names: Names = names.parse().map_err(bad)?;
    let opensim = names == Names::OpenSim;
    let shoulder = shoulder
        .map(str::parse::<ShoulderSequence>)
        .transpose()
        .map_err(bad)?;
    let pronation = pronation
        .map(str::parse::<PronationZero>)
        .transpose()
        .map_err(bad)?;
    let options = names.angle_options(shoulder, pronation).map_err(|e| {
        BadOption::new_err(format!(
            "names=\"opensim\": {e}: leave out shoulder and pronation, or use names=\"isb\""
        ))
    })?;
    let calibration = &cal.inner;
    let asked = heading
        .map(str::parse::<Heading>)
        .transpose()
        .map_err(bad)?;
    let joints = match asked {
        Some(h) => h == Heading::Joints,
        None if Heading::for_calibration(calibration) == Heading::Joints => {
            PyErr::warn(
                py,
                py.get_type::<pyo3::exceptions::PyUserWarning>().as_any(),
                c"the calibration says its sensors each have their own heading (6-axis): taking them through the joints (heading=\"joints\"); heading=\"as-is\" keeps them",
                1,
            )?;
            true
        }
        None => false,
    };
    let (rig, _) = mimu_calib::skeleton::rig_for(calibration).map_err(py_err)?;
    let recording = if joints {
        let options = HeadingOptions {
            calibrated_at: CalibratedAt::for_source(calibration, rec.source.as_deref()),
            ..HeadingOptions::default()
        };
        rec.inner
            .heading_corrected(calibration, &rig, &options)
            .map_err(py_err)?
            .0
    } else {
        rec.inner.matched_to(calibration).map_err(py_err)?
    };
    let set = AngleSet::new(rig.skeleton(), options);
    let table: Result<_, mimu_calib::Error> = py.detach(|| {
        let mut t = AngleTable::of_frames_in(&set, calibration, &rig, &recording.frames)?;
        let mut clamped = Vec::new();
        if opensim {
            t = t.named(Names::OpenSim);
            clamped = t.clamp_to(OPENSIM_RANGES_DEG);
        }
        Ok((t, clamped))
    });
    let (table, clamped) = table.map_err(py_err)?;
    // said, as `mimu angles` says it: a value the model cannot take
    for c in &clamped {
        let text = std::ffi::CString::new(format!("{c}; names=\"isb\" keeps them"))
            .map_err(|e| Error::new_err(e.to_string()))?;
        PyErr::warn(
            py,
            py.get_type::<pyo3::exceptions::PyUserWarning>().as_any(),
            &text,
            1,
        )?;
    }
    let out = PyDict::new(py);
    out.set_item(
        "t",
        Array1::from_iter(table.rows.iter().map(|(t, _)| *t)).into_pyarray(py),
    )?;
    for (i, c) in table.columns.iter().enumerate() {
        let column = Array1::from_iter(table.rows.iter().map(|(_, v)| f64::from(v[i])));
        out.set_item(c, column.into_pyarray(py))?;
    }
    Ok(out)
}

/// The extension module.
#[pymodule]
fn _mimu_calib(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<Recording>()?;
    m.add_class::<Calibration>()?;
    m.add_function(wrap_pyfunction!(read, m)?)?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(calibrate, m)?)?;
    m.add_function(wrap_pyfunction!(angles, m)?)?;
    m.add("Error", py.get_type::<Error>())?;
    m.add("NotStill", py.get_type::<NotStill>())?;
    m.add("BadSample", py.get_type::<BadSample>())?;
    m.add("BadOption", py.get_type::<BadOption>())?;
    m.add("ShapeError", py.get_type::<ShapeError>())?;
    m.add("FileError", py.get_type::<FileError>())?;
    m.add("BadCalibrationFile", py.get_type::<BadCalibrationFile>())?;
    m.add("CalibrationError", py.get_type::<CalibrationError>())?;
    m.add("BodyError", py.get_type::<BodyError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
