//! `plan_record`: grasp planning on a mesh for a hand, with progress and Ctrl-C.

use pyo3::prelude::*;

use graspy_core::plan::record::{analyze_options_from_json, PlanRequest};
use graspy_core::plan::{Progress, Weights};

use crate::convert::weight_overrides;
use crate::errors::{interruptible, interruptible_with_progress, to_py_err, to_python};
use crate::hands::hand_from_canonical_json;
use crate::mesh::PyMesh;

/// Plans grasps on `mesh` for a hand: returns the planned grasps and statistics (the core's
/// `plan::record` record) as a dict.
#[pyfunction]
#[pyo3(signature = (mesh, hand_json, analysis_options_json, samples=2000, rotations=4, mu=0.5, cone_edges=8, torsion=0.0, seed=0, top=20, torque_radius=None, weights_json=None, progress=None, diverse=0.001, min_hold=0.5))]
#[allow(clippy::too_many_arguments)]
pub fn plan_record<'py>(
    py: Python<'py>,
    mesh: &PyMesh,
    hand_json: &str,
    analysis_options_json: &str,
    samples: usize,
    rotations: usize,
    mu: f64,
    cone_edges: usize,
    torsion: f64,
    seed: u64,
    top: usize,
    torque_radius: Option<f64>,
    weights_json: Option<&str>,
    progress: Option<Bound<'_, PyAny>>,
    diverse: f64,
    min_hold: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let hand = hand_from_canonical_json(hand_json)?;
    let options = analyze_options_from_json(hand, analysis_options_json).map_err(to_py_err)?;
    let overrides = weight_overrides(weights_json)?;
    let weights = Weights::for_hand(&options.hand, &overrides).map_err(to_py_err)?;
    let request = PlanRequest { samples, rotations, mu, cone_edges, torsion, seed, top, torque_radius, weights, diverse, min_hold };
    let inner = mesh.inner.clone();
    let units = mesh.units;
    let counter = Progress::default();
    let counter_ref = &counter;
    let work = move || graspy_core::plan::record::plan_record(&inner, units, &options, &request, Some(counter_ref));
    let record = match &progress {
        None => interruptible(py, work)?,
        Some(callback) => interruptible_with_progress(
            py,
            |_| {
                use std::sync::atomic::Ordering;
                callback.call1((counter.done.load(Ordering::Relaxed), counter.total.load(Ordering::Relaxed))).map(|_| ())
            },
            work,
        )?,
    };
    to_python(py, &record)
}
