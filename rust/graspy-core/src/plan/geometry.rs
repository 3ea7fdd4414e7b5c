//! The hand as boxes in the gripper frame (x approach, y closing, z = x cross y; origin at the
//! fingertip pads' centre), and their collisions with the object and the support plane.
//!
//! Fingers are boxes along their closing lines ([`hand_boxes_at`]); the palm is the hand file's
//! `palm.size` box behind the fingers' bases.

use parry3d_f64::math::{Pose as ParryPose, Rotation, Vector};
use parry3d_f64::query::{cast_shapes, intersection_test, ShapeCastOptions};
use parry3d_f64::shape::Cuboid;

use crate::hand::Hand;
use crate::mesh::Mesh;
use crate::quality::closing::Pose;

/// An oriented box in the gripper frame: its centre, half extents along its own axes, and its
/// roll about the gripper's x axis (a spread finger's tilt).
#[derive(Debug, Clone, Copy)]
pub struct HandBox {
    pub center: [f64; 3],
    pub half_extents: [f64; 3],
    pub roll: f64,
}

/// `v` rotated by `roll` about the gripper's x axis.
pub fn roll_about_x(v: [f64; 3], roll: f64) -> [f64; 3] {
    let (s, c) = roll.sin_cos();
    [v[0], c * v[1] - s * v[2], s * v[1] + c * v[2]]
}

/// One finger of a hand opened to some width: where it starts, the direction it closes in
/// (both in the gripper frame) and its roll about the approach axis.
#[derive(Debug, Clone, Copy)]
pub struct FingerPlacement {
    pub origin: [f64; 3],
    pub direction: [f64; 3],
    pub roll: f64,
}

/// The hand's fingers opened to `width`, in the order of [`crate::quality::closing::fingers`].
///
/// `spread` is seed 000 eq. (6.11)'s finger opening angle theta for a tripod: the two fingers
/// opposing the thumb turn about the approach axis through the pose's origin, by +theta/2 and
/// -theta/2, so their contacts spread around the object (seed 000 Fig. 6.16); the thumb stays.
/// graspy's reading of "the finger opening angle theta (see Fig. 5.11)": the angle between the
/// two fingers' closing directions.
pub fn finger_placements(hand: &Hand, width: f64, spread: f64) -> Vec<FingerPlacement> {
    crate::quality::closing::fingers(hand.kind, width, hand.inter_finger_distance)
        .into_iter()
        .map(|(origin, direction)| {
            let roll = if origin[2] > 0.0 {
                0.5 * spread
            } else if origin[2] < 0.0 {
                -0.5 * spread
            } else {
                0.0
            };
            FingerPlacement { origin: roll_about_x(origin, roll), direction: roll_about_x(direction, roll), roll }
        })
        .collect()
}

/// The hand's boxes with finger k moved `travel[k]` along its closing direction from its open
/// placement, then the palm.
///
/// Each finger is a box finger_length long along x, finger_thickness along y and finger_width
/// along z, its inner (contact-side) face through the finger's line, its pad centred on that
/// line and reaching finger_width / 2 past the origin in +x.
pub fn hand_boxes_at(hand: &Hand, placements: &[FingerPlacement], travel: &[f64]) -> Vec<HandBox> {
    let (l, t, w) = (hand.finger_length, hand.finger_thickness, hand.finger_width);
    let mut boxes: Vec<HandBox> = placements
        .iter()
        .zip(travel)
        .map(|(f, &moved)| {
            // In the finger's own (unrolled) frame the box lies behind its line on the side
            // away from the closing direction.
            let local_direction = roll_about_x(f.direction, -f.roll);
            let local_origin = roll_about_x(f.origin, -f.roll);
            let face = local_origin[1] + local_direction[1] * moved;
            let centre = [-0.5 * l + 0.5 * w, face - local_direction[1].signum() * 0.5 * t, local_origin[2]];
            HandBox { center: roll_about_x(centre, f.roll), half_extents: [0.5 * l, 0.5 * t, 0.5 * w], roll: f.roll }
        })
        .collect();
    if let Some(palm) = &hand.palm {
        let back = -l + 0.5 * w;
        boxes.push(HandBox {
            center: [back - 0.5 * palm.size[0], 0.0, 0.0],
            half_extents: [0.5 * palm.size[0], 0.5 * palm.size[1], 0.5 * palm.size[2]],
            roll: 0.0,
        });
    }
    boxes
}

