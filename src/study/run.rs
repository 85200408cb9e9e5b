//! `granular study run`: every point × replica, several runs at once,
//! each in its own rayon pool; finished runs are skipped, interrupted ones
//! resumed from their checkpoints.
//!
//! The `jobs` workers are plain threads, not an outer rayon pool: a rayon
//! worker blocked in another pool's `install` steals from its own pool,
//! which would nest a second run on the first one's stack.

use super::analysis;
use super::plan::{RunRef, RunStatus, Study};
use super::{StudyError, create_dir, write_file};
use crate::runner::{RunError, RunOptions, Runner};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// How a study runs.
#[derive(Clone, Debug)]
pub struct RunConfig {
    /// Runs at once.
    pub jobs: usize,
    /// Threads of each run's pool (results do not depend on it).
    pub threads_per_run: usize,
    /// `(k, m)`: only the runs whose index is k modulo m.
    pub task: Option<(usize, usize)>,
    /// No progress bar.
    pub quiet: bool,
    /// Run failed runs again (otherwise they are skipped like done ones).
    pub retry_failed: bool,
    /// Raised by SIGINT/SIGTERM: runs stop at the end of the step and checkpoint.
    pub stop: Arc<AtomicBool>,
}

/// What a `study run` did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Tally {
    /// Runs of this task.
    pub total: usize,
    /// Finished now.
    pub ran: usize,
    /// Done (or failed, without `retry_failed`) before.
    pub skipped: usize,
    pub failed: usize,
    /// Stopped by a signal (checkpoint written).
    pub interrupted: usize,
}

/// How one run ended.
enum Outcome {
    Done,
    Failed,
    Interrupted,
}

/// Runs the study's runs (of `config.task`) that are not done yet.
pub fn run_study(study: &Study, config: &RunConfig) -> Result<Tally, StudyError> {
    create_dir(&study.out_dir)?;
    write_file(&study.out_dir.join("points.csv"), &study.points_csv())?;
    let runs = task_runs(study, config.task);
    analysis::analyse_done_runs(study, &runs);
    let mut pending: Vec<RunRef> = runs
        .iter()
        .copied()
        .filter(|r| match study.status(*r) {
            RunStatus::Done => false,
            RunStatus::Failed(_) => config.retry_failed,
            RunStatus::Interrupted | RunStatus::Pending => true,
        })
        .collect();
    // Replica-major: a study stopped early has a first sample at every point.
    pending.sort_by_key(|r| (r.replica, r.point));
    let tally = Mutex::new(Tally {
        total: runs.len(),
        skipped: runs.len() - pending.len(),
        ..Tally::default()
    });
    let bar = progress_bar(runs.len(), pending.len(), config.quiet);
    let next = AtomicUsize::new(0);
    let worker = || -> Result<(), StudyError> {
        loop {
            let i = next.fetch_add(1, Ordering::Relaxed);
            if i >= pending.len() || config.stop.load(Ordering::Relaxed) {
                return Ok(());
            }
            let outcome = execute_run(study, pending[i], config)?;
            let mut t = tally.lock().unwrap_or_else(|e| e.into_inner());
            match outcome {
                Outcome::Done => t.ran += 1,
                Outcome::Failed => t.failed += 1,
                Outcome::Interrupted => t.interrupted += 1,
            }
            bar.set_message(format!("{} failed", t.failed));
            bar.inc(1);
        }
    };
    let results: Vec<Result<(), StudyError>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..config.jobs.max(1)).map(|_| s.spawn(worker)).collect();
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err(StudyError::BadArgument("a run panicked".into())))
            })
            .collect()
    });
    bar.finish_and_clear();
    results.into_iter().collect::<Result<(), _>>()?;
    let tally = tally.into_inner().unwrap_or_else(|e| e.into_inner());
    if config.stop.load(Ordering::Relaxed) {
        return Err(StudyError::Interrupted(format!(
            "{} of {} runs done, {} stopped midway (checkpointed); run again to resume",
            tally.ran + tally.skipped,
            tally.total,
            tally.interrupted
        )));
    }
    Ok(tally)
}

/// The runs of task `k` of `m` (index modulo m), or all.
pub fn task_runs(study: &Study, task: Option<(usize, usize)>) -> Vec<RunRef> {
    let runs = study.runs();
    match task {
        Some((k, m)) => runs
            .into_iter()
            .enumerate()
            .filter(|(i, _)| i % m == k)
            .map(|(_, r)| r)
            .collect(),
        None => runs,
    }
}

fn progress_bar(total: usize, pending: usize, quiet: bool) -> ProgressBar {
    let bar = if quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(total as u64)
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} runs, {msg}  [{elapsed_precise} < {eta_precise}]",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_position((total - pending) as u64);
    bar.reset_eta();
    bar.set_message("0 failed");
    bar
}

