//! Pinhole cameras (OpenCV axes: x right, y down, z forward; pixel centres at integer
//! coordinates) and the contours of a mesh seen from one: the edges between a face turned to the
//! camera and one turned away (the silhouette and occluding rims) or between visible faces of
//! different labels (notes/stereo-cns.md section 2), projected with the exact pose and sampled
//! evenly along the image contour.

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use std::collections::HashMap;

/// A rigid transform from a row-major 4x4 matrix, checked (orthonormal rotation, last row
/// 0 0 0 1); `what` names it in the error.
pub fn isometry_from_rows(m: &[[f64; 4]; 4], what: &str) -> Result<Isometry3<f64>, String> {
    if m.iter().flatten().any(|v| !v.is_finite()) {
        return Err(format!("{what} holds NaN or infinite values"));
    }
    let r = Matrix3::new(m[0][0], m[0][1], m[0][2], m[1][0], m[1][1], m[1][2], m[2][0], m[2][1], m[2][2]);
    if (r.determinant() - 1.0).abs() > 1e-3 || (r.transpose() * r - Matrix3::identity()).abs().max() > 1e-3 || m[3] != [0.0, 0.0, 0.0, 1.0] {
        return Err(format!("{what} must be a rigid 4x4 transform (orthonormal rotation, last row 0 0 0 1)"));
    }
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    Ok(Isometry3::from_parts(Translation3::new(m[0][3], m[1][3], m[2][3]), q))
}

/// The row-major 4x4 matrix of a rigid transform.
pub fn rows_of(p: &Isometry3<f64>) -> [[f64; 4]; 4] {
    let h = p.to_homogeneous();
    [0, 1, 2, 3].map(|i| [0, 1, 2, 3].map(|j| h[(i, j)]))
}

/// Unit quaternions from (x, y, z, w) rows.
pub fn quaternions_xyzw(rows: &[[f64; 4]]) -> Vec<UnitQuaternion<f64>> {
    rows.iter().map(|r| UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(r[3], r[0], r[1], r[2]))).collect()
}

/// One camera of a calibration file (docs/stereo.md).
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraSpec {
    #[serde(default)]
    name: String,
    width: usize,
    height: usize,
    fx: f64,
    fy: f64,
    cx: f64,
    cy: f64,
    #[serde(rename = "T_world_camera")]
    t_world_camera: [[f64; 4]; 4],
}

/// The cameras of a JSON list `[{"name", "width", "height", "fx", "fy", "cx", "cy",
/// "T_world_camera"}, ...]`, checked.
pub fn cameras_from_json(json: &str) -> Result<Vec<Camera>, String> {
    let specs: Vec<CameraSpec> = serde_json::from_str(json).map_err(|e| format!("not a valid camera list: {e}"))?;
    if specs.is_empty() {
        return Err("a calibration needs at least one camera".into());
    }
    specs
        .iter()
        .map(|c| {
            let what = if c.name.is_empty() { "camera".to_string() } else { format!("camera '{}'", c.name) };
            if c.width < 3 || c.height < 3 || ![c.fx, c.fy].iter().all(|v| v.is_finite() && *v > 0.0) || !c.cx.is_finite() || !c.cy.is_finite() {
                return Err(format!("{what}: width and height must be >= 3 and fx, fy positive, cx, cy finite"));
            }
            Ok(Camera { width: c.width, height: c.height, fx: c.fx, fy: c.fy, cx: c.cx, cy: c.cy, world_camera: isometry_from_rows(&c.t_world_camera, &format!("{what}: T_world_camera"))? })
        })
        .collect()
}

/// A rigid pose (object to world, camera to world).
pub type Pose = Isometry3<f64>;

/// A calibrated, undistorted pinhole camera.
#[derive(Debug, Clone, PartialEq)]
pub struct Camera {
    pub width: usize,
    pub height: usize,
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
    pub world_camera: Isometry3<f64>,
}

impl Camera {
    /// The pixel of a point in camera coordinates (None behind the camera).
    pub fn project_camera(&self, p: &Point3<f64>) -> Option<[f64; 2]> {
        if p.z <= 1e-9 {
            return None;
        }
        Some([self.fx * p.x / p.z + self.cx, self.fy * p.y / p.z + self.cy])
    }

    /// The unit ray (camera coordinates) through pixel (u, v).
    pub fn ray(&self, u: f64, v: f64) -> Vector3<f64> {
        self.direction(u, v).normalize()
    }

