//! Synthetic stereo pairs for tests and demos (notes/stereo-cns.md section 6.1): the mesh,
//! Lambert-shaded with ambient 0.35 (albedo 235 on faces turned up, 150 turned down, 200 on the
//! sides), over a cluttered plane 1.2 m in front of the reference camera (an illumination
//! gradient with random rectangles, lines and discs of grey 20..235, the same plane seen by both
//! cameras), 2 x 2 supersampled, blurred by [1 2 1]/4 (sigma about 0.7 px), with Gaussian noise
//! and rounded to 8 bits. Seeded.

use nalgebra::{Isometry3, Point3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, Normal};
use rand_pcg::Pcg64;
use rayon::prelude::*;

use super::camera::{Camera, ContourMesh};

/// Clutter shapes in plane coordinates (m).
#[derive(Debug, Clone)]
enum Shape {
    Rect { c: [f64; 2], h: [f64; 2], angle: f64, grey: f64 },
    Line { a: [f64; 2], b: [f64; 2], width: f64, grey: f64 },
    Disc { c: [f64; 2], r: f64, grey: f64 },
}

/// The background: a plane at `distance` along the reference camera's axis with clutter.
#[derive(Debug, Clone)]
pub struct Background {
    origin: Point3<f64>,
    normal: Vector3<f64>,
    u: Vector3<f64>,
    v: Vector3<f64>,
    shapes: Vec<Shape>,
    gradient: [f64; 3],
}

impl Background {
    /// `clutter` = (rectangles, lines, discs); the notes' moderate clutter is (8, 4, 3).
    pub fn new(reference: &Camera, distance: f64, clutter: (usize, usize, usize), seed: u64) -> Background {
        let mut rng = Pcg64::seed_from_u64(seed);
        let rot = reference.world_camera.rotation;
        let (u, v, normal) = (rot * Vector3::x(), rot * Vector3::y(), rot * Vector3::z());
        let origin = reference.world_camera * Point3::new(0.0, 0.0, distance);
        // The plane's visible half-extents at that distance.
        let hx = distance * reference.width as f64 / (2.0 * reference.fx) * 1.3;
        let hy = distance * reference.height as f64 / (2.0 * reference.fy) * 1.3;
        let mut shapes = Vec::new();
        let point = |rng: &mut Pcg64| [rng.random_range(-hx..hx), rng.random_range(-hy..hy)];
        for _ in 0..clutter.0 {
            let c = point(&mut rng);
            shapes.push(Shape::Rect {
                c,
                h: [rng.random_range(0.02..0.12) * distance, rng.random_range(0.02..0.12) * distance],
                angle: rng.random_range(0.0..std::f64::consts::PI),
                grey: rng.random_range(20.0..235.0),
            });
        }
        for _ in 0..clutter.1 {
            let (a, b) = (point(&mut rng), point(&mut rng));
            shapes.push(Shape::Line { a, b, width: rng.random_range(0.003..0.012) * distance, grey: rng.random_range(20.0..235.0) });
        }
        for _ in 0..clutter.2 {
            let c = point(&mut rng);
            shapes.push(Shape::Disc { c, r: rng.random_range(0.02..0.08) * distance, grey: rng.random_range(20.0..235.0) });
        }
        let gradient = [rng.random_range(90.0..150.0), rng.random_range(-60.0..60.0) / hx, rng.random_range(-60.0..60.0) / hy];
        Background { origin, normal, u, v, shapes, gradient }
    }

    fn grey(&self, world_origin: &Point3<f64>, dir: &Vector3<f64>) -> f64 {
        let denom = dir.dot(&self.normal);
        if denom.abs() < 1e-12 {
            return self.gradient[0];
        }
        let t = (self.origin - world_origin).dot(&self.normal) / denom;
        let p = world_origin + dir * t - self.origin;
        let (a, b) = (p.dot(&self.u), p.dot(&self.v));
        let mut g = self.gradient[0] + self.gradient[1] * a + self.gradient[2] * b;
        for s in &self.shapes {
            match *s {
                Shape::Rect { c, h, angle, grey } => {
                    let (sn, cs) = angle.sin_cos();
                    let (x, y) = (a - c[0], b - c[1]);
                    if (cs * x + sn * y).abs() <= h[0] && (-sn * x + cs * y).abs() <= h[1] {
                        g = grey;
                    }
                }
                Shape::Line { a: p0, b: p1, width, grey } => {
                    let d = [p1[0] - p0[0], p1[1] - p0[1]];
                    let l2 = d[0] * d[0] + d[1] * d[1];
                    let t = if l2 > 0.0 { (((a - p0[0]) * d[0] + (b - p0[1]) * d[1]) / l2).clamp(0.0, 1.0) } else { 0.0 };
                    let (qx, qy) = (p0[0] + t * d[0] - a, p0[1] + t * d[1] - b);
                    if qx.hypot(qy) <= 0.5 * width {
                        g = grey;
                    }
                }
                Shape::Disc { c, r, grey } => {
                    if (a - c[0]).hypot(b - c[1]) <= r {
                        g = grey;
                    }
                }
            }
        }
        g.clamp(0.0, 255.0)
    }
}

