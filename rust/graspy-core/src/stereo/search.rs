//! Seed 003 section 4.1's pose search (notes/stereo-cns.md section 4): a global search over the
//! image in 64 x 48 blocks along each block-centre ray in depth steps of about 6 px of image
//! radius, over a list of orientations; and the local refinement, round-robin over the viewing
//! translation and the rotations, from 3 x 16 x 16 block responses with a least-squares quadric
//! subpixel maximum. A 2-D shift moves the object by the rotation about the reference camera's
//! centre that carries the ray of its reference pixel to the shifted pixel's.
//!
//! The reference camera is the first camera's intrinsics and orientation placed at the mean of
//! the cameras' centres (notes section 3.4: exact for one camera, a good approximation for a
//! parallel stereo pair far from the object).

use nalgebra::{Isometry3, Point3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3};
use rayon::prelude::*;

use super::camera::{rasterize_into, Camera, Contour, ContourMesh};
use super::cns::{cns_bytes, half, CnsBytes};
use super::response::{block, quadric_maximum, Sampling};

/// The images a search runs on: the cameras and their cns images.
pub struct Scene {
    pub cameras: Vec<Camera>,
    pub cns: Vec<CnsBytes>,
}

/// The pyramid level the global search runs on by default: images are halved while wider than
/// 480 px, so that the search sees about seed 003's 320 x 240 (NAO) images, where its block
/// size, depth step and orientation list were chosen; a 640 x 480 pair is searched at 320 x 240
/// and refined at full resolution. (graspy's choice: the seed searches the images it has.)
pub fn search_level(width: usize) -> usize {
    let mut level = 0;
    while width >> level > 480 {
        level += 1;
    }
    level
}

/// `camera` with its images halved `level` times (pixel centres stay at integer coordinates:
/// pixel u of the half image is centred on 2u + 0.5 of the full one).
pub fn scaled_camera(camera: &Camera, level: usize) -> Camera {
    let mut c = camera.clone();
    for _ in 0..level {
        c = Camera {
            width: c.width / 2,
            height: c.height / 2,
            fx: c.fx / 2.0,
            fy: c.fy / 2.0,
            cx: (c.cx - 0.5) / 2.0,
            cy: (c.cy - 0.5) / 2.0,
            ..c
        };
    }
    c
}

impl Scene {
    /// The scene of grey images (one per camera, row-major, camera size) at pyramid `level`.
    pub fn new(cameras: &[Camera], greys: &[Vec<f32>], sigma: f32, level: usize) -> Scene {
        let (cameras, cns) = cameras
            .iter()
            .zip(greys)
            .map(|(camera, grey)| {
                let (mut g, mut w, mut h) = (std::borrow::Cow::Borrowed(grey.as_slice()), camera.width, camera.height);
                for _ in 0..level {
                    let (next, nw, nh) = half(&g, w, h);
                    (g, w, h) = (std::borrow::Cow::Owned(next), nw, nh);
                }
                let c = scaled_camera(camera, level);
                debug_assert_eq!((c.width, c.height), (w, h));
                (c, cns_bytes(&g, w, h, sigma))
            })
            .unzip();
        Scene { cameras, cns }
    }
}

/// Which rotations refinement skips.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Symmetry {
    None,
    /// Rotationally symmetric about the object's z axis (a mug body, a bottle).
    AboutZ,
    /// A sphere: no rotation matters.
    Full,
}

#[derive(Debug, Clone, Copy)]
pub struct Params {
    /// Contour sampling along the image contour, px.
    pub spacing: f64,
    pub clipped_weight: f64,
    pub global_step: f64,
    pub refine_step: f64,
    pub iterations: usize,
    pub symmetry: Symmetry,
    /// How the refinement and single responses sample the contour (the global search always
    /// uses whole pixels).
    pub sampling: Sampling,
}

impl Default for Params {
    fn default() -> Params {
        Params {
            spacing: 2.0,
            clipped_weight: super::response::CLIPPED_WEIGHT,
            global_step: 6.0,
            refine_step: 3.0,
            iterations: 5,
            symmetry: Symmetry::None,
            sampling: Sampling::Bilinear,
        }
    }
}

