//! Planar contours for seed 001's CoPS model: closed polygons in the support plane, their
//! area and barycenter, arc-length resampling, inward normals, simplicity, and the cross-section
//! of a mesh parallel to the support plane.

use std::collections::HashMap;

use crate::error::{Error, Result};
use crate::mesh::{Mesh, Vector};

pub type P2 = [f64; 2];

fn sub(a: P2, b: P2) -> P2 {
    [a[0] - b[0], a[1] - b[1]]
}

fn cross(a: P2, b: P2) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

fn length(a: P2) -> f64 {
    a[0].hypot(a[1])
}

/// Signed area (positive counter-clockwise) and area centroid of a closed polygon.
pub fn area_centroid(points: &[P2]) -> (f64, P2) {
    let n = points.len();
    let (mut a, mut cx, mut cy) = (0.0, 0.0, 0.0);
    // Relative to the first point, so that far-from-origin contours keep their precision.
    let o = points[0];
    for i in 0..n {
        let p = sub(points[i], o);
        let q = sub(points[(i + 1) % n], o);
        let c = cross(p, q);
        a += c;
        cx += (p[0] + q[0]) * c;
        cy += (p[1] + q[1]) * c;
    }
    let area = 0.5 * a;
    if area == 0.0 {
        return (0.0, o);
    }
    (area, [o[0] + cx / (6.0 * area), o[1] + cy / (6.0 * area)])
}

/// The polygon's perimeter.
pub fn perimeter(points: &[P2]) -> f64 {
    (0..points.len()).map(|i| length(sub(points[(i + 1) % points.len()], points[i]))).sum()
}

/// Whether segments ab and cd cross or touch (collinear overlaps included).
fn segments_meet(a: P2, b: P2, c: P2, d: P2) -> bool {
    let d1 = cross(sub(b, a), sub(c, a));
    let d2 = cross(sub(b, a), sub(d, a));
    let d3 = cross(sub(d, c), sub(a, c));
    let d4 = cross(sub(d, c), sub(b, c));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0)) {
        return true;
    }
    let on = |p: P2, q: P2, r: P2| r[0] >= p[0].min(q[0]) && r[0] <= p[0].max(q[0]) && r[1] >= p[1].min(q[1]) && r[1] <= p[1].max(q[1]);
    (d1 == 0.0 && on(a, b, c)) || (d2 == 0.0 && on(a, b, d)) || (d3 == 0.0 && on(c, d, a)) || (d4 == 0.0 && on(c, d, b))
}

/// Checks that the points form a simple closed polygon of non-zero area: at least three points,
/// finite, no repeated consecutive points, no two non-adjacent edges meeting. Returns the
/// index pair of the first two edges that cross.
pub fn check_simple(points: &[P2]) -> std::result::Result<(), String> {
    let n = points.len();
    if n < 3 {
        return Err(format!("a contour needs at least 3 points, got {n}"));
    }
    if let Some(i) = points.iter().position(|p| !(p[0].is_finite() && p[1].is_finite())) {
        return Err(format!("point {i} is not finite"));
    }
    for i in 0..n {
        if points[i] == points[(i + 1) % n] {
            return Err(format!("points {i} and {} coincide", (i + 1) % n));
        }
    }
    // Edges sorted by their smallest x: each edge is only compared with the edges whose x range
    // overlaps its own.
    let mut order: Vec<usize> = (0..n).collect();
    let lo = |i: usize| points[i][0].min(points[(i + 1) % n][0]);
    let hi = |i: usize| points[i][0].max(points[(i + 1) % n][0]);
    order.sort_by(|&a, &b| lo(a).total_cmp(&lo(b)));
    for (k, &i) in order.iter().enumerate() {
        for &j in &order[k + 1..] {
            if lo(j) > hi(i) {
                break;
            }
            let adjacent = (i + 1) % n == j || (j + 1) % n == i;
            if adjacent {
                continue;
            }
            if segments_meet(points[i], points[(i + 1) % n], points[j], points[(j + 1) % n]) {
                return Err(format!("the contour crosses itself (edges {} and {})", i.min(j), i.max(j)));
            }
        }
    }
    if area_centroid(points).0.abs() <= f64::EPSILON * perimeter(points).powi(2) {
        return Err("the contour encloses no area".into());
    }
    Ok(())
}

/// `count` points spaced evenly by arc length around the closed polygon, the first at its
/// first point.
pub fn resample(points: &[P2], count: usize) -> Vec<P2> {
    resample_on_edges(points, count).into_iter().map(|(p, _)| p).collect()
}

