//! The recording: layout, blueprint, reader round trip, determinism,
//! intruder paths, failure handling. Run with `cargo test --release`.
//!
//! Snapshot: `tests/snapshots/couette_scalars.txt` holds every scalar series
//! of a short couette run, one `entity step value` line per sample (values
//! as Rust's shortest round-trip `{:?}`, so the comparison is exact). After a
//! deliberate change to the engine or the recorded series, regenerate it with
//! `UPDATE_SNAPSHOTS=1 cargo test --release --test recording` and commit it.

mod common;
use granular::config::Scenario;
use granular::record::layout::{self, scalar};
use granular::record::reader::{ReadError, Recording};
use granular::record::{CellBounds, Recorder, RecorderOptions};
use granular::runner::{RunOptions, Runner};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

fn scenario(overrides: &[&str]) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/couette.toml");
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Scenario::load(&path, &overrides).expect("scenario")
}

/// Runs `s` for its duration into `out` (reproducible: no wall-clock series).
fn record(s: Scenario, out: &Path) {
    let duration = s.run.duration;
    let mut runner = Runner::with_options(
        s,
        Some(out),
        RunOptions {
            reproducible: true,
            ..Default::default()
        },
    )
    .expect("runner");
    runner.run_for(duration, |_| {}).expect("run");
    runner.finish().expect("finish");
}

/// A 0.05 s couette recording, made once for all tests.
fn couette() -> &'static Path {
    static FILE: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    let (_, path) = FILE.get_or_init(|| {
        let dir = tempfile::tempdir().expect("tempdir");
        let path = dir.path().join("couette.rrd");
        record(
            scenario(&["run.duration=0.05", "packing.growth_steps=500"]),
            &path,
        );
        (dir, path)
    });
    path
}

/// A 0.05 s couette recording with an intruder near the lower wall and
/// particle points every second frame, made once.
fn intruder() -> &'static Path {
    static FILE: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    let (_, path) = FILE.get_or_init(|| {
        let dir = tempfile::tempdir().expect("tempdir");
        let path = dir.path().join("intruder.rrd");
        record(
            scenario(&[
                "run.duration=0.05",
                "packing.growth_steps=500",
                "run.points_interval=0.02",
                "intruder=[{size_ratio = 2.0, start = \"lower_wall\"}]",
            ]),
            &path,
        );
        (dir, path)
    });
    path
}

fn snapshot_text(rec: &Recording) -> String {
    let mut text = String::from(
        "# every Scalars series of scenarios/couette.toml with run.duration=0.05,\n\
         # packing.growth_steps=500: entity step value\n",
    );
    for e in rec.entities() {
        if !e.archetypes.iter().any(|a| a == "Scalars") {
            continue;
        }
        for (step, value) in rec.scalar_series(&e.path).expect("series") {
            text.push_str(&format!("{} {step} {value:?}\n", e.path));
        }
    }
    text
}

#[test]
fn couette_scalars_match_snapshot() {
    let rec = Recording::open(couette()).expect("open");
    let actual = snapshot_text(&rec);
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/snapshots/couette_scalars.txt");
    if std::env::var_os("UPDATE_SNAPSHOTS").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, &actual).unwrap();
        return;
    }
    let expected = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e}; create it with UPDATE_SNAPSHOTS=1 cargo test --release --test recording",
            path.display()
        )
    });
    if actual != expected {
        let first = actual
            .lines()
            .zip(expected.lines())
            .find(|(a, e)| a != e)
            .map(|(a, e)| format!("first difference:\n  actual   {a}\n  expected {e}"))
            .unwrap_or_else(|| "one is a prefix of the other".into());
        panic!(
            "scalar series differ from {} ({} vs {} lines); {first}\n\
             if the change is deliberate: UPDATE_SNAPSHOTS=1 cargo test --release --test recording",
            path.display(),
            actual.lines().count(),
            expected.lines().count()
        );
    }
}

