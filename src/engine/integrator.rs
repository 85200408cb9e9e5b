//! Leapfrog Verlet integration of translation and rotation (SPEC §4).
//!
//! `v(t + dt/2) = v(t - dt/2) + (F(t)/m + g) dt`, `x(t + dt) = x(t) + v(t + dt/2) dt`,
//! `w(t + dt/2) = w(t - dt/2) + tau(t) / I dt`. Contacts are sparse, so the
//! forces arrive as a list of impulses per chunk of spheres (in contact
//! order: the sums do not depend on the thread count); the drift pass applies
//! them, adds gravity and advances every sphere.

use super::boundary::Domain;
use super::neighbours::{Contact, FORCE_BLOCK, NeighbourList};
use super::particles::{Bodies, Vec3};
use rayon::prelude::*;

/// Moves the wall spheres (`n_dynamic..`) with their imposed velocity,
/// wrapping on periodic axes; returns the fastest wall speed [m/s].
pub fn advance_walls(bodies: &mut Bodies, domain: &Domain, dt: f64) -> f64 {
    let n = bodies.n_dynamic;
    bodies.position[n..]
        .par_chunks_mut(4 * SPHERE_CHUNK)
        .zip(bodies.velocity[n..].par_chunks(4 * SPHERE_CHUNK))
        .map(|(ps, vs)| {
            let mut fastest: f64 = 0.0;
            for (p, v) in ps.iter_mut().zip(vs) {
                fastest = fastest.max(v.norm_squared());
                *p += v * dt;
                let mut image = [0; 3];
                // Walls are not sheared through y: the imposed velocity stays.
                let mut v_image = *v;
                domain.wrap(p, &mut v_image, &mut image);
            }
            fastest
        })
        .reduce(|| 0.0, f64::max)
        .sqrt()
}

/// Spheres per rayon task: the force blocks, so that chunk c receives the
/// contacts of force block c as sphere i.
const SPHERE_CHUNK: usize = FORCE_BLOCK;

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
}

