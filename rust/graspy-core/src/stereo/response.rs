//! The contour response (notes/stereo-cns.md section 3): for contour points p_i with unit
//! normals n_i and an image shift (dx, dy),
//!
//! ```text
//! R(dx, dy) = 1 / N_eff sum_i (n_i . cns(p_i + (dx, dy)))^2  in [0, 1],
//! N_eff = N_in_image + clipped_weight N_clipped
//! ```
//!
//! evaluated for a whole block of shifts in one pass. A stereo response is the mean of both
//! cameras'.
//!
//! Fixed point, as the B-Human SSSE3 code (notes 3.2) but without its two pitfalls: each normal
//! is quantised to int8 components of length 64 (`round(64 n)`) and each cns component is the
//! byte `c + 128` of [`CnsBytes`], so `v = (cx + 128) nx + (cy + 128) ny - 128 (nx + ny)` is an
//! exact `pmaddubsw` (|each product pair| <= 255 x 64 x 2 = 32,640, never saturating) and
//! `floor(v^2 / 2^16)` (`pmulhw`) is 1024 (n . cns)^2 to within 1 / 1024 per point. Sums of at
//! most `FLUSH` points live in 16-bit lanes before they are widened. R is the sum over points
//! divided by 1024 N_eff. With AVX2 a register holds 16 shifts of one row; a tile of 8 rows x 16
//! shifts keeps its accumulators in registers while the points stream past. The scalar path
//! (other blocks, other CPUs) does the same integer arithmetic, so both agree bit for bit.

use super::camera::Contour;
use super::cns::{CnsBytes, PAD};

/// graspy's weight of a clipped contour point in N_eff: 1 (the notes' measurements, section 6.4:
/// with the B-Human 0.25, hypotheses mostly outside the image won on a few clutter edges).
pub const CLIPPED_WEIGHT: f64 = 1.0;

/// The length of a quantised normal.
const NORMAL_LENGTH: f32 = 64.0;

/// Points summed in 16-bit lanes before widening. |cns| <= 1 (the formula; + 0.04 % for the
/// rsqrt) and byte rounding give |c| <= 128.8, and |n| <= 64 + 0.71, so |v| <= 8,335 and
/// floor(v^2 / 2^16) <= 1,060: 60 points stay below 65,536.
#[cfg_attr(not(all(target_arch = "x86_64", target_feature = "avx2")), allow(dead_code))]
const FLUSH: usize = 60;

/// One contour point ready for the kernel: its pixel, its normal as the byte pair (nx, ny)
/// packed into an i16 (x in the low byte, as the cns bytes), and 128 (nx + ny).
#[derive(Clone, Copy)]
struct Point {
    u: i64,
    v: i64,
    nx: i32,
    ny: i32,
}

/// How contour samples meet the pixel grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sampling {
    /// At the rounded pixel (seed 003).
    Nearest,
    /// The term (n . cns)^2 interpolated bilinearly between the four pixels around the exact
    /// position: four weighted points, each normal scaled by the square root of its weight.
    /// The response is then continuous in the pose, which the refinement's subpixel fit needs
    /// (graspy's addition: with rounded points it is a staircase of about half a pixel).
    Bilinear,
}