/// The rotation part of a pose as a parry rotation.
fn parry_pose(pose: &Pose, local_center: [f64; 3], roll: f64) -> ParryPose {
    let m = parry3d_f64::math::Matrix::from_cols_array(&[
        pose[0][0], pose[1][0], pose[2][0], pose[0][1], pose[1][1], pose[2][1], pose[0][2], pose[1][2], pose[2][2],
    ]);
    let rotation = (Rotation::from_mat3(&m) * Rotation::from_rotation_x(roll)).normalize();
    let c = local_center;
    let world = Vector::new(
        pose[0][0] * c[0] + pose[0][1] * c[1] + pose[0][2] * c[2] + pose[0][3],
        pose[1][0] * c[0] + pose[1][1] * c[1] + pose[1][2] * c[2] + pose[1][3],
        pose[2][0] * c[0] + pose[2][1] * c[1] + pose[2][2] * c[2] + pose[2][3],
    );
    ParryPose::from_parts(world, rotation)
}

/// Corners of a hand box in the object frame.
pub fn box_corners(pose: &Pose, b: &HandBox) -> [[f64; 3]; 8] {
    let mut out = [[0.0; 3]; 8];
    for (k, corner) in out.iter_mut().enumerate() {
        let offset = roll_about_x(
            [
                if k & 1 == 1 { b.half_extents[0] } else { -b.half_extents[0] },
                if k & 2 == 2 { b.half_extents[1] } else { -b.half_extents[1] },
                if k & 4 == 4 { b.half_extents[2] } else { -b.half_extents[2] },
            ],
            b.roll,
        );
        let local = [b.center[0] + offset[0], b.center[1] + offset[1], b.center[2] + offset[2]];
        for i in 0..3 {
            corner[i] = pose[i][0] * local[0] + pose[i][1] * local[1] + pose[i][2] * local[2] + pose[i][3];
        }
    }
    out
}

/// Where a hand box at `pose`, moving along `direction` (a unit vector in the gripper frame),
/// first touches the object within `max_distance`: the distance travelled (0 when it already
/// overlaps the surface), the touching point on the object and its triangle.
pub fn sweep_box(mesh: &Mesh, pose: &Pose, b: &HandBox, direction: [f64; 3], max_distance: f64) -> Option<BoxHit> {
    let trimesh = mesh.trimesh()?;
    let cuboid = Cuboid::new(Vector::from_array(b.half_extents));
    let box_pose = parry_pose(pose, b.center, b.roll);
    let d = direction;
    let velocity = Vector::new(
        pose[0][0] * d[0] + pose[0][1] * d[1] + pose[0][2] * d[2],
        pose[1][0] * d[0] + pose[1][1] * d[1] + pose[1][2] * d[2],
        pose[2][0] * d[0] + pose[2][1] * d[1] + pose[2][2] * d[2],
    );
    // The mesh is the first shape, so the hit's witness1 and subshape1 are the object's point
    // (in the object frame, the mesh being at the identity) and triangle.
    let options = ShapeCastOptions { max_time_of_impact: max_distance, ..ShapeCastOptions::default() };
    let hit = cast_shapes(&ParryPose::identity(), Vector::ZERO, trimesh, &box_pose, velocity, &cuboid, options).ok()??;
    let n = hit.normal1;
    Some(BoxHit {
        distance: hit.time_of_impact,
        point: hit.witness1.to_array(),
        inward_normal: [-n.x, -n.y, -n.z],
        triangle: hit.subshape1,
    })
}

/// A swept hand box's first touch of the object.
#[derive(Debug, Clone, Copy)]
pub struct BoxHit {
    pub distance: f64,
    pub point: [f64; 3],
    /// The contact normal into the object: the common normal of the touching features (the
    /// pad's normal where the pad meets an edge or a vertex).
    pub inward_normal: [f64; 3],
    pub triangle: u32,
}

/// Whether a hand box at `pose` overlaps the object's surface.
pub fn box_hits_mesh(mesh: &Mesh, pose: &Pose, b: &HandBox) -> bool {
    let Some(trimesh) = mesh.trimesh() else {
        return false;
    };
    let cuboid = Cuboid::new(Vector::from_array(b.half_extents));
    let box_pose = parry_pose(pose, b.center, b.roll);
    match intersection_test(&box_pose, &cuboid, &ParryPose::identity(), trimesh) {
        Ok(hit) => hit.intersecting,
        Err(_) => false,
    }
}

/// How far a hand box at `pose` dips below the support plane {x : x . n = offset}, m (0 if not).
pub fn box_depth_below(pose: &Pose, b: &HandBox, normal: [f64; 3], offset: f64) -> f64 {
    box_corners(pose, b)
        .iter()
        .map(|c| offset - (c[0] * normal[0] + c[1] * normal[1] + c[2] * normal[2]))
        .fold(0.0, f64::max)
}
