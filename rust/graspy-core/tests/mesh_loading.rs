//! Reading every supported format, cleaning, and refusing bad input with a clear message.

mod common;

use common::*;
use graspy_core::mass::{mass_properties, MassSource};
use graspy_core::mesh::{LoadOptions, Mesh, Units, Vector};
use graspy_core::Error;

fn load(path: &std::path::Path) -> Mesh {
    Mesh::load(path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn quads() -> Vec<Vec<usize>> {
    BOX_QUADS.iter().map(|q| q.to_vec()).collect()
}

fn volume(mesh: &Mesh) -> f64 {
    mass_properties(mesh, 1.0).unwrap().0.volume
}

#[test]
fn obj_quads_are_triangulated_and_closed() {
    let s = Scratch::new();
    let path = s.write("box.obj", obj_text(&box_vertices(0.3, 0.2, 0.1), &quads()).as_bytes());
    let mesh = load(&path);
    assert_eq!(mesh.report.polygons_triangulated, 6);
    assert_eq!(mesh.triangles().len(), 12);
    assert!(mesh.report.watertight);
    assert!((volume(&mesh) - 0.006).abs() < 1e-15);
}

#[test]
fn binary_and_ascii_stl_are_welded_to_eight_vertices() {
    let s = Scratch::new();
    let v = box_vertices(0.25, 0.5, 0.125); // exact in f32
    let t = box_triangles();
    for (name, bytes) in [
        ("b.stl", binary_stl(&v, &t, b"binary")),
        // A binary file whose header starts with "solid" must still be read as binary.
        ("solid.stl", binary_stl(&v, &t, b"solid exported by a CAD tool")),
        ("a.stl", ascii_stl(&v, &t).into_bytes()),
    ] {
        let mesh = load(&s.write(name, &bytes));
        assert_eq!(mesh.vertices().len(), 8, "{name}");
        assert_eq!(mesh.report.merged_vertices, 36 - 8, "{name}");
        assert!(mesh.report.watertight, "{name}");
        assert!((volume(&mesh) - 0.25 * 0.5 * 0.125).abs() < 1e-12, "{name}");
    }
}

#[test]
fn ascii_and_binary_ply() {
    let s = Scratch::new();
    let v = box_vertices(0.5, 0.25, 0.125);
    for (name, bytes) in [("a.ply", ascii_ply(&v, &quads()).into_bytes()), ("b.ply", binary_ply(&v, &quads()))] {
        let mesh = load(&s.write(name, &bytes));
        assert!(mesh.report.watertight, "{name}");
        assert!((volume(&mesh) - 0.015625).abs() < 1e-12, "{name}");
    }
}

#[test]
fn inverted_and_inconsistent_meshes_are_reoriented() {
    let s = Scratch::new();
    let v = box_vertices(1.0, 1.0, 1.0);
    let inverted: Vec<Vec<usize>> = box_triangles().iter().map(|t| vec![t[0], t[2], t[1]]).collect();
    let mesh = load(&s.write("inv.obj", obj_text(&v, &inverted).as_bytes()));
    assert_eq!(mesh.report.flipped_faces, 12);
    assert!(mesh.warnings.iter().any(|w| w.code == "inverted"));
    assert!((volume(&mesh) - 1.0).abs() < 1e-12);

    let mut mixed: Vec<Vec<usize>> = box_triangles().iter().map(|t| t.to_vec()).collect();
    mixed[3].swap(1, 2);
    mixed[7].swap(1, 2);
    let mesh = load(&s.write("mixed.obj", obj_text(&v, &mixed).as_bytes()));
    assert!(!mesh.report.input_winding_consistent);
    assert_eq!(mesh.report.flipped_faces, 2);
    assert!(mesh.report.watertight);
    assert!((volume(&mesh) - 1.0).abs() < 1e-12);
}

#[test]
fn open_mesh_uses_its_convex_hull_and_says_so() {
    let s = Scratch::new();
    let v = box_vertices(1.0, 1.0, 1.0);
    let mut open: Vec<Vec<usize>> = box_triangles().iter().map(|t| t.to_vec()).collect();
    open.truncate(10); // no x = sx face
    let mesh = load(&s.write("open.obj", obj_text(&v, &open).as_bytes()));
    assert!(!mesh.report.watertight);
    assert_eq!(mesh.report.boundary_edges, 4);
    let (props, warnings) = mass_properties(&mesh, 1.0).unwrap();
    assert_eq!(props.source, MassSource::ConvexHull);
    assert!((props.volume - 1.0).abs() < 1e-12);
    assert!(warnings.iter().any(|w| w.code == "mass_from_convex_hull"));
    assert!(mesh.warnings.iter().any(|w| w.code == "open_mesh"));
}

#[test]
fn a_nested_shell_is_a_cavity() {
    let s = Scratch::new();
    let mut v = box_vertices(1.0, 1.0, 1.0);
    let inner: Vec<[f64; 3]> = box_vertices(0.5, 0.5, 0.5).iter().map(|p| [p[0] + 0.25, p[1] + 0.25, p[2] + 0.25]).collect();
    v.extend(inner);
    let mut faces: Vec<Vec<usize>> = box_triangles().iter().map(|t| t.to_vec()).collect();
    // The inner shell written outward, as modelling tools often do; graspy must turn it inward.
    faces.extend(box_triangles().iter().map(|t| t.iter().map(|i| i + 8).collect::<Vec<_>>()));
    let mesh = load(&s.write("hollow.obj", obj_text(&v, &faces).as_bytes()));
    assert_eq!(mesh.report.bodies, 2);
    assert!(mesh.report.closed);
    assert!((volume(&mesh) - (1.0 - 0.125)).abs() < 1e-12);
}

#[test]
fn coincident_opposite_faces_cancel() {
    let s = Scratch::new();
    // A tetrahedron plus a zero-thickness fin: the same triangle twice, both orientations.
    let v = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, -1.0, 0.0]];
    let faces = vec![vec![0, 2, 1], vec![0, 1, 3], vec![0, 3, 2], vec![1, 2, 3], vec![0, 4, 1], vec![0, 1, 4]];
    let mesh = load(&s.write("fin.obj", obj_text(&v, &faces).as_bytes()));
    assert_eq!(mesh.report.cancelled_face_pairs, 1);
    assert!(mesh.report.watertight);
    assert!((volume(&mesh) - 1.0 / 6.0).abs() < 1e-12);
}

