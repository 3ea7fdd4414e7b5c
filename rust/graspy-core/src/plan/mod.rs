//! `graspy plan`: grasp candidates for a hand on a mesh, checked for feasibility, scored with
//! the quality engine and the seed 000 criteria, and ranked.
//!
//! Candidates come from three sources: antipodal sampling ([`antipodal`]), the seed 000 rule for
//! the object's shape class, and the seed 004 strategy's initial grasp poses ([`rules`]).

pub mod antipodal;
pub mod geometry;
pub mod record;
pub mod rules;

use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use crate::analyze::Analysis;
use crate::hand::Hand;
use crate::mesh::Mesh;
use crate::quality::closing::{self, FingerContact, GraspPose, Pose};
use crate::quality::contact::{dot3, WrenchModel, V3};
use crate::quality::grasp::{ObjectFrame, Scorer};

/// A candidate grasp before evaluation.
#[derive(Debug, Clone)]
pub struct Candidate {
    /// `T_object_gripper`.
    pub pose: Pose,
    /// How wide the hand is open when it arrives at the pose, before closing.
    pub width: f64,
    /// A tripod's finger opening angle (seed 000 eq. 6.11), radians; 0 for parallel fingers.
    pub spread: f64,
    /// The fingers do not close: the hand comes down along the approach until its pads touch
    /// and presses (seed 004's gamma, a non-prehensile push).
    pub press: bool,
    /// Borrowed for the fixed names: a million antipodal candidates made as many allocations,
    /// whose freeing alone took a fifth of a second of a cancelled run.
    pub strategy: std::borrow::Cow<'static, str>,
    /// The strategy puts fingers on the support surface on purpose.
    pub uses_support: bool,
}

/// Weights of the ranking score (documented in docs/plan.md).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Weights {
    pub force_closure: f64,
    pub epsilon: f64,
    pub com_distance: f64,
    pub margin: f64,
    pub concavity: f64,
    pub balance: f64,
    pub pad_offset: f64,
    pub contact_patch: f64,
    pub depth: f64,
    pub load: f64,
    pub squeeze: f64,
}

