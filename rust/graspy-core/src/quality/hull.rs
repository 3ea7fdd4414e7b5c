//! Convex hulls of small point sets in D dimensions (D = 6 for wrench spaces), by quickhull,
//! with the facet hyperplanes exposed for the quality metrics.
//!
//! Each facet keeps the points above it (its conflict list); the farthest is added next, the
//! visible facets are found by a walk from its facet, and the orphaned points are handed to the
//! new facets only. Facets are simplices (D vertices, kept sorted); a hyperplane shared by
//! several coplanar facets appears several times, which changes neither the distance from a
//! point to the boundary nor the volume. A point within `tolerance` of a facet's hyperplane is
//! not beyond it, so near-coplanar points cannot create slivers.
//!
//! Degenerate input (affine rank < D) has no full-dimensional hull; [`Hull::build`] reports it
//! instead of guessing, and the callers treat it as a zero wrench space: no force closure,
//! epsilon 0, volume 0.

/// A facet: the hyperplane `normal . x = offset` (unit normal pointing out of the hull).
#[derive(Debug, Clone)]
pub struct Facet<const D: usize> {
    /// Sorted ascending (orientation lives in the normal, not the vertex order).
    pub vertices: [u32; D],
    pub normal: [f64; D],
    pub offset: f64,
    /// (D-1)! times the facet's (D-1)-dimensional area.
    area_factor: f64,
    /// `neighbours[i]` shares all vertices but `vertices[i]`.
    neighbours: [u32; D],
    alive: bool,
    /// Points above this facet not yet added (quickhull's conflict list).
    outside: Vec<u32>,
}

#[derive(Debug, Clone)]
pub struct Hull<const D: usize> {
    facets: Vec<Facet<D>>,
    /// A point strictly inside (the centroid of the initial simplex).
    pub interior: [f64; D],
    /// Slots of dead facets, reused by new ones.
    free: Vec<u32>,
    /// Per-facet stamp: equal to `generation` when visible from the point being added.
    stamp: Vec<u32>,
    generation: u32,
    /// Scratch: a visible facet's index in the current visible list.
    visible_position: Vec<u32>,
    /// Scratch: vertex marks for ridge membership, valid when equal to the generation.
    vertex_mark: Vec<u32>,
    vertex_mark_generation: u32,
    tolerance: f64,
    scale: f64,
}

/// Why no full-dimensional hull exists.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Degenerate {
    /// Fewer than D + 1 points.
    TooFewPoints,
    /// The points lie in a hyperplane (affine rank < D).
    Flat,
    /// Stopped by [`crate::cancel::request`]: a 6-D hull of a grasp with 128 pyramid edges takes
    /// up to a second, too long to finish after a Ctrl-C. Callers check the flag after the hull
    /// and report `Cancelled` rather than the missing hull.
    Cancelled,
}

pub fn dot<const D: usize>(a: &[f64; D], b: &[f64; D]) -> f64 {
    let mut s = 0.0;
    for i in 0..D {
        s += a[i] * b[i];
    }
    s
}

fn sub<const D: usize>(a: &[f64; D], b: &[f64; D]) -> [f64; D] {
    let mut out = [0.0; D];
    for i in 0..D {
        out[i] = a[i] - b[i];
    }
    out
}

