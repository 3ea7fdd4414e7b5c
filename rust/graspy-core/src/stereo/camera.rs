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
    if (r.determinant() - 1.0).abs() > 1e-3 || (r.transpose() * r - Matrix3::identity()).abs().max() > 1e-3 || m[3] != [0.0, 0.0, 0.0, 1.0]
    {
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
    let specs: Vec<CameraSpec> =
        serde_json::from_str(json).map_err(|e| format!("not a valid camera list: {}", crate::error::one_line(&e.to_string())))?;
    if specs.is_empty() {
        return Err("a calibration needs at least one camera".into());
    }
    specs
        .iter()
        .map(|c| {
            let what = if c.name.is_empty() { "camera".to_string() } else { format!("camera '{}'", crate::error::one_line(&c.name)) };
            if c.width < 3
                || c.height < 3
                || ![c.fx, c.fy].iter().all(|v| v.is_finite() && *v > 0.0)
                || !c.cx.is_finite()
                || !c.cy.is_finite()
            {
                return Err(format!("{what}: width and height must be >= 3 and fx, fy positive, cx, cy finite"));
            }
            Ok(Camera {
                width: c.width,
                height: c.height,
                fx: c.fx,
                fy: c.fy,
                cx: c.cx,
                cy: c.cy,
                world_camera: isometry_from_rows(&c.t_world_camera, &format!("{what}: T_world_camera"))?,
            })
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
        use wide::f64x4;
        let [u, v, z] = self.pixels_and_depths(f64x4::splat(p.x), f64x4::splat(p.y), f64x4::splat(p.z)).map(|c| c.to_array()[0]);
        (z > 0.0).then_some([u, v])
    }

    /// The pixels (u, v) and depths z of four points in camera coordinates, by coordinate:
    /// u = fx x / z + cx, v = fy y / z + cy; (NaN, NaN) and z = -1 for a point not in front of
    /// the camera (depth 1e-9 or less).
    #[inline(always)]
    pub fn pixels_and_depths(&self, x: wide::f64x4, y: wide::f64x4, z: wide::f64x4) -> [wide::f64x4; 3] {
        use wide::f64x4;
        let ahead = z.simd_gt(f64x4::splat(1e-9));
        let nan = f64x4::splat(f64::NAN);
        let (fx, fy, cx, cy) = (f64x4::splat(self.fx), f64x4::splat(self.fy), f64x4::splat(self.cx), f64x4::splat(self.cy));
        [ahead.bitselect(fx * x / z + cx, nan), ahead.bitselect(fy * y / z + cy, nan), ahead.bitselect(z, f64x4::splat(-1.0))]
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
/// face labels, and its edges with their one or two faces. The fields are read-only in effect:
/// the tables below are derived from them once, so a changed mesh is a new `ContourMesh`.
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
    /// of the face when n . e > n . p0; by component (n.x, n.y, n.z, n . p0), so that the
    /// front test is one vector loop (see [`ContourMesh::plane`]).
    plane_components: [Vec<f64>; 4],
    /// The vertices by coordinate (x, y, z), so that projecting them all is one vector loop;
    /// padded with zeros to a multiple of four.
    coordinates: [Vec<f64>; 3],
    /// Per edge: its first faces, and its second ones, a boundary edge's second one being
    /// `triangles.len()`, a face that never shows its front (so the rule needs no case for
    /// boundaries). As i32: the vector kernel's gather indices.
    edge_faces: [Vec<i32>; 2],
    /// Per edge: its two vertices (what rasterising reads of `edges`, half the bytes).
    edge_ends: Vec<[u32; 2]>,
    /// Per edge: -1 where it is a contour whenever both its faces show their front (different
    /// labels, or bent more than the crease angle), else 0.
    edge_sharp: Vec<i32>,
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
        // Padded with zeros to whole vectors of four (project_vertices).
        let coordinates =
            [0, 1, 2].map(|k| vertices.iter().map(|v| v[k]).chain(std::iter::repeat(0.0)).take(vertices.len().div_ceil(4) * 4).collect());
        let vertices: Vec<Point3<f64>> = vertices.iter().map(|v| Point3::new(v[0], v[1], v[2])).collect();
        let labels = labels.unwrap_or_else(|| vec![0; triangles.len()]);
        let mut by_edge: HashMap<(u32, u32), Vec<u32>> = HashMap::new();
        for (f, t) in triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                by_edge.entry((a.min(b), a.max(b))).or_default().push(f as u32);
            }
        }
        let mut edges: Vec<(u32, u32, u32, u32)> =
            by_edge.into_iter().map(|((a, b), faces)| (a, b, faces[0], faces.get(1).copied().unwrap_or(u32::MAX))).collect();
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
                if a.norm() == 0.0 || b.norm() == 0.0 {
                    0.0
                } else {
                    a.angle(&b)
                }
            })
            .collect();
        // Face indices are below 2^31 (the gather's signed indices): a mesh of 2^31 triangles
        // would need 24 GiB for their vertex indices alone.
        let face_index = |f: u32| i32::try_from(f).expect("fewer than 2^31 triangles");
        let never_front = face_index(triangles.len() as u32);
        let edge_faces = [
            edges.iter().map(|e| face_index(e.2)).collect(),
            edges.iter().map(|e| if e.3 == u32::MAX { never_front } else { face_index(e.3) }).collect(),
        ];
        let plane_components = [0, 1, 2, 3].map(|k| planes.iter().map(|(n, d)| if k < 3 { n[k] } else { *d }).collect());
        let edge_ends = edges.iter().map(|e| [e.0, e.1]).collect();
        let mut mesh = ContourMesh {
            vertices,
            triangles,
            labels,
            edges,
            centre,
            radius,
            plane_components,
            coordinates,
            edge_faces,
            edge_ends,
            edge_sharp: Vec::new(),
            hide_occluded: true,
            convex,
            dihedral,
            crease: 0.0,
        };
        mesh.set_crease(DEFAULT_CREASE_DEG);
        mesh
    }

    /// Edges between two visible faces whose normals differ by more than `degrees` become
    /// contours, as label edges are (graspy's addition to seed 003's rule: meshes rarely carry
    /// labels, and a sharp edge is an image edge under any lighting); 180 or more turns it off.
    pub fn set_crease(&mut self, degrees: f64) {
        self.crease = degrees.to_radians();
        self.edge_sharp = self
            .edges
            .iter()
            .zip(&self.dihedral)
            .map(|(&(_, _, f0, f1), &bend)| {
                -((f1 != u32::MAX && (self.labels[f0 as usize] != self.labels[f1 as usize] || bend > self.crease)) as i32)
            })
            .collect();
    }

    /// Face f's plane: its (unnormalised) normal n and n . p0.
    fn plane(&self, f: usize) -> ([f64; 3], f64) {
        let [x, y, z, d] = &self.plane_components;
        ([x[f], y[f], z[f]], d[f])
    }

    /// Per face, -1 where it shows its front to `viewpoint` (object coordinates), else 0; and
    /// one more, 0, for the missing second face of boundary edges.
    fn front_faces(&self, viewpoint: &Point3<f64>, front: &mut Vec<i32>) {
        let e = [viewpoint.x, viewpoint.y, viewpoint.z];
        let [x, y, z, d] = &self.plane_components;
        front.clear();
        front.extend(x.iter().zip(y).zip(z).zip(d).map(|(((x, y), z), d)| -((x * e[0] + y * e[1] + z * e[2] > *d) as i32)));
        front.push(0);
    }

    /// The contour edges seen from `viewpoint` (object coordinates): edges between a front and
    /// a back face, boundary edges of front faces, and edges between front faces of different
    /// labels or bent beyond the crease angle.
    pub fn contour_edges(&self, viewpoint: &Point3<f64>) -> Vec<(u32, u32)> {
        let (mut front, mut edges) = (Vec::new(), Vec::new());
        self.front_faces(viewpoint, &mut front);
        self.contour_edges_of(&front, &mut edges);
        edges.iter().map(|&e| (self.edges[e as usize].0, self.edges[e as usize].1)).collect()
    }

    /// The indices of the contour edges, given [`ContourMesh::front_faces`]: (v0 xor v1) or
    /// (v0 and v1 and sharp), on masks.
    fn contour_edges_of(&self, front: &[i32], out: &mut Vec<u32>) {
        assert_eq!(front.len(), self.triangles.len() + 1, "one front flag per face, and the boundary's");
        let [f0, f1] = &self.edge_faces;
        let count = f0.len();
        assert!(f1.len() == count && self.edge_sharp.len() == count && count < i32::MAX as usize);
        out.clear();
        // Room for the vector kernel's last eight-lane store; written, not zeroed first (a
        // fill cost a tenth of the edge test).
        out.reserve(count + 8);
        let spare = out.spare_capacity_mut().as_mut_ptr() as *mut u32;
        // SAFETY: AVX2 is compiled in; the indices are below front.len() (ContourMesh::new),
        // the lengths are checked above, and out has room for count + 8 elements.
        #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
        let (mut n, done) = unsafe { contour_edges_avx2(f0, f1, &self.edge_sharp, front, spare) };
        #[cfg(not(all(target_arch = "x86_64", target_feature = "avx2")))]
        let (mut n, done) = (0, 0);
        // Branch-free: every edge is written and the count advances only for contour edges
        // (most edges are not, and which ones are is unpredictable).
        for e in done..count {
            let (v0, v1) = (front[f0[e] as usize], front[f1[e] as usize]);
            // SAFETY: n <= e < count, within the room reserved.
            unsafe { spare.add(n).write(e as u32) };
            n += ((v0 ^ v1) | (v0 & v1 & self.edge_sharp[e])) as u32 as usize >> 31;
        }
        // SAFETY: the first n elements were written (the kernel's and the loop's n <= count).
        unsafe { out.set_len(n) };
    }
}

