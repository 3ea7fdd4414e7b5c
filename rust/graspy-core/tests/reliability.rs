//! Seed 002 through the pure-Rust API (`graspy_core::reliability::{features, knn}`), against
//! values worked by hand: a pinch on a box, equal extensions, an equilateral grasp of a disc,
//! the finger limit and spread, the error tables as printed, the kernel, posterior and risk of
//! a four-grasp example, the random baseline of Table 5, and leave-one-grasp-out without leaks.

use std::f64::consts::{FRAC_PI_3, FRAC_PI_6, PI};

use graspy_core::hand::{Hand, PlanarHand};
use graspy_core::reliability::features::{descriptors, evaluate, features, Infeasible, Outline, PlanarPose, FEATURES};
use graspy_core::reliability::knn::{self, Experience, NCLASS};

const A: usize = 0;
const B: usize = 1;
const C: usize = 2;
const D: usize = 3;
const E: usize = 4;

fn barrett() -> PlanarHand {
    Hand::preset("barrett").expect("barrett preset").planar.expect("barrett has [planar]")
}

/// A polygon's corners with a point every ~`step` along each edge.
fn densify(corners: &[[f64; 2]], step: f64) -> Vec<[f64; 2]> {
    let mut out = Vec::new();
    for i in 0..corners.len() {
        let a = corners[i];
        let b = corners[(i + 1) % corners.len()];
        let m = (((b[0] - a[0]).hypot(b[1] - a[1]) / step).round() as usize).max(1);
        for k in 0..m {
            let t = k as f64 / m as f64;
            out.push([a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t]);
        }
    }
    out
}

/// A counter-clockwise w x h box centred at the origin, a point every millimetre.
fn box_outline(w: f64, h: f64) -> Outline {
    let (x, y) = (w / 2.0, h / 2.0);
    Outline::new(densify(&[[x, -y], [x, y], [-x, y], [-x, -y]], 0.001))
}

/// A regular n-gon of radius r about `c`, its first vertex at angle `phase`.
fn ngon(n: usize, r: f64, c: [f64; 2], phase: f64) -> Outline {
    Outline::new(
        (0..n)
            .map(|k| {
                let t = phase + 2.0 * PI * k as f64 / n as f64;
                [c[0] + r * t.cos(), c[1] + r * t.sin()]
            })
            .collect(),
    )
}

fn pose(x: f64, y: f64, angle: f64, spread: f64) -> PlanarPose {
    PlanarPose { x, y, angle, spread }
}

fn features_of(o: &Outline, hand: &PlanarHand, p: PlanarPose) -> [f64; FEATURES] {
    let d = descriptors(o, hand, &p).expect("a grasp");
    features(o, hand, &d)
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

fn assert_all_close(got: &[f64], want: &[f64], tol: f64) {
    assert_eq!(got.len(), want.len());
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(close(*g, *w, tol), "element {i}: got {g}, want {w}\n got {got:?}\nwant {want:?}");
    }
}

// ---- features ------------------------------------------------------------------------------

#[test]
fn a_pinch_centred_on_a_box() {
    // 12 x 8 cm: the fingers (bases (+-2.5, 2.5) cm, spread 0) meet the top edge at x = +-2.5 cm,
    // the thumb the bottom edge; every extension is 4 - 2.5 = 1.5 cm, the forces are the normals.
    let hand = barrett();
    let o = box_outline(0.12, 0.08);
    assert!(close(o.area, 0.0096, 1e-15) && close(o.major_length, 0.12, 1e-15) && close(o.minor_length, 0.08, 1e-15));
    for ox in [0.0, 0.01, -0.01] {
        let d = descriptors(&o, &hand, &pose(ox, 0.0, 0.0, 0.0)).unwrap();
        let want = [[ox + 0.025, 0.04], [ox - 0.025, 0.04], [ox, -0.04]];
        for (f, contact) in want.iter().enumerate() {
            assert_all_close(&d.contacts[f], contact, 1e-15);
            assert!(close(d.extensions[f], 0.015, 1e-15), "{:?}", d.extensions);
            assert!(d.deviations[f] < 1e-7, "{:?}", d.deviations);
        }
        assert_all_close(&d.forces.concat(), &[0.0, -1.0, 0.0, -1.0, 0.0, 1.0], 1e-15);
        assert_all_close(&d.normals.concat(), &[0.0, -1.0, 0.0, -1.0, 0.0, 1.0], 1e-15);
        // Parallel force lines: the focus is the family's point nearest the contacts' centroid.
        assert_all_close(&d.real_focus, &[ox, 0.04 / 3.0], 1e-12);
        assert_all_close(&d.ideal_focus, &[ox, 0.04 / 3.0], 1e-12);
        let q = features(&o, &hand, &d);
        let alpha = 2.0 * (0.025f64 / 0.08).atan(); // the thumb's angle; the others (pi - alpha) / 2
        let want = [
            0.0,
            0.0,
            0.0,
            0.0,
            4.0 * ox.hypot(0.04 / 3.0) / 0.2,
            0.0,
            1.0 - 3.0 * alpha / PI,
            0.0096 / (4.0 * 0.5 * 0.05 * 0.08),
            3.0 * hand.curvature_threshold, // no corner within lambda of a contact
        ];
        assert_all_close(&q, &want, 1e-12);
    }
}

