//! Seed 002: three-finger planar features and KNN reliability.

use numpy::{IntoPyArray, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use graspy_core::reliability::features::{self as planar, Infeasible, Outline, PlanarPose, Sampling, FEATURES};
use graspy_core::reliability::knn::{self, ErrorTable, Experience, NCLASS};

use crate::convert::{array2, rows2};
use crate::errors::{detached, HandError, InputError};
use crate::hands::PyHand;

fn planar_hand(hand: &PyHand) -> PyResult<graspy_core::hand::PlanarHand> {
    hand.inner
        .planar
        .clone()
        .ok_or_else(|| HandError::new_err(format!("{}: the hand has no 'planar' section (seed 002's planar model)", hand.inner.name)))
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

/// Seed 002: a contour's `area`, `centroid`, principal extents (`major_length` M_L,
/// `minor_length` m_L) and `major_axis`, as a dict.
#[pyfunction]
pub fn planar_outline<'py>(py: Python<'py>, points: PyReadonlyArray2<'_, f64>) -> PyResult<Bound<'py, PyDict>> {
    let o = outline_of(&points)?;
    let out = PyDict::new(py);
    out.set_item("area", o.area)?;
    out.set_item("centroid", o.centroid.to_vec())?;
    out.set_item("major_length", o.major_length)?;
    out.set_item("minor_length", o.minor_length)?;
    out.set_item("major_axis", o.major_axis.to_vec())?;
    Ok(out)
}

/// Seed 002 grid of candidate hand poses (M, 4: x, y, angle, spread) over a contour.
#[pyfunction]
pub fn planar_candidates<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    hand: &PyHand,
    sampling: [usize; 4],
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let o = outline_of(&points)?;
    let hand = planar_hand(hand)?;
    let s = Sampling { angles: sampling[0], spreads: sampling[1], across: sampling[2], along: sampling[3] };
    let poses = detached(py, move || Ok(planar::candidate_poses(&o, &hand, &s)))?;
    let flat: Vec<f64> = poses.iter().flat_map(|p| [p.x, p.y, p.angle, p.spread]).collect();
    Ok(array2(py, poses.len(), 4, flat))
}

/// Seed 002 sections 2.1-2.2 for many poses on one contour, as a dict of arrays of M rows:
/// `status` (0 a grasp, 1 a fingertip starts inside, 2 a finger misses, 3 collinear contacts,
/// 4 bad spread), `features` (M, 9), and the descriptors `contacts`, `forces`, `normals` (M, 3,
/// 2; fingers in Barrett order), `extensions` (M, 3), `real_focus`, `ideal_focus` (M, 2),
/// `deviations`, `curvatures`, `contact_arc` (M, 3); NaN where no grasp.
#[pyfunction]
pub fn planar_evaluate<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    hand: &PyHand,
    poses: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let o = outline_of(&points)?;
    let hand = planar_hand(hand)?;
    let poses = poses_of(&poses)?;
    let m = poses.len();
    let results = detached(py, move || Ok(planar::evaluate(&o, &hand, &poses)))?;
    let mut status = Vec::with_capacity(m);
    let mut feats = vec![f64::NAN; m * FEATURES];
    let [mut contacts, mut forces, mut normals] = [0; 3].map(|_| vec![f64::NAN; m * 6]);
    let [mut extensions, mut deviations, mut curvatures, mut arcs] = [0; 4].map(|_| vec![f64::NAN; m * 3]);
    let [mut real_focus, mut ideal_focus] = [0; 2].map(|_| vec![f64::NAN; m * 2]);
    for (i, r) in results.into_iter().enumerate() {
        match r {
            Ok((d, q)) => {
                status.push(0i8);
                feats[i * FEATURES..(i + 1) * FEATURES].copy_from_slice(&q);
                for (out, rows) in [(&mut contacts, &d.contacts), (&mut forces, &d.forces), (&mut normals, &d.normals)] {
                    out[i * 6..(i + 1) * 6].copy_from_slice(rows.as_flattened());
                }
                for (out, row) in [
                    (&mut extensions, d.extensions),
                    (&mut deviations, d.deviations),
                    (&mut curvatures, d.curvatures),
                    (&mut arcs, d.contact_arc),
                ] {
                    out[i * 3..(i + 1) * 3].copy_from_slice(&row);
                }
                real_focus[i * 2..(i + 1) * 2].copy_from_slice(&d.real_focus);
                ideal_focus[i * 2..(i + 1) * 2].copy_from_slice(&d.ideal_focus);
            }
            Err(e) => status.push(match e {
                Infeasible::StartsInside => 1,
                Infeasible::Misses => 2,
                Infeasible::Degenerate => 3,
                Infeasible::BadSpread => 4,
            }),
        }
    }
    let pairs = |flat: Vec<f64>| numpy::ndarray::Array3::from_shape_vec((m, 3, 2), flat).expect("shape").into_pyarray(py);
    let out = PyDict::new(py);
    out.set_item("status", status.into_pyarray(py))?;
    out.set_item("features", array2(py, m, FEATURES, feats))?;
    out.set_item("contacts", pairs(contacts))?;
    out.set_item("forces", pairs(forces))?;
    out.set_item("normals", pairs(normals))?;
    out.set_item("extensions", array2(py, m, 3, extensions))?;
    out.set_item("real_focus", array2(py, m, 2, real_focus))?;
    out.set_item("ideal_focus", array2(py, m, 2, ideal_focus))?;
    out.set_item("deviations", array2(py, m, 3, deviations))?;
    out.set_item("curvatures", array2(py, m, 3, curvatures))?;
    out.set_item("contact_arc", array2(py, m, 3, arcs))?;
    Ok(out)
}

