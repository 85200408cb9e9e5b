//! Diagnostics against exact answers (SPEC §5).

mod common;
use common::*;
use granular::analysis::synthetic::standard_normal_pair;
use granular::diagnostics::intruder::{CollisionEvents, IntruderStats, sample_intruder};
use granular::diagnostics::msd::MsdAccumulator;
use granular::diagnostics::profiles::{
    Zones, collisional_stress, sphere_slab_volume, zone_profiles_of,
};
use granular::diagnostics::walls::{interpolate, slip};
use granular::engine::Simulation;
use granular::engine::boundary::Domain;
use granular::engine::contact::ContactModel;
use granular::engine::particles::{Bodies, Vec3, species};
use rand::SeedableRng;
use std::f64::consts::PI;

/// Simple cubic lattice of spheres of diameter `D` with spacing `a` in a periodic box of `n^3` sites.
fn lattice(n: usize, a: f64) -> Simulation {
    let mut b = Bodies::default();
    for ix in 0..n {
        for iy in 0..n {
            for iz in 0..n {
                let p = Vec3::new(ix as f64 + 0.5, iy as f64 + 0.5, iz as f64 + 0.5) * a;
                b.push_dynamic(p, 0.5 * D, RHO, species::FLOW);
            }
        }
    }
    let domain = Domain {
        lo: Vec3::zeros(),
        lengths: Vec3::repeat(n as f64 * a),
        periodic: [true; 3],
        sliding: Default::default(),
    };
    simulation(
        b,
        domain,
        ContactModel::walton(K1, 0.9, 2.0 / 7.0 * K1, 0.0),
        1e-5,
    )
}

#[test]
fn slab_volume_of_a_sphere_is_exact() {
    let r: f64 = 0.3;
    let full = 4.0 / 3.0 * PI * r.powi(3);
    assert!((sphere_slab_volume(0.0, r, -1.0, 1.0) - full).abs() < 1e-15);
    assert!((sphere_slab_volume(0.0, r, 0.0, 1.0) - 0.5 * full).abs() < 1e-15);
    // Cap of height h: pi h^2 (3 r - h) / 3.
    let h = 0.1;
    let cap = PI * h * h * (3.0 * r - h) / 3.0;
    assert!((sphere_slab_volume(0.0, r, r - h, 5.0) - cap).abs() < 1e-15);
    assert_eq!(sphere_slab_volume(0.0, r, 0.5, 0.6), 0.0);
}

#[test]
fn lattice_gives_exact_solids_fraction_per_zone() {
    let a = 1.25 * D;
    let n = 6;
    let sim = lattice(n, a);
    let l = n as f64 * a;
    let exact = PI / 6.0 * D.powi(3) / a.powi(3);
    // Zones aligned with the lattice layers.
    let zones = Zones {
        y0: 0.0,
        y1: l,
        count: n,
        area: l * l,
    };
    let p = zone_profiles_of(&sim, &zones, |_| true);
    for (k, nu) in p.solids_fraction.iter().enumerate() {
        assert!((nu - exact).abs() < 1e-12, "zone {k}: {nu} vs {exact}");
        assert_eq!(p.count[k], n * n);
    }
    // Zones of half a spacing: each holds exactly one half of a layer.
    let zones = Zones {
        y0: 0.0,
        y1: l,
        count: 2 * n,
        area: l * l,
    };
    let p = zone_profiles_of(&sim, &zones, |_| true);
    for nu in &p.solids_fraction {
        assert!((nu - exact).abs() < 1e-12, "half zones: {nu} vs {exact}");
    }
}

#[test]
fn rigid_translation_gives_zero_temperature_and_the_imposed_velocity() {
    let mut sim = lattice(5, 1.3 * D);
    let v = Vec3::new(0.3, -0.1, 0.05);
    for i in 0..sim.n_dynamic() {
        sim.bodies.velocity[i] = v;
    }
    let l = sim.boundaries.domain.lengths.y;
    let zones = Zones {
        y0: 0.0,
        y1: l,
        count: 5,
        area: l * l,
    };
    let p = zone_profiles_of(&sim, &zones, |_| true);
    for k in 0..5 {
        assert!((p.mean_velocity[k] - v).norm() < 1e-15);
        assert!(
            p.temperature[k].abs() < 1e-28,
            "temperature {}",
            p.temperature[k]
        );
        assert!(p.kinetic_stress[k].norm() < 1e-25);
    }
}

