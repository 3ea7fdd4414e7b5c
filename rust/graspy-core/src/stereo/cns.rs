//! The contrast-normalised Sobel (cns) image of seed 003 section 4.1, as the B-Human code
//! defines it (notes/stereo-cns.md section 1.1):
//!
//! ```text
//! cns(x, y) = (sqrt 2 / 16) (Sx * I, Sy * I) / sqrt(G * I^2 - (G * I)^2 + sigma^2)
//!           = sqrt 2 (Sx * I, Sy * I) / sqrt(16 (B * I^2) - (B * I)^2 + 256 sigma^2)
//! ```
//!
//! with the 3x3 Sobel kernels Sx = [1 2 1]^T [-1 0 1], Sy = [-1 0 1]^T [1 2 1] (y down), the
//! binomial B = [1 2 1]^T [1 2 1] and G = B / 16; |cns| <= 1, with equality only on a linear
//! ramp with sigma = 0. The 1-pixel border is the zero vector.
//!
//! One kernel ([`cns_rows`]) evaluates the formula eight pixels at a time and feeds two outputs:
//! the exact float image ([`cns_float`], for users and tests) and the detector's fixed-point
//! image ([`cns_bytes`]): each component stored as the byte `clamp(round(128 c), -128, 127) +
//! 128`, the B-Human pixel format (notes 1.2), computed with the hardware reciprocal square root
//! (relative error < 1.5 x 2^-12). Decoded as (byte - 128) / 128 it is within 1/128 of the float
//! value (half a step of rounding, the clamp at +1, and the rsqrt's 0.05 of a step).

use rayon::prelude::*;
use wide::f32x8;

/// The detector's cns image: (x + 128, y + 128) byte pairs per pixel, row-major, with a margin
/// of [`PAD`] zero-vector pixels (bytes 128) on every side so that shifted contours read inside
/// the buffer.
#[derive(Debug, Clone)]
pub struct CnsBytes {
    pub width: usize,
    pub height: usize,
    /// (width + 2 PAD) x (height + 2 PAD) pixels, 2 bytes each.
    pub data: Vec<u8>,
}

/// The margin of a [`CnsBytes`] image: the global search's 64 x 48 blocks shift a contour by
/// up to 32 px, and every shift inside the margin is read without a bounds check.
pub const PAD: usize = 32;

impl CnsBytes {
    pub fn stride(&self) -> usize {
        self.width + 2 * PAD
    }

    pub fn rows(&self) -> usize {
        self.height + 2 * PAD
    }

    /// The decoded cns vector at image pixel (u, v), zero outside the buffer.
    pub fn at(&self, u: i64, v: i64) -> (f32, f32) {
        let (cu, cv) = (u + PAD as i64, v + PAD as i64);
        if cu < 0 || cv < 0 || cu >= self.stride() as i64 || cv >= self.rows() as i64 {
            return (0.0, 0.0);
        }
        let k = 2 * (cv as usize * self.stride() + cu as usize);
        ((self.data[k] as f32 - 128.0) / 128.0, (self.data[k + 1] as f32 - 128.0) / 128.0)
    }
}

