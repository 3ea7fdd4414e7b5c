//! `graspy._core`: the Python face of `graspy-core`.
//!
//! This crate holds no logic. Each function converts its arguments (numpy arrays in, numpy
//! arrays or JSON text out), releases the GIL around the core call, and maps core errors and
//! panics to the exception hierarchy `GraspyError` > `MeshError` | `HandError` | `InputError`.

// The pyo3 signatures mirror the Python calls (tuples out, positional lists in) until the typed
// boundary of issue 21 replaces them.
#![allow(clippy::type_complexity, clippy::too_many_arguments)]

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use std::sync::Arc;

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use graspy_core::analyze::{analyze as core_analyze, AnalyzeOptions};
use graspy_core::hand::Hand;
use graspy_core::mesh::{LoadOptions, Mesh, Units};
use graspy_core::quality::{self as quality, BatchInput, BatchOptions, WrenchModel};
use graspy_core::{Error, ErrorKind};

create_exception!(graspy._core, GraspyError, PyException, "Base class of every graspy error.");
create_exception!(graspy._core, MeshError, GraspyError, "A mesh file is missing, unreadable, malformed or unusable.");
create_exception!(graspy._core, HandError, GraspyError, "A hand preset name or hand file is invalid.");
create_exception!(graspy._core, InputError, GraspyError, "An argument is out of range or malformed.");

fn to_py_err(e: Error) -> PyErr {
    let message = e.to_string();
    match e.kind() {
        ErrorKind::Mesh => MeshError::new_err(message),
        ErrorKind::Hand => HandError::new_err(message),
        ErrorKind::Input => InputError::new_err(message),
    }
}

/// Runs a core call without the GIL, turning errors and panics into Python exceptions.
fn detached<T: Send>(py: Python<'_>, f: impl FnOnce() -> graspy_core::Result<T> + Send) -> PyResult<T> {
    let outcome = py.detach(|| catch_unwind(AssertUnwindSafe(f)));
    match outcome {
        Ok(result) => result.map_err(to_py_err),
        Err(panic) => {
            let what = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown".into());
            Err(GraspyError::new_err(format!("internal error in graspy's core: {what}")))
        }
    }
}

/// [`detached`] for a long core call that reports progress: the call runs on a worker thread
/// while this one, every 100 ms and without the GIL in between, calls `report()` and checks
/// for signals (Ctrl-C sets `cancel` so the worker stops early, then the signal's exception is
/// raised).
fn detached_with_progress<T: Send>(
    py: Python<'_>,
    cancel: &std::sync::atomic::AtomicBool,
    mut report: impl FnMut(Python<'_>) -> PyResult<()>,
    f: impl FnOnce() -> graspy_core::Result<T> + Send,
) -> PyResult<T> {
    use std::sync::atomic::Ordering;
    let (outcome, interrupted) = std::thread::scope(|scope| {
        let worker = scope.spawn(move || catch_unwind(AssertUnwindSafe(f)));
        let mut interrupted = None;
        while !worker.is_finished() {
            py.detach(|| std::thread::sleep(std::time::Duration::from_millis(100)));
            if interrupted.is_none() {
                if let Err(e) = py.check_signals().and_then(|_| report(py)) {
                    cancel.store(true, Ordering::Relaxed);
                    interrupted = Some(e);
                }
            }
        }
        (worker.join().unwrap_or_else(Err), interrupted)
    });
    if let Some(e) = interrupted {
        return Err(e);
    }
    match outcome {
        Ok(result) => result.map_err(to_py_err),
        Err(panic) => {
            let what = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "unknown".into());
            Err(GraspyError::new_err(format!("internal error in graspy's core: {what}")))
        }
    }
}

fn parse_units(units: Option<&str>) -> PyResult<Option<Units>> {
    units.map(Units::parse).transpose().map_err(to_py_err)
}

fn json_err(e: serde_json::Error) -> PyErr {
    GraspyError::new_err(format!("internal error serialising a result: {e}"))
}

/// A cleaned, consistently oriented triangle mesh in metres.
#[pyclass(name = "Mesh", module = "graspy._core", frozen)]
struct PyMesh {
    inner: Arc<Mesh>,
    units: Option<Units>,
}

#[pymethods]
impl PyMesh {
    /// Reads and cleans a mesh file (.obj, .stl, .ply).
    #[staticmethod]
    #[pyo3(signature = (path, units=None, weld_tolerance=None))]
    fn load(py: Python<'_>, path: &str, units: Option<&str>, weld_tolerance: Option<f64>) -> PyResult<Self> {
        let units = parse_units(units)?;
        let mut options = LoadOptions { units, ..Default::default() };
        if let Some(t) = weld_tolerance {
            options.relative_weld_tolerance = t;
        }
        let path = path.to_string();
        let mesh = detached(py, move || Mesh::load(Path::new(&path), &options))?;
        Ok(PyMesh { inner: Arc::new(mesh), units })
    }

    /// Cleans vertex (n, 3) and face (m, 3) arrays.
    #[staticmethod]
    #[pyo3(signature = (vertices, faces, name="<arrays>", units=None, weld_tolerance=None))]
    fn from_arrays(
        py: Python<'_>,
        vertices: PyReadonlyArray2<'_, f64>,
        faces: PyReadonlyArray2<'_, i64>,
        name: &str,
        units: Option<&str>,
        weld_tolerance: Option<f64>,
    ) -> PyResult<Self> {
        let units = parse_units(units)?;
        let v = vertices.as_array();
        let f = faces.as_array();
        if v.ncols() != 3 || f.ncols() != 3 {
            return Err(InputError::new_err(format!("vertices must be (n, 3) and faces (m, 3); got {:?} and {:?}", v.shape(), f.shape())));
        }
        if let Some(bad) = f.iter().find(|&&i| i < 0 || i > u32::MAX as i64) {
            return Err(MeshError::new_err(format!("{name}: face index {bad} is out of range")));
        }
        let positions = v.rows().into_iter().map(|r| parry_vector(r[0], r[1], r[2])).collect();
        let triangles = f.rows().into_iter().map(|r| [r[0] as u32, r[1] as u32, r[2] as u32]).collect();
        let mut options = LoadOptions { units, ..Default::default() };
        if let Some(t) = weld_tolerance {
            options.relative_weld_tolerance = t;
        }
        let name = name.to_string();
        let mesh = detached(py, move || Mesh::from_arrays(&name, positions, triangles, &options))?;
        Ok(PyMesh { inner: Arc::new(mesh), units })
    }

    /// Vertex positions, (n, 3) float64, metres.
    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let flat: Vec<f64> = self.inner.vertices().iter().flat_map(|p| p.to_array()).collect();
        Array2::from_shape_vec((flat.len() / 3, 3), flat).expect("shape").into_pyarray(py)
    }

    /// Triangles as vertex indices, (m, 3) uint32, wound counter-clockwise seen from outside.
    #[getter]
    fn faces<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<u32>> {
        let flat: Vec<u32> = self.inner.triangles().iter().flatten().copied().collect();
        Array2::from_shape_vec((flat.len() / 3, 3), flat).expect("shape").into_pyarray(py)
    }

    /// One label per face, (m,) uint32: the OBJ group or object and material the face came
    /// from, numbered from 0 in order of first appearance; all 0 for STL, PLY and arrays.
    #[getter]
    fn face_labels<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<u32>> {
        numpy::PyArray1::from_slice(py, self.inner.face_labels())
    }

    /// Where the mesh came from.
    #[getter]
    fn source(&self) -> String {
        self.inner.source.display().to_string()
    }

    /// The cleaning report as JSON text.
    fn report_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.inner.report).map_err(json_err)
    }

    /// Warnings as JSON text (a list of {code, message}).
    fn warnings_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.inner.warnings).map_err(json_err)
    }

    /// Closest surface point to each row of `points` (n, 3): returns (points (n, 3), inward
    /// normals (n, 3), distances (n,)).
    fn closest_points<'py>(
        &self,
        py: Python<'py>,
        points: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>, Bound<'py, numpy::PyArray1<f64>>)> {
        let query = rows3("points", &points)?;
        let inner = self.inner.clone();
        let hits = detached(py, move || Ok(inner.closest_surface_points(&query)))?;
        let mut p = Vec::with_capacity(hits.len() * 3);
        let mut n = Vec::with_capacity(hits.len() * 3);
        let mut d = Vec::with_capacity(hits.len());
        for h in &hits {
            match h {
                Some(h) => {
                    p.extend(h.point);
                    n.extend(h.inward_normal);
                    d.push(h.distance);
                }
                None => {
                    p.extend([f64::NAN; 3]);
                    n.extend([f64::NAN; 3]);
                    d.push(f64::NAN);
                }
            }
        }
        let rows = hits.len();
        Ok((
            Array2::from_shape_vec((rows, 3), p).expect("shape").into_pyarray(py),
            Array2::from_shape_vec((rows, 3), n).expect("shape").into_pyarray(py),
            d.into_pyarray(py),
        ))
    }

    fn __repr__(&self) -> String {
        format!(
            "<graspy._core.Mesh {} vertices, {} faces from {}>",
            self.inner.vertices().len(),
            self.inner.triangles().len(),
            self.inner.source.display()
        )
    }
}

/// Closes the hand at each grasp (poses (n, 16) row-major T_object_gripper, openings (n,),
/// spreads (n,)) with the core's one closing model and scores what it holds, as plan scores its
/// candidates. Returns a dict of arrays, NaN (or false) where the hand closed on nothing:
/// `closed`, `open_collision` (n,); `contacts`, `normals` (n, f, 3); `travel`, `patch_area`,
/// `on_edge` (n, f); `pad_position` (n, f, 2); one (n,) array per score; and `terms` (n, t),
/// the ranking terms the score weighs, named by `term_names`.
#[pyfunction]
#[pyo3(signature = (mesh, hand_json, poses, openings, spreads, *, center, principal_axes, torque_radius, mu, cone_edges, torsion, mass, weights_json=None, presses=None))]
fn score_poses<'py>(
    py: Python<'py>,
    mesh: &PyMesh,
    hand_json: &str,
    poses: PyReadonlyArray2<'py, f64>,
    openings: PyReadonlyArray1<'py, f64>,
    spreads: PyReadonlyArray1<'py, f64>,
    center: [f64; 3],
    principal_axes: PyReadonlyArray2<'py, f64>,
    torque_radius: f64,
    mu: f64,
    cone_edges: usize,
    torsion: f64,
    mass: f64,
    weights_json: Option<&str>,
    presses: Option<PyReadonlyArray1<'py, bool>>,
) -> PyResult<Bound<'py, PyDict>> {
    use graspy_core::quality::closing::GraspPose;
    if !(mass.is_finite() && mass >= 0.0) {
        return Err(InputError::new_err(format!("the object's mass must be finite and >= 0 kg, got {mass}")));
    }
    let presses: Vec<bool> = match presses {
        Some(p) => p.as_array().iter().copied().collect(),
        None => vec![false; poses.as_array().nrows()],
    };
    let hand = hand_from_canonical_json(hand_json)?;
    let poses = poses_from(&poses)?;
    let (openings, spreads) = (openings.as_array(), spreads.as_array());
    if openings.len() != poses.len() || spreads.len() != poses.len() || presses.len() != poses.len() {
        return Err(InputError::new_err("poses, openings, spreads and presses must have the same length"));
    }
    let axes = principal_axes.as_array();
    if axes.shape() != [3, 3] {
        return Err(InputError::new_err(format!("principal_axes must be (3, 3), got {:?}", axes.shape())));
    }
    let principal_axes = [0, 1, 2].map(|i| [axes[[i, 0]], axes[[i, 1]], axes[[i, 2]]]);
    let grasps: Vec<GraspPose> = poses
        .iter()
        .zip(openings.iter().zip(spreads.iter()).zip(&presses))
        .map(|(pose, ((&opening, &spread), &press))| GraspPose { pose: *pose, opening, spread, press })
        .collect();
    let overrides = weight_overrides(weights_json)?;
    let weights = hand.weights.unwrap_or_default().with_overrides(&overrides).map_err(to_py_err)?;
    let inner = mesh.inner.clone();
    let fingers = graspy_core::quality::closing::fingers(hand.kind, 1.0, hand.inter_finger_distance).len();
    let hand_width = hand.finger_width;
    let diagonal = {
        let (lo, hi) = inner.bounds();
        (hi - lo).length()
    };
    let outcomes = detached(py, move || {
        let model = WrenchModel { center, torque_radius, edges: cone_edges, torsion };
        graspy_core::quality::validate_model(&model)?;
        graspy_core::quality::closing::validate_grasps(&grasps)?;
        if !(mu.is_finite() && mu >= 0.0) {
            return Err(Error::InvalidArgument(format!("mu must be finite and >= 0, got {mu}")));
        }
        let frame = graspy_core::quality::grasp::ObjectFrame { center_of_mass: center, principal_axes, diagonal, mass };
        let scorer = graspy_core::quality::grasp::Scorer { mesh: &inner, hand: &hand, frame, model, mu, weights };
        Ok(scorer.score_poses(&grasps))
    })?;
    let n = outcomes.len();
    let nan = f64::NAN;
    let mut per_contact: [Vec<f64>; 4] = Default::default(); // contacts, normals, pad_position, (travel, patch_area)
    let (mut travel, mut patch, mut edge) = (Vec::new(), Vec::new(), Vec::new());
    let (mut closed, mut open_collision) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let names = graspy_core::quality::grasp::SCORE_NAMES;
    let mut columns: Vec<Vec<f64>> = vec![Vec::with_capacity(n); names.len()];
    let term_names: Vec<&str> = graspy_core::quality::grasp::ranking_terms_of(None, diagonal, hand_width, mu).iter().map(|t| t.0).collect();
    let mut terms: Vec<f64> = Vec::with_capacity(n * term_names.len());
    for o in &outcomes {
        closed.push(o.scores.is_some());
        open_collision.push(o.open_collision);
        if o.contacts.len() == fingers {
            for c in &o.contacts {
                per_contact[0].extend(c.point);
                per_contact[1].extend(c.inward_normal);
                per_contact[2].extend(c.pad_position);
                travel.push(c.travel);
                patch.push(c.patch_area);
                edge.push(c.on_edge);
            }
        } else {
            per_contact[0].extend(std::iter::repeat_n(nan, 3 * fingers));
            per_contact[1].extend(std::iter::repeat_n(nan, 3 * fingers));
            per_contact[2].extend(std::iter::repeat_n(nan, 2 * fingers));
            travel.extend(std::iter::repeat_n(nan, fingers));
            patch.extend(std::iter::repeat_n(nan, fingers));
            edge.extend(std::iter::repeat_n(false, fingers));
        }
        terms.extend(graspy_core::quality::grasp::ranking_terms_of(o.scores.as_ref(), diagonal, hand_width, mu).iter().map(|t| t.1));
        let values = o.scores.as_ref().map(graspy_core::quality::grasp::score_values);
        for (k, column) in columns.iter_mut().enumerate() {
            column.push(values.map_or(nan, |v| v[k]));
        }
    }
    let dict = PyDict::new(py);
    let shaped = |flat: Vec<f64>, last: usize| -> PyResult<Bound<'py, PyAny>> {
        Ok(numpy::ndarray::Array3::from_shape_vec((n, fingers, last), flat).expect("shape").into_pyarray(py).into_any())
    };
    let [points, normals, pads, _] = per_contact;
    dict.set_item("closed", closed.into_pyarray(py))?;
    dict.set_item("open_collision", open_collision.into_pyarray(py))?;
    dict.set_item("contacts", shaped(points, 3)?)?;
    dict.set_item("normals", shaped(normals, 3)?)?;
    dict.set_item("pad_position", shaped(pads, 2)?)?;
    dict.set_item("travel", array2(py, n, fingers, travel))?;
    dict.set_item("patch_area", array2(py, n, fingers, patch))?;
    dict.set_item("on_edge", array2(py, n, fingers, edge))?;
    for (name, column) in names.iter().zip(columns) {
        dict.set_item(*name, column.into_pyarray(py))?;
    }
    let t = term_names.len();
    dict.set_item("terms", array2(py, n, t, terms))?;
    dict.set_item("term_names", term_names)?;
    Ok(dict)
}