#[test]
fn equal_extensions_give_q3_zero() {
    let hand = barrett();
    let o = box_outline(0.12, 0.08);
    let q = features_of(&o, &hand, pose(0.0, 0.0, 0.0, 0.0));
    assert!(q[2] < 1e-28, "{q:?}");
    // Moving the palm by oy: fingers 1.5 cm - oy, thumb 1.5 cm + oy, q3 = 8 oy^2 / eta^2.
    for oy in [0.004, -0.007] {
        let d = descriptors(&o, &hand, &pose(0.002, oy, 0.0, 0.0)).unwrap();
        assert_all_close(&d.extensions, &[0.015 - oy, 0.015 - oy, 0.015 + oy], 1e-15);
        let q = features(&o, &hand, &d);
        let eta = hand.optimal_extension;
        assert!(close(q[2], 8.0 * oy * oy / (eta * eta), 1e-15), "{q:?}");
    }
}

#[test]
fn a_tilted_pinch_deviates_from_the_normals() {
    // Turned by phi, each force is phi off its contact's normal: q1 = 4/3 (3 phi^2) / atan(mu)^2.
    let hand = barrett();
    let o = box_outline(0.12, 0.08);
    for phi in [0.05f64, -0.12] {
        let d = descriptors(&o, &hand, &pose(0.0, 0.0, phi, 0.0)).unwrap();
        assert_all_close(&d.deviations, &[phi.abs(); 3], 1e-12);
        let q = features(&o, &hand, &d);
        let want = 4.0 / 3.0 * 3.0 * phi * phi / hand.friction.atan().powi(2);
        assert!(close(q[0], want, 1e-12 * want), "{} vs {want}", q[0]);
    }
}

#[test]
fn an_equilateral_grasp_of_a_disc() {
    // A 360-gon of radius 4 cm with vertices at 30 + k deg. With spread 60 deg the forces are
    // 120 deg apart; the finger lines cross the thumb's x = 0 at y_c = f_y - f_x cot 60 deg, d_f
    // from a finger base. Centring the disc there, every line passes through the centre and the
    // contacts are the vertices at 30, 150, 270 deg: an equilateral triangle. With the thumb
    // base d_f below y_c too, the three extensions are equal.
    let mut hand = barrett();
    let theta = FRAC_PI_3;
    let [fx, fy] = hand.finger_base;
    let y_c = fy - fx / theta.tan();
    let d_f = fx / theta.sin();
    hand.thumb_base = [0.0, y_c - d_f];
    let (r, centre, n) = (0.04, [0.013, -0.006], 360);
    let o = ngon(n, r, centre, 30f64.to_radians());
    let d = descriptors(&o, &hand, &pose(centre[0], centre[1] - y_c, 0.0, theta)).unwrap();
    for (f, deg) in [30.0f64, 150.0, 270.0].iter().enumerate() {
        let t = deg.to_radians();
        assert_all_close(&d.contacts[f], &[centre[0] + r * t.cos(), centre[1] + r * t.sin()], 1e-15);
        assert!(close(d.extensions[f], r - d_f, 1e-15));
    }
    assert_all_close(&d.real_focus, &centre, 1e-14);
    assert_all_close(&d.ideal_focus, &centre, 1e-14);
    let q = features(&o, &hand, &d);
    let area = 0.5 * n as f64 * r * r * (2.0 * PI / n as f64).sin();
    let step = 2.0 * r * (PI / n as f64).sin();
    let k = (hand.positioning_error / step).round();
    assert_eq!(k, 29.0);
    // Every vertex turns by 2 pi / n (convex: negative) and the weights 1 - |j| / k sum to k.
    let rho = -2.0 * PI * k / n as f64;
    assert_all_close(&d.curvatures, &[rho; 3], 1e-12);
    let want = [
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        area / (4.0 * (3.0 * 3f64.sqrt() / 4.0 * r * r)), // the triangle inscribed in radius r
        3.0 * hand.curvature_threshold - 3.0 * rho,
    ];
    assert_all_close(&q, &want, 1e-12);
    assert!(q[6] < 1e-13 && q[2] < 1e-28, "{q:?}");
}