/// Unit normal and offset of the hyperplane through D points, and |N|, the norm of the edge
/// vectors' generalized cross product ((D-1)! times the facet's area), by Gauss-Jordan
/// elimination with full pivoting on the (D-1) x D matrix of edge vectors; None if the points
/// are affinely dependent. |N| is the product of the pivots times the length of the null vector
/// normalised to 1 in the free column.
fn hyperplane<const D: usize>(points: &[[f64; D]], corners: &[u32; D], scale: f64) -> Option<([f64; D], f64, f64)> {
    let base = points[corners[0] as usize];
    // D - 1 edge vectors in the first rows (const generics cannot size an array by D - 1).
    let mut rows = [[0.0; D]; D];
    for i in 1..D {
        rows[i - 1] = sub(&points[corners[i] as usize], &base);
    }
    let mut pivot_col = [usize::MAX; D];
    let mut used = [false; D];
    let mut pivot_product = 1.0;
    for r in 0..D - 1 {
        let (mut best, mut best_c) = (0.0, usize::MAX);
        for c in 0..D {
            if !used[c] && rows[r][c].abs() > best {
                best = rows[r][c].abs();
                best_c = c;
            }
        }
        if best <= 1e-14 * scale {
            return None;
        }
        used[best_c] = true;
        pivot_col[r] = best_c;
        pivot_product *= best;
        let pivot = rows[r];
        for (rr, row) in rows.iter_mut().enumerate().take(D - 1) {
            if rr != r {
                let f = row[best_c] / pivot[best_c];
                if f != 0.0 {
                    for c in 0..D {
                        row[c] -= f * pivot[c];
                    }
                }
            }
        }
    }
    let free = (0..D).find(|&c| !used[c])?;
    let mut n = [0.0; D];
    n[free] = 1.0;
    for r in 0..D - 1 {
        let c = pivot_col[r];
        n[c] = -rows[r][free] / rows[r][c];
    }
    let len = dot(&n, &n).sqrt();
    if !(len.is_finite() && len > 0.0) {
        return None;
    }
    for x in n.iter_mut() {
        *x /= len;
    }
    let offset = dot(&n, &base);
    Some((n, offset, pivot_product * len))
}

impl<const D: usize> Hull<D> {
    /// The hull of `points`. `tolerance` is the distance within which a point counts as on a
    /// facet's hyperplane; it should scale with the points' magnitude.
    pub fn build(points: &[[f64; D]], tolerance: f64) -> Result<Hull<D>, Degenerate> {
        if points.len() < D + 1 {
            return Err(Degenerate::TooFewPoints);
        }
        let scale = points.iter().map(|p| dot(p, p).sqrt()).fold(0.0, f64::max).max(f64::MIN_POSITIVE);
        let mut simplex = initial_simplex(points, scale).ok_or(Degenerate::Flat)?;
        let mut interior = [0.0; D];
        for &i in &simplex {
            for c in 0..D {
                interior[c] += points[i as usize][c] / (D + 1) as f64;
            }
        }
        simplex.sort_unstable();
        let mut hull = Hull {
            facets: Vec::with_capacity(64 * D),
            interior,
            free: Vec::new(),
            stamp: Vec::new(),
            generation: 0,
            visible_position: Vec::new(),
            vertex_mark: Vec::new(),
            vertex_mark_generation: 0,
            tolerance,
            scale,
        };
        // The D + 1 facets of the simplex: facet i omits simplex vertex i; facet i's neighbour
        // opposite its vertex simplex[j] is facet j.
        for omit in 0..=D {
            let mut corners = [0u32; D];
            let mut neighbours = [0u32; D];
            let mut k = 0;
            for (j, &v) in simplex.iter().enumerate() {
                if j != omit {
                    corners[k] = v;
                    neighbours[k] = j as u32;
                    k += 1;
                }
            }
            let (normal, offset, area_factor) = hull.oriented_hyperplane(points, &corners).ok_or(Degenerate::Flat)?;
            hull.facets.push(Facet { vertices: corners, normal, offset, area_factor, neighbours, alive: true, outside: Vec::new() });
        }
        hull.stamp.resize(hull.facets.len(), 0);
        let all_facets: Vec<u32> = (0..=D as u32).collect();
        let others: Vec<u32> = (0..points.len() as u32).filter(|i| simplex.binary_search(i).is_err()).collect();
        hull.assign(points, &others, &all_facets);
        let mut pending: Vec<u32> = all_facets;
        let mut steps = 0u32;
        while let Some(f) = pending.pop() {
            steps = steps.wrapping_add(1);
            if steps.is_multiple_of(64) && crate::cancel::requested() {
                return Err(Degenerate::Cancelled);
            }
            let facet = &hull.facets[f as usize];
            if !facet.alive || facet.outside.is_empty() {
                continue;
            }
            // The farthest point above this facet is on the final hull.
            let (normal, offset) = (facet.normal, facet.offset);
            let p = *facet
                .outside
                .iter()
                .max_by(|&&a, &&b| {
                    (dot(&normal, &points[a as usize]) - offset).total_cmp(&(dot(&normal, &points[b as usize]) - offset)).then(b.cmp(&a))
                })
                .expect("non-empty");
            let visible = hull.visible_from(points, p, f);
            let mut orphans: Vec<u32> = Vec::new();
            for &v in &visible {
                orphans.extend(hull.facets[v as usize].outside.iter().copied().filter(|&q| q != p));
            }
            match hull.replace_visible(points, p, &visible) {
                Some(created) => {
                    hull.assign(points, &orphans, &created);
                    pending.extend(created);
                }
                None => {
                    // p lies, numerically, in a ridge's affine span: drop it; it cannot move
                    // epsilon or the volume by more than the tolerance.
                    hull.facets[f as usize].outside.retain(|&q| q != p);
                    pending.push(f);
                }
            }
        }
        hull.compact();
        Ok(hull)
    }