/// plan's default ranking weights, by name (the core's, which the CLI and Python read).
#[pyfunction]
fn default_weights(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let dict = PyDict::new(py);
    for (name, value) in graspy_core::plan::Weights::default().as_pairs() {
        dict.set_item(name, value)?;
    }
    Ok(dict)
}

/// Dex-Net 2.0's robust quality of each grasp (the core's `quality::robust`): noise on the
/// gripper pose, friction and centre of mass, every sample re-closed. Returns a dict of (n,)
/// arrays: `probability_force_closure`, `mean_epsilon`, `epsilon_p10`.
#[pyfunction]
#[pyo3(signature = (mesh, hand_json, poses, openings, spreads, *, center, torque_radius, mu, cone_edges, torsion, samples=32, translation=0.003, rotation=0.05235987755982988, friction=0.1, center_of_mass=0.002, seed=0, presses=None))]
fn robust_quality<'py>(
    py: Python<'py>,
    mesh: &PyMesh,
    hand_json: &str,
    poses: PyReadonlyArray2<'py, f64>,
    openings: PyReadonlyArray1<'py, f64>,
    spreads: PyReadonlyArray1<'py, f64>,
    center: [f64; 3],
    torque_radius: f64,
    mu: f64,
    cone_edges: usize,
    torsion: f64,
    samples: usize,
    translation: f64,
    rotation: f64,
    friction: f64,
    center_of_mass: f64,
    seed: u64,
    presses: Option<PyReadonlyArray1<'py, bool>>,
) -> PyResult<Bound<'py, PyDict>> {
    use graspy_core::quality::closing::GraspPose;
    let hand = hand_from_canonical_json(hand_json)?;
    let poses = poses_from(&poses)?;
    let (openings, spreads) = (openings.as_array(), spreads.as_array());
    let presses: Vec<bool> = match presses {
        Some(p) => p.as_array().iter().copied().collect(),
        None => vec![false; poses.len()],
    };
    if openings.len() != poses.len() || spreads.len() != poses.len() || presses.len() != poses.len() {
        return Err(InputError::new_err("poses, openings, spreads and presses must have the same length"));
    }
    let grasps: Vec<GraspPose> = poses
        .iter()
        .zip(openings.iter().zip(spreads.iter()).zip(&presses))
        .map(|(pose, ((&opening, &spread), &press))| GraspPose { pose: *pose, opening, spread, press })
        .collect();
    let noise = graspy_core::quality::robust::RobustNoise { samples, translation, rotation, friction, center_of_mass, seed };
    let inner = mesh.inner.clone();
    let out = detached(py, move || {
        let model = WrenchModel { center, torque_radius, edges: cone_edges, torsion };
        graspy_core::quality::validate_model(&model)?;
        graspy_core::quality::closing::validate_grasps(&grasps)?;
        noise.validate()?;
        if !(mu.is_finite() && mu >= 0.0) {
            return Err(Error::InvalidArgument(format!("mu must be finite and >= 0, got {mu}")));
        }
        let diagonal = {
            let (lo, hi) = inner.bounds();
            (hi - lo).length()
        };
        let frame = graspy_core::quality::grasp::ObjectFrame {
            center_of_mass: center,
            principal_axes: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            diagonal,
            // The robust quality does not weigh the load.
            mass: 0.0,
        };
        let scorer = graspy_core::quality::grasp::Scorer {
            mesh: &inner,
            hand: &hand,
            frame,
            model,
            mu,
            weights: graspy_core::plan::Weights::default(),
        };
        Ok(graspy_core::quality::robust::robust_many(&scorer, &grasps, &noise))
    })?;
    let dict = PyDict::new(py);
    dict.set_item("probability_force_closure", out.iter().map(|q| q.probability_force_closure).collect::<Vec<_>>().into_pyarray(py))?;
    dict.set_item("mean_epsilon", out.iter().map(|q| q.mean_epsilon).collect::<Vec<_>>().into_pyarray(py))?;
    dict.set_item("epsilon_p10", out.iter().map(|q| q.epsilon_p10).collect::<Vec<_>>().into_pyarray(py))?;
    Ok(dict)
}

/// The robust quality's default noise (the core's `RobustNoise::default`), by name.
#[pyfunction]
fn robust_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let n = graspy_core::quality::robust::RobustNoise::default();
    let dict = PyDict::new(py);
    dict.set_item("samples", n.samples)?;
    dict.set_item("translation", n.translation)?;
    dict.set_item("rotation", n.rotation)?;
    dict.set_item("friction", n.friction)?;
    dict.set_item("center_of_mass", n.center_of_mass)?;
    dict.set_item("seed", n.seed)?;
    Ok(dict)
}

fn weight_overrides(weights_json: Option<&str>) -> PyResult<Vec<(String, f64)>> {
    match weights_json {
        Some(text) => Ok(serde_json::from_str::<std::collections::BTreeMap<String, f64>>(text)
            .map_err(|e| InputError::new_err(format!("weights: {e}")))?
            .into_iter()
            .collect()),
        None => Ok(Vec::new()),
    }
}

fn poses_from(poses: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<graspy_core::quality::closing::Pose>> {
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

/// The fingers of a hand kind opened to `width`, (f, 6) rows of open position and closing
/// direction in the gripper frame.
#[pyfunction]
fn hand_fingers<'py>(py: Python<'py>, hand_json: &str, width: f64) -> PyResult<Bound<'py, PyArray2<f64>>> {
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
fn hand_boxes<'py>(py: Python<'py>, hand_json: &str, opening: f64, spread: f64) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let hand = hand_from_canonical_json(hand_json)?;
    if !(opening.is_finite() && opening >= 0.0 && spread.is_finite()) {
        return Err(InputError::new_err(format!("the opening must be a length >= 0 and the spread finite, got {opening} and {spread}")));
    }
    let placements = graspy_core::plan::geometry::finger_placements(&hand, opening, spread);
    let boxes = graspy_core::plan::geometry::hand_boxes_at(&hand, &placements, &vec![0.0; placements.len()]);
    let flat: Vec<f64> = boxes.iter().flat_map(|b| b.center.iter().chain(&b.half_extents).copied().chain([b.roll])).collect();
    Ok(Array2::from_shape_vec((boxes.len(), 7), flat).expect("shape").into_pyarray(py))
}

fn parry_vector(x: f64, y: f64, z: f64) -> graspy_core::mesh::Vector {
    graspy_core::mesh::Vector::new(x, y, z)
}

/// Seed 004's object wrench space of `mesh`: the pyramid-edge wrenches of `samples` seeded,
/// area-weighted surface points, (samples * edges, 6).
#[pyfunction]
#[pyo3(signature = (mesh, center, torque_radius, mu=0.5, edges=8, samples=300, seed=0))]
fn object_wrench_space<'py>(
    py: Python<'py>,
    mesh: &PyMesh,
    center: [f64; 3],
    torque_radius: f64,
    mu: f64,
    edges: usize,
    samples: usize,
    seed: u64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let model = WrenchModel { center, torque_radius, edges, torsion: 0.0 };
    let inner = mesh.inner.clone();
    let flat = detached(py, move || {
        quality::validate_model(&model)?;
        if !(mu.is_finite() && mu >= 0.0) {
            return Err(Error::InvalidArgument(format!("mu must be finite and >= 0, got {mu}")));
        }
        Ok(quality::ows::object_wrench_space(&inner, &model, mu, samples, seed).concat())
    })?;
    Ok(Array2::from_shape_vec((flat.len() / 6, 6), flat).expect("shape").into_pyarray(py))
}

/// GraspIt!'s default torque radius: the largest distance from `center` to a vertex of `mesh`.
#[pyfunction]
fn torque_radius(mesh: &PyMesh, center: [f64; 3]) -> f64 {
    graspy_core::quality::default_torque_radius(mesh.inner.vertices(), center)
}

/// Names of the built-in hands.
#[pyfunction]
fn hand_presets() -> Vec<&'static str> {
    graspy_core::hand::PRESETS.iter().map(|(n, _)| *n).collect()
}

/// Validates a hand and returns it as canonical JSON. `text` is the file's content (None for a
/// preset name) and `format` is "toml" or "json".
#[pyfunction]
#[pyo3(signature = (source, text=None, format="toml"))]
fn hand_json(source: &str, text: Option<&str>, format: &str) -> PyResult<String> {
    let hand = match (text, format) {
        (None, _) => Hand::preset(source),
        (Some(t), "toml") => Hand::from_toml(source, t),
        (Some(t), "json") => Hand::from_json(source, t),
        (Some(_), other) => return Err(InputError::new_err(format!("unknown hand file format '{other}'"))),
    }
    .map_err(to_py_err)?;
    serde_json::to_string(&hand).map_err(json_err)
}

fn hand_from_canonical_json(text: &str) -> PyResult<Hand> {
    Hand::from_json("hand", text).map_err(to_py_err)
}

/// Mass properties as JSON text.
#[pyfunction]
fn mass_properties_json(py: Python<'_>, mesh: &PyMesh, density: f64) -> PyResult<String> {
    let inner = mesh.inner.clone();
    let (props, warnings) = detached(py, move || graspy_core::mass::mass_properties(&inner, density))?;
    serde_json::to_string(&serde_json::json!({ "mass_properties": props, "warnings": warnings })).map_err(json_err)
}

/// The full analysis of a mesh as JSON text (schema `graspy.analysis`).
#[pyfunction]
#[pyo3(signature = (mesh, hand_json, density, hand_size=None, hand_spread=None, sos_ks=1.0,
                    support_normal=[0.0, 0.0, 1.0], top_reachable=true, deformable=false,
                    deformation_allowed=false, non_convexity_threshold=0.1))]
#[allow(clippy::too_many_arguments)]
fn analyze_json(
    py: Python<'_>,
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
) -> PyResult<String> {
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
    serde_json::to_string(&analysis).map_err(json_err)
}

/// SOS and AOS responses (seed 000 eqs. 6.5 and 6.10) for rows of descending extents in metres:
/// (n, 3) in, (n, 2) out.
#[pyfunction]
#[pyo3(signature = (extents, hand_size=0.15, sos_ks=1.0))]
fn cip_responses<'py>(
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

