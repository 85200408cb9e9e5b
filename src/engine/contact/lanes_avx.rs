//! Four contacts in the lanes of an AVX register (`__m256d`), chosen at run
//! time where the CPU has AVX ([`available`]); the build stays baseline
//! x86-64. Every operation is IEEE-exact per lane (add, sub, mul, div,
//! sqrt, ordered compares, bit logic): no fused multiply–add, so a lane
//! gives the scalar code's bits, as SSE2's two lanes do.
//!
//! Safety: the operations are AVX instructions. They run only where
//! [`available`] holds: the force pass's `flush_avx` (a
//! `#[target_feature(enable = "avx")]` function, into which they inline)
//! and tests that check `available` first.

#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;
use std::ops::{Add, BitAnd, BitOr, BitXor, Div, Mul, Sub};

use super::lanes::Lane;
use crate::engine::particles::Vec3;

/// Whether this CPU runs [`F64x4`] (AVX), detected once.
#[inline]
pub fn available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Four f64 lanes in one AVX register.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub struct F64x4(__m256d);

#[cfg(target_arch = "x86_64")]
impl F64x4 {
    const fn from_array(a: [f64; 4]) -> Self {
        // SAFETY: `__m256d` is four f64 lanes, lane 0 first.
        Self(unsafe { std::mem::transmute::<[f64; 4], __m256d>(a) })
    }

    #[inline(always)]
    fn to_array(self) -> [f64; 4] {
        // SAFETY: as `from_array`.
        unsafe { std::mem::transmute::<__m256d, [f64; 4]>(self.0) }
    }
}

/// A binary operator as one AVX instruction.
macro_rules! avx_binary {
    ($trait:ident, $method:ident, $intrinsic:ident) => {
        #[cfg(target_arch = "x86_64")]
        impl $trait for F64x4 {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: Self) -> Self {
                // SAFETY: AVX is available (module doc).
                Self(unsafe { $intrinsic(self.0, o.0) })
            }
        }
    };
}

avx_binary!(Add, add, _mm256_add_pd);
avx_binary!(Sub, sub, _mm256_sub_pd);
avx_binary!(Mul, mul, _mm256_mul_pd);
avx_binary!(Div, div, _mm256_div_pd);
avx_binary!(BitAnd, bitand, _mm256_and_pd);
avx_binary!(BitOr, bitor, _mm256_or_pd);
avx_binary!(BitXor, bitxor, _mm256_xor_pd);

/// An ordered, quiet compare (false where a lane is NaN, as SSE2's).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn compare<const P: i32>(a: F64x4, b: F64x4) -> F64x4 {
    // SAFETY: AVX is available (module doc).
    F64x4(unsafe { _mm256_cmp_pd::<P>(a.0, b.0) })
}

/// The rows `row(0..4)` as columns: lane `l` of column `k` is element `k`
/// of row `l`.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn transpose(row: impl Fn(usize) -> __m256d) -> [F64x4; 4] {
    // SAFETY: AVX is available (module doc).
    unsafe {
        let (r0, r1, r2, r3) = (row(0), row(1), row(2), row(3));
        // x0 x1 z0 z1 | y0 y1 w0 w1 | x2 x3 z2 z3 | y2 y3 w2 w3
        let (a, b) = (_mm256_unpacklo_pd(r0, r1), _mm256_unpackhi_pd(r0, r1));
        let (c, d) = (_mm256_unpacklo_pd(r2, r3), _mm256_unpackhi_pd(r2, r3));
        [
            F64x4(_mm256_permute2f128_pd::<0x20>(a, c)),
            F64x4(_mm256_permute2f128_pd::<0x20>(b, d)),
            F64x4(_mm256_permute2f128_pd::<0x31>(a, c)),
            F64x4(_mm256_permute2f128_pd::<0x31>(b, d)),
        ]
    }
}

#[cfg(target_arch = "x86_64")]
impl Lane for F64x4 {
    const N: usize = 4;
    const ZERO: Self = Self::from_array([0.0; 4]);
    const ONE: Self = Self::from_array([1.0; 4]);

    #[inline(always)]
    fn splat(x: f64) -> Self {
        Self::from_array([x; 4])
    }

    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        let (a, b, c) = (f(0), f(1), f(2));
        Self::from_array([a, b, c, f(3)])
    }

    /// Each `v(l)` in one load, then a 4 x 4 transpose.
    #[inline(always)]
    fn gather4<'a>(v: impl Fn(usize) -> &'a [f64; 4]) -> [Self; 4] {
        // SAFETY: AVX is available (module doc); each load reads the four
        // f64 of a live `[f64; 4]`.
        transpose(|l| unsafe { _mm256_loadu_pd(v(l).as_ptr()) })
    }

    /// Each `v(l)` in one masked load (x, y, z; no read past its end),
    /// then a 4 x 4 transpose.
    #[inline(always)]
    fn gather3<'a>(v: impl Fn(usize) -> &'a Vec3) -> [Self; 3] {
        // SAFETY: AVX is available (module doc); each load reads the three
        // f64 of a live `Vec3` (`[f64; 3]` in memory), the fourth masked.
        let [x, y, z, _] = transpose(|l| unsafe {
            _mm256_maskload_pd(v(l).as_ptr(), _mm256_set_epi64x(0, -1, -1, -1))
        });
        [x, y, z]
    }

    #[inline(always)]
    fn lane(self, l: usize) -> f64 {
        self.to_array()[l]
    }

    type Array<U: Copy> = [U; 4];

    #[inline(always)]
    fn array<U: Copy>(u: U) -> [U; 4] {
        [u; 4]
    }

    #[inline(always)]
    fn to_lanes(self) -> [f64; 4] {
        self.to_array()
    }

    #[inline(always)]
    fn sqrt(self) -> Self {
        // SAFETY: AVX is available (module doc).
        Self(unsafe { _mm256_sqrt_pd(self.0) })
    }

    /// The sign bits cleared.
    #[inline(always)]
    fn abs(self) -> Self {
        // SAFETY: AVX is available (module doc).
        Self(unsafe { _mm256_andnot_pd(Self::splat(-0.0).0, self.0) })
    }

    super::lanes::ordered_compares!();

    /// By the mask's sign bits (a compare's lanes are all ones or all zeros).
    #[inline(always)]
    fn blend(self, t: Self, f: Self) -> Self {
        // SAFETY: AVX is available (module doc).
        Self(unsafe { _mm256_blendv_pd(f.0, t.0, self.0) })
    }

    #[inline(always)]
    fn mask_bits(self) -> u32 {
        // SAFETY: AVX is available (module doc).
        unsafe { _mm256_movemask_pd(self.0) as u32 }
    }
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;

    /// Each operation of the four lanes against SSE2's two.
    #[test]
    fn four_lanes_give_the_bits_of_two() {
        if !available() {
            eprintln!("no AVX on this CPU: the four lanes are not checked");
            return;
        }
        super::super::lanes::check::ops_give_the_bits_of_two::<F64x4>();
    }
}
