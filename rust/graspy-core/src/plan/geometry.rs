//! The hand as boxes in the gripper frame (x approach, y closing, z = x cross y; origin at the
//! fingertip pads' centre), and their collisions with the object and the support plane.
//!
//! Fingers are boxes along their closing lines ([`hand_boxes_at`]); the palm is the hand file's
//! `palm.size` box behind the fingers' bases.

use parry3d_f64::math::{Pose as ParryPose, Rotation, Vector};
use parry3d_f64::query::ShapeCastOptions;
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

/// The hand's boxes opened to `opening` with its spreading fingers rolled by `spread` (none
/// moved from its open placement; [`hand_boxes_at`]): a picture's or a simulation's hand.
/// The opening must be a length >= 0 and the spread finite.
pub fn open_hand_boxes(hand: &Hand, opening: f64, spread: f64) -> crate::Result<Vec<HandBox>> {
    if !(opening.is_finite() && opening >= 0.0 && spread.is_finite()) {
        return Err(crate::Error::InvalidArgument(format!(
            "the opening must be a length >= 0 and the spread finite, got {opening} and {spread}"
        )));
    }
    let placements = finger_placements(hand, opening, spread);
    Ok(hand_boxes_at(hand, &placements, &vec![0.0; placements.len()]))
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
    let index = mesh.index()?;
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
    let hit = index.cast_cuboid(&box_pose, velocity, &cuboid, options)?;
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

/// An oriented box in the object frame: centre, unit axes (columns of its rotation) and half
/// extents along them.
#[derive(Debug, Clone, Copy)]
pub struct Obb {
    pub center: [f64; 3],
    pub axes: [[f64; 3]; 3],
    pub half: [f64; 3],
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

impl Obb {
    /// A hand box at `pose`.
    pub fn of(pose: &Pose, b: &HandBox) -> Obb {
        let rotate = |v: [f64; 3]| -> [f64; 3] { [0, 1, 2].map(|i| pose[i][0] * v[0] + pose[i][1] * v[1] + pose[i][2] * v[2]) };
        let c = b.center;
        let center = [0, 1, 2].map(|i| pose[i][0] * c[0] + pose[i][1] * c[1] + pose[i][2] * c[2] + pose[i][3]);
        let axes = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]].map(|e| rotate(roll_about_x(e, b.roll)));
        Obb { center, axes, half: b.half_extents }
    }

    /// The volume this box sweeps moving `distance` along its own axis `k` (`sign` +1 or -1):
    /// a longer box.
    pub fn swept(&self, k: usize, sign: f64, distance: f64) -> Obb {
        let mut o = *self;
        o.half[k] += 0.5 * distance;
        for i in 0..3 {
            o.center[i] += sign * 0.5 * distance * self.axes[k][i];
        }
        o
    }

    /// This box grown (or shrunk, for a negative `by`) by `by` on every side.
    pub fn grown(&self, by: f64) -> Obb {
        let mut o = *self;
        o.half = o.half.map(|h| (h + by).max(0.0));
        o
    }

    fn local(&self, p: [f64; 3]) -> [f64; 3] {
        let d = sub(p, self.center);
        [dot(d, self.axes[0]), dot(d, self.axes[1]), dot(d, self.axes[2])]
    }

    /// Whether this box may overlap the axis-aligned box [lo, hi]: the separating-axis test on
    /// both boxes' face normals (conservative: the nine edge-cross axes are left out, which
    /// only lets a few more BVH nodes through).
    fn may_overlap_aabb(&self, lo: [f64; 3], hi: [f64; 3]) -> bool {
        let centre = [0, 1, 2].map(|i| 0.5 * (lo[i] + hi[i]));
        let half = [0, 1, 2].map(|i| 0.5 * (hi[i] - lo[i]));
        let t = sub(centre, self.center);
        for i in 0..3 {
            let r = self.half[0] * self.axes[0][i].abs() + self.half[1] * self.axes[1][i].abs() + self.half[2] * self.axes[2][i].abs();
            if t[i].abs() > r + half[i] {
                return false;
            }
        }
        for k in 0..3 {
            let a = self.axes[k];
            let r = half[0] * a[0].abs() + half[1] * a[1].abs() + half[2] * a[2].abs();
            if dot(t, a).abs() > r + self.half[k] {
                return false;
            }
        }
        true
    }
}