fn rows3(name: &str, a: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<[f64; 3]>> {
    let v = a.as_array();
    if v.ncols() != 3 {
        return Err(InputError::new_err(format!("{name} must have 3 columns, got shape {:?}", v.shape())));
    }
    Ok(v.rows().into_iter().map(|r| [r[0], r[1], r[2]]).collect())
}

/// Wrench-space quality of many grasps with the same number of contacts. `points`, `normals`
/// (and `tangents`) are (grasps * contacts, 3); `mu` has 1 or grasps * contacts values.
/// Returns a dict of numpy arrays: rank, force_closure, epsilon, volume, epsilon_linf.
#[pyfunction]
#[pyo3(signature = (points, normals, mu, contacts_per_grasp, center, torque_radius, edges=8, torsion=0.0, tangents=None, linf=false, volume=true, ows=None, contact_torsion=None))]
#[allow(clippy::too_many_arguments)]
fn quality_batch<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    normals: PyReadonlyArray2<'py, f64>,
    mu: PyReadonlyArray1<'py, f64>,
    contacts_per_grasp: usize,
    center: [f64; 3],
    torque_radius: f64,
    edges: usize,
    torsion: f64,
    tangents: Option<PyReadonlyArray2<'py, f64>>,
    linf: bool,
    volume: bool,
    ows: Option<PyReadonlyArray2<'py, f64>>,
    contact_torsion: Option<PyReadonlyArray1<'py, f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    let contact_torsion: Option<Vec<f64>> = contact_torsion.map(|t| t.as_array().iter().copied().collect());
    let ows: Option<Vec<[f64; 6]>> = match ows {
        Some(o) => {
            let a = o.as_array();
            if a.ncols() != 6 {
                return Err(InputError::new_err(format!("the object wrench space must be (m, 6), got {:?}", a.shape())));
            }
            Some(a.rows().into_iter().map(|r| [r[0], r[1], r[2], r[3], r[4], r[5]]).collect())
        }
        None => None,
    };
    let points = rows3("contacts", &points)?;
    let normals = rows3("normals", &normals)?;
    let tangents = tangents.map(|t| rows3("tangents", &t)).transpose()?;
    let mu: Vec<f64> = mu.as_array().iter().copied().collect();
    let options = BatchOptions { model: WrenchModel { center, torque_radius, edges, torsion }, volume, linf };
    let out = detached(py, move || {
        let input = BatchInput {
            points: &points,
            normals: &normals,
            tangents: tangents.as_deref(),
            mu: &mu,
            torsion: contact_torsion.as_deref(),
            contacts_per_grasp,
        };
        quality::evaluate_batch(&input, &options, ows.as_deref())
    })?;
    let dict = PyDict::new(py);
    dict.set_item("rank", out.rank.into_pyarray(py))?;
    dict.set_item("force_closure", out.force_closure.into_pyarray(py))?;
    dict.set_item("epsilon", out.epsilon.into_pyarray(py))?;
    dict.set_item("volume", out.volume.into_pyarray(py))?;
    dict.set_item("epsilon_linf", out.epsilon_linf.into_pyarray(py))?;
    dict.set_item("simox_quality", out.simox_quality.into_pyarray(py))?;
    Ok(dict)
}

/// The primitive wrenches of one grasp, (contacts * edges [* 2 with torsion], 6).
#[pyfunction]
#[pyo3(signature = (points, normals, mu, center, torque_radius, edges=8, torsion=0.0, tangents=None))]
#[allow(clippy::too_many_arguments)]
fn primitive_wrenches<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    normals: PyReadonlyArray2<'py, f64>,
    mu: PyReadonlyArray1<'py, f64>,
    center: [f64; 3],
    torque_radius: f64,
    edges: usize,
    torsion: f64,
    tangents: Option<PyReadonlyArray2<'py, f64>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let points = rows3("contacts", &points)?;
    let normals = rows3("normals", &normals)?;
    let tangents = tangents.map(|t| rows3("tangents", &t)).transpose()?;
    let mu: Vec<f64> = mu.as_array().iter().copied().collect();
    let model = WrenchModel { center, torque_radius, edges, torsion };
    let flat = detached(py, move || {
        quality::validate_model(&model)?;
        let input = BatchInput {
            contacts_per_grasp: points.len().max(1),
            points: &points,
            normals: &normals,
            tangents: tangents.as_deref(),
            mu: &mu,
            torsion: None,
        };
        let contacts = quality::batch_contacts(&input)?;
        Ok(quality::contact::primitive_wrenches(&contacts, &model).concat())
    })?;
    Ok(Array2::from_shape_vec((flat.len() / 6, 6), flat).expect("shape").into_pyarray(py))
}

/// Seed 000 visual criteria per grasp: (com_distance (n,), axis_alignment (n,)) for `contacts`
/// (n * c, 3) rows with `contacts_per_grasp` c, a centre of mass and principal axes (3, 3 rows).
#[pyfunction]
fn visual_criteria<'py>(
    py: Python<'py>,
    contacts: PyReadonlyArray2<'py, f64>,
    contacts_per_grasp: usize,
    com: [f64; 3],
    axes: PyReadonlyArray2<'py, f64>,
) -> PyResult<(Bound<'py, numpy::PyArray1<f64>>, Bound<'py, numpy::PyArray1<f64>>)> {
    let points = rows3("contacts", &contacts)?;
    let axes = rows3("axes", &axes)?;
    if axes.len() != 3 || contacts_per_grasp == 0 || points.len() % contacts_per_grasp != 0 {
        return Err(InputError::new_err("axes must be (3, 3) and contacts (grasps * contacts, 3)"));
    }
    let axes = [axes[0], axes[1], axes[2]];
    let (d, a): (Vec<f64>, Vec<f64>) = points
        .chunks(contacts_per_grasp)
        .map(|g| (graspy_core::quality::criteria::com_distance(g, com), graspy_core::quality::criteria::axis_alignment(g, &axes)))
        .unzip();
    Ok((d.into_pyarray(py), a.into_pyarray(py)))
}

fn flat_pose(p: &graspy_core::quality::closing::Pose) -> [f64; 16] {
    let mut out = [0.0; 16];
    for i in 0..4 {
        for j in 0..4 {
            out[4 * i + j] = p[i][j];
        }
    }
    out
}

fn perturbation_arrays<'py>(
    py: Python<'py>,
    list: Vec<graspy_core::quality::robustness::Perturbation>,
) -> (Bound<'py, PyArray2<f64>>, Bound<'py, numpy::PyArray1<f64>>, Bound<'py, numpy::PyArray1<f64>>) {
    let n = list.len();
    let deltas: Vec<f64> = list.iter().flat_map(|p| flat_pose(&p.delta)).collect();
    let ep: Vec<f64> = list.iter().map(|p| p.position_error).collect();
    let eo: Vec<f64> = list.iter().map(|p| p.orientation_error).collect();
    (Array2::from_shape_vec((n, 16), deltas).expect("shape").into_pyarray(py), ep.into_pyarray(py), eo.into_pyarray(py))
}

fn perturb_kind(kind: &str) -> PyResult<graspy_core::quality::robustness::PerturbKind> {
    graspy_core::quality::robustness::PerturbKind::parse(kind)
        .ok_or_else(|| InputError::new_err(format!("unknown perturbation '{kind}' (position, orientation or both)")))
}

/// Seeded pose errors of the noise model (seed 004 section 3.2): (deltas (n, 16), e_p (n,),
/// e_o (n,)).
#[pyfunction]
#[allow(clippy::type_complexity)]
fn sample_perturbations<'py>(
    py: Python<'py>,
    n: usize,
    position_sigma: f64,
    rotation_sigma: f64,
    kind: &str,
    center: [f64; 3],
    diagonal: f64,
    seed: u64,
) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, numpy::PyArray1<f64>>, Bound<'py, numpy::PyArray1<f64>>)> {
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
    Ok(perturbation_arrays(py, list))
}

/// Pose errors from (truth, estimate) pairs, each (n, 16): (deltas, e_p, e_o).
#[pyfunction]
#[allow(clippy::type_complexity)]
fn perturbations_from_pairs<'py>(
    py: Python<'py>,
    truth: PyReadonlyArray2<'py, f64>,
    estimate: PyReadonlyArray2<'py, f64>,
    kind: &str,
    diagonal: f64,
) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, numpy::PyArray1<f64>>, Bound<'py, numpy::PyArray1<f64>>)> {
    let kind = perturb_kind(kind)?;
    let (t, e) = (poses_from(&truth)?, poses_from(&estimate)?);
    if t.len() != e.len() {
        return Err(InputError::new_err("truth and estimate must pair up"));
    }
    let pairs: Vec<_> = t.into_iter().zip(e).collect();
    Ok(perturbation_arrays(py, graspy_core::quality::robustness::perturbations_from_pairs(&pairs, kind, diagonal)))
}

/// delta_i @ pose for each delta (n, 16) and one pose (16,): (n, 16).
#[pyfunction]
fn compose_poses<'py>(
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

fn convention_of(name: &str) -> PyResult<graspy_core::quality::convention::Convention> {
    graspy_core::quality::convention::Convention::parse(name)
        .ok_or_else(|| InputError::new_err(format!("unknown convention '{name}' (graspy, graspit, dexnet or simox)")))
}

/// The torque radius a convention uses by default for `mesh` about `center`: graspy and GraspIt!
/// the largest vertex distance; Dex-Net the median of the bounding box's maximum corner; Simox
/// half the bounding box's largest extent.
#[pyfunction]
fn convention_torque_radius(mesh: &PyMesh, center: [f64; 3], convention: &str) -> PyResult<f64> {
    use graspy_core::quality::convention::{dexnet_default_torque_radius, Convention};
    let (lo, hi) = mesh.inner.bounds();
    Ok(match convention_of(convention)? {
        Convention::Graspy | Convention::GraspIt => graspy_core::quality::default_torque_radius(mesh.inner.vertices(), center),
        Convention::DexNet => dexnet_default_torque_radius(hi.to_array()),
        Convention::Simox => 0.5 * (hi - lo).max_element(),
    })
}

/// Simox's minOffset of its object wrench space (triangle centroids, at most `samples`).
#[pyfunction]
#[pyo3(signature = (mesh, center, largest_extent, edges=8, samples=300, seed=0))]
fn simox_ows_min_offset(
    py: Python<'_>,
    mesh: &PyMesh,
    center: [f64; 3],
    largest_extent: f64,
    edges: usize,
    samples: usize,
    seed: u64,
) -> PyResult<f64> {
    let inner = mesh.inner.clone();
    detached(py, move || {
        let ows = graspy_core::quality::convention::simox_object_wrench_space(&inner, center, largest_extent, edges, samples, seed);
        Ok(graspy_core::quality::convention::simox_min_offset(&ows))
    })
}

/// Dex-Net's tangent t1 for each inward normal (n, 3).
#[pyfunction]
fn dexnet_tangents<'py>(py: Python<'py>, normals: PyReadonlyArray2<'py, f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let n = rows3("normals", &normals)?;
    let flat: Vec<f64> = n.iter().flat_map(|v| graspy_core::quality::convention::dexnet_tangent(*v)).collect();
    Ok(Array2::from_shape_vec((n.len(), 3), flat).expect("shape").into_pyarray(py))
}

/// Grasps scored in a peer's convention: dict of rank, force_closure, epsilon, volume, quality.
#[pyfunction]
#[pyo3(signature = (points, normals, mu, contacts_per_grasp, center, torque_radius, convention, edges=8, tangents=None, simox_ows_min_offset=f64::NAN))]
#[allow(clippy::too_many_arguments)]
fn convention_batch<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    normals: PyReadonlyArray2<'py, f64>,
    mu: PyReadonlyArray1<'py, f64>,
    contacts_per_grasp: usize,
    center: [f64; 3],
    torque_radius: f64,
    convention: &str,
    edges: usize,
    tangents: Option<PyReadonlyArray2<'py, f64>>,
    simox_ows_min_offset: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let convention = convention_of(convention)?;
    let points = rows3("contacts", &points)?;
    let normals = rows3("normals", &normals)?;
    let tangents = tangents.map(|t| rows3("tangents", &t)).transpose()?;
    let mu: Vec<f64> = mu.as_array().iter().copied().collect();
    let model = WrenchModel { center, torque_radius, edges, torsion: 0.0 };
    let out = detached(py, move || {
        let input =
            BatchInput { points: &points, normals: &normals, tangents: tangents.as_deref(), mu: &mu, torsion: None, contacts_per_grasp };
        quality::evaluate_convention_batch(&input, &model, convention, simox_ows_min_offset)
    })?;
    let dict = PyDict::new(py);
    dict.set_item("rank", out.iter().map(|q| q.rank as u8).collect::<Vec<_>>().into_pyarray(py))?;
    dict.set_item("force_closure", out.iter().map(|q| q.force_closure).collect::<Vec<_>>().into_pyarray(py))?;
    dict.set_item("epsilon", out.iter().map(|q| q.epsilon).collect::<Vec<_>>().into_pyarray(py))?;
    dict.set_item("volume", out.iter().map(|q| q.volume).collect::<Vec<_>>().into_pyarray(py))?;
    dict.set_item("quality", out.iter().map(|q| q.quality).collect::<Vec<_>>().into_pyarray(py))?;
    Ok(dict)
}

