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
//!
//! **Hostile input.** Only regular files are read ([`read_input_file`]: a FIFO, a device or a
//! socket is refused by name), within [`Limits`] on bytes, vertices and faces. A count a file
//! announces is checked before memory is reserved for it: a binary STL's triangle count must
//! match the file's size, a PLY header's element counts must fit in the bytes after the header
//! (`check_ply_counts`). OBJ files announce nothing: their readers grow with the lines they
//! actually parse, a few times the file's bytes at most.

use std::cell::Cell;
use std::collections::{HashMap, HashSet};
use std::io::{BufReader, Cursor, Read};
use std::path::{Path, PathBuf};

use parry3d_f64::math::Vector;

use super::Warning;
use crate::error::{Error, IoCause, Result};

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

/// Vertices a mesh input may hold unless [`Limits`] say otherwise (`GRASPY_MAX_VERTICES`).
pub const DEFAULT_MAX_VERTICES: usize = 10_000_000;
/// Triangles a mesh input may hold, after polygons are split (`GRASPY_MAX_FACES`).
pub const DEFAULT_MAX_FACES: usize = 10_000_000;
/// Bytes a mesh file may have (`GRASPY_MAX_FILE_BYTES`): 4 GiB.
pub const DEFAULT_MAX_FILE_BYTES: u64 = 1 << 32;

/// Bounds on a mesh input, checked before memory is reserved for what a file announces.
///
/// `max_vertices` counts a file's vertex list (OBJ, PLY, arrays; an STL file has none, its
/// triangles' corners count as faces do); `max_faces` counts triangles after polygons are
/// split. The defaults keep a load within a few GB (graspy takes about 220 MB per million triangles to
/// load and analyse, 380 MB to plan); each can be raised or lowered by its environment variable
/// ([`Limits::from_env`]), read by the Python binding for every load.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    pub max_vertices: usize,
    pub max_faces: usize,
    pub max_file_bytes: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits { max_vertices: DEFAULT_MAX_VERTICES, max_faces: DEFAULT_MAX_FACES, max_file_bytes: DEFAULT_MAX_FILE_BYTES }
    }
}

impl Limits {
    /// The defaults, each replaced by its environment variable when set: `GRASPY_MAX_VERTICES`,
    /// `GRASPY_MAX_FACES` (below 2^31), `GRASPY_MAX_FILE_BYTES` (positive integers, `_`
    /// allowed between digits).
    pub fn from_env() -> Result<Limits> {
        fn read(name: &str, default: u64) -> Result<u64> {
            match std::env::var(name) {
                Err(std::env::VarError::NotPresent) => Ok(default),
                Ok(text) => match text.trim().replace('_', "").parse::<u64>() {
                    Ok(value) if value > 0 => Ok(value),
                    _ => Err(Error::InvalidArgument(format!("{name} must be a positive whole number, got '{text}'"))),
                },
                Err(std::env::VarError::NotUnicode(_)) => Err(Error::InvalidArgument(format!("{name} must be a positive whole number"))),
            }
        }
        let as_usize = |v: u64| usize::try_from(v).unwrap_or(usize::MAX);
        let max_faces = read("GRASPY_MAX_FACES", DEFAULT_MAX_FACES as u64)?;
        // The cleaner's edge table packs a face index into 31 bits.
        if max_faces >= 1 << 31 {
            return Err(Error::InvalidArgument(format!("GRASPY_MAX_FACES must be below 2^31 (2147483648), got {max_faces}")));
        }
        Ok(Limits {
            max_vertices: as_usize(read("GRASPY_MAX_VERTICES", DEFAULT_MAX_VERTICES as u64)?),
            max_faces: as_usize(max_faces),
            max_file_bytes: read("GRASPY_MAX_FILE_BYTES", DEFAULT_MAX_FILE_BYTES)?,
        })
    }

    /// The error for a count above `limit`; `head` says what, and ends with "more than".
    fn exceeded(path: &Path, head: String, limit: usize, variable: &str) -> Error {
        Error::TooLarge { path: path.to_path_buf(), reason: format!("{head} the limit of {limit} (set {variable} to change it)") }
    }