#[test]
fn the_finger_limit_q6() {
    // A pinch on a 12 x 18 cm box: every extension 9 - 2.5 = 6.5 cm <= eta = 7 cm; moving the
    // palm up by oy lengthens the thumb by oy, down the two fingers.
    let hand = barrett();
    let (eta, lambda) = (hand.optimal_extension, hand.positioning_error);
    let o = box_outline(0.12, 0.18);
    let limit = |e: f64| ((e - eta) / lambda).powi(2);
    for (oy, want) in [(0.0, 0.0), (0.004, 0.0), (0.01, limit(0.075)), (0.02, limit(0.085)), (-0.01, 2.0 * limit(0.075))] {
        let q = features_of(&o, &hand, pose(0.0, oy, 0.0, 0.0));
        assert!(close(q[5], want, 1e-12), "oy {oy}: {} vs {want}", q[5]);
        assert_eq!(q[5] == 0.0, want == 0.0, "oy {oy}");
    }
    assert!(close(limit(0.075), 0.0625, 1e-15));
}

#[test]
fn the_finger_spread_q4() {
    let hand = barrett();
    let o = ngon(200, 0.04, [0.0, 0.0], 0.0);
    for (theta, want) in [
        (0.0, 0.0),
        (FRAC_PI_6, 0.0),
        (FRAC_PI_3, 0.0),
        (70f64.to_radians(), 0.5),
        (75f64.to_radians(), 1.0),
        (FRAC_PI_3 + 1e-3, FRAC_PI_6 / (FRAC_PI_6 - 1e-3) - 1.0),
    ] {
        let q = features_of(&o, &hand, pose(0.0, -0.005, 0.3, theta));
        assert!(close(q[3], want, 1e-12), "theta {theta}: {} vs {want}", q[3]);
    }
}

#[test]
fn infeasible_poses_and_the_batch() {
    let hand = barrett();
    let o = box_outline(0.12, 0.08);
    let poses = [
        pose(0.0, 0.0, 0.0, 0.0),
        pose(0.0, 0.0, 0.0, -0.01),
        pose(0.0, 0.0, 0.0, hand.spread_max + 0.01),
        pose(0.5, 0.0, 0.0, 0.3),
        pose(0.0, -0.15, 0.0, 0.0), // finger 1 starts at y = -0.15 + 0.025 + 0.12, inside
    ];
    let out = evaluate(&o, &hand, &poses);
    let status: Vec<Option<Infeasible>> = out.iter().map(|r| r.as_ref().err().copied()).collect();
    assert_eq!(
        status,
        vec![None, Some(Infeasible::BadSpread), Some(Infeasible::BadSpread), Some(Infeasible::Misses), Some(Infeasible::StartsInside)]
    );
    // A stroke entirely inside the object (a 1 m box) starts inside, though it crosses nothing.
    let big = box_outline(1.0, 1.0);
    assert_eq!(descriptors(&big, &hand, &pose(0.0, 0.0, 0.0, 0.3)).unwrap_err(), Infeasible::StartsInside);
    let (d, q) = out[0].as_ref().unwrap();
    assert_eq!(d, &descriptors(&o, &hand, &poses[0]).unwrap());
    assert_eq!(q, &features(&o, &hand, d));
}

// ---- KNN, risk, tables ----------------------------------------------------------------------

