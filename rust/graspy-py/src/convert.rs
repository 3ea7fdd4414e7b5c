//! Conversions the domains share: numpy rows to the core's fixed-size arrays and back, and the
//! JSON arguments several functions take.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;

use crate::errors::InputError;

pub fn weight_overrides(weights_json: Option<&str>) -> PyResult<Vec<(String, f64)>> {
    match weights_json {
        Some(text) => Ok(serde_json::from_str::<std::collections::BTreeMap<String, f64>>(text)
            .map_err(|e| InputError::new_err(format!("weights: {e}")))?
            .into_iter()
            .collect()),
        None => Ok(Vec::new()),
    }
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
