//! Reading OBJ, STL and PLY files into a raw triangle soup.
//!
//! Each format goes through a maintained crate: `tobj` (OBJ), `stl_io` (STL, binary and ASCII)
//! and `ply-rs-bw` (PLY, ASCII and binary; the maintained fork of `ply-rs`). Plain OBJ files,
//! the common case of large meshes, are read by `obj_plain` in parallel, tested to give
//! tobj's result bit for bit; tobj reads every other OBJ file and gives every OBJ error. This
//! module only adapts their output to one shape, [`RawMesh`], and turns their failures into
//! one-line [`Error`]s that name the file. Cleaning (welding, degenerate faces, orientation)
//! happens in [`super::clean`].
//!
//! Besides geometry, each triangle gets a **label** (see [`RawMesh::labels`]): OBJ files give
//! one per group or object and material (the rule is in `read_obj`'s docs); STL and PLY files
//! have none, so all their triangles have label 0. The stereo detector treats edges between
//! faces of different labels as contours (a painted seam, a lid's edge on a flush surface).

use std::cell::Cell;
use std::collections::{HashMap, HashSet};
use std::io::{BufReader, Cursor, Read};
use std::path::{Path, PathBuf};

use parry3d_f64::math::Vector;

use super::Warning;
use crate::error::{Error, Result};

/// Mesh formats graspy reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshFormat {
    Obj,
    Stl,
    Ply,
}

impl MeshFormat {
    /// The format named by a file's extension (case-insensitive).
    pub fn from_path(path: &Path) -> Result<Self> {
        let ext = path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).unwrap_or_default();
        match ext.as_str() {
            "obj" => Ok(MeshFormat::Obj),
            "stl" => Ok(MeshFormat::Stl),
            "ply" => Ok(MeshFormat::Ply),
            _ => Err(Error::UnknownFormat {
                path: path.to_path_buf(),
                ext: if ext.is_empty() { "(none)".into() } else { format!(".{ext}") },
            }),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            MeshFormat::Obj => "OBJ",
            MeshFormat::Stl => "STL",
            MeshFormat::Ply => "PLY",
        }
    }
}

/// Triangles as a file gave them: positions and index triples, nothing merged or checked
/// beyond index range.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct RawMesh {
    pub positions: Vec<Vector>,
    pub triangles: Vec<[u32; 3]>,
    /// One label per triangle, or empty when every triangle has label 0 (STL, PLY, arrays, and
    /// OBJ files with a single group and material): an empty list costs nothing to carry
    /// through cleaning.
    pub labels: Vec<u32>,
    /// Polygons with more than three corners that were split into triangle fans.
    pub polygons_triangulated: usize,
    pub warnings: Vec<Warning>,
}

/// Reads a mesh file, choosing the parser from the extension.
pub fn read_mesh_file(path: &Path) -> Result<RawMesh> {
    let format = MeshFormat::from_path(path)?;
    let meta = std::fs::metadata(path).map_err(|e| io_error(path, &e))?;
    if meta.is_dir() {
        return Err(Error::Io { path: path.to_path_buf(), reason: "is a directory".into() });
    }
    if meta.len() == 0 {
        return Err(Error::Empty { path: path.to_path_buf(), reason: "the file is empty (0 bytes)".into() });
    }
    let raw = match format {
        MeshFormat::Obj => read_obj(path)?,
        MeshFormat::Stl => read_stl(path)?,
        MeshFormat::Ply => read_ply(path)?,
    };
    if raw.triangles.is_empty() {
        return Err(Error::Empty {
            path: path.to_path_buf(),
            reason: format!("no triangles or polygons found in this {} file", format.name()),
        });
    }
    Ok(raw)
}

fn io_error(path: &Path, e: &std::io::Error) -> Error {
    let reason = match e.kind() {
        std::io::ErrorKind::NotFound => "no such file".to_string(),
        std::io::ErrorKind::PermissionDenied => "permission denied".to_string(),
        _ => e.to_string(),
    };
    Error::Io { path: path.to_path_buf(), reason }
}

fn parse_error(path: &Path, format: MeshFormat, reason: impl Into<String>) -> Error {
    Error::Parse { path: path.to_path_buf(), format: format.name(), reason: reason.into() }
}

