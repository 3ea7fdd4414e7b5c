//! Times the detector's fixed-point cns of a 640 x 480 image (seeded noise over edges), the
//! float one, and the allocation alone; the bytes with the widest kernel and with AVX2. `cargo run --release --example stereo_cns`

use graspy_core::stereo::cns::{cns_bytes, cns_bytes_with, cns_float};
use std::time::Instant;

fn best(mut f: impl FnMut()) -> f64 {
    let mut b = f64::INFINITY;
    for _ in 0..200 {
        let t = Instant::now();
        f();
        b = b.min(t.elapsed().as_secs_f64());
    }
    b * 1e6
}

fn main() {
    let (w, h): (usize, usize) = std::env::args().nth(1).map(|a| { let v: Vec<usize> = a.split("x").map(|x| x.parse().unwrap()).collect(); (v[0], v[1]) }).unwrap_or((640, 480));
    let mut s = 1u64;
    let grey: Vec<f32> = (0..w * h)
        .map(|k| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 58) as f32) + if (k % w) > (k / w) { 150.0 } else { 60.0 }
        })
        .collect();
    println!("cns bytes {:.1} us", best(|| drop(std::hint::black_box(cns_bytes(&grey, w, h, 10.0)))));
    println!("cns bytes, AVX2 kernel {:.1} us", best(|| drop(std::hint::black_box(cns_bytes_with(&grey, w, h, 10.0, false)))));
    println!("cns float {:.1} us", best(|| drop(std::hint::black_box(cns_float(&grey, w, h, 10.0)))));
    println!("allocation of the byte image {:.1} us", best(|| drop(std::hint::black_box(vec![128u8; 2 * (w + 64) * (h + 64)]))));
}
