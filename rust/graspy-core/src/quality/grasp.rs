//! The scores of a closed grasp and the ranking score: written once, so that `plan` ranks its
//! candidates and `score` ranks any grasp given as a pose (another planner's, a dataset's) by
//! the same numbers.
//!
//! A grasp is first closed with [`super::closing::close`]; its contacts then give:
//! - the wrench-space quality (force closure, L1 epsilon) with the hand's soft-finger torsion on
//!   pad contacts and none at edge contacts;
//! - seed 000's criteria: the centre of mass's distance from the grasp axis and the alignment
//!   with the principal axes (section 6.2.2.1), the grasping margin and curvature around the
//!   contacts and the fingers' balance (section 6.2.4);
//! - the pad-aware terms (docs/quality.md): where on its pad each contact lies
//!   ([`GraspScores::pad_offset`]), the contact patch ([`GraspScores::contact_patch`]), the
//!   edge contacts, and the grasp's depth: how far the object between the fingers lies inside
//!   the closing region rather than beyond the fingertips ([`grasp_depth`]).
//!
//! The ranking score is a weighted sum of these terms ([`crate::plan::Weights`]).

use serde::Serialize;

use super::closing::{finger_contact_torsion, FingerContact, GraspPose, Pose};
use super::contact::{default_tangent, dot3, Contact, WrenchModel, V3};
use super::{criteria, metrics};
use crate::hand::Hand;
use crate::mesh::query::SurfacePoint;
use crate::mesh::Mesh;
use crate::plan::Weights;

/// What the scores are measured against: the object's centre of mass, principal axes and size.
#[derive(Debug, Clone, Copy)]
pub struct ObjectFrame {
    pub center_of_mass: V3,
    pub principal_axes: [V3; 3],
    /// The diagonal of the mesh's bounding box, m (normalises the centre-of-mass distance).
    pub diagonal: f64,
    /// The object's mass, kg (the load the grip holds against gravity).
    pub mass: f64,
}

/// Standard gravity, m/s^2.
pub const GRAVITY: f64 = 9.806_65;

/// The scores of one closed grasp (keys of a grasps file's `scores`, docs/quality.md).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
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
    /// The worst contact's offset from its pad's centre, as a fraction of half the pad's width
    /// (0 at the centre, 1 on the pad's edge, the fingertip's included).
    pub pad_offset: f64,
    /// The smallest contact patch of the fingers as a fraction of a square pad (finger_width^2),
    /// at most 1.
    pub contact_patch: f64,
    /// How many fingers touch with an edge or a corner of their box instead of their pad.
    pub edge_contacts: usize,
    /// How far behind the fingertips' edge the middle of the object between the fingers lies,
    /// m ([`grasp_depth`]; negative: the object's middle is beyond the fingertips).
    pub depth: f64,
    /// The object's weight against what the grip holds ([`load_ratio`]): above 1 the grip
    /// cannot hold the object still in its worst orientation.
    pub load_ratio: f64,
    /// The largest angle between a finger's pushing direction (its closing direction; a
    /// pressing pad's, the approach) and the surface's inward normal at its contact, rad. Beyond
    /// the friction cone's half angle atan(mu) the squeeze itself makes the contact slip: the
    /// object is pushed out of the closing hand (Nguyen's antipodal condition, with the force
    /// the hand actually applies).
    pub squeeze_angle: f64,
    /// The weighted ranking score.
    pub score: f64,
    /// The probability that the grasp holds through a lift and a shake, `1 / (1 + exp(-(b +
    /// score)))` with the intercept `b` fitted together with the ranking's weights
    /// ([`crate::plan::Weights::hold_intercept`]); None when the weights are not the fitted ones
    /// (a hand's own weights, or any weight overridden), whose scores have no calibration.
    pub p_hold: Option<f64>,
}

