//! The `Hand` class: a hand built and checked once by the core (a preset, a hand file's text or
//! a dict), passed to every call that needs one, and its fingers and boxes.

use std::sync::Arc;

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use graspy_core::hand::Hand;

use crate::convert::value_of;
use crate::errors::{to_py_err, to_python_ordered, HandError};

/// A gripper in metres, checked by the core (`graspy_core::hand::Hand`).
#[pyclass(name = "Hand", module = "graspy._core", frozen)]
pub struct PyHand {
    pub inner: Arc<Hand>,
}

#[pymethods]
impl PyHand {
    /// A built-in hand by name.
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Self> {
        Ok(PyHand { inner: Arc::new(Hand::preset(name).map_err(to_py_err)?) })
    }

    /// A hand file's content, `format` "toml" or "json"; `source` names it in errors.
    #[staticmethod]
    #[pyo3(signature = (source, text, format="toml"))]
    fn from_text(source: &str, text: &str, format: &str) -> PyResult<Self> {
        let hand = match format {
            "toml" => Hand::from_toml(source, text),
            "json" => Hand::from_json(source, text),
            other => return Err(HandError::new_err(format!("{source}: unknown hand file format '{other}'"))),
        }
        .map_err(to_py_err)?;
        Ok(PyHand { inner: Arc::new(hand) })
    }

    /// A hand from a dict of a hand file's keys (as [`to_dict`](Self::to_dict) gives).
    #[staticmethod]
    #[pyo3(signature = (data, source="hand"))]
    fn from_dict(data: &Bound<'_, PyAny>, source: &str) -> PyResult<Self> {
        let value = value_of(data).map_err(|e| HandError::new_err(format!("{source}: {e}")))?;
        Ok(PyHand { inner: Arc::new(Hand::from_value(source, value).map_err(to_py_err)?) })
    }

    /// The hand as the dict a hand file holds (every key, defaults filled in).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python_ordered(py, &*self.inner)
    }

    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// The fingers opened to `width`: (f, 6) rows of open position and closing direction in
    /// the gripper frame.
    fn fingers<'py>(&self, py: Python<'py>, width: f64) -> Bound<'py, PyArray2<f64>> {
        let f = graspy_core::quality::closing::fingers(self.inner.kind, width, self.inner.inter_finger_distance);
        let flat: Vec<f64> = f.iter().flat_map(|(o, d)| o.iter().chain(d.iter()).copied()).collect();
        Array2::from_shape_vec((f.len(), 6), flat).expect("shape").into_pyarray(py)
    }

    /// The boxes opened to `opening` (tripod fingers spread by `spread`), in the gripper
    /// frame: (k, 7) rows of centre, half extents and roll about x; the fingers first, in
    /// closing order, then the palm when the hand has one.
    #[pyo3(signature = (opening, spread=0.0))]
    fn boxes<'py>(&self, py: Python<'py>, opening: f64, spread: f64) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let boxes = graspy_core::plan::geometry::open_hand_boxes(&self.inner, opening, spread).map_err(to_py_err)?;
        let flat: Vec<f64> = boxes.iter().flat_map(|b| b.center.iter().chain(&b.half_extents).copied().chain([b.roll])).collect();
        Ok(Array2::from_shape_vec((boxes.len(), 7), flat).expect("shape").into_pyarray(py))
    }

    /// Pickled as its dict (multiprocessing workers get their hand this way).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let rebuild = py.get_type::<PyHand>().getattr("from_dict")?;
        let this = slf.get();
        let args = PyTuple::new(py, [this.to_dict(py)?, this.inner.name.clone().into_pyobject(py)?.into_any()])?;
        PyTuple::new(py, [rebuild, args.into_any()])
    }

    fn __repr__(&self) -> String {
        format!("<graspy._core.Hand '{}'>", self.inner.name)
    }
}

/// Names of the built-in hands.
#[pyfunction]
pub fn hand_presets() -> Vec<&'static str> {
    graspy_core::hand::PRESETS.iter().map(|(n, _)| *n).collect()
}