/// The formula for output row `v` (1 <= v < height - 1): `emit(u, x, y, n)` receives the cns of
/// pixels u..u + n (n <= 8) as lanes of x and y. `EXACT` chooses 1 / sqrt over the rsqrt
/// approximation.
#[inline(always)]
fn cns_rows<const EXACT: bool>(grey: &[f32], width: usize, v: usize, sigma: f32, scale: f32, mut emit: impl FnMut(usize, f32x8, f32x8, usize)) {
    let s2 = f32x8::splat(256.0 * sigma * sigma);
    let two = f32x8::splat(2.0);
    let sixteen = f32x8::splat(16.0);
    let k = f32x8::splat(std::f32::consts::SQRT_2 * scale);
    let rows = [&grey[(v - 1) * width..v * width], &grey[v * width..(v + 1) * width], &grey[(v + 1) * width..(v + 2) * width]];
    let mut u = 1;
    while u + 1 < width {
        let n = (width - 1 - u).min(8);
        // Three shifted windows of each row; only the last step (a partial one) reads a
        // zero-padded copy, so the main loop's loads are plain unaligned vector loads.
        let whole = u + 9 <= width;
        let load = |r: &[f32], start: usize| -> f32x8 {
            if whole {
                f32x8::new(r[start..start + 8].try_into().unwrap())
            } else {
                let mut a = [0.0f32; 8];
                let m = (r.len() - start).min(8);
                a[..m].copy_from_slice(&r[start..start + m]);
                f32x8::new(a)
            }
        };
        let mut a = [f32x8::ZERO; 3];
        let mut q = [f32x8::ZERO; 3];
        let mut d = [f32x8::ZERO; 3];
        for (j, r) in rows.iter().enumerate() {
            let (l, m, rr) = (load(r, u - 1), load(r, u), load(r, u + 1));
            a[j] = m.mul_add(two, l + rr);
            q[j] = (m * m).mul_add(two, l.mul_add(l, rr * rr));
            d[j] = rr - l;
        }
        let sx = d[1].mul_add(two, d[0] + d[2]);
        let sy = a[2] - a[0];
        let mu = a[1].mul_add(two, a[0] + a[2]);
        let m2 = q[1].mul_add(two, q[0] + q[2]);
        // 256 times the local variance; rounding can make it slightly negative on flat patches.
        let var = (-mu).mul_add(mu, m2 * sixteen).max(f32x8::ZERO) + s2;
        let inv = if EXACT {
            let root = var.sqrt();
            f32x8::ONE / root
        } else {
            var.recip_sqrt()
        };
        // sigma = 0 on a flat patch: var = 0 and the gradient is 0; the zero vector, not NaN.
        let f = (k * inv).fast_max(f32x8::ZERO);
        let f = var.simd_gt(f32x8::ZERO).select(f, f32x8::ZERO);
        emit(u, sx * f, sy * f, n);
        u += 8;
    }
}

/// The exact float cns image: `height x width x 2` interleaved (x, y) values, zero border.
pub fn cns_float(grey: &[f32], width: usize, height: usize, sigma: f32) -> Vec<f32> {
    let mut out = vec![0.0f32; width * height * 2];
    if width < 3 || height < 3 {
        return out;
    }
    out.par_chunks_mut(2 * width).enumerate().for_each(|(v, row)| {
        if v == 0 || v + 1 >= height {
            return;
        }
        cns_rows::<true>(grey, width, v, sigma, 1.0, |u, x, y, n| {
            let (x, y) = (x.to_array(), y.to_array());
            for i in 0..n {
                row[2 * (u + i)] = x[i];
                row[2 * (u + i) + 1] = y[i];
            }
        });
    });
    out
}

/// The detector's fixed-point cns image (see the module comment).
pub fn cns_bytes(grey: &[f32], width: usize, height: usize, sigma: f32) -> CnsBytes {
    let stride = width + 2 * PAD;
    let mut data = vec![128u8; 2 * stride * (height + 2 * PAD)];
    if width >= 3 && height >= 3 {
        let rows = &mut data[2 * stride * PAD..2 * stride * (PAD + height)];
        rows.par_chunks_mut(2 * stride * 8).enumerate().for_each(|(chunk, block)| {
            for (i, row) in block.chunks_mut(2 * stride).enumerate() {
                let v = chunk * 8 + i;
                if v == 0 || v + 1 >= height {
                    continue;
                }
                let row = &mut row[2 * PAD..2 * (PAD + width)];
                cns_rows::<false>(grey, width, v, sigma, 128.0, |u, x, y, n| store_bytes(&mut row[2 * u..2 * (u + n)], x, y));
            }
        });
    }
    CnsBytes { width, height, data }
}

/// Rounds, saturates to -128..127, offsets by 128 and interleaves the lanes into `out` (2 n
/// bytes).
#[inline(always)]
fn store_bytes(out: &mut [u8], x: f32x8, y: f32x8) {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
    if out.len() == 16 {
        use std::arch::x86_64::*;
        // SAFETY: AVX2 is enabled at compile time; the store writes exactly out's 16 bytes.
        unsafe {
            let xi: __m256i = std::mem::transmute(x.fast_round_int());
            let yi: __m256i = std::mem::transmute(y.fast_round_int());
            // Per 128-bit lane: [x0..x3 y0..y3] as i16, then saturated to i8 twice over.
            let w = _mm256_packs_epi32(xi, yi);
            let b = _mm256_packs_epi16(w, w);
            // Interleave x and y inside each lane, then gather both lanes' low 8 bytes.
            let order = _mm256_setr_epi8(0, 4, 1, 5, 2, 6, 3, 7, 8, 12, 9, 13, 10, 14, 11, 15, 0, 4, 1, 5, 2, 6, 3, 7, 8, 12, 9, 13, 10, 14, 11, 15);
            let b = _mm256_shuffle_epi8(b, order);
            let b = _mm256_permute4x64_epi64(b, 0b00_00_10_00);
            let b = _mm256_xor_si256(b, _mm256_set1_epi8(-128));
            _mm_storeu_si128(out.as_mut_ptr() as *mut __m128i, _mm256_castsi256_si128(b));
        }
        return;
    }
    let (x, y) = (x.to_array(), y.to_array());
    for (i, pair) in out.chunks_exact_mut(2).enumerate() {
        pair[0] = (x[i].round().clamp(-128.0, 127.0) as i32 + 128) as u8;
        pair[1] = (y[i].round().clamp(-128.0, 127.0) as i32 + 128) as u8;
    }
}

