//! Conversions the domains share: numpy rows to the core's fixed-size arrays and back, and the
//! Python data for the core's options readers and the ranking weight overrides several
//! functions take.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::InputError;

/// Python data (dicts, lists, numbers, strings) as a `serde_json::Value`; the error says why
/// it is not such data.
pub fn value_of(data: &Bound<'_, PyAny>) -> Result<serde_json::Value, String> {
    pythonize::depythonize(data).map_err(|e| e.to_string())
}

/// Keyword arguments (or none) as a JSON object, for the core's options readers.
pub fn kwargs_value(what: &str, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<serde_json::Value> {
    match kwargs {
        Some(d) => value_of(d.as_any()).map_err(|e| InputError::new_err(format!("{what}: {e}"))),
        None => Ok(serde_json::Value::Object(Default::default())),
    }
}

/// Ranking weight overrides by name (the core checks the names and values).
pub fn weight_overrides(weights: Option<std::collections::BTreeMap<String, f64>>) -> Vec<(String, f64)> {
    weights.map(|w| w.into_iter().collect()).unwrap_or_default()
}

pub fn poses_from(poses: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<graspy_core::quality::closing::Pose>> {
    let p = poses.as_array();
    if p.ncols() != 16 {
        return Err(InputError::new_err(format!("poses must be (n, 16), got {:?}", p.shape())));
    }
    Ok(p.rows()
        .into_iter()
        .map(|r| {
            let mut m = [[0.0; 4]; 4];
            for i in 0..4 {
                for j in 0..4 {
                    m[i][j] = r[4 * i + j];
                }
            }
            m
        })
        .collect())
}

pub fn rows3(name: &str, a: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<[f64; 3]>> {
    let v = a.as_array();
    if v.ncols() != 3 {
        return Err(InputError::new_err(format!("{name} must have 3 columns, got shape {:?}", v.shape())));
    }
    Ok(v.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect())
}

pub fn flat_pose(p: &graspy_core::quality::closing::Pose) -> [f64; 16] {
    let mut out = [0.0; 16];
    for i in 0..4 {
        for j in 0..4 {
            out[4 * i + j] = p[i][j];
        }
    }
    out
}

pub fn rows2(name: &str, a: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<[f64; 2]>> {
    let v = a.as_array();
    if v.ncols() != 2 {
        return Err(InputError::new_err(format!("{name} must have 2 columns, got shape {:?}", v.shape())));
    }
    Ok(v.rows().into_iter().map(|r| [r[0], r[1]]).collect())
}

pub fn array2<T: numpy::Element>(py: Python<'_>, rows: usize, cols: usize, flat: Vec<T>) -> Bound<'_, PyArray2<T>> {
    Array2::from_shape_vec((rows, cols), flat).expect("shape").into_pyarray(py)
}

pub fn finite_rows3(name: &str, a: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<[f64; 3]>> {
    let rows = rows3(name, a)?;
    if rows.iter().flatten().any(|x| !x.is_finite()) {
        return Err(InputError::new_err(format!("{name} holds NaN or infinite values")));
    }
    Ok(rows)
}