    fn oriented_hyperplane(&self, points: &[[f64; D]], corners: &[u32; D]) -> Option<([f64; D], f64, f64)> {
        let (mut normal, mut offset, area) = hyperplane(points, corners, self.scale)?;
        if dot(&normal, &self.interior) > offset {
            for x in normal.iter_mut() {
                *x = -*x;
            }
            offset = -offset;
        }
        Some((normal, offset, area))
    }

    /// The new facet over the horizon ridge between visible facet `f` (the ridge is f's vertices
    /// but `side`) and hidden facet `g`, from their hyperplanes in O(D) instead of an
    /// elimination. The ridge's orthogonal complement is 2-D and spanned by n_f and n_g; with
    /// d_f = n_f . p - o_f > 0 and d_g = n_g . p - o_g <= 0 (p's heights over the two facets), the
    /// outward normal of the facet through the ridge and p is proportional to d_f n_g - d_g n_f,
    /// with offset d_f o_g - d_g o_f (every ridge vertex is on both hyperplanes). Its area factor
    /// is f's times the ratio of the distances of p and of f's opposite vertex q to the ridge:
    /// sqrt(d_f^2 (1 - c^2) + (d_g - c d_f)^2) / |n_g . q - o_g|, c = n_f . n_g. None when f and g
    /// are (nearly) coplanar, where this loses precision; the caller then solves.
    fn hyperplane_across_ridge(&self, points: &[[f64; D]], p: u32, f: u32, side: usize, g: u32) -> Option<([f64; D], f64, f64)> {
        let (ff, fg) = (&self.facets[f as usize], &self.facets[g as usize]);
        let (nf, ng) = (&ff.normal, &fg.normal);
        let c = dot(nf, ng);
        if c.abs() > 1.0 - 1e-6 {
            return None;
        }
        let point = &points[p as usize];
        let df = dot(nf, point) - ff.offset;
        let dg = dot(ng, point) - fg.offset;
        let len2 = df * df + dg * dg - 2.0 * df * dg * c;
        if !(len2 > 0.0 && len2.is_finite()) {
            return None;
        }
        let inv = 1.0 / len2.sqrt();
        let (a, b) = (df * inv, -dg * inv);
        let mut n = [0.0; D];
        for k in 0..D {
            n[k] = a * ng[k] + b * nf[k];
        }
        let offset = a * fg.offset + b * ff.offset;
        let q_height = (dot(ng, &points[ff.vertices[side] as usize]) - fg.offset).abs();
        if !(q_height > 1e-12 * self.scale) {
            return None;
        }
        let e_dot_d = dg - c * df;
        let ratio = (df * df * (1.0 - c * c) + e_dot_d * e_dot_d).sqrt() / q_height;
        Some((n, offset, ff.area_factor * ratio))
    }

