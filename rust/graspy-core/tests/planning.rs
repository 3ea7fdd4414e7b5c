//! The planner's geometry against closed forms on boxes: swept fingers stop at the gap, the
//! open hand's boxes sit where the hand file puts them, and planned grasps on a block touch it.

mod common;

use common::*;
use graspy_core::analyze::{analyze, AnalyzeOptions};
use graspy_core::hand::Hand;
use graspy_core::mesh::{LoadOptions, Mesh, Vector};
use graspy_core::plan::antipodal::pose_from_axes;
use graspy_core::plan::geometry::{box_depth_below, finger_placements, hand_boxes_at, sweep_box, HandBox};
use graspy_core::plan::record::{grasp_record, plan_record, PlanRequest, PlanSettings};
use graspy_core::plan::{plan, PlanOptions, Weights, DEFAULT_HOLD_INTERCEPT, DEFAULT_MIN_HOLD};

fn mesh_from(vertices: &[[f64; 3]], triangles: &[[usize; 3]]) -> Mesh {
    Mesh::from_arrays(
        "test",
        vertices.iter().map(|p| Vector::from_array(*p)).collect(),
        triangles.iter().map(|t| [t[0] as u32, t[1] as u32, t[2] as u32]).collect(),
        &LoadOptions::default(),
    )
    .unwrap()
}

/// A box of the given size centred on x = y = 0, resting on z = 0.
fn block(sx: f64, sy: f64, sz: f64) -> Mesh {
    let v: Vec<[f64; 3]> = box_vertices(sx, sy, sz).iter().map(|p| [p[0] - sx / 2.0, p[1] - sy / 2.0, p[2]]).collect();
    mesh_from(&v, &box_triangles())
}

fn options(seed: u64) -> PlanOptions {
    PlanOptions {
        samples: 300,
        rotations: 4,
        mu: 0.5,
        cone_edges: 8,
        // Two point contacts never resist a torque about the line through them: soft pads.
        torsion: 0.003,
        seed,
        weights: Weights::default(),
        top: 0,
        torque_radius: 0.05,
        diverse: 0.0,
        min_hold: 0.0,
    }
}

#[test]
fn a_swept_pad_stops_at_the_gap() {
    let mesh = block(0.04, 0.04, 0.04);
    // Gripper at the block's centre, approach -z, closing along y: a 1 cm cube pad 5 cm to the
    // +y side moving toward -y meets the face y = 0.02 after 5 - 0.5 - 2 = 2.5 cm.
    let pose = pose_from_axes([0.0, 0.0, 0.02], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]);
    let pad = HandBox { center: [0.0, 0.05, 0.0], half_extents: [0.005, 0.005, 0.005], roll: 0.0 };
    let hit = sweep_box(&mesh, &pose, &pad, [0.0, -1.0, 0.0], 0.1).expect("hits");
    assert!((hit.distance - 0.025).abs() < 1e-9, "{}", hit.distance);
    assert!((hit.point[1] - 0.02).abs() < 1e-9);
    assert!((hit.inward_normal[1] + 1.0).abs() < 1e-9, "{:?}", hit.inward_normal);
    // Too short a sweep, or away from the block: no contact.
    assert!(sweep_box(&mesh, &pose, &pad, [0.0, -1.0, 0.0], 0.02).is_none());
    assert!(sweep_box(&mesh, &pose, &pad, [0.0, 1.0, 0.0], 0.1).is_none());
}

#[test]
fn finger_boxes_follow_the_hand_file() {
    let hand = Hand::preset("generic").unwrap();
    let placements = finger_placements(&hand, 0.06, 0.0);
    let boxes = hand_boxes_at(&hand, &placements, &[0.01, 0.02]);
    // Finger 1 starts at y = +0.03 and moved 1 cm toward -y: inner face at 0.02, the box behind.
    let f1 = boxes[0];
    assert!((f1.center[1] - (0.02 + hand.finger_thickness / 2.0)).abs() < 1e-12);
    let f2 = boxes[1];
    assert!((f2.center[1] - (-0.01 - hand.finger_thickness / 2.0)).abs() < 1e-12);
    // The pad reaches half a pad past the origin along the approach.
    assert!((f1.center[0] + f1.half_extents[0] - hand.finger_width / 2.0).abs() < 1e-12);
    // The palm sits behind the fingers.
    let palm = boxes[2];
    assert!((palm.center[0] + palm.half_extents[0] - (-hand.finger_length + hand.finger_width / 2.0)).abs() < 1e-12);
}

