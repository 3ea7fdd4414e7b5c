//! Wrench-space metrics: force closure, the Ferrari-Canny epsilon in the L1 (sum-magnitude) and
//! L-infinity (max-magnitude) models, the 6-D hull volume, and the object-wrench-space fit of
//! seed 004 section 2.1.2.
//!
//! Rank-deficient wrench sets (two hard contacts give rank 5) are detected first, by pivoted
//! Gram-Schmidt, and get force_closure = false, epsilon = 0, volume = 0 without any hull: no
//! qhull noise, no -1.

use super::contact::Wrench;
use super::hull::{dot, Degenerate, Hull};

/// Relative tolerance of hull and rank decisions (times the largest wrench magnitude).
pub const RELATIVE_TOLERANCE: f64 = 1e-12;
/// The origin must be at least this far (relative) inside the hull for force closure.
pub const FORCE_CLOSURE_MARGIN: f64 = 1e-10;
/// Iterations of the expanding-polytope search for the L-infinity epsilon.
const MAX_EXPANSIONS: usize = 10_000;

#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct WrenchSpaceQuality {
    /// Rank of the wrench matrix (6 for a full-dimensional wrench space).
    pub rank: usize,
    /// The origin is strictly inside the hull of the primitive wrenches.
    pub force_closure: bool,
    /// L1 Ferrari-Canny epsilon: distance from the origin to the hull's boundary (0 without force
    /// closure).
    pub epsilon: f64,
    /// 6-D volume of the hull (0 when rank < 6).
    pub volume: f64,
}

/// Scale of a wrench set: its largest magnitude.
fn scale(wrenches: &[Wrench]) -> f64 {
    wrenches.iter().map(|w| dot(w, w).sqrt()).fold(0.0, f64::max)
}

/// Rank of the 6 x N matrix of `wrenches`, by Gram-Schmidt with pivoting on the largest residual.
pub fn wrench_rank(wrenches: &[Wrench]) -> usize {
    let s = scale(wrenches);
    if !(s > 0.0) {
        return 0;
    }
    let mut residual: Vec<Wrench> = wrenches.to_vec();
    let mut rank = 0;
    while rank < 6 {
        let (best, norm2) =
            residual.iter().enumerate().map(|(i, r)| (i, dot(r, r))).fold((usize::MAX, 0.0), |acc, x| if x.1 > acc.1 { x } else { acc });
        if best == usize::MAX || norm2.sqrt() <= 1e-10 * s {
            break;
        }
        let len = norm2.sqrt();
        let mut q = residual[best];
        for x in q.iter_mut() {
            *x /= len;
        }
        for r in residual.iter_mut() {
            let c = dot(r, &q);
            for k in 0..6 {
                r[k] -= c * q[k];
            }
        }
        rank += 1;
    }
    rank
}

/// An orthonormal basis of the span of `wrenches` (pivoted Gram-Schmidt).
fn span_basis(wrenches: &[Wrench]) -> Vec<Wrench> {
    let s = scale(wrenches);
    let mut residual: Vec<Wrench> = wrenches.to_vec();
    let mut basis = Vec::new();
    while basis.len() < 6 {
        let (best, norm2) =
            residual.iter().enumerate().map(|(i, r)| (i, dot(r, r))).fold((usize::MAX, 0.0), |acc, x| if x.1 > acc.1 { x } else { acc });
        if best == usize::MAX || norm2.sqrt() <= 1e-10 * s {
            break;
        }
        let len = norm2.sqrt();
        let mut q = residual[best];
        for x in q.iter_mut() {
            *x /= len;
        }
        for r in residual.iter_mut() {
            let c = dot(r, &q);
            for k in 0..6 {
                r[k] -= c * q[k];
            }
        }
        basis.push(q);
    }
    basis
}

fn relative_distance<const R: usize>(wrenches: &[Wrench], basis: &[Wrench]) -> Option<f64> {
    let coords: Vec<[f64; R]> = wrenches
        .iter()
        .map(|w| {
            let mut c = [0.0; R];
            for (k, b) in basis.iter().enumerate().take(R) {
                c[k] = dot(w, b);
            }
            c
        })
        .collect();
    let s = scale(wrenches);
    Hull::<R>::build(&coords, RELATIVE_TOLERANCE * s).ok().map(|h| h.distance_to_boundary(&[0.0; R]))
}

