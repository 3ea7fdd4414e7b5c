//! Seed 001's contact point selection model (CoPS): the penalty of every ordered pair of
//! contour points as a thumb and index-finger grasp on a planar object,
//!
//! ```text
//! p = f_gamma(gamma) + f_alpha(alpha) + f_tau(tau) + f_lambda(lambda)     (seed 001, eq. 1)
//! ```
//!
//! with f(x) = a x^b and the parameters of eqs. (11) and (12):
//! f_gamma = gamma^2, f_alpha = 1.77 |alpha|^1.76 clockwise and 0.78 |alpha|^1.9
//! counter-clockwise, f_tau = 5.52e3 tau^1.82, f_lambda = 4.87 lambda. Angles in radians,
//! tau in kg m, lambda in m.
//!
//! The terms (graspy's reading of the seed, docs/cops.md):
//! - gamma: the angle between the thumb's inward normal and the thumb->index axis plus the angle
//!   between the index finger's inward normal and the index->thumb axis (0 for a perfect
//!   force-closure pinch).
//! - alpha: the signed angle of the thumb->index axis minus the natural grasp angle, wrapped to
//!   (-pi, pi]; negative is clockwise seen from above.
//! - tau: the object's mass times the distance from its barycenter to the grasp line.
//! - lambda: the distance from the hand's start point to the midpoint of the two contacts (the
//!   seed does not define it further: this is graspy's choice).

pub mod contour;

use std::f64::consts::PI;

use rayon::prelude::*;
use wide::f64x4;

use crate::simd::{self, kernel_width, F64Lanes, KernelWidth};

use contour::P2;

/// One rule's penalty f(x) = weight * |x|^exponent.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PowerLaw {
    pub weight: f64,
    pub exponent: f64,
}

impl PowerLaw {
    #[inline]
    fn eval(self, x: f64) -> f64 {
        let x = x.abs();
        // Integer exponents are exact (gamma^2, 4.87 lambda); the rest go through powf.
        if self.exponent == 1.0 {
            self.weight * x
        } else if self.exponent == 2.0 {
            self.weight * x * x
        } else if x == 0.0 {
            0.0
        } else {
            self.weight * x.powf(self.exponent)
        }
    }
}

/// The rules and their penalty functions; `None` switches a rule off (seed 001 Fig. 4, 6).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Rules {
    pub gamma: Option<PowerLaw>,
    /// Clockwise (negative alpha) and counter-clockwise deviations from the NGA.
    pub alpha: Option<(PowerLaw, PowerLaw)>,
    pub tau: Option<PowerLaw>,
    pub lambda: Option<PowerLaw>,
}

/// The rules as JSON: `{"gamma": {"weight": 1, "exponent": 2} | null, "alpha": {"clockwise":
/// {...}, "counter_clockwise": {...}} | null, "tau": ... | null, "lambda": ... | null}`; a key
/// left out keeps its default (seed 001's), null switches the rule off.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct RulesSpec {
    #[serde(default, deserialize_with = "some_or_null")]
    gamma: Option<Option<PowerLaw>>,
    #[serde(default, deserialize_with = "some_or_null")]
    alpha: Option<Option<AlphaSpec>>,
    #[serde(default, deserialize_with = "some_or_null")]
    tau: Option<Option<PowerLaw>>,
    #[serde(default, deserialize_with = "some_or_null")]
    lambda: Option<Option<PowerLaw>>,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct AlphaSpec {
    clockwise: PowerLaw,
    counter_clockwise: PowerLaw,
}

/// A present key is Some(value or None for null); an absent key stays None via `default`.
fn some_or_null<'de, D: serde::Deserializer<'de>, T: serde::Deserialize<'de>>(d: D) -> std::result::Result<Option<Option<T>>, D::Error> {
    <Option<T> as serde::Deserialize>::deserialize(d).map(Some)
}

impl Rules {
    /// Rules from their description as an object (see `RulesSpec`: a Python dict, parsed
    /// JSON), checked: weights finite and >= 0, exponents finite and > 0. An unknown key or a
    /// value of the wrong type is an error naming the key.
    pub fn from_value(value: serde_json::Value) -> crate::Result<Rules> {
        let spec: RulesSpec = crate::error::options_from_value("rules", value)?;
        let d = Rules::default();
        let rules = Rules {
            gamma: spec.gamma.unwrap_or(d.gamma),
            alpha: spec.alpha.map(|a| a.map(|a| (a.clockwise, a.counter_clockwise))).unwrap_or(d.alpha),
            tau: spec.tau.unwrap_or(d.tau),
            lambda: spec.lambda.unwrap_or(d.lambda),
        };
        let mut laws: Vec<(&str, PowerLaw)> = Vec::new();
        laws.extend(rules.gamma.map(|f| ("gamma", f)));
        laws.extend(rules.alpha.map(|f| ("alpha (clockwise)", f.0)));
        laws.extend(rules.alpha.map(|f| ("alpha (counter-clockwise)", f.1)));
        laws.extend(rules.tau.map(|f| ("tau", f)));
        laws.extend(rules.lambda.map(|f| ("lambda", f)));
        for (name, f) in laws {
            if !(f.weight.is_finite() && f.weight >= 0.0) {
                return Err(crate::Error::InvalidArgument(format!("the {name} rule's weight must be finite and >= 0, got {}", f.weight)));
            }
            if !(f.exponent.is_finite() && f.exponent > 0.0) {
                return Err(crate::Error::InvalidArgument(format!(
                    "the {name} rule's exponent must be finite and > 0, got {}",
                    f.exponent
                )));
            }
        }
        Ok(rules)
    }
}

impl Rules {
    /// The rules as [`Rules::from_value`] reads them (every key, null for a rule switched off).
    pub fn to_value(&self) -> serde_json::Value {
        serde_json::json!({
            "gamma": self.gamma,
            "alpha": self.alpha.map(|(cw, ccw)| serde_json::json!({"clockwise": cw, "counter_clockwise": ccw})),
            "tau": self.tau,
            "lambda": self.lambda,
        })
    }
}

/// Seed 001 eq. (11): clockwise deviation from the NGA.
pub const ALPHA_CLOCKWISE: PowerLaw = PowerLaw { weight: 1.77, exponent: 1.76 };
/// Seed 001 eq. (12): counter-clockwise deviation from the NGA.
pub const ALPHA_COUNTER_CLOCKWISE: PowerLaw = PowerLaw { weight: 0.78, exponent: 1.9 };
/// The reduced model of seed 001 Fig. 6 fits one NGA penalty to both directions; the seed does
/// not print that fit. graspy's choice: the mean of the two directions' weights and exponents.
pub const ALPHA_SYMMETRIC: PowerLaw = PowerLaw { weight: 0.5 * (1.77 + 0.78), exponent: 0.5 * (1.76 + 1.9) };
/// Seed 001: f_gamma is the reference, weight 1 and power 2.
pub const GAMMA: PowerLaw = PowerLaw { weight: 1.0, exponent: 2.0 };
/// Seed 001 eqs. (11), (12): f_tau = 5.52e3 tau^1.82.
pub const TAU: PowerLaw = PowerLaw { weight: 5.52e3, exponent: 1.82 };
/// Seed 001 eqs. (9), (11), (12): f_lambda = 4.87 lambda.
pub const LAMBDA: PowerLaw = PowerLaw { weight: 4.87, exponent: 1.0 };

impl Default for Rules {
    fn default() -> Self {
        Rules { gamma: Some(GAMMA), alpha: Some((ALPHA_CLOCKWISE, ALPHA_COUNTER_CLOCKWISE)), tau: Some(TAU), lambda: Some(LAMBDA) }
    }
}