    /// Checks the vertex and face counts of a mesh read or announced.
    pub fn check(&self, path: &Path, vertices: usize, faces: usize) -> Result<()> {
        if vertices > self.max_vertices {
            return Err(Self::exceeded(path, format!("{vertices} vertices, more than"), self.max_vertices, "GRASPY_MAX_VERTICES"));
        }
        if faces > self.max_faces {
            return Err(Self::exceeded(path, format!("{faces} triangles, more than"), self.max_faces, "GRASPY_MAX_FACES"));
        }
        Ok(())
    }
}

/// Reads a mesh file, choosing the parser from the extension, within the default [`Limits`].
pub fn read_mesh_file(path: &Path) -> Result<RawMesh> {
    read_mesh_file_within(path, &Limits::default())
}

/// Reads a mesh file, choosing the parser from the extension, within `limits`.
pub fn read_mesh_file_within(path: &Path, limits: &Limits) -> Result<RawMesh> {
    // The file first: a directory or a missing file is named as such, whatever its name.
    let bytes = read_input_file(path, limits)?;
    let format = MeshFormat::from_path(path)?;
    read_mesh_bytes(path, format, bytes, limits)
}

/// Parses a mesh file's bytes as `format` (the fuzz targets call this), within `limits`.
pub fn read_mesh_bytes(path: &Path, format: MeshFormat, bytes: Vec<u8>, limits: &Limits) -> Result<RawMesh> {
    if bytes.is_empty() {
        return Err(Error::Empty { path: path.to_path_buf(), reason: "the file is empty (0 bytes)".into() });
    }
    let raw = match format {
        MeshFormat::Obj => read_obj(path, &bytes)?,
        MeshFormat::Stl => read_stl(path, bytes, limits)?,
        MeshFormat::Ply => read_ply(path, &bytes, limits)?,
    };
    // An STL file has no vertex list (each triangle has its own three corners), so only its
    // triangles count.
    let vertices = if format == MeshFormat::Stl { 0 } else { raw.positions.len() };
    limits.check(path, vertices, raw.triangles.len())?;
    if raw.triangles.is_empty() {
        return Err(Error::Empty {
            path: path.to_path_buf(),
            reason: format!("no triangles or polygons found in this {} file", format.name()),
        });
    }
    Ok(raw)
}

/// The bytes of an input file, which must be a regular file (after symlinks) of at most
/// `limits.max_file_bytes`.
///
/// The file is opened without blocking and checked on the open descriptor, so a FIFO (which
/// would block until a writer comes), a device (`/dev/zero` never ends) or a socket is refused
/// by name, also when it replaces a regular file between a check and the read.
pub fn read_input_file(path: &Path, limits: &Limits) -> Result<Vec<u8>> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK);
    }
    let mut file = options.open(path).map_err(|e| io_error(path, &e))?;
    let meta = file.metadata().map_err(|e| io_error(path, &e))?;
    if !meta.is_file() {
        return Err(Error::Io { path: path.to_path_buf(), reason: not_regular(&meta.file_type()).into(), cause: IoCause::Other });
    }
    if meta.len() > limits.max_file_bytes {
        return Err(Error::TooLarge {
            path: path.to_path_buf(),
            reason: format!(
                "{} bytes, more than the limit of {} (set GRASPY_MAX_FILE_BYTES to change it)",
                meta.len(),
                limits.max_file_bytes
            ),
        });
    }
    // The size is a hint (the file may grow while it is read); the limit holds either way.
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    (&mut file).take(limits.max_file_bytes.saturating_add(1)).read_to_end(&mut bytes).map_err(|e| io_error(path, &e))?;
    if bytes.len() as u64 > limits.max_file_bytes {
        return Err(Error::TooLarge {
            path: path.to_path_buf(),
            reason: format!("more than the limit of {} bytes (set GRASPY_MAX_FILE_BYTES to change it)", limits.max_file_bytes),
        });
    }
    Ok(bytes)
}

