//! `granular study run|collect|slurm|report`: ensembles and sweeps (see `studies/README.md`).

use super::{CliError, stop_on_signals};
use crate::study::run::{RunConfig, run_study};
use crate::study::slurm::{SlurmOptions, submit, write_job};
use crate::study::{RunStatus, Study, collect::collect};
use clap::Subcommand;
use std::path::PathBuf;

#[derive(Subcommand, Debug)]
pub enum StudyCommand {
    /// Run every point x replica not done yet (resumable; Ctrl-C checkpoints).
    Run(StudyRunArgs),
    /// Write results.csv (one row per run), aggregate.csv (per point and metric), fits.csv, figures/ and study.rrd.
    Collect {
        /// Study file (TOML).
        study: PathBuf,
    },
    /// Write a Slurm job array (job.sbatch) and a collect job (collect.sbatch) for the study.
    Slurm(StudySlurmArgs),
    /// Collect every study a claims file names and write the reproduction report
    /// (each claim of the source beside our mean ± s.e. and a verdict).
    Report {
        /// Claims file (TOML), e.g. studies/reproduction.toml.
        claims: PathBuf,
        /// The report to write.
        #[arg(long, default_value = "REPRODUCTION.md")]
        out: PathBuf,
    },
}

/// Arguments of `granular study slurm`.
#[derive(clap::Args, Debug, Clone)]
pub struct StudySlurmArgs {
    /// Study file (TOML).
    pub study: PathBuf,
    /// Slurm partition.
    #[arg(long)]
    pub partition: Option<String>,
    /// Time limit of each array task (Slurm format, e.g. 02:00:00).
    #[arg(long)]
    pub time: Option<String>,
    /// Runs per array task.
    #[arg(long, default_value_t = 1)]
    pub runs_per_task: usize,
    /// CPUs of each array task (its runs go that many at once).
    #[arg(long, default_value_t = 1)]
    pub cpus_per_task: usize,
    /// Submit both jobs with sbatch and print their ids.
    #[arg(long)]
    pub submit: bool,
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
    /// Run the runs that failed before again (default: skip them).
    #[arg(long)]
    pub retry_failed: bool,
}

/// Runs a `granular study` subcommand.
pub fn execute(command: StudyCommand) -> Result<(), CliError> {
    match command {
        StudyCommand::Run(args) => run(args),
        StudyCommand::Collect { study } => collect_study(&study),
        StudyCommand::Slurm(args) => slurm(args),
        StudyCommand::Report { claims, out } => {
            let (n, reproduced) = crate::study::report::report(&claims, &out)?;
            println!(
                "report               {} ({n} claims, {reproduced} reproduced)",
                out.display()
            );
            Ok(())
        }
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
        retry_failed: args.retry_failed,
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
        "study {}: {} runs: {} ran, {} skipped (done or failed before), {} failed; output {}",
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
    if !study.spec.fit.is_empty() {
        println!(
            "fits                 {}",
            study.out_dir.join("fits.csv").display()
        );
    }
    println!("recording            {}", c.recording.display());
    println!(
        "figures              {} files in {}",
        c.figures.len(),
        study.out_dir.join("figures").display()
    );
    let t = c.run_time;
    println!(
        "run time             {:.0} s CPU ({:.2} h), {:.0} s wall-clock, over {} runs",
        t.cpu_s,
        t.cpu_s / 3600.0,
        t.wall_s,
        t.runs
    );
    Ok(())
}

fn slurm(args: StudySlurmArgs) -> Result<(), CliError> {
    if args.runs_per_task == 0 || args.cpus_per_task == 0 {
        return Err(CliError::BadArgument(
            "--runs-per-task and --cpus-per-task: expected at least 1".into(),
        ));
    }
    let study = Study::load(&args.study)?;
    let io = |what: &str, e: std::io::Error| CliError::BadArgument(format!("{what}: {e}"));
    let options = SlurmOptions {
        partition: args.partition,
        time: args.time,
        runs_per_task: args.runs_per_task,
        cpus_per_task: args.cpus_per_task,
        binary: std::env::current_exe().map_err(|e| io("cannot locate granular", e))?,
        workdir: std::env::current_dir().map_err(|e| io("no working directory", e))?,
    };
    let job = write_job(&study, &options)?;
    println!(
        "study {}: {} runs in {} array tasks",
        study.name,
        study.runs().len(),
        job.tasks
    );
    println!("array job            {}", job.array.display());
    println!("collect job          {}", job.collect.display());
    if args.submit {
        let (array, collect) = submit(&job)?;
        println!("submitted            array {array}, collect {collect} (afterok:{array})");
    } else {
        println!(
            "submit with          id=$(sbatch --parsable {}) && sbatch --dependency=afterok:$id {}",
            job.array.display(),
            job.collect.display()
        );
    }
    Ok(())
}
