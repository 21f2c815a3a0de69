//! `Calibration`: the offsets, the report, the hot loop (`apply`), and
//! `load`.

use std::collections::BTreeMap;

use mimu_calib::Quat;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyBytes;

use crate::arrays::*;
use crate::errors::*;

/// A calibration: every sensor's fixed rotation to its segment, the
/// body's heading at the N-pose, its quality report and metadata.
#[pyclass(module = "mimu_calib", name = "Calibration", frozen)]
pub(crate) struct Calibration {
    pub(crate) inner: mimu_calib::Calibration,
    pub(crate) notes: Vec<String>,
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
pub(crate) fn apply_frames(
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
pub(crate) fn load(path: &str) -> PyResult<Calibration> {
    let text =
        std::fs::read_to_string(path).map_err(|e| FileError::new_err(format!("{path}: {e}")))?;
    let inner = mimu_calib::Calibration::from_json(&text)
        .map_err(|e| BadCalibrationFile::new_err(format!("{path}: {e}")))?;
    Ok(Calibration {
        inner,
        notes: Vec::new(),
    })
}