#[test]
fn couette_has_the_layout_entities() {
    let rec = Recording::open(couette()).expect("open");
    let entities = rec.entities();
    let archetypes = |path: &str| -> Vec<String> {
        entities
            .iter()
            .find(|e| e.path == path)
            .unwrap_or_else(|| {
                panic!(
                    "{path} missing; have {:?}",
                    entities.iter().map(|e| &e.path).collect::<Vec<_>>()
                )
            })
            .archetypes
            .clone()
    };
    let expect = [
        ("/", "AnnotationContext"),
        (layout::SCENARIO, "TextDocument"),
        (layout::SCENARIO_DERIVED, "TextDocument"),
        (layout::LOG, "TextLog"),
        (layout::WORLD, "ViewCoordinates"),
        (layout::CELL, "Boxes3D"),
        (layout::PARTICLES, "Points3D"),
        (layout::WALL_LOWER, "Points3D"),
        (layout::WALL_UPPER, "Points3D"),
        ("/profiles/velocity", "BarChart"),
    ];
    for (path, archetype) in expect {
        assert!(
            archetypes(path).iter().any(|a| a == archetype),
            "{path}: {:?}, expected {archetype}",
            archetypes(path)
        );
    }
    let series = [
        scalar::ENERGY_KINETIC,
        scalar::ENERGY_ROTATIONAL,
        scalar::OVERLAP_MAX_OVER_D,
        scalar::NEIGHBOUR_REBUILDS,
        scalar::VELOCITY_LOWER_HALF,
        scalar::VELOCITY_UPPER_HALF,
    ];
    for s in series {
        assert_eq!(archetypes(s.path), ["Scalars", "SeriesLines"], "{}", s.path);
        assert_eq!(rec.series_name(s.path).as_deref(), Some(s.name));
    }
    // Reproducible runs leave the wall-clock series out.
    assert!(
        entities
            .iter()
            .all(|e| e.path != scalar::PARTICLE_STEPS_PER_SECOND.path)
    );
    // Every temporal entity is on both timelines, from step 0.
    for e in entities.iter().filter(|e| e.temporal_rows > 0) {
        assert_eq!(e.step_range.map(|r| r.0), Some(0), "{}", e.path);
        assert!(e.sim_time_range.is_some(), "{}", e.path);
    }
    let particles = rec.points_at(layout::PARTICLES, i64::MAX).expect("points");
    assert_eq!(particles.positions.len(), particles.radii.len());
    assert_eq!(particles.positions.len(), particles.class_ids.len());
    assert!(
        particles.class_ids.iter().all(|c| *c == 0),
        "flow spheres only"
    );
    let walls = rec.points_at(layout::WALL_LOWER, i64::MAX).expect("walls");
    assert!(!walls.positions.is_empty() && walls.class_ids.iter().all(|c| *c == 4));
    let velocity = rec
        .bar_chart_at("/profiles/velocity", i64::MAX)
        .expect("profile");
    assert_eq!(velocity.len(), 16, "one bar per y-zone");
    let log = rec.text_log(layout::LOG).expect("log");
    assert!(log.first().is_some_and(|l| l.text.starts_with("start:")));
    assert!(log.last().is_some_and(|l| l.text.starts_with("end:")));
    let toml = rec.text_document(layout::SCENARIO).expect("scenario");
    assert!(toml.contains("name = \"couette\""), "{toml}");
}

#[test]
fn points_follow_points_interval_and_intruder_series_exist() {
    let rec = Recording::open(intruder()).expect("open");
    let rows = |path: &str| {
        rec.entities()
            .into_iter()
            .find(|e| e.path == path)
            .map(|e| e.temporal_rows)
            .unwrap_or_else(|| panic!("{path} missing"))
    };
    let frames = rows(scalar::ENERGY_KINETIC.path);
    assert_eq!(frames, 5, "frames at 0, 0.01, ..., 0.04 s");
    assert_eq!(rows(layout::PARTICLES), 3, "points at 0, 0.02, 0.04 s");
    assert_eq!(rows(layout::WALL_UPPER), 3);
    assert_eq!(
        rows(layout::INTRUDER_PATH),
        2,
        "no path of a single point at 0 s"
    );
    for s in [
        scalar::INTRUDER_Y,
        scalar::INTRUDER_Y_STAR,
        scalar::INTRUDER_V_Y,
    ] {
        assert_eq!(rows(s.path), frames, "{}", s.path);
    }
    let y_star = rec.scalar_series(scalar::INTRUDER_Y_STAR.path).unwrap();
    assert!(
        y_star[0].1.abs() < 0.05,
        "starts at the lower wall: {}",
        y_star[0].1
    );
    let particles = rec.points_at(layout::PARTICLES, 0).unwrap();
    assert_eq!(particles.class_ids.iter().filter(|c| **c == 1).count(), 1);
    let strips = rec.line_strips_at(layout::INTRUDER_PATH, i64::MAX).unwrap();
    assert!(!strips.is_empty() && strips.iter().all(|s| s.len() >= 2));
}