/// A grey image averaged over 2 x 2 blocks (the next pyramid level; odd last rows and columns
/// dropped). Pixel (u, v) of the result is centred on (2u + 0.5, 2v + 0.5) of the input.
pub fn half(grey: &[f32], width: usize, height: usize) -> (Vec<f32>, usize, usize) {
    let (w, h) = (width / 2, height / 2);
    let mut out = vec![0.0f32; w * h];
    out.par_chunks_mut(w.max(1)).enumerate().for_each(|(v, row)| {
        let (r0, r1) = (&grey[2 * v * width..(2 * v + 1) * width], &grey[(2 * v + 1) * width..(2 * v + 2) * width]);
        for (u, o) in row.iter_mut().enumerate() {
            *o = 0.25 * (r0[2 * u] + r0[2 * u + 1] + r1[2 * u] + r1[2 * u + 1]);
        }
    });
    (out, w, h)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(w: usize, h: usize) -> Vec<f32> {
        (0..w * h).map(|k| (3 * (k % w) + 2 * (k / w)) as f32).collect()
    }

    #[test]
    fn a_linear_ramp_has_unit_length() {
        let (w, h) = (21, 12);
        let c = cns_float(&ramp(w, h), w, h, 0.0);
        for u in 1..w - 1 {
            let k = 2 * (5 * w + u);
            let (x, y) = (c[k], c[k + 1]);
            assert!(((x * x + y * y).sqrt() - 1.0).abs() < 1e-5, "{u}: {x} {y}");
            assert!((y / x - 2.0 / 3.0).abs() < 1e-5);
        }
        assert_eq!((c[2 * 5 * w], c[2 * 5 * w + 1]), (0.0, 0.0));
    }

    #[test]
    fn the_bytes_are_within_a_step_of_the_float_image() {
        // A noisy image with edges of every strength, and a width that leaves a tail.
        let (w, h) = (37, 23);
        let mut s = 12345u64;
        let grey: Vec<f32> = (0..w * h)
            .map(|k| {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                let noise = (s >> 56) as f32 / 8.0;
                if (k % w) * 3 > w + (k / w) { 200.0 + noise } else { 40.0 + noise }
            })
            .collect();
        for sigma in [0.0, 10.0] {
            let f = cns_float(&grey, w, h, sigma);
            let b = cns_bytes(&grey, w, h, sigma);
            let mut worst = 0.0f32;
            for v in 0..h {
                for u in 0..w {
                    let (x, y) = b.at(u as i64, v as i64);
                    let k = 2 * (v * w + u);
                    worst = worst.max((x - f[k]).abs()).max((y - f[k + 1]).abs());
                }
            }
            assert!(worst <= 1.0 / 128.0 + 1e-6, "sigma {sigma}: {worst}");
        }
        let b = cns_bytes(&grey, w, h, 10.0);
        assert_eq!(b.at(-(PAD as i64), 0), (0.0, 0.0));
        assert_eq!(b.at(-(PAD as i64) - 1, 0), (0.0, 0.0));
    }

    #[test]
    fn half_averages_two_by_two_blocks() {
        let (g, w, h) = half(&ramp(5, 4), 5, 4);
        assert_eq!((w, h), (2, 2));
        // Block (1, 1) covers input (2..4, 2..4): mean of 3u + 2v over u in {2, 3}, v in {2, 3}.
        assert_eq!(g[3], 3.0 * 2.5 + 2.0 * 2.5);
    }
}
