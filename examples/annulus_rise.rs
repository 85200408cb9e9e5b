//! Intruder rise in the gravity annulus slice: prints the intruder height and
//! the bed height every half second (SPEC §7.5).
//!
//! `cargo run --release --example annulus_rise -- [duration_s] [--set key=value]...`

use granular::config::Scenario;
use granular::diagnostics::observers::bed::bed_height;
use granular::runner::Runner;
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let duration: f64 = args.first().and_then(|a| a.parse().ok()).unwrap_or(10.0);
    let overrides: Vec<String> = args
        .iter()
        .skip(1)
        .filter(|a| a.contains('='))
        .cloned()
        .collect();
    let scenario = Scenario::load(Path::new("scenarios/annulus.toml"), &overrides)?;
    let mut runner = Runner::new(scenario, None)?;
    let d = runner.derived.diameter;
    let intruder = runner.sim.intruders[0];
    println!(
        "{:>6} {:>10} {:>10} {:>10}",
        "t [s]", "z / d", "y / d", "bed / d"
    );
    let mut next = 0.0;
    runner.run_for(duration, |sim| {
        if sim.time >= next {
            next += 0.5;
            let p = sim.bodies.position[intruder];
            println!(
                "{:6.2} {:10.3} {:10.3} {:10.3}",
                sim.time,
                p.z / d,
                p.y / d,
                bed_height(sim) / d
            );
        }
    })?;
    Ok(())
}
