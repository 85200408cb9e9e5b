//! Two contacts in the two lanes of an SSE2 register (`wide::f64x2`), for
//! the laws' `contact_forces_lanes`. Each operation is the scalar one per lane,
//! in nalgebra's order, so a lane gives the scalar code's bits.

use wide::f64x2;

use super::{ContactForce, ContactHistory, ContactKinematics};
use crate::engine::particles::Vec3;

/// Two 3-vectors, one per lane.
#[derive(Clone, Copy)]
pub struct Vec3x2 {
    pub x: f64x2,
    pub y: f64x2,
    pub z: f64x2,
}

// Named methods, not operator traits: each is one lane-wise operation in
// nalgebra's order, and the law files read as the scalar code.
#[allow(clippy::should_implement_trait)]
impl Vec3x2 {
    #[inline(always)]
    pub fn gather(a: &Vec3, b: &Vec3) -> Self {
        Self {
            x: f64x2::new([a.x, b.x]),
            y: f64x2::new([a.y, b.y]),
            z: f64x2::new([a.z, b.z]),
        }
    }

    pub const ZERO: Self = Self {
        x: f64x2::ZERO,
        y: f64x2::ZERO,
        z: f64x2::ZERO,
    };

    #[inline(always)]
    pub fn lanes(self) -> [Vec3; 2] {
        let (x, y, z) = (self.x.to_array(), self.y.to_array(), self.z.to_array());
        [Vec3::new(x[0], y[0], z[0]), Vec3::new(x[1], y[1], z[1])]
    }

    /// `(a_x b_x + a_y b_y) + a_z b_z`, nalgebra's order for `Vector3::dot`.
    #[inline(always)]
    pub fn dot(self, o: Self) -> f64x2 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    /// `sqrt(dot(self, self))` (nalgebra adds it to +0, which keeps a sum of squares).
    #[inline(always)]
    pub fn norm(self) -> f64x2 {
        self.dot(self).sqrt()
    }

