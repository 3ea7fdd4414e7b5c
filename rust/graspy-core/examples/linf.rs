//! Times the L-infinity epsilon against the L1 epsilon on random 3-contact grasps, with variants
//! of the expanding polytope's seed: `cargo run --release --example linf -p graspy-core`.
use graspy_core::quality::contact::{primitive_wrenches, wrenches_per_contact, Contact, Wrench, WrenchModel};
use graspy_core::quality::hull::{dot, initial_simplex, Hull};
use graspy_core::quality::metrics::{epsilon_l1, epsilon_linf};
use std::time::Instant;

fn support(per_contact: &[Vec<Wrench>], u: &[f64; 6]) -> Wrench {
    let mut sum = [0.0; 6];
    for w in per_contact {
        let best = w.iter().max_by(|a, b| dot(a, u).total_cmp(&dot(b, u))).unwrap();
        if dot(best, u) > 0.0 {
            for k in 0..6 {
                sum[k] += best[k];
            }
        }
    }
    sum
}

fn expand(mut points: Vec<Wrench>, per_contact: &[Vec<Wrench>], scale: f64, stats: &mut (usize, usize)) -> f64 {
    let tolerance = 1e-12 * scale * 100.0;
    let Ok(mut hull) = Hull::<6>::build(&points, 1e-12 * scale) else { return 0.0 };
    stats.1 += hull.facets().count();
    for _ in 0..10_000 {
        let Some(closest) = hull.closest_facet(&[0.0; 6]) else { return 0.0 };
        let (normal, offset) = (closest.normal, closest.offset);
        let candidate = support(per_contact, &normal);
        if dot(&normal, &candidate) - offset <= tolerance {
            return if offset > 1e-10 * scale { offset } else { 0.0 };
        }
        stats.0 += 1;
        points.push(candidate);
        if !hull.insert(&points, points.len() as u32 - 1) {
            return if offset > 1e-10 * scale { offset } else { 0.0 };
        }
    }
    hull.distance_to_boundary(&[0.0; 6]).max(0.0)
}

fn seeds(per_contact: &[Vec<Wrench>], variant: usize) -> Vec<Wrench> {
    let mut points: Vec<Wrench> = Vec::new();
    for i in 0..6 {
        for sign in [1.0, -1.0] {
            let mut u = [0.0; 6];
            u[i] = sign;
            points.push(support(per_contact, &u));
        }
    }
    if variant == 0 || variant == 1 {
        for pattern in 0..64u32 {
            let mut u = [0.0; 6];
            for (i, x) in u.iter_mut().enumerate() {
                *x = if pattern >> i & 1 == 1 { 1.0 } else { -1.0 };
            }
            points.push(support(per_contact, &u));
        }
    }
    points.sort_by(|a, b| a.iter().zip(b).map(|(x, y)| x.total_cmp(y)).find(|o| o.is_ne()).unwrap_or(std::cmp::Ordering::Equal));
    points.dedup();
    if variant == 1 || variant == 3 {
        let s = points.iter().map(|w| dot(w, w).sqrt()).fold(0.0, f64::max);
        if let Some(simplex) = initial_simplex(&points, s) {
            return simplex.iter().map(|&i| points[i as usize]).collect();
        }
    }
    points
}

fn main() {
    let mut seed = 12345u64;
    let mut rnd = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let model = WrenchModel { center: [0.0; 3], torque_radius: 0.08, edges: 8, torsion: 0.0 };
    let mut grasps = Vec::new();
    let n: usize = std::env::var("N").map(|v| v.parse().unwrap()).unwrap_or(2000);
    while grasps.len() < n {
        let contacts: Vec<Contact> = (0..3)
            .map(|_| {
                let p = [rnd() * 0.05, rnd() * 0.05, rnd() * 0.05];
                let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
                let mut v = [-p[0] / l + rnd() * 0.3, -p[1] / l + rnd() * 0.3, -p[2] / l + rnd() * 0.3];
                let m = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                v = [v[0] / m, v[1] / m, v[2] / m];
                Contact { point: p, normal: v, tangent: None, mu: 0.5, torsion: None }
            })
            .collect();
        let w = primitive_wrenches(&contacts, &model);
        // Only force-closure grasps: score computes the L-infinity epsilon for those alone.
        if epsilon_l1(&w).1 > 0.0 {
            grasps.push((w, wrenches_per_contact(&contacts, &model)));
        }
    }
    let t = Instant::now();
    for (w, _) in &grasps {
        std::hint::black_box(epsilon_l1(w));
    }
    println!("L1 epsilon: {:.1} us per force-closure grasp", t.elapsed().as_secs_f64() * 1e6 / n as f64);
    let t = Instant::now();
    let reference: Vec<f64> = grasps.iter().map(|(_, pc)| epsilon_linf(pc)).collect();
    println!("L-inf epsilon (library): {:.1} us per grasp", t.elapsed().as_secs_f64() * 1e6 / n as f64);
    for variant in 0..4 {
        let mut stats = (0, 0);
        let t0 = Instant::now();
        let mut seed_time = 0.0;
        let mut worst: f64 = 0.0;
        for ((_, pc), r) in grasps.iter().zip(&reference) {
            let ts = Instant::now();
            let points = seeds(pc, variant);
            seed_time += ts.elapsed().as_secs_f64();
            let s = points.iter().map(|w| dot(w, w).sqrt()).fold(0.0, f64::max);
            let e = expand(points, pc, s, &mut stats);
            if *r > 0.0 {
                worst = worst.max((e - r).abs() / r);
            } else if e != 0.0 {
                worst = f64::INFINITY;
            }
        }
        println!(
            "variant {variant}: {:.1} us per grasp ({:.1} us seeds), {:.1} expansions, {:.0} initial facets, worst rel diff {worst:.1e}",
            t0.elapsed().as_secs_f64() * 1e6 / n as f64,
            seed_time * 1e6 / n as f64,
            stats.0 as f64 / n as f64,
            stats.1 as f64 / n as f64
        );
    }
}
