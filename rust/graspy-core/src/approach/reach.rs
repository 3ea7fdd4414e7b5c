//! Seed 003 section 5.1 ("Grasp Motion Planning"): a reachability map, "a discretization of the
//! workspace with a cube divided into equally sized smaller cubes", each cell storing the set of
//! reachable lower-arm (approach) directions, built by sampling a serial arm's forward
//! kinematics; grasp checks against it; and the A* planner through its cells.
//!
//! graspy's choices (docs/approach.md): the arm is Denavit-Hartenberg joints with limits; a
//! sample's position is the end frame's origin and its direction the end frame's z axis (the
//! approach: the lower arm's direction for a wrist-less arm like NAO's); directions are binned on
//! a Fibonacci sphere and a cell stores one bit per bin.

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;
use rayon::prelude::*;

pub type P3 = [f64; 3];

fn sub(a: P3, b: P3) -> P3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: P3, b: P3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn norm(a: P3) -> f64 {
    dot(a, a).sqrt()
}

/// The built-in arms (`rust/graspy-core/arms/*.json`).
pub const PRESETS: [(&str, &str); 2] =
    [("nao_left", include_str!("../../arms/nao_left.json")), ("ur5", include_str!("../../arms/ur5.json"))];

/// One revolute joint in standard Denavit-Hartenberg form: T = Rz(theta + offset) Tz(d) Tx(a)
/// Rx(alpha), with theta in [lower, upper].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Joint {
    pub a: f64,
    pub alpha: f64,
    pub d: f64,
    #[serde(default)]
    pub offset: f64,
    pub lower: f64,
    pub upper: f64,
}

/// A serial arm: its joints from the shoulder (the map's origin) outwards.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Arm {
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub joints: Vec<Joint>,
}

impl Arm {
    /// A built-in arm by name ([`PRESETS`]).
    pub fn preset(name: &str) -> crate::Result<Arm> {
        let text = PRESETS.iter().find(|(n, _)| *n == name).map(|(_, t)| *t).ok_or_else(|| {
            let names: Vec<&str> = PRESETS.iter().map(|(n, _)| *n).collect();
            crate::Error::InvalidArgument(format!("no such arm preset '{name}' (presets: {})", names.join(", ")))
        })?;
        Arm::from_value(serde_json::from_str(text).expect("a preset arm is JSON"))
    }

    /// An arm from its description (an arm file's object: `{"name", "description", "joints":
    /// [{"a", "alpha", "d", "offset", "lower", "upper"}, ...]}`), checked ([`Arm::validate`]).
    pub fn from_value(value: serde_json::Value) -> crate::Result<Arm> {
        let arm: Arm = serde_json::from_value(value)
            .map_err(|e| crate::Error::InvalidArgument(crate::error::one_line(&format!("not a valid arm description: {e}"))))?;
        arm.validate().map_err(crate::Error::InvalidArgument)?;
        Ok(arm)
    }

    pub fn validate(&self) -> Result<(), String> {
        if self.joints.is_empty() {
            return Err("an arm needs at least one joint".into());
        }
        for (k, j) in self.joints.iter().enumerate() {
            let values = [j.a, j.alpha, j.d, j.offset, j.lower, j.upper];
            if values.iter().any(|v| !v.is_finite()) {
                return Err(format!("joint {k}: every value must be a finite number"));
            }
            if j.lower > j.upper {
                return Err(format!("joint {k}: 'lower' must not exceed 'upper'"));
            }
            if !(j.upper - j.lower).is_finite() || j.lower.abs() > 100.0 || j.upper.abs() > 100.0 {
                return Err(format!("joint {k}: the limits must be angles within +-100 rad"));
            }
            if j.a.abs() > 5.0 || j.d.abs() > 5.0 {
                return Err(format!("joint {k}: a link of more than 5 m is not plausible; arm files are in metres"));
            }
        }
        Ok(())
    }

    /// The largest distance the end frame can be from the origin (the sum of the links).
    pub fn reach(&self) -> f64 {
        self.joints.iter().map(|j| j.a.hypot(j.d)).sum()
    }

