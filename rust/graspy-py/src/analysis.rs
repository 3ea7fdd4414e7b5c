//! Mass properties, the full analysis of a mesh and seed 000's SOS and AOS responses.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;

use graspy_core::analyze::{analyze as core_analyze, AnalysisSettings};

use pyo3::types::PyDict;

use crate::convert::kwargs_value;
use crate::errors::{detached, to_py_err, to_python, to_python_ordered, InputError};
use crate::hands::PyHand;
use crate::mesh::PyMesh;

/// Mass properties: a dict `{"mass_properties": {...}, "warnings": [...]}`.
#[pyfunction]
pub fn mass_properties<'py>(py: Python<'py>, mesh: &PyMesh, density: f64) -> PyResult<Bound<'py, PyAny>> {
    let inner = mesh.inner.clone();
    let (props, warnings) = detached(py, move || graspy_core::mass::mass_properties(&inner, density))?;
    let record = PyDict::new(py);
    record.set_item("mass_properties", to_python(py, &props)?)?;
    record.set_item("warnings", to_python(py, &warnings)?)?;
    Ok(record.into_any())
}

/// The analysis options (`graspy_core::analyze::AnalysisSettings`), read and checked once from
/// keyword arguments: an unknown key or a value of the wrong type is an `InputError` naming it.
#[pyclass(name = "AnalysisOptions", module = "graspy._core", frozen)]
pub struct PyAnalysisOptions {
    pub inner: AnalysisSettings,
}

#[pymethods]
impl PyAnalysisOptions {
    #[new]
    #[pyo3(signature = (**options))]
    fn new(options: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let value = kwargs_value("analysis options", options)?;
        Ok(PyAnalysisOptions { inner: AnalysisSettings::from_value(value).map_err(to_py_err)? })
    }

    /// Every option by name, defaults filled in.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python_ordered(py, &self.inner)
    }

    fn __repr__(&self) -> String {
        format!("<graspy._core.AnalysisOptions {}>", serde_json::to_string(&self.inner).unwrap_or_default())
    }
}

/// The full analysis of a mesh for a hand: the record `graspy analyze --json` writes (schema
/// `graspy.analysis`), as a dict.
#[pyfunction]
#[pyo3(signature = (mesh, hand, options=None))]
pub fn analyze_record<'py>(
    py: Python<'py>,
    mesh: &PyMesh,
    hand: &PyHand,
    options: Option<&PyAnalysisOptions>,
) -> PyResult<Bound<'py, PyAny>> {
    let settings = options.map(|o| o.inner.clone()).unwrap_or_default();
    let options = settings.for_hand((*hand.inner).clone());
    let inner = mesh.inner.clone();
    let units = mesh.units;
    let analysis = detached(py, move || core_analyze(&inner, units, &options))?;
    to_python(py, &analysis)
}

/// SOS and AOS responses (seed 000 eqs. 6.5 and 6.10) for rows of descending extents in metres:
/// (n, 3) in, (n, 2) out.
#[pyfunction]
#[pyo3(signature = (extents, hand_size=0.15, sos_ks=1.0))]
pub fn cip_responses<'py>(
    py: Python<'py>,
    extents: PyReadonlyArray2<'py, f64>,
    hand_size: f64,
    sos_ks: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let e = extents.as_array();
    if e.ncols() != 3 {
        return Err(InputError::new_err(format!("extents must be (n, 3), got {:?}", e.shape())));
    }
    let rows: Vec<[f64; 3]> = e.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect();
    let out = detached(py, move || {
        Ok(rows
            .iter()
            .flat_map(|&r| {
                let c = graspy_core::cip::cip_responses(r, hand_size, sos_ks);
                [c.sos, c.aos]
            })
            .collect::<Vec<f64>>())
    })?;
    Ok(Array2::from_shape_vec((out.len() / 2, 2), out).expect("shape").into_pyarray(py))
}
