//! The stereo detector on a synthetic scene (notes/stereo-cns.md section 6.1): a labelled
//! cylinder ("mug body") in front of a parallel pair over moderate clutter.

use graspy_core::stereo::camera::{rasterize, Camera, ContourMesh};
use graspy_core::stereo::profile::profile;
use graspy_core::stereo::render::{render, Background};
use graspy_core::stereo::search::{detect, refine, Depths, Detection, Params, Scene, Symmetry, VERIFIED};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

fn cylinder(r: f64, h: f64, segments: usize) -> ContourMesh {
    let mut v = Vec::new();
    for k in 0..segments {
        let t = 2.0 * std::f64::consts::PI * k as f64 / segments as f64;
        v.push([r * t.cos(), r * t.sin(), 0.0]);
        v.push([r * t.cos(), r * t.sin(), h]);
    }
    let (bottom, top) = (v.len() as u32, v.len() as u32 + 1);
    v.push([0.0, 0.0, 0.0]);
    v.push([0.0, 0.0, h]);
    let mut tris = Vec::new();
    let mut labels = Vec::new();
    for k in 0..segments as u32 {
        let n = segments as u32;
        let (a0, a1, b0, b1) = (2 * k, 2 * k + 1, 2 * ((k + 1) % n), 2 * ((k + 1) % n) + 1);
        tris.push([a0, b0, b1]);
        tris.push([a0, b1, a1]);
        labels.extend([0, 0]);
        tris.push([bottom, b0, a0]);
        labels.push(1);
        tris.push([top, a1, b1]);
        labels.push(2);
    }
    ContourMesh::new(v, tris, Some(labels))
}

fn cameras() -> Vec<Camera> {
    // Looking along +y of the world, pitched down 25 degrees, baseline 6 cm.
    let pitch = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -std::f64::consts::FRAC_PI_2 - 25f64.to_radians());
    [-0.03, 0.03]
        .iter()
        .map(|&x| {
            let centre = Vector3::new(x, -0.45, 0.25);
            Camera {
                width: 320,
                height: 240,
                fx: 272.0,
                fy: 272.0,
                cx: 159.5,
                cy: 119.5,
                world_camera: Isometry3::from_parts(Translation3::from(centre), pitch),
            }
        })
        .collect()
}

#[test]
fn the_true_pose_peaks_and_refinement_converges() {
    let mesh = cylinder(0.04, 0.10, 32);
    let cams = cameras();
    let truth = Isometry3::translation(0.02, 0.0, 0.0);
    let bg = Background::new(&cams[0], 1.2, (8, 4, 3), 7);
    let images: Vec<Vec<f32>> = cams
        .iter()
        .enumerate()
        .map(|(k, c)| render(c, Some((&mesh, &truth)), &bg, 3.0, 11 + k as u64).into_iter().map(f32::from).collect())
        .collect();
    let scene = Scene::new(&cams, &images, 10.0, 0);
    let params = Params { symmetry: Symmetry::AboutZ, ..Params::default() };
    let block = scene.block(&mesh, &truth, -8, -8, 16, 16, &params);
    let k = block.iter().enumerate().fold(0, |b, (i, &v)| if v > block[b] { i } else { b });
    assert_eq!((k % 16, k / 16), (8, 8), "the arg-max of the shift block is the true pose");
    let at_truth = scene.response(&mesh, &truth, &params);
    for dz in [-0.02, -0.01, -0.005, 0.0, 0.005, 0.01, 0.02] {
        let p = Isometry3::from_parts(Translation3::from(truth.translation.vector + Vector3::new(0.0, dz, 0.0)), truth.rotation);
        let b = scene.block(&mesh, &p, -8, -8, 16, 16, &params);
        let best = b.iter().cloned().fold(0.0, f64::max);
        eprintln!("depth {dz}: at 0 {:.3}, best shift {:.3}", scene.response(&mesh, &p, &params), best);
    }
    assert!(at_truth > 0.3, "{at_truth}");
    for offset in [Vector3::new(0.005, 0.0, 0.0), Vector3::new(0.0, 0.005, -0.003), Vector3::new(-0.004, 0.0, 0.004)] {
        let start = Isometry3::from_parts(Translation3::from(truth.translation.vector + offset), truth.rotation);
        let (pose, response) = refine(&scene, &mesh, &start, &params).unwrap();
        let error = (pose.translation.vector - truth.translation.vector).norm();
        let tilt = (pose.rotation * Vector3::z()).angle(&Vector3::z());
        eprintln!("from {offset:?}: {error} m, tilt {tilt}, response {response} (truth {at_truth}), at {:?}", pose.translation.vector);
        assert!(error < 0.005 && tilt < 5f64.to_radians(), "from {offset:?}: {error} m, response {response}");
    }
}

