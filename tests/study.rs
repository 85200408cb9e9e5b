//! `granular study run|collect` on `studies/smoke.toml`, each test in its
//! own folder (a copy of the study and its scenario).

mod common;

use granular::study::collect::aggregate;
use std::path::{Path, PathBuf};
use std::process::Command;

use common::{granular_in, smoke_study_dir as workdir};

/// Runs `granular ARGS` in `dir` and asserts success; returns stdout.
fn ok(dir: &Path, args: &[&str]) -> String {
    let out = granular_in(dir, args);
    assert!(
        out.status.success(),
        "granular {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn out_file(dir: &Path, name: &str) -> PathBuf {
    dir.join("studies/out/smoke").join(name)
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Runs and collects the smoke study with `jobs` runs at once.
fn run_and_collect(dir: &Path, jobs: &str) -> String {
    let stdout = ok(dir, &["study", "run", "studies/smoke.toml", "--jobs", jobs]);
    ok(dir, &["study", "collect", "studies/smoke.toml"]);
    stdout
}

#[test]
fn smoke_study_runs_collects_and_reruns_without_work() {
    let dir = workdir();
    let stdout = run_and_collect(dir.path(), "2");
    assert!(stdout.contains("4 runs: 4 ran, 0 skipped"), "{stdout}");
    let results = read(&out_file(dir.path(), "results.csv"));
    let rows: Vec<&str> = results.lines().collect();
    assert_eq!(rows.len(), 5, "{results}");
    assert!(
        rows[0]
            .starts_with("point,walls.lower_velocity,walls.upper_velocity,seed,status,slip_lower,")
    );
    for (row, (point, seed)) in
        rows[1..]
            .iter()
            .zip([("p000", 1), ("p000", 2), ("p001", 1), ("p001", 2)])
    {
        let cells: Vec<&str> = row.split(',').collect();
        assert_eq!(
            (cells[0], cells[3], cells[4]),
            (point, &*seed.to_string(), "done"),
            "{row}"
        );
        let slip: f64 = cells[5].parse().expect("slip_lower is a number");
        assert!(slip.is_finite(), "{row}");
    }
    let aggregate = read(&out_file(dir.path(), "aggregate.csv"));
    assert_eq!(aggregate.lines().count(), 1 + 2 * 5, "{aggregate}");
    assert!(
        aggregate.contains("p001,-0.64,0.64,slip_lower,"),
        "{aggregate}"
    );

    let rerun = run_and_collect(dir.path(), "2");
    assert!(rerun.contains("4 runs: 0 ran, 4 skipped"), "{rerun}");
    assert_eq!(read(&out_file(dir.path(), "aggregate.csv")), aggregate);
}

/// A fresh checkout has the committed `studies/results/<study>/` and no run
/// folders: the study is done from those files, and collects to the same
/// tables.
#[test]
fn committed_results_stand_for_missing_run_folders() {
    let dir = workdir();
    run_and_collect(dir.path(), "2");
    let results = read(&out_file(dir.path(), "results.csv"));
    let aggregate = read(&out_file(dir.path(), "aggregate.csv"));
    let timing = read(&out_file(dir.path(), "timing.csv"));
    assert_eq!(timing.lines().count(), 5, "{timing}");
    let committed = dir.path().join("studies/results/smoke");
    std::fs::create_dir_all(&committed).unwrap();
    // One run lost from the committed record: it alone runs again.
    let kept: Vec<&str> = results
        .lines()
        .filter(|l| !l.starts_with("p001,-0.64,0.64,2,"))
        .collect();
    std::fs::write(committed.join("results.csv"), kept.join("\n") + "\n").unwrap();
    std::fs::write(committed.join("timing.csv"), &timing).unwrap();
    std::fs::remove_dir_all(dir.path().join("studies/out")).unwrap();

    let rerun = run_and_collect(dir.path(), "2");
    assert!(rerun.contains("4 runs: 1 ran, 3 skipped"), "{rerun}");
    assert_eq!(read(&out_file(dir.path(), "results.csv")), results);
    assert_eq!(read(&out_file(dir.path(), "aggregate.csv")), aggregate);
    let collected = ok(dir.path(), &["study", "collect", "studies/smoke.toml"]);
    assert!(collected.contains("over 4 runs"), "{collected}");
}

/// `study report` commits each finished run's small files, so a metric
/// added to the study later (here a `summary.` one) is read from them on a
/// fresh checkout, without running again.
#[test]
fn a_metric_added_later_is_read_from_the_committed_run_files() {
    let dir = workdir();
    run_and_collect(dir.path(), "2");
    let claims = "[[claim]]\nsection = \"7.1\"\nclaim = \"slip\"\nsource = \"words\"\n\
                  study = \"studies/smoke.toml\"\nmetric = \"slip_lower\"\n";
    std::fs::write(dir.path().join("claims.toml"), claims).unwrap();
    ok(
        dir.path(),
        &["study", "report", "claims.toml", "--out", "R.md"],
    );
    let copied = dir.path().join(
        "studies/results/smoke/runs/walls.lower_velocity=-0.32,walls.upper_velocity=0.32/seed1",
    );
    for file in ["summary.toml", "metrics.toml", "timing.toml", "done"] {
        assert!(copied.join(file).exists(), "{file} not committed");
    }
    let study = dir.path().join("studies/smoke.toml");
    let with_metric = read(&study).replace(
        "metrics = [\"slip_lower\",",
        "metrics = [\"summary.long_term.velocity.0\", \"slip_lower\",",
    );
    std::fs::write(&study, with_metric).unwrap();
    ok(dir.path(), &["study", "collect", "studies/smoke.toml"]);
    let local = read(&out_file(dir.path(), "results.csv"));
    std::fs::remove_dir_all(dir.path().join("studies/out")).unwrap();
    let rerun = ok(dir.path(), &["study", "run", "studies/smoke.toml"]);
    assert!(rerun.contains("4 runs: 0 ran, 4 skipped"), "{rerun}");
    ok(dir.path(), &["study", "collect", "studies/smoke.toml"]);
    let restored = read(&out_file(dir.path(), "results.csv"));
    assert_eq!(restored, local);
    let first_row: Vec<&str> = restored.lines().nth(1).unwrap().split(',').collect();
    let u0: f64 = first_row[5].parse().expect("the new metric has a value");
    assert!(u0.is_finite(), "{restored}");
}

/// `event_time`: the smoke runs (0.05 s) never cross the centre, so the
/// restricted crossing time is each run's end and none occurred; an end
/// metric the study does not collect is refused, naming the entry.
#[test]
fn censored_event_times_are_collected_at_the_runs_end() {
    let dir = workdir();
    let study = dir.path().join("studies/smoke.toml");
    let text = read(&study).replace(
        "\"intruder.0.crossing_time\"]",
        "\"intruder.0.crossing_time\", \"simulated_time\"]\n\
         [event_time]\n\"intruder.0.crossing_time\" = \"simulated_time\"",
    );
    std::fs::write(&study, &text).unwrap();
    run_and_collect(dir.path(), "2");
    let results = read(&out_file(dir.path(), "results.csv"));
    let header: Vec<&str> = results.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).expect(name);
    let (t, end) = (col("intruder.0.crossing_time"), col("simulated_time"));
    let (r, o) = (
        col("intruder.0.crossing_time.restricted"),
        col("intruder.0.crossing_time.occurred"),
    );
    for row in results.lines().skip(1) {
        let cells: Vec<&str> = row.split(',').collect();
        assert_eq!(cells[t], "", "{row}");
        let end_s: f64 = cells[end].parse().unwrap();
        assert!((end_s - 0.05).abs() < 1e-4, "{row}");
        assert_eq!((cells[r], cells[o]), (cells[end], "0"), "{row}");
    }
    let aggregate = read(&out_file(dir.path(), "aggregate.csv"));
    assert!(
        aggregate.contains("p000,-0.32,0.32,intruder.0.crossing_time.occurred,0,0,2,0,0"),
        "{aggregate}"
    );
    let bad = text.replace("= \"simulated_time\"", "= \"slip_upper_missing\"");
    std::fs::write(&study, bad).unwrap();
    let err = collect_refused(dir.path());
    assert!(
        err.contains("event_time.\"intruder.0.crossing_time\"")
            && err.contains("slip_upper_missing"),
        "{err}"
    );
}

#[test]
fn results_do_not_depend_on_jobs() {
    let (one, two) = (workdir(), workdir());
    run_and_collect(one.path(), "1");
    run_and_collect(two.path(), "2");
    let threaded = workdir();
    let smoke = ["study", "run", "studies/smoke.toml"];
    ok(
        threaded.path(),
        &[&smoke[..], &["--jobs", "1", "--threads-per-run", "2"]].concat(),
    );
    ok(threaded.path(), &["study", "collect", "studies/smoke.toml"]);
    for file in ["aggregate.csv", "results.csv"] {
        let reference = std::fs::read(out_file(one.path(), file)).unwrap();
        for (other, what) in [(&two, "--jobs 2"), (&threaded, "--threads-per-run 2")] {
            let data = std::fs::read(out_file(other.path(), file)).unwrap();
            assert_eq!(
                reference, data,
                "{file} differs between --jobs 1 and {what}"
            );
        }
    }
}

/// The smoke study, longer (0.3 s) with frequent checkpoints, one replica.
fn long_smoke(dir: &Path) {
    let path = dir.join("studies/smoke.toml");
    let study = read(&path)
        .replace("duration = 0.05", "duration = 0.3\ncheckpoint_every = 0.01")
        .replace("replicas = 2", "replicas = 1");
    std::fs::write(path, study).unwrap();
}

/// Starts the long smoke study, sends `signal` once a run has checkpointed,
/// reruns it to the end and returns its aggregate.csv.
fn interrupted_then_rerun(signal: &str) -> String {
    let dir = workdir();
    long_smoke(dir.path());
    let child = Command::new(env!("CARGO_BIN_EXE_granular"))
        .current_dir(dir.path())
        .args([
            "study",
            "run",
            "studies/smoke.toml",
            "--jobs",
            "2",
            "--quiet",
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("granular starts");
    let checkpoint = out_file(dir.path(), "p000/seed1/checkpoint");
    let start = std::time::Instant::now();
    while !checkpoint.exists() {
        assert!(start.elapsed().as_secs() < 120, "no checkpoint after 2 min");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let kill = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(kill.success());
    let out = child.wait_with_output().expect("child exits");
    assert!(
        !out.status.success(),
        "the study ran to its end before {signal}"
    );
    assert!(!out_file(dir.path(), "p000/seed1/done").exists());
    let rerun = run_and_collect(dir.path(), "2");
    assert!(rerun.contains("2 runs: 2 ran, 0 skipped"), "{rerun}");
    read(&out_file(dir.path(), "aggregate.csv"))
}

#[test]
fn interrupted_study_resumes_to_the_uninterrupted_results() {
    let whole = workdir();
    long_smoke(whole.path());
    run_and_collect(whole.path(), "2");
    let reference = read(&out_file(whole.path(), "aggregate.csv"));
    for signal in ["-INT", "-KILL"] {
        assert_eq!(
            interrupted_then_rerun(signal),
            reference,
            "after kill {signal}"
        );
    }
}

#[test]
fn bad_axis_key_exits_2_naming_the_key() {
    let dir = workdir();
    let study = read(&dir.path().join("studies/smoke.toml"))
        .replace("walls.upper_velocity", "walls.top_speed");
    std::fs::write(dir.path().join("studies/bad.toml"), study).unwrap();
    let out = granular_in(dir.path(), &["study", "run", "studies/bad.toml"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("walls.top_speed"), "{stderr}");
    assert!(!dir.path().join("studies/out/bad").exists(), "nothing ran");
}

#[test]
fn failed_run_is_recorded_and_the_study_goes_on() {
    let dir = workdir();
    let study = read(&dir.path().join("studies/smoke.toml"))
        .replace(
            "\"run.average_from=0.0\"",
            "\"run.average_from=0.0\", \"run.max_overlap_d=1e-6\"",
        )
        .replace("replicas = 2", "replicas = 1");
    std::fs::write(dir.path().join("studies/smoke.toml"), study).unwrap();
    let stdout = ok(dir.path(), &["study", "run", "studies/smoke.toml"]);
    assert!(stdout.contains("2 failed"), "{stdout}");
    let report = ok(dir.path(), &["study", "collect", "studies/smoke.toml"]);
    assert!(report.contains("0 done, 2 failed"), "{report}");
    assert!(read(&out_file(dir.path(), "p000/seed1/error.txt")).contains("unstable"));
    assert!(read(&out_file(dir.path(), "results.csv")).contains(",failed,"));
    let rerun = ok(dir.path(), &["study", "run", "studies/smoke.toml"]);
    assert!(rerun.contains("0 ran, 2 skipped"), "{rerun}");
    let retry = ok(
        dir.path(),
        &["study", "run", "studies/smoke.toml", "--retry-failed"],
    );
    assert!(
        retry.contains("0 ran, 0 skipped (done or failed before), 2 failed"),
        "{retry}"
    );
}

#[test]
fn aggregate_is_mean_standard_error_n_min_max() {
    let a = aggregate(&[1.0, 2.0, 3.0]).unwrap();
    assert_eq!((a.mean, a.n, a.min, a.max), (2.0, 3, 1.0, 3.0));
    assert!((a.sem - (1.0f64 / 3.0).sqrt()).abs() < 1e-15);
    assert!(aggregate(&[1.0]).unwrap().sem.is_nan());
    assert!(aggregate(&[]).is_none());
}

#[test]
fn slurm_writes_an_array_and_a_collect_job() {
    let dir = workdir();
    let smoke = [
        "study",
        "slurm",
        "studies/smoke.toml",
        "--runs-per-task",
        "3",
    ];
    let stdout = ok(
        dir.path(),
        &[&smoke[..], &["--partition", "debug"]].concat(),
    );
    assert!(stdout.contains("4 runs in 2 array tasks"), "{stdout}");
    let array = read(&out_file(dir.path(), "job.sbatch"));
    for line in [
        "#SBATCH --array=0-1",
        "#SBATCH --partition=debug",
        "--task \"$SLURM_ARRAY_TASK_ID\" --tasks 2",
    ] {
        assert!(array.contains(line), "{line} not in\n{array}");
    }
    assert!(
        read(&out_file(dir.path(), "collect.sbatch"))
            .contains("study collect 'studies/smoke.toml'")
    );
}

#[test]
fn every_shipped_study_is_valid() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let shipped = [
        ("smoke", 2, 2),
        ("tc_vs_phi", 12, 4),
        ("hurst_vs_phi", 3, 8),
    ];
    for (name, points, replicas) in shipped {
        let path = root.join(format!("studies/{name}.toml"));
        let study = granular::study::Study::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(
            (study.points.len(), study.seeds.len()),
            (points, replicas),
            "{name}"
        );
    }
}

/// `start_from`: every run starts from one spun-up state (the committed
/// 100 s couette cell), intruders inserted at seed-drawn x, z; two seeds give
/// two different runs, and every run is done.
#[test]
fn replicas_start_from_one_spun_up_state() {
    let dir = workdir();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    std::fs::copy(
        root.join("tests/data/couette_spun_up.checkpoint"),
        dir.path().join("spun_up.checkpoint"),
    )
    .unwrap();
    let study = "scenario = \"scenarios/intruder.toml\"\nreplicas = 2\nduration = 0.05\n\
                 set = [\"run.average_from=0.0\"]\nstart_from = \"spun_up.checkpoint\"\n\
                 metrics = [\"intruder.0.final_y_star\", \"slip_lower\"]\n";
    std::fs::write(dir.path().join("studies/spun.toml"), study).unwrap();
    ok(
        dir.path(),
        &["study", "run", "studies/spun.toml", "--jobs", "2"],
    );
    ok(dir.path(), &["study", "collect", "studies/spun.toml"]);
    let results = read(&dir.path().join("studies/out/spun/results.csv"));
    let rows: Vec<&str> = results.lines().skip(1).collect();
    assert_eq!(rows.len(), 2, "{results}");
    assert!(rows.iter().all(|r| r.contains(",done,")), "{results}");
    let metrics = |r: &str| r.split(',').skip(3).collect::<Vec<_>>().join(",");
    assert_ne!(
        metrics(rows[0]),
        metrics(rows[1]),
        "seeds must differ: {results}"
    );
}

/// The study fits recover the parameters of exact data: `T_0 exp(-k (phi - 1))`
/// and `A x^p` to 1e-12, and a line's slope with the textbook standard error.
#[test]
fn fits_recover_exact_parameters() {
    use granular::study::fit::{FitModel, fit};
    let phi: [f64; 4] = [1.5, 2.0, 2.5, 3.0];
    let t: Vec<f64> = phi.iter().map(|p| 3.0 * (-0.8 * (p - 1.0)).exp()).collect();
    let e = fit(FitModel::Exponential, &phi, &t).unwrap();
    assert!((e.parameters[0].1 - 3.0).abs() < 1e-12 && (e.parameters[1].1 - 0.8).abs() < 1e-12);
    let y: Vec<f64> = phi.iter().map(|x| 2.0 * x.powf(-2.0)).collect();
    let p = fit(FitModel::PowerLaw, &phi, &y).unwrap();
    assert!((p.parameters[0].1 - 2.0).abs() < 1e-12 && (p.parameters[1].1 + 2.0).abs() < 1e-12);
    // y = x + (+1, -1, -1, +1) / 10 at x = 0..3: slope 1, SE sqrt(SS_res / ((n-2) S_xx)).
    let x = [0.0, 1.0, 2.0, 3.0];
    let l = fit(FitModel::Linear, &x, &[0.1, 0.9, 1.9, 3.1]).unwrap();
    let se = (0.04_f64 / (2.0 * 5.0)).sqrt();
    assert!(
        (l.parameters[1].1 - 1.0).abs() < 1e-12,
        "{:?}",
        l.parameters
    );
    assert!(
        (l.parameters[1].2.unwrap() - se).abs() < 1e-12,
        "{:?}",
        l.parameters
    );
}

/// A `[[fit]]` in the smoke study writes `fits.csv`; a fit of an unknown
/// metric is refused before anything runs, naming the key.
#[test]
fn collect_writes_declared_fits_and_bad_fits_are_refused() {
    let dir = workdir();
    let study = dir.path().join("studies/smoke.toml");
    let text = read(&study)
        + "\n[[fit]]\nmetric = \"slip_lower\"\nx = \"walls.upper_velocity\"\nmodel = \"linear\"\n";
    std::fs::write(&study, &text).unwrap();
    run_and_collect(dir.path(), "2");
    let fits = read(&out_file(dir.path(), "fits.csv"));
    let rows: Vec<&str> = fits.lines().collect();
    assert_eq!(rows.len(), 3, "{fits}");
    assert!(
        rows[1].starts_with("slip_lower,linear,walls.upper_velocity,,,intercept,"),
        "{fits}"
    );
    assert!(
        rows[2].contains(",slope,") && rows[2].ends_with(",2"),
        "{fits}"
    );
    std::fs::write(
        &study,
        text.replace("metric = \"slip_lower\"", "metric = \"bogus\""),
    )
    .unwrap();
    let out = granular_in(dir.path(), &["study", "run", "studies/smoke.toml"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("fit[0].metric") && err.contains("bogus"),
        "{err}"
    );
}

#[test]
fn collect_draws_study_rrd_and_figures_from_the_aggregate() {
    let dir = workdir();
    let stdout = {
        run_and_collect(dir.path(), "2");
        ok(dir.path(), &["study", "collect", "studies/smoke.toml"])
    };
    assert!(stdout.contains("figures              8 files"), "{stdout}");
    assert!(
        stdout.contains("s CPU") && stdout.contains("over 4 runs"),
        "{stdout}"
    );
    // One thread runs the whole run: its CPU time is positive and at most the wall time.
    let timing: toml::Table = read(&out_file(dir.path(), "p000/seed1/timing.toml"))
        .parse()
        .unwrap();
    let (cpu, wall) = (
        timing["cpu_s"].as_float().unwrap(),
        timing["wall_s"].as_float().unwrap(),
    );
    assert!(
        cpu > 0.0 && cpu <= wall * 1.01 + 0.01,
        "cpu {cpu} s, wall {wall} s"
    );
    // The table in study.rrd holds the aggregate's mean ± s.e. of each point.
    let rec = granular::record::reader::Recording::open(&out_file(dir.path(), "study.rrd"))
        .expect("study.rrd reads");
    let table = rec.text_document("/table").expect("/table in study.rrd");
    let aggregate = read(&out_file(dir.path(), "aggregate.csv"));
    for line in aggregate.lines().filter(|l| l.contains(",slip_lower,")) {
        let c: Vec<&str> = line.split(',').collect();
        let stats = granular::study::collect::Aggregate {
            mean: c[4].parse().unwrap(),
            sem: c[5].parse().unwrap(),
            n: c[6].parse().unwrap(),
            min: c[7].parse().unwrap(),
            max: c[8].parse().unwrap(),
        };
        let cell = granular::study::collect::mean_text(&stats);
        assert!(
            table.contains(&format!("| {} | {} | {} | {cell} |", c[0], c[1], c[2])),
            "{cell} not in\n{table}"
        );
    }
    let entities: Vec<String> = rec.entities().iter().map(|e| e.path.clone()).collect();
    for e in [
        "/plots/slip_lower/curve0/means",
        "/plots/slip_lower/curve0/error_bars",
        "/plots/slip_lower/axes",
    ] {
        assert!(entities.iter().any(|p| p == e), "{e} not in {entities:?}");
    }
    for m in [
        "slip_lower",
        "slip_upper",
        "mean_temperature",
        "intruder.0.final_y_star",
    ] {
        for ext in ["svg", "png"] {
            let f = out_file(dir.path(), &format!("figures/{m}.{ext}"));
            assert!(
                std::fs::metadata(&f).is_ok_and(|m| m.len() > 1000),
                "{}",
                f.display()
            );
        }
    }
    // No crossing in 0.05 s: a metric without values has no figure.
    assert!(!out_file(dir.path(), "figures/intruder.0.crossing_time.svg").exists());
}

/// The rows of the smoke study's `profiles.csv` (two points of 16 zones).
fn profile_rows(dir: &Path) -> Vec<Vec<String>> {
    let csv = read(&out_file(dir, "profiles.csv"));
    let rows: Vec<Vec<String>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    assert_eq!(rows.len(), 2 * 16, "{csv}");
    rows
}

/// `study collect` of the smoke study exits 2; its error message.
fn collect_refused(dir: &Path) -> String {
    let out = granular_in(dir, &["study", "collect", "studies/smoke.toml"]);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "{err}");
    err
}

#[test]
fn collect_draws_the_profiles_of_run_summaries() {
    let dir = workdir();
    let study = dir.path().join("studies/smoke.toml");
    let text = read(&study).replace(
        "keep_recording = \"none\"",
        "keep_recording = \"none\"\nprofiles = [\"summary.long_term.velocity\"]",
    );
    std::fs::write(&study, text).unwrap();
    run_and_collect(dir.path(), "2");
    for ext in ["svg", "png"] {
        let f = out_file(
            dir.path(),
            &format!("figures/summary.long_term.velocity.{ext}"),
        );
        assert!(
            std::fs::metadata(&f).is_ok_and(|m| m.len() > 1000),
            "{}",
            f.display()
        );
    }
    // Each zone's entry is the mean ± s.e. of that zone over the point's two runs.
    let zone = |point: &str, seed: u64, k: usize| -> f64 {
        let s: toml::Table = read(&out_file(
            dir.path(),
            &format!("{point}/seed{seed}/summary.toml"),
        ))
        .parse()
        .unwrap();
        s["long_term"]["velocity"][k].as_float().unwrap()
    };
    let rows = profile_rows(dir.path());
    for r in &rows {
        let k: usize = r[2].parse().unwrap();
        let want = aggregate(&[zone(&r[0], 1, k), zone(&r[0], 2, k)]).unwrap();
        let (mean, sem): (f64, f64) = (r[4].parse().unwrap(), r[5].parse().unwrap());
        assert!(
            (mean - want.mean).abs() < 1e-12 && (sem - want.sem).abs() < 1e-12,
            "{r:?}"
        );
        assert_eq!(r[6], "2");
        assert!((r[3].parse::<f64>().unwrap() - (k as f64 + 0.5) / 16.0).abs() < 1e-12);
    }
    // With a `profile_x` entry, element k of a point lies at
    // (k + first) * step, the step read from that point's summaries (here
    // the shear rate 2U/H, 2 and 4 1/s, as a stand-in for a lag interval).
    let base = read(&study);
    let with_x = base.replace(
        "profiles = [\"summary.long_term.velocity\"]",
        "profiles = [\"summary.long_term.velocity\"]\n\
         profile_x = { \"summary.long_term.velocity\" = { step = \
         \"summary.shear_rate\", first = 1.0, label = \"(k + 1) 2U/H [1/s]\" } }",
    );
    std::fs::write(&study, &with_x).unwrap();
    let out = granular_in(dir.path(), &["study", "collect", "studies/smoke.toml"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows = profile_rows(dir.path());
    for r in &rows {
        let k: f64 = r[2].parse().unwrap();
        let rate = if r[0] == "p000" { 2.0 } else { 4.0 };
        let x: f64 = r[3].parse().unwrap();
        assert!((x - (k + 1.0) * rate).abs() < 1e-9, "{r:?}");
    }
    // A step that is not in the summaries is refused, naming the key.
    let bad_step = with_x.replace("summary.shear_rate", "summary.no_such");
    std::fs::write(&study, bad_step).unwrap();
    let err = collect_refused(dir.path());
    assert!(
        err.contains("profile_x.\"summary.long_term.velocity\".step"),
        "{err}"
    );
    // An abscissa for a profile the study does not draw is refused.
    let unlisted = with_x.replace(
        "{ \"summary.long_term.velocity\" = {",
        "{ \"summary.long_term.density\" = {",
    );
    std::fs::write(&study, unlisted).unwrap();
    let err = collect_refused(dir.path());
    assert!(
        err.contains("profile_x") && err.contains("an entry of profiles"),
        "{err}"
    );
    std::fs::write(&study, &base).unwrap();
    // A profile that is not a summary array is refused, naming the key.
    let bad = read(&study).replace("summary.long_term.velocity", "long_term.velocity");
    std::fs::write(&study, bad).unwrap();
    let err = collect_refused(dir.path());
    assert!(
        err.contains("profiles[0]") && err.contains("summary.<path>"),
        "{err}"
    );
}

#[test]
fn report_sets_each_claim_beside_our_mean_and_a_verdict() {
    let dir = workdir();
    run_and_collect(dir.path(), "2");
    let aggregate = read(&out_file(dir.path(), "aggregate.csv"));
    let mean_of = |point: &str, metric: &str| -> f64 {
        let line = aggregate
            .lines()
            .find(|l| l.starts_with(point) && l.contains(&format!(",{metric},")))
            .unwrap();
        line.split(',').nth(4).unwrap().parse().unwrap()
    };
    let slip = mean_of("p001", "slip_lower");
    // Claim 6: the ratio to the other point's mean, that study named.
    let ratio = slip / mean_of("p000", "slip_lower");
    // Claim 1 sits on our mean (reproduced), claim 2 far from it (not
    // reproduced), claim 3 has no number (qualitative), claim 4 no runs,
    // claim 5 a zero value and tolerance: the slip is many s.e. above it,
    // so not reproduced (a wide error bar makes only a near miss inconclusive).
    let claims = format!(
        "[[claim]]\nsection = \"7.1\"\nclaim = \"slip at U = 0.64\"\nsource = \"{slip}\"\n\
         study = \"studies/smoke.toml\"\nmetric = \"slip_lower\"\n\
         point = {{ \"walls.upper_velocity\" = 0.64 }}\nvalue = {slip}\n\
         [[claim]]\nsection = \"7.1\"\nclaim = \"slip far off\"\nsource = \"9\"\n\
         study = \"studies/smoke.toml\"\nmetric = \"slip_lower\"\nvalue = 9.0\ntolerance = 0.1\n\
         [[claim]]\nsection = \"7.1\"\nclaim = \"temperature\"\nsource = \"words\"\n\
         study = \"studies/smoke.toml\"\nmetric = \"mean_temperature\"\n\
         [[claim]]\nsection = \"7.2\"\nclaim = \"T_c\"\nsource = \"words\"\n\
         study = \"studies/smoke.toml\"\nmetric = \"intruder.0.crossing_time\"\n\
         [[claim]]\nsection = \"7.1\"\nclaim = \"slip against zero\"\nsource = \"0\"\n\
         study = \"studies/smoke.toml\"\nmetric = \"slip_lower\"\nvalue = 0.0\n\
         [[claim]]\nsection = \"7.1\"\nclaim = \"slip ratio\"\nsource = \"{ratio}\"\n\
         study = \"studies/smoke.toml\"\nmetric = \"slip_lower\"\n\
         point = {{ \"walls.upper_velocity\" = 0.64 }}\nvalue = {ratio}\n\
         relative_to = {{ study = \"studies/smoke.toml\", \
         point = {{ \"walls.upper_velocity\" = 0.32 }}, op = \"ratio\" }}\n"
    );
    std::fs::write(dir.path().join("claims.toml"), claims).unwrap();
    let stdout = ok(
        dir.path(),
        &["study", "report", "claims.toml", "--out", "R.md"],
    );
    assert!(stdout.contains("6 claims, 2 reproduced"), "{stdout}");
    let md = read(&dir.path().join("R.md"));
    let rows: Vec<&str> = md.lines().filter(|l| l.starts_with("| 7.")).collect();
    assert_eq!(rows.len(), 6, "{md}");
    assert!(rows[0].contains("(n 2) | reproduced |"), "{}", rows[0]);
    assert!(rows[1].contains("(n 4) | not reproduced |"), "{}", rows[1]);
    assert!(
        rows[2].contains("| measured (qualitative claim: see note) |"),
        "{}",
        rows[2]
    );
    assert!(rows[3].contains("| – | no data yet |"), "{}", rows[3]);
    assert!(rows[4].contains("| not reproduced |"), "{}", rows[4]);
    assert!(rows[5].contains("(n 2) | reproduced |"), "{}", rows[5]);
    assert!(
        md.contains("- Combined: / metric `slip_lower` of `studies/smoke.toml` at"),
        "{md}"
    );
    assert!(
        dir.path()
            .join("studies/results/smoke/aggregate.csv")
            .exists()
    );
    assert!(
        dir.path()
            .join("studies/results/smoke/figures/slip_lower.png")
            .exists()
    );
    assert!(md.contains(
        "![slip_lower against the first axis](studies/results/smoke/figures/slip_lower.png)"
    ));
}

/// A two-seed study of 0.3 s runs with `metrics`, keeping `keep`.
fn analysed_study(dir: &Path, metrics: &str, keep: &str) {
    let text = format!(
        "scenario = \"scenarios/intruder.toml\"\nreplicas = 2\nduration = 0.3\n\
         set = [\"packing.growth_steps=300\", \"packing.relax_steps=300\", \"run.average_from=0.0\"]\n\
         keep_recording = \"{keep}\"\nmetrics = {metrics}\n"
    );
    std::fs::write(dir.join("studies/analysed.toml"), text).unwrap();
}

#[test]
fn analysis_metrics_equal_granular_analyze_of_the_run() {
    let dir = workdir();
    let d = dir.path();
    // Done runs without an analysis get one when the study asks for it later.
    analysed_study(d, "[\"slip_lower\"]", "all");
    ok(d, &["study", "run", "studies/analysed.toml"]);
    let run1 = d.join("studies/out/analysed/p000/seed1");
    assert!(!run1.join("analysis.toml").exists());
    analysed_study(
        d,
        "[\"analysis.rms_y_over_d\", \"analysis.rms_v_y\"]",
        "all",
    );
    let stdout = ok(d, &["study", "run", "studies/analysed.toml"]);
    assert!(stdout.contains("0 ran, 2 skipped"), "{stdout}");
    assert!(run1.join("analysis.toml").exists());
    ok(d, &["study", "collect", "studies/analysed.toml"]);
    let results = read(&d.join("studies/out/analysed/results.csv"));
    ok(d, &["analyze", run1.join("run.rrd").to_str().unwrap()]);
    let direct: toml::Table = read(&run1.join("run.analysis.toml")).parse().unwrap();
    let rms = direct["rms_y_over_d"].as_float().expect("rms_y_over_d");
    let row1: Vec<&str> = results.lines().nth(1).unwrap().split(',').collect();
    // Columns: point, seed, status, then the metrics (no axes).
    assert_eq!(row1[2], "done", "{results}");
    assert_eq!(row1[3].parse::<f64>().unwrap(), rms, "{results}");
    assert!(row1[4].parse::<f64>().unwrap() > 0.0, "{results}");

    // A fresh study that keeps only the first replica's recording.
    let dir = workdir();
    let d = dir.path();
    analysed_study(d, "[\"analysis.rms_y_over_d\"]", "first");
    ok(d, &["study", "run", "studies/analysed.toml"]);
    ok(d, &["study", "collect", "studies/analysed.toml"]);
    let out = d.join("studies/out/analysed/p000");
    assert!(out.join("seed1/run.rrd").exists());
    assert!(
        !out.join("seed2/run.rrd").exists(),
        "seed 2's recording is not kept"
    );
    assert!(out.join("seed2/analysis.toml").exists());
    let results = read(&d.join("studies/out/analysed/results.csv"));
    for row in results.lines().skip(1) {
        let cells: Vec<&str> = row.split(',').collect();
        assert!(cells[3].parse::<f64>().is_ok_and(|x| x > 0.0), "{row}");
    }
}

#[test]
fn every_study_file_and_every_claim_is_valid() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let claims_path = root.join("studies/reproduction.toml");
    for entry in std::fs::read_dir(root.join("studies")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") && path != claims_path {
            granular::study::Study::load(&path)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        }
    }
    let claims: granular::study::report::ClaimsFile =
        toml::from_str(&read(&claims_path)).expect("reproduction.toml parses");
    assert!(claims.claim.len() >= 30);
    for c in &claims.claim {
        let study = granular::study::Study::load(&root.join(&c.study))
            .unwrap_or_else(|e| panic!("{}: {e}", c.study.display()));
        assert!(
            study.spec.metrics.contains(&c.metric),
            "{}: {}",
            c.claim,
            c.metric
        );
        for key in c.point.keys() {
            assert!(
                study.keys.contains(key),
                "{}: point key {key} not an axis key",
                c.claim
            );
        }
    }
}