    /// The ray through pixel (u, v) scaled to depth 1: the point at depth z is z times it.
    pub fn direction(&self, u: f64, v: f64) -> Vector3<f64> {
        Vector3::new((u - self.cx) / self.fx, (v - self.cy) / self.fy, 1.0)
    }

    pub fn focal(&self) -> f64 {
        0.5 * (self.fx + self.fy)
    }
}

/// A mesh for contour rendering: vertices, triangles (counter-clockwise seen from outside),
/// face labels, and its edges with their one or two faces.
#[derive(Debug, Clone)]
pub struct ContourMesh {
    pub vertices: Vec<Point3<f64>>,
    pub triangles: Vec<[u32; 3]>,
    pub labels: Vec<u32>,
    /// (a, b, face0, face1 or u32::MAX for a boundary edge).
    pub edges: Vec<(u32, u32, u32, u32)>,
    /// The vertices' mean and the largest distance from it (the seed's object radius r).
    pub centre: Point3<f64>,
    pub radius: f64,
    /// Per face: its (unnormalised) normal n and n . p0, so that a viewpoint e sees the front
    /// of the face when n . e > n . p0.
    planes: Vec<([f64; 3], f64)>,
    /// Whether contour samples hidden behind nearer faces are dropped (the default; see
    /// [`rasterize`]). Convex meshes hide nothing and skip the test.
    pub hide_occluded: bool,
    convex: bool,
    /// Per edge: the angle between its two faces' normals (0 for a boundary edge), radians.
    dihedral: Vec<f64>,
    /// Edges between front faces bending by more than this are contours too (see
    /// [`ContourMesh::set_crease`]).
    crease: f64,
}

/// The default crease angle: 40 degrees. A sharp edge between two visible faces shows in the
/// image as a shading step (a box's edges, a cup's rim), while the facets of a tessellated
/// curved surface (a 32-sided cylinder bends 11 degrees per edge) do not.
pub const DEFAULT_CREASE_DEG: f64 = 40.0;

impl ContourMesh {
    pub fn new(vertices: Vec<[f64; 3]>, triangles: Vec<[u32; 3]>, labels: Option<Vec<u32>>) -> ContourMesh {
        let vertices: Vec<Point3<f64>> = vertices.iter().map(|v| Point3::new(v[0], v[1], v[2])).collect();
        let labels = labels.unwrap_or_else(|| vec![0; triangles.len()]);
        let mut by_edge: HashMap<(u32, u32), Vec<u32>> = HashMap::new();
        for (f, t) in triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                by_edge.entry((a.min(b), a.max(b))).or_default().push(f as u32);
            }
        }
        let mut edges: Vec<(u32, u32, u32, u32)> = by_edge
            .into_iter()
            .map(|((a, b), faces)| (a, b, faces[0], faces.get(1).copied().unwrap_or(u32::MAX)))
            .collect();
        edges.sort_unstable();
        let planes: Vec<([f64; 3], f64)> = triangles
            .iter()
            .map(|t| {
                let (p0, p1, p2) = (vertices[t[0] as usize], vertices[t[1] as usize], vertices[t[2] as usize]);
                let n = (p1 - p0).cross(&(p2 - p0));
                ([n.x, n.y, n.z], n.dot(&p0.coords))
            })
            .collect();
        let n = vertices.len().max(1) as f64;
        let centre = Point3::from(vertices.iter().fold(Vector3::zeros(), |s, p| s + p.coords) / n);
        let radius = vertices.iter().map(|p| (p - centre).norm()).fold(0.0, f64::max);
        let convex = is_convex(&vertices, &planes, radius);
        let dihedral = edges
            .iter()
            .map(|&(_, _, f0, f1)| {
                if f1 == u32::MAX {
                    return 0.0;
                }
                let (a, b) = (planes[f0 as usize].0, planes[f1 as usize].0);
                let (a, b) = (Vector3::new(a[0], a[1], a[2]), Vector3::new(b[0], b[1], b[2]));
                if a.norm() == 0.0 || b.norm() == 0.0 { 0.0 } else { a.angle(&b) }
            })
            .collect();
        ContourMesh { vertices, triangles, labels, edges, centre, radius, planes, hide_occluded: true, convex, dihedral, crease: DEFAULT_CREASE_DEG.to_radians() }
    }

    /// Edges between two visible faces whose normals differ by more than `degrees` become
    /// contours, as label edges are (graspy's addition to seed 003's rule: meshes rarely carry
    /// labels, and a sharp edge is an image edge under any lighting); 180 or more turns it off.
    pub fn set_crease(&mut self, degrees: f64) {
        self.crease = degrees.to_radians();
    }

    /// Which faces show their front to `viewpoint` (object coordinates).
    fn front_faces(&self, viewpoint: &Point3<f64>) -> Vec<bool> {
        let e = [viewpoint.x, viewpoint.y, viewpoint.z];
        self.planes.iter().map(|(n, d)| n[0] * e[0] + n[1] * e[1] + n[2] * e[2] > *d).collect()
    }

    /// The contour edges seen from `viewpoint` (object coordinates): edges between a front and
    /// a back face, boundary edges of front faces, and edges between front faces of different
    /// labels.
    pub fn contour_edges(&self, viewpoint: &Point3<f64>) -> Vec<(u32, u32)> {
        self.contour_edges_of(&self.front_faces(viewpoint))
    }

    fn contour_edges_of(&self, front: &[bool]) -> Vec<(u32, u32)> {
        self.edges
            .iter()
            .zip(&self.dihedral)
            .filter(|&(&(_, _, f0, f1), &bend)| {
                let v0 = front[f0 as usize];
                if f1 == u32::MAX {
                    return v0;
                }
                let v1 = front[f1 as usize];
                v0 != v1 || (v0 && (self.labels[f0 as usize] != self.labels[f1 as usize] || bend > self.crease))
            })
            .map(|(&(a, b, _, _), _)| (a, b))
            .collect()
    }
}

