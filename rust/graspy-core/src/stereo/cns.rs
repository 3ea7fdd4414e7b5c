//! The contrast-normalised Sobel (cns) image of seed 003 section 4.1, as the B-Human code
//! defines it (notes/stereo-cns.md section 1.1), in exact floating point:
//!
//! ```text
//! cns(x, y) = (sqrt 2 / 16) (Sx * I, Sy * I) / sqrt(G * I^2 - (G * I)^2 + sigma^2)
//! ```
//!
//! with the 3x3 Sobel kernels Sx = [1 2 1]^T [-1 0 1], Sy = [-1 0 1]^T [1 2 1] (y down) and the
//! binomial G = [1 2 1]^T [1 2 1] / 16; |cns| <= 1, with equality only on a linear ramp with
//! sigma = 0. The 1-pixel border is the zero vector.

use rayon::prelude::*;

/// A cns image: the two components per pixel, row-major, with a zero margin of `pad` pixels on
/// every side so that shifted contours can read outside the image.
#[derive(Debug, Clone)]
pub struct CnsImage {
    pub width: usize,
    pub height: usize,
    pub pad: usize,
    /// (width + 2 pad) x (height + 2 pad), row-major.
    pub x: Vec<f32>,
    pub y: Vec<f32>,
}

impl CnsImage {
    pub fn stride(&self) -> usize {
        self.width + 2 * self.pad
    }

    /// The cns vector at image pixel (u, v), zero outside the padded area.
    #[inline]
    pub fn at(&self, u: i64, v: i64) -> (f32, f32) {
        let p = self.pad as i64;
        let (cu, cv) = (u + p, v + p);
        if cu < 0 || cv < 0 || cu >= self.stride() as i64 || cv >= (self.height + 2 * self.pad) as i64 {
            return (0.0, 0.0);
        }
        let k = cv as usize * self.stride() + cu as usize;
        (self.x[k], self.y[k])
    }
}

/// The cns image of a grey image (`width` x `height`, row-major, grey levels 0..255) with the
/// noise constant `sigma` (grey levels; seed 003's minContrast, default 10).
pub fn cns(grey: &[f32], width: usize, height: usize, sigma: f32, pad: usize) -> CnsImage {
    let stride = width + 2 * pad;
    let rows = height + 2 * pad;
    let mut x = vec![0.0f32; stride * rows];
    let mut y = vec![0.0f32; stride * rows];
    let s2 = sigma * sigma;
    let scale = std::f32::consts::SQRT_2 / 16.0;
    x.par_chunks_mut(stride)
        .zip(y.par_chunks_mut(stride))
        .enumerate()
        .for_each(|(row, (xr, yr))| {
            if row < pad + 1 || row + pad + 2 > rows || width < 3 {
                return;
            }
            let v = row - pad;
            let line = |dv: isize| &grey[((v as isize + dv) as usize) * width..((v as isize + dv) as usize + 1) * width];
            let (a, b, c) = (line(-1), line(0), line(1));
            for u in 1..width - 1 {
                // Column sums with [1 2 1] down the rows, and row differences.
                let col = |k: usize| a[k] + 2.0 * b[k] + c[k];
                let sx = col(u + 1) - col(u - 1);
                let rowdiff = |k: usize| c[k] - a[k];
                let sy = rowdiff(u - 1) + 2.0 * rowdiff(u) + rowdiff(u + 1);
                let mut mu = 0.0f32;
                let mut m2 = 0.0f32;
                for (w, r) in [(1.0f32, a), (2.0, b), (1.0, c)] {
                    for (wk, k) in [(1.0f32, u - 1), (2.0, u), (1.0, u + 1)] {
                        let g = w * wk / 16.0;
                        mu += g * r[k];
                        m2 += g * r[k] * r[k];
                    }
                }
                let var = (m2 - mu * mu).max(0.0);
                let d = (var + s2).sqrt();
                let k = pad + u;
                if d > 0.0 {
                    xr[k] = scale * sx / d;
                    yr[k] = scale * sy / d;
                }
            }
        });
    CnsImage { width, height, pad, x, y }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_linear_ramp_has_unit_length() {
        let (w, h) = (16, 12);
        let grey: Vec<f32> = (0..w * h).map(|k| (3 * (k % w) + 2 * (k / w)) as f32).collect();
        let c = cns(&grey, w, h, 0.0, 4);
        let (x, y) = c.at(7, 5);
        assert!(((x * x + y * y).sqrt() - 1.0).abs() < 1e-5, "{x} {y}");
        assert!((y / x - 2.0 / 3.0).abs() < 1e-5);
        assert_eq!(c.at(0, 5), (0.0, 0.0));
        assert_eq!(c.at(-3, 5), (0.0, 0.0));
    }
}
