//! Turning a raw triangle soup into a clean, consistently oriented surface, and saying
//! honestly what was wrong with it.
//!
//! The steps, in order:
//! 1. **Weld** vertices closer than `weld_tolerance` (relative to the bounding-box diagonal) by
//!    quantising to a grid of that cell size; vertices left on open edges get a second, exact
//!    neighbourhood search so that cracks straddling a cell boundary close too. Unreferenced
//!    vertices are dropped (they would distort extents).
//! 2. **Degenerate faces**: a face that repeats a vertex after welding is dropped at once. A
//!    sliver (distinct vertices, height below the weld tolerance) is geometrically part of the
//!    surface around it, so it stays for the topology and orientation steps (removing it first
//!    would open a zero-width crack and make a closed scan look open) and is dropped at the end.
//! 3. **Duplicate faces**: faces on the same three vertices are treated as a 2-chain: copies
//!    of the same orientation are kept once, and pairs of opposite orientation cancel (a
//!    coincident front and back face is a zero-thickness fin: it encloses nothing, and keeping
//!    one of them would open the surface). Scans pinched at a welded vertex produce these.
//! 4. **Topology**: every undirected edge is classified by how many faces use it: 1 = boundary
//!    (the mesh is open), 2 = manifold, more = non-manifold.
//! 5. **Orientation**: faces are flipped, by a breadth-first walk over manifold edges, so that
//!    neighbours traverse their shared edge in opposite directions. Each closed component is
//!    then turned outward (positive signed volume), except components nested inside an odd
//!    number of other closed components, which are cavities and face inward. Open components get
//!    the orientation with positive signed volume about their centroid — a best guess, reported.
//!
//! Face labels ride along: no step reorders faces (orientation only flips them in place), so
//! each step that drops faces drops their labels with the same test, and a surviving face keeps
//! its own label, except that a face kept for a group of duplicates takes the label of the
//! group's first face in file order. An empty label list (every face labelled 0) is passed
//! through untouched, so unlabelled meshes pay nothing.

use rayon::prelude::*;
use std::collections::HashMap;
use std::hash::BuildHasherDefault;
use std::sync::atomic::{AtomicU32, Ordering};

use super::hashing::CellHasher;

use parry3d_f64::math::Vector;

/// Weld tolerance relative to the bounding-box diagonal, unless the caller sets one.
pub const DEFAULT_RELATIVE_WELD_TOLERANCE: f64 = 1e-6;

/// What cleaning found and did; serialised as the `mesh` block of `graspy analyze --json`.
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct TopologyReport {
    pub input_vertices: usize,
    pub input_faces: usize,
    pub vertices: usize,
    pub faces: usize,
    /// Polygons with more than three corners split into triangle fans while reading.
    pub polygons_triangulated: usize,
    /// Vertices removed by welding (duplicates within the weld tolerance).
    pub merged_vertices: usize,
    /// Vertices no face refers to, dropped.
    pub unreferenced_vertices: usize,
    pub degenerate_faces: usize,
    pub duplicate_faces: usize,
    /// Coincident faces of opposite orientation removed together (zero-thickness fins).
    pub cancelled_face_pairs: usize,
    /// Edges used by exactly one face.
    pub boundary_edges: usize,
    /// Edges used by more than two faces.
    pub non_manifold_edges: usize,
    /// Connected pieces (faces linked through shared edges).
    pub bodies: usize,
    /// Every edge has exactly two faces, traversed in opposite directions (after orientation).
    pub watertight: bool,
    /// No boundary edges, and every edge is traversed equally often in both directions after
    /// orientation: the surface bounds a volume even if it is not 2-manifold.
    pub closed: bool,
    /// Closed pieces intersect each other, so integrals over the surface count the overlap twice.
    pub overlapping_bodies: bool,
    /// Whether the input's face winding was consistent between neighbours.
    pub input_winding_consistent: bool,
    /// Faces whose winding was flipped to make the surface consistent and outward.
    pub flipped_faces: usize,
    /// Manifold edges whose two faces could not be made consistent (non-orientable surface).
    pub orientation_conflicts: usize,
    /// The absolute weld tolerance used, in the mesh's units after scaling.
    pub weld_tolerance: f64,
}

/// A cleaned surface.
pub struct Cleaned {
    pub vertices: Vec<Vector>,
    pub triangles: Vec<[u32; 3]>,
    /// One label per surviving triangle, or empty when the input's labels were empty.
    pub labels: Vec<u32>,
    pub report: TopologyReport,
}