impl Scene {
    fn reference(&self) -> Camera {
        let first = &self.cameras[0];
        let n = self.cameras.len() as f64;
        let centre = self.cameras.iter().fold(Vector3::zeros(), |s, c| s + c.world_camera.translation.vector) / n;
        Camera { world_camera: Isometry3::from_parts(Translation3::from(centre), first.world_camera.rotation), ..first.clone() }
    }

    /// The stereo response block: the mean over cameras of each camera's block.
    #[allow(clippy::too_many_arguments)] // the block's origin and size, as `response::block` takes them
    pub fn block(&self, mesh: &ContourMesh, pose: &Isometry3<f64>, x0: i64, y0: i64, bw: usize, bh: usize, p: &Params) -> Vec<f64> {
        self.block_sampled(mesh, pose, x0, y0, bw, bh, p, p.sampling)
    }

    /// [`Scene::block`] with the contour sampled as `sampling` says.
    #[allow(clippy::too_many_arguments)]
    pub fn block_sampled(
        &self,
        mesh: &ContourMesh,
        pose: &Isometry3<f64>,
        x0: i64,
        y0: i64,
        bw: usize,
        bh: usize,
        p: &Params,
        sampling: Sampling,
    ) -> Vec<f64> {
        let mut total = vec![0.0; bw * bh];
        let mut contour = Contour::default();
        for (camera, cns) in self.cameras.iter().zip(&self.cns) {
            rasterize_into(mesh, pose, camera, p.spacing, &mut contour);
            for (t, r) in total.iter_mut().zip(block(&contour, cns, x0, y0, bw, bh, p.clipped_weight, sampling)) {
                *t += r;
            }
        }
        let n = self.cameras.len() as f64;
        total.iter_mut().for_each(|t| *t /= n);
        total
    }

    /// The stereo response of one pose.
    pub fn response(&self, mesh: &ContourMesh, pose: &Isometry3<f64>, p: &Params) -> f64 {
        self.block(mesh, pose, 0, 0, 1, 1, p)[0]
    }

    /// The object's centre projected in the reference camera.
    fn reference_pixel(&self, mesh: &ContourMesh, pose: &Isometry3<f64>) -> Option<[f64; 2]> {
        let r = self.reference();
        r.project_camera(&(r.world_camera.inverse() * pose * mesh.centre))
    }

