//! Times the detector's fixed-point cns of a 640 x 480 image (seeded noise over edges), the
//! float one, and the allocation alone; the bytes with the widest kernel and with AVX2. `cargo run --release --example stereo_cns`

use graspy_core::stereo::cns::{cns_bytes, cns_bytes_with, cns_float};
use graspy_core::KernelWidth;
use std::time::Instant;

/// Best and median of 200 runs, us.
fn best(mut f: impl FnMut()) -> String {
    let mut times: Vec<f64> = (0..200)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64() * 1e6
        })
        .collect();
    times.sort_by(f64::total_cmp);
    format!("best {:.1} us, median {:.1} us", times[0], times[100])
}

fn main() {
    let (w, h): (usize, usize) = std::env::args()
        .nth(1)
        .map(|a| {
            let v: Vec<usize> = a.split("x").map(|x| x.parse().unwrap()).collect();
            (v[0], v[1])
        })
        .unwrap_or((640, 480));
    let mut s = 1u64;
    let grey: Vec<f32> = (0..w * h)
        .map(|k| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 58) as f32) + if (k % w) > (k / w) { 150.0 } else { 60.0 }
        })
        .collect();
    println!("cns bytes {}", best(|| drop(std::hint::black_box(cns_bytes(&grey, w, h, 10.0)))));
    println!("cns bytes, AVX2 kernel {}", best(|| drop(std::hint::black_box(cns_bytes_with(&grey, w, h, 10.0, KernelWidth::Avx2)))));
    println!("cns float {}", best(|| drop(std::hint::black_box(cns_float(&grey, w, h, 10.0)))));
    println!("allocation of the byte image {}", best(|| drop(std::hint::black_box(vec![128u8; 2 * (w + 64) * (h + 64)]))));
}
