//! The quality engine: closing and scoring grasps, robust quality, wrench-space batches, object
//! wrench spaces, torque radii, the seed 000 visual criteria and the peers' conventions.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use graspy_core::quality::{self as quality, BatchInput, BatchOptions, WrenchModel};
use graspy_core::Error;

use crate::convert::{array2, poses_from, rows3, weight_overrides};
use crate::errors::{detached, interruptible, to_py_err, InputError};
use crate::hands::PyHand;
use crate::mesh::PyMesh;

/// Closes the hand at each grasp (poses (n, 16) row-major T_object_gripper, openings (n,),
/// spreads (n,)) with the core's one closing model and scores what it holds, as plan scores its
/// candidates. Returns a dict of arrays, NaN (or false) where the hand closed on nothing:
/// `closed`, `open_collision` (n,); `contacts`, `normals` (n, f, 3); `travel`, `patch_area`,
/// `on_edge` (n, f); `pad_position` (n, f, 2); one (n,) array per score; and `terms` (n, t),
/// the ranking terms the score weighs, named by `term_names`.
#[pyfunction]
#[pyo3(signature = (mesh, hand, poses, openings, spreads, *, center, principal_axes, torque_radius, mu, cone_edges, torsion, mass, weights=None, presses=None))]
pub fn score_poses<'py>(
    py: Python<'py>,
    mesh: &PyMesh,
    hand: &PyHand,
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
    weights: Option<std::collections::BTreeMap<String, f64>>,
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
    let hand = (*hand.inner).clone();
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
    let overrides = weight_overrides(weights);
    let weights = graspy_core::plan::Weights::for_hand(&hand, &overrides).map_err(to_py_err)?;
    let inner = mesh.inner.clone();
    let fingers = graspy_core::quality::closing::fingers(hand.kind, 1.0, hand.inter_finger_distance).len();
    let hand_width = hand.finger_width;
    let diagonal = {
        let (lo, hi) = inner.bounds();
        (hi - lo).length()
    };
    let outcomes = interruptible(py, move || {
        let model = WrenchModel { center, torque_radius, edges: cone_edges, torsion };
        graspy_core::quality::validate_model(&model)?;
        graspy_core::quality::closing::validate_grasps(&grasps)?;
        if !(mu.is_finite() && mu >= 0.0) {
            return Err(Error::InvalidArgument(format!("mu must be finite and >= 0, got {mu}")));
        }
        let frame = graspy_core::quality::grasp::ObjectFrame { center_of_mass: center, principal_axes, diagonal, mass };
        let scorer = graspy_core::quality::grasp::Scorer { mesh: &inner, hand: &hand, frame, model, mu, weights };
        scorer.score_poses(&grasps)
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
pub fn default_weights(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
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
#[pyo3(signature = (mesh, hand, poses, openings, spreads, *, center, torque_radius, mu, cone_edges, torsion, samples=32, translation=0.003, rotation=0.05235987755982988, friction=0.1, center_of_mass=0.002, seed=0, presses=None))]
pub fn robust_quality<'py>(
    py: Python<'py>,
    mesh: &PyMesh,
    hand: &PyHand,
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
    let hand = (*hand.inner).clone();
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
    let model = WrenchModel { center, torque_radius, edges: cone_edges, torsion };
    let inner = mesh.inner.clone();
    let out = interruptible(py, move || graspy_core::quality::robust::robust_qualities(&inner, &hand, &grasps, model, mu, &noise))?;
    let dict = PyDict::new(py);
    dict.set_item("probability_force_closure", out.iter().map(|q| q.probability_force_closure).collect::<Vec<_>>().into_pyarray(py))?;
    dict.set_item("mean_epsilon", out.iter().map(|q| q.mean_epsilon).collect::<Vec<_>>().into_pyarray(py))?;
    dict.set_item("epsilon_p10", out.iter().map(|q| q.epsilon_p10).collect::<Vec<_>>().into_pyarray(py))?;
    Ok(dict)
}

/// The robust quality's default noise (the core's `RobustNoise::default`), by name.
#[pyfunction]
pub fn robust_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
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

/// Seed 004's object wrench space of `mesh`: the pyramid-edge wrenches of `samples` seeded,
/// area-weighted surface points, (samples * edges, 6).
#[pyfunction]
#[pyo3(signature = (mesh, center, torque_radius, mu=0.5, edges=8, samples=300, seed=0))]
pub fn object_wrench_space<'py>(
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
pub fn torque_radius(mesh: &PyMesh, center: [f64; 3]) -> f64 {
    graspy_core::quality::default_torque_radius(mesh.inner.vertices(), center)
}

/// Wrench-space quality of many grasps with the same number of contacts. `points`, `normals`
/// (and `tangents`) are (grasps * contacts, 3); `mu` has 1 or grasps * contacts values.
/// Returns a dict of numpy arrays: rank, force_closure, epsilon, volume, epsilon_linf.
#[pyfunction]
#[pyo3(signature = (points, normals, mu, contacts_per_grasp, center, torque_radius, edges=8, torsion=0.0, tangents=None, linf=false, volume=true, ows=None, contact_torsion=None))]
#[allow(clippy::too_many_arguments)]
pub fn quality_batch<'py>(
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
    let out = interruptible(py, move || {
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
pub fn primitive_wrenches<'py>(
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

/// Seed 000 visual criteria per grasp, a dict `com_distance` (n,), `axis_alignment` (n,), for `contacts`
/// (n * c, 3) rows with `contacts_per_grasp` c, a centre of mass and principal axes (3, 3 rows).
#[pyfunction]
pub fn visual_criteria<'py>(
    py: Python<'py>,
    contacts: PyReadonlyArray2<'py, f64>,
    contacts_per_grasp: usize,
    com: [f64; 3],
    axes: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyDict>> {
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
    let out = PyDict::new(py);
    out.set_item("com_distance", d.into_pyarray(py))?;
    out.set_item("axis_alignment", a.into_pyarray(py))?;
    Ok(out)
}

fn convention_of(name: &str) -> PyResult<graspy_core::quality::convention::Convention> {
    graspy_core::quality::convention::Convention::parse(name)
        .ok_or_else(|| InputError::new_err(format!("unknown convention '{name}' (graspy, graspit, dexnet or simox)")))
}

/// The torque radius a convention uses by default for `mesh` about `center` (the core's
/// `Convention::default_torque_radius`).
#[pyfunction]
pub fn convention_torque_radius(mesh: &PyMesh, center: [f64; 3], convention: &str) -> PyResult<f64> {
    Ok(convention_of(convention)?.default_torque_radius(&mesh.inner, center))
}

/// Simox's minOffset of its object wrench space (triangle centroids, at most `samples`).
#[pyfunction]
#[pyo3(signature = (mesh, center, largest_extent, edges=8, samples=300, seed=0))]
pub fn simox_ows_min_offset(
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
pub fn dexnet_tangents<'py>(py: Python<'py>, normals: PyReadonlyArray2<'py, f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let n = rows3("normals", &normals)?;
    let flat: Vec<f64> = n.iter().flat_map(|v| graspy_core::quality::convention::dexnet_tangent(*v)).collect();
    Ok(Array2::from_shape_vec((n.len(), 3), flat).expect("shape").into_pyarray(py))
}

/// Grasps scored in a peer's convention: dict of rank, force_closure, epsilon, volume, quality.
#[pyfunction]
#[pyo3(signature = (points, normals, mu, contacts_per_grasp, center, torque_radius, convention, edges=8, tangents=None, simox_ows_min_offset=f64::NAN))]
#[allow(clippy::too_many_arguments)]
pub fn convention_batch<'py>(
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
    let out = interruptible(py, move || {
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
