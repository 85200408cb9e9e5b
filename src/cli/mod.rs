//! The `granular` command line: argument definitions and the commands.

mod analyze;
mod repair;
mod study;
mod theory;

use crate::checkpoint::CheckpointError;
use crate::config::{ConfigError, Derived, Scenario};
use crate::engine::contact::lanes::LaneWidth;
use crate::record::RecordError;
use crate::record::reader::{ReadError, Recording};
use crate::runner::{RunError, RunOptions, Runner};
use crate::thread_tuner::ThreadTuner;
use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// Exit code for bad input (scenario, arguments, unreadable recording).
pub const EXIT_BAD_INPUT: i32 = 2;
/// Exit code for a run that stopped (instability, I/O).
pub const EXIT_RUN_FAILED: i32 = 1;
/// Exit code for a run stopped by SIGINT/SIGTERM (128 + SIGINT).
pub const EXIT_INTERRUPTED: i32 = 130;

#[derive(Parser, Debug)]
#[command(
    name = "granular",
    version,
    about = "DEM sandbox for boundary-driven granular shear flow, recorded with Rerun"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(clap::Args, Debug, Clone)]
pub struct ScenarioArgs {
    /// Scenario file (TOML).
    pub scenario: PathBuf,
    /// Override a scenario key, e.g. --set material.friction=0.1 (repeatable).
    #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
    pub overrides: Vec<String>,
}

/// Options `run` and `resume` share; their help text differs by command
/// and is given by each (`mut_arg`).
#[derive(clap::Args, Debug, Clone)]
pub struct SessionArgs {
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[arg(long)]
    pub duration: Option<f64>,
    /// Worker threads (default: one or all cores, whichever steps faster, timed while running).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Do not write a recording file (with --spawn/--connect: stream only).
    #[arg(long)]
    pub no_record: bool,
    /// Start the Rerun viewer (`rerun` on PATH) and stream the run to it live.
    #[arg(long, conflicts_with = "connect")]
    pub spawn: bool,
    /// Stream the run live to a running viewer or server.
    #[arg(
        long,
        value_name = "URL",
        num_args = 0..=1,
        default_missing_value = crate::record::DEFAULT_CONNECT_URL
    )]
    pub connect: Option<String>,
}

impl SessionArgs {
    /// The live target of --spawn / --connect.
    fn live(&self) -> Option<crate::record::LiveTarget> {
        use crate::record::LiveTarget;
        match (&self.connect, self.spawn) {
            (Some(url), _) => Some(LiveTarget::Connect(url.clone())),
            (None, true) => Some(LiveTarget::Spawn),
            (None, false) => None,
        }
    }
}

/// Arguments of `granular run`.
#[derive(clap::Args, Debug, Clone)]
#[command(
    mut_arg("out", |a| a.help("Recording file (default recordings/<name>.rrd)")),
    mut_arg("duration", |a| a.help("Simulated duration [s] (overrides run.duration)"))
)]
pub struct RunArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    #[command(flatten)]
    pub session: SessionArgs,
    /// Refuse (exit 2) a scenario estimated to have more spheres than N
    /// (the available memory is always a limit).
    #[arg(long, value_name = "N")]
    pub max_particles: Option<u64>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Keep wall-clock figures (performance series, wall time) out of the
    /// recording, so identical runs give identical data.
    #[arg(long)]
    pub reproducible: bool,
    /// Run report (TOML); default next to the recording, `<name>.summary.toml`.
    #[arg(long)]
    pub summary: Option<PathBuf>,
    /// Write a checkpoint every S simulated seconds (and when interrupted).
    #[arg(long, value_name = "S")]
    pub checkpoint_every: Option<f64>,
    /// Checkpoint file (default recordings/<name>.checkpoint); given alone,
    /// a checkpoint is written only when the run is interrupted.
    #[arg(long, value_name = "FILE")]
    pub checkpoint: Option<PathBuf>,
    /// Start from the developed flow of this checkpoint (a spin-up of the same
    /// cell without intruders) instead of a packing; the scenario's intruders
    /// replace the flow spheres of their volume, t restarts at 0.
    #[arg(long, value_name = "CHECKPOINT")]
    pub from: Option<PathBuf>,
}