    /// The pose moved so that its reference pixel shifts by (dx, dy): a rotation about the
    /// reference camera's centre.
    pub fn shifted(&self, mesh: &ContourMesh, pose: &Isometry3<f64>, dx: f64, dy: f64) -> Isometry3<f64> {
        let r = self.reference();
        let Some(px) = self.reference_pixel(mesh, pose) else { return *pose };
        let from = r.ray(px[0], px[1]);
        let to = r.ray(px[0] + dx, px[1] + dy);
        let Some(rot_cam) = Rotation3::rotation_between(&from, &to) else { return *pose };
        let rot_world = r.world_camera.rotation * UnitQuaternion::from_rotation_matrix(&rot_cam) * r.world_camera.rotation.inverse();
        let c = r.world_camera.translation.vector;
        Isometry3::from_parts(Translation3::from(c), rot_world)
            * Isometry3::from_parts(Translation3::from(-c), UnitQuaternion::identity())
            * pose
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Dof {
    Viewing,
    Rot(usize),
}

/// `pose` moved t steps along a degree of freedom whose unit step moves the contour by
/// `step` px.
fn increment(scene: &Scene, mesh: &ContourMesh, pose: &Isometry3<f64>, dof: Dof, t: f64, step: f64) -> Isometry3<f64> {
    let r = scene.reference();
    let centre_world = pose * mesh.centre;
    let to_object = centre_world.coords - r.world_camera.translation.vector;
    let z = to_object.norm().max(1e-6);
    let image_radius = (mesh.radius * r.focal() / z).max(1e-6);
    match dof {
        Dof::Viewing => {
            // The image radius changes by `step` px: the distance by the fraction step / radius.
            let fraction = step / image_radius;
            Isometry3::from_parts(Translation3::from(to_object * (t * fraction)), UnitQuaternion::identity()) * pose
        }
        Dof::Rot(axis) => turned(mesh, pose, axis, t * step / image_radius),
    }
}

/// `pose` turned by `angle` about the object's `axis` (0, 1, 2: x, y, z) through its centre.
fn turned(mesh: &ContourMesh, pose: &Isometry3<f64>, axis: usize, angle: f64) -> Isometry3<f64> {
    let mut a = Vector3::zeros();
    a[axis] = 1.0;
    // In object coordinates: right-multiplied.
    let about =
        Isometry3::from_parts(Translation3::from(mesh.centre.coords), UnitQuaternion::from_axis_angle(&Unit::new_normalize(a), angle))
            * Isometry3::from_parts(Translation3::from(-mesh.centre.coords), UnitQuaternion::identity());
    pose * about
}

/// The round-robin order: the rotations before the viewing translation. Started with a turn
/// error, a viewing step first moves the object in depth to make up for the turn and settles in
/// a wrong optimum (notes 6.3's box trials; here 17 of 20 box and 16 of 20 cup refinements
/// from 5 degrees ended within 5 mm and 5 degrees with the viewing step first, 19 and 18 with
/// it last).
fn dofs(symmetry: Symmetry) -> Vec<Dof> {
    match symmetry {
        Symmetry::Full => vec![Dof::Viewing],
        Symmetry::AboutZ => vec![Dof::Rot(0), Dof::Rot(1), Dof::Viewing],
        Symmetry::None => vec![Dof::Rot(2), Dof::Rot(0), Dof::Rot(1), Dof::Viewing],
    }
}

/// Local refinement from `pose`; returns the refined pose and its re-measured response, or
/// `Err(Cancelled)` after [`crate::cancel::request`] (checked every step).
pub fn refine(scene: &Scene, mesh: &ContourMesh, pose: &Isometry3<f64>, p: &Params) -> crate::Result<(Isometry3<f64>, f64)> {
    refine_from(scene, mesh, pose, p, 0)
}

/// [`refine`]'s rounds `first..p.iterations` (the steps of a later round are smaller).
fn refine_from(scene: &Scene, mesh: &ContourMesh, pose: &Isometry3<f64>, p: &Params, first: usize) -> crate::Result<(Isometry3<f64>, f64)> {
    let mut pose = *pose;
    for iteration in first..p.iterations {
        // graspy halves the step every iteration (3, 1.5, 0.75, ... px by default): with a fixed
        // 3 px a viewing step moves the object by about 4 cm at half a metre, far wider than the
        // response's peak in depth (1 px of disparity is about 1.5 cm), so the quadric could not
        // place the depth.
        let step = p.refine_step / (1u32 << iteration.min(16)) as f64;
        for dof in dofs(p.symmetry) {
            crate::cancel::check()?;
            let blocks: Vec<Vec<f64>> = (-1..=1)
                .into_par_iter()
                .map(|l| scene.block(mesh, &increment(scene, mesh, &pose, dof, l as f64, step), -8, -8, 16, 16, p))
                .collect();
            let (mut best, mut at) = (f64::NEG_INFINITY, (1usize, 8usize, 8usize));
            for (l, b) in blocks.iter().enumerate() {
                for dy in 0..16 {
                    for dx in 0..16 {
                        if b[dy * 16 + dx] > best {
                            best = b[dy * 16 + dx];
                            at = (l, dy, dx);
                        }
                    }
                }
            }
            let (l, dy, dx) = at;
            let discrete = scene.shifted(mesh, &increment(scene, mesh, &pose, dof, l as f64 - 1.0, step), dx as f64 - 8.0, dy as f64 - 8.0);
            let (mut fx, mut fy, mut fl) = (dx as f64 - 8.0, dy as f64 - 8.0, l as f64 - 1.0);
            if l == 1 && (1..15).contains(&dx) && (1..15).contains(&dy) {
                let mut values = [0.0; 27];
                let mut k = 0;
                for x in -1i64..=1 {
                    for y in -1i64..=1 {
                        for ll in -1i64..=1 {
                            values[k] = blocks[(1 + ll) as usize][((dy as i64 + y) * 16 + dx as i64 + x) as usize];
                            k += 1;
                        }
                    }
                }
                if let Some((u, _)) = quadric_maximum(&values) {
                    fx += u[0];
                    fy += u[1];
                    fl += u[2];
                }
            }
            let moved = increment(scene, mesh, &pose, dof, fl, step);
            let subpixel = scene.shifted(mesh, &moved, fx, fy);
            // The quadric's maximum is an interpolation: keep it only if the re-measured response
            // is no worse than the discrete maximum's, so that no step loses response.
            pose = if scene.response(mesh, &subpixel, p) >= best { subpixel } else { discrete };
        }
    }
    let response = scene.response(mesh, &pose, p);
    Ok((pose, response))
}

/// One hypothesis of the global search.
#[derive(Debug, Clone)]
pub struct Hypothesis {
    pub pose: Isometry3<f64>,
    pub response: f64,
}

/// The global search on `search` (usually a coarser pyramid level of `scene`, see
/// [`search_level`]): for every 64 x 48 block of the reference image, every depth from
/// `depth.0` to `depth.1` (m along the optical axis, in steps that change the object's image
/// radius by `global_step` px) and every orientation (object-to-world rotations), the best of
/// the 64 x 48 shifts; the best `top` hypotheses (at least the object's radius apart) are
/// refined on `scene`. `Err(Cancelled)` after [`crate::cancel::request`] (checked per
/// block job and per refinement step).
pub fn global_search(
    scene: &Scene,
    search: &Scene,
    mesh: &ContourMesh,
    orientations: &[UnitQuaternion<f64>],
    depth: (f64, f64),
    top: usize,
    p: &Params,
) -> crate::Result<Vec<Hypothesis>> {
    let r = search.reference();
    let f = r.focal();
    let mut depths = Vec::new();
    let mut z = depth.0.max(1e-3);
    while z <= depth.1 {
        depths.push(z);
        z *= 1.0 + p.global_step * z / (mesh.radius.max(1e-6) * f);
    }
    let (bw, bh) = (64usize, 48usize);
    // The search scores whole-pixel contours without the occlusion test (it costs more than
    // the rest of a rasterisation); the finishing refinement and every reported response
    // apply it.
    let mut unoccluded = mesh.clone();
    unoccluded.hide_occluded = false;
    let search_mesh = &unoccluded;
    let mut jobs = Vec::new();
    for by in (0..r.height).step_by(bh) {
        for bx in (0..r.width).step_by(bw) {
            for &z in &depths {
                for (o, _) in orientations.iter().enumerate() {
                    jobs.push((bx, by, z, o));
                }
            }
        }
    }
    let found: Vec<Hypothesis> = jobs
        .par_iter()
        .map(|&(bx, by, z, o)| {
            crate::cancel::check()?;
            let (u, v) = ((bx + bw / 2) as f64, (by + bh / 2) as f64);
            let ray = r.ray(u, v);
            let centre_cam = Point3::from(ray * (z / ray.z));
            let centre_world = r.world_camera * centre_cam;
            let rotation = orientations[o];
            // Place the mesh's centre on the ray.
            let t = centre_world.coords - rotation * mesh.centre.coords;
            let pose = Isometry3::from_parts(Translation3::from(t), rotation);
            // The search tries whole pixels only; the refinement interpolates.
            let b = search.block_sampled(search_mesh, &pose, -32, -24, bw, bh, p, Sampling::Nearest);
            let (k, best) = b.iter().enumerate().fold((0, f64::NEG_INFINITY), |acc, (k, &v)| if v > acc.1 { (k, v) } else { acc });
            let (dx, dy) = ((k % bw) as f64 - 32.0, (k / bw) as f64 - 24.0);
            Ok(Hypothesis { pose: search.shifted(mesh, &pose, dx, dy), response: best })
        })
        .collect::<crate::Result<_>>()?;
    // Refine the best per neighbourhood and orientation: differently turned hypotheses at one
    // place are all refined, because the search's orientation grid is coarser than the
    // refinement's reach and the right turn is often not the best scored one (20 degrees apart
    // counts as different).
    let starts = best_distinct(found, mesh, 0.35, top.max(1) * 3);
    // Each start also half a depth step nearer and farther and, unless the object is
    // symmetric about z, turned SCREEN_TURN either way about its z axis: the grid of depths
    // (6 px of radius, about 7 cm at half a metre) and of yaws (30 degrees by default) is coarser
    // than the refinement's reach (notes 6.3: about 1-2 cm and 10 degrees).
    const SCREEN_TURN: f64 = 8.0 * std::f64::consts::PI / 180.0;
    let ratio = scene.reference().focal() / search.reference().focal();
    let mut turns = vec![0.0];
    if p.symmetry == Symmetry::None {
        turns.extend([-SCREEN_TURN, SCREEN_TURN]);
    }
    let starts: Vec<Hypothesis> = starts
        .iter()
        .flat_map(|h| {
            let turns = turns.iter().map(|&a| turned(mesh, &h.pose, 2, a));
            let deeper = [-0.5, 0.5].map(|t| increment(scene, mesh, &h.pose, Dof::Viewing, t, p.global_step * ratio));
            turns.chain(deeper).map(|pose| Hypothesis { pose, response: h.response }).collect::<Vec<_>>()
        })
        .collect();
    // Screen every start with one refinement round (whole-pixel samples, no occlusion test, as
    // the search: it ranks), then finish only the best `top` with the remaining rounds.
    const SCREEN_ROUNDS: usize = 1;
    let screen = Params { iterations: p.iterations.min(SCREEN_ROUNDS), sampling: Sampling::Nearest, ..*p };
    let screened: Vec<Hypothesis> = starts
        .par_iter()
        .map(|h| {
            let (pose, response) = refine(scene, search_mesh, &h.pose, &screen)?;
            Ok(Hypothesis { pose, response })
        })
        .collect::<crate::Result<_>>()?;
    let refined: Vec<Hypothesis> = best_distinct(screened, mesh, 0.35, top.max(1))
        .par_iter()
        .map(|h| {
            let (pose, response) = refine_from(scene, mesh, &h.pose, p, screen.iterations)?;
            Ok(Hypothesis { pose, response })
        })
        .collect::<crate::Result<_>>()?;
    // Report distinct detections: refinements that met at one place are one object.
    Ok(best_distinct(refined, mesh, f64::INFINITY, top.max(1)))
}

/// The best `limit` hypotheses, best first, leaving out any whose centre is within the
/// object's radius of a better one and whose rotation is within `same_angle` (radians) of it.
fn best_distinct(mut hypotheses: Vec<Hypothesis>, mesh: &ContourMesh, same_angle: f64, limit: usize) -> Vec<Hypothesis> {
    hypotheses.sort_by(|a, b| b.response.total_cmp(&a.response));
    let mut kept: Vec<Hypothesis> = Vec::new();
    for h in hypotheses {
        let c = h.pose * mesh.centre;
        if kept.iter().all(|k| (k.pose * mesh.centre - c).norm() > mesh.radius || k.pose.rotation.angle_to(&h.pose.rotation) > same_angle) {
            kept.push(h);
        }
        if kept.len() >= limit {
            break;
        }
    }
    kept
}

/// Where [`detect`] looks for the object.
#[derive(Debug, Clone)]
pub enum Detection<'a> {
    /// Refinement from a known pose only: tracking, seed 003's use from one frame to the next.
    Track(Isometry3<f64>),
    /// The [`global_search`] over `orientations` and `depth`, run on pyramid `level` (None:
    /// [`search_level`] of the first camera's width) and refined at full resolution; the best
    /// `top` distinct detections.
    Search { orientations: &'a [UnitQuaternion<f64>], depth: (f64, f64), top: usize, level: Option<usize> },
}

/// Seed 003's detection of `mesh` in the grey images `greys` (one per camera, row-major, camera
/// size), best first: one refined pose when tracking, the global search's detections otherwise;
/// `Err(Cancelled)` after [`crate::cancel::request`].
pub fn detect(
    cameras: &[Camera],
    greys: &[Vec<f32>],
    sigma: f32,
    mesh: &ContourMesh,
    how: &Detection<'_>,
    p: &Params,
) -> crate::Result<Vec<Hypothesis>> {
    let scene = Scene::new(cameras, greys, sigma, 0);
    match how {
        Detection::Track(start) => {
            let (pose, response) = refine(&scene, mesh, start, p)?;
            Ok(vec![Hypothesis { pose, response }])
        }
        Detection::Search { orientations, depth, top, level } => {
            let level = level.unwrap_or_else(|| search_level(cameras[0].width));
            // Level 0 searches the full-resolution scene itself rather than a second copy of it.
            let coarse = if level == 0 { None } else { Some(Scene::new(cameras, greys, sigma, level)) };
            global_search(&scene, coarse.as_ref().unwrap_or(&scene), mesh, orientations, *depth, *top, p)
        }
    }
}
