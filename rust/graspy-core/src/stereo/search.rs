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

use super::camera::{rasterize, rasterize_into, Camera, Contour, ContourMesh};
use super::cns::{cns_bytes, half, CnsBytes};
use super::range::{calibrated_depths, support_plane_depths};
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
    /// The reference camera: the first camera's intrinsics and orientation at the cameras' mean
    /// centre.
    pub fn reference(&self) -> Camera {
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
    /// The response normalised against its contour's chance level ([`normalised`]): what the
    /// search and the verification rank by.
    pub score: f64,
    /// The mean and standard deviation of the chance responses it is normalised against.
    pub chance: (f64, f64),
}

/// Issue 22 item 1: a response as a z-score against chance, `(value - mean) / sqrt(sd^2 +
/// SD_FLOOR^2)` with the mean and sd of `null`, the best responses of random poses of the same
/// projected size in the same images.
///
/// Why: R is a mean of N per-point terms, and the best of many shifted contours of a small N is
/// high by chance (the spread of R over placements falls as 1 / sqrt N), so a small far contour
/// on clutter scored as well as the object (issue 22: 0.44-0.66 against 0.44-0.61, and the
/// command exited 0; notes/stereo-cns.md 6.4 saw the same false alarms from contours mostly
/// outside the image). What a contour of that size scores at random places in these images is
/// its chance level; the z-score puts poses of every depth and size, and images of any clutter
/// and contrast, on one scale. The floor keeps a large contour, whose chance responses hardly
/// vary, from scoring high on a weak match: on issue 22's test set (tests/stereo_testset.py)
/// the true pose outscored every wrong candidate in 19 of 24 scenes with the floor, 18 without
/// it, 15 by the raw response.
pub fn normalised(value: f64, null: &[f64]) -> (f64, (f64, f64)) {
    let n = null.len() as f64;
    if n < 2.0 {
        return (0.0, (0.0, 0.0));
    }
    let mean = null.iter().sum::<f64>() / n;
    let sd = (null.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1.0)).sqrt();
    ((value - mean) / sd.hypot(SD_FLOOR), (mean, sd))
}

/// The floor of the chance spread in [`normalised`].
pub const SD_FLOOR: f64 = 0.02;

/// The grid of random placements [`chance`] tries: columns x rows over the reference image.
const CHANCE_GRID: (usize, usize) = (6, 4);

/// `contour` moved by (dx, dy) px, samples that leave the image counted as clipped.
fn translated(contour: &Contour, dx: i32, dy: i32, width: usize, height: usize) -> Contour {
    let mut out = Contour { clipped: contour.clipped, ..Contour::default() };
    for ((q, x), n) in contour.points.iter().zip(&contour.positions).zip(&contour.normals) {
        let (u, v) = (q[0] + dx, q[1] + dy);
        if u >= 0 && v >= 0 && (u as usize) < width && (v as usize) < height {
            out.points.push([u, v]);
            out.positions.push([x[0] + dx as f32, x[1] + dy as f32]);
            out.normals.push(*n);
        } else {
            out.clipped += 1;
        }
    }
    out
}

/// The chance responses of `pose`'s contour in `scene`: the contour of each camera moved in the
/// image to the cells of a 6 x 4 grid over the reference image (cells within 1.5 image radii of
/// the pose's own place left out), each the best of its 16 x 16 shifts (whole pixels), the
/// stereo mean, as the search takes the best of its shifts: random poses of the same projected
/// size, orientation and clipping in the same images.
pub fn chance(scene: &Scene, mesh: &ContourMesh, pose: &Isometry3<f64>, p: &Params) -> Vec<f64> {
    let r = scene.reference();
    let Some(at) = scene.reference_pixel(mesh, pose) else { return Vec::new() };
    let z = (r.world_camera.inverse() * (pose * mesh.centre)).z.max(1e-6);
    let image_radius = mesh.radius * r.focal() / z;
    let (gx, gy) = CHANCE_GRID;
    let mut offsets = Vec::new();
    for j in 0..gy {
        for i in 0..gx {
            let (u, v) = ((i as f64 + 0.5) / gx as f64 * r.width as f64, (j as f64 + 0.5) / gy as f64 * r.height as f64);
            if (u - at[0]).hypot(v - at[1]) > 1.5 * image_radius {
                offsets.push(((u - at[0]).round() as i32, (v - at[1]).round() as i32));
            }
        }
    }
    let mut totals = vec![vec![0.0; 256]; offsets.len()];
    let mut contour = Contour::default();
    for (camera, cns) in scene.cameras.iter().zip(&scene.cns) {
        rasterize_into(mesh, pose, camera, p.spacing, &mut contour);
        for (total, &(dx, dy)) in totals.iter_mut().zip(&offsets) {
            let moved = translated(&contour, dx, dy, camera.width, camera.height);
            for (t, v) in total.iter_mut().zip(block(&moved, cns, -8, -8, 16, 16, p.clipped_weight, Sampling::Nearest)) {
                *t += v;
            }
        }
    }
    let n = scene.cameras.len() as f64;
    totals.iter().map(|t| t.iter().fold(0.0f64, |m, &v| m.max(v)) / n).collect()
}

