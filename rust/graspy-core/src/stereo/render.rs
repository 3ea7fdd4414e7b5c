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
    /// Seeds the textures (the same in every camera).
    texture_seed: u64,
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
        Background { origin, normal, u, v, shapes, gradient, texture_seed: seed.wrapping_mul(0x2545_F491_4F6C_DD1D) }
    }

    /// The grey level seen along `dir` from `world_origin`, with `style`'s texture and gain.
    fn grey_styled(&self, world_origin: &Point3<f64>, dir: &Vector3<f64>, style: &Style) -> f64 {
        if style.background_texture <= 0.0 && style.gain == 1.0 {
            return self.grey(world_origin, dir);
        }
        let denom = dir.dot(&self.normal);
        let g = self.grey(world_origin, dir);
        if denom.abs() < 1e-12 || style.background_texture <= 0.0 {
            return (g * style.gain).clamp(0.0, 255.0);
        }
        let t = (self.origin - world_origin).dot(&self.normal) / denom;
        let p = world_origin + dir * t - self.origin;
        let cell = style.background_cell.max(1e-6);
        let n = value_noise([p.dot(&self.u) / cell, p.dot(&self.v) / cell, 0.5], self.texture_seed);
        ((g + style.background_texture * (2.0 * n - 1.0)) * style.gain).clamp(0.0, 255.0)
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

/// How a scene is lit, textured and degraded ([`render_styled`]); [`Style::default`] is the
/// notes' design (section 6.1), which [`render`] draws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Style {
    /// The direction the light travels, in the camera frame.
    pub light: [f64; 3],
    /// Ambient share of the Lambert shade (the notes: 0.35).
    pub ambient: f64,
    /// A factor on every grey level of the object and the clutter objects (light strength).
    pub gain: f64,
    /// Amplitude of a value-noise texture on the objects, as a fraction of the albedo (0: none).
    pub object_texture: f64,
    /// The texture's cell size on the objects, m.
    pub texture_cell: f64,
    /// Amplitude of a value-noise texture on the background plane, grey levels (0: none), with
    /// cells of `background_cell` m.
    pub background_texture: f64,
    pub background_cell: f64,
    /// Gaussian blur sigma, px (None: the notes' [1 2 1]/4 in both directions).
    pub blur: Option<f64>,
    /// Gaussian noise sigma, grey levels.
    pub noise: f64,
}

impl Default for Style {
    fn default() -> Style {
        Style {
            light: [0.3, -0.8, -0.5],
            ambient: 0.35,
            gain: 1.0,
            object_texture: 0.0,
            texture_cell: 0.02,
            background_texture: 0.0,
            background_cell: 0.02,
            blur: None,
            noise: 3.0,
        }
    }
}

/// One solid drawn into a scene: its mesh, pose (object to world) and a factor on its albedo.
#[derive(Clone, Copy)]
pub struct Solid<'a> {
    pub mesh: &'a ContourMesh,
    pub pose: &'a Isometry3<f64>,
    pub albedo: f64,
}

