//! The peers' default torque radii (`Convention::default_torque_radius`) on a box placed off the
//! origin, where the three definitions differ.

mod common;

use common::*;
use graspy_core::mesh::{LoadOptions, Mesh, Vector};
use graspy_core::quality::convention::{simox_default_torque_radius, Convention};

#[test]
fn each_convention_takes_its_own_torque_radius() {
    // A 0.2 x 0.1 x 0.04 box with its low corner at (1, 2, 3).
    let (sx, sy, sz) = (0.2, 0.1, 0.04);
    let v: Vec<Vector> = box_vertices(sx, sy, sz).iter().map(|p| Vector::new(p[0] + 1.0, p[1] + 2.0, p[2] + 3.0)).collect();
    let t = box_triangles().iter().map(|t| [t[0] as u32, t[1] as u32, t[2] as u32]).collect();
    let mesh = Mesh::from_arrays("box", v, t, &LoadOptions::default()).unwrap();
    let center = [1.1, 2.05, 3.02];
    let corner = ((sx / 2.0f64).powi(2) + (sy / 2.0f64).powi(2) + (sz / 2.0f64).powi(2)).sqrt();
    let close = |a: f64, b: f64| (a - b).abs() < 1e-12;
    // graspy and GraspIt!: the farthest vertex from the centre, a corner.
    assert!(close(Convention::Graspy.default_torque_radius(&mesh, center), corner));
    assert!(close(Convention::GraspIt.default_torque_radius(&mesh, center), corner));
    // Dex-Net: the median coordinate of the box's maximum corner (1.2, 2.1, 3.04).
    assert!(close(Convention::DexNet.default_torque_radius(&mesh, center), 2.1));
    // Simox: half the largest side, whatever the centre.
    assert!(close(Convention::Simox.default_torque_radius(&mesh, center), 0.1));
    assert!(close(Convention::Simox.default_torque_radius(&mesh, [0.0; 3]), 0.1));
    assert_eq!(simox_default_torque_radius([0.0, 0.0, 0.0], [1.0, 3.0, 2.0]), 1.5);
}
