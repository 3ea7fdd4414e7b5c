//! Principal axes and the extents a >= b >= c that seed 000 uses as an object's dimensions.
//!
//! The axes are the eigenvectors of the inertia tensor about the centre of mass. Where two or
//! three principal moments coincide (a square bar, a cube, a sphere, a cylinder) the
//! eigenvectors are arbitrary, and extents measured along them would change with the mesh's
//! pose; there the axes inside the degenerate subspace are instead chosen to give the smallest
//! box: the minimum-area rectangle (rotating calipers) of the projection for a 2-D subspace,
//! and for a 3-D one the smallest box over hull-facet directions. That keeps extents invariant
//! under rigid motions, which the tests check.

use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use parry3d_f64::math::Vector;

use crate::hull::convex_hull_2d;

/// Principal moments closer than this fraction of the largest are treated as equal.
pub const DEGENERATE_MOMENT_TOLERANCE: f64 = 1e-2;

/// Hull facets tried as box directions when all three moments coincide.
const MAX_BOX_DIRECTIONS: usize = 256;

#[derive(Debug, Clone, serde::Serialize)]
pub struct PrincipalFrame {
    /// Unit axes, one per row, in the order of `extents`; right-handed.
    pub axes: [[f64; 3]; 3],
    /// Extents along the axes, m, descending (a >= b >= c).
    pub extents: [f64; 3],
    /// Moments of inertia about the axes through the centre of mass, kg m^2, same order.
    pub moments: [f64; 3],
    /// Centre of the box spanned by the extents, m.
    pub box_center: [f64; 3],
    /// How many principal moments coincided (1 = none, 2 or 3), so axes came from the box.
    pub degenerate_moments: usize,
}

/// Principal frame of points (the mesh vertices) for an inertia tensor about `com`.
pub fn principal_frame(points: &[Vector], inertia: &[[f64; 3]; 3]) -> PrincipalFrame {
    let m = Matrix3::from_fn(|i, j| inertia[i][j]);
    let eigen = SymmetricEigen::new(m);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&i, &j| eigen.eigenvalues[i].total_cmp(&eigen.eigenvalues[j]));
    let values: Vec<f64> = order.iter().map(|&i| eigen.eigenvalues[i]).collect();
    let vectors: Vec<Vector> = order
        .iter()
        .map(|&i| {
            let c = eigen.eigenvectors.column(i);
            Vector::new(c[0], c[1], c[2]).normalize()
        })
        .collect();
    let largest = values[2].abs().max(f64::MIN_POSITIVE);
    let close = |a: f64, b: f64| (a - b).abs() <= DEGENERATE_MOMENT_TOLERANCE * largest;

    let (axes, degenerate) = if close(values[0], values[2]) {
        (smallest_box_axes(points), 3)
    } else if close(values[0], values[1]) {
        (min_area_axes_in_plane(points, vectors[2], vectors[0], vectors[1]), 2)
    } else if close(values[1], values[2]) {
        (min_area_axes_in_plane(points, vectors[0], vectors[1], vectors[2]), 2)
    } else {
        ([vectors[0], vectors[1], vectors[2]], 1)
    };

    let mut measured: Vec<(f64, Vector, f64)> = axes
        .iter()
        .map(|&axis| {
            let (lo, hi) = span(points, axis);
            (hi - lo, axis, 0.5 * (hi + lo))
        })
        .collect();
    measured.sort_by(|p, q| q.0.total_cmp(&p.0));
    let mut ordered: Vec<Vector> = measured.iter().map(|m| canonical_sign(m.1)).collect();
    // Right-handed: the third axis follows from the first two.
    ordered[2] = ordered[0].cross(ordered[1]).normalize();
    let box_center: Vector = measured.iter().map(|(_, axis, mid)| *axis * *mid).sum();
    let moment_about = |axis: Vector| {
        let a = Vector3::new(axis.x, axis.y, axis.z);
        (a.transpose() * m * a)[(0, 0)]
    };
    PrincipalFrame {
        axes: [ordered[0].to_array(), ordered[1].to_array(), ordered[2].to_array()],
        extents: [measured[0].0, measured[1].0, measured[2].0],
        moments: [moment_about(ordered[0]), moment_about(ordered[1]), moment_about(ordered[2])],
        box_center: box_center.to_array(),
        degenerate_moments: degenerate,
    }
}

/// Min and max of the points projected on `axis`.
pub fn span(points: &[Vector], axis: Vector) -> (f64, f64) {
    points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
        let v = p.dot(axis);
        (lo.min(v), hi.max(v))
    })
}

