//! The one closing model (quality::closing) and the pad-aware scores (quality::grasp) against
//! closed forms: a box taken by the pads on two faces, a box taken at its edge by the fingertips,
//! a cylinder taken through its axis and by a chord off it, and a cylinder beyond the fingertips.

mod common;

use common::*;
use graspy_core::hand::Hand;
use graspy_core::mesh::{LoadOptions, Mesh, Vector};
use graspy_core::plan::antipodal::pose_from_axes;
use graspy_core::plan::Weights;
use graspy_core::quality::closing::{close, open_hand_collides, CloseFailure, GraspPose, PAD_GIVE};
use graspy_core::quality::contact::WrenchModel;
use graspy_core::quality::grasp::{ObjectFrame, Scorer};

fn mesh_from(vertices: &[[f64; 3]], triangles: &[[usize; 3]]) -> Mesh {
    Mesh::from_arrays(
        "test",
        vertices.iter().map(|p| Vector::from_array(*p)).collect(),
        triangles.iter().map(|t| [t[0] as u32, t[1] as u32, t[2] as u32]).collect(),
        &LoadOptions::default(),
    )
    .unwrap()
}

/// A box of the given size centred on the origin.
fn centred_box(sx: f64, sy: f64, sz: f64) -> Mesh {
    let v: Vec<[f64; 3]> = box_vertices(sx, sy, sz).iter().map(|p| [p[0] - sx / 2.0, p[1] - sy / 2.0, p[2] - sz / 2.0]).collect();
    mesh_from(&v, &box_triangles())
}

/// A closed cylinder of radius r along z, from z = -h/2 to h/2, with n sides.
fn cylinder(r: f64, h: f64, n: usize) -> Mesh {
    let mut v = Vec::new();
    for k in 0..n {
        let t = std::f64::consts::TAU * k as f64 / n as f64;
        v.push([r * t.cos(), r * t.sin(), -h / 2.0]);
        v.push([r * t.cos(), r * t.sin(), h / 2.0]);
    }
    v.push([0.0, 0.0, -h / 2.0]);
    v.push([0.0, 0.0, h / 2.0]);
    let (bottom, top) = (2 * n, 2 * n + 1);
    let mut f = Vec::new();
    for k in 0..n {
        let (a, b) = (2 * k, 2 * ((k + 1) % n));
        f.push([a, b, b + 1]);
        f.push([a, b + 1, a + 1]);
        f.push([bottom, b, a]);
        f.push([top, a + 1, b + 1]);
    }
    mesh_from(&v, &f)
}

/// A counter-clockwise outline in the xy-plane extruded over z in [-2, 2] cm; its caps are fans
/// from the first vertex, which must see every other.
fn prism(outline: &[[f64; 2]]) -> Mesh {
    let n = outline.len();
    let mut vertices: Vec<[f64; 3]> = outline.iter().map(|p| [p[0], p[1], -0.02]).collect();
    vertices.extend(outline.iter().map(|p| [p[0], p[1], 0.02]));
    let mut triangles = Vec::new();
    for i in 1..n - 1 {
        triangles.push([n, n + i, n + i + 1]);
        triangles.push([0, i + 1, i]);
    }
    for i in 0..n {
        let j = (i + 1) % n;
        triangles.push([i, j, n + j]);
        triangles.push([i, n + j, n + i]);
    }
    mesh_from(&vertices, &triangles)
}

fn panda() -> Hand {
    Hand::preset("panda").unwrap()
}

fn scorer<'a>(mesh: &'a Mesh, hand: &'a Hand) -> Scorer<'a> {
    let (lo, hi) = mesh.bounds();
    Scorer {
        mesh,
        hand,
        frame: ObjectFrame {
            center_of_mass: [0.0, 0.0, 0.0],
            principal_axes: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            diagonal: (hi - lo).length(),
            mass: 0.1,
        },
        model: WrenchModel { center: [0.0, 0.0, 0.0], torque_radius: 0.05, edges: 8, torsion: hand.contact_torsion },
        mu: 0.5,
        weights: Weights::default(),
    }
}

/// A jaw approaching along -x (from +x) at `origin`, closing along y.
fn jaw(origin: [f64; 3], opening: f64) -> GraspPose {
    GraspPose { pose: pose_from_axes(origin, [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]), opening, spread: 0.0, press: false }
}