fn quantise(contour: &Contour, sampling: Sampling, width: usize, height: usize) -> Vec<Point> {
    let (u_max, v_max) = (width.max(1) as i64 - 1, height.max(1) as i64 - 1);
    let q = |c: f32| (c * NORMAL_LENGTH).round().clamp(-NORMAL_LENGTH, NORMAL_LENGTH) as i32;
    match sampling {
        Sampling::Nearest => contour
            .points
            .iter()
            .zip(&contour.normals)
            .map(|(p, n)| Point { u: p[0] as i64, v: p[1] as i64, nx: q(n[0]), ny: q(n[1]) })
            .collect(),
        Sampling::Bilinear => {
            let mut out = Vec::with_capacity(4 * contour.points.len());
            for (x, n) in contour.positions.iter().zip(&contour.normals) {
                // The four pixels around x, kept inside the image.
                let (u0, v0) = (x[0].floor(), x[1].floor());
                let (fu, fv) = (x[0] - u0, x[1] - v0);
                for (du, dv, w) in [(0, 0, (1.0 - fu) * (1.0 - fv)), (1, 0, fu * (1.0 - fv)), (0, 1, (1.0 - fu) * fv), (1, 1, fu * fv)] {
                    let s = w.max(0.0).sqrt();
                    if s * NORMAL_LENGTH < 0.5 {
                        continue;
                    }
                    let u = (u0 as i64 + du).clamp(0, u_max);
                    let v = (v0 as i64 + dv).clamp(0, v_max);
                    out.push(Point { u, v, nx: q(n[0] * s), ny: q(n[1] * s) });
                }
            }
            out
        }
    }
}

/// R for shifts dx in x0..x0+bw, dy in y0..y0+bh: a bh x bw row-major block (row = dy).
#[allow(clippy::too_many_arguments)] // the block's origin and size and the image, as the kernel reads them
pub fn block(
    contour: &Contour,
    cns: &CnsBytes,
    x0: i64,
    y0: i64,
    bw: usize,
    bh: usize,
    clipped_weight: f64,
    sampling: Sampling,
) -> Vec<f64> {
    let points = quantise(contour, sampling, cns.width, cns.height);
    let mut sums = vec![0u32; bw * bh];
    let (w, h) = (cns.width as i64, cns.height as i64);
    let inside = points.iter().all(|p| p.u >= 0 && p.v >= 0 && p.u < w && p.v < h);
    let pad = PAD as i64;
    let shifts_inside = x0 >= -pad && x0 + bw as i64 - 1 <= pad && y0 >= -pad && y0 + bh as i64 - 1 <= pad;
    #[cfg_attr(not(all(target_arch = "x86_64", target_feature = "avx2")), allow(unused_mut))]
    let mut done = false;
    #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
    if inside && shifts_inside && bw.is_multiple_of(16) && bh.is_multiple_of(8) {
        // SAFETY: every read is inside the buffer: points are in the image and the shifts within
        // the margin, and each 32-byte load covers 16 pixels of one row starting at a shift.
        unsafe { avx2::block(&points, cns, x0, y0, bw, bh, &mut sums) };
        done = true;
    }
    if !done {
        let _ = (inside, shifts_inside);
        block_scalar(&points, cns, x0, y0, bw, bh, &mut sums);
    }
    let n_eff = contour.points.len() as f64 + clipped_weight * contour.clipped as f64;
    sums.iter().map(|&a| if n_eff > 0.0 { a as f64 / (1024.0 * n_eff) } else { 0.0 }).collect()
}

/// floor(v^2 / 2^16) of one point at one pixel (zero vector outside the buffer).
#[inline]
fn term(p: &Point, cns: &CnsBytes, u: i64, v: i64) -> u32 {
    let (cu, cv) = (u + PAD as i64, v + PAD as i64);
    if cu < 0 || cv < 0 || cu >= cns.stride() as i64 || cv >= cns.rows() as i64 {
        return 0;
    }
    let k = 2 * (cv as usize * cns.stride() + cu as usize);
    let d = cns.data[k] as i32 * p.nx + cns.data[k + 1] as i32 * p.ny - 128 * (p.nx + p.ny);
    ((d * d) >> 16) as u32
}

fn block_scalar(points: &[Point], cns: &CnsBytes, x0: i64, y0: i64, bw: usize, bh: usize, sums: &mut [u32]) {
    for p in points {
        for dy in 0..bh {
            let v = p.v + y0 + dy as i64;
            for dx in 0..bw {
                sums[dy * bw + dx] += term(p, cns, p.u + x0 + dx as i64, v);
            }
        }
    }
}

#[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
mod avx2 {
    use super::{CnsBytes, Point, FLUSH, PAD};
    use std::arch::x86_64::*;

