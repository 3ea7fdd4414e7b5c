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
        Vector3::new((u - self.cx) / self.fx, (v - self.cy) / self.fy, 1.0).normalize()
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
    normals: Vec<Vector3<f64>>,
}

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
        let normals = triangles
            .iter()
            .map(|t| {
                let (p0, p1, p2) = (vertices[t[0] as usize], vertices[t[1] as usize], vertices[t[2] as usize]);
                (p1 - p0).cross(&(p2 - p0))
            })
            .collect();
        let n = vertices.len().max(1) as f64;
        let centre = Point3::from(vertices.iter().fold(Vector3::zeros(), |s, p| s + p.coords) / n);
        let radius = vertices.iter().map(|p| (p - centre).norm()).fold(0.0, f64::max);
        ContourMesh { vertices, triangles, labels, edges, centre, radius, normals }
    }

    fn visible(&self, face: u32, viewpoint: &Point3<f64>) -> bool {
        let t = self.triangles[face as usize];
        self.normals[face as usize].dot(&(viewpoint - self.vertices[t[0] as usize])) > 0.0
    }

    /// The contour edges seen from `viewpoint` (object coordinates).
    pub fn contour_edges(&self, viewpoint: &Point3<f64>) -> Vec<(u32, u32)> {
        self.edges
            .iter()
            .filter_map(|&(a, b, f0, f1)| {
                let v0 = self.visible(f0, viewpoint);
                let is_contour = if f1 == u32::MAX {
                    v0
                } else {
                    let v1 = self.visible(f1, viewpoint);
                    v0 != v1 || (v0 && v1 && self.labels[f0 as usize] != self.labels[f1 as usize])
                };
                is_contour.then_some((a, b))
            })
            .collect()
    }
}

/// A rasterised contour: integer pixel positions with unit normals, and how many samples fell
/// outside the image.
#[derive(Debug, Clone, Default)]
pub struct Contour {
    pub points: Vec<[i32; 2]>,
    pub normals: Vec<[f32; 2]>,
    pub clipped: usize,
}

/// The contour of `mesh` at `world_object` in `camera`, sampled every `spacing` px along each
/// projected contour edge (at least once per edge, at its middle for short ones).
pub fn rasterize(mesh: &ContourMesh, world_object: &Isometry3<f64>, camera: &Camera, spacing: f64) -> Contour {
    let camera_object = camera.world_camera.inverse() * world_object;
    let viewpoint = camera_object.inverse() * Point3::origin();
    let mut out = Contour::default();
    for (a, b) in mesh.contour_edges(&viewpoint) {
        let pa = camera_object * mesh.vertices[a as usize];
        let pb = camera_object * mesh.vertices[b as usize];
        let (Some(ua), Some(ub)) = (camera.project_camera(&pa), camera.project_camera(&pb)) else { continue };
        let d = [ub[0] - ua[0], ub[1] - ua[1]];
        let l = d[0].hypot(d[1]);
        if !(l > 1e-9) {
            continue;
        }
        let normal = [(-d[1] / l) as f32, (d[0] / l) as f32];
        let count = (l / spacing).floor().max(1.0) as usize;
        for k in 0..count {
            let t = (k as f64 + 0.5) / count as f64;
            let u = (ua[0] + t * d[0]).round();
            let v = (ua[1] + t * d[1]).round();
            if u < 0.0 || v < 0.0 || u > (camera.width - 1) as f64 || v > (camera.height - 1) as f64 {
                out.clipped += 1;
                continue;
            }
            out.points.push([u as i32, v as i32]);
            out.normals.push(normal);
        }
    }
    out
}