/// For each eight-bit mask, the positions of its set bits, packed into the low bytes (the
/// left-packing shuffle of the AVX2 kernel below).
#[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
const PACKED_LANES: [u64; 256] = {
    let mut table = [0u64; 256];
    let mut mask = 0;
    while mask < 256 {
        let (mut lane, mut slot) = (0, 0);
        while lane < 8 {
            if mask & (1 << lane) != 0 {
                table[mask] |= (lane as u64) << (8 * slot);
                slot += 1;
            }
            lane += 1;
        }
        mask += 1;
    }
    table
};

/// Eight edges per step: the two faces' flags gathered, the rule on masks, the contour edges'
/// indices left-packed into `out` through a shuffle table. Returns the contour edges written
/// and the edges done (a multiple of 8; the caller does the rest).
///
/// # Safety
/// f1 and sharp as long as f0; every face index below front.len(); out has room for
/// f0.len() + 8 elements.
#[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
unsafe fn contour_edges_avx2(f0: &[i32], f1: &[i32], sharp: &[i32], front: &[i32], out: *mut u32) -> (usize, usize) {
    use std::arch::x86_64::*;
    let (mut n, mut e) = (0, 0);
    unsafe {
        let lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
        while e + 8 <= f0.len() {
            let load = |s: &[i32]| _mm256_loadu_si256(s.as_ptr().add(e) as *const __m256i);
            let v0 = _mm256_i32gather_epi32::<4>(front.as_ptr(), load(f0));
            let v1 = _mm256_i32gather_epi32::<4>(front.as_ptr(), load(f1));
            let contour = _mm256_or_si256(_mm256_xor_si256(v0, v1), _mm256_and_si256(_mm256_and_si256(v0, v1), load(sharp)));
            let mask = _mm256_movemask_ps(_mm256_castsi256_ps(contour)) as usize;
            let shuffle = _mm256_cvtepu8_epi32(_mm_cvtsi64_si128(PACKED_LANES[mask] as i64));
            let indices = _mm256_add_epi32(_mm256_set1_epi32(e as i32), lanes);
            _mm256_storeu_si256(out.add(n) as *mut __m256i, _mm256_permutevar8x32_epi32(indices, shuffle));
            n += mask.count_ones() as usize;
            e += 8;
        }
    }
    (n, e)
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

/// Image positions (u, v) and camera depths z of every vertex (and of the padding after the
/// last); (NaN, NaN) and z = -1 for a vertex not in front of the camera, so that an edge
/// reaching one has no length to sample.
#[derive(Default)]
struct Projected {
    uv: Vec<[f64; 2]>,
    z: Vec<f64>,
}

impl Projected {
    fn at(&self, i: u32) -> [f64; 3] {
        let i = i as usize;
        [self.uv[i][0], self.uv[i][1], self.z[i]]
    }
}

/// The object-to-camera rotation (as a matrix) and translation.
type ToCamera = (Matrix3<f64>, Vector3<f64>);

/// Every vertex at once, four per step: a loop of independent divisions runs at the divider's
/// throughput, while projecting each contour edge's ends in turn waits on its latency. The
/// positions are written as (u, v) pairs, the layout the segment pass loads.
fn project_vertices(mesh: &ContourMesh, (m, t): &ToCamera, camera: &Camera, out: &mut Projected) {
    use wide::f64x4;
    let [x, y, z] = &mesh.coordinates;
    // The coordinates are padded to whole vectors (ContourMesh::new).
    let n = x.len();
    debug_assert!(n % 4 == 0 && y.len() == n && z.len() == n);
    out.uv.resize(n, [0.0; 2]);
    out.z.resize(n, 0.0);
    let e = |r: usize, c: usize| f64x4::splat(m[(r, c)]);
    let load = |c: &[f64], i: usize| f64x4::new([c[i], c[i + 1], c[i + 2], c[i + 3]]);
    for ((i, uv), depth) in (0..n).step_by(4).zip(out.uv.chunks_exact_mut(4)).zip(out.z.chunks_exact_mut(4)) {
        let (px, py, pz) = (load(x, i), load(y, i), load(z, i));
        // m * p + t, in nalgebra's order of operations (row by row, the columns summed in turn).
        let qx = e(0, 0) * px + e(0, 1) * py + e(0, 2) * pz + f64x4::splat(t.x);
        let qy = e(1, 0) * px + e(1, 1) * py + e(1, 2) * pz + f64x4::splat(t.y);
        let qz = e(2, 0) * px + e(2, 1) * py + e(2, 2) * pz + f64x4::splat(t.z);
        let [u, v, z] = camera.pixels_and_depths(qx, qy, qz);
        uv.copy_from_slice(&pairs(u, v));
        depth.copy_from_slice(&z.to_array());
    }
}

/// Contour samples by coordinate, before the occlusion test: exact image positions, the
/// depth a hiding face must be nearer than, and the pixel ray's x and y at depth 1.
#[derive(Default)]
struct Samples {
    u: Vec<f64>,
    v: Vec<f64>,
    limit: Vec<f64>,
    ray_x: Vec<f64>,
    ray_y: Vec<f64>,
}

/// Which samples lie behind a front face by more than the margin already in their `limit`:
/// strictly inside the face's projection, with the face's plane nearer along the pixel's ray.
/// A point on a face's own edge is on its boundary, never strictly inside.
///
/// The loop runs over faces, not samples: the samples (a few hundred, on curves) are binned on
/// a grid of 8 px cells, row-major, so the samples of one cell row under a face's bounding box
/// are one contiguous run, tested against that face in a vector loop with its data in
/// registers. Which sample is hidden does not depend on the grid: a face whose box strictly
/// contains a sample covers the sample's cell.
fn hidden_samples(mesh: &ContourMesh, front: &[i32], projected: &Projected, (m, t): &ToCamera, samples: &Samples) -> Vec<bool> {
    let count = samples.u.len();
    let mut hidden = vec![false; count];
    if count == 0 {
        return hidden;
    }
    let fold = |s: &[f64], f: fn(f64, f64) -> f64, start: f64| s.iter().copied().fold(start, f);
    let lo = [fold(&samples.u, f64::min, f64::INFINITY), fold(&samples.v, f64::min, f64::INFINITY)];
    let hi = [fold(&samples.u, f64::max, f64::NEG_INFINITY), fold(&samples.v, f64::max, f64::NEG_INFINITY)];
    let farthest = fold(&samples.limit, f64::max, f64::NEG_INFINITY);
    let cell = ((hi[0] - lo[0]).max(hi[1] - lo[1]) / 64.0).max(8.0);
    let cols = ((hi[0] - lo[0]) / cell) as usize + 1;
    let rows = ((hi[1] - lo[1]) / cell) as usize + 1;
    let cell_of = |x: f64, o: f64, n: usize| (((x - o) / cell).floor().max(0.0) as usize).min(n - 1);
    // Counting sort of the samples by cell.
    let cells: Vec<usize> =
        samples.u.iter().zip(&samples.v).map(|(&u, &v)| cell_of(v, lo[1], rows) * cols + cell_of(u, lo[0], cols)).collect();
    let mut start = vec![0u32; cols * rows + 1];
    for &c in &cells {
        start[c + 1] += 1;
    }
    for k in 1..start.len() {
        start[k] += start[k - 1];
    }
    let mut fill = start.clone();
    let mut order = vec![0u32; count];
    for (j, &c) in cells.iter().enumerate() {
        order[fill[c] as usize] = j as u32;
        fill[c] += 1;
    }
    let sorted = |s: &[f64]| -> Vec<f64> { order.iter().map(|&j| s[j as usize]).collect() };
    let (u, v, limit, ray_x, ray_y) =
        (sorted(&samples.u), sorted(&samples.v), sorted(&samples.limit), sorted(&samples.ray_x), sorted(&samples.ray_y));
    let mut hidden_sorted = vec![false; count];
    for (f, tri) in mesh.triangles.iter().enumerate().filter(|&(f, _)| front[f] != 0) {
        let (n, d) = mesh.plane(f);
        let p = tri.map(|i| projected.at(i));
        if p.iter().any(|q| q[2] <= 0.0) {
            continue;
        }
        let near = p[0][2].min(p[1][2]).min(p[2][2]);
        let bounds = [
            p[0][0].min(p[1][0]).min(p[2][0]),
            p[0][0].max(p[1][0]).max(p[2][0]),
            p[0][1].min(p[1][1]).min(p[2][1]),
            p[0][1].max(p[1][1]).max(p[2][1]),
        ];
        if near >= farthest || bounds[1] <= lo[0] || bounds[0] >= hi[0] || bounds[3] <= lo[1] || bounds[2] >= hi[1] {
            continue;
        }
        let nc = m * Vector3::new(n[0], n[1], n[2]);
        let (normal, offset) = ([nc.x, nc.y, nc.z], d + nc.dot(t));
        let [a, b, c] = p.map(|q| [q[0], q[1]]);
        let (c0, c1) = (cell_of(bounds[0], lo[0], cols), cell_of(bounds[1], lo[0], cols));
        for row in cell_of(bounds[2], lo[1], rows)..=cell_of(bounds[3], lo[1], rows) {
            let run = start[row * cols + c0] as usize..start[row * cols + c1 + 1] as usize;
            let (u, v, limit, ray_x, ray_y, hidden) =
                (&u[run.clone()], &v[run.clone()], &limit[run.clone()], &ray_x[run.clone()], &ray_y[run.clone()], &mut hidden_sorted[run]);
            for j in 0..hidden.len().min(u.len()).min(v.len()).min(limit.len()).min(ray_x.len()).min(ray_y.len()) {
                let (x, y, lim) = (u[j], v[j], limit[j]);
                let side = |p: [f64; 2], q: [f64; 2]| (q[0] - p[0]) * (y - p[1]) - (q[1] - p[1]) * (x - p[0]);
                let (s0, s1, s2) = (side(a, b), side(b, c), side(c, a));
                let inside = ((s0 > 0.0) & (s1 > 0.0) & (s2 > 0.0)) | ((s0 < 0.0) & (s1 < 0.0) & (s2 < 0.0));
                let denominator = normal[0] * ray_x[j] + normal[1] * ray_y[j] + normal[2];
                let z_face = offset / denominator;
                // Every test evaluated (no short cuts), so that the loop vectorises.
                let boxed = (near < lim) & (x > bounds[0]) & (x < bounds[1]) & (y > bounds[2]) & (y < bounds[3]);
                hidden[j] |= boxed & inside & (denominator.abs() > 1e-12) & (z_face > 0.0) & (z_face < lim);
            }
        }
    }
    for (&j, &h) in order.iter().zip(&hidden_sorted) {
        hidden[j as usize] = h;
    }
    hidden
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

/// One projected contour edge's samples: its start, direction (end minus start), sample count
/// and spacing (as a fraction of the edge). Sample k lies at s = (k + 1/2) / count.
struct Segment {
    start: [f64; 2],
    direction: [f64; 2],
    count: usize,
    step: f64,
}

impl Segment {
    /// The image position of sample k, at s = (k + 1/2) / count along the segment.
    #[inline(always)]
    fn at(&self, k: usize) -> (f64, [f64; 2]) {
        // Through i64: usize to f64 has no single instruction before AVX-512.
        sample_at(self.start, self.direction, self.step, k as i64 as f64)
    }

    /// The samples whose rounded pixel lies in the image of size `u_max + 1` x `v_max + 1`: an
    /// interval of k, since each coordinate is monotonic in k (also in floating point). Found
    /// from the line equation, then settled by the exact test at its ends, so that a segment
    /// reaching far out of the image (a vertex close to the camera plane) costs no more than
    /// one inside it.
    fn visible_range(&self, u_max: f64, v_max: f64) -> std::ops::Range<usize> {
        let shows = |k: usize| {
            let (_, [u, v]) = self.at(k);
            let (u, v) = (u.round(), v.round());
            u >= 0.0 && v >= 0.0 && u <= u_max && v <= v_max
        };
        let count = self.count as f64;
        let (mut first, mut last) = (0.0f64, count);
        for (x0, dx, max) in [(self.start[0], self.direction[0], u_max), (self.start[1], self.direction[1], v_max)] {
            // x0 + s dx within [-1/2, max + 1/2], s = (k + 1/2) / count.
            if dx != 0.0 {
                let (ka, kb) = ((-0.5 - x0) / dx * count - 0.5, (max + 0.5 - x0) / dx * count - 0.5);
                first = first.max(ka.min(kb).floor());
                last = last.min(ka.max(kb).ceil() + 1.0);
            }
        }
        let (mut first, mut last) = (first.clamp(0.0, count) as usize, last.clamp(0.0, count) as usize);
        while first < last && !shows(first) {
            first += 1;
        }
        while first > 0 && shows(first - 1) {
            first -= 1;
        }
        if first >= last || !shows(first) {
            return 0..0;
        }
        while last > first + 1 && !shows(last - 1) {
            last -= 1;
        }
        while last < self.count && shows(last) {
            last += 1;
        }
        first..last
    }
}

/// Sample k (an integer, as f64) of a segment: its parameter s = (k + 1/2) step along the
/// segment and its image position. Written once: the vector kernel below computes the same
/// operations in the same order, so both give the same bits.
#[inline(always)]
fn sample_at(start: [f64; 2], direction: [f64; 2], step: f64, k: f64) -> (f64, [f64; 2]) {
    let s = (k + 0.5) * step;
    (s, [start[0] + s * direction[0], start[1] + s * direction[1]])
}

/// Four contour edges' image segments: per edge its start (u, v) and direction (du, dv) as
/// pairs (two edges per vector) and the unit normal of its image segment as an f32 pair (what
/// the sample kernels broadcast from memory), and by lane the sample spacing as a fraction of
/// the edge and the samples shown (`first`, as f64, and `shown` of them; none for an edge that
/// cannot be sampled and for the padding lanes of the last four).
#[derive(Default, Clone, Copy)]
struct Segments4 {
    start: [wide::f64x4; 2],
    direction: [wide::f64x4; 2],
    normal: [[f32; 2]; 4],
    step: wide::f64x4,
    first: wide::f64x4,
    shown: [u64; 4],
}

impl Segments4 {
    fn segment(&self, lane: usize) -> (Segment, usize, usize) {
        let pair = |p: &[wide::f64x4; 2]| {
            let x = p[lane / 2].to_array();
            [x[2 * (lane % 2)], x[2 * (lane % 2) + 1]]
        };
        (
            Segment { start: pair(&self.start), direction: pair(&self.direction), count: 0, step: self.step.as_array()[lane] },
            self.first.as_array()[lane] as usize,
            self.shown[lane] as usize,
        )
    }

    /// Lane `lane`'s start and direction pairs in memory, for the kernel's broadcasts.
    #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
    fn pairs_of(&self, lane: usize) -> (*const f64, *const f64) {
        // SAFETY: each array holds four pairs of f64, contiguous.
        unsafe { ((self.start.as_ptr() as *const f64).add(2 * lane), (self.direction.as_ptr() as *const f64).add(2 * lane)) }
    }
}

/// The (u, v) pairs of four vertices, two per vector, and their u and v by lane.
#[inline(always)]
fn load_pairs(uv: &[[f64; 2]], i: [usize; 4]) -> ([wide::f64x4; 2], wide::f64x4, wide::f64x4) {
    let p = [uv[i[0]], uv[i[1]], uv[i[2]], uv[i[3]]];
    #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
    // SAFETY: AVX2 is compiled in; f64x4 and __m256d are both four f64 in 32 aligned bytes.
    unsafe {
        use std::arch::x86_64::*;
        let two = |a: [f64; 2], b: [f64; 2]| {
            _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(_mm_loadu_pd(a.as_ptr())), _mm_loadu_pd(b.as_ptr()))
        };
        let (p01, p23) = (two(p[0], p[1]), two(p[2], p[3]));
        // (u0, u2, u1, u3) and (v0, v2, v1, v3), reordered.
        let (u, v) =
            (_mm256_permute4x64_pd::<0xD8>(_mm256_unpacklo_pd(p01, p23)), _mm256_permute4x64_pd::<0xD8>(_mm256_unpackhi_pd(p01, p23)));
        let f = |x: __m256d| std::mem::transmute::<__m256d, wide::f64x4>(x);
        ([f(p01), f(p23)], f(u), f(v))
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "avx2")))]
    {
        let f = wide::f64x4::new;
        ([f([p[0][0], p[0][1], p[1][0], p[1][1]]), f([p[2][0], p[2][1], p[3][0], p[3][1]])], f(p.map(|q| q[0])), f(p.map(|q| q[1])))
    }
}

