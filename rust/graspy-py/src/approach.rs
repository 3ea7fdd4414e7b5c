//! Reaching: seed 003 section 5.1 (Bezier paths, the reachability map, arms) and seed 000
//! section 6.2.4.2 (the tactile correction).

use std::sync::Arc;

use numpy::{IntoPyArray, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use graspy_core::approach::{bezier, reach, tactile};

use crate::convert::{array2, finite_rows3, rows2, value_of};
use crate::errors::{detached, interruptible, interruptible_with_progress, to_py_err, to_python_ordered, InputError};
use crate::mesh::PyMesh;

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
/// cumulative chord-length parameters, as a dict: `control` points (4, 3), `parameters` (n,).
#[pyfunction]
pub fn bezier_fit<'py>(py: Python<'py>, points: PyReadonlyArray2<'py, f64>) -> PyResult<Bound<'py, PyDict>> {
    let pts = finite_rows3("waypoints", &points)?;
    let c = bezier::fit(&pts).map_err(|e| InputError::new_err(e.to_string()))?;
    let out = PyDict::new(py);
    out.set_item("control", control_array(py, &c))?;
    out.set_item("parameters", bezier::chord_parameters(&pts).into_pyarray(py))?;
    Ok(out)
}

/// The least-squares cubic with its first two control points fixed (re-planning, seed 003).
#[pyfunction]
pub fn bezier_fit_fixed<'py>(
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
pub fn bezier_eval<'py>(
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
pub fn bezier_split<'py>(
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
pub fn bezier_length(control: PyReadonlyArray2<'_, f64>) -> PyResult<f64> {
    Ok(bezier::length(&control_of(&control)?))
}

/// Seed 003 eq. (5): the remaining duration after re-planning.
#[pyfunction]
pub fn bezier_duration(previous: f64, old_remaining: PyReadonlyArray2<'_, f64>, replanned: PyReadonlyArray2<'_, f64>) -> PyResult<f64> {
    Ok(bezier::updated_duration(previous, &control_of(&old_remaining)?, &control_of(&replanned)?))
}

/// Parameters t at which the curve's arc length is each fraction of its length.
#[pyfunction]
pub fn bezier_parameters_at<'py>(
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
pub fn tactile_correction(extensions: [f64; 3], inter_finger: f64) -> PyResult<(f64, f64)> {
    if !(inter_finger.is_finite() && inter_finger > 0.0) || extensions.iter().any(|e| !e.is_finite()) {
        return Err(InputError::new_err("the extensions must be finite and the inter-finger distance positive"));
    }
    Ok(tactile::correction(extensions, inter_finger))
}

/// Seed 000 section 6.2.4.2's correction loop on a planar object, as a dict: `steps` (one dict
/// per closing: `hand` {x, y, angle}, `extensions` [e1, e2, e3], `alpha`, `z`, `corrected`,
/// `object_in_hand` {x, y, angle}), `outcome` "converged" | "not_converged" | "diverged" |
/// "missed", and `missed_finger` (the finger that missed, or None).
#[pyfunction]
#[pyo3(signature = (polygon, *, object, start, inter_finger, alpha_threshold, z_threshold, max_corrections))]
#[allow(clippy::too_many_arguments)]
pub fn tactile_simulate<'py>(
    py: Python<'py>,
    polygon: PyReadonlyArray2<'py, f64>,
    object: [f64; 3],
    start: [f64; 3],
    inter_finger: f64,
    alpha_threshold: f64,
    z_threshold: f64,
    max_corrections: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let poly = rows2("polygon", &polygon)?;
    graspy_core::cops::contour::check_simple(&poly).map_err(InputError::new_err)?;
    if !(inter_finger.is_finite() && inter_finger > 0.0) {
        return Err(InputError::new_err("the inter-finger distance must be positive"));
    }
    let o = tactile::Pose2 { x: object[0], y: object[1], angle: object[2] };
    let h = tactile::Pose2 { x: start[0], y: start[1], angle: start[2] };
    let (steps, outcome) = tactile::simulate(&poly, &o, &h, inter_finger, (alpha_threshold, z_threshold), max_corrections);
    let (name, finger) = match outcome {
        tactile::Outcome::Converged => ("converged", None),
        tactile::Outcome::NotConverged => ("not_converged", None),
        tactile::Outcome::Diverged => ("diverged", None),
        tactile::Outcome::Missed(f) => ("missed", Some(f)),
    };
    let out = PyDict::new(py);
    out.set_item("steps", to_python_ordered(py, &steps)?)?;
    out.set_item("outcome", name)?;
    out.set_item("missed_finger", finger)?;
    Ok(out)
}

