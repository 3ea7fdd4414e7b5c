//! Seed 002 section 2: the descriptors of a three-finger planar grasp (section 2.1) and its
//! nine features q1..q9 (section 2.2), for a hand pose on an object's contour.
//!
//! Conventions (graspy's where the seed draws but does not say; docs/reliability.md):
//! - Fingers are numbered as on a Barrett hand: 1 and 2 the spreading fingers (1 based at +x),
//!   3 the thumb. Contacts, forces and extensions are in that order.
//! - A finger closes along its force direction F from extension `max_extension` down to
//!   `min_extension`; its contact P is the first point of the contour it meets. A finger that
//!   starts inside the object or meets nothing makes the pose infeasible.
//! - The ideal direction N at a contact is the inward normal of its grasp region, the contour
//!   chord `region_length` long centred on the contact ("short, straight segments").
//! - A force focus is the least-squares point of the three force lines; the seed's
//!   "intersection" when they meet. Parallel lines (spread 0) have none: graspy takes the point
//!   of the least-squares family nearest the contacts' centroid (a tiny Tikhonov term).

use std::f64::consts::{FRAC_PI_2, FRAC_PI_3, FRAC_PI_6, PI};

use rayon::prelude::*;

use crate::cops::contour::{self, P2};
use crate::hand::PlanarHand;

/// The number of seed 002 features.
pub const FEATURES: usize = 9;

/// A planar hand pose: the palm centre (x, y) and the hand's y axis turned by `angle` from the
/// object's +y (counter-clockwise, rad), with the fingers spread by `spread` (theta, rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanarPose {
    pub x: f64,
    pub y: f64,
    pub angle: f64,
    pub spread: f64,
}

fn sub(a: P2, b: P2) -> P2 {
    [a[0] - b[0], a[1] - b[1]]
}

fn add(a: P2, b: P2) -> P2 {
    [a[0] + b[0], a[1] + b[1]]
}

fn scale(a: P2, s: f64) -> P2 {
    [a[0] * s, a[1] * s]
}

fn dot(a: P2, b: P2) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

fn cross(a: P2, b: P2) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

fn norm(a: P2) -> f64 {
    a[0].hypot(a[1])
}

fn rotate(a: P2, angle: f64) -> P2 {
    let (s, c) = angle.sin_cos();
    [c * a[0] - s * a[1], s * a[0] + c * a[1]]
}

/// An object's contour prepared for the features: counter-clockwise points, arc lengths, area,
/// centroid, principal extents and the concave-positive turning at each point.
#[derive(Debug, Clone)]
pub struct Outline {
    pub points: Vec<P2>,
    /// Contour length from point 0 to each point.
    pub arc: Vec<f64>,
    pub perimeter: f64,
    pub area: f64,
    pub centroid: P2,
    /// M_L and m_L of feature 5: the contour's extents along its major and minor principal axes
    /// of area (the eigenvectors of its second moment of area).
    pub major_length: f64,
    pub minor_length: f64,
    pub major_axis: P2,
    /// rho of feature 9 at each point: the turning angle of the contour there, positive where it
    /// turns clockwise (a concavity of a counter-clockwise contour), rad.
    pub turning: Vec<f64>,
}

