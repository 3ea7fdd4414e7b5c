//! Timings of the detector's steps, measured here rather than across the Python boundary so
//! that a bench (benches/bench_stereo.py) sees the steps' own cost.

use nalgebra::Isometry3;

use super::camera::{rasterize, rasterize_into, Camera, ContourMesh};
use super::cns::cns_bytes;
use super::response::{block, Sampling};

/// The best of a number of runs of each step, seconds, and the sizes of the contours timed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepTimes {
    /// The cns image of the first image.
    pub cns: f64,
    /// Rasterising the mesh's contour in the first camera (with the occlusion test, into a
    /// reused contour as the search does).
    pub rasterize: f64,
    /// One 16 x 16 block of responses in the first camera, whole-pixel samples.
    pub block: f64,
    /// Points and clipped points of that contour.
    pub points: usize,
    pub clipped: usize,
    /// Rasterising without the occlusion test (seed 003's contour), and its points.
    pub rasterize_unoccluded: f64,
    pub unoccluded_points: usize,
}

/// Times each step `repeats` times (at least once) and keeps the fastest, for `mesh` at `pose`
/// in the first of `cameras` over the first of `greys` (row-major, camera size).
pub fn profile(
    cameras: &[Camera],
    greys: &[Vec<f32>],
    sigma: f32,
    mesh: &ContourMesh,
    pose: &Isometry3<f64>,
    spacing: f64,
    repeats: usize,
) -> StepTimes {
    let best = |f: &mut dyn FnMut()| {
        let mut b = f64::INFINITY;
        for _ in 0..repeats.max(1) {
            let t = std::time::Instant::now();
            f();
            b = b.min(t.elapsed().as_secs_f64());
        }
        b
    };
    let (camera, grey) = (&cameras[0], &greys[0]);
    let (w, h) = (camera.width, camera.height);
    let mut cns = cns_bytes(grey, w, h, sigma);
    let t_cns = best(&mut || cns = cns_bytes(grey, w, h, sigma));
    let mut contour = rasterize(mesh, pose, camera, spacing);
    let t_raster = best(&mut || rasterize_into(mesh, pose, camera, spacing, &mut contour));
    // Summed and black-boxed so that the block is not optimised away.
    let mut sink = 0.0;
    let t_block = best(&mut || sink += block(&contour, &cns, -8, -8, 16, 16, 1.0, Sampling::Nearest)[0]);
    std::hint::black_box(sink);
    let mut unoccluded = mesh.clone();
    unoccluded.hide_occluded = false;
    let mut seed_contour = rasterize(&unoccluded, pose, camera, spacing);
    let t_seed = best(&mut || rasterize_into(&unoccluded, pose, camera, spacing, &mut seed_contour));
    StepTimes {
        cns: t_cns,
        rasterize: t_raster,
        block: t_block,
        points: contour.points.len(),
        clipped: contour.clipped,
        rasterize_unoccluded: t_seed,
        unoccluded_points: seed_contour.points.len(),
    }
}
