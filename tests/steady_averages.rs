//! `run.average_from = "steady"`: the long-term averages from a detected
//! steady-state time equal those of a run that averages from that time
//! (snapshot subtraction, `diagnostics::steady`), and a run that ends in its
//! transient says so and reports no long-term profile.

use granular::config::Scenario;
use granular::diagnostics::steady::Detected;
use granular::runner::Runner;
use std::path::Path;

fn couette(average_from: &str) -> Runner {
    let s = Scenario::load(
        Path::new("scenarios/intruder.toml"),
        &[
            format!("run.average_from={average_from}"),
            "packing.growth_steps=300".into(),
            "packing.relax_steps=300".into(),
        ],
    )
    .unwrap();
    let mut runner = Runner::new(s, None).unwrap();
    runner.run_for(1.2, |_| {}).unwrap();
    runner
}

#[test]
fn averages_from_a_steady_time_equal_a_run_averaged_from_it() {
    let fixed = couette("0.5");
    let steady = couette("steady");
    let mut tracker = steady.diagnostics.steady.clone().unwrap();
    tracker.detected = Some(Detected {
        time: 0.45,
        set_by: "test".into(),
        average_from: 0.5,
    });
    let a = fixed.report();
    let b = steady
        .diagnostics
        .report_with(&steady.scenario, &steady.sim, Some(&tracker));
    assert_eq!(a.frames_averaged, b.frames_averaged);
    assert!(a.frames_averaged > 50, "{}", a.frames_averaged);
    assert_eq!(b.average_from, 0.5);
    let close = |x: &[f64], y: &[f64], what: &str| {
        assert_eq!(x.len(), y.len(), "{what}");
        for (p, q) in x.iter().zip(y) {
            // Sums minus earlier sums: a few ulps of the sum, not of the difference.
            assert!(
                (p - q).abs() <= 1e-9 * (1.0 + p.abs()),
                "{what}: {p} vs {q}"
            );
        }
    };
    close(&a.long_term.velocity, &b.long_term.velocity, "u/U");
    close(&a.long_term.temperature, &b.long_term.temperature, "T");
    close(
        &a.long_term.pyy_collisional,
        &b.long_term.pyy_collisional,
        "P_c",
    );
    close(&a.vy_of_x, &b.vy_of_x, "V_y(x)");
    close(
        &[a.slip_lower, a.slip_upper],
        &[b.slip_lower, b.slip_upper],
        "slip",
    );
    close(&a.wall_shear_stress, &b.wall_shear_stress, "wall shear");
    // Without the detection nothing is averaged.
    let none = steady.report();
    let st = none.steady_state.expect("steady-state report");
    assert!(!st.reached, "1.2 s of a Couette start is transient");
    assert_eq!(none.frames_averaged, 0);
    assert!(none.long_term.velocity.is_empty());
}

#[test]
fn average_from_accepts_a_time_or_steady_and_names_what_is_allowed() {
    let bad = Scenario::load(
        Path::new("scenarios/couette.toml"),
        &["run.average_from=\"soon\"".into()],
    )
    .unwrap_err()
    .to_string();
    assert!(bad.contains("steady") && bad.contains("soon"), "{bad}");
    let negative = Scenario::load(
        Path::new("scenarios/couette.toml"),
        &["run.average_from=-1".into()],
    )
    .unwrap_err()
    .to_string();
    assert!(negative.contains("run.average_from"), "{negative}");
}
