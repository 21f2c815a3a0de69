//! numpy arrays in and out: any real dtype taken as float64, quaternions
//! in either order.

use mimu_calib::Quat;
use numpy::ndarray::ArrayD;
use numpy::{PyArrayDyn, PyArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;

use crate::errors::*;

/// `obj` as an owned float64 array: anything numpy takes (lists, arrays of
/// any integer or float dtype), refused with `TypeError` for other dtypes
/// (bool, complex, strings, objects).
pub(crate) fn float_array(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<ArrayD<f64>> {
    Ok(float_array_bound(obj, name)?
        .readonly()
        .as_array()
        .to_owned())
}

/// `obj` as a C-contiguous float64 numpy array (no copy when it is one
/// already), refused as [`float_array`] refuses.
pub(crate) fn float_array_bound<'py>(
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
pub(crate) fn scalar_first(order: &str) -> PyResult<bool> {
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
pub(crate) fn quat_of(v: &[f64], wxyz: bool) -> Quat {
    let f = |k: usize| v[k] as f32;
    if wxyz {
        Quat::from_xyzw(f(1), f(2), f(3), f(0))
    } else {
        Quat::from_xyzw(f(0), f(1), f(2), f(3))
    }
}

/// A quaternion's four numbers in `order`.
pub(crate) fn quat_out(q: Quat, wxyz: bool) -> [f64; 4] {
    let (w, x, y, z) = (
        f64::from(q.w),
        f64::from(q.x),
        f64::from(q.y),
        f64::from(q.z),
    );
    if wxyz { [w, x, y, z] } else { [x, y, z, w] }
}