/// Whether a triangle (in a box's local frame) overlaps the box [-h, h]: the 13 separating axes
/// of Akenine-Möller's test (box faces, triangle normal, edge crosses).
fn triangle_overlaps_box(v: [[f64; 3]; 3], h: [f64; 3]) -> bool {
    for i in 0..3 {
        let (lo, hi) = (v[0][i].min(v[1][i]).min(v[2][i]), v[0][i].max(v[1][i]).max(v[2][i]));
        if lo > h[i] || hi < -h[i] {
            return false;
        }
    }
    let n = cross(sub(v[1], v[0]), sub(v[2], v[0]));
    if dot(n, v[0]).abs() > h[0] * n[0].abs() + h[1] * n[1].abs() + h[2] * n[2].abs() {
        return false;
    }
    for e in [sub(v[1], v[0]), sub(v[2], v[1]), sub(v[0], v[2])] {
        for k in 0..3 {
            let mut unit = [0.0; 3];
            unit[k] = 1.0;
            let axis = cross(unit, e);
            let p = [dot(v[0], axis), dot(v[1], axis), dot(v[2], axis)];
            let r = h[0] * axis[0].abs() + h[1] * axis[1].abs() + h[2] * axis[2].abs();
            if p[0].min(p[1]).min(p[2]) > r || p[0].max(p[1]).max(p[2]) < -r {
                return false;
            }
        }
    }
    true
}

/// Whether the oriented box overlaps the object's surface (touching counts). parry's BVH is
/// culled with the oriented box itself: its own queries cull with the box's axis-aligned
/// bounds, which for an oblique box reaching across the object take in most of a fine mesh.
pub fn obb_hits_mesh(mesh: &Mesh, o: &Obb) -> bool {
    let Some(index) = mesh.index() else {
        return false;
    };
    index
        .leaves(&|node| o.may_overlap_aabb(node.mins().to_array(), node.maxs().to_array()))
        .any(|(_, t)| triangle_overlaps_box([o.local(t.a.to_array()), o.local(t.b.to_array()), o.local(t.c.to_array())], o.half))
}

/// Clips a convex polygon (box-local) to the half-space `sign * p[k] <= limit`.
fn clip(polygon: &[[f64; 3]], k: usize, sign: f64, limit: f64, out: &mut Vec<[f64; 3]>) {
    out.clear();
    for i in 0..polygon.len() {
        let (a, b) = (polygon[i], polygon[(i + 1) % polygon.len()]);
        let (da, db) = (sign * a[k] - limit, sign * b[k] - limit);
        if da <= 0.0 {
            out.push(a);
        }
        if (da < 0.0 && db > 0.0) || (da > 0.0 && db < 0.0) {
            let t = da / (da - db);
            out.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2])]);
        }
    }
}