/// Arguments of `granular resume`.
#[derive(clap::Args, Debug, Clone)]
#[command(
    mut_arg("out", |a| a.help(
        "Recording file (default recordings/<name>.from<step>.rrd); it has the same recording id as the original, so the viewer merges both",
    )),
    mut_arg("duration", |a| a.help(
        "Simulated seconds to run (default: to the scenario's run.duration)",
    ))
)]
pub struct ResumeArgs {
    /// Checkpoint file.
    pub checkpoint: PathBuf,
    #[command(flatten)]
    pub session: SessionArgs,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// As for `run`.
    #[arg(long)]
    pub reproducible: bool,
    /// Keep writing checkpoints (to the same file) every S simulated seconds.
    #[arg(long, value_name = "S")]
    pub checkpoint_every: Option<f64>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Run a scenario and write a recording.
    Run(RunArgs),
    /// Continue a run from a checkpoint (see `run --checkpoint-every`).
    Resume(ResumeArgs),
    /// Analyse a run's recording(s) or a trajectory table (SPEC §6): spectral and
    /// wavelet (Abry–Veitch) Hurst exponents of the intruder Y(t) with 95 % CIs,
    /// histograms, RMS, MSD; wavelength, DWT and CWT of V_y(x). Works on any
    /// recording with /scalars/intruder/y (dt from /scenario/derived, else from
    /// the sim_time timeline) and names what is missing. Writes the results to a
    /// recording with the same recording id and to a TOML file.
    Analyze(analyze::AnalyzeArgs),
    /// List the entities of a recording: archetypes, row counts, step and sim_time ranges.
    /// Says whether the file was cut short (a killed run) and what was recovered.
    Inspect {
        /// Recording file (.rrd), also a killed run's `.partial.rrd`.
        file: PathBuf,
    },
    /// Rewrite a cut-short recording (a killed run's `.partial.rrd`) as a
    /// complete one: every complete message, then rerun's footer.
    Repair {
        /// The cut-short recording.
        file: PathBuf,
        /// Output (default: FILE without `.partial`, else FILE.repaired.rrd).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Benchmark: pack, warm up, time steps without recording (see `bench/run.sh`).
    Bench(BenchArgs),
    /// Ensembles and parameter sweeps of a scenario (studies/*.toml).
    #[command(subcommand)]
    Study(study::StudyCommand),
    /// Theory to compare flows with (kinetic theory of simple shear).
    #[command(subcommand)]
    Theory(theory::TheoryCommand),
    /// Validate a scenario and print its derived quantities.
    Check {
        #[command(flatten)]
        scenario: ScenarioArgs,
    },
}

/// Arguments of `granular bench`.
#[derive(clap::Args, Debug, Clone)]
pub struct BenchArgs {
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Contacts per SIMD evaluation of the law: 2 (SSE2), 4 (AVX) or 8
    /// (AVX-512); the bits are the same (default: the widest this CPU runs).
    #[arg(long)]
    pub lanes: Option<usize>,
    /// Simulated seconds of untimed warm-up after packing.
    #[arg(long, default_value_t = 0.2)]
    pub warmup: f64,
    /// Copies of the warmed cell along x and z, e.g. 3,3.
    #[arg(long, value_name = "NX,NZ", default_value = "1,1")]
    pub replicate: String,
    /// Untimed steps after replication.
    #[arg(long, default_value_t = 200)]
    pub settle_steps: u64,
    /// Timed steps.
    #[arg(long, default_value_t = 2000)]
    pub steps: u64,
    /// Write the warmed state as a LAMMPS data file.
    #[arg(long, value_name = "FILE")]
    pub lammps_data: Option<PathBuf>,
    /// Write y-zone velocity profiles (LAMMPS fix ave/chunk format).
    #[arg(long, value_name = "FILE")]
    pub profiles: Option<PathBuf>,
    /// Steps between profile samples.
    #[arg(long, default_value_t = 240)]
    pub sample_every: u64,
    /// Profile samples per block.
    #[arg(long, default_value_t = 100)]
    pub samples_per_block: u64,
    /// Timed steps before the first profile sample.
    #[arg(long, default_value_t = 0)]
    pub profile_skip_steps: u64,
}

/// A failure with its exit code.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error("{0}")]
    BadArgument(String),
    #[error(transparent)]
    Run(#[from] RunError),
    #[error(transparent)]
    Read(#[from] ReadError),
    #[error(transparent)]
    Input(#[from] crate::analysis::input::InputError),
    #[error(transparent)]
    Bench(#[from] crate::bench::BenchError),
    #[error(transparent)]
    Study(#[from] crate::study::StudyError),
}

impl CliError {
    pub fn exit_code(&self) -> i32 {
        match self {
            Self::Config(_) | Self::BadArgument(_) | Self::Read(_) | Self::Input(_) => {
                EXIT_BAD_INPUT
            }
            Self::Run(RunError::Setup(_)) => EXIT_BAD_INPUT,
            Self::Run(RunError::Record(RecordError::Create { .. } | RecordError::Live(_))) => {
                EXIT_BAD_INPUT
            }
            Self::Run(RunError::Locked(_) | RunError::TooLarge { .. }) => EXIT_BAD_INPUT,
            Self::Run(RunError::Checkpoint(e)) if !matches!(e, CheckpointError::Write { .. }) => {
                EXIT_BAD_INPUT
            }
            Self::Run(RunError::Interrupted(_)) => EXIT_INTERRUPTED,
            Self::Run(_) => EXIT_RUN_FAILED,
            Self::Bench(crate::bench::BenchError::Setup(_)) => EXIT_BAD_INPUT,
            Self::Bench(_) => EXIT_RUN_FAILED,
            Self::Study(crate::study::StudyError::Interrupted(_)) => EXIT_INTERRUPTED,
            Self::Study(e) if e.is_bad_input() => EXIT_BAD_INPUT,
            Self::Study(_) => EXIT_RUN_FAILED,
        }
    }
}

/// Runs the parsed command line.
pub fn execute(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Command::Check { scenario } => check(&scenario),
        Command::Inspect { file } => inspect(&file),
        Command::Repair { file, out } => repair::repair(&file, out.as_deref()),
        Command::Analyze(args) => analyze::analyze(&args),
        Command::Bench(args) => bench(args),
        Command::Run(args) => run_scenario(args),
        Command::Resume(args) => resume(args),
        Command::Study(command) => study::execute(command),
        Command::Theory(command) => theory::execute(command),
    }
}

/// `granular check SCENARIO`: validates and prints the derived quantities.
fn check(scenario: &ScenarioArgs) -> Result<(), CliError> {
    let s = Scenario::load(&scenario.scenario, &scenario.overrides)?;
    let guard = crate::scenarios::size_guard::check(
        &s,
        &Derived::new(&s),
        None,
        crate::scenarios::size_guard::available_memory(),
    );
    if let Err(message) = guard {
        return Err(CliError::BadArgument(format!(
            "scenario {}: {message}",
            s.name
        )));
    }
    print_check(&s);
    Ok(())
}

/// `granular run SCENARIO`: packs, runs to `run.duration` and records.
fn run_scenario(args: RunArgs) -> Result<(), CliError> {
    let RunArgs {
        scenario,
        session,
        max_particles,
        quiet,
        reproducible,
        summary,
        checkpoint_every,
        checkpoint,
        from,
    } = args;
    let live = session.live();
    let mut overrides = scenario.overrides.clone();
    if let Some(d) = session.duration {
        overrides.push(format!("run.duration={d:?}"));
    }
    let s = Scenario::load(&scenario.scenario, &overrides)?;
    let derived = Derived::new(&s);
    // Refuse a too-large cell before anything is printed or packed.
    crate::scenarios::size_guard::check(
        &s,
        &derived,
        max_particles,
        crate::scenarios::size_guard::available_memory(),
    )
    .map_err(|message| crate::runner::RunError::TooLarge {
        name: s.name.clone(),
        message,
    })?;
    let (threads, tuner) = thread_choice(session.threads)?;
    let pool = session_pool(threads, checkpoint_every)?;
    let checkpoint = (checkpoint.is_some() || checkpoint_every.is_some()).then(|| {
        checkpoint.unwrap_or_else(|| Path::new("recordings").join(format!("{}.checkpoint", s.name)))
    });
    let out = if session.no_record {
        None
    } else {
        Some(
            session
                .out
                .unwrap_or_else(|| Path::new("recordings").join(format!("{}.rrd", s.name))),
        )
    };
    let summary = summary.or_else(|| out.as_ref().map(|o| o.with_extension("summary.toml")));
    let options = RunOptions {
        start_from: from.clone(),
        live,
        max_particles,
        lock_also: summary.iter().chain(&checkpoint).cloned().collect(),
        ..run_options(reproducible, checkpoint_every.zip(checkpoint.clone()))?
    };
    pool.install(|| {
        match &from {
            Some(f) => eprintln!("granular: {} from {} ...", s.name, f.display()),
            None => eprintln!("granular: packing {} ...", s.name),
        }
        let mut runner = Runner::with_options(s, out.as_deref(), options)?;
        if let Some(t) = tuner {
            runner.set_thread_tuner(t);
        }
        let steps = runner.remaining_steps();
        run(
            runner,
            steps,
            out.as_deref(),
            summary.as_deref(),
            quiet,
            checkpoint.as_deref(),
        )
    })
}

/// `granular resume CHECKPOINT`: continues a run in a new recording with
/// the same recording id.
fn resume(args: ResumeArgs) -> Result<(), CliError> {
    let ResumeArgs {
        checkpoint,
        session,
        quiet,
        reproducible,
        checkpoint_every,
    } = args;
    let (threads, tuner) = thread_choice(session.threads)?;
    let pool = session_pool(threads, checkpoint_every)?;
    if let Some(d) = session.duration.filter(|d| !(d.is_finite() && *d >= 0.0)) {
        return Err(CliError::BadArgument(format!(
            "--duration {d}: expected a non-negative number of seconds"
        )));
    }
    let options = RunOptions {
        live: session.live(),
        ..run_options(
            reproducible,
            checkpoint_every.map(|e| (e, checkpoint.clone())),
        )?
    };
    pool.install(|| {
        // Read the checkpoint before creating the recording (a bad one leaves no file).
        let state = crate::checkpoint::load(&checkpoint).map_err(RunError::from)?;
        let name = Scenario::from_toml_str(&state.scenario_toml, "checkpoint", &[])
            .map(|s| s.name)
            .unwrap_or_else(|_| "resumed".into());
        let out = (!session.no_record).then(|| {
            session.out.clone().unwrap_or_else(|| {
                Path::new("recordings").join(format!("{name}.from{}.rrd", state.sim.step))
            })
        });
        drop(state);
        let summary = out.as_ref().map(|o| o.with_extension("summary.toml"));
        let options = RunOptions {
            lock_also: summary.iter().cloned().collect(),
            ..options
        };
        let mut runner = Runner::resume(&checkpoint, out.as_deref(), options)?;
        if let Some(t) = tuner {
            runner.set_thread_tuner(t);
        }
        let steps = match session.duration {
            Some(d) => (d / runner.derived.dt).round() as u64,
            None => runner.remaining_steps(),
        };
        eprintln!(
            "granular: resuming {} at step {} (t = {:.4} s) for {steps} steps",
            runner.scenario.name, runner.sim.step, runner.sim.time
        );
        run(
            runner,
            steps,
            out.as_deref(),
            summary.as_deref(),
            quiet,
            Some(&checkpoint),
        )
    })
}

/// The worker pool of `run` and `resume`, after checking `--checkpoint-every`.
fn session_pool(
    threads: Option<usize>,
    checkpoint_every: Option<f64>,
) -> Result<rayon::ThreadPool, CliError> {
    let pool = thread_pool(threads)?;
    check_every(checkpoint_every)?;
    Ok(pool)
}

/// Run options that stop on SIGINT/SIGTERM and write checkpoints every
/// `checkpoint_every` = (seconds, file).
fn run_options(
    reproducible: bool,
    checkpoint_every: Option<(f64, PathBuf)>,
) -> Result<RunOptions, CliError> {
    let stop = stop_on_signals()?;
    Ok(RunOptions {
        reproducible,
        stop: Some(stop),
        checkpoint_every,
        start_from: None,
        live: None,
        max_particles: None,
        lock_also: Vec::new(),
    })
}

/// The threads of a run or resume: `--threads` if given. Else, on more
/// than one core, a pool of all cores (the packing's), whose steps go to
/// one thread or to all cores, whichever steps faster while the run goes
/// ([`ThreadTuner`]); says the choice on standard error.
fn thread_choice(threads: Option<usize>) -> Result<(Option<usize>, Option<ThreadTuner>), CliError> {
    if threads.is_some() {
        return Ok((threads, None));
    }
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    if cores < 2 {
        eprintln!("granular: 1 worker thread (1 core; --threads to choose)");
        return Ok((Some(1), None));
    }
    let tuner = ThreadTuner::new(cores);
    eprintln!(
        "granular: steps on 1 or {cores} threads, whichever steps faster, timed while \
         running (--threads to choose)"
    );
    Ok((Some(cores), Some(tuner)))
}

/// A rayon pool of `threads` workers (default: all cores).
fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool, CliError> {
    let threads = threads.unwrap_or(0);
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| CliError::BadArgument(format!("--threads {threads}: {e}")))
}

/// `--checkpoint-every` must be a positive number of seconds.
fn check_every(every: Option<f64>) -> Result<(), CliError> {
    match every {
        Some(e) if !(e.is_finite() && e > 0.0) => Err(CliError::BadArgument(format!(
            "--checkpoint-every {e}: expected a positive number of seconds"
        ))),
        _ => Ok(()),
    }
}

/// A flag raised by SIGINT or SIGTERM; the run stops at the end of the step.
/// A second signal exits at once (status 130).
pub(crate) fn stop_on_signals() -> Result<Arc<AtomicBool>, CliError> {
    let flag = Arc::new(AtomicBool::new(false));
    let failed =
        |e: std::io::Error| CliError::BadArgument(format!("cannot install a signal handler: {e}"));
    for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register_conditional_shutdown(
            signal,
            EXIT_INTERRUPTED,
            Arc::clone(&flag),
        )
        .map_err(failed)?;
        signal_hook::flag::register(signal, Arc::clone(&flag)).map_err(failed)?;
    }
    Ok(flag)
}

/// Runs `steps` steps of `runner`; on interruption writes a final checkpoint
/// to `checkpoint` if given.
fn run(
    mut runner: Runner,
    steps: u64,
    out: Option<&Path>,
    summary_path: Option<&Path>,
    quiet: bool,
    checkpoint: Option<&Path>,
) -> Result<(), CliError> {
    let dt = runner.derived.dt;
    let duration = runner.sim.time + steps as f64 * dt;
    let bar = if quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new((duration * 1000.0).round() as u64)
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40} {msg} sim {pos}/{len} ms  [{elapsed_precise} < {eta_precise}]",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let start = std::time::Instant::now();
    let first_step = runner.sim.step;
    let result = runner.run_steps(steps, |sim| {
        bar.set_position((sim.time * 1000.0).round() as u64);
        let rate = (sim.step - first_step) as f64 / start.elapsed().as_secs_f64().max(1e-9);
        bar.set_message(format!("{rate:.0} steps/s"));
    });
    bar.finish_and_clear();
    if let Err(RunError::Interrupted(summary)) = &result {
        let saved = checkpoint.map(|path| runner.save_checkpoint(path).map(|()| path));
        runner.finish()?;
        println!(
            "{} interrupted after {} steps of {} ({:.4} s of {duration:.4} s simulated, dt = {dt:.3e} s)",
            runner.scenario.name,
            summary.steps,
            first_step + steps,
            summary.sim_time
        );
        println!("{summary}");
        if let Some(path) = out {
            println!("recording            {} (closed)", path.display());
        }
        match saved {
            Some(Ok(path)) => println!(
                "checkpoint           {} (continue with: granular resume {})",
                path.display(),
                path.display()
            ),
            Some(Err(e)) => eprintln!("granular: {e}"),
            None => {}
        }
    }
    let summary = result?;
    runner.finish()?;
    println!("{} finished (dt = {dt:.3e} s)", runner.scenario.name);
    println!("{summary}");
    if let Some(path) = out {
        println!("recording            {}", path.display());
    }
    let report = runner.report();
    print_report(&report, &runner.family.plan());
    if let Some(path) = summary_path {
        crate::atomic_file::write(path, report.to_toml().as_bytes()).map_err(|e| {
            CliError::BadArgument(format!("cannot write summary {}: {e}", path.display()))
        })?;
        println!("summary              {}", path.display());
    }
    Ok(())
}

fn print_report(r: &crate::diagnostics::RunReport, plan: &crate::diagnostics::DiagnosticsPlan) {
    let fmt = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:7.3}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    match &r.steady_state {
        Some(st) if st.reached => println!(
            "steady state         from t = {:.2} s (set by {}; {})",
            st.time.unwrap_or(f64::NAN),
            st.set_by.as_deref().unwrap_or("?"),
            st.rule
        ),
        Some(st) => println!(
            "steady state         NOT reached in {:.2} s ({}): the run is transient and no long-term profile is steady (run longer, or set run.average_from to a time)",
            r.simulated_time,
            if st.not_reached.is_empty() {
                "too short a record to test".to_string()
            } else {
                format!("still drifting: {}", st.not_reached.join(", "))
            }
        ),
        None => {}
    }
    if r.frames_averaged == 0 {
        if r.steady_state.is_none() {
            println!(
                "long-term averages   none (run.average_from = {} s not reached)",
                r.average_from
            );
        }
    } else {
        println!(
            "long-term averages   {} frames from t = {} s",
            r.frames_averaged, r.average_from
        );
        println!("  y/H                {}", fmt(&r.zone_centres_over_h));
        println!("  u/U                {}", fmt(&r.long_term.velocity));
        println!("  T/(d g)^2          {}", fmt(&r.long_term.temperature));
        println!("  solids fraction    {}", fmt(&r.long_term.solids_fraction));
        println!("  P_yy kinetic*      {}", fmt(&r.long_term.pyy_kinetic));
        println!("  P_yy collisional*  {}", fmt(&r.long_term.pyy_collisional));
        if plan.has(crate::diagnostics::ObserverKind::Walls { slip: true }) {
            println!(
                "  slip lower/upper   {:.4} {:.4}",
                r.slip_lower, r.slip_upper
            );
        }
        if let Some(index) = r.segregation_index {
            println!("  segregation index  {index:.4}");
        }
        if let Some(h) = r.bed_height {
            println!("  bed height         {h:.4} m");
        }
    }
    for (k, i) in r.intruders.iter().enumerate() {
        println!(
            "intruder {k}: phi {} T_c {:?} s, final Y* {:.3}, RMS Y/d {:.3}, RMS V_y/U {:.4}, RMS F_y* {:.3}, rise time {:?} s",
            i.size_ratio,
            i.critical_time,
            i.final_y_star,
            i.rms_y_over_d,
            i.rms_vy_over_u,
            i.rms_fy_nonzero_normalised,
            i.rise_time
        );
    }
    for d in &r.diffusion {
        println!(
            "diffusion {:10} D = {:.3e} m^2/s, D_y = {:.3e} m^2/s",
            d.species, d.d_3d, d.d_y
        );
    }
}

