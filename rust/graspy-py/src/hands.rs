//! Hands: the presets, validation to canonical JSON, and a hand's fingers and boxes.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use pyo3::prelude::*;

use graspy_core::hand::Hand;

use crate::errors::{json_err, to_py_err, InputError};

/// The fingers of a hand kind opened to `width`, (f, 6) rows of open position and closing
/// direction in the gripper frame.
#[pyfunction]
pub fn hand_fingers<'py>(py: Python<'py>, hand_json: &str, width: f64) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let hand = hand_from_canonical_json(hand_json)?;
    let f = graspy_core::quality::closing::fingers(hand.kind, width, hand.inter_finger_distance);
    let flat: Vec<f64> = f.iter().flat_map(|(o, d)| o.iter().chain(d.iter()).copied()).collect();
    Ok(Array2::from_shape_vec((f.len(), 6), flat).expect("shape").into_pyarray(py))
}

/// The hand's boxes opened to `opening` (tripod fingers spread by `spread`), in the gripper
/// frame: (k, 7) rows of centre, half extents and roll about x; the fingers first, in closing
/// order, then the palm when the hand has one.
#[pyfunction]
#[pyo3(signature = (hand_json, opening, spread=0.0))]
pub fn hand_boxes<'py>(py: Python<'py>, hand_json: &str, opening: f64, spread: f64) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let hand = hand_from_canonical_json(hand_json)?;
    if !(opening.is_finite() && opening >= 0.0 && spread.is_finite()) {
        return Err(InputError::new_err(format!("the opening must be a length >= 0 and the spread finite, got {opening} and {spread}")));
    }
    let placements = graspy_core::plan::geometry::finger_placements(&hand, opening, spread);
    let boxes = graspy_core::plan::geometry::hand_boxes_at(&hand, &placements, &vec![0.0; placements.len()]);
    let flat: Vec<f64> = boxes.iter().flat_map(|b| b.center.iter().chain(&b.half_extents).copied().chain([b.roll])).collect();
    Ok(Array2::from_shape_vec((boxes.len(), 7), flat).expect("shape").into_pyarray(py))
}

/// Names of the built-in hands.
#[pyfunction]
pub fn hand_presets() -> Vec<&'static str> {
    graspy_core::hand::PRESETS.iter().map(|(n, _)| *n).collect()
}

/// Validates a hand and returns it as canonical JSON. `text` is the file's content (None for a
/// preset name) and `format` is "toml" or "json".
#[pyfunction]
#[pyo3(signature = (source, text=None, format="toml"))]
pub fn hand_json(source: &str, text: Option<&str>, format: &str) -> PyResult<String> {
    let hand = match (text, format) {
        (None, _) => Hand::preset(source),
        (Some(t), "toml") => Hand::from_toml(source, t),
        (Some(t), "json") => Hand::from_json(source, t),
        (Some(_), other) => return Err(InputError::new_err(format!("unknown hand file format '{other}'"))),
    }
    .map_err(to_py_err)?;
    serde_json::to_string(&hand).map_err(json_err)
}

pub fn hand_from_canonical_json(text: &str) -> PyResult<Hand> {
    Hand::from_json("hand", text).map_err(to_py_err)
}