/// The re-measured response of `pose` (as `p` samples it) and its [`normalised`] score against
/// its [`chance`] responses.
pub fn score(scene: &Scene, mesh: &ContourMesh, pose: &Isometry3<f64>, p: &Params) -> Hypothesis {
    let response = scene.response(mesh, pose, p);
    let (score, chance) = normalised(response, &chance(scene, mesh, pose, p));
    Hypothesis { pose: *pose, response, score, chance }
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
            for (d, &z) in depths.iter().enumerate() {
                for (o, _) in orientations.iter().enumerate() {
                    jobs.push((bx, by, d, z, o));
                }
            }
        }
    }
    let mut found: Vec<Hypothesis> = jobs
        .par_iter()
        .map(|&(bx, by, _, z, o)| {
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
            Ok(Hypothesis { pose: search.shifted(mesh, &pose, dx, dy), response: best, score: 0.0, chance: (0.0, 0.0) })
        })
        .collect::<crate::Result<_>>()?;
    // Each hypothesis scored against the other blocks and orientations at its depth: random
    // poses of the same projected size in the same images (most blocks do not hold the object).
    for d in 0..depths.len() {
        let null: Vec<f64> = jobs.iter().zip(&found).filter(|(j, _)| j.2 == d).map(|(_, h)| h.response).collect();
        for (j, h) in jobs.iter().zip(found.iter_mut()) {
            if j.2 == d {
                (h.score, h.chance) = normalised(h.response, &null);
            }
        }
    }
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
            turns.chain(deeper).map(|pose| Hypothesis { pose, ..*h }).collect::<Vec<_>>()
        })
        .collect();
    // Screen every start with one refinement round (whole-pixel samples, no occlusion test, as
    // the search: it ranks), then finish only the best `top` with the remaining rounds.
    const SCREEN_ROUNDS: usize = 1;
    let screen = Params { iterations: p.iterations.min(SCREEN_ROUNDS), sampling: Sampling::Nearest, ..*p };
    let screened: Vec<Hypothesis> = starts
        .par_iter()
        .map(|h| {
            let (pose, _) = refine(scene, search_mesh, &h.pose, &screen)?;
            // Ranked by the score on the search's level, as the search ranks.
            Ok(score(search, search_mesh, &pose, &screen))
        })
        .collect::<crate::Result<_>>()?;
    // Issue 22 item 2, verification: the best few distinct hypotheses are finished at full
    // resolution in every camera with the occlusion-aware contour and ranked again by their
    // score there.
    let finish = top.max(VERIFIED);
    let refined: Vec<Hypothesis> = best_distinct(screened, mesh, 0.35, finish)
        .par_iter()
        .map(|h| {
            let (pose, _) = refine_from(scene, mesh, &h.pose, p, screen.iterations)?;
            Ok(score(scene, mesh, &pose, p))
        })
        .collect::<crate::Result<_>>()?;
    // Report distinct detections: refinements that met at one place are one object.
    Ok(best_distinct(refined, mesh, f64::INFINITY, finish))
}

/// Hypotheses finished and ranked again at full resolution (at least; `top` if more).
pub const VERIFIED: usize = 4;

/// Whether poses `a` and `b` of `mesh` look the same in every camera of `scene` (symmetric
/// twins, or one pose found twice): at least `TWIN_SHARE` of each contour's samples lie within
/// 2 px of the other's.
pub fn twins(scene: &Scene, mesh: &ContourMesh, a: &Isometry3<f64>, b: &Isometry3<f64>, p: &Params) -> bool {
    const TWIN_SHARE: f64 = 0.75;
    let covered = |from: &Contour, to: &Contour, w: usize, h: usize| {
        let mut near = vec![false; w * h];
        for q in &to.points {
            for dy in -2i32..=2 {
                for dx in -2i32..=2 {
                    let (u, v) = (q[0] + dx, q[1] + dy);
                    if u >= 0 && v >= 0 && (u as usize) < w && (v as usize) < h {
                        near[v as usize * w + u as usize] = true;
                    }
                }
            }
        }
        let hit = from.points.iter().filter(|q| near[q[1] as usize * w + q[0] as usize]).count();
        hit as f64 >= TWIN_SHARE * from.points.len().max(1) as f64
    };
    scene.cameras.iter().all(|camera| {
        let (ca, cb) = (rasterize(mesh, a, camera, p.spacing), rasterize(mesh, b, camera, p.spacing));
        covered(&ca, &cb, camera.width, camera.height) && covered(&cb, &ca, camera.width, camera.height)
    })
}

