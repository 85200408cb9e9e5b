//! Lees–Edwards sliding images: minimum image and wrapping through y, the
//! neighbour list across the sliding boundary, a collision through it, and
//! the uniform-shear family against the kinetic theory (Lun et al. 1984).

mod common;
use common::{D, K1, RHO, simulation};
use granular::config::Scenario;
use granular::engine::boundary::{Domain, LeesEdwards};
use granular::engine::contact::walton_braun::WaltonBraun;
use granular::engine::contact::walton_tangential::WaltonTangential;
use granular::engine::contact::{ContactModel, WaltonLaw};
use granular::engine::neighbours::NeighbourList;
use granular::engine::particles::{Bodies, Vec3, species};
use granular::runner::Runner;
use granular::theory::{RadialDistribution, simple_shear};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::Path;

/// A periodic cell `lengths` sheared with images sliding at `v` [m/s], offset `offset` [m].
fn sheared_cell(lengths: Vec3, v: f64, offset: f64) -> Domain {
    Domain {
        lo: Vec3::zeros(),
        lengths,
        periodic: [true; 3],
        sliding: LeesEdwards {
            image_velocity: v,
            offset,
        },
    }
}

/// The nearest of the images `p_j + k_y (L_y y + offset x) + k_x L_x x + k_z L_z z`.
fn nearest_image_brute_force(domain: &Domain, pi: Vec3, pj: Vec3) -> Vec3 {
    let l = domain.lengths;
    let mut best = Vec3::repeat(f64::INFINITY);
    for ky in -1..=1 {
        for kx in -2..=2 {
            for kz in -1..=1 {
                let image = pj
                    + Vec3::new(
                        ky as f64 * domain.sliding.offset + kx as f64 * l.x,
                        ky as f64 * l.y,
                        kz as f64 * l.z,
                    );
                let d = image - pi;
                if d.norm() < best.norm() {
                    best = d;
                }
            }
        }
    }
    best
}

#[test]
fn minimum_images_are_the_nearest_sliding_image_for_close_pairs() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let lengths = Vec3::new(0.3, 0.25, 0.2);
    let mut checked = 0;
    for _ in 0..20_000 {
        let offset = rng.gen_range(-0.15..0.15);
        let domain = sheared_cell(lengths, 1.0, offset);
        let wrapped = domain.wrapped_image();
        let p = |rng: &mut ChaCha8Rng| {
            Vec3::new(
                rng.gen_range(0.0..lengths.x),
                rng.gen_range(0.0..lengths.y),
                rng.gen_range(0.0..lengths.z),
            )
        };
        let (pi, pj) = (p(&mut rng), p(&mut rng));
        let nearest = nearest_image_brute_force(&domain, pi, pj);
        if nearest.norm() > 0.08 {
            continue; // only close pairs (contacts, listed pairs) must agree
        }
        checked += 1;
        for (name, d) in [
            ("min_image", domain.min_image(pj - pi)),
            ("min_image_wrapped", domain.min_image_wrapped(pj - pi)),
            ("wrapped_image", wrapped.apply(pj - pi)),
        ] {
            assert!(
                (d - nearest).norm() < 1e-12,
                "{name}: {d:?} != nearest {nearest:?} (offset {offset})"
            );
        }
    }
    assert!(checked > 500, "only {checked} close pairs drawn");
}

#[test]
fn leaving_through_y_enters_the_sliding_image() {
    let domain = sheared_cell(Vec3::new(0.4, 0.3, 0.2), 2.0, 0.1);
    // Out through the top: into the image below, x - offset, v_x - V.
    let mut p = Vec3::new(0.05, 0.301, 0.1);
    let mut v = Vec3::new(0.5, 0.2, 0.0);
    let mut image = [0; 3];
    domain.wrap(&mut p, &mut v, &mut image);
    assert!((p - Vec3::new(0.35, 0.001, 0.1)).norm() < 1e-12, "{p:?}");
    assert!((v - Vec3::new(-1.5, 0.2, 0.0)).norm() < 1e-12, "{v:?}");
    assert_eq!(image, [-1, 1, 0]);
    // And back through the bottom.
    p.y -= 0.002;
    domain.wrap(&mut p, &mut v, &mut image);
    assert!((p - Vec3::new(0.05, 0.299, 0.1)).norm() < 1e-12, "{p:?}");
    assert!((v - Vec3::new(0.5, 0.2, 0.0)).norm() < 1e-12, "{v:?}");
    assert_eq!(image, [0, 0, 0]);
}

/// Random spheres in a sheared cell: the list holds exactly the pairs whose
/// nearest image is within `R_i + R_j + skin`.
fn check_neighbour_list(lengths: Vec3, offset: f64, count: usize) {
    let domain = sheared_cell(lengths, 1.0, offset);
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut b = Bodies::default();
    for _ in 0..count {
        let p = Vec3::new(
            rng.gen_range(0.0..lengths.x),
            rng.gen_range(0.0..lengths.y),
            rng.gen_range(0.0..lengths.z),
        );
        b.push_dynamic(p, 0.5 * D, RHO, species::FLOW);
    }
    let skin = 0.3 * D;
    let mut list = NeighbourList::new(skin);
    list.rebuild(&b, &domain);
    let mut listed: Vec<(u32, u32)> = list.pairs().collect();
    listed.sort_unstable();
    let mut expected = Vec::new();
    for i in 0..count {
        for j in i + 1..count {
            let d = nearest_image_brute_force(&domain, b.position[i], b.position[j]);
            if d.norm() < D + skin {
                expected.push((i as u32, j as u32));
            }
        }
    }
    assert!(expected.len() > 20, "too few pairs: {}", expected.len());
    assert_eq!(listed, expected, "offset {offset}, lengths {lengths:?}");
}

