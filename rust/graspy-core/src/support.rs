//! The object on its support surface: seed 004 section 4.1 properties and the section 4.3
//! taxonomy (Fig. 25) that picks a flat-object grasp strategy.
//!
//! The object rests on its lowest point along the support normal n, so the support plane is
//! {x : x.n = min_v v.n}.

use parry3d_f64::math::Vector;

use crate::error::{Error, Result};
use crate::hull::{convex_hull, convex_hull_2d, enclosed_volume, Hull};

/// Default share of the object-plus-shadow hull left empty above which the object-surface
/// combination counts as non-convex (seed 004 section 4.1.4).
pub const DEFAULT_NON_CONVEXITY_THRESHOLD: f64 = 0.1;

/// Seed 004 section 4.2: the strategies, and the classical (Simox-planned) grasp otherwise.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Strategy {
    Alpha,
    Beta,
    Gamma,
    Classical,
}

/// What cannot be read from a mesh, and the hand's thresholds.
#[derive(Debug, Clone)]
pub struct SupportInput {
    /// Unit normal of the support plane, pointing away from it.
    pub normal: Vector,
    /// Seed 004 eps1 and eps2, m.
    pub eps1: f64,
    pub eps2: f64,
    /// Seed 004 s_hand, m.
    pub hand_spread: f64,
    /// Seed 004 section 4.1.3; a flag because it depends on the robot and the scene.
    pub top_reachable: bool,
    /// Seed 004 section 4.1.5.
    pub deformable: bool,
    pub deformation_allowed: bool,
    pub non_convexity_threshold: f64,
}

#[derive(Debug, Clone, serde::Serialize)]
pub struct SupportProperties {
    /// Support normal used (unit).
    pub normal: [f64; 3],
    /// Offset of the support plane along the normal (the lowest point's height), m.
    pub plane_offset: f64,
    /// sup |(o - s).n|: the height of the object above the plane, m.
    pub height: f64,
    /// s_obj: the smallest width of the object's footprint (its projection on the plane), m.
    pub spread: f64,
    /// The largest width of the footprint, m (for reference).
    pub footprint_length: f64,
    /// eps1 <= height < eps2.
    pub flat: bool,
    /// height < eps1.
    pub two_dimensional: bool,
    /// s_hand > s_obj.
    pub directly_graspable: bool,
    /// 1 - V(O) / V(conv(O u S_O)): the share of the hull of the object and its shadow on the
    /// plane that the object does not fill.
    pub non_convexity: f64,
    /// non_convexity above the threshold: S_O u O is not convex.
    pub non_convex_with_surface: bool,
    pub top_reachable: bool,
    pub deformable: bool,
    pub deformation_allowed: bool,
    pub strategy: Strategy,
    /// Why this strategy, in the words of the taxonomy.
    pub reason: String,
    pub eps1: f64,
    pub eps2: f64,
    pub hand_spread: f64,
    pub non_convexity_threshold: f64,
}

/// Validates and normalises a support normal.
pub fn unit_normal(n: [f64; 3]) -> Result<Vector> {
    let v = Vector::from_array(n);
    let len = v.length();
    if !(len.is_finite() && len > 1e-12) {
        return Err(Error::InvalidArgument(format!(
            "the support normal must be a non-zero finite vector, got [{}, {}, {}]",
            n[0], n[1], n[2]
        )));
    }
    Ok(v / len)
}

/// An orthonormal basis (u, w) of the plane orthogonal to the unit vector `n`.
pub fn plane_basis(n: Vector) -> (Vector, Vector) {
    let helper = if n.x.abs() < 0.9 { Vector::X } else { Vector::Y };
    let u = (helper - n * helper.dot(n)).normalize();
    (u, n.cross(u))
}

/// Support properties of a solid of volume `volume` with surface points `points`.
/// `hull` is the convex hull of `points` (None when it could not be built).
pub fn support_properties(points: &[Vector], hull: Option<&Hull>, volume: f64, input: &SupportInput) -> SupportProperties {
    let n = input.normal;
    let (base, top) = crate::principal::span(points, n);
    let height = top - base;

    let (u, w) = plane_basis(n);
    let footprint: Vec<[f64; 2]> = points.iter().map(|p| [p.dot(u), p.dot(w)]).collect();
    let outline = convex_hull_2d(&footprint);
    let (spread, footprint_length) = widths(&outline);

    let non_convexity = match hull {
        Some(hull) => {
            let mut with_shadow = hull.vertices.clone();
            with_shadow.extend(hull.vertices.iter().map(|&p| p - n * (p.dot(n) - base)));
            match convex_hull(&with_shadow) {
                Ok(h) => {
                    let v = enclosed_volume(&h.vertices, &h.triangles).abs();
                    if v > 0.0 {
                        (1.0 - volume / v).max(0.0)
                    } else {
                        0.0
                    }
                }
                Err(_) => 0.0,
            }
        }
        None => 0.0,
    };
    let non_convex = non_convexity > input.non_convexity_threshold;
    let flat = input.eps1 <= height && height < input.eps2;
    let two_dimensional = height < input.eps1;
    let directly_graspable = input.hand_spread > spread;
    let (strategy, reason) =
        taxonomy(flat, two_dimensional, input.top_reachable, directly_graspable, non_convex, input.deformable && input.deformation_allowed);
    SupportProperties {
        normal: n.to_array(),
        plane_offset: base,
        height,
        spread,
        footprint_length,
        flat,
        two_dimensional,
        directly_graspable,
        non_convexity,
        non_convex_with_surface: non_convex,
        top_reachable: input.top_reachable,
        deformable: input.deformable,
        deformation_allowed: input.deformation_allowed,
        strategy,
        reason: reason.to_string(),
        eps1: input.eps1,
        eps2: input.eps2,
        hand_spread: input.hand_spread,
        non_convexity_threshold: input.non_convexity_threshold,
    }
}