#[test]
fn a_box_held_by_the_pads_touches_their_centres_over_the_whole_overlap() {
    // A 4 cm cube; the pads' centres on its y faces, the 2 cm wide fingers reaching 1 cm past
    // the pads' centres towards -x (their tips), inside the cube's extent.
    let mesh = centred_box(0.04, 0.04, 0.04);
    let hand = panda();
    let g = jaw([0.0, 0.0, 0.0], 0.08);
    let contacts = close(&mesh, &hand, &g).unwrap();
    assert_eq!(contacts.len(), 2);
    let w = hand.finger_width;
    for c in &contacts {
        // Each finger travels from y = 4 cm to the face at 2 cm.
        assert!((c.travel - 0.02).abs() < 1e-9, "{}", c.travel);
        assert!((c.point[1].abs() - 0.02).abs() < 1e-12);
        assert!(!c.on_edge);
        // The face covers the finger from its tip (x = -1 cm, inside the cube) back to the
        // cube's far side (x = +2 cm): 3 cm of the 5.4 cm finger, the whole 2 cm width. The
        // patch's centroid lies 0.5 cm behind the pad's centre, on the centre line.
        assert!((c.patch_area - 0.03 * w).abs() < 0.1 * 0.03 * w, "{}", c.patch_area);
        assert!((c.point[0] - 0.005).abs() < 2.5e-3, "{:?}", c.point);
        assert!(c.point[2].abs() < 1e-9);
        assert!((c.pad_position[0] + 0.005).abs() < 2.5e-3 && c.pad_position[1].abs() < 1e-9, "{:?}", c.pad_position);
    }
    let s = scorer(&mesh, &hand).scores(&g, &contacts);
    assert!(s.force_closure && s.edge_contacts == 0);
    assert!(s.contact_patch > 0.99, "{}", s.contact_patch);
    // The cube's middle along the approach is at x = 0, the pads' centre: 1 cm behind the tips.
    assert!((s.depth - 0.5 * w).abs() < 1e-9, "{}", s.depth);
}

#[test]
fn a_box_taken_at_its_edge_by_the_fingertips_is_an_edge_contact_and_ranks_below_the_pads() {
    // The 4 cm cube turned 45 degrees about z: its cross-section is a diamond with corners at
    // x = 0, y = +-2.83 cm. With the pads' centres at x = 1.5 cm the fingertips (1 cm nearer
    // along the approach, -x) stop at x = 0.5 cm, short of the corners: each finger's tip edge
    // meets a face of the cube turned 45 degrees from the pad.
    let mesh = centred_box(0.04, 0.04, 0.04);
    let turned = {
        let (s, c) = std::f64::consts::FRAC_PI_4.sin_cos();
        let v: Vec<[f64; 3]> = mesh.vertices().iter().map(|p| [c * p.x - s * p.y, s * p.x + c * p.y, p.z]).collect();
        mesh_from(&v, &mesh.triangles().iter().map(|t| [t[0] as usize, t[1] as usize, t[2] as usize]).collect::<Vec<_>>())
    };
    let hand = panda();
    let w = hand.finger_width;
    let at_edge = jaw([0.015, 0.0, 0.0], 0.08);
    let contacts = close(&turned, &hand, &at_edge).unwrap();
    for c in &contacts {
        assert!(c.on_edge, "{c:?}");
        // On the tip's edge, x = +w/2 from the pad's centre, where the tilted face is nearest.
        assert!((c.pad_position[0] - 0.5 * w).abs() < 1e-9, "{:?}", c.pad_position);
        assert!((c.point[0] - 0.005).abs() < 1e-9 && (c.point[1].abs() - (0.02 * 2f64.sqrt() - 0.005)).abs() < 1e-9, "{:?}", c.point);
    }
    let s_edge = scorer(&turned, &hand).scores(&at_edge, &contacts);
    assert_eq!(s_edge.edge_contacts, 2);
    assert!((s_edge.pad_offset - 1.0).abs() < 1e-9);
    // Edge contacts resist no torsion: two of them are never in force closure.
    assert!(!s_edge.force_closure);
    // The same hand on the unturned cube's faces, by the pads, ranks far above.
    let pads = jaw([0.0, 0.0, 0.0], 0.08);
    let s_pads = scorer(&mesh, &hand).scores(&pads, &close(&mesh, &hand, &pads).unwrap());
    assert!(s_pads.score > s_edge.score + 1.0, "pads {} edge {}", s_pads.score, s_edge.score);
}