/// Seed 002 Table 2 as printed: rows predicted, columns real, both E D C B A.
const PRINTED: [(&str, [[f64; 5]; 5]); 3] = [
    (
        "2a",
        [
            [0.0, 0.5, 1.0, 1.0, 1.0],
            [1.0, 0.0, 0.5, 1.0, 1.0],
            [1.0, 1.0, 0.0, 0.5, 1.0],
            [1.0, 1.0, 1.0, 0.0, 0.5],
            [1.0, 1.0, 1.0, 1.0, 0.0],
        ],
    ),
    (
        "2b",
        [
            [0.0, 0.0, 1.0, 1.0, 1.0],
            [0.0, 0.0, 1.0, 1.0, 1.0],
            [1.0, 1.0, 0.0, 0.0, 0.0],
            [1.0, 1.0, 0.0, 0.0, 0.0],
            [1.0, 1.0, 0.0, 0.0, 0.0],
        ],
    ),
    (
        "2c",
        [
            [0.0, 0.0, 0.25, 0.5, 0.75],
            [0.25, 0.0, 0.0, 0.25, 0.5],
            [0.5, 0.25, 0.0, 0.0, 0.25],
            [0.75, 0.5, 0.25, 0.0, 0.0],
            [1.0, 0.75, 0.5, 0.25, 0.0],
        ],
    ),
];

#[test]
fn the_error_tables_are_table_2_as_printed() {
    for (name, printed) in PRINTED {
        let t = knn::error_table(name).unwrap();
        // Row "E" of the print is predicted E (index 4 here), column "A" real A (index 0).
        for (pi, row) in printed.iter().enumerate() {
            for (ri, &cell) in row.iter().enumerate() {
                assert_eq!(t[4 - pi][4 - ri], cell, "{name} printed row {pi} column {ri}");
            }
        }
    }
    let a = knn::error_table("2a").unwrap();
    assert_eq!((a[D][C], a[E][D], a[B][A], a[C][D], a[A][E]), (0.5, 0.5, 0.5, 1.0, 1.0));
    let c = knn::error_table("2c").unwrap();
    assert_eq!((c[A][E], c[E][A], c[B][A], c[A][B]), (1.0, 0.75, 0.0, 0.25));
    assert!(knn::error_table("2d").is_none());
}

#[test]
fn the_kernel() {
    assert_eq!(knn::kernel(0.0, 1.0), 1.0);
    assert_eq!(knn::kernel(1.0, 1.0), 0.5);
    assert_eq!(knn::kernel(2.0, 4.0), 1.0 / 1.5);
    assert!(close(knn::kernel(3.0, 0.5), 1.0 / 7.0, 1e-16));
}

/// One feature per sample (dim 1).
fn posteriors_1d(train: &[f64], labels: &[u8], queries: &[f64], k: usize, t: f64) -> Vec<[f64; NCLASS]> {
    let nb = knn::neighbours(train, None, queries, None, 1, &[1.0], k);
    knn::posteriors(&nb, labels, k, t)
}

