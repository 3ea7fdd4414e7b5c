//! 3-D and 2-D convex hulls, via parry, guarded against its known failure modes.

use parry3d_f64::math::Vector;

/// A closed convex polyhedron.
pub struct Hull {
    pub vertices: Vec<Vector>,
    pub triangles: Vec<[u32; 3]>,
}

/// Why a hull could not be built.
#[derive(Debug, Clone, PartialEq)]
pub enum HullFailure {
    /// Fewer than four affinely independent points: the set is flat, a line or a point.
    Degenerate,
    /// parry reported an internal failure (or panicked, parry issue #49).
    Internal(String),
}

/// Convex hull of `points`.
///
/// Points inside the polytope spanned by the extreme points along 13 directions are discarded
/// first (Akl–Toussaint); on scanned or finely tessellated surfaces this removes most points
/// and makes the quickhull much faster, without changing the result.
pub fn convex_hull(points: &[Vector]) -> Result<Hull, HullFailure> {
    if points.len() < 4 || !spans_3d(points) {
        return Err(HullFailure::Degenerate);
    }
    let candidates = akl_toussaint_filter(points);
    // parry can panic on nearly degenerate input (issue #49): contain it here so no caller can
    // ever see a panic from a hull.
    let result = std::panic::catch_unwind(|| parry3d_f64::transformation::try_convex_hull(&candidates));
    match result {
        Ok(Ok((vertices, triangles))) if triangles.len() >= 4 => Ok(Hull { vertices, triangles }),
        Ok(Ok(_)) => Err(HullFailure::Degenerate),
        Ok(Err(e)) => Err(HullFailure::Internal(format!("{e:?}"))),
        Err(_) => Err(HullFailure::Internal("the convex hull algorithm panicked".into())),
    }
}

/// True when the points are not all (nearly) coplanar.
fn spans_3d(points: &[Vector]) -> bool {
    let (lo, hi) = crate::mesh::bounds(points);
    let scale = (hi - lo).length();
    if !(scale > 0.0) {
        return false;
    }
    let a = points[0];
    let b = match points.iter().max_by(|p, q| (**p - a).length_squared().total_cmp(&(**q - a).length_squared())) {
        Some(&b) => b,
        None => return false,
    };
    let ab = b - a;
    if ab.length() <= 1e-12 * scale {
        return false;
    }
    let c = *points.iter().max_by(|p, q| ab.cross(**p - a).length_squared().total_cmp(&ab.cross(**q - a).length_squared())).unwrap();
    let normal = ab.cross(c - a);
    if normal.length() <= 1e-12 * scale * scale {
        return false;
    }
    let normal = normal.normalize();
    points.iter().any(|p| (*p - a).dot(normal).abs() > 1e-9 * scale)
}

fn akl_toussaint_filter(points: &[Vector]) -> Vec<Vector> {
    if points.len() < 64 {
        return points.to_vec();
    }
    let extremes = extreme_points(points);
    let inner = match std::panic::catch_unwind(|| parry3d_f64::transformation::try_convex_hull(&extremes)) {
        Ok(Ok((v, t))) if t.len() >= 4 => (v, t),
        _ => return points.to_vec(),
    };
    // Outward facet planes of the inner polytope; keep a point unless it is strictly inside all.
    let centre = inner.0.iter().copied().sum::<Vector>() / inner.0.len() as f64;
    let planes: Vec<(Vector, f64)> = inner
        .1
        .iter()
        .filter_map(|t| {
            let (a, b, c) = (inner.0[t[0] as usize], inner.0[t[1] as usize], inner.0[t[2] as usize]);
            let mut n = (b - a).cross(c - a);
            let len = n.length();
            if len == 0.0 {
                return None;
            }
            n /= len;
            if n.dot(centre - a) > 0.0 {
                n = -n;
            }
            Some((n, n.dot(a)))
        })
        .collect();
    let (lo, hi) = crate::mesh::bounds(points);
    let margin = 1e-9 * (hi - lo).length();
    let mut kept: Vec<Vector> = points.iter().copied().filter(|p| planes.iter().any(|(n, d)| n.dot(*p) >= d - margin)).collect();
    kept.extend_from_slice(&extremes);
    kept
}

/// Points used for approximate hulls of large meshes: exact (all points) up to this many.
pub const HULL_SAMPLE_POINTS: usize = 10_000;

/// Convex hull of at most `max_points` of `points`: all of them when there are few enough,
/// else the extreme points along 13 directions plus an even stride through the rest.
///
/// Used where a hull only feeds a classification (the shape class's box fill, the support's
/// non-convexity, box directions), so that analysis stays linear in the mesh size: parry's
/// quickhull costs O(points x hull vertices), 9 s on a 500,000-vertex scan. The sampled hull
/// is inside the true one; on a dense surface its volume is low by under 1 % (0.5 % for the
/// 1,000,000-triangle benchmark mesh). Mass properties never use it.
pub fn convex_hull_sampled(points: &[Vector], max_points: usize) -> Result<Hull, HullFailure> {
    if points.len() <= max_points {
        return convex_hull(points);
    }
    let stride = points.len().div_ceil(max_points);
    let mut sample: Vec<Vector> = points.iter().step_by(stride).copied().collect();
    sample.extend(extreme_points(points));
    convex_hull(&sample)
}

const FILTER_DIRECTIONS: [[f64; 3]; 13] = [
    [1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, 0.0, 1.0],
    [1.0, 1.0, 0.0],
    [1.0, -1.0, 0.0],
    [1.0, 0.0, 1.0],
    [1.0, 0.0, -1.0],
    [0.0, 1.0, 1.0],
    [0.0, 1.0, -1.0],
    [1.0, 1.0, 1.0],
    [1.0, 1.0, -1.0],
    [1.0, -1.0, 1.0],
    [-1.0, 1.0, 1.0],
];

/// The points with the smallest and largest projection on each of 13 directions.
fn extreme_points(points: &[Vector]) -> Vec<Vector> {
    let mut extremes = Vec::with_capacity(2 * FILTER_DIRECTIONS.len());
    for d in FILTER_DIRECTIONS.map(Vector::from_array) {
        let (mut lo, mut hi) = (points[0], points[0]);
        let (mut lo_v, mut hi_v) = (d.dot(lo), d.dot(hi));
        for &p in points {
            let v = d.dot(p);
            if v < lo_v {
                lo_v = v;
                lo = p;
            }
            if v > hi_v {
                hi_v = v;
                hi = p;
            }
        }
        extremes.push(lo);
        extremes.push(hi);
    }
    extremes
}

/// Counter-clockwise convex hull of 2-D points (parry2d), without repeated points.
pub fn convex_hull_2d(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    if points.len() < 3 {
        return points.to_vec();
    }
    let pts: Vec<parry2d_f64::math::Vector> = points.iter().map(|p| parry2d_f64::math::Vector::new(p[0], p[1])).collect();
    let hull = std::panic::catch_unwind(|| parry2d_f64::transformation::convex_hull(&pts)).unwrap_or_default();
    hull.into_iter().map(|p| [p.x, p.y]).collect()
}

/// Volume enclosed by a closed, outward-oriented triangle surface.
pub fn enclosed_volume(vertices: &[Vector], triangles: &[[u32; 3]]) -> f64 {
    let origin = vertices.first().copied().unwrap_or(Vector::ZERO);
    triangles
        .iter()
        .map(|t| {
            let (a, b, c) = (vertices[t[0] as usize] - origin, vertices[t[1] as usize] - origin, vertices[t[2] as usize] - origin);
            a.dot(b.cross(c))
        })
        .sum::<f64>()
        / 6.0
}
