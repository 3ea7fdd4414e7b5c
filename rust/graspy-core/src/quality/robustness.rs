//! Robustness of a grasp to object pose errors (seed 004 section 3.2): the object is not where
//! vision said, the hand closes anyway, and the quality of the contacts it then finds is compared
//! with the planned one.
//!
//! A grasp planned as `T_object_gripper` G on the estimated object pose p_e is executed at
//! p_e G in the world while the object is really at p_g, so in the true object frame the
//! gripper is at delta G with delta = p_g^-1 p_e. For a noise model, delta rotates about the
//! centre of mass by exp(\[w\]x) with w ~ N(0, sigma_r^2 I) and moves it by t ~ N(0, sigma_p^2 I).

use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use rand_pcg::Pcg64;

use super::closing::Pose;
use super::contact::{cross3, norm3, V3};

/// Which part of the pose error is applied (seed 004: position, orientation, or both).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PerturbKind {
    Position,
    Orientation,
    Both,
}

impl PerturbKind {
    pub fn parse(name: &str) -> Option<PerturbKind> {
        match name {
            "position" => Some(PerturbKind::Position),
            "orientation" => Some(PerturbKind::Orientation),
            "both" => Some(PerturbKind::Both),
            _ => None,
        }
    }
}

/// One pose error and its seed 004 measures.
#[derive(Debug, Clone, Copy)]
pub struct Perturbation {
    /// delta = p_g^-1 p_e, applied to the gripper pose in the object frame.
    pub delta: Pose,
    /// Seed 004 eq. (1): |t_g - t_e| / l.
    pub position_error: f64,
    /// Seed 004 eq. (2): |(n_e x n_g + s_e x s_g + a_e x a_g) / 2|.
    pub orientation_error: f64,
}

pub fn identity() -> Pose {
    let mut m = [[0.0; 4]; 4];
    for (i, row) in m.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    m
}

/// a b.
pub fn compose(a: &Pose, b: &Pose) -> Pose {
    let mut m = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            m[i][j] = (0..4).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    m
}

/// The inverse of a rigid transform.
pub fn inverse(a: &Pose) -> Pose {
    let mut m = identity();
    for i in 0..3 {
        for j in 0..3 {
            m[i][j] = a[j][i];
        }
    }
    for i in 0..3 {
        m[i][3] = -(0..3).map(|k| m[i][k] * a[k][3]).sum::<f64>();
    }
    m
}

fn column(r: &Pose, j: usize) -> V3 {
    [r[0][j], r[1][j], r[2][j]]
}

/// Seed 004 eq. (1): the position error |t_g - t_e| normalised by l, the length of a face
/// diagonal of the object's bounding box.
pub fn position_error(truth: V3, estimate: V3, l: f64) -> f64 {
    norm3([truth[0] - estimate[0], truth[1] - estimate[1], truth[2] - estimate[2]]) / l
}

/// Seed 004 eq. (2): e_o = |(n_e x n_g + s_e x s_g + a_e x a_g) / 2| over the rotations' columns
/// n, s, a: sin(theta) for a rotation by theta (so in [0, 1], and 0 also for a half turn).
pub fn orientation_error(truth: &Pose, estimate: &Pose) -> f64 {
    let mut v = [0.0; 3];
    for j in 0..3 {
        let c = cross3(column(estimate, j), column(truth, j));
        for k in 0..3 {
            v[k] += 0.5 * c[k];
        }
    }
    norm3(v)
}

