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
//! One kernel (`cns_rows`, generic over the SIMD width: eight pixels at a time with AVX2,
//! sixteen with AVX-512 where the CPU has it, chosen at run time) evaluates the formula and feeds
//! two outputs: the exact float image ([`cns_float`], for users and tests) and the detector's
//! fixed-point image ([`cns_bytes`]): each component stored as the byte `clamp(round(128 c),
//! -128, 127) + 128` (round: to nearest, ties to even), the B-Human pixel format (notes 1.2),
//! computed with the hardware reciprocal square root (relative error < 1.5 x 2^-12 with AVX2,
//! 2^-14 with AVX-512, so the two kernels' bytes can differ by one step). Decoded as (byte -
//! 128) / 128 it is within 1/128 of the float value (half a step of rounding, the clamp at +1,
//! and the rsqrt's 0.05 of a step); tested for both kernels.

use std::mem::MaybeUninit;

use rayon::prelude::*;
use wide::f32x8;

use crate::simd::{self, F32Lanes, KernelWidth};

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

/// The horizontal [1 2 1] sums of I and I^2 and the difference I(u+1) - I(u-1) of one image
/// row, for u = 1..width-1 at index u - 1, zero-padded to whole vectors of the widest kernel.
struct RowSums {
    a: Vec<f32>,
    q: Vec<f32>,
    d: Vec<f32>,
}

/// The most f32 lanes of a kernel (AVX-512): the row sums are padded to a multiple.
const MAX_LANES: usize = 16;

impl RowSums {
    fn new(width: usize) -> RowSums {
        let n = (width.saturating_sub(2)).div_ceil(MAX_LANES) * MAX_LANES;
        RowSums { a: vec![0.0; n], q: vec![0.0; n], d: vec![0.0; n] }
    }

    /// Three rows' sums, for a task's ring.
    fn ring(width: usize) -> [RowSums; 3] {
        [RowSums::new(width), RowSums::new(width), RowSums::new(width)]
    }

    #[inline(always)]
    fn fill(&mut self, row: &[f32]) {
        let inner = row.len() - 2;
        // Three shifted windows, zipped, so that the loop has no bounds checks and vectorises
        // (with the caller's vector width: inlined).
        let (left, centre, right) = (&row[..inner], &row[1..inner + 1], &row[2..]);
        let sums = self.a[..inner].iter_mut().zip(&mut self.q[..inner]).zip(&mut self.d[..inner]);
        for (((a, q), d), ((&l, &m), &n)) in sums.zip(left.iter().zip(centre).zip(right)) {
            *a = l + 2.0 * m + n;
            *q = l * l + 2.0 * m * m + n * n;
            *d = n - l;
        }
    }
}

/// Where [`cns_rows`] puts the cns of pixels u..u + n (n <= LANES) of row v: lanes of x and y.
/// A trait, not a closure: the AVX-512 kernel needs the store inlined (see `simd`).
trait CnsSink<V: F32Lanes> {
    fn emit(&mut self, v: usize, u: usize, x: V, y: V, n: usize);
}

