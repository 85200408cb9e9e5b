//! Pair force evaluation (parallel, deterministic).
//!
//! Each pair's force is computed once and written to its own slot; each free
//! sphere later sums its slots in a fixed order (see `integrator`), so the
//! result does not depend on the number of threads.

use super::boundary::Domain;
use super::contact::{ContactForce, ContactHistory, ContactKinematics, ContactLaw};
use super::neighbours::{NeighbourList, PairForce};
use super::particles::{Bodies, Vec3};
use rayon::prelude::*;

/// Pairs per rayon task (fixed chunks: the split does not depend on the thread count).
const PAIR_CHUNK: usize = 1024;

/// Kinematics of two touching spheres; `None` when they do not touch.
/// `d` is the minimum-image vector from i to j. Returns the kinematics and
/// the lever arms `(R_i - alpha/2, R_j - alpha/2)`.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn sphere_kinematics(
    d: Vec3,
    ri: f64,
    rj: f64,
    vi: Vec3,
    vj: Vec3,
    wi: Vec3,
    wj: Vec3,
    reduced_mass: f64,
    dt: f64,
) -> Option<(ContactKinematics, f64, f64)> {
    let rsum = ri + rj;
    let dist2 = d.norm_squared();
    if dist2 >= rsum * rsum || dist2 == 0.0 {
        return None;
    }
    let dist = dist2.sqrt();
    let n = d / dist;
    let alpha = rsum - dist;
    let li = ri - 0.5 * alpha;
    let lj = rj - 0.5 * alpha;
    let v_rel = (vi + wi.cross(&(n * li))) - (vj - wj.cross(&(n * lj)));
    let vn = v_rel.dot(&n);
    Some((
        ContactKinematics {
            normal: n,
            overlap: alpha,
            overlap_rate: vn,
            tangential_velocity: v_rel - n * vn,
            reduced_mass,
            dt,
        },
        li,
        lj,
    ))
}

/// Force on i of one contact, as stored in a pair slot.
#[inline]
pub fn pair_output(k: &ContactKinematics, f: &ContactForce) -> PairForce {
    PairForce {
        force: f.tangential - k.normal * f.normal,
        moment: k.normal.cross(&f.tangential),
        overlap: k.overlap,
    }
}

/// Evaluates every listed pair; returns the largest overlap [m].
pub fn compute_pair_forces<L: ContactLaw>(
    law: &L,
    bodies: &Bodies,
    domain: &Domain,
    list: &mut NeighbourList,
    dt: f64,
) -> f64 {
    let pos = &bodies.position;
    let vel = &bodies.velocity;
    let omega = &bodies.angular_velocity;
    let radius = &bodies.radius;
    let inv_mass = &bodies.inv_mass;
    let c = PAIR_CHUNK;
    list.pairs
        .par_chunks(c)
        .zip(list.history.par_chunks_mut(c))
        .zip(list.output.par_chunks_mut(c))
        .zip(list.touching.par_chunks_mut(c))
        .map(|(((pairs, hs), outs), ts)| {
            // Local copies: the stores below would otherwise force reloads.
            let domain = *domain;
            let mut max_overlap: f64 = 0.0;
            for (k, pair) in pairs.iter().enumerate() {
                let (i, j) = (pair[0] as usize, pair[1] as usize);
                let d = domain.min_image_wrapped(pos[j] - pos[i]);
                let (ri, rj) = (radius[i], radius[j]);
                let rsum = ri + rj;
                let dist2 = d.norm_squared();
                if dist2 >= rsum * rsum || dist2 == 0.0 {
                    // Not touching: reset the slot once, when the contact ends.
                    if ts[k] {
                        hs[k] = ContactHistory::default();
                        outs[k] = PairForce::default();
                        ts[k] = false;
                    }
                    continue;
                }
                let reduced_mass = 1.0 / (inv_mass[i] + inv_mass[j]);
                if let Some((kin, _, _)) = sphere_kinematics(
                    d,
                    ri,
                    rj,
                    vel[i],
                    vel[j],
                    omega[i],
                    omega[j],
                    reduced_mass,
                    dt,
                ) {
                    let f = law.contact_force(&kin, &mut hs[k]);
                    outs[k] = pair_output(&kin, &f);
                    ts[k] = true;
                    max_overlap = max_overlap.max(kin.overlap);
                }
            }
            max_overlap
        })
        .reduce(|| 0.0, f64::max)
}
