//! Contacts in the lanes of a SIMD register, for the laws'
//! `contact_forces_lanes`: two in SSE2's `wide::f64x2` (baseline x86-64),
//! four in AVX's [`F64x4`](super::lanes_avx::F64x4) and eight in
//! AVX-512's [`F64x8`](super::lanes_avx512::F64x8) where the CPU has them.
//! Each operation is the scalar one per lane, in nalgebra's order, so a lane
//! gives the scalar code's bits whatever the width.

use std::ops::{Add, BitAnd, BitOr, BitXor, Div, Mul, Sub};

use wide::{CmpEq, CmpGe, CmpGt, CmpLe, CmpLt, f64x2};

use super::ContactHistory;
#[cfg(test)]
use super::ContactKinematics;
use crate::engine::particles::Vec3;

/// How many contacts the force pass's laws evaluate at once: 2 (SSE2, any
/// x86-64), 4 (AVX, where this CPU has it) or 8 (AVX-512F and DQ). Every
/// width gives the same bits; only the speed differs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LaneWidth(usize);

impl LaneWidth {
    /// Two lanes (SSE2).
    pub const TWO: Self = Self(2);

    /// The widest this CPU runs (8 over 4: 1.05–1.17× the dense
    /// annulus's steps with Walton–Braun, BENCHMARKS.md session 25).
    pub fn fastest() -> Self {
        Self::new(8).or(Self::new(4)).unwrap_or(Self::TWO)
    }

    /// `lanes` contacts at once, if this CPU runs that width.
    pub fn new(lanes: usize) -> Result<Self, String> {
        match lanes {
            2 => Ok(Self::TWO),
            4 if super::lanes_avx::available() => Ok(Self(4)),
            4 => Err("4 lanes need AVX, which this CPU lacks; allowed: 2".into()),
            8 if super::lanes_avx512::available() => Ok(Self(8)),
            8 => Err(format!(
                "8 lanes need AVX-512F and DQ, which this CPU lacks; allowed: {}",
                if super::lanes_avx::available() {
                    "2, 4"
                } else {
                    "2"
                }
            )),
            _ => Err(format!(
                "{lanes} lanes: allowed are 2, 4 (where the CPU has AVX) and 8 (AVX-512F and DQ)"
            )),
        }
    }

    /// Contacts at once.
    pub fn lanes(self) -> usize {
        self.0
    }

    /// Whether the CPU has AVX: a width of 4 or 8 is made only where it
    /// does ([`Self::new`]), so the code compiled for AVX may run.
    pub fn avx(self) -> bool {
        self.0 >= 4
    }
}

impl Default for LaneWidth {
    fn default() -> Self {
        Self::fastest()
    }
}

/// The five ordered, quiet compares of an x86 [`Lane`] impl, from the
/// impl's module's `compare::<PREDICATE>(a, b)` (all-ones or all-zero lanes).
#[cfg(target_arch = "x86_64")]
macro_rules! ordered_compares {
    () => {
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
    };
}
#[cfg(target_arch = "x86_64")]
pub(super) use ordered_compares;