    /// Hands each point to the facet (among `facets`) it is farthest above; points above none
    /// are inside the hull for good.
    fn assign(&mut self, points: &[[f64; D]], candidates: &[u32], facets: &[u32]) {
        for &q in candidates {
            let point = &points[q as usize];
            let mut best = (self.tolerance, u32::MAX);
            for &f in facets {
                let facet = &self.facets[f as usize];
                let d = dot(&facet.normal, point) - facet.offset;
                if d > best.0 {
                    best = (d, f);
                }
            }
            if best.1 != u32::MAX {
                self.facets[best.1 as usize].outside.push(q);
            }
        }
    }

    /// The facets `point` is beyond, found by a walk over neighbours from `start` (which must be
    /// one of them).
    fn visible_from(&mut self, points: &[[f64; D]], p: u32, start: u32) -> Vec<u32> {
        let point = points[p as usize];
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.stamp.iter_mut().for_each(|s| *s = 0);
            self.generation = 1;
        }
        self.stamp.resize(self.facets.len(), 0);
        let generation = self.generation;
        let mut visible = vec![start];
        self.stamp[start as usize] = generation;
        let mut i = 0;
        while i < visible.len() {
            let f = visible[i];
            i += 1;
            for side in 0..D {
                let g = self.facets[f as usize].neighbours[side];
                if self.stamp[g as usize] == generation {
                    continue;
                }
                let facet = &self.facets[g as usize];
                if facet.alive && dot(&facet.normal, &point) - facet.offset > self.tolerance {
                    self.stamp[g as usize] = generation;
                    visible.push(g);
                }
            }
        }
        visible
    }

    /// Replaces the `visible` facets (all stamped with the current generation) by the cone from
    /// `p` over their horizon. Returns the new facets, or None (hull unchanged) if one of them
    /// would be flat or the visible region is not a proper ball (numerical trouble).
    fn replace_visible(&mut self, points: &[[f64; D]], p: u32, visible: &[u32]) -> Option<Vec<u32>> {
        let generation = self.generation;
        let is_visible = |stamp: &[u32], f: u32| stamp[f as usize] == generation;
        self.visible_position.resize(self.facets.len(), u32::MAX);
        for (i, &f) in visible.iter().enumerate() {
            self.visible_position[f as usize] = i as u32;
        }
        // Horizon ridges: a visible facet's side shared with a hidden neighbour. Everything is
        // computed before anything changes.
        struct Entry<const D: usize> {
            f: u32,
            g: u32,
            corners: [u32; D],
            p_at: usize,
            plane: ([f64; D], f64, f64),
        }
        let mut horizon: Vec<Entry<D>> = Vec::new();
        let mut entry_of = vec![u32::MAX; visible.len() * D];
        for (vi, &f) in visible.iter().enumerate() {
            for side in 0..D {
                let g = self.facets[f as usize].neighbours[side];
                if is_visible(&self.stamp, g) {
                    continue;
                }
                // The ridge (f's vertices but one) plus p, kept sorted.
                let old = self.facets[f as usize].vertices;
                let mut corners = [0u32; D];
                let mut k = 0;
                let mut p_at = usize::MAX;
                for (j, &v) in old.iter().enumerate() {
                    if j == side {
                        continue;
                    }
                    if p_at == usize::MAX && p < v {
                        corners[k] = p;
                        p_at = k;
                        k += 1;
                    }
                    corners[k] = v;
                    k += 1;
                }
                if p_at == usize::MAX {
                    corners[k] = p;
                    p_at = k;
                }
                let plane = match self.hyperplane_across_ridge(points, p, f, side, g) {
                    Some(plane) => plane,
                    None => self.oriented_hyperplane(points, &corners)?,
                };
                entry_of[vi * D + side] = horizon.len() as u32;
                horizon.push(Entry { f, g, corners, p_at, plane });
            }
        }
        // Links between new facets. The new facet over horizon ridge R (from visible facet f)
        // meets, across the ridge (R - v) + p, the new facet over the other horizon ridge that
        // contains K = R - v. That ridge is found by rotating about K through visible facets:
        // leave f across f - v, and keep crossing, in each visible facet, the ridge that holds K
        // but not the vertex we entered with, until the neighbour is hidden.
        let mut links = vec![[u32::MAX; D]; horizon.len()];
        let max_steps = 4 * visible.len() + 8;
        for hi in 0..horizon.len() {
            let entry = &horizon[hi];
            for s in 0..D {
                if s == entry.p_at || links[hi][s] != u32::MAX {
                    continue;
                }
                let v = entry.corners[s];
                // K = corners - {p, v}, marked for O(1) membership.
                self.vertex_mark_generation = self.vertex_mark_generation.wrapping_add(1);
                if self.vertex_mark_generation == 0 {
                    self.vertex_mark.iter_mut().for_each(|m| *m = 0);
                    self.vertex_mark_generation = 1;
                }
                let mark = self.vertex_mark_generation;
                self.vertex_mark.resize(points.len(), 0);
                for &x in &entry.corners {
                    if x != p && x != v {
                        self.vertex_mark[x as usize] = mark;
                    }
                }
                let (mut cur, mut exit) = (entry.f, v);
                let mut found = u32::MAX;
                for _ in 0..max_steps {
                    let facet = &self.facets[cur as usize];
                    let ie = facet.vertices.iter().position(|&x| x == exit)?;
                    let nb = facet.neighbours[ie];
                    if !is_visible(&self.stamp, nb) {
                        found = entry_of[self.visible_position[cur as usize] as usize * D + ie];
                        break;
                    }
                    // cur = K + {exit, other}; the neighbour holds K + {other}; leave it across
                    // the ridge without `other`.
                    let other = facet.vertices.iter().copied().find(|&x| x != exit && self.vertex_mark[x as usize] != mark)?;
                    cur = nb;
                    exit = other;
                }
                if found == u32::MAX || found as usize == hi {
                    return None;
                }
                links[hi][s] = found;
                // The link is mutual: in the other new facet, the side opposite its vertex that is
                // not in this facet's corners.
                let other_entry = &horizon[found as usize];
                let back = (0..D).find(|&t| {
                    let x = other_entry.corners[t];
                    x != p && self.vertex_mark[x as usize] != mark
                })?;
                links[found as usize][back] = hi as u32;
            }
        }
        for &f in visible {
            self.facets[f as usize].alive = false;
        }
        // Ids for the new facets: slots of facets that died in earlier steps (not this one: their
        // ids are still looked up in hidden neighbours' links below), else new slots.
        let ids: Vec<u32> = (0..horizon.len())
            .map(|_| match self.free.pop() {
                Some(slot) => slot,
                None => {
                    self.facets.push(Facet {
                        vertices: [0; D],
                        normal: [0.0; D],
                        offset: 0.0,
                        area_factor: 0.0,
                        neighbours: [u32::MAX; D],
                        alive: false,
                        outside: Vec::new(),
                    });
                    self.stamp.push(0);
                    self.facets.len() as u32 - 1
                }
            })
            .collect();
        for (hi, entry) in horizon.iter().enumerate() {
            let id = ids[hi];
            let mut neighbours = [u32::MAX; D];
            for s in 0..D {
                neighbours[s] = if s == entry.p_at { entry.g } else { ids[links[hi][s] as usize] };
            }
            let facet = &mut self.facets[id as usize];
            facet.vertices = entry.corners;
            facet.normal = entry.plane.0;
            facet.offset = entry.plane.1;
            facet.area_factor = entry.plane.2;
            facet.neighbours = neighbours;
            facet.alive = true;
            facet.outside.clear();
            self.stamp[id as usize] = 0;
            let back = self.facets[entry.g as usize].neighbours.iter().position(|&n| n == entry.f).expect("neighbour links are symmetric");
            self.facets[entry.g as usize].neighbours[back] = id;
        }
        self.free.extend_from_slice(visible);
        Some(ids)
    }

    /// Drops dead facets and renumbers neighbour links.
    fn compact(&mut self) {
        let mut new_id = vec![u32::MAX; self.facets.len()];
        let mut next = 0u32;
        for (i, f) in self.facets.iter().enumerate() {
            if f.alive {
                new_id[i] = next;
                next += 1;
            }
        }
        self.facets.retain(|f| f.alive);
        for f in self.facets.iter_mut() {
            for n in f.neighbours.iter_mut() {
                *n = new_id[*n as usize];
            }
        }
        self.free.clear();
        self.stamp.clear();
        self.visible_position.clear();
    }

    /// Adds point `p` (an index into `points`, which may have grown since the hull was built).
    /// Returns whether the hull changed.
    pub fn insert(&mut self, points: &[[f64; D]], p: u32) -> bool {
        let point = points[p as usize];
        let start = self
            .facets
            .iter()
            .enumerate()
            .filter(|(_, f)| f.alive)
            .map(|(i, f)| (i as u32, dot(&f.normal, &point) - f.offset))
            .filter(|&(_, d)| d > self.tolerance)
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| i);
        let Some(start) = start else {
            return false;
        };
        let visible = self.visible_from(points, p, start);
        self.replace_visible(points, p, &visible).is_some()
    }

    /// Mean of the hull's vertices (each counted once): Simox's "hull centre".
    pub fn vertex_centroid(&self, points: &[[f64; D]]) -> [f64; D] {
        let mut seen = vec![false; points.len()];
        let mut sum = [0.0; D];
        let mut count = 0usize;
        for f in self.facets() {
            for &v in &f.vertices {
                if !seen[v as usize] {
                    seen[v as usize] = true;
                    count += 1;
                    for k in 0..D {
                        sum[k] += points[v as usize][k];
                    }
                }
            }
        }
        for x in sum.iter_mut() {
            *x /= count.max(1) as f64;
        }
        sum
    }

    /// The live facets.
    pub fn facets(&self) -> impl Iterator<Item = &Facet<D>> {
        self.facets.iter().filter(|f| f.alive)
    }

    /// The facet whose hyperplane is closest to `x` (signed: negative when `x` is outside it).
    pub fn closest_facet(&self, x: &[f64; D]) -> Option<&Facet<D>> {
        self.facets().min_by(|a, b| (a.offset - dot(&a.normal, x)).total_cmp(&(b.offset - dot(&b.normal, x))))
    }

    /// The smallest of `offset - normal . x` over the facets: for an interior `x`, its distance
    /// to the boundary (negative when `x` is outside).
    pub fn distance_to_boundary(&self, x: &[f64; D]) -> f64 {
        self.facets().map(|f| f.offset - dot(&f.normal, x)).fold(f64::INFINITY, f64::min)
    }

    /// D-dimensional volume: the sum of the simplices joining each facet to the interior point,
    /// each height x (D-1)! area / D!.
    pub fn volume(&self) -> f64 {
        self.facets().map(|f| (f.offset - dot(&f.normal, &self.interior)) * f.area_factor).sum::<f64>() / D as f64 / {
            let mut factorial = 1.0;
            for i in 2..D {
                factorial *= i as f64;
            }
            factorial
        }
    }
}

