//! The core's defaults table (`graspy_core::defaults`).

use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Every numeric default of the core, by name, and the default hand under "hand".
#[pyfunction]
pub fn core_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let dict = PyDict::new(py);
    for (name, value) in graspy_core::defaults::numbers() {
        dict.set_item(name, value)?;
    }
    dict.set_item("hand", graspy_core::defaults::HAND)?;
    Ok(dict)
}