#[test]
fn maxwellian_gas_gives_kinetic_pressure_n_m_t() {
    let mut sim = lattice(10, 1.5 * D);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let sigma = 0.2;
    for i in 0..sim.n_dynamic() {
        let g = |rng: &mut rand_chacha::ChaCha8Rng| standard_normal_pair(rng).0 * sigma;
        sim.bodies.velocity[i] = Vec3::new(g(&mut rng), g(&mut rng), g(&mut rng));
    }
    let l = sim.boundaries.domain.lengths.y;
    let zones = Zones {
        y0: 0.0,
        y1: l,
        count: 1,
        area: l * l,
    };
    let p = zone_profiles_of(&sim, &zones, |_| true);
    let n_density = sim.n_dynamic() as f64 / (l * l * l);
    let m = sim.bodies.mass[0];
    let pk = p.kinetic_stress[0];
    let t = p.temperature[0];
    // Exact identity: tr(P_k)/3 = n m T.
    assert!((pk.trace() / 3.0 - n_density * m * t).abs() < 1e-12 * n_density * m * t);
    // Isotropy within sampling error (1000 spheres: ~sqrt(2/1000) = 4.5 %) and T ~ sigma^2.
    for a in 0..3 {
        assert!(
            (pk[(a, a)] / (n_density * m * sigma * sigma) - 1.0).abs() < 0.15,
            "P_{a}{a}"
        );
    }
    assert!((t / (sigma * sigma) - 1.0).abs() < 0.1);
}

#[test]
fn static_compressed_pair_gives_exact_collisional_stress() {
    let mut b = Bodies::default();
    let alpha = 1e-4;
    let i = b.push_dynamic(Vec3::new(0.05, 0.05, 0.05), 0.5 * D, RHO, species::FLOW);
    let d = Vec3::new(0.6, 0.7, 0.2).normalize() * (D - alpha);
    let j = b.push_dynamic(Vec3::new(0.05, 0.05, 0.05) + d, 0.5 * D, RHO, species::FLOW);
    for k in [i, j] {
        b.inv_mass[k] = 0.0;
        b.inv_inertia[k] = 0.0;
    }
    let domain = Domain {
        lo: Vec3::zeros(),
        lengths: Vec3::repeat(0.1),
        periodic: [true; 3],
        sliding: Default::default(),
    };
    let mut sim = simulation(
        b,
        domain,
        ContactModel::walton(K1, 0.9, 2.0 / 7.0 * K1, 0.0),
        1e-5,
    );
    sim.step().unwrap();
    let zones = Zones {
        y0: 0.0,
        y1: 0.1,
        count: 1,
        area: 0.01,
    };
    let pc = collisional_stress(&sim, &zones)[0];
    let n = d.normalize();
    let force_on_i = -n * (K1 * alpha);
    let exact = (-d) * force_on_i.transpose() / 1e-3;
    assert!((pc - exact).norm() < 1e-9 * exact.norm(), "{pc} vs {exact}");
    // Repulsive contact: positive pressure along the line of centres.
    assert!((pc[(1, 1)] - (D - alpha) * K1 * alpha * n.y * n.y / 1e-3).abs() < 1e-9 * pc.norm());
}

#[test]
fn msd_of_ballistic_and_random_walk_motion() {
    let dt = 0.05;
    let v = Vec3::new(0.2, -0.1, 0.3);
    let mut acc = MsdAccumulator::new(dt, 50);
    for k in 0..400 {
        let t = k as f64 * dt;
        acc.add(vec![v * t, v * t + Vec3::new(1.0, 2.0, 3.0)]);
    }
    for (lag, (m3, my)) in acc.lags().iter().zip(acc.msd_3d().iter().zip(acc.msd_y())) {
        assert!(
            (m3 - v.norm_squared() * lag * lag).abs() < 1e-12 * (1.0 + m3),
            "3-D MSD at lag {lag}"
        );
        assert!((my - v.y * v.y * lag * lag).abs() < 1e-12 * (1.0 + my));
    }
    // Gaussian random walk, step variance s^2 per component: D = s^2 / (2 dt).
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let s = 1e-3;
    let mut walkers = vec![Vec3::zeros(); 400];
    let mut acc = MsdAccumulator::new(dt, 40);
    for _ in 0..2000 {
        for w in &mut walkers {
            let mut g = || standard_normal_pair(&mut rng).0 * s;
            *w += Vec3::new(g(), g(), g());
        }
        acc.add(walkers.clone());
    }
    let (d3, dy) = acc.diffusion().unwrap();
    let exact = s * s / (2.0 * dt);
    assert!((d3 / exact - 1.0).abs() < 0.05, "D_3d {d3} vs {exact}");
    assert!((dy / exact - 1.0).abs() < 0.05, "D_y {dy} vs {exact}");
}

