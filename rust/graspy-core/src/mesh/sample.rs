//! Seeded, area-weighted sampling of points on a mesh's surface.

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

use super::Mesh;

impl Mesh {
    /// `n` points drawn uniformly over the surface area (triangle by area, then a uniform point
    /// inside it), with their triangles' inward normals. The same seed gives the same points on
    /// every machine (PCG64).
    pub fn sample_surface(&self, n: usize, seed: u64) -> Vec<([f64; 3], [f64; 3])> {
        self.sample_surface_with(n, seed, || Ok(())).expect("only the check can fail")
    }

    /// [`Mesh::sample_surface`], or `Err(Cancelled)` after [`crate::cancel::request`] (checked
    /// every few thousand points: a million take a tenth of a second, serially).
    pub fn sample_surface_cancellable(&self, n: usize, seed: u64) -> crate::Result<Vec<([f64; 3], [f64; 3])>> {
        self.sample_surface_with(n, seed, crate::cancel::check)
    }

    fn sample_surface_with(&self, n: usize, seed: u64, check: impl Fn() -> crate::Result<()>) -> crate::Result<Vec<([f64; 3], [f64; 3])>> {
        let v = self.vertices();
        let mut cumulative = Vec::with_capacity(self.triangles().len());
        let mut total = 0.0;
        for t in self.triangles() {
            let (a, b, c) = (v[t[0] as usize], v[t[1] as usize], v[t[2] as usize]);
            total += 0.5 * (b - a).cross(c - a).length();
            cumulative.push(total);
        }
        let mut rng = Pcg64::seed_from_u64(seed);
        (0..n)
            .map(|k| {
                if k.is_multiple_of(4096) {
                    check()?;
                }
                let target = rng.random::<f64>() * total;
                let index = cumulative.partition_point(|&c| c <= target).min(cumulative.len() - 1);
                let t = self.triangles()[index];
                let (a, b, c) = (v[t[0] as usize], v[t[1] as usize], v[t[2] as usize]);
                // Uniform in the triangle: reflect the unit square's upper half.
                let (mut r1, mut r2) = (rng.random::<f64>(), rng.random::<f64>());
                if r1 + r2 > 1.0 {
                    r1 = 1.0 - r1;
                    r2 = 1.0 - r2;
                }
                let p = a + (b - a) * r1 + (c - a) * r2;
                Ok((p.to_array(), self.inward_normal(index as u32)))
            })
            .collect()
    }
}