/// Runs all cleaning steps. `relative_tolerance` is a fraction of the bounding-box diagonal.
/// `labels` has one label per triangle, or is empty when all are 0.
pub fn clean(positions: &[Vector], triangles: &[[u32; 3]], labels: Vec<u32>, relative_tolerance: f64) -> Cleaned {
    assert!(labels.is_empty() || labels.len() == triangles.len(), "{} face labels for {} triangles", labels.len(), triangles.len());
    let used = used_vertices(positions.len(), triangles);
    let (lo, hi) = bounds_of_used(positions, used.as_deref());
    let diagonal = if lo.x.is_finite() { (hi - lo).length() } else { 0.0 };
    // No finer than 2^-52 of the diagonal (about one ulp of the coordinates): grid cells are
    // offsets from `lo` in tolerances, and below that they left the range of an i64 and
    // saturated, so that a tolerance of 0 welded the whole cup into one cell (6 vertices).
    let tolerance = (relative_tolerance * diagonal).max(diagonal * f64::EPSILON).max(f64::MIN_POSITIVE);
    let mut report =
        TopologyReport { input_vertices: positions.len(), input_faces: triangles.len(), weld_tolerance: tolerance, ..Default::default() };

    let (vertices, remap, unreferenced) = weld(positions, used.as_deref(), lo, tolerance);
    report.unreferenced_vertices = unreferenced;
    report.merged_vertices = positions.len() - unreferenced - vertices.len();
    let remapped: Vec<[u32; 3]> =
        triangles.par_iter().map(|t| [remap[t[0] as usize], remap[t[1] as usize], remap[t[2] as usize]]).collect();
    let (mut vertices, mut faces, mut labels) = drop_repeated_index_faces(vertices, remapped, labels, &mut report);

    let mut edges = EdgeTable::build(&faces, vertices.len());
    if let Some((kept, kept_labels)) = resolve_duplicates(&faces, &labels, &edges, &mut report) {
        faces = kept;
        labels = kept_labels;
        edges = EdgeTable::build(&faces, vertices.len());
    }
    if edges.boundary_edges > 0 {
        // Close cracks whose sides were quantised into neighbouring cells.
        if let Some(rep) = merge_close(&vertices, &edges.boundary_vertices(), lo, tolerance) {
            let before = vertices.len();
            let (compacted, compact_remap) = compact(&vertices, &faces, &rep);
            report.merged_vertices += before - compacted.len();
            let remapped = faces.iter().map(|t| t.map(|i| compact_remap[i as usize])).collect();
            let cleaned = drop_repeated_index_faces(compacted, remapped, labels, &mut report);
            vertices = cleaned.0;
            faces = cleaned.1;
            labels = cleaned.2;
            edges = EdgeTable::build(&faces, vertices.len());
            if let Some((kept, kept_labels)) = resolve_duplicates(&faces, &labels, &edges, &mut report) {
                faces = kept;
                labels = kept_labels;
                edges = EdgeTable::build(&faces, vertices.len());
            }
        }
    }
    let topology = Topology::from_edges(&edges, faces.len());

    report.input_winding_consistent = topology.inconsistent_manifold_edges == 0;
    report.boundary_edges = topology.boundary_edges;
    report.non_manifold_edges = topology.non_manifold_edges;

    let orientation = orient(&vertices, &mut faces, &topology);
    report.bodies = orientation.bodies;
    report.flipped_faces = orientation.flipped;
    report.orientation_conflicts = orientation.conflicts;
    report.overlapping_bodies =
        orientation.overlapping || (orientation.bodies > 1 && surface_passes_inside_itself(&vertices, &faces, diagonal));

    let balanced = edges.all_balanced(&orientation.face_flipped);
    report.closed = topology.boundary_edges == 0 && balanced && orientation.conflicts == 0;
    report.watertight = report.closed && topology.non_manifold_edges == 0;

    let (vertices, faces, labels) = drop_slivers(vertices, faces, labels, tolerance, &mut report);
    report.vertices = vertices.len();
    report.faces = faces.len();
    Cleaned { vertices, triangles: faces, labels, report }
}

/// The vertices the triangles refer to, in index order, or `None` when that is all of them
/// (the usual case, which then needs no list).
fn used_vertices(n_vertices: usize, triangles: &[[u32; 3]]) -> Option<Vec<u32>> {
    let mut referenced = vec![false; n_vertices];
    for t in triangles {
        for &i in t {
            referenced[i as usize] = true;
        }
    }
    if referenced.iter().all(|&r| r) {
        return None;
    }
    Some((0..n_vertices as u32).filter(|&i| referenced[i as usize]).collect())
}

/// The `k`-th used vertex (see [`used_vertices`]).
fn used_vertex(used: Option<&[u32]>, k: usize) -> u32 {
    used.map_or(k as u32, |u| u[k])
}

/// Axis-aligned bounds (min, max) of the used vertices; infinite when there are none.
fn bounds_of_used(positions: &[Vector], used: Option<&[u32]>) -> (Vector, Vector) {
    let n_used = used.map_or(positions.len(), <[u32]>::len);
    let empty = || (Vector::splat(f64::INFINITY), Vector::splat(f64::NEG_INFINITY));
    (0..n_used)
        .into_par_iter()
        .fold(empty, |(lo, hi), k| {
            let p = positions[used_vertex(used, k) as usize];
            (lo.min(p), hi.max(p))
        })
        .reduce(empty, |a, b| (a.0.min(b.0), a.1.max(b.1)))
}

