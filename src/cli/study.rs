//! `granular study run|collect`: ensembles and sweeps (see `studies/README.md`).

use super::{CliError, stop_on_signals};
use crate::study::run::{RunConfig, run_study};
use crate::study::{RunStatus, Study, collect::collect};
use clap::Subcommand;
use std::path::PathBuf;

#[derive(Subcommand, Debug)]
pub enum StudyCommand {
    /// Run every point x replica not done yet (resumable; Ctrl-C checkpoints).
    Run(StudyRunArgs),
    /// Write results.csv (one row per run) and aggregate.csv (per point and metric).
    Collect {
        /// Study file (TOML).
        study: PathBuf,
    },
}

/// Arguments of `granular study run`.
#[derive(clap::Args, Debug, Clone)]
pub struct StudyRunArgs {
    /// Study file (TOML).
    pub study: PathBuf,
    /// Runs at once (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Threads of each run (results do not depend on it).
    #[arg(long, default_value_t = 1)]
    pub threads_per_run: usize,
    /// Run only the runs whose index is K modulo --tasks (0-based).
    #[arg(long, value_name = "K", requires = "tasks")]
    pub task: Option<usize>,
    /// Number of tasks the runs are split into.
    #[arg(long, value_name = "M", requires = "task")]
    pub tasks: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// Runs a `granular study` subcommand.
pub fn execute(command: StudyCommand) -> Result<(), CliError> {
    match command {
        StudyCommand::Run(args) => run(args),
        StudyCommand::Collect { study } => collect_study(&study),
    }
}

fn run(args: StudyRunArgs) -> Result<(), CliError> {
    let task = match (args.task, args.tasks) {
        (Some(k), Some(m)) if m == 0 || k >= m => {
            return Err(CliError::BadArgument(format!(
                "--task {k} --tasks {m}: expected 0 <= K < M"
            )));
        }
        (Some(k), Some(m)) => Some((k, m)),
        _ => None,
    };
    if args.threads_per_run == 0 || args.jobs == Some(0) {
        return Err(CliError::BadArgument(
            "--jobs and --threads-per-run: expected at least 1".into(),
        ));
    }
    let study = Study::load(&args.study)?;
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, std::num::NonZero::get));
    let config = RunConfig {
        jobs,
        threads_per_run: args.threads_per_run,
        task,
        quiet: args.quiet,
        stop: stop_on_signals()?,
    };
    eprintln!(
        "granular: study {}: {} points x {} replicas, {jobs} at once",
        study.name,
        study.points.len(),
        study.seeds.len()
    );
    let t = run_study(&study, &config)?;
    println!(
        "study {}: {} runs: {} ran, {} skipped (done before), {} failed; output {}",
        study.name,
        t.total,
        t.ran,
        t.skipped,
        t.failed,
        study.out_dir.display()
    );
    Ok(())
}

fn collect_study(path: &std::path::Path) -> Result<(), CliError> {
    let study = Study::load(path)?;
    let c = collect(&study)?;
    let count = |label: &str| c.rows.iter().filter(|r| r.status.label() == label).count();
    println!(
        "study {}: {} runs: {} done, {} failed, {} interrupted, {} pending",
        study.name,
        c.rows.len(),
        count("done"),
        count("failed"),
        count("interrupted"),
        count("pending")
    );
    for r in &c.rows {
        if let RunStatus::Failed(message) = &r.status {
            println!("  failed {}: {message}", study.run_dir(r.run).display());
        }
    }
    println!("results              {}", c.results.display());
    println!("aggregate            {}", c.aggregate.display());
    Ok(())
}