/// Rotation matrix exp(\[w\]x) (Rodrigues).
pub fn rotation_from_vector(w: V3) -> [[f64; 3]; 3] {
    let theta = norm3(w);
    if theta < 1e-300 {
        return [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    }
    let k = [w[0] / theta, w[1] / theta, w[2] / theta];
    let (s, c) = theta.sin_cos();
    let t = 1.0 - c;
    [
        [c + t * k[0] * k[0], t * k[0] * k[1] - s * k[2], t * k[0] * k[2] + s * k[1]],
        [t * k[1] * k[0] + s * k[2], c + t * k[1] * k[1], t * k[1] * k[2] - s * k[0]],
        [t * k[2] * k[0] - s * k[1], t * k[2] * k[1] + s * k[0], c + t * k[2] * k[2]],
    ]
}

/// A pose error that rotates by `rotation` about `center` and then moves by `translation`.
fn about_center(rotation: [[f64; 3]; 3], translation: V3, center: V3) -> Pose {
    let mut m = identity();
    for i in 0..3 {
        for j in 0..3 {
            m[i][j] = rotation[i][j];
        }
        let rc: f64 = (0..3).map(|k| rotation[i][k] * center[k]).sum();
        m[i][3] = center[i] - rc + translation[i];
    }
    m
}

/// `n` seeded pose errors of the noise model. The position error is measured as the centre of
/// mass's displacement (|t| / l), so that it does not depend on where the mesh's origin is.
pub fn sample_perturbations(
    n: usize,
    position_sigma: f64,
    rotation_sigma: f64,
    kind: PerturbKind,
    center: V3,
    l: f64,
    seed: u64,
) -> Vec<Perturbation> {
    let mut rng = Pcg64::seed_from_u64(seed);
    let unit = Normal::new(0.0, 1.0).expect("valid normal");
    (0..n)
        .map(|_| {
            let mut draw = || [unit.sample(&mut rng), unit.sample(&mut rng), unit.sample(&mut rng)];
            let (t, w) = (draw(), draw());
            let t = if kind == PerturbKind::Orientation {
                [0.0; 3]
            } else {
                [t[0] * position_sigma, t[1] * position_sigma, t[2] * position_sigma]
            };
            let w = if kind == PerturbKind::Position {
                [0.0; 3]
            } else {
                [w[0] * rotation_sigma, w[1] * rotation_sigma, w[2] * rotation_sigma]
            };
            let delta = about_center(rotation_from_vector(w), t, center);
            Perturbation { delta, position_error: norm3(t) / l, orientation_error: orientation_error(&identity(), &delta) }
        })
        .collect()
}

/// Pose errors from (ground truth, estimate) pairs of object poses in the world, keeping the part
/// `kind` names as seed 004 does: position only [R_g t_e], orientation only [R_e t_g], or both.
pub fn perturbations_from_pairs(pairs: &[(Pose, Pose)], kind: PerturbKind, l: f64) -> Vec<Perturbation> {
    pairs
        .iter()
        .map(|(truth, estimate)| {
            let mut e = *estimate;
            for i in 0..3 {
                match kind {
                    PerturbKind::Position => {
                        for j in 0..3 {
                            e[i][j] = truth[i][j];
                        }
                    }
                    PerturbKind::Orientation => e[i][3] = truth[i][3],
                    PerturbKind::Both => {}
                }
            }
            Perturbation {
                delta: compose(&inverse(truth), &e),
                position_error: position_error([truth[0][3], truth[1][3], truth[2][3]], [e[0][3], e[1][3], e[2][3]], l),
                orientation_error: orientation_error(truth, &e),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orientation_error_is_the_sine_of_the_angle() {
        for angle in [0.0f64, 0.3, 1.0, 1.5] {
            let r = rotation_from_vector([0.0, 0.0, angle]);
            let mut pose = identity();
            for i in 0..3 {
                for j in 0..3 {
                    pose[i][j] = r[i][j];
                }
            }
            assert!((orientation_error(&identity(), &pose) - angle.sin()).abs() < 1e-15);
        }
    }

    #[test]
    fn rotation_about_the_centre_keeps_it_fixed() {
        let p = about_center(rotation_from_vector([0.2, -0.1, 0.4]), [0.0; 3], [0.1, 0.2, 0.3]);
        for i in 0..3 {
            let image: f64 = p[i][0] * 0.1 + p[i][1] * 0.2 + p[i][2] * 0.3 + p[i][3];
            assert!((image - [0.1, 0.2, 0.3][i]).abs() < 1e-15);
        }
    }

    #[test]
    fn pairs_give_truth_inverse_times_estimate() {
        let mut truth = identity();
        truth[0][3] = 1.0;
        let mut estimate = identity();
        estimate[0][3] = 1.1;
        let p = perturbations_from_pairs(&[(truth, estimate)], PerturbKind::Both, 0.5);
        assert!((p[0].delta[0][3] - 0.1).abs() < 1e-15);
        assert!((p[0].position_error - 0.2).abs() < 1e-12);
        assert_eq!(p[0].orientation_error, 0.0);
    }
}
