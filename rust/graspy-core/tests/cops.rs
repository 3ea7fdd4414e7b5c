//! Seed 001's contours from meshes and files: cross-sections against closed forms, rule
//! descriptions.

mod common;

use common::*;
use graspy_core::cops::contour::area_centroid;
use graspy_core::cops::{mesh_section, prepare, Rules, ALPHA_CLOCKWISE, GAMMA};
use graspy_core::mesh::{LoadOptions, Mesh, Vector};

fn mesh_from(vertices: &[[f64; 3]], triangles: &[[usize; 3]]) -> Mesh {
    Mesh::from_arrays(
        "test",
        vertices.iter().map(|p| Vector::from_array(*p)).collect(),
        triangles.iter().map(|t| [t[0] as u32, t[1] as u32, t[2] as u32]).collect(),
        &LoadOptions::default(),
    )
    .unwrap()
}

#[test]
fn a_box_cut_at_mid_height_is_its_footprint() {
    let mesh = mesh_from(&box_vertices(0.04, 0.02, 0.01), &box_triangles());
    let s = mesh_section(&mesh, [0.0, 0.0, 1.0], 0.5).unwrap();
    assert_eq!(s.loops, 1);
    let (area, centre) = area_centroid(&s.points);
    assert!((area - 0.04 * 0.02).abs() < 1e-15, "{area}");
    assert!((centre[0] - 0.02).abs() < 1e-15 && (centre[1] - 0.01).abs() < 1e-15);
    assert!((s.cut - 0.005).abs() < 1e-15 && s.base == 0.0 && s.top == 0.01);
    // Every point on the footprint's boundary, and the first on the +x side (the ray from the
    // barycenter along +u).
    for p in &s.points {
        let on_x = p[0].abs() < 1e-15 || (p[0] - 0.04).abs() < 1e-15;
        let on_y = p[1].abs() < 1e-15 || (p[1] - 0.02).abs() < 1e-15;
        assert!(on_x || on_y, "{p:?}");
    }
    assert!((s.points[0][0] - 0.04).abs() < 1e-15);
}

#[test]
fn a_tilted_support_normal_cuts_across_it() {
    // Standing the same box on its 0.04 x 0.01 face: the cut is 0.04 x 0.01.
    let mesh = mesh_from(&box_vertices(0.04, 0.02, 0.01), &box_triangles());
    let s = mesh_section(&mesh, [0.0, 1.0, 0.0], 0.5).unwrap();
    let (area, _) = area_centroid(&s.points);
    assert!((area - 0.04 * 0.01).abs() < 1e-15, "{area}");
}