#[test]
fn a_cylinder_through_its_axis_beats_a_chord_off_it_at_the_fingertips() {
    // A cylinder of radius 3 cm standing along z; the jaw approaches along -x and closes along y.
    let r = 0.03;
    let mesh = cylinder(r, 0.1, 96);
    let hand = panda();
    let w = hand.finger_width;
    let sc = scorer(&mesh, &hand);
    let through = jaw([0.0, 0.0, 0.0], 0.08);
    let c = close(&mesh, &hand, &through).unwrap();
    for k in &c {
        // The flat pads touch the side at x = 0, on their centre lines: not an edge contact.
        assert!(k.pad_position[0].abs() < 1e-3 && k.pad_position[1].abs() < 1e-9, "{:?}", k.pad_position);
        assert!(!k.on_edge);
        // The patch within the pad's give g: a band |x| <= sqrt(2 r g) across the axis (cut at
        // the tip, x = -1 cm), the pad's whole width along it.
        let band = (2.0 * r * PAD_GIVE * w).sqrt();
        let area = (band + band.min(0.5 * w)) * w;
        assert!((k.patch_area - area).abs() < 0.15 * area, "{} vs {area}", k.patch_area);
    }
    let s_through = sc.scores(&through, &c);
    assert!(s_through.force_closure && s_through.pad_offset < 0.1);
    // The cylinder's middle along the approach is its axis, at the pads' centres.
    assert!((s_through.depth - 0.5 * w).abs() < 1e-9, "{}", s_through.depth);
    // Pads' centres 2 cm beyond the axis: the tips stop 1 cm from it, and each tip's edge meets
    // the side where it has turned asin(1/3) = 19.5 degrees: a chord 1 cm off the axis.
    let off = jaw([0.02, 0.0, 0.0], 0.08);
    let o = close(&mesh, &hand, &off).unwrap();
    for k in &o {
        assert!(k.on_edge, "{k:?}");
        // The patch is the tip's first row of cells (within the give where the side falls away).
        assert!(k.point[0] >= 0.01 && k.point[0] < 0.01 + 0.25 * w, "{:?}", k.point);
    }
    let s_off = sc.scores(&off, &o);
    // Its axis lies 1 cm beyond the tips: depth -1 cm.
    assert!((s_off.depth - (0.5 * w - 0.02)).abs() < 1e-9, "{}", s_off.depth);
    // The tip's edge meets the side along a line (the patch's support points run along the axis), so
    // the chord can be in force closure, but with far less margin than the pads through the axis.
    assert!(s_off.epsilon < 0.2 * s_through.epsilon, "through {} off {}", s_through.epsilon, s_off.epsilon);
    assert!(s_through.score > s_off.score + 1.0, "through {} off {}", s_through.score, s_off.score);
}

#[test]
fn a_hand_in_the_air_misses_and_an_open_hand_through_the_object_collides() {
    let mesh = centred_box(0.04, 0.04, 0.04);
    let hand = panda();
    let away = jaw([0.5, 0.0, 0.0], 0.08);
    assert_eq!(close(&mesh, &hand, &away).unwrap_err(), CloseFailure::Missed);
    assert!(!open_hand_collides(&mesh, &hand, &away));
    // Opened only 3 cm around a 4 cm cube: the fingers start inside it.
    let squeezed = jaw([0.0, 0.0, 0.0], 0.03);
    assert!(open_hand_collides(&mesh, &hand, &squeezed));
    assert!(!open_hand_collides(&mesh, &hand, &jaw([0.0, 0.0, 0.0], 0.08)));
}

#[test]
fn robust_quality_is_the_nominal_without_noise_and_ranks_the_axis_above_the_chord() {
    use graspy_core::quality::robust::{robust_many, robust_quality, RobustNoise};
    let mesh = cylinder(0.03, 0.1, 96);
    let hand = panda();
    let sc = scorer(&mesh, &hand);
    let through = jaw([0.0, 0.0, 0.0], 0.08);
    let off = jaw([0.02, 0.0, 0.0], 0.08);
    // No noise: every sample is the nominal grasp.
    let still = RobustNoise { samples: 5, translation: 0.0, rotation: 0.0, friction: 0.0, center_of_mass: 0.0, seed: 1 };
    let nominal = sc.scores(&through, &close(&mesh, &hand, &through).unwrap());
    let q = robust_quality(&sc, &through, 0, &still);
    assert_eq!(q.probability_force_closure, 1.0);
    assert!((q.mean_epsilon - nominal.epsilon).abs() < 1e-15 && (q.epsilon_p10 - nominal.epsilon).abs() < 1e-15);
    // With noise: the grasp through the axis stays in force closure far more often than the chord
    // 1 cm off it at the fingertips, whose edge contacts resist no torsion (only their line's extent
    // does), and with more margin.
    let noise = RobustNoise { samples: 64, ..RobustNoise::default() };
    let both = robust_many(&sc, &[through, off], &noise).unwrap();
    assert!(both[0].probability_force_closure > 0.9, "{:?}", both[0]);
    assert!(both[1].probability_force_closure < both[0].probability_force_closure - 0.3, "{:?}", both);
    assert!(both[1].mean_epsilon < 0.2 * both[0].mean_epsilon, "{:?}", both);
    // Seeded per grasp: the same answer alone, in a batch, and run after run.
    assert_eq!(robust_quality(&sc, &off, 1, &noise), both[1]);
    assert_eq!(robust_many(&sc, &[through, off], &noise).unwrap(), both);
}

