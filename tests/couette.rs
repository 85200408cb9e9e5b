//! Couette sanity (SPEC §7.1): after 3 s of the default scenario the mean
//! x-velocity is negative in the lower half, positive in the upper half,
//! antisymmetric within noise; nobody left the cell; overlaps < 2 % d.

use granular::config::Scenario;
use granular::diagnostics::zone_profiles;
use granular::runner::Runner;
use std::path::Path;

#[test]
fn default_couette_after_three_seconds() {
    let s = Scenario::load(Path::new("scenarios/couette.toml"), &[]).unwrap();
    let u = s.walls.upper_velocity;
    let mut runner = Runner::new(s, None).unwrap();
    // Leaving the cell or a NaN would stop the run with an error.
    runner.run_for(3.0, |_| {}).unwrap();
    let (lower, upper) = runner.half_gap_velocities();
    let summary = runner.summary();
    eprintln!("u/U lower half {lower:.4}, upper half {upper:.4}; {summary}");
    // Strong wall slip (SPEC 7.1 quotes (U - u)/U ~ 0.75 at one diameter for H = 16 d)
    // keeps the half-gap means small but clearly signed.
    assert!(
        lower < -0.03,
        "lower half must move with the lower wall: {lower}"
    );
    assert!(
        upper > 0.03,
        "upper half must move with the upper wall: {upper}"
    );
    assert!(
        (lower + upper).abs() < 0.04,
        "antisymmetric within noise: {lower} + {upper}"
    );
    assert!(
        lower > -1.0 && upper < 1.0,
        "slip: the flow is slower than the walls"
    );
    assert!(
        summary.peak_overlap_d < 0.02,
        "largest overlap {} d",
        summary.peak_overlap_d
    );
    // The velocity profile is monotonic on average across 4 zones.
    let h = runner.derived.lengths[1];
    let p = zone_profiles(&runner.sim, 4, 0.0, h);
    let v: Vec<f64> = p.mean_velocity_x.iter().map(|x| x / u).collect();
    let p16 = zone_profiles(&runner.sim, 16, 0.0, h);
    let v16: Vec<String> = p16
        .mean_velocity_x
        .iter()
        .map(|x| format!("{:.3}", x / u))
        .collect();
    eprintln!("u/U in 16 zones: {}", v16.join(" "));
    assert!(v[0] < v[3] && v[0] < 0.0 && v[3] > 0.0, "profile {v:?}");
    let b = &runner.sim.bodies;
    for i in 0..b.n_dynamic {
        assert!(
            b.position[i].y > 0.0 && b.position[i].y < h,
            "sphere {i} outside the gap"
        );
    }
}
