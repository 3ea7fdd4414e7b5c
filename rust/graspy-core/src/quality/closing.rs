//! How a hand at a pose closes on a mesh: the one closing model that `plan`, `score` (grasps
//! given as poses), the robustness perturbations, the robust quality and every importer use, so
//! that they all put the fingers in the same place.
//!
//! The gripper frame (graspy's convention, as Dex-Net's and GraspNet's): origin midway between
//! the fingertip pads' centres, x the approach direction, y the closing axis, z = x cross y. Each
//! finger is a box ([`crate::plan::geometry::hand_boxes_at`]) whose inner face is its pad: the
//! face is `finger_length` long along x, from the tip at x = finger_width / 2 back to the finger's
//! base, and `finger_width` wide along z. The pad's centre is the point of the inner face at
//! x = 0, z = 0 (the pose's origin, projected onto the face).
//!
//! Closing a finger (the model plan has always used for its candidates):
//! 1. its box is swept along its closing direction from the open placement, at most `opening`
//!    far, until it first touches the surface ([`crate::plan::geometry::sweep_obb`], exact);
//! 2. a grid of points on the inner face at the stop ([`PAD_ROWS`] x [`PAD_COLUMNS`] per
//!    pad, cells of `finger_width / PAD_COLUMNS`) looks ahead along the closing direction: the
//!    cells whose surface lies within the pad's give ([`PAD_GIVE`] x `finger_width`) form the
//!    contact patch, as a soft pad pressed on the surface would;
//! 3. the contact is the patch's centroid projected onto the surface (the resultant of a uniform
//!    pressure over the patch), with the surface's normal there; a patch too thin for the grid (a
//!    sharp ridge between the cells) takes the sweep's touching point and normal. A parallel
//!    jaw's two pads squeeze the object between them only where both press: when their patches
//!    overlap (cells facing each other that both meet the surface), each contact is the centroid
//!    of its patch's overlapping cells. A thin wall pinched by patches that reach it over
//!    different extents (a cup's rim: the outer pad meets the wall lower down than the inner)
//!    is then held along the closing axis, as its pressure is, and not along a slanted line
//!    between the two patches' centroids. When the patches do not overlap at all (a wedge-shaped
//!    rim whose faces each meet one pad at a different height), the two offset pressures turn
//!    the object until it lies flush: the contacts are where the closing axis midway between the
//!    patches meets the surface ([`SETTLE_REACH`]);
//! 4. the contact is an **edge contact** when the finger touches with the tip or a side edge of
//!    its box rather than with its face: its patch lies wholly in the grid's tip row or in one
//!    side's column (a flat pad spanning a concave wall touches with both sides and is not one);
//!    without a patch, when the first touch lies on the face's boundary (within a twentieth of
//!    the finger's width) and the surface there turns away from the pad by more than
//!    [`EDGE_ANGLE_DEG`]. An edge contact is a line or a point: it resists no torsion (see
//!    [`finger_contact_torsion`]).

use rayon::prelude::*;

use crate::hand::{Hand, HandKind};
use crate::mesh::Mesh;
use crate::plan::geometry::{self, FingerPlacement, HandBox, Obb};
use crate::quality::contact::{dot3, V3};

/// A 4x4 rigid transform, row-major: `T_object_gripper` maps gripper coordinates to the object's.
pub type Pose = [[f64; 4]; 4];

/// A finger: open position and unit closing direction, in the gripper frame.
pub type Finger = ([f64; 3], [f64; 3]);

/// How far a soft pad is taken to give where it presses on the surface, as a fraction of the
/// finger's width (2 mm for a 2 cm pad: the patch on a 4 cm cylinder is then about 2.5 cm
/// across, and a flat face under the pad is in contact over the whole overlap).
pub const PAD_GIVE: f64 = 0.1;

/// Grid cells across a pad (along the finger's width, the gripper's z).
pub const PAD_COLUMNS: usize = 4;

/// Grid rows per pad length along the approach: the face of a finger `finger_length` long has
/// `round(finger_length / cell)` rows, with `cell = finger_width / PAD_COLUMNS`.
pub const PAD_ROWS: usize = PAD_COLUMNS;

/// A touch on the face's boundary is an edge contact when the surface's normal there is more
/// than this far from the pad's (graspy's choice: a facet of a 64-gon cylinder turns 5.6
/// degrees; 15 degrees is well clear of tessellation and of a pad's own compliance).
pub const EDGE_ANGLE_DEG: f64 = 15.0;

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

