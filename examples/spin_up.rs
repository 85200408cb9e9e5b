//! Spins a scenario up and writes its developed flow for `granular run --from`:
//! `cargo run --release --example spin_up -- SCENARIO SECONDS OUT [CHECKPOINT]`
//! (with CHECKPOINT: continue that run instead of packing a new one).
//! `tests/data/couette_spun_up.checkpoint` was made with
//! `granular run scenarios/couette.toml --duration 100 --checkpoint-every 50 --checkpoint X`
//! then `spin_up -- scenarios/couette.toml 0 tests/data/couette_spun_up.checkpoint X`.

use granular::config::Scenario;
use granular::runner::{RunOptions, Runner};
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [scenario, seconds, out, rest @ ..] = args.as_slice() else {
        return Err("usage: spin_up SCENARIO SECONDS OUT [CHECKPOINT]".into());
    };
    let seconds: f64 = seconds.parse()?;
    let mut runner = match rest.first() {
        Some(checkpoint) => Runner::resume(Path::new(checkpoint), None, RunOptions::default())?,
        None => Runner::new(Scenario::load(Path::new(scenario), &[])?, None)?,
    };
    runner.run_for(seconds, |_| {})?;
    runner.save_spin_up(Path::new(out))?;
    println!(
        "{} at t = {:.3} s -> {out}",
        runner.scenario.name, runner.sim.time
    );
    Ok(())
}
