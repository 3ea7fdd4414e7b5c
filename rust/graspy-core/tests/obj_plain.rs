//! The parallel plain-OBJ reader against tobj: the same raw mesh (positions bit for bit, the
//! same vertex numbering, triangles, polygon count, labels and warnings) wherever it reads a
//! file, and a refusal (so that tobj reads it) wherever tobj's rules go beyond the plain subset.

use std::path::{Path, PathBuf};

use graspy_core::mesh::io::{read_obj_plain, read_obj_with_tobj};

fn tobj(bytes: &[u8]) -> graspy_core::mesh::io::RawMesh {
    read_obj_with_tobj(Path::new("test.obj"), bytes).unwrap_or_else(|e| panic!("tobj: {e}"))
}

/// Asserts that the plain reader reads `text` and agrees with tobj.
fn assert_same(text: &str) {
    let plain = read_obj_plain(text.as_bytes()).unwrap_or_else(|| panic!("not read as plain:\n{text}"));
    assert_eq!(plain, tobj(text.as_bytes()), "on:\n{text}");
}

/// Asserts that the plain reader hands `text` to tobj.
fn assert_refused(text: &str) {
    assert!(read_obj_plain(text.as_bytes()).is_none(), "read as plain:\n{text}");
}

const SQUARE: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

#[test]
fn plain_variants_agree_with_tobj() {
    let cases = [
        // triangles, a quad, a pentagon (fans), out of order first use
        format!("{SQUARE}v 0.5 2 0\nf 3 2 1\nf 1 3 4\nf 1 2 3 4\nf 1 2 3 5 4\n"),
        // relative indices, slashes of every kind, texture coordinates and normals
        format!("{SQUARE}vt 0 0\nvt 1 0\nvn 0 0 1\nf -4/1/1 -3/2/1 -2//1\nf 1/-1 3/-2 4\nf 1//1 2//-1 3//1\n"),
        // comments, smoothing groups, an mtllib line, unknown words, blank lines, no final newline
        format!("# made by hand\nmtllib nowhere.mtl\n\n{SQUARE}s 1\nvp 0.1\n#v 9 9 9\nf 1 2 3\n  \nf 1 3 4"),
        // CRLF, tabs, vertical tabs and form feeds as separators
        "v 0 0 0\r\nv\t1 0 0\r\nv 1\x0b1 0\r\nv 0 1\x0c0\r\nf 1 2\t3\r\nf 1 3 4\r\n".to_string(),
        // one group line before any face; unreferenced vertices; a face referring forward
        format!("g body\nv 9 9 9\nf 2 3 4\n{SQUARE}f 2 4 5\n"),
        // other than ASCII in comments and an mtllib line
        format!("# caf\u{e9} \u{2014}\nmtllib caf\u{e9}.mtl\n\u{a0}# indented\n{SQUARE}f 1 2 3\n"),
        // one material before the faces, with texture coordinates (the textured scans' layout)
        format!("mtllib textured.mtl\n{SQUARE}vt 0 0\nvt 1 1\nusemtl material_0\nf 1/1 2/2 3/1\nf 1/2 3/1 4/2\n"),
        format!("usemtl red\ng part\n{SQUARE}f 1 2 3\n"),
        // numbers in every form f64::from_str takes
        "v 1e-3 -2.5E2 +3\nv .5 5. -0\nv 1.0000000000000002 7 8\nf 1 2 3\n".to_string(),
    ];
    for text in &cases {
        assert_same(text);
    }
}

