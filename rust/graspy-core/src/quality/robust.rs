//! Robust quality under uncertainty, as Dex-Net 2.0's robust Ferrari-Canny metric (Mahler et al.,
//! RSS 2017, section IV): the probability of force closure and the distribution of the L1 epsilon
//! when the gripper pose, the friction coefficient and the centre of mass are uncertain, by
//! seeded Monte Carlo. Every sample re-closes the hand with the one closing model
//! ([`super::closing::close`]), so a pose error that moves a pad off an edge, or the object
//! beyond the fingertips, shows as it would in execution.
//!
//! Noise model (each sample independent, graspy's defaults in [`RobustNoise::default`]):
//! - the gripper pose, in the object frame: rotated by exp(\[w\]x) about its own origin with
//!   w ~ N(0, sigma_r^2 I), then moved by t ~ N(0, sigma_t^2 I);
//! - the friction coefficient: mu + N(0, sigma_mu^2), clamped at 0;
//! - the centre of mass (the torque origin): c + N(0, sigma_c^2 I).
//!
//! A sample whose open hand already intersects the object, or whose fingers meet nothing, is not
//! in force closure (epsilon 0): the grasp could not be executed there.

use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use rand_pcg::Pcg64;
use rayon::prelude::*;

use super::closing::{self, GraspPose};
use super::grasp::{wrench_contacts, Scorer};
use super::robustness::{compose, rotation_from_vector};

/// The uncertainty of a robust evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobustNoise {
    /// Samples per grasp.
    pub samples: usize,
    /// Standard deviation of the gripper's translation per axis, m.
    pub translation: f64,
    /// Standard deviation of the gripper's rotation vector per axis, rad.
    pub rotation: f64,
    /// Standard deviation of the friction coefficient.
    pub friction: f64,
    /// Standard deviation of the centre of mass per axis, m.
    pub center_of_mass: f64,
    pub seed: u64,
}

impl Default for RobustNoise {
    /// graspy's defaults: 3 mm and 3 degrees of gripper pose error (a calibrated arm with a
    /// depth camera), sigma_mu = 0.1 (Dex-Net 2.0's friction spread) and 2 mm on the centre of
    /// mass (a uniform-density model of a real object), 32 samples (a P(force closure) to about
    /// +-0.09 at 0.5).
    fn default() -> Self {
        RobustNoise { samples: 32, translation: 0.003, rotation: 3f64.to_radians(), friction: 0.1, center_of_mass: 0.002, seed: 0 }
    }
}

impl RobustNoise {
    /// Checks the noise levels: finite and >= 0, at least one sample.
    pub fn validate(&self) -> crate::Result<()> {
        if self.samples == 0 {
            return Err(crate::Error::InvalidArgument("robust quality needs at least one sample".into()));
        }
        for (name, v) in [
            ("translation", self.translation),
            ("rotation", self.rotation),
            ("friction", self.friction),
            ("center_of_mass", self.center_of_mass),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(crate::Error::InvalidArgument(format!("the {name} noise must be finite and >= 0, got {v}")));
            }
        }
        Ok(())
    }
}

/// One grasp's robust quality.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RobustQuality {
    /// The share of samples in force closure.
    pub probability_force_closure: f64,
    /// The mean L1 epsilon over the samples (0 where not in force closure).
    pub mean_epsilon: f64,
    /// The lower decile of the samples' epsilon.
    pub epsilon_p10: f64,
}