/// What a file that is not regular is, for the message refusing it.
fn not_regular(kind: &std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if kind.is_fifo() {
            return "is a FIFO (named pipe), not a regular file";
        }
        if kind.is_char_device() || kind.is_block_device() {
            return "is a device, not a regular file";
        }
        if kind.is_socket() {
            return "is a socket, not a regular file";
        }
    }
    if kind.is_dir() {
        return "is a directory";
    }
    "is not a regular file"
}

fn io_error(path: &Path, e: &std::io::Error) -> Error {
    let reason = match e.kind() {
        std::io::ErrorKind::NotFound => "no such file".to_string(),
        std::io::ErrorKind::PermissionDenied => "permission denied".to_string(),
        std::io::ErrorKind::IsADirectory => "is a directory".to_string(),
        #[cfg(unix)]
        _ if e.raw_os_error() == Some(libc::ELOOP) => "too many levels of symbolic links (a symlink loop?)".to_string(),
        _ => e.to_string(),
    };
    let cause = match e.kind() {
        std::io::ErrorKind::NotFound => IoCause::NotFound,
        std::io::ErrorKind::PermissionDenied => IoCause::PermissionDenied,
        _ => IoCause::Other,
    };
    Error::Io { path: path.to_path_buf(), reason, cause }
}

fn parse_error(path: &Path, format: MeshFormat, reason: impl Into<String>) -> Error {
    // Parsers quote the input in their messages; it must not break the line.
    Error::Parse { path: path.to_path_buf(), format: format.name(), reason: crate::error::one_line(&reason.into()) }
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
fn read_obj(path: &Path, bytes: &[u8]) -> Result<RawMesh> {
    match super::obj_plain::read(bytes) {
        Some(raw) => Ok(raw),
        None => read_obj_with_tobj(path, bytes),
    }
}

/// The plain-OBJ reader alone: `None` when the text is not plain and tobj must read it.
#[doc(hidden)]
pub fn read_obj_plain(bytes: &[u8]) -> Option<RawMesh> {
    super::obj_plain::read(bytes)
}

/// The plain-OBJ reader with chunks of at least `min_chunk_bytes` (the fuzz target's way to
/// split small files): the same result as [`read_obj_plain`] for any chunk size.
#[doc(hidden)]
pub fn read_obj_plain_in_chunks(bytes: &[u8], min_chunk_bytes: usize) -> Option<RawMesh> {
    super::obj_plain::read_in_chunks(bytes, min_chunk_bytes)
}

/// Reads OBJ text with tobj alone: the reference for the plain reader, which the tests compare
/// against this.
#[doc(hidden)]
pub fn read_obj_with_tobj(path: &Path, bytes: &[u8]) -> Result<RawMesh> {
    // tobj refuses text that is not UTF-8 only when it reaches the bad line, after exporting the
    // models before it, and the checks below need the whole text.
    let Ok(text) = std::str::from_utf8(bytes) else {
        return Err(parse_error(path, MeshFormat::Obj, obj_error_text(&tobj::LoadError::ReadError)));
    };
    if let Some(reason) = check_face_indices(text) {
        return Err(parse_error(path, MeshFormat::Obj, reason));
    }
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
            // Names are the file's text: one line, and not a whole file's worth of it.
            crate::error::one_line(&format!(
                "the file holds {} objects ({}); they were merged into one mesh",
                named.len(),
                names.join(", ")
            )),
        ));
    }
    Ok(raw)
}

