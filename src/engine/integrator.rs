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
    (
        &mut position[..n],
        &mut velocity[..n],
        &mut angular_velocity[..n],
        &mut image[..n],
        &mut displacement[..n],
        &mut floor_history[..n],
    )
        .into_par_iter()
        .with_min_len(SPHERE_CHUNK)
        .enumerate()
        .map(|(i, (p, v, w, im, disp, fh))| {
            let ri = radius[i];
            let mut force = Vec3::zeros();
            let mut torque = Vec3::zeros();
            for o in &out[list.row(i)] {
                force += o.force;
                torque += o.moment * (ri - 0.5 * o.overlap);
            }
            for &k in list.incoming_of(i) {
                let o = &out[k as usize];
                force -= o.force;
                torque += o.moment * (ri - 0.5 * o.overlap);
            }
            let mut report = IntegrationReport::default();
            if let Some(z0) = ctx.floor_z {
                let alpha = ri - (p.z - z0);
                if alpha > 0.0 {
                    let nrm = Vec3::new(0.0, 0.0, -1.0);
                    let lever = ri - 0.5 * alpha;
                    let v_rel = *v + w.cross(&(nrm * lever));
                    let vn = v_rel.dot(&nrm);
                    let k = ContactKinematics {
                        normal: nrm,
                        overlap: alpha,
                        overlap_rate: vn,
                        tangential_velocity: v_rel - nrm * vn,
                        reduced_mass: 1.0 / inv_mass[i],
                        dt: ctx.dt,
                    };
                    let f = law.contact_force(&k, fh);
                    let o = pair_output(&k, &f);
                    force += o.force;
                    torque += o.moment * lever;
                    report.max_floor_overlap = alpha;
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
            *disp += step;
            ctx.domain.wrap(p, im);
            report.max_displacement = disp.norm();
            if !(all_finite(p, v, w) && inside(p, ctx)) {
                report.first_bad = Some(i);
            }
            report
        })
        .reduce(IntegrationReport::default, IntegrationReport::merge)
}

/// True when all nine components are finite: `x - x` is 0 exactly for a
/// finite x and NaN otherwise (branch-free, no iterator chains).
#[inline(always)]
fn all_finite(p: &Vec3, v: &Vec3, w: &Vec3) -> bool {
    let z = |a: &Vec3| (a.x - a.x) + (a.y - a.y) + (a.z - a.z);
    z(p) + z(v) + z(w) == 0.0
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
