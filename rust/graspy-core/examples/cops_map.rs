//! Times the CoPS penalty map on an ellipse with each kernel width this CPU has:
//! `cargo run --release --example cops_map -- N`.
use graspy_core::cops::{contour, try_penalty_map_with, Contour, Rules, Setup};
use graspy_core::{kernel_width, KernelWidth};

fn main() {
    let n: usize = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(1000);
    let points: Vec<[f64; 2]> = (0..n)
        .map(|k| {
            let t = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            [0.05 * t.cos(), 0.025 * t.sin()]
        })
        .collect();
    let normals = contour::normals_from_neighbours(&points);
    let c = Contour::new(points, normals);
    let s = Setup { nga: 1.2, mass: 0.089, barycenter: [0.01, 0.0], start: [0.36, 0.0] };
    let rules = Rules::default();
    let mut widths = vec![KernelWidth::Avx2];
    if kernel_width() == KernelWidth::Avx512 {
        widths.push(KernelWidth::Avx512);
    }
    for width in widths {
        let mut best = f64::INFINITY;
        for _ in 0..10 {
            let t = std::time::Instant::now();
            let map = try_penalty_map_with(&c, &s, &rules, width).expect("map");
            std::hint::black_box(&map);
            best = best.min(t.elapsed().as_secs_f64());
        }
        println!("N = {n}, {}: {:.2} ms", width.name(), best * 1e3);
    }
}
