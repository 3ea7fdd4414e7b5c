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
    assert_eq!(Rules::from_json("{}").unwrap(), Rules::default());
    let r = Rules::from_json(r#"{"tau": null, "gamma": {"weight": 2, "exponent": 2}}"#).unwrap();
    assert!(r.tau.is_none());
    assert_eq!(r.gamma.unwrap().weight, 2.0);
    assert_eq!(r.alpha.unwrap().0, ALPHA_CLOCKWISE);
    assert_eq!(Rules::default().gamma, Some(GAMMA));
    assert!(Rules::from_json(r#"{"gama": null}"#).is_err());
    assert!(Rules::from_json(r#"{"tau": {"weight": 1, "exponent": 0}}"#).is_err());
    assert!(Rules::from_json(r#"{"tau": {"weight": -1, "exponent": 1}}"#).is_err());
}