/// One contact quantity in each of `N` lanes. Compares give all-ones or
/// all-zero lanes, and `blend` takes a lane of `t` where the mask is set.
pub trait Lane:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + BitAnd<Output = Self>
    + BitOr<Output = Self>
    + BitXor<Output = Self>
{
    /// Contacts per register.
    const N: usize;
    const ZERO: Self;
    const ONE: Self;
    fn splat(x: f64) -> Self;
    /// Lane `l` is `f(l)`, called for `l = 0, 1, ..` in order.
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self;
    /// Lane `l` (`l < N`).
    fn lane(self, l: usize) -> f64;
    /// One `U` per lane.
    type Array<U: Copy>: Copy + AsRef<[U]> + AsMut<[U]>;
    /// `[u; N]`.
    fn array<U: Copy>(u: U) -> Self::Array<U>;
    /// The lanes (one store: read lanes by a runtime index from it, not
    /// with [`Self::lane`]).
    fn to_lanes(self) -> Self::Array<f64>;
    fn sqrt(self) -> Self;
    fn abs(self) -> Self;
    fn cmp_ge(self, o: Self) -> Self;
    fn cmp_gt(self, o: Self) -> Self;
    fn cmp_lt(self, o: Self) -> Self;
    fn cmp_le(self, o: Self) -> Self;
    fn cmp_eq(self, o: Self) -> Self;
    /// Per lane: `t` where `self` (a mask) is set, else `f`.
    fn blend(self, t: Self, f: Self) -> Self;
    /// Bit `l` set where lane `l`'s sign bit is (a mask's set lanes).
    fn mask_bits(self) -> u32;

    /// The x, y and z of `*v(l)` in lanes (SSE2: field by field; AVX and
    /// AVX-512: each three-vector in one load, then a transpose). Pure
    /// data movement: the same bits at every width.
    #[inline(always)]
    fn gather3<'a>(v: impl Fn(usize) -> &'a Vec3) -> [Self; 3] {
        [
            Self::from_fn(|l| v(l).x),
            Self::from_fn(|l| v(l).y),
            Self::from_fn(|l| v(l).z),
        ]
    }

    /// The four f64 of `*v(l)` in lanes (AVX: each in one load, then a
    /// 4 x 4 transpose). Pure data movement: the same bits at every width.
    #[inline(always)]
    fn gather4<'a>(v: impl Fn(usize) -> &'a [f64; 4]) -> [Self; 4] {
        [
            Self::from_fn(|l| v(l)[0]),
            Self::from_fn(|l| v(l)[1]),
            Self::from_fn(|l| v(l)[2]),
            Self::from_fn(|l| v(l)[3]),
        ]
    }

    /// `[f(0), f(1), ..]`, called in lane order.
    #[inline(always)]
    fn array_from_fn<U: Copy>(f: impl Fn(usize) -> U) -> Self::Array<U> {
        let mut a = Self::array(f(0));
        for (l, u) in a.as_mut().iter_mut().enumerate().skip(1) {
            *u = f(l);
        }
        a
    }
}

impl Lane for f64x2 {
    const N: usize = 2;
    const ZERO: Self = f64x2::ZERO;
    const ONE: Self = f64x2::ONE;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        f64x2::splat(x)
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        let a = f(0);
        f64x2::new([a, f(1)])
    }
    #[inline(always)]
    fn lane(self, l: usize) -> f64 {
        self.to_array()[l]
    }
    type Array<U: Copy> = [U; 2];
    #[inline(always)]
    fn array<U: Copy>(u: U) -> [U; 2] {
        [u; 2]
    }
    #[inline(always)]
    fn to_lanes(self) -> [f64; 2] {
        self.to_array()
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64x2::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64x2::abs(self)
    }
    #[inline(always)]
    fn cmp_ge(self, o: Self) -> Self {
        CmpGe::cmp_ge(self, o)
    }
    #[inline(always)]
    fn cmp_gt(self, o: Self) -> Self {
        CmpGt::cmp_gt(self, o)
    }
    #[inline(always)]
    fn cmp_lt(self, o: Self) -> Self {
        CmpLt::cmp_lt(self, o)
    }
    #[inline(always)]
    fn cmp_le(self, o: Self) -> Self {
        CmpLe::cmp_le(self, o)
    }
    #[inline(always)]
    fn cmp_eq(self, o: Self) -> Self {
        CmpEq::cmp_eq(self, o)
    }
    #[inline(always)]
    fn blend(self, t: Self, f: Self) -> Self {
        f64x2::blend(self, t, f)
    }
    #[inline(always)]
    fn mask_bits(self) -> u32 {
        self.move_mask() as u32
    }
}

/// Three-vectors, one per lane.
#[derive(Clone, Copy)]
pub struct LaneVec3<T> {
    pub x: T,
    pub y: T,
    pub z: T,
}

// Named methods, not operator traits: each is one lane-wise operation in
// nalgebra's order, and the law files read as the scalar code.
#[allow(clippy::should_implement_trait)]
impl<T: Lane> LaneVec3<T> {
    /// Lane `l` is `f(l)`, called once per lane.
    #[inline(always)]
    pub fn from_fn(f: impl Fn(usize) -> Vec3) -> Self {
        let v = T::array_from_fn(f);
        Self::gather(|l| &v.as_ref()[l])
    }