/// Signed distance from the origin to the boundary of conv(wrenches) measured inside their
/// span (positive inside): what qhull's joggle makes of a flat wrench set, where Simox and
/// Dex-Net then see force closure (a flat set cannot resist every wrench; graspy never says it
/// does). None when the set is also flat within its span (the origin is then not in its
/// relative interior) or of rank below 3.
pub fn relative_origin_distance(wrenches: &[Wrench]) -> Option<f64> {
    let basis = span_basis(wrenches);
    match basis.len() {
        6 => grasp_wrench_space(wrenches).map(|h| h.distance_to_boundary(&[0.0; 6])),
        5 => relative_distance::<5>(wrenches, &basis),
        4 => relative_distance::<4>(wrenches, &basis),
        3 => relative_distance::<3>(wrenches, &basis),
        _ => None,
    }
}

/// Builds the L1 grasp wrench space; None when it is not full-dimensional.
///
/// The hull is checked: no wrench may lie above a facet by more than 1e-4 of the wrenches'
/// scale. Sets with many exactly coplanar wrenches (several contacts on one flat face, with one
/// normal) can make the incremental construction (no facet merging) keep a facet that does not
/// support the set, which puts the boundary too near the origin: eight such contacts on a box
/// gave epsilon 0.276 where qhull's is 0.282. Such a hull is built again with a coarser
/// coplanarity tolerance (there: a few facets 1e-5 off, the distance to the boundary qhull's to
/// 1e-12), then from the wrenches' coordinates scaled by fixed factors within 1e-9 (1e-7, 1e-5)
/// of 1, a deterministic joggle like qhull's `QJ`; None when every attempt fails.
pub fn grasp_wrench_space(wrenches: &[Wrench]) -> Option<Hull<6>> {
    let s = scale(wrenches);
    if !(s > 0.0) || wrench_rank(wrenches) < 6 {
        return None;
    }
    let supports_all = |hull: &Hull<6>, points: &[Wrench]| {
        let tolerance = 1e-4 * s;
        for (k, f) in hull.facets().enumerate() {
            // With 128 pyramid edges this check (every facet against every wrench) takes half a
            // second: when cancelled, the hull is accepted unchecked, and callers, which check
            // the flag after their hulls, discard it.
            if k.is_multiple_of(256) && crate::cancel::requested() {
                return true;
            }
            if !points.iter().all(|w| dot(&f.normal, w) - f.offset <= tolerance) {
                return false;
            }
        }
        true
    };
    let joggle = |amplitude: f64| -> Vec<Wrench> {
        wrenches
            .iter()
            .enumerate()
            .map(|(i, w)| {
                // A fixed pseudo-random factor per coordinate (a Weyl sequence).
                let mut out = *w;
                for (k, x) in out.iter_mut().enumerate() {
                    let u = ((i * 6 + k) as f64 * 0.618_033_988_749_894_9 + 0.5).fract() - 0.5;
                    *x *= 1.0 + 2.0 * amplitude * u;
                }
                out
            })
            .collect()
    };
    match Hull::<6>::build(wrenches, RELATIVE_TOLERANCE * s) {
        Ok(hull) if supports_all(&hull, wrenches) => return Some(hull),
        Ok(_) => {}
        Err(Degenerate::Flat) | Err(Degenerate::TooFewPoints) | Err(Degenerate::Cancelled) => return None,
    }
    if let Some(hull) = Hull::<6>::build(wrenches, 1e-10 * s).ok().filter(|h| supports_all(h, wrenches)) {
        return Some(hull);
    }
    for (amplitude, tolerance) in [(1e-9, 1e-12), (1e-7, 1e-10), (1e-5, 1e-8)] {
        let joggled = joggle(amplitude);
        if let Some(hull) = Hull::<6>::build(&joggled, tolerance * s).ok().filter(|h| supports_all(h, &joggled)) {
            return Some(hull);
        }
    }
    None
}