/// Lane by lane, the pairs (a, b).
#[inline(always)]
fn pairs(a: wide::f64x4, b: wide::f64x4) -> [[f64; 2]; 4] {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
    // SAFETY: AVX2 is compiled in; f64x4 and __m256d are both four f64 in 32 aligned bytes.
    unsafe {
        use std::arch::x86_64::*;
        let (a, b) = (std::mem::transmute::<wide::f64x4, __m256d>(a), std::mem::transmute::<wide::f64x4, __m256d>(b));
        let (even, odd) = (_mm256_unpacklo_pd(a, b), _mm256_unpackhi_pd(a, b));
        std::mem::transmute::<[__m256d; 2], [[f64; 2]; 4]>([
            _mm256_permute2f128_pd::<0x20>(even, odd),
            _mm256_permute2f128_pd::<0x31>(even, odd),
        ])
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "avx2")))]
    {
        let (a, b) = (a.to_array(), b.to_array());
        [0, 1, 2, 3].map(|lane| [a[lane], b[lane]])
    }
}

/// Lane by lane, the pairs (a, b) rounded to f32 (as `as f32` rounds).
#[inline(always)]
fn pairs_f32(a: wide::f64x4, b: wide::f64x4) -> [[f32; 2]; 4] {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
    // SAFETY: as in `pairs`; the conversion rounds to nearest, the default rounding mode.
    unsafe {
        use std::arch::x86_64::*;
        let (a, b) = (
            _mm256_cvtpd_ps(std::mem::transmute::<wide::f64x4, __m256d>(a)),
            _mm256_cvtpd_ps(std::mem::transmute::<wide::f64x4, __m256d>(b)),
        );
        std::mem::transmute::<__m256, [[f32; 2]; 4]>(_mm256_set_m128(_mm_unpackhi_ps(a, b), _mm_unpacklo_ps(a, b)))
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "avx2")))]
    {
        let (a, b) = (a.to_array(), b.to_array());
        [0, 1, 2, 3].map(|lane| [a[lane] as f32, b[lane] as f32])
    }
}

