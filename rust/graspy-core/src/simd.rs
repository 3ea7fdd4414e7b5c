//! The few SIMD operations graspy's two hottest kernels need, for two vector widths each: the
//! build's baseline (x86-64-v3: AVX2 + FMA, through `wide`'s f64x4 and f32x8) and, on x86-64
//! CPUs that have it, AVX-512 registers of twice the lanes, chosen at run time.
//! - [`F64Lanes`]: the CoPS penalty map (`cops`), four or eight f64 lanes.
//! - [`F32Lanes`]: the stereo cns image (`stereo::cns`), eight or sixteen f32 lanes.
//!
//! Why not `wide::f64x8` / `f32x16` for the wide ones: `wide` picks its instructions when it is
//! compiled (by `cfg(target_feature)`), so in a v3 build they are two AVX2 halves even inside an
//! AVX-512 function. Each kernel is written once, generic over its trait. The f64 operations are
//! single instructions with the same IEEE result in both widths (the same FMA, rounding and
//! comparison semantics), so the penalty map has the same bits in both (tested in `cops`); the
//! f32 ones too, except the hardware's approximate reciprocal square root, which AVX-512
//! computes more precisely (see [`F32Lanes::rsqrt_approx`]).
//!
//! The AVX-512 types may only be used where the CPU has AVX-512F and DQ ([`avx512_available`]),
//! inside a function compiled with those features (`#[target_feature]`), into which their
//! `#[inline(always)]` methods are inlined. Code generic over the traits must not put these
//! operations in closures: a closure is a function of its own, compiled without the features,
//! and the intrinsics in it stay out-of-line calls (ten times slower).

use std::mem::MaybeUninit;
use std::ops::{Add, BitOr, Div, Mul, Neg, Sub};

use wide::{f32x8, f64x4};

/// A vector of f64 lanes and the operations the kernel uses on it.
pub(crate) trait F64Lanes:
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
    /// F64Lanes whose sign bit is set (-0.0 included).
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

impl F64Lanes for f64x4 {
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

/// A vector of f32 lanes and the operations the cns kernel uses on it.
pub(crate) trait F32Lanes:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self>
{
    const LANES: usize;
    type Mask: Copy;

    fn splat(x: f32) -> Self;
    /// `LANES` values from `p`, unchecked.
    ///
    /// # Safety
    /// `p..p + LANES` is readable.
    unsafe fn load_ptr(p: *const f32) -> Self;
    /// Into the first `LANES` values of `out`.
    fn store(self, out: &mut [f32]);
    /// self * m + a, rounded once.
    fn mul_add(self, m: Self, a: Self) -> Self;
    /// The instruction's max: `o` where either is NaN.
    fn max(self, o: Self) -> Self;
    fn sqrt(self) -> Self;
    /// The hardware's approximate 1 / sqrt: relative error below 1.5 x 2^-12 (AVX2's rsqrt) or
    /// 2^-14 (AVX-512's rsqrt14).
    fn rsqrt_approx(self) -> Self;
    fn gt(self, o: Self) -> Self::Mask;
    /// `a` where the mask is set, else `b`.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// The detector's cns bytes of `LANES` pixels into `out` (2 LANES bytes): each lane rounded
    /// to the nearest integer (ties to even), saturated to -128..=127 and offset by 128, x and
    /// y interleaved (`out[2k] = x_k`, `out[2k + 1] = y_k`).
    fn store_cns_bytes(x: Self, y: Self, out: &mut [MaybeUninit<u8>]);
}

impl F32Lanes for f32x8 {
    const LANES: usize = 8;
    type Mask = f32x8;