impl Weights {
    /// The weights by name, in the order of the fields.
    pub fn as_pairs(&self) -> [(&'static str, f64); 11] {
        [
            ("force_closure", self.force_closure),
            ("epsilon", self.epsilon),
            ("com_distance", self.com_distance),
            ("margin", self.margin),
            ("concavity", self.concavity),
            ("balance", self.balance),
            ("pad_offset", self.pad_offset),
            ("contact_patch", self.contact_patch),
            ("depth", self.depth),
            ("load", self.load),
            ("squeeze", self.squeeze),
        ]
    }

    /// These weights with the named ones replaced; an unknown name is an error.
    pub fn with_overrides(mut self, overrides: &[(String, f64)]) -> crate::Result<Weights> {
        for (name, value) in overrides {
            let slot = match name.as_str() {
                "force_closure" => &mut self.force_closure,
                "epsilon" => &mut self.epsilon,
                "com_distance" => &mut self.com_distance,
                "margin" => &mut self.margin,
                "concavity" => &mut self.concavity,
                "balance" => &mut self.balance,
                "pad_offset" => &mut self.pad_offset,
                "contact_patch" => &mut self.contact_patch,
                "depth" => &mut self.depth,
                "load" => &mut self.load,
                "squeeze" => &mut self.squeeze,
                _ => {
                    let names: Vec<&str> = self.as_pairs().iter().map(|p| p.0).collect();
                    return Err(crate::Error::InvalidArgument(format!("unknown weight '{name}' (weights: {})", names.join(", "))));
                }
            };
            if !value.is_finite() {
                return Err(crate::Error::InvalidArgument(format!("weight '{name}' must be finite, got {value}")));
            }
            *slot = *value;
        }
        Ok(self)
    }

    /// The weights `hand` ranks with: its file's (any subset, the rest default) with the named
    /// ones replaced ([`Weights::with_overrides`]).
    pub fn for_hand(hand: &Hand, overrides: &[(String, f64)]) -> crate::Result<Weights> {
        hand.weights.unwrap_or_default().with_overrides(overrides)
    }
    /// The intercept of the logistic model whose log-odds are `intercept + score`: defined for
    /// the fitted default weights only ([`DEFAULT_HOLD_INTERCEPT`]); None for any other weights,
    /// whose scores are a ranking with no calibration.
    pub fn hold_intercept(&self) -> Option<f64> {
        (*self == Weights::default()).then_some(DEFAULT_HOLD_INTERCEPT)
    }

    /// The probability that a grasp of ranking score `score` holds ([`Weights::hold_intercept`]).
    pub fn hold_probability(&self, score: f64) -> Option<f64> {
        self.hold_intercept().map(|b| 1.0 / (1.0 + (-(b + score)).exp()))
    }
}

/// The intercept fitted with [`Weights::default`]: the weighted maximum-likelihood intercept
/// of a logistic model of `held` whose log-odds are `b + score`, the weights held at their
/// defaults, on benches/bench_sim.py's 9,863 simulated grasps (29 meshes x panda and generic,
/// each object-hand pair counted equally), rounded. Over those grasps, of those whose held-out
/// probability (the model fitted on the other objects) is 0.5-0.6, 63 % held; 0.8-0.9, 87 %;
/// 0.9-1, 95 % (benches/README.md, bench_sim).
pub const DEFAULT_HOLD_INTERCEPT: f64 = -1.83;

/// plan's default for [`PlanOptions::min_hold`]: grasps are proposed when they are more likely to
/// hold than not. Not tuned: any threshold from 0.33 to 0.7 leaves the same grasps out of the
/// simulated objects' top 10 (benches/README.md, bench_sim).
pub const DEFAULT_MIN_HOLD: f64 = 0.5;

impl Default for Weights {
    fn default() -> Self {
        // Fitted on graspy's own physics evidence (benches/bench_sim.py: plan's candidates and
        // perturbed poses of 30 objects with two hands, simulated in MuJoCo; a logistic
        // regression with weights >= 0, each object counted equally), rounded; docs/plan.md says
        // why each term is there. The seed 000 criteria and the wrench-space quality get 0:
        // once the load, the patches, the depth and the balance are known they predict nothing
        // more (they stay in `scores`, and any weight can be set).
        Weights {
            force_closure: 0.0,
            epsilon: 0.0,
            com_distance: 0.7,
            margin: 0.0,
            concavity: 0.0,
            balance: 1.3,
            pad_offset: 0.0,
            contact_patch: 0.95,
            depth: 1.25,
            load: 3.8,
            squeeze: 0.07,
        }
    }
}

#[derive(Debug, Clone)]
pub struct PlanOptions {
    pub samples: usize,
    pub rotations: usize,
    pub mu: f64,
    pub cone_edges: usize,
    pub torsion: f64,
    pub seed: u64,
    pub weights: Weights,
    pub top: usize,
    pub torque_radius: f64,
    /// Grasps whose contacts all lie within this distance of a better grasp's (each contact of
    /// one near a contact of the other) are collapsed into it, m; 0 keeps every grasp.
    pub diverse: f64,
    /// Feasible grasps less likely than this to hold ([`GraspScores::p_hold`]) are left out
    /// (counted in [`PlanStats::unlikely`]); 0 keeps them all. Grasps without a probability (a
    /// ranking with other weights than the fitted ones) are always kept.
    pub min_hold: f64,
}

/// plan's default for [`PlanOptions::diverse`] (the binding's and the CLI's too): 1 mm, so that candidates that close on the same
/// contacts (an approach turned about the grasp axis over a flat face, the same rule candidate
/// met twice) count once.
pub const DEFAULT_DIVERSE: f64 = 1e-3;

/// Whether every contact of `a` lies within `d` of a contact of `b` and every contact of `b`
/// within `d` of one of `a` (their Hausdorff distance is at most `d`, whatever the fingers' order).
fn same_contacts(a: &[FingerContact], b: &[FingerContact], d: f64) -> bool {
    let near = |p: V3, set: &[FingerContact]| set.iter().any(|q| (0..3).map(|k| (p[k] - q.point[k]).powi(2)).sum::<f64>() <= d * d);
    a.len() == b.len() && a.iter().all(|c| near(c.point, b)) && b.iter().all(|c| near(c.point, a))
}

/// Keeps, of grasps sorted best first, each one whose contacts differ from every kept grasp's
/// (by [`same_contacts`]); returns the kept grasps and how many were collapsed. Grasps are
/// bucketed by their contacts' centroid in cells of `d`, so each is compared with its neighbours
/// only.
fn collapse_repeats(grasps: Vec<PlannedGrasp>, d: f64) -> (Vec<PlannedGrasp>, usize) {
    if d <= 0.0 {
        return (grasps, 0);
    }
    let cell_of = |g: &PlannedGrasp| -> [i64; 3] {
        let n = g.contacts.len().max(1) as f64;
        [0, 1, 2].map(|k| (g.contacts.iter().map(|c| c.point[k]).sum::<f64>() / n / d).floor() as i64)
    };
    let mut cells: std::collections::HashMap<[i64; 3], Vec<usize>> = std::collections::HashMap::new();
    let mut kept: Vec<PlannedGrasp> = Vec::with_capacity(grasps.len());
    let mut collapsed = 0;
    for g in grasps {
        let c = cell_of(&g);
        // Contacts within d of each other have centroids within d: the 27 cells around suffice.
        let repeat = (-1..=1).any(|i| {
            (-1..=1).any(|j| {
                (-1..=1).any(|k| {
                    cells
                        .get(&[c[0] + i, c[1] + j, c[2] + k])
                        .is_some_and(|v| v.iter().any(|&m| same_contacts(&kept[m].contacts, &g.contacts, d)))
                })
            })
        });
        if repeat {
            collapsed += 1;
        } else {
            cells.entry(c).or_default().push(kept.len());
            kept.push(g);
        }
    }
    (kept, collapsed)
}

/// Progress of a planning run, readable from another thread: candidates evaluated of the total
/// (0 until the candidates exist). A run is stopped early by [`crate::cancel::request`].
#[derive(Debug, Default)]
pub struct Progress {
    pub done: AtomicUsize,
    pub total: AtomicUsize,
}

pub use crate::quality::grasp::GraspScores;

#[derive(Debug, Clone)]
pub struct PlannedGrasp {
    pub candidate: Candidate,
    pub contacts: Vec<FingerContact>,
    /// The contacts' span along the closing axis, m.
    pub contact_span: f64,
    pub scores: GraspScores,
    /// Seed 000 section 6.2.4.1's via-posture: the pose moved back along the approach until the
    /// fingertips clear the object by the hand's safety margin.
    pub via_posture: Pose,
    pub via_distance: f64,
}

#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct PlanStats {
    pub candidates: usize,
    pub antipodal: usize,
    pub rule: usize,
    pub strategy: usize,
    pub missed: usize,
    pub too_wide: usize,
    pub from_below: usize,
    pub collides_object: usize,
    pub collides_support: usize,
    /// Always 0 in a returned plan (a cancelled run is `Err(Cancelled)`); kept for the record's
    /// schema.
    pub cancelled: usize,
    pub feasible: usize,
    /// Feasible grasps collapsed into a better one with the same contacts ([`PlanOptions::diverse`]).
    pub repeats: usize,
    /// Feasible grasps left out as less likely to hold than [`PlanOptions::min_hold`].
    pub unlikely: usize,
}