/// `granular inspect FILE`: the entities of a recording.
fn inspect(file: &Path) -> Result<(), CliError> {
    use std::fmt::Write as _;
    let rec = Recording::open(file)?;
    let (app, id) = rec.store_id();
    let mut out = String::new();
    let _ = writeln!(out, "{}: application {app}, recording {id}", file.display());
    let completeness = rec.completeness();
    if completeness.cut_short() {
        let _ = writeln!(
            out,
            "{completeness}; `granular repair {}` writes a complete copy",
            file.display()
        );
    }
    let entities = rec.entities();
    let w = entities
        .iter()
        .map(|e| e.path.len())
        .max()
        .unwrap_or(0)
        .max(6);
    let _ = writeln!(
        out,
        "{:w$} {:28} {:>7} {:>8} {:>17} {:>21}",
        "entity", "archetypes", "static", "rows", "step", "sim_time [s]"
    );
    for e in entities {
        let steps = e
            .step_range
            .map(|(a, b)| format!("{a}..{b}"))
            .unwrap_or_else(|| "-".into());
        let times = e
            .sim_time_range
            .map(|(a, b)| format!("{a:.4}..{b:.4}"))
            .unwrap_or_else(|| "-".into());
        let _ = writeln!(
            out,
            "{:w$} {:28} {:>7} {:>8} {:>17} {:>21}",
            e.path,
            e.archetypes.join(","),
            e.static_rows,
            e.temporal_rows,
            steps,
            times
        );
    }
    match rec.blueprint() {
        Some(b) => {
            let _ = writeln!(
                out,
                "blueprint {}: {} chunks, {} views",
                b.store,
                b.chunks,
                b.views.len()
            );
            for (class, name, origin) in b.views {
                let _ = writeln!(out, "  {class:14} {name:44} {origin}");
            }
        }
        None => {
            let _ = writeln!(out, "no blueprint");
        }
    }
    write_stdout(&out)
}