#[test]
fn blueprint_is_present() {
    let rec = Recording::open(couette()).expect("open");
    let bp = rec.blueprint().expect("a blueprint store");
    assert!(bp.chunks > 0);
    let has =
        |class: &str, origin: &str| bp.views.iter().any(|(c, _, o)| c == class && o == origin);
    assert!(has("3D", layout::WORLD), "{:?}", bp.views);
    assert!(has("TextLog", layout::LOG));
    assert!(has("TextDocument", layout::SCENARIO));
    assert!(has("BarChart", "/profiles/velocity"));
    assert!(
        bp.views
            .iter()
            .any(|(c, n, _)| c == "TimeSeries" && n == scalar::ENERGY_KINETIC.plot)
    );
}

/// Writes known data with the recorder directly.
fn write_synthetic(path: &Path, footer: bool) {
    let mut options = RecorderOptions::new("synthetic");
    options.batch_frames = 3;
    options.footer = footer;
    // Chunks cut every 3 frames only, never by wall-clock time (as
    // `--reproducible` does): a loaded machine must not change the bytes.
    options.flush_every = None;
    let mut rec = Recorder::create_with(path, options).unwrap();
    rec.log_cell(
        CellBounds {
            lo: [0.0; 3],
            hi: [1.0, 0.5, 0.25],
            periodic: [true, false, true],
        },
        0.02,
    )
    .unwrap();
    rec.set_zones(&[0.0, 0.1, 0.3, 0.5]);
    for step in 0..10u64 {
        rec.set_time(step * 7, step as f64 * 0.125).unwrap();
        rec.log_scalar(scalar::ENERGY_KINETIC.path, synthetic_value(step))
            .unwrap();
        if step % 2 == 0 {
            rec.log_scalar("/scalars/custom/thing", -(step as f64))
                .unwrap();
        }
        let positions: Vec<[f32; 3]> = (0..4).map(|i| [i as f32, step as f32, 0.5]).collect();
        rec.log_particles(&positions, &[0.01, 0.02, 0.03, 0.04], &[0, 1, 2, 3])
            .unwrap();
        rec.log_profile(layout::profile::VELOCITY, &[step as f64, 0.5, -1.0e-300])
            .unwrap();
        rec.log_histogram(
            layout::HISTOGRAM_COLLISION_ANGLE,
            &[1.0, 2.0, 3.0],
            (0.0, 360.0),
        )
        .unwrap();
        rec.track_intruders(&[[0.9 + 0.05 * step as f64, 0.25, 0.1]])
            .unwrap();
        rec.log_intruder_path().unwrap();
        rec.log_intruder_forces(&[[0.5, 0.25, 0.1]], &[[0.0, step as f64, -2.0]])
            .unwrap();
    }
    rec.log_text("WARN", "a warning").unwrap();
    rec.finish().unwrap();
}

fn synthetic_value(step: u64) -> f64 {
    [
        0.1,
        1.0 / 3.0,
        -0.0,
        1e-300,
        f64::MAX,
        2.5e-7,
        42.0,
        f64::MIN_POSITIVE,
        -7.75,
        1e10,
    ][step as usize]
}