/// Where the box first touches the object moving along its own axis `k` (`sign` +1 or -1)
/// within `max_distance`, exactly: each triangle under the box's cross-section is clipped to it
/// and its nearest point along the motion is the triangle's time of impact (0 when the box
/// already overlaps it). The contact normal is the triangle's where the box's edge meets the
/// triangle, and the box face's (the motion) where a triangle's vertex meets the box's face.
pub fn sweep_obb(mesh: &Mesh, o: &Obb, k: usize, sign: f64, max_distance: f64) -> Option<BoxHit> {
    let index = mesh.index()?;
    let best = std::cell::Cell::new(max_distance);
    let mut found: Option<BoxHit> = None;
    let (i1, i2) = ((k + 1) % 3, (k + 2) % 3);
    let (mut a, mut b) = (Vec::with_capacity(9), Vec::with_capacity(9));
    let motion = o.axes[k].map(|x| sign * x);
    for (leaf, t) in index.leaves(&|node| o.swept(k, sign, best.get()).may_overlap_aabb(node.mins().to_array(), node.maxs().to_array())) {
        let corners = [o.local(t.a.to_array()), o.local(t.b.to_array()), o.local(t.c.to_array())];
        // Most leaves the BVH lets through miss the box's cross-section or cannot beat the best
        // hit so far; the clipped polygon lies in the triangle, so its corners' bounds decide
        // that without clipping (the same hits as clipping every leaf).
        let range = |i: usize, s: f64| {
            let v = corners.map(|c| s * c[i]);
            (v[0].min(v[1]).min(v[2]), v[0].max(v[1]).max(v[2]))
        };
        let ((lo1, hi1), (lo2, hi2), (near, far)) = (range(i1, 1.0), range(i2, 1.0), range(k, sign));
        if lo1 > o.half[i1] || hi1 < -o.half[i1] || lo2 > o.half[i2] || hi2 < -o.half[i2] || far < -o.half[k] {
            continue;
        }
        let least = (near.max(-o.half[k]) - o.half[k]).max(0.0);
        if least > best.get() || (found.is_some() && least >= best.get()) {
            continue;
        }
        a.clear();
        a.extend(corners);
        clip(&a, i1, 1.0, o.half[i1], &mut b);
        clip(&b, i1, -1.0, o.half[i1], &mut a);
        clip(&a, i2, 1.0, o.half[i2], &mut b);
        clip(&b, i2, -1.0, o.half[i2], &mut a);
        // Behind the box's trailing face is never reached.
        clip(&a, k, -sign, o.half[k], &mut b);
        let Some(nearest) = b.iter().copied().min_by(|p, q| (sign * p[k]).total_cmp(&(sign * q[k]))) else {
            continue;
        };
        let distance = (sign * nearest[k] - o.half[k]).max(0.0);
        if distance < best.get() || (found.is_none() && distance <= best.get()) {
            best.set(distance);
            let point = [0, 1, 2].map(|i| o.center[i] + nearest[0] * o.axes[0][i] + nearest[1] * o.axes[1][i] + nearest[2] * o.axes[2][i]);
            let vertex = corners.iter().any(|c| c == &nearest);
            let face = mesh.inward_normal(leaf);
            let parallel = dot(face, motion).abs() > 1.0 - 1e-12;
            let inward_normal = if vertex && !parallel { motion } else { face };
            found = Some(BoxHit { distance, point, inward_normal, triangle: leaf });
        }
    }
    found
}

/// Whether a hand box at `pose` overlaps the object's surface.
pub fn box_hits_mesh(mesh: &Mesh, pose: &Pose, b: &HandBox) -> bool {
    let Some(index) = mesh.index() else {
        return false;
    };
    let cuboid = Cuboid::new(Vector::from_array(b.half_extents));
    index.intersects_cuboid(&parry_pose(pose, b.center, b.roll), &cuboid)
}

/// How far a hand box at `pose` dips below the support plane {x : x . n = offset}, m (0 if not).
pub fn box_depth_below(pose: &Pose, b: &HandBox, normal: [f64; 3], offset: f64) -> f64 {
    box_corners(pose, b).iter().map(|c| offset - (c[0] * normal[0] + c[1] * normal[1] + c[2] * normal[2])).fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn open_boxes_are_the_fingers_then_the_palm_and_bad_openings_are_refused() {
        let hand = Hand::preset("panda").unwrap();
        let boxes = open_hand_boxes(&hand, 0.05, 0.0).unwrap();
        let fingers = crate::quality::closing::fingers(hand.kind, 0.05, hand.inter_finger_distance).len();
        assert_eq!(boxes.len(), fingers + usize::from(hand.palm.is_some()));
        assert!(open_hand_boxes(&hand, -0.01, 0.0).is_err());
        assert!(open_hand_boxes(&hand, 0.05, f64::NAN).is_err());
    }
}