/// Whole numbers in [0, 2^31) as u64.
#[inline(always)]
fn whole_u64(x: wide::f64x4) -> [u64; 4] {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
    // SAFETY: AVX2 is compiled in; f64x4 and __m256d are both four f64 in 32 aligned bytes.
    unsafe {
        use std::arch::x86_64::*;
        std::mem::transmute::<__m256i, [u64; 4]>(_mm256_cvtepu32_epi64(_mm256_cvttpd_epi32(std::mem::transmute::<wide::f64x4, __m256d>(x))))
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "avx2")))]
    x.to_array().map(|v| v as u64)
}

/// Four edges between the passes of [`segments_of`]: their directions, squared lengths, and as
/// masks the lanes in use and those inside the image.
#[derive(Default, Clone, Copy)]
struct Pending {
    du: wide::f64x4,
    dv: wide::f64x4,
    length2: wide::f64x4,
    lanes: wide::f64x4,
    inside: wide::f64x4,
}

/// The segments to sample of the contour edges `edges` (indices into `mesh.edges`), four per
/// [`Segments4`], with the samples shown (edges with an end behind the camera or of no length
/// show none), and the number of samples outside the image. Four edges per vector, in two
/// passes: the loads and differences, then the square roots, divisions and counts.
fn segments_of(
    mesh: &ContourMesh,
    edges: &[u32],
    projected: &Projected,
    inv_spacing: f64,
    (u_max, v_max): (f64, f64),
    segments: &mut Vec<Segments4>,
    pending: &mut Vec<Pending>,
) -> (usize, usize) {
    use wide::f64x4;
    let (zero, one) = (f64x4::ZERO, f64x4::ONE);
    let within = |u: f64x4, v: f64x4| u.simd_ge(zero) & v.simd_ge(zero) & u.simd_le(f64x4::splat(u_max)) & v.simd_le(f64x4::splat(v_max));
    let (mut total, mut clipped) = (0usize, 0usize);
    segments.resize(edges.len().div_ceil(4), Segments4::default());
    pending.resize(segments.len(), Pending::default());
    // Two passes: in one, each square root waited on its edge's loads and the next edges'
    // loads on it (too few edges in flight to hide the latency); split, 0.3 us faster.
    for ((chunk, g), w) in edges.chunks(4).zip(segments.iter_mut()).zip(pending.iter_mut()) {
        // Four edges' ends (a short last chunk repeats its first edge).
        let ends = [0, 1, 2, 3].map(|lane| mesh.edge_ends[chunk[lane.min(chunk.len() - 1)] as usize]);
        let (a_pairs, au, av) = load_pairs(&projected.uv, ends.map(|e| e[0] as usize));
        let (b_pairs, bu, bv) = load_pairs(&projected.uv, ends.map(|e| e[1] as usize));
        let (du, dv) = (bu - au, bv - av);
        (g.start, g.direction) = (a_pairs, [b_pairs[0] - a_pairs[0], b_pairs[1] - a_pairs[1]]);
        // A segment inside the image has every sample inside (the image is convex, and
        // rounding stays within it).
        let lanes = f64x4::new([0, 1, 2, 3].map(|lane| if lane < chunk.len() { f64::from_bits(u64::MAX) } else { 0.0 }));
        *w = Pending { du, dv, length2: du * du + dv * dv, lanes, inside: within(au, av) & within(bu, bv) & lanes };
    }
    let mut totals = zero;
    for (g, w) in segments.iter_mut().zip(pending.iter()) {
        let Pending { du, dv, length2, lanes, inside } = *w;
        // Not hypot: glibc's costs a third of a rasterisation, and these lengths cannot overflow.
        let l = length2.sqrt();
        let inv = one / l;
        // max(x, 1) keeps 1 when x is NaN, as f64::max does (only for unusable edges).
        let count = (l * f64x4::splat(inv_spacing)).floor().max(one);
        (g.normal, g.step, g.first) = (pairs_f32(-dv * inv, du * inv), one / count, zero);
        // An end behind the camera makes the length NaN (Projected).
        let usable = l.simd_gt(f64x4::splat(1e-9)) & lanes;
        // Branch-free: almost every edge lies inside the image; counts of 2^30 or more go
        // the clipped edges' way (as integers they would not fit the conversion).
        let inside = inside & usable & count.simd_lt(f64x4::splat(1073741824.0));
        let shown = inside & count;
        (g.shown, totals) = (whole_u64(shown), totals + shown);
        let (usable, inside) = (usable.to_bitmask(), inside.to_bitmask());
        if usable != inside {
            let (mut first, count) = ([0.0; 4], count.to_array());
            for lane in (0..4).filter(|&lane| (usable & !inside) & (1 << lane) != 0) {
                let (mut segment, _, _) = g.segment(lane);
                segment.count = count[lane] as usize;
                let shown = segment.visible_range(u_max, v_max);
                clipped = clipped.saturating_add(segment.count - shown.len());
                (first[lane], g.shown[lane]) = (shown.start as f64, shown.len() as u64);
                total += shown.len();
            }
            g.first = f64x4::new(first);
        }
    }
    // Whole numbers below 2^30 each: the sum is exact.
    (total + totals.reduce_add() as usize, clipped)
}

