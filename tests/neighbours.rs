//! Neighbour lists never miss a contact, and contact history survives
//! neighbour rebuilds and periodic wraps.

mod common;
use common::*;
use granular::config::Scenario;
use granular::engine::boundary::{Boundaries, Domain};
use granular::engine::contact::ContactModel;
use granular::engine::particles::{Bodies, Vec3, species};
use granular::engine::{Simulation, StepParameters};
use granular::scenarios::build;
use std::collections::BTreeSet;
use std::path::Path;

/// Touching pairs by brute force over all pairs with minimum image.
fn brute_force_contacts(sim: &Simulation) -> BTreeSet<(u32, u32)> {
    let b = &sim.bodies;
    let mut set = BTreeSet::new();
    for i in 0..b.n_dynamic {
        for j in i + 1..b.len() {
            let d = sim
                .boundaries
                .domain
                .min_image(b.position[j] - b.position[i]);
            if d.norm() < b.radius[i] + b.radius[j] {
                set.insert((i as u32, j as u32));
            }
        }
    }
    set
}

#[test]
fn sheared_couette_lists_every_contact() {
    let s = Scenario::load(
        Path::new("scenarios/couette.toml"),
        &[
            "packing.growth_steps=500".into(),
            "walls.lower_velocity=-2.0".into(),
            "walls.upper_velocity=2.0".into(),
        ],
    )
    .unwrap();
    let mut sim = build(&s).unwrap().simulation;
    let mut checked = 0;
    for step in 0..6000 {
        sim.step().unwrap();
        if step % 100 == 0 {
            let brute = brute_force_contacts(&sim);
            // Forces of this step were computed before the drift: compare at the current positions
            // by recomputing the listed set from the list itself.
            let listed: BTreeSet<(u32, u32)> = sim.neighbours.pairs().collect();
            let missing: Vec<_> = brute.difference(&listed).collect();
            assert!(
                missing.is_empty(),
                "step {step}: contacts missing from the list: {missing:?}"
            );
            checked += brute.len();
            // Sparse histories: after a force evaluation a pair holds a
            // history slot exactly when it touched, and no slot leaks.
            let nl = &sim.neighbours;
            let touched: BTreeSet<(u32, u32)> = nl.contacts().map(|c| (c.i, c.j)).collect();
            let with_history: BTreeSet<(u32, u32)> =
                nl.histories().map(|(i, j, _)| (i, j)).collect();
            assert_eq!(
                with_history, touched,
                "step {step}: history slots vs contacts"
            );
            let in_use: usize = nl.pools.iter().map(|p| p.in_use()).sum();
            assert_eq!(in_use, touched.len(), "step {step}: history slots in use");
        }
    }
    assert!(checked > 1000, "the test must see contacts ({checked})");
    assert!(
        sim.neighbours.rebuilds > 5,
        "the test must cross rebuilds ({})",
        sim.neighbours.rebuilds
    );
}

/// An oblique collision with a common drift along x: final velocities.
fn drifting_collision(x0: f64, skin: f64) -> (Vec3, Vec3, Vec3, u64) {
    let lx = 10.0 * D;
    let domain = Domain {
        lo: Vec3::new(0.0, -0.5, -0.5),
        lengths: Vec3::new(lx, 1.0, 1.0),
        periodic: [true, false, false],
        sliding: Default::default(),
    };
    let mut b = Bodies::default();
    // Approach along y; drift and sliding along x.
    let i = b.push_dynamic(
        Vec3::new(x0, -0.5 * D - 1e-6, 0.0),
        0.5 * D,
        RHO,
        species::FLOW,
    );
    let j = b.push_dynamic(
        Vec3::new(x0, 0.5 * D + 1e-6, 0.0),
        0.5 * D,
        RHO,
        species::FLOW,
    );
    b.velocity[i] = Vec3::new(30.0 + 0.3, 0.25, 0.0);
    b.velocity[j] = Vec3::new(30.0 - 0.3, -0.25, 0.0);
    let dt = std::f64::consts::PI * (0.5 * flow_mass() / K1).sqrt() / 400.0;
    let params = StepParameters {
        skin,
        overlap_limit_d: 0.5,
        ..StepParameters::new(dt, D)
    };
    let mut sim = Simulation::new(
        b,
        Boundaries::periodic_cell(domain),
        ContactModel::walton(K1, 0.9, 2.0 / 7.0 * K1, 0.3),
        params,
    );
    let c = collide(&mut sim, 100_000);
    assert!(c.peak_overlap > 0.0);
    let wraps = sim.bodies.image[0][0].unsigned_abs() as u64;
    (
        sim.bodies.velocity[0],
        sim.bodies.velocity[1],
        sim.bodies.angular_velocity[0],
        wraps + sim.neighbours.rebuilds * 1000,
    )
}