/// Quantises the used vertices to cells of size `tolerance` from `lo` (their minimum corner)
/// and merges each cell. Returns the new vertices (ordered by first use in the original vertex
/// order), the old->new map and the number of unreferenced vertices.
fn weld(positions: &[Vector], used: Option<&[u32]>, lo: Vector, tolerance: f64) -> (Vec<Vector>, Vec<u32>, usize) {
    let n_used = used.map_or(positions.len(), <[u32]>::len);
    let unreferenced = positions.len() - n_used;
    let vertex = |k: usize| used_vertex(used, k);
    let cell = |p: Vector| -> [i64; 3] {
        let q = (p - lo) / tolerance;
        [q.x.floor() as i64, q.y.floor() as i64, q.z.floor() as i64]
    };
    // With the default tolerance there are at most 1e6 cells per axis, so a cell packs exactly
    // into 64 bits (21 bits per axis); a cell outside that range gets the key u64::MAX, which
    // no packed cell has, and sends the weld to the general path.
    const AXIS_BITS: u32 = 21;
    let keys: Vec<u64> = (0..n_used)
        .into_par_iter()
        .map(|k| {
            let c = cell(positions[vertex(k) as usize]);
            if c.iter().all(|&axis| (0..1i64 << AXIS_BITS).contains(&axis)) {
                ((c[0] as u64) << (2 * AXIS_BITS)) | ((c[1] as u64) << AXIS_BITS) | c[2] as u64
            } else {
                u64::MAX
            }
        })
        .collect();
    // Each cell is one welded vertex, represented by its lowest original index.
    let representative: Vec<u32> = if !keys.par_iter().any(|&k| k == u64::MAX) {
        // Hash the cells instead of sorting them (STL files repeat every vertex about six
        // times). The cells are split into shards by hash; each shard's task scans all keys in
        // index order and keeps its own, so the first vertex it sees in a cell is the cell's
        // lowest index whatever the thread count, and no keys are moved around to make shards.
        let shards = 2 * rayon::current_num_threads();
        let shard_of = |key: u64| (((key ^ (key >> 29)).wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 32) as usize) % shards;
        let representative: Vec<AtomicU32> = (0..positions.len()).into_par_iter().map(|_| AtomicU32::new(u32::MAX)).collect();
        (0..shards).into_par_iter().for_each(|shard| {
            let mut first: HashMap<u64, u32, BuildHasherDefault<CellHasher>> =
                HashMap::with_capacity_and_hasher(n_used / (4 * shards) + 16, Default::default());
            for (k, &key) in keys.iter().enumerate() {
                if shard_of(key) == shard {
                    let i = vertex(k);
                    // Each vertex belongs to one shard, so these stores never race.
                    representative[i as usize].store(*first.entry(key).or_insert(i), Ordering::Relaxed);
                }
            }
        });
        representative.into_par_iter().map(AtomicU32::into_inner).collect()
    } else {
        let mut keyed: Vec<([i64; 3], u32)> =
            (0..n_used).into_par_iter().map(|k| (cell(positions[vertex(k) as usize]), vertex(k))).collect();
        keyed.par_sort_unstable();
        let mut representative = vec![u32::MAX; positions.len()];
        let mut rep = u32::MAX;
        for (n, (key, i)) in keyed.iter().enumerate() {
            if n == 0 || keyed[n - 1].0 != *key {
                rep = *i;
            }
            representative[*i as usize] = rep;
        }
        representative
    };
    let mut remap = vec![u32::MAX; positions.len()];
    let mut vertices = Vec::new();
    for i in (0..n_used).map(vertex) {
        let rep = representative[i as usize] as usize;
        if remap[rep] == u32::MAX {
            remap[rep] = vertices.len() as u32;
            vertices.push(positions[rep]);
        }
        remap[i as usize] = remap[rep];
    }
    (vertices, remap, unreferenced)
}

/// Exact neighbourhood merge of the given vertices (within `tolerance`), by a hash grid over
/// the 27 neighbouring cells. Returns a union map (vertex -> representative) when anything merged.
fn merge_close(vertices: &[Vector], candidates: &[u32], lo: Vector, tolerance: f64) -> Option<Vec<u32>> {
    // Offsets from the minimum corner, as in the weld: at most 2^52 cells per axis.
    let cell = |p: Vector| -> (i64, i64, i64) {
        let q = (p - lo) / tolerance;
        (q.x.floor() as i64, q.y.floor() as i64, q.z.floor() as i64)
    };
    let mut grid: HashMap<(i64, i64, i64), Vec<u32>> = HashMap::new();
    for &v in candidates {
        grid.entry(cell(vertices[v as usize])).or_default().push(v);
    }
    let mut parent: Vec<u32> = (0..vertices.len() as u32).collect();
    let mut merged = false;
    for &v in candidates {
        let p = vertices[v as usize];
        let (cx, cy, cz) = cell(p);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(list) = grid.get(&(cx + dx, cy + dy, cz + dz)) {
                        for &w in list {
                            if w != v && (vertices[w as usize] - p).length() <= tolerance {
                                merged |= union(&mut parent, v, w);
                            }
                        }
                    }
                }
            }
        }
    }
    if !merged {
        return None;
    }
    Some((0..vertices.len() as u32).map(|v| find(&mut parent, v)).collect())
}

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        parent[x as usize] = parent[parent[x as usize] as usize];
        x = parent[x as usize];
    }
    x
}

/// Joins the sets of `a` and `b` (the smaller root wins); true if they were apart.
fn union(parent: &mut [u32], a: u32, b: u32) -> bool {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra == rb {
        return false;
    }
    parent[ra.max(rb) as usize] = ra.min(rb);
    true
}