/// Whether no vertex lies in front of any face's plane (by more than 1e-9 of the radius): a
/// closed convex mesh, whose front-facing surface is never hidden by itself. Meshes too large
/// to check quickly count as not convex.
fn is_convex(vertices: &[Point3<f64>], planes: &[([f64; 3], f64)], radius: f64) -> bool {
    if vertices.len() * planes.len() > 20_000_000 || planes.is_empty() {
        return false;
    }
    planes.iter().all(|(n, d)| {
        let tol = 1e-9 * radius * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        vertices.iter().all(|p| n[0] * p.x + n[1] * p.y + n[2] * p.z <= d + tol)
    })
}

/// The front faces of a mesh in one camera, binned on a coarse image grid, for asking whether
/// an image point at a depth is hidden behind one of them.
struct Occluders {
    origin: [f64; 2],
    cell: f64,
    cols: usize,
    rows: usize,
    /// CSR: the occluders of cell k are faces[start[k]..start[k + 1]], indices into `faces`.
    start: Vec<u32>,
    index: Vec<u32>,
    faces: Vec<Occluder>,
}

/// A front face as the occlusion test reads it, in one place in memory.
struct Occluder {
    /// The projected corners (u, v).
    corners: [[f64; 2]; 3],
    /// The projection's bounding box (u0, u1, v0, v1) and the nearest corner's depth, which
    /// dismiss most faces of a cell before the exact test.
    bounds: [f64; 4],
    near: f64,
    /// The face's plane n . X = d in camera coordinates.
    normal: [f64; 3],
    offset: f64,
}

/// Image positions (u, v) and camera depth z of every vertex.
type Projected = Vec<[f64; 3]>;