#[test]
fn contact_history_survives_rebuilds_and_periodic_wrap() {
    // Reference: away from the boundary, large skin (no rebuild during contact).
    let (a0, a1, aw, _) = drifting_collision(5.0 * D, 0.5 * D);
    // Tiny skin: many rebuilds during the contact.
    let (b0, b1, bw, info) = drifting_collision(5.0 * D, 2e-4 * D);
    assert!(
        info / 1000 > 10,
        "expected rebuilds during the contact, got {}",
        info / 1000
    );
    assert_eq!(
        (a0, a1, aw),
        (b0, b1, bw),
        "rebuilds must not change the collision"
    );
    // Contact straddling and crossing the periodic boundary while touching.
    let (c0, c1, cw, info) = drifting_collision(10.0 * D - 1e-4, 0.5 * D);
    assert!(info % 1000 >= 1, "the pair must wrap");
    for (x, y) in [(a0, c0), (a1, c1), (aw, cw)] {
        assert!(
            (x - y).norm() < 1e-9 * x.norm(),
            "wrap changed the collision: {x:?} vs {y:?}"
        );
    }
    // Friction acted: the relative sliding velocity changed.
    assert!(((a1 - a0).x + 0.6).abs() > 1e-3, "friction must act");
}

/// Rows known apart are skipped in the dilute Couette cell, and the run is
/// the same to the bit as one where no row is ever skipped (an infinite
/// closure bound, set before each step, makes it test every row).
#[test]
fn rows_known_apart_are_skipped_without_changing_a_bit() {
    let o = ["packing.growth_steps=300", "packing.relax_steps=300"].map(String::from);
    let s = Scenario::load(Path::new("scenarios/couette.toml"), &o).unwrap();
    let mut skipping = build(&s).unwrap().simulation;
    let mut testing_all = skipping.clone();
    let (steps, rows) = (600, skipping.n_dynamic());
    let mut known_apart = 0;
    for _ in 0..steps {
        skipping.step().unwrap();
        testing_all.neighbours.closure_bound = f64::INFINITY;
        testing_all.step().unwrap();
        let nl = &skipping.neighbours;
        known_apart += (nl.apart_until.iter())
            .filter(|&&t| f64::from(t) > nl.closure_bound)
            .count();
    }
    assert_eq!(
        granular::bench::state_hash(&skipping),
        granular::bench::state_hash(&testing_all)
    );
    // Most rows of this dilute flow are apart at a given step.
    let share = known_apart as f64 / (steps * rows) as f64;
    assert!(share > 0.5, "rows known apart: {share:.3}");
    // And none in the other run (an empty row's bound is NaN: tested too).
    let nl = &testing_all.neighbours;
    let apart = |t: &&f32| f64::from(**t) > nl.closure_bound;
    assert_eq!(nl.apart_until.iter().filter(apart).count(), 0);
}

/// A list regrouped into blocks of another size and back (a checkpoint of
/// format 5, blocks of 256, is read so) keeps every pair's history, and the
/// run its bits.
#[test]
fn regrouped_histories_keep_every_pair_and_the_bits() {
    use granular::engine::neighbours::FORCE_BLOCK_OF_FORMAT_5;
    let o = ["packing.growth_steps=300", "packing.relax_steps=300"].map(String::from);
    let s = Scenario::load(Path::new("scenarios/annulus.toml"), &o).unwrap();
    let mut sim = build(&s).unwrap().simulation;
    for _ in 0..300 {
        sim.step().unwrap();
    }
    let histories = |sim: &Simulation| -> Vec<_> {
        let nl = &sim.neighbours;
        nl.histories().map(|(i, j, h)| (i, j, *h)).collect()
    };
    let before = histories(&sim);
    assert!(before.len() > 100, "{} histories", before.len());
    let mut regrouped = sim.clone();
    let block = sim.neighbours.block.get();
    let nl = &mut regrouped.neighbours;
    nl.regroup(block, FORCE_BLOCK_OF_FORMAT_5);
    let old_blocks = sim.n_dynamic().div_ceil(FORCE_BLOCK_OF_FORMAT_5);
    assert_eq!(
        (nl.pools.len(), nl.contact_blocks.len()),
        (old_blocks, old_blocks)
    );
    nl.regroup(FORCE_BLOCK_OF_FORMAT_5, block);
    assert_eq!(histories(&regrouped), before);
    regrouped.check_consistency().unwrap();
    for _ in 0..300 {
        sim.step().unwrap();
        regrouped.step().unwrap();
    }
    assert_eq!(
        granular::bench::state_hash(&sim),
        granular::bench::state_hash(&regrouped)
    );
}
