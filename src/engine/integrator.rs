//! Leapfrog Verlet integration of translation and rotation (SPEC §4).
//!
//! `v(t + dt/2) = v(t - dt/2) + (F(t)/m + g) dt`, `x(t + dt) = x(t) + v(t + dt/2) dt`,
//! `w(t + dt/2) = w(t - dt/2) + tau(t) / I dt`. The force pass sums each
//! sphere's contact forces and torques within its block; the drift adds
//! those from contacts with spheres of earlier blocks (in contact order: the
//! sums do not depend on the thread count), then kicks the spheres with a
//! sum, adds gravity and advances every sphere.

use super::boundary::Domain;
use super::neighbours::{ContactSum, ForceBlock, LaterContact, Touched};
use super::particles::Vec3;
use wide::{CmpGe, CmpLt, f64x2};

/// Moves wall spheres with their imposed velocity, wrapping on periodic
/// axes; returns their largest `|v|^2` [m^2/s^2].
pub(super) fn move_walls(ps: &mut [Vec3], vs: &[Vec3], domain: &Domain, dt: f64) -> f64 {
    // Inside the cell on periodic axes, anywhere on the others: no wrap.
    let (mut lo, mut hi) = (Vec3::repeat(f64::NEG_INFINITY), Vec3::repeat(f64::INFINITY));
    for a in (0..3).filter(|&a| domain.periodic[a]) {
        lo[a] = domain.lo[a];
        hi[a] = domain.lo[a] + domain.lengths[a];
    }
    let no_wrap = BoxLanes::new(&lo, &hi);
    // Branch-free with four running maxima, as `advance_spheres` (one
    // `f64::max` chain cost ~12 cycles a wall sphere), kept in registers
    // (indexed by `k % 4` they were on the stack); the rare wrap in a
    // second pass.
    let one = |(p, v): (&mut Vec3, &Vec3), m: &mut f64, inside: &mut f64x2| {
        let v2 = v.norm_squared();
        *m = if v2 > *m { v2 } else { *m };
        let pk = *p + v * dt;
        *p = pk;
        *inside &= no_wrap.inside(&pk, 0.0);
    };
    let [mut m0, mut m1, mut m2, mut m3] = [0.0f64; 4];
    let [mut in0, mut in1] = [BoxLanes::ALL; 2];
    let mut walls = ps.iter_mut().zip(vs);
    while let Some(w) = walls.next() {
        one(w, &mut m0, &mut in0);
        let Some(w) = walls.next() else { break };
        one(w, &mut m1, &mut in1);
        let Some(w) = walls.next() else { break };
        one(w, &mut m2, &mut in0);
        let Some(w) = walls.next() else { break };
        one(w, &mut m3, &mut in1);
    }
    if !BoxLanes::all(in0 & in1) {
        for (p, v) in ps.iter_mut().zip(vs) {
            if !BoxLanes::all(no_wrap.inside(p, 0.0)) {
                let mut image = [0; 3];
                // Walls are not sheared through y: the imposed velocity stays.
                let mut v_image = *v;
                domain.wrap(p, &mut v_image, &mut image);
            }
        }
    }
    m0.max(m1).max(m2.max(m3))
}

/// What one integration step observed.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct IntegrationReport {
    /// Largest speed of a free sphere after the step [m/s].
    pub max_speed: f64,
    /// Largest displacement of a free sphere since the last neighbour build
    /// [m], when the step was asked to measure it.
    pub max_displacement: Option<f64>,
    /// Lowest index of a sphere with a non-finite state or outside the bounds.
    pub first_bad: Option<usize>,
    /// Largest speed of a wall sphere [m/s].
    pub max_wall_speed: f64,
}

impl IntegrationReport {
    pub(super) fn merge(a: Self, b: Self) -> Self {
        Self {
            max_speed: a.max_speed.max(b.max_speed),
            max_displacement: match (a.max_displacement, b.max_displacement) {
                (Some(x), Some(y)) => Some(x.max(y)),
                (x, y) => x.or(y),
            },
            first_bad: a.first_bad.into_iter().chain(b.first_bad).min(),
            max_wall_speed: a.max_wall_speed.max(b.max_wall_speed),
        }
    }
}