/// One camera's 8-bit image of `mesh` at `world_object` (None: the background alone).
pub fn render(camera: &Camera, mesh: Option<(&ContourMesh, &Isometry3<f64>)>, background: &Background, noise: f64, seed: u64) -> Vec<u8> {
    const SS: usize = 2;
    let (w, h) = (camera.width, camera.height);
    let (sw, sh) = (w * SS, h * SS);
    // Depth buffer and shade of the object, per subsample.
    let mut depth = vec![f64::INFINITY; sw * sh];
    let mut shade = vec![0.0f64; sw * sh];
    if let Some((m, pose)) = mesh {
        let camera_object = camera.world_camera.inverse() * pose;
        let pts: Vec<Point3<f64>> = m.vertices.iter().map(|v| camera_object * v).collect();
        // Light from above-front in the camera frame.
        let light = camera_object.inverse_transform_vector(&Vector3::new(0.3, -0.8, -0.5).normalize());
        let up_object = pose.inverse_transform_vector(&Vector3::z());
        for t in &m.triangles {
            let (a, b, c) = (pts[t[0] as usize], pts[t[1] as usize], pts[t[2] as usize]);
            if a.z <= 1e-6 || b.z <= 1e-6 || c.z <= 1e-6 {
                continue;
            }
            let proj = |p: &Point3<f64>| {
                [(camera.fx * p.x / p.z + camera.cx + 0.5) * SS as f64 - 0.5, (camera.fy * p.y / p.z + camera.cy + 0.5) * SS as f64 - 0.5]
            };
            let (pa, pb, pc) = (proj(&a), proj(&b), proj(&c));
            let area = (pb[0] - pa[0]) * (pc[1] - pa[1]) - (pb[1] - pa[1]) * (pc[0] - pa[0]);
            if area.abs() < 1e-12 {
                continue;
            }
            let (va, vb, vc) = (m.vertices[t[0] as usize], m.vertices[t[1] as usize], m.vertices[t[2] as usize]);
            let n = (vb - va).cross(&(vc - va)).normalize();
            let up = n.dot(&up_object);
            let albedo = if up > 0.7 {
                235.0
            } else if up < -0.7 {
                150.0
            } else {
                200.0
            };
            let lambert = 0.35 + 0.65 * (-n.dot(&light)).abs();
            let value = albedo * lambert.min(1.0);
            let x0 = pa[0].min(pb[0]).min(pc[0]).floor().max(0.0) as usize;
            let x1 = (pa[0].max(pb[0]).max(pc[0]).ceil() as usize).min(sw.saturating_sub(1));
            let y0 = pa[1].min(pb[1]).min(pc[1]).floor().max(0.0) as usize;
            let y1 = (pa[1].max(pb[1]).max(pc[1]).ceil() as usize).min(sh.saturating_sub(1));
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let (px, py) = (x as f64, y as f64);
                    let w0 = ((pb[0] - px) * (pc[1] - py) - (pb[1] - py) * (pc[0] - px)) / area;
                    let w1 = ((pc[0] - px) * (pa[1] - py) - (pc[1] - py) * (pa[0] - px)) / area;
                    let w2 = 1.0 - w0 - w1;
                    if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                        continue;
                    }
                    let z = 1.0 / (w0 / a.z + w1 / b.z + w2 / c.z);
                    let k = y * sw + x;
                    if z < depth[k] {
                        depth[k] = z;
                        shade[k] = value;
                    }
                }
            }
        }
    }
    let origin = camera.world_camera * Point3::origin();
    let mut image = vec![0.0f64; w * h];
    image.par_chunks_mut(w).enumerate().for_each(|(v, row)| {
        for (u, out) in row.iter_mut().enumerate() {
            let mut sum = 0.0;
            for sy in 0..SS {
                for sx in 0..SS {
                    let k = (v * SS + sy) * sw + u * SS + sx;
                    sum += if depth[k].is_finite() {
                        shade[k]
                    } else {
                        let (fu, fv) = (u as f64 + (sx as f64 + 0.5) / SS as f64 - 0.5, v as f64 + (sy as f64 + 0.5) / SS as f64 - 0.5);
                        let dir = camera.world_camera.rotation * camera.ray(fu, fv);
                        background.grey(&origin, &dir)
                    };
                }
            }
            *out = sum / (SS * SS) as f64;
        }
    });
    // [1 2 1]/4 blur in both directions (edges clamped).
    let at = |img: &Vec<f64>, u: isize, v: isize| img[(v.clamp(0, h as isize - 1) as usize) * w + u.clamp(0, w as isize - 1) as usize];
    let mut blurred = vec![0.0; w * h];
    for v in 0..h as isize {
        for u in 0..w as isize {
            let mut s = 0.0;
            for (dv, wv) in [(-1, 1.0), (0, 2.0), (1, 1.0)] {
                for (du, wu) in [(-1, 1.0), (0, 2.0), (1, 1.0)] {
                    s += wv * wu * at(&image, u + du, v + dv);
                }
            }
            blurred[v as usize * w + u as usize] = s / 16.0;
        }
    }
    let mut rng = Pcg64::seed_from_u64(seed ^ 0x5EED);
    let normal = Normal::new(0.0, noise.max(0.0)).expect("finite noise");
    blurred.iter().map(|&g| (g + if noise > 0.0 { normal.sample(&mut rng) } else { 0.0 }).round().clamp(0.0, 255.0) as u8).collect()
}

/// A synthetic stereo scene, one image per camera: `mesh` at its pose (None: the background
/// alone) over the [`Background`] of `clutter` at `distance` m in front of the first camera
/// (seeded `seed`), with Gaussian `noise` seeded `seed + k + 1` in camera k, so that the
/// cameras' noise differs while the clutter they see is one plane.
pub fn render_scene(
    cameras: &[Camera],
    mesh: Option<(&ContourMesh, &Isometry3<f64>)>,
    clutter: (usize, usize, usize),
    distance: f64,
    noise: f64,
    seed: u64,
) -> Vec<Vec<u8>> {
    let background = Background::new(&cameras[0], distance, clutter, seed);
    cameras.iter().enumerate().map(|(k, c)| render(c, mesh, &background, noise, seed.wrapping_add(k as u64 + 1))).collect()
}
