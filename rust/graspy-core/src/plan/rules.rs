//! Candidates from the seeds' rules: seed 000 section 6.2.3's grip for the object's shape class
//! (`analyze`'s `grip`), and seed 004 section 4.2's initial grasp poses of the flat-object
//! strategy `analyze` picked. Their contacts are found by closing the hand at the pose.

use super::antipodal::pose_from_axes;
use super::Candidate;
use crate::analyze::Analysis;
use crate::grip::GripKind;
use crate::hand::Hand;
use crate::quality::contact::{cross3, dot3, normalize3, V3};
use crate::support::{plane_basis, Strategy};

fn neg(v: V3) -> V3 {
    [-v[0], -v[1], -v[2]]
}

fn orthogonalize(y: V3, x: V3) -> Option<V3> {
    let d = dot3(y, x);
    normalize3([y[0] - d * x[0], y[1] - d * x[1], y[2] - d * x[2]])
}

/// Seed 000 section 6.2.3: the opposition axis through the centre of mass, the approach of the
/// recommended grip, the fingertips level with the centre of mass (section 6.2.4.1: "until the
/// fingertips are at level with the estimated object center of mass"); both senses of the
/// closing axis for a thumb against two fingers.
pub fn grip_candidates(a: &Analysis, hand: &Hand) -> Vec<Candidate> {
    let g = &a.grip;
    let x = g.approach;
    let Some(y) = orthogonalize(g.opposition_axis, x) else {
        return Vec::new();
    };
    let class = serde_json::to_value(a.shape_class).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default();
    // A parallel jaw cannot abduct fingers: on a round object it opposes across the diameter.
    let tripod = g.kind == GripKind::Tripod && hand.kind != crate::hand::HandKind::ParallelJaw;
    let strategy = if tripod { "rule:tripod".to_string() } else { format!("rule:{class}") };
    let spread = if tripod { g.opening_angle } else { 0.0 };
    // The seed's ideal puts the fingertips at the COM; short fingers on a tall object cannot get
    // there without the palm hitting it, so the same grip is also tried a quarter, a half and
    // three quarters of a finger higher up the approach (the ranking weighs the COM distance).
    let mut out = Vec::new();
    for back in [0.0, 0.25, 0.5, 0.75] {
        let d = back * hand.finger_length;
        let origin = [a.center_of_mass[0] - d * x[0], a.center_of_mass[1] - d * x[1], a.center_of_mass[2] - d * x[2]];
        // A parallel jaw is the same grasp either way round; a thumb against two fingers is not.
        let senses: &[V3] = if hand.kind == crate::hand::HandKind::ParallelJaw { &[y] } else { &[y, neg(y)] };
        for &yy in senses {
            out.push(Candidate {
                pose: pose_from_axes(origin, x, yy),
                width: hand.max_opening,
                spread,
                press: false,
                strategy: strategy.clone().into(),
                uses_support: false,
            });
        }
    }
    out
}

pub use crate::quality::closing::PRESS_HOVER;

