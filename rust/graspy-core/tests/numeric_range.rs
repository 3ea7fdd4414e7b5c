//! Force closure and epsilon stay meaningful for any friction coefficient, torsion and torque
//! radius (issue "Honest answers"): the wrench rows are capped where the hull's tolerances would
//! swamp them (`quality::contact::{MU_HALF_SPACE, TORSION_UNLIMITED, MIN_TORQUE_RADIUS_FRACTION}`).

use graspy_core::quality::contact::WrenchModel;
use graspy_core::quality::{evaluate_batch, BatchInput, BatchOptions};

/// Three hard contacts on a 5 cm sphere (120 degrees apart, one a little off the equator), and
/// two soft antipodal ones.
fn three_on_a_sphere() -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let r = 0.05;
    let points: Vec<[f64; 3]> = [(0.0f64, 0.2f64), (2.1, -0.1), (4.2, 0.05)]
        .iter()
        .map(|&(a, e)| [r * e.cos() * a.cos(), r * e.cos() * a.sin(), r * e.sin()])
        .collect();
    let normals = points.iter().map(|p| [-p[0], -p[1], -p[2]]).collect();
    (points, normals)
}

fn two_antipodal() -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    (vec![[0.05, 0.0, 0.0], [-0.05, 0.0, 0.0]], vec![[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
}

fn quality(points: &[[f64; 3]], normals: &[[f64; 3]], mu: f64, torsion: f64, torque_radius: f64, linf: bool) -> (bool, f64, f64) {
    let input = BatchInput { points, normals, tangents: None, mu: &[mu], torsion: None, contacts_per_grasp: points.len() };
    let options = BatchOptions { model: WrenchModel { center: [0.0; 3], torque_radius, edges: 8, torsion }, volume: false, linf };
    let out = evaluate_batch(&input, &options, None).unwrap();
    (out.force_closure[0], out.epsilon[0], out.epsilon_linf[0])
}

#[test]
fn force_closure_is_monotone_in_mu_and_epsilon_stays_finite() {
    let (p, n) = three_on_a_sphere();
    let (fc, base, _) = quality(&p, &n, 1.0, 0.0, 0.05, false);
    assert!(fc, "the three-finger grasp is in force closure at mu 1");
    let mut last = base;
    for mu in [10.0, 1e3, 1e4, 1e5, 1e10, 1e100, f64::MAX] {
        let (fc, epsilon, linf) = quality(&p, &n, mu, 0.0, 0.05, true);
        assert!(fc, "force closure lost at mu {mu}");
        assert!(epsilon.is_finite() && epsilon > 0.0 && linf.is_finite() && linf > 0.0, "mu {mu}: {epsilon} {linf}");
        // A wider cone holds more: epsilon does not fall (within the hull's tolerance).
        assert!(epsilon >= last * (1.0 - 1e-9), "mu {mu}: {epsilon} < {last}");
        last = epsilon;
    }
    // Past the cap the pyramid is the cap's: the same bits.
    assert_eq!(quality(&p, &n, 1e10, 0.0, 0.05, false).1, quality(&p, &n, 1e3, 0.0, 0.05, false).1);
}

#[test]
fn huge_torsion_and_tiny_torque_radii_keep_force_closure() {
    let (p, n) = two_antipodal();
    let (fc, soft, _) = quality(&p, &n, 0.5, 0.003, 0.05, false);
    assert!(fc, "two soft fingers are in force closure");
    let mut last = soft;
    for torsion in [0.05, 1.0, 1e3, 1e9, 1e12, 1e300] {
        let (fc, epsilon, _) = quality(&p, &n, 0.5, torsion, 0.05, false);
        assert!(fc && epsilon.is_finite(), "torsion {torsion}: {fc} {epsilon}");
        assert!(epsilon >= last * (1.0 - 1e-9), "torsion {torsion}: {epsilon} < {last}");
        last = epsilon;
    }
    let (_, reference, _) = quality(&p, &n, 0.5, 0.003, 1e-6, false);
    for radius in [1e-7, 1e-11, 1e-14, 1e-300] {
        let (fc, epsilon, _) = quality(&p, &n, 0.5, 0.003, radius, false);
        assert!(fc && epsilon.is_finite(), "torque radius {radius}: {fc} {epsilon}");
        assert!((epsilon - reference).abs() <= 1e-3 * reference, "torque radius {radius}: {epsilon} vs {reference}");
    }
    let (p, n) = three_on_a_sphere();
    for radius in [1e-9, 1e-12, 1e-300] {
        let (fc, epsilon, linf) = quality(&p, &n, 1e10, 1e10, radius, true);
        assert!(fc && epsilon.is_finite() && linf.is_finite(), "all extremes at once, r {radius}: {fc} {epsilon} {linf}");
    }
}
