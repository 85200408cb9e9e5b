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