/// Seed 004 section 4.2's initial grasp poses for the strategy `analyze` picked, as the grasps
/// they lead to, marked as using the support surface.
///
/// - alpha (4.2.4.2): the palm faces down (approach -n_S); the opposing fingers close along k,
///   k the bounding box's horizontal face normals (any horizontal direction, 8 sampled, for an
///   object symmetric about n_S); the fingertips land on the surface, so the pads are centred half
///   a pad above it.
/// - beta (4.2.5.2): the hand comes down at theta = 30 degrees to the surface toward the object
///   and slides the thumb under its overhanging rim; the grasp it ends in pinches the rim, the
///   thumb below (and the same pinch with the hand level), at 8 directions around a symmetric
///   object (4 otherwise), with the pads at five depths from the rim's edge.
/// - gamma (4.2.6.2): the dominant finger presses on the top, near the edge toward the support's
///   limit, to slide the object over it; graspy plans the initial pose only (the sliding is
///   non-prehensile and outside the quality model): the pads come down on the top face and
///   press, never in force closure.
pub fn strategy_candidates(a: &Analysis, hand: &Hand, points: &[crate::mesh::Vector]) -> Vec<Candidate> {
    let s = &a.support;
    let n = s.normal;
    let down = neg(n);
    let base = s.plane_offset;
    let height = s.height;
    let (u, w) = plane_basis(crate::mesh::Vector::from_array(n));
    let horizontal_axes: Vec<V3> = a
        .principal_axes
        .iter()
        .filter_map(|axis| {
            let d = dot3(*axis, n);
            (d.abs() < std::f64::consts::FRAC_1_SQRT_2).then(|| orthogonalize(*axis, n)).flatten()
        })
        .collect();
    // Symmetric about the support normal: the two horizontal extents agree.
    let symmetric = {
        let e = a.extents;
        let vertical = a.principal_axes.iter().position(|ax| dot3(*ax, n).abs() >= std::f64::consts::FRAC_1_SQRT_2);
        match vertical {
            Some(v) => {
                let others: Vec<f64> = (0..3).filter(|&i| i != v).map(|i| e[i]).collect();
                (others[0] - others[1]).abs() <= 0.02 * others[0].max(others[1])
            }
            None => false,
        }
    };
    let around = |count: usize| -> Vec<V3> {
        (0..count)
            .map(|i| {
                let t = 2.0 * std::f64::consts::PI * i as f64 / count as f64;
                let (sn, c) = t.sin_cos();
                (u * c + w * sn).to_array()
            })
            .collect()
    };
    let com = a.center_of_mass;
    let level = |h: f64| -> V3 {
        // The footprint's centre (the COM projected on the plane) raised to height h.
        let d = dot3(com, n) - base;
        [com[0] - (d - h) * n[0], com[1] - (d - h) * n[1], com[2] - (d - h) * n[2]]
    };
    let mut out = Vec::new();
    match s.strategy {
        Strategy::Alpha => {
            let ks = if symmetric || horizontal_axes.is_empty() {
                around(8)
            } else {
                horizontal_axes.iter().flat_map(|k| [*k, neg(*k)]).collect()
            };
            let pad_height = (0.5 * hand.finger_width).min(0.5 * height);
            for k in ks {
                out.push(Candidate {
                    pose: pose_from_axes(level(pad_height), down, k),
                    width: hand.max_opening,
                    spread: 0.0,
                    press: false,
                    strategy: "alpha".into(),
                    uses_support: true,
                });
            }
        }
        Strategy::Beta => {
            // Seed 004 Fig. 20: the hand comes down at theta = 30 degrees to the surface, toward
            // the object, and slides the thumb (finger 1, at -y) under the overhanging rim while
            // the fingers pass over it; closing pinches the rim. The pose tilts the approach
            // theta below horizontal (the closing axis theta off the normal); the same pinch
            // with the hand level (theta = 0) is tried too, and the pads are placed from a
            // quarter pad beyond the rim's edge to two pads inside it, since where a flat pad
            // meets a curved rim decides whether the pinch holds.
            let (t, w) = (hand.finger_thickness, hand.finger_width);
            let palm = hand.palm.as_ref().map(|p| p.size).unwrap_or([0.0; 3]);
            let palm_x = -hand.finger_length + 0.5 * w - 0.5 * palm[0];
            let directions = if symmetric || horizontal_axes.is_empty() {
                around(8)
            } else {
                horizontal_axes.iter().flat_map(|k| [*k, neg(*k)]).collect()
            };
            for outward in directions {
                let reach = points.iter().map(|p| dot3(p.to_array(), outward)).fold(f64::NEG_INFINITY, f64::max);
                let rim_top = points
                    .iter()
                    .filter(|p| dot3(p.to_array(), outward) > reach - 2.0 * w)
                    .map(|p| dot3(p.to_array(), n))
                    .fold(f64::NEG_INFINITY, f64::max)
                    - base;
                for theta in [30f64.to_radians(), 0.0] {
                    let (st, ct) = theta.sin_cos();
                    // Heights over the surface of the pose's origin H and the half opening h:
                    // the fingers' inner faces clear the rim by the safety margin, the thumb's
                    // lowest edge (its tip's underside) rests a millimetre above the surface,
                    // the palm clears it.
                    let h0 = 0.5 * ((rim_top + hand.safety_margin) / ct - t);
                    let thumb_rests = st * 0.5 * w + (h0 + t) * ct + 0.001;
                    let palm_clears = (palm_x + 0.5 * palm[0]) * st + 0.5 * palm[1] * ct + 0.001;
                    let height = thumb_rests.max(palm_clears);
                    let h = h0.max((rim_top + hand.safety_margin - height + st * 0.5 * w) / ct);
                    let opening = 2.0 * h;
                    if opening > hand.max_opening {
                        continue;
                    }
                    let x = [ct * -outward[0] - st * n[0], ct * -outward[1] - st * n[1], ct * -outward[2] - st * n[2]];
                    let y = [st * -outward[0] + ct * n[0], st * -outward[1] + ct * n[1], st * -outward[2] + ct * n[2]];
                    for inside in [-0.25 * w, 0.25 * w, 0.5 * w, w, 2.0 * w] {
                        let along = reach - dot3(com, outward) - inside;
                        let c = level(height);
                        out.push(Candidate {
                            pose: pose_from_axes([c[0] + along * outward[0], c[1] + along * outward[1], c[2] + along * outward[2]], x, y),
                            width: opening,
                            spread: 0.0,
                            press: false,
                            strategy: "beta".into(),
                            uses_support: true,
                        });
                    }
                }
            }
        }
        Strategy::Gamma => {
            let directions =
                if horizontal_axes.is_empty() { around(4) } else { horizontal_axes.iter().flat_map(|k| [*k, neg(*k)]).collect() };
            let w = hand.finger_width;
            for limit in directions {
                // The fingers come down on the top face a pad inside its edge toward the
                // support's limit, spread across that direction, and press (`press`): the
                // pads stop where they touch. The hovering pose is a safety margin up.
                let reach = points.iter().map(|p| dot3(p.to_array(), limit)).fold(f64::NEG_INFINITY, f64::max);
                let along = reach - dot3(com, limit) - w;
                let c = level(height + 0.5 * w + PRESS_HOVER);
                let y = orthogonalize(cross3(n, limit), down).unwrap_or(limit);
                let across = points.iter().map(|p| dot3(p.to_array(), y)).fold(f64::NEG_INFINITY, f64::max)
                    - points.iter().map(|p| dot3(p.to_array(), y)).fold(f64::INFINITY, f64::min);
                out.push(Candidate {
                    pose: pose_from_axes([c[0] + along * limit[0], c[1] + along * limit[1], c[2] + along * limit[2]], down, y),
                    // Both pads on the top, a pad in from its sides.
                    width: (across - 3.0 * w).clamp(hand.min_opening, hand.max_opening),
                    spread: 0.0,
                    press: true,
                    strategy: "gamma".into(),
                    uses_support: true,
                });
            }
        }
        Strategy::Classical => {}
    }
    out
}