#[test]
fn several_objects_are_merged_with_a_warning() {
    let s = Scratch::new();
    let v = box_vertices(1.0, 1.0, 1.0);
    let mut text = String::from("o first\n");
    text += &obj_text(&v, &[]);
    for (k, t) in box_triangles().iter().enumerate() {
        if k == 6 {
            text += "o second\n";
        }
        text += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    let mesh = load(&s.write("two.obj", text.as_bytes()));
    assert!(mesh.warnings.iter().any(|w| w.code == "multiple_objects"), "{:?}", mesh.warnings);
    assert!(mesh.report.watertight);
}

#[test]
fn units_scale_and_large_meshes_are_flagged() {
    let s = Scratch::new();
    let path = s.write("mm.obj", obj_text(&box_vertices(300.0, 200.0, 100.0), &quads()).as_bytes());
    let plain = load(&path);
    assert!(plain.warnings.iter().any(|w| w.code == "probably_not_metres"));
    let scaled = Mesh::load(&path, &LoadOptions { units: Some(Units::Mm), ..Default::default() }).unwrap();
    assert!(scaled.warnings.iter().all(|w| w.code != "probably_not_metres"));
    assert!((volume(&scaled) - 0.006).abs() < 1e-15);
}

#[test]
fn unreferenced_vertices_do_not_count() {
    let mut v: Vec<Vector> = box_vertices(1.0, 1.0, 1.0).iter().map(|p| Vector::from_array(*p)).collect();
    v.push(Vector::new(100.0, 100.0, 100.0));
    let t = box_triangles().iter().map(|t| [t[0] as u32, t[1] as u32, t[2] as u32]).collect();
    let mesh = Mesh::from_arrays("stray", v, t, &LoadOptions::default()).unwrap();
    assert_eq!(mesh.report.unreferenced_vertices, 1);
    let (lo, hi) = mesh.bounds();
    assert_eq!((hi - lo).to_array(), [1.0, 1.0, 1.0]);
}

fn load_err(name: &str, bytes: &[u8]) -> Error {
    let s = Scratch::new();
    let path = s.write(name, bytes);
    match Mesh::load(&path, &LoadOptions::default()) {
        Ok(mesh) => match mass_properties(&mesh, 1.0) {
            Ok(_) => panic!("{name} loaded"),
            Err(e) => e,
        },
        Err(e) => e,
    }
}

#[test]
fn bad_inputs_give_one_line_errors_naming_the_file() {
    let garbage: Vec<u8> = (0..4000u32).map(|i| (i.wrapping_mul(2654435761) >> 13) as u8).collect();
    let v = box_vertices(1.0, 1.0, 1.0);
    let mut truncated = binary_stl(&v, &box_triangles(), b"x");
    truncated.truncate(300);
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        ("empty.obj", vec![], "empty"),
        ("garbage.obj", garbage.clone(), "not a valid OBJ"),
        ("garbage.stl", garbage.clone(), "STL"),
        ("garbage.ply", garbage.clone(), "not a valid PLY"),
        ("truncated.stl", truncated, "truncated binary STL"),
        ("nan.obj", b"v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n".to_vec(), "NaN"),
        ("inf.obj", b"v 0 0 0\nv 1 0 0\nv inf 1 0\nf 1 2 3\n".to_vec(), "infinite"),
        ("flat.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n".to_vec(), "zero volume"),
        ("nothing.obj", b"# just a comment\n".to_vec(), "empty"),
        ("index.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n".to_vec(), "vertex"),
        ("mesh.xyz", b"1 2 3\n".to_vec(), "unknown mesh format"),
    ];
    for (name, bytes, expected) in cases {
        let message = load_err(name, &bytes).to_string();
        assert!(message.contains(name), "{name}: {message}");
        assert!(message.contains(expected), "{name}: {message}");
        assert!(!message.contains('\n'), "{name}: {message}");
    }
    let missing = Mesh::load(std::path::Path::new("/nonexistent/x.obj"), &LoadOptions::default()).unwrap_err();
    assert!(missing.to_string().contains("no such file"), "{missing}");
}