    /// Lane `l` is `*f(l)`, read in place (`f` an address: no copy).
    #[inline(always)]
    pub fn gather<'a>(f: impl Fn(usize) -> &'a Vec3) -> Self {
        let [x, y, z] = T::gather3(f);
        Self { x, y, z }
    }

    pub const ZERO: Self = Self {
        x: T::ZERO,
        y: T::ZERO,
        z: T::ZERO,
    };

    #[inline(always)]
    pub fn lane(self, l: usize) -> Vec3 {
        Vec3::new(self.x.lane(l), self.y.lane(l), self.z.lane(l))
    }

    /// [`Lane::to_lanes`] of each component: lane `l` is `Vec3(x[l], y[l], z[l])`.
    #[inline(always)]
    pub fn to_lanes(self) -> [T::Array<f64>; 3] {
        [self.x.to_lanes(), self.y.to_lanes(), self.z.to_lanes()]
    }

    /// `(a_x b_x + a_y b_y) + a_z b_z`, nalgebra's order for `Vector3::dot`.
    #[inline(always)]
    pub fn dot(self, o: Self) -> T {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    /// `sqrt(dot(self, self))` (nalgebra adds it to +0, which keeps a sum of squares).
    #[inline(always)]
    pub fn norm(self) -> T {
        self.dot(self).sqrt()
    }

    #[inline(always)]
    pub fn scale(self, s: T) -> Self {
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
    pub fn div(self, s: T) -> Self {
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
        let sign = T::splat(-0.0);
        Self {
            x: self.x ^ sign,
            y: self.y ^ sign,
            z: self.z ^ sign,
        }
    }

    /// Per lane: `a` where `mask` is set, else `b`.
    #[inline(always)]
    pub fn select(mask: T, a: Self, b: Self) -> Self {
        Self {
            x: mask.blend(a.x, b.x),
            y: mask.blend(a.y, b.y),
            z: mask.blend(a.z, b.z),
        }
    }
}

/// [`ContactKinematics`], one contact per lane.
#[derive(Clone, Copy)]
pub struct LaneKinematics<T> {
    pub normal: LaneVec3<T>,
    pub overlap: T,
    pub overlap_rate: T,
    pub tangential_velocity: LaneVec3<T>,
    pub dt: T,
}

impl<T: Lane> LaneKinematics<T> {
    /// Per lane: `a`'s kinematics where `mask` is set, else `b`'s.
    #[inline(always)]
    pub fn select(mask: T, a: &Self, b: &Self) -> Self {
        Self {
            normal: LaneVec3::select(mask, a.normal, b.normal),
            overlap: mask.blend(a.overlap, b.overlap),
            overlap_rate: mask.blend(a.overlap_rate, b.overlap_rate),
            tangential_velocity: LaneVec3::select(
                mask,
                a.tangential_velocity,
                b.tangential_velocity,
            ),
            dt: mask.blend(a.dt, b.dt),
        }
    }

    /// Lane `l` is `*k(l)`, read in place (the checks' scalar cases; the
    /// force pass makes its kinematics in lanes).
    #[cfg(test)]
    pub fn gather<'a>(k: impl Fn(usize) -> &'a ContactKinematics) -> Self {
        Self {
            normal: LaneVec3::gather(|l| &k(l).normal),
            overlap: T::from_fn(|l| k(l).overlap),
            overlap_rate: T::from_fn(|l| k(l).overlap_rate),
            tangential_velocity: LaneVec3::gather(|l| &k(l).tangential_velocity),
            dt: T::from_fn(|l| k(l).dt),
        }
    }

    #[cfg(test)]
    pub fn lane(&self, l: usize) -> ContactKinematics {
        ContactKinematics {
            normal: self.normal.lane(l),
            overlap: self.overlap.lane(l),
            overlap_rate: self.overlap_rate.lane(l),
            tangential_velocity: self.tangential_velocity.lane(l),
            dt: self.dt.lane(l),
        }
    }
}