/// The seed of grasp `index`'s samples: the same for a grasp whatever else is in the batch and
/// whatever the thread count (SplitMix64 of the seed and the index).
fn grasp_seed(seed: u64, index: usize) -> u64 {
    let mut z = seed ^ (index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The robust quality of `grasp` (the `index`-th of its batch, which seeds its samples).
pub fn robust_quality(scorer: &Scorer<'_>, grasp: &GraspPose, index: usize, noise: &RobustNoise) -> RobustQuality {
    let mut rng = Pcg64::seed_from_u64(grasp_seed(noise.seed, index));
    let unit = Normal::new(0.0, 1.0).expect("unit normal");
    let mut eps = Vec::with_capacity(noise.samples);
    let mut closures = 0usize;
    for _ in 0..noise.samples {
        let mut draw = || unit.sample(&mut rng);
        let w = [draw() * noise.rotation, draw() * noise.rotation, draw() * noise.rotation];
        let t = [draw() * noise.translation, draw() * noise.translation, draw() * noise.translation];
        let mu = (scorer.mu + draw() * noise.friction).max(0.0);
        let c = scorer.model.center;
        let center = [c[0] + draw() * noise.center_of_mass, c[1] + draw() * noise.center_of_mass, c[2] + draw() * noise.center_of_mass];
        // Rotate about the gripper's origin, then move: delta = [R, o - R o + t].
        let r = rotation_from_vector(w);
        let o = [grasp.pose[0][3], grasp.pose[1][3], grasp.pose[2][3]];
        let mut delta = [[0.0; 4]; 4];
        for i in 0..3 {
            delta[i][..3].copy_from_slice(&r[i]);
            delta[i][3] = o[i] - (r[i][0] * o[0] + r[i][1] * o[1] + r[i][2] * o[2]) + t[i];
        }
        delta[3][3] = 1.0;
        let moved = GraspPose { pose: compose(&delta, &grasp.pose), ..*grasp };
        let epsilon = if closing::open_hand_collides(scorer.mesh, scorer.hand, &moved) {
            0.0
        } else {
            match closing::close(scorer.mesh, scorer.hand, &moved) {
                Ok(contacts) => {
                    let model = super::contact::WrenchModel { center, ..scorer.model };
                    let wrenches = super::contact::primitive_wrenches(&wrench_contacts(scorer.hand, &contacts, mu), &model);
                    super::metrics::epsilon_l1(&wrenches).1
                }
                Err(_) => 0.0,
            }
        };
        closures += usize::from(epsilon > 0.0);
        eps.push(epsilon);
    }
    let n = eps.len() as f64;
    let mean_epsilon = eps.iter().sum::<f64>() / n;
    eps.sort_by(f64::total_cmp);
    RobustQuality { probability_force_closure: closures as f64 / n, mean_epsilon, epsilon_p10: eps[(0.1 * (n - 1.0)).floor() as usize] }
}

/// [`robust_quality`] of every grasp, in parallel; grasp i's samples are seeded by i.
///
/// `Err(Cancelled)` after [`crate::cancel::request`], checked per grasp (a grasp's Monte Carlo
/// is `noise.samples` closings, a few milliseconds at the default 32).
pub fn robust_many(scorer: &Scorer<'_>, grasps: &[GraspPose], noise: &RobustNoise) -> crate::Result<Vec<RobustQuality>> {
    grasps
        .par_iter()
        .enumerate()
        .map(|(i, g)| {
            crate::cancel::check()?;
            let q = robust_quality(scorer, g, i, noise);
            // Again after the samples' hulls, which stop short when cancelled.
            crate::cancel::check()?;
            Ok(q)
        })
        .collect()
}

/// [`robust_many`] from the binding's arguments: checks the wrench model, the grasps, the noise
/// and `mu` (in that order), then scores in the object frame the robust quality needs, the
/// torque origin `model.center` as the centre of mass and the mesh's diagonal; the principal
/// axes and the load (mass 0) are not weighed, so the frame leaves them neutral, and the ranking
/// weights are the defaults.
pub fn robust_qualities(
    mesh: &crate::mesh::Mesh,
    hand: &crate::hand::Hand,
    grasps: &[GraspPose],
    model: super::WrenchModel,
    mu: f64,
    noise: &RobustNoise,
) -> crate::Result<Vec<RobustQuality>> {
    super::validate_model(&model)?;
    closing::validate_grasps(grasps)?;
    noise.validate()?;
    if !(mu.is_finite() && mu >= 0.0) {
        return Err(crate::Error::InvalidArgument(format!("mu must be finite and >= 0, got {mu}")));
    }
    let diagonal = {
        let (lo, hi) = mesh.bounds();
        (hi - lo).length()
    };
    let frame = super::grasp::ObjectFrame {
        center_of_mass: model.center,
        principal_axes: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        diagonal,
        mass: 0.0,
    };
    let scorer = Scorer { mesh, hand, frame, model, mu, weights: crate::plan::Weights::default() };
    robust_many(&scorer, grasps, noise)
}
