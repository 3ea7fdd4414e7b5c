//! The bodies of the fuzz targets (`fuzz/`, cargo-fuzz with libFuzzer), here so that the fuzz
//! crate and the regression test (`tests/fuzz_regressions.rs`, which replays every kept input
//! under `fuzz/regressions/`) run the same checks.
//!
//! Each function takes any bytes, must not panic, and panics (a finding) when an invariant
//! does not hold: an error is one line naming its source, a mesh that loads has every index in
//! range and finite vertices, its labels run parallel to its faces, a hand that validates
//! survives a JSON round trip. Inputs run under small [`Limits`] so that a run stays fast; the
//! limits' own errors are checked like any other.

use std::path::Path;

use crate::analyze::{analyze, AnalyzeOptions};
use crate::hand::Hand;
use crate::mesh::io::{read_mesh_bytes, read_obj_plain, read_obj_plain_in_chunks, read_obj_with_tobj, Limits, MeshFormat, RawMesh};
use crate::mesh::{clean, LoadOptions, Mesh, Vector};
use crate::Error;

/// Meshes with more faces are read and cleaned but not analysed.
const ANALYZE_MAX_FACES: usize = 500;

/// Small enough that each execution stays in milliseconds.
const LIMITS: Limits = Limits { max_vertices: 20_000, max_faces: 20_000, max_file_bytes: 1 << 20 };

/// A message has no control character: no line break, no terminal escape sequence.
fn check_line(message: &str) {
    assert!(!message.chars().any(char::is_control), "a message with a line break or control character: {message:?}");
    // A source name, a reason, and at most one parser excerpt of ONE_LINE_MAX characters.
    assert!(message.chars().count() <= 2 * crate::error::ONE_LINE_MAX, "a message of {} characters", message.chars().count());
}

/// An error's message is one line, and names `source` when it has one.
fn check_error(error: &Error, source: &str) {
    let message = error.to_string();
    check_line(&message);
    if !matches!(error, Error::InvalidArgument(_)) {
        assert!(message.starts_with(source), "a message that does not start with its source {source}: {message:?}");
    }
}

fn check_raw(raw: &RawMesh) {
    let n = raw.positions.len();
    assert!(raw.triangles.iter().flatten().all(|&i| (i as usize) < n), "a triangle index out of range");
    assert!(raw.labels.is_empty() || raw.labels.len() == raw.triangles.len(), "labels not parallel to the triangles");
}

/// A mesh file's bytes in `format`, read, cleaned and analysed as `graspy analyze` does.
pub fn mesh_file(format: MeshFormat, data: &[u8]) {
    let name = match format {
        MeshFormat::Obj => "fuzz.obj",
        MeshFormat::Stl => "fuzz.stl",
        MeshFormat::Ply => "fuzz.ply",
    };
    let path = Path::new(name);
    if format == MeshFormat::Obj {
        obj_readers_agree(path, data);
    }
    let raw = match read_mesh_bytes(path, format, data.to_vec(), &LIMITS) {
        Ok(raw) => raw,
        Err(e) => return check_error(&e, name),
    };
    check_raw(&raw);
    let options = LoadOptions { limits: LIMITS, ..Default::default() };
    match Mesh::from_raw(path, raw, &options) {
        Ok(mesh) => check_mesh(&mesh, name),
        Err(e) => check_error(&e, name),
    }
}

/// The plain OBJ reader promises tobj's result bit for bit on every file it accepts, in however
/// many chunks it reads the file (a few bytes each here, where real files are cut in 256 KB).
fn obj_readers_agree(path: &Path, data: &[u8]) {
    let bits = |raw: &RawMesh| raw.positions.iter().map(|p| p.to_array().map(f64::to_bits)).collect::<Vec<_>>();
    let whole = read_obj_plain(data);
    let chunk = 1 + data.first().map_or(0, |&b| b as usize % 64);
    let chunked = read_obj_plain_in_chunks(data, chunk);
    assert_eq!(whole.is_some(), chunked.is_some(), "the plain reader's answer depends on its chunks ({chunk} bytes)");
    if let (Some(a), Some(b)) = (&whole, &chunked) {
        assert_eq!(bits(a), bits(b), "positions depend on the chunks ({chunk} bytes)");
        assert_eq!(a.triangles, b.triangles, "triangles depend on the chunks ({chunk} bytes)");
        assert_eq!(a.polygons_triangulated, b.polygons_triangulated);
    }
    let Some(plain) = whole else { return };
    let tobj = match read_obj_with_tobj(path, data) {
        Ok(raw) => raw,
        Err(e) => panic!("the plain reader accepted what tobj refuses: {e}"),
    };
    assert_eq!(bits(&plain), bits(&tobj), "positions differ between the plain reader and tobj");
    assert_eq!(plain.triangles, tobj.triangles, "triangles differ between the plain reader and tobj");
    assert_eq!(plain.labels, tobj.labels, "labels differ between the plain reader and tobj");
    assert_eq!(plain.polygons_triangulated, tobj.polygons_triangulated);
    assert_eq!(plain.warnings, tobj.warnings);
}

fn check_mesh(mesh: &Mesh, name: &str) {
    let (vertices, triangles) = (mesh.vertices(), mesh.triangles());
    assert!(!triangles.is_empty(), "a mesh without faces loaded");
    assert!(triangles.iter().flatten().all(|&i| (i as usize) < vertices.len()), "a cleaned index out of range");
    assert!(vertices.iter().all(|v| v.is_finite()), "a cleaned vertex not finite");
    assert_eq!(mesh.face_labels().len(), triangles.len());
    assert_eq!(mesh.report.faces, triangles.len());
    assert_eq!(mesh.report.vertices, vertices.len());
    for w in &mesh.warnings {
        check_line(&w.message);
    }
    // The analysis of a large mesh runs the code a small one runs, for longer: leaving it out
    // above this size keeps the readers' targets at thousands of executions per second.
    if triangles.len() > ANALYZE_MAX_FACES {
        return;
    }
    let hand = Hand::preset("generic").expect("the generic preset");
    if let Err(e) = analyze(mesh, None, &AnalyzeOptions::new(hand)) {
        check_error(&e, name);
    }
}