impl Occluders {
    /// Cells of 8 px, at most 64 x 64 of them over the projected mesh; `to_camera` is the
    /// object-to-camera rotation and translation.
    fn new(mesh: &ContourMesh, front: &[bool], projected: &Projected, to_camera: (&Matrix3<f64>, &Vector3<f64>)) -> Occluders {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in projected.iter().filter(|p| p[2] > 0.0) {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let extent = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1.0);
        let cell = (extent / 64.0).max(8.0);
        let cols = (((hi[0] - lo[0]) / cell) as usize + 1).min(65);
        let rows = (((hi[1] - lo[1]) / cell) as usize + 1).min(65);
        let (m, t) = to_camera;
        let faces: Vec<Occluder> = mesh
            .triangles
            .iter()
            .zip(front)
            .zip(&mesh.planes)
            .filter(|((_, &f), _)| f)
            .filter_map(|((tri, _), (n, d))| {
                let p = tri.map(|i| projected[i as usize]);
                if p.iter().any(|q| q[2] <= 0.0) {
                    return None;
                }
                let nc = m * Vector3::new(n[0], n[1], n[2]);
                Some(Occluder {
                    corners: p.map(|q| [q[0], q[1]]),
                    bounds: [p[0][0].min(p[1][0]).min(p[2][0]), p[0][0].max(p[1][0]).max(p[2][0]), p[0][1].min(p[1][1]).min(p[2][1]), p[0][1].max(p[1][1]).max(p[2][1])],
                    near: p[0][2].min(p[1][2]).min(p[2][2]),
                    normal: [nc.x, nc.y, nc.z],
                    offset: d + nc.dot(t),
                })
            })
            .collect();
        let c = |x: f64, o: f64, n: usize| (((x - o) / cell).floor().max(0.0) as usize).min(n - 1);
        let ranges: Vec<[usize; 4]> = faces.iter().map(|f| [c(f.bounds[0], lo[0], cols), c(f.bounds[1], lo[0], cols), c(f.bounds[2], lo[1], rows), c(f.bounds[3], lo[1], rows)]).collect();
        let mut count = vec![0u32; cols * rows + 1];
        for r in &ranges {
            for v in r[2]..=r[3] {
                for u in r[0]..=r[1] {
                    count[v * cols + u + 1] += 1;
                }
            }
        }
        for k in 1..count.len() {
            count[k] += count[k - 1];
        }
        let mut fill = count.clone();
        let mut index = vec![0u32; *count.last().unwrap() as usize];
        for (f, r) in ranges.iter().enumerate() {
            for v in r[2]..=r[3] {
                for u in r[0]..=r[1] {
                    let k = v * cols + u;
                    index[fill[k] as usize] = f as u32;
                    fill[k] += 1;
                }
            }
        }
        Occluders { origin: lo, cell, cols, rows, start: count, index, faces }
    }

    /// Whether image point (u, v) at camera depth `z` lies behind a front face (by more than
    /// `eps`): strictly inside the face's projection, with the face's plane nearer along the
    /// pixel's ray `ray` (scaled to depth 1). A point on a face's own edge is on its boundary,
    /// never strictly inside.
    fn hides(&self, ray: [f64; 3], uv: [f64; 2], z: f64, eps: f64) -> bool {
        let cu = ((uv[0] - self.origin[0]) / self.cell).floor();
        let cv = ((uv[1] - self.origin[1]) / self.cell).floor();
        if cu < 0.0 || cv < 0.0 || cu >= self.cols as f64 || cv >= self.rows as f64 {
            return false;
        }
        let k = cv as usize * self.cols + cu as usize;
        let limit = z - eps;
        self.index[self.start[k] as usize..self.start[k + 1] as usize].iter().any(|&i| {
            let f = &self.faces[i as usize];
            let b = &f.bounds;
            if f.near >= limit || uv[0] <= b[0] || uv[0] >= b[1] || uv[1] <= b[2] || uv[1] >= b[3] {
                return false;
            }
            let [a, b, c] = f.corners;
            let side = |p: [f64; 2], q: [f64; 2]| (q[0] - p[0]) * (uv[1] - p[1]) - (q[1] - p[1]) * (uv[0] - p[0]);
            let (s0, s1, s2) = (side(a, b), side(b, c), side(c, a));
            let inside = (s0 > 0.0 && s1 > 0.0 && s2 > 0.0) || (s0 < 0.0 && s1 < 0.0 && s2 < 0.0);
            if !inside {
                return false;
            }
            let n = f.normal;
            let denominator = n[0] * ray[0] + n[1] * ray[1] + n[2];
            denominator.abs() > 1e-12 && {
                let z_face = f.offset / denominator;
                z_face > 0.0 && z_face < limit
            }
        })
    }
}

/// A rasterised contour: integer pixel positions with unit normals, and how many samples fell
/// outside the image.
#[derive(Debug, Clone, Default)]
pub struct Contour {
    pub points: Vec<[i32; 2]>,
    /// The samples' exact image positions (the points are these rounded).
    pub positions: Vec<[f32; 2]>,
    pub normals: Vec<[f32; 2]>,
    pub clipped: usize,
}

