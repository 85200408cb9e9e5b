//! Refactor guard: the state hash (`granular bench`'s FNV-1a of positions,
//! velocities, spins and contact histories) of every scenario file after a
//! short packing and 400 steps, compared exactly with
//! `tests/snapshots/state_hashes.txt`. Any change of the physics or of the
//! summation order fails it; a neutral refactor keeps it. Update on purpose with
//! `UPDATE_SNAPSHOTS=1 cargo test --release --test state_hashes` and commit.

mod common;

use granular::bench::state_hash;
use granular::config::Scenario;
use granular::scenarios::build;
use std::path::Path;

const OVERRIDES: [&str; 2] = ["packing.growth_steps=300", "packing.relax_steps=300"];
const STEPS: usize = 400;

#[test]
fn every_scenario_keeps_its_state_hash() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let files = common::scenario_files();
    let mut actual = format!(
        "# scenario packed_hash stepped_hash ({STEPS} steps, {})\n",
        OVERRIDES.join(" ")
    );
    for file in &files {
        let o: Vec<String> = OVERRIDES.iter().map(|s| s.to_string()).collect();
        let s = Scenario::load(file, &o).unwrap();
        let mut sim = build(&s).unwrap().simulation;
        let packed = state_hash(&sim);
        for _ in 0..STEPS {
            sim.step().unwrap();
        }
        actual.push_str(&format!(
            "{} {packed:016x} {:016x}\n",
            s.name,
            state_hash(&sim)
        ));
    }
    let path = root.join("tests/snapshots/state_hashes.txt");
    if std::env::var_os("UPDATE_SNAPSHOTS").is_some() {
        std::fs::write(&path, &actual).unwrap();
        return;
    }
    let expected = std::fs::read_to_string(&path).unwrap_or_default();
    assert_eq!(
        actual, expected,
        "state hashes changed (UPDATE_SNAPSHOTS=1 cargo test --release --test state_hashes if deliberate)"
    );
}