/// The grasper and the object: natural grasp angle (rad, counter-clockwise from +x seen from
/// above), object mass (kg), barycenter and the hand's start point (m, in the contour's plane).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Setup {
    pub nga: f64,
    pub mass: f64,
    pub barycenter: P2,
    pub start: P2,
}

/// A contour ready for the map: points counter-clockwise, inward unit normals, and each normal's
/// angle.
#[derive(Debug, Clone)]
pub struct Contour {
    pub points: Vec<P2>,
    pub normals: Vec<P2>,
    angles: Vec<f64>,
}

impl Contour {
    pub fn new(points: Vec<P2>, normals: Vec<P2>) -> Contour {
        let angles = normals.iter().map(|n| n[1].atan2(n[0])).collect();
        Contour { points, normals, angles }
    }

    pub fn len(&self) -> usize {
        self.points.len()
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }
}

/// `x` wrapped to (-pi, pi].
#[inline]
pub fn wrap(x: f64) -> f64 {
    let y = x - 2.0 * PI * ((x + PI) / (2.0 * PI)).floor();
    // floor puts x = pi at -pi; the interval is closed at +pi.
    if y == -PI {
        PI
    } else {
        y
    }
}

/// The four deviations of one grasp (thumb at contour point i, index finger at j).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Terms {
    pub gamma: f64,
    pub alpha: f64,
    pub tau: f64,
    pub lambda: f64,
}

/// The penalties of one grasp, rule by rule (0 for a rule switched off), and their sum.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Penalties {
    pub gamma: f64,
    pub alpha: f64,
    pub tau: f64,
    pub lambda: f64,
    pub total: f64,
}

/// The deviations of the grasp with the thumb at `i` and the index finger at `j` (i != j).
pub fn terms(c: &Contour, s: &Setup, i: usize, j: usize) -> Terms {
    let (t, x) = (c.points[i], c.points[j]);
    let d = [x[0] - t[0], x[1] - t[1]];
    // The same SIMD atan2 and wrap as the map's kernel, lane 0, so that an axis within rounding
    // of the NGA's opposite falls on the same alpha branch here as in the map.
    let one = |v: f64x4| v.to_array()[0];
    let axis = one(atan2_n([f64x4::splat(d[1])], [f64x4::splat(d[0])])[0]);
    let wrap1 = |x: f64| one(wrap_lanes(f64x4::splat(x)));
    let gamma = wrap1(axis - c.angles[i]).abs() + wrap1(axis + PI - c.angles[j]).abs();
    let alpha = wrap1(axis - s.nga);
    let b = [s.barycenter[0] - t[0], s.barycenter[1] - t[1]];
    let tau = s.mass * (d[0] * b[1] - d[1] * b[0]).abs() / d[0].hypot(d[1]);
    let lambda = (0.5 * (t[0] + x[0]) - s.start[0]).hypot(0.5 * (t[1] + x[1]) - s.start[1]);
    Terms { gamma, alpha, tau, lambda }
}

/// The penalty of deviations `t` under `rules` (seed 001 eqs. 1, 11, 12).
pub fn penalties(t: &Terms, rules: &Rules) -> Penalties {
    let gamma = rules.gamma.map_or(0.0, |f| f.eval(t.gamma));
    let alpha = rules.alpha.map_or(0.0, |(cw, ccw)| if t.alpha < 0.0 { cw.eval(t.alpha) } else { ccw.eval(t.alpha) });
    let tau = rules.tau.map_or(0.0, |f| f.eval(t.tau));
    let lambda = rules.lambda.map_or(0.0, |f| f.eval(t.lambda));
    Penalties { gamma, alpha, tau, lambda, total: gamma + alpha + tau + lambda }
}

/// The N x N penalty map, row-major: `map[i * n + j]` for the thumb at point i and the index
/// finger at point j; +inf on the diagonal. Memory: the map and O(N).
///
/// gamma, tau and lambda do not change when thumb and finger swap (the axis only turns by pi),
/// so each unordered pair i < j is computed once, by the task of row i, which writes both
/// (i, j) and (j, i). Rows in parallel; in each, 8 pairs per step in two vectors of four
/// lanes (AVX2), or 16 in two of eight on a CPU with AVX-512 ([`kernel_width`]), through this
/// module's atan2 and power (a few ulp, tested against std's). Both widths give the same bits.
pub fn penalty_map(c: &Contour, s: &Setup, rules: &Rules) -> Vec<f64> {
    try_penalty_map(c, s, rules).expect("memory for the penalty map")
}

/// [`penalty_map`], with an input error instead of an abort when the N x N map does not fit in
/// memory (a `--points` far too large).
pub fn try_penalty_map(c: &Contour, s: &Setup, rules: &Rules) -> crate::Result<Vec<f64>> {
    try_penalty_map_with(c, s, rules, kernel_width())
}

/// [`try_penalty_map`] with a given kernel width (to compare the two; a width this CPU does
/// not have is an error).
pub fn try_penalty_map_with(c: &Contour, s: &Setup, rules: &Rules, width: KernelWidth) -> crate::Result<Vec<f64>> {
    if width == KernelWidth::Avx512 && !simd::avx512_available() {
        return Err(crate::Error::InvalidArgument("this CPU has no AVX-512 for the eight-lane CoPS kernel".into()));
    }
    let n = c.len();
    let entries = n.checked_mul(n).ok_or_else(|| crate::Error::InvalidArgument(format!("a {n} x {n} penalty map is too large")))?;
    let mut map: Vec<f64> = Vec::new();
    map.try_reserve_exact(entries).map_err(|_| {
        crate::Error::InvalidArgument(format!(
            "a {n} x {n} penalty map needs {:.1} GiB, more than this machine can give; use fewer --points",
            entries as f64 * 8.0 / (1u64 << 30) as f64
        ))
    })?;
    // Not zero-filled: every one of the n^2 entries is written exactly once below (the tasks
    // cover the diagonal and both triangles), so a fill would only add a serial pass over the
    // whole map.
    let base = RawMap(map.as_mut_ptr());
    let kernel = Kernel::new(s, rules);
    let columns = Columns::new(c);
    let wide = width == KernelWidth::Avx512;
    // Checked per row (n pairs, microseconds); a cancelled map leaves rows unwritten, so the
    // outcome of this very loop, not the flag (which another scope may clear meanwhile),
    // decides whether the length may be set.
    let filled = (0..n).into_par_iter().try_for_each(|i| {
        crate::cancel::check()?;
        // SAFETY: task i writes only row i above the diagonal, column i below it and (i, i):
        // entries no other task writes; nothing is read from the map. The eight-lane kernel
        // runs only where the CPU has AVX-512.
        unsafe {
            *base.ptr().add(i * n + i) = f64::INFINITY;
            #[cfg(not(target_arch = "x86_64"))]
            let _ = wide;
            #[cfg(target_arch = "x86_64")]
            if wide {
                fill_row_avx512(&kernel, &columns, base, n, i);
                return Ok(());
            }
            fill_row::<f64x4>(&kernel, &columns, base, n, i);
        }
        Ok(())
    });
    if let Err(cancelled) = filled {
        // Giving a cancelled map's gigabytes back to the system took a fifth of a second at
        // 22,000 points; a thread of its own does it (or, when none can start, this one).
        let _ = std::thread::Builder::new().name("graspy-free".into()).spawn(move || drop(map));
        return Err(cancelled);
    }
    // SAFETY: the capacity is n^2 and every entry has been written (see above).
    unsafe { map.set_len(entries) };
    Ok(map)
}

