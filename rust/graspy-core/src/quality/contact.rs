//! The contact model (issue: quality engine, item 1): point contacts with Coulomb friction,
//! the cone linearised into a k-edge pyramid, optional soft-finger torsion, and the wrenches
//! they exert about the centre of mass (seed 004 section 2.1.2, "Grasp quality metrics").

/// Default friction coefficient.
pub const DEFAULT_MU: f64 = 0.5;
/// Default number of pyramid edges.
pub const DEFAULT_CONE_EDGES: usize = 8;

pub type V3 = [f64; 3];
pub type Wrench = [f64; 6];

pub fn dot3(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub fn cross3(a: V3, b: V3) -> V3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

pub fn sub3(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub fn norm3(a: V3) -> f64 {
    dot3(a, a).sqrt()
}

pub fn normalize3(a: V3) -> Option<V3> {
    let n = norm3(a);
    (n.is_finite() && n > 0.0).then(|| [a[0] / n, a[1] / n, a[2] / n])
}

/// graspy's deterministic tangent u for an inward unit normal n: the coordinate axis least
/// aligned with n (the first such axis on ties), projected onto the tangent plane and
/// normalised. Continuous except where the least-aligned axis changes; override it per contact
/// (`tangents`) to reproduce another tool's pyramid orientation, which can move epsilon by up to
/// about 7 % (half an edge step).
pub fn default_tangent(n: V3) -> V3 {
    let mut axis = 0;
    for i in 1..3 {
        if n[i].abs() < n[axis].abs() {
            axis = i;
        }
    }
    let mut e = [0.0; 3];
    e[axis] = 1.0;
    let d = dot3(e, n);
    normalize3([e[0] - d * n[0], e[1] - d * n[1], e[2] - d * n[2]]).unwrap_or([1.0, 0.0, 0.0])
}

/// The friction coefficient beyond which the pyramid is built as if it were this one: its half
/// angle atan(1e3) is 0.057 degrees short of a half-space, while its edges, of length about mu,
/// set the wrench hull's scale, and the hull's tolerances (1e-12 of that scale) then swamp an
/// epsilon of a few hundredths: mu 1e5 halved the cup's epsilon, 1e9 lost force closure. Up to
/// the cap force closure is monotone in mu and epsilon moves by less than 1e-9 relative between
/// mu 1e3 and 1e4 on the cup's planned grasps (docs/quality.md, "Numeric range").
pub const MU_HALF_SPACE: f64 = 1e3;
/// Soft-finger torsion is used up to this many torque radii (gamma / r, the torsional rows of
/// the wrenches): beyond about 15 r the cup's epsilon no longer changes, and at 1.4e10 r the
/// hull's scale swamped it (force closure lost), as [`MU_HALF_SPACE`] for friction.
pub const TORSION_UNLIMITED: f64 = 1e3;
/// The torque radius is used no smaller than this fraction of the grasp's longest lever arm:
/// a smaller r makes the torque rows, arm / r, dominate the hull's scale (at arm / r = 5e9 the
/// cup lost force closure), while epsilon already converges (1e-6 relative at 1e3).
pub const MIN_TORQUE_RADIUS_FRACTION: f64 = 1e-3;

/// The torque radius the wrenches of `contacts` are built with: the model's, but at least
/// [`MIN_TORQUE_RADIUS_FRACTION`] of the longest lever arm from the torque origin.
pub fn effective_torque_radius(contacts: &[Contact], model: &WrenchModel) -> f64 {
    let arm = contacts.iter().map(|c| norm3(sub3(c.point, model.center))).fold(0.0, f64::max);
    model.torque_radius.max(MIN_TORQUE_RADIUS_FRACTION * arm)
}

/// The pyramid edges f_j = n + mu (cos t_j u + sin t_j v), t_j = 2 pi j / k, j = 0..k-1, with
/// v = n x u: normal component 1, so |f_j| = sqrt(1 + mu^2) (the GraspIt!/Dex-Net convention).
/// `u` is made orthogonal to `n` first; mu is capped at [`MU_HALF_SPACE`].
pub fn pyramid_edges(n: V3, u: V3, mu: f64, k: usize) -> Vec<V3> {
    let mu = mu.min(MU_HALF_SPACE);
    let d = dot3(u, n);
    let u = normalize3([u[0] - d * n[0], u[1] - d * n[1], u[2] - d * n[2]]).unwrap_or_else(|| default_tangent(n));
    let v = cross3(n, u);
    (0..k)
        .map(|j| {
            let t = 2.0 * std::f64::consts::PI * j as f64 / k as f64;
            let (s, c) = t.sin_cos();
            [n[0] + mu * (c * u[0] + s * v[0]), n[1] + mu * (c * u[1] + s * v[1]), n[2] + mu * (c * u[2] + s * v[2])]
        })
        .collect()
}

/// One contact of a grasp.
#[derive(Debug, Clone, Copy)]
pub struct Contact {
    /// Position, m, object frame.
    pub point: V3,
    /// Inward unit normal (into the object).
    pub normal: V3,
    /// Tangent u of the pyramid; graspy's [`default_tangent`] when None.
    pub tangent: Option<V3>,
    /// Friction coefficient.
    pub mu: f64,
    /// This contact's soft-finger torsion gamma, m, when it differs from the model's (an edge
    /// contact of a finger resists none); None: the model's.
    pub torsion: Option<f64>,
}

/// How contacts become wrenches.
#[derive(Debug, Clone, Copy)]
pub struct WrenchModel {
    /// Torque origin: the centre of mass, m.
    pub center: V3,
    /// Torque radius r: torques are divided by it so that wrenches are dimensionless.
    pub torque_radius: f64,
    /// Pyramid edges k.
    pub edges: usize,
    /// Soft-finger torsion gamma, m: the largest torsional moment about the normal per unit
    /// normal force (0 for hard point contacts).
    pub torsion: f64,
}

/// The primitive wrenches w = [f ; (p - c) x f / r] of every pyramid edge of every contact.
///
/// Soft fingers use the decoupled linear model |f_t| <= mu f_n, |tau_n| <= gamma f_n: each edge
/// appears twice, with torsion +gamma n and -gamma n added to its moment (2k wrenches per
/// contact). gamma / r is dimensionless, so the quality does not change with units (Dex-Net's
/// pi r_f^2 mu lambda n columns do).
///
/// The torque radius is [`effective_torque_radius`] and torsion is capped at
/// [`TORSION_UNLIMITED`] of it, so that no row of the wrenches outgrows the others beyond what
/// the hull's tolerances resolve.
pub fn primitive_wrenches(contacts: &[Contact], model: &WrenchModel) -> Vec<Wrench> {
    let r = effective_torque_radius(contacts, model);
    wrenches_with_radius(contacts, model, r)
}

fn wrenches_with_radius(contacts: &[Contact], model: &WrenchModel, r: f64) -> Vec<Wrench> {
    let mut out = Vec::with_capacity(contacts.len() * model.edges * 2);
    let inv_r = 1.0 / r;
    for c in contacts {
        let tangent = c.tangent.unwrap_or_else(|| default_tangent(c.normal));
        let arm = sub3(c.point, model.center);
        let torsion = c.torsion.unwrap_or(model.torsion).min(TORSION_UNLIMITED * r);
        for f in pyramid_edges(c.normal, tangent, c.mu, model.edges) {
            let tau = cross3(arm, f);
            if torsion > 0.0 {
                for sign in [1.0, -1.0] {
                    let g = sign * torsion;
                    out.push([
                        f[0],
                        f[1],
                        f[2],
                        (tau[0] + g * c.normal[0]) * inv_r,
                        (tau[1] + g * c.normal[1]) * inv_r,
                        (tau[2] + g * c.normal[2]) * inv_r,
                    ]);
                }
            } else {
                out.push(edge_wrench(arm, f, r));
            }
        }
    }
    out
}

/// The wrench of force `f` applied at lever arm `arm` (p - c): [f ; arm x f / r].
pub fn edge_wrench(arm: V3, f: V3, torque_radius: f64) -> Wrench {
    let t = cross3(arm, f);
    [f[0], f[1], f[2], t[0] / torque_radius, t[1] / torque_radius, t[2] / torque_radius]
}

/// The wrenches of each contact separately (for the max-magnitude model), with the grasp's one
/// [`effective_torque_radius`].
pub fn wrenches_per_contact(contacts: &[Contact], model: &WrenchModel) -> Vec<Vec<Wrench>> {
    let r = effective_torque_radius(contacts, model);
    contacts.iter().map(|c| wrenches_with_radius(std::slice::from_ref(c), model, r)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edges_have_unit_normal_component_and_lie_on_the_cone() {
        let n = normalize3([0.3, -0.2, 0.9]).unwrap();
        let u = default_tangent(n);
        assert!(dot3(u, n).abs() < 1e-15);
        for f in pyramid_edges(n, u, 0.5, 8) {
            assert!((dot3(f, n) - 1.0).abs() < 1e-14);
            let tangential = sub3(f, n);
            assert!((norm3(tangential) - 0.5).abs() < 1e-14);
        }
    }

    #[test]
    fn first_edge_points_along_the_tangent() {
        let f = pyramid_edges([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], 0.25, 4);
        assert_eq!(f[0], [0.25, 0.0, 1.0]);
        assert!((f[1][1] - 0.25).abs() < 1e-15 && f[1][0].abs() < 1e-15);
    }
}