#[test]
fn neighbour_list_holds_every_pair_across_the_sliding_boundary() {
    let lengths = Vec3::new(10.0 * D, 8.0 * D, 6.0 * D);
    for offset in [0.0, 0.37 * lengths.x, -0.49 * lengths.x, 0.123] {
        check_neighbour_list(lengths, offset, 300);
    }
    // Fewer than 3 cells across y (but L_y / 2 above the reach): every row
    // is searched across x.
    check_neighbour_list(Vec3::new(10.0 * D, 3.0 * D, 6.0 * D), 0.071, 100);
}

fn walton(e: f64) -> ContactModel {
    ContactModel::Walton(WaltonLaw {
        normal: WaltonBraun::constant(K1, e),
        tangential: WaltonTangential::new(2.0 / 7.0 * K1, 0.0),
    })
}

/// Two spheres approaching head-on along y at `u` each; returns their velocities after.
fn head_on_along_y(domain: Domain, a: Vec3, b: Vec3, va: Vec3, vb: Vec3) -> (Vec3, Vec3) {
    let mut bodies = Bodies::default();
    bodies.push_dynamic(a, 0.5 * D, RHO, species::FLOW);
    bodies.push_dynamic(b, 0.5 * D, RHO, species::FLOW);
    bodies.velocity[0] = va;
    bodies.velocity[1] = vb;
    let mut sim = simulation(bodies, domain, walton(0.8), 2e-6);
    for _ in 0..2000 {
        sim.step().unwrap();
    }
    assert_eq!(sim.collisions, 1, "one collision, counted once");
    (sim.bodies.velocity[0], sim.bodies.velocity[1])
}

#[test]
fn a_collision_through_the_sliding_boundary_equals_one_inside_the_cell() {
    let lengths = Vec3::new(10.0 * D, 10.0 * D, 10.0 * D);
    let (v, offset, u, g) = (3.0, 0.031, 0.2, 1e-5);
    let x_a = 0.08;
    // A just below the top; B just above the bottom, under A's position in
    // the image above (x_B + offset = x_A), moving with that image's -V.
    let a = Vec3::new(x_a, lengths.y - 0.5 * D - g, 0.1);
    let b = Vec3::new(x_a - offset, 0.5 * D + g, 0.1);
    let (va, vb) = (Vec3::new(0.0, u, 0.0), Vec3::new(-v, -u, 0.0));
    let (a_after, b_after) = head_on_along_y(sheared_cell(lengths, v, offset), a, b, va, vb);
    // The same collision in the middle of a plain periodic cell.
    let plain = sheared_cell(lengths, 0.0, 0.0);
    let mid = 0.5 * lengths.y;
    let (a_ref, b_ref) = head_on_along_y(
        plain,
        Vec3::new(x_a, mid - 0.5 * D - g, 0.1),
        Vec3::new(x_a, mid + 0.5 * D + g, 0.1),
        va,
        Vec3::new(0.0, -u, 0.0),
    );
    assert!(
        a_ref.y < -0.7 * u,
        "the reference collision happened: {a_ref:?}"
    );
    assert!((a_after - a_ref).norm() < 1e-12, "{a_after:?} != {a_ref:?}");
    let b_expected = b_ref - Vec3::new(v, 0.0, 0.0);
    assert!(
        (b_after - b_expected).norm() < 1e-12,
        "{b_after:?} != {b_expected:?}"
    );
}

fn uniform_shear(extra: &[&str]) -> Scenario {
    let mut overrides = vec!["packing.growth_steps=1000".to_string()];
    overrides.extend(extra.iter().map(|s| s.to_string()));
    Scenario::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/uniform_shear.toml"),
        &overrides,
    )
    .unwrap()
}

/// A short run of the default cell (nu = 0.2, e = 0.9, mu = 0, ~1000
/// spheres): the profile stays linear, and T*, tau/p and the collision
/// frequency lie within 20 % of Lun et al. (CI tolerance: one run of 4 s,
/// averaged from 2 s; the study's ensembles are held to 15 %).
#[test]
fn uniform_shear_keeps_a_linear_profile_near_kinetic_theory() {
    let s = uniform_shear(&["run.average_from=2.0", "run.frame_interval=0.02"]);
    let mut runner = Runner::new(s, None).unwrap();
    runner.run_for(4.0, |_| {}).unwrap();
    let report = runner.report();
    let figures = report
        .uniform_shear
        .as_ref()
        .expect("uniform shear figures")
        .mean;
    let theory = simple_shear(0.2, 0.9, RadialDistribution::CarnahanStarling);
    let within = |name: &str, sim: f64, th: f64, tol: f64| {
        assert!(
            (sim / th - 1.0).abs() < tol,
            "{name}: simulation {sim}, theory {th}"
        );
    };
    within("T*", figures.temperature_star, theory.temperature_star, 0.2);
    within("tau/p", figures.stress_ratio, theory.stress_ratio, 0.2);
    within(
        "collision frequency",
        figures.collision_frequency_star,
        theory.collision_frequency_star,
        0.2,
    );
    // Long-term u(y) / U with U = gamma_dot L_y / 2: a line from -1 to 1.
    let u = &report.long_term.velocity;
    let y = &report.zone_centres_over_h;
    for (k, (&yk, &uk)) in y.iter().zip(u).enumerate() {
        let line = 2.0 * yk - 1.0;
        assert!((uk - line).abs() < 0.1, "zone {k}: u/U = {uk}, line {line}");
    }
}