/// Two axis-aligned boxes as one mesh (outward triangles), centres `a` and `b`, half size `h`.
fn two_boxes(a: [f64; 3], b: [f64; 3], h: f64) -> ContourMesh {
    let mut v = Vec::new();
    let mut t = Vec::new();
    for c in [a, b] {
        let base = v.len() as u32;
        for k in 0..8 {
            v.push([
                c[0] + if k & 1 == 0 { -h } else { h },
                c[1] + if k & 2 == 0 { -h } else { h },
                c[2] + if k & 4 == 0 { -h } else { h },
            ]);
        }
        for q in [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]] {
            t.push([base + q[0], base + q[1], base + q[2]]);
            t.push([base + q[0], base + q[2], base + q[3]]);
        }
    }
    ContourMesh::new(v, t, None)
}

#[test]
fn contours_hidden_behind_nearer_faces_are_dropped() {
    use graspy_core::stereo::camera::rasterize;
    // A camera at the origin looking along +z; a small box 30 cm behind a big one on the axis
    // (hidden whole) and, as a control, the same pair side by side (both visible).
    let camera = Camera { width: 320, height: 240, fx: 272.0, fy: 272.0, cx: 159.5, cy: 119.5, world_camera: Isometry3::identity() };
    let count = |mesh: &ContourMesh| rasterize(mesh, &Isometry3::identity(), &camera, 2.0).points.len();
    let behind = two_boxes([0.0, 0.0, 0.5], [0.0, 0.0, 0.8], 0.04);
    let near_only = two_boxes([0.0, 0.0, 0.5], [5.0, 0.0, 0.8], 0.04);
    let mut shown = behind.clone();
    shown.hide_occluded = false;
    let (hidden, all, near) = (count(&behind), count(&shown), count(&near_only));
    // Outlines every 2 px: the near box 0.08 m x 272 / 0.46 m = 47 px a side (about 94 points),
    // the far one 29 px a side (about 57).
    assert!(all > near + 40, "the far box adds its outline when not hidden: {all} vs {near}");
    assert_eq!(hidden, near, "hidden behind the near box, the far box adds nothing");
    let beside = two_boxes([-0.08, 0.0, 0.5], [0.08, 0.0, 0.8], 0.03);
    let mut beside_shown = beside.clone();
    beside_shown.hide_occluded = false;
    assert_eq!(count(&beside), count(&beside_shown), "nothing hides a box beside the other");
}

#[test]
fn sharp_edges_between_visible_faces_are_contours() {
    use nalgebra::Point3;
    // A cube seen from a general direction shows three faces: a hexagonal silhouette of six
    // edges and three edges where the visible faces meet at 90 degrees; the triangulation's
    // diagonals are flat and never count.
    let mut cube = two_boxes([0.0, 0.0, 0.0], [10.0, 0.0, 0.0], 0.05);
    let viewpoint = Point3::new(0.3, -0.4, 0.5);
    let far_box_seen = |m: &ContourMesh| m.contour_edges(&viewpoint).iter().filter(|(a, _)| *a < 8).count();
    assert_eq!(far_box_seen(&cube), 9);
    cube.set_crease(180.0);
    assert_eq!(far_box_seen(&cube), 6);
    cube.set_crease(89.0);
    assert_eq!(far_box_seen(&cube), 9);
    cube.set_crease(91.0);
    assert_eq!(far_box_seen(&cube), 6);
}