/// Where one closed finger touches the object.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FingerContact {
    /// The contact, object frame, m.
    pub point: V3,
    /// Inward unit normal of the surface there.
    pub inward_normal: V3,
    /// The triangle the contact lies on.
    pub triangle: u32,
    /// How far the finger moved from its open placement to the touch, m.
    pub travel: f64,
    /// The contact on the finger's inner face relative to the pad's centre, m: `[along the
    /// approach (+ towards the tip, whose edge is at +finger_width / 2), across the finger]`.
    pub pad_position: [f64; 2],
    /// Area of the inner face within the pad's give of the surface, m^2 (0 for a touch
    /// narrower than the grid).
    pub patch_area: f64,
    /// The finger touches with the tip or a side edge of its box, not with its face.
    pub on_edge: bool,
}

impl FingerContact {
    /// The contact's distance from its pad's centre as a fraction of half the pad's width,
    /// the larger of the two directions (1 on the pad's square boundary, the tip's edge
    /// included; more than 1 deeper along the finger).
    pub fn pad_offset(&self, finger_width: f64) -> f64 {
        let half = 0.5 * finger_width;
        self.pad_position[0].abs().max(self.pad_position[1].abs()) / half
    }
}

/// Why a hand at a pose does not close on the object.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CloseFailure {
    /// A finger meets nothing within the opening.
    Missed,
}

/// A grasp to close: the pose, how wide the hand is open when it arrives there, and a
/// tripod's finger spread (seed 000 eq. 6.11; 0 for parallel fingers).
#[derive(Debug, Clone, Copy)]
pub struct GraspPose {
    pub pose: Pose,
    pub opening: f64,
    pub spread: f64,
    /// The fingers do not close: the hand comes down along the approach until its pads touch
    /// and presses (seed 004's gamma, a non-prehensile push; [`press_finger`]).
    pub press: bool,
}

fn apply(pose: &Pose, p: V3, w: f64) -> V3 {
    let mut out = [0.0; 3];
    for (i, o) in out.iter_mut().enumerate() {
        *o = pose[i][0] * p[0] + pose[i][1] * p[1] + pose[i][2] * p[2] + w * pose[i][3];
    }
    out
}

/// The hand's finger placements and open boxes for a grasp (fingers first, then the palm).
pub fn open_hand(hand: &Hand, grasp: &GraspPose) -> (Vec<FingerPlacement>, Vec<HandBox>) {
    let placements = geometry::finger_placements(hand, grasp.opening, grasp.spread);
    let boxes = geometry::hand_boxes_at(hand, &placements, &vec![0.0; placements.len()]);
    (placements, boxes)
}

/// Whether the open hand at the pose overlaps the object (a grasp that cannot be reached
/// without going through it). Boxes shrunk by a hair so that a pad resting on a face passes.
pub fn open_hand_collides(mesh: &Mesh, hand: &Hand, grasp: &GraspPose) -> bool {
    let (_, boxes) = open_hand(hand, grasp);
    let hair = 1e-7 * mesh_diagonal(mesh);
    boxes.iter().any(|b| geometry::obb_hits_mesh(mesh, &Obb::of(&grasp.pose, b).grown(-hair)))
}

fn mesh_diagonal(mesh: &Mesh) -> f64 {
    let (lo, hi) = mesh.bounds();
    (hi - lo).length()
}

/// Closes every finger of the hand at `grasp` against the mesh (module docs): one contact per
/// finger, in the order of [`fingers`].
pub fn close(mesh: &Mesh, hand: &Hand, grasp: &GraspPose) -> Result<Vec<FingerContact>, CloseFailure> {
    let (placements, boxes) = open_hand(hand, grasp);
    close_fingers(mesh, hand, &grasp.pose, &placements, &boxes, grasp.opening, grasp.press)
}