#[test]
fn a_tripod_spread_turns_the_fingers_about_the_approach() {
    let hand = Hand::preset("barrett").unwrap();
    let spread = 0.6;
    let p = finger_placements(&hand, 0.1, spread);
    // The thumb keeps its line; the two fingers' closing directions are spread apart by theta.
    assert_eq!(p[0].direction, [0.0, 1.0, 0.0]);
    let cos = p[1].direction.iter().zip(p[2].direction).map(|(a, b)| a * b).sum::<f64>();
    assert!((cos - spread.cos()).abs() < 1e-12);
    // Rotation about the origin keeps each finger's distance from the approach axis.
    for (k, f) in p.iter().enumerate() {
        let r = f.origin[1].hypot(f.origin[2]);
        let unspread = finger_placements(&hand, 0.1, 0.0)[k].origin;
        assert!((r - unspread[1].hypot(unspread[2])).abs() < 1e-12);
    }
}

#[test]
fn depth_below_the_support_is_the_lowest_corner() {
    let pose = pose_from_axes([0.0, 0.0, 0.004], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]);
    let b = HandBox { center: [0.0, 0.0, 0.0], half_extents: [0.01, 0.005, 0.005], roll: 0.0 };
    // Along the approach (down) the box reaches 1 cm below its centre at z = 4 mm: 6 mm deep.
    assert!((box_depth_below(&pose, &b, [0.0, 0.0, 1.0], 0.0) - 0.006).abs() < 1e-12);
    assert_eq!(box_depth_below(&pose, &b, [0.0, 0.0, 1.0], -0.01), 0.0);
}

#[test]
fn planned_grasps_on_a_block_touch_it_and_fit_the_hand() {
    let mesh = block(0.05, 0.05, 0.05);
    let hand = Hand::preset("generic").unwrap();
    let a = analyze(&mesh, None, &AnalyzeOptions::new(hand.clone())).unwrap();
    let (grasps, stats) = plan(&mesh, &a, &hand, &options(3), None).unwrap();
    assert!(stats.feasible > 10, "{stats:?}");
    assert_eq!(stats.feasible, grasps.len());
    let mut force_closure = 0;
    for g in &grasps {
        assert!(g.contact_span <= hand.max_opening + 1e-9);
        for c in &g.contacts {
            // On the surface of the block: one coordinate at a face.
            let on_face = (c.point[0].abs() - 0.025).abs() < 1e-9
                || (c.point[1].abs() - 0.025).abs() < 1e-9
                || c.point[2].abs() < 1e-9
                || (c.point[2] - 0.05).abs() < 1e-9;
            assert!(on_face, "{:?}", c.point);
            assert!(c.point[0].abs() <= 0.025 + 1e-9 && c.point[1].abs() <= 0.025 + 1e-9);
        }
        // Nothing comes from under the table.
        assert!(g.candidate.pose[2][0] <= 0.05 + 1e-12);
        force_closure += usize::from(g.scores.force_closure);
    }
    // A 5 cm cube in a 10 cm jaw: opposite faces, pads flat on them, many in force closure.
    assert!(force_closure > 5, "{force_closure}");
    let best = &grasps[0];
    assert!(best.scores.force_closure);
    // Opposite faces (an antipodal axis may tilt inside the friction cone, so the span along it
    // is the side's 5 cm to within a millimetre).
    assert!((best.contact_span - 0.05).abs() < 1e-3, "{}", best.contact_span);
    // Ranked best first.
    assert!(grasps.windows(2).all(|w| w[0].scores.score >= w[1].scores.score));
}

#[test]
fn planning_is_deterministic_for_a_seed() {
    let mesh = block(0.06, 0.04, 0.03);
    let hand = Hand::preset("generic").unwrap();
    let a = analyze(&mesh, None, &AnalyzeOptions::new(hand.clone())).unwrap();
    let key = |seed| -> Vec<([[f64; 4]; 4], f64)> {
        plan(&mesh, &a, &hand, &options(seed), None).unwrap().0.iter().map(|g| (g.candidate.pose, g.scores.score)).collect()
    };
    assert_eq!(key(7), key(7));
    assert_ne!(key(7), key(8));
}