/// The score below which a pose is not told from chance: about the best score of clutter over a
/// whole search (measured on empty scenes, docs/stereo.md).
pub const CHANCE_SCORE: f64 = 4.0;

/// Issue 22 item 2's confidence of the best of `found` (best first): 1 - s2 / s1, s1 its score
/// and s2 the best score of a later hypothesis that is not its twin ([`twins`]), at least
/// [`CHANCE_SCORE`]; 0 when s1 is not above it. In [0, 1): near 0 when another pose explains
/// the images as well, near 1 when the best stands out.
pub fn confidence(scene: &Scene, mesh: &ContourMesh, found: &[Hypothesis], p: &Params) -> f64 {
    let Some(best) = found.first() else { return 0.0 };
    let next = found[1..].iter().filter(|h| !twins(scene, mesh, &best.pose, &h.pose, p)).map(|h| h.score).fold(CHANCE_SCORE, f64::max);
    if best.score <= next {
        0.0
    } else {
        1.0 - next / best.score
    }
}

/// The best `limit` hypotheses by score, best first, leaving out any whose centre is within the
/// object's radius of a better one and whose rotation is within `same_angle` (radians) of it.
fn best_distinct(mut hypotheses: Vec<Hypothesis>, mesh: &ContourMesh, same_angle: f64, limit: usize) -> Vec<Hypothesis> {
    hypotheses.sort_by(|a, b| b.score.total_cmp(&a.score));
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
    Search { orientations: &'a [UnitQuaternion<f64>], depth: Depths, top: usize, level: Option<usize> },
}

/// Seed 003's detection of `mesh` in the grey images `greys` (one per camera, row-major, camera
/// size), best first: one refined pose when tracking, the global search's verified detections
/// otherwise; and the best's [`confidence`]. `Err(Cancelled)` after [`crate::cancel::request`].
pub fn detect(
    cameras: &[Camera],
    greys: &[Vec<f32>],
    sigma: f32,
    mesh: &ContourMesh,
    how: &Detection<'_>,
    p: &Params,
) -> crate::Result<(Vec<Hypothesis>, f64)> {
    let scene = Scene::new(cameras, greys, sigma, 0);
    let found = match how {
        Detection::Track(start) => {
            let (pose, _) = refine(&scene, mesh, start, p)?;
            vec![score(&scene, mesh, &pose, p)]
        }
        Detection::Search { orientations, depth, top, level } => {
            let level = level.unwrap_or_else(|| search_level(cameras[0].width));
            // Level 0 searches the full-resolution scene itself rather than a second copy of it.
            let coarse = if level == 0 { None } else { Some(Scene::new(cameras, greys, sigma, level)) };
            let search = coarse.as_ref().unwrap_or(&scene);
            let depth = match depth {
                Depths::Given(near, far) => (*near, *far),
                Depths::Calibrated => {
                    calibrated_depths(&search.cameras, &search.reference(), mesh.radius, search.reference().focal()).unwrap_or((0.25, 1.0))
                }
                Depths::Support { normal, offset } => support_plane_depths(
                    &search.cameras,
                    &search.reference(),
                    &Vector3::from(*normal),
                    *offset,
                    mesh.radius,
                    search.reference().focal(),
                )
                .ok_or_else(|| {
                    crate::Error::InvalidArgument("the support plane is not in view of the first camera within the searched depths".into())
                })?,
            };
            global_search(&scene, search, mesh, orientations, depth, *top, p)?
        }
    };
    let confidence = confidence(&scene, mesh, &found, p);
    Ok((found, confidence))
}

/// The depths a [`Detection::Search`] covers (m along the reference camera's axis).
#[derive(Debug, Clone)]
pub enum Depths {
    Given(f64, f64),
    /// From the calibration and the object's size ([`calibrated_depths`]).
    Calibrated,
    /// An object resting on the plane `normal . x = offset` ([`support_plane_depths`]).
    Support {
        normal: [f64; 3],
        offset: f64,
    },
}