#[test]
fn posterior_and_risk_of_four_grasps_by_hand() {
    // Grasps at 0 (A), 1 (A), 3 (E), 10 (E); the query at 1, K = 3, T = 1: neighbours at d = 0,
    // 1, 2 with K(d) = 1, 1/2, 1/3 (sum 11/6): P(A) = 9/11, P(E) = 2/11.
    let p = posteriors_1d(&[0.0, 1.0, 3.0, 10.0], &[0, 0, 4, 4], &[1.0], 3, 1.0)[0];
    assert_all_close(&p, &[9.0 / 11.0, 0.0, 0.0, 0.0, 2.0 / 11.0], 1e-15);
    assert_eq!(knn::most_probable(&p), A as u8);
    // 2c: R(A) = 1.0 P(E), R(B) = 0.75 P(E), R(C) = 0.25 P(A) + 0.5 P(E), R(D) = 0.5 P(A) +
    // 0.25 P(E), R(E) = 0.75 P(A): B has the least risk.
    let c = knn::error_table("2c").unwrap();
    assert_all_close(&knn::risks(&p, &c), &[2.0 / 11.0, 1.5 / 11.0, 3.25 / 11.0, 5.0 / 11.0, 6.75 / 11.0], 1e-15);
    assert_eq!(knn::least_risk(&p, &c), B as u8);
    let a = knn::error_table("2a").unwrap();
    assert_all_close(&knn::risks(&p, &a), &[2.0 / 11.0, 6.5 / 11.0, 11.0 / 11.0, 11.0 / 11.0, 9.0 / 11.0], 1e-15);
    assert_eq!(knn::least_risk(&p, &a), A as u8);
    // K beyond the data uses all four samples; T = 2 halves the distances' effect.
    let all = posteriors_1d(&[0.0, 1.0, 3.0, 10.0], &[0, 0, 4, 4], &[1.0], 10, 1.0)[0];
    let total = 1.0 + 0.5 + 1.0 / 3.0 + 0.1;
    assert_all_close(&all, &[1.5 / total, 0.0, 0.0, 0.0, (1.0 / 3.0 + 0.1) / total], 1e-15);
    let two = posteriors_1d(&[0.0, 1.0, 3.0, 10.0], &[0, 0, 4, 4], &[1.0], 3, 2.0)[0];
    assert_all_close(&two, &[(5.0 / 3.0) / (13.0 / 6.0), 0.0, 0.0, 0.0, 0.5 / (13.0 / 6.0)], 1e-15);
    // Equidistant neighbours of two classes: equal votes, the tie goes to the less reliable class.
    let tie = posteriors_1d(&[-1.0, 1.0, 5.0], &[0, 3, 4], &[0.0], 2, 0.5)[0];
    assert_all_close(&tie, &[0.5, 0.0, 0.0, 0.5, 0.0], 1e-15);
    assert_eq!(knn::most_probable(&tie), D as u8);
    // A certain A under 2c: R(A) = R(B) = 0, the tie goes to B.
    assert_eq!(knn::least_risk(&[1.0, 0.0, 0.0, 0.0, 0.0], &c), B as u8);
}

#[test]
fn the_random_baseline_is_table_5() {
    // Table 1's counts (A..E) and Table 5's "Random" column (%, types 0..4).
    let data: [([f64; 5], [f64; 5]); 3] = [
        ([18.0, 27.0, 33.0, 84.0, 102.0], [28.1, 36.5, 17.9, 12.2, 5.3]),
        ([118.0, 38.0, 56.0, 97.0, 51.0], [23.5, 26.2, 20.3, 20.7, 9.3]),
        ([2.0, 2.0, 29.0, 92.0, 95.0], [37.9, 47.4, 12.4, 1.5, 0.8]),
    ];
    for (counts, random) in data {
        let labels: Vec<u8> = counts.iter().enumerate().flat_map(|(c, &n)| std::iter::repeat_n(c as u8, n as usize)).collect();
        let priors = knn::priors(&labels);
        let total: f64 = counts.iter().sum();
        assert_all_close(&priors, &counts.map(|n| n / total), 1e-15);
        let types = knn::random_error_types(&priors);
        assert_all_close(&types.map(|x| 100.0 * x), &random, 0.05 + 1e-9);
        assert!(close(types.iter().sum::<f64>(), 1.0, 1e-14));
    }
}

#[test]
fn error_types_confusion_and_mean_error_of_table_6() {
    // Table 6's KNN table (Light/High), per mille, rows predicted E..A, columns real E..A.
    let printed = [[86, 33, 14, 6, 8], [31, 147, 42, 28, 32], [11, 11, 6, 0, 3], [0, 8, 22, 11, 14], [14, 69, 72, 61, 272]];
    let (mut predicted, mut real) = (Vec::new(), Vec::new());
    for (pi, row) in printed.iter().enumerate() {
        for (ri, &count) in row.iter().enumerate() {
            for _ in 0..count {
                predicted.push((4 - pi) as u8);
                real.push((4 - ri) as u8);
            }
        }
    }
    let n = predicted.len() as f64;
    let conf = knn::confusion(&predicted, &real);
    for (pi, row) in printed.iter().enumerate() {
        for (ri, &count) in row.iter().enumerate() {
            assert!(close(conf[4 - pi][4 - ri], count as f64 / n, 1e-15));
        }
    }
    // Summed along |row - column|: Table 5's KNN column 52.2, 21.4, 13.6, 10.6, 2.2 %.
    let types = knn::error_types(&predicted, &real);
    assert_all_close(&types.map(|x| 100.0 * x * n / 1000.0), &[52.2, 21.4, 13.6, 10.6, 2.2], 0.15);
    // The mean 2a error by hand from the cells: half failures on the diagonal below, etc.
    let a = knn::error_table("2a").unwrap();
    let mut want = 0.0;
    for p in 0..5 {
        for r in 0..5 {
            want += conf[p][r] * a[p][r];
        }
    }
    assert!(close(knn::mean_error(&predicted, &real, &a), want, 1e-14));
    assert!(knn::mean_error(&[], &[], &a).is_nan());
}