/// [`resample`]'s points with the polygon edge each lies on (edge i runs from point i to
/// i + 1; a point exactly at a vertex belongs to the edge that starts there).
pub fn resample_on_edges(points: &[P2], count: usize) -> Vec<(P2, usize)> {
    let n = points.len();
    let total = perimeter(points);
    let step = total / count as f64;
    let mut out = Vec::with_capacity(count);
    let mut edge = 0;
    let mut edge_start = 0.0;
    let mut edge_length = length(sub(points[1 % n], points[0]));
    for k in 0..count {
        let s = step * k as f64;
        while s >= edge_start + edge_length && edge < n - 1 {
            edge_start += edge_length;
            edge += 1;
            edge_length = length(sub(points[(edge + 1) % n], points[edge]));
        }
        let t = if edge_length > 0.0 { ((s - edge_start) / edge_length).clamp(0.0, 1.0) } else { 0.0 };
        let a = points[edge];
        let b = points[(edge + 1) % n];
        out.push(([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])], edge));
    }
    out
}

/// The inward unit normal of the edge from `a` to `b` of a counter-clockwise polygon (its left).
pub fn edge_normal(a: P2, b: P2) -> P2 {
    let t = sub(b, a);
    let l = length(t);
    [-t[1] / l, t[0] / l]
}

/// Inward unit normals of a counter-clockwise polygon at its vertices: the bisector of the two
/// adjacent edges' inward normals, which points inside at any vertex of a simple polygon
/// whatever the edges' lengths (a central difference p[k+1] - p[k-1] does not when they differ).
pub fn normals_from_neighbours(points: &[P2]) -> Vec<P2> {
    let n = points.len();
    (0..n)
        .map(|i| {
            let before = edge_normal(points[(i + n - 1) % n], points[i]);
            let after = edge_normal(points[i], points[(i + 1) % n]);
            let sum = [before[0] + after[0], before[1] + after[1]];
            let l = length(sum);
            // Opposite normals only at a zero-angle spike, which a simple polygon cannot have.
            if l > 1e-12 {
                [sum[0] / l, sum[1] / l]
            } else {
                after
            }
        })
        .collect()
}

/// Below this turning angle a polygon vertex is a sample of a smooth curve (a tessellated
/// circle turns 360/k degrees per vertex); at or above it, a corner (a crease).
pub const CREASE_ANGLE: f64 = std::f64::consts::FRAC_PI_6;

/// Inward unit normals at points resampled on a polygon's edges ([`resample_on_edges`]), as
/// smooth-shaded normals with creases: along an edge the normal blends linearly, by arc length,
/// from the bisector at its start vertex to the bisector at its end vertex, except that at a
/// corner (turning [`CREASE_ANGLE`] or more) the edge keeps its own normal. So a tessellated
/// circle gets the circle's normals, and a square's sides their own, even at a sampled corner
/// (which takes the side leaving it): a corner's bisector would make corner-to-corner diagonals
/// of a square perfect pinches.
pub fn normals_on_edges(polygon: &[P2], on_edges: &[(P2, usize)]) -> Vec<P2> {
    let n = polygon.len();
    let bisectors = normals_from_neighbours(polygon);
    let corner: Vec<bool> = (0..n)
        .map(|i| {
            let a = sub(polygon[i], polygon[(i + n - 1) % n]);
            let b = sub(polygon[(i + 1) % n], polygon[i]);
            cross(a, b).atan2(a[0] * b[0] + a[1] * b[1]).abs() >= CREASE_ANGLE
        })
        .collect();
    on_edges
        .iter()
        .map(|&(p, e)| {
            let (a, b) = (polygon[e], polygon[(e + 1) % n]);
            let own = edge_normal(a, b);
            let start = if corner[e] { own } else { bisectors[e] };
            let end = if corner[(e + 1) % n] { own } else { bisectors[(e + 1) % n] };
            let l = length(sub(b, a));
            let t = if l > 0.0 { (length(sub(p, a)) / l).clamp(0.0, 1.0) } else { 0.0 };
            let m = [(1.0 - t) * start[0] + t * end[0], (1.0 - t) * start[1] + t * end[1]];
            let ml = length(m);
            if ml > 1e-12 {
                [m[0] / ml, m[1] / ml]
            } else {
                own
            }
        })
        .collect()
}

/// Drops points that repeat the previous one (within `tolerance`), cyclically: a cut through
/// mesh vertices meets each of them from two triangles.
pub fn drop_repeats(points: Vec<P2>, tolerance: f64) -> Vec<P2> {
    let mut out: Vec<P2> = Vec::with_capacity(points.len());
    for p in points {
        if out.last().is_none_or(|q| length(sub(p, *q)) > tolerance) {
            out.push(p);
        }
    }
    while out.len() > 1 && length(sub(out[0], out[out.len() - 1])) <= tolerance {
        out.pop();
    }
    out
}