impl IntegrationReport {
    fn merge(a: Self, b: Self) -> Self {
        Self {
            max_speed: a.max_speed.max(b.max_speed),
            max_displacement: match (a.max_displacement, b.max_displacement) {
                (Some(x), Some(y)) => Some(x.max(y)),
                (x, y) => x.or(y),
            },
            first_bad: match (a.first_bad, b.first_bad) {
                (Some(x), Some(y)) => Some(x.min(y)),
                (x, None) => x,
                (None, y) => y,
            },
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

/// Applies each chunk's contact impulses (`v += F dt / m`, `w += tau dt / I`:
/// first as sphere i, in pair order, then as partner j, in contact order), adds
/// gravity and advances each free sphere's position one leapfrog step;
/// reports the largest speed and, with `measure_displacement`, the largest
/// distance from `build_position` (minimum image); checks that every sphere
/// stays finite and inside the allowed region. One parallel region over
/// groups of chunks (one per thread): each group first indexes, into
/// `incoming`, the `(block, index)` references of the contacts whose free
/// partner j it holds (in contact order: the lists do not depend on the
/// grouping), then drifts its chunks.
pub fn drift(
    bodies: &mut Bodies,
    build_position: &[Vec3],
    measure_displacement: bool,
    list: &NeighbourList,
    incoming: &mut Vec<Vec<[u32; 2]>>,
    ctx: &StepContext,
) -> IntegrationReport {
    let n = bodies.n_dynamic;
    let c = SPHERE_CHUNK;
    let n_chunks = n.div_ceil(c);
    incoming.resize_with(n_chunks, Vec::new);
    let per_task = n_chunks.div_ceil(rayon::current_num_threads()).max(1);
    let g = per_task * c;
    let Bodies {
        position,
        velocity,
        angular_velocity,
        inv_mass,
        inv_inertia,
        image,
        ..
    } = bodies;
    let shared = DriftShared {
        inv_mass,
        inv_inertia,
        contacts: &list.contact_blocks,
        gravity_dt: ctx.gravity * ctx.dt,
        measure_displacement,
        ctx,
    };
    let mut report = position[..n]
        .par_chunks_mut(g)
        .zip(velocity[..n].par_chunks_mut(g))
        .zip(angular_velocity[..n].par_chunks_mut(g))
        .zip(image[..n].par_chunks_mut(g))
        .zip(build_position[..n].par_chunks(g))
        .zip(incoming.par_chunks_mut(per_task))
        .enumerate()
        .map(|(t, (((((ps, vs), ws), ims), p0s), group))| {
            let first_chunk = t * per_task;
            index_group(&list.contact_partners, first_chunk, group);
            ps.chunks_mut(c)
                .zip(vs.chunks_mut(c))
                .zip(ws.chunks_mut(c))
                .zip(ims.chunks_mut(c))
                .zip(p0s.chunks(c))
                .zip(group.iter())
                .enumerate()
                .map(|(q, (((((ps, vs), ws), ims), p0s), from_partners))| {
                    let chunk = ChunkSlices {
                        ps,
                        vs,
                        ws,
                        ims,
                        p0s,
                    };
                    drift_chunk(first_chunk + q, chunk, from_partners, &shared)
                })
                .fold(IntegrationReport::default(), IntegrationReport::merge)
        })
        .reduce(IntegrationReport::default, IntegrationReport::merge);
    report.max_speed = report.max_speed.sqrt();
    report.max_displacement = report.max_displacement.map(f64::sqrt);
    report
}

/// The partner-j references of the chunks `first..first + group.len()`,
/// from the compact per-block `[index, j]` lists of the force pass.
fn index_group(partners: &[Vec<[u32; 2]>], first: usize, group: &mut [Vec<[u32; 2]>]) {
    group.iter_mut().for_each(Vec::clear);
    for (b, block) in partners.iter().enumerate() {
        for &[k, j] in block {
            let c = j as usize / SPHERE_CHUNK;
            if let Some(list) = c.checked_sub(first).and_then(|c| group.get_mut(c)) {
                list.push([b as u32, k]);
            }
        }
    }
}

/// What every drift chunk reads.
struct DriftShared<'a> {
    inv_mass: &'a [f64],
    inv_inertia: &'a [f64],
    contacts: &'a [Vec<Contact>],
    gravity_dt: Vec3,
    measure_displacement: bool,
    ctx: &'a StepContext<'a>,
}

/// The state arrays of one drift chunk.
struct ChunkSlices<'a> {
    ps: &'a mut [Vec3],
    vs: &'a mut [Vec3],
    ws: &'a mut [Vec3],
    ims: &'a mut [[i32; 3]],
    p0s: &'a [Vec3],
}

/// [`drift`] of chunk `chunk` (spheres `chunk * SPHERE_CHUNK ..`).
fn drift_chunk(
    chunk: usize,
    ChunkSlices {
        ps,
        vs,
        ws,
        ims,
        p0s,
    }: ChunkSlices,
    from_partners: &[[u32; 2]],
    shared: &DriftShared,
) -> IntegrationReport {
    let DriftShared {
        inv_mass,
        inv_inertia,
        contacts,
        gravity_dt,
        measure_displacement,
        ctx,
    } = *shared;
    let has_gravity = gravity_dt != Vec3::zeros();
    // Local copies: the stores below would otherwise force reloads.
    let domain = *ctx.domain;
    let ctx = StepContext {
        domain: &domain,
        ..*ctx
    };
    let first = chunk * SPHERE_CHUNK;
    let impulses = ChunkImpulses {
        contacts,
        chunk,
        from_partners,
        inv_mass,
        inv_inertia,
        dt: ctx.dt,
    };
    let spin_bad = apply_impulses(&impulses, vs, ws, first);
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
    }
}