fn nine(q1: &[f64]) -> Vec<f64> {
    q1.iter().flat_map(|&x| [x, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0]).collect()
}

#[test]
fn leave_one_grasp_out_never_uses_the_held_out_configuration() {
    // x: six identical samples at 0 (A); y: six at 0.1 (E); z: six at 5 (A).
    let q1: Vec<f64> = [0.0; 6].iter().chain(&[0.1; 6]).chain(&[5.0; 6]).copied().collect();
    let features = nine(&q1);
    let labels: Vec<u8> = [0u8; 6].iter().chain(&[4u8; 6]).chain(&[0u8; 6]).copied().collect();
    let groups: Vec<i64> = (0..18).map(|i| i / 6).collect();
    let x = Experience { features: &features, labels: &labels, groups: &groups, dim: 9, scales: &[1.0; 9] };
    let p = knn::leave_one_grasp_out(&x, 3, 1.0);
    for (i, post) in p.iter().enumerate() {
        let want = if (6..12).contains(&i) { A } else { E }; // x and z from y, y from x
        assert_eq!(post[want], 1.0, "sample {i}: {post:?}");
    }
    // The neighbour lists never hold a sample of the query's own configuration.
    let nb = knn::neighbours(&features, Some(&groups), &features, Some(&groups), 9, &[1.0; 9], 5);
    for q in 0..18 {
        assert_eq!(nb.count[q], 5);
        for slot in 0..5 {
            assert_ne!(groups[nb.index[q * 5 + slot]], groups[q]);
        }
    }
    // The size sensitivity holds out the same way: x and y only, each predicted from the other.
    let two = Experience { features: &features[..12 * 9], labels: &labels[..12], groups: &groups[..12], dim: 9, scales: &[1.0; 9] };
    let a = knn::error_table("2a").unwrap();
    let curve = knn::size_sensitivity(&two, &[1, 3, 6], 5, 7, 3, 1.0, &[a]);
    for per_size in curve {
        assert_eq!(per_size, vec![(1.0, 0.0)]);
    }
}

#[test]
fn k_and_t_by_leave_one_out() {
    // A at 0, 0.2, 0.4; E at 10, 10.2, 10.4 and a stray E at 0.3 (each sample its own group).
    // K = 1: 0.2 and 0.4 have the stray E nearest (predicted E, real A: 1 under 2a) and the
    // stray has 0.2 nearest (predicted A, real E: 1): 3/7.
    // K = 3, T = 1: 0.0 votes 1/1.2 + 1/1.4 for A against 1/1.3 for E -> A; 0.2 and 0.4 outvote
    // the stray (1/1.2 + 1/1.2 or 1/1.2 + 1/1.4 against 1/1.1) -> A; only the stray is wrong: 1/7.
    let q1 = [0.0, 0.2, 0.4, 10.0, 10.2, 10.4, 0.3];
    let labels = [0u8, 0, 0, 4, 4, 4, 4];
    let features = nine(&q1);
    let groups: Vec<i64> = (0..7).collect();
    let x = Experience { features: &features, labels: &labels, groups: &groups, dim: 9, scales: &[1.0; 9] };
    let a = knn::error_table("2a").unwrap();
    let (k, t, e) = knn::choose_k_t(&x, &[1], &[1.0], &a);
    assert_eq!((k, t), (1, 1.0));
    assert!(close(e, 3.0 / 7.0, 1e-15), "{e}");
    let (k, t, e) = knn::choose_k_t(&x, &[1, 3], &[0.5, 1.0], &a);
    assert_eq!((k, t), (3, 0.5)); // T = 0.5 and T = 1 tie at K = 3: the smaller T is kept
    assert!(close(e, 1.0 / 7.0, 1e-15), "{e}");
}