fn quat_xyzw(pose: &graspy_core::quality::closing::Pose) -> [f64; 4] {
    let m = graspy_core::mesh::Matrix::from_cols_array(&[
        pose[0][0], pose[1][0], pose[2][0], pose[0][1], pose[1][1], pose[2][1], pose[0][2], pose[1][2], pose[2][2],
    ]);
    let q = graspy_core::mesh::Quat::from_mat3(&m).normalize();
    // One of the two equal quaternions, with w >= 0 so that output is deterministic.
    let s = if q.w < 0.0 { -1.0 } else { 1.0 };
    [s * q.x + 0.0, s * q.y + 0.0, s * q.z + 0.0, s * q.w + 0.0]
}

/// Plans grasps on `mesh` for a hand: returns the planned grasps and statistics as JSON text.
#[pyfunction]
#[pyo3(signature = (mesh, hand_json, analysis_options_json, samples=2000, rotations=4, mu=0.5, cone_edges=8, torsion=0.0, seed=0, top=20, torque_radius=None, weights_json=None, progress=None, diverse=0.001))]
#[allow(clippy::too_many_arguments)]
fn plan_json(
    py: Python<'_>,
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
) -> PyResult<String> {
    let hand = hand_from_canonical_json(hand_json)?;
    let a: serde_json::Value = serde_json::from_str(analysis_options_json).map_err(|e| InputError::new_err(e.to_string()))?;
    let mut options = AnalyzeOptions::new(hand.clone());
    let get = |k: &str| a.get(k).cloned().unwrap_or(serde_json::Value::Null);
    if let Some(d) = get("density").as_f64() {
        options.density = d;
    }
    options.hand_size = get("hand_size").as_f64();
    options.hand_spread = get("hand_spread").as_f64();
    if let Some(k) = get("sos_ks").as_f64() {
        options.sos_ks = k;
    }
    if let Some(n) = get("support_normal").as_array() {
        if n.len() == 3 {
            options.support_normal = [n[0].as_f64().unwrap_or(0.0), n[1].as_f64().unwrap_or(0.0), n[2].as_f64().unwrap_or(1.0)];
        }
    }
    if let Some(b) = get("top_reachable").as_bool() {
        options.top_reachable = b;
    }
    if let Some(b) = get("deformable").as_bool() {
        options.deformable = b;
    }
    if let Some(b) = get("deformation_allowed").as_bool() {
        options.deformation_allowed = b;
    }
    let overrides = weight_overrides(weights_json)?;
    let weights = hand.weights.unwrap_or_default().with_overrides(&overrides).map_err(to_py_err)?;
    let inner = mesh.inner.clone();
    let units = mesh.units;
    let counter = graspy_core::plan::Progress::default();
    let counter_ref = &counter;
    let work = move || {
        for (name, v) in [("mu", mu), ("torsion", torsion)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::InvalidArgument(format!("{name} must be finite and >= 0, got {v}")));
            }
        }
        if cone_edges < 3 {
            return Err(Error::InvalidArgument(format!("the friction pyramid needs at least 3 edges, got {cone_edges}")));
        }
        if !(diverse.is_finite() && diverse >= 0.0) {
            return Err(Error::InvalidArgument(format!("the diversity distance must be a length >= 0, got {diverse}")));
        }
        let analysis = graspy_core::plan::analyze_while_indexing(&inner, units, &options)?;
        let r = match torque_radius {
            Some(r) if r.is_finite() && r > 0.0 => r,
            Some(r) => return Err(Error::InvalidArgument(format!("the torque radius must be a positive length, got {r}"))),
            None => graspy_core::quality::default_torque_radius(inner.vertices(), analysis.center_of_mass),
        };
        let plan_options =
            graspy_core::plan::PlanOptions { samples, rotations, mu, cone_edges, torsion, seed, weights, top, torque_radius: r, diverse };
        let (grasps, stats) = graspy_core::plan::plan(&inner, &analysis, &hand, &plan_options, Some(counter_ref));
        Ok((analysis, grasps, stats, r, weights))
    };
    let out = match &progress {
        None => detached(py, work)?,
        Some(callback) => detached_with_progress(
            py,
            &counter.cancel,
            |_| {
                use std::sync::atomic::Ordering;
                callback.call1((counter.done.load(Ordering::Relaxed), counter.total.load(Ordering::Relaxed))).map(|_| ())
            },
            work,
        )?,
    };
    let (analysis, grasps, stats, r, weights) = out;
    let grasps_json: Vec<serde_json::Value> = grasps
        .iter()
        .map(|g| {
            let p = &g.candidate.pose;
            serde_json::json!({
                "T_object_gripper": p,
                "position": [p[0][3], p[1][3], p[2][3]],
                "quat_xyzw": quat_xyzw(p),
                "approach_axis": [p[0][0], p[1][0], p[2][0]],
                "closing_axis": [p[0][1], p[1][1], p[2][1]],
                "width": g.candidate.width,
                "contact_span": g.contact_span,
                "contacts": g.contacts.iter().map(|c| c.point).collect::<Vec<_>>(),
                "normals": g.contacts.iter().map(|c| c.inward_normal).collect::<Vec<_>>(),
                "pads": g.contacts.iter().map(|c| serde_json::json!({
                    "position": c.pad_position, "patch_area": c.patch_area, "on_edge": c.on_edge, "travel": c.travel,
                })).collect::<Vec<_>>(),
                "strategy": g.candidate.strategy,
                "uses_support": g.candidate.uses_support,
                "finger_spread": g.candidate.spread,
                "press": g.candidate.press,
                "via_posture": {"T_object_gripper": g.via_posture, "distance": g.via_distance},
                "scores": g.scores,
            })
        })
        .collect();
    serde_json::to_string(&serde_json::json!({
        "grasps": grasps_json,
        "stats": stats,
        "torque_radius": r,
        "center_of_mass": analysis.center_of_mass,
        "shape_class": analysis.shape_class,
        "strategy": analysis.support.strategy,
        "weights": weights,
    }))
    .map_err(json_err)
}

fn rows2(name: &str, a: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<[f64; 2]>> {
    let v = a.as_array();
    if v.ncols() != 2 {
        return Err(InputError::new_err(format!("{name} must have 2 columns, got shape {:?}", v.shape())));
    }
    Ok(v.rows().into_iter().map(|r| [r[0], r[1]]).collect())
}

fn array2<T: numpy::Element>(py: Python<'_>, rows: usize, cols: usize, flat: Vec<T>) -> Bound<'_, PyArray2<T>> {
    Array2::from_shape_vec((rows, cols), flat).expect("shape").into_pyarray(py)
}

type Section<'py> = (Bound<'py, PyArray2<f64>>, usize, [f64; 3], [f64; 3], [f64; 3], f64, f64, f64);

/// Seed 001: the cross-section of `mesh` parallel to the support plane (unit `normal`) at
/// `fraction` of its height: (points (k, 2) counter-clockwise, loops found, u, w, normal, base,
/// cut and top heights).
#[pyfunction]
fn cops_section<'py>(py: Python<'py>, mesh: &PyMesh, normal: [f64; 3], fraction: f64) -> PyResult<Section<'py>> {
    let inner = mesh.inner.clone();
    let s = detached(py, move || graspy_core::cops::mesh_section(&inner, normal, fraction))?;
    let k = s.points.len();
    Ok((array2(py, k, 2, s.points.concat()), s.loops, s.u, s.w, s.normal, s.base, s.cut, s.top))
}

type PreparedContour<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>, f64, [f64; 2], bool, f64);

/// Seed 001: a closed contour checked, oriented counter-clockwise, resampled to `count` points
/// (0: kept) with inward normals: (points, normals, area, barycenter, reversed, perimeter).
#[pyfunction]
#[pyo3(signature = (points, count, normals=None))]
fn cops_prepare<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    count: usize,
    normals: Option<PyReadonlyArray2<'py, f64>>,
) -> PyResult<PreparedContour<'py>> {
    let p = rows2("points", &points)?;
    let n = normals.as_ref().map(|n| rows2("normals", n)).transpose()?;
    let prepared = detached(py, move || graspy_core::cops::prepare(&p, count, n.as_deref()).map_err(Error::InvalidArgument))?;
    let k = prepared.contour.len();
    Ok((
        array2(py, k, 2, prepared.contour.points.concat()),
        array2(py, k, 2, prepared.contour.normals.concat()),
        prepared.area,
        prepared.barycenter,
        prepared.reversed,
        prepared.perimeter,
    ))
}

fn cops_inputs(
    points: &PyReadonlyArray2<'_, f64>,
    normals: &PyReadonlyArray2<'_, f64>,
    setup: (f64, f64, [f64; 2], [f64; 2]),
    rules_json: &str,
) -> PyResult<(graspy_core::cops::Contour, graspy_core::cops::Setup, graspy_core::cops::Rules)> {
    let p = rows2("points", points)?;
    let n = rows2("normals", normals)?;
    if p.len() != n.len() || p.len() < 3 {
        return Err(InputError::new_err(format!("need at least 3 points with one normal each, got {} and {}", p.len(), n.len())));
    }
    let (nga, mass, barycenter, start) = setup;
    let finite = [nga, mass, barycenter[0], barycenter[1], start[0], start[1]].iter().all(|v| v.is_finite());
    if !finite || mass < 0.0 {
        return Err(InputError::new_err("the NGA, mass (>= 0), barycenter and start must be finite"));
    }
    let rules = graspy_core::cops::Rules::from_json(rules_json).map_err(to_py_err)?;
    Ok((graspy_core::cops::Contour::new(p, n), graspy_core::cops::Setup { nga, mass, barycenter, start }, rules))
}

/// Seed 001 eqs. (1), (11), (12): the N x N penalty map (thumb at row i, index finger at column
/// j; +inf on the diagonal) for the contour's points and inward normals.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn cops_map<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    normals: PyReadonlyArray2<'py, f64>,
    nga: f64,
    mass: f64,
    barycenter: [f64; 2],
    start: [f64; 2],
    rules_json: &str,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (c, s, rules) = cops_inputs(&points, &normals, (nga, mass, barycenter, start), rules_json)?;
    let n = c.len();
    let map = detached(py, move || graspy_core::cops::try_penalty_map(&c, &s, &rules))?;
    Ok(array2(py, n, n, map))
}

/// The SIMD width the penalty map's kernel runs with on this CPU: "avx512" or "avx2".
#[pyfunction]
fn cops_kernel_width() -> &'static str {
    graspy_core::kernel_width().name()
}

type TermsOut<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>);

/// The four deviations (gamma, alpha, tau, lambda) and the penalties (the four and their sum)
/// of the grasps `pairs` (k, 2: thumb index, finger index).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn cops_terms<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    normals: PyReadonlyArray2<'py, f64>,
    nga: f64,
    mass: f64,
    barycenter: [f64; 2],
    start: [f64; 2],
    rules_json: &str,
    pairs: PyReadonlyArray2<'py, i64>,
) -> PyResult<TermsOut<'py>> {
    let (c, s, rules) = cops_inputs(&points, &normals, (nga, mass, barycenter, start), rules_json)?;
    let pairs = index_pairs(&pairs, c.len())?;
    let mut terms = Vec::with_capacity(4 * pairs.len());
    let mut penalties = Vec::with_capacity(5 * pairs.len());
    for &(i, j) in &pairs {
        let t = graspy_core::cops::terms(&c, &s, i, j);
        let p = graspy_core::cops::penalties(&t, &rules);
        terms.extend([t.gamma, t.alpha, t.tau, t.lambda]);
        penalties.extend([p.gamma, p.alpha, p.tau, p.lambda, p.total]);
    }
    Ok((array2(py, pairs.len(), 4, terms), array2(py, pairs.len(), 5, penalties)))
}

fn index_pairs(pairs: &PyReadonlyArray2<'_, i64>, n: usize) -> PyResult<Vec<(usize, usize)>> {
    let v = pairs.as_array();
    if v.ncols() != 2 {
        return Err(InputError::new_err(format!("pairs must have 2 columns, got shape {:?}", v.shape())));
    }
    v.rows()
        .into_iter()
        .map(|r| {
            let (i, j) = (r[0], r[1]);
            if i < 0 || j < 0 || i as usize >= n || j as usize >= n || i == j {
                Err(InputError::new_err(format!("grasp ({i}, {j}) is not two different points of the {n}")))
            } else {
                Ok((i as usize, j as usize))
            }
        })
        .collect()
}

/// The map's entries without a copy when it is C-contiguous (as `cops_map` returns it), else a
/// copy: a map is the largest thing graspy holds.
fn square_map<'a>(map: &'a PyReadonlyArray2<'_, f64>) -> PyResult<(std::borrow::Cow<'a, [f64]>, usize)> {
    let v = map.as_array();
    let n = v.nrows();
    if v.ncols() != n || n < 3 {
        return Err(InputError::new_err(format!("a penalty map must be square, N >= 3, got shape {:?}", v.shape())));
    }
    Ok(match map.as_slice() {
        Ok(slice) => (std::borrow::Cow::Borrowed(slice), n),
        Err(_) => (std::borrow::Cow::Owned(v.iter().copied().collect()), n),
    })
}

