//! Times the 6-D hull on random 3-contact grasps: `cargo run --release --example hull6`.
use graspy_core::quality::contact::{primitive_wrenches, Contact, WrenchModel};
use graspy_core::quality::metrics::wrench_space_quality;
use std::time::Instant;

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
    for _ in 0..std::env::var("N").map(|v| v.parse().unwrap()).unwrap_or(2000) {
        let contacts: Vec<Contact> = (0..3)
            .map(|_| {
                let p = [rnd() * 0.05, rnd() * 0.05, rnd() * 0.05];
                let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
                let mut n = [-p[0] / l + rnd() * 0.3, -p[1] / l + rnd() * 0.3, -p[2] / l + rnd() * 0.3];
                let m = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
                n = [n[0] / m, n[1] / m, n[2] / m];
                Contact { point: p, normal: n, tangent: None, mu: 0.5, torsion: None }
            })
            .collect();
        grasps.push(primitive_wrenches(&contacts, &model));
    }
    if std::env::var("EXPANDING_ONLY").is_ok() {
        let t = Instant::now();
        for _ in 0..5 {
            for w in &grasps {
                std::hint::black_box(graspy_core::quality::metrics::epsilon_l1(w));
            }
        }
        println!("expanding alone: {:.1} us per grasp", t.elapsed().as_secs_f64() * 1e6 / 5.0 / grasps.len() as f64);
        return;
    }
    let t = Instant::now();
    let mut fc = 0;
    for w in &grasps {
        if wrench_space_quality(w).force_closure {
            fc += 1;
        }
    }
    let dt = t.elapsed().as_secs_f64();
    println!("hull: {:.1} us per 3-contact grasp (one thread), {} in force closure", dt * 1e6 / grasps.len() as f64, fc);
    let t = Instant::now();
    let mut fc2 = 0;
    let mut worst: f64 = 0.0;
    for w in &grasps {
        let (_, eps) = graspy_core::quality::metrics::epsilon_l1(w);
        if eps > 0.0 {
            fc2 += 1;
        }
        let full = wrench_space_quality(w).epsilon;
        if full > 0.0 {
            worst = worst.max((eps - full).abs() / full);
            if (eps - full).abs() / full > 1e-6 && std::env::var("ONE").is_ok() {
                eprintln!("mismatch: full {full} expanding {eps}");
                std::env::set_var("EPA_DEBUG", "1");
                graspy_core::quality::metrics::epsilon_l1(w);
                std::process::exit(0);
            }
        }
    }
    let dt2 = t.elapsed().as_secs_f64();
    println!(
        "expanding (plus hull again for the check): {:.1} us per grasp, {} in force closure, worst rel diff {:.1e}",
        dt2 * 1e6 / grasps.len() as f64,
        fc2,
        worst
    );
    let t = Instant::now();
    for w in &grasps {
        std::hint::black_box(graspy_core::quality::metrics::epsilon_l1(w));
    }
    println!("expanding alone: {:.1} us per grasp", t.elapsed().as_secs_f64() * 1e6 / grasps.len() as f64);
}
