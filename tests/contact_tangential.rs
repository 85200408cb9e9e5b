//! Walton's tangential model (SPEC 3.2) and oblique impacts (SPEC §8).

mod common;
use common::*;
use granular::engine::boundary::{Boundaries, Domain, Floor};
use granular::engine::contact::{ContactHistory, ContactModel, WaltonTangential};
use granular::engine::particles::{Bodies, Vec3, species};
use granular::engine::{Simulation, StepParameters};
use std::f64::consts::PI;

const MU: f64 = 0.3;
const N: f64 = 10.0;
const KT0: f64 = 1.0e4;

fn normal() -> Vec3 {
    Vec3::new(0.0, 1.0, 0.0)
}

/// Mindlin's monotonic loading curve `T/(mu N) = 1 - (1 - s/s*)^(3/2)`, `s* = 3 mu N / (2 K_T0)`.
#[test]
fn monotonic_loading_follows_mindlin_curve() {
    let law = WaltonTangential::new(KT0, MU);
    let s_star = 3.0 * MU * N / (2.0 * KT0);
    let steps = 2000;
    let ds = 2.0 * s_star / steps as f64;
    let mut h = ContactHistory {
        normal_force: N,
        loading: true,
        ..Default::default()
    };
    let mut worst: f64 = 0.0;
    for k in 1..=steps {
        // Sphere i moves by -ds along x relative to j: the force on i points along +x.
        let t = law.update(&mut h, N, normal(), Vec3::new(-ds, 0.0, 0.0));
        h.normal_force = N;
        let s = k as f64 * ds;
        let expected = if s < s_star {
            1.0 - (1.0 - s / s_star).powf(1.5)
        } else {
            1.0
        };
        worst = worst.max((t.x / (MU * N) - expected).abs());
        assert!(t.norm() <= MU * N * (1.0 + 1e-12), "|T| exceeds mu N");
    }
    assert!(
        worst < 0.01,
        "largest deviation from Mindlin's curve: {worst}"
    );
}

/// After loading to T1 = T*, reversing follows the Walton decreasing branch:
/// `T* - T = (mu N + T*) [1 - (1 - sigma/sigma*)^(3/2)]`, `sigma* = 3 (mu N + T*) / (2 K_T0)`.
#[test]
fn unloading_follows_the_walton_branch() {
    let law = WaltonTangential::new(KT0, MU);
    let s_star = 3.0 * MU * N / (2.0 * KT0);
    let steps = 2000;
    let ds = s_star / steps as f64;
    let mut h = ContactHistory {
        normal_force: N,
        loading: true,
        ..Default::default()
    };
    let mut t = Vec3::zeros();
    for _ in 0..steps / 2 {
        t = law.update(&mut h, N, normal(), Vec3::new(-ds, 0.0, 0.0));
        h.normal_force = N;
    }
    let t_star = t.x;
    assert!(t_star > 0.3 * MU * N && t_star < MU * N);
    let sigma_star = 3.0 * (MU * N + t_star) / (2.0 * KT0);
    let mut worst: f64 = 0.0;
    let back_steps = (1.5 * sigma_star / ds) as usize;
    for k in 1..=back_steps {
        t = law.update(&mut h, N, normal(), Vec3::new(ds, 0.0, 0.0));
        h.normal_force = N;
        let sigma = k as f64 * ds;
        let u = if sigma < sigma_star {
            (MU * N + t_star) * (1.0 - (1.0 - sigma / sigma_star).powf(1.5))
        } else {
            MU * N + t_star
        };
        worst = worst.max(((t_star - u) - t.x).abs() / (MU * N));
        assert!(t.norm() <= MU * N * (1.0 + 1e-12));
    }
    assert!(
        worst < 0.01,
        "deviation from the Walton unloading branch: {worst} (mu N units)"
    );
    assert!(
        (t.x + MU * N).abs() < 1e-9 * MU * N,
        "full reversal ends in sliding at -mu N, got {}",
        t.x
    );
}