    #[inline(always)]
    pub fn scale(self, s: f64x2) -> Self {
        Self {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }

    #[inline(always)]
    pub fn sub(self, o: Self) -> Self {
        Self {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }

    #[inline(always)]
    pub fn add(self, o: Self) -> Self {
        Self {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }

    /// `v / s` per component (nalgebra divides, it does not multiply by 1/s).
    #[inline(always)]
    pub fn div(self, s: f64x2) -> Self {
        Self {
            x: self.x / s,
            y: self.y / s,
            z: self.z / s,
        }
    }

    /// `a x b` in nalgebra's order.
    #[inline(always)]
    pub fn cross(self, b: Self) -> Self {
        Self {
            x: self.y * b.z - self.z * b.y,
            y: self.z * b.x - self.x * b.z,
            z: self.x * b.y - self.y * b.x,
        }
    }

    /// `-v`: the sign bits flipped (as scalar negation, `-0` included).
    #[inline(always)]
    pub fn neg(self) -> Self {
        let sign = f64x2::splat(-0.0);
        Self {
            x: self.x ^ sign,
            y: self.y ^ sign,
            z: self.z ^ sign,
        }
    }

    /// Per lane: `a` where `mask` is set, else `b`.
    #[inline(always)]
    pub fn select(mask: f64x2, a: Self, b: Self) -> Self {
        Self {
            x: mask.blend(a.x, b.x),
            y: mask.blend(a.y, b.y),
            z: mask.blend(a.z, b.z),
        }
    }
}

/// [`ContactKinematics`] of two contacts, one per lane.
#[derive(Clone, Copy)]
pub struct KinematicsX2 {
    pub normal: Vec3x2,
    pub overlap: f64x2,
    pub overlap_rate: f64x2,
    pub tangential_velocity: Vec3x2,
    pub dt: f64x2,
}

impl KinematicsX2 {
    #[inline(always)]
    pub fn gather(k: [&ContactKinematics; 2]) -> Self {
        let lanes = |f: fn(&ContactKinematics) -> f64| f64x2::new([f(k[0]), f(k[1])]);
        Self {
            normal: Vec3x2::gather(&k[0].normal, &k[1].normal),
            overlap: lanes(|k| k.overlap),
            overlap_rate: lanes(|k| k.overlap_rate),
            tangential_velocity: Vec3x2::gather(
                &k[0].tangential_velocity,
                &k[1].tangential_velocity,
            ),
            dt: lanes(|k| k.dt),
        }
    }

    #[inline(always)]
    pub fn lanes(&self) -> [ContactKinematics; 2] {
        let (n, t) = (self.normal.lanes(), self.tangential_velocity.lanes());
        let (alpha, rate, dt) = (
            self.overlap.to_array(),
            self.overlap_rate.to_array(),
            self.dt.to_array(),
        );
        [0, 1].map(|l| ContactKinematics {
            normal: n[l],
            overlap: alpha[l],
            overlap_rate: rate[l],
            tangential_velocity: t[l],
            dt: dt[l],
        })
    }
}

/// [`ContactForce`] of two contacts, one per lane.
#[derive(Clone, Copy)]
pub struct ForceX2 {
    pub normal: f64x2,
    pub tangential: Vec3x2,
}

impl ForceX2 {
    #[inline(always)]
    pub fn gather(f: [ContactForce; 2]) -> Self {
        Self {
            normal: f64x2::new([f[0].normal, f[1].normal]),
            tangential: Vec3x2::gather(&f[0].tangential, &f[1].tangential),
        }
    }

    #[inline(always)]
    pub fn lanes(&self) -> [ContactForce; 2] {
        let (n, t) = (self.normal.to_array(), self.tangential.lanes());
        [0, 1].map(|l| ContactForce {
            normal: n[l],
            tangential: t[l],
        })
    }
}

#[inline(always)]
pub(super) fn pair(f: impl Fn(&ContactHistory) -> f64, h: [&ContactHistory; 2]) -> f64x2 {
    f64x2::new([f(h[0]), f(h[1])])
}

/// All-ones lanes where `b` holds.
#[inline(always)]
pub(super) fn mask(b: [bool; 2]) -> f64x2 {
    let on = f64::from_bits(u64::MAX);
    f64x2::new([if b[0] { on } else { 0.0 }, if b[1] { on } else { 0.0 }])
}

#[inline(always)]
pub(super) fn lane_bools(m: f64x2) -> [bool; 2] {
    let bits = m.move_mask();
    [bits & 1 != 0, bits & 2 != 0]
}

/// Checks that a law's `contact_forces_lanes` gives the bits of two scalar calls.
#[cfg(test)]
pub(super) mod check {
    use super::super::{ContactForce, ContactHistory, ContactKinematics, ContactLaw};
    use super::KinematicsX2;
    use crate::engine::particles::Vec3;
    use rand::{Rng, SeedableRng};

    /// A random unit vector.
    pub fn unit(rng: &mut impl Rng) -> Vec3 {
        let v = Vec3::new(
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        );
        v / v.norm()
    }

    fn bits(f: &ContactForce, h: &ContactHistory) -> [u64; 11] {
        let (t, s) = (f.tangential, h.tangential);
        let mut out = [
            f.normal,
            t.x,
            t.y,
            t.z,
            h.alpha_max,
            h.normal_force,
            s.x,
            s.y,
            s.z,
            h.turning_point,
            0.0,
        ]
        .map(f64::to_bits);
        out[10] = u64::from(h.loading);
        out
    }

    /// `pairs` pairs of contacts from `case`, each stepped 3 times (so that
    /// the histories evolve) both ways; asserts equal bits at every step.
    pub fn lanes_match_scalar<L: ContactLaw, R: Rng>(
        law: &L,
        rng: &mut R,
        case: impl Fn(&mut R) -> (ContactKinematics, ContactHistory),
        pairs: usize,
    ) {
        for _ in 0..pairs {
            let (k0, h0) = case(rng);
            let (k1, h1) = case(rng);
            let (mut s0, mut s1, mut v0, mut v1) = (h0, h1, h0, h1);
            for _ in 0..3 {
                let f0 = law.contact_force(&k0, &mut s0);
                let f1 = law.contact_force(&k1, &mut s1);
                let k = KinematicsX2::gather([&k0, &k1]);
                let [g0, g1] = law.contact_forces_lanes(&k, [&mut v0, &mut v1]).lanes();
                assert_eq!(bits(&f0, &s0), bits(&g0, &v0), "lane 0: {k0:?} {h0:?}");
                assert_eq!(bits(&f1, &s1), bits(&g1, &v1), "lane 1: {k1:?} {h1:?}");
            }
        }
    }

    /// The seeded generator of these checks.
    pub fn rng(seed: u64) -> rand_chacha::ChaCha8Rng {
        rand_chacha::ChaCha8Rng::seed_from_u64(seed)
    }
}
