//! Hostile mesh inputs (issue 23): counts in headers checked against the bytes before memory is
//! reserved, limits on vertices, faces and bytes, only regular files read, and the messages for
//! meshes whose faces do not survive cleaning.

mod common;

use std::path::Path;

use common::*;
use graspy_core::mesh::io::{read_mesh_file_within, Limits};
use graspy_core::mesh::{LoadOptions, Mesh, Units, Vector};

fn load_err(path: &Path, options: &LoadOptions) -> String {
    match Mesh::load(path, options) {
        Ok(_) => panic!("{} loaded", path.display()),
        Err(e) => e.to_string(),
    }
}

fn assert_one_line(message: &str, name: &str, expected: &str) {
    assert!(!message.contains('\n'), "{message}");
    assert!(message.contains(name), "{name}: {message}");
    assert!(message.contains(expected), "{name}: expected '{expected}' in: {message}");
}

fn ply_header(format: &str, elements: &str) -> Vec<u8> {
    format!("ply\nformat {format} 1.0\n{elements}end_header\n").into_bytes()
}

const VERTEX_XYZ: &str = "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n";

fn three_vertices() -> Vec<u8> {
    [0f32, 0., 0., 1., 0., 0., 0., 1., 0.].iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// The 175-byte file of issue 23: `element face 4294967295` without properties aborted the
/// process allocating 6 GB.
#[test]
fn a_face_count_without_face_bytes_is_refused() {
    let s = Scratch::new();
    let mut bytes = ply_header("binary_little_endian", &format!("{VERTEX_XYZ}element face 4294967295\n"));
    bytes.extend(three_vertices());
    assert_eq!(bytes.len(), 175);
    let path = s.write("faces.ply", &bytes);
    assert_one_line(&load_err(&path, &LoadOptions::default()), "faces.ply", "4294967295 faces");
    // Under a higher limit the count still cannot be read: no bytes hold those faces.
    let unlimited = LoadOptions { limits: Limits { max_faces: usize::MAX, ..Limits::default() }, ..Default::default() };
    assert_one_line(&load_err(&path, &unlimited), "faces.ply", "no triangles");
}

#[test]
fn element_counts_are_checked_against_the_remaining_bytes() {
    let s = Scratch::new();
    let unlimited =
        LoadOptions { limits: Limits { max_vertices: usize::MAX, max_faces: usize::MAX, ..Limits::default() }, ..Default::default() };
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        (
            "vertices.ply",
            [ply_header("binary_little_endian", &VERTEX_XYZ.replace("vertex 3", "vertex 2000000000")), three_vertices()].concat(),
            "cannot hold them",
        ),
        (
            "edges.ply",
            [ply_header("binary_big_endian", &format!("{VERTEX_XYZ}element edge 1000000000\nproperty int vertex1\n")), three_vertices()]
                .concat(),
            "'edge' elements",
        ),
        (
            "ascii.ply",
            [
                ply_header("ascii", &format!("{VERTEX_XYZ}element face 99999999\nproperty list uchar int vertex_indices\n")),
                b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n".to_vec(),
            ]
            .concat(),
            "'face' elements",
        ),
        (
            "list.ply",
            [
                ply_header("binary_little_endian", &format!("{VERTEX_XYZ}element face 1\nproperty list uint uint vertex_indices\n")),
                three_vertices(),
                u32::MAX.to_le_bytes().to_vec(),
                vec![0; 8],
            ]
            .concat(),
            "not a valid PLY",
        ),
        (
            "floatindices.ply",
            [
                ply_header("ascii", &format!("{VERTEX_XYZ}element face 1\nproperty list uchar float vertex_indices\n")),
                b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n".to_vec(),
            ]
            .concat(),
            "must be a list of integers",
        ),
        (
            "listx.ply",
            [
                ply_header("ascii", &VERTEX_XYZ.replace("property float x", "property list uchar float x")),
                b"1 0 0 0\n1 1 0 0\n1 0 1 0\n".to_vec(),
            ]
            .concat(),
            "'x' is a list",
        ),
        (
            "noindices.ply",
            [ply_header("ascii", &format!("{VERTEX_XYZ}element face 1\nproperty uchar flags\n")), b"0 0 0\n1 0 0\n0 1 0\n7\n".to_vec()]
                .concat(),
            "no 'vertex_indices'",
        ),
    ];
    for (name, bytes, expected) in cases {
        let path = s.write(name, &bytes);
        assert_one_line(&load_err(&path, &unlimited), name, expected);
    }
}

