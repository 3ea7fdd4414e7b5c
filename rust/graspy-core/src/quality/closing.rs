//! Turning a gripper pose into contacts by closing the fingers against the mesh, so that grasp
//! sets given only as poses (GraspNet, Dex-Net, ACRONYM) can be scored, and so that a grasp can
//! be re-executed on a perturbed object (robustness).
//!
//! The gripper frame (graspy's convention, as Dex-Net's and GraspNet's): origin midway between
//! the fingertips, x the approach direction, y the closing axis, z = x cross y. Each finger is a
//! ray in that frame: it starts at its open position and moves along its closing direction until
//! it meets the surface.

use rayon::prelude::*;

use crate::hand::HandKind;
use crate::mesh::query::SurfacePoint;
use crate::mesh::Mesh;

/// A 4x4 rigid transform, row-major: `T_object_gripper` maps gripper coordinates to the object's.
pub type Pose = [[f64; 4]; 4];

/// A finger: open position and unit closing direction, in the gripper frame.
pub type Finger = ([f64; 3], [f64; 3]);

/// The fingers of a hand opened to `width`: a parallel jaw's two jaws at y = +/- width/2; a
/// three-finger hand's thumb at y = -width/2 against two fingers at y = +width/2,
/// z = +/- inter_finger_distance/2 (seed 000 Fig. 6.19; a tripod is closed the same way).
pub fn fingers(kind: HandKind, width: f64, inter_finger_distance: f64) -> Vec<Finger> {
    let h = 0.5 * width;
    match kind {
        HandKind::ParallelJaw => vec![([0.0, h, 0.0], [0.0, -1.0, 0.0]), ([0.0, -h, 0.0], [0.0, 1.0, 0.0])],
        HandKind::ThreeFinger | HandKind::Tripod => {
            let s = 0.5 * inter_finger_distance;
            vec![([0.0, -h, 0.0], [0.0, 1.0, 0.0]), ([0.0, h, s], [0.0, -1.0, 0.0]), ([0.0, h, -s], [0.0, -1.0, 0.0])]
        }
    }
}

fn apply(pose: &Pose, p: [f64; 3], w: f64) -> [f64; 3] {
    let mut out = [0.0; 3];
    for (i, o) in out.iter_mut().enumerate() {
        *o = pose[i][0] * p[0] + pose[i][1] * p[1] + pose[i][2] * p[2] + w * pose[i][3];
    }
    out
}

/// The contacts of each pose's fingers (same finger set for every pose, rays at most `reach`
/// long), or None for a pose where some finger meets nothing (or starts inside the object).
pub fn close_fingers(mesh: &Mesh, poses: &[Pose], fingers: &[Finger], reach: f64) -> Vec<Option<Vec<SurfacePoint>>> {
    let rays: Vec<([f64; 3], [f64; 3])> =
        poses.iter().flat_map(|pose| fingers.iter().map(move |(o, d)| (apply(pose, *o, 1.0), apply(pose, *d, 0.0)))).collect();
    let hits = mesh.cast_rays(&rays, reach);
    hits.par_chunks(fingers.len().max(1)).map(|chunk| chunk.iter().copied().collect::<Option<Vec<_>>>()).collect()
}