/// The pair of `cameras()` looking at `mesh` at `truth` over clutter, as grey images.
fn scene_images(mesh: &ContourMesh, truth: &Isometry3<f64>) -> Vec<Vec<f32>> {
    let cams = cameras();
    let bg = Background::new(&cams[0], 1.2, (8, 4, 3), 7);
    cams.iter()
        .enumerate()
        .map(|(k, c)| render(c, Some((mesh, truth)), &bg, 3.0, 11 + k as u64).into_iter().map(f32::from).collect())
        .collect()
}

#[test]
fn detection_tracks_from_a_given_pose_and_otherwise_searches() {
    let mesh = cylinder(0.04, 0.10, 32);
    let cams = cameras();
    let truth = Isometry3::translation(0.02, 0.0, 0.0);
    let images = scene_images(&mesh, &truth);
    let params = Params { symmetry: Symmetry::AboutZ, ..Params::default() };
    // Tracking is the refinement alone, on the full-resolution scene.
    let start = Isometry3::translation(0.025, 0.0, 0.003);
    let (tracked, _) = detect(&cams, &images, 10.0, &mesh, &Detection::Track(start), &params).unwrap();
    let (pose, response) = refine(&Scene::new(&cams, &images, 10.0, 0), &mesh, &start, &params).unwrap();
    assert_eq!(tracked.len(), 1);
    assert_eq!((tracked[0].pose, tracked[0].response), (pose, response));
    // Searching finds the object from nothing but its upright orientation and a depth range.
    let upright = [UnitQuaternion::identity()];
    let how = Detection::Search { orientations: &upright, depth: Depths::Given(0.4, 0.6), top: 2, level: None };
    let (found, confidence) = detect(&cams, &images, 10.0, &mesh, &how, &params).unwrap();
    // The verified hypotheses, ranked by their normalised score.
    assert!(!found.is_empty() && found.len() <= VERIFIED);
    assert!(found.windows(2).all(|w| w[0].score >= w[1].score));
    assert!(confidence > 0.0 && confidence < 1.0, "{confidence}");
    let error = (found[0].pose.translation.vector - truth.translation.vector).norm();
    assert!(error < 0.01, "best detection {error} m from the truth, response {}", found[0].response);
}

#[test]
fn the_profile_times_the_steps_of_the_contour_it_rasterises() {
    let mesh = cylinder(0.04, 0.10, 32);
    let cams = cameras();
    let truth = Isometry3::translation(0.02, 0.0, 0.0);
    let images = scene_images(&mesh, &truth);
    let t = profile(&cams, &images, 10.0, &mesh, &truth, 2.0, 2);
    for s in [t.cns, t.rasterize, t.block, t.rasterize_unoccluded] {
        assert!(s.is_finite() && s >= 0.0, "{t:?}");
    }
    let contour = rasterize(&mesh, &truth, &cams[0], 2.0);
    assert_eq!((t.points, t.clipped), (contour.points.len(), contour.clipped));
    let mut unoccluded = mesh.clone();
    unoccluded.hide_occluded = false;
    assert_eq!(t.unoccluded_points, rasterize(&unoccluded, &truth, &cams[0], 2.0).points.len());
    assert!(t.points > 0);
}

#[test]
fn a_rendered_scene_is_each_camera_over_one_background_with_its_own_noise() {
    use graspy_core::stereo::render::render_scene;
    let mesh = cylinder(0.04, 0.10, 32);
    let cams = cameras();
    let truth = Isometry3::translation(0.02, 0.0, 0.0);
    let images = render_scene(&cams, Some((&mesh, &truth)), (8, 4, 3), 1.2, 3.0, 7);
    let bg = Background::new(&cams[0], 1.2, (8, 4, 3), 7);
    assert_eq!(images.len(), 2);
    for (k, (image, c)) in images.iter().zip(&cams).enumerate() {
        assert_eq!(image, &render(c, Some((&mesh, &truth)), &bg, 3.0, 8 + k as u64));
    }
    assert_ne!(render_scene(&cams, None, (8, 4, 3), 1.2, 3.0, 7), images);
}