impl Outline {
    /// From a simple polygon (as `cops::prepare` returns it); a clockwise one is reversed, keeping
    /// its first point, since the contacts' entering test and the curvature's sign need
    /// counter-clockwise order.
    pub fn new(points: Vec<P2>) -> Outline {
        let mut points = points;
        if contour::area_centroid(&points).0 < 0.0 {
            points[1..].reverse();
        }
        let n = points.len();
        let mut arc = Vec::with_capacity(n);
        let mut s = 0.0;
        for i in 0..n {
            arc.push(s);
            s += norm(sub(points[(i + 1) % n], points[i]));
        }
        let (area, centroid) = contour::area_centroid(&points);
        let (sxx, sxy, syy) = second_moments(&points, centroid);
        // The major axis is the eigenvector of the larger eigenvalue of [[sxx, sxy], [sxy, syy]].
        let angle = 0.5 * (2.0 * sxy).atan2(sxx - syy);
        let major_axis = [angle.cos(), angle.sin()];
        let minor_axis = [-major_axis[1], major_axis[0]];
        let extent = |axis: P2| {
            let (lo, hi) = points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                let v = dot(sub(*p, centroid), axis);
                (lo.min(v), hi.max(v))
            });
            hi - lo
        };
        let turning = (0..n)
            .map(|i| {
                let a = sub(points[i], points[(i + n - 1) % n]);
                let b = sub(points[(i + 1) % n], points[i]);
                -cross(a, b).atan2(dot(a, b))
            })
            .collect();
        Outline {
            major_length: extent(major_axis),
            minor_length: extent(minor_axis),
            major_axis,
            points,
            arc,
            perimeter: s,
            area: area.abs(),
            centroid,
            turning,
        }
    }

    fn len(&self) -> usize {
        self.points.len()
    }

    /// The point at contour length `s` from point 0 (wrapping).
    fn point_at(&self, s: f64) -> P2 {
        let s = s.rem_euclid(self.perimeter);
        let i = self.arc.partition_point(|&a| a <= s).saturating_sub(1);
        let n = self.len();
        let a = self.points[i];
        let b = self.points[(i + 1) % n];
        let l = norm(sub(b, a));
        let t = if l > 0.0 { ((s - self.arc[i]) / l).clamp(0.0, 1.0) } else { 0.0 };
        add(a, scale(sub(b, a), t))
    }

    /// The contour point nearest along the contour to contour length `s`.
    fn nearest_index(&self, s: f64) -> usize {
        let s = s.rem_euclid(self.perimeter);
        let n = self.len();
        let i = self.arc.partition_point(|&a| a <= s).saturating_sub(1);
        let next = if i + 1 < n { self.arc[i + 1] } else { self.perimeter };
        if next - s < s - self.arc[i] {
            (i + 1) % n
        } else {
            i
        }
    }
}

/// Second moments of area about `c`: (int x^2, int x y, int y^2) dA, for a counter-clockwise
/// polygon, as a fan of triangles from `c` (the first moments about the centroid vanish).
pub fn second_moments(points: &[P2], c: P2) -> (f64, f64, f64) {
    let n = points.len();
    let (mut xx, mut xy, mut yy) = (0.0, 0.0, 0.0);
    for i in 0..n {
        let p = sub(points[i], c);
        let q = sub(points[(i + 1) % n], c);
        let a = cross(p, q);
        xx += a * (p[0] * p[0] + p[0] * q[0] + q[0] * q[0]);
        yy += a * (p[1] * p[1] + p[1] * q[1] + q[1] * q[1]);
        xy += a * (2.0 * p[0] * p[1] + p[0] * q[1] + q[0] * p[1] + 2.0 * q[0] * q[1]);
    }
    (xx / 12.0, xy / 24.0, yy / 12.0)
}

/// Seed 002 section 2.1's descriptors of one grasp.
#[derive(Debug, Clone, PartialEq)]
pub struct Descriptors {
    /// P1..P3: finger 1, finger 2, thumb.
    pub contacts: [P2; 3],
    /// F_i: the real force directions (unit), along each finger's closing line.
    pub forces: [P2; 3],
    /// N_i: the ideal directions, the grasp regions' inward unit normals.
    pub normals: [P2; 3],
    /// The grasp regions' ends (contour points at +-region_length/2 along the contour).
    pub regions: [[P2; 2]; 3],
    /// e_i, m.
    pub extensions: [f64; 3],
    /// Contour length from point 0 to each contact.
    pub contact_arc: [f64; 3],
    /// theta, rad.
    pub spread: f64,
    /// C_C and C_G.
    pub real_focus: P2,
    pub ideal_focus: P2,
    /// delta_i: the angle between F_i and N_i, rad.
    pub deviations: [f64; 3],
    /// rho_i of feature 9 (before the psi bound), rad.
    pub curvatures: [f64; 3],
}

/// Why a pose gives no grasp.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Infeasible {
    /// A fingertip starts inside the object.
    StartsInside,
    /// A finger closes fully without touching the object.
    Misses,
    /// The three contacts are collinear (no grasp triangle).
    Degenerate,
    /// The spread is outside [0, spread_max].
    BadSpread,
}

/// The finger bases and force directions of a pose, in the object's plane: finger 1, finger 2,
/// thumb.
pub fn fingers(hand: &PlanarHand, pose: &PlanarPose) -> [(P2, P2); 3] {
    let (s, c) = pose.spread.sin_cos();
    let local = [(hand.finger_base, [-s, -c]), ([-hand.finger_base[0], hand.finger_base[1]], [s, -c]), (hand.thumb_base, [0.0, 1.0])];
    let origin = [pose.x, pose.y];
    local.map(|(base, force)| (add(origin, rotate(base, pose.angle)), rotate(force, pose.angle)))
}

