//! Conversions between Python and Rust: errors, arrays, quaternions, and the
//! guard that keeps a Rust panic from reaching Python.

use std::panic::{AssertUnwindSafe, catch_unwind};

use numpy::{PyArray1, PyArray2, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{
    PyFileNotFoundError, PyKeyError, PyOSError, PyPermissionError, PyRuntimeError, PyValueError,
};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyList, PyTuple};
use taskstack::Error;
use taskstack::spatial::{Pose, Quat, Vec3};

/// The Python exception for a Rust error, carrying its message:
/// `KeyError` for an unknown name, `FileNotFoundError` / `PermissionError` /
/// `OSError` for a file, `ValueError` for everything else (bad values and
/// shapes, unreadable URDF or JSON).
pub fn to_py(e: Error) -> PyErr {
    let message = e.to_string();
    match e {
        Error::UnknownFrame { .. } => PyKeyError::new_err(message),
        Error::Io { source, .. } => match source.kind() {
            std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(message),
            std::io::ErrorKind::PermissionDenied => PyPermissionError::new_err(message),
            _ => PyOSError::new_err(message),
        },
        _ => PyValueError::new_err(message),
    }
}

/// `Result<T, taskstack::Error>` into `PyResult<T>`.
pub trait IntoPy<T> {
    /// The same result with the error as a Python exception.
    fn py(self) -> PyResult<T>;
}

impl<T> IntoPy<T> for taskstack::Result<T> {
    fn py(self) -> PyResult<T> {
        self.map_err(to_py)
    }
}

/// A `ValueError` with `message`.
pub fn value_error(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}

/// Runs `f`, turning a panic into a `RuntimeError` (a bug in taskstack, not
/// in the caller's input) so that no panic unwinds into Python.
pub fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(result) => result,
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(PyRuntimeError::new_err(format!(
                "internal error in taskstack (please report it): {what}"
            )))
        }
    }
}

/// A float64 NumPy vector.
pub type Array<'py> = Bound<'py, PyArray1<f64>>;

/// `(position, quaternion_xyzw)` arrays.
pub type PoseArrays<'py> = (Array<'py>, Array<'py>);

static NUMPY_ASARRAY: PyOnceLock<Py<PyAny>> = PyOnceLock::new();

/// `obj` as a float64 NumPy array (a NumPy array of float64 as is; lists,
/// tuples and other dtypes through `numpy.asarray`).
fn as_f64_array<'py>(obj: &Bound<'py, PyAny>, what: &str) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    if let Ok(a) = obj.cast::<PyArrayDyn<f64>>() {
        return Ok(a.clone());
    }
    let py = obj.py();
    let asarray = NUMPY_ASARRAY.get_or_try_init(py, || -> PyResult<Py<PyAny>> {
        Ok(py.import("numpy")?.getattr("asarray")?.unbind())
    })?;
    let converted = asarray
        .bind(py)
        .call1((obj, "float64"))
        .map_err(|e| value_error(format!("{what}: not an array of numbers ({e})")))?;
    converted
        .cast_into::<PyArrayDyn<f64>>()
        .map_err(|_| value_error(format!("{what}: not an array of numbers")))
}

/// The entries of an array in C order, and its shape.
fn flat(a: &Bound<'_, PyArrayDyn<f64>>) -> (Vec<f64>, Vec<usize>) {
    let shape = a.shape().to_vec();
    let ro = a.readonly();
    let values = match ro.as_slice() {
        Ok(s) => s.to_vec(),
        Err(_) => ro.as_array().iter().copied().collect(),
    };
    (values, shape)
}

fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        s => format!(
            "({})",
            s.iter().map(|d| d.to_string()).collect::<Vec<_>>().join(", ")
        ),
    }
}

/// A 1-D array of any length.
pub fn vector(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    let a = as_f64_array(obj, what)?;
    let (values, shape) = flat(&a);
    if shape.len() != 1 {
        return Err(value_error(format!(
            "{what}: expected a 1-D array, got shape {}",
            shape_text(&shape)
        )));
    }
    Ok(values)
}

