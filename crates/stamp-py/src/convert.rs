//! Conversions between Python objects and plain Rust data: JSON values to Python values, states
//! from array-likes, read-only NumPy arrays.

use crate::errors::stamp_error;
use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLike1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// A JSON value as the Python value `json.loads` would give (integers stay integers).
pub fn json_to_py<'py>(py: Python<'py>, value: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value;
    Ok(match value {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(n) => match (n.as_u64(), n.as_i64(), n.as_f64()) {
            (Some(u), _, _) => u.into_pyobject(py)?.into_any(),
            (None, Some(i), _) => i.into_pyobject(py)?.into_any(),
            (None, None, Some(f)) => f.into_pyobject(py)?.into_any(),
            (None, None, None) => return Err(stamp_error(format!("unrepresentable number {n}"))),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(json_to_py(py, item)?)?;
            }
            list.into_any()
        }
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (key, item) in map {
                dict.set_item(key, json_to_py(py, item)?)?;
            }
            dict.into_any()
        }
    })
}

/// A state from any 1-D array-like of numbers (copied, so the caller's array is never held).
pub fn state_vec(q: &PyArrayLike1<'_, f64, AllowTypeChange>) -> Vec<f64> {
    q.as_array().iter().copied().collect()
}

/// Marks an array read-only: results are shared between every access, so nobody may edit them.
fn freeze<T>(array: Bound<'_, T>) -> PyResult<Bound<'_, T>> {
    array
        .as_any()
        .getattr("flags")?
        .setattr("writeable", false)?;
    Ok(array)
}

/// A read-only float64 vector.
pub fn vector<'py>(py: Python<'py>, values: &[f64]) -> PyResult<Bound<'py, PyArray1<f64>>> {
    freeze(PyArray1::from_slice(py, values))
}

/// A read-only float64 `(rows, columns)` matrix; `columns` is used when there are no rows.
pub fn matrix<'py>(
    py: Python<'py>,
    rows: &[Vec<f64>],
    columns: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let array = if rows.is_empty() {
        PyArray1::<f64>::zeros(py, 0, false).reshape([0, columns])?
    } else {
        PyArray2::from_vec2(py, rows).map_err(|e| stamp_error(e.to_string()))?
    };
    freeze(array)
}
