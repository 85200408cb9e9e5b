//! Couette physics (SPEC §7.1): after the transient the default cell shows a
//! non-linear antisymmetric u/U with slip at both walls, temperature highest
//! at the walls, solids fraction lowest at the walls, collisional P_yy several
//! times the kinetic one; nobody leaves the cell and overlaps stay < 2 % d.

use granular::config::Scenario;
use granular::runner::Runner;
use std::path::Path;

#[test]
fn default_couette_profiles_after_the_transient() {
    let s = Scenario::load(
        Path::new("scenarios/couette.toml"),
        &["run.average_from=3.0".into()],
    )
    .unwrap();
    let mut runner = Runner::new(s, None).unwrap();
    // Leaving the cell or a NaN would stop the run with an error.
    let summary = runner.run_for(6.0, |_| {}).unwrap();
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
    assert!(
        r.frames_averaged >= 290,
        "3 s of frames averaged: {}",
        r.frames_averaged
    );
    // Mean velocity: negative below, positive above, antisymmetric within noise.
    assert!(
        lower < -0.03 && upper > 0.03,
        "half-gap means {lower} {upper}"
    );
    for k in 0..m / 2 {
        let (a, b) = (lt.velocity[k], lt.velocity[m - 1 - k]);
        assert!(
            (a + b).abs() < 0.06,
            "zone {k}: u/U {a} vs {b} not antisymmetric"
        );
    }
    // Slip at both walls ((U - u)/U at one diameter; SPEC quotes ~0.75 for H = 16 d).
    assert!(
        r.slip_lower > 0.3 && r.slip_upper > 0.3,
        "slip {} {}",
        r.slip_lower,
        r.slip_upper
    );
    // Non-linear: the wall zones shear much faster than the centre.
    let wall_gradient = lt.velocity[2] - lt.velocity[1];
    let centre_gradient = lt.velocity[m / 2] - lt.velocity[m / 2 - 1];
    assert!(
        wall_gradient > 3.0 * centre_gradient,
        "profile must be non-linear: {wall_gradient} vs {centre_gradient}"
    );
    // Temperature largest at the walls, falling toward the centre.
    let centre = m / 2;
    assert!(
        lt.temperature[1] > 4.0 * lt.temperature[centre]
            && lt.temperature[m - 2] > 4.0 * lt.temperature[centre]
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