/// Closes (or presses) the fingers at their open placements and boxes (module docs); a parallel
/// jaw's two contacts are placed over the overlap of its patches (step 3).
pub fn close_fingers(
    mesh: &Mesh,
    hand: &Hand,
    pose: &Pose,
    placements: &[FingerPlacement],
    boxes: &[HandBox],
    reach: f64,
    press: bool,
) -> Result<Vec<FingerContact>, CloseFailure> {
    let fingers = placements.iter().zip(boxes);
    if press {
        return fingers.map(|(f, b)| press_finger(mesh, hand, pose, f, b)).collect();
    }
    let patches: Vec<FingerPatch> = fingers.map(|(f, b)| finger_patch(mesh, hand, pose, f, b, reach)).collect::<Result<_, _>>()?;
    // The two jaws' boxes share the gripper's axes and extents, so their grids' cells face each
    // other one for one.
    let overlap: Option<Vec<bool>> = if hand.kind == HandKind::ParallelJaw && patches.len() == 2 {
        let both: Vec<bool> = patches[0].cells.iter().zip(&patches[1].cells).map(|(a, b)| a.is_some() && b.is_some()).collect();
        both.iter().any(|&x| x).then_some(both)
    } else {
        None
    };
    if overlap.is_none() && hand.kind == HandKind::ParallelJaw && patches.len() == 2 {
        if let Some(settled) = settled_pinch(mesh, hand, &patches) {
            return Ok(patches.iter().zip(settled).map(|(p, on)| place_contact_at(mesh, hand, p, Some(on))).collect());
        }
    }
    Ok(patches.iter().map(|p| place_contact(mesh, hand, p, overlap.as_deref())).collect())
}

/// How far beyond a pad's give the surface may lie under the settled pinch line, as a fraction
/// of the finger's width (5 mm for a 2 cm pad): the gap the object must turn through to lie
/// flush. Beyond it the patches are taken to be separate holds, each at its own centroid.
pub const SETTLE_REACH: f64 = 0.25;

/// A parallel jaw whose two patches do not overlap (a wedge: a cup's or a mug's rim, whose outer
/// face meets one pad lower down than the inner face meets the other) squeezes the object with a
/// couple: the two pressures, offset across the pads, turn the object until its faces lie flush
/// and the pressure line runs along the closing axis. The settled line is taken midway between
/// the two patches' centroids (in the pads' shared grid), and each contact is where that line
/// meets the surface from its pad, within [`SETTLE_REACH`] of the pad's give; None when either
/// pad has no patch or the line misses.
fn settled_pinch(mesh: &Mesh, hand: &Hand, patches: &[FingerPatch]) -> Option<Vec<crate::mesh::query::SurfacePoint>> {
    let centroid = |p: &FingerPatch| {
        let (mut sum, mut n) = ([0.0; 2], 0usize);
        for (index, cell) in p.cells.iter().enumerate() {
            if cell.is_some() {
                sum[0] += (index / PAD_COLUMNS) as f64;
                sum[1] += (index % PAD_COLUMNS) as f64;
                n += 1;
            }
        }
        (n > 0).then(|| sum.map(|s| s / n as f64))
    };
    let (a, b) = (centroid(&patches[0])?, centroid(&patches[1])?);
    let middle = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
    let reach = (PAD_GIVE + SETTLE_REACH) * hand.finger_width;
    patches
        .iter()
        .map(|p| {
            let start = p.cell_ray_start(middle[0], middle[1]);
            mesh.cast_ray(start, p.motion, p.back + reach)
        })
        .collect()
}

/// How high above the top face a pressing hand's pads hover before they come down, m.
pub const PRESS_HOVER: f64 = 0.005;

/// A pressing finger (seed 004's gamma): its box comes down along the approach at most twice
/// the hover plus half a pad; the contact is under the pad's centre when the top is flat there
/// (within the pad's give), else where the pad touches. The pad pushes with its tip face: no
/// closing travel, no side patch.
pub fn press_finger(mesh: &Mesh, hand: &Hand, pose: &Pose, f: &FingerPlacement, b: &HandBox) -> Result<FingerContact, CloseFailure> {
    let w = hand.finger_width;
    let reach = 2.0 * PRESS_HOVER + 0.5 * w;
    let hit = geometry::sweep_obb(mesh, &Obb::of(pose, b), 0, 1.0, reach).ok_or(CloseFailure::Missed)?;
    let x = apply(pose, [1.0, 0.0, 0.0], 0.0);
    let centre = mesh.cast_ray(apply(pose, f.origin, 1.0), x, reach + w);
    let (point, inward_normal, triangle) = match centre {
        Some(r) if r.distance <= hit.distance + 0.5 * w + PAD_GIVE * w => (r.point, r.inward_normal, r.triangle),
        _ => (hit.point, hit.inward_normal, hit.triangle),
    };
    Ok(FingerContact { point, inward_normal, triangle, travel: 0.0, pad_position: [0.5 * w, 0.0], patch_area: 0.0, on_edge: false })
}

