//! Mass properties, the full analysis of a mesh and seed 000's SOS and AOS responses.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;

use graspy_core::analyze::{analyze as core_analyze, AnalyzeOptions};

use pyo3::types::PyDict;

use crate::errors::{detached, to_python, InputError};
use crate::hands::hand_from_canonical_json;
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

/// The full analysis of a mesh: the record `graspy analyze --json` writes (schema
/// `graspy.analysis`), as a dict.
#[pyfunction]
#[pyo3(signature = (mesh, hand_json, density, hand_size=None, hand_spread=None, sos_ks=1.0,
                    support_normal=[0.0, 0.0, 1.0], top_reachable=true, deformable=false,
                    deformation_allowed=false, non_convexity_threshold=0.1))]
#[allow(clippy::too_many_arguments)]
pub fn analyze_record<'py>(
    py: Python<'py>,
    mesh: &PyMesh,
    hand_json: &str,
    density: f64,
    hand_size: Option<f64>,
    hand_spread: Option<f64>,
    sos_ks: f64,
    support_normal: [f64; 3],
    top_reachable: bool,
    deformable: bool,
    deformation_allowed: bool,
    non_convexity_threshold: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let mut options = AnalyzeOptions::new(hand_from_canonical_json(hand_json)?);
    options.density = density;
    options.hand_size = hand_size;
    options.hand_spread = hand_spread;
    options.sos_ks = sos_ks;
    options.support_normal = support_normal;
    options.top_reachable = top_reachable;
    options.deformable = deformable;
    options.deformation_allowed = deformation_allowed;
    options.non_convexity_threshold = non_convexity_threshold;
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
