//! Wall lattices, closest approach Y_m (SPEC §1) and Hertz-matched K1 (SPEC §2).

use granular::config::derived::{
    closest_approach_square, closest_approach_triangular, hertz_k1, sphere_mass,
};
use granular::config::{Derived, Scenario, WallArrangement};
use granular::engine::boundary::{BumpyWall, WallSide};
use granular::engine::particles::{Bodies, Vec3};
use std::path::Path;

#[test]
fn closest_approach_values_of_the_spec() {
    // SPEC §1, r = 1 cm: R/r = 1.0 -> 1.414, 1.5 -> 2.061, 2.0 -> 2.646, 3.0 -> 3.742 cm.
    for (ratio, expected) in [(1.0, 1.414), (1.5, 2.061), (2.0, 2.646), (3.0, 3.742)] {
        let y = closest_approach_square(ratio * 0.01, 0.01) * 100.0;
        assert!(
            (y - expected).abs() < 1e-3,
            "R/r = {ratio}: {y} cm vs {expected}"
        );
    }
}

/// A sphere of radius R in a wall hollow at height Y_m touches its nearest wall spheres exactly.
#[test]
fn sphere_in_a_hollow_touches_the_wall_spheres() {
    let r = 0.01;
    for arrangement in [WallArrangement::Square, WallArrangement::Triangular] {
        let mut b = Bodies::default();
        let (lx, lz) = (16.0 * 2.0 * r, 8.0 * 2.0 * r);
        let wall = BumpyWall::build(
            &mut b,
            WallSide::Lower,
            0.0,
            0.0,
            arrangement,
            r,
            2700.0,
            lx,
            lz,
            true,
        );
        let expected_count = match arrangement {
            WallArrangement::Square => 16 * 8,
            WallArrangement::Triangular => 16 * 10,
        };
        assert_eq!(wall.len(), expected_count, "{arrangement:?}");
        for big_r in [r, 1.5 * r, 2.0 * r, 3.0 * r] {
            let y_m = wall.closest_approach(arrangement, r, big_r);
            let ideal = match arrangement {
                WallArrangement::Square => closest_approach_square(big_r, r),
                WallArrangement::Triangular => closest_approach_triangular(big_r, r),
            };
            // The triangular rows are compressed to tile Lz = 8 d periodically (10 rows).
            assert!(
                (y_m - ideal).abs() < 0.1 * ideal,
                "{arrangement:?}: Y_m {y_m} vs ideal {ideal}"
            );
            let (x, z) = wall.hollow_near(arrangement, 0.5 * lx, 0.5 * lz);
            let p = Vec3::new(x, y_m, z);
            let mut dist: Vec<f64> = wall
                .spheres
                .clone()
                .map(|k| (b.position[k] - p).norm())
                .collect();
            dist.sort_by(f64::total_cmp);
            let touching = match arrangement {
                WallArrangement::Square => 4,
                WallArrangement::Triangular => 3,
            };
            let tol = 1e-12;
            for d in &dist[..touching] {
                assert!(
                    (d - (big_r + r)).abs() < tol,
                    "{arrangement:?} R = {big_r}: distance {d} vs {}",
                    big_r + r
                );
            }
            assert!(
                dist[touching] > big_r + r - tol,
                "no overlap with the next sphere"
            );
        }
    }
}

#[test]
fn hertz_matching_gives_the_energy_balance() {
    let d = 0.02;
    let m = sphere_mass(d, 2700.0);
    let (e, nu, v) = (63e9, 0.23, 0.64);
    let (k1, alpha_max) = hertz_k1(m, d, e, nu, v);
    // Hertz: (4 E sqrt(d) / (15 (1 - nu^2))) alpha^(5/2) = m v^2 ...
    let hertz_energy = 4.0 * e * d.sqrt() / (15.0 * (1.0 - nu * nu)) * alpha_max.powf(2.5);
    assert!((hertz_energy / (m * v * v) - 1.0).abs() < 1e-12);
    // ... and the linear spring reaches the same peak overlap: K1 alpha^2 = m v^2.
    assert!((k1 * alpha_max * alpha_max / (m * v * v) - 1.0).abs() < 1e-12);
    assert!(
        (alpha_max - 2.02e-5).abs() < 0.01e-5,
        "alpha_max {alpha_max}"
    );
    assert!((k1 / 1.135e7 - 1.0).abs() < 0.01, "K1 {k1}");
    // One key away in a scenario: K1 and dt follow.
    let s = Scenario::load(
        Path::new("scenarios/couette.toml"),
        &["contact.hertz={ youngs_modulus = 63e9, poisson_ratio = 0.23, v_max = 0.64 }".into()],
    )
    .unwrap();
    let derived = Derived::new(&s);
    assert!((derived.k1 / k1 - 1.0).abs() < 1e-12);
    let default = Derived::new(&Scenario::load(Path::new("scenarios/couette.toml"), &[]).unwrap());
    assert!((derived.dt / default.dt - (default.k1 / k1).sqrt()).abs() < 1e-12);
}
