//! Turning a parallel-jaw gripper pose into contacts by closing the jaws against the mesh, so
//! that grasp sets given only as poses (GraspNet, Dex-Net, ACRONYM) can be scored.
//!
//! The gripper frame (graspy's convention, as Dex-Net's and GraspNet's): origin midway between
//! the fingertip pads, x the approach direction, y the closing axis, z = x cross y. The jaws
//! start at +/- width/2 along y and move toward each other; each stops at the first surface it
//! meets on the line through the origin along y.

use rayon::prelude::*;

use crate::mesh::query::SurfacePoint;
use crate::mesh::Mesh;

/// A 4x4 rigid transform, row-major: `T_object_gripper` maps gripper coordinates to the object's.
pub type Pose = [[f64; 4]; 4];

/// The two contacts of a parallel jaw at `pose` opened to `width` (m), or None when a jaw meets
/// nothing (or starts inside the object).
pub fn close_parallel_jaw(mesh: &Mesh, pose: &Pose, width: f64) -> Option<[SurfacePoint; 2]> {
    let hits = close_parallel_jaws(mesh, std::slice::from_ref(pose), &[width]);
    hits.into_iter().next().flatten()
}

/// Batch version of [`close_parallel_jaw`]; `widths` has one value or one per pose.
pub fn close_parallel_jaws(mesh: &Mesh, poses: &[Pose], widths: &[f64]) -> Vec<Option<[SurfacePoint; 2]>> {
    let rays: Vec<([f64; 3], [f64; 3])> = poses
        .iter()
        .enumerate()
        .flat_map(|(i, pose)| {
            let w = if widths.len() == 1 { widths[0] } else { widths[i] };
            let centre = [pose[0][3], pose[1][3], pose[2][3]];
            let y = [pose[0][1], pose[1][1], pose[2][1]];
            let jaw = |sign: f64| {
                (
                    [centre[0] + sign * 0.5 * w * y[0], centre[1] + sign * 0.5 * w * y[1], centre[2] + sign * 0.5 * w * y[2]],
                    [-sign * y[0], -sign * y[1], -sign * y[2]],
                )
            };
            [jaw(1.0), jaw(-1.0)]
        })
        .collect();
    let max = widths.iter().copied().fold(0.0, f64::max);
    let hits = mesh.cast_rays(&rays, max);
    hits.par_chunks(2)
        .map(|pair| match (pair[0], pair[1]) {
            (Some(a), Some(b)) => Some([a, b]),
            _ => None,
        })
        .collect()
}
