//! Seed 001 (CoPS): cross-sections, contours, penalty maps, their minima and quality index.

use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use graspy_core::Error;

use crate::convert::kwargs_value;
use crate::convert::{array2, rows2};
use crate::errors::{detached, interruptible, to_py_err, to_python_ordered, InputError};
use crate::mesh::PyMesh;

/// Seed 001: the model's cross-section of `mesh` parallel to the support plane (unit `normal`),
/// at mid-height or re-cut (`graspy_core::cops::grasp_section`), as a dict: `points` (k, 2)
/// counter-clockwise, `loops` found, the plane's axes `u`, `w` and `normal`, the `base`, `cut`
/// and `top` heights, the `fraction` of the height cut at, and `recut`, why mid-height was not
/// used (or None).
#[pyfunction]
pub fn cops_section<'py>(py: Python<'py>, mesh: &PyMesh, normal: [f64; 3]) -> PyResult<Bound<'py, PyDict>> {
    let inner = mesh.inner.clone();
    let s = detached(py, move || graspy_core::cops::grasp_section(&inner, normal))?;
    let out = PyDict::new(py);
    out.set_item("points", array2(py, s.points.len(), 2, s.points.concat()))?;
    out.set_item("loops", s.loops)?;
    out.set_item("u", s.u.to_vec())?;
    out.set_item("w", s.w.to_vec())?;
    out.set_item("normal", s.normal.to_vec())?;
    out.set_item("base", s.base)?;
    out.set_item("cut", s.cut)?;
    out.set_item("top", s.top)?;
    out.set_item("fraction", s.fraction)?;
    out.set_item("recut", s.recut)?;
    Ok(out)
}

/// Seed 001: a closed contour checked, oriented counter-clockwise, resampled to `count` points
/// (0: kept) with inward normals, as a dict: `points`, `normals`, `area`, `barycenter`,
/// `reversed` (it was clockwise), `perimeter`.
#[pyfunction]
#[pyo3(signature = (points, count, normals=None))]
pub fn cops_prepare<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    count: usize,
    normals: Option<PyReadonlyArray2<'py, f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    let p = rows2("points", &points)?;
    let n = normals.as_ref().map(|n| rows2("normals", n)).transpose()?;
    let prepared = detached(py, move || graspy_core::cops::prepare(&p, count, n.as_deref()).map_err(Error::InvalidArgument))?;
    let k = prepared.contour.len();
    let out = PyDict::new(py);
    out.set_item("points", array2(py, k, 2, prepared.contour.points.concat()))?;
    out.set_item("normals", array2(py, k, 2, prepared.contour.normals.concat()))?;
    out.set_item("area", prepared.area)?;
    out.set_item("barycenter", prepared.barycenter.to_vec())?;
    out.set_item("reversed", prepared.reversed)?;
    out.set_item("perimeter", prepared.perimeter)?;
    Ok(out)
}

/// Seed 001's rules and their penalty functions (`graspy_core::cops::Rules`), read and checked
/// once from keyword arguments `gamma`, `alpha`, `tau`, `lambda` (each `{"weight", "exponent"}`,
/// alpha `{"clockwise": ..., "counter_clockwise": ...}`, None to switch the rule off; a rule
/// left out keeps seed 001's): an unknown key or a value of the wrong type is an `InputError`
/// naming it.
#[pyclass(name = "CopsRules", module = "graspy._core", frozen)]
pub struct PyCopsRules {
    pub inner: graspy_core::cops::Rules,
}

#[pymethods]
impl PyCopsRules {
    #[new]
    #[pyo3(signature = (**rules))]
    fn new(rules: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let value = kwargs_value("rules", rules)?;
        Ok(PyCopsRules { inner: graspy_core::cops::Rules::from_value(value).map_err(to_py_err)? })
    }

    /// The rules as the constructor reads them (every rule, None when switched off).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python_ordered(py, &self.inner.to_value())
    }

    fn __repr__(&self) -> String {
        format!("<graspy._core.CopsRules {}>", self.inner.to_value())
    }
}

