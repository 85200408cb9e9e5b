//! Initial packing by radius growth, the source's "findrad" step (SPEC §4):
//! random placement at reduced radii, radii grown to target while overlaps
//! push spheres apart, then every velocity and contact history reset.

use super::contact::ContactModel;
use super::contact::linear::damping_for_restitution;
use super::particles::Vec3;
use super::simulation::Simulation;
use super::stability::Instability;
use rand::Rng;

/// Result of a packing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PackingReport {
    /// Steps spent growing and relaxing.
    pub steps: u64,
    /// Largest overlap left / d after relaxation.
    pub residual_overlap_d: f64,
}

/// A region `[lo, hi]` in which sphere centres are drawn uniformly.
#[derive(Clone, Copy, Debug)]
pub struct Region {
    pub lo: Vec3,
    pub hi: Vec3,
}

/// Random sequential placement of spheres of `radii` in `region` without
/// overlap with each other or with `fixed` spheres (centre, radius), using a
/// cell hash so that placement is O(N). Minimum image on `periodic` axes of
/// lengths `lengths`.
pub fn place_random<R: Rng>(
    rng: &mut R,
    radii: &[f64],
    region: Region,
    fixed: &[(Vec3, f64)],
    periodic: [bool; 3],
    lengths: Vec3,
) -> Result<Vec<Vec3>, String> {
    let r_max = radii
        .iter()
        .copied()
        .chain(fixed.iter().map(|f| f.1))
        .fold(0.0, f64::max);
    let cell = 2.0 * r_max;
    let span = region.hi - region.lo;
    let n: [usize; 3] = std::array::from_fn(|a| ((span[a] / cell).floor() as usize).clamp(1, 512));
    let index = |p: &Vec3| -> [usize; 3] {
        std::array::from_fn(|a| {
            let k = ((p[a] - region.lo[a]) / span[a] * n[a] as f64).floor();
            (k.max(0.0) as usize).min(n[a] - 1)
        })
    };
    let flat = |c: [usize; 3]| (c[2] * n[1] + c[1]) * n[0] + c[0];
    let mut cells: Vec<Vec<(Vec3, f64)>> = vec![Vec::new(); n[0] * n[1] * n[2]];
    // Fixed spheres (intruders, few and large, possibly outside the region) are
    // checked against every candidate rather than hashed.
    let min_image = |mut d: Vec3| {
        for a in 0..3 {
            if periodic[a] {
                d[a] -= lengths[a] * (d[a] / lengths[a]).round();
            }
        }
        d
    };
    let mut out = Vec::with_capacity(radii.len());
    for (k, &r) in radii.iter().enumerate() {
        let mut placed = false;
        for _ in 0..100_000 {
            let p = Vec3::from_fn(|a, _| region.lo[a] + rng.r#gen::<f64>() * span[a]);
            let c = index(&p);
            let mut ok = fixed
                .iter()
                .all(|(q, rq)| min_image(*q - p).norm() >= r + rq);
            'search: for dz in -1i64..=1 {
                for dy in -1i64..=1 {
                    for dx in -1i64..=1 {
                        if !ok {
                            break 'search;
                        }
                        let cc: Option<[usize; 3]> = (|| {
                            let mut o = [0usize; 3];
                            for (a, off) in [dx, dy, dz].into_iter().enumerate() {
                                let v = c[a] as i64 + off;
                                o[a] = if periodic[a] {
                                    v.rem_euclid(n[a] as i64) as usize
                                } else if v < 0 || v >= n[a] as i64 {
                                    return None;
                                } else {
                                    v as usize
                                };
                            }
                            Some(o)
                        })();
                        if let Some(cc) = cc {
                            ok = cells[flat(cc)]
                                .iter()
                                .all(|(q, rq)| min_image(*q - p).norm() >= r + rq);
                        }
                    }
                }
            }
            if ok {
                cells[flat(c)].push((p, r));
                out.push(p);
                placed = true;
                break;
            }
        }
        if !placed {
            return Err(format!(
                "could not place sphere {k} of {} at its reduced radius after 100000 tries",
                radii.len()
            ));
        }
    }
    Ok(out)
}

