//! A parallel reader for "plain" OBJ files, the common case of large scanned and exported meshes,
//! that gives exactly what the tobj path of [`super::io`] gives, about three times faster on two
//! cores.
//!
//! tobj parses on one thread and sends every face corner through a hash map (it renumbers each
//! model's vertices by first use); on a 1,000,000-triangle file that was 0.5 s, two thirds of
//! graspy's whole load + analyze (`benches/README.md`). This reader splits the file into chunks at
//! line breaks, parses them on rayon's threads, and renumbers with a flat table.
//!
//! It is an accelerator, not a second OBJ implementation with its own rules: it accepts only
//! what it can read exactly as tobj reads it, and gives up (returns `None`) on anything else, in
//! which case the caller uses tobj, which also produces every error message. A file is plain when
//! - it is UTF-8, and its lines with other than ASCII characters are ones tobj ignores
//!   (comments, `mtllib`);
//! - its `v` lines have exactly three numbers (no `w`, no vertex colours);
//! - its faces have at least three corners, each `v`, `v/vt`, `v//vn` or `v/vt/vn` with non-zero
//!   integers without a `+` sign, all of them in range (relative, negative indices included);
//! - its `vt` and `vn` lines parse as tobj requires (2 and 3 numbers);
//! - it has no `l` lines, and at most one `o`/`g` line and one `usemtl` line (with a name), all
//!   before the first face, so that tobj would make exactly one model: one label, no "multiple
//!   objects" warning (the textured scans of YCB and the like have one `usemtl` line).
//!
//! Every other line tobj ignores (`#`, `s`, `mtllib`, unknown words) is ignored here too. Numbers
//! go through the same `f64::from_str` as tobj's `use_f64` build, so positions are bit-identical;
//! vertices are numbered by first use in the faces, as tobj numbers them. The tests in
//! `tests/obj_plain.rs` compare the two paths on hand-made edge cases and on every shipped
//! and real OBJ file.

use rayon::prelude::*;

use super::io::RawMesh;
use parry3d_f64::math::Vector;

/// Chunks are at least this long, so tiny files are parsed in one piece.
const MIN_CHUNK_BYTES: usize = 1 << 18;

/// A relative (negative) vertex index is stored as `local count + index - RELATIVE`, which is
/// negative for any file that fits in memory, and resolved once the chunk's offset is known.
const RELATIVE: i64 = 1 << 40;

/// What one chunk of lines holds, with indices as far as the chunk alone can resolve them.
#[derive(Default)]
struct Chunk {
    positions: Vec<Vector>,
    /// Vertex index per face corner: 0-based absolute, or relative as described at [`RELATIVE`].
    corners: Vec<i64>,
    /// Corners per face, in order.
    arities: Vec<u32>,
    texcoords: usize,
    normals: usize,
    texcoord_refs: Refs,
    normal_refs: Refs,
    /// `o` and `g` lines.
    groups: usize,
    /// `usemtl` lines.
    materials: usize,
    /// Whether an `o`, `g` or `usemtl` line came after a face of this chunk.
    split_after_face: bool,
}

/// The extreme texture-coordinate or normal indices a chunk's corners use: the largest absolute
/// (0-based) one, and the smallest relative one as `local count + index` (negative when it
/// reaches into earlier chunks).
#[derive(Clone, Copy)]
struct Refs {
    max_absolute: i64,
    min_relative: i64,
}

impl Default for Refs {
    fn default() -> Self {
        Refs { max_absolute: -1, min_relative: i64::MAX }
    }
}

impl Refs {
    fn note(&mut self, index: i64, local_count: usize) {
        if index > 0 {
            self.max_absolute = self.max_absolute.max(index - 1);
        } else {
            self.min_relative = self.min_relative.min(local_count as i64 + index);
        }
    }

    /// Whether every index refers to one of the `total` entries. tobj checks them only when the
    /// file has any of the kind, so a reference with none at all goes to the tobj path, where
    /// `io::read_obj_with_tobj` refuses it.
    fn in_range(self, offset: usize, total: usize) -> bool {
        if total == 0 {
            return self.max_absolute < 0 && self.min_relative == i64::MAX;
        }
        self.max_absolute < total as i64 && (self.min_relative == i64::MAX || offset as i64 + self.min_relative >= 0)
    }
}

/// Reads a plain OBJ file, or returns `None` when it is not plain (see the module docs).
pub(super) fn read(bytes: &[u8]) -> Option<RawMesh> {
    read_in_chunks(bytes, MIN_CHUNK_BYTES)
}