#[test]
fn a_contour_given_clockwise_is_reversed_and_keeps_its_first_point() {
    let clockwise = vec![[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]];
    let p = prepare(&clockwise, 0, None).unwrap();
    assert!(p.reversed);
    assert_eq!(p.contour.points, vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
    assert_eq!(p.area, 1.0);
    assert_eq!(p.barycenter, [0.5, 0.5]);
    // Normals given must point inside.
    let inward = vec![[0.7, 0.7], [-0.7, 0.7], [-0.7, -0.7], [0.7, -0.7]];
    assert!(prepare(&p.contour.points, 0, Some(&inward)).is_ok());
    let outward: Vec<[f64; 2]> = inward.iter().map(|n| [-n[0], -n[1]]).collect();
    assert!(prepare(&p.contour.points, 0, Some(&outward)).unwrap_err().contains("out of the contour"));
    assert!(prepare(&p.contour.points, 10, Some(&inward)).is_err());
}

#[test]
fn rules_parse_with_defaults_overrides_and_switches() {
    use serde_json::json;
    assert_eq!(Rules::from_value(json!({})).unwrap(), Rules::default());
    let r = Rules::from_value(json!({"tau": null, "gamma": {"weight": 2, "exponent": 2}})).unwrap();
    assert!(r.tau.is_none());
    assert_eq!(r.gamma.unwrap().weight, 2.0);
    assert_eq!(r.alpha.unwrap().0, ALPHA_CLOCKWISE);
    assert_eq!(Rules::default().gamma, Some(GAMMA));
    assert!(Rules::from_value(json!({"gama": null})).unwrap_err().to_string().starts_with("rules: 'gama': unknown field"));
    let e = Rules::from_value(json!({"tau": {"weight": 1, "exponent": 2, "wieght": 3}})).unwrap_err().to_string();
    assert!(e.starts_with("rules: 'tau': unknown field `wieght`"), "{e}");
    assert!(Rules::from_value(json!({"tau": {"weight": "1", "exponent": 2}}))
        .unwrap_err()
        .to_string()
        .starts_with("rules: 'tau': invalid type"));
    assert!(Rules::from_value(json!({"tau": {"weight": 1, "exponent": 0}})).is_err());
    assert!(Rules::from_value(json!({"tau": {"weight": -1, "exponent": 1}})).is_err());
    assert!(Rules::from_value(json!("all")).is_err());
}

#[test]
fn rules_round_trip_through_their_value() {
    let d = Rules::default();
    for rules in [d, Rules { alpha: None, ..d }, Rules { gamma: None, tau: None, lambda: None, ..d }] {
        assert_eq!(Rules::from_value(rules.to_value()).unwrap(), rules);
    }
}

/// Boxes [x0, x0 + sx] x [0, sy] x [z0, z0 + sz] in one mesh.
fn boxes(specs: &[(f64, f64, f64, f64, f64)]) -> Mesh {
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for &(x0, z0, sx, sy, sz) in specs {
        let base = vertices.len();
        vertices.extend(box_vertices(sx, sy, sz).into_iter().map(|p| [p[0] + x0, p[1], p[2] + z0]));
        triangles.extend(box_triangles().into_iter().map(|t| [t[0] + base, t[1] + base, t[2] + base]));
    }
    mesh_from(&vertices, &triangles)
}

#[test]
fn a_section_in_separate_pieces_is_refused() {
    use graspy_core::cops::grasp_section;
    // Two blocks side by side: every height cuts two loops, neither around the object.
    let mesh = boxes(&[(0.0, 0.0, 0.04, 0.02, 0.01), (0.06, 0.0, 0.04, 0.02, 0.01)]);
    let error = mesh_section(&mesh, [0.0, 0.0, 1.0], 0.5).unwrap_err().to_string();
    assert!(error.contains("not one simple closed loop around the object") && error.contains("2 separate pieces"), "{error}");
    let error = grasp_section(&mesh, [0.0, 0.0, 1.0]).unwrap_err().to_string();
    assert!(error.contains("no cross-section between 20 % and 80 %") && error.contains("2 separate pieces"), "{error}");
    assert_eq!(error.lines().count(), 1);
}

#[test]
fn a_section_in_pieces_at_mid_height_is_cut_again_lower() {
    use graspy_core::cops::grasp_section;
    // A block 1 cm high and a thin slab beside it at mid-height only: mid-height cuts both,
    // 40 % of the height the block alone.
    let mesh = boxes(&[(0.0, 0.0, 0.04, 0.02, 0.01), (0.06, 0.0045, 0.04, 0.02, 0.001)]);
    let s = grasp_section(&mesh, [0.0, 0.0, 1.0]).unwrap();
    assert_eq!(s.fraction, 0.4);
    assert!(s.recut.as_deref().is_some_and(|r| r.contains("2 separate pieces")), "{:?}", s.recut);
    assert!((area_centroid(&s.points).0 - 0.04 * 0.02).abs() < 1e-15);
    // A ring's hole inside its outer loop is kept out, not refused.
    let plain = boxes(&[(0.0, 0.0, 0.04, 0.02, 0.01)]);
    let s = grasp_section(&plain, [0.0, 0.0, 1.0]).unwrap();
    assert!(s.recut.is_none() && s.fraction == 0.5);
}

#[test]
fn a_zig_zag_or_self_crossing_loop_is_not_a_contour() {
    use graspy_core::cops::section_outer_loop;
    // A thin wall's loop going down and back up: a comb of teeth 1 mm wide and 10 cm long under
    // a 1 mm spine, which encloses a ninth of its hull.
    let mut comb = Vec::new();
    for k in 0..10 {
        let x = k as f64 * 0.01;
        comb.extend([[x, 0.0], [x + 0.001, 0.0], [x + 0.001, 0.1], [x + 0.01, 0.1]]);
    }
    comb.extend([[0.1, 0.101], [0.0, 0.101]]);
    let error = section_outer_loop(&[comb], 0.1).unwrap_err();
    assert!(error.contains("% of its convex hull"), "{error}");
    let bow_tie = vec![[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]];
    let error = section_outer_loop(&[bow_tie], 1.0).unwrap_err();
    assert!(error.contains("not a simple polygon") && error.contains("crosses itself"), "{error}");
    let square = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let hole = vec![[0.4, 0.4], [0.4, 0.6], [0.6, 0.6], [0.6, 0.4]];
    assert_eq!(section_outer_loop(&[hole, square], 1.0), Ok(1));
}