/// The cross-section of a closed mesh by the plane {x : x . n = offset}, as closed loops of
/// points in the plane's basis (u, w) (counter-clockwise seen from +n for the outside
/// boundary). Errors name a cut that does not close (an open mesh) or that meets nothing.
pub fn slice_mesh(mesh: &Mesh, n: Vector, offset: f64, basis: (Vector, Vector)) -> Result<Vec<Vec<P2>>> {
    let vertices = mesh.vertices();
    let path = mesh.source.clone();
    let height: Vec<f64> = vertices.iter().map(|v| v.dot(n) - offset).collect();
    // Each triangle the plane crosses gives one segment from edge (a, b) to edge (c, d), where an
    // edge is named by its sorted vertex pair; vertices exactly on the plane would make shared
    // points ambiguous, so they count as just above it.
    let above = |i: u32| height[i as usize] >= 0.0;
    let mut next: HashMap<(u32, u32), ((u32, u32), P2)> = HashMap::new();
    let point_on = |a: u32, b: u32| -> P2 {
        let (ha, hb) = (height[a as usize], height[b as usize]);
        let t = ha / (ha - hb);
        let p = vertices[a as usize] + (vertices[b as usize] - vertices[a as usize]) * t;
        [p.dot(basis.0), p.dot(basis.1)]
    };
    let key = |a: u32, b: u32| if a < b { (a, b) } else { (b, a) };
    for tri in mesh.triangles() {
        let up: Vec<bool> = tri.iter().map(|&i| above(i)).collect();
        let count = up.iter().filter(|&&u| u).count();
        if count == 0 || count == 3 {
            continue;
        }
        // The lone vertex on its side, and the other two in the triangle's winding order.
        let lone = (0..3).find(|&k| up[k] == (count == 1)).unwrap_or(0);
        let (a, b, c) = (tri[lone], tri[(lone + 1) % 3], tri[(lone + 2) % 3]);
        // Orientation: with outward faces, walking from the edge (a, b) to (a, c) when the lone
        // vertex is above goes clockwise seen from +n; the reverse when it is below.
        let (from, to) = if count == 1 { (key(a, c), key(a, b)) } else { (key(a, b), key(a, c)) };
        let p_to = if count == 1 { point_on(a, b) } else { point_on(a, c) };
        if next.insert(from, (to, p_to)).is_some() {
            return Err(Error::InvalidArgument(format!(
                "{}: the cross-section is not a set of closed loops (the mesh is not a closed surface there)",
                path.display()
            )));
        }
    }
    if next.is_empty() {
        return Err(Error::InvalidArgument(format!("{}: the cutting plane does not meet the mesh", path.display())));
    }
    let mut loops = Vec::new();
    while let Some(&start) = next.keys().next() {
        let mut current = start;
        let mut points = Vec::new();
        loop {
            let Some((to, p)) = next.remove(&current) else {
                return Err(Error::InvalidArgument(format!(
                    "{}: the cross-section is open (the mesh has a hole at that height)",
                    path.display()
                )));
            };
            points.push(p);
            current = to;
            if current == start {
                break;
            }
        }
        loops.push(points);
    }
    Ok(loops)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(s: f64) -> Vec<P2> {
        vec![[0.0, 0.0], [s, 0.0], [s, s], [0.0, s]]
    }

    #[test]
    fn a_square_has_its_closed_form_area_and_centroid() {
        let (a, c) = area_centroid(&square(2.0));
        assert_eq!(a, 4.0);
        assert_eq!(c, [1.0, 1.0]);
        let (a, _) = area_centroid(&square(2.0).into_iter().rev().collect::<Vec<_>>());
        assert_eq!(a, -4.0);
    }

    #[test]
    fn resampling_spaces_points_evenly() {
        let r = resample(&square(1.0), 8);
        assert_eq!(r.len(), 8);
        assert_eq!(r[0], [0.0, 0.0]);
        assert!((r[1][0] - 0.5).abs() < 1e-12 && r[1][1].abs() < 1e-12);
        assert!((r[2][0] - 1.0).abs() < 1e-12 && r[2][1].abs() < 1e-12);
        assert!((r[5][0] - 0.5).abs() < 1e-12 && (r[5][1] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn normals_point_inside_a_counter_clockwise_contour() {
        let r = resample(&square(1.0), 8);
        let n = normals_from_neighbours(&r);
        assert!((n[1][0]).abs() < 1e-12 && (n[1][1] - 1.0).abs() < 1e-12);
        // At a corner: the bisector.
        assert!((n[2][0] + std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12 && (n[2][1] - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12);
    }

    #[test]
    fn self_intersections_and_degenerate_contours_are_found() {
        assert!(check_simple(&square(1.0)).is_ok());
        let bow_tie = vec![[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]];
        assert!(check_simple(&bow_tie).unwrap_err().contains("crosses itself"));
        assert!(check_simple(&[[0.0, 0.0], [1.0, 0.0]]).is_err());
        assert!(check_simple(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]).is_err());
        assert!(check_simple(&[[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]]).is_err());
        assert!(check_simple(&[[0.0, 0.0], [f64::NAN, 0.0], [0.0, 1.0]]).is_err());
    }
}