/// Local minima of a penalty map on the torus, best first, at most `count`: (k, 2) index pairs.
#[pyfunction]
fn cops_local_minima<'py>(
    py: Python<'py>,
    map: PyReadonlyArray2<'py, f64>,
    count: usize,
    separation: usize,
) -> PyResult<Bound<'py, PyArray2<i64>>> {
    let (m, n) = square_map(&map)?;
    let found = detached(py, || Ok(graspy_core::cops::local_minima(&m, n, count, separation)))?;
    let flat: Vec<i64> = found.iter().flat_map(|&(i, j)| [i as i64, j as i64]).collect();
    Ok(array2(py, found.len(), 2, flat))
}

/// Seed 001's quality index of each grasp `pairs` on the map: % of grasps with a higher penalty.
#[pyfunction]
fn cops_quality_index<'py>(
    py: Python<'py>,
    map: PyReadonlyArray2<'py, f64>,
    pairs: PyReadonlyArray2<'py, i64>,
) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
    let (m, n) = square_map(&map)?;
    let pairs = index_pairs(&pairs, n)?;
    let q = detached(py, || Ok(pairs.iter().map(|&(i, j)| graspy_core::cops::quality_index(&m, n, i, j)).collect::<Vec<f64>>()))?;
    Ok(q.into_pyarray(py))
}

// ---- seed 002: three-finger planar features and KNN reliability ----

use graspy_core::reliability::features::{self as planar, Infeasible, Outline, PlanarPose, Sampling, FEATURES};
use graspy_core::reliability::knn::{self, ErrorTable, Experience, NCLASS};

fn planar_hand(hand_json: &str) -> PyResult<graspy_core::hand::PlanarHand> {
    let hand = hand_from_canonical_json(hand_json)?;
    hand.planar.ok_or_else(|| HandError::new_err(format!("{}: the hand has no 'planar' section (seed 002's planar model)", hand.name)))
}

fn outline_of(points: &PyReadonlyArray2<'_, f64>) -> PyResult<Outline> {
    let pts = rows2("points", points)?;
    graspy_core::cops::contour::check_simple(&pts).map_err(InputError::new_err)?;
    Ok(Outline::new(pts))
}

fn poses_of(poses: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<PlanarPose>> {
    let v = poses.as_array();
    if v.ncols() != 4 {
        return Err(InputError::new_err(format!("poses must be (M, 4) rows x, y, angle, spread, got shape {:?}", v.shape())));
    }
    v.rows()
        .into_iter()
        .enumerate()
        .map(|(i, r)| {
            if r.iter().any(|x| !x.is_finite()) {
                Err(InputError::new_err(format!("pose {i} holds NaN or infinite values")))
            } else {
                Ok(PlanarPose { x: r[0], y: r[1], angle: r[2], spread: r[3] })
            }
        })
        .collect()
}

/// Seed 002: the area, centroid, principal extents (M_L, m_L) and major axis of a contour.
#[pyfunction]
fn planar_outline(points: PyReadonlyArray2<'_, f64>) -> PyResult<(f64, [f64; 2], f64, f64, [f64; 2])> {
    let o = outline_of(&points)?;
    Ok((o.area, o.centroid, o.major_length, o.minor_length, o.major_axis))
}

/// Seed 002 grid of candidate hand poses (M, 4: x, y, angle, spread) over a contour.
#[pyfunction]
fn planar_candidates<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    hand_json: &str,
    sampling: [usize; 4],
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let o = outline_of(&points)?;
    let hand = planar_hand(hand_json)?;
    let s = Sampling { angles: sampling[0], spreads: sampling[1], across: sampling[2], along: sampling[3] };
    let poses = detached(py, move || Ok(planar::candidate_poses(&o, &hand, &s)))?;
    let flat: Vec<f64> = poses.iter().flat_map(|p| [p.x, p.y, p.angle, p.spread]).collect();
    Ok(array2(py, poses.len(), 4, flat))
}

type PlanarOut<'py> = (Bound<'py, numpy::PyArray1<i8>>, Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>);

/// Seed 002 sections 2.1-2.2 for many poses on one contour: (status (M,): 0 a grasp, 1 a
/// fingertip starts inside, 2 a finger misses, 3 collinear contacts, 4 bad spread; features
/// (M, 9); descriptors (M, 34): contacts 6, forces 6, normals 6, extensions 3, real focus 2,
/// ideal focus 2, deviations 3, curvatures 3, contact arc lengths 3), NaN where no grasp.
#[pyfunction]
fn planar_evaluate<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    hand_json: &str,
    poses: PyReadonlyArray2<'py, f64>,
) -> PyResult<PlanarOut<'py>> {
    let o = outline_of(&points)?;
    let hand = planar_hand(hand_json)?;
    let poses = poses_of(&poses)?;
    let m = poses.len();
    let results = detached(py, move || Ok(planar::evaluate(&o, &hand, &poses)))?;
    const D: usize = 34;
    let mut status = Vec::with_capacity(m);
    let mut feats = vec![f64::NAN; m * FEATURES];
    let mut desc = vec![f64::NAN; m * D];
    for (i, r) in results.into_iter().enumerate() {
        match r {
            Ok((d, q)) => {
                status.push(0i8);
                feats[i * FEATURES..(i + 1) * FEATURES].copy_from_slice(&q);
                let row: Vec<f64> = d
                    .contacts
                    .iter()
                    .chain(&d.forces)
                    .chain(&d.normals)
                    .flatten()
                    .copied()
                    .chain(d.extensions)
                    .chain(d.real_focus)
                    .chain(d.ideal_focus)
                    .chain(d.deviations)
                    .chain(d.curvatures)
                    .chain(d.contact_arc)
                    .collect();
                desc[i * D..(i + 1) * D].copy_from_slice(&row);
            }
            Err(e) => status.push(match e {
                Infeasible::StartsInside => 1,
                Infeasible::Misses => 2,
                Infeasible::Degenerate => 3,
                Infeasible::BadSpread => 4,
            }),
        }
    }
    Ok((status.into_pyarray(py), array2(py, m, FEATURES, feats), array2(py, m, D, desc)))
}

fn table_of(name: &str) -> PyResult<ErrorTable> {
    knn::error_table(name)
        .ok_or_else(|| InputError::new_err(format!("unknown error table '{name}' (tables: {})", knn::TABLE_NAMES.join(", "))))
}

/// Seed 002 Table 2 `name` as a 5 x 5 array [predicted, real], classes A..E.
#[pyfunction]
fn error_table<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let t = table_of(name)?;
    Ok(array2(py, NCLASS, NCLASS, t.iter().flatten().copied().collect()))
}

fn matrix(name: &str, a: &PyReadonlyArray2<'_, f64>, dim: Option<usize>) -> PyResult<(Vec<f64>, usize)> {
    let v = a.as_array();
    if let Some(d) = dim {
        if v.ncols() != d {
            return Err(InputError::new_err(format!("{name} must have {d} columns, got shape {:?}", v.shape())));
        }
    }
    if v.iter().any(|x| !x.is_finite()) {
        return Err(InputError::new_err(format!("{name} holds NaN or infinite values")));
    }
    Ok((v.iter().copied().collect(), v.ncols()))
}

fn labels_of(labels: &PyReadonlyArray1<'_, u8>, n: usize) -> PyResult<Vec<u8>> {
    let l: Vec<u8> = labels.as_array().iter().copied().collect();
    if l.len() != n || l.iter().any(|&c| c as usize >= NCLASS) {
        return Err(InputError::new_err(format!("labels must be {n} class indices 0 (A) to 4 (E)")));
    }
    Ok(l)
}

fn scales_of(scales: &PyReadonlyArray1<'_, f64>, dim: usize) -> PyResult<Vec<f64>> {
    let s: Vec<f64> = scales.as_array().iter().copied().collect();
    if s.len() != dim || s.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
        return Err(InputError::new_err(format!("scales must be {dim} positive numbers")));
    }
    Ok(s)
}

fn groups_of(groups: &Option<PyReadonlyArray1<'_, i64>>, n: usize) -> PyResult<Option<Vec<i64>>> {
    groups
        .as_ref()
        .map(|g| {
            let g: Vec<i64> = g.as_array().iter().copied().collect();
            if g.len() != n {
                Err(InputError::new_err(format!("groups must have {n} entries, got {}", g.len())))
            } else {
                Ok(g)
            }
        })
        .transpose()
}

/// Seed 002 section 4.1: the class posteriors (m, 5) of `queries` from the K nearest of
/// `train` (scaled by `scales`), kernel 1 / (1 + d / T); a training sample of the query's own
/// group is skipped when groups are given.
#[pyfunction]
#[pyo3(signature = (train, labels, queries, scales, k, t, train_groups=None, query_groups=None))]
#[allow(clippy::too_many_arguments)]
fn knn_posteriors<'py>(
    py: Python<'py>,
    train: PyReadonlyArray2<'py, f64>,
    labels: PyReadonlyArray1<'py, u8>,
    queries: PyReadonlyArray2<'py, f64>,
    scales: PyReadonlyArray1<'py, f64>,
    k: usize,
    t: f64,
    train_groups: Option<PyReadonlyArray1<'py, i64>>,
    query_groups: Option<PyReadonlyArray1<'py, i64>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (x, dim) = matrix("train", &train, None)?;
    let (q, _) = matrix("queries", &queries, Some(dim))?;
    let n = x.len() / dim.max(1);
    let m = q.len() / dim.max(1);
    let l = labels_of(&labels, n)?;
    let s = scales_of(&scales, dim)?;
    let tg = groups_of(&train_groups, n)?;
    let qg = groups_of(&query_groups, m)?;
    if k == 0 || !(t.is_finite() && t > 0.0) {
        return Err(InputError::new_err(format!("K must be >= 1 and T > 0, got K = {k}, T = {t}")));
    }
    let p = detached(py, move || {
        let nb = knn::neighbours(&x, tg.as_deref(), &q, qg.as_deref(), dim, &s, k);
        Ok(knn::posteriors(&nb, &l, k, t))
    })?;
    Ok(array2(py, m, NCLASS, p.into_iter().flatten().collect()))
}

type Decisions<'py> = (Bound<'py, numpy::PyArray1<u8>>, Bound<'py, numpy::PyArray1<u8>>, Bound<'py, PyArray2<f64>>);

/// Seed 002 sections 4.1-4.2 decisions from posteriors (m, 5): the most probable class, the
/// class of least risk under `table`, and the risks (m, 5).
#[pyfunction]
fn knn_decide<'py>(py: Python<'py>, posteriors: PyReadonlyArray2<'py, f64>, table: &str) -> PyResult<Decisions<'py>> {
    let (p, _) = matrix("posteriors", &posteriors, Some(NCLASS))?;
    let table = table_of(table)?;
    let rows: Vec<[f64; NCLASS]> = p.chunks(NCLASS).map(|c| [c[0], c[1], c[2], c[3], c[4]]).collect();
    let most: Vec<u8> = rows.iter().map(knn::most_probable).collect();
    let least: Vec<u8> = rows.iter().map(|r| knn::least_risk(r, &table)).collect();
    let risks: Vec<f64> = rows.iter().flat_map(|r| knn::risks(r, &table)).collect();
    Ok((most.into_pyarray(py), least.into_pyarray(py), array2(py, rows.len(), NCLASS, risks)))
}

/// Seed 002 section 4.3: K and T of least leave-one-out error under `table`: (K, T, error).
#[pyfunction]
fn knn_choose(
    py: Python<'_>,
    features: PyReadonlyArray2<'_, f64>,
    labels: PyReadonlyArray1<'_, u8>,
    scales: PyReadonlyArray1<'_, f64>,
    ks: Vec<usize>,
    ts: Vec<f64>,
    table: &str,
) -> PyResult<(usize, f64, f64)> {
    let (x, dim) = matrix("features", &features, None)?;
    let n = x.len() / dim.max(1);
    let l = labels_of(&labels, n)?;
    let s = scales_of(&scales, dim)?;
    let table = table_of(table)?;
    if ks.is_empty() || ts.is_empty() || ks.contains(&0) || ts.iter().any(|t| !(t.is_finite() && *t > 0.0)) {
        return Err(InputError::new_err("the K grid must be integers >= 1 and the T grid positive numbers"));
    }
    if n < 2 {
        return Err(InputError::new_err("leave-one-out needs at least 2 samples"));
    }
    detached(py, move || {
        let groups: Vec<i64> = (0..n as i64).collect();
        let e = Experience { features: &x, labels: &l, groups: &groups, dim, scales: &s };
        Ok(knn::choose_k_t(&e, &ks, &ts, &table))
    })
}