/// Applies a representative map and renumbers the surviving, referenced vertices.
fn compact(vertices: &[Vector], faces: &[[u32; 3]], rep: &[u32]) -> (Vec<Vector>, Vec<u32>) {
    let mut remap = vec![u32::MAX; vertices.len()];
    let mut out = Vec::new();
    for t in faces {
        for &i in t {
            let r = rep[i as usize] as usize;
            if remap[r] == u32::MAX {
                remap[r] = out.len() as u32;
                out.push(vertices[r]);
            }
        }
    }
    let full: Vec<u32> = (0..vertices.len()).map(|i| remap[rep[i] as usize]).collect();
    (out, full)
}

/// The labels of the faces that `keep` accepts, in order (an empty list stays empty).
fn retain_labels(faces: &[[u32; 3]], labels: Vec<u32>, keep: impl Fn(&[u32; 3]) -> bool + Sync) -> Vec<u32> {
    if labels.is_empty() {
        return labels;
    }
    faces.par_iter().zip(labels.par_iter()).filter(|(t, _)| keep(t)).map(|(_, &label)| label).collect()
}

/// Drops faces that repeat a vertex (and their labels), then any vertex no surviving face uses.
fn drop_repeated_index_faces(
    vertices: Vec<Vector>,
    faces: Vec<[u32; 3]>,
    labels: Vec<u32>,
    report: &mut TopologyReport,
) -> (Vec<Vector>, Vec<[u32; 3]>, Vec<u32>) {
    let repeats = |t: &[u32; 3]| t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
    let dropped = faces.par_iter().filter(|t| repeats(t)).count();
    if dropped == 0 {
        // The weld numbered vertices by first use, so every vertex is already referenced.
        return (vertices, faces, labels);
    }
    let labels = retain_labels(&faces, labels, |t| !repeats(t));
    let kept: Vec<[u32; 3]> = faces.into_par_iter().filter(|t| !repeats(t)).collect();
    report.degenerate_faces += dropped;
    let (vertices, kept) = compact_faces(vertices, kept, report);
    (vertices, kept, labels)
}

fn compact_faces(vertices: Vec<Vector>, kept: Vec<[u32; 3]>, report: &mut TopologyReport) -> (Vec<Vector>, Vec<[u32; 3]>) {
    let identity: Vec<u32> = (0..vertices.len() as u32).collect();
    let (compacted, remap) = compact(&vertices, &kept, &identity);
    report.unreferenced_vertices += vertices.len() - compacted.len();
    let kept = kept.iter().map(|t| t.map(|i| remap[i as usize])).collect();
    (compacted, kept)
}

/// Duplicate faces share all three edges, so they meet in the edge table's runs. Applies the
/// 2-chain rule (module docs) and returns the surviving faces and their labels (a group's
/// survivor takes the label of the group's first face), or None when there were no duplicates.
fn resolve_duplicates(
    faces: &[[u32; 3]],
    labels: &[u32],
    edges: &EdgeTable,
    report: &mut TopologyReport,
) -> Option<(Vec<[u32; 3]>, Vec<u32>)> {
    let sorted = |f: u32| {
        let mut k = faces[f as usize];
        k.sort_unstable();
        k
    };
    // Two faces sharing an edge are duplicates exactly when their third vertices agree; the
    // vertex sums compare that without sorting.
    let sum = |f: u32| faces[f as usize].iter().map(|&v| v as u64).sum::<u64>();
    // Found in parallel (they are rare). An edge has a handful of faces in a real mesh, so
    // each run's pairs are compared directly; a long run (a hostile fan of 100,000 faces on
    // one edge, or 100,000 copies of one face) is sorted instead, so that the cost stays
    // n log n and each face is listed once per group rather than once per pair.
    const DIRECT: usize = 16;
    let duplicate_pairs: Vec<(u32, u32)> = edges
        .map_runs(Vec::new, |found, run| {
            if run.len() <= DIRECT {
                for i in 0..run.len() {
                    for j in i + 1..run.len() {
                        let (f, g) = (run[i].face(), run[j].face());
                        if sum(f) == sum(g) && sorted(f) == sorted(g) {
                            found.push((f, g));
                        }
                    }
                }
                return;
            }
            let mut keyed: Vec<([u32; 3], u32)> = run.iter().map(|h| (sorted(h.face()), h.face())).collect();
            keyed.sort_unstable();
            for group in keyed.chunk_by(|a, b| a.0 == b.0) {
                found.extend(group[1..].iter().map(|other| (group[0].1, other.1)));
            }
        })
        .concat();
    let mut groups: HashMap<[u32; 3], Vec<u32>> = HashMap::new();
    for (f, g) in duplicate_pairs {
        groups.entry(sorted(f)).or_default().extend([f, g]);
    }
    if groups.is_empty() {
        return None;
    }
    // Each pair was found on each of its three edges; a group is the set of its faces.
    for members in groups.values_mut() {
        members.sort_unstable();
        members.dedup();
    }
    let mut drop = vec![false; faces.len()];
    // (survivor, label of its group's first face), applied once the groups are resolved.
    let mut relabel: Vec<(u32, u32)> = Vec::new();
    for (key, members) in groups {
        // +1 when the face is an even permutation of its sorted vertices.
        let orientation = |f: u32| {
            let t = faces[f as usize];
            let first = t.iter().position(|&v| v == key[0]).unwrap_or(0);
            if t[(first + 1) % 3] == key[1] {
                1i64
            } else {
                -1
            }
        };
        let net: i64 = members.iter().map(|&f| orientation(f)).sum();
        let survivor = if net == 0 {
            report.cancelled_face_pairs += members.len() / 2;
            None
        } else {
            // The first face (in file order) with the surviving orientation stays.
            members.iter().copied().filter(|&f| orientation(f) == net.signum()).min()
        };
        for &f in &members {
            if Some(f) != survivor {
                drop[f as usize] = true;
                report.duplicate_faces += 1;
            }
        }
        if let (Some(kept), Some(&first)) = (survivor, members.iter().min()) {
            if !labels.is_empty() {
                relabel.push((kept, labels[first as usize]));
            }
        }
    }
    let kept_faces = faces.iter().zip(&drop).filter(|(_, &d)| !d).map(|(t, _)| *t).collect();
    let kept_labels = if labels.is_empty() {
        Vec::new()
    } else {
        let mut labels = labels.to_vec();
        for (face, label) in relabel {
            labels[face as usize] = label;
        }
        labels.iter().zip(&drop).filter(|(_, &d)| !d).map(|(&l, _)| l).collect()
    };
    Some((kept_faces, kept_labels))
}

