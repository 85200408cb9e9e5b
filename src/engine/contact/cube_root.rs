//! The cube root of Walton's stiffness factor `(1 - x)^(1/3)` (SPEC 3.2),
//! one value or the lanes of a SIMD register with the same bits.
//!
//! `a^(1/3)` for `a` in [2^-700, 2^700] (Halley's `y (y^3 + 2a)` must
//! neither underflow nor overflow; Walton's argument lies in [2^-53, 1]):
//! the bit seed `bits(a) / 3 + K` (integer arithmetic on the IEEE bits,
//! relative error below 3.4 %), then two of Halley's steps
//! `y <- y (y^3 + 2a) / (2 y^3 + a)`, each of which cubes the relative
//! error. The result is within **2e-14** of the exact root (tested against
//! `f64::cbrt` below; at most ~53 ulp).
//! `f64::cbrt` is correctly rounded but a scalar call of ~150 instructions
//! whose chain is as long as one contact's law (BENCHMARKS.md, sessions 6
//! and 11); this one is ~15 instructions a lane and runs in every lane at
//! once. 2e-14 in the tangential stiffness is far below every tolerance of
//! the contact tests (SPEC §8) and below the time-step error.

use std::ops::{Add, Div, Mul};

use super::lanes::Lane;

/// `K` of the seed: 682 · 2^52 less a shift that minimises the largest
/// relative error of the seed over a binade (3.35 %).
const SEED_OFFSET: u64 = 0x2a9f_8000_0000_0000;

/// The bit seed of `a^(1/3)`.
#[inline(always)]
fn seed(a: f64) -> f64 {
    f64::from_bits(a.to_bits() / 3 + SEED_OFFSET)
}

/// One of Halley's steps towards `a^(1/3)`, `y (y^3 + 2a) / (2 y^3 + a)`:
/// the one sequence of operations for a value and for two lanes.
#[inline(always)]
fn halley<T>(y: T, a: T) -> T
where
    T: Copy + Add<Output = T> + Mul<Output = T> + Div<Output = T>,
{
    let y3 = y * y * y;
    y * (y3 + (a + a)) / ((y3 + y3) + a)
}

/// `a^(1/3)` for `a` in [2^-700, 2^700], within 2e-14 (relative).
#[inline(always)]
pub fn cube_root(a: f64) -> f64 {
    halley(halley(seed(a), a), a)
}

/// [`cube_root`] lane by lane: its operations per lane, so its bits.
#[inline(always)]
pub fn cube_root_lanes<T: Lane>(a: T) -> T {
    halley(halley(T::from_fn(|l| seed(a.lane(l))), a), a)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::contact::lanes::check::rng;
    use rand::Rng;

    /// Relative error against the correctly rounded `f64::cbrt`.
    fn error(a: f64) -> f64 {
        (cube_root(a) / a.cbrt() - 1.0).abs()
    }

    #[test]
    fn within_2e_14_of_the_correctly_rounded_root() {
        let mut rng = rng(5);
        let mut worst: f64 = 0.0;
        for _ in 0..2_000_000 {
            // Uniform on (0, 1], and log-uniform down to 2^-53 (a sliding
            // contact's 1 - x) and across the whole range.
            for a in [
                1.0 - rng.r#gen::<f64>(),
                10f64.powf(rng.gen_range(-16.0..0.0)),
                10f64.powf(rng.gen_range(-210.0..210.0)),
            ] {
                worst = worst.max(error(a));
            }
        }
        for a in [
            1.0,
            0.5,
            0.125,
            8.0,
            27.0,
            f64::EPSILON / 2.0,
            2f64.powi(-700),
            2f64.powi(700),
        ] {
            worst = worst.max(error(a));
        }
        assert!(worst < 2e-14, "largest relative error {worst:e}");
        // Not a loose bound: the seed alone is off by percents.
        assert!(worst > 1e-17);
        assert!((seed(0.3) / 0.3f64.cbrt() - 1.0).abs() > 1e-4);
    }

    #[test]
    fn exact_cubes_and_powers_of_eight() {
        for (a, root) in [(1.0, 1.0), (0.125, 0.5), (8.0, 2.0), (0.001, 0.1)] {
            assert!((cube_root(a) - root).abs() <= 2e-14 * root, "{a}");
        }
    }

    fn lanes_give_the_scalar_bits<T: Lane>() {
        let mut rng = rng(9);
        for _ in 0..100_000 {
            let a: Vec<f64> = (0..T::N)
                .map(|l| match l % 2 {
                    0 => 1.0 - rng.r#gen::<f64>(),
                    _ => 10f64.powf(rng.gen_range(-16.0..0.0)),
                })
                .collect();
            let lanes = cube_root_lanes(T::from_fn(|l| a[l]));
            for (l, &a) in a.iter().enumerate() {
                assert_eq!(lanes.lane(l).to_bits(), cube_root(a).to_bits(), "{a}");
            }
        }
    }

    #[test]
    fn two_lanes_give_the_scalar_bits() {
        lanes_give_the_scalar_bits::<wide::f64x2>();
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn four_lanes_give_the_scalar_bits() {
        if crate::engine::contact::lanes_avx::available() {
            lanes_give_the_scalar_bits::<crate::engine::contact::lanes_avx::F64x4>();
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn eight_lanes_give_the_scalar_bits() {
        if crate::engine::contact::lanes_avx512::available() {
            lanes_give_the_scalar_bits::<crate::engine::contact::lanes_avx512::F64x8>();
        }
    }
}