/// A sphere bound in a harmonic well (Ornstein–Uhlenbeck in y, variance
/// s^2, relaxation time tau): `<dY^2>(t) = 2 s^2 (1 - exp(-t / tau))`, local
/// diffusivity `D = s^2 / tau`. The short-lag fit gives the slope of that
/// curve over 0.2-1 s; the long-lag one (5-10 s) almost none.
#[test]
fn short_lag_diffusion_of_a_bound_sphere_is_its_local_diffusivity() {
    let (dt, tau, s): (f64, f64, f64) = (0.05, 2.0, 1e-2);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    let decay = (-dt / tau).exp();
    let kick = s * (1.0 - decay * decay).sqrt();
    let mut y: Vec<f64> = (0..400)
        .map(|_| standard_normal_pair(&mut rng).0 * s)
        .collect();
    let mut acc = MsdAccumulator::new(dt, 200);
    for _ in 0..1500 {
        for v in &mut y {
            *v = *v * decay + kick * standard_normal_pair(&mut rng).0;
        }
        acc.add(y.iter().map(|&v| Vec3::new(0.0, v, 0.0)).collect());
    }
    // The least-squares slope / 2 of the exact curve over the same lags.
    let lags: Vec<f64> = (4..=20).map(|k| k as f64 * dt).collect();
    let msd: Vec<f64> = lags
        .iter()
        .map(|t| 2.0 * s * s * (1.0 - (-t / tau).exp()))
        .collect();
    let (mx, my) = (
        lags.iter().sum::<f64>() / 17.0,
        msd.iter().sum::<f64>() / 17.0,
    );
    let sxy: f64 = lags
        .iter()
        .zip(&msd)
        .map(|(x, y)| (x - mx) * (y - my))
        .sum();
    let sxx: f64 = lags.iter().map(|x| (x - mx) * (x - mx)).sum();
    let expected = sxy / sxx / 2.0;
    let local = s * s / tau;
    assert!(expected > 0.7 * local && expected < 0.9 * local);
    let (_, dy_short) = acc.short_lag_diffusion().unwrap();
    assert!(
        (dy_short / expected - 1.0).abs() < 0.05,
        "short-lag D_y {dy_short} vs {expected}"
    );
    let (_, dy_long) = acc.diffusion().unwrap();
    assert!(dy_long.abs() < 0.1 * local, "long-lag D_y {dy_long}");
    // Too few lags for the window: none.
    let mut short = MsdAccumulator::new(0.5, 4);
    for k in 0..10 {
        short.add(vec![Vec3::new(0.0, k as f64, 0.0)]);
    }
    assert_eq!(short.short_lag_diffusion(), None);
}

#[test]
fn slip_from_an_interpolated_profile() {
    let centres = [0.5, 1.5, 2.5, 3.5];
    let u = [-0.5, -0.1, 0.1, 0.5];
    assert!((interpolate(&centres, &u, 1.0) + 0.3).abs() < 1e-15);
    // Lower wall at y = 0 moving at -1: u(1) = -0.3, slip = (-1 + 0.3) / -1 = 0.7.
    assert!((slip(&centres, &u, 0.0, -1.0, 1.0, true) - 0.7).abs() < 1e-15);
    assert!((slip(&centres, &u, 4.0, 1.0, 1.0, false) - 0.7).abs() < 1e-15);
}

/// `bodies` in a periodic 0.2 m box (dt 1e-5 s), sphere `intruder` the
/// intruder, the spheres of `pinned` held in place.
fn intruder_cell(mut bodies: Bodies, intruder: usize, pinned: &[usize]) -> Simulation {
    for &k in pinned {
        bodies.inv_mass[k] = 0.0;
        bodies.inv_inertia[k] = 0.0;
    }
    let domain = Domain {
        lo: Vec3::zeros(),
        lengths: Vec3::repeat(0.2),
        periodic: [true; 3],
        sliding: Default::default(),
    };
    let mut sim = simulation(
        bodies,
        domain,
        ContactModel::walton(K1, 0.9, 2.0 / 7.0 * K1, 0.0),
        1e-5,
    );
    sim.intruders = vec![intruder];
    sim
}

#[test]
fn intruder_contacts_angles_and_critical_time() {
    // An intruder (pinned) with a partner touching on its lower side (theta = 270 deg).
    let mut b = Bodies::default();
    let big = b.push_dynamic(Vec3::new(0.1, 0.1, 0.1), D, RHO, species::INTRUDER);
    let small = b.push_dynamic(
        Vec3::new(0.1, 0.1 - 1.5 * D + 1e-4, 0.1),
        0.5 * D,
        RHO,
        species::FLOW,
    );
    let mut sim = intruder_cell(b, big, &[big, small]);
    sim.step().unwrap();
    let s = sample_intruder(&sim, big);
    assert_eq!(s.contacts, 1);
    assert!(
        (s.angles_deg[0] - 270.0).abs() < 1e-9,
        "angle {}",
        s.angles_deg[0]
    );
    assert_eq!(s.upper_lower(), (0, 1));
    // The partner below pushes the intruder up (+y) with K1 alpha.
    assert!((s.net_force.y - K1 * 1e-4).abs() < 1e-9);
    let mut stats = IntruderStats::new(4);
    stats.add(0.0, &s, Some(0), 0.15);
    assert_eq!(
        stats.angle_histogram[22], 1.0,
        "270 deg falls in bin 22 (264-276)"
    );
    assert_eq!(stats.asymmetry()[0], -2.0);
    let mut above = s.clone();
    above.position.y = 0.16;
    stats.add(1.5, &above, Some(3), 0.15);
    assert_eq!(stats.critical_time, Some(1.5));
}