/// Seed 003's reachability map.
#[pyclass(name = "ReachMap", module = "graspy._core", frozen)]
pub struct PyReachMap {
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

/// A serial arm (`graspy_core::approach::reach::Arm`), read and checked once: its DH joints
/// from the shoulder outwards.
#[pyclass(name = "Arm", module = "graspy._core", frozen)]
pub struct PyArm {
    pub inner: Arc<reach::Arm>,
}

#[pymethods]
impl PyArm {
    /// A built-in arm by name.
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Self> {
        Ok(PyArm { inner: Arc::new(reach::Arm::preset(name).map_err(to_py_err)?) })
    }

    /// An arm from a dict of an arm file's keys: `{"name", "description", "joints": [{"a",
    /// "alpha", "d", "offset", "lower", "upper"}, ...]}`.
    #[staticmethod]
    fn from_dict(data: &Bound<'_, PyAny>) -> PyResult<Self> {
        let value = value_of(data).map_err(|e| InputError::new_err(format!("not a valid arm description: {e}")))?;
        Ok(PyArm { inner: Arc::new(reach::Arm::from_value(value).map_err(to_py_err)?) })
    }

    /// The arm as the dict an arm file holds (every key, defaults filled in).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python_ordered(py, &*self.inner)
    }

    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// The largest distance the end frame can be from the shoulder (the sum of the links), m.
    #[getter]
    fn reach(&self) -> f64 {
        self.inner.reach()
    }

    /// Pickled as its dict.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let rebuild = py.get_type::<PyArm>().getattr("from_dict")?;
        let args = PyTuple::new(py, [slf.get().to_dict(py)?])?;
        PyTuple::new(py, [rebuild, args.into_any()])
    }

    fn __repr__(&self) -> String {
        format!("<graspy._core.Arm '{}', {} joints>", self.inner.name, self.inner.joints.len())
    }
}

/// Seed 003: samples `arm` into a reachability map of cells^3 cubes of half size `half_size`
/// around the shoulder, with `bins` approach directions; `progress(done)` is called while it
/// runs.
#[pyfunction]
#[pyo3(signature = (arm, *, cells, half_size, bins, samples, seed, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn reach_build(
    py: Python<'_>,
    arm: &PyArm,
    cells: usize,
    half_size: f64,
    bins: usize,
    samples: usize,
    seed: u64,
    progress: Option<Py<PyAny>>,
) -> PyResult<PyReachMap> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let arm = arm.inner.clone();
    let done = AtomicUsize::new(0);
    let count = |n: usize| {
        done.fetch_add(n, Ordering::Relaxed);
    };
    let work = || reach::build(&arm, cells, half_size, bins, samples, seed, &count);
    let map = match progress {
        Some(callback) => interruptible_with_progress(py, |py| callback.call1(py, (done.load(Ordering::Relaxed),)).map(|_| ()), work)?,
        None => interruptible(py, work)?,
    };
    Ok(PyReachMap { inner: Arc::new(map) })
}

/// Names of the built-in arms.
#[pyfunction]
pub fn arm_presets() -> Vec<&'static str> {
    reach::PRESETS.iter().map(|(n, _)| *n).collect()
}
