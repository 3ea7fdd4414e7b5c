//! `plan_record`: grasp planning on a mesh for a hand, with progress and Ctrl-C, and the
//! `PlanOptions` class of its parameters.

use pyo3::prelude::*;
use pyo3::types::PyDict;

use graspy_core::plan::record::PlanSettings;
use graspy_core::plan::Progress;

use crate::analysis::PyAnalysisOptions;
use crate::convert::kwargs_value;
use crate::errors::{interruptible, interruptible_with_progress, to_py_err, to_python, to_python_ordered};
use crate::hands::PyHand;
use crate::mesh::PyMesh;

/// A planning run's parameters (`graspy_core::plan::record::PlanSettings`), read and checked
/// once from keyword arguments: an unknown key or a value of the wrong type is an `InputError`
/// naming it.
#[pyclass(name = "PlanOptions", module = "graspy._core", frozen)]
pub struct PyPlanOptions {
    pub inner: PlanSettings,
}

#[pymethods]
impl PyPlanOptions {
    #[new]
    #[pyo3(signature = (**options))]
    fn new(options: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let value = kwargs_value("plan options", options)?;
        Ok(PyPlanOptions { inner: PlanSettings::from_value(value).map_err(to_py_err)? })
    }

    /// Every option by name, defaults filled in.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python_ordered(py, &self.inner)
    }

    fn __repr__(&self) -> String {
        format!("<graspy._core.PlanOptions {}>", serde_json::to_string(&self.inner).unwrap_or_default())
    }
}

/// Plans grasps on `mesh` for `hand`: returns the planned grasps and statistics (the core's
/// `plan::record` record) as a dict. `progress(done, total)` is called while it runs.
#[pyfunction]
#[pyo3(signature = (mesh, hand, options=None, analysis=None, progress=None))]
pub fn plan_record<'py>(
    py: Python<'py>,
    mesh: &PyMesh,
    hand: &PyHand,
    options: Option<&PyPlanOptions>,
    analysis: Option<&PyAnalysisOptions>,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let request = match options {
        Some(o) => o.inner.request(&hand.inner),
        None => PlanSettings::default().request(&hand.inner),
    }
    .map_err(to_py_err)?;
    let options = analysis.map(|a| a.inner.clone()).unwrap_or_default().for_hand((*hand.inner).clone());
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