/// Removes faces whose smallest height is within the weld tolerance (zero-area slivers), with
/// their labels.
fn drop_slivers(
    vertices: Vec<Vector>,
    faces: Vec<[u32; 3]>,
    labels: Vec<u32>,
    tolerance: f64,
    report: &mut TopologyReport,
) -> (Vec<Vector>, Vec<[u32; 3]>, Vec<u32>) {
    let is_sliver = |t: &[u32; 3]| {
        let (a, b, c) = (vertices[t[0] as usize], vertices[t[1] as usize], vertices[t[2] as usize]);
        let longest = (b - a).length().max((c - b).length()).max((a - c).length());
        // |cross| is twice the area; over the longest edge it is twice the smallest height.
        (b - a).cross(c - a).length() <= 2.0 * tolerance * longest
    };
    let slivers = faces.par_iter().filter(|t| is_sliver(t)).count();
    if slivers == 0 {
        return (vertices, faces, labels);
    }
    let labels = retain_labels(&faces, labels, |t| !is_sliver(t));
    let kept: Vec<[u32; 3]> = faces.iter().copied().filter(|t| !is_sliver(t)).collect();
    report.degenerate_faces += slivers;
    let (vertices, kept) = compact_faces(vertices, kept, report);
    (vertices, kept, labels)
}

/// One face's use of an edge, packed into one word so that the table is a third smaller and
/// sorts as plain integers: the edge's larger vertex (the smaller one is the bucket) in the high
/// 32 bits, then the face, then whether the face walks the edge from the smaller vertex to the
/// larger. The order is (high, face, forward), as a struct of those fields would sort.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct HalfEdge(u64);

impl HalfEdge {
    fn new(high: u32, face: u32, forward: bool) -> HalfEdge {
        debug_assert!(face < 1 << 31);
        HalfEdge(((high as u64) << 32) | ((face as u64) << 1) | forward as u64)
    }
    fn high(self) -> u32 {
        (self.0 >> 32) as u32
    }
    fn face(self) -> u32 {
        (self.0 as u32) >> 1
    }
    fn forward(self) -> bool {
        self.0 & 1 == 1
    }
}

/// Consecutive ranges of vertex buckets for the edge table's parallel passes: about eight per
/// thread, at least 4,096 vertices each.
fn vertex_ranges(n_vertices: usize) -> Vec<std::ops::Range<usize>> {
    let pieces = (8 * rayon::current_num_threads()).min(n_vertices / 4096).max(1);
    (0..pieces).map(|k| n_vertices * k / pieces..n_vertices * (k + 1) / pieces).collect()
}

/// Every edge's uses, bucketed by the edge's smaller vertex and sorted within buckets: a
/// counting sort over vertices, which avoids one global sort of 3 x faces items.
struct EdgeTable {
    offsets: Vec<u32>,
    half_edges: Vec<HalfEdge>,
    boundary_edges: usize,
}