/// One run in its own pool of `threads_per_run` threads.
fn execute_run(study: &Study, run: RunRef, config: &RunConfig) -> Result<Outcome, StudyError> {
    let dir = study.run_dir(run);
    create_dir(&dir)?;
    let _ = std::fs::remove_file(dir.join("error.txt"));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(config.threads_per_run)
        .build()
        .map_err(|e| StudyError::BadArgument(format!("cannot start a run's thread pool: {e}")))?;
    pool.install(|| simulate(study, run, &dir, Arc::clone(&config.stop)))
}

/// Starts (or resumes) the run, steps it to its end and writes its results.
fn simulate(
    study: &Study,
    run: RunRef,
    dir: &Path,
    stop: Arc<AtomicBool>,
) -> Result<Outcome, StudyError> {
    let started = std::time::Instant::now();
    // This thread runs the whole simulation at --threads-per-run 1.
    let cpu_started = cpu_time::ThreadTime::now();
    let checkpoint = dir.join("checkpoint");
    let options = RunOptions {
        reproducible: true,
        stop: Some(stop),
        checkpoint_every: study.spec.checkpoint_every.map(|e| (e, checkpoint.clone())),
        start_from: study.spec.start_from.clone(),
        ..Default::default()
    };
    let mut runner = match start(study, run, dir, options) {
        Ok(runner) => runner,
        Err(message) => return fail(dir, &message),
    };
    let steps = runner.remaining_steps();
    match runner.run_steps(steps, |_| {}) {
        Ok(_) => {
            if let Err(e) = runner.finish() {
                return fail(dir, &e.to_string());
            }
            let timing = Timing {
                wall_s: started.elapsed().as_secs_f64(),
                cpu_s: cpu_started.elapsed().as_secs_f64(),
                steps,
            };
            write_results(&runner, dir, &timing)?;
            let _ = std::fs::remove_file(&checkpoint);
            if analysis::needs_analysis(study) {
                // A failed analysis is in analysis_error.txt; the run stays done.
                let _ = analysis::analyse_run(dir);
                analysis::drop_unkept_recordings(study, run, dir);
            }
            Ok(Outcome::Done)
        }
        Err(RunError::Interrupted(_)) => {
            runner
                .save_checkpoint(&checkpoint)
                .map_err(|e| StudyError::BadArgument(e.to_string()))?;
            let _ = runner.finish();
            Ok(Outcome::Interrupted)
        }
        Err(e) => fail(dir, &e.to_string()),
    }
}

/// A runner resumed from the run's checkpoint, else packed afresh.
fn start(study: &Study, run: RunRef, dir: &Path, options: RunOptions) -> Result<Runner, String> {
    let checkpoint = dir.join("checkpoint");
    let record = keeps_recording(study, run);
    if checkpoint.exists() {
        let out = record.then(|| analysis::next_resumed_recording(dir));
        match Runner::resume(&checkpoint, out.as_deref(), options.clone()) {
            Ok(runner) => return Ok(runner),
            Err(_) => {
                let _ = std::fs::remove_file(&checkpoint);
            }
        }
    }
    let scenario = study.scenario(run).map_err(|e| e.to_string())?;
    // A fresh start: continuations of an earlier attempt no longer belong.
    for stale in analysis::recordings_of(dir).into_iter().skip(1) {
        let _ = std::fs::remove_file(stale);
    }
    let out: Option<PathBuf> = record.then(|| dir.join("run.rrd"));
    Runner::with_options(scenario, out.as_deref(), options).map_err(|e| e.to_string())
}

/// Whether the run writes a recording: kept ones, and every run of a study
/// with `analysis.<q>` metrics (deleted after the analysis unless kept).
fn keeps_recording(study: &Study, run: RunRef) -> bool {
    analysis::needs_analysis(study) || study.spec.keep_recording.keeps(run.replica)
}

/// What the execution that finished a run cost (all of the run unless it
/// was resumed).
struct Timing {
    wall_s: f64,
    /// CPU seconds of the run's thread: all of its CPU time at
    /// `--threads-per-run 1`, that of one thread otherwise.
    cpu_s: f64,
    steps: u64,
}

/// `summary.toml`, `metrics.toml`, `timing.toml` (not a result, so kept
/// apart), then the `done` marker.
fn write_results(runner: &Runner, dir: &Path, t: &Timing) -> Result<(), StudyError> {
    let report = runner.report();
    write_file(
        &dir.join("timing.toml"),
        &format!(
            "wall_s = {}\ncpu_s = {}\nsteps = {}\nthreads = {}\n",
            t.wall_s,
            t.cpu_s,
            t.steps,
            rayon::current_num_threads()
        ),
    )?;
    write_file(&dir.join("summary.toml"), &report.to_toml())?;
    let metrics: toml::Table = runner
        .family
        .metrics(&report)
        .into_iter()
        .map(|(k, v)| (k, toml::Value::Float(v)))
        .collect();
    write_file(&dir.join("metrics.toml"), &metrics.to_string())?;
    write_file(&dir.join("done"), "")
}

/// Records the failure in `error.txt`; the study goes on.
fn fail(dir: &Path, message: &str) -> Result<Outcome, StudyError> {
    write_file(&dir.join("error.txt"), &format!("{message}\n"))?;
    Ok(Outcome::Failed)
}