/// Writes every shown sample of `segments`, in order: its rounded pixel, its position and its
/// segment's normal; with the vector kernel where AVX2 is compiled in (it gives the same bits
/// as [`write_samples_scalar`]).
///
/// # Safety
/// The outputs have room for `total + 2` samples, `total` the sum of `shown`; every shown
/// sample rounds into (-1/2, 2^31) in both coordinates (it lies in the image).
unsafe fn write_samples(segments: &[Segments4], points: *mut [i32; 2], positions: *mut [f32; 2], normals: *mut [f32; 2]) {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
    // SAFETY: AVX2 is compiled in; the caller's promises are the kernel's.
    unsafe {
        write_samples_avx2(segments, points, positions, normals)
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "avx2")))]
    // SAFETY: the caller's promises are the kernel's.
    unsafe {
        write_samples_scalar(segments, points, positions, normals)
    }
}

/// The samples one at a time: the reference the vector kernels are tested against, and the
/// kernel of builds without AVX2.
///
/// # Safety
/// As [`write_samples`] (room for `total` samples suffices).
#[cfg_attr(all(target_arch = "x86_64", target_feature = "avx2"), allow(dead_code))]
unsafe fn write_samples_scalar(segments: &[Segments4], points: *mut [i32; 2], positions: *mut [f32; 2], normals: *mut [f32; 2]) {
    let mut j = 0usize;
    for g in segments {
        for lane in 0..4 {
            let (segment, first, shown) = g.segment(lane);
            for k in first..first + shown {
                let (_, [u, v]) = segment.at(k);
                // SAFETY: room for every shown sample, and shown samples lie in the image.
                unsafe {
                    points.add(j).write([rounded(u), rounded(v)]);
                    positions.add(j).write([u as f32, v as f32]);
                    normals.add(j).write(g.normal[lane]);
                }
                j += 1;
            }
        }
    }
}