/// The formula for output rows `rows` (within 1..height-1), separably: each input row's
/// horizontal sums once (into `ring`, three rows' worth, reused by a thread's tasks), then the
/// vertical combination V::LANES pixels at a time into `sink`. `EXACT` chooses 1 / sqrt over the
/// rsqrt approximation.
#[inline(always)]
fn cns_rows<V: F32Lanes, const EXACT: bool>(
    grey: &[f32],
    width: usize,
    rows: std::ops::Range<usize>,
    sigma: f32,
    scale: f32,
    ring: &mut [RowSums; 3],
    sink: &mut impl CnsSink<V>,
) {
    let s2 = V::splat(256.0 * sigma * sigma);
    let two = V::splat(2.0);
    let sixteen = V::splat(16.0);
    let zero = V::splat(0.0);
    let one = V::splat(1.0);
    let k = V::splat(std::f32::consts::SQRT_2 * scale);
    ring[(rows.start - 1) % 3].fill(&grey[(rows.start - 1) * width..rows.start * width]);
    ring[rows.start % 3].fill(&grey[rows.start * width..(rows.start + 1) * width]);
    let inner = width - 2;
    for v in rows {
        ring[(v + 1) % 3].fill(&grey[(v + 1) * width..(v + 2) * width]);
        let (up, mid, down) = (&ring[(v - 1) % 3], &ring[v % 3], &ring[(v + 1) % 3]);
        // The nine sums' vectors are read unchecked (a bounds check per load was a third of the
        // loop): every RowSums has the same length, padded to whole vectors past `inner`.
        let padded = up.a.len();
        assert!(inner.div_ceil(V::LANES) * V::LANES <= padded);
        assert!([&up.q, &up.d, &mid.a, &mid.q, &mid.d, &down.a, &down.q, &down.d].iter().all(|s| s.len() == padded));
        for i in (0..inner).step_by(V::LANES) {
            // SAFETY: i + LANES <= padded, the length of all nine (asserted above).
            let at = |s: &Vec<f32>| unsafe { s.as_ptr().add(i) };
            let (a0, a1, a2) = unsafe { (V::load_ptr(at(&up.a)), V::load_ptr(at(&mid.a)), V::load_ptr(at(&down.a))) };
            let (q0, q1, q2) = unsafe { (V::load_ptr(at(&up.q)), V::load_ptr(at(&mid.q)), V::load_ptr(at(&down.q))) };
            let (d0, d1, d2) = unsafe { (V::load_ptr(at(&up.d)), V::load_ptr(at(&mid.d)), V::load_ptr(at(&down.d))) };
            let sx = d1.mul_add(two, d0 + d2);
            let sy = a2 - a0;
            let mu = a1.mul_add(two, a0 + a2);
            let m2 = q1.mul_add(two, q0 + q2);
            // 256 times the local variance; rounding can make it slightly negative on flat patches.
            let var = (-mu).mul_add(mu, m2 * sixteen).max(zero) + s2;
            let inv = if EXACT { one / var.sqrt() } else { var.rsqrt_approx() };
            // sigma = 0 on a flat patch: var = 0 and the gradient is 0; the zero vector, not NaN.
            let f = (k * inv).max(zero);
            let f = V::select(var.gt(zero), f, zero);
            sink.emit(v, i + 1, sx * f, sy * f, (inner - i).min(V::LANES));
        }
    }
}

/// Rows per task of the parallel passes: the ring re-reads two rows per task.
const ROWS_PER_TASK: usize = 16;

/// The float image's rows `first..`: (x, y) interleaved.
struct FloatRows<'a> {
    block: &'a mut [f32],
    first: usize,
    width: usize,
}

impl<V: F32Lanes> CnsSink<V> for FloatRows<'_> {
    #[inline(always)]
    fn emit(&mut self, v: usize, u: usize, x: V, y: V, n: usize) {
        let row = &mut self.block[2 * self.width * (v - self.first)..2 * self.width * (v - self.first + 1)];
        let (mut xs, mut ys) = ([0.0f32; MAX_LANES], [0.0f32; MAX_LANES]);
        x.store(&mut xs);
        y.store(&mut ys);
        for i in 0..n {
            row[2 * (u + i)] = xs[i];
            row[2 * (u + i) + 1] = ys[i];
        }
    }
}

/// The exact float cns image: `height x width x 2` interleaved (x, y) values, zero border.
pub fn cns_float(grey: &[f32], width: usize, height: usize, sigma: f32) -> Vec<f32> {
    let mut out = vec![0.0f32; width * height * 2];
    if width < 3 || height < 3 {
        return out;
    }
    out.par_chunks_mut(2 * width * ROWS_PER_TASK).enumerate().for_each_init(
        || RowSums::ring(width),
        |ring, (chunk, block)| {
            let first = chunk * ROWS_PER_TASK;
            let rows = first.max(1)..(first + ROWS_PER_TASK).min(height - 1);
            if rows.is_empty() {
                return;
            }
            cns_rows::<f32x8, true>(grey, width, rows, sigma, 1.0, ring, &mut FloatRows { block, first, width });
        },
    );
    out
}