/// Row i of the map above the diagonal and column i below it, `2 V::LANES` pairs per kernel
/// call.
///
/// # Safety
/// `map` holds n x n entries, and no other thread touches row i above the diagonal or column
/// i below it.
#[inline(always)]
unsafe fn fill_row<V: F64Lanes>(kernel: &Kernel, columns: &Columns, map: RawMap, n: usize, i: usize) {
    let ptr = map.ptr();
    let mut forward = [0.0; MAX_PAIRS_PER_CALL];
    let mut backward = [0.0; MAX_PAIRS_PER_CALL];
    let step = VECTORS_PER_CALL * V::LANES;
    let mut j = i + 1;
    while j < n {
        let lanes = (n - j).min(step);
        // The padded columns let a short tail load all lanes; only the real ones are stored.
        let (f, b) = kernel.eval::<V>(columns, i, j);
        for v in 0..VECTORS_PER_CALL {
            f[v].store(&mut forward[v * V::LANES..]);
            b[v].store(&mut backward[v * V::LANES..]);
        }
        for k in 0..lanes {
            unsafe {
                *ptr.add(i * n + j + k) = forward[k];
                *ptr.add((j + k) * n + i) = backward[k];
            }
        }
        j += lanes;
    }
}

/// [`fill_row`] with eight lanes in AVX-512 registers.
///
/// # Safety
/// As for [`fill_row`], and the CPU has AVX-512F and DQ ([`simd::avx512_available`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq")]
unsafe fn fill_row_avx512(kernel: &Kernel, columns: &Columns, map: RawMap, n: usize, i: usize) {
    unsafe { fill_row::<simd::F64x8>(kernel, columns, map, n, i) }
}

/// Vectors one kernel call evaluates: two, so that the two chains of atan2 and powers overlap
/// in the CPU (8 pairs with four lanes, 16 with eight).
const VECTORS_PER_CALL: usize = 2;

/// The most pairs one kernel call evaluates (eight lanes).
const MAX_PAIRS_PER_CALL: usize = VECTORS_PER_CALL * 8;

/// The contour as columns (x, y, normal angle), padded with copies of the last point so that
/// any [`MAX_PAIRS_PER_CALL`] consecutive points load as whole vectors.
struct Columns {
    x: Vec<f64>,
    y: Vec<f64>,
    angle: Vec<f64>,
}

impl Columns {
    fn new(c: &Contour) -> Columns {
        let pad = |v: Vec<f64>| -> Vec<f64> {
            let last = *v.last().unwrap_or(&0.0);
            let mut v = v;
            v.extend([last; MAX_PAIRS_PER_CALL - 1]);
            v
        };
        Columns {
            x: pad(c.points.iter().map(|p| p[0]).collect()),
            y: pad(c.points.iter().map(|p| p[1]).collect()),
            angle: pad(c.angles.clone()),
        }
    }
}

/// The penalty rules as SIMD constants (a switched-off rule has weight 0).
struct Kernel {
    gamma: Option<PowerLaw>,
    tau: Option<PowerLaw>,
    lambda: Option<PowerLaw>,
    alpha: Option<(PowerLaw, PowerLaw)>,
    nga: f64,
    mass: f64,
    barycenter: P2,
    start: P2,
}

#[inline(always)]
fn wrap_lanes<V: F64Lanes>(x: V) -> V {
    let two_pi = V::splat(2.0 * PI);
    let y = x - two_pi * ((x + V::splat(PI)) * V::splat(0.5 / PI)).floor();
    V::select(y.eq(V::splat(-PI)), V::splat(PI), y)
}

/// f(x) = weight |x|^exponent in all lanes (the power by [`pow_lanes`]).
#[inline(always)]
fn eval_lanes<V: F64Lanes>(f: PowerLaw, x: V) -> V {
    let x = x.abs();
    let w = V::splat(f.weight);
    if f.exponent == 1.0 {
        w * x
    } else if f.exponent == 2.0 {
        w * x * x
    } else {
        w * pow_lanes(x, V::splat(f.exponent))
    }
}

/// An array with entry n = `$e` for n < `$len` (default: `[V; N]`): the lockstep kernels' one
/// step on all their vectors. A loop in a macro, not a closure: the AVX-512 path needs every
/// operation inlined into its `#[target_feature]` function, and a closure is a function of its
/// own, compiled without those features, whose intrinsics then stay out-of-line calls.
macro_rules! each {
    ($init:expr; $len:expr, $n:ident => $e:expr) => {{
        let mut out = [$init; $len];
        for $n in 0..$len {
            out[$n] = $e;
        }
        out
    }};
    ($n:ident => $e:expr) => {
        each!(V::splat(0.0); N, $n => $e)
    };
}

/// x * a + b with constants a and b.
#[inline(always)]
fn fma_const<V: F64Lanes>(x: V, a: f64, b: f64) -> V {
    x.mul_add(V::splat(a), V::splat(b))
}

/// atan2(y, x) of N vectors in lockstep, for finite x and y, with std's results at the axes
/// and signed zeros (atan2(+-0, -0) = +-pi). `wide`'s atan2 takes three divisions and handles
/// infinities; this one reduces to the first octant, then to |z| <= tan(pi/8) (z = t or
/// (t - 1) / (t + 1) with t = min / max, one division), and sums atan(z) = z + z^3 P(z^2) with
/// P the degree-10 near-minimax (Chebyshev) fit of (atan(s) - s) / s^3 on that range, computed
/// with mpmath at 40 digits: under 1.1 ulp on the octant, a few ulp after the reflections
/// (test below, against std's atan2).
#[inline(always)]
fn atan2_n<V: F64Lanes, const N: usize>(y: [V; N], x: [V; N]) -> [V; N] {
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
    const P: [f64; 11] = [
        -0.3333333333333333,
        0.1999999999999552,
        -0.14285714284666542,
        0.11111111015256361,
        -0.09090904578123903,
        0.07692183190826087,
        -0.06664511447381948,
        0.0585814891280221,
        -0.0508544973794026,
        0.03923165829558719,
        -0.01917688711906226,
    ];
    const TAN_PI_8: f64 = std::f64::consts::SQRT_2 - 1.0; // tan(pi / 8), within an ulp
    let splat = V::splat;
    let ax = each!(n => x[n].abs());
    let ay = each!(n => y[n].abs());
    let hi = each!(n => ax[n].max(ay[n]));
    let lo = each!(n => ax[n].min(ay[n]));
    let no = splat(0.0).lt(splat(0.0));
    let mid = each!(no; N, n => lo[n].gt(splat(TAN_PI_8) * hi[n]));
    let num = each!(n => V::select(mid[n], lo[n] - hi[n], lo[n]));
    let den = each!(n => V::select(mid[n], lo[n] + hi[n], hi[n]));
    // x = y = 0: den = 0, and the angle is 0 before the reflections.
    let zero = splat(0.0);
    let z = each!(n => V::select(den[n].eq(zero), zero, num[n] / den[n]));
    let octant = each!(n => {
        let z = z[n];
        let z2 = z * z;
        let z4 = z2 * z2;
        let z8 = z4 * z4;
        let low = z4.mul_add(fma_const(z2, P[3], P[2]), fma_const(z2, P[1], P[0]));
        let high = z4.mul_add(fma_const(z2, P[7], P[6]), fma_const(z2, P[5], P[4]));
        let top = z4.mul_add(splat(P[10]), fma_const(z2, P[9], P[8]));
        let p = z8.mul_add(z8.mul_add(top, high), low);
        (z * z2).mul_add(p, z) + V::select(mid[n], splat(FRAC_PI_4), zero)
    });
    each!(n => {
        let r = V::select(ay[n].gt(ax[n]), splat(FRAC_PI_2) - octant[n], octant[n]);
        let r = V::select(x[n].sign_negative(), splat(PI) - r, r);
        V::select(y[n].sign_negative(), -r, r)
    })
}

