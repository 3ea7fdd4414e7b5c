//! `plan_json`: grasp planning on a mesh for a hand, with progress and Ctrl-C.

use pyo3::prelude::*;

use graspy_core::analyze::AnalyzeOptions;
use graspy_core::Error;

use crate::convert::weight_overrides;
use crate::errors::{detached, detached_with_progress, json_err, to_py_err, InputError};
use crate::hands::hand_from_canonical_json;
use crate::mesh::PyMesh;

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
pub fn plan_json(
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