/// D + 1 affinely independent points, picked greedily for a large initial simplex.
pub fn initial_simplex<const D: usize>(points: &[[f64; D]], scale: f64) -> Option<Vec<u32>> {
    // Start from the two points farthest apart along the first coordinate direction with spread,
    // then repeatedly add the point farthest from the affine span so far (Gram-Schmidt).
    let mut chosen: Vec<u32> = Vec::with_capacity(D + 1);
    let first = (0..points.len() as u32)
        .min_by(|&a, &b| points[a as usize].iter().sum::<f64>().total_cmp(&points[b as usize].iter().sum::<f64>()))?;
    chosen.push(first);
    let origin = points[first as usize];
    let mut basis: Vec<[f64; D]> = Vec::with_capacity(D);
    while chosen.len() < D + 1 {
        let mut best = (0.0, u32::MAX, [0.0; D]);
        for (i, p) in points.iter().enumerate() {
            let mut r = sub(p, &origin);
            for b in &basis {
                let c = dot(&r, b);
                for k in 0..D {
                    r[k] -= c * b[k];
                }
            }
            let d = dot(&r, &r);
            if d > best.0 {
                best = (d, i as u32, r);
            }
        }
        if best.1 == u32::MAX || best.0.sqrt() <= 1e-12 * scale {
            return None;
        }
        let len = best.0.sqrt();
        let mut unit = best.2;
        for x in unit.iter_mut() {
            *x /= len;
        }
        basis.push(unit);
        chosen.push(best.1);
    }
    Some(chosen)
}