    /// The end frame's origin and z axis for joint angles `q`.
    pub fn forward(&self, q: &[f64]) -> (P3, P3) {
        // A 3x4 rigid transform, row-major.
        let mut r = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let mut p = [0.0; 3];
        for (j, &theta) in self.joints.iter().zip(q) {
            let (st, ct) = (theta + j.offset).sin_cos();
            let (sa, ca) = j.alpha.sin_cos();
            // DH link transform: rotation columns and translation.
            let rl = [[ct, -st * ca, st * sa], [st, ct * ca, -ct * sa], [0.0, sa, ca]];
            let pl = [j.a * ct, j.a * st, j.d];
            let mut rn = [[0.0; 3]; 3];
            let mut pn = p;
            for i in 0..3 {
                for k in 0..3 {
                    rn[i][k] = (0..3).map(|m| r[i][m] * rl[m][k]).sum();
                }
                pn[i] += (0..3).map(|m| r[i][m] * pl[m]).sum::<f64>();
            }
            r = rn;
            p = pn;
        }
        (p, [r[0][2], r[1][2], r[2][2]])
    }
}

/// `count` unit directions spread evenly over the sphere (a Fibonacci lattice).
pub fn sphere_bins(count: usize) -> Vec<P3> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..count)
        .map(|k| {
            let z = 1.0 - 2.0 * (k as f64 + 0.5) / count as f64;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let phi = golden * k as f64;
            [r * phi.cos(), r * phi.sin(), z]
        })
        .collect()
}

/// The bin whose direction is nearest `d` (largest dot product).
pub fn nearest_bin(bins: &[P3], d: P3) -> usize {
    let mut best = 0;
    let mut value = f64::NEG_INFINITY;
    for (k, b) in bins.iter().enumerate() {
        let v = dot(*b, d);
        if v > value {
            value = v;
            best = k;
        }
    }
    best
}

/// The map: `cells`^3 cubes of side `cell` whose low corner is `origin - half`, each with one
/// bit per direction bin.
#[derive(Debug, Clone, PartialEq)]
pub struct ReachMap {
    pub cells: usize,
    pub cell: f64,
    /// The map's low corner (the shoulder is at the cube's centre, the origin).
    pub low: P3,
    pub bins: Vec<P3>,
    pub words: usize,
    pub bits: Vec<u64>,
    pub samples: usize,
}

impl ReachMap {
    pub fn empty(cells: usize, half_size: f64, bins: usize, samples: usize) -> ReachMap {
        let words = bins.div_ceil(64);
        ReachMap {
            cells,
            cell: 2.0 * half_size / cells as f64,
            low: [-half_size; 3],
            bins: sphere_bins(bins),
            words,
            bits: vec![0; cells * cells * cells * words],
            samples,
        }
    }

    /// The cell holding `p`, if inside the cube.
    pub fn cell_of(&self, p: P3) -> Option<usize> {
        let mut idx = [0usize; 3];
        for d in 0..3 {
            let f = ((p[d] - self.low[d]) / self.cell).floor();
            if !(f >= 0.0 && f < self.cells as f64) {
                return None;
            }
            idx[d] = f as usize;
        }
        Some(self.index(idx))
    }

    pub fn index(&self, ijk: [usize; 3]) -> usize {
        (ijk[0] * self.cells + ijk[1]) * self.cells + ijk[2]
    }

    pub fn ijk(&self, index: usize) -> [usize; 3] {
        let n = self.cells;
        [index / (n * n), (index / n) % n, index % n]
    }

    pub fn centre(&self, index: usize) -> P3 {
        let ijk = self.ijk(index);
        [0, 1, 2].map(|d| self.low[d] + (ijk[d] as f64 + 0.5) * self.cell)
    }

    pub fn has(&self, cell: usize, bin: usize) -> bool {
        self.bits[cell * self.words + bin / 64] >> (bin % 64) & 1 == 1
    }

    /// The fraction of direction bins reachable in `cell` (seed 003 Fig. 4(a)'s colour).
    pub fn reachability(&self, cell: usize) -> f64 {
        let ones: u32 = self.bits[cell * self.words..(cell + 1) * self.words].iter().map(|w| w.count_ones()).sum();
        ones as f64 / self.bins.len() as f64
    }