/// Where a finger closing along `force` from its `base` first meets the contour: (extension,
/// edge index, position along the edge). The fingertip is at base - e force for e from
/// `max_extension` down to `min_extension`.
fn first_contact(outline: &Outline, hand: &PlanarHand, base: P2, force: P2) -> Result<(f64, usize, f64), Infeasible> {
    let n = outline.len();
    let mut best: Option<(f64, usize, f64)> = None;
    for i in 0..n {
        let a = outline.points[i];
        let b = outline.points[(i + 1) % n];
        let edge = sub(b, a);
        // base - e force = a + t edge  =>  e (-force) - t edge = a - base.
        let det = cross(scale(force, -1.0), scale(edge, -1.0));
        if det == 0.0 {
            continue;
        }
        let r = sub(a, base);
        let e = cross(r, scale(edge, -1.0)) / det;
        let t = cross(scale(force, -1.0), r) / det;
        if !(0.0..=1.0).contains(&t) || e < hand.min_extension || e > hand.max_extension {
            continue;
        }
        if best.is_none_or(|(be, _, _)| e > be) {
            best = Some((e, i, t));
        }
    }
    let Some((e, i, t)) = best else {
        // No crossing on the whole stroke: it lies outside the object (a miss) or inside it.
        let start = sub(base, scale(force, hand.max_extension));
        return Err(if inside(&outline.points, start) { Infeasible::StartsInside } else { Infeasible::Misses });
    };
    // The first crossing met while closing must enter the object: the force points inward
    // (to the left of a counter-clockwise edge).
    let edge = sub(outline.points[(i + 1) % n], outline.points[i]);
    if cross(edge, force) <= 0.0 {
        return Err(Infeasible::StartsInside);
    }
    Ok((e, i, t))
}

/// Whether `p` is inside the polygon (crossing number of a ray along +x).
fn inside(points: &[P2], p: P2) -> bool {
    let n = points.len();
    let mut odd = false;
    for k in 0..n {
        let (a, b) = (points[k], points[(k + 1) % n]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if x > p[0] {
                odd = !odd;
            }
        }
    }
    odd
}

