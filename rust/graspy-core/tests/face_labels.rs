//! Per-face labels from OBJ groups, objects and materials, and how cleaning carries them.

mod common;

use common::*;
use graspy_core::mesh::{LoadOptions, Mesh};

fn load(path: &std::path::Path) -> Mesh {
    Mesh::load(path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn face_line(t: &[usize; 3], offset: usize) -> String {
    format!("f {} {} {}\n", t[0] + offset + 1, t[1] + offset + 1, t[2] + offset + 1)
}

fn vertex_lines(v: &[[f64; 3]]) -> String {
    v.iter().map(|p| format!("v {} {} {}\n", p[0], p[1], p[2])).collect()
}

/// A unit box whose first six triangles are group `a` (material red) and last six group `b`
/// (blue). Each group has its own copy of the eight corners, so the groups only meet once
/// welding merges the copies; group `a` also holds a face that degenerates in that weld.
fn two_group_box(mtllib: &str) -> String {
    let v = box_vertices(1.0, 1.0, 1.0);
    let t = box_triangles();
    let mut text = String::from(mtllib);
    text += &vertex_lines(&v);
    text += &vertex_lines(&v); // vertices 9..16 repeat 1..8
    text += "g a\nusemtl red\n";
    for (k, tri) in t[..6].iter().enumerate() {
        text += &face_line(tri, 0);
        if k == 2 {
            // Corners 1, 2 and the copy of 2: two of them weld together.
            text += "f 1 2 10\n";
        }
    }
    text += "g b\nusemtl blue\n";
    for tri in &t[6..] {
        text += &face_line(tri, 8);
    }
    text
}

#[test]
fn two_groups_give_two_labels_that_survive_welding() {
    let s = Scratch::new();
    // With an mtllib line naming a file that does not exist, and without any mtllib line: the
    // labels come from the usemtl names either way.
    for (name, mtllib) in [("missing_mtl.obj", "mtllib missing.mtl\n"), ("no_mtllib.obj", "")] {
        let mesh = load(&s.write(name, two_group_box(mtllib).as_bytes()));
        assert_eq!(mesh.vertices().len(), 8, "{name}: the copies are welded");
        // tobj gives each model the corners it uses (a: 9 with the degenerate face's, b: 8).
        assert_eq!(mesh.report.input_vertices, 17, "{name}");
        assert_eq!(mesh.report.merged_vertices, 17 - 8, "{name}");
        assert_eq!(mesh.report.degenerate_faces, 1, "{name}");
        assert!(mesh.report.watertight, "{name}");
        assert_eq!(mesh.triangles().len(), 12, "{name}");
        let expected: Vec<u32> = [0; 6].into_iter().chain([1; 6]).collect();
        assert_eq!(mesh.face_labels(), &expected[..], "{name}");
        // The groups are parts of one object per name, and two names are two objects.
        assert!(mesh.warnings.iter().any(|w| w.code == "multiple_objects"), "{name}: {:?}", mesh.warnings);
        assert!(!mesh.warnings.iter().any(|w| w.code == "open_mesh"), "{name}: {:?}", mesh.warnings);
    }
}

#[test]
fn a_material_change_splits_a_label_and_a_repeated_pair_shares_one() {
    let s = Scratch::new();
    let v = box_vertices(1.0, 1.0, 1.0);
    let t = box_triangles();
    let mut text = vertex_lines(&v);
    // One object: red, blue, red again (same label as the first red), then a second group
    // that keeps blue; a group with no faces gets no label.
    text += "o cube\nusemtl red\n";
    text += &t[..3].iter().map(|f| face_line(f, 0)).collect::<String>();
    text += "usemtl blue\n";
    text += &t[3..6].iter().map(|f| face_line(f, 0)).collect::<String>();
    text += "usemtl red\n";
    text += &t[6..9].iter().map(|f| face_line(f, 0)).collect::<String>();
    text += "g empty\ng lid\nusemtl blue\n";
    text += &t[9..].iter().map(|f| face_line(f, 0)).collect::<String>();
    let mesh = load(&s.write("materials.obj", text.as_bytes()));
    assert_eq!(mesh.face_labels(), &[0, 0, 0, 1, 1, 1, 0, 0, 0, 2, 2, 2]);
    assert!(mesh.report.watertight);
    // 'cube' and 'lid' are two objects; the material changes inside 'cube' are not.
    let warning = mesh.warnings.iter().find(|w| w.code == "multiple_objects").expect("warning");
    assert!(warning.message.contains("2 objects ('cube', 'lid')"), "{}", warning.message);

    // One object with two materials is one object: no warning, still two labels.
    let mut one = vertex_lines(&v);
    one += "usemtl red\n";
    one += &t[..6].iter().map(|f| face_line(f, 0)).collect::<String>();
    one += "usemtl blue\n";
    one += &t[6..].iter().map(|f| face_line(f, 0)).collect::<String>();
    let mesh = load(&s.write("one.obj", one.as_bytes()));
    assert_eq!(mesh.face_labels().iter().filter(|&&l| l == 1).count(), 6);
    assert!(!mesh.warnings.iter().any(|w| w.code == "multiple_objects"), "{:?}", mesh.warnings);
}

#[test]
fn a_duplicate_keeps_the_label_of_the_first_copy() {
    let s = Scratch::new();
    let v = box_vertices(1.0, 1.0, 1.0);
    let t = box_triangles();
    let mut text = vertex_lines(&v);
    // The first copy of triangle 0 is reversed and comes first (group 'first'), the box
    // follows in group 'box', and group 'extra' repeats triangle 0 as the box has it. Net
    // orientation keeps one copy the way the box has it; its label is the first copy's.
    text += "g first\n";
    text += &format!("f {} {} {}\n", t[0][0] + 1, t[0][2] + 1, t[0][1] + 1);
    text += "g box\n";
    text += &t.iter().map(|f| face_line(f, 0)).collect::<String>();
    text += "g extra\n";
    text += &face_line(&t[0], 0);
    let mesh = load(&s.write("duplicates.obj", text.as_bytes()));
    assert_eq!(mesh.report.duplicate_faces, 2);
    assert!(mesh.report.watertight);
    assert_eq!(mesh.triangles().len(), 12);
    let mut expected = [1u32; 12];
    expected[0] = 0;
    assert_eq!(mesh.face_labels(), &expected[..]);
}

#[test]
fn slivers_drop_with_their_labels() {
    let s = Scratch::new();
    // A box plus a zero-area sliver (two corners and the midpoint of their edge) in its own
    // group between the box's two halves.
    let mut v = box_vertices(1.0, 1.0, 1.0);
    v.push([0.5, 0.0, 0.0]);
    let t = box_triangles();
    let mut text = vertex_lines(&v);
    text += "g a\n";
    text += &t[..6].iter().map(|f| face_line(f, 0)).collect::<String>();
    text += "g sliver\nf 1 9 2\ng b\n";
    text += &t[6..].iter().map(|f| face_line(f, 0)).collect::<String>();
    let mesh = load(&s.write("sliver.obj", text.as_bytes()));
    assert_eq!(mesh.report.degenerate_faces, 1);
    let expected: Vec<u32> = [0; 6].into_iter().chain([2; 6]).collect();
    assert_eq!(mesh.face_labels(), &expected[..], "label 1 had only the sliver");
}

#[test]
fn stl_ply_and_arrays_are_all_label_zero() {
    let s = Scratch::new();
    let v = box_vertices(1.0, 1.0, 1.0);
    let t = box_triangles();
    let quads: Vec<Vec<usize>> = BOX_QUADS.iter().map(|q| q.to_vec()).collect();
    for (name, bytes) in [
        ("b.stl", binary_stl(&v, &t, b"binary")),
        ("a.ply", ascii_ply(&v, &quads).into_bytes()),
        ("plain.obj", obj_text(&v, &quads).into_bytes()),
    ] {
        let mesh = load(&s.write(name, &bytes));
        assert_eq!(mesh.face_labels(), &[0; 12], "{name}");
    }
    let positions = v.iter().map(|p| graspy_core::mesh::Vector::new(p[0], p[1], p[2])).collect();
    let triangles = t.iter().map(|f| f.map(|i| i as u32)).collect();
    let mesh = Mesh::from_arrays("box", positions, triangles, &LoadOptions::default()).unwrap();
    assert_eq!(mesh.face_labels(), &[0; 12]);
}

#[test]
fn usemtl_names_are_found_across_read_blocks_and_in_long_lines() {
    // The usemtl scan reads 1 MiB blocks: a material switch past the first block and a line
    // longer than a block must both be seen.
    let s = Scratch::new();
    let v = box_vertices(1.0, 1.0, 1.0);
    let t = box_triangles();
    let mut text = format!("# {}\n", "x".repeat(3 << 20));
    text += &vertex_lines(&v);
    for k in 0..150_000 {
        text += &format!("# filler comment line {k}\n");
    }
    text += "usemtl first\n";
    text += &t[..6].iter().map(|f| face_line(f, 0)).collect::<String>();
    text += "usemtl second\n";
    text += &t[6..].iter().map(|f| face_line(f, 0)).collect::<String>();
    assert!(text.len() > 5 << 20);
    let mesh = load(&s.write("long.obj", text.as_bytes()));
    let expected: Vec<u32> = [0; 6].into_iter().chain([1; 6]).collect();
    assert_eq!(mesh.face_labels(), &expected[..]);
}