    /// Adds the 16 u16 lanes of `acc` to `out[0..16]` and clears `acc`.
    #[inline(always)]
    unsafe fn flush(acc: &mut __m256i, out: *mut u32) {
        let lo = _mm256_cvtepu16_epi32(_mm256_castsi256_si128(*acc));
        let hi = _mm256_cvtepu16_epi32(_mm256_extracti128_si256(*acc, 1));
        let o = out as *mut __m256i;
        _mm256_storeu_si256(o, _mm256_add_epi32(_mm256_loadu_si256(o), lo));
        _mm256_storeu_si256(o.add(1), _mm256_add_epi32(_mm256_loadu_si256(o.add(1)), hi));
        *acc = _mm256_setzero_si256();
    }

    pub(super) unsafe fn block(points: &[Point], cns: &CnsBytes, x0: i64, y0: i64, bw: usize, bh: usize, sums: &mut [u32]) {
        let row_bytes = 2 * cns.stride();
        let data = cns.data.as_ptr();
        // Per point: the byte offset of its (x0, y0) shift, and the broadcast operands.
        let prepared: Vec<(usize, __m256i, __m256i)> = points
            .iter()
            .map(|p| {
                let offset = ((p.v + y0 + PAD as i64) as usize) * row_bytes + 2 * (p.u + x0 + PAD as i64) as usize;
                let pair = ((p.nx as u8 as u16) | ((p.ny as u8 as u16) << 8)) as i16;
                (offset, _mm256_set1_epi16(pair), _mm256_set1_epi16((128 * (p.nx + p.ny)) as i16))
            })
            .collect();
        for ty in (0..bh).step_by(8) {
            for tx in (0..bw).step_by(16) {
                let tile = ty * row_bytes + 2 * tx;
                let mut acc = [_mm256_setzero_si256(); 8];
                for chunk in prepared.chunks(FLUSH) {
                    for &(offset, pair, off) in chunk {
                        let p = data.add(offset + tile);
                        for (r, a) in acc.iter_mut().enumerate() {
                            let c = _mm256_loadu_si256(p.add(r * row_bytes) as *const __m256i);
                            let v = _mm256_sub_epi16(_mm256_maddubs_epi16(c, pair), off);
                            *a = _mm256_add_epi16(*a, _mm256_mulhi_epi16(v, v));
                        }
                    }
                    for (r, a) in acc.iter_mut().enumerate() {
                        flush(a, sums.as_mut_ptr().add((ty + r) * bw + tx));
                    }
                }
            }
        }
    }
}