fn cops_inputs(
    points: &PyReadonlyArray2<'_, f64>,
    normals: &PyReadonlyArray2<'_, f64>,
    setup: (f64, f64, [f64; 2], [f64; 2]),
) -> PyResult<(graspy_core::cops::Contour, graspy_core::cops::Setup)> {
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
    Ok((graspy_core::cops::Contour::new(p, n), graspy_core::cops::Setup { nga, mass, barycenter, start }))
}

/// Seed 001 eqs. (1), (11), (12): the N x N penalty map (thumb at row i, index finger at column
/// j; +inf on the diagonal) for the contour's points and inward normals.
#[pyfunction]
#[pyo3(signature = (points, normals, *, nga, mass, barycenter, start, rules))]
#[allow(clippy::too_many_arguments)]
pub fn cops_map<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    normals: PyReadonlyArray2<'py, f64>,
    nga: f64,
    mass: f64,
    barycenter: [f64; 2],
    start: [f64; 2],
    rules: &PyCopsRules,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (c, s) = cops_inputs(&points, &normals, (nga, mass, barycenter, start))?;
    let rules = rules.inner;
    let n = c.len();
    let map = interruptible(py, move || graspy_core::cops::try_penalty_map(&c, &s, &rules))?;
    Ok(array2(py, n, n, map))
}

/// The SIMD width the penalty map's kernel runs with on this CPU: "avx512" or "avx2".
#[pyfunction]
pub fn cops_kernel_width() -> &'static str {
    graspy_core::kernel_width().name()
}

/// The grasps `pairs` (k, 2: thumb index, finger index) as a dict: `terms`, the four
/// deviations (gamma, alpha, tau, lambda) (k, 4), and `penalties`, the four and their sum (k, 5).
#[pyfunction]
#[pyo3(signature = (points, normals, pairs, *, nga, mass, barycenter, start, rules))]
#[allow(clippy::too_many_arguments)]
pub fn cops_terms<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    normals: PyReadonlyArray2<'py, f64>,
    pairs: PyReadonlyArray2<'py, i64>,
    nga: f64,
    mass: f64,
    barycenter: [f64; 2],
    start: [f64; 2],
    rules: &PyCopsRules,
) -> PyResult<Bound<'py, PyDict>> {
    let (c, s) = cops_inputs(&points, &normals, (nga, mass, barycenter, start))?;
    let rules = rules.inner;
    let pairs = index_pairs(&pairs, c.len())?;
    let mut terms = Vec::with_capacity(4 * pairs.len());
    let mut penalties = Vec::with_capacity(5 * pairs.len());
    for &(i, j) in &pairs {
        let t = graspy_core::cops::terms(&c, &s, i, j);
        let p = graspy_core::cops::penalties(&t, &rules);
        terms.extend([t.gamma, t.alpha, t.tau, t.lambda]);
        penalties.extend([p.gamma, p.alpha, p.tau, p.lambda, p.total]);
    }
    let out = PyDict::new(py);
    out.set_item("terms", array2(py, pairs.len(), 4, terms))?;
    out.set_item("penalties", array2(py, pairs.len(), 5, penalties))?;
    Ok(out)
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
pub fn cops_local_minima<'py>(
    py: Python<'py>,
    map: PyReadonlyArray2<'py, f64>,
    count: usize,
    separation: usize,
) -> PyResult<Bound<'py, PyArray2<i64>>> {
    let (m, n) = square_map(&map)?;
    let found = interruptible(py, || graspy_core::cops::local_minima_cancellable(&m, n, count, separation))?;
    let flat: Vec<i64> = found.iter().flat_map(|&(i, j)| [i as i64, j as i64]).collect();
    Ok(array2(py, found.len(), 2, flat))
}

/// Seed 001's quality index of each grasp `pairs` on the map: % of grasps with a higher penalty.
#[pyfunction]
pub fn cops_quality_index<'py>(
    py: Python<'py>,
    map: PyReadonlyArray2<'py, f64>,
    pairs: PyReadonlyArray2<'py, i64>,
) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
    let (m, n) = square_map(&map)?;
    let pairs = index_pairs(&pairs, n)?;
    let q = interruptible(py, || {
        pairs.iter().map(|&(i, j)| graspy_core::cops::quality_index_cancellable(&m, n, i, j)).collect::<graspy_core::Result<Vec<f64>>>()
    })?;
    Ok(q.into_pyarray(py))
}