/// Environment of the step that is the same for every sphere.
#[derive(Clone, Copy, Debug)]
pub struct StepContext<'a> {
    pub domain: &'a Domain,
    pub gravity: Vec3,
    pub dt: f64,
    /// Allowed region on non-periodic axes (leaving it is an instability).
    pub bounds: (Vec3, Vec3),
}

/// Appends to `group` (the chunks `first..first + group.len()`) the
/// references `(b, index)` of block b's contacts `later` whose partner j
/// it holds, in index order.
#[inline]
pub(super) fn index_block(
    b: usize,
    later: &[LaterContact],
    chunk: ForceBlock,
    first: usize,
    group: &mut [Vec<[u32; 2]>],
) {
    for (k, c) in later.iter().enumerate() {
        // Below `first` wraps past the group: one bound check for both ends.
        let c = (c.j as usize >> chunk.shift()).wrapping_sub(first);
        if let Some(list) = group.get_mut(c) {
            list.push([b as u32, k as u32]);
        }
    }
}

/// What every drift chunk reads.
pub(super) struct DriftShared<'a> {
    pub inv_mass: &'a [f64],
    pub inv_inertia: &'a [f64],
    /// Per block, its contacts with a free partner j of a later block
    /// (those of the blocks before the chunk's end at least).
    pub later: &'a [Vec<LaterContact>],
    /// `g dt` [m/s].
    pub gravity_dt: Vec3,
    pub measure_displacement: bool,
    pub ctx: &'a StepContext<'a>,
    /// Spheres per chunk (the force block).
    pub chunk: ForceBlock,
    /// Whether the drift runs its AVX build: the force pass's
    /// [`LaneWidth::avx`](super::contact::lanes::LaneWidth::avx).
    pub avx: bool,
}

/// The state arrays of one drift chunk.
pub(super) struct ChunkSlices<'a> {
    pub ps: &'a mut [Vec3],
    pub vs: &'a mut [Vec3],
    pub ws: &'a mut [Vec3],
    pub ims: &'a mut [[i32; 3]],
    pub p0s: &'a [Vec3],
    pub sums: &'a mut [ContactSum],
    /// Which of the chunk's spheres have a contact sum (one element).
    pub touched: &'a mut [Touched],
}

/// The drift of chunk `chunk` (spheres `chunk * shared.chunk ..`):
/// completes its spheres' contact sums (from the force pass) with the
/// contacts of earlier blocks whose partner j it holds, `from_partners`,
/// lists of `(block, index)` references into `shared.later` that together
/// are in contact order (as [`index_block`] makes them); applies them
/// (`v += F dt / m`, `w += tau dt / I`), adds gravity and advances each
/// sphere one leapfrog step; reports the largest speed squared and, when
/// asked, the largest squared distance from `build_position` (minimum
/// image); checks that every sphere stays finite and inside the allowed
/// region.
pub(super) fn drift_chunk<'p>(
    chunk: usize,
    spheres: ChunkSlices,
    from_partners: impl IntoIterator<Item = &'p [[u32; 2]]>,
    shared: &DriftShared,
) -> IntegrationReport {
    #[cfg(target_arch = "x86_64")]
    if shared.avx {
        // SAFETY: the CPU has AVX (`LaneWidth::avx`).
        return unsafe { drift_chunk_avx(chunk, spheres, from_partners, shared) };
    }
    drift_chunk_baseline(chunk, spheres, from_partners, shared)
}

/// [`drift_chunk_baseline`] compiled for AVX (three-operand forms; no
/// fused multiply-adds, so the same bits).
///
/// # Safety
/// The CPU has AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
#[inline(never)]
unsafe fn drift_chunk_avx<'p>(
    chunk: usize,
    spheres: ChunkSlices,
    from_partners: impl IntoIterator<Item = &'p [[u32; 2]]>,
    shared: &DriftShared,
) -> IntegrationReport {
    drift_chunk_baseline(chunk, spheres, from_partners, shared)
}