#[test]
fn a_box_wider_than_the_stroke_is_only_taken_across_its_narrow_sides() {
    // 12 x 4 x 4 cm in a 10 cm jaw: never across the 12 cm length.
    let mesh = block(0.12, 0.04, 0.04);
    let hand = Hand::preset("generic").unwrap();
    let a = analyze(&mesh, None, &AnalyzeOptions::new(hand.clone())).unwrap();
    let (grasps, _) = plan(&mesh, &a, &hand, &options(1), None).unwrap();
    assert!(!grasps.is_empty());
    for g in &grasps {
        let y = [g.candidate.pose[0][1], g.candidate.pose[1][1], g.candidate.pose[2][1]];
        assert!(y[0].abs() < 0.9, "closing along the length: {y:?}");
    }
}

/// A random unit vector and rotation from a simple LCG (no test-only dependencies).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    fn unit(&mut self) -> [f64; 3] {
        loop {
            let v = [2.0 * self.next() - 1.0, 2.0 * self.next() - 1.0, 2.0 * self.next() - 1.0];
            let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if l > 0.1 && l < 1.0 {
                return [v[0] / l, v[1] / l, v[2] / l];
            }
        }
    }
}

fn shipped(name: &str) -> Mesh {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../objects").join(name);
    Mesh::load(&path, &LoadOptions::default()).unwrap()
}

#[test]
fn exact_box_sweeps_agree_with_parrys_shape_casts() {
    use graspy_core::plan::geometry::{sweep_obb, Obb};
    for name in ["sphere.obj", "cup.obj", "block.obj"] {
        let mesh = shipped(name);
        let mut rng = Lcg(11);
        let (mut hits, mut misses) = (0, 0);
        for _ in 0..300 {
            // A pad 8 cm from the object's middle, pointing at it, jittered.
            let toward = rng.unit();
            let origin = [0.08 * toward[0], 0.08 * toward[1], 0.04 - 0.08 * toward[2]];
            let y = toward;
            let helper = rng.unit();
            let x = {
                let d = helper[0] * y[0] + helper[1] * y[1] + helper[2] * y[2];
                let v = [helper[0] - d * y[0], helper[1] - d * y[1], helper[2] - d * y[2]];
                let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                [v[0] / l, v[1] / l, v[2] / l]
            };
            let pose = pose_from_axes(origin, x, y);
            let b = HandBox {
                center: [0.01 * rng.next(), 0.005, 0.01 * rng.next()],
                half_extents: [0.005 + 0.02 * rng.next(), 0.005, 0.005 + 0.01 * rng.next()],
                roll: 0.3 * (rng.next() - 0.5),
            };
            let direction = graspy_core::plan::geometry::roll_about_x([0.0, -1.0, 0.0], b.roll);
            let exact = sweep_obb(&mesh, &Obb::of(&pose, &b), 1, -1.0, 0.12);
            let reference = sweep_box(&mesh, &pose, &b, direction, 0.12);
            match (exact, reference) {
                (Some(e), Some(r)) => {
                    hits += 1;
                    assert!((e.distance - r.distance).abs() < 1e-7, "{name}: {} vs {}", e.distance, r.distance);
                }
                (None, None) => misses += 1,
                (e, r) => {
                    // Grazing contacts at the end of the range may fall either side.
                    let d = e.or(r).unwrap().distance;
                    assert!((d - 0.12).abs() < 1e-6, "{name}: {e:?} vs {r:?}");
                }
            }
        }
        assert!(hits > 50 && misses > 5, "{name}: {hits} hits, {misses} misses");
    }
}

#[test]
fn oriented_box_overlaps_agree_with_parrys_intersection_tests() {
    use graspy_core::plan::geometry::{box_hits_mesh, obb_hits_mesh, Obb};
    let mesh = shipped("cup.obj");
    let mut rng = Lcg(5);
    let (mut hit, mut clear) = (0, 0);
    for _ in 0..500 {
        let origin = [0.12 * (rng.next() - 0.5), 0.12 * (rng.next() - 0.5), 0.1 * rng.next()];
        let x = rng.unit();
        let helper = rng.unit();
        let d = helper[0] * x[0] + helper[1] * x[1] + helper[2] * x[2];
        let v = [helper[0] - d * x[0], helper[1] - d * x[1], helper[2] - d * x[2]];
        let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let pose = pose_from_axes(origin, x, [v[0] / l, v[1] / l, v[2] / l]);
        let b = HandBox { center: [0.0, 0.0, 0.0], half_extents: [0.02 * rng.next() + 0.001, 0.005, 0.01], roll: rng.next() };
        let ours = obb_hits_mesh(&mesh, &Obb::of(&pose, &b));
        assert_eq!(ours, box_hits_mesh(&mesh, &pose, &b), "{pose:?} {b:?}");
        if ours {
            hit += 1
        } else {
            clear += 1
        }
    }
    assert!(hit > 50 && clear > 50, "{hit} {clear}");
}