    /// Whether the hand can be at `p` with approach `d`: a reachable bin within `tolerance` rad.
    pub fn reachable(&self, p: P3, d: P3, tolerance: f64) -> bool {
        let Some(cell) = self.cell_of(p) else { return false };
        let l = norm(d);
        if !(l > 0.0) {
            return false;
        }
        let cos = tolerance.cos();
        (0..self.bins.len()).any(|b| self.has(cell, b) && dot(self.bins[b], d) / l >= cos)
    }

    /// The reachable bin of `cell` nearest `d`, if any.
    pub fn nearest_reachable_bin(&self, cell: usize, d: P3) -> Option<usize> {
        (0..self.bins.len()).filter(|&b| self.has(cell, b)).max_by(|&a, &b| dot(self.bins[a], d).total_cmp(&dot(self.bins[b], d)))
    }
}

/// Samples `samples` joint configurations uniformly within the limits (seeded) and marks each
/// one's cell and direction bin; in parallel, chunk by chunk, so that the result does not depend
/// on the number of threads. `Err(Cancelled)` after [`crate::cancel::request`] (checked per
/// chunk of 16,384 samples, a few milliseconds). The map must have 1..400 cells a side, 1..4096
/// bins and a positive half size.
pub fn build(
    arm: &Arm,
    cells: usize,
    half_size: f64,
    bins: usize,
    samples: usize,
    seed: u64,
    progress: &(dyn Fn(usize) + Sync),
) -> crate::Result<ReachMap> {
    if cells == 0 || cells > 400 || bins == 0 || bins > 4096 || !(half_size.is_finite() && half_size > 0.0) {
        return Err(crate::Error::InvalidArgument("cells must be 1..400, bins 1..4096 and the map's half size positive".into()));
    }
    let mut map = ReachMap::empty(cells, half_size, bins, samples);
    const CHUNK: usize = 1 << 14;
    let chunks = samples.div_ceil(CHUNK);
    let hits: Vec<Vec<(usize, usize)>> = (0..chunks)
        .into_par_iter()
        .map(|c| {
            crate::cancel::check()?;
            let mut rng = Pcg64::seed_from_u64(seed.wrapping_add((c as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)));
            let count = CHUNK.min(samples - c * CHUNK);
            let mut q = vec![0.0; arm.joints.len()];
            let mut out = Vec::with_capacity(count);
            for _ in 0..count {
                for (qi, j) in q.iter_mut().zip(&arm.joints) {
                    *qi = if j.upper > j.lower { rng.random_range(j.lower..=j.upper) } else { j.lower };
                }
                let (p, z) = arm.forward(&q);
                if let Some(cell) = map.cell_of(p) {
                    out.push((cell, nearest_bin(&map.bins, z)));
                }
            }
            progress(count);
            Ok(out)
        })
        .collect::<crate::Result<_>>()?;
    for (cell, bin) in hits.into_iter().flatten() {
        map.bits[cell * map.words + bin / 64] |= 1 << (bin % 64);
    }
    Ok(map)
}

