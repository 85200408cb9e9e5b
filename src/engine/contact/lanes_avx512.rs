//! Eight contacts in the lanes of an AVX-512 register (`__m512d`), chosen
//! at run time where the CPU has AVX-512F and DQ ([`available`]); the build
//! stays baseline x86-64. As [`F64x4`](super::lanes_avx::F64x4): every
//! operation is IEEE-exact per lane and nothing is fused, so a lane gives
//! the scalar code's bits. Compares give all-ones or all-zero lanes (a
//! mask register moved into a vector), as the other widths' do.
//!
//! Safety: the operations are AVX-512 instructions. They run only where
//! [`available`] holds: the force pass's `flush_avx512` (a
//! `#[target_feature(enable = "avx512f,avx512dq")]` function, into which
//! they inline) and tests that check `available` first.

#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;
use std::ops::{Add, BitAnd, BitOr, BitXor, Div, Mul, Sub};

use super::lanes::Lane;
use crate::engine::particles::Vec3;

/// Whether this CPU runs [`F64x8`] (AVX-512F and DQ), detected once.
#[inline]
pub fn available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512dq")
            && std::arch::is_x86_feature_detected!("avx")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Eight f64 lanes in one AVX-512 register.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub struct F64x8(__m512d);

#[cfg(target_arch = "x86_64")]
impl F64x8 {
    const fn from_array(a: [f64; 8]) -> Self {
        // SAFETY: `__m512d` is eight f64 lanes, lane 0 first.
        Self(unsafe { std::mem::transmute::<[f64; 8], __m512d>(a) })
    }

    #[inline(always)]
    fn to_array(self) -> [f64; 8] {
        // SAFETY: as `from_array`.
        unsafe { std::mem::transmute::<__m512d, [f64; 8]>(self.0) }
    }

    /// The mask register of a compare's lanes (their sign bits).
    #[inline(always)]
    fn to_mask(self) -> __mmask8 {
        // SAFETY: AVX-512DQ is available (module doc).
        unsafe { _mm512_movepi64_mask(_mm512_castpd_si512(self.0)) }
    }
}

/// A binary operator as one AVX-512 instruction.
macro_rules! avx512_binary {
    ($trait:ident, $method:ident, $intrinsic:ident) => {
        #[cfg(target_arch = "x86_64")]
        impl $trait for F64x8 {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: Self) -> Self {
                // SAFETY: AVX-512F and DQ are available (module doc).
                Self(unsafe { $intrinsic(self.0, o.0) })
            }
        }
    };
}

avx512_binary!(Add, add, _mm512_add_pd);
avx512_binary!(Sub, sub, _mm512_sub_pd);
avx512_binary!(Mul, mul, _mm512_mul_pd);
avx512_binary!(Div, div, _mm512_div_pd);
avx512_binary!(BitAnd, bitand, _mm512_and_pd);
avx512_binary!(BitOr, bitor, _mm512_or_pd);
avx512_binary!(BitXor, bitxor, _mm512_xor_pd);

/// An ordered, quiet compare (false where a lane is NaN, as SSE2's), as
/// all-ones or all-zero lanes.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn compare<const P: i32>(a: F64x8, b: F64x8) -> F64x8 {
    // SAFETY: AVX-512F and DQ are available (module doc).
    F64x8(unsafe { _mm512_castsi512_pd(_mm512_movm_epi64(_mm512_cmp_pd_mask::<P>(a.0, b.0))) })
}

#[cfg(target_arch = "x86_64")]
impl Lane for F64x8 {
    const N: usize = 8;
    const ZERO: Self = Self::from_array([0.0; 8]);
    const ONE: Self = Self::from_array([1.0; 8]);

    #[inline(always)]
    fn splat(x: f64) -> Self {
        Self::from_array([x; 8])
    }

    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        let (a, b, c, d) = (f(0), f(1), f(2), f(3));
        let (e, g, h) = (f(4), f(5), f(6));
        Self::from_array([a, b, c, d, e, g, h, f(7)])
    }

    #[inline(always)]
    fn lane(self, l: usize) -> f64 {
        self.to_array()[l]
    }

    type Array<U: Copy> = [U; 8];

    #[inline(always)]
    fn array<U: Copy>(u: U) -> [U; 8] {
        [u; 8]
    }

    /// Each `v(l)` in one masked load (x, y, z; no read past its end) into
    /// the half of a register, then a transpose.
    #[inline(always)]
    fn gather3<'a>(v: impl Fn(usize) -> &'a Vec3) -> [Self; 3] {
        // SAFETY: AVX-512F is available (module doc). Each load reads the
        // three f64 of a live `Vec3` (`[f64; 3]` in memory); the second of
        // a pair is addressed 4 f64 early with only lanes 4-6 enabled, and
        // masked lanes are not read (nor fault).
        unsafe {
            let pair = |l: usize| {
                let lo = _mm512_maskz_loadu_pd(0b0000_0111, v(l).as_ptr());
                _mm512_mask_loadu_pd(lo, 0b0111_0000, v(l + 4).as_ptr().wrapping_sub(4))
            };
            let (q0, q1, q2, q3) = (pair(0), pair(1), pair(2), pair(3));
            // x0 x1 z0 z1 x4 x5 z4 z5 | y0 y1 0 0 y4 y5 0 0 | the same for 2, 3, 6, 7
            let (a, b) = (_mm512_unpacklo_pd(q0, q1), _mm512_unpackhi_pd(q0, q1));
            let (c, d) = (_mm512_unpacklo_pd(q2, q3), _mm512_unpackhi_pd(q2, q3));
            let low = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
            let high = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
            [
                Self(_mm512_permutex2var_pd(a, low, c)),
                Self(_mm512_permutex2var_pd(b, low, d)),
                Self(_mm512_permutex2var_pd(a, high, c)),
            ]
        }
    }

    #[inline(always)]
    fn to_lanes(self) -> [f64; 8] {
        self.to_array()
    }

    #[inline(always)]
    fn sqrt(self) -> Self {
        // SAFETY: AVX-512F is available (module doc).
        Self(unsafe { _mm512_sqrt_pd(self.0) })
    }

    /// The sign bits cleared.
    #[inline(always)]
    fn abs(self) -> Self {
        // SAFETY: AVX-512DQ is available (module doc).
        Self(unsafe { _mm512_andnot_pd(Self::splat(-0.0).0, self.0) })
    }

    super::lanes::ordered_compares!();

    /// By the mask's sign bits (a compare's lanes are all ones or all zeros).
    #[inline(always)]
    fn blend(self, t: Self, f: Self) -> Self {
        // SAFETY: AVX-512F is available (module doc).
        Self(unsafe { _mm512_mask_blend_pd(self.to_mask(), f.0, t.0) })
    }

    #[inline(always)]
    fn mask_bits(self) -> u32 {
        u32::from(self.to_mask())
    }
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;

    /// Each operation of the eight lanes against SSE2's two.
    #[test]
    fn eight_lanes_give_the_bits_of_two() {
        if !available() {
            eprintln!("no AVX-512 on this CPU: the eight lanes are not checked");
            return;
        }
        super::super::lanes::check::ops_give_the_bits_of_two::<F64x8>();
    }
}
