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

    #[inline(always)]
    fn cmp_ge(self, o: Self) -> Self {
        compare::<_CMP_GE_OQ>(self, o)
    }

    #[inline(always)]
    fn cmp_gt(self, o: Self) -> Self {
        compare::<_CMP_GT_OQ>(self, o)
    }

    #[inline(always)]
    fn cmp_lt(self, o: Self) -> Self {
        compare::<_CMP_LT_OQ>(self, o)
    }

    #[inline(always)]
    fn cmp_le(self, o: Self) -> Self {
        compare::<_CMP_LE_OQ>(self, o)
    }

    #[inline(always)]
    fn cmp_eq(self, o: Self) -> Self {
        compare::<_CMP_EQ_OQ>(self, o)
    }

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
    use wide::f64x2;

    /// Each operation of the four lanes against SSE2's two, on values
    /// that include ±0, NaN, infinities and subnormals.
    #[test]
    fn four_lanes_give_the_bits_of_two() {
        if !available() {
            return;
        }
        let v = [
            1.5,
            -0.0,
            0.0,
            f64::NAN,
            f64::INFINITY,
            -2.25e-310,
            3.0,
            -7.0e10,
        ];
        let four = |i: usize| F64x4::from_fn(|l| v[(i + l) % v.len()]);
        let two = |i: usize, h: usize| f64x2::from_fn(|l| v[(i + 2 * h + l) % v.len()]);
        type Op4 = fn(F64x4, F64x4) -> F64x4;
        type Op2 = fn(f64x2, f64x2) -> f64x2;
        let ops: [(Op4, Op2); 11] = [
            (|a, b| a + b, |a, b| a + b),
            (|a, b| a - b, |a, b| a - b),
            (|a, b| a * b, |a, b| a * b),
            (|a, b| a / b, |a, b| a / b),
            (|a, b| a.cmp_ge(b), |a, b| a.cmp_ge(b)),
            (|a, b| a.cmp_gt(b), |a, b| a.cmp_gt(b)),
            (|a, b| a.cmp_lt(b), |a, b| a.cmp_lt(b)),
            (|a, b| a.cmp_le(b), |a, b| a.cmp_le(b)),
            (|a, b| a.cmp_eq(b), |a, b| a.cmp_eq(b)),
            (
                |a, b| a.cmp_gt(b).blend(a, b),
                |a, b| a.cmp_gt(b).blend(a, b),
            ),
            (
                |a, b| (a ^ b).sqrt() | a.abs(),
                |a, b| (a ^ b).sqrt() | a.abs(),
            ),
        ];
        for i in 0..v.len() {
            for j in 0..v.len() {
                for (k, (op4, op2)) in ops.iter().enumerate() {
                    let r4 = op4(four(i), four(j));
                    for h in 0..2 {
                        let r2 = op2(two(i, h), two(j, h));
                        for l in 0..2 {
                            let (a, b) = (r4.lane(2 * h + l), r2.lane(l));
                            assert_eq!(a.to_bits(), b.to_bits(), "op {k} at {i}, {j}");
                        }
                    }
                }
                let m = four(i).cmp_ge(four(j));
                let bits = (0..4).map(|l| u32::from(m.lane(l).to_bits() >> 63 == 1) << l);
                assert_eq!(m.mask_bits(), bits.sum::<u32>());
            }
        }
    }
}
