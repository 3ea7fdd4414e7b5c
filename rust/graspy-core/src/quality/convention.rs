//! The peers' conventions (`--convention graspit|dexnet|simox`): the same contacts scored the way
//! GraspIt!, Dex-Net and Simox score them, quirks included, so that published figures can be
//! compared. `shared/notes/quality.md` documents each peer's code path; `docs/quality.md` lists
//! where each definition is defective and what graspy does instead.

use super::contact::{cross3, dot3, normalize3, pyramid_edges, sub3, Contact, Wrench, V3};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Convention {
    /// graspy's own definitions.
    Graspy,
    /// GraspIt! (`gws.cpp`, `quality.cpp`): epsilon is -1 without force closure or when the hull
    /// cannot be built.
    GraspIt,
    /// Dex-Net / graspnetAPI (`quality.py`): two contacts are judged by the antipodal angle test
    /// with the normals' sign ignored; epsilon needs the origin within 1e-3 of the hull.
    DexNet,
    /// Simox GraspStudio: unit cone edges at 45 degrees whatever mu is, torques over half the
    /// bounding box's largest extent, force closure within 1e-4, and a quality measured from the
    /// hulls' vertex centroids.
    Simox,
}

impl Convention {
    pub fn parse(name: &str) -> Option<Convention> {
        match name {
            "graspy" => Some(Convention::Graspy),
            "graspit" => Some(Convention::GraspIt),
            "dexnet" => Some(Convention::DexNet),
            "simox" => Some(Convention::Simox),
            _ => None,
        }
    }
}

/// Simox's `MathTools::getRotation(z, n)`: the minimal rotation taking +z onto the unit vector n
/// (a half turn about y when n = -z), as a function applied to vectors.
fn minimal_rotation_from_z(n: V3) -> impl Fn(V3) -> V3 {
    let c = n[2];
    let axis = [-n[1], n[0], 0.0]; // z x n
    move |x: V3| {
        if c < -1.0 + 1e-12 {
            // Half turn about y: (x, y, z) -> (-x, y, -z).
            return [-x[0], x[1], -x[2]];
        }
        // Rodrigues for the minimal rotation: R x = x + v x x + v x (v x x) / (1 + c), v = z x n.
        let vx = cross3(axis, x);
        let vvx = cross3(axis, vx);
        [x[0] + vx[0] + vvx[0] / (1.0 + c), x[1] + vx[1] + vvx[1] / (1.0 + c), x[2] + vx[2] + vvx[2] / (1.0 + c)]
    }
}

/// Simox's `ContactConeGenerator` edges for an outward normal: rim point
/// (cos a cos t_i, cos a sin t_i, cos a), a = atan(mu), rotated onto the normal and normalised.
/// The rim radius should be sin a; Simox computes it and never uses it, so every edge is at 45
/// degrees to the normal and mu has no effect.
pub fn simox_edges(outward: V3, k: usize) -> Vec<V3> {
    let rotate = minimal_rotation_from_z(outward);
    (0..k)
        .map(|i| {
            let t = 2.0 * std::f64::consts::PI * i as f64 / k as f64;
            let rim = rotate([t.cos(), t.sin(), 1.0]);
            normalize3(rim).unwrap_or(outward)
        })
        .collect()
}

/// Simox's wrench points: force e (the unit edge about the outward normal), torque
/// (2 / L) (p - c) x (-e) with L the largest bounding-box extent (`createWrenchPoints`).
pub fn simox_wrenches(contacts: &[Contact], center: V3, largest_extent: f64, k: usize) -> Vec<Wrench> {
    let scale = 2.0 / largest_extent;
    let mut out = Vec::with_capacity(contacts.len() * k);
    for c in contacts {
        let outward = [-c.normal[0], -c.normal[1], -c.normal[2]];
        let arm = sub3(c.point, center);
        for e in simox_edges(outward, k) {
            let tau = cross3(arm, [-e[0], -e[1], -e[2]]);
            out.push([e[0], e[1], e[2], scale * tau[0], scale * tau[1], scale * tau[2]]);
        }
    }
    out
}

/// Dex-Net's `force_closure` for two contacts: each contact's angle between its normal and the
/// line to the other contact is at most atan(mu), with the normals' sign ignored
/// (`use_abs_value=True`), so two antipodal points carrying the same normal pass.
pub fn dexnet_antipodal(a: &Contact, b: &Contact) -> bool {
    let line = sub3(b.point, a.point);
    let Some(line) = normalize3(line) else {
        return false;
    };
    let limit = a.mu.min(b.mu).atan();
    let angle = |n: V3| dot3(n, line).abs().min(1.0).acos();
    angle(a.normal) <= limit && angle(b.normal) <= limit
}

