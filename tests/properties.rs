//! Property tests over the contact laws and the scenario parser: a collision
//! never gains energy for e <= 1, the normal force is never attractive
//! (Walton–Braun), |T| <= mu N always, and no input makes the parser panic.

mod common;
use common::*;
use granular::config::Scenario;
use granular::engine::contact::linear::damping_for_restitution;
use granular::engine::contact::{ContactHistory, ContactModel, WaltonBraun, WaltonTangential};
use granular::engine::particles::Vec3;
use proptest::prelude::*;

fn energy(sim: &granular::engine::Simulation) -> f64 {
    let (t, r) = sim.kinetic_energy();
    t + r
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Oblique, spinning collisions of two spheres never gain kinetic energy.
    #[test]
    fn collisions_never_gain_energy(
        v0 in 0.001f64..3.0,
        e in 0.05f64..=1.0,
        mu in 0.0f64..0.8,
        vt in -2.0f64..2.0,
        w in -200.0f64..200.0,
        linear in any::<bool>(),
    ) {
        let mut b = head_on_pair(v0);
        b.velocity[0].y += vt;
        b.angular_velocity[0] = Vec3::new(0.3 * w, -w, 0.5 * w);
        b.angular_velocity[1] = Vec3::new(w, 0.2 * w, -w);
        let m_star = 0.5 * flow_mass();
        let model = if linear {
            ContactModel::linear(K1, damping_for_restitution(K1, e, m_star), 2.0 / 7.0 * K1, mu, true)
        } else {
            ContactModel::walton(K1, e, 2.0 / 7.0 * K1, mu)
        };
        let dt = std::f64::consts::PI * (m_star / K1).sqrt() / 60.0;
        let mut sim = simulation(b, open_box(2.0), model, dt);
        let before = energy(&sim);
        // Until the spheres are 1.5 d apart (after touching, or after missing each other).
        for _ in 0..200_000 {
            sim.step().unwrap();
            let gap = (sim.bodies.position[1] - sim.bodies.position[0]).norm();
            if gap > 1.5 * D {
                break;
            }
        }
        let after = energy(&sim);
        prop_assert!(after <= before * (1.0 + 1e-9), "energy {before} -> {after}");
    }

    /// The latching spring is never attractive and never exceeds the loading line.
    #[test]
    fn walton_braun_force_is_never_attractive(
        e in 0.05f64..=1.0,
        overlaps in proptest::collection::vec(0.0f64..1e-3, 1..200),
        variable in any::<bool>(),
    ) {
        let law = if variable { WaltonBraun::variable(K1, 5e3) } else { WaltonBraun::constant(K1, e) };
        let mut alpha_max = 0.0;
        for a in overlaps {
            let n = law.normal_force(a, &mut alpha_max);
            prop_assert!(n >= 0.0, "attractive force {n}");
            prop_assert!(n <= K1 * a * (1.0 + 1e-12) || a < alpha_max, "above loading line");
            prop_assert!(n <= K1 * alpha_max * (1.0 + 1e-12));
        }
    }

    /// |T| <= mu N for any displacement history and changing normal force.
    #[test]
    fn tangential_force_within_coulomb_cone(
        mu in 0.0f64..1.0,
        steps in proptest::collection::vec((0.0f64..50.0, -1e-3f64..1e-3, -1e-3f64..1e-3), 1..300),
    ) {
        let law = WaltonTangential::new(2.0 / 7.0 * K1, mu);
        let mut h = ContactHistory::default();
        let n = Vec3::new(0.0, 0.0, 1.0);
        for (normal_force, dx, dy) in steps {
            let t = law.update(&mut h, normal_force, n, Vec3::new(dx, dy, 0.0));
            h.normal_force = normal_force;
            prop_assert!(t.norm() <= mu * normal_force * (1.0 + 1e-12) + 1e-300, "|T| {} > mu N {}", t.norm(), mu * normal_force);
            prop_assert!(t.iter().all(|x| x.is_finite()));
        }
    }

    /// Arbitrary text never makes the scenario parser panic.
    #[test]
    fn parser_never_panics_on_text(text in "\\PC{0,200}") {
        let _ = Scenario::from_toml_str(&text, "fuzz", &[]);
    }

    /// Arbitrary overrides of real keys give a scenario or an error naming the key.
    #[test]
    fn overrides_are_accepted_or_rejected_by_name(
        key in prop::sample::select(vec![
            "material.diameter", "material.density", "material.restitution", "material.friction",
            "contact.k1", "contact.kt_ratio", "contact.steps_per_collision", "geometry.length_x_d",
            "geometry.gap_y_d", "geometry.depth_z_d", "geometry.skin_d", "walls.sphere_diameter_d",
            "walls.lower_velocity", "packing.solids_fraction", "packing.initial_radius_fraction",
            "run.duration", "run.frame_interval", "run.zones", "seed",
        ]),
        value in prop_oneof![
            any::<f64>().prop_map(|v| format!("{v:?}")),
            any::<i64>().prop_map(|v| v.to_string()),
            Just("\"text\"".to_string()),
            Just("nan".to_string()),
            Just("-inf".to_string()),
            Just("[1, 2]".to_string()),
        ],
    ) {
        let text = std::fs::read_to_string("scenarios/couette.toml").unwrap();
        match Scenario::from_toml_str(&text, "couette.toml", &[format!("{key}={value}")]) {
            Ok(_) => {}
            Err(e) => {
                let leaf = key.rsplit('.').next().unwrap();
                let m = e.to_string();
                prop_assert!(m.contains(leaf) || m.contains("invalid type") || m.contains("invalid value"), "{key}={value}: {m}");
            }
        }
    }
}
