//! `calibrate`: a recording calibrated as `mimu calibrate` does, its
//! options checked by the library's one check.

use std::collections::BTreeMap;

use mimu_calib::Vec3;
use mimu_calib::formats::recording::{CalibrateSpec, NPoseWindow, SpecRequest};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::arrays::*;
use crate::calibration::Calibration;
use crate::errors::*;
use crate::recording::Recording;

/// A window from Python: None, "auto" (the N-pose only), "START:END", or
/// a (start, end) pair.
pub(crate) fn window_of(
    obj: Option<&Bound<'_, PyAny>>,
    what: &str,
) -> PyResult<Option<NPoseWindow>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(None);
    };
    if let Ok(text) = obj.extract::<String>() {
        if text.trim().eq_ignore_ascii_case("auto") && what != "npose" {
            return Err(BadOption::new_err(format!(
                "{what}: only the N-pose is found by itself (\"auto\")"
            )));
        }
        let w: NPoseWindow = text.parse().map_err(|e: mimu_calib::CalibError| {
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
pub(crate) fn pair_of(obj: Option<&Bound<'_, PyAny>>, what: &str) -> PyResult<Option<(f64, f64)>> {
    Ok(match window_of(obj, what)? {
        Some(NPoseWindow::Given(a, b)) => Some((a, b)),
        _ => None,
    })
}

/// The reference sensor's forward axis: "+x", "-z", ... or three numbers.
pub(crate) fn forward_of(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Vec3>> {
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
pub(crate) fn map_of(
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
pub(crate) fn calibrate(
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