/// Force closure, epsilon and volume of the L1 grasp wrench space conv(wrenches).
///
/// Two fingers pinching a box's opposite faces through its centre: hard point contacts cannot
/// resist a torque about the line through them, soft pads can.
///
/// ```
/// use graspy_core::quality::contact::primitive_wrenches;
/// use graspy_core::quality::{wrench_space_quality, Contact, WrenchModel};
/// let pinch = [([0.04, 0.0, 0.0], [-1.0, 0.0, 0.0]), ([-0.04, 0.0, 0.0], [1.0, 0.0, 0.0])]
///     .map(|(point, normal)| Contact { point, normal, tangent: None, mu: 0.5, torsion: None });
/// let model = |torsion| WrenchModel { center: [0.0; 3], torque_radius: 0.05, edges: 8, torsion };
/// let hard = wrench_space_quality(&primitive_wrenches(&pinch, &model(0.0)));
/// assert!(!hard.force_closure && hard.epsilon == 0.0 && hard.rank == 5);
/// let soft = wrench_space_quality(&primitive_wrenches(&pinch, &model(0.003)));
/// assert!(soft.force_closure && soft.epsilon > 0.0 && soft.rank == 6);
/// ```
pub fn wrench_space_quality(wrenches: &[Wrench]) -> WrenchSpaceQuality {
    let rank = wrench_rank(wrenches);
    let zero = WrenchSpaceQuality { rank, force_closure: false, epsilon: 0.0, volume: 0.0 };
    if rank < 6 {
        return zero;
    }
    let Some(hull) = grasp_wrench_space(wrenches) else {
        return zero;
    };
    let s = scale(wrenches);
    let distance = hull.distance_to_boundary(&[0.0; 6]);
    let force_closure = distance > FORCE_CLOSURE_MARGIN * s;
    WrenchSpaceQuality { rank, force_closure, epsilon: if force_closure { distance } else { 0.0 }, volume: hull.volume() }
}

/// The distance from the origin to the boundary of a convex set given by its support point
/// function, by an expanding polytope: the hull of `seeds` is refined where it is closest to the
/// origin with the set's support point in that facet's normal, until that facet supports the set
/// (its distance is then exact, because the inner polytope's boundary is nowhere farther than
/// the set's). Returns 0 when the origin is not strictly inside. `scale` bounds the magnitudes.
fn expanding_distance(mut points: Vec<Wrench>, support: impl Fn(&[f64; 6]) -> Wrench, scale: f64) -> f64 {
    let tolerance = RELATIVE_TOLERANCE * scale * 100.0;
    let Ok(mut hull) = Hull::<6>::build(&points, RELATIVE_TOLERANCE * scale) else {
        return 0.0;
    };
    for _ in 0..MAX_EXPANSIONS {
        let Some(closest) = hull.closest_facet(&[0.0; 6]) else {
            return 0.0;
        };
        let (normal, offset) = (closest.normal, closest.offset);
        let candidate = support(&normal);
        let gap = dot(&normal, &candidate) - offset;
        if gap <= tolerance {
            return if offset > FORCE_CLOSURE_MARGIN * scale { offset } else { 0.0 };
        }
        points.push(candidate);
        let index = points.len() as u32 - 1;
        if !hull.insert(&points, index) {
            // Numerically stuck: the current facet distance is a lower bound within tolerance.
            return if offset > FORCE_CLOSURE_MARGIN * scale { offset } else { 0.0 };
        }
    }
    hull.distance_to_boundary(&[0.0; 6]).max(0.0)
}

/// L1 epsilon (and so force closure) without the whole hull: `expanding_distance` over
/// conv(wrenches), seeded with an initial simplex. The volume needs the whole hull; this does not.
pub fn epsilon_l1(wrenches: &[Wrench]) -> (usize, f64) {
    let rank = wrench_rank(wrenches);
    if rank < 6 {
        return (rank, 0.0);
    }
    let s = scale(wrenches);
    let support = |u: &[f64; 6]| -> Wrench { *wrenches.iter().max_by(|a, b| dot(a, u).total_cmp(&dot(b, u))).expect("non-empty") };
    // Seed: a greedy full-dimensional simplex; the expansion adds only the points it needs.
    let Some(simplex) = super::hull::initial_simplex(wrenches, s) else {
        return (rank, 0.0);
    };
    let seeds: Vec<Wrench> = simplex.iter().map(|&i| wrenches[i as usize]).collect();
    (rank, expanding_distance(seeds, support, s))
}