/// [`close`] for many grasps, in parallel.
pub fn close_many(mesh: &Mesh, hand: &Hand, grasps: &[GraspPose]) -> Vec<Result<Vec<FingerContact>, CloseFailure>> {
    grasps.par_iter().map(|g| close(mesh, hand, g)).collect()
}

/// One finger alone: its box swept from its open placement until it touches, then its patch
/// and its contact at the whole patch's centroid.
pub fn close_finger(
    mesh: &Mesh,
    hand: &Hand,
    pose: &Pose,
    f: &FingerPlacement,
    b: &HandBox,
    reach: f64,
) -> Result<FingerContact, CloseFailure> {
    Ok(place_contact(mesh, hand, &finger_patch(mesh, hand, pose, f, b, reach)?, None))
}

/// A finger closed until it touches (steps 1 and 2), before its contact is placed.
struct FingerPatch {
    hit: geometry::BoxHit,
    /// Where each grid cell (row-major from the finger's base, [`PAD_COLUMNS`] per row) meets
    /// the surface within the pad's give.
    cells: Vec<Option<V3>>,
    cell_area: f64,
    open: Obb,
    half_extents: [f64; 3],
    motion: V3,
    rows: usize,
    /// The face at the stop, along the open box's local y.
    face_y: f64,
    sign: f64,
    /// How far behind the face the cells' rays start.
    back: f64,
    cell_x: f64,
    cell_z: f64,
}

impl FingerPatch {
    /// Where the ray of the grid position (`row`, `column`), fractional, starts.
    fn cell_ray_start(&self, row: f64, column: f64) -> V3 {
        let (open, h) = (&self.open, &self.half_extents);
        let local = [-h[0] + (row + 0.5) * self.cell_x, self.face_y - self.sign * self.back, -h[2] + (column + 0.5) * self.cell_z];
        [0, 1, 2].map(|k| open.center[k] + local[0] * open.axes[0][k] + local[1] * open.axes[1][k] + local[2] * open.axes[2][k])
    }
}

fn finger_patch(mesh: &Mesh, hand: &Hand, pose: &Pose, f: &FingerPlacement, b: &HandBox, reach: f64) -> Result<FingerPatch, CloseFailure> {
    // The closing direction is along the finger box's own y axis.
    let sign = geometry::roll_about_x(f.direction, -f.roll)[1].signum();
    let open = Obb::of(pose, b);
    let hit = geometry::sweep_obb(mesh, &open, 1, sign, reach).ok_or(CloseFailure::Missed)?;
    let w = hand.finger_width;
    let give = PAD_GIVE * w;
    let cell = w / PAD_COLUMNS as f64;
    let rows = ((2.0 * b.half_extents[0] / cell).round() as usize).max(1);
    let cell_x = 2.0 * b.half_extents[0] / rows as f64;
    let motion = open.axes[1].map(|a| sign * a);
    // The face at the stop, in the open box's local frame: y = sign * (half + travel).
    let face_y = sign * (b.half_extents[1] + hit.distance);
    // Rays start a little behind the face, so that a surface touching the face is met.
    let back = 0.25 * give;
    let mut patch = FingerPatch {
        hit,
        cells: Vec::with_capacity(rows * PAD_COLUMNS),
        cell_area: cell * cell_x,
        open,
        half_extents: b.half_extents,
        motion,
        rows,
        face_y,
        sign,
        back,
        cell_x,
        cell_z: cell,
    };
    for i in 0..rows {
        for j in 0..PAD_COLUMNS {
            let start = patch.cell_ray_start(i as f64, j as f64);
            let point = mesh.cast_ray(start, motion, back + give).map(|h| h.point);
            patch.cells.push(point);
        }
    }
    Ok(patch)
}

