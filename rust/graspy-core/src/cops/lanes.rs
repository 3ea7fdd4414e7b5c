//! The few SIMD operations the penalty map's kernel needs, for two vector widths: four f64
//! lanes (`wide::f64x4`, AVX2 + FMA, the build's baseline x86-64-v3) and, on x86-64 CPUs that
//! have it, eight lanes in one AVX-512 register, chosen at run time.
//!
//! Why not `wide::f64x8` for the second: `wide` picks its instructions when it is compiled (by
//! `cfg(target_feature)`), so in a v3 build its f64x8 is two AVX2 halves even inside an
//! AVX-512 function. The kernel is written once, generic over [`Lanes`]; every operation here is
//! a single instruction with the same IEEE result in both widths (the same FMA, rounding and
//! comparison semantics), so both widths give the same bits (tested in `cops`).

use std::ops::{Add, BitOr, Div, Mul, Neg, Sub};

use wide::f64x4;

/// A vector of f64 lanes and the operations the kernel uses on it.
pub(crate) trait Lanes:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self>
{
    const LANES: usize;
    /// The result of a lane-wise comparison.
    type Mask: Copy + BitOr<Output = Self::Mask>;

    fn splat(x: f64) -> Self;
    /// The first `LANES` values of `v`.
    fn load(v: &[f64]) -> Self;
    /// Into the first `LANES` values of `out`.
    fn store(self, out: &mut [f64]);
    /// self * m + a, rounded once.
    fn mul_add(self, m: Self, a: Self) -> Self;
    fn abs(self) -> Self;
    fn max(self, o: Self) -> Self;
    fn min(self, o: Self) -> Self;
    fn sqrt(self) -> Self;
    fn floor(self) -> Self;
    /// To the nearest integer, ties to even.
    fn round(self) -> Self;
    fn gt(self, o: Self) -> Self::Mask;
    fn lt(self, o: Self) -> Self::Mask;
    fn eq(self, o: Self) -> Self::Mask;
    /// Lanes whose sign bit is set (-0.0 included).
    fn sign_negative(self) -> Self::Mask;
    /// `a` where the mask is set, else `b`.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// The bits of each lane, `& and | or`, read back as f64.
    fn and_or_bits(self, and: u64, or: u64) -> Self;
    /// The bits of each lane shifted right by 52 (the biased exponent), `| or`, as f64.
    fn exponent_bits_or(self, or: u64) -> Self;
    /// The bits of each lane shifted left by 52, as f64 (a biased exponent into place).
    fn bits_shl52(self) -> Self;
}

impl Lanes for f64x4 {
    const LANES: usize = 4;
    type Mask = f64x4;

    #[inline(always)]
    fn splat(x: f64) -> Self {
        f64x4::splat(x)
    }
    #[inline(always)]
    fn load(v: &[f64]) -> Self {
        f64x4::from([v[0], v[1], v[2], v[3]])
    }
    #[inline(always)]
    fn store(self, out: &mut [f64]) {
        out[..4].copy_from_slice(&self.to_array());
    }
    #[inline(always)]
    fn mul_add(self, m: Self, a: Self) -> Self {
        f64x4::mul_add(self, m, a)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64x4::abs(self)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        f64x4::max(self, o)
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        f64x4::min(self, o)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64x4::sqrt(self)
    }
    #[inline(always)]
    fn floor(self) -> Self {
        f64x4::floor(self)
    }
    #[inline(always)]
    fn round(self) -> Self {
        f64x4::round(self)
    }
    #[inline(always)]
    fn gt(self, o: Self) -> Self::Mask {
        self.simd_gt(o)
    }
    #[inline(always)]
    fn lt(self, o: Self) -> Self::Mask {
        self.simd_lt(o)
    }
    #[inline(always)]
    fn eq(self, o: Self) -> Self::Mask {
        self.simd_eq(o)
    }
    #[inline(always)]
    fn sign_negative(self) -> Self::Mask {
        self.is_sign_negative()
    }
    #[inline(always)]
    fn select(m: Self::Mask, a: Self, b: Self) -> Self {
        m.select(a, b)
    }
    #[inline(always)]
    fn and_or_bits(self, and: u64, or: u64) -> Self {
        use wide::u64x4;
        let bits: u64x4 = bytemuck::cast(self);
        bytemuck::cast((bits & u64x4::splat(and)) | u64x4::splat(or))
    }
    #[inline(always)]
    fn exponent_bits_or(self, or: u64) -> Self {
        use wide::u64x4;
        let bits: u64x4 = bytemuck::cast(self);
        bytemuck::cast((bits >> 52) | u64x4::splat(or))
    }
    #[inline(always)]
    fn bits_shl52(self) -> Self {
        use wide::u64x4;
        let bits: u64x4 = bytemuck::cast(self);
        bytemuck::cast(bits << 52)
    }
}

#[cfg(target_arch = "x86_64")]
pub(crate) use avx512::F64x8;

/// Eight lanes in an AVX-512 register. Its operations may only run on a CPU with AVX-512F and
/// AVX-512DQ ([`avx512_available`]): the kernel reaches them only through a function compiled
/// with those features (`#[target_feature]`), into which these `#[inline(always)]` bodies are
/// inlined.
#[cfg(target_arch = "x86_64")]
mod avx512 {
    use std::arch::x86_64::*;
    use std::ops::{Add, BitOr, Div, Mul, Neg, Sub};