#[test]
fn limits_on_vertices_faces_and_bytes() {
    let s = Scratch::new();
    let v = box_vertices(0.1, 0.1, 0.1);
    let t = box_triangles();
    let small = |max_vertices, max_faces, max_file_bytes| LoadOptions {
        limits: Limits { max_vertices, max_faces, max_file_bytes },
        ..Default::default()
    };
    let binary = s.write("box.stl", &binary_stl(&v, &t, b"box"));
    let ascii = s.write("ascii.stl", ascii_stl(&v, &t).as_bytes());
    let obj = s.write("box.obj", obj_text(&v, &BOX_QUADS.iter().map(|q| q.to_vec()).collect::<Vec<_>>()).as_bytes());
    let ply = s.write("box.ply", &binary_ply(&v, &BOX_QUADS.iter().map(|q| q.to_vec()).collect::<Vec<_>>()));
    for path in [&binary, &ascii, &obj, &ply] {
        let name = path.file_name().unwrap().to_str().unwrap();
        assert!(Mesh::load(path, &small(8, 12, 1 << 20)).is_ok(), "{name}");
        assert_one_line(&load_err(path, &small(8, 11, 1 << 20)), name, "GRASPY_MAX_FACES");
        assert_one_line(&load_err(path, &small(8, 12, 100)), name, "GRASPY_MAX_FILE_BYTES");
    }
    // STL repeats every corner: 36 vertices before welding.
    assert_one_line(&load_err(&obj, &small(7, 12, 1 << 20)), "box.obj", "GRASPY_MAX_VERTICES");
    assert_one_line(&load_err(&ply, &small(7, 12, 1 << 20)), "box.ply", "the header announces 8 vertices");
    assert!(Mesh::from_arrays("arrays", vec![Default::default(); 9], vec![[0, 1, 2]; 13], &small(8, 12, 1)).is_err());
}

#[test]
fn limits_come_from_the_environment() {
    // The only test that sets these variables (tests run in parallel within this binary).
    std::env::set_var("GRASPY_MAX_FACES", "1_000");
    std::env::set_var("GRASPY_MAX_VERTICES", "lots");
    let bad = Limits::from_env().unwrap_err().to_string();
    std::env::remove_var("GRASPY_MAX_VERTICES");
    let limits = Limits::from_env().unwrap();
    std::env::remove_var("GRASPY_MAX_FACES");
    assert!(bad.contains("GRASPY_MAX_VERTICES") && bad.contains("lots"), "{bad}");
    assert_eq!(limits.max_faces, 1000);
    assert_eq!(Limits::from_env().unwrap(), Limits::default());
}

#[cfg(unix)]
#[test]
fn only_regular_files_are_read() {
    let s = Scratch::new();
    let dir = s.dir.path();
    let fifo = dir.join("pipe.obj");
    let c_path = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: a valid NUL-terminated path; mkfifo has no other preconditions.
    assert_eq!(unsafe { libc::mkfifo(c_path.as_ptr(), 0o644) }, 0);
    std::os::unix::fs::symlink("/dev/zero", dir.join("zero.stl")).unwrap();
    std::os::unix::fs::symlink(dir.join("loop_b.ply"), dir.join("loop_a.ply")).unwrap();
    std::os::unix::fs::symlink(dir.join("loop_a.ply"), dir.join("loop_b.ply")).unwrap();
    std::fs::create_dir(dir.join("folder")).unwrap();
    let limits = Limits::default();
    for (name, expected) in [
        ("pipe.obj", "FIFO"),
        ("zero.stl", "device"),
        ("loop_a.ply", "symlink loop"),
        ("folder", "is a directory"),
        ("missing.obj", "no such file"),
    ] {
        // A FIFO would block here if it were opened for reading as a regular file is.
        let message = read_mesh_file_within(&dir.join(name), &limits).unwrap_err().to_string();
        assert_one_line(&message, name, expected);
    }
}