#[inline(always)]
fn drift_chunk_baseline<'p>(
    chunk: usize,
    ChunkSlices {
        ps,
        vs,
        ws,
        ims,
        p0s,
        sums,
        touched,
    }: ChunkSlices,
    from_partners: impl IntoIterator<Item = &'p [[u32; 2]]>,
    shared: &DriftShared,
) -> IntegrationReport {
    let DriftShared {
        inv_mass,
        inv_inertia,
        later,
        gravity_dt,
        measure_displacement,
        ctx,
        ..
    } = *shared;
    let has_gravity = gravity_dt != Vec3::zeros();
    // Local copies: the stores below would otherwise force reloads.
    let domain = *ctx.domain;
    let ctx = StepContext {
        domain: &domain,
        ..*ctx
    };
    let first = chunk << shared.chunk.shift();
    let touched = &mut touched[0];
    add_from_earlier_blocks(later, from_partners, sums, touched, first);
    let m = vs.len();
    let kick = Kick {
        sums,
        touched,
        inv_mass: &inv_mass[first..first + m],
        inv_inertia: &inv_inertia[first..first + m],
    };
    let spin_bad = apply_contact_sums(&kick, vs, ws, ctx.dt);
    let (box_lo, box_hi) = no_wrap_box(&ctx);
    let (max_v2, bad) = if has_gravity {
        advance_spheres::<true>(ps, vs, ims, gravity_dt, &ctx, (&box_lo, &box_hi))
    } else {
        advance_spheres::<false>(ps, vs, ims, gravity_dt, &ctx, (&box_lo, &box_hi))
    };
    let first_bad = spin_bad.into_iter().chain(bad).min().map(|k| first + k);
    let max_d2 = measure_displacement.then(|| {
        let d2 = ps.iter().zip(p0s);
        d2.map(|(p, p0)| ctx.domain.min_image_wrapped(p - p0).norm_squared())
            .fold(0.0, |m: f64, d2| if d2 > m { d2 } else { m })
    });
    IntegrationReport {
        max_speed: max_v2,
        max_displacement: max_d2,
        first_bad,
        max_wall_speed: 0.0,
    }
}

/// Adds to the contact sums of a chunk (its spheres from `first` on) the
/// contacts `(block, index)` of earlier blocks whose partner j it holds, in
/// that order: `-F` and `l_j n x F_t` on j.
#[inline(always)]
fn add_from_earlier_blocks<'p>(
    later: &[Vec<LaterContact>],
    from_partners: impl IntoIterator<Item = &'p [[u32; 2]]>,
    sums: &mut [ContactSum],
    touched: &mut Touched,
    first: usize,
) {
    let all_started = ContactSum::all_started(touched, sums.len());
    for list in from_partners {
        for &[b, k] in list {
            let c = &later[b as usize][k as usize];
            let j = (c.j as usize).wrapping_sub(first);
            if all_started {
                ContactSum::add_started(sums, j, c.force_j, c.torque_j);
            } else {
                ContactSum::add(sums, touched, j, c.force_j, c.torque_j);
            }
        }
    }
}

/// The contact sums of a chunk's spheres, which of them have one, and their
/// inverse masses and inertias (slices of the chunk's length).
struct Kick<'a> {
    sums: &'a [ContactSum],
    touched: &'a Touched,
    inv_mass: &'a [f64],
    inv_inertia: &'a [f64],
}

/// `v += F dt / m`, `w += tau dt / I` of the chunk's spheres with a contact
/// sum, in index order. Returns the lowest index in the chunk whose spin
/// became non-finite (or overflowed: spins change only here, and a
/// non-finite spin stays non-finite).
#[inline(always)]
fn apply_contact_sums(kick: &Kick, vs: &mut [Vec3], ws: &mut [Vec3], dt: f64) -> Option<usize> {
    // Four slices of one length: one bounds check per index covers them.
    let m = vs.len();
    let (ws, sums) = (&mut ws[..m], &kick.sums[..m]);
    let (inv_mass, inv_inertia) = (&kick.inv_mass[..m], &kick.inv_inertia[..m]);
    let mut spin_bad = false;
    for (word, &bits) in kick.touched.iter().enumerate() {
        let mut bits = bits;
        while bits != 0 {
            let k = 64 * word + bits.trailing_zeros() as usize;
            bits &= bits - 1;
            let s = &sums[k];
            vs[k] += s.force * (inv_mass[k] * dt);
            // Tested in registers (as `advance_spheres`' speed).
            let w = ws[k] + s.torque * (inv_inertia[k] * dt);
            ws[k] = w;
            spin_bad |= !w.norm_squared().is_finite();
        }
    }
    // Which one is found after the kicks: a rare case, kept out of the loop.
    spin_bad
        .then(|| ws.iter().position(|w| !w.norm_squared().is_finite()))
        .flatten()
}