/// [`ContactForce`](super::ContactForce), one contact per lane.
#[derive(Clone, Copy)]
pub struct LaneForce<T> {
    pub normal: T,
    pub tangential: LaneVec3<T>,
}

#[cfg(test)]
impl<T: Lane> LaneForce<T> {
    pub fn lane(&self, l: usize) -> super::ContactForce {
        super::ContactForce {
            normal: self.normal.lane(l),
            tangential: self.tangential.lane(l),
        }
    }
}

/// Lane `l` is `f(h[l])`.
#[inline(always)]
pub(super) fn per_contact<T: Lane>(f: impl Fn(&ContactHistory) -> f64, h: &[ContactHistory]) -> T {
    T::from_fn(|l| f(&h[l]))
}

/// All-ones lanes where `b(l)` holds.
#[inline(always)]
pub(crate) fn mask<T: Lane>(b: impl Fn(usize) -> bool) -> T {
    let on = f64::from_bits(u64::MAX);
    T::from_fn(|l| if b(l) { on } else { 0.0 })
}

/// Whether lane `l` of mask `m` is set.
#[inline(always)]
pub(super) fn lane_set<T: Lane>(m: T, l: usize) -> bool {
    m.mask_bits() & (1 << l) != 0
}

/// Checks that a law's `contact_forces_lanes` gives the bits of two scalar calls.
#[cfg(test)]
pub(super) mod check {
    use super::super::{ContactForce, ContactHistory, ContactKinematics, ContactLaw};
    use super::{Lane, LaneKinematics};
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

    /// The kinematics of a contact whose relative velocity is `v` (its
    /// tangential part kept), with `dt` = 1 µs.
    pub fn contact(normal: Vec3, overlap: f64, overlap_rate: f64, v: Vec3) -> ContactKinematics {
        ContactKinematics {
            normal,
            overlap,
            overlap_rate,
            tangential_velocity: v - normal * v.dot(&normal),
            dt: 1e-6,
        }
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

    /// `groups` groups of `T::N` contacts from `case`, each stepped 3 times
    /// (so that the histories evolve) both ways; asserts equal bits at
    /// every step.
    pub fn lanes_match_scalar<T: Lane, L: ContactLaw, R: Rng>(
        law: &L,
        rng: &mut R,
        case: &impl Fn(&mut R) -> (ContactKinematics, ContactHistory),
        groups: usize,
    ) {
        for _ in 0..groups {
            let cases: Vec<_> = (0..T::N).map(|_| case(rng)).collect();
            let k: Vec<ContactKinematics> = cases.iter().map(|c| c.0).collect();
            let mut scalar: Vec<ContactHistory> = cases.iter().map(|c| c.1).collect();
            let mut lanes = scalar.clone();
            for _ in 0..3 {
                let f: Vec<ContactForce> = (k.iter().zip(&mut scalar))
                    .map(|(k, h)| law.contact_force(k, h))
                    .collect();
                let old = lanes.clone();
                let new = |l: usize, h: ContactHistory| lanes[l] = h;
                let g =
                    law.contact_forces_lanes::<T>(&LaneKinematics::gather(|l| &k[l]), &old, new);
                for (l, (k, h)) in cases.iter().enumerate() {
                    let (f, g) = (bits(&f[l], &scalar[l]), bits(&g.lane(l), &lanes[l]));
                    assert_eq!(f, g, "lane {l} of {}: {k:?} {h:?}", T::N);
                }
            }
        }
    }

    /// [`lanes_match_scalar`] at two lanes, and at four where the CPU has AVX.
    pub fn every_width_matches_scalar<L: ContactLaw, R: Rng>(
        law: &L,
        rng: &mut R,
        case: impl Fn(&mut R) -> (ContactKinematics, ContactHistory),
        groups: usize,
    ) {
        lanes_match_scalar::<wide::f64x2, _, _>(law, rng, &case, groups);
        if super::super::lanes_avx::available() {
            lanes_match_scalar::<super::super::lanes_avx::F64x4, _, _>(law, rng, &case, groups);
        }
        #[cfg(target_arch = "x86_64")]
        if super::super::lanes_avx512::available() {
            lanes_match_scalar::<super::super::lanes_avx512::F64x8, _, _>(law, rng, &case, groups);
        }
    }

    /// Each operation of `T`'s lanes against SSE2's two, on values that
    /// include ±0, NaN, infinities and subnormals (`T::N` even).
    pub fn ops_give_the_bits_of_two<T: Lane>() {
        use wide::f64x2;
        let v = [
            1.5,
            -0.0,
            0.0,
            f64::NAN,
            f64::INFINITY,
            -2.25e-310,
            3.0,
            -7.0e10,
            f64::NEG_INFINITY,
        ];
        let wide = |i: usize| T::from_fn(|l| v[(i + l) % v.len()]);
        let two = |i: usize, h: usize| f64x2::from_fn(|l| v[(i + 2 * h + l) % v.len()]);
        type Op<T> = fn(T, T) -> T;
        let ops: [(Op<T>, Op<f64x2>); 11] = [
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
                for (k, (op, op2)) in ops.iter().enumerate() {
                    let r = op(wide(i), wide(j));
                    for h in 0..T::N / 2 {
                        let r2 = op2(two(i, h), two(j, h));
                        for l in 0..2 {
                            let (a, b) = (r.lane(2 * h + l), r2.lane(l));
                            assert_eq!(a.to_bits(), b.to_bits(), "op {k} at {i}, {j}");
                        }
                    }
                }
                let m = wide(i).cmp_ge(wide(j));
                let bits = (0..T::N).map(|l| u32::from(m.lane(l).to_bits() >> 63 == 1) << l);
                assert_eq!(m.mask_bits(), bits.sum::<u32>());
            }
        }
        gather3_moves_the_bits::<T>(&v);
        gather4_moves_the_bits::<T>(&v);
    }