/// [`read`] with chunks of at least `min_chunk_bytes`: the fuzz target splits small files into
/// several chunks this way, so that the joins between chunks (offsets, relative indices) meet
/// hostile input too; the result must not depend on it.
pub(super) fn read_in_chunks(bytes: &[u8], min_chunk_bytes: usize) -> Option<RawMesh> {
    let chunks: Vec<Chunk> = split_at_lines(bytes, min_chunk_bytes.max(1)).into_par_iter().map(parse_chunk).collect::<Option<Vec<_>>>()?;

    // Where each chunk's vertices, texture coordinates and normals start in the whole file.
    let mut vertex_offsets = Vec::with_capacity(chunks.len());
    let (mut vertices, mut texcoords, mut normals) = (0usize, 0usize, 0usize);
    let (mut groups, mut materials) = (0, 0);
    let mut faces_seen = false;
    for chunk in &chunks {
        if chunk.split_after_face || (chunk.groups + chunk.materials > 0 && faces_seen) {
            return None; // a second model would start
        }
        groups += chunk.groups;
        materials += chunk.materials;
        faces_seen |= !chunk.arities.is_empty();
        vertex_offsets.push(vertices);
        vertices += chunk.positions.len();
        texcoords += chunk.texcoords;
        normals += chunk.normals;
    }
    if groups > 1 || materials > 1 || vertices >= u32::MAX as usize {
        return None;
    }
    let (mut texcoord_offset, mut normal_offset) = (0, 0);
    for chunk in &chunks {
        if !chunk.texcoord_refs.in_range(texcoord_offset, texcoords) || !chunk.normal_refs.in_range(normal_offset, normals) {
            return None;
        }
        texcoord_offset += chunk.texcoords;
        normal_offset += chunk.normals;
    }

    // Absolute vertex indices, checked.
    let mut chunks = chunks;
    let total = vertices as i64;
    let all_in_range = chunks.par_iter_mut().zip(vertex_offsets.par_iter()).all(|(chunk, &offset)| {
        chunk.corners.iter_mut().all(|c| {
            if *c < 0 {
                *c += RELATIVE + offset as i64;
            }
            (0..total).contains(c)
        })
    });
    if !all_in_range {
        return None;
    }

    // Number vertices by first use, as tobj does, and fan polygons into triangles.
    let positions: Vec<Vector> = chunks.iter_mut().flat_map(|c| std::mem::take(&mut c.positions)).collect();
    let mut renumbered = vec![u32::MAX; positions.len()];
    let mut raw = RawMesh::default();
    let n_corners: usize = chunks.iter().map(|c| c.corners.len()).sum();
    raw.triangles.reserve(n_corners / 3);
    let mut face = Vec::new();
    for chunk in &chunks {
        let mut corners = chunk.corners.iter();
        for &arity in &chunk.arities {
            face.clear();
            for &old in corners.by_ref().take(arity as usize) {
                let slot = &mut renumbered[old as usize];
                if *slot == u32::MAX {
                    *slot = raw.positions.len() as u32;
                    raw.positions.push(positions[old as usize]);
                }
                face.push(*slot);
            }
            if arity > 3 {
                raw.polygons_triangulated += 1;
            }
            for k in 1..face.len() - 1 {
                raw.triangles.push([face[0], face[k], face[k + 1]]);
            }
        }
    }
    Some(raw)
}

/// Splits the file into about two chunks per thread (at least `min_chunk_bytes` each), each
/// ending just after a line break (the last at the end of the file).
fn split_at_lines(bytes: &[u8], min_chunk_bytes: usize) -> Vec<&[u8]> {
    let pieces = (2 * rayon::current_num_threads()).min(bytes.len() / min_chunk_bytes).max(1);
    let mut chunks = Vec::with_capacity(pieces);
    let mut start = 0;
    for k in 1..=pieces {
        let target = (bytes.len() * k / pieces).max(start);
        let end = if k == pieces { bytes.len() } else { memchr::memchr(b'\n', &bytes[target..]).map_or(bytes.len(), |i| target + i + 1) };
        if end > start {
            chunks.push(&bytes[start..end]);
            start = end;
        }
    }
    chunks
}

/// Rust's `char::is_whitespace` restricted to ASCII, which is what tobj's `split_whitespace`
/// splits at (it includes the vertical tab, which `u8::is_ascii_whitespace` does not).
fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\n' | 0x0b | 0x0c | b'\r')
}

fn words(line: &[u8]) -> impl Iterator<Item = &[u8]> {
    line.split(|&b| is_space(b)).filter(|w| !w.is_empty())
}