#[test]
fn beyond_the_plain_subset_tobj_reads_it() {
    let refused = [
        format!("{SQUARE}v 0 0 1 2\nf 1 2 5\n"),               // a w coordinate
        format!("{SQUARE}v 0 0 1 1 0 0\nf 1 2 5\n"),           // a vertex colour
        format!("{SQUARE}f 1 2 3\nusemtl red\nf 1 3 4\n"),     // a material after faces: two models
        format!("usemtl red\nusemtl blue\n{SQUARE}f 1 2 3\n"), // two materials
        format!("usemtl\n{SQUARE}f 1 2 3\n"),                  // no name (tobj's error)
        format!("usemtl\tred\n{SQUARE}f 1 2 3\n"),             // no space before the name (tobj's error)
        format!("g a\n{SQUARE}f 1 2 3\ng b\nf 1 3 4\n"),       // two models
        format!("{SQUARE}f 1 2 3\ng late\nf 1 3 4\n"),         // a group after faces: two models
        format!("{SQUARE}f 1 2 3\nl 1 2\n"),                   // a line element
        format!("{SQUARE}f 1 2\n"),                            // a face of two corners
        format!("{SQUARE}f 0 1 2\n"),                          // index 0
        format!("{SQUARE}f +1 2 3\n"),                         // a plus sign
        format!("{SQUARE}f 1 2 5\n"),                          // out of range
        format!("{SQUARE}f 1 2 -5\n"),                         // relative, before the first vertex
        format!("{SQUARE}vt 0 0\nf 1/2 2/1 3/1\n"),            // texture coordinate out of range
        format!("{SQUARE}vn 0 0 1\nf 1//1 2//-2 3//1\n"),      // normal out of range
        format!("{SQUARE}f 1/1/1/1 2 3\n"),                    // four parts
        format!("{SQUARE}vt 0\nf 1 2 3\n"),                    // a short vt line
        format!("{SQUARE}f 1 2 3x\n"),                         // garbage
        format!("{SQUARE}f 1\u{a0}2 3\n"),                     // a Unicode space in a face
        "v 1 2\nf 1 1 1\n".to_string(),                        // a short v line
    ];
    for text in &refused {
        assert_refused(text);
    }
    // Not UTF-8: tobj's read error.
    assert!(read_obj_plain(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n# \xff\n").is_none());
    // What the plain reader refuses still loads (or fails) through tobj, as before.
    assert_eq!(tobj(refused[0].as_bytes()).positions.len(), 3);
    assert!(read_obj_with_tobj(Path::new("bad.obj"), format!("{SQUARE}f 1 2 5\n").as_bytes()).is_err());
    assert!(read_obj_with_tobj(Path::new("bad.obj"), format!("usemtl\n{SQUARE}f 1 2 3\n").as_bytes()).is_err());
}

/// A file of several chunks (the reader splits at about 256 KiB) whose relative indices reach
/// back across chunk boundaries and whose quads mix with triangles.
#[test]
fn many_chunks_with_relative_indices_agree_with_tobj() {
    let mut text = String::from("# generated\ng grid\n");
    let n = 240;
    for i in 0..n {
        for j in 0..n {
            text.push_str(&format!("v {} {} {}\n", i as f64 * 0.013, j as f64 * 0.017, ((i * j) % 7) as f64 * 1e-3));
            text.push_str(&format!("vt {} {}\n", i as f64 / n as f64, j as f64 / n as f64));
        }
        text.push_str("vn 0 0 1\n");
        if i > 0 {
            // Quads and triangle pairs between rows i - 1 and i, written relative to the end.
            for j in 0..n - 1 {
                let (a, b) = (-(2 * n as i64) + j as i64, -(n as i64) + j as i64);
                if j % 2 == 0 {
                    text.push_str(&format!("f {a}/{a}/-1 {}/{}/-1 {}//-1 {b}\n", a + 1, a + 1, b + 1));
                } else {
                    let (pa, pb) = (i * n - n + j + 1, i * n + j + 1);
                    text.push_str(&format!("f {pa} {} {}\nf {pa} {} {pb}/{pb}\n", pa + 1, pb + 1, pb + 1));
                }
            }
        }
    }
    assert!(text.len() > 4 << 20, "{} bytes: too few chunks", text.len());
    let plain = read_obj_plain(text.as_bytes()).expect("plain");
    assert!(plain.polygons_triangulated > 10_000);
    assert_eq!(plain, tobj(text.as_bytes()));
}

fn obj_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir).map(|entries| entries.flatten().map(|e| e.path()).collect()).unwrap_or_default();
    files.retain(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("obj")));
    files.sort();
    files
}

/// Every shipped OBJ and every real one (when `../shared/objects-real` is beside the clone) reads
/// the same either way, whichever reader `Mesh::load` takes for it.
#[test]
fn shipped_and_real_files_read_the_same_by_either_reader() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut files = obj_files(&root.join("objects"));
    assert!(files.len() >= 10, "shipped objects missing");
    files.extend(obj_files(&root.join("../shared/objects-real")));
    let mut plain_count = 0;
    for path in &files {
        let bytes = std::fs::read(path).unwrap();
        let by_tobj = read_obj_with_tobj(path, &bytes).unwrap();
        if let Some(plain) = read_obj_plain(&bytes) {
            plain_count += 1;
            assert_eq!(plain, by_tobj, "{}", path.display());
            // Cut in small chunks, as the fuzz target cuts its inputs, the result is the same.
            let chunked = graspy_core::mesh::io::read_obj_plain_in_chunks(&bytes, 4096);
            assert_eq!(chunked.as_ref(), Some(&by_tobj), "{} in 4 KB chunks", path.display());
        }
        assert_eq!(graspy_core::mesh::io::read_mesh_file(path).unwrap(), by_tobj, "{}", path.display());
    }
    // All of them are plain (the real YCB scans through their single `usemtl` line), so the
    // comparison above ran on every file.
    assert_eq!(plain_count, files.len(), "some files were not plain");
}

/// tobj trims a `usemtl` name as a str (a vertical tab is whitespace there) and refuses an empty
/// one; the plain reader trimmed ASCII whitespace only and accepted the file (a fuzz finding,
/// kept in fuzz/regressions/obj/).
#[test]
fn a_usemtl_name_of_whitespace_is_refused_as_tobj_refuses_it() {
    let text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl \u{b}\u{b}\u{c}\nf 1 2 3\n";
    assert_refused(text);
    assert!(read_obj_with_tobj(Path::new("t.obj"), text.as_bytes()).is_err());
}
