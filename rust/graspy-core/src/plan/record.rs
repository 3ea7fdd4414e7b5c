//! One planning run from its arguments to the record `graspy plan --json` prints (docs/plan.md):
//! the analysis options from their JSON, the run's parameters checked, the analysis, the plan,
//! and each planned grasp with its pose, quaternion, axes, contacts, pads and via-posture.

use serde_json::{json, Value};

use super::{analyze_while_indexing, plan, PlanOptions, PlannedGrasp, Progress, Weights};
use crate::analyze::AnalyzeOptions;
use crate::error::{Error, Result};
use crate::hand::Hand;
use crate::mesh::{Mesh, Units};
use crate::quality::closing::quat_xyzw;

/// The parameters of one run besides the analysis options (the CLI's and the Python API's
/// `plan` arguments).
#[derive(Debug, Clone)]
pub struct PlanRequest {
    pub samples: usize,
    pub rotations: usize,
    pub mu: f64,
    pub cone_edges: usize,
    pub torsion: f64,
    pub seed: u64,
    pub top: usize,
    /// None: GraspIt!'s default about the analysed centre of mass
    /// ([`crate::quality::default_torque_radius`]).
    pub torque_radius: Option<f64>,
    pub weights: Weights,
    pub diverse: f64,
    /// [`PlanOptions::min_hold`].
    pub min_hold: f64,
}

/// The analysis options of a run for `hand` from a JSON object of any of `density`,
/// `hand_size`, `hand_spread`, `sos_ks`, `support_normal` (3 numbers), `top_reachable`,
/// `deformable` and `deformation_allowed`; keys that are missing, null or of another type keep
/// [`AnalyzeOptions::new`]'s values, except `hand_size` and `hand_spread`, which are then
/// unset. Text that is not JSON is an error.
pub fn analyze_options_from_json(hand: Hand, text: &str) -> Result<AnalyzeOptions> {
    let a: Value = serde_json::from_str(text).map_err(|e| Error::InvalidArgument(e.to_string()))?;
    let mut options = AnalyzeOptions::new(hand);
    let get = |k: &str| a.get(k).cloned().unwrap_or(Value::Null);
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
    Ok(options)
}

/// Checks the parameters [`plan`] takes as given: friction and torsion finite and >= 0, at
/// least 3 pyramid edges, a diversity distance >= 0 (the torque radius is checked once the
/// analysis has given the centre of mass, in [`plan_record`]).
pub fn validate_request(request: &PlanRequest) -> Result<()> {
    for (name, v) in [("mu", request.mu), ("torsion", request.torsion)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(Error::InvalidArgument(format!("{name} must be finite and >= 0, got {v}")));
        }
    }
    if request.cone_edges < 3 {
        return Err(Error::InvalidArgument(format!("the friction pyramid needs at least 3 edges, got {}", request.cone_edges)));
    }
    if !(request.diverse.is_finite() && request.diverse >= 0.0) {
        return Err(Error::InvalidArgument(format!("the diversity distance must be a length >= 0, got {}", request.diverse)));
    }
    if !(0.0..=1.0).contains(&request.min_hold) {
        return Err(Error::InvalidArgument(format!("the least probability of holding must be in [0, 1], got {}", request.min_hold)));
    }
    Ok(())
}

/// One planned grasp as the record lists it: `T_object_gripper` (row-major 4x4), its
/// `position`, `quat_xyzw` ([`quat_xyzw`]), `approach_axis` and `closing_axis` (the pose's x and
/// y columns), the opening `width`, the `contact_span`, the `contacts`, their inward `normals`
/// and `pads` (position on the pad, patch area, whether on the pad's edge, finger travel), the
/// candidate's `strategy`, `uses_support`, `finger_spread` and `press`, the `via_posture` (seed
/// 000 section 6.2.4.1) and the `scores`.
pub fn grasp_record(g: &PlannedGrasp) -> Value {
    let p = &g.candidate.pose;
    json!({
        "T_object_gripper": p,
        "position": [p[0][3], p[1][3], p[2][3]],
        "quat_xyzw": quat_xyzw(p),
        "approach_axis": [p[0][0], p[1][0], p[2][0]],
        "closing_axis": [p[0][1], p[1][1], p[2][1]],
        "width": g.candidate.width,
        "contact_span": g.contact_span,
        "contacts": g.contacts.iter().map(|c| c.point).collect::<Vec<_>>(),
        "normals": g.contacts.iter().map(|c| c.inward_normal).collect::<Vec<_>>(),
        "pads": g.contacts.iter().map(|c| json!({
            "position": c.pad_position, "patch_area": c.patch_area, "on_edge": c.on_edge, "travel": c.travel,
        })).collect::<Vec<_>>(),
        "strategy": g.candidate.strategy,
        "uses_support": g.candidate.uses_support,
        "finger_spread": g.candidate.spread,
        "press": g.candidate.press,
        "via_posture": {"T_object_gripper": g.via_posture, "distance": g.via_distance},
        "scores": g.scores,
    })
}

/// A whole run: checks `request` ([`validate_request`]), analyses `mesh` with `options` while
/// its index builds ([`analyze_while_indexing`]), settles the torque radius (the request's,
/// which must be a positive length, or the default about the centre of mass), plans with
/// `options.hand` ([`plan`], counting into `progress`), and returns the record: the `grasps`
/// ([`grasp_record`]), the plan's `stats`, the `torque_radius` used, the analysis's
/// `center_of_mass`, `shape_class` and support `strategy`, and the ranking `weights`.
pub fn plan_record(
    mesh: &Mesh,
    units: Option<Units>,
    options: &AnalyzeOptions,
    request: &PlanRequest,
    progress: Option<&Progress>,
) -> Result<Value> {
    validate_request(request)?;
    let analysis = analyze_while_indexing(mesh, units, options)?;
    let r = match request.torque_radius {
        Some(r) if r.is_finite() && r > 0.0 => r,
        Some(r) => return Err(Error::InvalidArgument(format!("the torque radius must be a positive length, got {r}"))),
        None => crate::quality::default_torque_radius(mesh.vertices(), analysis.center_of_mass),
    };
    let plan_options = PlanOptions {
        samples: request.samples,
        rotations: request.rotations,
        mu: request.mu,
        cone_edges: request.cone_edges,
        torsion: request.torsion,
        seed: request.seed,
        weights: request.weights,
        top: request.top,
        torque_radius: r,
        diverse: request.diverse,
        min_hold: request.min_hold,
    };
    let (grasps, stats) = plan(mesh, &analysis, &options.hand, &plan_options, progress)?;
    Ok(json!({
        "grasps": grasps.iter().map(grasp_record).collect::<Vec<_>>(),
        "stats": stats,
        "torque_radius": r,
        "center_of_mass": analysis.center_of_mass,
        "shape_class": analysis.shape_class,
        "strategy": analysis.support.strategy,
        "weights": request.weights,
    }))
}