/// Why a file's faces refer to vertices, texture coordinates or normals it does not have, if
/// they do; tobj gets the file only when this finds nothing (points and lines are not
/// surface, and are left out).
///
/// tobj checks a face's `vt` and `vn` indices only when the file has lines of that kind, so
/// `f 1/7 2/7 3/7` in a file without `vt` lines passed without a word (graspy uses neither, but
/// such a file is broken and says so); and it resolves indices with unchecked arithmetic, so an
/// index beyond the file's counts (`f 1/-9223372036854775808 ...`, or 0, which OBJ does not
/// have) overflowed, or was taken as "no index". Here every index must be 1..=n (n: the
/// file's lines of its kind) or -1..=-m (m: those before it).
fn check_face_indices(text: &str) -> Option<String> {
    const KINDS: [(&str, &str); 3] = [
        ("vertex", "vertices ('v' lines)"),
        ("texture coordinate", "texture coordinates ('vt' lines)"),
        ("normal", "normals ('vn' lines)"),
    ];
    // Split as tobj splits.
    let lines = || text.lines().map(str::split_whitespace);
    let kind_of = |word: &str| match word {
        "v" => Some(0),
        "vt" => Some(1),
        "vn" => Some(2),
        _ => None,
    };
    let mut total = [0i64; 3];
    for mut words in lines() {
        if let Some(k) = words.next().and_then(kind_of) {
            total[k] += 1;
        }
    }
    let mut so_far = [0i64; 3];
    for mut words in lines() {
        match words.next() {
            Some(word @ ("v" | "vt" | "vn")) => so_far[kind_of(word).unwrap_or(0)] += 1,
            Some("f") => {
                for corner in words {
                    for (k, part) in corner.split('/').take(3).enumerate() {
                        if part.is_empty() {
                            continue;
                        }
                        // What does not parse is tobj's to refuse (a malformed face).
                        let Ok(index) = part.parse::<i64>() else { continue };
                        let (what, plural) = KINDS[k];
                        let known = if index < 0 { so_far[k] } else { total[k] };
                        if index == 0 {
                            return Some(format!("a face refers to {what} 0 (OBJ indices start at 1)"));
                        }
                        if index.unsigned_abs() > known as u64 {
                            return Some(if total[k] == 0 {
                                format!("a face refers to a {what}, but the file has no {plural}")
                            } else if index < 0 {
                                format!("a face refers to {what} {index}, but only {known} {plural} come before it")
                            } else {
                                format!("a face refers to {what} {index}, but the file has only {known} {plural}")
                            });
                        }
                    }
                }
            }
            _ => {}
        }
    }
    None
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

fn read_stl(path: &Path, mut bytes: Vec<u8>, limits: &Limits) -> Result<RawMesh> {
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
        // The file's size matched the count, so this much memory is about 1.5x its bytes.
        let n = announced.unwrap_or(0);
        limits.check(path, 0, n)?;
        raw.positions.reserve_exact(3 * n);
        raw.triangles.reserve_exact(n);
    }
    for (index, triangle) in reader.enumerate() {
        let triangle = triangle.map_err(|e| parse_error(path, MeshFormat::Stl, format!("triangle {index}: {e}")))?;
        if index >= limits.max_faces {
            return Err(Limits::exceeded(path, "more triangles than".into(), limits.max_faces, "GRASPY_MAX_FACES"));
        }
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

fn read_ply(path: &Path, bytes: &[u8], limits: &Limits) -> Result<RawMesh> {
    let mut reader = Reader::new(Cursor::new(bytes));
    let vertex_parser = Parser::<PlyVertex>::new();
    let face_parser = Parser::<PlyFace>::new();
    let ignored_parser = Parser::<PlyIgnored>::new();
    let header = vertex_parser.read_header(&mut reader).map_err(|e| parse_error(path, MeshFormat::Ply, first_line(&e.to_string())))?;
    check_ply_counts(path, &header, bytes.len() as u64 - reader.get_ref().position(), limits)?;
    let binary = header.encoding != ply_rs_bw::ply::Encoding::Ascii;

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
                    match element.properties.get(axis).map(|p| &p.data_type) {
                        None => return Err(parse_error(path, MeshFormat::Ply, format!("the vertex element has no '{axis}' property"))),
                        Some(ply_rs_bw::ply::PropertyType::List(..)) => {
                            return Err(parse_error(
                                path,
                                MeshFormat::Ply,
                                format!("the vertex property '{axis}' is a list, not a number"),
                            ));
                        }
                        Some(_) => {}
                    }
                }
                let vertices = vertex_parser.read_payload_for_element(&mut reader, element, &header).map_err(fail)?;
                raw.positions = vertices.into_iter().map(|v| Vector::new(v.0[0], v.0[1], v.0[2])).collect();
                saw_vertices = true;
            }
            // A binary element without properties takes no bytes, and its count only says how
            // long to loop doing nothing (4294967295 times, for one hostile header).
            _ if binary && element.properties.is_empty() => {}
            "face" => {
                use ply_rs_bw::ply::{PropertyType, ScalarType};
                let indices = element.properties.get("vertex_indices").or_else(|| element.properties.get("vertex_index"));
                match indices.map(|p| &p.data_type) {
                    None if element.count > 0 => {
                        return Err(parse_error(path, MeshFormat::Ply, "the face element has no 'vertex_indices' list"));
                    }
                    Some(PropertyType::List(_, ScalarType::Float | ScalarType::Double)) | Some(PropertyType::Scalar(_)) => {
                        return Err(parse_error(path, MeshFormat::Ply, "the face element's 'vertex_indices' must be a list of integers"));
                    }
                    _ => {}
                }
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
        if raw.triangles.len() > limits.max_faces {
            return Err(Limits::exceeded(path, "more triangles than".into(), limits.max_faces, "GRASPY_MAX_FACES"));
        }
    }
    Ok(raw)
}