#[test]
fn collision_events_count_first_touches_per_strip_and_side() {
    let dt = 0.5;
    let mut e = CollisionEvents::new(4);
    // (partner, above): 5 and 9 above, 7 below.
    e.add_step(Some(2), dt, &[(5, true), (7, false)]); // 5, 7 touch first: 2 events
    e.add_step(Some(2), dt, &[(7, false), (5, true), (9, true)]); // 9 is new
    e.add_step(Some(2), dt, &[(9, true)]); // still touching: none
    e.add_step(Some(2), dt, &[(5, true), (9, true)]); // 5 touches again: one more
    e.add_step(Some(3), dt, &[(5, true), (9, true), (7, false)]); // 7 again, in strip 3
    e.add_step(None, dt, &[(11, false)]); // outside the strips: no count, but remembered
    e.add_step(Some(1), dt, &[(11, false)]); // 11 still touching: none
    assert_eq!(e.upper, [0.0, 0.0, 3.0, 0.0]);
    assert_eq!(e.lower, [0.0, 0.0, 1.0, 1.0]);
    assert_eq!(e.seconds, [0.0, 0.5, 2.0, 0.5]);
    let (up, low) = e.per_second();
    assert_eq!(up, [0.0, 0.0, 1.5, 0.0]);
    assert_eq!(low, [0.0, 0.0, 0.5, 2.0]);
    // Delta = 2 (3 - 1) / (3 + 1) = 1 in strip 2, -2 in strip 3 (lower only).
    assert_eq!(e.asymmetry(), [0.0, 0.0, 1.0, -2.0]);
}

#[test]
fn a_collision_between_frames_is_an_event_but_no_frame_contact() {
    // A pinned intruder (index 1, radius D) with a pinned partner touching it
    // from above (index 2), and two partners that hit it and bounce off
    // between the frames: one from below (index 0: the intruder is the pair's
    // second member) and one from above (index 3: its first).
    let centre = Vec3::new(0.1, 0.1, 0.1);
    let gap = 1e-5;
    let mut b = Bodies::default();
    let below = b.push_dynamic(
        centre - Vec3::new(0.0, 1.5 * D + gap, 0.0),
        0.5 * D,
        RHO,
        species::FLOW,
    );
    let big = b.push_dynamic(centre, D, RHO, species::INTRUDER);
    let resting = b.push_dynamic(
        centre + Vec3::new(0.0, 1.5 * D - 1e-4, 0.0),
        0.5 * D,
        RHO,
        species::FLOW,
    );
    // At 45 degrees above the intruder's centre.
    let diagonal = Vec3::new(1.0, 1.0, 0.0).normalize();
    let above = b.push_dynamic(
        centre + diagonal * (1.5 * D + gap),
        0.5 * D,
        RHO,
        species::FLOW,
    );
    let v = 0.1;
    b.velocity[below] = Vec3::new(0.0, v, 0.0);
    b.velocity[above] = -diagonal * v;
    let mut sim = intruder_cell(b, big, &[big, resting]);
    let mut stats = IntruderStats::new(2);
    let mut most_contacts = 0;
    for step in 1..=600 {
        sim.step().unwrap();
        stats.events.observe_step(&sim, big, Some(1));
        let s = sample_intruder(&sim, big);
        most_contacts = most_contacts.max(s.contacts);
        if step == 1 || step == 600 {
            assert_eq!(
                s.upper_lower(),
                (1, 0),
                "frame at step {step}: only the resting one"
            );
            stats.add(sim.time, &s, Some(1), 0.0);
        }
    }
    assert_eq!(
        most_contacts, 3,
        "both movers hit the intruder between the frames"
    );
    let e = &stats.events;
    assert_eq!(
        (e.upper[1], e.lower[1]),
        (2.0, 1.0),
        "resting + upper hit, lower hit"
    );
    assert_eq!(e.seconds[1], (0..600).fold(0.0, |t, _| t + 1e-5));
    // Frames see one upper contact each: T_up = 1, T_low = 0, Delta = 2;
    // events give Delta = 2 (2 - 1) / (2 + 1).
    assert_eq!(stats.contacts_per_frame(), (vec![0.0, 1.0], vec![0.0, 0.0]));
    assert_eq!(stats.asymmetry(), [0.0, 2.0]);
    assert_eq!(e.asymmetry(), [0.0, 2.0 / 3.0]);
}