/// A cube of side `side`, centred on x = y = 0 and resting on z = 0, each face a grid of
/// `n` x `n` squares; coordinates are exact binary fractions when side / n is one, so the
/// faces' shared vertices coincide exactly and weld.
fn fine_block(side: f64, n: usize) -> Mesh {
    let h = side / 2.0;
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    // Each face: a corner and two edge vectors whose cross product points outward.
    let faces: [([f64; 3], [f64; 3], [f64; 3]); 6] = [
        ([-h, -h, 0.0], [0.0, side, 0.0], [side, 0.0, 0.0]),
        ([-h, -h, side], [side, 0.0, 0.0], [0.0, side, 0.0]),
        ([-h, -h, 0.0], [side, 0.0, 0.0], [0.0, 0.0, side]),
        ([-h, h, 0.0], [0.0, 0.0, side], [side, 0.0, 0.0]),
        ([-h, -h, 0.0], [0.0, 0.0, side], [0.0, side, 0.0]),
        ([h, -h, 0.0], [0.0, side, 0.0], [0.0, 0.0, side]),
    ];
    for (corner, e1, e2) in faces {
        let base = vertices.len();
        for i in 0..=n {
            for j in 0..=n {
                let (s, t) = (i as f64 / n as f64, j as f64 / n as f64);
                vertices.push([0, 1, 2].map(|k| corner[k] + s * e1[k] + t * e2[k]));
            }
        }
        let at = |i: usize, j: usize| base + i * (n + 1) + j;
        for i in 0..n {
            for j in 0..n {
                triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
                triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
            }
        }
    }
    mesh_from(&vertices, &triangles)
}

#[test]
fn planning_on_a_mesh_indexed_in_parts_touches_the_surface() {
    // 110,592 triangles: the query index cuts it into four parts (mesh::index).
    let side = 0.09375;
    let mesh = fine_block(side, 96);
    assert_eq!(mesh.triangles().len(), 110_592);
    assert_eq!(mesh.report.boundary_edges, 0);
    assert_eq!(mesh.index().unwrap().parts(), 4);
    let hand = Hand::preset("generic").unwrap();
    let a = analyze(&mesh, None, &AnalyzeOptions::new(hand.clone())).unwrap();
    let (grasps, stats) = plan(&mesh, &a, &hand, &PlanOptions { samples: 120, ..options(5) }, None).unwrap();
    assert!(stats.feasible > 10, "{stats:?}");
    let h = side / 2.0;
    for g in &grasps {
        for c in &g.contacts {
            let on_face = (c.point[0].abs() - h).abs() < 1e-9
                || (c.point[1].abs() - h).abs() < 1e-9
                || c.point[2].abs() < 1e-9
                || (c.point[2] - side).abs() < 1e-9;
            assert!(on_face && c.point[0].abs() <= h + 1e-9 && c.point[1].abs() <= h + 1e-9, "{:?}", c.point);
        }
    }
    // Opposite faces 9.4 cm apart in a 10 cm stroke: the best grasp spans them, in force closure.
    assert!(grasps[0].scores.force_closure);
    assert!((grasps[0].contact_span - side).abs() < 1e-9, "{}", grasps[0].contact_span);
}