/// Step 3 and 4: the contact at the centroid of the patch's cells (of those in `only`, when it
/// is given), projected onto the surface, and whether it is an edge contact.
fn place_contact(mesh: &Mesh, hand: &Hand, p: &FingerPatch, only: Option<&[bool]>) -> FingerContact {
    let mut sum = [0.0; 3];
    let mut used = 0usize;
    for (index, point) in p.cells.iter().enumerate() {
        let Some(point) = point else { continue };
        if only.is_none_or(|mask| mask[index]) {
            for k in 0..3 {
                sum[k] += point[k];
            }
            used += 1;
        }
    }
    let on = if used > 0 {
        let centroid = sum.map(|s| s / used as f64);
        mesh.closest_surface_points(&[centroid]).into_iter().next().flatten()
    } else {
        None
    };
    place_contact_at(mesh, hand, p, on)
}

/// The contact at `on` (the first touch when None), with where it lies on its pad and whether
/// it is an edge contact (step 4).
fn place_contact_at(mesh: &Mesh, hand: &Hand, p: &FingerPatch, on: Option<crate::mesh::query::SurfacePoint>) -> FingerContact {
    let w = hand.finger_width;
    let (rows, open, hit) = (p.rows, &p.open, &p.hit);
    let mut count = 0usize;
    // Which boundary rows and columns of the grid the patch reaches: an edge contact's patch
    // lies wholly in the tip's row or in one side's column.
    let (mut off_tip, mut off_left, mut off_right) = (false, false, false);
    for (index, point) in p.cells.iter().enumerate() {
        if point.is_none() {
            continue;
        }
        let (i, j) = (index / PAD_COLUMNS, index % PAD_COLUMNS);
        count += 1;
        off_tip |= i + 1 < rows;
        off_left |= j > 0;
        off_right |= j + 1 < PAD_COLUMNS;
    }
    let (point, inward_normal, triangle) = match on {
        Some(on) => (on.point, on.inward_normal, on.triangle),
        None => (hit.point, hit.inward_normal, hit.triangle),
    };
    let half = p.half_extents;
    // The contact in the finger's frame: along the approach from the pad's centre, and across.
    let rel = [0, 1, 2].map(|k| point[k] - open.center[k]);
    let along = dot3(rel, open.axes[0]) - (half[0] - 0.5 * w);
    let across = dot3(rel, open.axes[2]);
    // Edge contact (module docs, step 4). Without a patch: the first touch on the face's
    // boundary with the surface turned away from the pad.
    let touch = [0, 1, 2].map(|k| hit.point[k] - open.center[k]);
    let (tx, tz) = (dot3(touch, open.axes[0]), dot3(touch, open.axes[2]));
    let edge_tolerance = 0.05 * w;
    let on_boundary = tx >= half[0] - edge_tolerance || tz.abs() >= half[2] - edge_tolerance;
    let surface_normal = mesh.inward_normal(hit.triangle);
    let turned = dot3(surface_normal, p.motion) < EDGE_ANGLE_DEG.to_radians().cos();
    FingerContact {
        point,
        inward_normal,
        triangle,
        travel: hit.distance,
        pad_position: [along, across],
        patch_area: count as f64 * p.cell_area,
        on_edge: if count > 0 { !off_tip || !off_left || !off_right } else { on_boundary && turned },
    }
}

/// The torsion a finger's contact can resist per unit normal force (the soft-finger gamma,
/// m): the hand's `contact_torsion` on its pad, none at an edge contact (a line or a point).
pub fn finger_contact_torsion(hand: &Hand, contact: &FingerContact) -> f64 {
    if contact.on_edge {
        0.0
    } else {
        hand.contact_torsion
    }
}

/// The contacts' extent along a unit axis.
pub fn span_along(points: &[V3], axis: V3) -> f64 {
    let along: Vec<f64> = points.iter().map(|p| dot3(*p, axis)).collect();
    along.iter().fold(f64::NEG_INFINITY, |m, &v| m.max(v)) - along.iter().fold(f64::INFINITY, |m, &v| m.min(v))
}

/// A point (w = 1) or a direction (w = 0) of the gripper frame in the object frame.
pub fn to_object(pose: &Pose, p: V3, w: f64) -> V3 {
    apply(pose, p, w)
}