/// The least-squares quadric f = c + b.u + u^T A u on the 3x3x3 grid {-1, 0, 1}^3 around a
/// maximum (values indexed \[x\]\[y\]\[l\], x outermost) and its maximum: (offset u clipped to
/// [-1, 1]^3, interpolated value), or None when the quadric has no maximum (-A not positive
/// definite). The fit is the design matrix's pseudo-inverse, which is the notes' FitMatrix.
pub fn quadric_maximum(values: &[f64; 27]) -> Option<([f64; 3], f64)> {
    use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
    let mut design = SMatrix::<f64, 27, 10>::zeros();
    let mut data = SVector::<f64, 27>::zeros();
    let mut row = 0;
    for x in -1i32..=1 {
        for y in -1i32..=1 {
            for l in -1i32..=1 {
                let (x, y, l) = (x as f64, y as f64, l as f64);
                let terms = [1.0, x, y, l, x * x, y * y, l * l, x * y, x * l, y * l];
                for (c, t) in terms.iter().enumerate() {
                    design[(row, c)] = *t;
                }
                data[row] = values[row];
                row += 1;
            }
        }
    }
    let coef = (design.transpose() * design).try_inverse()? * design.transpose() * data;
    let b = Vector3::new(coef[1], coef[2], coef[3]);
    // u^T A u with A symmetric: diagonal a_xx.., off-diagonal half the cross terms.
    let a =
        Matrix3::new(coef[4], coef[7] / 2.0, coef[8] / 2.0, coef[7] / 2.0, coef[5], coef[9] / 2.0, coef[8] / 2.0, coef[9] / 2.0, coef[6]);
    let neg = -a;
    let chol = neg.cholesky()?;
    let u = chol.solve(&(b / 2.0)).map(|v| v.clamp(-1.0, 1.0));
    let value = coef[0] + b.dot(&u) + u.dot(&(a * u));
    Some(([u[0], u[1], u[2]], value.max(0.0)))
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::stereo::cns::{cns_bytes, cns_float};

    /// A noisy image with a few strong edges and a contour of `n` points scattered over it with
    /// random normals (seeded LCG).
    fn fixture(n: usize) -> (Vec<f32>, usize, usize, Contour) {
        let (w, h) = (96usize, 72usize);
        let mut s = 99u64;
        let mut next = move || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let grey: Vec<f32> = (0..w * h)
            .map(|k| {
                let (u, v) = ((k % w) as f64, (k / w) as f64);
                let edge = if u + 0.5 * v > 50.0 { 180.0 } else { 60.0 } + if (u - 30.0).hypot(v - 40.0) < 15.0 { 40.0 } else { 0.0 };
                (edge + 20.0 * next()) as f32
            })
            .collect();
        let mut c = Contour::default();
        for _ in 0..n {
            c.points.push([(next() * w as f64) as i32, (next() * h as f64) as i32]);
            let t = next() * std::f64::consts::TAU;
            c.normals.push([t.cos() as f32, t.sin() as f32]);
        }
        c.clipped = 7;
        (grey, w, h, c)
    }

    #[test]
    fn the_block_kernel_matches_the_scalar_path_and_the_float_formula() {
        // 130 points: more than two flushes of the 16-bit sums.
        let (grey, w, h, contour) = fixture(130);
        let bytes = cns_bytes(&grey, w, h, 10.0);
        let float = cns_float(&grey, w, h, 10.0);
        let fast = block(&contour, &bytes, -32, -24, 64, 48, 0.5, Sampling::Nearest);
        let mut sums = vec![0u32; 64 * 48];
        block_scalar(&quantise(&contour, Sampling::Nearest, w, h), &bytes, -32, -24, 64, 48, &mut sums);
        let n_eff = 130.0 + 0.5 * 7.0;
        for (k, (a, s)) in fast.iter().zip(&sums).enumerate() {
            assert_eq!(*a, *s as f64 / (1024.0 * n_eff), "shift {k}");
        }
        // Against (n . cns)^2 in f64 on the float image, zero outside it.
        for (k, got) in fast.iter().enumerate() {
            let (dx, dy) = ((k % 64) as i64 - 32, (k / 64) as i64 - 24);
            let mut total = 0.0;
            for (p, n) in contour.points.iter().zip(&contour.normals) {
                let (u, v) = (p[0] as i64 + dx, p[1] as i64 + dy);
                if u >= 0 && v >= 0 && u < w as i64 && v < h as i64 {
                    let i = 2 * (v as usize * w + u as usize);
                    let d = n[0] as f64 * float[i] as f64 + n[1] as f64 * float[i + 1] as f64;
                    total += d * d;
                }
            }
            let want = total / n_eff;
            assert!((got - want).abs() < 0.02 * want.max(0.05), "shift {k}: {got} vs {want}");
        }
    }

    #[test]
    fn bilinear_sampling_interpolates_the_term_between_pixels() {
        // Points at fractional positions: the response is the bilinear mix of (n . cns)^2 at
        // the four pixels around each, computed here in f64 on the float image.
        let (grey, w, h, mut contour) = fixture(90);
        let mut s = 5u64;
        contour.positions = contour
            .points
            .iter()
            .map(|p| {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                let (fu, fv) = ((s >> 40) as f32 / (1u64 << 24) as f32, (s >> 16 & 0xff_ffff) as f32 / (1u64 << 24) as f32);
                [(p[0] as f32 + fu).min(w as f32 - 1.0), (p[1] as f32 + fv).min(h as f32 - 1.0)]
            })
            .collect();
        let bytes = cns_bytes(&grey, w, h, 10.0);
        let float = cns_float(&grey, w, h, 10.0);
        let got = block(&contour, &bytes, -8, -8, 16, 16, 1.0, Sampling::Bilinear);
        let n_eff = 90.0 + 7.0;
        for (k, got) in got.iter().enumerate() {
            let (dx, dy) = ((k % 16) as i64 - 8, (k / 16) as i64 - 8);
            let mut total = 0.0;
            for (x, n) in contour.positions.iter().zip(&contour.normals) {
                let (u0, v0) = (x[0].floor() as i64, x[1].floor() as i64);
                let (fu, fv) = ((x[0] - x[0].floor()) as f64, (x[1] - x[1].floor()) as f64);
                for (du, dv, wgt) in [(0, 0, (1.0 - fu) * (1.0 - fv)), (1, 0, fu * (1.0 - fv)), (0, 1, (1.0 - fu) * fv), (1, 1, fu * fv)] {
                    let (u, v) = ((u0 + du).min(w as i64 - 1) + dx, (v0 + dv).min(h as i64 - 1) + dy);
                    if u >= 0 && v >= 0 && u < w as i64 && v < h as i64 {
                        let i = 2 * (v as usize * w + u as usize);
                        let d = n[0] as f64 * float[i] as f64 + n[1] as f64 * float[i + 1] as f64;
                        total += wgt * d * d;
                    }
                }
            }
            let want = total / n_eff;
            // Fixed point: cns to 1/128 and normals scaled by sqrt(weight) to 1/64 of their
            // length (relative), and each of a sample's four terms floored to 1/1024 (absolute).
            assert!((got - want).abs() < 0.03 * want + 4.0 / 1024.0, "shift {k}: {got} vs {want}");
        }
    }

    #[test]
    fn a_perfect_contour_scores_one_without_overflow() {
        // A vertical ramp with sigma = 0 has cns (0, 1) everywhere inside: 200 points with
        // normal (0, 1) score the maximum, which exercises the flush bound.
        let (w, h) = (48usize, 40usize);
        let grey: Vec<f32> = (0..w * h).map(|k| (5 * (k / w)) as f32).collect();
        let bytes = cns_bytes(&grey, w, h, 0.0);
        let mut c = Contour::default();
        for k in 0..200 {
            c.points.push([16 + k % 16, 12 + k / 16]);
            c.normals.push([0.0, 1.0]);
        }
        let r = block(&c, &bytes, -8, -8, 16, 16, 1.0, Sampling::Nearest);
        let centre = r[8 * 16 + 8];
        // cns 1 is stored as the clamped byte 127: 127 x 64 = 8,128 and 8,128^2 / 2^16 = 1,008 of 1,024.
        assert!((centre - 1008.0 / 1024.0).abs() < 1e-12, "{centre}");
    }

    #[test]
    fn quadric_recovers_a_known_maximum() {
        let m = [0.3, -0.2, 0.4];
        let mut v = [0.0; 27];
        let mut k = 0;
        for x in -1..=1 {
            for y in -1..=1 {
                for l in -1..=1 {
                    let d = [x as f64 - m[0], y as f64 - m[1], l as f64 - m[2]];
                    v[k] = 2.0 - d[0] * d[0] - 0.5 * d[1] * d[1] - 0.8 * d[2] * d[2] + 0.1 * d[0] * d[1];
                    k += 1;
                }
            }
        }
        let (u, value) = quadric_maximum(&v).unwrap();
        for (a, b) in u.iter().zip(m) {
            assert!((a - b).abs() < 1e-9, "{u:?}");
        }
        assert!((value - 2.0).abs() < 1e-9);
    }
}