#[test]
fn faces_that_do_not_survive_cleaning_say_why() {
    let s = Scratch::new();
    let quads: Vec<Vec<usize>> = BOX_QUADS.iter().map(|q| q.to_vec()).collect();
    let huge = s.write("huge.obj", obj_text(&box_vertices(1e308, 1e308, 1e308), &quads).as_bytes());
    let mut far = box_vertices(0.05, 0.05, 0.05);
    far.extend(box_vertices(0.05, 0.05, 0.05).iter().map(|p| [p[0] + 50_000.0, p[1], p[2]]));
    let mut far_faces = quads.clone();
    far_faces.extend(quads.iter().map(|q| q.iter().map(|i| i + 8).collect::<Vec<_>>()));
    let far = s.write("far.obj", obj_text(&far, &far_faces).as_bytes());
    let cancel = s.write("cancel.obj", b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 3 2 1\nf 1 3 4\nf 4 3 1\n");
    let flat = s.write("zero.obj", b"v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\nf 1 1 2\n");
    let options = LoadOptions::default();
    assert_one_line(&load_err(&huge, &options), "huge.obj", "beyond the 1e12 m");
    assert_one_line(&load_err(&far, &options), "far.obj", "small pieces far apart");
    assert_one_line(&load_err(&cancel, &options), "cancel.obj", "faces cancel");
    assert_one_line(&load_err(&flat, &options), "zero.obj", "all 2 faces are degenerate (zero area)");
    // A stray far vertex no face uses does not make a mesh too large.
    let mut stray = obj_text(&box_vertices(0.1, 0.1, 0.1), &quads);
    stray.push_str("v 1e300 0 0\n");
    assert!(Mesh::load(&s.write("stray.obj", stray.as_bytes()), &options).is_ok());
}

#[test]
fn obj_attribute_indices_must_exist() {
    let s = Scratch::new();
    let box_obj = obj_text(&box_vertices(0.1, 0.1, 0.1), &BOX_QUADS.iter().map(|q| q.to_vec()).collect::<Vec<_>>());
    let with = |from: &str, to: &str| box_obj.replacen(from, to, 1);
    let first_face = box_obj.lines().find(|l| l.starts_with("f ")).unwrap().to_string();
    let corners: Vec<&str> = first_face.split_whitespace().skip(1).collect();
    let textured = format!("f {}", corners.iter().map(|c| format!("{c}/9")).collect::<Vec<_>>().join(" "));
    let normals = format!("f {}", corners.iter().map(|c| format!("{c}//4")).collect::<Vec<_>>().join(" "));
    let both = format!("vt 0 0\nvn 0 0 1\nf {}", corners.iter().map(|c| format!("{c}/5/1")).collect::<Vec<_>>().join(" "));
    let huge = format!("vt 0 0\nf {}", corners.iter().map(|c| format!("{c}/-9223372036854775808")).collect::<Vec<_>>().join(" "));
    let zero = format!("vn 0 0 1\nf {}", corners.iter().map(|c| format!("{c}//0")).collect::<Vec<_>>().join(" "));
    // A relative index reaches back only over the lines before it.
    let early = format!("f -1 -2 -3\n{box_obj}");
    for (name, text, expected) in [
        ("vt.obj", with(&first_face, &textured), "no texture coordinates"),
        ("vn.obj", with(&first_face, &normals), "no normals"),
        ("range.obj", with(&first_face, &both), "texture coordinate 5, but the file has only 1"),
        ("huge.obj", with(&first_face, &huge), "texture coordinate -9223372036854775808"),
        ("zero.obj", with(&first_face, &zero), "normal 0 (OBJ indices start at 1)"),
        ("early.obj", early, "only 0 vertices ('v' lines) come before it"),
    ] {
        let path = s.write(name, text.as_bytes());
        assert_one_line(&load_err(&path, &LoadOptions::default()), name, expected);
    }
}

#[test]
fn size_hints() {
    let s = Scratch::new();
    let quads: Vec<Vec<usize>> = BOX_QUADS.iter().map(|q| q.to_vec()).collect();
    let codes = |sx: f64, units: Option<Units>| -> Vec<&'static str> {
        let path = s.write("b.obj", obj_text(&box_vertices(sx, sx / 2.0, sx / 3.0), &quads).as_bytes());
        Mesh::load(&path, &LoadOptions { units, ..Default::default() }).unwrap().warnings.iter().map(|w| w.code).collect()
    };
    assert!(codes(0.2, Some(Units::Mm)).contains(&"implausibly_small"));
    assert!(codes(0.2, None).is_empty());
    assert!(codes(4.2, None).contains(&"large_for_metres"));
    assert!(codes(420.0, None).contains(&"probably_not_metres"));
    assert!(codes(420.0, Some(Units::Mm)).is_empty());
}

/// 100,000 faces on one edge and 100,000 copies of one face: the duplicate search compared
/// every pair of faces on an edge (5e9 pairs here, minutes), and listed a group's faces by a
/// linear search per pair.
#[test]
fn long_edge_runs_stay_fast() {
    let n = 100_000u32;
    let mut positions = vec![Vector::new(0.0, 0.0, 0.0), Vector::new(0.0, 0.0, 1.0)];
    let mut triangles = Vec::new();
    for k in 0..n {
        let angle = std::f64::consts::TAU * k as f64 / n as f64;
        positions.push(Vector::new(angle.cos(), angle.sin(), 0.5));
        triangles.push([0, 1, k + 2]);
    }
    triangles.extend(std::iter::repeat_n([2, 3, 4], n as usize));
    let start = std::time::Instant::now();
    let cleaned = graspy_core::mesh::clean::clean(&positions, &triangles, Vec::new(), 1e-9);
    assert!(start.elapsed().as_secs() < 30, "{:?}", start.elapsed());
    assert_eq!(cleaned.report.duplicate_faces, n as usize - 1);
    assert_eq!(cleaned.report.non_manifold_edges, 1);
}

/// A weld tolerance of 0 (or 1e-25) asked for no welding and welded everything: grid cells
/// counted in tolerances left the range of an i64 and saturated into one (the clean target's
/// second finding, an overflow in the crack search). NaN and negative tolerances are refused.
#[test]
fn tiny_weld_tolerances_weld_nothing_extra() {
    let cup = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../objects/cup.obj");
    let load = |t: f64| Mesh::load(&cup, &LoadOptions { relative_weld_tolerance: t, ..Default::default() });
    let reference = load(1e-6).unwrap();
    for t in [0.0, 1e-19, 1e-25, f64::MIN_POSITIVE] {
        let mesh = load(t).unwrap();
        assert_eq!(mesh.vertices().len(), reference.vertices().len(), "tolerance {t}");
        assert_eq!(mesh.triangles().len(), reference.triangles().len(), "tolerance {t}");
    }
    for t in [f64::NAN, -1.0, f64::INFINITY] {
        assert_one_line(&load(t).unwrap_err().to_string(), "weld tolerance", "fraction >= 0");
    }
}
