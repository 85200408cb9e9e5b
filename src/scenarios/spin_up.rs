//! Starting a scenario from a spun-up (developed) flow: a checkpoint of the
//! same cell without intruders (`granular run SCENARIO --from CHECKPOINT`).
//! Each intruder of the scenario replaces the flow spheres nearest to its
//! start position whose volume makes up its own (so nu is kept to within
//! half a flow sphere), is grown from the hole left to its radius in
//! [`GROWTH_STEPS`] steps while the flow goes on, then released. While it
//! grows it is held: in a hollow of its moving wall, moving with it (a wall
//! start, at `Y_m`), or moving with the mean velocity of the spheres it
//! replaced. Its x and z are drawn with the scenario's seed (unless
//! `position_d` gives them), so replicas from one spun-up state differ.
//! Time and step restart at 0 at the release.

use super::setup::{Setup, SetupError, intruder_position};
use crate::config::{Derived, IntruderStart, Scenario};
use crate::engine::Simulation;
use crate::engine::packing::PackingReport;
use crate::engine::particles::{Bodies, Vec3, species};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

/// Steps over which an inserted intruder grows to its radius.
pub const GROWTH_STEPS: u64 = 2000;

/// Debug text of a table, for comparisons.
fn text(v: &impl std::fmt::Debug) -> String {
    format!("{v:?}")
}

/// The tables of a scenario that must equal those of the spun-up state.
fn cell_tables(s: &Scenario) -> Vec<(&'static str, String)> {
    vec![
        ("kind", text(&s.kind)),
        ("material", text(&s.material)),
        ("contact", text(&s.contact)),
        ("geometry", text(&s.geometry)),
        ("walls", text(&s.walls)),
        ("species", text(&s.species)),
        ("gravity", text(&s.gravity)),
    ]
}

/// Checks that `s` describes the cell of the spun-up scenario `base`.
fn check_same_cell(s: &Scenario, base: &Scenario, path: &str) -> Result<(), SetupError> {
    for ((key, ours), (_, theirs)) in cell_tables(s).into_iter().zip(cell_tables(base)) {
        if ours != theirs {
            return Err(SetupError::Placement(format!(
                "--from {path}: the scenario's [{key}] differs from the spun-up state's ({theirs:?} there, {ours:?} here); spin up the same cell"
            )));
        }
    }
    Ok(())
}