fn parse_chunk(text: &[u8]) -> Option<Chunk> {
    // tobj fails on invalid UTF-8 (its error message is the one to give).
    std::str::from_utf8(text).ok()?;
    let mut chunk = Chunk::default();
    // About 40 bytes per line; vertices and faces are about half of them each in a mesh file.
    chunk.positions.reserve(text.len() / 80);
    chunk.arities.reserve(text.len() / 80);
    chunk.corners.reserve(3 * (text.len() / 80));
    let mut rest = text;
    while !rest.is_empty() {
        let (line, next) = match memchr::memchr(b'\n', rest) {
            Some(i) => (&rest[..i], &rest[i + 1..]),
            None => (rest, &rest[rest.len()..]),
        };
        rest = next;
        if !line.is_ascii() && !ignored_by_tobj(line) {
            return None; // Unicode spaces could split its words differently
        }
        let mut words = words(line);
        match words.next() {
            Some(b"v") => {
                let x = parse_float(words.next()?)?;
                let y = parse_float(words.next()?)?;
                let z = parse_float(words.next()?)?;
                if words.next().is_some() {
                    return None; // w or vertex colours: tobj's rules
                }
                chunk.positions.push(Vector::new(x, y, z));
            }
            Some(b"f") => {
                let mut arity = 0u32;
                for corner in words {
                    let mut parts = corner.split(|&b| b == b'/');
                    let v = parse_index(parts.next()?)?;
                    chunk.corners.push(if v > 0 { v - 1 } else { chunk.positions.len() as i64 + v - RELATIVE });
                    if let Some(vt) = parts.next() {
                        if !vt.is_empty() {
                            chunk.texcoord_refs.note(parse_index(vt)?, chunk.texcoords);
                        }
                    }
                    if let Some(vn) = parts.next() {
                        if !vn.is_empty() {
                            chunk.normal_refs.note(parse_index(vn)?, chunk.normals);
                        }
                    }
                    if parts.next().is_some() {
                        return None;
                    }
                    arity += 1;
                }
                if arity < 3 {
                    return None;
                }
                chunk.arities.push(arity);
            }
            Some(b"vt") => {
                parse_float(words.next()?)?;
                parse_float(words.next()?)?;
                chunk.texcoords += 1;
            }
            Some(b"vn") => {
                parse_float(words.next()?)?;
                parse_float(words.next()?)?;
                parse_float(words.next()?)?;
                chunk.normals += 1;
            }
            Some(b"o") | Some(b"g") => {
                chunk.groups += 1;
                chunk.split_after_face |= !chunk.arities.is_empty();
            }
            Some(b"usemtl") => {
                // tobj takes the name after the first space, trimmed as a str (Unicode
                // whitespace: a vertical tab too, which `trim_ascii` keeps), and fails on an
                // empty one. The chunk is UTF-8 and the cut is after an ASCII byte.
                let name = line.iter().position(|&b| b == b' ').and_then(|i| std::str::from_utf8(&line[i + 1..]).ok()).map(str::trim);
                if name.is_none_or(str::is_empty) {
                    return None;
                }
                chunk.materials += 1;
                chunk.split_after_face |= !chunk.arities.is_empty();
            }
            Some(b"l") => return None,
            _ => {} // blank, comments, `s`, `mtllib` and words tobj ignores
        }
    }
    Some(chunk)
}

/// Whether tobj ignores a line (comments, `mtllib`, unknown words), judged by its first word
/// as tobj splits it (at Unicode whitespace).
fn ignored_by_tobj(line: &[u8]) -> bool {
    let first = std::str::from_utf8(line).ok().and_then(|l| l.split_whitespace().next());
    !matches!(first, Some("v" | "vt" | "vn" | "f" | "l" | "o" | "g" | "usemtl"))
}

fn parse_float(word: &[u8]) -> Option<f64> {
    // SAFETY: `parse_chunk` checked that the chunk is UTF-8, and words are split at ASCII
    // bytes, so each is UTF-8 too (the checked conversion was 4 % of the load).
    unsafe { std::str::from_utf8_unchecked(word) }.parse().ok()
}

/// A non-zero index without a `+` sign and of at most 18 digits (tobj's `isize` parse accepts
/// more, and treats 0 specially; those files go to tobj).
fn parse_index(word: &[u8]) -> Option<i64> {
    let (negative, digits) = match word.split_first()? {
        (b'-', rest) => (true, rest),
        _ => (false, word),
    };
    if digits.is_empty() || digits.len() > 18 {
        return None;
    }
    let mut value = 0i64;
    for &d in digits {
        if !d.is_ascii_digit() {
            return None;
        }
        value = 10 * value + (d - b'0') as i64;
    }
    if value == 0 {
        return None;
    }
    Some(if negative { -value } else { value })
}