/// Appends a polygon as a triangle fan, checking its indices against `n_vertices`.
fn push_polygon(raw: &mut RawMesh, corners: &[u32], n_vertices: usize, path: &Path, format: MeshFormat) -> Result<()> {
    if let Some(bad) = corners.iter().find(|&&i| i as usize >= n_vertices) {
        return Err(parse_error(path, format, format!("a face refers to vertex {bad}, but the file has only {n_vertices} vertices")));
    }
    match corners.len() {
        0..=2 => {} // points and lines carry no surface
        3 => raw.triangles.push([corners[0], corners[1], corners[2]]),
        n => {
            raw.polygons_triangulated += 1;
            for k in 1..n - 1 {
                raw.triangles.push([corners[0], corners[k], corners[k + 1]]);
            }
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// OBJ

/// Reads an OBJ file with `tobj`, labelling each triangle by where it came from.
///
/// tobj splits a file into models: a new model starts at an `o` or `g` line (the two are
/// treated alike; the model takes the rest of the line as its name, `unnamed_object` before
/// the first one) and at a `usemtl` line that changes the material, in both cases only once
/// faces were given since the last split. The material stays in force across `o`/`g` lines.
/// Triangles of models with the same (name, material) share a label; labels are numbered
/// 0, 1, ... in the order the pairs first appear, counting only models that have faces. So
/// `g a / usemtl red / f .. / usemtl blue / f .. / g b / f .. / g a / usemtl red / f ..` gives
/// labels 0, 1, 2, 0 (`b` keeps `blue`).
///
/// A material is identified by its `usemtl` name alone; the `.mtl` file is never read (graspy
/// uses no material properties, and a missing or broken `.mtl` must not change the labels or
/// fail the load). tobj only tells materials apart when they are defined in a loaded `.mtl`, so
/// the file is first scanned for its `usemtl` names ([`usemtl_names`]) and tobj is handed a
/// material library defining exactly those, also when the file has no `mtllib` line.
///
/// Plain files (one model, at most one material: most large meshes) are read by
/// [`super::obj_plain`], in parallel, with the same result; tobj reads the rest and produces
/// every error.
fn read_obj(path: &Path) -> Result<RawMesh> {
    let bytes = std::fs::read(path).map_err(|e| io_error(path, &e))?;
    match super::obj_plain::read(&bytes) {
        Some(raw) => Ok(raw),
        None => read_obj_with_tobj(path, &bytes),
    }
}

/// The plain-OBJ reader alone: `None` when the text is not plain and tobj must read it.
#[doc(hidden)]
pub fn read_obj_plain(bytes: &[u8]) -> Option<RawMesh> {
    super::obj_plain::read(bytes)
}

/// Reads OBJ text with tobj alone: the reference for the plain reader, which the tests compare
/// against this.
#[doc(hidden)]
pub fn read_obj_with_tobj(path: &Path, bytes: &[u8]) -> Result<RawMesh> {
    let options = tobj::LoadOptions {
        // We triangulate ourselves so that we can count polygons; points and lines are not surface.
        triangulate: false,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let material_names = usemtl_names(bytes);
    // tobj consults the material library when it meets `usemtl`, so ours has to be loaded by
    // an `mtllib` line ahead of the file's own lines; its real `mtllib` lines load nothing.
    let preamble: &[u8] = if material_names.is_empty() { b"" } else { b"mtllib graspy-usemtl-names\n" };
    let mut reader = BufReader::new(Cursor::new(preamble).chain(bytes));
    let served = Cell::new(false);
    let material_loader = |_: &Path| -> tobj::MTLLoadResult {
        if material_names.is_empty() || served.replace(true) {
            return Ok(Default::default());
        }
        let materials = material_names.iter().map(|name| tobj::Material { name: name.clone(), ..Default::default() }).collect();
        let ids = material_names.iter().enumerate().map(|(i, name)| (name.clone(), i)).collect();
        Ok((materials, ids))
    };
    let (models, _materials) =
        tobj::load_obj_buf(&mut reader, &options, material_loader).map_err(|e| parse_error(path, MeshFormat::Obj, obj_error_text(&e)))?;

    let mut raw = RawMesh::default();
    // Per model, not per face: files rarely have more than a few models.
    let mut label_of: HashMap<(&str, Option<usize>), u32> = HashMap::new();
    // Distinct object names with faces, for the warning below (a model per material of one
    // object is still one object).
    let mut named: Vec<&str> = Vec::new();
    let mut seen_names: HashSet<&str> = HashSet::new();
    for model in &models {
        let mesh = &model.mesh;
        let base = raw.positions.len();
        if mesh.positions.len() % 3 != 0 {
            return Err(parse_error(path, MeshFormat::Obj, "vertex data is not a multiple of 3"));
        }
        raw.positions.extend(mesh.positions.chunks_exact(3).map(|p| Vector::new(p[0], p[1], p[2])));
        let n_total = raw.positions.len();
        let shift = |i: u32| i.saturating_add(base as u32);
        let before = raw.triangles.len();
        if mesh.face_arities.is_empty() {
            // All faces are triangles.
            for tri in mesh.indices.chunks(3) {
                let corners: Vec<u32> = tri.iter().map(|&i| shift(i)).collect();
                push_polygon(&mut raw, &corners, n_total, path, MeshFormat::Obj)?;
            }
        } else {
            let mut start = 0usize;
            for &arity in &mesh.face_arities {
                let end = start + arity as usize;
                if end > mesh.indices.len() {
                    return Err(parse_error(path, MeshFormat::Obj, "face list is truncated"));
                }
                let corners: Vec<u32> = mesh.indices[start..end].iter().map(|&i| shift(i)).collect();
                push_polygon(&mut raw, &corners, n_total, path, MeshFormat::Obj)?;
                start = end;
            }
        }
        if !mesh.indices.is_empty() && seen_names.insert(model.name.as_str()) {
            named.push(model.name.as_str());
        }
        let added = raw.triangles.len() - before;
        if added > 0 {
            let next = label_of.len() as u32;
            let label = *label_of.entry((model.name.as_str(), mesh.material_id)).or_insert(next);
            // The list stays empty while every label is 0; the first other label fills it in.
            if label != 0 && raw.labels.is_empty() {
                raw.labels.resize(before, 0);
            }
            if !raw.labels.is_empty() {
                raw.labels.resize(before + added, label);
            }
        }
    }
    if named.len() > 1 {
        let mut names: Vec<String> = named.iter().take(5).map(|n| format!("'{n}'")).collect();
        if named.len() > 5 {
            names.push("...".into());
        }
        raw.warnings.push(Warning::new(
            "multiple_objects",
            format!("the file holds {} objects ({}); they were merged into one mesh", named.len(), names.join(", ")),
        ));
    }
    Ok(raw)
}

/// The distinct names of an OBJ file's `usemtl` lines, in order of first use, read the way tobj
/// reads them (first word `usemtl`, the name is the rest of the line after the first space,
/// trimmed). A byte search for `usemtl`, small beside tobj's parse.
fn usemtl_names(bytes: &[u8]) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    let mut seen: HashSet<String> = HashSet::new();
    for hit in memchr::memmem::find_iter(bytes, b"usemtl") {
        let start = memchr::memrchr(b'\n', &bytes[..hit]).map_or(0, |i| i + 1);
        if !bytes[start..hit].iter().all(u8::is_ascii_whitespace) {
            continue; // a comment, a name, ...: not the line's first word
        }
        let end = memchr::memchr(b'\n', &bytes[hit..]).map_or(bytes.len(), |i| hit + i);
        let Ok(line) = std::str::from_utf8(&bytes[start..end]) else { continue };
        if line.split_whitespace().next() != Some("usemtl") {
            continue;
        }
        let name = line.split_once(' ').unwrap_or_default().1.trim();
        if !name.is_empty() && !seen.contains(name) {
            seen.insert(name.to_string());
            names.push(name.to_string());
        }
    }
    names
}

fn obj_error_text(e: &tobj::LoadError) -> String {
    use tobj::LoadError::*;
    match e {
        ReadError => "the file is not readable text (binary data or invalid UTF-8?)".into(),
        UnrecognizedCharacter => "unrecognized character".into(),
        PositionParseError => "a vertex position ('v' line) is not three numbers".into(),
        NormalParseError => "a vertex normal ('vn' line) is malformed".into(),
        TexcoordParseError => "a texture coordinate ('vt' line) is malformed".into(),
        FaceParseError => "a face ('f' line) is malformed".into(),
        FaceVertexOutOfBounds => "a face refers to a vertex that does not exist".into(),
        FaceTexCoordOutOfBounds | FaceNormalOutOfBounds => "a face refers to a texture coordinate or normal that does not exist".into(),
        other => format!("{other}"),
    }
}

// ---------------------------------------------------------------------------------------------
// STL

/// Size of a binary STL's header plus its triangle count.
const STL_BINARY_PREAMBLE: usize = 84;
/// Size of one binary STL triangle record.
const STL_BINARY_RECORD: usize = 50;

fn read_stl(path: &Path) -> Result<RawMesh> {
    let mut bytes = std::fs::read(path).map_err(|e| io_error(path, &e))?;
    let mut raw = RawMesh::default();

    // Decide binary vs ASCII from the size a binary file would have, because binary files that
    // begin with "solid" (SolidWorks and others write that) fool a prefix probe.
    let announced = (bytes.len() >= STL_BINARY_PREAMBLE).then(|| u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize);
    let binary_size = announced.map(|n| STL_BINARY_PREAMBLE + n * STL_BINARY_RECORD);
    let looks_ascii =
        bytes.iter().take(512).position(|b| !b.is_ascii_whitespace()).map(|start| bytes[start..].starts_with(b"solid")).unwrap_or(false);
    let is_binary = match binary_size {
        Some(size) if size == bytes.len() => true,
        Some(size) if !looks_ascii && size < bytes.len() => {
            raw.warnings.push(Warning::new(
                "stl_trailing_bytes",
                format!(
                    "binary STL has {} bytes after its {} announced triangles; they were ignored",
                    bytes.len() - size,
                    announced.unwrap_or(0)
                ),
            ));
            bytes.truncate(size);
            true
        }
        Some(size) if !looks_ascii => {
            let have = (bytes.len() - STL_BINARY_PREAMBLE) / STL_BINARY_RECORD;
            return Err(parse_error(
                path,
                MeshFormat::Stl,
                format!(
                    "truncated binary STL: the header announces {} triangles ({} bytes) but the file has {} bytes ({} whole triangles)",
                    announced.unwrap_or(0),
                    size,
                    bytes.len(),
                    have
                ),
            ));
        }
        _ => false,
    };
    if !is_binary && !looks_ascii {
        return Err(parse_error(
            path,
            MeshFormat::Stl,
            "neither a binary STL (size does not match its triangle count) nor an ASCII STL (does not start with 'solid')",
        ));
    }
    if is_binary && bytes.starts_with(b"solid") {
        // stl_io probes for ASCII by this prefix; the header is free-form, so neutralise it.
        bytes[..5].copy_from_slice(b"     ");
    }
    if !is_binary {
        // stl_io expects "solid " at the very start.
        let start = bytes.iter().position(|b| !b.is_ascii_whitespace()).unwrap_or(0);
        bytes.drain(..start);
    }

    let mut cursor = Cursor::new(bytes);
    let reader = stl_io::create_stl_reader(&mut cursor).map_err(|e| parse_error(path, MeshFormat::Stl, e.to_string()))?;
    if is_binary {
        let n = announced.unwrap_or(0);
        raw.positions.reserve_exact(3 * n);
        raw.triangles.reserve_exact(n);
    }
    for (index, triangle) in reader.enumerate() {
        let triangle = triangle.map_err(|e| parse_error(path, MeshFormat::Stl, format!("triangle {index}: {e}")))?;
        let base = raw.positions.len() as u32;
        for v in triangle.vertices.iter() {
            raw.positions.push(Vector::new(v[0] as f64, v[1] as f64, v[2] as f64));
        }
        raw.triangles.push([base, base + 1, base + 2]);
    }
    Ok(raw)
}

// ---------------------------------------------------------------------------------------------
// PLY

use ply_rs_bw::parser::{Parser, Reader};
use ply_rs_bw::ply::{Property, PropertyAccess, PropertyAccessResult};

#[derive(Default)]
struct PlyVertex([f64; 3]);

impl PropertyAccess for PlyVertex {
    fn new() -> Self {
        Self::default()
    }
    fn set_property(&mut self, key: &str, property: Property) -> PropertyAccessResult {
        let slot = match key {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            _ => return PropertyAccessResult::Ignored,
        };
        let value = match property {
            Property::Float(v) => v as f64,
            Property::Double(v) => v,
            Property::Char(v) => v as f64,
            Property::UChar(v) => v as f64,
            Property::Short(v) => v as f64,
            Property::UShort(v) => v as f64,
            Property::Int(v) => v as f64,
            Property::UInt(v) => v as f64,
            _ => return PropertyAccessResult::UnsupportedType,
        };
        self.0[slot] = value;
        PropertyAccessResult::Set
    }
}

#[derive(Default)]
struct PlyFace {
    corners: Vec<i64>,
}

impl PropertyAccess for PlyFace {
    fn new() -> Self {
        Self::default()
    }
    fn set_property(&mut self, key: &str, property: Property) -> PropertyAccessResult {
        if key != "vertex_indices" && key != "vertex_index" {
            return PropertyAccessResult::Ignored;
        }
        self.corners = match property {
            Property::ListChar(v) => v.into_iter().map(i64::from).collect(),
            Property::ListUChar(v) => v.into_iter().map(i64::from).collect(),
            Property::ListShort(v) => v.into_iter().map(i64::from).collect(),
            Property::ListUShort(v) => v.into_iter().map(i64::from).collect(),
            Property::ListInt(v) => v.into_iter().map(i64::from).collect(),
            Property::ListUInt(v) => v.into_iter().map(i64::from).collect(),
            _ => return PropertyAccessResult::UnsupportedType,
        };
        PropertyAccessResult::Set
    }
}

/// Elements graspy does not use (edges, materials, ...) still have to be read past.
struct PlyIgnored;

impl PropertyAccess for PlyIgnored {
    fn new() -> Self {
        PlyIgnored
    }
}

fn read_ply(path: &Path) -> Result<RawMesh> {
    let file = std::fs::File::open(path).map_err(|e| io_error(path, &e))?;
    let mut reader = Reader::new(std::io::BufReader::new(file));
    let vertex_parser = Parser::<PlyVertex>::new();
    let face_parser = Parser::<PlyFace>::new();
    let ignored_parser = Parser::<PlyIgnored>::new();
    let header = vertex_parser.read_header(&mut reader).map_err(|e| parse_error(path, MeshFormat::Ply, first_line(&e.to_string())))?;

    let mut raw = RawMesh::default();
    let mut faces: Vec<PlyFace> = Vec::new();
    let mut saw_vertices = false;
    for (_, element) in &header.elements {
        let fail = |e: ply_rs_bw::parser::ParseError| {
            parse_error(path, MeshFormat::Ply, format!("element '{}': {}", element.name, first_line(&e.to_string())))
        };
        match element.name.as_str() {
            "vertex" => {
                for axis in ["x", "y", "z"] {
                    if !element.properties.contains_key(axis) {
                        return Err(parse_error(path, MeshFormat::Ply, format!("the vertex element has no '{axis}' property")));
                    }
                }
                let vertices = vertex_parser.read_payload_for_element(&mut reader, element, &header).map_err(fail)?;
                raw.positions = vertices.into_iter().map(|v| Vector::new(v.0[0], v.0[1], v.0[2])).collect();
                saw_vertices = true;
            }
            "face" => {
                faces = face_parser.read_payload_for_element(&mut reader, element, &header).map_err(fail)?;
            }
            _ => {
                ignored_parser.read_payload_for_element(&mut reader, element, &header).map_err(fail)?;
            }
        }
    }
    if !saw_vertices {
        return Err(parse_error(path, MeshFormat::Ply, "the file declares no vertex element"));
    }
    let n = raw.positions.len();
    for face in &faces {
        if let Some(bad) = face.corners.iter().find(|&&i| i < 0 || i as usize >= n) {
            return Err(parse_error(path, MeshFormat::Ply, format!("a face refers to vertex {bad}, but the file has only {n} vertices")));
        }
        let corners: Vec<u32> = face.corners.iter().map(|&i| i as u32).collect();
        push_polygon(&mut raw, &corners, n, path, MeshFormat::Ply)?;
    }
    Ok(raw)
}

fn first_line(s: &str) -> String {
    s.lines().next().unwrap_or("").trim().to_string()
}

/// A path used in messages when a mesh was not read from a file.
pub fn memory_path(name: &str) -> PathBuf {
    PathBuf::from(name)
}
