//! e = 1, mu = 0 gas in a fully periodic box (SPEC §8): total energy conserved
//! within integration error, momentum conserved to round-off in every step,
//! including across the periodic wrap.

mod common;
use common::*;
use granular::engine::Simulation;
use granular::engine::boundary::Domain;
use granular::engine::contact::ContactModel;
use granular::engine::packing::{Region, place_random};
use granular::engine::particles::{Bodies, Vec3, species};
use rand::{Rng, SeedableRng};

fn gas(n: usize, solids_fraction: f64, seed: u64) -> Simulation {
    let side = (n as f64 * std::f64::consts::PI / 6.0 * D.powi(3) / solids_fraction).cbrt();
    let domain = Domain {
        lo: Vec3::zeros(),
        lengths: Vec3::repeat(side),
        periodic: [true; 3],
        sliding: Default::default(),
    };
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let radii = vec![0.5 * D; n];
    let region = Region {
        lo: Vec3::zeros(),
        hi: Vec3::repeat(side),
    };
    let positions = place_random(&mut rng, &radii, region, &[], [true; 3], domain.lengths).unwrap();
    let mut b = Bodies::default();
    for p in positions {
        let i = b.push_dynamic(p, 0.5 * D, RHO, species::FLOW);
        b.velocity[i] = Vec3::from_fn(|_, _| rng.r#gen::<f64>() - 0.5);
        b.angular_velocity[i] = Vec3::from_fn(|_, _| 20.0 * (rng.r#gen::<f64>() - 0.5));
    }
    let dt = std::f64::consts::PI * (flow_mass() / (2.0 * K1)).sqrt() / 30.0;
    simulation(
        b,
        domain,
        ContactModel::walton(K1, 1.0, 2.0 / 7.0 * K1, 0.0),
        dt,
    )
}

#[test]
fn elastic_frictionless_gas_conserves_energy_and_momentum() {
    let mut sim = gas(1000, 0.2, 3);
    let n = sim.n_dynamic();
    let mass = sim.bodies.mass.clone();
    let p0 = sim.momentum();
    let scale: f64 = (0..n)
        .map(|i| mass[i] * sim.bodies.velocity[i].norm())
        .sum();
    let mut e0 = None;
    let mut worst_energy: f64 = 0.0;
    let mut worst_momentum: f64 = 0.0;
    let mut wraps = 0;
    let mut collisions = 0usize;
    for step in 0..100_000u64 {
        let v_before = sim.bodies.velocity.clone();
        let images_before: i32 = sim
            .bodies
            .image
            .iter()
            .map(|im| im.iter().map(|k| k.abs()).sum::<i32>())
            .sum();
        sim.step().unwrap();
        let images_after: i32 = sim
            .bodies
            .image
            .iter()
            .map(|im| im.iter().map(|k| k.abs()).sum::<i32>())
            .sum();
        wraps += (images_after - images_before).unsigned_abs() as usize;
        let dp = (sim.momentum() - p0).norm() / scale;
        worst_momentum = worst_momentum.max(dp);
        assert!(dp < 1e-12, "step {step}: momentum drift {dp:e}");
        if step % 100 == 0 {
            // Energy at full step t: v(t) = (v(t - dt/2) + v(t + dt/2)) / 2, overlaps at x(t).
            let kinetic: f64 = (0..n)
                .map(|i| {
                    0.5 * mass[i] * (0.5 * (v_before[i] + sim.bodies.velocity[i])).norm_squared()
                })
                .sum();
            let e = kinetic + sim.elastic_energy();
            collisions += sim.neighbours.contacts().count();
            let e0 = *e0.get_or_insert(e);
            worst_energy = worst_energy.max((e - e0).abs() / e0);
        }
    }
    eprintln!(
        "energy drift {worst_energy:e}, momentum drift {worst_momentum:e}, wraps {wraps}, contacts sampled {collisions}"
    );
    assert!(worst_energy < 1e-3, "energy drift {worst_energy:e}");
    assert!(
        wraps > 100,
        "the test must cross the periodic boundary ({wraps} wraps)"
    );
    assert!(
        collisions > 1000,
        "the gas must collide ({collisions} contacts sampled)"
    );
}

/// One step of the warmed gravity annulus (482 free spheres in 4 force
/// blocks, friction 0.2, floor, moving wall) changes every free sphere's
/// velocity and spin by the sum of its contacts' impulses, as the step's
/// contact records give them, plus gravity (SPEC §4): `dv = sum F dt / m +
/// g dt` (j gets `-F`), `dw = sum l n x F_t dt / I`, within round-off of the
/// sum (the force pass sums within a block, the drift across blocks).
#[test]
fn a_step_applies_the_sum_of_its_contact_impulses() {
    use granular::config::Scenario;
    use granular::engine::neighbours::FLOOR;
    use granular::runner::Runner;
    let overrides = [
        "packing.growth_steps=300".into(),
        "packing.relax_steps=300".into(),
    ];
    let s = Scenario::load(std::path::Path::new("scenarios/annulus.toml"), &overrides).unwrap();
    let mut runner = Runner::new(s, None).unwrap();
    runner.run_for(0.05, |_| {}).unwrap();
    let sim = &mut runner.sim;
    let n = sim.n_dynamic();
    assert!(n > 3 * 128, "several force blocks: {n} free spheres");
    let (v0, w0) = (
        sim.bodies.velocity.clone(),
        sim.bodies.angular_velocity.clone(),
    );
    sim.step().unwrap();
    let (dt, g) = (sim.params.dt, sim.params.gravity);
    let b = &sim.bodies;
    // Expected impulses per sphere, and the sum of their magnitudes (the
    // scale of the round-off).
    let mut dv = vec![g * dt; n];
    let mut dw = vec![Vec3::zeros(); n];
    let mut scale_v = vec![(g * dt).norm(); n];
    let mut scale_w = vec![0.0; n];
    let (mut cross, mut with_floor) = (0, 0);
    for c in sim.neighbours.contact_blocks.iter().flatten() {
        let i = c.i as usize;
        let (fi, ti) = (
            c.force * (b.inv_mass[i] * dt),
            c.moment * c.lever[0] * (b.inv_inertia[i] * dt),
        );
        dv[i] += fi;
        dw[i] += ti;
        scale_v[i] += fi.norm();
        scale_w[i] += ti.norm();
        with_floor += usize::from(c.j == FLOOR);
        let j = c.j as usize;
        if j < n {
            cross += usize::from(i / 128 != j / 128);
            let (fj, tj) = (
                -c.force * (b.inv_mass[j] * dt),
                c.moment * c.lever[1] * (b.inv_inertia[j] * dt),
            );
            dv[j] += fj;
            dw[j] += tj;
            scale_v[j] += fj.norm();
            scale_w[j] += tj.norm();
        }
    }
    assert!(
        cross > 10 && with_floor > 10,
        "{cross} contacts across blocks, {with_floor} with the floor"
    );
    let mut spun = 0;
    for k in 0..n {
        let (ev, ew) = (
            b.velocity[k] - v0[k] - dv[k],
            b.angular_velocity[k] - w0[k] - dw[k],
        );
        // A few ulps of each term summed, and of v itself.
        let tol_v = 1e-14 * (scale_v[k] + v0[k].norm() + b.velocity[k].norm());
        let tol_w = 1e-14 * (scale_w[k] + w0[k].norm() + b.angular_velocity[k].norm());
        assert!(
            ev.norm() <= tol_v,
            "sphere {k}: dv off by {} (tolerance {tol_v:e})",
            ev.norm()
        );
        assert!(
            ew.norm() <= tol_w,
            "sphere {k}: dw off by {} (tolerance {tol_w:e})",
            ew.norm()
        );
        spun += usize::from(dw[k].norm() > 0.0);
    }
    assert!(spun > n / 2, "friction turns most spheres: {spun} of {n}");
}