#[test]
fn closest_points_beyond_an_edge_or_a_corner_take_the_distances_gradient() {
    // The 4 cm cube on z = 0: x, y in [-2, 2] cm, z in [0, 4] cm.
    let mesh = block(0.04, 0.04, 0.04);
    let queries = [
        [0.005, 0.003, 0.05], // above the top: the top's normal
        [0.03, 0.0, 0.04],    // level with the top, beyond the edge at x = 2 cm: the side's
        [0.03, 0.0, 0.05],    // above and beyond that edge: 45 degrees between them
        [0.03, 0.03, 0.05],   // beyond the corner (2, 2, 4) cm: along the diagonal
        [0.015, 0.0, 0.02],   // inside, nearest the side at x = 2 cm: that side's
        [0.02, 0.0, 0.04],    // on the edge itself: one of its two faces
    ];
    let s = 1.0 / 2f64.sqrt();
    let t = 1.0 / 3f64.sqrt();
    let expected: [&[[f64; 3]]; 6] = [
        &[[0.0, 0.0, -1.0]],
        &[[-1.0, 0.0, 0.0]],
        &[[-s, 0.0, -s]],
        &[[-t, -t, -t]],
        &[[-1.0, 0.0, 0.0]],
        &[[-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]],
    ];
    let hits = mesh.closest_surface_points(&queries);
    for ((q, hit), allowed) in queries.iter().zip(&hits).zip(expected) {
        let h = hit.expect("a closest point");
        assert!(allowed.iter().any(|n| (0..3).all(|k| (h.inward_normal[k] - n[k]).abs() < 1e-12)), "{q:?}: {:?}", h.inward_normal);
        let d = [0, 1, 2].map(|k| q[k] - h.point[k]);
        assert!(((d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() - h.distance).abs() < 1e-15);
    }
}

#[test]
fn the_margin_is_zero_where_a_pad_reaches_over_an_edge_and_one_inside_a_face() {
    use graspy_core::quality::contact::{cross3, default_tangent};
    // A 5 cm cube: every contact is on a flat face; seed 000's margin is the cosine of the
    // largest normal deviation over the ring of 8 probe points a pad's half width around the
    // contact: 1 when the ring stays on the face, 0 (the side's normal, 90 degrees) when a
    // probe point lies beyond an edge.
    let mesh = block(0.05, 0.05, 0.05);
    let hand = Hand::preset("generic").unwrap();
    let a = analyze(&mesh, None, &AnalyzeOptions::new(hand.clone())).unwrap();
    let (grasps, _) = plan(&mesh, &a, &hand, &PlanOptions { samples: 600, ..options(9) }, None).unwrap();
    let radius = 0.5 * hand.finger_width;
    let (mut near_edges, mut inside) = (0, 0);
    'grasps: for g in &grasps {
        let mut expected: f64 = 1.0;
        for c in &g.contacts {
            let n = c.inward_normal;
            let (u, v) = (default_tangent(n), cross3(n, default_tangent(n)));
            for k in 0..8 {
                let (s, co) = (std::f64::consts::FRAC_PI_4 * k as f64).sin_cos();
                let p = [0, 1, 2].map(|i| c.point[i] + radius * (co * u[i] + s * v[i]));
                // How far the probe point lies beyond the contact's face, in the face's plane.
                let centre = [0.0, 0.0, 0.025];
                let outside =
                    (0..3).filter(|&i| n[i].abs() < 0.5).map(|i| (p[i] - centre[i]).abs() - 0.025).fold(f64::NEG_INFINITY, f64::max);
                if outside.abs() < 1e-9 {
                    continue 'grasps; // on an edge line itself: either face is right
                }
                if outside > 0.0 {
                    expected = 0.0;
                }
            }
        }
        assert!((g.scores.margin - expected).abs() < 1e-9, "contacts {:?}: margin {} expected {expected}", g.contacts, g.scores.margin);
        if expected == 0.0 {
            near_edges += 1
        } else {
            inside += 1
        }
    }
    assert!(near_edges > 5 && inside > 5, "{near_edges} grasps near edges, {inside} inside faces");
}

fn request(seed: u64) -> PlanRequest {
    PlanRequest {
        samples: 300,
        rotations: 4,
        mu: 0.5,
        cone_edges: 8,
        torsion: 0.003,
        seed,
        top: 5,
        torque_radius: None,
        weights: Weights::default(),
        diverse: 1e-3,
        min_hold: 0.0,
    }
}

