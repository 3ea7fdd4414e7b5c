//! Seed 003 section 5.1 ("Motion Path Execution"): one cubic Bezier curve fitted by least
//! squares to all waypoints of a plan, split with De Casteljau's algorithm, re-fitted from the
//! split point with its first two control points fixed, and the remaining duration rescaled.
//!
//! - eq. (2): B(t, C) = c0 (1-t)^3 + 3 c1 t (1-t)^2 + 3 c2 t^2 (1-t) + c3 t^3.
//! - eq. (3): d_i = sum_{j<=i} |P_j - P_{j-1}|, d_0 = 0.
//! - eq. (1): the seed prints the per-segment fraction |d_i - d_{i-1}| / d_n; the parameter that
//!   runs from 0 to 1 along the path is the cumulative one, t_i = d_i / d_n (seed README's
//!   misprint note), which graspy uses.
//! - eq. (4): E(C) = sum_i |p_i - B(t_i, C)|^2, minimised through its normal equations.
//! - eq. (5): o_i = o_{i-1} |d_*be(1)| / |d_be(1)|: the remaining duration scaled by the ratio of
//!   the re-planned curve's length to the remaining old curve's (the seed's d_b(1) is be's).

use nalgebra::{Matrix2, Matrix4, Vector2, Vector4};

pub type P3 = [f64; 3];

/// The four control points c0..c3.
pub type Control = [P3; 4];

fn sub(a: P3, b: P3) -> P3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn norm(a: P3) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

fn lerp(a: P3, b: P3, t: f64) -> P3 {
    [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2])]
}

/// The Bernstein basis of eq. (2) at t.
pub fn basis(t: f64) -> [f64; 4] {
    let s = 1.0 - t;
    [s * s * s, 3.0 * t * s * s, 3.0 * t * t * s, t * t * t]
}

/// B(t, C), eq. (2).
pub fn eval(c: &Control, t: f64) -> P3 {
    let b = basis(t);
    let mut p = [0.0; 3];
    for (k, ck) in c.iter().enumerate() {
        for d in 0..3 {
            p[d] += b[k] * ck[d];
        }
    }
    p
}

/// B'(t, C).
pub fn derivative(c: &Control, t: f64) -> P3 {
    let s = 1.0 - t;
    let w = [-3.0 * s * s, 3.0 * s * s - 6.0 * t * s, 6.0 * t * s - 3.0 * t * t, 3.0 * t * t];
    let mut p = [0.0; 3];
    for (k, ck) in c.iter().enumerate() {
        for d in 0..3 {
            p[d] += w[k] * ck[d];
        }
    }
    p
}

/// The cumulative chord-length parameters t_i = d_i / d_n (eqs. 1 and 3). Coincident
/// waypoints get equal parameters; a path of zero length is spread evenly.
pub fn chord_parameters(points: &[P3]) -> Vec<f64> {
    let mut d = Vec::with_capacity(points.len());
    let mut s = 0.0;
    for (i, p) in points.iter().enumerate() {
        if i > 0 {
            s += norm(sub(*p, points[i - 1]));
        }
        d.push(s);
    }
    if s > 0.0 {
        d.iter().map(|x| x / s).collect()
    } else {
        let n = points.len().max(2) - 1;
        (0..points.len()).map(|i| i as f64 / n as f64).collect()
    }
}

/// Why a fit has no unique answer.
#[derive(Debug, Clone, PartialEq)]
pub enum FitError {
    /// Fewer distinct parameters than unknown control points.
    TooFewPoints { needed: usize, got: usize },
}

impl std::fmt::Display for FitError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FitError::TooFewPoints { needed, got } => {
                write!(f, "a cubic Bezier fit needs at least {needed} waypoints at distinct positions along the path, got {got}")
            }
        }
    }
}

fn distinct(ts: &[f64]) -> usize {
    let mut v: Vec<f64> = ts.to_vec();
    v.sort_by(f64::total_cmp);
    v.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    v.len()
}

/// The control points minimising eq. (4) for waypoints `points` at parameters `ts`: the normal
/// equations (B^T B) C = B^T P, B the n x 4 Bernstein matrix.
pub fn fit_with(points: &[P3], ts: &[f64]) -> Result<Control, FitError> {
    if distinct(ts) < 4 {
        return Err(FitError::TooFewPoints { needed: 4, got: distinct(ts) });
    }
    let mut m = Matrix4::zeros();
    let mut rhs = [Vector4::zeros(); 3];
    for (p, &t) in points.iter().zip(ts) {
        let b = Vector4::from(basis(t));
        m += b * b.transpose();
        for d in 0..3 {
            rhs[d] += b * p[d];
        }
    }
    let lu = m.lu();
    let mut c = [[0.0; 3]; 4];
    for d in 0..3 {
        let x = lu.solve(&rhs[d]).ok_or(FitError::TooFewPoints { needed: 4, got: distinct(ts) })?;
        for k in 0..4 {
            c[k][d] = x[k];
        }
    }
    Ok(c)
}

/// eq. (4)'s fit with the chord-length parameters of eq. (1). A path of 2 or 3 distinct
/// waypoints (a plan one or two cells long) has too few points to fix four control points; it
/// is first resampled to 8 points evenly along its polyline, so that the fit is the polyline's
/// best cubic.
pub fn fit(points: &[P3]) -> Result<Control, FitError> {
    let ts = chord_parameters(points);
    let n = distinct(&ts);
    if (2..4).contains(&n) {
        let dense: Vec<P3> = (0..8).map(|k| along_polyline(points, &ts, k as f64 / 7.0)).collect();
        return fit_with(&dense, &chord_parameters(&dense));
    }
    fit_with(points, &ts)
}

