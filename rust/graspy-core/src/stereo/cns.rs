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
    if width < 3 || height < 3 {
        return CnsImage { width, height, pad, x, y };
    }
    // Separable: per image row, the horizontal [1 2 1] sums of I and I^2 and the difference
    // I(u+1) - I(u-1); the vertical pass then combines three rows of each.
    let inner = width - 2;
    let mut h1 = vec![0.0f32; inner * height];
    let mut h2 = vec![0.0f32; inner * height];
    let mut dx = vec![0.0f32; inner * height];
    h1.par_chunks_mut(inner).zip(h2.par_chunks_mut(inner)).zip(dx.par_chunks_mut(inner)).enumerate().for_each(|(v, ((a, b), d))| {
        let r = &grey[v * width..(v + 1) * width];
        for u in 0..inner {
            let (l, m, n) = (r[u], r[u + 1], r[u + 2]);
            a[u] = l + 2.0 * m + n;
            b[u] = l * l + 2.0 * m * m + n * n;
            d[u] = n - l;
        }
    });
    let s2 = sigma * sigma;
    let scale = std::f32::consts::SQRT_2 / 16.0;
    x.par_chunks_mut(stride).zip(y.par_chunks_mut(stride)).enumerate().for_each(|(row, (xr, yr))| {
        if row < pad + 1 || row + pad + 2 > rows {
            return;
        }
        let v = row - pad;
        let range = |k: usize| k * inner..(k + 1) * inner;
        let (up, mid, down) = (range(v - 1), range(v), range(v + 1));
        let (h1u, h1m, h1d) = (&h1[up.clone()], &h1[mid.clone()], &h1[down.clone()]);
        let (h2u, h2m, h2d) = (&h2[up.clone()], &h2[mid.clone()], &h2[down.clone()]);
        let (du, dm, dd) = (&dx[up], &dx[mid], &dx[down]);
        let xo = &mut xr[pad + 1..pad + 1 + inner];
        let yo = &mut yr[pad + 1..pad + 1 + inner];
        for u in 0..inner {
            let sx = du[u] + 2.0 * dm[u] + dd[u];
            let sy = h1d[u] - h1u[u];
            let mu = (h1u[u] + 2.0 * h1m[u] + h1d[u]) * (1.0 / 16.0);
            let m2 = (h2u[u] + 2.0 * h2m[u] + h2d[u]) * (1.0 / 16.0);
            let d = ((m2 - mu * mu).max(0.0) + s2).sqrt();
            let k = if d > 0.0 { scale / d } else { 0.0 };
            xo[u] = sx * k;
            yo[u] = sy * k;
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
