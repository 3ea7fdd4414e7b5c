//! One planning run from its arguments to the record `graspy plan --json` prints (docs/plan.md):
//! the run's settings read and checked, its parameters settled for the hand, the analysis, the plan,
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

/// The parameters of a run as a caller sets them (the Python `PlanOptions`): every key
/// optional ([`Default`]: 2,000 samples, 4 rotations, the default friction and pyramid, the
/// hand's torsion, seed 0, the best 20, the default torque radius and diversity distance, the
/// hand's weights), unknown keys refused. [`PlanSettings::from_value`] reads and checks them
/// once; [`PlanSettings::request`] settles them for a hand.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlanSettings {
    pub samples: usize,
    pub rotations: usize,
    pub mu: f64,
    pub cone_edges: usize,
    /// Soft-finger torsion, m; None: the hand's `contact_torsion`.
    pub torsion: Option<f64>,
    pub seed: u64,
    /// Grasps kept, best first (0: all feasible).
    pub top: usize,
    /// None: GraspIt!'s default about the analysed centre of mass.
    pub torque_radius: Option<f64>,
    /// Overrides of the hand's ranking weights, by name.
    pub weights: std::collections::BTreeMap<String, f64>,
    pub diverse: f64,
    /// [`super::PlanOptions::min_hold`].
    pub min_hold: f64,
}

impl Default for PlanSettings {
    fn default() -> Self {
        PlanSettings {
            samples: 2000,
            rotations: 4,
            mu: crate::quality::contact::DEFAULT_MU,
            cone_edges: crate::quality::contact::DEFAULT_CONE_EDGES,
            torsion: None,
            seed: 0,
            top: 20,
            torque_radius: None,
            weights: Default::default(),
            diverse: super::DEFAULT_DIVERSE,
            min_hold: super::DEFAULT_MIN_HOLD,
        }
    }
}

impl PlanSettings {
    /// Settings from an object of some of their keys ([`crate::error::options_from_value`]:
    /// an unknown key or a value of the wrong type is an error naming it), checked as
    /// [`plan_record`] checks them (the weights' names too).
    ///
    /// ```
    /// use graspy_core::plan::record::PlanSettings;
    /// let s = PlanSettings::from_value(serde_json::json!({"samples": 500, "weights": {"epsilon": 2.0}}))?;
    /// assert_eq!((s.samples, s.rotations, s.weights["epsilon"]), (500, 4, 2.0));
    /// assert!(PlanSettings::from_value(serde_json::json!({"sampels": 500})).is_err());
    /// # Ok::<(), graspy_core::Error>(())
    /// ```
    pub fn from_value(value: serde_json::Value) -> Result<PlanSettings> {
        let settings: PlanSettings = crate::error::options_from_value("plan options", value)?;
        validate_request(&settings.request_with(Weights::default().with_overrides(&settings.weight_overrides())?, 0.0))?;
        if let Some(r) = settings.torque_radius {
            check_torque_radius(r)?;
        }
        Ok(settings)
    }

    fn weight_overrides(&self) -> Vec<(String, f64)> {
        self.weights.iter().map(|(k, v)| (k.clone(), *v)).collect()
    }

    fn request_with(&self, weights: Weights, hand_torsion: f64) -> PlanRequest {
        PlanRequest {
            samples: self.samples,
            rotations: self.rotations,
            mu: self.mu,
            cone_edges: self.cone_edges,
            torsion: self.torsion.unwrap_or(hand_torsion),
            seed: self.seed,
            top: self.top,
            torque_radius: self.torque_radius,
            weights,
            diverse: self.diverse,
            min_hold: self.min_hold,
        }
    }

    /// The request of a run for `hand`: its torsion unless one is set, its weights
    /// ([`Weights::for_hand`]) with these overrides.
    pub fn request(&self, hand: &Hand) -> Result<PlanRequest> {
        Ok(self.request_with(Weights::for_hand(hand, &self.weight_overrides())?, hand.contact_torsion))
    }
}

fn check_torque_radius(r: f64) -> Result<f64> {
    if r.is_finite() && r > 0.0 {
        Ok(r)
    } else {
        Err(Error::InvalidArgument(format!("the torque radius must be a positive length, got {r}")))
    }
}

/// Checks the parameters [`plan`] takes as given: friction and torsion finite and >= 0, at
/// least one sample and one rotation, at least 3 pyramid edges, a diversity distance >= 0 (the torque radius is checked once the
/// analysis has given the centre of mass, in [`plan_record`]).
pub fn validate_request(request: &PlanRequest) -> Result<()> {
    for (name, v) in [("mu", request.mu), ("torsion", request.torsion)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(Error::InvalidArgument(format!("{name} must be finite and >= 0, got {v}")));
        }
    }
    if request.samples < 1 || request.rotations < 1 {
        return Err(Error::InvalidArgument("the number of samples and of rotations must be at least 1".into()));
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
        Some(r) => check_torque_radius(r)?,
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