impl EdgeTable {
    fn build(faces: &[[u32; 3]], n_vertices: usize) -> EdgeTable {
        assert!(faces.len() < 1 << 31, "more than 2^31 faces");
        let mut offsets = vec![0u32; n_vertices + 1];
        for t in faces {
            for k in 0..3 {
                offsets[t[k].min(t[(k + 1) % 3]) as usize + 1] += 1;
            }
        }
        for i in 0..n_vertices {
            offsets[i + 1] += offsets[i];
        }
        let mut fill = offsets[..n_vertices].to_vec();
        let mut half_edges = vec![HalfEdge(0); faces.len() * 3];
        for (f, t) in faces.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let low = a.min(b) as usize;
                half_edges[fill[low] as usize] = HalfEdge::new(a.max(b), f as u32, a < b);
                fill[low] += 1;
            }
        }
        drop(fill);
        // Sort each bucket; buckets are tiny (a vertex's degree), so this is linear overall.
        // Consecutive ranges of buckets go to the threads.
        {
            let mut ranges = Vec::new();
            let mut rest: &mut [HalfEdge] = &mut half_edges;
            for vertices in vertex_ranges(n_vertices) {
                let len = (offsets[vertices.end] - offsets[vertices.start]) as usize;
                let (piece, tail) = std::mem::take(&mut rest).split_at_mut(len);
                ranges.push((piece, vertices));
                rest = tail;
            }
            ranges.into_par_iter().for_each(|(piece, vertices)| {
                let base = offsets[vertices.start];
                for v in vertices {
                    piece[(offsets[v] - base) as usize..(offsets[v + 1] - base) as usize].sort_unstable();
                }
            });
        }
        let mut table = EdgeTable { offsets, half_edges, boundary_edges: 0 };
        table.boundary_edges = table.map_runs(|| 0usize, |count, run| *count += (run.len() == 1) as usize).into_iter().sum();
        table
    }

    /// Calls `visit` with each undirected edge's smaller vertex and uses, in a deterministic
    /// order.
    fn for_each_run_with_low(&self, visit: impl FnMut(u32, &[HalfEdge])) {
        self.runs_in(0..self.offsets.len() - 1, visit);
    }

    /// [`Self::for_each_run_with_low`] in parallel (without the vertex): each of the
    /// [`vertex_ranges`] has its runs visited in order into its own accumulator, and the
    /// accumulators come back in range order, so a caller that concatenates them gets the
    /// sequential result.
    fn map_runs<T: Send>(&self, init: impl Fn() -> T + Sync, visit: impl Fn(&mut T, &[HalfEdge]) + Sync) -> Vec<T> {
        vertex_ranges(self.offsets.len() - 1)
            .into_par_iter()
            .map(|vertices| {
                let mut acc = init();
                self.runs_in(vertices, |_, run| visit(&mut acc, run));
                acc
            })
            .collect()
    }

    fn runs_in(&self, vertices: std::ops::Range<usize>, mut visit: impl FnMut(u32, &[HalfEdge])) {
        for v in vertices {
            let bucket = &self.half_edges[self.offsets[v] as usize..self.offsets[v + 1] as usize];
            let mut start = 0;
            while start < bucket.len() {
                let mut end = start + 1;
                while end < bucket.len() && bucket[end].high() == bucket[start].high() {
                    end += 1;
                }
                visit(v as u32, &bucket[start..end]);
                start = end;
            }
        }
    }

    fn boundary_vertices(&self) -> Vec<u32> {
        let mut out = Vec::new();
        self.for_each_run_with_low(|low, run| {
            if run.len() == 1 {
                out.push(low);
                out.push(run[0].high());
            }
        });
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Every edge walked as often one way as the other once the flagged faces are flipped.
    fn all_balanced(&self, flipped: &[bool]) -> bool {
        self.map_runs(
            || true,
            |balanced, run| {
                let forward = run.iter().filter(|h| h.forward() ^ flipped[h.face() as usize]).count();
                *balanced &= 2 * forward == run.len();
            },
        )
        .into_iter()
        .all(|b| b)
    }
}

/// Edge-based topology of a triangle list.
struct Topology {
    boundary_edges: usize,
    non_manifold_edges: usize,
    /// Manifold edges whose two faces traverse it in the same direction.
    inconsistent_manifold_edges: usize,
    /// The faces around each non-manifold edge (they join orientation components into bodies).
    non_manifold_runs: Vec<Vec<u32>>,
    /// The two faces of each manifold edge and whether they traverse it in the same direction
    /// (so one of them must flip).
    pairs: Vec<(u32, u32, bool)>,
    /// Faces that have at least one boundary edge.
    face_has_boundary: Vec<bool>,
}

impl Topology {
    fn from_edges(edges: &EdgeTable, n_faces: usize) -> Topology {
        #[derive(Default)]
        struct Found {
            pairs: Vec<(u32, u32, bool)>,
            boundary_faces: Vec<u32>,
            non_manifold_runs: Vec<Vec<u32>>,
            inconsistent: usize,
        }
        let found = edges.map_runs(Found::default, |found, run| match run.len() {
            1 => found.boundary_faces.push(run[0].face()),
            2 => {
                let same = run[0].forward() == run[1].forward();
                found.inconsistent += same as usize;
                found.pairs.push((run[0].face(), run[1].face(), same));
            }
            _ => found.non_manifold_runs.push(run.iter().map(|h| h.face()).collect()),
        });
        let mut face_has_boundary = vec![false; n_faces];
        for &f in found.iter().flat_map(|f| &f.boundary_faces) {
            face_has_boundary[f as usize] = true;
        }
        let inconsistent = found.iter().map(|f| f.inconsistent).sum();
        let non_manifold_runs: Vec<Vec<u32>> = found.iter().flat_map(|f| f.non_manifold_runs.iter().cloned()).collect();
        let non_manifold_edges = non_manifold_runs.len();
        let pairs: Vec<(u32, u32, bool)> = found.into_iter().flat_map(|f| f.pairs).collect();

        Topology {
            boundary_edges: edges.boundary_edges,
            non_manifold_edges,
            inconsistent_manifold_edges: inconsistent,
            non_manifold_runs,
            pairs,
            face_has_boundary,
        }
    }