fn table_of(name: &str) -> PyResult<ErrorTable> {
    knn::error_table(name)
        .ok_or_else(|| InputError::new_err(format!("unknown error table '{name}' (tables: {})", knn::TABLE_NAMES.join(", "))))
}

/// Seed 002 Table 2 `name` as a 5 x 5 array [predicted, real], classes A..E.
#[pyfunction]
pub fn error_table<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let t = table_of(name)?;
    Ok(array2(py, NCLASS, NCLASS, t.iter().flatten().copied().collect()))
}

pub fn matrix(name: &str, a: &PyReadonlyArray2<'_, f64>, dim: Option<usize>) -> PyResult<(Vec<f64>, usize)> {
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
#[pyo3(signature = (train, labels, queries, scales, *, k, t, train_groups=None, query_groups=None))]
#[allow(clippy::too_many_arguments)]
pub fn knn_posteriors<'py>(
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

/// Seed 002 sections 4.1-4.2 decisions from posteriors (m, 5), as a dict: `most_probable`
/// (the most probable class), `least_risk` (the class of least risk under `table`) and `risks`
/// (m, 5).
#[pyfunction]
pub fn knn_decide<'py>(py: Python<'py>, posteriors: PyReadonlyArray2<'py, f64>, table: &str) -> PyResult<Bound<'py, PyDict>> {
    let (p, _) = matrix("posteriors", &posteriors, Some(NCLASS))?;
    let table = table_of(table)?;
    let rows: Vec<[f64; NCLASS]> = p.chunks(NCLASS).map(|c| [c[0], c[1], c[2], c[3], c[4]]).collect();
    let most: Vec<u8> = rows.iter().map(knn::most_probable).collect();
    let least: Vec<u8> = rows.iter().map(|r| knn::least_risk(r, &table)).collect();
    let risks: Vec<f64> = rows.iter().flat_map(|r| knn::risks(r, &table)).collect();
    let out = PyDict::new(py);
    out.set_item("most_probable", most.into_pyarray(py))?;
    out.set_item("least_risk", least.into_pyarray(py))?;
    out.set_item("risks", array2(py, rows.len(), NCLASS, risks))?;
    Ok(out)
}

/// Seed 002 section 4.3: K and T of least leave-one-out error under `table`, as a dict `k`,
/// `t`, `error`.
#[pyfunction]
#[pyo3(signature = (features, labels, scales, *, ks, ts, table))]
pub fn knn_choose<'py>(
    py: Python<'py>,
    features: PyReadonlyArray2<'_, f64>,
    labels: PyReadonlyArray1<'_, u8>,
    scales: PyReadonlyArray1<'_, f64>,
    ks: Vec<usize>,
    ts: Vec<f64>,
    table: &str,
) -> PyResult<Bound<'py, PyDict>> {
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
    let (k, t, error) = detached(py, move || {
        let groups: Vec<i64> = (0..n as i64).collect();
        let e = Experience { features: &x, labels: &l, groups: &groups, dim, scales: &s };
        Ok(knn::choose_k_t(&e, &ks, &ts, &table))
    })?;
    let out = PyDict::new(py);
    out.set_item("k", k)?;
    out.set_item("t", t)?;
    out.set_item("error", error)?;
    Ok(out)
}

/// Seed 002 section 4.3's size sensitivity: (sizes, tables, 2) mean and standard deviation of
/// the leave-one-grasp-out error with random training subsets of each size.
#[pyfunction]
#[pyo3(signature = (features, labels, groups, scales, *, sizes, repeats, seed, k, t, tables))]
#[allow(clippy::too_many_arguments)]
pub fn knn_size_sensitivity<'py>(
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

/// Seed 002 Tables 5 and 6 for predictions against real classes, as a dict: `error_types`
/// (5,), `confusion` [predicted, real] (5, 5), `random_error_types` (the random baseline's,
/// from the real classes' priors, (5,)), `priors` (5,) and `mean_error` under `table`.
#[pyfunction]
pub fn knn_summary<'py>(
    py: Python<'py>,
    predicted: PyReadonlyArray1<'py, u8>,
    real: PyReadonlyArray1<'py, u8>,
    table: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let r: Vec<u8> = real.as_array().iter().copied().collect();
    let p = labels_of(&predicted, r.len())?;
    let r = labels_of(&real, r.len())?;
    let table = table_of(table)?;
    let priors = knn::priors(&r);
    let conf = knn::confusion(&p, &r);
    let out = PyDict::new(py);
    out.set_item("error_types", knn::error_types(&p, &r).to_vec().into_pyarray(py))?;
    out.set_item("confusion", array2(py, NCLASS, NCLASS, conf.iter().flatten().copied().collect()))?;
    out.set_item("random_error_types", knn::random_error_types(&priors).to_vec().into_pyarray(py))?;
    out.set_item("priors", priors.to_vec().into_pyarray(py))?;
    out.set_item("mean_error", knn::mean_error(&p, &r, &table))?;
    Ok(out)
}