/// Dex-Net's `Contact3D.tangents` t1 for an inward normal n: the tangent plane's basis from the
/// SVD of n as a 3x1 matrix (LAPACK factors it by one Householder reflection H = I - tau v v^T,
/// so U's last two columns are H's), the second vector flipped to make (t1, t2, n) right-handed,
/// then t1 rotated in that plane to the best of 1000 angles theta_i (accumulated by repeated
/// addition of 2 pi / 1000, as Dex-Net's loop does) for its x component, strict '>' from 0, so
/// theta = 0 when no candidate has a positive x component.
pub fn dexnet_tangent(inward: V3) -> V3 {
    let (x, y) = householder_tangent_basis(inward);
    let y = if dot3(cross3(x, y), inward) < 0.0 { [-y[0], -y[1], -y[2]] } else { y };
    let (mut theta, step) = (0.0f64, 2.0 * std::f64::consts::PI / 1000.0);
    let (mut best, mut best_theta) = (0.0f64, 0.0f64);
    for _ in 0..1000 {
        let score = theta.cos() * x[0] + theta.sin() * y[0];
        if score > best {
            best = score;
            best_theta = theta;
        }
        theta += step;
    }
    let (s, c) = best_theta.sin_cos();
    [c * x[0] + s * y[0], c * x[1] + s * y[1], c * x[2] + s * y[2]]
}

/// Columns 2 and 3 of the Householder reflection LAPACK's `dgeqrf`/`dlarfg` builds for the
/// column n: beta = -sign(n_0) |n|, v = (1, n_1, n_2) / (n_0 - beta), tau = (beta - n_0) / beta,
/// H = I - tau v v^T.
fn householder_tangent_basis(n: V3) -> (V3, V3) {
    let norm = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    let beta = if n[0] >= 0.0 { -norm } else { norm };
    let v = [1.0, n[1] / (n[0] - beta), n[2] / (n[0] - beta)];
    let tau = (beta - n[0]) / beta;
    let column = |j: usize| -> V3 {
        let mut c = [0.0; 3];
        for (i, ci) in c.iter_mut().enumerate() {
            *ci = if i == j { 1.0 } else { 0.0 } - tau * v[i] * v[j];
        }
        c
    };
    (column(1), column(2))
}

/// Dex-Net's default torque radius when `torque_scaling` is not configured: lambda =
/// 1 / median(bbox max corner), so r = the median of the bounding box's maximum corner's
/// coordinates (coordinates, not extents: it depends on where the mesh's origin is).
pub fn dexnet_default_torque_radius(bbox_max: V3) -> f64 {
    let mut v = bbox_max;
    v.sort_by(f64::total_cmp);
    v[1]
}

/// Simox's torque radius: half the largest extent of the bounding box from `low` to `high`
/// (`createWrenchPoints` divides torques by half of `maxDistance`, the box's largest side).
pub fn simox_default_torque_radius(low: V3, high: V3) -> f64 {
    0.5 * (0..3).map(|k| high[k] - low[k]).fold(f64::NEG_INFINITY, f64::max)
}

impl Convention {
    /// The torque radius this convention uses by default for `mesh` about `center`: graspy and
    /// GraspIt! the largest vertex distance ([`super::default_torque_radius`]); Dex-Net the
    /// median of the bounding box's maximum corner ([`dexnet_default_torque_radius`]); Simox
    /// half the bounding box's largest extent ([`simox_default_torque_radius`]).
    pub fn default_torque_radius(self, mesh: &crate::mesh::Mesh, center: V3) -> f64 {
        let (lo, hi) = mesh.bounds();
        match self {
            Convention::Graspy | Convention::GraspIt => super::default_torque_radius(mesh.vertices(), center),
            Convention::DexNet => dexnet_default_torque_radius(hi.to_array()),
            Convention::Simox => simox_default_torque_radius(lo.to_array(), hi.to_array()),
        }
    }
}

/// GraspIt!'s and Dex-Net's edges are graspy's (normal component 1); only the tangent differs.
pub fn convention_edges(contact: &Contact, k: usize, convention: Convention) -> Vec<V3> {
    let tangent = match (contact.tangent, convention) {
        (Some(t), _) => t,
        (None, Convention::DexNet) => dexnet_tangent(contact.normal),
        (None, _) => super::contact::default_tangent(contact.normal),
    };
    pyramid_edges(contact.normal, tangent, contact.mu, k)
}

/// Simox's `minOffset`: the distance from the hull's vertex centroid to its nearest facet (not
/// from the wrench-space origin). 0 for a degenerate set.
pub fn simox_min_offset(wrenches: &[Wrench]) -> f64 {
    match super::metrics::grasp_wrench_space(wrenches) {
        Some(hull) => hull.distance_to_boundary(&hull.vertex_centroid(wrenches)).max(0.0),
        None => 0.0,
    }
}

