//! Leapfrog Verlet integration of translation and rotation (SPEC §4), fused
//! with the deterministic per-sphere force gather and the floor contacts.
//!
//! `v(t + dt/2) = v(t - dt/2) + (F(t)/m + g) dt`, `x(t + dt) = x(t) + v(t + dt/2) dt`,
//! `w(t + dt/2) = w(t - dt/2) + tau(t) / I dt`.

use super::boundary::Domain;
use super::contact::{ContactHistory, ContactKinematics, ContactLaw};
use super::forces::pair_output;
use super::neighbours::NeighbourList;
use super::particles::{Bodies, Vec3};
use rayon::prelude::*;

/// Spheres per rayon task.
const SPHERE_CHUNK: usize = 256;

/// What one integration step observed.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct IntegrationReport {
    /// Largest displacement of a free sphere since the last neighbour build [m].
    pub max_displacement: f64,
    /// Largest sphere–floor overlap [m].
    pub max_floor_overlap: f64,
    /// Lowest index of a sphere with a non-finite state or outside the bounds.
    pub first_bad: Option<usize>,
}

impl IntegrationReport {
    fn merge(a: Self, b: Self) -> Self {
        Self {
            max_displacement: a.max_displacement.max(b.max_displacement),
            max_floor_overlap: a.max_floor_overlap.max(b.max_floor_overlap),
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
    /// Height of the floor plane, if any [m].
    pub floor_z: Option<f64>,
    /// Allowed region on non-periodic axes (leaving it is an instability).
    pub bounds: (Vec3, Vec3),
}

/// Sums each free sphere's pair forces in list order, adds floor contact and
/// gravity, and advances it one leapfrog step.
pub fn gather_and_integrate<L: ContactLaw>(
    law: &L,
    bodies: &mut Bodies,
    list: &NeighbourList,
    floor_history: &mut [ContactHistory],
    displacement: &mut [Vec3],
    ctx: &StepContext,
) -> IntegrationReport {
    let n = bodies.n_dynamic;
    let Bodies {
        position,
        velocity,
        angular_velocity,
        radius,
        inv_mass,
        inv_inertia,
        image,
        ..
    } = bodies;
    let (radius, inv_mass, inv_inertia) = (&*radius, &*inv_mass, &*inv_inertia);
    let out = &list.output;
    let touching = &list.touching;
    let c = SPHERE_CHUNK;
    let mut report = position[..n]
        .par_chunks_mut(c)
        .zip(velocity[..n].par_chunks_mut(c))
        .zip(angular_velocity[..n].par_chunks_mut(c))
        .zip(image[..n].par_chunks_mut(c))
        .zip(displacement[..n].par_chunks_mut(c))
        .zip(floor_history[..n].par_chunks_mut(c))
        .enumerate()
        .map(|(chunk, (((((ps, vs), ws), ims), disps), fhs))| {
            // Local copies: the stores below would otherwise force reloads.
            let domain = *ctx.domain;
            let ctx = StepContext {
                domain: &domain,
                ..*ctx
            };
            // One box for the common case: inside the cell on periodic axes
            // (no wrap needed) and inside the allowed region on the others.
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
            let mut report = IntegrationReport::default();
            for k in 0..ps.len() {
                let i = chunk * c + k;
                let (p, v, w) = (&mut ps[k], &mut vs[k], &mut ws[k]);
                let ri = radius[i];
                let mut force = Vec3::zeros();
                let mut torque = Vec3::zeros();
                let row = list.row(i);
                for (o, &t) in out[row.clone()].iter().zip(&touching[row]) {
                    if t {
                        force += o.force;
                        torque += o.moment * (ri - 0.5 * o.overlap);
                    }
                }
                for &k in list.incoming_of(i) {
                    if touching[k as usize] {
                        let o = &out[k as usize];
                        force -= o.force;
                        torque += o.moment * (ri - 0.5 * o.overlap);
                    }
                }
                if let Some(z0) = ctx.floor_z {
                    let fh = &mut fhs[k];
                    let alpha = ri - (p.z - z0);
                    if alpha > 0.0 {
                        let nrm = Vec3::new(0.0, 0.0, -1.0);
                        let lever = ri - 0.5 * alpha;
                        let v_rel = *v + w.cross(&(nrm * lever));
                        let vn = v_rel.dot(&nrm);
                        let kin = ContactKinematics {
                            normal: nrm,
                            overlap: alpha,
                            overlap_rate: vn,
                            tangential_velocity: v_rel - nrm * vn,
                            reduced_mass: 1.0 / inv_mass[i],
                            dt: ctx.dt,
                        };
                        let f = law.contact_force(&kin, fh);
                        let o = pair_output(&kin, &f);
                        force += o.force;
                        torque += o.moment * lever;
                        report.max_floor_overlap = report.max_floor_overlap.max(alpha);
                    } else {
                        *fh = ContactHistory::default();
                    }
                }
                let im_i = inv_mass[i];
                if im_i > 0.0 {
                    *v += (force * im_i + ctx.gravity) * ctx.dt;
                    *w += torque * (inv_inertia[i] * ctx.dt);
                }
                let step = *v * ctx.dt;
                *p += step;
                // Kept in registers: reloading the just-stored vector stalls store forwarding.
                let d = disps[k] + step;
                disps[k] = d;
                // Squared here, one sqrt per step at the end (max commutes with sqrt).
                report.max_displacement = report.max_displacement.max(d.norm_squared());
                // NaN fails every comparison, so the box test also catches a non-finite p.
                let mut ok = in_box(p, &box_lo, &box_hi);
                if !ok {
                    ctx.domain.wrap(p, &mut ims[k]);
                    ok = all_finite(p) && inside(p, &ctx);
                }
                // Non-finite (or absurdly large) velocity or spin.
                ok &= v.norm_squared() + w.norm_squared() < f64::INFINITY;
                if !ok && report.first_bad.is_none() {
                    report.first_bad = Some(i);
                }
            }
            report
        })
        .reduce(IntegrationReport::default, IntegrationReport::merge);
    report.max_displacement = report.max_displacement.sqrt();
    report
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