#[test]
fn a_plan_record_lists_the_plans_grasps_with_their_poses_and_the_run() {
    let mesh = block(0.05, 0.04, 0.03);
    let hand = Hand::preset("generic").unwrap();
    let analyze_options = AnalyzeOptions::new(hand.clone());
    let record = plan_record(&mesh, None, &analyze_options, &request(4), None).unwrap();
    // The same run through the parts: the record is their output, nothing recomputed.
    let a = analyze(&mesh, None, &AnalyzeOptions::new(hand.clone())).unwrap();
    let r = graspy_core::quality::default_torque_radius(mesh.vertices(), a.center_of_mass);
    let plan_options = PlanOptions { top: 5, torque_radius: r, diverse: 1e-3, ..options(4) };
    let (grasps, stats) = plan(&mesh, &a, &hand, &plan_options, None).unwrap();
    assert_eq!(record["torque_radius"].as_f64(), Some(r));
    assert_eq!(record["stats"]["feasible"].as_u64(), Some(stats.feasible as u64));
    assert_eq!(record["center_of_mass"], serde_json::json!(a.center_of_mass));
    assert_eq!(record["weights"]["load"].as_f64(), Some(Weights::default().load));
    let listed = record["grasps"].as_array().unwrap();
    assert_eq!(listed.len(), grasps.len());
    assert!(!grasps.is_empty());
    for (g, j) in grasps.iter().zip(listed) {
        assert_eq!(j, &grasp_record(g));
        let p = g.candidate.pose;
        assert_eq!(j["position"], serde_json::json!([p[0][3], p[1][3], p[2][3]]));
        assert_eq!(j["closing_axis"], serde_json::json!([p[0][1], p[1][1], p[2][1]]));
        assert_eq!(j["quat_xyzw"], serde_json::json!(graspy_core::quality::closing::quat_xyzw(&p)));
        assert_eq!(j["contacts"].as_array().unwrap().len(), g.contacts.len());
        assert_eq!(j["via_posture"]["distance"].as_f64(), Some(g.via_distance));
        // The quaternion is the pose's rotation: rotating x by it gives the approach axis.
        let q = j["quat_xyzw"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect::<Vec<_>>();
        let rotated = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[3], q[0], q[1], q[2])) * nalgebra::Vector3::x();
        assert!((0..3).all(|k| (rotated[k] - p[k][0]).abs() < 1e-9), "{rotated:?} vs {p:?}");
    }
}

#[test]
fn a_plan_request_is_checked_before_the_analysis_and_the_torque_radius_after() {
    let mesh = block(0.05, 0.04, 0.03);
    let options = AnalyzeOptions::new(Hand::preset("generic").unwrap());
    let message = |r: PlanRequest| plan_record(&mesh, None, &options, &r, None).unwrap_err().to_string();
    assert_eq!(message(PlanRequest { mu: -1.0, ..request(1) }), "mu must be finite and >= 0, got -1");
    assert_eq!(message(PlanRequest { torsion: f64::NAN, ..request(1) }), "torsion must be finite and >= 0, got NaN");
    assert_eq!(message(PlanRequest { cone_edges: 2, ..request(1) }), "the friction pyramid needs at least 3 edges, got 2");
    assert_eq!(message(PlanRequest { diverse: -0.1, ..request(1) }), "the diversity distance must be a length >= 0, got -0.1");
    assert_eq!(message(PlanRequest { torque_radius: Some(0.0), ..request(1) }), "the torque radius must be a positive length, got 0");
    // The given radius is used as it is.
    let record = plan_record(&mesh, None, &options, &PlanRequest { torque_radius: Some(0.2), top: 1, ..request(1) }, None).unwrap();
    assert_eq!(record["torque_radius"].as_f64(), Some(0.2));
}

#[test]
fn plan_settings_keep_the_defaults_for_what_is_missing_and_settle_for_the_hand() {
    let mut hand = Hand::preset("generic").unwrap();
    hand.contact_torsion = 0.004;
    let s = PlanSettings::from_value(serde_json::json!({})).unwrap();
    assert_eq!(s, PlanSettings::default());
    let r = s.request(&hand).unwrap();
    assert_eq!((r.samples, r.rotations, r.top, r.torsion, r.torque_radius), (2000, 4, 20, 0.004, None));
    assert_eq!(r.weights, Weights::for_hand(&hand, &[]).unwrap());
    let s = PlanSettings::from_value(serde_json::json!({"samples": 300, "torsion": 0.0, "seed": 7, "weights": {"depth": 0.5}})).unwrap();
    let r = s.request(&hand).unwrap();
    assert_eq!((r.samples, r.torsion, r.seed, r.weights.depth), (300, 0.0, 7, 0.5));
    // Round trip through its value.
    assert_eq!(PlanSettings::from_value(serde_json::to_value(&s).unwrap()).unwrap(), s);
}