/// Sign convention: the component of largest magnitude is positive (ties: the earlier one).
fn canonical_sign(v: Vector) -> Vector {
    let a = v.to_array();
    let mut k = 0;
    for i in 1..3 {
        if a[i].abs() > a[k].abs() + 1e-12 {
            k = i;
        }
    }
    if a[k] < 0.0 {
        -v
    } else {
        v
    }
}

/// Keeps `fixed`, and rotates the pair spanning the other plane to the minimum-area rectangle
/// of the points' projection on that plane.
fn min_area_axes_in_plane(points: &[Vector], fixed: Vector, u: Vector, w: Vector) -> [Vector; 3] {
    let (e1, e2) = plane_basis(fixed, u, w);
    let (d1, d2) = min_area_rectangle_directions(points, e1, e2);
    [fixed, d1, d2]
}

fn plane_basis(normal: Vector, hint_u: Vector, _hint_w: Vector) -> (Vector, Vector) {
    let u = (hint_u - normal * hint_u.dot(normal)).normalize();
    let w = normal.cross(u).normalize();
    (u, w)
}

/// Directions (in 3-D) of the sides of the minimum-area rectangle of the points projected on
/// the plane spanned by the orthonormal `e1`, `e2`.
fn min_area_rectangle_directions(points: &[Vector], e1: Vector, e2: Vector) -> (Vector, Vector) {
    let flat: Vec<[f64; 2]> = points.iter().map(|p| [p.dot(e1), p.dot(e2)]).collect();
    let hull = convex_hull_2d(&flat);
    if hull.len() < 3 {
        return (e1, e2);
    }
    let angle = min_area_rectangle_angle(&hull);
    let (s, c) = angle.sin_cos();
    (e1 * c + e2 * s, e2 * c - e1 * s)
}

/// Angle of one side of the minimum-area enclosing rectangle of a convex polygon: one side of
/// the optimum is collinear with a polygon edge (Freeman & Shapira), so every edge is tried.
pub fn min_area_rectangle_angle(hull: &[[f64; 2]]) -> f64 {
    let mut best = (f64::INFINITY, 0.0);
    for i in 0..hull.len() {
        let (p, q) = (hull[i], hull[(i + 1) % hull.len()]);
        let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
        let len = (dx * dx + dy * dy).sqrt();
        if len == 0.0 {
            continue;
        }
        let (ux, uy) = (dx / len, dy / len);
        let (mut lo_u, mut hi_u, mut lo_v, mut hi_v) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        for r in hull {
            let u = r[0] * ux + r[1] * uy;
            let v = -r[0] * uy + r[1] * ux;
            lo_u = lo_u.min(u);
            hi_u = hi_u.max(u);
            lo_v = lo_v.min(v);
            hi_v = hi_v.max(v);
        }
        let area = (hi_u - lo_u) * (hi_v - lo_v);
        if area < best.0 - 1e-15 * area.abs() {
            best = (area, uy.atan2(ux));
        }
    }
    best.1
}

/// Smallest box over directions normal to convex-hull facets (largest facets first), each
/// completed by the minimum-area rectangle in the orthogonal plane.
fn smallest_box_axes(points: &[Vector]) -> [Vector; 3] {
    let fallback = [Vector::X, Vector::Y, Vector::Z];
    let hull = match crate::hull::convex_hull_sampled(points, crate::hull::HULL_SAMPLE_POINTS) {
        Ok(h) => h,
        Err(_) => return fallback,
    };
    let mut facets: Vec<(f64, Vector)> = hull
        .triangles
        .iter()
        .filter_map(|t| {
            let (a, b, c) = (hull.vertices[t[0] as usize], hull.vertices[t[1] as usize], hull.vertices[t[2] as usize]);
            let n = (b - a).cross(c - a);
            let area = n.length();
            (area > 0.0).then(|| (area, n / area))
        })
        .collect();
    facets.sort_by(|p, q| q.0.total_cmp(&p.0));
    let mut best = (f64::INFINITY, fallback);
    let mut tried: Vec<Vector> = Vec::new();
    for (_, n) in facets {
        if tried.iter().any(|t| t.dot(n).abs() > 1.0 - 1e-9) {
            continue;
        }
        tried.push(n);
        if tried.len() > MAX_BOX_DIRECTIONS {
            break;
        }
        let helper = if n.x.abs() < 0.9 { Vector::X } else { Vector::Y };
        let (e1, e2) = plane_basis(n, helper, helper);
        let (d1, d2) = min_area_rectangle_directions(&hull.vertices, e1, e2);
        let axes = [n, d1, d2];
        let volume: f64 = axes
            .iter()
            .map(|&a| {
                let (lo, hi) = span(&hull.vertices, a);
                hi - lo
            })
            .product();
        if volume < best.0 * (1.0 - 1e-12) {
            best = (volume, axes);
        }
    }
    best.1
}