#[test]
fn reader_round_trip_is_exact() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("synthetic.rrd");
    write_synthetic(&path, true);
    let rec = Recording::open(&path).unwrap();
    let series = rec.scalar_series(scalar::ENERGY_KINETIC.path).unwrap();
    let expected: Vec<(i64, f64)> = (0..10)
        .map(|s| (s as i64 * 7, synthetic_value(s)))
        .collect();
    assert_eq!(series.len(), expected.len());
    for (a, e) in series.iter().zip(&expected) {
        assert_eq!(a.0, e.0);
        assert_eq!(a.1.to_bits(), e.1.to_bits(), "exact value at step {}", a.0);
    }
    let custom = rec.scalar_series("/scalars/custom/thing").unwrap();
    assert_eq!(
        custom,
        vec![(0, -0.0), (14, -2.0), (28, -4.0), (42, -6.0), (56, -8.0)]
    );
    assert_eq!(
        rec.series_name("/scalars/custom/thing").as_deref(),
        Some("custom/thing")
    );
    // Latest-at: step 20 shows what was logged at step 14.
    let points = rec.points_at(layout::PARTICLES, 20).unwrap();
    assert_eq!(
        points.positions,
        (0..4).map(|i| [i as f32, 2.0, 0.5]).collect::<Vec<_>>()
    );
    assert_eq!(points.radii, [0.01, 0.02, 0.03, 0.04]);
    assert_eq!(points.class_ids, [0, 1, 2, 3]);
    assert_eq!(
        rec.bar_chart_at("/profiles/velocity", 63).unwrap(),
        [9.0, 0.5, -1.0e-300]
    );
    assert_eq!(
        rec.bar_chart_abscissa_at("/profiles/velocity", 63).unwrap(),
        [0.05, 0.2, 0.4]
    );
    assert_eq!(
        rec.bar_chart_abscissa_at(layout::HISTOGRAM_COLLISION_ANGLE, 0)
            .unwrap(),
        [60.0, 180.0, 300.0]
    );
    let arrows = rec.arrows_at(layout::INTRUDER_FORCE, 63).unwrap();
    assert_eq!(arrows.origins, [[0.5, 0.25, 0.1]]);
    let scale = layout::INTRUDER_FORCE_SCALE;
    assert_eq!(
        arrows.vectors,
        [[0.0, (9.0 * scale) as f32, (-2.0 * scale) as f32]]
    );
    let log = rec.text_log(layout::LOG).unwrap();
    assert_eq!(log.len(), 1);
    assert_eq!(
        (log[0].step, log[0].level.as_str(), log[0].text.as_str()),
        (63, "WARN", "a warning")
    );
    assert!(matches!(
        rec.points_at(layout::PARTICLES, -1),
        Err(ReadError::NoData { .. })
    ));
    assert!(matches!(
        rec.scalar_series("/scalars/none"),
        Err(ReadError::NoEntity { .. })
    ));
    assert!(rec.blueprint().is_some());
}

#[test]
fn identical_recordings_are_byte_identical() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.rrd"), dir.path().join("b.rrd"));
    write_synthetic(&a, false);
    write_synthetic(&b, false);
    let (ba, bb) = (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    let first = ba.iter().zip(&bb).position(|(x, y)| x != y);
    assert!(
        ba == bb,
        "bytes differ: {} vs {} bytes, first at {first:?}",
        ba.len(),
        bb.len()
    );
    // With rerun's footer the contents are still equal.
    let (c, d) = (dir.path().join("c.rrd"), dir.path().join("d.rrd"));
    write_synthetic(&c, true);
    write_synthetic(&d, true);
    let (c, d) = (Recording::open(&c).unwrap(), Recording::open(&d).unwrap());
    assert_eq!(c.entities(), d.entities());
    assert_eq!(c.blueprint(), d.blueprint());
}

/// Consecutive points of every strip are closer than half a cell length on
/// the periodic axes, and inside the cell.
fn assert_no_jumps(strips: &[Vec<[f32; 3]>], lengths: [f32; 3]) {
    for strip in strips {
        for p in strip {
            for k in [0, 2] {
                assert!(
                    (-1e-5..=lengths[k] + 1e-5).contains(&p[k]),
                    "{p:?} outside the cell"
                );
            }
        }
        for w in strip.windows(2) {
            for k in [0, 2] {
                let jump = (w[1][k] - w[0][k]).abs();
                assert!(
                    jump <= 0.5 * lengths[k],
                    "jump {jump} on axis {k}: {:?} -> {:?}",
                    w[0],
                    w[1]
                );
            }
        }
    }
}

