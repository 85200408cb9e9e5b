//! Head-on collisions against the analytic results of SPEC 3.1, 3.3 and §8.

mod common;
use common::*;
use granular::engine::contact::ContactModel;
use granular::engine::contact::linear::damping_for_restitution;
use granular::engine::particles::{Bodies, Vec3, species};
use std::f64::consts::PI;

const E: f64 = 0.9;

/// Time step resolving the contact with ~2000 steps (discretisation error << 1 %).
fn fine_dt(reduced_mass: f64) -> f64 {
    PI / 2.0 * (reduced_mass / K1).sqrt() * (1.0 + E) / 2000.0
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn walton_braun_pair_restitution_is_e_for_any_impact_speed() {
    let m_star = 0.5 * flow_mass();
    for v0 in [0.01, 0.1, 1.0] {
        for dt in [
            fine_dt(m_star),
            PI * E * (flow_mass() / (2.0 * K1)).sqrt() / 30.0,
        ] {
            let mut sim = simulation(
                head_on_pair(v0),
                open_box(1.0),
                ContactModel::walton(K1, E, 2.0 / 7.0 * K1, 0.02),
                dt,
            );
            collide(&mut sim, 1_000_000);
            let v_rel = (sim.bodies.velocity[1] - sim.bodies.velocity[0]).x;
            let e = v_rel / v0;
            assert!(
                (e - E).abs() < 1e-3,
                "v0 = {v0}, dt = {dt:e}: restitution {e} vs {E}"
            );
        }
    }
}

#[test]
fn walton_braun_pair_contact_time_peak_overlap_force_and_residual() {
    let m_star = 0.5 * flow_mass();
    for v0 in [0.01, 0.1, 1.0] {
        let dt = fine_dt(m_star);
        let mut sim = simulation(
            head_on_pair(v0),
            open_box(1.0),
            ContactModel::walton(K1, E, 2.0 / 7.0 * K1, 0.0),
            dt,
        );
        let c = collide(&mut sim, 1_000_000);
        let t_c = PI / 2.0 * (m_star / K1).sqrt() * (1.0 + E);
        let alpha_peak = v0 * (m_star / K1).sqrt();
        let f_peak = v0 * (m_star * K1).sqrt();
        let residual = alpha_peak * (1.0 - E * E);
        let t_measured = c.steps_with_force as f64 * dt;
        assert!(
            rel(t_measured, t_c) < 0.01,
            "v0 {v0}: contact time {t_measured:e} vs {t_c:e}"
        );
        assert!(
            rel(c.peak_overlap, alpha_peak) < 0.01,
            "v0 {v0}: peak overlap {:e} vs {alpha_peak:e}",
            c.peak_overlap
        );
        assert!(
            rel(c.peak_force, f_peak) < 0.01,
            "v0 {v0}: peak force {:e} vs {f_peak:e}",
            c.peak_force
        );
        assert!(
            rel(c.residual_overlap, residual) < 0.01,
            "v0 {v0}: residual {:e} vs {residual:e}",
            c.residual_overlap
        );
        // Energy lost: 1 - e^2 of the relative kinetic energy.
        let v_rel = (sim.bodies.velocity[1] - sim.bodies.velocity[0]).x;
        let lost = 1.0 - (v_rel / v0).powi(2);
        assert!((lost - (1.0 - E * E)).abs() < 2e-3, "energy lost {lost}");
    }
}

/// A free sphere hitting a fixed wall sphere: the same laws with m* = m.
#[test]
fn walton_braun_sphere_on_fixed_wall_sphere() {
    let m = flow_mass();
    for v0 in [0.01, 0.1, 1.0] {
        let mut b = Bodies::default();
        let i = b.push_dynamic(
            Vec3::new(-0.5 * D - 1e-6, 0.0, 0.0),
            0.5 * D,
            RHO,
            species::FLOW,
        );
        b.velocity[i] = Vec3::new(v0, 0.0, 0.0);
        b.push_wall(Vec3::new(0.5 * D, 0.0, 0.0), Vec3::zeros(), 0.5 * D, RHO);
        let dt = fine_dt(m);
        let mut sim = simulation(
            b,
            open_box(1.0),
            ContactModel::walton(K1, E, 2.0 / 7.0 * K1, 0.0),
            dt,
        );
        let c = collide(&mut sim, 1_000_000);
        let e = -sim.bodies.velocity[0].x / v0;
        assert!((e - E).abs() < 1e-3, "v0 {v0}: restitution {e}");
        let t_c = PI / 2.0 * (m / K1).sqrt() * (1.0 + E);
        let alpha_peak = v0 * (m / K1).sqrt();
        assert!(rel(c.steps_with_force as f64 * dt, t_c) < 0.01);
        assert!(rel(c.peak_overlap, alpha_peak) < 0.01);
        assert!(rel(c.peak_force, v0 * (m * K1).sqrt()) < 0.01);
        assert!(rel(c.residual_overlap, alpha_peak * (1.0 - E * E)) < 0.01);
        assert_eq!(
            sim.bodies.position[1],
            Vec3::new(0.5 * D, 0.0, 0.0),
            "wall sphere must not move"
        );
    }
}

/// Variable unloading `K2 = K1 + S N_max`: restitution `sqrt(K1/K2)` falls with impact speed.
#[test]
fn walton_braun_variable_unloading_restitution_falls_with_speed() {
    use granular::engine::contact::{WaltonBraun, WaltonLaw, WaltonTangential};
    let m_star = 0.5 * flow_mass();
    let slope = 2.0e3; // S [1/m]
    let mut last = 1.0;
    for v0 in [0.01, 0.1, 1.0] {
        let model = ContactModel::Walton(WaltonLaw {
            normal: WaltonBraun::variable(K1, slope),
            tangential: WaltonTangential::new(2.0 / 7.0 * K1, 0.0),
        });
        let mut sim = simulation(head_on_pair(v0), open_box(1.0), model, fine_dt(m_star));
        let c = collide(&mut sim, 1_000_000);
        let e = (sim.bodies.velocity[1] - sim.bodies.velocity[0]).x / v0;
        let k2 = K1 + slope * K1 * c.peak_overlap;
        let expected = (K1 / k2).sqrt();
        assert!(
            (e - expected).abs() < 1e-3,
            "v0 {v0}: e {e} vs sqrt(K1/K2) {expected}"
        );
        assert!(e < last, "restitution must fall with impact speed");
        last = e;
    }
}

#[test]
fn linear_model_restitution_matches_eta_n() {
    let m_star = 0.5 * flow_mass();
    for e_target in [0.5, 0.9, 0.99] {
        for v0 in [0.01, 1.0] {
            let eta = damping_for_restitution(K1, e_target, m_star);
            let dt = PI * (m_star / K1).sqrt() / 1000.0;
            let mut sim = simulation(
                head_on_pair(v0),
                open_box(1.0),
                ContactModel::linear(K1, eta, 2.0 / 7.0 * K1, 0.0, false),
                dt,
            );
            collide(&mut sim, 1_000_000);
            let e = (sim.bodies.velocity[1] - sim.bodies.velocity[0]).x / v0;
            assert!(rel(e, e_target) < 0.01, "e {e} vs {e_target} at v0 {v0}");
        }
    }
}