/// Random displacements with a varying normal force: |T| never exceeds mu N.
#[test]
fn tangential_force_never_exceeds_coulomb_limit() {
    use rand::{Rng, SeedableRng};
    let law = WaltonTangential::new(KT0, MU);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let mut h = ContactHistory::default();
    let mut n_force = N;
    for _ in 0..100_000 {
        n_force = (n_force * (1.0 + 0.1 * (rng.r#gen::<f64>() - 0.5))).clamp(0.1, 100.0);
        let ds = Vec3::new(rng.r#gen::<f64>() - 0.5, 0.0, rng.r#gen::<f64>() - 0.5) * 2e-4;
        let t = law.update(&mut h, n_force, normal(), ds);
        h.normal_force = n_force;
        assert!(
            t.norm() <= MU * n_force * (1.0 + 1e-12),
            "|T| = {} > mu N = {}",
            t.norm(),
            MU * n_force
        );
        assert!(
            t.y.abs() < 1e-12 * (1.0 + t.norm()),
            "T must stay in the tangent plane"
        );
    }
}

fn floor_domain() -> Domain {
    Domain {
        lo: Vec3::new(-1.0, -1.0, 0.0),
        lengths: Vec3::new(2.0, 2.0, 2.0),
        periodic: [false; 3],
        sliding: Default::default(),
    }
}

/// Oblique impact on the floor in gross sliding, no initial spin:
/// `e_t = 1 - mu (1 + e) / tan(theta)` and `R omega' = (5/2) mu (1 + e) v_n`.
#[test]
fn oblique_impact_in_gross_sliding() {
    let e = 0.9;
    let k1 = 1.0e7;
    let m = flow_mass();
    let dt = PI / 2.0 * (m / k1).sqrt() * (1.0 + e) / 2000.0;
    for (name, model) in [
        ("walton", ContactModel::walton(k1, e, 2.0 / 7.0 * k1, MU)),
        (
            "linear",
            ContactModel::linear(
                k1,
                granular::engine::contact::linear::damping_for_restitution(k1, e, m),
                2.0 / 7.0 * k1,
                MU,
                false,
            ),
        ),
    ] {
        for tan_theta in [2.5, 4.0, 8.0] {
            let v_n = 0.5;
            let v_t = v_n * tan_theta;
            let mut b = Bodies::default();
            let i = b.push_dynamic(
                Vec3::new(0.0, 0.0, 0.5 * D + 1e-7),
                0.5 * D,
                RHO,
                species::FLOW,
            );
            b.velocity[i] = Vec3::new(v_t, 0.0, -v_n);
            let boundaries = Boundaries {
                floor: Some(Floor::new(0.0, b.n_dynamic)),
                ..Boundaries::periodic_cell(floor_domain())
            };
            let params = StepParameters {
                overlap_limit_d: 0.5,
                ..StepParameters::new(dt, D)
            };
            let mut sim = Simulation::new(b, boundaries, model, params);
            let (mut touched, mut left) = (false, false);
            for _ in 0..100_000 {
                sim.step().unwrap();
                let h = sim.boundaries.floor.as_ref().unwrap().history[0];
                if h.alpha_max > 0.0 {
                    touched = true;
                } else if touched {
                    // The contact has ended: its history is the default again.
                    assert_eq!(h, ContactHistory::default(), "{name}: floor history kept");
                    left = true;
                    break;
                }
            }
            assert!(
                left,
                "{name} tan {tan_theta}: the floor history was not reset"
            );
            let v = sim.bodies.velocity[0];
            let w = sim.bodies.angular_velocity[0];
            let e_n = v.z / v_n;
            let e_t = v.x / v_t;
            let expected_e_t = 1.0 - MU * (1.0 + e) / tan_theta;
            // Friction at the bottom points along -x: the torque spins the sphere about +y.
            let r_omega = w.y * 0.5 * D;
            let expected_spin = 2.5 * MU * (1.0 + e) * v_n;
            if name == "walton" {
                assert!((e_n - e).abs() < 1e-3, "{name}: normal restitution {e_n}");
            }
            assert!(
                (e_t - expected_e_t).abs() / expected_e_t < 0.02,
                "{name} tan {tan_theta}: e_t {e_t} vs {expected_e_t}"
            );
            assert!(
                (r_omega - expected_spin).abs() / expected_spin < 0.02,
                "{name} tan {tan_theta}: R w' {r_omega} vs {expected_spin}"
            );
        }
    }
}

fn spinning_pair(w1: Vec3, w2: Vec3, k1: f64) -> Simulation {
    let mut b = head_on_pair(0.5);
    b.angular_velocity[0] = w1;
    b.angular_velocity[1] = w2;
    let dt = PI * (0.5 * flow_mass() / k1).sqrt() / 1000.0;
    simulation(
        b,
        open_box(1.0),
        ContactModel::walton(k1, 0.9, 2.0 / 7.0 * k1, MU),
        dt,
    )
}

/// Counter-rotating spheres (equal surface velocities at the contact): no
/// sliding, so the centres gain no tangential velocity and the spins stay.
#[test]
fn counter_rotating_spheres_keep_zero_tangential_velocity() {
    let w = Vec3::new(0.0, 0.0, 50.0);
    let mut sim = spinning_pair(w, -w, K1);
    collide(&mut sim, 1_000_000);
    for i in 0..2 {
        let v = sim.bodies.velocity[i];
        assert!(
            v.y.abs() < 1e-12 && v.z.abs() < 1e-12,
            "sphere {i}: tangential velocity {v:?}"
        );
    }
    assert!((sim.bodies.angular_velocity[0] - w).norm() < 1e-9);
    assert!((sim.bodies.angular_velocity[1] + w).norm() < 1e-9);
}

/// Co-rotating spheres: friction gives opposite tangential velocities; linear
/// and angular momentum are conserved, and the final tangential velocities cancel.
#[test]
fn co_rotating_spheres_conserve_momentum_and_cancel() {
    let w = Vec3::new(0.0, 0.0, 50.0);
    let mut sim = spinning_pair(w, w, K1);
    let angular = |s: &Simulation| {
        let b = &s.bodies;
        (0..2).fold(Vec3::zeros(), |acc, i| {
            let inertia = 0.4 * b.mass[i] * b.radius[i].powi(2);
            acc + b.angular_velocity[i] * inertia
                + b.position[i].cross(&(b.velocity[i] * b.mass[i]))
        })
    };
    let l0 = angular(&sim);
    collide(&mut sim, 1_000_000);
    let v0 = sim.bodies.velocity[0];
    let v1 = sim.bodies.velocity[1];
    assert!(
        v0.y.abs() > 1e-4,
        "friction must act on co-rotating spheres"
    );
    assert!(
        (v0.y + v1.y).abs() < 1e-12,
        "tangential velocities must cancel: {} {}",
        v0.y,
        v1.y
    );
    let l1 = angular(&sim);
    assert!(
        (l1 - l0).norm() < 1e-9 * l0.norm(),
        "angular momentum {l0:?} -> {l1:?}"
    );
}