/// The contour of `mesh` at `world_object` in `camera`, sampled every `spacing` px along each
/// projected contour edge (at least once per edge, at its middle for short ones). Unless the
/// mesh is convex or `hide_occluded` is off, samples hidden behind a nearer front face are
/// dropped (the back rims and inner silhouettes of a cup seen over its front wall); graspy's
/// addition to seed 003, whose contour is the front/back and label rule only (notes section 2).
pub fn rasterize(mesh: &ContourMesh, world_object: &Isometry3<f64>, camera: &Camera, spacing: f64) -> Contour {
    let camera_object = camera.world_camera.inverse() * world_object;
    let viewpoint = camera_object.inverse() * Point3::origin();
    let r = camera_object.rotation.to_rotation_matrix();
    let (m, t) = (*r.matrix(), camera_object.translation.vector);
    // Image position and camera depth of an object point (depth -1 behind the camera).
    let pixel = |p: &Point3<f64>| -> [f64; 3] {
        let q = Point3::from(m * p.coords + t);
        camera.project_camera(&q).map_or([0.0, 0.0, -1.0], |uv| [uv[0], uv[1], q.z])
    };
    let (u_max, v_max) = ((camera.width - 1) as f64, (camera.height - 1) as f64);
    let front = mesh.front_faces(&viewpoint);
    let edges = mesh.contour_edges_of(&front);
    let hide = mesh.hide_occluded && !mesh.convex;
    // Every vertex at once: a loop of independent divisions runs at the divider's throughput,
    // while projecting each contour edge's ends in turn waits on its latency.
    let projected: Projected = mesh.vertices.iter().map(pixel).collect();
    let occluders = hide.then(|| Occluders::new(mesh, &front, &projected, (&m, &t)));
    let eps = 1e-3 * mesh.radius;
    let inv_spacing = 1.0 / spacing;
    let mut out = Contour { points: Vec::with_capacity(4 * edges.len()), positions: Vec::with_capacity(4 * edges.len()), normals: Vec::with_capacity(4 * edges.len()), clipped: 0 };
    for (a, b) in edges {
        let (pa, pb) = (projected[a as usize], projected[b as usize]);
        if pa[2] <= 0.0 || pb[2] <= 0.0 {
            continue;
        }
        let d = [pb[0] - pa[0], pb[1] - pa[1]];
        // Not hypot: glibc's costs a third of a rasterisation, and these lengths cannot overflow.
        let l = (d[0] * d[0] + d[1] * d[1]).sqrt();
        if !(l > 1e-9) {
            continue;
        }
        let inv = 1.0 / l;
        let normal = [(-d[1] * inv) as f32, (d[0] * inv) as f32];
        let count = (l * inv_spacing).floor().max(1.0) as usize;
        let step = 1.0 / count as f64;
        let inside = |p: [f64; 3]| p[0] >= 0.0 && p[1] >= 0.0 && p[0] <= u_max && p[1] <= v_max;
        if occluders.is_none() && inside(pa) && inside(pb) {
            // The common case: a segment inside the image has every sample inside (the image is
            // convex, and rounding stays within it), and none is tested for occlusion.
            for k in 0..count {
                let s = (k as f64 + 0.5) * step;
                let (uf, vf) = (pa[0] + s * d[0], pa[1] + s * d[1]);
                out.points.push([uf.round() as i32, vf.round() as i32]);
                out.positions.push([uf as f32, vf as f32]);
                out.normals.push(normal);
            }
            continue;
        }
        for k in 0..count {
            let s = (k as f64 + 0.5) * step;
            let (uf, vf) = (pa[0] + s * d[0], pa[1] + s * d[1]);
            let (u, v) = (uf.round(), vf.round());
            if u < 0.0 || v < 0.0 || u > u_max || v > v_max {
                out.clipped += 1;
                continue;
            }
            if let Some(o) = &occluders {
                // Perspective-correct depth along the edge: 1/z is linear in the image.
                let z = 1.0 / ((1.0 - s) / pa[2] + s / pb[2]);
                let ray = camera.direction(uf, vf);
                let ray = [ray.x, ray.y, ray.z];
                if o.hides(ray, [uf, vf], z, eps) {
                    continue;
                }
            }
            out.points.push([u as i32, v as i32]);
            out.positions.push([uf as f32, vf as f32]);
            out.normals.push(normal);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_default_crease_is_the_bindings_literal() {
        // rust/graspy-py writes 40.0 in its Python signatures (pyo3 shows only literals there).
        assert_eq!(super::DEFAULT_CREASE_DEG, 40.0);
    }
}