/// Checks a PLY header's element counts before anything is read for them: the vertex and face
/// counts against `limits`, and every count against the `remaining` bytes after the header,
/// which must hold at least the smallest encoding of that many elements (binary: the sizes of
/// the scalars and list lengths; ASCII: one character and a separator per value, one line per
/// element). List lengths need no check here: a list's values are read one by one and the
/// reader reserves at most a bounded amount ahead, so a list can only be as long as the bytes
/// that hold it.
fn check_ply_counts(path: &Path, header: &ply_rs_bw::ply::Header, remaining: u64, limits: &Limits) -> Result<()> {
    use ply_rs_bw::ply::{Encoding, PropertyType, ScalarType};
    let size = |t: &ScalarType| -> u64 {
        match t {
            ScalarType::Char | ScalarType::UChar => 1,
            ScalarType::Short | ScalarType::UShort => 2,
            ScalarType::Int | ScalarType::UInt | ScalarType::Float => 4,
            ScalarType::Double => 8,
        }
    };
    let binary = header.encoding != Encoding::Ascii;
    let mut needed: u64 = 0;
    for (_, element) in &header.elements {
        let count = element.count as u64;
        match element.name.as_str() {
            "vertex" if element.count > limits.max_vertices => {
                return Err(Limits::exceeded(
                    path,
                    format!("the header announces {count} vertices, more than"),
                    limits.max_vertices,
                    "GRASPY_MAX_VERTICES",
                ));
            }
            "face" if element.count > limits.max_faces => {
                return Err(Limits::exceeded(
                    path,
                    format!("the header announces {count} faces, more than"),
                    limits.max_faces,
                    "GRASPY_MAX_FACES",
                ));
            }
            _ => {}
        }
        let per_element: u64 = if binary {
            element
                .properties
                .values()
                .map(|p| match &p.data_type {
                    PropertyType::Scalar(t) => size(t),
                    PropertyType::List(index, _) => size(index),
                })
                .sum()
        } else {
            (2 * element.properties.len() as u64).max(1)
        };
        needed = needed.saturating_add(count.saturating_mul(per_element));
        // ASCII: the last line may end without a line break.
        if needed > remaining + u64::from(!binary) {
            return Err(parse_error(
                path,
                MeshFormat::Ply,
                format!(
                    "the header announces {count} '{}' elements, but the {remaining} bytes after it cannot hold them (truncated or corrupt)",
                    element.name
                ),
            ));
        }
    }
    Ok(())
}

fn first_line(s: &str) -> String {
    s.lines().next().unwrap_or("").trim().to_string()
}

/// A path used in messages when a mesh was not read from a file.
pub fn memory_path(name: &str) -> PathBuf {
    PathBuf::from(name)
}