/// Smooth value noise in [0, 1] at `p` (in cells): trilinear between hashed lattice values.
fn value_noise(p: [f64; 3], seed: u64) -> f64 {
    let hash = |i: i64, j: i64, k: i64| {
        let mut h = seed ^ (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (j as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F);
        h ^= (k as u64).wrapping_mul(0x1656_67B1_9E37_79F9);
        h ^= h >> 33;
        h = h.wrapping_mul(0xFF51_AFD7_ED55_8CCD);
        h ^= h >> 33;
        (h >> 11) as f64 / (1u64 << 53) as f64
    };
    let f = p.map(f64::floor);
    let t = [p[0] - f[0], p[1] - f[1], p[2] - f[2]].map(|t| t * t * (3.0 - 2.0 * t));
    let (i, j, k) = (f[0] as i64, f[1] as i64, f[2] as i64);
    let mut v = 0.0;
    for (di, wi) in [(0, 1.0 - t[0]), (1, t[0])] {
        for (dj, wj) in [(0, 1.0 - t[1]), (1, t[1])] {
            for (dk, wk) in [(0, 1.0 - t[2]), (1, t[2])] {
                v += wi * wj * wk * hash(i + di, j + dj, k + dk);
            }
        }
    }
    v
}

/// One camera's 8-bit image of `mesh` at `world_object` (None: the background alone).
pub fn render(camera: &Camera, mesh: Option<(&ContourMesh, &Isometry3<f64>)>, background: &Background, noise: f64, seed: u64) -> Vec<u8> {
    let solids: Vec<Solid<'_>> = mesh.map(|(mesh, pose)| Solid { mesh, pose, albedo: 1.0 }).into_iter().collect();
    render_styled(camera, &solids, background, &Style { noise, ..Style::default() }, seed)
}

/// One camera's 8-bit image of `solids` (depth-buffered, so that nearer solids hide farther
/// ones: clutter objects and occluders) over `background`, lit, textured, blurred and noised as
/// `style` says; textures are seeded with `seed`'s high bits so that both cameras see the same.
pub fn render_styled(camera: &Camera, solids: &[Solid<'_>], background: &Background, style: &Style, seed: u64) -> Vec<u8> {
    const SS: usize = 2;
    let (w, h) = (camera.width, camera.height);
    let (sw, sh) = (w * SS, h * SS);
    // Depth buffer and shade of the objects, per subsample.
    let mut depth = vec![f64::INFINITY; sw * sh];
    let mut shade = vec![0.0f64; sw * sh];
    let texture_seed = background.texture_seed;
    for (index, solid) in solids.iter().enumerate() {
        let (m, pose) = (solid.mesh, solid.pose);
        let camera_object = camera.world_camera.inverse() * pose;
        let pts: Vec<Point3<f64>> = m.vertices.iter().map(|v| camera_object * v).collect();
        let light = camera_object.inverse_transform_vector(&Vector3::from(style.light).normalize());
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
            let lambert = style.ambient + (1.0 - style.ambient) * (-n.dot(&light)).abs();
            let value = albedo * lambert.min(1.0) * solid.albedo * style.gain;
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
                        shade[k] = if style.object_texture > 0.0 {
                            // The surface point in object coordinates (perspective-correct).
                            let q = (va.coords * (w0 / a.z) + vb.coords * (w1 / b.z) + vc.coords * (w2 / c.z)) * z;
                            let cell = style.texture_cell.max(1e-6);
                            let noise = value_noise([q.x / cell, q.y / cell, q.z / cell], texture_seed ^ (index as u64 + 1));
                            value * (1.0 + style.object_texture * (2.0 * noise - 1.0))
                        } else {
                            value
                        };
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
                        background.grey_styled(&origin, &dir, style)
                    };
                }
            }
            *out = sum / (SS * SS) as f64;
        }
    });
    let at = |img: &Vec<f64>, u: isize, v: isize| img[(v.clamp(0, h as isize - 1) as usize) * w + u.clamp(0, w as isize - 1) as usize];
    let blurred = match style.blur {
        // [1 2 1]/4 blur in both directions (edges clamped).
        None => {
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
            blurred
        }
        Some(sigma) => {
            // Separable Gaussian, 3 sigma either side (edges clamped).
            let r = (3.0 * sigma.max(0.0)).ceil() as isize;
            let kernel: Vec<f64> = (-r..=r).map(|d| (-(d * d) as f64 / (2.0 * sigma * sigma).max(1e-12)).exp()).collect();
            let total: f64 = kernel.iter().sum();
            let kernel: Vec<f64> = kernel.iter().map(|k| k / total).collect();
            let mut rows = vec![0.0; w * h];
            for v in 0..h as isize {
                for u in 0..w as isize {
                    rows[v as usize * w + u as usize] = (-r..=r).zip(&kernel).map(|(d, k)| k * at(&image, u + d, v)).sum();
                }
            }
            let mut out = vec![0.0; w * h];
            for v in 0..h as isize {
                for u in 0..w as isize {
                    out[v as usize * w + u as usize] = (-r..=r).zip(&kernel).map(|(d, k)| k * at(&rows, u, v + d)).sum();
                }
            }
            out
        }
    };
    let noise = style.noise;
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

/// [`render_scene`] with `solids` (the object first, then clutter objects and occluders) and a
/// [`Style`]: the variations of issue 22's test set.
pub fn render_scene_styled(
    cameras: &[Camera],
    solids: &[Solid<'_>],
    clutter: (usize, usize, usize),
    distance: f64,
    style: &Style,
    seed: u64,
) -> Vec<Vec<u8>> {
    let background = Background::new(&cameras[0], distance, clutter, seed);
    cameras.iter().enumerate().map(|(k, c)| render_styled(c, solids, &background, style, seed.wrapping_add(k as u64 + 1))).collect()
}