/// The byte image's rows `first..` (each `row_bytes` long, starting with the margin).
struct ByteRows<'a> {
    block: &'a mut [MaybeUninit<u8>],
    first: usize,
    row_bytes: usize,
    width: usize,
}

impl<V: F32Lanes> CnsSink<V> for ByteRows<'_> {
    #[inline(always)]
    fn emit(&mut self, v: usize, u: usize, x: V, y: V, n: usize) {
        // Pixels u..u + n of row v (u + n <= width - 1: inside the row's image part).
        debug_assert!(u + n < self.width);
        let start = self.row_bytes * (v - self.first) + 2 * (PAD + u);
        let out = &mut self.block[start..start + 2 * n];
        if n == V::LANES {
            V::store_cns_bytes(x, y, out);
        } else {
            // A row's last, partial vector: all lanes into a scratch, then its n pixels (a
            // scalar loop here cost as much as three whole vectors).
            let mut scratch = [MaybeUninit::<u8>::uninit(); 2 * MAX_LANES];
            V::store_cns_bytes(x, y, &mut scratch);
            out.copy_from_slice(&scratch[..2 * n]);
        }
    }
}

/// The fixed-point kernel for the rows of one task, in AVX-512 registers.
///
/// # Safety
/// The CPU has AVX-512F and DQ ([`simd::avx512_available`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq")]
unsafe fn cns_byte_rows_avx512(
    grey: &[f32],
    width: usize,
    rows: std::ops::Range<usize>,
    sigma: f32,
    ring: &mut [RowSums; 3],
    sink: &mut ByteRows<'_>,
) {
    cns_rows::<simd::F32x16, false>(grey, width, rows, sigma, 128.0, ring, sink);
}

/// The detector's fixed-point cns image (see the module comment), sixteen pixels at a time in
/// AVX-512 registers where the CPU has them (chosen at run time), else eight (AVX2).
///
/// The buffer is not filled first: each task writes its rows' margins and border pixels and the
/// kernel the rest, so every byte is written once (a fill of the whole 0.77 MB buffer was a
/// tenth of the time).
pub fn cns_bytes(grey: &[f32], width: usize, height: usize, sigma: f32) -> CnsBytes {
    cns_bytes_with(grey, width, height, sigma, simd::kernel_width())
}