/// One box for the common case: inside the cell on periodic axes (no wrap
/// needed) and inside the allowed region on the others.
#[inline(always)]
fn no_wrap_box(ctx: &StepContext) -> (Vec3, Vec3) {
    let domain = ctx.domain;
    let mut box_lo = Vec3::zeros();
    let mut box_hi = Vec3::zeros();
    for a in 0..3 {
        if domain.periodic[a] {
            box_lo[a] = domain.lo[a];
            box_hi[a] = domain.lo[a] + domain.lengths[a];
        } else {
            box_lo[a] = ctx.bounds.0[a];
            box_hi[a] = ctx.bounds.1[a].next_up();
        }
    }
    (box_lo, box_hi)
}

/// The leapfrog drift of a chunk's spheres: `v += g dt` (with `GRAVITY`),
/// `x += v dt`, wrapped on periodic axes. Returns the largest `|v|^2` and
/// the lowest index (in the chunk) with a non-finite or too large state, or
/// outside the allowed region; `box_` is where no wrap is needed. The pass
/// is branch-free, with four running maxima (a single one is a chain of
/// dependent `maxsd` through the stack, ~8 cycles a sphere); a chunk with a
/// sphere outside the box (a rare step) is finished by [`wrap_and_check`].
#[inline(always)]
fn advance_spheres<const GRAVITY: bool>(
    ps: &mut [Vec3],
    vs: &mut [Vec3],
    ims: &mut [[i32; 3]],
    gravity_dt: Vec3,
    ctx: &StepContext,
    (box_lo, box_hi): (&Vec3, &Vec3),
) -> (f64, Option<usize>) {
    let lanes = BoxLanes::new(box_lo, box_hi);
    // One sphere: drifted, its `|v|^2` folded into `m` and its box test into
    // `inside` (`v` and `p` in registers, then stored: read back from
    // memory, `|v|^2` loaded v.y and v.z in one load across the two stores
    // of v, which cannot be forwarded, a stall a sphere: ~45 % of the drift
    // in `perf`).
    let one = |p: &mut Vec3, v: &mut Vec3, m: &mut f64, inside: &mut f64x2| {
        let mut vk = *v;
        if GRAVITY {
            vk += gravity_dt;
        }
        *v = vk;
        let pk = *p + vk * ctx.dt;
        *p = pk;
        let v2 = vk.norm_squared();
        // NaN fails every comparison: the box test also catches a non-finite p.
        *inside &= lanes.inside(&pk, v2);
        *m = if v2 > *m { v2 } else { *m };
    };
    // Four spheres at a time with their own maxima and two box masks, in
    // registers (indexed by `k % 4` they were kept on the stack); a max
    // and an `&` do not depend on their order.
    let mut max_v2 = [0.0f64; 4];
    let mut all_in = [BoxLanes::ALL; 2];
    let mut quads_p = ps.chunks_exact_mut(4);
    let mut quads_v = vs.chunks_exact_mut(4);
    for (p4, v4) in (&mut quads_p).zip(&mut quads_v) {
        let [m0, m1, m2, m3] = &mut max_v2;
        let [a0, a1] = &mut all_in;
        one(&mut p4[0], &mut v4[0], m0, a0);
        one(&mut p4[1], &mut v4[1], m1, a1);
        one(&mut p4[2], &mut v4[2], m2, a0);
        one(&mut p4[3], &mut v4[3], m3, a1);
    }
    for (k, (p, v)) in quads_p
        .into_remainder()
        .iter_mut()
        .zip(quads_v.into_remainder())
        .enumerate()
    {
        one(p, v, &mut max_v2[k], &mut all_in[k % 2]);
    }
    let all_in = all_in[0] & all_in[1];
    if BoxLanes::all(all_in) {
        let [a, b, c, d] = max_v2;
        return (a.max(b).max(c.max(d)), None);
    }
    wrap_and_check(ps, vs, ims, ctx, (box_lo, box_hi))
}