/// Seed 003 Fig. 6's region centres: `k` centres of the map's best-reachable cells (at least
/// half as reachable as the best), by k-means (k-means++ seeding, `seed`; Lloyd iterations
/// weighted by reachability). The body offset that brings a grasp at G to a centre C is G - C.
pub fn region_centres(map: &ReachMap, k: usize, seed: u64) -> Vec<P3> {
    let total = map.cells.pow(3);
    let r: Vec<f64> = (0..total).map(|c| map.reachability(c)).collect();
    let top = r.iter().copied().fold(0.0, f64::max);
    if top <= 0.0 || k == 0 {
        return Vec::new();
    }
    let cells: Vec<(P3, f64)> = (0..total).filter(|&c| r[c] >= 0.5 * top).map(|c| (map.centre(c), r[c])).collect();
    let k = k.min(cells.len());
    let mut rng = Pcg64::seed_from_u64(seed);
    let d2 = |a: P3, b: P3| {
        let d = sub(a, b);
        dot(d, d)
    };
    let mut centres: Vec<P3> = vec![cells[rng.random_range(0..cells.len())].0];
    while centres.len() < k {
        let weights: Vec<f64> = cells.iter().map(|(p, w)| w * centres.iter().map(|c| d2(*p, *c)).fold(f64::INFINITY, f64::min)).collect();
        let sum: f64 = weights.iter().sum();
        if !(sum > 0.0) {
            break;
        }
        let mut pick = rng.random_range(0.0..sum);
        let mut chosen = cells.len() - 1;
        for (i, w) in weights.iter().enumerate() {
            if pick < *w {
                chosen = i;
                break;
            }
            pick -= w;
        }
        centres.push(cells[chosen].0);
    }
    for _ in 0..25 {
        let mut acc = vec![([0.0; 3], 0.0); centres.len()];
        for (p, w) in &cells {
            let j = (0..centres.len()).min_by(|&a, &b| d2(*p, centres[a]).total_cmp(&d2(*p, centres[b]))).unwrap_or(0);
            for d in 0..3 {
                acc[j].0[d] += w * p[d];
            }
            acc[j].1 += w;
        }
        for (c, (s, w)) in centres.iter_mut().zip(acc) {
            if w > 0.0 {
                *c = s.map(|v| v / w);
            }
        }
    }
    centres
}

/// An obstacle in the map's (shoulder) frame.
pub enum Obstacle<'a> {
    /// An axis-aligned box: centre and half extents.
    Box { centre: P3, half: P3 },
    /// A closed mesh placed by a rigid transform (row-major 3x4: rotation | translation).
    Mesh { mesh: &'a crate::Mesh, pose: [[f64; 4]; 3] },
}

/// The cells an obstacle occupies, with every cell grown by `clearance` on each side: a box
/// overlapping the grown cell, or a mesh whose surface meets it (parry) or that contains its
/// centre.
pub fn blocked_cells(map: &ReachMap, obstacles: &[Obstacle], clearance: f64) -> Vec<bool> {
    use parry3d_f64::math::{Pose as ParryPose, Rotation, Vector};
    use parry3d_f64::shape::Cuboid;

    let total = map.cells.pow(3);
    let half = 0.5 * map.cell + clearance;
    (0..total)
        .into_par_iter()
        .map(|cell| {
            let c = map.centre(cell);
            obstacles.iter().any(|o| match o {
                Obstacle::Box { centre, half: h } => (0..3).all(|d| (c[d] - centre[d]).abs() <= h[d] + half),
                Obstacle::Mesh { mesh, pose } => {
                    let r = pose;
                    // The cell centre in the mesh's frame: R^T (c - t).
                    let d = [c[0] - r[0][3], c[1] - r[1][3], c[2] - r[2][3]];
                    let local = [0, 1, 2].map(|k| r[0][k] * d[0] + r[1][k] * d[1] + r[2][k] * d[2]);
                    if mesh.contains(local) {
                        return true;
                    }
                    let Some(index) = mesh.index() else { return false };
                    let m = nalgebra::Matrix3::new(r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2]);
                    let q = nalgebra::UnitQuaternion::from_matrix(&m);
                    let rotation = Rotation::from_xyzw(q.i, q.j, q.k, q.w).inverse();
                    // The cell as an oriented cuboid in the mesh's frame.
                    let cell_pose = ParryPose::from_parts(Vector::from_array(local), rotation);
                    index.intersects_cuboid(&cell_pose, &Cuboid::new(Vector::splat(half)))
                }
            })
        })
        .collect()
}

