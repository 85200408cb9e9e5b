//! Crash-safe, exclusive recordings and the size guard: a kill -9'd run's
//! partial file is read, inspected, analysed and repaired; a second run on
//! the same output refuses; a cell too large for the machine is refused
//! before packing.

mod common;
use granular::record::partial_path;
use granular::record::reader::Recording;
use std::process::{Command, Stdio};

/// A `granular run` of the intruder scenario writing to `out`, long enough to be killed.
fn start_run(out: &std::path::Path, duration: &str) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_granular"))
        .args([
            "run",
            "scenarios/intruder.toml",
            "--quiet",
            "--duration",
            duration,
        ])
        .args([
            "--set",
            "packing.growth_steps=300",
            "--set",
            "packing.relax_steps=300",
        ])
        .args(["--set", "run.average_from=0.05", "--out"])
        .arg(out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("granular starts")
}

/// Chunks the official reader (`rerun rrd stats`) finds in `file`.
fn official_chunks(file: &std::path::Path) -> usize {
    let out = Command::new(common::rerun_bin())
        .args(["rrd", "stats"])
        .arg(file)
        .output()
        .expect("rerun runs");
    let text =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("num_chunks ="))
        .unwrap_or_else(|| panic!("no chunk count in `rerun rrd stats`: {text}"));
    line.split_whitespace()
        .find_map(|w| w.replace(',', "").parse().ok())
        .unwrap_or_else(|| panic!("no number in {line:?}"))
}

#[test]
fn a_killed_run_is_recovered_inspected_analysed_and_repaired() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("killed.rrd");
    let partial = partial_path(&out);
    let child = start_run(&out, "30");
    common::wait_for_bytes(&partial, 1_500_000);
    common::signal(&child, "-9");
    let _ = child.wait_with_output();
    assert!(
        !out.exists(),
        "a killed run leaves no file under the target name"
    );

    let rec = Recording::open(&partial).expect("our reader opens the cut-short file");
    let c = rec.completeness().clone();
    assert!(c.cut_short() && !c.footer, "{c}");
    let official = official_chunks(&partial);
    assert!(
        c.chunks >= official && official > 10,
        "ours {} chunks, rerun's {official}",
        c.chunks
    );
    let particles = rec
        .entities()
        .into_iter()
        .find(|e| e.path == "/world/particles");
    assert!(particles.is_some_and(|p| p.temporal_rows > 1));
    assert!(
        rec.blueprint().is_some_and(|b| !b.views.is_empty()),
        "blueprint sent early"
    );

    let inspect = common::granular(&["inspect", partial.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&inspect.stdout);
    assert!(
        inspect.status.success() && text.contains("cut short"),
        "{text}"
    );
    assert!(text.contains("/scalars/intruder/y"), "{text}");

    let analysis = dir.path().join("killed.analysis.rrd");
    let analyze = common::granular(&[
        "analyze",
        partial.to_str().unwrap(),
        "--out",
        analysis.to_str().unwrap(),
    ]);
    assert!(
        analyze.status.success(),
        "{}",
        String::from_utf8_lossy(&analyze.stderr)
    );

    let (ok, text) = common::rrd_verify(&partial);
    assert!(!ok, "the cut-short file fails verify: {text}");
    let repair = common::granular(&["repair", partial.to_str().unwrap()]);
    assert!(
        repair.status.success(),
        "{}",
        String::from_utf8_lossy(&repair.stderr)
    );
    let (ok, text) = common::rrd_verify(&out);
    assert!(ok, "{text}");
    let repaired = Recording::open(&out).unwrap();
    assert!(!repaired.completeness().cut_short());
    assert_eq!(repaired.completeness().chunks, c.chunks);
    assert_eq!(repaired.entities(), rec.entities());
}

#[test]
fn a_second_run_on_the_same_output_refuses_and_the_first_verifies() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("shared.rrd");
    let first = start_run(&out, "0.3");
    let lock = granular::output_lock::lock_path(&out);
    let start = std::time::Instant::now();
    while !lock.exists() {
        assert!(start.elapsed().as_secs() < 60, "first run never locked");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let second = common::granular(&[
        "run",
        "scenarios/intruder.toml",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(2), "{err}");
    assert!(
        err.contains(out.to_str().unwrap()) && err.contains("--out"),
        "{err}"
    );
    let first = first.wait_with_output().unwrap();
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let (ok, text) = common::rrd_verify(&out);
    assert!(ok, "{text}");
    assert!(!lock.exists() && !partial_path(&out).exists());
    let summary = std::fs::read_to_string(out.with_extension("summary.toml")).unwrap();
    assert!(summary.contains("simulated_time"), "{summary}");
}

#[test]
fn the_size_guard_refuses_a_huge_cell_before_packing() {
    let out = common::granular(&[
        "run",
        "scenarios/couette.toml",
        "--no-record",
        "--set",
        "geometry.length_x_d=1e5",
        "--set",
        "geometry.depth_z_d=1e5",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("geometry.length_x_d = 100000")
            // 1e5 x 16 x 1e5 d^3 at 0.4 solids fraction, plus wall spheres: ~1.4e11
            && err.contains("e11 spheres")
            && err.contains("GiB"),
        "{err}"
    );
    let out = common::granular(&[
        "run",
        "scenarios/couette.toml",
        "--no-record",
        "--max-particles",
        "100",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("--max-particles 100"), "{err}");
    // Refused before anything else: no thread choice, no "packing ..." line.
    assert!(
        !err.contains("packing couette") && !err.contains("thread"),
        "{err}"
    );
}