/// The point at chord parameter `t` of the polyline through `points` (parameters `ts`).
fn along_polyline(points: &[P3], ts: &[f64], t: f64) -> P3 {
    let k = ts.partition_point(|&x| x <= t).clamp(1, points.len() - 1);
    let (t0, t1) = (ts[k - 1], ts[k]);
    let f = if t1 > t0 { ((t - t0) / (t1 - t0)).clamp(0.0, 1.0) } else { 0.0 };
    lerp(points[k - 1], points[k], f)
}

/// The fit with c0 and c1 fixed (re-planning from a split point keeps the velocity continuous):
/// the least-squares c2, c3 of sum_i |p_i - B(t_i)|^2.
pub fn fit_fixed_start(points: &[P3], c0: P3, c1: P3) -> Result<Control, FitError> {
    let ts = chord_parameters(points);
    // The point at t = 0 does not involve c2 and c3: two more are needed to fix them.
    if distinct(&ts) < 3 {
        return Err(FitError::TooFewPoints { needed: 3, got: distinct(&ts) });
    }
    let mut m = Matrix2::zeros();
    let mut rhs = [Vector2::zeros(); 3];
    for (p, &t) in points.iter().zip(&ts) {
        let b = basis(t);
        let free = Vector2::new(b[2], b[3]);
        m += free * free.transpose();
        for d in 0..3 {
            let residual = p[d] - b[0] * c0[d] - b[1] * c1[d];
            rhs[d] += free * residual;
        }
    }
    let lu = m.lu();
    let mut c = [c0, c1, [0.0; 3], [0.0; 3]];
    for d in 0..3 {
        let x = lu.solve(&rhs[d]).ok_or(FitError::TooFewPoints { needed: 3, got: distinct(&ts) })?;
        c[2][d] = x[0];
        c[3][d] = x[1];
    }
    Ok(c)
}

/// De Casteljau's split at t*: the curve on [0, t*] and on [t*, 1], each as its own cubic.
pub fn split(c: &Control, t: f64) -> (Control, Control) {
    let p01 = lerp(c[0], c[1], t);
    let p12 = lerp(c[1], c[2], t);
    let p23 = lerp(c[2], c[3], t);
    let p012 = lerp(p01, p12, t);
    let p123 = lerp(p12, p23, t);
    let mid = lerp(p012, p123, t);
    ([c[0], p01, p012, mid], [mid, p123, p23, c[3]])
}

/// The curve's length, by 8-point Gauss-Legendre quadrature of |B'(t)| on 32 sub-intervals.
pub fn length(c: &Control) -> f64 {
    const X: [f64; 4] = [0.183_434_642_495_649_8, 0.525_532_409_916_329, 0.796_666_477_413_626_7, 0.960_289_856_497_536_3];
    const W: [f64; 4] = [0.362_683_783_378_362, 0.313_706_645_877_887_3, 0.222_381_034_453_374_5, 0.101_228_536_290_376_3];
    let parts = 32;
    let h = 1.0 / parts as f64;
    let mut total = 0.0;
    for k in 0..parts {
        let mid = (k as f64 + 0.5) * h;
        for (x, w) in X.iter().zip(W) {
            for sign in [-1.0, 1.0] {
                total += w * norm(derivative(c, mid + sign * x * 0.5 * h));
            }
        }
    }
    total * 0.5 * h
}

/// eq. (5): the remaining duration after re-planning.
pub fn updated_duration(previous_remaining: f64, old_remaining: &Control, replanned: &Control) -> f64 {
    let old = length(old_remaining);
    if old > 0.0 {
        previous_remaining * length(replanned) / old
    } else {
        previous_remaining
    }
}

/// The parameter t of `c` at which the arc length from its start is `fraction` of the whole,
/// by bisection on the cumulative length (for sampling a curve at constant speed).
pub fn parameter_at_length(c: &Control, fraction: f64) -> f64 {
    let total = length(c);
    let target = fraction.clamp(0.0, 1.0) * total;
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..50 {
        let mid = 0.5 * (lo + hi);
        let (left, _) = split(c, mid);
        if length(&left) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_reproduces_a_cubic_sampled_at_its_chord_parameters() {
        let c: Control = [[0.0, 0.0, 0.0], [1.0, 2.0, 0.0], [3.0, 2.0, 1.0], [4.0, 0.0, 0.0]];
        let ts: Vec<f64> = (0..20).map(|i| i as f64 / 19.0).collect();
        let pts: Vec<P3> = ts.iter().map(|&t| eval(&c, t)).collect();
        let fitted = fit_with(&pts, &ts).unwrap();
        for k in 0..4 {
            for d in 0..3 {
                assert!((fitted[k][d] - c[k][d]).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn split_halves_reproduce_the_curve() {
        let c: Control = [[0.0, 0.0, 0.0], [1.0, 2.0, 0.5], [3.0, -1.0, 1.0], [4.0, 0.0, 0.0]];
        let (a, b) = split(&c, 0.3);
        for k in 0..=10 {
            let u = k as f64 / 10.0;
            let pa = eval(&a, u);
            let pb = eval(&b, u);
            let qa = eval(&c, 0.3 * u);
            let qb = eval(&c, 0.3 + 0.7 * u);
            for d in 0..3 {
                assert!((pa[d] - qa[d]).abs() < 1e-12 && (pb[d] - qb[d]).abs() < 1e-12);
            }
        }
        assert!((length(&a) + length(&b) - length(&c)).abs() < 1e-9);
    }

    #[test]
    fn straight_line_length() {
        let c: Control = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0], [3.0, 0.0, 0.0]];
        assert!((length(&c) - 3.0).abs() < 1e-12);
    }
}
