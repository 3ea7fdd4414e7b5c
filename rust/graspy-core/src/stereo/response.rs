//! The contour response (notes/stereo-cns.md section 3): for contour points p_i with unit
//! normals n_i and an image shift (dx, dy),
//!
//! ```text
//! R(dx, dy) = 1 / N_eff sum_i (n_i . cns(p_i + (dx, dy)))^2  in [0, 1],
//! N_eff = N_in_image + clipped_weight N_clipped
//! ```
//!
//! evaluated for a whole block of shifts in one pass (the point loop outside, the shifts inside,
//! so the compiler vectorises along dx). A stereo response is the mean of both cameras'.

use super::camera::Contour;
use super::cns::CnsImage;

/// graspy's weight of a clipped contour point in N_eff: 1 (the notes' measurements, section 6.4:
/// with the B-Human 0.25, hypotheses mostly outside the image won on a few clutter edges).
pub const CLIPPED_WEIGHT: f64 = 1.0;

/// R for shifts dx in x0..x0+bw, dy in y0..y0+bh: a bh x bw row-major block (row = dy).
pub fn block(contour: &Contour, cns: &CnsImage, x0: i64, y0: i64, bw: usize, bh: usize, clipped_weight: f64) -> Vec<f64> {
    let mut acc = vec![0.0f32; bw * bh];
    let stride = cns.stride() as i64;
    let pad = cns.pad as i64;
    let rows = (cns.height + 2 * cns.pad) as i64;
    for (p, n) in contour.points.iter().zip(&contour.normals) {
        for dy in 0..bh {
            let v = p[1] as i64 + y0 + dy as i64 + pad;
            if v < 0 || v >= rows {
                continue;
            }
            let u0 = p[0] as i64 + x0 + pad;
            let row = &mut acc[dy * bw..(dy + 1) * bw];
            if u0 >= 0 && u0 + bw as i64 <= stride {
                let base = (v * stride + u0) as usize;
                let xs = &cns.x[base..base + bw];
                let ys = &cns.y[base..base + bw];
                for ((r, x), y) in row.iter_mut().zip(xs).zip(ys) {
                    let d = n[0] * x + n[1] * y;
                    *r += d * d;
                }
            } else {
                for (dx, r) in row.iter_mut().enumerate() {
                    let u = u0 + dx as i64;
                    if u >= 0 && u < stride {
                        let k = (v * stride + u) as usize;
                        let d = n[0] * cns.x[k] + n[1] * cns.y[k];
                        *r += d * d;
                    }
                }
            }
        }
    }
    let n_eff = contour.points.len() as f64 + clipped_weight * contour.clipped as f64;
    acc.iter().map(|&a| if n_eff > 0.0 { a as f64 / n_eff } else { 0.0 }).collect()
}

/// The least-squares quadric f = c + b.u + u^T A u on the 3x3x3 grid {-1, 0, 1}^3 around a
/// maximum (values indexed [x][y][l], x outermost) and its maximum: (offset u clipped to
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
    let a = Matrix3::new(coef[4], coef[7] / 2.0, coef[8] / 2.0, coef[7] / 2.0, coef[5], coef[9] / 2.0, coef[8] / 2.0, coef[9] / 2.0, coef[6]);
    let neg = -a;
    let chol = neg.cholesky()?;
    let u = chol.solve(&(b / 2.0)).map(|v| v.clamp(-1.0, 1.0));
    let value = coef[0] + b.dot(&u) + u.dot(&(a * u));
    Some(([u[0], u[1], u[2]], value.max(0.0)))
}

#[cfg(test)]
mod tests {
    use super::*;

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