    #[inline(always)]
    fn splat(x: f32) -> Self {
        f32x8::splat(x)
    }
    #[inline(always)]
    unsafe fn load_ptr(p: *const f32) -> Self {
        // SAFETY: the caller's; f32x8 is eight f32s and the read does not assume its alignment.
        unsafe { std::ptr::read_unaligned(p as *const f32x8) }
    }
    #[inline(always)]
    fn store(self, out: &mut [f32]) {
        out[..8].copy_from_slice(&self.to_array());
    }
    #[inline(always)]
    fn mul_add(self, m: Self, a: Self) -> Self {
        f32x8::mul_add(self, m, a)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        self.fast_max(o)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f32x8::sqrt(self)
    }
    #[inline(always)]
    fn rsqrt_approx(self) -> Self {
        self.recip_sqrt()
    }
    #[inline(always)]
    fn gt(self, o: Self) -> Self::Mask {
        self.simd_gt(o)
    }
    #[inline(always)]
    fn select(m: Self::Mask, a: Self, b: Self) -> Self {
        m.select(a, b)
    }
    #[inline(always)]
    fn store_cns_bytes(x: Self, y: Self, out: &mut [MaybeUninit<u8>]) {
        let out = &mut out[..16];
        #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
        {
            use std::arch::x86_64::*;
            // SAFETY: AVX2 is enabled at compile time; the store writes exactly out's 16 bytes.
            unsafe {
                let xi: __m256i = std::mem::transmute(x.fast_round_int());
                let yi: __m256i = std::mem::transmute(y.fast_round_int());
                // Per 128-bit lane: [x0..x3 y0..y3] as i16, then saturated to i8 twice over.
                let w = _mm256_packs_epi32(xi, yi);
                let b = _mm256_packs_epi16(w, w);
                // Interleave x and y inside each lane, then gather both lanes' low 8 bytes.
                let order = _mm256_setr_epi8(
                    0, 4, 1, 5, 2, 6, 3, 7, 8, 12, 9, 13, 10, 14, 11, 15, 0, 4, 1, 5, 2, 6, 3, 7, 8, 12, 9, 13, 10, 14, 11, 15,
                );
                let b = _mm256_shuffle_epi8(b, order);
                let b = _mm256_permute4x64_epi64(b, 0b00_00_10_00);
                let b = _mm256_xor_si256(b, _mm256_set1_epi8(-128));
                _mm_storeu_si128(out.as_mut_ptr() as *mut __m128i, _mm256_castsi256_si128(b));
            }
        }
        #[cfg(not(all(target_arch = "x86_64", target_feature = "avx2")))]
        {
            let byte = |c: f32| (c.round_ties_even().clamp(-128.0, 127.0) as i32 + 128) as u8;
            let (x, y) = (x.to_array(), y.to_array());
            for (i, pair) in out.chunks_exact_mut(2).enumerate() {
                pair[0].write(byte(x[i]));
                pair[1].write(byte(y[i]));
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
pub(crate) use avx512::F32x16;
#[cfg(target_arch = "x86_64")]
pub(crate) use avx512::F64x8;

/// The AVX-512 types: eight f64 or sixteen f32 lanes in one register. Their operations may only
/// run on a CPU with AVX-512F and DQ ([`avx512_available`]): the kernels reach them only through
/// functions compiled with those features (`#[target_feature]`), into which these
/// `#[inline(always)]` bodies are inlined (see the module comment).
#[cfg(target_arch = "x86_64")]
mod avx512 {
    use std::arch::x86_64::*;
    use std::ops::{Add, Div, Mul, Neg, Sub};

    use super::{F32Lanes, F64Lanes, MaybeUninit};

    #[derive(Clone, Copy)]
    #[repr(transparent)]
    pub(crate) struct F64x8(__m512d);

    // SAFETY (every `unsafe` below): the instructions are AVX-512F/DQ, which the callers
    // guarantee (see the types' documentation); loads and stores check their slice's length,
    // except `load_ptr`, whose caller guarantees it (an `unsafe fn`).
    /// The four arithmetic operators of an AVX-512 type, one intrinsic each.
    macro_rules! arithmetic {
        ($t:ident: $add:ident, $sub:ident, $mul:ident, $div:ident) => {
            impl Add for $t {
                type Output = $t;
                #[inline(always)]
                fn add(self, o: $t) -> $t {
                    $t(unsafe { $add(self.0, o.0) })
                }
            }
            impl Sub for $t {
                type Output = $t;
                #[inline(always)]
                fn sub(self, o: $t) -> $t {
                    $t(unsafe { $sub(self.0, o.0) })
                }
            }
            impl Mul for $t {
                type Output = $t;
                #[inline(always)]
                fn mul(self, o: $t) -> $t {
                    $t(unsafe { $mul(self.0, o.0) })
                }
            }
            impl Div for $t {
                type Output = $t;
                #[inline(always)]
                fn div(self, o: $t) -> $t {
                    $t(unsafe { $div(self.0, o.0) })
                }
            }
        };
    }
    arithmetic!(F64x8: _mm512_add_pd, _mm512_sub_pd, _mm512_mul_pd, _mm512_div_pd);
    arithmetic!(F32x16: _mm512_add_ps, _mm512_sub_ps, _mm512_mul_ps, _mm512_div_ps);

    impl Neg for F64x8 {
        type Output = F64x8;
        #[inline(always)]
        fn neg(self) -> F64x8 {
            F64x8(unsafe { _mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(self.0), _mm512_set1_epi64(i64::MIN))) })
        }
    }

    impl F64Lanes for F64x8 {
        const LANES: usize = 8;
        type Mask = __mmask8;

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
        fn gt(self, o: Self) -> __mmask8 {
            unsafe { _mm512_cmp_pd_mask::<_CMP_GT_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn lt(self, o: Self) -> __mmask8 {
            unsafe { _mm512_cmp_pd_mask::<_CMP_LT_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn eq(self, o: Self) -> __mmask8 {
            unsafe { _mm512_cmp_pd_mask::<_CMP_EQ_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn sign_negative(self) -> __mmask8 {
            unsafe { _mm512_movepi64_mask(_mm512_castpd_si512(self.0)) }
        }
        #[inline(always)]
        fn select(m: __mmask8, a: Self, b: Self) -> Self {
            // blend takes b's lanes where the mask is clear.
            F64x8(unsafe { _mm512_mask_blend_pd(m, b.0, a.0) })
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

    #[derive(Clone, Copy)]
    #[repr(transparent)]
    pub(crate) struct F32x16(__m512);

    impl Neg for F32x16 {
        type Output = F32x16;
        #[inline(always)]
        fn neg(self) -> F32x16 {
            F32x16(unsafe { _mm512_castsi512_ps(_mm512_xor_si512(_mm512_castps_si512(self.0), _mm512_set1_epi32(i32::MIN))) })
        }
    }

    impl F32Lanes for F32x16 {
        const LANES: usize = 16;
        type Mask = __mmask16;

        #[inline(always)]
        fn splat(x: f32) -> Self {
            F32x16(unsafe { _mm512_set1_ps(x) })
        }
        #[inline(always)]
        unsafe fn load_ptr(p: *const f32) -> Self {
            F32x16(unsafe { _mm512_loadu_ps(p) })
        }
        #[inline(always)]
        fn store(self, out: &mut [f32]) {
            let out = &mut out[..16];
            unsafe { _mm512_storeu_ps(out.as_mut_ptr(), self.0) }
        }
        #[inline(always)]
        fn mul_add(self, m: Self, a: Self) -> Self {
            F32x16(unsafe { _mm512_fmadd_ps(self.0, m.0, a.0) })
        }
        #[inline(always)]
        fn max(self, o: Self) -> Self {
            F32x16(unsafe { _mm512_max_ps(self.0, o.0) })
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            F32x16(unsafe { _mm512_sqrt_ps(self.0) })
        }
        #[inline(always)]
        fn rsqrt_approx(self) -> Self {
            F32x16(unsafe { _mm512_rsqrt14_ps(self.0) })
        }
        #[inline(always)]
        fn gt(self, o: Self) -> __mmask16 {
            unsafe { _mm512_cmp_ps_mask::<_CMP_GT_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn select(m: __mmask16, a: Self, b: Self) -> Self {
            F32x16(unsafe { _mm512_mask_blend_ps(m, b.0, a.0) })
        }
        #[inline(always)]
        fn store_cns_bytes(x: Self, y: Self, out: &mut [MaybeUninit<u8>]) {
            let out = &mut out[..32];
            unsafe {
                // Round (the default MXCSR mode: to nearest, ties to even, as AVX2's
                // cvtps2dq), saturate to i8, interleave, offset.
                let xb = _mm512_cvtsepi32_epi8(_mm512_cvtps_epi32(x.0));
                let yb = _mm512_cvtsepi32_epi8(_mm512_cvtps_epi32(y.0));
                let offset = _mm_set1_epi8(-128);
                let lo = _mm_xor_si128(_mm_unpacklo_epi8(xb, yb), offset);
                let hi = _mm_xor_si128(_mm_unpackhi_epi8(xb, yb), offset);
                _mm_storeu_si128(out.as_mut_ptr() as *mut __m128i, lo);
                _mm_storeu_si128(out.as_mut_ptr().add(16) as *mut __m128i, hi);
            }
        }
    }
}

/// The SIMD width of a kernel that has both.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KernelWidth {
    /// AVX2 + FMA: every CPU graspy's build runs on (four f64 or eight f32 lanes).
    Avx2,
    /// AVX-512F + DQ (eight f64 or sixteen f32 lanes).
    Avx512,
}

impl KernelWidth {
    pub fn name(self) -> &'static str {
        match self {
            KernelWidth::Avx2 => "avx2",
            KernelWidth::Avx512 => "avx512",
        }
    }
}

/// The widest kernel this CPU runs: the one graspy's kernels use.
pub fn kernel_width() -> KernelWidth {
    if avx512_available() {
        KernelWidth::Avx512
    } else {
        KernelWidth::Avx2
    }
}

/// Whether this CPU runs the AVX-512 kernels (AVX-512F and DQ; std caches the answer).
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