/// Eight contacts in two groups on a box's opposite faces, coplanar within each group with one
/// normal each, the wrench set on which the hull used to keep a facet that does not support it
/// (epsilon 0.276). The reference is qhull's, through scipy (tests/quality_reference.py, same
/// wrenches: k = 8, torsion 0.003 m, torque radius 0.0433 m): 0.282070454464406.
#[test]
fn coplanar_pad_support_points_give_qhulls_epsilon() {
    use graspy_core::quality::contact::{primitive_wrenches, Contact};
    use graspy_core::quality::metrics::wrench_space_quality;
    let points = [
        [0.025, 0.006883010078327364, 0.012102616705012394],
        [0.025, 0.020766103133382775, 0.006351656203547925],
        [0.025, 0.02193903593427648, 0.048377517506638434],
        [0.025, 0.024684730387301314, 0.04192616807261369],
        [-0.025, 0.0038843519476993776, 0.012721611932875403],
        [-0.025, 0.01776744500275479, 0.006970651431410933],
        [-0.025, 0.018940377803648493, 0.04899651273450144],
        [-0.025, 0.023568075488666965, 0.04707952590067995],
    ];
    let contacts: Vec<Contact> = points
        .iter()
        .map(|&p| Contact { point: p, normal: [if p[0] > 0.0 { -1.0 } else { 1.0 }, 0.0, 0.0], tangent: None, mu: 0.5, torsion: None })
        .collect();
    let model = WrenchModel { center: [0.0, 0.0, 0.025], torque_radius: 0.04330127018922194, edges: 8, torsion: 0.003 };
    let q = wrench_space_quality(&primitive_wrenches(&contacts, &model));
    assert!(q.force_closure);
    assert!((q.epsilon - 0.282070454464406).abs() < 1e-9, "epsilon {}", q.epsilon);
}

/// A parallel jaw's contacts sit over the overlap of its two patches. An L-shaped wall 2 cm
/// thick: its +y face spans x in [-2, 2] cm, its -y face only x in [0, 2] cm (a step at y = 0
/// covers the rest). The jaw's fingers cover x from -1 cm (their tips) back past the wall: the
/// +y pad presses over x in [-1, 2] cm, the -y pad over [0, 2] cm, and the object is squeezed
/// only where both press. Each contact is the centroid of the cells both patches share: the
/// two lie on one line along the closing axis, while the +y patch's own centroid is 5 mm nearer
/// the tips.
#[test]
fn a_parallel_jaws_contacts_sit_over_the_overlap_of_its_patches() {
    use graspy_core::plan::geometry::hand_boxes_at;
    use graspy_core::quality::closing::{close_finger, open_hand};
    // The L, counter-clockwise from its reflex corner, which sees every other vertex.
    let mesh = prism(&[[0.0, 0.0], [0.0, -0.01], [0.02, -0.01], [0.02, 0.01], [-0.02, 0.01], [-0.02, 0.0]]);
    let hand = panda();
    let grasp = jaw([0.0, 0.0, 0.0], 0.08);
    let contacts = close(&mesh, &hand, &grasp).unwrap();
    let (upper, lower) = (contacts[0].point, contacts[1].point);
    assert!((upper[1] - 0.01).abs() < 1e-12 && (lower[1] + 0.01).abs() < 1e-12, "{upper:?} {lower:?}");
    assert!((upper[0] - lower[0]).abs() < 1e-12 && (upper[2] - lower[2]).abs() < 1e-12, "{upper:?} {lower:?}");
    assert!(lower[0] > 0.0 && lower[0] < 0.02);
    // Patches are what each pad presses, overlap or not: 3 cm and 2 cm of the pad's length.
    let w = hand.finger_width;
    assert!((contacts[0].patch_area - 0.03 * w).abs() < 0.2 * 0.03 * w, "{}", contacts[0].patch_area);
    assert!((contacts[1].patch_area - 0.02 * w).abs() < 0.2 * 0.02 * w, "{}", contacts[1].patch_area);
    // The +y finger alone: its whole patch's centroid, nearer the tips.
    let (placements, _) = open_hand(&hand, &grasp);
    let boxes = hand_boxes_at(&hand, &placements, &[0.0, 0.0]);
    let alone = close_finger(&mesh, &hand, &grasp.pose, &placements[0], &boxes[0], grasp.opening).unwrap();
    assert!(alone.point[0] < upper[0] - 0.003, "{:?} vs {upper:?}", alone.point);
    let s = scorer(&mesh, &hand).scores(&grasp, &contacts);
    assert!(s.force_closure && s.squeeze_angle < 1e-9, "{s:?}");
}

