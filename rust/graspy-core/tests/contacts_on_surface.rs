//! Contacts farther than the tolerance from the mesh are flagged (issue "Honest answers").

mod common;

use common::*;
use graspy_core::mesh::{LoadOptions, Mesh, Vector};

#[test]
fn contacts_off_the_surface_are_measured_per_grasp() {
    let mesh = Mesh::from_arrays(
        "cube",
        box_vertices(0.05, 0.05, 0.05).into_iter().map(Vector::from_array).collect(),
        box_triangles().into_iter().map(|t| [t[0] as u32, t[1] as u32, t[2] as u32]).collect(),
        &LoadOptions::default(),
    )
    .unwrap();
    // 1 % of the 8.7 cm diagonal is under 1 mm: the tolerance is 1 mm.
    assert_eq!(mesh.contact_tolerance(), 1e-3);
    let on = [[0.0, 0.025, 0.025], [0.05, 0.025, 0.025]];
    let near = [[-0.0005, 0.025, 0.025], [0.05, 0.01, 0.03]];
    let far = [[10.0, 0.025, 0.025], [0.05, 0.025, 0.025]];
    let lost = [[45_000.0, 0.0, 0.0], [f64::NAN, 0.0, 0.0]];
    let points: Vec<[f64; 3]> = [on, near, far, lost].concat();
    let d = mesh.contact_distances(&points, 2).unwrap();
    assert!(d[0] < 1e-15 && (d[1] - 0.0005).abs() < 1e-12, "{d:?}");
    assert!((d[2] - 9.95).abs() < 1e-12 && d[3] == f64::INFINITY, "{d:?}");
    let flags: Vec<bool> = d.iter().map(|&x| x <= mesh.contact_tolerance()).collect();
    assert_eq!(flags, [true, true, false, false]);
    assert!(mesh.contact_distances(&points, 3).is_err());
}