    /// For each face, its neighbours across manifold edges and whether the pair traverses the
    /// edge in the same direction, in CSR layout (offsets, neighbours).
    fn neighbours(&self, n_faces: usize) -> (Vec<u32>, Vec<(u32, bool)>) {
        let mut offsets = vec![0u32; n_faces + 1];
        for &(a, b, _) in &self.pairs {
            offsets[a as usize + 1] += 1;
            offsets[b as usize + 1] += 1;
        }
        for i in 0..n_faces {
            offsets[i + 1] += offsets[i];
        }
        let mut fill = offsets.clone();
        let mut neighbours = vec![(0u32, false); self.pairs.len() * 2];
        for &(a, b, same) in &self.pairs {
            neighbours[fill[a as usize] as usize] = (b, same);
            fill[a as usize] += 1;
            neighbours[fill[b as usize] as usize] = (a, same);
            fill[b as usize] += 1;
        }
        (offsets, neighbours)
    }
}

/// Faces connected across manifold edges, and the winding flips that make each such component
/// consistent.
struct Components {
    /// Per face: whether it must flip to agree with its component.
    flip: Vec<bool>,
    /// Per face: its component.
    component: Vec<u32>,
    /// Each component's faces in index order; components numbered by their lowest face.
    members: Vec<Vec<u32>>,
    /// Manifold edges that no choice of flips makes consistent (a Moebius-like strip).
    conflicts: usize,
}

impl Components {
    fn find(topology: &Topology, n_faces: usize) -> Components {
        let (flip, component, conflicts) = if topology.inconsistent_manifold_edges == 0 {
            // Already consistent (the usual case): nothing flips, and the components are the
            // union-find classes of the manifold pairs, without building the adjacency.
            let mut parent: Vec<u32> = (0..n_faces as u32).collect();
            for &(a, b, _) in &topology.pairs {
                union(&mut parent, a, b);
            }
            let mut id_of_root = vec![u32::MAX; n_faces];
            let mut next = 0;
            let component = (0..n_faces as u32)
                .map(|f| {
                    let root = find(&mut parent, f) as usize;
                    if id_of_root[root] == u32::MAX {
                        id_of_root[root] = next;
                        next += 1;
                    }
                    id_of_root[root]
                })
                .collect();
            (vec![false; n_faces], component, 0)
        } else {
            Self::walk(topology, n_faces)
        };
        let count = component.iter().map(|&c| c as usize + 1).max().unwrap_or(0);
        let mut members: Vec<Vec<u32>> = vec![Vec::new(); count];
        for (f, &c) in component.iter().enumerate() {
            members[c as usize].push(f as u32);
        }
        Components { flip, component, members, conflicts }
    }

    /// A breadth-first walk over manifold edges from each unvisited face in index order, each
    /// neighbour taking the flip that makes the shared edge consistent with the face it was
    /// reached from. Returns (flip, component, conflicts).
    fn walk(topology: &Topology, n: usize) -> (Vec<bool>, Vec<u32>, usize) {
        let (offsets, neighbours) = topology.neighbours(n);
        let mut flip = vec![false; n];
        let mut component = vec![u32::MAX; n];
        let mut conflicts = 0;
        let mut next = 0;
        let mut queue = std::collections::VecDeque::new();
        for seed in 0..n {
            if component[seed] != u32::MAX {
                continue;
            }
            let id = next;
            next += 1;
            component[seed] = id;
            queue.push_back(seed as u32);
            while let Some(f) = queue.pop_front() {
                let (lo, hi) = (offsets[f as usize] as usize, offsets[f as usize + 1] as usize);
                for &(g, same) in &neighbours[lo..hi] {
                    let wanted = flip[f as usize] ^ same;
                    if component[g as usize] == u32::MAX {
                        component[g as usize] = id;
                        flip[g as usize] = wanted;
                        queue.push_back(g);
                    } else if flip[g as usize] != wanted {
                        conflicts += 1;
                    }
                }
            }
        }
        // Each conflicting edge is seen from both sides.
        (flip, component, conflicts / 2)
    }
}

struct Orientation {
    /// Connected pieces (orientation components joined at non-manifold edges).
    bodies: usize,
    /// Per face: whether its winding was reversed (consistency and outward flips combined).
    face_flipped: Vec<bool>,
    flipped: usize,
    conflicts: usize,
    /// Some closed piece lies partly inside another.
    overlapping: bool,
}

