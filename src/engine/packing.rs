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

/// The cell hash of [`place_random`]: spheres placed so far, by cell.
struct PlacementGrid {
    lo: Vec3,
    span: Vec3,
    n: [usize; 3],
    periodic: [bool; 3],
    lengths: Vec3,
    cells: Vec<Vec<(Vec3, f64)>>,
}

impl PlacementGrid {
    /// Cells of edge at least `2 r_max` over `region` (at most 512 a side).
    fn new(region: Region, r_max: f64, periodic: [bool; 3], lengths: Vec3) -> Self {
        let span = region.hi - region.lo;
        let n: [usize; 3] =
            std::array::from_fn(|a| ((span[a] / (2.0 * r_max)).floor() as usize).clamp(1, 512));
        Self {
            lo: region.lo,
            span,
            n,
            periodic,
            lengths,
            cells: vec![Vec::new(); n[0] * n[1] * n[2]],
        }
    }

    fn index(&self, p: &Vec3) -> [usize; 3] {
        std::array::from_fn(|a| {
            let k = ((p[a] - self.lo[a]) / self.span[a] * self.n[a] as f64).floor();
            (k.max(0.0) as usize).min(self.n[a] - 1)
        })
    }

    fn flat(&self, c: [usize; 3]) -> usize {
        (c[2] * self.n[1] + c[1]) * self.n[0] + c[0]
    }

    /// Minimum image on the periodic axes.
    fn min_image(&self, mut d: Vec3) -> Vec3 {
        for a in 0..3 {
            if self.periodic[a] {
                d[a] -= self.lengths[a] * (d[a] / self.lengths[a]).round();
            }
        }
        d
    }

    /// Cell `c` shifted by `off`, wrapped on periodic axes; `None` outside.
    fn neighbour(&self, c: [usize; 3], off: [i64; 3]) -> Option<[usize; 3]> {
        let mut o = [0usize; 3];
        for a in 0..3 {
            let v = c[a] as i64 + off[a];
            o[a] = if self.periodic[a] {
                v.rem_euclid(self.n[a] as i64) as usize
            } else if v < 0 || v >= self.n[a] as i64 {
                return None;
            } else {
                v as usize
            };
        }
        Some(o)
    }

    /// Whether a sphere `(p, r)` overlaps none of `spheres`.
    fn clear_of(&self, spheres: &[(Vec3, f64)], p: Vec3, r: f64) -> bool {
        spheres
            .iter()
            .all(|(q, rq)| self.min_image(*q - p).norm() >= r + rq)
    }

    /// Whether a sphere `(p, r)` overlaps no fixed and no placed sphere.
    fn is_free(&self, fixed: &[(Vec3, f64)], p: Vec3, r: f64) -> bool {
        let c = self.index(&p);
        let mut ok = self.clear_of(fixed, p, r);
        for dz in -1i64..=1 {
            for dy in -1i64..=1 {
                for dx in -1i64..=1 {
                    if !ok {
                        return false;
                    }
                    if let Some(cc) = self.neighbour(c, [dx, dy, dz]) {
                        ok = self.clear_of(&self.cells[self.flat(cc)], p, r);
                    }
                }
            }
        }
        ok
    }
}

/// Random sequential placement of spheres of `radii` in `region` without
/// overlap with each other or with `fixed` spheres (centre, radius), using a
/// cell hash so that placement is O(N). Minimum image on `periodic` axes of
/// lengths `lengths`. Fixed spheres (intruders, few and large, possibly
/// outside the region) are checked against every candidate rather than hashed.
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
    let mut grid = PlacementGrid::new(region, r_max, periodic, lengths);
    let mut out = Vec::with_capacity(radii.len());
    for (k, &r) in radii.iter().enumerate() {
        let placed = (0..100_000).find_map(|_| {
            let p = Vec3::from_fn(|a, _| region.lo[a] + rng.r#gen::<f64>() * grid.span[a]);
            grid.is_free(fixed, p, r).then_some(p)
        });
        let Some(p) = placed else {
            return Err(format!(
                "could not place sphere {k} of {} at its reduced radius after 100000 tries",
                radii.len()
            ));
        };
        let c = grid.flat(grid.index(&p));
        grid.cells[c].push((p, r));
        out.push(p);
    }
    Ok(out)
}