/// Vertex and face arrays decoded from the bytes (a small grid of coordinates, so that
/// coincident vertices, degenerate and duplicate faces are common), cleaned directly and
/// through [`Mesh::from_arrays`].
///
/// Layout: byte 0 picks the weld tolerance, byte 1 the vertex count (1-64), then three bytes
/// per vertex (signed grid coordinates), then three bytes per face (indices modulo the vertex
/// count) with a fourth as its label.
pub fn clean_arrays(data: &[u8]) {
    if data.len() < 2 {
        return;
    }
    const TOLERANCES: [f64; 8] = [1e-6, 0.0, 1e-12, 1e-3, 0.05, 0.3, 1.0, 10.0];
    let tolerance = TOLERANCES[data[0] as usize % TOLERANCES.len()];
    let n = data[1] as usize % 64 + 1;
    let rest = &data[2..];
    let take = (3 * n).min(rest.len());
    let scale = if data[0] >= 128 { 1e-3 } else { 1.0 };
    let mut positions: Vec<Vector> = rest[..take]
        .chunks(3)
        .filter(|c| c.len() == 3)
        .map(|c| Vector::new(c[0] as i8 as f64, c[1] as i8 as f64, c[2] as i8 as f64) * scale)
        .collect();
    if positions.is_empty() {
        positions.push(Vector::ZERO);
    }
    let n = positions.len();
    let mut triangles = Vec::new();
    let mut labels = Vec::new();
    for c in rest[take..].chunks_exact(4) {
        triangles.push([c[0] as u32 % n as u32, c[1] as u32 % n as u32, c[2] as u32 % n as u32]);
        labels.push(c[3] as u32 % 4);
    }
    if labels.iter().all(|&l| l == 0) {
        labels.clear();
    }
    let cleaned = clean::clean(&positions, &triangles, labels.clone(), tolerance);
    assert!(cleaned.triangles.iter().flatten().all(|&i| (i as usize) < cleaned.vertices.len()), "a cleaned index out of range");
    assert!(cleaned.labels.is_empty() == labels.is_empty() || cleaned.triangles.is_empty());
    assert!(cleaned.labels.is_empty() || cleaned.labels.len() == cleaned.triangles.len(), "labels not parallel to the faces");
    assert_eq!(cleaned.report.faces, cleaned.triangles.len());
    assert_eq!(cleaned.report.vertices, cleaned.vertices.len());
    assert!(cleaned.triangles.iter().all(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2]), "a face repeats a vertex after cleaning");
    assert!(cleaned.report.watertight <= cleaned.report.closed, "watertight but not closed");
    let options = LoadOptions { relative_weld_tolerance: tolerance, limits: LIMITS, ..Default::default() };
    match Mesh::from_arrays("fuzz-arrays", positions, triangles, &options) {
        Ok(mesh) => check_mesh(&mesh, "fuzz-arrays"),
        Err(e) => check_error(&e, "fuzz-arrays"),
    }
}

/// A hand file's text, as TOML and as JSON: an error is one line naming the file; a hand that
/// validates survives a JSON round trip.
pub fn hand_text(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    for (name, parsed) in [("fuzz.toml", Hand::from_toml("fuzz.toml", text)), ("fuzz.json", Hand::from_json("fuzz.json", text))] {
        match parsed {
            Ok(hand) => {
                let json = serde_json::to_string(&hand).expect("a valid hand serialises");
                if let Err(e) = Hand::from_json("round-trip.json", &json) {
                    panic!("a hand that validated does not survive a JSON round trip: {e}\n{json}");
                }
            }
            Err(e) => check_error(&e, name),
        }
    }
}

/// A calibration's camera list (JSON text): an error is one line; each camera of a list that
/// validates projects the point on its axis one metre ahead to a finite pixel.
pub fn calibration_text(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else { return };
    match crate::stereo::camera::cameras_from_json(text) {
        Ok(cameras) => {
            for camera in cameras {
                let pixel = camera.project_camera(&nalgebra::Point3::new(0.0, 0.0, 1.0));
                assert!(pixel.is_some_and(|p| p.iter().all(|v| v.is_finite())), "a camera that validated projects its axis to {pixel:?}");
            }
        }
        Err(message) => check_line(&message),
    }
}

/// A grasps file's text as a document, a list of grasps and one grasp
/// ([`crate::grasps_file`]): an error is one line; a document that validates validates again
/// once written back out.
pub fn grasps_text(data: &[u8]) {
    use crate::grasps_file::{validate_text, Shape};
    let Ok(text) = std::str::from_utf8(data) else { return };
    for shape in [Shape::Document, Shape::Grasps, Shape::Grasp] {
        match validate_text(text, shape, 0) {
            Ok(()) => {
                let value: serde_json::Value = serde_json::from_str(text).expect("validated text is JSON");
                let again = serde_json::to_string(&value).expect("a JSON value serialises");
                if let Err(e) = validate_text(&again, shape, 0) {
                    panic!("a {shape:?} that validated does not validate once written out: {e}\n{again}");
                }
            }
            Err(e) => check_line(&e.to_string()),
        }
    }
}