/// Seed 002 section 4.3's size sensitivity: (sizes, tables, 2) mean and standard deviation of
/// the leave-one-grasp-out error with random training subsets of each size.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn knn_size_sensitivity<'py>(
    py: Python<'py>,
    features: PyReadonlyArray2<'py, f64>,
    labels: PyReadonlyArray1<'py, u8>,
    groups: PyReadonlyArray1<'py, i64>,
    scales: PyReadonlyArray1<'py, f64>,
    sizes: Vec<usize>,
    repeats: usize,
    seed: u64,
    k: usize,
    t: f64,
    tables: Vec<String>,
) -> PyResult<Bound<'py, numpy::PyArray3<f64>>> {
    let (x, dim) = matrix("features", &features, None)?;
    let n = x.len() / dim.max(1);
    let l = labels_of(&labels, n)?;
    let s = scales_of(&scales, dim)?;
    let g = groups_of(&Some(groups), n)?.unwrap_or_default();
    let tabs: Vec<ErrorTable> = tables.iter().map(|t| table_of(t)).collect::<PyResult<_>>()?;
    if k == 0 || !(t.is_finite() && t > 0.0) || repeats == 0 {
        return Err(InputError::new_err("K and repeats must be >= 1 and T > 0"));
    }
    let nt = tabs.len();
    let ns = sizes.len();
    let out = detached(py, move || {
        let e = Experience { features: &x, labels: &l, groups: &g, dim, scales: &s };
        Ok(knn::size_sensitivity(&e, &sizes, repeats, seed, k, t, &tabs))
    })?;
    let flat: Vec<f64> = out.into_iter().flatten().flat_map(|(m, sd)| [m, sd]).collect();
    Ok(numpy::ndarray::Array3::from_shape_vec((ns, nt, 2), flat).expect("shape").into_pyarray(py))
}

type Summary<'py> =
    (Bound<'py, numpy::PyArray1<f64>>, Bound<'py, PyArray2<f64>>, Bound<'py, numpy::PyArray1<f64>>, Bound<'py, numpy::PyArray1<f64>>, f64);

/// Seed 002 Tables 5 and 6 for predictions against real classes: (error types (5,), confusion
/// [predicted, real] (5, 5), the random baseline's error types from the real classes' priors
/// (5,), the priors (5,), and the mean error under `table`).
#[pyfunction]
fn knn_summary<'py>(
    py: Python<'py>,
    predicted: PyReadonlyArray1<'py, u8>,
    real: PyReadonlyArray1<'py, u8>,
    table: &str,
) -> PyResult<Summary<'py>> {
    let r: Vec<u8> = real.as_array().iter().copied().collect();
    let p = labels_of(&predicted, r.len())?;
    let r = labels_of(&real, r.len())?;
    let table = table_of(table)?;
    let priors = knn::priors(&r);
    let conf = knn::confusion(&p, &r);
    Ok((
        knn::error_types(&p, &r).to_vec().into_pyarray(py),
        array2(py, NCLASS, NCLASS, conf.iter().flatten().copied().collect()),
        knn::random_error_types(&priors).to_vec().into_pyarray(py),
        priors.to_vec().into_pyarray(py),
        knn::mean_error(&p, &r, &table),
    ))
}

// ---- reaching: seed 003 section 5.1 and seed 000 section 6.2.4.2 ----

use graspy_core::approach::{bezier, reach, tactile};

fn finite_rows3(name: &str, a: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<[f64; 3]>> {
    let rows = rows3(name, a)?;
    if rows.iter().flatten().any(|x| !x.is_finite()) {
        return Err(InputError::new_err(format!("{name} holds NaN or infinite values")));
    }
    Ok(rows)
}

fn control_of(a: &PyReadonlyArray2<'_, f64>) -> PyResult<bezier::Control> {
    let rows = finite_rows3("control points", a)?;
    if rows.len() != 4 {
        return Err(InputError::new_err(format!("a cubic Bezier curve has 4 control points, got {}", rows.len())));
    }
    Ok([rows[0], rows[1], rows[2], rows[3]])
}

fn control_array<'py>(py: Python<'py>, c: &bezier::Control) -> Bound<'py, PyArray2<f64>> {
    array2(py, 4, 3, c.iter().flatten().copied().collect())
}

/// Seed 003 eqs. (1)-(4): the least-squares cubic Bezier through `points` (n, 3) at their
/// cumulative chord-length parameters: (control points (4, 3), parameters (n,)).
#[pyfunction]
fn bezier_fit<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, numpy::PyArray1<f64>>)> {
    let pts = finite_rows3("waypoints", &points)?;
    let c = bezier::fit(&pts).map_err(|e| InputError::new_err(e.to_string()))?;
    Ok((control_array(py, &c), bezier::chord_parameters(&pts).into_pyarray(py)))
}

/// The least-squares cubic with its first two control points fixed (re-planning, seed 003).
#[pyfunction]
fn bezier_fit_fixed<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    c0: [f64; 3],
    c1: [f64; 3],
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let pts = finite_rows3("waypoints", &points)?;
    let c = bezier::fit_fixed_start(&pts, c0, c1).map_err(|e| InputError::new_err(e.to_string()))?;
    Ok(control_array(py, &c))
}

/// B(t, C) (seed 003 eq. 2) at each t: (m, 3).
#[pyfunction]
fn bezier_eval<'py>(
    py: Python<'py>,
    control: PyReadonlyArray2<'py, f64>,
    ts: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let c = control_of(&control)?;
    let t: Vec<f64> = ts.as_array().iter().copied().collect();
    let flat: Vec<f64> = t.iter().flat_map(|&t| bezier::eval(&c, t)).collect();
    Ok(array2(py, t.len(), 3, flat))
}

/// De Casteljau's split at t: the two halves' control points.
#[pyfunction]
fn bezier_split<'py>(
    py: Python<'py>,
    control: PyReadonlyArray2<'py, f64>,
    t: f64,
) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>)> {
    let c = control_of(&control)?;
    if !(0.0..=1.0).contains(&t) {
        return Err(InputError::new_err(format!("the split parameter must be in [0, 1], got {t}")));
    }
    let (a, b) = bezier::split(&c, t);
    Ok((control_array(py, &a), control_array(py, &b)))
}

/// The curve's length, m.
#[pyfunction]
fn bezier_length(control: PyReadonlyArray2<'_, f64>) -> PyResult<f64> {
    Ok(bezier::length(&control_of(&control)?))
}

/// Seed 003 eq. (5): the remaining duration after re-planning.
#[pyfunction]
fn bezier_duration(previous: f64, old_remaining: PyReadonlyArray2<'_, f64>, replanned: PyReadonlyArray2<'_, f64>) -> PyResult<f64> {
    Ok(bezier::updated_duration(previous, &control_of(&old_remaining)?, &control_of(&replanned)?))
}

/// Parameters t at which the curve's arc length is each fraction of its length.
#[pyfunction]
fn bezier_parameters_at<'py>(
    py: Python<'py>,
    control: PyReadonlyArray2<'py, f64>,
    fractions: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
    let c = control_of(&control)?;
    let f: Vec<f64> = fractions.as_array().iter().copied().collect();
    let out = detached(py, move || Ok(f.iter().map(|&x| bezier::parameter_at_length(&c, x)).collect::<Vec<f64>>()))?;
    Ok(out.into_pyarray(py))
}

/// Seed 000 eqs. (6.12), (6.13): (alpha, z) from extensions e1 (thumb), e2, e3.
#[pyfunction]
fn tactile_correction(extensions: [f64; 3], inter_finger: f64) -> PyResult<(f64, f64)> {
    if !(inter_finger.is_finite() && inter_finger > 0.0) || extensions.iter().any(|e| !e.is_finite()) {
        return Err(InputError::new_err("the extensions must be finite and the inter-finger distance positive"));
    }
    Ok(tactile::correction(extensions, inter_finger))
}

type Simulation<'py> = (Bound<'py, PyArray2<f64>>, String, i64);

/// Seed 000 section 6.2.4.2's correction loop on a planar object: (steps (k, 13): hand x, y,
/// angle, e1, e2, e3, alpha, z, corrected, object in hand x, y, angle, 0; outcome
/// "converged" | "not_converged" | "missed"; the finger that missed or -1).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn tactile_simulate<'py>(
    py: Python<'py>,
    polygon: PyReadonlyArray2<'py, f64>,
    object: [f64; 3],
    start: [f64; 3],
    inter_finger: f64,
    alpha_threshold: f64,
    z_threshold: f64,
    max_corrections: usize,
) -> PyResult<Simulation<'py>> {
    let poly = rows2("polygon", &polygon)?;
    graspy_core::cops::contour::check_simple(&poly).map_err(InputError::new_err)?;
    if !(inter_finger.is_finite() && inter_finger > 0.0) {
        return Err(InputError::new_err("the inter-finger distance must be positive"));
    }
    let o = tactile::Pose2 { x: object[0], y: object[1], angle: object[2] };
    let h = tactile::Pose2 { x: start[0], y: start[1], angle: start[2] };
    let (steps, outcome) = tactile::simulate(&poly, &o, &h, inter_finger, (alpha_threshold, z_threshold), max_corrections);
    let flat: Vec<f64> = steps
        .iter()
        .flat_map(|s| {
            [
                s.hand.x,
                s.hand.y,
                s.hand.angle,
                s.extensions[0],
                s.extensions[1],
                s.extensions[2],
                s.alpha,
                s.z,
                if s.corrected { 1.0 } else { 0.0 },
                s.object_in_hand.x,
                s.object_in_hand.y,
                s.object_in_hand.angle,
                0.0,
            ]
        })
        .collect();
    let (name, finger) = match outcome {
        tactile::Outcome::Converged => ("converged", -1),
        tactile::Outcome::NotConverged => ("not_converged", -1),
        tactile::Outcome::Missed(f) => ("missed", f as i64),
    };
    Ok((array2(py, steps.len(), 13, flat), name.to_string(), finger))
}

/// Seed 003's reachability map.
#[pyclass(name = "ReachMap", module = "graspy._core", frozen)]
struct PyReachMap {
    inner: Arc<reach::ReachMap>,
}

#[pymethods]
impl PyReachMap {
    /// A map from its arrays (as `bits` and `bins` return them).
    #[new]
    fn new(
        cells: usize,
        cell: f64,
        low: [f64; 3],
        bins: PyReadonlyArray2<'_, f64>,
        bits: PyReadonlyArray2<'_, u64>,
        samples: usize,
    ) -> PyResult<Self> {
        let b = finite_rows3("bins", &bins)?;
        let words = b.len().div_ceil(64);
        let v = bits.as_array();
        if b.is_empty() || b.len() > 4096 || cells > 400 {
            return Err(InputError::new_err(format!(
                "a reachability map has 1..4096 bins and 1..400 cells a side, got {} and {cells}",
                b.len()
            )));
        }
        if cells == 0 || !(cell.is_finite() && cell > 0.0) || v.nrows() != cells * cells * cells || v.ncols() != words {
            return Err(InputError::new_err(format!(
                "a reachability map of {cells}^3 cells and {} bins needs bits of shape ({}, {words}), got {:?}",
                b.len(),
                cells * cells * cells,
                v.shape()
            )));
        }
        let inner = reach::ReachMap { cells, cell, low, bins: b, words, bits: v.iter().copied().collect(), samples };
        Ok(PyReachMap { inner: Arc::new(inner) })
    }