/// The contact impulses one drift chunk applies.
struct ChunkImpulses<'a> {
    /// Every block's contacts; the chunk's own (as sphere i, in pair order)
    /// are block `chunk`'s.
    contacts: &'a [Vec<Contact>],
    chunk: usize,
    /// `(block, index)` of the contacts whose partner j is in the chunk.
    from_partners: &'a [[u32; 2]],
    inv_mass: &'a [f64],
    inv_inertia: &'a [f64],
    dt: f64,
}

/// `v += F dt / m`, `w += tau dt / I` of a chunk (its slices start at sphere
/// `first`): first as sphere i (each sphere's run summed in registers, in
/// pair order), then as partner j, in contact order. Returns the lowest
/// index in the chunk whose spin became non-finite.
#[inline(always)]
fn apply_impulses(
    imp: &ChunkImpulses,
    vs: &mut [Vec3],
    ws: &mut [Vec3],
    first: usize,
) -> Option<usize> {
    let (inv_mass, inv_inertia, dt) = (imp.inv_mass, imp.inv_inertia, imp.dt);
    // The run of sphere `i` is `(i, v, w)`.
    let mut run: Option<(usize, Vec3, Vec3)> = None;
    // Whether a spin became non-finite (which one is found after the
    // impulses: a rare case, kept out of the loops).
    let mut spin_bad = false;
    for c in &imp.contacts[imp.chunk] {
        let i = c.i as usize;
        let (_, v, w) = match run {
            Some(r) if r.0 == i => r,
            _ => {
                spin_bad |= end_run(vs, ws, first, run);
                (i, vs[i - first], ws[i - first])
            }
        };
        let v = v + c.force * (inv_mass[i] * dt);
        let w = w + (c.moment * c.lever[0]) * (inv_inertia[i] * dt);
        run = Some((i, v, w));
    }
    spin_bad |= end_run(vs, ws, first, run);
    for &[b, k] in imp.from_partners {
        let c = &imp.contacts[b as usize][k as usize];
        let j = c.j as usize;
        let v = vs[j - first] + (-c.force) * (inv_mass[j] * dt);
        let w = ws[j - first] + (c.moment * c.lever[1]) * (inv_inertia[j] * dt);
        spin_bad |= end_run(vs, ws, first, Some((j, v, w)));
    }
    // It became non-finite in this step (the run stops at the first one).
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
/// outside the allowed region; `box_` is where no wrap is needed.
#[inline(always)]
fn advance_spheres<const GRAVITY: bool>(
    ps: &mut [Vec3],
    vs: &mut [Vec3],
    ims: &mut [[i32; 3]],
    gravity_dt: Vec3,
    ctx: &StepContext,
    (box_lo, box_hi): (&Vec3, &Vec3),
) -> (f64, Option<usize>) {
    let mut max_v2: f64 = 0.0;
    let mut bad = None;
    let spheres = ps.iter_mut().zip(vs.iter_mut()).zip(ims.iter_mut());
    for (k, ((p, v), im)) in spheres.enumerate() {
        if GRAVITY {
            *v += gravity_dt;
        }
        *p += *v * ctx.dt;
        // NaN fails every comparison, so the box test also catches a non-finite p.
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

/// Stores sphere `i`'s velocity and spin after its run of impulses `(i, v,
/// w)` (the chunk's slices start at sphere `first`); true when the spin is
/// non-finite (or overflowed: spins change only through impulses, and a
/// non-finite spin stays non-finite under more).
#[inline(always)]
fn end_run(
    vs: &mut [Vec3],
    ws: &mut [Vec3],
    first: usize,
    run: Option<(usize, Vec3, Vec3)>,
) -> bool {
    let Some((i, v, w)) = run else {
        return false;
    };
    (vs[i - first], ws[i - first]) = (v, w);
    !w.norm_squared().is_finite()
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