/// What packing changes and restores: the contact model, gravity, the
/// overlap limit, wall velocities and the pinned spheres' inverse masses.
struct SavedRunState {
    model: ContactModel,
    gravity: Vec3,
    overlap_limit_d: f64,
    wall_velocity: Vec<Vec3>,
    pinned_inverse_mass: Vec<(usize, f64, f64)>,
}

impl SavedRunState {
    /// Saves the run's state and sets the packing's: a damped linear model
    /// (e = 0.3), no gravity, no overlap limit, walls at rest, pinned spheres fixed.
    fn enter_packing(sim: &mut Simulation, pinned: &[usize]) -> Self {
        let n = sim.n_dynamic();
        let saved = Self {
            model: sim.model,
            gravity: sim.params.gravity,
            overlap_limit_d: sim.params.overlap_limit_d,
            wall_velocity: sim
                .bodies
                .wall_range()
                .map(|k| sim.bodies.velocity[k])
                .collect(),
            pinned_inverse_mass: pinned
                .iter()
                .map(|&i| (i, sim.bodies.inv_mass[i], sim.bodies.inv_inertia[i]))
                .collect(),
        };
        let k1 = saved.model.k1();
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
        for &(i, _, _) in &saved.pinned_inverse_mass {
            sim.bodies.inv_mass[i] = 0.0;
            sim.bodies.inv_inertia[i] = 0.0;
        }
        saved
    }

    fn restore(self, sim: &mut Simulation) {
        sim.model = self.model;
        sim.params.gravity = self.gravity;
        sim.params.overlap_limit_d = self.overlap_limit_d;
        for (k, v) in sim.bodies.wall_range().zip(self.wall_velocity) {
            sim.bodies.velocity[k] = v;
        }
        for (i, im, ii) in self.pinned_inverse_mass {
            sim.bodies.inv_mass[i] = im;
            sim.bodies.inv_inertia[i] = ii;
        }
    }
}

/// Radii of the free spheres but `pinned` set to `fraction` of their target.
fn set_radii(sim: &mut Simulation, target_radius: &[f64], pinned: &[usize], fraction: f64) {
    let n = sim.n_dynamic();
    for (i, (r, target)) in sim.bodies.radius[..n]
        .iter_mut()
        .zip(target_radius)
        .enumerate()
    {
        if !pinned.contains(&i) {
            *r = target * fraction;
        }
    }
}

/// Grows the radii from `initial_fraction` to 1 over `growth_steps` (damping
/// 0.995 a step), then relaxes (0.99) for at most `relax_steps` until the
/// largest overlap is below 1e-3 d; adds the steps taken to `steps`.
fn grow_and_relax(
    sim: &mut Simulation,
    target_radius: &[f64],
    pinned: &[usize],
    (initial_fraction, growth_steps, relax_steps): (f64, u64, u64),
    steps: &mut u64,
) -> Result<(), Instability> {
    let r_max = target_radius.iter().copied().fold(0.0, f64::max);
    let growth_steps = growth_steps.max(1);
    let per_step = (1.0 - initial_fraction) / growth_steps as f64;
    for s in 1..=growth_steps {
        set_radii(
            sim,
            target_radius,
            pinned,
            initial_fraction + per_step * s as f64,
        );
        sim.radii_grew_by(per_step * r_max);
        sim.step()?;
        damp(sim, 0.995);
        *steps += 1;
    }
    set_radii(sim, target_radius, pinned, 1.0);
    for _ in 0..relax_steps {
        sim.step()?;
        damp(sim, 0.99);
        *steps += 1;
        if sim.last_max_overlap < 1e-3 * sim.params.diameter && steps.is_multiple_of(50) {
            break;
        }
    }
    Ok(())
}

/// Zero velocities, spins, images, histories, time, step and peak overlap.
fn reset_dynamics(sim: &mut Simulation) {
    for i in 0..sim.n_dynamic() {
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
    let saved = SavedRunState::enter_packing(sim, pinned);
    set_radii(sim, target_radius, pinned, initial_fraction);
    sim.rebuild_neighbours();
    let mut steps = 0;
    let schedule = (initial_fraction, growth_steps, relax_steps);
    let result = grow_and_relax(sim, target_radius, pinned, schedule, &mut steps);
    saved.restore(sim);
    set_radii(sim, target_radius, pinned, 1.0);
    result?;
    let residual_overlap_d = sim.last_max_overlap / sim.params.diameter;
    reset_dynamics(sim);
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