    #[getter]
    fn cells(&self) -> usize {
        self.inner.cells
    }
    #[getter]
    fn cell(&self) -> f64 {
        self.inner.cell
    }
    #[getter]
    fn low(&self) -> [f64; 3] {
        self.inner.low
    }
    #[getter]
    fn samples(&self) -> usize {
        self.inner.samples
    }
    fn bins<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        array2(py, self.inner.bins.len(), 3, self.inner.bins.iter().flatten().copied().collect())
    }
    fn bits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<u64>> {
        array2(py, self.inner.cells.pow(3), self.inner.words, self.inner.bits.clone())
    }
    /// The fraction of direction bins reachable in each cell: (cells^3,), index (i n + j) n + k.
    fn reachability<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        let m = self.inner.clone();
        let out: Vec<f64> = (0..m.cells.pow(3)).map(|c| m.reachability(c)).collect();
        out.into_pyarray(py)
    }
    /// Seed 003's region centres of the best-reachable cells (k, 3), by seeded k-means.
    fn region_centres<'py>(&self, py: Python<'py>, k: usize, seed: u64) -> Bound<'py, PyArray2<f64>> {
        let c = reach::region_centres(&self.inner, k, seed);
        array2(py, c.len(), 3, c.into_iter().flatten().collect())
    }
    /// Cell centres (cells^3, 3).
    fn centres<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let m = &self.inner;
        array2(py, m.cells.pow(3), 3, (0..m.cells.pow(3)).flat_map(|c| m.centre(c)).collect())
    }
    /// Whether the hand can be at each point (m, 3) with each approach direction (m, 3), within
    /// `tolerance` rad of a reachable direction of its cell.
    fn reachable<'py>(
        &self,
        py: Python<'py>,
        points: PyReadonlyArray2<'py, f64>,
        directions: PyReadonlyArray2<'py, f64>,
        tolerance: f64,
    ) -> PyResult<Bound<'py, numpy::PyArray1<bool>>> {
        let p = finite_rows3("points", &points)?;
        let d = finite_rows3("directions", &directions)?;
        if p.len() != d.len() {
            return Err(InputError::new_err("points and directions must have the same length"));
        }
        let m = self.inner.clone();
        let out = detached(py, move || Ok(p.iter().zip(&d).map(|(p, d)| m.reachable(*p, *d, tolerance)).collect::<Vec<bool>>()))?;
        Ok(out.into_pyarray(py))
    }
    /// Seed 003's A* from `start` to `goal` (points in the map's frame) ending along
    /// `goal_direction`, avoiding the `blocked` cells: waypoints (k, 3) (cell centres, the start
    /// and goal points themselves at the ends) and their directions (k, 3); None without a path.
    #[pyo3(signature = (start, goal, goal_direction, blocked, turn_weight))]
    #[allow(clippy::type_complexity)]
    fn plan<'py>(
        &self,
        py: Python<'py>,
        start: [f64; 3],
        goal: [f64; 3],
        goal_direction: [f64; 3],
        blocked: PyReadonlyArray1<'py, bool>,
        turn_weight: f64,
    ) -> PyResult<Option<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>)>> {
        let m = self.inner.clone();
        let b: Vec<bool> = blocked.as_array().iter().copied().collect();
        if b.len() != m.cells.pow(3) {
            return Err(InputError::new_err(format!("blocked must have {} entries", m.cells.pow(3))));
        }
        let sc = m.cell_of(start).ok_or_else(|| InputError::new_err(format!("the start {start:?} is outside the map")))?;
        let gc = m.cell_of(goal).ok_or_else(|| InputError::new_err(format!("the goal {goal:?} is outside the map")))?;
        let path = detached(py, move || Ok(reach::astar(&m, &b, sc, gc, goal_direction, turn_weight).map(|p| (m.clone(), p))))?;
        let Some((m, path)) = path else { return Ok(None) };
        let k = path.len();
        let mut pts: Vec<[f64; 3]> = path.iter().map(|(c, _)| m.centre(*c)).collect();
        pts[0] = start;
        pts[k - 1] = goal;
        let dirs: Vec<f64> = path.iter().flat_map(|(_, b)| m.bins[*b]).collect();
        Ok(Some((array2(py, k, 3, pts.into_iter().flatten().collect()), array2(py, k, 3, dirs))))
    }
    /// The cells occupied by obstacles: boxes (b, 6: centre, half extents) and an optional mesh
    /// placed by a 4x4 pose, every cell grown by `clearance`.
    #[pyo3(signature = (boxes, clearance, mesh=None, pose=None))]
    fn blocked<'py>(
        &self,
        py: Python<'py>,
        boxes: PyReadonlyArray2<'py, f64>,
        clearance: f64,
        mesh: Option<&PyMesh>,
        pose: Option<PyReadonlyArray2<'py, f64>>,
    ) -> PyResult<Bound<'py, numpy::PyArray1<bool>>> {
        let v = boxes.as_array();
        if v.ncols() != 6 || v.iter().any(|x| !x.is_finite()) {
            return Err(InputError::new_err("boxes must be (b, 6) finite rows: centre x, y, z and half extents"));
        }
        let bx: Vec<([f64; 3], [f64; 3])> = v.rows().into_iter().map(|r| ([r[0], r[1], r[2]], [r[3], r[4], r[5]])).collect();
        let pose = match pose {
            Some(p) => {
                let a = p.as_array();
                if a.shape() != [4, 4] {
                    return Err(InputError::new_err("the mesh pose must be a 4x4 matrix"));
                }
                [
                    [a[[0, 0]], a[[0, 1]], a[[0, 2]], a[[0, 3]]],
                    [a[[1, 0]], a[[1, 1]], a[[1, 2]], a[[1, 3]]],
                    [a[[2, 0]], a[[2, 1]], a[[2, 2]], a[[2, 3]]],
                ]
            }
            None => [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]],
        };
        let m = self.inner.clone();
        let mesh = mesh.map(|x| x.inner.clone());
        let out = detached(py, move || {
            let mut obstacles: Vec<reach::Obstacle> = bx.iter().map(|(c, h)| reach::Obstacle::Box { centre: *c, half: *h }).collect();
            if let Some(mesh) = &mesh {
                obstacles.push(reach::Obstacle::Mesh { mesh, pose });
            }
            Ok(reach::blocked_cells(&m, &obstacles, clearance))
        })?;
        Ok(out.into_pyarray(py))
    }
}

/// Seed 003: samples an arm (JSON: {"name", "joints": [{"a", "alpha", "d", "offset", "lower",
/// "upper"}]}) into a reachability map of cells^3 cubes of half size `half_size` around the
/// shoulder, with `bins` approach directions; `progress(done)` is called while it runs.
#[pyfunction]
#[pyo3(signature = (arm_json, cells, half_size, bins, samples, seed, progress=None))]
#[allow(clippy::too_many_arguments)]
fn reach_build(
    py: Python<'_>,
    arm_json: &str,
    cells: usize,
    half_size: f64,
    bins: usize,
    samples: usize,
    seed: u64,
    progress: Option<Py<PyAny>>,
) -> PyResult<PyReachMap> {
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
    let arm: reach::Arm = serde_json::from_str(arm_json).map_err(|e| InputError::new_err(format!("not a valid arm description: {e}")))?;
    arm.validate().map_err(InputError::new_err)?;
    if cells == 0 || cells > 400 || bins == 0 || bins > 4096 || !(half_size.is_finite() && half_size > 0.0) {
        return Err(InputError::new_err("cells must be 1..400, bins 1..4096 and the map's half size positive"));
    }
    let done = AtomicUsize::new(0);
    let cancel = AtomicBool::new(false);
    let count = |n: usize| {
        done.fetch_add(n, Ordering::Relaxed);
    };
    let work = || Ok(reach::build(&arm, cells, half_size, bins, samples, seed, &count));
    let map = match progress {
        Some(callback) => detached_with_progress(py, &cancel, |py| callback.call1(py, (done.load(Ordering::Relaxed),)).map(|_| ()), work)?,
        None => detached(py, work)?,
    };
    Ok(PyReachMap { inner: Arc::new(map) })
}

/// The built-in arms: (name, JSON text).
#[pyfunction]
fn arm_presets() -> Vec<(&'static str, &'static str)> {
    reach::PRESETS.to_vec()
}

/// The arm's reach (the sum of its links), m, after validating its JSON.
#[pyfunction]
fn arm_reach(arm_json: &str) -> PyResult<f64> {
    let arm: reach::Arm = serde_json::from_str(arm_json).map_err(|e| InputError::new_err(format!("not a valid arm description: {e}")))?;
    arm.validate().map_err(InputError::new_err)?;
    Ok(arm.reach())
}

// ---- seed 003 section 4.1: stereo contour-based pose detection ----

use graspy_core::stereo::camera::{
    cameras_from_json, isometry_from_rows, quaternions_xyzw, rasterize as stereo_rasterize_core, rasterize_into as stereo_rasterize_into,
    rows_of, Camera as StereoCamera, ContourMesh,
};
use graspy_core::stereo::render::{render as render_core, Background};
use graspy_core::stereo::search::{
    global_search, refine as refine_core, search_level as search_level_for, Params as StereoParams, Scene, Symmetry,
};

fn cameras_of(json: &str) -> PyResult<Vec<StereoCamera>> {
    cameras_from_json(json).map_err(InputError::new_err)
}

/// [`contour_mesh`] with the occlusion test on or off and the crease angle (degrees) checked.
fn contour_mesh_with(mesh: &PyMesh, labels: Option<Vec<u32>>, occlusion: bool, crease_deg: f64) -> PyResult<ContourMesh> {
    if !(crease_deg.is_finite() && crease_deg >= 0.0) {
        return Err(InputError::new_err(format!("the crease angle must be >= 0 degrees, got {crease_deg}")));
    }
    let mut m = contour_mesh(mesh, labels)?;
    m.hide_occluded = occlusion;
    m.set_crease(crease_deg);
    Ok(m)
}

/// The contour mesh of `mesh` with the given face labels, or the mesh's own (from its OBJ
/// groups and materials) when none are given, so edges between labels are contours.
fn contour_mesh(mesh: &PyMesh, labels: Option<Vec<u32>>) -> PyResult<ContourMesh> {
    let m = &mesh.inner;
    let vertices: Vec<[f64; 3]> = m.vertices().iter().map(|v| [v.x, v.y, v.z]).collect();
    let triangles = m.triangles().to_vec();
    if let Some(l) = &labels {
        if l.len() != triangles.len() {
            return Err(InputError::new_err(format!("{} face labels for {} triangles", l.len(), triangles.len())));
        }
    }
    let labels = labels.unwrap_or_else(|| m.face_labels().to_vec());
    Ok(ContourMesh::new(vertices, triangles, Some(labels)))
}

fn pose_of(pose: &PyReadonlyArray2<'_, f64>, what: &str) -> PyResult<graspy_core::stereo::camera::Pose> {
    let a = pose.as_array();
    if a.shape() != [4, 4] {
        return Err(InputError::new_err(format!("{what} must be a 4x4 matrix")));
    }
    let m = [0, 1, 2, 3].map(|i| [0, 1, 2, 3].map(|j| a[[i, j]]));
    isometry_from_rows(&m, what).map_err(InputError::new_err)
}

fn grey_images(images: &[PyReadonlyArray2<'_, f32>], cams: &[StereoCamera]) -> PyResult<Vec<Vec<f32>>> {
    if images.len() != cams.len() {
        return Err(InputError::new_err(format!("{} images for {} cameras", images.len(), cams.len())));
    }
    images
        .iter()
        .zip(cams)
        .enumerate()
        .map(|(k, (img, c))| {
            let a = img.as_array();
            if a.shape() != [c.height, c.width] {
                return Err(InputError::new_err(format!(
                    "image {k} is {}x{} but its camera is {}x{}",
                    a.shape()[1],
                    a.shape()[0],
                    c.width,
                    c.height
                )));
            }
            Ok(a.iter().copied().collect())
        })
        .collect()
}

fn params_of(sigma_spacing_clip: [f64; 3], steps: [f64; 2], iterations: usize, symmetry: &str) -> PyResult<StereoParams> {
    let symmetry = match symmetry {
        "none" => Symmetry::None,
        "z" => Symmetry::AboutZ,
        "full" => Symmetry::Full,
        other => return Err(InputError::new_err(format!("symmetry must be none, z or full, got '{other}'"))),
    };
    let [_, spacing, clipped] = sigma_spacing_clip;
    if !(spacing > 0.0 && clipped >= 0.0 && steps[0] > 0.0 && steps[1] > 0.0) {
        return Err(InputError::new_err("the contour spacing and the steps must be positive"));
    }
    Ok(StereoParams {
        spacing,
        clipped_weight: clipped,
        global_step: steps[0],
        refine_step: steps[1],
        iterations,
        symmetry,
        ..StereoParams::default()
    })
}

/// Checks a camera list (JSON) and returns how many cameras it holds.
#[pyfunction]
fn stereo_check_cameras(cameras_json: &str) -> PyResult<usize> {
    Ok(cameras_of(cameras_json)?.len())
}

/// Seed 003's cns image of a grey image (h, w): (h, w, 2) float32, zero on the border; with
/// `fixed`, the detector's fixed-point image decoded ((byte - 128) / 128).
#[pyfunction]
#[pyo3(signature = (grey, sigma, fixed=false))]
fn stereo_cns<'py>(
    py: Python<'py>,
    grey: PyReadonlyArray2<'py, f32>,
    sigma: f32,
    fixed: bool,
) -> PyResult<Bound<'py, numpy::PyArray3<f32>>> {
    let a = grey.as_array();
    let (h, w) = (a.shape()[0], a.shape()[1]);
    let g: Vec<f32> = a.iter().copied().collect();
    let flat = detached(py, move || {
        Ok(if fixed {
            let c = graspy_core::stereo::cns::cns_bytes(&g, w, h, sigma);
            (0..h * w)
                .flat_map(|k| {
                    let (x, y) = c.at((k % w) as i64, (k / w) as i64);
                    [x, y]
                })
                .collect()
        } else {
            graspy_core::stereo::cns::cns_float(&g, w, h, sigma)
        })
    })?;
    Ok(numpy::ndarray::Array3::from_shape_vec((h, w, 2), flat).expect("shape").into_pyarray(py))
}

/// The mesh's contour at `pose` in each camera: per camera (points (k, 2) int32, normals (k, 2),
/// clipped count).
#[pyfunction]
#[pyo3(signature = (mesh, cameras_json, pose, spacing, labels=None, occlusion=true, crease_deg=40.0))]
#[allow(clippy::type_complexity)]
fn stereo_contours<'py>(
    py: Python<'py>,
    mesh: &PyMesh,
    cameras_json: &str,
    pose: PyReadonlyArray2<'py, f64>,
    spacing: f64,
    labels: Option<Vec<u32>>,
    occlusion: bool,
    crease_deg: f64,
) -> PyResult<Vec<(Bound<'py, PyArray2<i32>>, Bound<'py, PyArray2<f32>>, usize)>> {
    let cams = cameras_of(cameras_json)?;
    let m = contour_mesh_with(mesh, labels, occlusion, crease_deg)?;
    let p = pose_of(&pose, "the pose")?;
    Ok(cams
        .iter()
        .map(|c| {
            let k = stereo_rasterize_core(&m, &p, c, spacing);
            let n = k.points.len();
            (
                array2(py, n, 2, k.points.iter().flatten().copied().collect()),
                array2(py, n, 2, k.normals.iter().flatten().copied().collect()),
                k.clipped,
            )
        })
        .collect())
}

