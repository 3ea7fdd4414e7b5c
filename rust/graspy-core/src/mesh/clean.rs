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

use rayon::prelude::*;
use std::collections::HashMap;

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
    pub report: TopologyReport,
}

/// Runs all cleaning steps. `relative_tolerance` is a fraction of the bounding-box diagonal.
pub fn clean(positions: &[Vector], triangles: &[[u32; 3]], relative_tolerance: f64) -> Cleaned {
    let diagonal = bounding_diagonal(positions, triangles);
    let tolerance = (relative_tolerance * diagonal).max(f64::MIN_POSITIVE);
    let mut report = TopologyReport {
        input_vertices: positions.len(),
        input_faces: triangles.len(),
        weld_tolerance: tolerance,
        ..Default::default()
    };

    let (vertices, remap, unreferenced) = weld(positions, triangles, tolerance);
    report.unreferenced_vertices = unreferenced;
    report.merged_vertices = positions.len() - unreferenced - vertices.len();
    let remapped: Vec<[u32; 3]> = triangles
        .par_iter()
        .map(|t| [remap[t[0] as usize], remap[t[1] as usize], remap[t[2] as usize]])
        .collect();

    let (mut vertices, mut faces) = drop_bad_faces(vertices, remapped, &mut report);
    let mut topology = Topology::build(&faces);

    if topology.boundary_edges > 0 {
        // Close cracks whose sides were quantised into neighbouring cells.
        let boundary_vertices = topology.boundary_vertices(&faces);
        if let Some(remap) = merge_close(&vertices, &boundary_vertices, tolerance) {
            let before = vertices.len();
            let (compacted, compact_remap) = compact(&vertices, &faces, &remap);
            report.merged_vertices += before - compacted.len();
            let remapped: Vec<[u32; 3]> = faces
                .iter()
                .map(|t| {
                    [
                        compact_remap[t[0] as usize],
                        compact_remap[t[1] as usize],
                        compact_remap[t[2] as usize],
                    ]
                })
                .collect();
            let cleaned = drop_bad_faces(compacted, remapped, &mut report);
            vertices = cleaned.0;
            faces = cleaned.1;
            topology = Topology::build(&faces);
        }
    }

    report.input_winding_consistent = topology.inconsistent_manifold_edges == 0;
    report.boundary_edges = topology.boundary_edges;
    report.non_manifold_edges = topology.non_manifold_edges;
    report.bodies = topology.bodies;

    let orientation = orient(&vertices, &mut faces, &topology);
    report.flipped_faces = orientation.flipped;
    report.orientation_conflicts = orientation.conflicts;
    report.overlapping_bodies = orientation.overlapping;

    let balanced = Topology::all_edges_balanced(&faces);
    report.closed = topology.boundary_edges == 0 && balanced && orientation.conflicts == 0;
    report.watertight = report.closed && topology.non_manifold_edges == 0;

    let (vertices, faces) = drop_slivers(vertices, faces, tolerance, &mut report);
    report.vertices = vertices.len();
    report.faces = faces.len();
    Cleaned {
        vertices,
        triangles: faces,
        report,
    }
}

fn bounding_diagonal(positions: &[Vector], triangles: &[[u32; 3]]) -> f64 {
    let mut lo = Vector::splat(f64::INFINITY);
    let mut hi = Vector::splat(f64::NEG_INFINITY);
    for t in triangles {
        for &i in t {
            let p = positions[i as usize];
            lo = lo.min(p);
            hi = hi.max(p);
        }
    }
    if lo.x.is_finite() {
        (hi - lo).length()
    } else {
        0.0
    }
}