fn column(pose: &Pose, j: usize) -> V3 {
    [pose[0][j], pose[1][j], pose[2][j]]
}

fn translate(pose: &Pose, by: V3) -> Pose {
    let mut p = *pose;
    for i in 0..3 {
        p[i][3] += by[i];
    }
    p
}

/// How far a finger of a strategy that uses the support may press into it, m.
const SUPPORT_TOUCH: f64 = 1e-3;

/// Why a candidate was rejected.
enum Rejection {
    TooWide,
    FromBelow,
    CollidesObject,
    CollidesSupport,
    Missed,
    Cancelled,
}

/// A feasible candidate's contacts and how far each finger travelled to reach its contact.
struct Closed {
    contacts: Vec<FingerContact>,
    span: f64,
    via_distance: f64,
}

/// Executes a candidate as the hand would: comes in open along the approach from the
/// via-posture (every box swept, so the path, not only the final pose, is collision-free),
/// then closes each finger (its box swept along its closing direction) until it touches.
///
/// A finger's contact is where its centre line meets the surface when that is where the pad
/// first touches (flat and convex patches under the pad), and otherwise the point the swept
/// pad touches first (an edge or a bump off the centre line).
fn execute(mesh: &Mesh, hand: &Hand, c: &Candidate, a: &Analysis, hull_points: &[V3], diagonal: f64) -> Result<Closed, Rejection> {
    let n = a.support.normal;
    // Approaching upward means coming from under the support plane.
    let x = column(&c.pose, 0);
    if dot3(x, n) > 0.05 {
        return Err(Rejection::FromBelow);
    }
    // Via-posture (seed 000 section 6.2.4.1): back along the approach until the fingertips
    // (half a pad ahead of the pose's origin) clear the object by the hand's safety margin.
    let origin = [c.pose[0][3], c.pose[1][3], c.pose[2][3]];
    let nearest = hull_points.iter().map(|v| dot3(*v, x)).fold(f64::INFINITY, f64::min);
    let via_distance = (dot3(origin, x) + 0.5 * hand.finger_width - nearest).max(0.0) + hand.safety_margin;
    let finger_set = geometry::finger_placements(hand, c.width, c.spread);
    let open = geometry::hand_boxes_at(hand, &finger_set, &vec![0.0; finger_set.len()]);
    // The open hand's path from the via-posture is each box stretched back along the approach;
    // shrunk by a hair so that a finger sliding along a face it only touches passes.
    let hair = 1e-7 * diagonal;
    for b in &open {
        let path = geometry::Obb::of(&c.pose, b).swept(0, -1.0, via_distance).grown(-hair);
        if geometry::obb_hits_mesh(mesh, &path) {
            return Err(Rejection::CollidesObject);
        }
    }
    // A strategy's fingers may touch the support (a millimetre of give for pads and rounding),
    // nothing may go through it.
    let below = |boxes: &[geometry::HandBox]| -> bool {
        boxes.iter().enumerate().any(|(i, b)| {
            let allowed = if c.uses_support && i < finger_set.len() { SUPPORT_TOUCH } else { 1e-6 };
            geometry::box_depth_below(&c.pose, b, n, a.support.plane_offset) > allowed
        })
    };
    if below(&open) {
        return Err(Rejection::CollidesSupport);
    }
    let contacts = closing::close_fingers(mesh, hand, &c.pose, &finger_set, &open[..finger_set.len()], c.width, c.press)
        .map_err(|_| Rejection::Missed)?;
    let travel: Vec<f64> = contacts.iter().map(|k| k.travel).collect();
    if below(&geometry::hand_boxes_at(hand, &finger_set, &travel)) {
        return Err(Rejection::CollidesSupport);
    }
    // The contacts' span along the closing axis must fit the stroke.
    let y = column(&c.pose, 1);
    let points: Vec<V3> = contacts.iter().map(|k| k.point).collect();
    let span = closing::span_along(&points, y);
    if !c.press && (span > hand.max_opening + 1e-9 || span < hand.min_opening - 1e-9) {
        return Err(Rejection::TooWide);
    }
    Ok(Closed { contacts, span, via_distance })
}