/// Seed 004 section 4.3 (Fig. 25). Layer 1: flat or two-dimensional, else classical. Layer 2 and
/// 3, as the text assigns the strategies: alpha for top-reachable, directly graspable objects
/// (and for top-reachable two-dimensional ones that may be deformed, whatever their size);
/// beta where the object-surface combination is non-convex; gamma otherwise (not top-reachable
/// and convex, or not directly graspable and convex). The figure itself is not in the text, so
/// the order of the checks is graspy's reading: alpha is tried first, then beta, then gamma.
/// A two-dimensional object cannot be taken by its sides, so alpha needs permission to deform it.
pub fn taxonomy(
    flat: bool,
    two_dimensional: bool,
    top_reachable: bool,
    directly_graspable: bool,
    non_convex: bool,
    may_deform: bool,
) -> (Strategy, &'static str) {
    if !flat && !two_dimensional {
        return (Strategy::Classical, "not flat: a classical grasp planner applies");
    }
    if two_dimensional {
        if top_reachable && may_deform {
            return (Strategy::Alpha, "two-dimensional, top-reachable and may be deformed");
        }
    } else if top_reachable && directly_graspable {
        return (Strategy::Alpha, "flat, top-reachable and directly graspable");
    }
    if non_convex {
        return (Strategy::Beta, "flat with a non-convex object-surface combination");
    }
    if !top_reachable {
        (Strategy::Gamma, "flat, not top-reachable and convex with the surface")
    } else if two_dimensional {
        (Strategy::Gamma, "two-dimensional, convex with the surface and may not be deformed")
    } else {
        (Strategy::Gamma, "flat, not directly graspable and convex with the surface")
    }
}

/// Minimum and maximum width of a convex polygon (counter-clockwise): the minimum over edges of
/// the farthest vertex from the edge's line, and the diameter.
pub fn widths(polygon: &[[f64; 2]]) -> (f64, f64) {
    if polygon.len() < 2 {
        return (0.0, 0.0);
    }
    let mut diameter: f64 = 0.0;
    for i in 0..polygon.len() {
        for j in i + 1..polygon.len() {
            let (dx, dy) = (polygon[j][0] - polygon[i][0], polygon[j][1] - polygon[i][1]);
            diameter = diameter.max((dx * dx + dy * dy).sqrt());
        }
    }
    if polygon.len() < 3 {
        return (0.0, diameter);
    }
    let mut min_width = f64::INFINITY;
    for i in 0..polygon.len() {
        let (p, q) = (polygon[i], polygon[(i + 1) % polygon.len()]);
        let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
        let len = (dx * dx + dy * dy).sqrt();
        if len == 0.0 {
            continue;
        }
        let farthest = polygon.iter().map(|r| ((r[0] - p[0]) * dy - (r[1] - p[1]) * dx).abs() / len).fold(0.0, f64::max);
        min_width = min_width.min(farthest);
    }
    (if min_width.is_finite() { min_width } else { 0.0 }, diameter)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn widths_of_a_rectangle() {
        let rect = [[0.0, 0.0], [3.0, 0.0], [3.0, 1.0], [0.0, 1.0]];
        let (w, d) = widths(&rect);
        assert!((w - 1.0).abs() < 1e-12);
        assert!((d - 10f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn taxonomy_follows_the_seed_examples() {
        // Pill box on a table: flat, top-reachable, directly graspable.
        assert_eq!(taxonomy(true, false, true, true, false, false).0, Strategy::Alpha);
        // Plate: flat, too wide, non-convex (rim).
        assert_eq!(taxonomy(true, false, true, false, true, false).0, Strategy::Beta);
        // Book on a table: flat, too wide, convex.
        assert_eq!(taxonomy(true, false, true, false, false, false).0, Strategy::Gamma);
        // Pill box on a high shelf: not top-reachable, convex.
        assert_eq!(taxonomy(true, false, false, true, false, false).0, Strategy::Gamma);
        // A piece of paper that may be crumpled.
        assert_eq!(taxonomy(false, true, true, false, false, true).0, Strategy::Alpha);
        // A standing bottle.
        assert_eq!(taxonomy(false, false, true, true, false, false).0, Strategy::Classical);
    }
}