/// Loading is parallel (the OBJ reader's chunks, the weld's shards, the edge scans), and must
/// not depend on the thread count: the same vertices, triangles and report on 1, 2 and 3 threads,
/// for a binary STL (every corner repeated, welded) and a plain OBJ of several chunks.
#[test]
fn loading_does_not_depend_on_the_thread_count() {
    let s = Scratch::new();
    // A 120 x 60 UV sphere with a wavy radius: 7,080 triangles, about 200 KB as STL.
    let (nu, nv) = (120, 60);
    let point = |i: usize, j: usize| -> [f64; 3] {
        let (u, v) = (2.0 * std::f64::consts::PI * i as f64 / nu as f64, std::f64::consts::PI * j as f64 / nv as f64);
        let r = 0.05 * (1.0 + 0.1 * (3.0 * u).sin() * (2.0 * v).cos());
        [r * v.sin() * u.cos(), r * v.sin() * u.sin(), r * v.cos()]
    };
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for i in 0..nu {
        for j in 0..nv {
            let corners = [point(i, j), point(i + 1, j), point(i + 1, j + 1), point(i, j + 1)];
            for tri in [[0, 1, 2], [0, 2, 3]] {
                let base = vertices.len();
                vertices.extend(tri.map(|k| corners[k]));
                triangles.push([base, base + 1, base + 2]);
            }
        }
    }
    let stl = s.write("sphere.stl", &binary_stl(&vertices, &triangles, b"sphere"));
    let faces: Vec<Vec<usize>> = triangles.iter().map(|t| t.to_vec()).collect();
    let mut obj_text_big = obj_text(&vertices, &faces);
    while obj_text_big.len() < 2 << 20 {
        obj_text_big.push_str("# padding so that the reader makes several chunks\n");
    }
    let obj = s.write("sphere.obj", obj_text_big.as_bytes());
    for path in [stl, obj] {
        let on = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| load(&path))
        };
        let one = on(1);
        assert!(one.report.merged_vertices > 0, "{}: nothing welded", path.display());
        for threads in [2, 3] {
            let other = on(threads);
            assert_eq!(one.vertices(), other.vertices(), "{} on {threads} threads", path.display());
            assert_eq!(one.triangles(), other.triangles(), "{} on {threads} threads", path.display());
            assert_eq!(format!("{:?}", one.report), format!("{:?}", other.report));
        }
    }
}
