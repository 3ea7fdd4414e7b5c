//! `graspy plan`: grasp candidates for a hand on a mesh, checked for feasibility, scored with
//! the quality engine and the seed 000 criteria, and ranked.
//!
//! Candidates come from three sources: antipodal sampling ([`antipodal`]), the seed 000 rule for
//! the object's shape class, and the seed 004 strategy's initial grasp poses ([`rules`]).

pub mod antipodal;
pub mod geometry;
pub mod rules;

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use rayon::prelude::*;

use crate::analyze::Analysis;
use crate::hand::Hand;
use crate::mesh::query::SurfacePoint;
use crate::mesh::Mesh;
use crate::quality::closing::Pose;
use crate::quality::contact::{dot3, Contact, WrenchModel, V3};
use crate::quality::{criteria, metrics};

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
    pub strategy: String,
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
}

impl Weights {
    /// The weights by name, in the order of the fields.
    pub fn as_pairs(&self) -> [(&'static str, f64); 6] {
        [
            ("force_closure", self.force_closure),
            ("epsilon", self.epsilon),
            ("com_distance", self.com_distance),
            ("margin", self.margin),
            ("concavity", self.concavity),
            ("balance", self.balance),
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
}

impl Default for Weights {
    fn default() -> Self {
        Weights { force_closure: 1.0, epsilon: 4.0, com_distance: 1.0, margin: 0.5, concavity: 0.2, balance: 0.5 }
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
}

/// Progress of a planning run, readable from another thread: candidates evaluated of the total
/// (0 until the candidates exist), and a flag that stops the run early.
#[derive(Debug, Default)]
pub struct Progress {
    pub done: AtomicUsize,
    pub total: AtomicUsize,
    pub cancel: AtomicBool,
}

/// Scores of one planned grasp.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct GraspScores {
    pub force_closure: bool,
    pub epsilon: f64,
    pub rank: usize,
    pub com_distance: f64,
    pub axis_alignment: f64,
    /// Seed 000's grasping margin: the cosine of the largest normal deviation found a pad's
    /// half width around each contact (1 on a flat face, lower near edges).
    pub margin: f64,
    /// Seed 000's curvature criterion: the surface's mean rise over the tangent plane a pad's
    /// half width around the contacts, over that half width (positive on concave surfaces).
    pub concavity: f64,
    /// Seed 000's finger-extension criterion: 1 - (largest - smallest finger travel) / opening.
    pub balance: f64,
    /// The weighted rank score.
    pub score: f64,
}

#[derive(Debug, Clone)]
pub struct PlannedGrasp {
    pub candidate: Candidate,
    pub contacts: Vec<SurfacePoint>,
    /// The contacts' span along the closing axis, m.
    pub width: f64,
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
    pub cancelled: usize,
    pub feasible: usize,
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

/// How far, as a fraction of its width, a pad is taken to give where it presses on the surface.
const PAD_COMPLIANCE: f64 = 0.1;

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
    contacts: Vec<SurfacePoint>,
    travel: Vec<f64>,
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
    let mut contacts = Vec::with_capacity(finger_set.len());
    let mut travel = Vec::with_capacity(finger_set.len());
    for (f, b) in finger_set.iter().zip(&open) {
        if c.press {
            let reach = 2.0 * rules::PRESS_HOVER + 0.5 * hand.finger_width;
            let hit = geometry::sweep_obb(mesh, &geometry::Obb::of(&c.pose, b), 0, 1.0, reach).ok_or(Rejection::Missed)?;
            // Under the pad's centre when the top is flat there; else where the pad touches.
            let x = apply(&c.pose, [1.0, 0.0, 0.0], 0.0);
            let centre = mesh.cast_ray(apply(&c.pose, f.origin, 1.0), x, reach + hand.finger_width);
            contacts.push(match centre {
                Some(r) if r.distance <= hit.distance + 0.5 * hand.finger_width + PAD_COMPLIANCE * hand.finger_width => r,
                _ => SurfacePoint { point: hit.point, inward_normal: hit.inward_normal, triangle: hit.triangle, distance: hit.distance },
            });
            travel.push(0.0);
            continue;
        }
        // The closing direction is along the finger box's own y axis.
        let sign = geometry::roll_about_x(f.direction, -f.roll)[1].signum();
        let hit = geometry::sweep_obb(mesh, &geometry::Obb::of(&c.pose, b), 1, sign, c.width).ok_or(Rejection::Missed)?;
        // Soft pads press into the surface by a few millimetres: where the centre line meets
        // the surface that close to the stop (a flat face, a concave wall the pad spans), the
        // contact is on the centre line; elsewhere, where the pad first touches.
        let centre = mesh.cast_ray(apply(&c.pose, f.origin, 1.0), apply(&c.pose, f.direction, 0.0), c.width);
        let contact = match centre {
            Some(r) if r.distance <= hit.distance + PAD_COMPLIANCE * hand.finger_width => r,
            _ => pad_contact(mesh, hand, &c.pose, f, hit.distance, c.width).unwrap_or(SurfacePoint {
                point: hit.point,
                inward_normal: hit.inward_normal,
                triangle: hit.triangle,
                distance: hit.distance,
            }),
        };
        contacts.push(contact);
        travel.push(hit.distance);
    }
    if below(&geometry::hand_boxes_at(hand, &finger_set, &travel)) {
        return Err(Rejection::CollidesSupport);
    }
    // The contacts' span along the closing axis must fit the stroke.
    let y = column(&c.pose, 1);
    let span = span_along(&contacts, y);
    if !c.press && (span > hand.max_opening + 1e-9 || span < hand.min_opening - 1e-9) {
        return Err(Rejection::TooWide);
    }
    Ok(Closed { contacts, travel, via_distance })
}

/// The contact of a finger's pad that stopped after travelling `travel`: the centroid of the
/// pad points (a 3 x 3 grid over the pad) whose line along the closing direction meets the
/// surface within a twentieth of a pad width of the stop, projected onto the surface, with
/// their mean normal. On a flat face that is the pad's centre; inside a concave wall, which the
/// pad touches with both edges, it is still the centre line; on a convex patch off the centre
/// line, or an edge, it is where the pad touches. None when no grid line touches (a thin
/// feature between the grid points): the caller then takes the swept box's witness point.
fn pad_contact(mesh: &Mesh, hand: &Hand, pose: &Pose, f: &geometry::FingerPlacement, travel: f64, reach: f64) -> Option<SurfacePoint> {
    let w = hand.finger_width;
    let tolerance = 0.05 * w;
    let mut sum = [0.0; 3];
    let mut normal = [0.0; 3];
    let mut count = 0.0;
    for along_x in [-0.5 * w, 0.0, 0.5 * w] {
        for along_z in [-0.5 * w, 0.0, 0.5 * w] {
            let offset = geometry::roll_about_x([along_x, 0.0, along_z], f.roll);
            let start = [f.origin[0] + offset[0], f.origin[1] + offset[1], f.origin[2] + offset[2]];
            let Some(hit) = mesh.cast_ray(apply(pose, start, 1.0), apply(pose, f.direction, 0.0), reach) else { continue };
            if hit.distance <= travel + tolerance {
                for i in 0..3 {
                    sum[i] += hit.point[i];
                    normal[i] += hit.inward_normal[i];
                }
                count += 1.0;
            }
        }
    }
    if count == 0.0 {
        return None;
    }
    let centroid = [sum[0] / count, sum[1] / count, sum[2] / count];
    let on_surface = mesh.closest_surface_points(&[centroid]).into_iter().next().flatten()?;
    Some(SurfacePoint {
        point: on_surface.point,
        inward_normal: crate::quality::contact::normalize3(normal).unwrap_or(on_surface.inward_normal),
        triangle: on_surface.triangle,
        distance: travel,
    })
}

/// The contacts' extent along a unit axis.
fn span_along(contacts: &[SurfacePoint], axis: V3) -> f64 {
    let along: Vec<f64> = contacts.iter().map(|p| dot3(p.point, axis)).collect();
    along.iter().fold(f64::NEG_INFINITY, |m, &v| m.max(v)) - along.iter().fold(f64::INFINITY, |m, &v| m.min(v))
}

/// A point (w = 1) or a direction (w = 0) of the gripper frame in the object frame.
fn apply(pose: &Pose, p: V3, w: f64) -> V3 {
    let mut out = [0.0; 3];
    for (i, o) in out.iter_mut().enumerate() {
        *o = pose[i][0] * p[0] + pose[i][1] * p[1] + pose[i][2] * p[2] + w * pose[i][3];
    }
    out
}

/// Local surface probes around a contact: (cos of the largest normal deviation, mean rise of
/// the surface over the tangent plane / radius), a ring of 8 points `radius` away.
fn probe(mesh: &Mesh, c: &SurfacePoint, radius: f64) -> (f64, f64) {
    let n = c.inward_normal;
    let u = crate::quality::contact::default_tangent(n);
    let v = crate::quality::contact::cross3(n, u);
    let ring: Vec<V3> = (0..8)
        .map(|k| {
            let t = std::f64::consts::FRAC_PI_4 * k as f64;
            let (s, co) = t.sin_cos();
            [
                c.point[0] + radius * (co * u[0] + s * v[0]),
                c.point[1] + radius * (co * u[1] + s * v[1]),
                c.point[2] + radius * (co * u[2] + s * v[2]),
            ]
        })
        .collect();
    let hits = mesh.closest_surface_points(&ring);
    let mut worst: f64 = 1.0;
    let mut rise = 0.0;
    let mut count = 0.0;
    for h in hits.into_iter().flatten() {
        worst = worst.min(dot3(h.inward_normal, n));
        // Height of the surface above the tangent plane, toward outside (-n): positive when the
        // surface rises around the contact (concave).
        rise += -dot3([h.point[0] - c.point[0], h.point[1] - c.point[1], h.point[2] - c.point[2]], n);
        count += 1.0;
    }
    (worst.max(0.0), if count > 0.0 { rise / count / radius } else { 0.0 })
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
/// With `progress`, counts evaluated candidates there; when its `cancel` is set, the remaining
/// candidates are skipped (counted as `cancelled`).
pub fn plan(mesh: &Mesh, a: &Analysis, hand: &Hand, options: &PlanOptions, progress: Option<&Progress>) -> (Vec<PlannedGrasp>, PlanStats) {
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
    );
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
    // The via-posture only needs the object's extreme points: its hull's vertices, which the
    // analysis kept (all vertices when its hull failed).
    let all_vertices: Vec<V3>;
    let hull_points: &[V3] = if a.hull_vertices.is_empty() {
        all_vertices = mesh.vertices().iter().map(|v| v.to_array()).collect();
        &all_vertices
    } else {
        &a.hull_vertices
    };
    let evaluated: Vec<Result<PlannedGrasp, Rejection>> = candidates
        .into_par_iter()
        .map(|c| {
            if progress.is_some_and(|p| p.cancel.load(Ordering::Relaxed)) {
                return Err(Rejection::Cancelled);
            }
            let outcome = execute(mesh, hand, &c, a, hull_points, diagonal);
            if let Some(p) = progress {
                p.done.fetch_add(1, Ordering::Relaxed);
            }
            let Closed { contacts, travel, via_distance } = outcome?;
            let grasp: Vec<Contact> =
                contacts.iter().map(|p| Contact { point: p.point, normal: p.inward_normal, tangent: None, mu: options.mu }).collect();
            let wrenches = crate::quality::contact::primitive_wrenches(&grasp, &model);
            let (rank, epsilon) = metrics::epsilon_l1(&wrenches);
            let points: Vec<V3> = contacts.iter().map(|p| p.point).collect();
            let com_distance = criteria::com_distance(&points, a.center_of_mass);
            let axis_alignment = criteria::axis_alignment(&points, &a.principal_axes);
            let radius = 0.5 * hand.finger_width;
            let probes: Vec<(f64, f64)> = contacts.iter().map(|p| probe(mesh, p, radius)).collect();
            let margin = probes.iter().map(|p| p.0).fold(1.0, f64::min);
            let concavity = probes.iter().map(|p| p.1).sum::<f64>() / probes.len() as f64;
            let spread = travel.iter().fold(f64::NEG_INFINITY, |m, &t| m.max(t)) - travel.iter().fold(f64::INFINITY, |m, &t| m.min(t));
            let balance = (1.0 - spread / c.width.max(1e-12)).clamp(0.0, 1.0);
            let w = &options.weights;
            let force_closure = epsilon > 0.0;
            let score = w.force_closure * f64::from(u8::from(force_closure))
                + w.epsilon * epsilon
                + w.com_distance * (1.0 - (com_distance / diagonal).min(1.0))
                + w.margin * margin
                + w.concavity * concavity.clamp(-1.0, 1.0)
                + w.balance * balance;
            let x = column(&c.pose, 0);
            let via_posture = translate(&c.pose, [-via_distance * x[0], -via_distance * x[1], -via_distance * x[2]]);
            let width = span_along(&contacts, column(&c.pose, 1));
            Ok(PlannedGrasp {
                candidate: c,
                width,
                contacts,
                scores: GraspScores { force_closure, epsilon, rank, com_distance, axis_alignment, margin, concavity, balance, score },
                via_posture,
                via_distance,
            })
        })
        .collect();
    let mut grasps = Vec::new();
    for e in evaluated {
        match e {
            Ok(g) => grasps.push(g),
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
    if options.top > 0 {
        grasps.truncate(options.top);
    }
    (grasps, stats)
}