/// `s` started from the developed flow `sim` of scenario `base` (read from `path`).
pub fn start_from(
    s: &Scenario,
    base: &Scenario,
    mut sim: Simulation,
    path: &str,
) -> Result<Setup, SetupError> {
    check_same_cell(s, base, path)?;
    if !sim.intruders.is_empty() {
        return Err(SetupError::Placement(format!(
            "--from {path}: the spun-up state has {} intruder(s); spin up the cell without [[intruder]]",
            sim.intruders.len()
        )));
    }
    let derived = Derived::new(s);
    let mut rng = ChaCha8Rng::seed_from_u64(s.seed);
    let mut steps = 0;
    for intruder in &s.intruder {
        let radius = 0.5 * intruder.size_ratio * derived.diameter;
        let [lx, _, lz] = derived.lengths;
        let xz = (rng.r#gen::<f64>() * lx, rng.r#gen::<f64>() * lz);
        let walls = sim.boundaries.walls.clone();
        let mut p = intruder_position(s, &derived, &walls, intruder, radius, xz);
        let wall = wall_start(intruder).and_then(|side| walls.get(side));
        if let Some(w) = wall {
            // The lattice has moved by v t since t = 0: the hollow in the wall's frame.
            let shift = w.velocity_x * sim.time;
            let (hx, hz) = w.hollow_near(s.walls.arrangement, xz.0 - shift, xz.1);
            p.x = (hx + shift).rem_euclid(lx);
            p.z = hz;
        }
        let mass = match (intruder.mass_ratio, intruder.density_ratio) {
            (Some(mr), _) => mr * derived.flow_mass,
            (None, dr) => s.material.density * dr.unwrap_or(1.0) * 4.0 / 3.0 * PI * radius.powi(3),
        };
        let (next, replaced_velocity) = insert(sim, p, radius, mass);
        sim = next;
        let hold = wall.map_or(replaced_velocity, |w| Vec3::new(w.velocity_x, 0.0, 0.0));
        steps += grow(&mut sim, radius, hold)?;
    }
    sim.time = 0.0;
    sim.step = 0;
    sim.peak_overlap = 0.0;
    let species_counts = flow_counts(&sim);
    Ok(Setup {
        simulation: sim,
        derived,
        packing: PackingReport {
            steps,
            residual_overlap_d: 0.0,
        },
        species_counts,
    })
}

/// The wall (0 lower, 1 upper) an intruder starts at, if it starts at one.
fn wall_start(intruder: &crate::config::Intruder) -> Option<usize> {
    match (intruder.position_d, intruder.start) {
        (None, IntruderStart::LowerWall) => Some(0),
        (None, IntruderStart::UpperWall) => Some(1),
        _ => None,
    }
}

/// Free spheres per flow species id present (in id order).
fn flow_counts(sim: &Simulation) -> Vec<usize> {
    let b = &sim.bodies;
    let mut ids: Vec<u16> = b.species[..b.n_dynamic]
        .iter()
        .copied()
        .filter(|&id| id != species::INTRUDER)
        .collect();
    ids.sort_unstable();
    ids.dedup();
    ids.iter()
        .map(|id| b.species[..b.n_dynamic].iter().filter(|s| *s == id).count())
        .collect()
}

/// The flow spheres nearest to `p` whose volumes best make up `volume`.
fn displaced(sim: &Simulation, p: Vec3, volume: f64) -> Vec<usize> {
    let b = &sim.bodies;
    let domain = &sim.boundaries.domain;
    let mut by_distance: Vec<(f64, usize)> = (0..b.n_dynamic)
        .filter(|&i| b.species[i] != species::INTRUDER)
        .map(|i| (domain.min_image(b.position[i] - p).norm(), i))
        .collect();
    by_distance.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut removed = 0.0;
    let mut out = vec![];
    for (_, i) in by_distance {
        let v = 4.0 / 3.0 * PI * b.radius[i].powi(3);
        if removed + 0.5 * v > volume {
            break;
        }
        removed += v;
        out.push(i);
    }
    out
}

/// `sim` with the spheres displaced by an intruder at `p` removed and the
/// intruder (mass `mass`, radius `radius`) appended to the free spheres,
/// histories cleared; and the velocity of the removed spheres' centre of mass.
fn insert(sim: Simulation, p: Vec3, radius: f64, mass: f64) -> (Simulation, Vec3) {
    let gone = displaced(&sim, p, 4.0 / 3.0 * PI * radius.powi(3));
    let b = &sim.bodies;
    let (mut m, mut momentum) = (0.0, Vec3::zeros());
    for &i in &gone {
        m += b.mass[i];
        momentum += b.velocity[i] * b.mass[i];
    }
    let mut out = Bodies::default();
    let mut intruders = vec![];
    for i in (0..b.n_dynamic).filter(|i| !gone.contains(i)) {
        let k = out.push_dynamic_with_mass(b.position[i], b.radius[i], b.mass[i], b.species[i]);
        out.velocity[k] = b.velocity[i];
        out.angular_velocity[k] = b.angular_velocity[i];
        out.image[k] = b.image[i];
        if b.species[i] == species::INTRUDER {
            intruders.push(k);
        }
    }
    let k = out.push_dynamic_with_mass(p, radius, mass, species::INTRUDER);
    let replaced_velocity = if m > 0.0 { momentum / m } else { Vec3::zeros() };
    intruders.push(k);
    let removed = b.n_dynamic - out.n_dynamic + 1;
    for w in b.wall_range() {
        let j = out.len();
        out.push_wall(b.position[w], b.velocity[w], b.radius[w], 0.0);
        out.mass[j] = b.mass[w];
    }
    let mut boundaries = sim.boundaries.clone();
    for wall in &mut boundaries.walls {
        wall.spheres = (wall.spheres.start + 1 - removed)..(wall.spheres.end + 1 - removed);
    }
    if let Some(f) = &mut boundaries.floor {
        *f = crate::engine::boundary::Floor::new(f.z, out.n_dynamic);
    }
    let mut next = Simulation::new(out, boundaries, sim.model, sim.params);
    next.time = sim.time;
    next.step = sim.step;
    next.intruders = intruders;
    next.sort_free_spheres_by_cell();
    (next, replaced_velocity)
}

/// Grows the last intruder from the hole to `radius`, held at velocity
/// `hold`, while the flow goes on; releases it at that velocity; returns the
/// steps taken.
fn grow(sim: &mut Simulation, radius: f64, hold: Vec3) -> Result<u64, SetupError> {
    let i = *sim.intruders.last().expect("an intruder was inserted");
    let b = &sim.bodies;
    let domain = &sim.boundaries.domain;
    let clear = (0..b.len())
        .filter(|&j| j != i)
        .map(|j| domain.min_image(b.position[j] - b.position[i]).norm() - b.radius[j])
        .fold(radius, f64::min)
        .max(0.05 * radius);
    let (inv_mass, inv_inertia) = (sim.bodies.inv_mass[i], sim.bodies.inv_inertia[i]);
    sim.bodies.inv_mass[i] = 0.0;
    sim.bodies.inv_inertia[i] = 0.0;
    sim.bodies.velocity[i] = hold;
    let per_step = (radius - clear) / GROWTH_STEPS as f64;
    for k in 1..=GROWTH_STEPS {
        sim.bodies.radius[i] = clear + per_step * k as f64;
        sim.radii_grew_by(per_step);
        sim.step()?;
    }
    sim.bodies.radius[i] = radius;
    sim.bodies.inv_mass[i] = inv_mass;
    sim.bodies.inv_inertia[i] = inv_inertia;
    Ok(GROWTH_STEPS)
}