/// Local surface probes around a contact: (cos of the largest normal deviation, mean rise of
/// the surface over the tangent plane / radius), a ring of 8 points `radius` away.
pub fn probe(mesh: &Mesh, c: &SurfacePoint, radius: f64) -> (f64, f64) {
    let n = c.inward_normal;
    let u = default_tangent(n);
    let v = super::contact::cross3(n, u);
    let ring: Vec<V3> = (0..8)
        .map(|k| {
            let t = std::f64::consts::FRAC_PI_4 * k as f64;
            let (s, co) = t.sin_cos();
            [0, 1, 2].map(|i| c.point[i] + radius * (co * u[i] + s * v[i]))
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

fn column(pose: &Pose, j: usize) -> V3 {
    [pose[0][j], pose[1][j], pose[2][j]]
}

/// How far behind the fingertips' edge (x = finger_width / 2 in the gripper frame) the middle
/// of the object between the fingers lies, along the approach, m: the object's chord along the
/// approach through the contacts' midpoint, from where it enters to where it leaves, and its
/// middle. A grasp on a cylinder whose axis lies beyond the fingertips has a negative depth.
/// When the midpoint is not inside the object (a ring's hole), the midpoint itself is taken.
pub fn grasp_depth(mesh: &Mesh, hand: &Hand, pose: &Pose, points: &[V3]) -> f64 {
    let n = points.len().max(1) as f64;
    let mid = [0, 1, 2].map(|k| points.iter().map(|p| p[k]).sum::<f64>() / n);
    let x = column(pose, 0);
    let origin = [pose[0][3], pose[1][3], pose[2][3]];
    let mid_x = dot3([mid[0] - origin[0], mid[1] - origin[1], mid[2] - origin[2]], x);
    let reach = {
        let (lo, hi) = mesh.bounds();
        (hi - lo).length()
    };
    let middle = if mesh.contains(mid) {
        let ahead = mesh.first_surface_distance(mid, x, reach).unwrap_or(0.0);
        let behind = mesh.first_surface_distance(mid, [-x[0], -x[1], -x[2]], reach).unwrap_or(0.0);
        mid_x + 0.5 * (ahead - behind)
    } else {
        mid_x
    };
    0.5 * hand.finger_width - middle
}

/// How much of what the grip can hold the object's weight asks for, in the worst orientation of
/// the grasp (graspy's holding model, docs/quality.md): the larger of
/// - the torque m g d of gravity about the grasp axis (d the centre of mass's distance from it)
///   over the torsion the contacts resist, F sum_k (gamma_k + 2/3 mu a_k): each finger pressing
///   with the hand's grip force F, its pad's soft-finger torsion gamma_k (0 at an edge contact)
///   and the spread of its patch (a uniform pressure over a disc of the patch's area, radius
///   a_k = sqrt(A_k / pi), resists 2/3 mu a_k per unit force);
/// - the weight m g over the friction the fingers hold it with, mu sum_k F (pulled along the
///   pads).
///
/// Above 1 the grip cannot hold the object still; the ratio rises with the object's mass and
/// with the grasp axis's distance from the centre of mass, and falls with the patches.
pub fn load_ratio(hand: &Hand, contacts: &[FingerContact], mu: f64, mass: f64, com_distance: f64) -> f64 {
    let force = hand.grip_force;
    let weight = mass * GRAVITY;
    let torsion: f64 =
        contacts.iter().map(|c| finger_contact_torsion(hand, c) + 2.0 / 3.0 * mu * (c.patch_area / std::f64::consts::PI).sqrt()).sum();
    let rotating = if com_distance.is_finite() { weight * com_distance / (force * torsion).max(1e-300) } else { f64::INFINITY };
    rotating.max(sliding_ratio(hand, contacts.len(), mu, mass))
}

/// The object's weight over the friction the fingers can hold it with, m g / (mu n F): above 1
/// no grasp of this hand lifts it (pulled along the pads, the fingers slip whatever the pose).
pub fn sliding_ratio(hand: &Hand, fingers: usize, mu: f64, mass: f64) -> f64 {
    mass * GRAVITY / (mu * hand.grip_force * fingers as f64).max(1e-300)
}

/// [`GraspScores::squeeze_angle`]: the largest angle between a finger's pushing direction and
/// the inward normal at its contact, rad.
pub fn squeeze_angle(hand: &Hand, grasp: &GraspPose, contacts: &[FingerContact]) -> f64 {
    let placements = crate::plan::geometry::finger_placements(hand, grasp.opening, grasp.spread);
    let approach = column(&grasp.pose, 0);
    placements
        .iter()
        .zip(contacts)
        .map(|(f, c)| {
            let d = if grasp.press { approach } else { super::closing::to_object(&grasp.pose, f.direction, 0.0) };
            dot3(d, c.inward_normal).clamp(-1.0, 1.0).acos()
        })
        .fold(0.0, f64::max)
}

/// The wrench-model contacts of a closed grasp (the hand's torsion on its pads, none at edge
/// contacts), for friction `mu`.
pub fn wrench_contacts(hand: &Hand, contacts: &[FingerContact], mu: f64) -> Vec<Contact> {
    contacts
        .iter()
        .map(|c| Contact { point: c.point, normal: c.inward_normal, tangent: None, mu, torsion: Some(finger_contact_torsion(hand, c)) })
        .collect()
}

/// What grasps are scored with: the object, the hand, the wrench model and friction, and the
/// ranking weights.
#[derive(Debug, Clone, Copy)]
pub struct Scorer<'a> {
    pub mesh: &'a Mesh,
    pub hand: &'a Hand,
    pub frame: ObjectFrame,
    pub model: WrenchModel,
    pub mu: f64,
    pub weights: Weights,
}

impl Scorer<'_> {
    /// The scores of a grasp closed at `grasp` with `contacts` ([`super::closing::close`]).
    pub fn scores(&self, grasp: &GraspPose, contacts: &[FingerContact]) -> GraspScores {
        grasp_scores(self, grasp, contacts)
    }

    /// Closes the hand at every pose and scores what it holds, in parallel: what `plan`
    /// computes for its own candidates, for any grasp set. `Err(Cancelled)` after
    /// [`crate::cancel::request`] (checked per grasp).
    ///
    /// The panda taking a 12 x 8 x 4 cm box from above, across its 8 cm width at its centre,
    /// and the same pose 5 cm along the box, where the fingers close on one end:
    ///
    /// ```
    /// use graspy_core::hand::Hand;
    /// use graspy_core::plan::{antipodal::pose_from_axes, Weights};
    /// use graspy_core::quality::closing::GraspPose;
    /// use graspy_core::quality::grasp::{ObjectFrame, Scorer};
    /// use graspy_core::quality::WrenchModel;
    /// use graspy_core::{LoadOptions, Mesh};
    /// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../objects/box_c.obj");
    /// let mesh = Mesh::load(std::path::Path::new(path), &LoadOptions::default())?;
    /// let hand = Hand::preset("panda")?;
    /// let centre = [0.0, 0.0, 0.02];
    /// let scorer = Scorer {
    ///     mesh: &mesh,
    ///     hand: &hand,
    ///     frame: ObjectFrame { center_of_mass: centre, principal_axes: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]], diagonal: 0.15, mass: 0.384 },
    ///     model: WrenchModel { center: centre, torque_radius: 0.05, edges: 8, torsion: hand.contact_torsion },
    ///     mu: 0.5,
    ///     weights: Weights::default(),
    /// };
    /// // Approach straight down (-z), close along y.
    /// let at = |x: f64| GraspPose { pose: pose_from_axes([x, 0.0, 0.02], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]), opening: 0.08, spread: 0.0, press: false };
    /// let outcomes = scorer.score_poses(&[at(0.0), at(0.05)])?;
    /// let (middle, end) = (outcomes[0].scores.unwrap(), outcomes[1].scores.unwrap());
    /// // Both pinch the 8 cm faces in force closure, 8 cm apart; at the end the weight's
    /// // torque about the grasp axis is larger, and the ranking says so.
    /// assert!(middle.force_closure && end.force_closure);
    /// assert!((outcomes[0].contacts[0].point[1].abs() - 0.04).abs() < 1e-9);
    /// assert!(middle.com_distance < end.com_distance && middle.score > end.score);
    /// # Ok::<(), graspy_core::Error>(())
    /// ```
    pub fn score_poses(&self, grasps: &[GraspPose]) -> crate::Result<Vec<PoseOutcome>> {
        use rayon::prelude::*;
        grasps
            .par_iter()
            .map(|g| {
                crate::cancel::check()?;
                let open_collision = super::closing::open_hand_collides(self.mesh, self.hand, g);
                let outcome = match super::closing::close(self.mesh, self.hand, g) {
                    Ok(contacts) => {
                        let scores = self.scores(g, &contacts);
                        PoseOutcome { open_collision, contacts, scores: Some(scores) }
                    }
                    Err(_) => PoseOutcome { open_collision, contacts: Vec::new(), scores: None },
                };
                // Again after the scores, whose hulls stop short when cancelled.
                crate::cancel::check()?;
                Ok(outcome)
            })
            .collect()
    }
}

fn grasp_scores(scorer: &Scorer<'_>, grasp: &GraspPose, contacts: &[FingerContact]) -> GraspScores {
    let Scorer { mesh, hand, frame, model, mu, weights } = *scorer;
    let model = &model;
    let weights = &weights;
    let wrenches = super::contact::primitive_wrenches(&wrench_contacts(hand, contacts, mu), model);
    let (rank, epsilon) = metrics::epsilon_l1(&wrenches);
    let points: Vec<V3> = contacts.iter().map(|c| c.point).collect();
    let com_distance = criteria::com_distance(&points, frame.center_of_mass);
    let axis_alignment = criteria::axis_alignment(&points, &frame.principal_axes);
    let radius = 0.5 * hand.finger_width;
    let probes: Vec<(f64, f64)> = contacts
        .iter()
        .map(|c| {
            let p = SurfacePoint { point: c.point, inward_normal: c.inward_normal, triangle: c.triangle, distance: c.travel };
            probe(mesh, &p, radius)
        })
        .collect();
    let margin = probes.iter().map(|p| p.0).fold(1.0, f64::min);
    let concavity = probes.iter().map(|p| p.1).sum::<f64>() / probes.len().max(1) as f64;
    let spread = contacts.iter().map(|c| c.travel).fold(f64::NEG_INFINITY, f64::max)
        - contacts.iter().map(|c| c.travel).fold(f64::INFINITY, f64::min);
    let balance = (1.0 - spread / grasp.opening.max(1e-12)).clamp(0.0, 1.0);
    let w = hand.finger_width;
    let pad_offset = contacts.iter().map(|c| c.pad_offset(w)).fold(0.0, f64::max);
    let contact_patch = contacts.iter().map(|c| (c.patch_area / (w * w)).min(1.0)).fold(1.0, f64::min);
    let edge_contacts = contacts.iter().filter(|c| c.on_edge).count();
    let depth = grasp_depth(mesh, hand, &grasp.pose, &points);
    let load_ratio = load_ratio(hand, contacts, mu, frame.mass, com_distance);
    let squeeze_angle = squeeze_angle(hand, grasp, contacts);
    let mut scores = GraspScores {
        force_closure: epsilon > 0.0,
        epsilon,
        rank,
        com_distance,
        axis_alignment,
        margin,
        concavity,
        balance,
        pad_offset,
        contact_patch,
        edge_contacts,
        depth,
        load_ratio,
        squeeze_angle,
        score: 0.0,
        p_hold: None,
    };
    scores.score = ranking_score(&scores, weights, frame.diagonal, w, mu);
    // The fitted model never saw an object its grip could not carry (the heaviest simulated
    // object is 1.1 kg against the 7 kg a panda's friction carries), and its load term is
    // bounded: physics decides there instead, as the simulation does (it slips).
    scores.p_hold =
        weights.hold_probability(scores.score).map(|p| if sliding_ratio(hand, contacts.len(), mu, frame.mass) > 1.0 { 0.0 } else { p });
    scores
}

/// The ranking terms of a grasp's scores, by weight name (docs/plan.md): each is 0 for the
/// worst grasp and about 1 for the best.
pub fn ranking_terms(s: &GraspScores, diagonal: f64, finger_width: f64, mu: f64) -> [(&'static str, f64); 11] {
    let half = 0.5 * finger_width;
    let com = if s.com_distance.is_finite() { 1.0 - (s.com_distance / diagonal).min(1.0) } else { 0.0 };
    [
        ("force_closure", f64::from(u8::from(s.force_closure))),
        ("epsilon", s.epsilon),
        ("com_distance", com),
        ("margin", s.margin),
        ("concavity", s.concavity.clamp(-1.0, 1.0)),
        ("balance", s.balance),
        ("pad_offset", 1.0 - s.pad_offset.min(1.0)),
        ("contact_patch", s.contact_patch),
        ("depth", (s.depth / half).clamp(-1.0, 1.0)),
        // Decades of headroom: 1 at a hundredth of what the grip holds, 0 at all of it, -0.5 at
        // ten times (most grasps lie between 0.01 and 1, where a linear term would be flat).
        ("load", (-s.load_ratio.log10()).clamp(-1.0, 2.0) / 2.0),
        // 1 where every finger pushes along the normal, 0 at the friction cone's edge, below
        // beyond it (down to -1).
        ("squeeze", (1.0 - s.squeeze_angle / mu.atan().max(1e-9)).clamp(-1.0, 1.0)),
    ]
}

/// [`ranking_terms`] of a grasp's scores, NaN for each term of a grasp that did not close.
pub fn ranking_terms_of(s: Option<&GraspScores>, diagonal: f64, finger_width: f64, mu: f64) -> [(&'static str, f64); 11] {
    match s {
        Some(s) => ranking_terms(s, diagonal, finger_width, mu),
        None => {
            let placeholder = GraspScores {
                force_closure: false,
                epsilon: 0.0,
                rank: 0,
                com_distance: f64::NAN,
                axis_alignment: f64::NAN,
                margin: 0.0,
                concavity: 0.0,
                balance: 0.0,
                pad_offset: 0.0,
                contact_patch: 0.0,
                edge_contacts: 0,
                depth: 0.0,
                load_ratio: f64::NAN,
                squeeze_angle: f64::NAN,
                score: 0.0,
                p_hold: None,
            };
            ranking_terms(&placeholder, diagonal, finger_width, mu).map(|(name, _)| (name, f64::NAN))
        }
    }
}

/// The weighted sum of [`ranking_terms`].
pub fn ranking_score(s: &GraspScores, weights: &Weights, diagonal: f64, finger_width: f64, mu: f64) -> f64 {
    let terms = ranking_terms(s, diagonal, finger_width, mu);
    let w = weights.as_pairs();
    terms.iter().map(|(name, value)| w.iter().find(|(n, _)| n == name).map_or(0.0, |(_, wv)| wv * value)).sum()
}

/// A grasp given as a pose, closed and scored ([`Scorer::score_poses`]).
#[derive(Debug, Clone)]
pub struct PoseOutcome {
    /// The open hand at the pose already overlaps the object (plan would never propose it).
    pub open_collision: bool,
    /// One contact per finger; empty when a finger met nothing.
    pub contacts: Vec<FingerContact>,
    /// None when a finger met nothing.
    pub scores: Option<GraspScores>,
}

/// The names of [`score_values`], in its order.
pub const SCORE_NAMES: [&str; 16] = [
    "force_closure",
    "epsilon",
    "rank",
    "com_distance",
    "axis_alignment",
    "margin",
    "concavity",
    "balance",
    "pad_offset",
    "contact_patch",
    "edge_contacts",
    "depth",
    "load_ratio",
    "squeeze_angle",
    "score",
    "p_hold",
];

/// A grasp's scores as numbers in the order of [`SCORE_NAMES`] (force closure as 0 or 1, a
/// missing `p_hold` as NaN).
pub fn score_values(s: &GraspScores) -> [f64; 16] {
    [
        f64::from(u8::from(s.force_closure)),
        s.epsilon,
        s.rank as f64,
        s.com_distance,
        s.axis_alignment,
        s.margin,
        s.concavity,
        s.balance,
        s.pad_offset,
        s.contact_patch,
        s.edge_contacts as f64,
        s.depth,
        s.load_ratio,
        s.squeeze_angle,
        s.score,
        s.p_hold.unwrap_or(f64::NAN),
    ]
}
