//! Seed 004's pose-error model: sampled perturbations, perturbations from pose pairs, and their
//! composition with a pose.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{flat_pose, poses_from};
use crate::errors::InputError;

/// Perturbations as a dict of arrays: `deltas` (n, 16), `position_errors` e_p (n,),
/// `orientation_errors` e_o (n,).
fn perturbation_arrays<'py>(py: Python<'py>, list: Vec<graspy_core::quality::robustness::Perturbation>) -> PyResult<Bound<'py, PyDict>> {
    let n = list.len();
    let deltas: Vec<f64> = list.iter().flat_map(|p| flat_pose(&p.delta)).collect();
    let ep: Vec<f64> = list.iter().map(|p| p.position_error).collect();
    let eo: Vec<f64> = list.iter().map(|p| p.orientation_error).collect();
    let out = PyDict::new(py);
    out.set_item("deltas", Array2::from_shape_vec((n, 16), deltas).expect("shape").into_pyarray(py))?;
    out.set_item("position_errors", ep.into_pyarray(py))?;
    out.set_item("orientation_errors", eo.into_pyarray(py))?;
    Ok(out)
}

fn perturb_kind(kind: &str) -> PyResult<graspy_core::quality::robustness::PerturbKind> {
    graspy_core::quality::robustness::PerturbKind::parse(kind)
        .ok_or_else(|| InputError::new_err(format!("unknown perturbation '{kind}' (position, orientation or both)")))
}

/// Seeded pose errors of the noise model (seed 004 section 3.2): a dict `deltas` (n, 16),
/// `position_errors` e_p (n,), `orientation_errors` e_o (n,).
#[pyfunction]
#[pyo3(signature = (n, *, position_sigma, rotation_sigma, kind, center, diagonal, seed))]
#[allow(clippy::too_many_arguments)]
pub fn sample_perturbations<'py>(
    py: Python<'py>,
    n: usize,
    position_sigma: f64,
    rotation_sigma: f64,
    kind: &str,
    center: [f64; 3],
    diagonal: f64,
    seed: u64,
) -> PyResult<Bound<'py, PyDict>> {
    let kind = perturb_kind(kind)?;
    for (name, v) in [("position sigma", position_sigma), ("rotation sigma", rotation_sigma)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(InputError::new_err(format!("the {name} must be finite and >= 0, got {v}")));
        }
    }
    if !(diagonal.is_finite() && diagonal > 0.0) {
        return Err(InputError::new_err("the object's size must be positive"));
    }
    let list = graspy_core::quality::robustness::sample_perturbations(n, position_sigma, rotation_sigma, kind, center, diagonal, seed);
    perturbation_arrays(py, list)
}

/// Pose errors from (truth, estimate) pairs, each (n, 16): a dict as [`sample_perturbations`]
/// gives.
#[pyfunction]
pub fn perturbations_from_pairs<'py>(
    py: Python<'py>,
    truth: PyReadonlyArray2<'py, f64>,
    estimate: PyReadonlyArray2<'py, f64>,
    kind: &str,
    diagonal: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let kind = perturb_kind(kind)?;
    let (t, e) = (poses_from(&truth)?, poses_from(&estimate)?);
    if t.len() != e.len() {
        return Err(InputError::new_err("truth and estimate must pair up"));
    }
    let pairs: Vec<_> = t.into_iter().zip(e).collect();
    perturbation_arrays(py, graspy_core::quality::robustness::perturbations_from_pairs(&pairs, kind, diagonal))
}

/// delta_i @ pose for each delta (n, 16) and one pose (16,): (n, 16).
#[pyfunction]
pub fn compose_poses<'py>(
    py: Python<'py>,
    deltas: PyReadonlyArray2<'py, f64>,
    pose: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let deltas = poses_from(&deltas)?;
    let p = pose.as_array();
    if p.len() != 16 {
        return Err(InputError::new_err("pose must have 16 values"));
    }
    let mut g = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            g[i][j] = p[4 * i + j];
        }
    }
    let flat: Vec<f64> = deltas.iter().flat_map(|d| flat_pose(&graspy_core::quality::robustness::compose(d, &g))).collect();
    Ok(Array2::from_shape_vec((deltas.len(), 16), flat).expect("shape").into_pyarray(py))
}
