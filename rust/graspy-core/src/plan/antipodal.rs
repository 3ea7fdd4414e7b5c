//! Antipodal candidates: surface points sampled by area (seeded), a line from each along its
//! inward normal, jittered inside the friction cone, and the opposite contact where a jaw closing
//! along that line from the far end of the stroke meets the surface (the last surface along the
//! line within the stroke, so a cup is taken across its diameter, not across its wall); the pairs
//! whose normals lie in each other's friction cones, each with several approach directions about
//! the grasp axis.

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

use super::Candidate;
use crate::mesh::Mesh;
use crate::quality::contact::{cross3, dot3, normalize3, sub3, V3};

#[derive(Debug, Clone, Copy)]
pub struct AntipodalParams {
    pub samples: usize,
    /// Approach directions per contact pair, evenly spaced about the grasp axis.
    pub rotations: usize,
    pub mu: f64,
    pub min_opening: f64,
    pub max_opening: f64,
    /// How much wider than the contacts the hand opens on each side before closing, m.
    pub pre_opening: f64,
    /// Straight down (minus the support normal): approaches are spread over the half circle
    /// about the grasp axis that does not point up, since coming from under the support is
    /// infeasible.
    pub down: V3,
    pub seed: u64,
}

/// A unit vector inside the cone of half-angle `half_angle` about the unit `axis`, uniform in
/// solid angle.
fn jitter(axis: V3, half_angle: f64, rng: &mut Pcg64) -> V3 {
    let cos_max = half_angle.cos();
    let cos_a = 1.0 - rng.random::<f64>() * (1.0 - cos_max);
    let sin_a = (1.0 - cos_a * cos_a).max(0.0).sqrt();
    let phi = rng.random::<f64>() * 2.0 * std::f64::consts::PI;
    let u = crate::quality::contact::default_tangent(axis);
    let v = cross3(axis, u);
    let d = [
        cos_a * axis[0] + sin_a * (phi.cos() * u[0] + phi.sin() * v[0]),
        cos_a * axis[1] + sin_a * (phi.cos() * u[1] + phi.sin() * v[1]),
        cos_a * axis[2] + sin_a * (phi.cos() * u[2] + phi.sin() * v[2]),
    ];
    normalize3(d).unwrap_or(axis)
}

/// The angle between unit vectors, radians.
fn angle(a: V3, b: V3) -> f64 {
    dot3(a, b).clamp(-1.0, 1.0).acos()
}

/// The unit part of `v` perpendicular to the unit `axis`, if `v` is not (nearly) along it.
fn orthogonal_part(v: V3, axis: V3) -> Option<V3> {
    let d = dot3(v, axis);
    let p = [v[0] - d * axis[0], v[1] - d * axis[1], v[2] - d * axis[2]];
    (crate::quality::contact::norm3(p) > 1e-6).then(|| normalize3(p)).flatten()
}

/// A gripper pose with its origin at `center`, closing axis `y` and approach `x` (orthonormal).
pub fn pose_from_axes(center: V3, x: V3, y: V3) -> crate::quality::closing::Pose {
    let z = cross3(x, y);
    [[x[0], y[0], z[0], center[0]], [x[1], y[1], z[1], center[1]], [x[2], y[2], z[2], center[2]], [0.0, 0.0, 0.0, 1.0]]
}

/// `Err(Cancelled)` after [`crate::cancel::request`]: the rays are cast in chunks, checked
/// between.
pub fn antipodal_candidates(mesh: &Mesh, params: &AntipodalParams) -> crate::Result<Vec<Candidate>> {
    let (lo, hi) = mesh.bounds();
    let diagonal = (hi - lo).length();
    let half_angle = params.mu.atan();
    let samples = mesh.sample_surface_cancellable(params.samples, params.seed)?;
    let mut rng = Pcg64::seed_from_u64(params.seed ^ 0x5eed_a7f0_0d1e_c0de);
    // The second jaw starts a stroke away along the line and closes back toward the first.
    let stroke = params.max_opening.max(1e-9);
    let rays: Vec<(V3, V3)> = samples
        .iter()
        .map(|(p, n)| {
            let d = jitter(*n, half_angle, &mut rng);
            ([p[0] + stroke * d[0], p[1] + stroke * d[1], p[2] + stroke * d[2]], [-d[0], -d[1], -d[2]])
        })
        .collect();
    // Chunks of rays keep a Ctrl-C's latency to a few milliseconds at a million samples; each
    // ray is cast on its own, so the chunking changes no result.
    const CHUNK: usize = 1 << 13;
    let mut opposite = Vec::with_capacity(rays.len());
    for chunk in rays.chunks(CHUNK) {
        crate::cancel::check()?;
        opposite.extend(mesh.cast_rays(chunk, stroke));
    }
    let phase = rng.random::<f64>() * 2.0 * std::f64::consts::PI;
    let mut out = Vec::new();
    for (k, ((p, n_p), hit)) in samples.iter().zip(opposite).enumerate() {
        // A million samples make a few million candidates here, about a second on a busy
        // machine: checked every chunk of samples too, so that a Ctrl-C is not held up.
        if k % CHUNK == 0 {
            crate::cancel::check()?;
        }
        let Some(q) = hit else { continue };
        let width = crate::quality::contact::norm3(sub3(q.point, *p));
        // The jaw closing from the far side met the first contact itself: no opposite surface.
        if width < params.min_opening.max(1e-6 * diagonal) || width > params.max_opening {
            continue;
        }
        let axis = [(q.point[0] - p[0]) / width, (q.point[1] - p[1]) / width, (q.point[2] - p[2]) / width];
        if angle(*n_p, axis) > half_angle || angle(q.inward_normal, [-axis[0], -axis[1], -axis[2]]) > half_angle {
            continue;
        }
        // Finger 1 (at +y) on p, finger 2 on q: y points from q to p.
        let y = [-axis[0], -axis[1], -axis[2]];
        let center = [0.5 * (p[0] + q.point[0]), 0.5 * (p[1] + q.point[1]), 0.5 * (p[2] + q.point[2])];
        // e1: the most downward approach perpendicular to the grasp axis; a vertical grasp
        // axis leaves every approach horizontal, and the full circle is sampled.
        let rotations = params.rotations.max(1);
        let (e1, arc, start) = match orthogonal_part(params.down, y) {
            Some(e1) => (e1, std::f64::consts::PI, -std::f64::consts::FRAC_PI_2),
            None => (crate::quality::contact::default_tangent(y), 2.0 * std::f64::consts::PI, phase),
        };
        let e2 = cross3(y, e1);
        for r in 0..rotations {
            let phi = start + arc * (r as f64 + 0.5) / rotations as f64;
            let (s, c) = phi.sin_cos();
            let x = [c * e1[0] + s * e2[0], c * e1[1] + s * e2[1], c * e1[2] + s * e2[2]];
            out.push(Candidate {
                pose: pose_from_axes(center, x, y),
                width: (width + 2.0 * params.pre_opening).min(params.max_opening),
                spread: 0.0,
                press: false,
                strategy: "antipodal".into(),
                uses_support: false,
            });
        }
    }
    Ok(out)
}