/// Determinant by Gaussian elimination with partial pivoting.
pub fn determinant<const D: usize>(mut m: [[f64; D]; D]) -> f64 {
    let mut det = 1.0;
    for c in 0..D {
        let p = (c..D).max_by(|&a, &b| m[a][c].abs().total_cmp(&m[b][c].abs())).unwrap_or(c);
        if m[p][c] == 0.0 {
            return 0.0;
        }
        if p != c {
            m.swap(p, c);
            det = -det;
        }
        det *= m[c][c];
        for r in c + 1..D {
            let f = m[r][c] / m[c][c];
            if f != 0.0 {
                for k in c..D {
                    m[r][k] -= f * m[c][k];
                }
            }
        }
    }
    det
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_cube_in_3d() {
        let mut points = Vec::new();
        for i in 0..8 {
            points.push([(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64]);
        }
        points.push([0.5, 0.5, 0.5]);
        let hull = Hull::<3>::build(&points, 1e-12).unwrap();
        assert!((hull.volume() - 1.0).abs() < 1e-12);
        assert!((hull.distance_to_boundary(&[0.5, 0.5, 0.5]) - 0.5).abs() < 1e-12);
        assert!((hull.distance_to_boundary(&[0.2, 0.5, 0.5]) - 0.2).abs() < 1e-12);
    }

    #[test]
    fn cross_polytope_in_6d() {
        // conv(+-e_i): volume 2^6 / 6!, inradius 1/sqrt(6).
        let mut points = Vec::new();
        for i in 0..6 {
            let mut p = [0.0; 6];
            p[i] = 1.0;
            points.push(p);
            p[i] = -1.0;
            points.push(p);
        }
        let hull = Hull::<6>::build(&points, 1e-12).unwrap();
        assert_eq!(hull.facets().count(), 64);
        assert!((hull.volume() - 64.0 / 720.0).abs() < 1e-14);
        assert!((hull.distance_to_boundary(&[0.0; 6]) - 1.0 / 6f64.sqrt()).abs() < 1e-14);
    }

    #[test]
    fn hypercube_in_6d_has_coplanar_points() {
        let mut points = Vec::new();
        for i in 0..64u32 {
            let mut p = [0.0; 6];
            for (k, x) in p.iter_mut().enumerate() {
                *x = if i >> k & 1 == 1 { 1.0 } else { -1.0 };
            }
            points.push(p);
        }
        let hull = Hull::<6>::build(&points, 1e-12).unwrap();
        assert!((hull.volume() - 64.0).abs() < 1e-10);
        assert!((hull.distance_to_boundary(&[0.0; 6]) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn flat_sets_are_reported() {
        let points: Vec<[f64; 6]> = (0..20).map(|i| [i as f64, (i * i) as f64, 1.0, 0.0, 0.0, 0.0]).collect();
        assert_eq!(Hull::<6>::build(&points, 1e-12).unwrap_err(), Degenerate::Flat);
    }
}