/// Two samples of an edge per step, in one vector, interleaved (u, v, u, v): the conversions
/// then give the outputs' own layout. The write past an edge's last sample (when it has an odd
/// number) is overwritten by the next edge's, so the outputs need room for `total + 2`
/// samples. (Four samples per step, in two vectors or in one AVX-512 vector, measured slower:
/// most edges have one to three samples.)
///
/// # Safety
/// As [`write_samples`]; AVX2 is compiled in.
#[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
unsafe fn write_samples_avx2(segments: &[Segments4], points: *mut [i32; 2], positions: *mut [f32; 2], normals: *mut [f32; 2]) {
    use std::arch::x86_64::*;
    unsafe {
        let (half, rounding) = (_mm256_set1_pd(0.5), _mm256_set1_pd(0.49999999999999994));
        let pair = _mm256_setr_pd(0.0, 0.0, 1.0, 1.0);
        let mut j = 0usize;
        for g in segments {
            for lane in 0..4 {
                let (start, direction) = g.pairs_of(lane);
                let (start, direction) =
                    (_mm256_broadcast_pd(&*(start as *const __m128d)), _mm256_broadcast_pd(&*(direction as *const __m128d)));
                let step = _mm256_set1_pd(g.step.as_array()[lane]);
                let normal = _mm_set1_pd(f64::from_bits((g.normal[lane].as_ptr() as *const u64).read_unaligned()));
                let (first, shown) = (g.first.as_array()[lane], g.shown[lane] as usize);
                let mut k = 0;
                loop {
                    // sample_at's operations in its order: s = (k + 1/2) step, then
                    // start + s direction (no fused multiply-add).
                    let base = _mm256_set1_pd(first + k as f64);
                    let position =
                        _mm256_add_pd(start, _mm256_mul_pd(_mm256_mul_pd(_mm256_add_pd(_mm256_add_pd(base, pair), half), step), direction));
                    // round(x) as truncate(x + 0.49999999999999994), as `rounded` does.
                    _mm_storeu_si128(points.add(j + k) as *mut __m128i, _mm256_cvttpd_epi32(_mm256_add_pd(position, rounding)));
                    _mm_storeu_ps(positions.add(j + k) as *mut f32, _mm256_cvtpd_ps(position));
                    _mm_storeu_pd(normals.add(j + k) as *mut f64, normal);
                    k += 2;
                    if k >= shown {
                        break;
                    }
                }
                j += shown;
            }
        }
    }
}

/// The buffers of one rasterisation, kept per thread: allocating them each time cost a tenth
/// of it.
#[derive(Default)]
struct Scratch {
    front: Vec<i32>,
    edges: Vec<u32>,
    projected: Projected,
    segments: Vec<Segments4>,
    pending: Vec<Pending>,
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::new(Scratch::default());
}

/// round(x) as an integer for x in (-1/2, 2^31): truncating x + 0.49999999999999994 is how
/// the compiler itself rounds half away from zero, and needs no separate rounding step.
///
/// # Safety
/// x must lie in that range (the samples in the image do: their rounded pixel is in it).
#[inline(always)]
#[cfg_attr(all(target_arch = "x86_64", target_feature = "avx2"), allow(dead_code))]
unsafe fn rounded(x: f64) -> i32 {
    unsafe { (x + 0.49999999999999994).to_int_unchecked::<i32>() }
}

/// The contour of `mesh` at `world_object` in `camera`, sampled every `spacing` px along each
/// projected contour edge (at least once per edge, at its middle for short ones). Unless the
/// mesh is convex or `hide_occluded` is off, samples hidden behind a nearer front face are
/// dropped (the back rims and inner silhouettes of a cup seen over its front wall); graspy's
/// addition to seed 003, whose contour is the front/back and label rule only (notes section 2).
pub fn rasterize(mesh: &ContourMesh, world_object: &Isometry3<f64>, camera: &Camera, spacing: f64) -> Contour {
    let mut out = Contour::default();
    rasterize_into(mesh, world_object, camera, spacing, &mut out);
    out
}

/// [`rasterize`] into `out`, reusing its buffers (the search rasterises thousands of poses).
pub fn rasterize_into(mesh: &ContourMesh, world_object: &Isometry3<f64>, camera: &Camera, spacing: f64, out: &mut Contour) {
    SCRATCH.with(|scratch| match scratch.try_borrow_mut() {
        Ok(mut scratch) => rasterize_with(mesh, world_object, camera, spacing, &mut scratch, out),
        Err(_) => rasterize_with(mesh, world_object, camera, spacing, &mut Scratch::default(), out),
    })
}