/// Makes winding consistent across manifold edges, then turns each component outward.
fn orient(vertices: &[Vector], faces: &mut [[u32; 3]], topology: &Topology) -> Orientation {
    let n = faces.len();
    let Components { flip, component, members: components, conflicts } = Components::find(topology, n);
    for (f, t) in faces.iter_mut().enumerate() {
        if flip[f] {
            t.swap(1, 2);
        }
    }

    // Outward: decide per component from its signed volume (and nesting, for closed ones).
    let closed: Vec<bool> = components.iter().map(|members| !members.iter().any(|&f| topology.face_has_boundary[f as usize])).collect();
    let signed: Vec<f64> = components.iter().map(|members| signed_volume_about_centroid(vertices, faces, members)).collect();
    let closed_ids: Vec<usize> = (0..components.len()).filter(|&c| closed[c]).collect();
    // Nesting test costs O(probes x components x faces); beyond this many closed pieces every
    // piece is simply turned outward.
    const MAX_NESTING_COMPONENTS: usize = 64;
    const PROBES: usize = 9;
    let mut depth = vec![0usize; components.len()];
    let mut overlapping = false;
    if closed_ids.len() >= 2 && closed_ids.len() <= MAX_NESTING_COMPONENTS {
        for &c in &closed_ids {
            // Face centroids spread over the component stand for it.
            let members = &components[c];
            let step = (members.len() / PROBES).max(1);
            let probes: Vec<Vector> = members
                .iter()
                .step_by(step)
                .take(PROBES)
                .map(|&f| {
                    let t = faces[f as usize];
                    (vertices[t[0] as usize] + vertices[t[1] as usize] + vertices[t[2] as usize]) / 3.0
                })
                .collect();
            for &other in &closed_ids {
                if other == c {
                    continue;
                }
                let inside = probes.iter().filter(|&&p| contains_by_parity(vertices, faces, &components[other], p)).count();
                if inside == probes.len() {
                    depth[c] += 1;
                } else if inside > 0 {
                    overlapping = true;
                }
            }
        }
    }
    let flipped_outward: Vec<bool> = (0..components.len())
        .map(|c| {
            // A piece inside an odd number of others is a cavity and faces inward.
            let want_positive = !closed[c] || depth[c] % 2 == 0;
            (signed[c] > 0.0) != want_positive && signed[c] != 0.0
        })
        .collect();
    for (c, members) in components.iter().enumerate() {
        if flipped_outward[c] {
            for &f in members {
                faces[f as usize].swap(1, 2);
            }
        }
    }
    // Bodies: orientation components joined where they meet at non-manifold edges.
    let mut parent: Vec<u32> = (0..components.len() as u32).collect();
    for run in &topology.non_manifold_runs {
        for w in run.windows(2) {
            union(&mut parent, component[w[0] as usize], component[w[1] as usize]);
        }
    }
    let bodies = (0..components.len() as u32).filter(|&c| find(&mut parent, c) == c).count();
    let face_flipped: Vec<bool> = (0..n).map(|f| flip[f] ^ flipped_outward[component[f] as usize]).collect();
    let flipped = face_flipped.iter().filter(|&&f| f).count();
    Orientation { bodies, face_flipped, flipped, conflicts, overlapping }
}

fn signed_volume_about_centroid(vertices: &[Vector], faces: &[[u32; 3]], members: &[u32]) -> f64 {
    let mut centroid = Vector::ZERO;
    for &f in members {
        let t = faces[f as usize];
        centroid += vertices[t[0] as usize] + vertices[t[1] as usize] + vertices[t[2] as usize];
    }
    centroid /= (3 * members.len()) as f64;
    members
        .iter()
        .map(|&f| {
            let t = faces[f as usize];
            let (a, b, c) = (vertices[t[0] as usize] - centroid, vertices[t[1] as usize] - centroid, vertices[t[2] as usize] - centroid);
            a.dot(b.cross(c))
        })
        .sum::<f64>()
        / 6.0
}

/// Whether some part of an outward-oriented surface lies inside the solid it bounds: the sign
/// of overlapping bodies (a convex decomposition stored as one mesh) or of self-intersection.
/// A point just outside a face must be outside the solid; probes spread over the faces are
/// tested by ray parity against the whole surface.
fn surface_passes_inside_itself(vertices: &[Vector], faces: &[[u32; 3]], diagonal: f64) -> bool {
    // Probe count adapts so that probes x faces stays near 5e7 ray-triangle tests.
    let probes = (50_000_000 / faces.len().max(1)).clamp(16, 256).min(faces.len());
    let offset = 1e-4 * diagonal;
    let all: Vec<u32> = (0..faces.len() as u32).collect();
    let step = faces.len() as f64 / probes as f64;
    (0..probes).into_par_iter().any(|k| {
        let t = faces[(k as f64 * step) as usize];
        let (a, b, c) = (vertices[t[0] as usize], vertices[t[1] as usize], vertices[t[2] as usize]);
        let n = (b - a).cross(c - a);
        let len = n.length();
        if len == 0.0 {
            return false;
        }
        let outside = (a + b + c) / 3.0 + n * (offset / len);
        contains_by_parity(vertices, faces, &all, outside)
    })
}

/// Ray-parity containment of `point` in the closed surface made of `members`.
fn contains_by_parity(vertices: &[Vector], faces: &[[u32; 3]], members: &[u32], point: Vector) -> bool {
    // A direction unlikely to graze edges of axis-aligned or regularly tessellated meshes.
    let dir = Vector::new(0.541_987_345, 0.610_928_271, 0.577_350_269).normalize();
    let mut crossings = 0;
    for &f in members {
        let t = faces[f as usize];
        let (a, b, c) = (vertices[t[0] as usize], vertices[t[1] as usize], vertices[t[2] as usize]);
        let (e1, e2) = (b - a, c - a);
        let h = dir.cross(e2);
        let det = e1.dot(h);
        if det.abs() < 1e-300 {
            continue;
        }
        let s = point - a;
        let u = s.dot(h) / det;
        if !(0.0..=1.0).contains(&u) {
            continue;
        }
        let q = s.cross(e1);
        let v = dir.dot(q) / det;
        if v < 0.0 || u + v > 1.0 {
            continue;
        }
        if e2.dot(q) / det > 0.0 {
            crossings += 1;
        }
    }
    crossings % 2 == 1
}