    use super::Lanes;

    #[derive(Clone, Copy)]
    #[repr(transparent)]
    pub(crate) struct F64x8(__m512d);

    #[derive(Clone, Copy)]
    #[repr(transparent)]
    pub(crate) struct Mask8(__mmask8);

    impl BitOr for Mask8 {
        type Output = Mask8;
        #[inline(always)]
        fn bitor(self, o: Mask8) -> Mask8 {
            Mask8(self.0 | o.0)
        }
    }

    // SAFETY (every `unsafe` below): the instructions are AVX-512F/DQ, which the callers
    // guarantee (see the type's documentation); loads and stores check their slice's length.
    macro_rules! binary {
        ($trait:ident, $method:ident, $intrinsic:ident) => {
            impl $trait for F64x8 {
                type Output = F64x8;
                #[inline(always)]
                fn $method(self, o: F64x8) -> F64x8 {
                    F64x8(unsafe { $intrinsic(self.0, o.0) })
                }
            }
        };
    }
    binary!(Add, add, _mm512_add_pd);
    binary!(Sub, sub, _mm512_sub_pd);
    binary!(Mul, mul, _mm512_mul_pd);
    binary!(Div, div, _mm512_div_pd);

    impl Neg for F64x8 {
        type Output = F64x8;
        #[inline(always)]
        fn neg(self) -> F64x8 {
            F64x8(unsafe { _mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(self.0), _mm512_set1_epi64(i64::MIN))) })
        }
    }

    impl Lanes for F64x8 {
        const LANES: usize = 8;
        type Mask = Mask8;

        #[inline(always)]
        fn splat(x: f64) -> Self {
            F64x8(unsafe { _mm512_set1_pd(x) })
        }
        #[inline(always)]
        fn load(v: &[f64]) -> Self {
            let v = &v[..8];
            F64x8(unsafe { _mm512_loadu_pd(v.as_ptr()) })
        }
        #[inline(always)]
        fn store(self, out: &mut [f64]) {
            let out = &mut out[..8];
            unsafe { _mm512_storeu_pd(out.as_mut_ptr(), self.0) }
        }
        #[inline(always)]
        fn mul_add(self, m: Self, a: Self) -> Self {
            F64x8(unsafe { _mm512_fmadd_pd(self.0, m.0, a.0) })
        }
        #[inline(always)]
        fn abs(self) -> Self {
            F64x8(unsafe { _mm512_abs_pd(self.0) })
        }
        #[inline(always)]
        fn max(self, o: Self) -> Self {
            F64x8(unsafe { _mm512_max_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn min(self, o: Self) -> Self {
            F64x8(unsafe { _mm512_min_pd(self.0, o.0) })
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            F64x8(unsafe { _mm512_sqrt_pd(self.0) })
        }
        #[inline(always)]
        fn floor(self) -> Self {
            F64x8(unsafe { _mm512_roundscale_pd::<{ _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC }>(self.0) })
        }
        #[inline(always)]
        fn round(self) -> Self {
            F64x8(unsafe { _mm512_roundscale_pd::<{ _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC }>(self.0) })
        }
        #[inline(always)]
        fn gt(self, o: Self) -> Mask8 {
            Mask8(unsafe { _mm512_cmp_pd_mask::<_CMP_GT_OQ>(self.0, o.0) })
        }
        #[inline(always)]
        fn lt(self, o: Self) -> Mask8 {
            Mask8(unsafe { _mm512_cmp_pd_mask::<_CMP_LT_OQ>(self.0, o.0) })
        }
        #[inline(always)]
        fn eq(self, o: Self) -> Mask8 {
            Mask8(unsafe { _mm512_cmp_pd_mask::<_CMP_EQ_OQ>(self.0, o.0) })
        }
        #[inline(always)]
        fn sign_negative(self) -> Mask8 {
            Mask8(unsafe { _mm512_movepi64_mask(_mm512_castpd_si512(self.0)) })
        }
        #[inline(always)]
        fn select(m: Mask8, a: Self, b: Self) -> Self {
            // blend takes b's lanes where the mask is clear.
            F64x8(unsafe { _mm512_mask_blend_pd(m.0, b.0, a.0) })
        }
        #[inline(always)]
        fn and_or_bits(self, and: u64, or: u64) -> Self {
            F64x8(unsafe {
                let bits = _mm512_castpd_si512(self.0);
                let masked = _mm512_and_si512(bits, _mm512_set1_epi64(and as i64));
                _mm512_castsi512_pd(_mm512_or_si512(masked, _mm512_set1_epi64(or as i64)))
            })
        }
        #[inline(always)]
        fn exponent_bits_or(self, or: u64) -> Self {
            F64x8(unsafe {
                let shifted = _mm512_srli_epi64::<52>(_mm512_castpd_si512(self.0));
                _mm512_castsi512_pd(_mm512_or_si512(shifted, _mm512_set1_epi64(or as i64)))
            })
        }
        #[inline(always)]
        fn bits_shl52(self) -> Self {
            F64x8(unsafe { _mm512_castsi512_pd(_mm512_slli_epi64::<52>(_mm512_castpd_si512(self.0))) })
        }
    }
}

/// Whether this CPU runs the eight-lane kernel (AVX-512F and DQ; std caches the answer).
pub(crate) fn avx512_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx512f") && std::is_x86_feature_detected!("avx512dq")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}