/// A synthetic image per camera of the mesh at `pose` (or the background alone) over seeded
/// clutter (rectangles, lines, discs) on a plane `distance` m in front of the first camera.
#[pyfunction]
#[pyo3(signature = (mesh, cameras_json, pose, clutter, distance, noise, seed, with_object=true))]
#[allow(clippy::too_many_arguments)]
fn stereo_render<'py>(
    py: Python<'py>,
    mesh: &PyMesh,
    cameras_json: &str,
    pose: PyReadonlyArray2<'py, f64>,
    clutter: [usize; 3],
    distance: f64,
    noise: f64,
    seed: u64,
    with_object: bool,
) -> PyResult<Vec<Bound<'py, PyArray2<u8>>>> {
    let cams = cameras_of(cameras_json)?;
    let m = contour_mesh(mesh, None)?;
    let p = pose_of(&pose, "the pose")?;
    if !(distance.is_finite() && distance > 0.0 && noise.is_finite() && noise >= 0.0) {
        return Err(InputError::new_err("the background distance must be positive and the noise >= 0"));
    }
    let c2 = cams.clone();
    let images = detached(py, move || {
        let bg = Background::new(&c2[0], distance, (clutter[0], clutter[1], clutter[2]), seed);
        Ok(c2
            .iter()
            .enumerate()
            .map(|(k, c)| render_core(c, with_object.then_some((&m, &p)), &bg, noise, seed.wrapping_add(k as u64 + 1)))
            .collect::<Vec<_>>())
    })?;
    Ok(images.into_iter().zip(&cams).map(|(img, c)| array2(py, c.height, c.width, img)).collect())
}

type Detections<'py> = Vec<(Bound<'py, PyArray2<f64>>, f64)>;

/// Seed 003's detection: with `init_pose`, refinement from it only (tracking); otherwise the
/// global search over `orientations` (k, 4 quaternions x, y, z, w, object to world) and depths
/// `depth` (m along the first camera's axis), refined. Returns (T_world_object, response) best
/// first.
#[pyfunction]
#[pyo3(signature = (mesh, cameras_json, images, sigma, orientations, depth, top, spacing, clipped_weight, steps, iterations, symmetry, init_pose=None, labels=None, search_level=None, occlusion=true, crease_deg=40.0))]
#[allow(clippy::too_many_arguments)]
fn stereo_detect<'py>(
    py: Python<'py>,
    mesh: &PyMesh,
    cameras_json: &str,
    images: Vec<PyReadonlyArray2<'py, f32>>,
    sigma: f32,
    orientations: PyReadonlyArray2<'py, f64>,
    depth: [f64; 2],
    top: usize,
    spacing: f64,
    clipped_weight: f64,
    steps: [f64; 2],
    iterations: usize,
    symmetry: &str,
    init_pose: Option<PyReadonlyArray2<'py, f64>>,
    labels: Option<Vec<u32>>,
    search_level: Option<usize>,
    occlusion: bool,
    crease_deg: f64,
) -> PyResult<Detections<'py>> {
    let cams = cameras_of(cameras_json)?;
    let grey = grey_images(&images, &cams)?;
    let m = contour_mesh_with(mesh, labels, occlusion, crease_deg)?;
    let params = params_of([sigma as f64, spacing, clipped_weight], steps, iterations, symmetry)?;
    let init = init_pose.map(|p| pose_of(&p, "--init-pose")).transpose()?;
    let o = orientations.as_array();
    if o.ncols() != 4 || o.iter().any(|v| !v.is_finite()) {
        return Err(InputError::new_err("orientations must be (k, 4) finite quaternions x, y, z, w"));
    }
    let quats = quaternions_xyzw(&o.rows().into_iter().map(|r| [r[0], r[1], r[2], r[3]]).collect::<Vec<_>>());
    if !(depth[0] > 0.0 && depth[1] >= depth[0]) {
        return Err(InputError::new_err(format!("the depth range must be 0 < near <= far, got {depth:?}")));
    }
    let found = detached(py, move || {
        let scene = Scene::new(&cams, &grey, sigma, 0);
        Ok(match init {
            Some(p) => {
                let (pose, response) = refine_core(&scene, &m, &p, &params);
                vec![(pose, response)]
            }
            None => {
                let level = search_level.unwrap_or_else(|| search_level_for(cams[0].width));
                let coarse = if level == 0 { None } else { Some(Scene::new(&cams, &grey, sigma, level)) };
                global_search(&scene, coarse.as_ref().unwrap_or(&scene), &m, &quats, (depth[0], depth[1]), top, &params)
                    .into_iter()
                    .map(|h| (h.pose, h.response))
                    .collect()
            }
        })
    })?;
    Ok(found.into_iter().map(|(p, r)| (array2(py, 4, 4, rows_of(&p).iter().flatten().copied().collect()), r)).collect())
}

/// Timings of the detector's steps for benches/bench_stereo.py, measured in the core (best of
/// `repeats`, seconds): (cns of image 0, rasterising `pose` in camera 0, one 16 x 16 block of
/// responses in camera 0, contour points, clipped points, rasterising without the occlusion
/// test (seed 003's contour), its points).
#[pyfunction]
#[allow(clippy::too_many_arguments)]
fn stereo_profile<'py>(
    py: Python<'py>,
    mesh: &PyMesh,
    cameras_json: &str,
    images: Vec<PyReadonlyArray2<'py, f32>>,
    sigma: f32,
    pose: PyReadonlyArray2<'py, f64>,
    spacing: f64,
    repeats: usize,
) -> PyResult<(f64, f64, f64, usize, usize, f64, usize)> {
    let cams = cameras_of(cameras_json)?;
    let grey = grey_images(&images, &cams)?;
    let m = contour_mesh(mesh, None)?;
    let p = pose_of(&pose, "the pose")?;
    detached(py, move || {
        let best = |f: &mut dyn FnMut()| {
            let mut b = f64::INFINITY;
            for _ in 0..repeats.max(1) {
                let t = std::time::Instant::now();
                f();
                b = b.min(t.elapsed().as_secs_f64());
            }
            b
        };
        let (w, h) = (cams[0].width, cams[0].height);
        let mut cns = graspy_core::stereo::cns::cns_bytes(&grey[0], w, h, sigma);
        let t_cns = best(&mut || cns = graspy_core::stereo::cns::cns_bytes(&grey[0], w, h, sigma));
        // Into a reused contour, as the search rasterises.
        let mut contour = stereo_rasterize_core(&m, &p, &cams[0], spacing);
        let t_raster = best(&mut || stereo_rasterize_into(&m, &p, &cams[0], spacing, &mut contour));
        let mut sink = 0.0;
        let t_block = best(&mut || {
            sink +=
                graspy_core::stereo::response::block(&contour, &cns, -8, -8, 16, 16, 1.0, graspy_core::stereo::response::Sampling::Nearest)
                    [0]
        });
        std::hint::black_box(sink);
        let mut unoccluded = m.clone();
        unoccluded.hide_occluded = false;
        let mut seed_contour = stereo_rasterize_core(&unoccluded, &p, &cams[0], spacing);
        let t_seed = best(&mut || stereo_rasterize_into(&unoccluded, &p, &cams[0], spacing, &mut seed_contour));
        Ok((t_cns, t_raster, t_block, contour.points.len(), contour.clipped, t_seed, seed_contour.points.len()))
    })
}

/// The stereo response of one pose.
#[pyfunction]
#[pyo3(signature = (mesh, cameras_json, images, sigma, pose, spacing, clipped_weight, labels=None))]
#[allow(clippy::too_many_arguments)]
fn stereo_response<'py>(
    py: Python<'py>,
    mesh: &PyMesh,
    cameras_json: &str,
    images: Vec<PyReadonlyArray2<'py, f32>>,
    sigma: f32,
    pose: PyReadonlyArray2<'py, f64>,
    spacing: f64,
    clipped_weight: f64,
    labels: Option<Vec<u32>>,
) -> PyResult<f64> {
    let cams = cameras_of(cameras_json)?;
    let grey = grey_images(&images, &cams)?;
    let m = contour_mesh(mesh, labels)?;
    let p = pose_of(&pose, "the pose")?;
    let params = StereoParams { spacing, clipped_weight, ..StereoParams::default() };
    detached(py, move || Ok(Scene::new(&cams, &grey, sigma, 0).response(&m, &p, &params)))
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("GraspyError", py.get_type::<GraspyError>())?;
    m.add("MeshError", py.get_type::<MeshError>())?;
    m.add("HandError", py.get_type::<HandError>())?;
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<PyMesh>()?;
    m.add_function(wrap_pyfunction!(hand_presets, m)?)?;
    m.add_function(wrap_pyfunction!(hand_json, m)?)?;
    m.add_function(wrap_pyfunction!(mass_properties_json, m)?)?;
    m.add_function(wrap_pyfunction!(analyze_json, m)?)?;
    m.add_function(wrap_pyfunction!(cip_responses, m)?)?;
    m.add_function(wrap_pyfunction!(quality_batch, m)?)?;
    m.add_function(wrap_pyfunction!(torque_radius, m)?)?;
    m.add_function(wrap_pyfunction!(object_wrench_space, m)?)?;
    m.add_function(wrap_pyfunction!(score_poses, m)?)?;
    m.add_function(wrap_pyfunction!(default_weights, m)?)?;
    m.add_function(wrap_pyfunction!(robust_quality, m)?)?;
    m.add_function(wrap_pyfunction!(robust_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(hand_fingers, m)?)?;
    m.add_function(wrap_pyfunction!(hand_boxes, m)?)?;
    m.add_function(wrap_pyfunction!(sample_perturbations, m)?)?;
    m.add_function(wrap_pyfunction!(perturbations_from_pairs, m)?)?;
    m.add_function(wrap_pyfunction!(compose_poses, m)?)?;
    m.add_function(wrap_pyfunction!(convention_torque_radius, m)?)?;
    m.add_function(wrap_pyfunction!(simox_ows_min_offset, m)?)?;
    m.add_function(wrap_pyfunction!(convention_batch, m)?)?;
    m.add_function(wrap_pyfunction!(dexnet_tangents, m)?)?;
    m.add_function(wrap_pyfunction!(plan_json, m)?)?;
    m.add_function(wrap_pyfunction!(visual_criteria, m)?)?;
    m.add_function(wrap_pyfunction!(primitive_wrenches, m)?)?;
    m.add_function(wrap_pyfunction!(cops_section, m)?)?;
    m.add_function(wrap_pyfunction!(cops_prepare, m)?)?;
    m.add_function(wrap_pyfunction!(cops_map, m)?)?;
    m.add_function(wrap_pyfunction!(cops_kernel_width, m)?)?;
    m.add_function(wrap_pyfunction!(cops_terms, m)?)?;
    m.add_function(wrap_pyfunction!(cops_local_minima, m)?)?;
    m.add_function(wrap_pyfunction!(cops_quality_index, m)?)?;
    m.add_function(wrap_pyfunction!(planar_outline, m)?)?;
    m.add_function(wrap_pyfunction!(planar_candidates, m)?)?;
    m.add_function(wrap_pyfunction!(planar_evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(error_table, m)?)?;
    m.add_function(wrap_pyfunction!(knn_posteriors, m)?)?;
    m.add_function(wrap_pyfunction!(knn_decide, m)?)?;
    m.add_function(wrap_pyfunction!(knn_choose, m)?)?;
    m.add_function(wrap_pyfunction!(knn_size_sensitivity, m)?)?;
    m.add_function(wrap_pyfunction!(knn_summary, m)?)?;
    m.add_class::<PyReachMap>()?;
    m.add_function(wrap_pyfunction!(bezier_fit, m)?)?;
    m.add_function(wrap_pyfunction!(bezier_fit_fixed, m)?)?;
    m.add_function(wrap_pyfunction!(bezier_eval, m)?)?;
    m.add_function(wrap_pyfunction!(bezier_split, m)?)?;
    m.add_function(wrap_pyfunction!(bezier_length, m)?)?;
    m.add_function(wrap_pyfunction!(bezier_duration, m)?)?;
    m.add_function(wrap_pyfunction!(bezier_parameters_at, m)?)?;
    m.add_function(wrap_pyfunction!(tactile_correction, m)?)?;
    m.add_function(wrap_pyfunction!(tactile_simulate, m)?)?;
    m.add_function(wrap_pyfunction!(reach_build, m)?)?;
    m.add_function(wrap_pyfunction!(arm_reach, m)?)?;
    m.add_function(wrap_pyfunction!(arm_presets, m)?)?;
    m.add_function(wrap_pyfunction!(stereo_cns, m)?)?;
    m.add_function(wrap_pyfunction!(stereo_check_cameras, m)?)?;
    m.add_function(wrap_pyfunction!(stereo_contours, m)?)?;
    m.add_function(wrap_pyfunction!(stereo_render, m)?)?;
    m.add_function(wrap_pyfunction!(stereo_detect, m)?)?;
    m.add_function(wrap_pyfunction!(stereo_response, m)?)?;
    m.add_function(wrap_pyfunction!(stereo_profile, m)?)?;
    Ok(())
}