/// The rotation of `pose` as a unit quaternion (x, y, z, w), the form grasp records and ROS
/// poses carry. Of the two quaternions of a rotation, the one with w >= 0, so that a record is
/// the same on every run; no component is -0.0.
pub fn quat_xyzw(pose: &Pose) -> [f64; 4] {
    let m = crate::mesh::Matrix::from_cols_array(&[
        pose[0][0], pose[1][0], pose[2][0], pose[0][1], pose[1][1], pose[2][1], pose[0][2], pose[1][2], pose[2][2],
    ]);
    let q = crate::mesh::Quat::from_mat3(&m).normalize();
    let s = if q.w < 0.0 { -1.0 } else { 1.0 };
    // Adding 0.0 turns -0.0 into 0.0.
    [s * q.x + 0.0, s * q.y + 0.0, s * q.z + 0.0, s * q.w + 0.0]
}

/// Checks grasps before closing them: each pose a rigid transform (finite, a rotation with
/// determinant +1 to 1e-6, last row 0 0 0 1), each opening a finite length >= 0, each spread
/// finite. The error names the grasp.
pub fn validate_grasps(grasps: &[GraspPose]) -> crate::Result<()> {
    let bad = |i: usize, what: String| Err(crate::Error::InvalidArgument(format!("grasp {i}: {what}")));
    for (i, g) in grasps.iter().enumerate() {
        let p = &g.pose;
        if p.iter().flatten().any(|v| !v.is_finite()) {
            return bad(i, "the pose is not finite".into());
        }
        if p[3] != [0.0, 0.0, 0.0, 1.0] {
            return bad(i, "the pose's last row must be 0 0 0 1".into());
        }
        for a in 0..3 {
            for b in 0..3 {
                let d: f64 = (0..3).map(|k| p[k][a] * p[k][b]).sum();
                if (d - if a == b { 1.0 } else { 0.0 }).abs() > 1e-6 {
                    return bad(i, "the pose's rotation is not orthonormal".into());
                }
            }
        }
        let det = p[0][0] * (p[1][1] * p[2][2] - p[1][2] * p[2][1]) - p[0][1] * (p[1][0] * p[2][2] - p[1][2] * p[2][0])
            + p[0][2] * (p[1][0] * p[2][1] - p[1][1] * p[2][0]);
        if det < 0.0 {
            return bad(i, "the pose is a reflection (determinant -1), not a rotation".into());
        }
        if !(g.opening.is_finite() && g.opening >= 0.0) {
            return bad(i, format!("the opening must be a length >= 0, got {}", g.opening));
        }
        if !g.spread.is_finite() {
            return bad(i, format!("the finger spread must be finite, got {}", g.spread));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{quat_xyzw, Pose};

    fn rotation_about(axis: [f64; 3], angle: f64) -> Pose {
        let q = crate::mesh::Quat::from_axis_angle(crate::mesh::Vector::from_array(axis), angle);
        let m = crate::mesh::Matrix::from_quat(q);
        let c = [m.x_axis, m.y_axis, m.z_axis];
        let mut p = [[0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]];
        for (j, col) in c.iter().enumerate() {
            for (i, v) in col.to_array().into_iter().enumerate() {
                p[i][j] = v;
            }
        }
        p
    }

    #[test]
    fn quaternions_of_known_rotations_have_w_at_least_zero() {
        let close = |a: [f64; 4], b: [f64; 4]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12);
        assert_eq!(quat_xyzw(&rotation_about([0.0, 0.0, 1.0], 0.0)), [0.0, 0.0, 0.0, 1.0]);
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert!(close(quat_xyzw(&rotation_about([0.0, 0.0, 1.0], std::f64::consts::FRAC_PI_2)), [0.0, 0.0, h, h]));
        // 270 degrees about z is -90 degrees: the quaternion with w < 0 is flipped.
        assert!(close(quat_xyzw(&rotation_about([0.0, 0.0, 1.0], 1.5 * std::f64::consts::PI)), [0.0, 0.0, -h, h]));
        // A half turn about x: w = 0, and no -0.0 in the record.
        let q = quat_xyzw(&rotation_about([1.0, 0.0, 0.0], std::f64::consts::PI));
        assert!(close(q, [1.0, 0.0, 0.0, 0.0]), "{q:?}");
        assert!(q[1..].iter().all(|v| v.is_sign_positive() || v.abs() > 1e-12), "{q:?}");
        // The translation does not matter.
        let mut p = rotation_about([0.0, 1.0, 0.0], 0.3);
        p[0][3] = 5.0;
        assert!(close(quat_xyzw(&p), [0.0, (0.15f64).sin(), 0.0, (0.15f64).cos()]));
    }
}