fn rasterize_with(
    mesh: &ContourMesh,
    world_object: &Isometry3<f64>,
    camera: &Camera,
    spacing: f64,
    scratch: &mut Scratch,
    out: &mut Contour,
) {
    let camera_object = camera.world_camera.inverse() * world_object;
    let viewpoint = camera_object.inverse() * Point3::origin();
    let to_camera: ToCamera = (*camera_object.rotation.to_rotation_matrix().matrix(), camera_object.translation.vector);
    let image = ((camera.width - 1) as f64, (camera.height - 1) as f64);
    let Scratch { front, edges, projected, segments, pending } = scratch;
    mesh.front_faces(&viewpoint, front);
    mesh.contour_edges_of(front, edges);
    project_vertices(mesh, &to_camera, camera, projected);
    let (total, clipped) = segments_of(mesh, edges, projected, 1.0 / spacing, image, segments, pending);
    out.clipped = clipped;
    out.points.clear();
    out.points.reserve(total + 2);
    for buffer in [&mut out.positions, &mut out.normals] {
        buffer.clear();
        buffer.reserve(total + 2);
    }
    // SAFETY: room for total + 2 samples was reserved, the kernel writes the first total of
    // them (shown samples round into the image, Segment::visible_range), and the element types
    // need no drop.
    unsafe {
        write_samples(segments, out.points.as_mut_ptr(), out.positions.as_mut_ptr(), out.normals.as_mut_ptr());
        out.points.set_len(total);
        out.positions.set_len(total);
        out.normals.set_len(total);
    }
    if mesh.hide_occluded && !mesh.convex {
        let eps = 1e-3 * mesh.radius;
        let mut samples = Samples {
            u: Vec::with_capacity(total),
            v: Vec::with_capacity(total),
            limit: Vec::with_capacity(total),
            ray_x: Vec::with_capacity(total),
            ray_y: Vec::with_capacity(total),
        };
        for (i, g) in segments.iter().enumerate() {
            for lane in (0..4).filter(|&lane| g.shown[lane] > 0) {
                let (segment, first, shown) = g.segment(lane);
                let [a, b] = mesh.edge_ends[edges[4 * i + lane] as usize];
                let (z0, z1) = (projected.z[a as usize], projected.z[b as usize]);
                for k in first..first + shown {
                    let (s, [uf, vf]) = segment.at(k);
                    // Perspective-correct depth along the edge: 1/z is linear in the image.
                    let z = 1.0 / ((1.0 - s) / z0 + s / z1);
                    let ray = camera.direction(uf, vf);
                    samples.u.push(uf);
                    samples.v.push(vf);
                    samples.limit.push(z - eps);
                    samples.ray_x.push(ray.x);
                    samples.ray_y.push(ray.y);
                }
            }
        }
        let hidden = hidden_samples(mesh, front, projected, &to_camera, &samples);
        let mut kept = 0;
        for (i, &h) in hidden.iter().enumerate() {
            if !h {
                out.points[kept] = out.points[i];
                out.positions[kept] = out.positions[i];
                out.normals[kept] = out.normals[i];
                kept += 1;
            }
        }
        out.points.truncate(kept);
        out.positions.truncate(kept);
        out.normals.truncate(kept);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sample kernel's signature: segments in, sample pixels, positions and normals out.
    type SampleKernel = unsafe fn(&[Segments4], *mut [i32; 2], *mut [f32; 2], *mut [f32; 2]);

    #[test]
    fn the_default_crease_is_the_bindings_literal() {
        // rust/graspy-py writes 40.0 in its Python signatures (pyo3 shows only literals there).
        assert_eq!(super::DEFAULT_CREASE_DEG, 40.0);
    }

    /// A bumpy closed UV sphere with two labels, so that every branch of the rule occurs
    /// (front/back, label edges, creases), and the edge count is no multiple of 8.
    fn bumpy() -> ContourMesh {
        let (bands, meridians) = (7usize, 11usize);
        let mut vertices = vec![[0.0, 0.0, 1.0]];
        for i in 1..bands {
            let theta = std::f64::consts::PI * i as f64 / bands as f64;
            for j in 0..meridians {
                let phi = std::f64::consts::TAU * j as f64 / meridians as f64;
                let r = 1.0 + 0.3 * ((3 * i + 5 * j) % 4) as f64 / 3.0;
                vertices.push([r * theta.sin() * phi.cos(), r * theta.sin() * phi.sin(), r * theta.cos()]);
            }
        }
        vertices.push([0.0, 0.0, -1.0]);
        let ring = |i: usize, j: usize| (1 + (i - 1) * meridians + j % meridians) as u32;
        let south = vertices.len() as u32 - 1;
        let mut triangles = Vec::new();
        for j in 0..meridians {
            triangles.push([0, ring(1, j), ring(1, j + 1)]);
            triangles.push([south, ring(bands - 1, j + 1), ring(bands - 1, j)]);
            for i in 1..bands - 1 {
                triangles.push([ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)]);
                triangles.push([ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)]);
            }
        }
        let labels = (0..triangles.len()).map(|f| (f % 5 == 0) as u32).collect();
        ContourMesh::new(vertices, triangles, Some(labels))
    }

    #[test]
    fn the_contour_edge_kernel_follows_the_rule_edge_by_edge() {
        let mesh = bumpy();
        assert_ne!(mesh.edges.len() % 8, 0);
        for i in 0..200 {
            let a = i as f64 * 0.37;
            let e = Point3::new(3.0 * a.cos(), 2.5 * (1.3 * a).sin(), 2.0 * (0.7 * a).cos());
            // The rule straight from the edge list, faces' planes, labels and bends.
            let front = |f: u32| {
                let (n, d) = mesh.plane(f as usize);
                n[0] * e.x + n[1] * e.y + n[2] * e.z > d
            };
            let expected: Vec<(u32, u32)> = mesh
                .edges
                .iter()
                .zip(&mesh.dihedral)
                .filter(|&(&(_, _, f0, f1), &bend)| {
                    if f1 == u32::MAX {
                        return front(f0);
                    }
                    let (v0, v1) = (front(f0), front(f1));
                    v0 != v1 || (v0 && v1 && (mesh.labels[f0 as usize] != mesh.labels[f1 as usize] || bend > mesh.crease))
                })
                .map(|(&(a, b, _, _), _)| (a, b))
                .collect();
            assert_eq!(mesh.contour_edges(&e), expected, "viewpoint {e}");
        }
    }

    #[test]
    fn the_visible_range_is_the_samples_that_round_into_the_image() {
        let (u_max, v_max) = (639.0, 479.0);
        let shows = |g: &Segment, k: usize| {
            let (_, [u, v]) = g.at(k);
            let (u, v) = (u.round(), v.round());
            u >= 0.0 && v >= 0.0 && u <= u_max && v <= v_max
        };
        let mut state = 12345u64;
        let mut random = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..3000 {
            // Ends from well inside to far outside the image, on the edges' lines exactly too.
            let mut end = || [-700.0 + 2000.0 * random(), -500.0 + 1500.0 * random()];
            let (mut a, mut b) = (end(), end());
            if random() < 0.2 {
                (a[0], b[0]) = (-0.5, -0.5 + 1e-13 * random());
            }
            if random() < 0.2 {
                b[1] = a[1];
            }
            let (d, count) = ([b[0] - a[0], b[1] - a[1]], 1 + (random() * 1500.0) as usize);
            let g = Segment { start: a, direction: d, count, step: 1.0 / count as f64 };
            let range = g.visible_range(u_max, v_max);
            let expected: Vec<usize> = (0..count).filter(|&k| shows(&g, k)).collect();
            assert_eq!(range.clone().collect::<Vec<_>>(), expected, "segment {a:?} -> {b:?}, {count} samples");
        }
    }

    #[test]
    fn the_vector_sample_kernel_writes_the_scalar_kernels_samples() {
        // Poses near and far, partly out of the image, at three spacings (one sample per
        // edge, a few, many), so that edges with odd and even numbers of samples, more than
        // 4, and clipped edges (first > 0) all occur.
        let mesh = bumpy();
        let camera = Camera { width: 640, height: 480, fx: 500.0, fy: 500.0, cx: 319.5, cy: 239.5, world_camera: Isometry3::identity() };
        let (mut long, mut clipped_edges) = (0, 0);
        for i in 0..60 {
            let a = i as f64 * 0.53;
            let pose = Isometry3::from_parts(
                Translation3::new(1.5 * a.sin(), 1.2 * a.cos(), 2.5 + 3.0 * (0.5 + 0.5 * (0.7 * a).sin())),
                UnitQuaternion::from_euler_angles(a, 0.4 * a, 1.1 * a),
            );
            let camera_object = camera.world_camera.inverse() * pose;
            let to_camera: ToCamera = (*camera_object.rotation.to_rotation_matrix().matrix(), camera_object.translation.vector);
            let (mut front, mut edges, mut projected, mut segments) = (Vec::new(), Vec::new(), Projected::default(), Vec::new());
            mesh.front_faces(&(camera_object.inverse() * Point3::origin()), &mut front);
            mesh.contour_edges_of(&front, &mut edges);
            project_vertices(&mesh, &to_camera, &camera, &mut projected);
            for spacing in [f64::INFINITY, 2.0, 0.3] {
                let (total, _) = segments_of(&mesh, &edges, &projected, 1.0 / spacing, (639.0, 479.0), &mut segments, &mut Vec::new());
                long += segments.iter().flat_map(|g| g.shown).filter(|&n| n > 4).count();
                clipped_edges += segments.iter().filter(|g| g.first.to_array().iter().any(|&f| f > 0.0)).count();
                let run = |kernel: SampleKernel| {
                    let (mut p, mut x, mut n) = (vec![[0i32; 2]; total + 2], vec![[0f32; 2]; total + 2], vec![[0f32; 2]; total + 2]);
                    // SAFETY: room for total + 2 samples; shown samples lie in the image.
                    unsafe { kernel(&segments, p.as_mut_ptr(), x.as_mut_ptr(), n.as_mut_ptr()) };
                    let bits = |v: &[[f32; 2]]| v[..total].iter().map(|q| q.map(f32::to_bits)).collect::<Vec<_>>();
                    (p[..total].to_vec(), bits(&x), bits(&n))
                };
                let expected = run(write_samples_scalar);
                assert_eq!(run(write_samples), expected, "pose {i}, spacing {spacing}");
                #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
                assert_eq!(run(write_samples_avx2), expected, "AVX2, pose {i}, spacing {spacing}");
            }
        }
        assert!(long > 100 && clipped_edges > 5, "{long} edges of more than 4 samples, {clipped_edges} clipped");
    }

    #[test]
    fn the_binned_occlusion_test_hides_what_every_face_against_every_sample_hides() {
        // The bumpy sphere is not convex: its bumps hide parts of its contour. Samples spread
        // over the image at the depths of its surface, every front face tested against every
        // sample with the same predicate, no grid.
        let mesh = bumpy();
        assert!(!mesh.convex);
        let camera = Camera { width: 640, height: 480, fx: 500.0, fy: 500.0, cx: 319.5, cy: 239.5, world_camera: Isometry3::identity() };
        let mut total_hidden = 0;
        for i in 0..40 {
            let a = i as f64 * 0.61;
            let pose = Isometry3::from_parts(
                Translation3::new(0.2 * a.sin(), 0.15 * a.cos(), 4.0 + a.sin()),
                UnitQuaternion::from_euler_angles(a, 0.7 * a, 0.3 * a),
            );
            let camera_object = camera.world_camera.inverse() * pose;
            let to_camera: ToCamera = (*camera_object.rotation.to_rotation_matrix().matrix(), camera_object.translation.vector);
            let mut front = Vec::new();
            mesh.front_faces(&(camera_object.inverse() * Point3::origin()), &mut front);
            let mut projected = Projected::default();
            project_vertices(&mesh, &to_camera, &camera, &mut projected);
            let mut samples = Samples::default();
            for k in 0..600 {
                let (u, v) = (200.0 + (k * 37 % 240) as f64 + 0.3, 120.0 + (k * 53 % 240) as f64 + 0.7);
                let ray = camera.direction(u, v);
                samples.u.push(u);
                samples.v.push(v);
                samples.limit.push(camera_object.translation.vector.z + 0.6 * ((k % 7) as f64 / 3.0 - 1.0));
                samples.ray_x.push(ray.x);
                samples.ray_y.push(ray.y);
            }
            let (m, t) = &to_camera;
            let expected: Vec<bool> = (0..samples.u.len())
                .map(|j| {
                    let (x, y, limit) = (samples.u[j], samples.v[j], samples.limit[j]);
                    mesh.triangles.iter().enumerate().filter(|&(f, _)| front[f] != 0).any(|(f, tri)| {
                        let (n, d) = mesh.plane(f);
                        let p = tri.map(|i| projected.at(i));
                        if p.iter().any(|q| q[2] <= 0.0) || p.iter().map(|q| q[2]).fold(f64::INFINITY, f64::min) >= limit {
                            return false;
                        }
                        let side = |a: [f64; 3], b: [f64; 3]| (b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0]);
                        let (s0, s1, s2) = (side(p[0], p[1]), side(p[1], p[2]), side(p[2], p[0]));
                        if !((s0 > 0.0 && s1 > 0.0 && s2 > 0.0) || (s0 < 0.0 && s1 < 0.0 && s2 < 0.0)) {
                            return false;
                        }
                        let nc = m * Vector3::new(n[0], n[1], n[2]);
                        let denominator = nc.x * samples.ray_x[j] + nc.y * samples.ray_y[j] + nc.z;
                        let z_face = (d + nc.dot(t)) / denominator;
                        denominator.abs() > 1e-12 && z_face > 0.0 && z_face < limit
                    })
                })
                .collect();
            let hidden = hidden_samples(&mesh, &front, &projected, &to_camera, &samples);
            assert_eq!(hidden, expected, "pose {i}");
            total_hidden += expected.iter().filter(|&&h| h).count();
        }
        assert!(total_hidden > 1000, "the poses must hide samples ({total_hidden})");
    }

    #[test]
    fn an_edge_reaching_the_camera_plane_is_clipped_without_sampling_it() {
        // One triangle, seen from its front, with a vertex 2e-9 m in front of the camera (the
        // projection's cut-off is 1e-9): it projects ~10^11 px away, and its two long edges
        // have ~10^11 samples, all but a few hundred outside the image. Sampling them one by
        // one would take hours; the test finishing is the check.
        let mesh = ContourMesh::new(vec![[-0.05, -0.05, 0.5], [0.05, -0.05, 0.5], [0.0, 0.5, 2e-9]], vec![[0, 1, 2]], None);
        let camera = Camera { width: 640, height: 480, fx: 500.0, fy: 500.0, cx: 319.5, cy: 239.5, world_camera: Isometry3::identity() };
        let seen_from = |m: &ContourMesh| m.contour_edges(&Point3::origin()).len();
        let mesh = if seen_from(&mesh) == 3 {
            mesh
        } else {
            ContourMesh::new(vec![[-0.05, -0.05, 0.5], [0.0, 0.5, 2e-9], [0.05, -0.05, 0.5]], vec![[0, 1, 2]], None)
        };
        assert_eq!(seen_from(&mesh), 3);
        let c = rasterize(&mesh, &Isometry3::identity(), &camera, 2.0);
        assert!(c.clipped > 10_000_000_000, "clipped {}", c.clipped);
        assert!(c.points.len() > 100 && c.points.len() < 2000, "{} points", c.points.len());
        assert!(c.points.iter().all(|p| (0..640).contains(&p[0]) && (0..480).contains(&p[1])));
    }
}
