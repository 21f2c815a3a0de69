//! `angles`: joint angles as `mimu angles` computes them.

use mimu_calib::formats::angles::{AngleSet, AngleTable, Names, OPENSIM_RANGES_DEG};
use mimu_calib::heading::{CalibratedAt, HeadingOptions};
use mimu_calib::joints::{PronationZero, ShoulderSequence};
use mimu_calib::pipeline::Heading;
use numpy::IntoPyArray;
use numpy::ndarray::Array1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::calibration::Calibration;
use crate::errors::*;
use crate::recording::Recording;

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
pub(crate) fn angles<'py>(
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