/// x^b in every lane, for x >= 0 and finite and 0 < b <= 16 (the penalty laws' domain); see
/// [`pow_n`].
#[inline]
fn pow_lanes<V: F64Lanes>(x: V, b: V) -> V {
    pow_n([x], [b])[0]
}

/// N independent vectors of powers x^b, computed in lockstep so that their long
/// dependency chains overlap (the map needs three per vector of pairs; one at a time they were
/// latency-bound), for x >= 0 and finite and 0 < b <= 16 (the penalty laws' domain).
///
/// exp(b ln x), with both functions written for that domain only (`wide`'s general ln and exp
/// handle infinities, NaN and subnormals with a dozen selects each). ln is fdlibm's (`e_log.c`:
/// x = 2^e m with m in [sqrt(1/2), sqrt(2)), and ln(m) = 2 atanh(s), s = (m - 1) / (m + 1), by
/// its odd polynomial of degree 14, under 1 ulp); exp reduces y = k ln 2 + r with |r| <=
/// ln(2) / 2 and sums r's Taylor series to degree 13 (truncation below 1e-17 relative) by
/// Estrin's scheme (depth 4 instead of Horner's 13). Results below 2^-1022 (x^b < 2.2e-308,
/// including x = 0 and subnormal x) are 0, results above f64::MAX are +inf. Relative error, against std's powf (test below): at
/// most 4 + b |ln x| ulp, the second part from rounding ln x (as for any exp(b ln x); below
/// 1e-14 on the map's angles and distances).
#[inline(always)]
fn pow_n<V: F64Lanes, const N: usize>(x: [V; N], b: [V; N]) -> [V; N] {
    // fdlibm's constants (e_log.c), as their bit patterns. LN2_HI has 32 significant bits, so
    // k LN2_HI is exact.
    const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
    const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
    const LG: [f64; 7] = [
        f64::from_bits(0x3fe5_5555_5555_5593),
        f64::from_bits(0x3fd9_9999_9997_fa04),
        f64::from_bits(0x3fd2_4924_9422_9359),
        f64::from_bits(0x3fcc_71c5_1d8e_78af),
        f64::from_bits(0x3fc7_4664_96cb_03de),
        f64::from_bits(0x3fc3_9a09_d078_c69f),
        f64::from_bits(0x3fc2_f112_df3e_5244),
    ];
    /// 1 / i! for i = 0..=13.
    const C: [f64; 14] = [
        1.0,
        1.0,
        1.0 / 2.0,
        1.0 / 6.0,
        1.0 / 24.0,
        1.0 / 120.0,
        1.0 / 720.0,
        1.0 / 5_040.0,
        1.0 / 40_320.0,
        1.0 / 362_880.0,
        1.0 / 3_628_800.0,
        1.0 / 39_916_800.0,
        1.0 / 479_001_600.0,
        1.0 / 6_227_020_800.0,
    ];
    const TWO_52_PLUS_BIAS: f64 = 4_503_599_627_370_496.0 + 1023.0;
    let splat = V::splat;
    let one = splat(1.0);

    // x = 2^e m, m in [1, 2), then m in [sqrt(1/2), sqrt(2)).
    let m = each!(n => x[n].and_or_bits(0x000f_ffff_ffff_ffff, 0x3ff0_0000_0000_0000));
    // The biased exponent as a float: 2^52 + e_biased read back, minus 2^52 + 1023.
    let e = each!(n => x[n].exponent_bits_or(0x4330_0000_0000_0000) - splat(TWO_52_PLUS_BIAS));
    let no = splat(0.0).lt(splat(0.0));
    let high = each!(no; N, n => m[n].gt(splat(std::f64::consts::SQRT_2)));
    let m = each!(n => V::select(high[n], m[n] * splat(0.5), m[n]));
    let e = each!(n => V::select(high[n], e[n] + one, e[n]));
    let f = each!(n => m[n] - one);
    let s = each!(n => f[n] / (splat(2.0) + f[n]));
    let z = each!(n => s[n] * s[n]);
    let w = each!(n => z[n] * z[n]);
    let ln = each!(n => {
        let (z, w) = (z[n], w[n]);
        let t1 = w * w.mul_add(w.mul_add(splat(LG[5]), splat(LG[3])), splat(LG[1]));
        let t2 = z * w.mul_add(w.mul_add(w.mul_add(splat(LG[6]), splat(LG[4])), splat(LG[2])), splat(LG[0]));
        let half_f2 = splat(0.5) * f[n] * f[n];
        e[n] * splat(LN2_HI) - ((half_f2 - (s[n] * (half_f2 + t1 + t2) + e[n] * splat(LN2_LO))) - f[n])
    });

    // exp(y), y = k ln 2 + r.
    let y = each!(n => b[n] * ln[n]);
    let k = each!(n => (y[n] * splat(std::f64::consts::LOG2_E)).round());
    let r = each!(n => y[n] - k[n] * splat(LN2_HI) - k[n] * splat(LN2_LO));
    let p = each!(n => {
        let r = r[n];
        let r2 = r * r;
        let r4 = r2 * r2;
        let r8 = r4 * r4;
        let u0 = r2.mul_add(fma_const(r, C[3], C[2]), fma_const(r, C[1], C[0]));
        let u1 = r2.mul_add(fma_const(r, C[7], C[6]), fma_const(r, C[5], C[4]));
        let u2 = r2.mul_add(fma_const(r, C[11], C[10]), fma_const(r, C[9], C[8]));
        let u3 = fma_const(r, C[13], C[12]);
        r8.mul_add(r4.mul_add(u3, u2), r4.mul_add(u1, u0))
    });
    each!(n => {
        // 2^k from its bits: k + 1023 in the exponent field (k >= -1022 wherever it is kept).
        let scale = (k[n] + splat(TWO_52_PLUS_BIAS)).bits_shl52();
        let tiny = x[n].lt(splat(f64::MIN_POSITIVE)) | y[n].lt(splat(-1022.0 * std::f64::consts::LN_2));
        let huge = y[n].gt(splat(f64::MAX.ln()));
        V::select(huge, splat(f64::INFINITY), V::select(tiny, splat(0.0), p[n] * scale))
    })
}

impl Kernel {
    fn new(s: &Setup, rules: &Rules) -> Kernel {
        Kernel {
            gamma: rules.gamma,
            tau: rules.tau,
            lambda: rules.lambda,
            alpha: rules.alpha,
            nga: s.nga,
            mass: s.mass,
            barycenter: s.barycenter,
            start: s.start,
        }
    }