/// Simox's object wrench space (`calculateOWS` -> `sampleObjectPoints`): triangle centroids with
/// outward face normals, every triangle when there are at most `samples`, else `samples`
/// triangles drawn uniformly (by count, not area) with `seed`; wrenches as [`simox_wrenches`].
pub fn simox_object_wrench_space(
    mesh: &crate::mesh::Mesh,
    center: V3,
    largest_extent: f64,
    k: usize,
    samples: usize,
    seed: u64,
) -> Vec<Wrench> {
    use rand::{RngExt, SeedableRng};
    let n = mesh.triangles().len();
    let chosen: Vec<u32> = if n <= samples {
        (0..n as u32).collect()
    } else {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
        (0..samples).map(|_| rng.random_range(0..n as u32)).collect()
    };
    let v = mesh.vertices();
    let contacts: Vec<Contact> = chosen
        .iter()
        .map(|&t| {
            let tri = mesh.triangles()[t as usize];
            let centroid = (v[tri[0] as usize] + v[tri[1] as usize] + v[tri[2] as usize]) / 3.0;
            Contact { point: centroid.to_array(), normal: mesh.inward_normal(t), tangent: None, mu: 1.0, torsion: None }
        })
        .collect();
    simox_wrenches(&contacts, center, largest_extent, k)
}

/// Per-grasp results in a peer's convention.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConventionQuality {
    pub rank: usize,
    pub force_closure: bool,
    pub epsilon: f64,
    pub volume: f64,
    /// Simox: minOffset(GWS) / minOffset(OWS); NaN for the other conventions.
    pub quality: f64,
}

/// One grasp in a peer's convention. `torque_radius` is the convention's (the caller picks
/// GraspIt's max vertex distance, Dex-Net's median bounding-box corner, or Simox's half extent);
/// `simox_ows_min_offset` is [`simox_min_offset`] of [`simox_object_wrench_space`].
pub fn convention_quality(
    grasp: &[Contact],
    convention: Convention,
    center: V3,
    torque_radius: f64,
    k: usize,
    simox_ows_min_offset: f64,
) -> ConventionQuality {
    use super::metrics::{grasp_wrench_space, wrench_rank, wrench_space_quality};
    let torque_wrenches = |edges: &dyn Fn(&Contact) -> Vec<V3>| -> Vec<Wrench> {
        grasp
            .iter()
            .flat_map(|c| {
                let arm = sub3(c.point, center);
                edges(c).into_iter().map(move |f| super::contact::edge_wrench(arm, f, torque_radius))
            })
            .collect()
    };
    match convention {
        Convention::Graspy | Convention::GraspIt => {
            let w = torque_wrenches(&|c| convention_edges(c, k, convention));
            let q = wrench_space_quality(&w);
            let epsilon = if convention == Convention::GraspIt && !q.force_closure { -1.0 } else { q.epsilon };
            ConventionQuality { rank: q.rank, force_closure: q.force_closure, epsilon, volume: q.volume, quality: f64::NAN }
        }
        Convention::DexNet => {
            let w = torque_wrenches(&|c| convention_edges(c, k, convention));
            let rank = wrench_rank(&w);
            let hull = if rank == 6 { grasp_wrench_space(&w) } else { None };
            let signed = hull.as_ref().map(|h| h.distance_to_boundary(&[0.0; 6]));
            // Dex-Net's QP accepts the origin within 1e-3 of the hull, flat hulls included.
            let force_closure = if grasp.len() == 2 {
                dexnet_antipodal(&grasp[0], &grasp[1])
            } else {
                super::metrics::relative_origin_distance(&w).is_some_and(|d| d > -1e-3)
            };
            let epsilon = match signed {
                Some(d) if d > 0.0 => d,
                _ => 0.0,
            };
            ConventionQuality { rank, force_closure, epsilon, volume: f64::NAN, quality: f64::NAN }
        }
        Convention::Simox => {
            let w = simox_wrenches(grasp, center, 2.0 * torque_radius, k);
            let rank = wrench_rank(&w);
            match if rank == 6 { grasp_wrench_space(&w) } else { None } {
                Some(hull) => {
                    let min_offset = hull.distance_to_boundary(&hull.vertex_centroid(&w)).max(0.0);
                    let quality = if simox_ows_min_offset > 0.0 { min_offset / simox_ows_min_offset } else { f64::NAN };
                    ConventionQuality {
                        rank,
                        force_closure: hull.distance_to_boundary(&[0.0; 6]) >= -1e-4,
                        epsilon: min_offset,
                        volume: hull.volume(),
                        quality,
                    }
                }
                // qhull's joggle gives a flat set a sliver hull; the origin in its relative
                // interior then passes Simox's 1e-4 test, with a quality of about 1e-11.
                None => ConventionQuality {
                    rank,
                    force_closure: super::metrics::relative_origin_distance(&w).is_some_and(|d| d >= -1e-4),
                    epsilon: 0.0,
                    volume: 0.0,
                    quality: 0.0,
                },
            }
        }
    }
}
