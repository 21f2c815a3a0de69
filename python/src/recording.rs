//! `Recording`: named sensors' orientations over time, and `read`.

use std::path::Path;

use mimu_calib::Vec3;
use mimu_calib::formats::open::{OpenOptions, open};
use mimu_calib::formats::recording::OrientationSource;
use mimu_calib::formats::recording::{Recording as Rec, RecordingFault};
use numpy::ndarray::{Array1, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray3};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;

use crate::arrays::*;
use crate::errors::*;

/// A recording: named sensors' orientations over time, and optionally
/// their accelerometers.
///
/// `t` (N,) seconds; `names` the S sensors; `quat` (N, S, 4) float64,
/// `glob_from_sensor` scalar first; `acc` (N, S, 3) specific force in each
/// sensor's frame, or None. Read one with `mimu_calib.read`, or make one
/// with `Recording.from_arrays`.
#[pyclass(module = "mimu_calib", name = "Recording", frozen)]
pub(crate) struct Recording {
    pub(crate) inner: Rec,
    /// The file it was read from.
    pub(crate) source: Option<String>,
    /// The `sensor,segment` map it was read with, as text.
    pub(crate) map: Option<String>,
    /// `t`, `quat` and `acc` as numpy arrays, made on the first access and
    /// read-only: the same array every time.
    pub(crate) arrays: Arrays,
}

/// A recording's arrays, each made once.
pub(crate) struct Arrays {
    t: PyOnceLock<Py<PyArray1<f64>>>,
    quat: PyOnceLock<Py<PyArray3<f64>>>,
    acc: PyOnceLock<Option<Py<PyArray3<f64>>>>,
    gyr: PyOnceLock<Option<Py<PyArray3<f64>>>>,
    mag: PyOnceLock<Option<Py<PyArray3<f64>>>>,
}

impl Default for Arrays {
    fn default() -> Self {
        Self {
            t: PyOnceLock::new(),
            quat: PyOnceLock::new(),
            acc: PyOnceLock::new(),
            gyr: PyOnceLock::new(),
            mag: PyOnceLock::new(),
        }
    }
}

/// `array`, made read-only (a write raises numpy's `ValueError`).
pub(crate) fn read_only<'py, T>(array: Bound<'py, T>) -> PyResult<Bound<'py, T>> {
    array
        .as_any()
        .getattr("flags")?
        .setattr("writeable", false)?;
    Ok(array)
}

/// What `Recording.from_arrays` refuses, named by the array and index
/// the caller gave (not by the line of a file they never wrote).
pub(crate) fn array_fault(rec: &Rec, fault: RecordingFault) -> PyErr {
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
        self.readings_array(py, &self.inner.acc)
    }

    /// A group of raw readings (one per frame, or none) as (N, S, 3).
    fn readings_array<'py>(
        &self,
        py: Python<'py>,
        group: &[Vec<Vec3>],
    ) -> Option<Bound<'py, PyArray3<f64>>> {
        if group.is_empty() {
            return None;
        }
        let (n, s) = (group.len(), self.inner.sensors.len());
        let mut out = Array3::<f64>::zeros((n, s, 3));
        for (k, frame) in group.iter().enumerate() {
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

    /// Every sensor's gyroscope (angular rate in its own frame, rad/s):
    /// (N, S, 3) float64, or None when the recording has none; read-only.
    #[getter]
    fn gyr<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray3<f64>>>> {
        let a = self.arrays.gyr.get_or_try_init(py, || {
            self.readings_array(py, &self.inner.gyr)
                .map(|a| read_only(a).map(Bound::unbind))
                .transpose()
        })?;
        Ok(a.as_ref().map(|a| a.bind(py).clone()))
    }

    /// Every sensor's magnetometer (its own frame, the file's unit):
    /// (N, S, 3) float64, or None when the recording has none; read-only.
    #[getter]
    fn mag<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray3<f64>>>> {
        let a = self.arrays.mag.get_or_try_init(py, || {
            self.readings_array(py, &self.inner.mag)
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
    /// "npose", "raise", "tpose", "motion" or None for a plain recording
    /// mark.
    #[getter]
    fn phases(&self) -> Vec<(Option<String>, f64, f64)> {
        self.inner
            .phases
            .iter()
            .map(|m| (m.phase.map(|p| p.key().to_string()), m.start_s, m.end_s))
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
/// - `orientation`: where the orientations come from: "recorded" (the
///   file's own), "vqf6d" or "vqf9d" (VQF on its raw gyroscope,
///   accelerometer and magnetometer samples); default recorded where
///   there are some, else vqf9d with a magnetometer, else vqf6d (said in
///   `notes`).
#[pyfunction]
#[pyo3(signature = (path, map=None, *, mappings=None, segments=None, orientation=None))]
pub(crate) fn read(
    path: &str,
    map: Option<&str>,
    mappings: Option<&str>,
    segments: Option<&str>,
    orientation: Option<&str>,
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
    let mut options = match mappings {
        Some(x) => OpenOptions::with_mappings(x),
        None => OpenOptions::default(),
    };
    options.orientation = orientation
        .map(str::parse::<OrientationSource>)
        .transpose()
        .map_err(|e| BadOption::new_err(e.to_string()))?;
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
