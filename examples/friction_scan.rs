//! Scripted parameter scan through the library API: the Couette cell at
//! three friction coefficients, printing the half-gap mean velocities.
//!
//! `cargo run --release --example friction_scan`

use granular::config::Scenario;
use granular::runner::Runner;
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    println!(
        "{:>8} {:>14} {:>14} {:>16}",
        "mu", "u/U lower", "u/U upper", "overlap / d"
    );
    for mu in [0.0, 0.02, 0.2] {
        let scenario = Scenario::load(
            Path::new("scenarios/couette.toml"),
            &[format!("material.friction={mu}"), "run.duration=0.5".into()],
        )?;
        let duration = scenario.run.duration;
        let mut runner = Runner::new(scenario, None)?;
        let summary = runner.run_for(duration, |_| {})?;
        let (lower, upper) = runner.half_gap_velocities();
        println!(
            "{mu:>8} {lower:>14.4} {upper:>14.4} {:>16.5}",
            summary.peak_overlap_d
        );
    }
    Ok(())
}
