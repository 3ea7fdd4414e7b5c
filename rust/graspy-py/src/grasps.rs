//! The grasps file's validation (`graspy_core::grasps_file`).

use pyo3::prelude::*;

use graspy_core::grasps_file::{validate_text, Shape};

use crate::errors::detached;

/// Checks a grasps document's JSON text (`shape`: "document", "grasps" for a list of grasps,
/// "grasp" for one); None when it is valid, else "LOCATION: PROBLEM" for the first problem.
#[pyfunction]
#[pyo3(signature = (text, shape = "document", first_index = 0))]
pub fn validate_grasps(py: Python<'_>, text: &str, shape: &str, first_index: usize) -> PyResult<Option<String>> {
    let shape = match shape {
        "document" => Shape::Document,
        "grasps" => Shape::Grasps,
        "grasp" => Shape::Grasp,
        other => return Err(pyo3::exceptions::PyValueError::new_err(format!("unknown shape '{other}'"))),
    };
    detached(py, || Ok(validate_text(text, shape, first_index).err().map(|e| e.to_string())))
}