#[test]
fn intruder_path_never_jumps_across_the_cell() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("path.rrd");
    let cell = CellBounds {
        lo: [0.0; 3],
        hi: [0.32, 0.32, 0.16],
        periodic: [true, false, true],
    };
    let mut rec = Recorder::create(&path, "path").unwrap();
    rec.log_cell(cell, 0.02).unwrap();
    // Drifts +x and -z, wrapping both many times.
    let wrap = |x: f64, l: f64| x.rem_euclid(l);
    for step in 0..3000u64 {
        let t = step as f64;
        let p = [
            wrap(0.05 + 0.004 * t, 0.32),
            0.16 + 0.1 * (0.01 * t).sin(),
            wrap(0.1 - 0.0013 * t, 0.16),
        ];
        rec.set_time(step, t * 1e-3).unwrap();
        rec.track_intruders(&[p]).unwrap();
        if step % 10 == 0 {
            rec.log_intruder_path().unwrap();
        }
    }
    rec.finish().unwrap();
    let rec = Recording::open(&path).unwrap();
    let lengths = [0.32, 0.32, 0.16];
    for step in [10, 500, 1990, 2990] {
        let strips = rec.line_strips_at(layout::INTRUDER_PATH, step).unwrap();
        assert!(step < 500 || strips.len() > 1, "wrapped paths are split");
        assert_no_jumps(&strips, lengths);
    }
    let last = rec.line_strips_at(layout::INTRUDER_PATH, i64::MAX).unwrap();
    let points: usize = last.iter().map(Vec::len).sum();
    assert!(
        points <= layout::INTRUDER_PATH_MAX_POINTS + last.len() + 1,
        "{points} points"
    );

    // The engine-driven path too.
    let rec = Recording::open(intruder()).unwrap();
    let strips = rec.line_strips_at(layout::INTRUDER_PATH, i64::MAX).unwrap();
    assert_no_jumps(&strips, [0.32, 0.32, 0.16]);
}

#[test]
fn unreadable_files_give_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing.rrd");
    let err = Recording::open(&missing).err().expect("missing file");
    assert!(matches!(err, ReadError::Open { .. }), "{err}");
    let garbage = dir.path().join("garbage.rrd");
    std::fs::write(&garbage, b"this is not a recording at all").unwrap();
    let err = Recording::open(&garbage).err().expect("garbage");
    assert!(
        err.to_string().contains("not a readable Rerun recording"),
        "{err}"
    );
    let empty = dir.path().join("empty.rrd");
    std::fs::write(&empty, b"").unwrap();
    assert!(Recording::open(&empty).is_err());
    // A truncated file (a killed run) is read as far as it goes, or refused; never a panic.
    let bytes = std::fs::read(couette()).unwrap();
    for cut in [17, bytes.len() / 3, bytes.len() - 5] {
        let truncated = dir.path().join(format!("cut{cut}.rrd"));
        std::fs::write(&truncated, &bytes[..cut]).unwrap();
        let _ = Recording::open(&truncated).map(|r| r.entities());
    }

    let bin = env!("CARGO_BIN_EXE_granular");
    for file in [&missing, &garbage, &empty] {
        let out = std::process::Command::new(bin)
            .arg("inspect")
            .arg(file)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{}", file.display());
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains("granular: error:"), "{stderr}");
    }
    let out = std::process::Command::new(bin)
        .arg("inspect")
        .arg(couette())
        .output()
        .unwrap();
    assert!(out.status.success());
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("/world/particles") && stdout.contains("Points3D"),
        "{stdout}"
    );
    assert!(stdout.contains("blueprint"), "{stdout}");
}

#[test]
fn instability_is_logged_and_flushed() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("unstable.rrd");
    let s = scenario(&[
        "run.duration=0.2",
        "packing.growth_steps=500",
        "contact.k1=100",
    ]);
    {
        let mut runner = Runner::new(s, Some(&path)).expect("runner");
        let err = runner.run_for(0.2, |_| {}).expect_err("unstable");
        assert!(err.to_string().contains("unstable"), "{err}");
    }
    let rec = Recording::open(&path).unwrap();
    let log = rec.text_log(layout::LOG).unwrap();
    assert!(
        log.iter()
            .any(|l| l.level == "ERROR" && l.text.contains("unstable")),
        "{log:?}"
    );
    assert!(log.last().unwrap().text.starts_with("stopped:"));
    assert!(rec.blueprint().is_some());
}

#[test]
fn sigint_stops_the_run_and_closes_the_recording() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("interrupted.rrd");
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/couette.toml");
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_granular"))
        .args([
            "run",
            "--quiet",
            "--duration",
            "30",
            "--set",
            "packing.growth_steps=500",
            "--out",
        ])
        .arg(&path)
        .arg(&scenario)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let out = common::interrupt_once_written(child, &path);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(130), "{stdout}");
    assert!(stdout.contains("interrupted after"), "{stdout}");
    let rec = Recording::open(&path).unwrap();
    let log = rec.text_log(layout::LOG).unwrap();
    assert!(
        log.iter()
            .any(|l| l.level == "WARN" && l.text.starts_with("interrupted")),
        "{log:?}"
    );
    assert!(
        rec.blueprint().is_some(),
        "closed properly: blueprint written"
    );
}
