//! `granular run --from CHECKPOINT` (issue 13 item 3): a scenario started
//! from a spun-up flow of the same cell, its intruder inserted in place of
//! the flow spheres of its volume (nu kept to within half a flow sphere).

use granular::config::Scenario;
use granular::engine::particles::species;
use granular::runner::{RunOptions, Runner};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

const QUICK: [&str; 2] = ["packing.growth_steps=300", "packing.relax_steps=300"];

fn load(file: &str, extra: &[&str]) -> Scenario {
    let o: Vec<String> = QUICK.iter().chain(extra).map(|s| s.to_string()).collect();
    Scenario::load(Path::new(file), &o).unwrap()
}

/// A spun-up couette cell (0.1 s) saved to a checkpoint; its flow volume [m^3].
fn spin_up(dir: &Path) -> (PathBuf, f64) {
    let mut runner = Runner::new(load("scenarios/couette.toml", &[]), None).unwrap();
    runner.run_for(0.1, |_| {}).unwrap();
    let path = dir.join("spun_up.checkpoint");
    runner.save_checkpoint(&path).unwrap();
    let b = &runner.sim.bodies;
    let volume = (0..b.n_dynamic)
        .map(|i| 4.0 / 3.0 * PI * b.radius[i].powi(3))
        .sum();
    (path, volume)
}

fn from(s: Scenario, path: &Path) -> Result<Runner, String> {
    let options = RunOptions {
        start_from: Some(path.to_owned()),
        ..Default::default()
    };
    Runner::with_options(s, None, options).map_err(|e| e.to_string())
}

#[test]
fn an_intruder_replaces_the_flow_spheres_of_its_volume() {
    let dir = tempfile::tempdir().unwrap();
    let (path, flow_volume) = spin_up(dir.path());
    let mut runner = from(load("scenarios/intruder.toml", &[]), &path).unwrap();
    let b = &runner.sim.bodies;
    assert_eq!(runner.sim.intruders.len(), 1);
    let i = runner.sim.intruders[0];
    assert_eq!(b.species[i], species::INTRUDER);
    let d = runner.derived.diameter;
    assert!((b.radius[i] - d).abs() < 1e-15, "phi = 2: R = d");
    let volume: f64 = (0..b.n_dynamic)
        .map(|k| 4.0 / 3.0 * PI * b.radius[k].powi(3))
        .sum();
    let half_sphere = 0.5 * PI / 6.0 * d.powi(3);
    assert!(
        (volume - flow_volume).abs() <= half_sphere,
        "solids volume {volume} vs {flow_volume} before"
    );
    assert_eq!(runner.sim.time, 0.0);
    // It starts in a hollow of the lower wall at Y_m (+ 1e-3 d) and runs.
    let y_m = (d + 0.5 * d).powi(2) - 2.0 * (0.5 * d).powi(2);
    assert!(
        (b.position[i].y - y_m.sqrt()).abs() < 2e-3 * d,
        "{}",
        b.position[i].y
    );
    runner.run_for(0.1, |_| {}).unwrap();
    assert!(runner.sim.peak_overlap < 0.02 * d);
}

#[test]
fn a_different_cell_or_an_intruder_in_the_spin_up_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (path, _) = spin_up(dir.path());
    let err = from(
        load("scenarios/intruder.toml", &["geometry.gap_y_d=12"]),
        &path,
    )
    .err()
    .unwrap();
    assert!(
        err.contains("[geometry]") && err.contains("--from"),
        "{err}"
    );
    // A spin-up that holds an intruder cannot take another.
    let mut with = Runner::new(load("scenarios/intruder.toml", &[]), None).unwrap();
    with.run_for(0.02, |_| {}).unwrap();
    let held = dir.path().join("with_intruder.checkpoint");
    with.save_checkpoint(&held).unwrap();
    let err = from(load("scenarios/intruder.toml", &[]), &held)
        .err()
        .unwrap();
    assert!(err.contains("intruder"), "{err}");
}