/// The analysis [`plan`] starts from, computed while the other threads build the mesh's ray and
/// distance index (parry's BVHs, which the planner's first ray would otherwise wait for). The
/// index's parts and the analysis's parallel steps share the cores: for 100,000 triangles on
/// this project's 2-core machine both take ~38 ms together, against ~55 ms with one BVH (whose
/// build is serial) beside the analysis.
pub fn analyze_while_indexing(
    mesh: &Mesh,
    units: Option<crate::Units>,
    options: &crate::analyze::AnalyzeOptions,
) -> crate::Result<Analysis> {
    let (analysis, _) = rayon::join(|| crate::analyze::analyze(mesh, units, options), || mesh.index());
    analysis
}

/// Plans grasps: candidates, contacts, feasibility, quality, criteria, rank. Returns the `top`
/// best feasible grasps (all when `top` is 0) and counts of what was rejected and why.
///
/// ```
/// use graspy_core::analyze::AnalyzeOptions;
/// use graspy_core::hand::Hand;
/// use graspy_core::plan::{analyze_while_indexing, plan, PlanOptions, Weights, DEFAULT_DIVERSE};
/// use graspy_core::{LoadOptions, Mesh};
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../objects/box_c.obj");
/// let mesh = Mesh::load(std::path::Path::new(path), &LoadOptions::default())?;
/// let hand = Hand::preset("panda")?;
/// let a = analyze_while_indexing(&mesh, None, &AnalyzeOptions::new(hand.clone()))?;
/// let options = PlanOptions {
///     samples: 300,
///     rotations: 4,
///     mu: 0.5,
///     cone_edges: 8,
///     torsion: hand.contact_torsion,
///     seed: 0,
///     weights: Weights::default(),
///     top: 5,
///     torque_radius: 0.05,
///     diverse: DEFAULT_DIVERSE,
///     min_hold: 0.0,
/// };
/// let (grasps, stats) = plan(&mesh, &a, &hand, &options, None)?;
/// // The box lies on its 12 x 8 cm face: the panda's 8 cm stroke takes it across its 4 cm
/// // height or its 8 cm width; the best grasp first.
/// assert!(!grasps.is_empty() && grasps.len() <= 5 && stats.feasible >= grasps.len());
/// assert!(grasps.windows(2).all(|w| w[0].scores.score >= w[1].scores.score));
/// assert!(grasps.iter().all(|g| g.contacts.len() == 2 && g.contact_span <= hand.max_opening + 1e-9));
/// # Ok::<(), graspy_core::Error>(())
/// ```
///
/// With `progress`, counts evaluated candidates there. [`crate::cancel::request`] stops the run
/// within a candidate or a chunk of rays: the result is then `Err(Cancelled)`.
pub fn plan(
    mesh: &Mesh,
    a: &Analysis,
    hand: &Hand,
    options: &PlanOptions,
    progress: Option<&Progress>,
) -> crate::Result<(Vec<PlannedGrasp>, PlanStats)> {
    let mut stats = PlanStats::default();
    let mut candidates = antipodal::antipodal_candidates(
        mesh,
        &antipodal::AntipodalParams {
            samples: options.samples,
            rotations: options.rotations,
            mu: options.mu,
            min_opening: hand.min_opening,
            max_opening: hand.max_opening,
            pre_opening: hand.safety_margin,
            down: [-a.support.normal[0], -a.support.normal[1], -a.support.normal[2]],
            seed: options.seed,
        },
    )?;
    stats.antipodal = candidates.len();
    let grip = rules::grip_candidates(a, hand);
    stats.rule = grip.len();
    candidates.extend(grip);
    let strategies = rules::strategy_candidates(a, hand, mesh.vertices());
    stats.strategy = strategies.len();
    candidates.extend(strategies);
    stats.candidates = candidates.len();
    if let Some(p) = progress {
        p.total.store(candidates.len(), Ordering::Relaxed);
    }

    let model =
        WrenchModel { center: a.center_of_mass, torque_radius: options.torque_radius, edges: options.cone_edges, torsion: options.torsion };
    let diagonal = {
        let (lo, hi) = mesh.bounds();
        (hi - lo).length()
    };
    let frame = ObjectFrame { center_of_mass: a.center_of_mass, principal_axes: a.principal_axes, diagonal, mass: a.mass };
    let scorer = Scorer { mesh, hand, frame, model, mu: options.mu, weights: options.weights };
    // The via-posture only needs the object's extreme points: its hull's vertices, which the
    // analysis kept (all vertices when its hull failed).
    let all_vertices: Vec<V3>;
    let hull_points: &[V3] = if a.hull_vertices.is_empty() {
        all_vertices = mesh.vertices().iter().map(|v| v.to_array()).collect();
        &all_vertices
    } else {
        &a.hull_vertices
    };
    // In chunks, checked before each: a cancelled run skips the rest of a million candidates a
    // chunk at a time, without touching each one's slot (writing an `Err` per candidate took a
    // third of a second after the request). Boxed so that rejected candidates' slots stay small.
    const CHUNK: usize = 64;
    let evaluated: Vec<Vec<Result<Box<PlannedGrasp>, Rejection>>> = candidates
        .par_chunks(CHUNK)
        .map(|chunk| {
            if crate::cancel::requested() {
                return vec![Err(Rejection::Cancelled)];
            }
            chunk
                .iter()
                .map(|c| {
                    let outcome = execute(mesh, hand, c, a, hull_points, diagonal);
                    if let Some(p) = progress {
                        p.done.fetch_add(1, Ordering::Relaxed);
                    }
                    let Closed { contacts, span, via_distance } = outcome?;
                    let grasp = GraspPose { pose: c.pose, opening: c.width, spread: c.spread, press: c.press };
                    let scores = scorer.scores(&grasp, &contacts);
                    let x = column(&c.pose, 0);
                    let via_posture = translate(&c.pose, [-via_distance * x[0], -via_distance * x[1], -via_distance * x[2]]);
                    Ok(Box::new(PlannedGrasp { candidate: c.clone(), contact_span: span, contacts, scores, via_posture, via_distance }))
                })
                .collect()
        })
        .collect();
    // Decided from this run's own results, not the flag, which another thread's scope may have
    // cleared since.
    // The flag too: a chunk running when it was set has scores whose hulls stopped short.
    if crate::cancel::requested() || evaluated.iter().any(|chunk| matches!(chunk.first(), Some(Err(Rejection::Cancelled)))) {
        // Freeing the grasps closed so far (a million allocations at `-n 1000000`) would hold
        // the return for a fifth of a second; a thread of its own frees them instead.
        let garbage = (evaluated, candidates);
        // (When no thread can be started, the closure, and the garbage with it, is dropped here.)
        let _ = std::thread::Builder::new().name("graspy-free".into()).spawn(move || drop(garbage));
        return Err(crate::Error::Cancelled);
    }
    let mut grasps = Vec::new();
    for e in evaluated.into_iter().flatten() {
        match e {
            Ok(g) => grasps.push(*g),
            Err(Rejection::Missed) => stats.missed += 1,
            Err(Rejection::TooWide) => stats.too_wide += 1,
            Err(Rejection::FromBelow) => stats.from_below += 1,
            Err(Rejection::CollidesObject) => stats.collides_object += 1,
            Err(Rejection::CollidesSupport) => stats.collides_support += 1,
            Err(Rejection::Cancelled) => stats.cancelled += 1,
        }
    }
    stats.feasible = grasps.len();
    // Best first; ties keep candidate order (deterministic).
    grasps.sort_by(|p, q| q.scores.score.total_cmp(&p.scores.score));
    let (grasps, repeats) = collapse_repeats(grasps, options.diverse);
    stats.repeats = repeats;
    let mut grasps = grasps;
    // After the collapse, so that a repeat of an unlikely grasp counts as a repeat.
    let before = grasps.len();
    grasps.retain(|g| g.scores.p_hold.is_none_or(|p| p >= options.min_hold));
    stats.unlikely = before - grasps.len();
    if options.top > 0 {
        grasps.truncate(options.top);
    }
    Ok((grasps, stats))
}
