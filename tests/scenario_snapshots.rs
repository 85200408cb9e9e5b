//! Snapshot tests for every scenario file: a short seeded run of each,
//! recorded, read back through the recording reader, every scalar series and
//! the last frame of every profile compared exactly with
//! `tests/snapshots/<name>.txt`. The engine is deterministic, so any change of
//! a logged value fails. Update on purpose with
//! `UPDATE_SNAPSHOTS=1 cargo test --release --test scenario_snapshots` and commit.

mod common;

use granular::config::Scenario;
use granular::record::reader::Recording;
use granular::runner::{RunOptions, Runner};
use std::path::Path;

fn snapshot(rec: &Recording, header: &str) -> String {
    let mut text = format!("# {header}: entity step value\n");
    for e in rec.entities() {
        if e.archetypes.iter().any(|a| a == "Scalars") {
            for (step, value) in rec.scalar_series(&e.path).expect("series") {
                text.push_str(&format!("{} {step} {value:?}\n", e.path));
            }
        } else if e.archetypes.iter().any(|a| a == "BarChart") {
            let values = rec.bar_chart_at(&e.path, i64::MAX).expect("bar chart");
            let values: Vec<String> = values.iter().map(|v| format!("{v:?}")).collect();
            text.push_str(&format!("{} last {}\n", e.path, values.join(" ")));
        }
    }
    text
}

#[test]
fn every_scenario_file_matches_its_snapshot() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let files = common::scenario_files();
    assert!(files.len() >= 8, "scenario files: {files:?}");
    let dir = tempfile::tempdir().unwrap();
    let overrides = [
        "run.duration=0.03",
        "run.frame_interval=0.005",
        "run.points_interval=0.01",
        "run.average_from=0.01",
        "packing.growth_steps=300",
        "packing.relax_steps=300",
    ];
    let mut failures = vec![];
    for file in &files {
        let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        let s = Scenario::load(file, &o).unwrap();
        let name = s.name.clone();
        let out = dir.path().join(format!("{name}.rrd"));
        let mut runner = Runner::with_options(
            s,
            Some(&out),
            RunOptions {
                reproducible: true,
                ..Default::default()
            },
        )
        .unwrap();
        runner.run_for(0.03, |_| {}).unwrap();
        runner.finish().unwrap();
        let actual = snapshot(
            &Recording::open(&out).unwrap(),
            &format!(
                "{} with {}",
                file.file_name().unwrap().to_string_lossy(),
                overrides.join(" ")
            ),
        );
        let path = root.join(format!("tests/snapshots/{name}.txt"));
        if std::env::var_os("UPDATE_SNAPSHOTS").is_some() {
            std::fs::write(&path, &actual).unwrap();
            continue;
        }
        let expected = std::fs::read_to_string(&path).unwrap_or_default();
        if actual != expected {
            let first = actual
                .lines()
                .zip(expected.lines())
                .find(|(a, e)| a != e)
                .map(|(a, e)| format!("actual {a} / expected {e}"))
                .unwrap_or_else(|| {
                    format!(
                        "{} vs {} lines",
                        actual.lines().count(),
                        expected.lines().count()
                    )
                });
            failures.push(format!("{name}: {first}"));
        }
    }
    assert!(
        failures.is_empty(),
        "snapshots differ (UPDATE_SNAPSHOTS=1 cargo test --release --test scenario_snapshots if deliberate):\n{}",
        failures.join("\n")
    );
}