/// L-infinity epsilon: the distance from the origin to the boundary of the Minkowski sum of the
/// contacts' wrench sets conv({0} u W_c) (each contact's normal force between 0 and 1; the
/// origin is included as in GraspIt!'s L-infinity GWS with its prod(m_i + 1) points), by
/// `expanding_distance` with the sum's support point h(u) = sum over contacts of
/// max(0, max_j u . w_cj): no enumeration of the k^C vertex sums.
pub fn epsilon_linf(per_contact: &[Vec<Wrench>]) -> f64 {
    if per_contact.is_empty() || per_contact.iter().any(|w| w.is_empty()) {
        return 0.0;
    }
    let all: Vec<Wrench> = per_contact.iter().flatten().copied().collect();
    if wrench_rank(&all) < 6 {
        return 0.0;
    }
    let support = |u: &[f64; 6]| -> Wrench {
        let mut sum = [0.0; 6];
        for w in per_contact {
            let best = w.iter().max_by(|a, b| dot(a, u).total_cmp(&dot(b, u))).expect("non-empty");
            // A contact may also push with zero force.
            if dot(best, u) > 0.0 {
                for k in 0..6 {
                    sum[k] += best[k];
                }
            }
        }
        sum
    };
    // Seed polytope: support points along the 12 coordinate directions and 64 sign patterns.
    let mut points: Vec<Wrench> = Vec::new();
    for i in 0..6 {
        for sign in [1.0, -1.0] {
            let mut u = [0.0; 6];
            u[i] = sign;
            points.push(support(&u));
        }
    }
    for pattern in 0..64u32 {
        let mut u = [0.0; 6];
        for (i, x) in u.iter_mut().enumerate() {
            *x = if pattern >> i & 1 == 1 { 1.0 } else { -1.0 };
        }
        points.push(support(&u));
    }
    points.sort_by(|a, b| a.iter().zip(b).map(|(x, y)| x.total_cmp(y)).find(|o| o.is_ne()).unwrap_or(std::cmp::Ordering::Equal));
    points.dedup();
    let s = scale(&points).max(f64::MIN_POSITIVE);
    // The expansion starts from a greedy simplex of those 76 support points, as epsilon_l1's
    // does: the hull of all 76 has about 2,900 facets on a 3-contact grasp and took 3.6 ms of
    // its 3.7 ms; the simplex (7 facets) and the 13 support points the expansion then adds take
    // about 0.2 ms (rust/graspy-core/examples/linf.rs). Both stop within the same tolerance of
    // the exact distance.
    let seeds = match super::hull::initial_simplex(&points, s) {
        Some(simplex) => simplex.iter().map(|&i| points[i as usize]).collect(),
        None => points,
    };
    expanding_distance(seeds, support, s)
}

/// Seed 004 section 2.1.2: the largest factor q such that q times the object wrench space fits
/// inside the grasp wrench space. For facets n . x <= d of the GWS (origin inside), q x OWS is
/// inside iff q h_OWS(n) <= d for every facet, so q = min over facets with h_OWS(n) > 0 of
/// d / h_OWS(n), h_OWS the support function of the OWS points. 0 without force closure.
pub fn ows_fit(gws: &Hull<6>, ows: &[Wrench]) -> f64 {
    if ows.is_empty() {
        return 0.0;
    }
    let mut q = f64::INFINITY;
    for f in gws.facets() {
        if f.offset <= 0.0 {
            return 0.0;
        }
        let h = ows.iter().map(|w| dot(&f.normal, w)).fold(f64::NEG_INFINITY, f64::max);
        if h > 0.0 {
            q = q.min(f.offset / h);
        }
    }
    if q.is_finite() {
        q
    } else {
        0.0
    }
}