/// Writes to stdout; a closed pipe (`| head`) is not an error.
fn write_stdout(text: &str) -> Result<(), CliError> {
    use std::io::Write as _;
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(CliError::BadArgument(
            format!("cannot write to stdout: {e}"),
        )),
        _ => Ok(()),
    }
}

fn bench(a: BenchArgs) -> Result<(), CliError> {
    let s = Scenario::load(&a.scenario.scenario, &a.scenario.overrides)?;
    let bad = || CliError::BadArgument(format!("--replicate {:?}: expected NX,NZ", a.replicate));
    let reps: Vec<usize> = a
        .replicate
        .split(',')
        .map(|x| x.trim().parse().map_err(|_| bad()))
        .collect::<Result<_, _>>()?;
    if reps.len() != 2 || reps.contains(&0) {
        return Err(bad());
    }
    let pool = thread_pool(a.threads)?;
    let lanes = match a.lanes {
        None => LaneWidth::fastest(),
        Some(n) => LaneWidth::new(n).map_err(|e| CliError::BadArgument(format!("--lanes: {e}")))?,
    };
    let opt = crate::bench::BenchOptions {
        warmup: a.warmup,
        replicate: [reps[0], reps[1]],
        settle_steps: a.settle_steps,
        steps: a.steps,
        lammps_data: a.lammps_data,
        profiles: a.profiles,
        sample_every: a.sample_every,
        samples_per_block: a.samples_per_block,
        profile_skip_steps: a.profile_skip_steps,
        lanes,
    };
    let report = pool.install(|| crate::bench::run(&s, &opt))?;
    println!(
        "bench {} model {:?} threads {} lanes {}",
        s.name,
        s.contact.model,
        pool.current_num_threads(),
        lanes.lanes()
    );
    println!("{report}");
    Ok(())
}

fn print_check(s: &Scenario) {
    let d = Derived::new(s);
    println!("scenario {}: valid", s.name);
    let shear_rate = crate::scenarios::family(s.kind).scales(s, &d).shear_rate;
    for (name, value) in d.table(shear_rate) {
        println!("  {name:32} {value:.6e}");
    }
    let m = s.material.density * std::f64::consts::PI / 6.0 * s.material.diameter.powi(3);
    println!("  {:32} {:.6e}", "flow_particle_mass_kg", m);
    match crate::scenarios::build(s) {
        Ok(setup) => {
            let sim = &setup.simulation;
            println!("  {:32} {}", "free_spheres", sim.n_dynamic());
            println!(
                "  {:32} {}",
                "wall_spheres",
                sim.bodies.len() - sim.n_dynamic()
            );
            println!("  {:32} {:?}", "species_counts", setup.species_counts);
            println!("  {:32} {}", "intruders", sim.intruders.len());
        }
        Err(e) => println!("  setup failed: {e}"),
    }
}