/// The least-squares point of lines (point, unit direction), pulled by a vanishing Tikhonov
/// term toward `anchor` so that parallel lines give the point of their family nearest it.
fn focus(lines: &[(P2, P2); 3], anchor: P2) -> P2 {
    let (mut a11, mut a12, mut a22, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(p, d) in lines {
        // Projector onto the line's normal: I - d d^T.
        let (m11, m12, m22) = (1.0 - d[0] * d[0], -d[0] * d[1], 1.0 - d[1] * d[1]);
        a11 += m11;
        a12 += m12;
        a22 += m22;
        b1 += m11 * p[0] + m12 * p[1];
        b2 += m12 * p[0] + m22 * p[1];
    }
    let eps = 1e-9 * (a11 + a22);
    let (a11, a22) = (a11 + eps, a22 + eps);
    let (b1, b2) = (b1 + eps * anchor[0], b2 + eps * anchor[1]);
    let det = a11 * a22 - a12 * a12;
    [(a22 * b1 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det]
}

/// Seed 002 section 2.1's descriptors of `pose` on `outline`, or why it is no grasp.
pub fn descriptors(outline: &Outline, hand: &PlanarHand, pose: &PlanarPose) -> Result<Descriptors, Infeasible> {
    if !(pose.spread >= 0.0 && pose.spread <= hand.spread_max) {
        return Err(Infeasible::BadSpread);
    }
    let lines = fingers(hand, pose);
    let mut contacts = [[0.0; 2]; 3];
    let mut normals = [[0.0; 2]; 3];
    let mut regions = [[[0.0; 2]; 2]; 3];
    let mut extensions = [0.0; 3];
    let mut contact_arc = [0.0; 3];
    let mut deviations = [0.0; 3];
    let mut curvatures = [0.0; 3];
    let n = outline.len();
    let step = outline.perimeter / n as f64;
    // Feature 9's window: k steps of the contour reach the positioning error lambda.
    let k = ((hand.positioning_error / step).round() as usize).max(1);
    for (f, &(base, force)) in lines.iter().enumerate() {
        let (e, i, t) = first_contact(outline, hand, base, force)?;
        let a = outline.points[i];
        let b = outline.points[(i + 1) % n];
        let p = add(a, scale(sub(b, a), t));
        let s = outline.arc[i] + t * norm(sub(b, a));
        let half = 0.5 * hand.region_length;
        let (r0, r1) = (outline.point_at(s - half), outline.point_at(s + half));
        let chord = sub(r1, r0);
        let l = norm(chord);
        let normal = if l > 0.0 { [-chord[1] / l, chord[0] / l] } else { [-(b[1] - a[1]), b[0] - a[0]] };
        let normal = scale(normal, 1.0 / norm(normal));
        contacts[f] = p;
        normals[f] = normal;
        regions[f] = [r0, r1];
        extensions[f] = e;
        contact_arc[f] = s;
        deviations[f] = dot(force, normal).clamp(-1.0, 1.0).acos();
        let centre = outline.nearest_index(s);
        let kf = k as f64;
        curvatures[f] = (-(k as isize)..=(k as isize))
            .map(|j| (1.0 - j.unsigned_abs() as f64 / kf) * outline.turning[(centre as isize + j).rem_euclid(n as isize) as usize])
            .sum();
    }
    let triangle = 0.5 * cross(sub(contacts[1], contacts[0]), sub(contacts[2], contacts[0])).abs();
    if !(triangle > 1e-12 * outline.area) {
        return Err(Infeasible::Degenerate);
    }
    let centroid = scale(add(add(contacts[0], contacts[1]), contacts[2]), 1.0 / 3.0);
    let real_focus = focus(&[(contacts[0], lines[0].1), (contacts[1], lines[1].1), (contacts[2], lines[2].1)], centroid);
    let ideal_focus = focus(&[(contacts[0], normals[0]), (contacts[1], normals[1]), (contacts[2], normals[2])], centroid);
    Ok(Descriptors {
        contacts,
        forces: [lines[0].1, lines[1].1, lines[2].1],
        normals,
        regions,
        extensions,
        contact_arc,
        spread: pose.spread,
        real_focus,
        ideal_focus,
        deviations,
        curvatures,
    })
}

/// The interior angles of the triangle p0 p1 p2.
fn triangle_angles(p: &[P2; 3]) -> [f64; 3] {
    let angle = |a: P2, b: P2, c: P2| {
        let u = sub(b, a);
        let v = sub(c, a);
        cross(u, v).abs().atan2(dot(u, v))
    };
    [angle(p[0], p[1], p[2]), angle(p[1], p[2], p[0]), angle(p[2], p[0], p[1])]
}

/// Seed 002 section 2.2's nine features, in order: force line, real focus deviation, finger
/// extension, finger spread, real focus centering, finger limit, point arrangement, triangle
/// size, contact curvature. 0 is ideal (q8 and q9 are bounded below by positive values); each
/// formula carries the seed's normalisation, so that a middle-quality grasp scores about 1
/// (section 2.3; docs/reliability.md gives the middle grasp of each).
pub fn features(outline: &Outline, hand: &PlanarHand, d: &Descriptors) -> [f64; FEATURES] {
    let mu = hand.friction;
    let eta = hand.optimal_extension;
    let lambda = hand.positioning_error;
    let psi = hand.curvature_threshold;
    let [e1, e2, e3] = d.extensions;
    // q1, force line: 4/3 (d1^2 + d2^2 + d3^2) / atan^2(mu).
    let q1 = 4.0 / 3.0 * d.deviations.iter().map(|x| x * x).sum::<f64>() / mu.atan().powi(2);
    // q2, real focus deviation: 2 D / (eta mu).
    let q2 = 2.0 * norm(sub(d.real_focus, d.ideal_focus)) / (eta * mu);
    // q3, finger extension.
    let q3 = ((e1 - e2).powi(2) + (e2 - e3).powi(2) + (e3 - e1).powi(2)) / (eta * eta);
    // q4, finger spread: (pi/6) / (pi/2 - theta) - 1 above pi/3, else 0.
    let q4 = if d.spread > FRAC_PI_3 { FRAC_PI_6 / (FRAC_PI_2 - d.spread) - 1.0 } else { 0.0 };
    // q5, real focus centering: 4 D_C / (M_L + m_L).
    let q5 = 4.0 * norm(sub(d.real_focus, outline.centroid)) / (outline.major_length + outline.minor_length);
    // q6, finger limit: sum of ((e_i - eta) / lambda)^2 over fingers beyond eta.
    // (An empty float sum is -0.0; adding 0.0 makes it +0.)
    let q6 = 0.0 + d.extensions.iter().filter(|&&e| e > eta).map(|e| ((e - eta) / lambda).powi(2)).sum::<f64>();
    // q7, point arrangement: 3 / (2 pi) sum |angle - pi/3|.
    let q7 = 3.0 / (2.0 * PI) * triangle_angles(&d.contacts).iter().map(|a| (a - FRAC_PI_3).abs()).sum::<f64>();
    // q8, triangle size: A / (4 A_S2).
    let triangle = 0.5 * cross(sub(d.contacts[1], d.contacts[0]), sub(d.contacts[2], d.contacts[0])).abs();
    let q8 = outline.area / (4.0 * triangle);
    // q9, contact curvature: 3 psi - (rho_1 + rho_2 + rho_3), each rho_i at most psi.
    let q9 = 3.0 * psi - d.curvatures.iter().map(|&r| r.min(psi)).sum::<f64>();
    [q1, q2, q3, q4, q5, q6, q7, q8, q9]
}

/// Descriptors and features of many poses on one contour, in parallel.
pub fn evaluate(outline: &Outline, hand: &PlanarHand, poses: &[PlanarPose]) -> Vec<Result<(Descriptors, [f64; FEATURES]), Infeasible>> {
    poses
        .par_iter()
        .map(|pose| {
            let d = descriptors(outline, hand, pose)?;
            let q = features(outline, hand, &d);
            Ok((d, q))
        })
        .collect()
}

/// How `candidate_poses` samples the hand over an object.
#[derive(Debug, Clone, Copy)]
pub struct Sampling {
    /// Hand orientations over a full turn.
    pub angles: usize,
    /// Spreads from 0 to `spread_max`.
    pub spreads: usize,
    /// Palm positions across the closing direction (through the object's width) ...
    pub across: usize,
    /// ... and along it (a quarter of the object's depth either side of its centroid).
    pub along: usize,
}

impl Default for Sampling {
    fn default() -> Sampling {
        Sampling { angles: 36, spreads: 6, across: 9, along: 5 }
    }
}

/// A grid of hand poses over the object: every orientation and spread, with the palm moved
/// across the closing direction over the object's width and along it around the centroid.
pub fn candidate_poses(outline: &Outline, hand: &PlanarHand, sampling: &Sampling) -> Vec<PlanarPose> {
    let mut poses = Vec::new();
    let lin = |count: usize, k: usize| if count <= 1 { 0.5 } else { k as f64 / (count - 1) as f64 };
    for a in 0..sampling.angles.max(1) {
        let angle = 2.0 * PI * a as f64 / sampling.angles.max(1) as f64;
        let across_axis = rotate([1.0, 0.0], angle);
        let along_axis = rotate([0.0, 1.0], angle);
        let range = |axis: P2| {
            outline.points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                let v = dot(sub(*p, outline.centroid), axis);
                (lo.min(v), hi.max(v))
            })
        };
        let (lo, hi) = range(across_axis);
        let (lo_y, hi_y) = range(along_axis);
        // The hand's closing lines are offset from its centre: centre the thumb/fingers span on
        // the object, so that a symmetric object is grasped symmetrically.
        let mid = 0.5 * (hand.thumb_base[1] + hand.finger_base[1]);
        for s in 0..sampling.spreads.max(1) {
            let spread = hand.spread_max * lin(sampling.spreads, s);
            for i in 0..sampling.across.max(1) {
                // Across: from 10 % to 90 % of the width, so every line can meet the object.
                let u = lo + (hi - lo) * (0.1 + 0.8 * lin(sampling.across, i));
                for j in 0..sampling.along.max(1) {
                    let v = 0.5 * (lo_y + hi_y) + 0.25 * (hi_y - lo_y) * (2.0 * lin(sampling.along, j) - 1.0) - mid;
                    let centre = add(outline.centroid, add(scale(across_axis, u), scale(along_axis, v)));
                    poses.push(PlanarPose { x: centre[0], y: centre[1], angle, spread });
                }
            }
        }
    }
    poses
}