/// Quantises referenced vertices to cells of size `tolerance` and merges each cell.
/// Returns the new vertices (ordered by first use in the original vertex order), the old->new
/// map and the number of unreferenced vertices.
fn weld(
    positions: &[Vector],
    triangles: &[[u32; 3]],
    tolerance: f64,
) -> (Vec<Vector>, Vec<u32>, usize) {
    let mut referenced = vec![false; positions.len()];
    for t in triangles {
        for &i in t {
            referenced[i as usize] = true;
        }
    }
    let used: Vec<u32> = (0..positions.len() as u32)
        .filter(|&i| referenced[i as usize])
        .collect();
    let unreferenced = positions.len() - used.len();
    let cell = |p: Vector| -> [i64; 3] {
        [
            (p.x / tolerance).floor() as i64,
            (p.y / tolerance).floor() as i64,
            (p.z / tolerance).floor() as i64,
        ]
    };
    let mut keyed: Vec<([i64; 3], u32)> = used
        .par_iter()
        .map(|&i| (cell(positions[i as usize]), i))
        .collect();
    keyed.par_sort_unstable();

    // Each run of equal keys is one welded vertex, represented by its lowest original index
    // (the first in the run, since ties sort by index).
    let mut representative = vec![u32::MAX; positions.len()];
    let mut start = 0;
    while start < keyed.len() {
        let mut end = start + 1;
        while end < keyed.len() && keyed[end].0 == keyed[start].0 {
            end += 1;
        }
        let rep = keyed[start].1;
        for item in &keyed[start..end] {
            representative[item.1 as usize] = rep;
        }
        start = end;
    }
    let mut remap = vec![u32::MAX; positions.len()];
    let mut vertices = Vec::new();
    for &i in &used {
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
fn merge_close(vertices: &[Vector], candidates: &[u32], tolerance: f64) -> Option<Vec<u32>> {
    let cell = |p: Vector| -> (i64, i64, i64) {
        (
            (p.x / tolerance).floor() as i64,
            (p.y / tolerance).floor() as i64,
            (p.z / tolerance).floor() as i64,
        )
    };
    let mut grid: HashMap<(i64, i64, i64), Vec<u32>> = HashMap::new();
    for &v in candidates {
        grid.entry(cell(vertices[v as usize])).or_default().push(v);
    }
    let mut parent: Vec<u32> = (0..vertices.len() as u32).collect();
    fn find(parent: &mut [u32], mut x: u32) -> u32 {
        while parent[x as usize] != x {
            parent[x as usize] = parent[parent[x as usize] as usize];
            x = parent[x as usize];
        }
        x
    }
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
                                let (a, b) = (find(&mut parent, v), find(&mut parent, w));
                                if a != b {
                                    let (lo, hi) = (a.min(b), a.max(b));
                                    parent[hi as usize] = lo;
                                    merged = true;
                                }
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
    let full: Vec<u32> = (0..vertices.len())
        .map(|i| remap[rep[i] as usize])
        .collect();
    (out, full)
}

/// Removes degenerate and duplicate faces (counting them into `report`) and then any vertex
/// no surviving face uses.
fn drop_bad_faces(
    vertices: Vec<Vector>,
    faces: Vec<[u32; 3]>,
    report: &mut TopologyReport,
) -> (Vec<Vector>, Vec<[u32; 3]>) {
    let degenerate: Vec<bool> = faces
        .par_iter()
        .map(|t| t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
        .collect();
    report.degenerate_faces += degenerate.iter().filter(|&&d| d).count();

    // Key: the sorted vertex triple; orientation: +1 if the face is an even permutation of it.
    let mut keyed: Vec<([u32; 3], u32, i8)> = faces
        .iter()
        .enumerate()
        .filter(|(i, _)| !degenerate[*i])
        .map(|(i, t)| {
            let mut k = *t;
            k.sort_unstable();
            let first = t.iter().position(|&v| v == k[0]).unwrap_or(0);
            let even = t[(first + 1) % 3] == k[1];
            (k, i as u32, if even { 1 } else { -1 })
        })
        .collect();
    keyed.par_sort_unstable();
    let mut keep = vec![false; faces.len()];
    let mut start = 0;
    while start < keyed.len() {
        let mut end = start + 1;
        while end < keyed.len() && keyed[end].0 == keyed[start].0 {
            end += 1;
        }
        let group = &keyed[start..end];
        let net: i64 = group.iter().map(|g| g.2 as i64).sum();
        if group.len() == 1 {
            keep[group[0].1 as usize] = true;
        } else {
            let sign = net.signum() as i8;
            if sign != 0 {
                // The first face (in file order) with the surviving orientation stays.
                let survivor = group.iter().filter(|g| g.2 == sign).map(|g| g.1).min().unwrap_or(group[0].1);
                keep[survivor as usize] = true;
                report.duplicate_faces += group.len() - 1;
            } else {
                report.duplicate_faces += group.len();
                report.cancelled_face_pairs += group.len() / 2;
            }
        }
        start = end;
    }
    let kept: Vec<[u32; 3]> = faces
        .iter()
        .zip(&keep)
        .filter(|(_, &k)| k)
        .map(|(t, _)| *t)
        .collect();
    let identity: Vec<u32> = (0..vertices.len() as u32).collect();
    let (compacted, remap) = compact(&vertices, &kept, &identity);
    let dropped_vertices = vertices.len() - compacted.len();
    report.unreferenced_vertices += dropped_vertices;
    let kept = kept
        .iter()
        .map(|t| [remap[t[0] as usize], remap[t[1] as usize], remap[t[2] as usize]])
        .collect();
    (compacted, kept)
}

/// Removes faces whose smallest height is within the weld tolerance (zero-area slivers).
fn drop_slivers(
    vertices: Vec<Vector>,
    faces: Vec<[u32; 3]>,
    tolerance: f64,
    report: &mut TopologyReport,
) -> (Vec<Vector>, Vec<[u32; 3]>) {
    let is_sliver = |t: &[u32; 3]| {
        let (a, b, c) = (
            vertices[t[0] as usize],
            vertices[t[1] as usize],
            vertices[t[2] as usize],
        );
        let longest = (b - a).length().max((c - b).length()).max((a - c).length());
        // |cross| is twice the area; over the longest edge it is twice the smallest height.
        (b - a).cross(c - a).length() <= 2.0 * tolerance * longest
    };
    let kept: Vec<[u32; 3]> = faces.iter().copied().filter(|t| !is_sliver(t)).collect();
    if kept.len() == faces.len() {
        return (vertices, faces);
    }
    report.degenerate_faces += faces.len() - kept.len();
    let identity: Vec<u32> = (0..vertices.len() as u32).collect();
    let (compacted, remap) = compact(&vertices, &kept, &identity);
    report.unreferenced_vertices += vertices.len() - compacted.len();
    let kept = kept
        .iter()
        .map(|t| [remap[t[0] as usize], remap[t[1] as usize], remap[t[2] as usize]])
        .collect();
    (compacted, kept)
}

/// Edge-based topology of a triangle list.
struct Topology {
    boundary_edges: usize,
    non_manifold_edges: usize,
    /// Manifold edges whose two faces traverse it in the same direction.
    inconsistent_manifold_edges: usize,
    bodies: usize,
    /// For each face, its neighbours across manifold edges and whether the pair traverses the
    /// edge in the same direction (so one of them must flip). CSR layout.
    offsets: Vec<u32>,
    neighbours: Vec<(u32, bool)>,
    /// Faces that have at least one boundary edge.
    face_has_boundary: Vec<bool>,
}

/// An undirected edge key plus which way this face walks it and which face it is.
type HalfEdge = (u64, bool, u32);

fn half_edges(faces: &[[u32; 3]]) -> Vec<HalfEdge> {
    let mut edges: Vec<HalfEdge> = faces
        .par_iter()
        .enumerate()
        .flat_map_iter(|(f, t)| {
            (0..3).map(move |k| {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let key = ((a.min(b) as u64) << 32) | a.max(b) as u64;
                (key, a < b, f as u32)
            })
        })
        .collect();
    edges.par_sort_unstable();
    edges
}

/// Calls `visit` with each run of half-edges sharing one undirected edge.
fn for_each_edge(edges: &[HalfEdge], mut visit: impl FnMut(&[HalfEdge])) {
    let mut start = 0;
    while start < edges.len() {
        let mut end = start + 1;
        while end < edges.len() && edges[end].0 == edges[start].0 {
            end += 1;
        }
        visit(&edges[start..end]);
        start = end;
    }
}

impl Topology {
    fn build(faces: &[[u32; 3]]) -> Topology {
        let edges = half_edges(faces);
        let mut boundary_edges = 0;
        let mut non_manifold_edges = 0;
        let mut inconsistent = 0;
        let mut pairs: Vec<(u32, u32, bool)> = Vec::new();
        let mut face_has_boundary = vec![false; faces.len()];
        let mut parent: Vec<u32> = (0..faces.len() as u32).collect();
        fn find(parent: &mut [u32], mut x: u32) -> u32 {
            while parent[x as usize] != x {
                parent[x as usize] = parent[parent[x as usize] as usize];
                x = parent[x as usize];
            }
            x
        }
        for_each_edge(&edges, |run| {
            match run.len() {
                1 => {
                    boundary_edges += 1;
                    face_has_boundary[run[0].2 as usize] = true;
                }
                2 => {
                    let same = run[0].1 == run[1].1;
                    if same {
                        inconsistent += 1;
                    }
                    pairs.push((run[0].2, run[1].2, same));
                }
                _ => non_manifold_edges += 1,
            }
            for w in run.windows(2) {
                let (a, b) = (find(&mut parent, w[0].2), find(&mut parent, w[1].2));
                if a != b {
                    parent[a.max(b) as usize] = a.min(b);
                }
            }
        });
        let bodies = (0..faces.len() as u32)
            .filter(|&f| find(&mut parent, f) == f)
            .count();

        let mut degree = vec![0u32; faces.len() + 1];
        for &(a, b, _) in &pairs {
            degree[a as usize + 1] += 1;
            degree[b as usize + 1] += 1;
        }
        for i in 0..faces.len() {
            degree[i + 1] += degree[i];
        }
        let offsets = degree;
        let mut fill = offsets.clone();
        let mut neighbours = vec![(0u32, false); pairs.len() * 2];
        for &(a, b, same) in &pairs {
            neighbours[fill[a as usize] as usize] = (b, same);
            fill[a as usize] += 1;
            neighbours[fill[b as usize] as usize] = (a, same);
            fill[b as usize] += 1;
        }
        Topology {
            boundary_edges,
            non_manifold_edges,
            inconsistent_manifold_edges: inconsistent,
            bodies,
            offsets,
            neighbours,
            face_has_boundary,
        }
    }

    fn boundary_vertices(&self, faces: &[[u32; 3]]) -> Vec<u32> {
        let edges = half_edges(faces);
        let mut out = Vec::new();
        for_each_edge(&edges, |run| {
            if run.len() == 1 {
                out.push((run[0].0 >> 32) as u32);
                out.push((run[0].0 & 0xffff_ffff) as u32);
            }
        });
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Every undirected edge is walked as often one way as the other.
    fn all_edges_balanced(faces: &[[u32; 3]]) -> bool {
        let edges = half_edges(faces);
        let mut balanced = true;
        for_each_edge(&edges, |run| {
            let forward = run.iter().filter(|e| e.1).count();
            if 2 * forward != run.len() {
                balanced = false;
            }
        });
        balanced
    }
}

struct Orientation {
    flipped: usize,
    conflicts: usize,
    /// Some closed piece lies partly inside another.
    overlapping: bool,
}

/// Makes winding consistent across manifold edges, then turns each component outward.
fn orient(vertices: &[Vector], faces: &mut [[u32; 3]], topology: &Topology) -> Orientation {
    let n = faces.len();
    let mut flip = vec![false; n];
    let mut component = vec![u32::MAX; n];
    let mut conflicts = 0;
    let mut components: Vec<Vec<u32>> = Vec::new();
    let mut queue = std::collections::VecDeque::new();
    for seed in 0..n {
        if component[seed] != u32::MAX {
            continue;
        }
        let id = components.len() as u32;
        let mut members = vec![seed as u32];
        component[seed] = id;
        queue.push_back(seed as u32);
        while let Some(f) = queue.pop_front() {
            let (lo, hi) = (
                topology.offsets[f as usize] as usize,
                topology.offsets[f as usize + 1] as usize,
            );
            for &(g, same) in &topology.neighbours[lo..hi] {
                let wanted = flip[f as usize] ^ same;
                if component[g as usize] == u32::MAX {
                    component[g as usize] = id;
                    flip[g as usize] = wanted;
                    members.push(g);
                    queue.push_back(g);
                } else if flip[g as usize] != wanted {
                    conflicts += 1;
                }
            }
        }
        components.push(members);
    }
    // Each conflicting edge is seen from both sides.
    conflicts /= 2;
    for (f, t) in faces.iter_mut().enumerate() {
        if flip[f] {
            t.swap(1, 2);
        }
    }

    // Outward: decide per component from its signed volume (and nesting, for closed ones).
    let closed: Vec<bool> = components
        .iter()
        .map(|members| !members.iter().any(|&f| topology.face_has_boundary[f as usize]))
        .collect();
    let signed: Vec<f64> = components
        .iter()
        .map(|members| signed_volume_about_centroid(vertices, faces, members))
        .collect();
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
                let inside = probes
                    .iter()
                    .filter(|&&p| contains_by_parity(vertices, faces, &components[other], p))
                    .count();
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
    let flipped = (0..n)
        .filter(|&f| flip[f] ^ flipped_outward[component[f] as usize])
        .count();
    Orientation {
        flipped,
        conflicts,
        overlapping,
    }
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
            let (a, b, c) = (
                vertices[t[0] as usize] - centroid,
                vertices[t[1] as usize] - centroid,
                vertices[t[2] as usize] - centroid,
            );
            a.dot(b.cross(c))
        })
        .sum::<f64>()
        / 6.0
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