    /// Penalties of the grasps (thumb i, finger j + k) and (thumb j + k, finger i), for
    /// k < 2 V::LANES: (forward, backward), lane k of vector k / V::LANES.
    #[inline(always)]
    fn eval<V: F64Lanes>(&self, c: &Columns, i: usize, j: usize) -> ([V; VECTORS_PER_CALL], [V; VECTORS_PER_CALL]) {
        const B: usize = VECTORS_PER_CALL;
        let splat = V::splat;
        let (zero, one) = (splat(0.0), splat(1.0));
        let t = [c.x[i], c.y[i]];
        let (tx, ty) = (splat(t[0]), splat(t[1]));
        let gx = each!(zero; B, b => V::load(&c.x[j + V::LANES * b..]));
        let gy = each!(zero; B, b => V::load(&c.y[j + V::LANES * b..]));
        let dx = each!(zero; B, b => gx[b] - tx);
        let dy = each!(zero; B, b => gy[b] - ty);
        let axis = atan2_n(dy, dx);
        let mut shared = [zero; B];
        // tau's power and alpha's two (forward, backward) per vector go to pow_n together; a
        // rule that is off, or a tau law with an exponent of 1 or 2 (exact in eval_lanes), leaves
        // its slots at 0 * 1^1.
        let mut weight = [zero; 3 * B];
        let mut base = [one; 3 * B];
        let mut exponent = [one; 3 * B];
        for b in 0..B {
            if let Some(f) = self.gamma {
                let at_thumb = wrap_lanes(axis[b] - splat(c.angle[i])).abs();
                let at_finger = wrap_lanes(axis[b] + splat(PI) - V::load(&c.angle[j + V::LANES * b..])).abs();
                shared[b] = shared[b] + eval_lanes(f, at_thumb + at_finger);
            }
            if let Some(f) = self.lambda {
                let half = splat(0.5);
                let mx = half * (tx + gx[b]) - splat(self.start[0]);
                let my = half * (ty + gy[b]) - splat(self.start[1]);
                shared[b] = shared[b] + eval_lanes(f, (mx * mx + my * my).sqrt());
            }
            if let Some(f) = self.tau {
                let (bx, by) = (splat(self.barycenter[0] - t[0]), splat(self.barycenter[1] - t[1]));
                let arm = (dx[b] * by - dy[b] * bx).abs() / (dx[b] * dx[b] + dy[b] * dy[b]).sqrt();
                let torque = splat(self.mass) * arm;
                if f.exponent == 1.0 || f.exponent == 2.0 {
                    shared[b] = shared[b] + eval_lanes(f, torque);
                } else {
                    (weight[3 * b], base[3 * b], exponent[3 * b]) = (splat(f.weight), torque, splat(f.exponent));
                }
            }
            if let Some((cw, ccw)) = self.alpha {
                let nga = splat(self.nga);
                for (slot, a) in [(3 * b + 1, wrap_lanes(axis[b] - nga)), (3 * b + 2, wrap_lanes(axis[b] + splat(PI) - nga))] {
                    let clockwise = a.lt(zero);
                    weight[slot] = V::select(clockwise, splat(cw.weight), splat(ccw.weight));
                    exponent[slot] = V::select(clockwise, splat(cw.exponent), splat(ccw.exponent));
                    base[slot] = a.abs();
                }
            }
        }
        let power = pow_n(base, exponent);
        let shared = each!(zero; B, b => shared[b] + weight[3 * b] * power[3 * b]);
        (
            each!(zero; B, b => shared[b] + weight[3 * b + 1] * power[3 * b + 1]),
            each!(zero; B, b => shared[b] + weight[3 * b + 2] * power[3 * b + 2]),
        )
    }
}

/// The map's buffer, shared by the tasks of [`penalty_map`].
#[derive(Clone, Copy)]
struct RawMap(*mut f64);

// SAFETY: see penalty_map: the tasks touch disjoint entries.
unsafe impl Send for RawMap {}
unsafe impl Sync for RawMap {}

impl RawMap {
    /// The pointer (a method, so that closures capture the whole Sync wrapper).
    fn ptr(self) -> *mut f64 {
        self.0
    }
}

/// A contour ready for the model, and what preparing it found.
#[derive(Debug, Clone)]
pub struct Prepared {
    pub contour: Contour,
    /// Signed area before orienting (negative: it was given clockwise and was reversed), m^2.
    pub area: f64,
    pub barycenter: P2,
    pub reversed: bool,
    pub perimeter: f64,
}

/// Checks a closed contour (simple, non-zero area), orients it counter-clockwise, resamples it
/// to `count` points by arc length from its first point (`count` 0 keeps the points), and gives
/// inward normals: `normals` when given (with `count` 0 only; they are normalised and checked to
/// point inside), otherwise from the neighbouring points.
pub fn prepare(points: &[P2], count: usize, normals: Option<&[P2]>) -> std::result::Result<Prepared, String> {
    contour::check_simple(points)?;
    if count == 1 || count == 2 {
        return Err(format!("a contour needs at least 3 points, got --points {count}"));
    }
    let (area, barycenter) = contour::area_centroid(points);
    let reversed = area < 0.0;
    let mut pts: Vec<P2> = points.to_vec();
    let mut given: Option<Vec<P2>> = normals.map(|n| n.to_vec());
    if let Some(n) = &given {
        if n.len() != points.len() {
            return Err(format!("{} normals for {} points", n.len(), points.len()));
        }
        if count != 0 {
            return Err("normals can only be given with the points kept as they are (--points 0)".into());
        }
    }
    if reversed {
        // Reversed in place, keeping the first point first.
        pts[1..].reverse();
        if let Some(n) = &mut given {
            n[1..].reverse();
        }
    }
    // Resampled points get smooth-shaded normals with creases at corners
    // (`contour::normals_on_edges`); kept points (count 0) are the polygon's own vertices and
    // get the bisector of their two edges.
    let (pts, edge_normals) = if count == 0 {
        (pts, None)
    } else {
        let on_edges = contour::resample_on_edges(&pts, count);
        let normals = contour::normals_on_edges(&pts, &on_edges);
        (on_edges.into_iter().map(|(p, _)| p).collect(), Some(normals))
    };
    let normals = match given {
        Some(n) => {
            let mut out = Vec::with_capacity(n.len());
            let guess = contour::normals_from_neighbours(&pts);
            for (k, (v, g)) in n.iter().zip(&guess).enumerate() {
                let l = v[0].hypot(v[1]);
                if !(l.is_finite() && l > 0.0) {
                    return Err(format!("normal {k} is zero or not finite"));
                }
                let u = [v[0] / l, v[1] / l];
                if u[0] * g[0] + u[1] * g[1] <= 0.0 {
                    return Err(format!("normal {k} points out of the contour (normals must point inside)"));
                }
                out.push(u);
            }
            out
        }
        None => edge_normals.unwrap_or_else(|| contour::normals_from_neighbours(&pts)),
    };
    let perimeter = contour::perimeter(&pts);
    Ok(Prepared { contour: Contour::new(pts, normals), area: area.abs(), barycenter, reversed, perimeter })
}

/// A mesh's cross-section for the model: the plane parallel to the support plane at a fraction
/// of the object's height, in the plane's basis.
#[derive(Debug, Clone)]
pub struct MeshSection {
    /// The outer loop, counter-clockwise seen from above.
    pub points: Vec<P2>,
    /// How many loops the cut found: the outer one and the holes inside it (dropped).
    pub loops: usize,
    /// The plane's basis and normal, and the heights (along the normal) of the support plane,
    /// the cut and the object's top.
    pub u: [f64; 3],
    pub w: [f64; 3],
    pub normal: [f64; 3],
    pub base: f64,
    pub cut: f64,
    pub top: f64,
    /// The fraction of the height the cut is at.
    pub fraction: f64,
    /// Why the cut at mid-height was not used, when [`grasp_section`] cut elsewhere.
    pub recut: Option<String>,
}