    /// [`Lane::gather4`] against the field-by-field gather: `[f64; 4]`
    /// records made from `v`, one per lane, in scattered order.
    fn gather4_moves_the_bits<T: Lane>(v: &[f64]) {
        let records: Vec<[f64; 4]> = (0..2 * v.len())
            .map(|k| std::array::from_fn(|a| v[(k / (a + 1) + 3 * a) % v.len()]))
            .collect();
        for start in 0..records.len() {
            let pick = |l: usize| (start + 7 * l) % records.len();
            let lanes = T::gather4(|l| &records[pick(l)]);
            for (a, lanes) in lanes.iter().enumerate() {
                for l in 0..T::N {
                    let want = records[pick(l)][a];
                    assert_eq!(
                        lanes.lane(l).to_bits(),
                        want.to_bits(),
                        "field {a}, lane {l}"
                    );
                }
            }
        }
    }

    /// [`Lane::gather3`] against the field-by-field gather: three-vectors
    /// from `v` (signed zeros, NaN, subnormals), one per lane, in scattered
    /// order, the array's last element included (the loads stop at its z).
    fn gather3_moves_the_bits<T: Lane>(v: &[f64]) {
        let vecs: Vec<Vec3> = (0..2 * v.len())
            .map(|k| {
                Vec3::new(
                    v[k % v.len()],
                    v[(k / 2 + 3) % v.len()],
                    v[(k / 3 + 5) % v.len()],
                )
            })
            .collect();
        let last = vecs.len() - 1;
        for start in 0..vecs.len() {
            let pick = |l: usize| {
                if l == 1 {
                    last
                } else {
                    (start + 5 * l) % vecs.len()
                }
            };
            let lanes = T::gather3(|l| &vecs[pick(l)]);
            for (a, lanes) in lanes.iter().enumerate() {
                for l in 0..T::N {
                    let want = vecs[pick(l)][a];
                    assert_eq!(
                        lanes.lane(l).to_bits(),
                        want.to_bits(),
                        "axis {a}, lane {l}"
                    );
                }
            }
        }
    }

    /// The seeded generator of these checks.
    pub fn rng(seed: u64) -> rand_chacha::ChaCha8Rng {
        rand_chacha::ChaCha8Rng::seed_from_u64(seed)
    }
}