/// The end of [`advance_spheres`] for a chunk with a sphere outside the
/// no-wrap box or a non-finite speed: wraps those on periodic axes (which
/// may change an image's velocity), then returns the largest `|v|^2` and
/// the lowest bad index.
#[cold]
#[inline(never)]
fn wrap_and_check(
    ps: &mut [Vec3],
    vs: &mut [Vec3],
    ims: &mut [[i32; 3]],
    ctx: &StepContext,
    (box_lo, box_hi): (&Vec3, &Vec3),
) -> (f64, Option<usize>) {
    let mut max_v2: f64 = 0.0;
    let mut bad = None;
    let spheres = ps.iter_mut().zip(vs.iter_mut()).zip(ims.iter_mut());
    for (k, ((p, v), im)) in spheres.enumerate() {
        let mut ok = in_box(p, box_lo, box_hi);
        if !ok {
            ctx.domain.wrap(p, v, im);
            ok = all_finite(p) && inside(p, ctx);
        }
        // Non-finite (or absurdly large) velocity. Squared here, one
        // sqrt per step at the end (max commutes with sqrt).
        let v2 = v.norm_squared();
        ok &= v2 < f64::INFINITY;
        max_v2 = if v2 > max_v2 { v2 } else { max_v2 };
        if !ok && bad.is_none() {
            bad = Some(k);
        }
    }
    (max_v2, bad)
}

/// True when the three components are finite.
#[inline(always)]
fn all_finite(p: &Vec3) -> bool {
    p.x.is_finite() & p.y.is_finite() & p.z.is_finite()
}

/// `lo <= p < hi` on every axis (false for NaN).
#[inline(always)]
fn in_box(p: &Vec3, lo: &Vec3, hi: &Vec3) -> bool {
    (p.x >= lo.x) & (p.x < hi.x) & (p.y >= lo.y) & (p.y < hi.y) & (p.z >= lo.z) & (p.z < hi.z)
}

/// The no-wrap box in two SSE2 lanes, `(x, y)` and `(z, |v|^2)`, with
/// `|v|^2` bounded by `[-inf, inf)`: [`in_box`] and a finite speed in four
/// compares (the six scalar compares and their `&` were 25 instructions a
/// sphere, a fifth of the dilute step's).
struct BoxLanes {
    lo_xy: f64x2,
    hi_xy: f64x2,
    lo_zv: f64x2,
    hi_zv: f64x2,
}

impl BoxLanes {
    /// Every lane set.
    const ALL: f64x2 = f64x2::new([f64::from_bits(u64::MAX); 2]);

    fn new(lo: &Vec3, hi: &Vec3) -> Self {
        Self {
            lo_xy: f64x2::new([lo.x, lo.y]),
            hi_xy: f64x2::new([hi.x, hi.y]),
            lo_zv: f64x2::new([lo.z, f64::NEG_INFINITY]),
            hi_zv: f64x2::new([hi.z, f64::INFINITY]),
        }
    }

    /// Lanes set where `lo <= p < hi` (x, y; z) and `v2 < inf` (false for NaN).
    #[inline(always)]
    fn inside(&self, p: &Vec3, v2: f64) -> f64x2 {
        let (xy, zv) = (f64x2::new([p.x, p.y]), f64x2::new([p.z, v2]));
        xy.cmp_ge(self.lo_xy)
            & xy.cmp_lt(self.hi_xy)
            & zv.cmp_ge(self.lo_zv)
            & zv.cmp_lt(self.hi_zv)
    }

    /// Whether both lanes of a mask are set.
    #[inline(always)]
    fn all(mask: f64x2) -> bool {
        mask.move_mask() == 0b11
    }
}

/// True when `p` lies inside the allowed region on every non-periodic axis.
#[inline(always)]
fn inside(p: &Vec3, ctx: &StepContext) -> bool {
    let (lo, hi) = ctx.bounds;
    let mut ok = true;
    for a in 0..3 {
        ok &= ctx.domain.periodic[a] | ((p[a] >= lo[a]) & (p[a] <= hi[a]));
    }
    ok
}