/// The heights [`grasp_section`] tries, as fractions of the object's height: mid-height first,
/// then alternately below and above it, never nearer the support or the top than a fifth.
pub const SECTION_FRACTIONS: [f64; 7] = [0.5, 0.4, 0.6, 0.3, 0.7, 0.2, 0.8];

/// The least share of its convex hull's area a section's outer loop may enclose. A plate's
/// well wall cut along its length gives one thin zig-zag loop 1.08 m long that encloses 2 % of
/// its hull (the YCB plate at mid-height); a star or an L-shaped slab encloses 40 to 75 %, a
/// horseshoe's outline about a quarter.
pub const MIN_SECTION_SOLIDITY: f64 = 0.2;

/// Whether `p` lies inside the closed polygon (even-odd rule).
fn inside_polygon(polygon: &[P2], p: P2) -> bool {
    let n = polygon.len();
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (polygon[i], polygon[(i + 1) % n]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// Why the loops of a cut are not one simple closed loop around the object (the model's
/// contour), or the index of the outer loop: the largest by area, simple, enclosing every other
/// loop (holes, such as a ring's inner wall), and at least [`MIN_SECTION_SOLIDITY`] of its
/// convex hull.
pub fn section_outer_loop(loops: &[Vec<P2>], size: f64) -> std::result::Result<usize, String> {
    let areas: Vec<f64> = loops.iter().map(|l| if l.len() < 3 { 0.0 } else { contour::area_centroid(l).0.abs() }).collect();
    let Some(outer) = (0..loops.len()).max_by(|&a, &b| areas[a].total_cmp(&areas[b])) else {
        return Err("it is empty".into());
    };
    let points = contour::drop_repeats(loops[outer].clone(), 1e-12 * size.max(f64::MIN_POSITIVE));
    if let Err(problem) = contour::check_simple(&points) {
        return Err(format!("its largest loop is not a simple polygon: {problem}"));
    }
    let outside = (0..loops.len()).filter(|&k| k != outer && !loops[k].first().is_some_and(|&p| inside_polygon(&points, p))).count();
    if outside > 0 {
        return Err(format!("it falls into {} separate pieces", outside + 1));
    }
    let hull = crate::hull::convex_hull_2d(&points);
    let hull_area = if hull.len() < 3 { 0.0 } else { contour::area_centroid(&hull).0.abs() };
    if areas[outer] < MIN_SECTION_SOLIDITY * hull_area {
        return Err(format!(
            "its largest loop, {:.3} m long, encloses only {:.0} % of its convex hull (a thin wall cut along its length)",
            contour::perimeter(&points),
            100.0 * areas[outer] / hull_area
        ));
    }
    Ok(outer)
}

/// The cross-section of `mesh` by the plane with unit normal `normal` at `fraction` of the
/// object's height above its lowest point: its outer loop ([`section_outer_loop`]), starting
/// (the contour's origin O) where the ray from its barycenter along +u leaves it. An error names
/// a cut that is not one simple closed loop around the object.
pub fn mesh_section(mesh: &crate::Mesh, normal: [f64; 3], fraction: f64) -> crate::Result<MeshSection> {
    section_at(mesh, normal, fraction)?.map_err(|problem| {
        crate::Error::InvalidArgument(format!(
            "{}: the cross-section at {:.0} % of the height is not one simple closed loop around the object: {problem}",
            mesh.source.display(),
            100.0 * fraction
        ))
    })
}

/// The model's section of `mesh`: at mid-height, or when that cut is not one simple closed loop
/// around the object, at the first of [`SECTION_FRACTIONS`] that is (with the reason in
/// `recut`). An error when none is: graspy does not pick a contour it cannot stand behind.
pub fn grasp_section(mesh: &crate::Mesh, normal: [f64; 3]) -> crate::Result<MeshSection> {
    let mut first: Option<String> = None;
    for fraction in SECTION_FRACTIONS {
        match section_at(mesh, normal, fraction)? {
            Ok(mut section) => {
                section.recut = first;
                return Ok(section);
            }
            Err(problem) => {
                first.get_or_insert(problem);
            }
        }
    }
    Err(crate::Error::InvalidArgument(format!(
        "{}: no cross-section between 20 % and 80 % of the height is one simple closed loop around the object \
         (at mid-height {}); cut the contour yourself and pass it as a contour file (docs/cops.md)",
        mesh.source.display(),
        first.unwrap_or_default()
    )))
}

type SectionAt = std::result::Result<MeshSection, String>;

fn section_at(mesh: &crate::Mesh, normal: [f64; 3], fraction: f64) -> crate::Result<SectionAt> {
    let n = crate::mesh::Vector::from_array(normal).normalize();
    let (u, w) = crate::support::plane_basis(n);
    let heights: Vec<f64> = mesh.vertices().iter().map(|v| v.dot(n)).collect();
    let base = heights.iter().copied().fold(f64::INFINITY, f64::min);
    let top = heights.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let cut = base + fraction * (top - base);
    let loops = contour::slice_mesh(mesh, n, cut, (u, w))?;
    let count = loops.len();
    let reach = loops.iter().flatten().map(|p| p[0].abs().max(p[1].abs())).fold(0.0, f64::max);
    let size = (top - base).max(reach);
    let outer = match section_outer_loop(&loops, size) {
        Ok(k) => k,
        Err(problem) => return Ok(Err(problem)),
    };
    let mut outer = contour::drop_repeats(loops[outer].clone(), 1e-12 * size.max(f64::MIN_POSITIVE));
    let (area, centre) = contour::area_centroid(&outer);
    if area < 0.0 {
        outer.reverse();
    }
    // Start at the crossing of the +u ray from the barycenter (the rightmost point near it).
    let start = (0..outer.len())
        .filter(|&k| outer[k][0] >= centre[0])
        .min_by(|&a, &b| (outer[a][1] - centre[1]).abs().total_cmp(&(outer[b][1] - centre[1]).abs()))
        .unwrap_or(0);
    outer.rotate_left(start);
    Ok(Ok(MeshSection {
        points: outer,
        loops: count,
        u: u.to_array(),
        w: w.to_array(),
        normal: n.to_array(),
        base,
        cut,
        top,
        fraction,
        recut: None,
    }))
}

/// Local minima of the map on the torus (each entry no larger than its 8 neighbours, indices
/// wrapping around the contour), best first, at most `count`. A minimum within `separation`
/// points of a better one in both contacts (on the torus) is the same grasp and is dropped: a
/// shallow valley sampled on a grid has runs of near-equal minima one or two points apart, and a
/// user asking for the next best grasps wants different ones. `separation` 1 keeps every
/// minimum except repeats on a plateau.
pub fn local_minima(map: &[f64], n: usize, count: usize, separation: usize) -> Vec<(usize, usize)> {
    local_minima_with(map, n, count, separation, || Ok(())).expect("only the check can fail")
}

/// [`local_minima`], or `Err(Cancelled)` after [`crate::cancel::request`] (checked per row: the
/// scan of a 22,000-point map takes a second and a half).
pub fn local_minima_cancellable(map: &[f64], n: usize, count: usize, separation: usize) -> crate::Result<Vec<(usize, usize)>> {
    local_minima_with(map, n, count, separation, crate::cancel::check)
}

fn local_minima_with(
    map: &[f64],
    n: usize,
    count: usize,
    separation: usize,
    check: impl Fn() -> crate::Result<()> + Sync,
) -> crate::Result<Vec<(usize, usize)>> {
    let rows: Vec<Vec<(usize, usize)>> = (0..n)
        .into_par_iter()
        .map(|i| {
            check()?;
            Ok((0..n)
                .filter_map(move |j| {
                    let v = map[i * n + j];
                    if !v.is_finite() {
                        return None;
                    }
                    for di in [n - 1, 0, 1] {
                        for dj in [n - 1, 0, 1] {
                            if di == 0 && dj == 0 {
                                continue;
                            }
                            let w = map[((i + di) % n) * n + (j + dj) % n];
                            if w < v {
                                return None;
                            }
                        }
                    }
                    Some((i, j))
                })
                .collect())
        })
        .collect::<crate::Result<_>>()?;
    let mut found: Vec<(usize, usize)> = rows.into_iter().flatten().collect();
    found.sort_by(|a, b| map[a.0 * n + a.1].total_cmp(&map[b.0 * n + b.1]).then(a.cmp(b)));
    let separation = separation.max(1);
    let mut kept: Vec<(usize, usize)> = Vec::new();
    for m in found {
        let near = |k: &(usize, usize)| {
            let di = (k.0 + n - m.0) % n;
            let dj = (k.1 + n - m.1) % n;
            di.min(n - di) <= separation && dj.min(n - dj) <= separation
        };
        if !kept.iter().any(near) {
            kept.push(m);
        }
        if kept.len() == count {
            break;
        }
    }
    Ok(kept)
}

/// Seed 001's quality index of the grasp (i, j): the percentage of all other grasps that have a
/// higher penalty.
pub fn quality_index(map: &[f64], n: usize, i: usize, j: usize) -> f64 {
    quality_index_with(map, n, i, j, || Ok(())).expect("only the check can fail")
}

/// [`quality_index`], or `Err(Cancelled)` after [`crate::cancel::request`] (checked per row of
/// the map).
pub fn quality_index_cancellable(map: &[f64], n: usize, i: usize, j: usize) -> crate::Result<f64> {
    quality_index_with(map, n, i, j, crate::cancel::check)
}

fn quality_index_with(map: &[f64], n: usize, i: usize, j: usize, check: impl Fn() -> crate::Result<()> + Sync) -> crate::Result<f64> {
    let v = map[i * n + j];
    let higher = map
        .par_chunks(n.max(1))
        .map(|row| {
            check()?;
            Ok(row.iter().filter(|&&w| w.is_finite() && w > v).count())
        })
        .try_reduce(|| 0, |a, b| Ok(a + b))?;
    let all = n * (n - 1) - 1;
    Ok(100.0 * higher as f64 / all as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The penalty laws' power against std's powf over the whole range the map meets (angles
    /// up to 2 pi, tau and lambda from 1e-12 to 10) and far beyond, with the seed's exponents
    /// and others.
    #[test]
    fn pow4_matches_std_powf() {
        let mut worst = 0.0f64;
        for b in [1.76, 1.9, 1.82, 0.5, 3.3, 1.0 + 1e-9] {
            for k in 0..20_000 {
                // x from 1e-30 to 1e3, log-uniform, plus one odd mantissa per step.
                let x = 10f64.powf(-30.0 + 33.0 * k as f64 / 20_000.0) * (1.0 + 0.37 * (k % 7) as f64 / 7.0);
                let got = pow_lanes(f64x4::splat(x), f64x4::splat(b)).to_array()[0];
                let want = x.powf(b);
                // In ulp of the result, against the documented bound of 4 + b |ln x|.
                let ulps = (got - want).abs() / want / f64::EPSILON;
                worst = worst.max(ulps / (4.0 + b * x.ln().abs()));
            }
        }
        assert!(worst <= 1.0, "error {worst} times the bound");
        // The edges: 0, subnormal and underflowing results give 0, like the limit.
        let edge = pow_lanes(f64x4::from([0.0, 1e-310, 1e-200, 1.0]), f64x4::splat(1.76)).to_array();
        assert_eq!(edge, [0.0, 0.0, 0.0, 1.0]);
        let big = pow_lanes(f64x4::from([1e200, 1e150, 2.0, 1e308]), f64x4::splat(2.0)).to_array();
        assert_eq!([big[0], big[2], big[3]], [f64::INFINITY, 4.0, f64::INFINITY]);
        assert!((big[1] / 1e300 - 1.0).abs() <= (4.0 + 2.0 * 1e150f64.ln()) * f64::EPSILON);
        // Several at once give what each gives alone.
        let xs = [f64x4::from([0.1, 0.2, 0.3, 3.0]), f64x4::from([1e-9, 5.0, 0.0, 1.0]), f64x4::splat(0.7)];
        let bs = [f64x4::splat(1.76), f64x4::splat(1.9), f64x4::from([1.82, 1.0, 2.5, 0.5])];
        let together = pow_n(xs, bs);
        for n in 0..3 {
            assert_eq!(together[n].to_array(), pow_lanes(xs[n], bs[n]).to_array());
        }
    }

    #[test]
    fn atan2_n_matches_std_atan2() {
        let mut worst = 0.0f64;
        let mut check = |y: f64, x: f64| {
            let got = atan2_n([f64x4::splat(y)], [f64x4::splat(x)])[0].to_array()[0];
            let want = y.atan2(x);
            if want == 0.0 || got == 0.0 {
                assert_eq!(got.to_bits(), want.to_bits(), "atan2({y}, {x})");
            } else {
                worst = worst.max((got - want).abs() / want.abs() / f64::EPSILON);
            }
        };
        for k in 0..100_000 {
            let angle = -PI + 2.0 * PI * (k as f64 + 0.5) / 100_000.0;
            let r = 10f64.powi(k % 9 - 4);
            check(r * angle.sin(), r * angle.cos());
        }
        for (y, x) in [
            (0.0, 1.0),
            (0.0, -1.0),
            (-0.0, -1.0),
            (-0.0, 1.0),
            (1.0, 0.0),
            (-1.0, 0.0),
            (0.0, 0.0),
            (-0.0, 0.0),
            (0.0, -0.0),
            (-0.0, -0.0),
            (1e-300, 1.0),
            (1.0, 1.0),
            (-3.0, -3.0),
        ] {
            check(y, x);
        }
        assert!(worst <= 4.0, "worst {worst} ulp");
        // Several at once give what each gives alone.
        let ys = [f64x4::from([0.1, -0.2, 0.3, 3.0]), f64x4::from([1e-9, 5.0, 0.0, -1.0])];
        let xs = [f64x4::from([-0.7, 0.2, 0.1, 1.0]), f64x4::from([2.0, -5.0, -1.0, 0.0])];
        let together = atan2_n(ys, xs);
        for n in 0..2 {
            assert_eq!(together[n].to_array(), atan2_n([ys[n]], [xs[n]])[0].to_array());
        }
    }

    #[test]
    fn simd_power_laws_match_the_scalar_ones() {
        let f = PowerLaw { weight: 1.77, exponent: 1.76 };
        let xs = [0.0, 1e-300, 0.3, 3.1];
        let got = eval_lanes(f, f64x4::from(xs)).to_array();
        for (g, x) in got.iter().zip(xs) {
            let want = f.eval(x);
            assert!((g - want).abs() <= 1e-14 * want.abs(), "{x}: {g} vs {want}");
        }
    }

    fn disc(n: usize, r: f64) -> Contour {
        let points: Vec<P2> = (0..n)
            .map(|k| {
                let t = 2.0 * PI * k as f64 / n as f64;
                [r * t.cos(), r * t.sin()]
            })
            .collect();
        let normals = contour::normals_from_neighbours(&points);
        Contour::new(points, normals)
    }

    #[test]
    fn wrap_keeps_the_half_open_interval() {
        assert_eq!(wrap(PI), PI);
        assert_eq!(wrap(-PI), PI);
        assert!((wrap(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-15);
        assert!((wrap(0.1) - 0.1).abs() < 1e-15);
    }

    #[test]
    fn the_map_matches_the_terms_entry_by_entry() {
        let c = disc(40, 0.025);
        let s = Setup { nga: 0.3, mass: 0.05, barycenter: [0.002, -0.001], start: [0.36, 0.0] };
        let rules = Rules::default();
        let map = penalty_map(&c, &s, &rules);
        for i in 0..40 {
            for j in 0..40 {
                let v = map[i * 40 + j];
                if i == j {
                    assert!(v.is_infinite());
                } else {
                    let p = penalties(&terms(&c, &s, i, j), &rules).total;
                    assert!((v - p).abs() <= 1e-12 * p.abs().max(1.0), "{i} {j}: {v} vs {p}");
                }
            }
        }
    }

    #[test]
    fn on_a_disc_the_best_grasp_is_through_the_centre_along_the_nga() {
        let n = 72;
        let c = disc(n, 0.025);
        let s = Setup { nga: PI / 2.0, mass: 0.05, barycenter: [0.0, 0.0], start: [0.36, 0.0] };
        let rules = Rules { lambda: None, ..Rules::default() };
        let map = penalty_map(&c, &s, &rules);
        let best = local_minima(&map, n, 1, 1)[0];
        // Thumb at the bottom (angle -pi/2, index 54), finger at the top (index 18).
        assert_eq!(best, (54, 18));
        assert!(map[54 * n + 18].abs() < 1e-12);
        assert_eq!(quality_index(&map, n, 54, 18), 100.0);
    }

    #[test]
    fn the_counter_clockwise_deviation_is_cheaper() {
        let c = disc(8, 0.025);
        let s = Setup { nga: 0.0, mass: 0.0, barycenter: [0.0, 0.0], start: [0.0, 0.0] };
        let rules = Rules { gamma: None, tau: None, lambda: None, ..Rules::default() };
        let map = penalty_map(&c, &s, &rules);
        // Thumb at 180 deg (4); finger at 135 deg (3): the axis points 22.5 deg above +x
        // rotated... compare the two grasps whose axes deviate by +/- 45 degrees.
        let t = |i: usize, j: usize| terms(&c, &s, i, j).alpha;
        let (ccw, cw) = (
            (0..8).flat_map(|i| (0..8).map(move |j| (i, j))).find(|&(i, j)| i != j && (t(i, j) - PI / 4.0).abs() < 1e-9).unwrap(),
            (0..8).flat_map(|i| (0..8).map(move |j| (i, j))).find(|&(i, j)| i != j && (t(i, j) + PI / 4.0).abs() < 1e-9).unwrap(),
        );
        assert!(map[ccw.0 * 8 + ccw.1] < map[cw.0 * 8 + cw.1]);
        assert!((map[cw.0 * 8 + cw.1] - 1.77 * (PI / 4.0).powf(1.76)).abs() < 1e-12);
    }

    /// The eight-lane (AVX-512) functions give the four-lane ones' bits, input by input: the
    /// same operations, each rounded once, in wider registers.
    #[test]
    #[cfg(target_arch = "x86_64")]
    fn eight_lanes_give_the_four_lane_bits() {
        if !simd::avx512_available() {
            eprintln!("this CPU has no AVX-512: only the four-lane kernel runs here");
            return;
        }
        use simd::F64x8;
        let bits = |v: [f64; 8]| v.map(f64::to_bits);
        let both = |x: &[f64], y: &[f64], f4: &dyn Fn(f64x4, f64x4) -> f64x4, f8: &dyn Fn(F64x8, F64x8) -> F64x8| {
            let (mut four, mut eight) = ([0.0; 8], [0.0; 8]);
            for h in 0..2 {
                f4(f64x4::load(&x[4 * h..]), f64x4::load(&y[4 * h..])).store(&mut four[4 * h..]);
            }
            f8(F64x8::load(x), F64x8::load(y)).store(&mut eight);
            assert_eq!(bits(four), bits(eight), "{x:?} {y:?}");
        };
        let xs: Vec<f64> = (0..8000).map(|k| 10f64.powf(-30.0 + 33.0 * k as f64 / 8000.0) * (1.0 + 0.37 * (k % 7) as f64 / 7.0)).collect();
        for b in [1.76, 1.9, 1.82, 0.5, 3.3] {
            let bs = [b; 8];
            for chunk in xs.chunks_exact(8) {
                both(chunk, &bs, &|x, b| pow_lanes(x, b), &|x, b| pow_lanes(x, b));
            }
        }
        let mut ys = Vec::new();
        let mut zs = Vec::new();
        for k in 0..8000 {
            let angle = -PI + 2.0 * PI * (k as f64 + 0.5) / 8000.0;
            let r = 10f64.powi(k % 9 - 4);
            ys.push(r * angle.sin());
            zs.push(r * angle.cos());
        }
        ys.extend([0.0, -0.0, 0.0, -0.0, 1.0, -1.0, 0.0, -3.0]);
        zs.extend([1.0, -1.0, -0.0, 0.0, 0.0, 0.0, 0.0, -3.0]);
        for (y, x) in ys.chunks_exact(8).zip(zs.chunks_exact(8)) {
            both(y, x, &|y, x| atan2_n([y], [x])[0], &|y, x| atan2_n([y], [x])[0]);
            both(y, x, &|y, _| wrap_lanes(y * f64x4::splat(1e4)), &|y, _| wrap_lanes(y * F64x8::splat(1e4)));
        }
    }

    /// Whole maps, every rule on and with rules off or changed, in both widths: the same bits.
    /// 203 points: rows end in tails of every length for both widths.
    #[test]
    fn both_kernel_widths_give_the_same_map() {
        if kernel_width() != KernelWidth::Avx512 {
            assert!(try_penalty_map_with(
                &disc(8, 0.02),
                &Setup { nga: 0.0, mass: 0.1, barycenter: [0.0; 2], start: [0.3, 0.0] },
                &Rules::default(),
                KernelWidth::Avx512
            )
            .is_err());
            eprintln!("this CPU has no AVX-512: only the four-lane kernel runs here");
            return;
        }
        let n = 203;
        let points: Vec<P2> = (0..n)
            .map(|k| {
                let t = 2.0 * PI * k as f64 / n as f64;
                [0.05 * t.cos() + 0.004 * (3.0 * t).sin(), 0.03 * t.sin()]
            })
            .collect();
        let normals = contour::normals_from_neighbours(&points);
        let c = Contour::new(points, normals);
        let s = Setup { nga: 1.2, mass: 0.089, barycenter: [0.004, -0.002], start: [0.36, 0.0] };
        let d = Rules::default();
        let square_tau = Rules { tau: Some(PowerLaw { weight: 3.0e3, exponent: 2.0 }), ..d };
        let symmetric = Rules { alpha: d.alpha.map(|(cw, _)| (cw, cw)), ..d };
        for rules in [d, Rules { alpha: None, ..d }, Rules { gamma: None, lambda: None, ..d }, square_tau, symmetric] {
            let four = try_penalty_map_with(&c, &s, &rules, KernelWidth::Avx2).unwrap();
            let eight = try_penalty_map_with(&c, &s, &rules, KernelWidth::Avx512).unwrap();
            let differ = four.iter().zip(&eight).filter(|(a, b)| a.to_bits() != b.to_bits()).count();
            assert_eq!(differ, 0, "{rules:?}: {differ} entries differ");
        }
    }
}