/// [`cns_bytes`] with the kernel width chosen, to compare the two (AVX-512 where the CPU does not
/// have it runs the AVX2 kernel).
pub fn cns_bytes_with(grey: &[f32], width: usize, height: usize, sigma: f32, kernel: KernelWidth) -> CnsBytes {
    let wide = kernel == KernelWidth::Avx512 && simd::avx512_available();
    let stride = width + 2 * PAD;
    let row_bytes = 2 * stride;
    let total = row_bytes * (height + 2 * PAD);
    let zero = MaybeUninit::new(128u8);
    let mut data: Vec<u8> = Vec::with_capacity(total);
    let spare = &mut data.spare_capacity_mut()[..total];
    let (top, rest) = spare.split_at_mut(row_bytes * PAD);
    let (image, bottom) = rest.split_at_mut(row_bytes * height);
    top.fill(zero);
    bottom.fill(zero);
    let computed = width >= 3 && height >= 3;
    image.par_chunks_mut(row_bytes * ROWS_PER_TASK).enumerate().for_each_init(
        || RowSums::ring(width),
        |ring, (chunk, block)| {
            let first = chunk * ROWS_PER_TASK;
            // What the kernel does not write: whole border rows, and elsewhere the margins with the
            // border pixels 0 and width - 1.
            for (k, row) in block.chunks_mut(row_bytes).enumerate() {
                let v = first + k;
                if !computed || v == 0 || v + 1 == height {
                    row.fill(zero);
                } else {
                    row[..2 * (PAD + 1)].fill(zero);
                    row[2 * (PAD + width - 1)..].fill(zero);
                }
            }
            if !computed {
                return;
            }
            let rows = first.max(1)..(first + ROWS_PER_TASK).min(height - 1);
            if rows.is_empty() {
                return;
            }
            let mut sink = ByteRows { block, first, row_bytes, width };
            #[cfg(not(target_arch = "x86_64"))]
            let _ = wide;
            #[cfg(target_arch = "x86_64")]
            if wide {
                // SAFETY: `wide` only where the CPU has AVX-512 (checked above).
                unsafe { cns_byte_rows_avx512(grey, width, rows, sigma, ring, &mut sink) };
                return;
            }
            cns_rows::<f32x8, false>(grey, width, rows, sigma, 128.0, ring, &mut sink);
        },
    );
    // SAFETY: all `total` bytes were written above: both margins of rows, and per image row
    // either all of it or its margins and border pixels plus pixels 1..width - 1 by the kernel
    // (cns_rows emits every one of them).
    unsafe { data.set_len(total) };
    CnsBytes { width, height, data }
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
                if (k % w) * 3 > w + (k / w) {
                    200.0 + noise
                } else {
                    40.0 + noise
                }
            })
            .collect();
        // Both kernels: AVX2 and (where the CPU has it) AVX-512, each with its own rsqrt.
        for (sigma, wide) in [(0.0, KernelWidth::Avx2), (10.0, KernelWidth::Avx2), (0.0, KernelWidth::Avx512), (10.0, KernelWidth::Avx512)]
        {
            let f = cns_float(&grey, w, h, sigma);
            let b = cns_bytes_with(&grey, w, h, sigma, wide);
            let mut worst = 0.0f32;
            for v in 0..h {
                for u in 0..w {
                    let (x, y) = b.at(u as i64, v as i64);
                    let k = 2 * (v * w + u);
                    worst = worst.max((x - f[k]).abs()).max((y - f[k + 1]).abs());
                }
            }
            assert!(worst <= 1.0 / 128.0 + 1e-6, "sigma {sigma}, {wide:?}: {worst}");
        }
        // The two kernels differ at most by a step, where their rsqrt approximations round a
        // value near a half step apart.
        let (four, eight) = (cns_bytes_with(&grey, w, h, 10.0, KernelWidth::Avx2), cns_bytes_with(&grey, w, h, 10.0, KernelWidth::Avx512));
        assert!(four.data.iter().zip(&eight.data).all(|(a, b)| a.abs_diff(*b) <= 1));
        let b = cns_bytes(&grey, w, h, 10.0);
        assert_eq!(b.at(-(PAD as i64), 0), (0.0, 0.0));
        assert_eq!(b.at(-(PAD as i64) - 1, 0), (0.0, 0.0));
        // Every margin byte is the zero vector (the buffer is not pre-filled: see cns_bytes).
        let stride = 2 * (w + 2 * PAD);
        for (row, bytes) in b.data.chunks(stride).enumerate() {
            let inside = (PAD..PAD + h).contains(&row);
            for (col, &byte) in bytes.iter().enumerate() {
                if !inside || !(2 * PAD..2 * (PAD + w)).contains(&col) {
                    assert_eq!(byte, 128, "margin byte {col} of row {row}");
                }
            }
        }
        // Images too small for the formula are all zero vectors.
        for (w, h) in [(2, 5), (5, 2), (3, 3)] {
            let b = cns_bytes(&vec![100.0; w * h], w, h, 10.0);
            assert_eq!(b.data.len(), 2 * (w + 2 * PAD) * (h + 2 * PAD));
            assert!(b.data.iter().all(|&byte| byte == 128), "{w} x {h}");
        }
    }

    #[test]
    fn half_averages_two_by_two_blocks() {
        let (g, w, h) = half(&ramp(5, 4), 5, 4);
        assert_eq!((w, h), (2, 2));
        // Block (1, 1) covers input (2..4, 2..4): mean of 3u + 2v over u in {2, 3}, v in {2, 3}.
        assert_eq!(g[3], 3.0 * 2.5 + 2.0 * 2.5);
    }
}