#[test]
fn robust_qualities_check_their_arguments_and_score_about_the_torque_origin() {
    use graspy_core::quality::robust::{robust_many, robust_qualities, RobustNoise};
    let mesh = cylinder(0.03, 0.1, 48);
    let hand = panda();
    let grasps = [jaw([0.0, 0.0, 0.0], 0.08), jaw([0.02, 0.0, 0.0], 0.08)];
    let noise = RobustNoise { samples: 8, ..RobustNoise::default() };
    let model = WrenchModel { center: [0.0, 0.0, 0.0], torque_radius: 0.05, edges: 8, torsion: hand.contact_torsion };
    // The same as a scorer whose centre of mass is the torque origin, with no load to weigh.
    let mut sc = scorer(&mesh, &hand);
    sc.frame.mass = 0.0;
    assert_eq!(robust_qualities(&mesh, &hand, &grasps, model, 0.5, &noise).unwrap(), robust_many(&sc, &grasps, &noise).unwrap());
    let message = |model: WrenchModel, mu: f64, noise: &RobustNoise| {
        robust_qualities(&mesh, &hand, &grasps, model, mu, noise).unwrap_err().to_string()
    };
    assert_eq!(message(model, -0.5, &noise), "mu must be finite and >= 0, got -0.5");
    assert_eq!(message(WrenchModel { edges: 2, ..model }, 0.5, &noise), "the friction pyramid needs at least 3 edges, got 2");
    // The model is checked first, then the noise, then mu.
    assert!(message(WrenchModel { edges: 2, ..model }, -0.5, &noise).contains("3 edges"));
    assert!(robust_qualities(&mesh, &hand, &grasps, model, 0.5, &RobustNoise { samples: 0, ..noise }).is_err());
}

/// A wedge between a parallel jaw's pads settles flush (closing module, step 3): a wall 4.5 cm
/// along the approach whose faces slant by 10 degrees in opposite senses (a parallelogram, 8 mm
/// thick), so that the +y pad meets only its far end and the -y pad only its near end. The two
/// patches share no cell; the contacts are where the closing axis midway between them meets
/// the faces, one opposite the other, and the squeeze is in force closure (each face's normal
/// 10 degrees off the axis, inside mu = 0.5's 26.6-degree cone). Each patch's own centroid
/// would leave a line 66 degrees off the axis, outside both cones.
#[test]
fn a_wedge_between_the_jaws_is_held_along_the_closing_axis_midway_between_its_patches() {
    let mesh = prism(&[[-0.005, -0.008], [0.04, 0.0], [0.04, 0.008], [-0.005, 0.0]]);
    let hand = panda();
    let grasp = jaw([0.0, 0.0, 0.0], 0.08);
    let contacts = close(&mesh, &hand, &grasp).unwrap();
    let (upper, lower) = (contacts[0].point, contacts[1].point);
    let slope = 0.008 / 0.045;
    // On the faces: y = slope (x + 0.005) above, that minus 8 mm below.
    assert!((upper[1] - slope * (upper[0] + 0.005)).abs() < 1e-9, "{upper:?}");
    assert!((lower[1] - (slope * (lower[0] + 0.005) - 0.008)).abs() < 1e-9, "{lower:?}");
    // One opposite the other, between the two ends the pads first touched.
    assert!((upper[0] - lower[0]).abs() < 1e-9 && (upper[2] - lower[2]).abs() < 1e-9, "{upper:?} {lower:?}");
    assert!(upper[0] > 0.008 && upper[0] < 0.028, "{upper:?}");
    assert!(contacts.iter().all(|c| !c.on_edge && c.patch_area > 0.0));
    let s = scorer(&mesh, &hand).scores(&grasp, &contacts);
    assert!(s.force_closure && s.epsilon > 0.0, "{s:?}");
}