#[test]
fn plan_settings_refuse_unknown_keys_wrong_types_and_bad_values_naming_them() {
    let message = |v: serde_json::Value| PlanSettings::from_value(v).unwrap_err().to_string();
    assert!(message(serde_json::json!({"sampels": 10})).starts_with("plan options: 'sampels': unknown field"));
    assert!(message(serde_json::json!({"top": "all"})).starts_with("plan options: 'top': invalid type"));
    assert!(message(serde_json::json!({"top": -1})).starts_with("plan options: 'top': invalid value"));
    assert_eq!(message(serde_json::json!({"weights": {"epsilom": 1.0}})).split(" (").next(), Some("unknown weight 'epsilom'"));
    assert_eq!(message(serde_json::json!({"samples": 0})), "the number of samples and of rotations must be at least 1");
    assert_eq!(message(serde_json::json!({"mu": -1.0})), "mu must be finite and >= 0, got -1");
    assert_eq!(message(serde_json::json!({"torque_radius": 0.0})), "the torque radius must be a positive length, got 0");
}

#[test]
fn a_hands_weights_are_its_files_with_the_overrides() {
    let mut hand = Hand::preset("generic").unwrap();
    hand.weights = Some(Weights { load: 1.0, ..Weights::default() });
    let w = Weights::for_hand(&hand, &[("depth".into(), 0.5)]).unwrap();
    assert_eq!((w.load, w.depth, w.balance), (1.0, 0.5, Weights::default().balance));
    hand.weights = None;
    assert_eq!(Weights::for_hand(&hand, &[]).unwrap(), Weights::default());
    assert!(Weights::for_hand(&hand, &[("nope".into(), 1.0)]).is_err());
}

#[test]
fn only_the_fitted_weights_give_a_probability_of_holding() {
    let w = Weights::default();
    let b = w.hold_intercept().expect("the defaults are fitted");
    assert_eq!(b, DEFAULT_HOLD_INTERCEPT);
    // Log-odds b + score: even odds at score -b, and e / (1 + e) one unit above.
    assert!((w.hold_probability(-b).unwrap() - 0.5).abs() < 1e-15);
    let e = std::f64::consts::E;
    assert!((w.hold_probability(1.0 - b).unwrap() - e / (1.0 + e)).abs() < 1e-12);
    // Any other weights rank without a calibration.
    assert_eq!(w.with_overrides(&[("load".into(), 3.0)]).unwrap().hold_probability(1.0), None);
    let mut hand = Hand::preset("generic").unwrap();
    hand.weights = Some(Weights { depth: 2.0, ..Weights::default() });
    assert_eq!(Weights::for_hand(&hand, &[]).unwrap().hold_intercept(), None);
}

#[test]
fn plan_leaves_out_the_grasps_unlikely_to_hold() {
    let hand = Hand::preset("generic").unwrap();
    let run = |density: f64, min_hold: f64| {
        let mesh = block(0.05, 0.05, 0.05);
        let mut analysis_options = AnalyzeOptions::new(hand.clone());
        analysis_options.settings.density = density;
        let a = analyze(&mesh, None, &analysis_options).unwrap();
        plan(&mesh, &a, &hand, &PlanOptions { min_hold, ..options(3) }, None).unwrap()
    };
    let (all, all_stats) = run(1000.0, 0.0);
    assert_eq!(all_stats.unlikely, 0);
    let b = DEFAULT_HOLD_INTERCEPT;
    for g in &all {
        let p = g.scores.p_hold.expect("the default weights");
        assert!((p - 1.0 / (1.0 + (-(b + g.scores.score)).exp())).abs() < 1e-12);
    }
    // A 5 cm cube of water in a 10 cm jaw: most grasps hold; those kept are exactly the ones at
    // least as likely as not, in the same order.
    let (kept, stats) = run(1000.0, DEFAULT_MIN_HOLD);
    let expected: Vec<f64> = all.iter().filter(|g| g.scores.p_hold.unwrap() >= 0.5).map(|g| g.scores.score).collect();
    assert!(!expected.is_empty());
    assert_eq!(kept.iter().map(|g| g.scores.score).collect::<Vec<_>>(), expected);
    assert_eq!(stats.unlikely, all.len() - kept.len());
    assert_eq!(stats.feasible, all_stats.feasible);
    // The same cube a thousand times denser (125 kg): no grip of this hand holds it.
    let (heavy, heavy_stats) = run(1.0e6, DEFAULT_MIN_HOLD);
    assert!(heavy.is_empty(), "{:?}", heavy.iter().map(|g| g.scores.p_hold).collect::<Vec<_>>());
    assert_eq!(heavy_stats.unlikely, heavy_stats.feasible - heavy_stats.repeats);
    assert!(heavy_stats.unlikely > 0);
}