/// A 1-D array of length `n`, every entry finite.
pub fn vector_n(obj: &Bound<'_, PyAny>, what: &str, n: usize) -> PyResult<Vec<f64>> {
    let v = vector(obj, what)?;
    if v.len() != n {
        return Err(value_error(format!(
            "{what}: expected shape ({n},), got ({},)",
            v.len()
        )));
    }
    finite(&v, what)?;
    Ok(v)
}

/// An error unless every value is finite.
pub fn finite(values: &[f64], what: &str) -> PyResult<()> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(value_error(format!(
            "{what}: entry {i} is {}, expected a finite number",
            values[i]
        ))),
    }
}

/// A finite number.
pub fn finite_scalar(v: f64, what: &str) -> PyResult<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(value_error(format!("{what}: expected a finite number, got {v}")))
    }
}

/// A 2-D array `(m, n)` as its rows, row-major, with `m`.
pub fn matrix(obj: &Bound<'_, PyAny>, what: &str, n: usize) -> PyResult<(usize, Vec<f64>)> {
    let a = as_f64_array(obj, what)?;
    let (values, shape) = flat(&a);
    match shape[..] {
        [m, cols] if cols == n => Ok((m, values)),
        // An empty list is no rows.
        [0] => Ok((0, values)),
        _ => Err(value_error(format!(
            "{what}: expected shape (m, {n}), got {}",
            shape_text(&shape)
        ))),
    }
}

/// Row bounds of length `m`: a number or array, `None` entries (or `None`
/// for the whole vector) are the open side `open` (`−∞` or `+∞`).
pub fn bounds(obj: &Bound<'_, PyAny>, what: &str, m: usize, open: f64) -> PyResult<Vec<f64>> {
    if obj.is_none() {
        return Ok(vec![open; m]);
    }
    let values = if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut out = Vec::new();
        for item in obj.try_iter()? {
            let item = item?;
            out.push(if item.is_none() {
                open
            } else {
                item.extract::<f64>()
                    .map_err(|_| value_error(format!("{what}: `{item}` is not a number or None")))?
            });
        }
        out
    } else {
        let a = as_f64_array(obj, what)?;
        let (values, shape) = flat(&a);
        match shape.len() {
            0 => vec![values[0]; m],
            1 => values,
            _ => {
                return Err(value_error(format!(
                    "{what}: expected shape ({m},), got {}",
                    shape_text(&shape)
                )));
            }
        }
    };
    if values.len() != m {
        return Err(value_error(format!(
            "{what}: expected shape ({m},), got ({},)",
            values.len()
        )));
    }
    if let Some(i) = values.iter().position(|v| v.is_nan()) {
        return Err(value_error(format!(
            "{what}: entry {i} is NaN (use ±inf or None for an open side)"
        )));
    }
    Ok(values)
}

/// A 3-vector `[m]`.
pub fn vec3(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec3> {
    let v = vector_n(obj, what, 3)?;
    Ok(Vec3::new(v[0], v[1], v[2]))
}

/// A unit quaternion from `[x, y, z, w]` (normalised; zero is an error).
pub fn quat_xyzw(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Quat> {
    let v = vector_n(obj, what, 4)?;
    let q = Quat::new(v[3], v[0], v[1], v[2]);
    let norm = q.norm();
    if norm <= 1e-9 {
        return Err(value_error(format!(
            "{what}: the quaternion [x, y, z, w] must not be zero"
        )));
    }
    Ok(q.normalized())
}

/// A position array.
pub fn position_array<'py>(py: Python<'py>, p: Vec3) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, &p.to_array())
}

/// A quaternion as `[x, y, z, w]`.
pub fn quat_array<'py>(py: Python<'py>, q: Quat) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, &[q.x, q.y, q.z, q.w])
}

/// `(position, quaternion_xyzw)` of a pose.
pub fn pose_tuple<'py>(py: Python<'py>, pose: &Pose) -> PoseArrays<'py> {
    (position_array(py, pose.translation), quat_array(py, pose.quat()))
}

/// A row-major `rows × cols` matrix as a 2-D array.
pub fn matrix_array<'py>(
    py: Python<'py>,
    rows: usize,
    cols: usize,
    values: Vec<f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    PyArray1::from_vec(py, values).reshape([rows, cols])
}
