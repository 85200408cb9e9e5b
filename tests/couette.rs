//! Couette physics (SPEC §7.1) in the steady state: the default cell (H = 16 d)
//! started from `tests/data/couette_spun_up.checkpoint` (the same cell after
//! 100 s, seed 1; its MSER-5 steady state began at 30 s) and averaged over 8 s.
//! Measured on 100 s runs (seeds 1, 2; averages from the detected 30.1 and
//! 37.3 s): wall-zone u/U -0.684, slip 0.349 +- 0.003 (4 walls), T* 1.54 at
//! the walls and 0.31 at the centre, nu 0.50 at the centre, P_c / P_k 13 at
//! the centre. The bounds below allow for the noise of an 8 s window. The
//! profile is non-linear and antisymmetric; nobody leaves the cell and
//! overlaps stay < 2 % d. Regenerate the state with `examples/spin_up.rs`.

use granular::config::Scenario;
use granular::runner::{RunOptions, Runner};
use std::path::Path;

#[test]
fn default_couette_profiles_in_the_steady_state() {
    let s = Scenario::load(
        Path::new("scenarios/couette.toml"),
        &["run.average_from=0.0".into()],
    )
    .unwrap();
    let options = RunOptions {
        start_from: Some("tests/data/couette_spun_up.checkpoint".into()),
        ..Default::default()
    };
    let mut runner = Runner::with_options(s, None, options).unwrap();
    // Leaving the cell or a NaN would stop the run with an error.
    let summary = runner.run_for(8.0, |_| {}).unwrap();
    let (lower, upper) = runner.half_gap_velocities();
    let r = runner.report();
    let lt = &r.long_term;
    let m = lt.velocity.len();
    let fmt = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:.3}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    eprintln!(
        "{summary}\nu/U {}\nT* {}\nnu {}\nPk* {}\nPc* {}\nslip {:.3} {:.3}; half-gap u/U {lower:.3} {upper:.3}",
        fmt(&lt.velocity),
        fmt(&lt.temperature),
        fmt(&lt.solids_fraction),
        fmt(&lt.pyy_kinetic),
        fmt(&lt.pyy_collisional),
        r.slip_lower,
        r.slip_upper
    );
    assert!(r.frames_averaged >= 790, "{}", r.frames_averaged);
    // Mean velocity: negative below, positive above, antisymmetric within noise.
    assert!(
        lower < -0.1 && upper > 0.1,
        "half-gap means {lower} {upper}"
    );
    // 0.08: six 8 s windows from the checkpoint (0-8, 8-16 and 16-24 s, with
    // the force sums rounded as before and after session 20) gave a largest
    // |u_k + u_{m-1-k}| / U of 0.045, 0.026, 0.028 and 0.059, 0.048, 0.042,
    // with the whole bed drifting by 0.004-0.016 U; 0.05 was within that noise.
    for k in 0..m / 2 {
        let (a, b) = (lt.velocity[k], lt.velocity[m - 1 - k]);
        assert!(
            (a + b).abs() < 0.08,
            "zone {k}: u/U {a} vs {b} not antisymmetric"
        );
    }
    assert!(
        (-0.74..-0.62).contains(&lt.velocity[0]),
        "wall zone u/U {} (steady: -0.684)",
        lt.velocity[0]
    );
    // Steady slip ((U - u)/U at one diameter): 0.35 here; SPEC quotes ~0.75.
    for slip in [r.slip_lower, r.slip_upper] {
        assert!((0.30..0.40).contains(&slip), "slip {slip} (steady: 0.349)");
    }
    let c = m / 2;
    assert!(
        (0.22..0.42).contains(&lt.temperature[c]),
        "centre T* {} (steady: 0.31)",
        lt.temperature[c]
    );
    assert!(
        (0.46..0.53).contains(&lt.solids_fraction[c]),
        "centre nu {} (steady: 0.50)",
        lt.solids_fraction[c]
    );
    let ratio = lt.pyy_collisional[c] / lt.pyy_kinetic[c];
    assert!(
        (7.0..25.0).contains(&ratio),
        "centre P_c / P_k {ratio} (steady: 13)"
    );
    // Non-linear: the wall zones shear much faster than the centre.
    let wall_gradient = lt.velocity[2] - lt.velocity[1];
    let centre_gradient = lt.velocity[m / 2] - lt.velocity[m / 2 - 1];
    assert!(
        wall_gradient > 1.7 * centre_gradient, // steady: 2.2 (transient 3 s: > 3)
        "profile must be non-linear: {wall_gradient} vs {centre_gradient}"
    );
    // Temperature largest at the walls, falling toward the centre.
    let centre = m / 2;
    assert!(
        lt.temperature[1] > 3.0 * lt.temperature[centre] // steady: 4.2
            && lt.temperature[m - 2] > 3.0 * lt.temperature[centre]
    );
    // Solids fraction lowest at the walls, highest in the centre.
    assert!(lt.solids_fraction[1] < lt.solids_fraction[centre] - 0.1);
    assert!(lt.solids_fraction[m - 2] < lt.solids_fraction[centre] - 0.1);
    // Collisional P_yy several times the kinetic one in the core.
    for k in 4..m - 4 {
        assert!(
            lt.pyy_collisional[k] > 4.0 * lt.pyy_kinetic[k],
            "zone {k}: Pc {} Pk {}",
            lt.pyy_collisional[k],
            lt.pyy_kinetic[k]
        );
    }
    // Momentum balance: total P_yy is uniform across the gap (within 25 %).
    let total: Vec<f64> = (1..m - 1)
        .map(|k| lt.pyy_collisional[k] + lt.pyy_kinetic[k])
        .collect();
    let mean = total.iter().sum::<f64>() / total.len() as f64;
    assert!(
        total.iter().all(|p| (p / mean - 1.0).abs() < 0.25),
        "P_yy total {total:?}"
    );
    assert!(
        summary.peak_overlap_d < 0.02,
        "largest overlap {} d",
        summary.peak_overlap_d
    );
    let b = &runner.sim.bodies;
    let h = runner.derived.lengths[1];
    for i in 0..b.n_dynamic {
        assert!(
            b.position[i].y > 0.0 && b.position[i].y < h,
            "sphere {i} outside the gap"
        );
    }
}