/// Seed 003's A*: through the map's cells (26-neighbours) from `start` to `goal`, over cells
/// that are reachable and not `blocked`. Each cell's direction is its reachable bin nearest the
/// goal direction; a step costs its length plus `turn_weight` x the angle between the two
/// cells' directions, and the heuristic is the distance to the goal plus `turn_weight` x the
/// angle to the goal direction (consistent, up to the same constant for every cell, the goal
/// cell's own angle to the goal direction: the directions still have to turn that far, so the
/// path found is optimal). Diagonal steps past a blocked cell are not taken. Returns the cells
/// and their direction bins, start to goal.
pub fn astar(
    map: &ReachMap,
    blocked: &[bool],
    start: usize,
    goal: usize,
    goal_direction: P3,
    turn_weight: f64,
) -> Option<Vec<(usize, usize)>> {
    use std::cmp::Ordering;
    use std::collections::BinaryHeap;

    #[derive(PartialEq)]
    struct Open(f64, usize);
    impl Eq for Open {}
    impl PartialOrd for Open {
        fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
            Some(self.cmp(other))
        }
    }
    impl Ord for Open {
        fn cmp(&self, other: &Self) -> Ordering {
            other.0.total_cmp(&self.0).then_with(|| other.1.cmp(&self.1))
        }
    }

    let total = map.cells.pow(3);
    let l = norm(goal_direction);
    let gd = if l > 0.0 { goal_direction.map(|v| v / l) } else { [0.0, 0.0, 1.0] };
    // Angles between bins and from each bin to the goal direction, once; a cell's direction is
    // the first of its bins in order of angle to the goal (its reachable bin nearest the goal).
    let nb = map.bins.len();
    let angle = |a: P3, b: P3| dot(a, b).clamp(-1.0, 1.0).acos();
    let mut by_goal: Vec<usize> = (0..nb).collect();
    by_goal.sort_by(|&a, &b| dot(map.bins[b], gd).total_cmp(&dot(map.bins[a], gd)).then(a.cmp(&b)));
    const UNKNOWN: u16 = u16::MAX;
    const NONE: u16 = u16::MAX - 1;
    let mut direction: Vec<u16> = vec![UNKNOWN; total];
    let mut dir_of = |cell: usize| -> Option<usize> {
        if direction[cell] == UNKNOWN {
            direction[cell] = by_goal.iter().find(|&&b| map.has(cell, b)).map_or(NONE, |&b| b as u16);
        }
        (direction[cell] != NONE).then_some(direction[cell] as usize)
    };
    let turn: Vec<f64> = (0..nb * nb).map(|k| angle(map.bins[k / nb], map.bins[k % nb])).collect();
    let to_goal: Vec<f64> = map.bins.iter().map(|b| angle(*b, gd)).collect();
    let usable = |cell: usize| !blocked.get(cell).copied().unwrap_or(false);
    let (sd, _gdir) = (dir_of(start)?, dir_of(goal)?);
    if !usable(start) || !usable(goal) {
        return None;
    }
    let goal_centre = map.centre(goal);
    let h = |cell: usize, bin: usize| norm(sub(map.centre(cell), goal_centre)) + turn_weight * to_goal[bin];
    let mut cost = vec![f64::INFINITY; total];
    let mut came = vec![u32::MAX; total];
    let mut closed = vec![false; total];
    let mut heap = BinaryHeap::new();
    cost[start] = 0.0;
    heap.push(Open(h(start, sd), start));
    while let Some(Open(_, cell)) = heap.pop() {
        // A cell is expanded once: later heap entries for it are stale.
        if std::mem::replace(&mut closed[cell], true) {
            continue;
        }
        if cell == goal {
            let mut path = vec![cell];
            let mut c = cell;
            while c != start {
                c = came[c] as usize;
                path.push(c);
            }
            path.reverse();
            return Some(path.into_iter().map(|c| (c, dir_of(c).expect("reachable"))).collect());
        }
        let here = dir_of(cell).expect("reachable");
        let ijk = map.ijk(cell);
        for di in -1i64..=1 {
            for dj in -1i64..=1 {
                for dk in -1i64..=1 {
                    if di == 0 && dj == 0 && dk == 0 {
                        continue;
                    }
                    let n = [ijk[0] as i64 + di, ijk[1] as i64 + dj, ijk[2] as i64 + dk];
                    if n.iter().any(|&v| v < 0 || v >= map.cells as i64) {
                        continue;
                    }
                    let next = map.index([n[0] as usize, n[1] as usize, n[2] as usize]);
                    if closed[next] || !usable(next) {
                        continue;
                    }
                    // No cutting corners: a diagonal step needs every cell it sweeps past free.
                    let cuts = (1..8u8).any(|m| {
                        let o = [(m & 1) as i64 * di, ((m >> 1) & 1) as i64 * dj, ((m >> 2) & 1) as i64 * dk];
                        let p = [ijk[0] as i64 + o[0], ijk[1] as i64 + o[1], ijk[2] as i64 + o[2]];
                        o != [di, dj, dk] && o != [0, 0, 0] && !usable(map.index([p[0] as usize, p[1] as usize, p[2] as usize]))
                    });
                    if cuts {
                        continue;
                    }
                    let Some(nd) = dir_of(next) else { continue };
                    let step = map.cell * ((di * di + dj * dj + dk * dk) as f64).sqrt() + turn_weight * turn[here * nb + nd];
                    let g = cost[cell] + step;
                    if g < cost[next] - 1e-15 {
                        cost[next] = g;
                        came[next] = cell as u32;
                        heap.push(Open(g + h(next, nd), next));
                    }
                }
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planar_two_link_forward_kinematics() {
        let arm = Arm {
            name: "2r".into(),
            description: String::new(),
            joints: vec![
                Joint { a: 0.3, alpha: 0.0, d: 0.0, offset: 0.0, lower: -3.0, upper: 3.0 },
                Joint { a: 0.2, alpha: 0.0, d: 0.0, offset: 0.0, lower: -3.0, upper: 3.0 },
            ],
        };
        let (p, z) = arm.forward(&[std::f64::consts::FRAC_PI_2, -std::f64::consts::FRAC_PI_2]);
        assert!((p[0] - 0.2).abs() < 1e-12 && (p[1] - 0.3).abs() < 1e-12 && p[2].abs() < 1e-12);
        assert!((z[2] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn presets_parse() {
        for (name, text) in PRESETS {
            let arm: Arm = serde_json::from_str(text).unwrap();
            assert_eq!(arm.name, name);
            arm.validate().unwrap();
            assert_eq!(Arm::preset(name).unwrap(), arm);
        }
        assert!(Arm::preset("r2d2").unwrap_err().to_string().contains("presets: nao_left, ur5"));
    }

    #[test]
    fn an_arm_value_round_trips_and_is_checked() {
        let arm = Arm::preset("ur5").unwrap();
        assert_eq!(Arm::from_value(serde_json::to_value(&arm).unwrap()).unwrap(), arm);
        let bad =
            serde_json::json!({"name": "x", "joints": [{"a": 0.1, "alpha": 0.0, "d": 0.0, "lower": 0.0, "upper": 1.0, "offst": 0.0}]});
        let e = Arm::from_value(bad).unwrap_err().to_string();
        assert!(e.starts_with("not a valid arm description: unknown field `offst`"), "{e}");
        let e = Arm::from_value(serde_json::json!({"name": "x", "joints": []})).unwrap_err().to_string();
        assert_eq!(e, "an arm needs at least one joint");
    }

    #[test]
    fn a_map_of_no_cells_or_bins_is_refused() {
        let arm = Arm::preset("ur5").unwrap();
        for (cells, bins, half) in [(0, 8, 1.0), (401, 8, 1.0), (4, 0, 1.0), (4, 8, 0.0), (4, 8, f64::NAN)] {
            assert!(build(&arm, cells, half, bins, 10, 0, &|_| {}).is_err());
        }
    }

    #[test]
    fn astar_goes_around_a_wall_on_a_full_map() {
        let mut map = ReachMap::empty(7, 0.35, 8, 0);
        map.bits.iter_mut().for_each(|w| *w = 1); // bin 0 everywhere
        let mut blocked = vec![false; 7 * 7 * 7];
        // A wall at i = 3 except a gap at j = 6.
        for j in 0..6 {
            for k in 0..7 {
                blocked[map.index([3, j, k])] = true;
            }
        }
        let start = map.index([0, 0, 3]);
        let goal = map.index([6, 0, 3]);
        let path = astar(&map, &blocked, start, goal, map.bins[0], 0.0).unwrap();
        assert!(path.iter().all(|(c, _)| !blocked[*c]));
        assert!(path.iter().any(|(c, _)| map.ijk(*c) == [3, 6, 3]));
    }
}
