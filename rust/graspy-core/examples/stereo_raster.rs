//! Times the stereo contour of a mesh at one pose (the bench_stereo setting: 640 x 480,
//! f = 544, the NAO-like rig pitched 25 degrees) with and without the occlusion test.
//! `cargo run --release --example stereo_raster -- [MESH] [1|0 occlusion] [REPEATS] [SPACING px]`;
//! a SPACING of `inf` is seed 003's sparse contour, one point per edge at its midpoint.

use graspy_core::mesh::{LoadOptions, Mesh};
use graspy_core::stereo::camera::{rasterize_into, Camera, Contour, ContourMesh};
use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use std::time::Instant;

fn main() {
    let path = std::env::args().nth(1).unwrap_or_else(|| "objects/cup.obj".into());
    let mesh = Mesh::load(path.as_ref(), &LoadOptions::default()).expect("mesh");
    let v: Vec<[f64; 3]> = mesh.vertices().iter().map(|p| [p.x, p.y, p.z]).collect();
    let mut m = ContourMesh::new(v, mesh.triangles().to_vec(), Some(mesh.face_labels().to_vec()));
    let p = 25f64.to_radians();
    let z = Vector3::new(0.0, p.cos(), -p.sin());
    let x = Vector3::x();
    let y = z.cross(&x);
    let r = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z])));
    let camera = Camera {
        width: 640,
        height: 480,
        fx: 544.0,
        fy: 544.0,
        cx: 319.5,
        cy: 239.5,
        world_camera: Isometry3::from_parts(Translation3::new(-0.03, -0.45, 0.25), r),
    };
    let pose = Isometry3::translation(0.02, 0.03, 0.0);
    let spacing: f64 = std::env::args().nth(4).map_or(2.0, |a| a.parse().expect("spacing"));
    edges_only(&m);
    for hide in std::env::args().nth(2).map(|a| vec![a == "1"]).unwrap_or(vec![true, false]) {
        m.hide_occluded = hide;
        let mut best = f64::INFINITY;
        let mut c = Contour::default();
        for _ in 0..std::env::args().nth(3).map(|a| a.parse().unwrap()).unwrap_or(2000) {
            let t = Instant::now();
            rasterize_into(&m, &pose, &camera, spacing, &mut c);
            best = best.min(t.elapsed().as_secs_f64());
        }
        let n = c.points.len();
        println!("occlusion {hide}: {n} points, best {:.2} us", best * 1e6);
    }
}

#[allow(dead_code)]
fn edges_only(m: &ContourMesh) {
    let e = nalgebra::Point3::new(0.1, -0.4, 0.3);
    let mut best = f64::INFINITY;
    let mut n = 0;
    for _ in 0..5000 {
        let t = Instant::now();
        n = m.contour_edges(&e).len();
        best = best.min(t.elapsed().as_secs_f64());
    }
    println!("contour_edges: {n} edges, best {:.2} us", best * 1e6);
}