/// Grows the radii of free spheres (except `pinned`) from `initial_fraction`
/// of `target_radius` to the target over `growth_steps`, relaxes for at most
/// `relax_steps` until the largest overlap is below 1e-3 d, then resets
/// velocities, spins, histories, time and step. Walls do not move while packing.
pub fn grow_radii(
    sim: &mut Simulation,
    target_radius: &[f64],
    pinned: &[usize],
    initial_fraction: f64,
    growth_steps: u64,
    relax_steps: u64,
) -> Result<PackingReport, Instability> {
    let n = sim.n_dynamic();
    let saved_model = sim.model;
    let saved_gravity = sim.params.gravity;
    let saved_limit = sim.params.overlap_limit_d;
    let saved_wall_velocity: Vec<Vec3> = sim
        .bodies
        .wall_range()
        .map(|k| sim.bodies.velocity[k])
        .collect();
    let saved_inv_mass: Vec<(usize, f64, f64)> = pinned
        .iter()
        .map(|&i| (i, sim.bodies.inv_mass[i], sim.bodies.inv_inertia[i]))
        .collect();

    let k1 = saved_model.k1();
    let m = sim.bodies.mass[..n]
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    sim.model = ContactModel::linear(
        k1,
        damping_for_restitution(k1, 0.3, 0.5 * m),
        0.0,
        0.0,
        true,
    );
    sim.params.gravity = Vec3::zeros();
    sim.params.overlap_limit_d = f64::INFINITY;
    for k in sim.bodies.wall_range() {
        sim.bodies.velocity[k] = Vec3::zeros();
    }
    for &(i, _, _) in &saved_inv_mass {
        sim.bodies.inv_mass[i] = 0.0;
        sim.bodies.inv_inertia[i] = 0.0;
    }
    let is_pinned = |i: usize| pinned.contains(&i);
    let set_radii = |sim: &mut Simulation, fraction: f64| {
        for (i, (r, target)) in sim.bodies.radius[..n]
            .iter_mut()
            .zip(target_radius)
            .enumerate()
        {
            if !is_pinned(i) {
                *r = target * fraction;
            }
        }
    };
    set_radii(sim, initial_fraction);
    sim.rebuild_neighbours();
    let r_max = target_radius.iter().copied().fold(0.0, f64::max);
    let growth_steps = growth_steps.max(1);
    let per_step = (1.0 - initial_fraction) / growth_steps as f64;
    let mut steps = 0;
    let result = (|| -> Result<(), Instability> {
        for s in 1..=growth_steps {
            set_radii(sim, initial_fraction + per_step * s as f64);
            sim.growth_since_build += per_step * r_max;
            sim.step()?;
            damp(sim, 0.995);
            steps += 1;
        }
        set_radii(sim, 1.0);
        for _ in 0..relax_steps {
            sim.step()?;
            damp(sim, 0.99);
            steps += 1;
            if sim.last_max_overlap < 1e-3 * sim.params.diameter && steps % 50 == 0 {
                break;
            }
        }
        Ok(())
    })();

    // Restore the run's parameters and reset every dynamic variable.
    sim.model = saved_model;
    sim.params.gravity = saved_gravity;
    sim.params.overlap_limit_d = saved_limit;
    for (k, v) in sim.bodies.wall_range().zip(saved_wall_velocity) {
        sim.bodies.velocity[k] = v;
    }
    for (i, im, ii) in saved_inv_mass {
        sim.bodies.inv_mass[i] = im;
        sim.bodies.inv_inertia[i] = ii;
    }
    set_radii(sim, 1.0);
    result?;
    let residual_overlap_d = sim.last_max_overlap / sim.params.diameter;
    for i in 0..n {
        sim.bodies.velocity[i] = Vec3::zeros();
        sim.bodies.angular_velocity[i] = Vec3::zeros();
        sim.bodies.image[i] = [0; 3];
    }
    sim.clear_contact_history();
    sim.time = 0.0;
    sim.step = 0;
    sim.peak_overlap = 0.0;
    sim.rebuild_neighbours();
    sim.neighbours.rebuilds = 0;
    Ok(PackingReport {
        steps,
        residual_overlap_d,
    })
}

/// Global viscous damping used only while packing.
fn damp(sim: &mut Simulation, factor: f64) {
    let n = sim.n_dynamic();
    for i in 0..n {
        sim.bodies.velocity[i] *= factor;
        sim.bodies.angular_velocity[i] *= factor;
    }
}
