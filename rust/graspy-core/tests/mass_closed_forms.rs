// Index loops over the inertia tensor read as the closed forms are written.
#![allow(clippy::needless_range_loop)]

//! Mass properties of exact solids against their closed forms.

mod common;

use common::*;
use graspy_core::mass::mass_properties;
use graspy_core::mesh::{LoadOptions, Mesh, Vector};
use graspy_core::principal::principal_frame;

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
fn box_matches_closed_form() {
    let (a, b, c, rho) = (0.3, 0.2, 0.1, 750.0);
    let mesh = mesh_from(&box_vertices(a, b, c), &box_triangles());
    let (p, _) = mass_properties(&mesh, rho).unwrap();
    let m = rho * a * b * c;
    assert!((p.mass - m).abs() < 1e-12 * m);
    for (k, half) in [a / 2.0, b / 2.0, c / 2.0].iter().enumerate() {
        assert!((p.center_of_mass[k] - half).abs() < 1e-15);
    }
    let expected = [m * (b * b + c * c) / 12.0, m * (a * a + c * c) / 12.0, m * (a * a + b * b) / 12.0];
    for k in 0..3 {
        assert!((p.inertia[k][k] - expected[k]).abs() < 1e-12 * expected[k], "{k}: {:?}", p.inertia);
        for j in 0..3 {
            if j != k {
                assert!(p.inertia[k][j].abs() < 1e-15);
            }
        }
    }
    let frame = principal_frame(mesh.vertices(), &p.inertia);
    assert_eq!(frame.degenerate_moments, 1);
    for (got, want) in frame.extents.iter().zip([a, b, c]) {
        assert!((got - want).abs() < 1e-12);
    }
}

/// A square bar has two equal principal moments; its extents must still be the box's sides
/// whatever the bar's orientation about its long axis.
#[test]
fn square_bar_extents_do_not_depend_on_rotation() {
    let base = box_vertices(0.3, 0.04, 0.04);
    for angle in [0.0f64, 0.3, std::f64::consts::FRAC_PI_4, 1.2] {
        let (s, c) = angle.sin_cos();
        let rotated: Vec<[f64; 3]> = base.iter().map(|p| [p[0], c * p[1] - s * p[2], s * p[1] + c * p[2]]).collect();
        let mesh = mesh_from(&rotated, &box_triangles());
        let (p, _) = mass_properties(&mesh, 1.0).unwrap();
        let frame = principal_frame(mesh.vertices(), &p.inertia);
        assert_eq!(frame.degenerate_moments, 2);
        assert!((frame.extents[0] - 0.3).abs() < 1e-12);
        assert!((frame.extents[1] - 0.04).abs() < 1e-9, "{angle}: {:?}", frame.extents);
        assert!((frame.extents[2] - 0.04).abs() < 1e-9, "{angle}: {:?}", frame.extents);
    }
}

/// A cube: all three moments equal; the smallest box is the cube itself in any pose.
#[test]
fn cube_extents_in_a_tilted_pose() {
    let (s1, c1) = 0.4f64.sin_cos();
    let (s2, c2) = 0.9f64.sin_cos();
    let rotated: Vec<[f64; 3]> = box_vertices(0.05, 0.05, 0.05)
        .iter()
        .map(|p| {
            let q = [c1 * p[0] - s1 * p[1], s1 * p[0] + c1 * p[1], p[2]];
            [q[0], c2 * q[1] - s2 * q[2], s2 * q[1] + c2 * q[2]]
        })
        .collect();
    let mesh = mesh_from(&rotated, &box_triangles());
    let (p, _) = mass_properties(&mesh, 1.0).unwrap();
    let frame = principal_frame(mesh.vertices(), &p.inertia);
    assert_eq!(frame.degenerate_moments, 3);
    for e in frame.extents {
        assert!((e - 0.05).abs() < 1e-9, "{:?}", frame.extents);
    }
}
