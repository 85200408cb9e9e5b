//! Library API for scripted runs: build a scenario, step it, record frames,
//! read diagnostics. The `granular` CLI is a thin layer over this.

use crate::checkpoint::{self, CheckpointError};
use crate::config::{Derived, Scenario};
use crate::diagnostics::observers::gap_profiles::half_gap_velocity;
use crate::diagnostics::{Diagnostics, DiagnosticsContext, FrameReport, RunReport};
use crate::engine::boundary::WallSide;
use crate::engine::particles::species;
use crate::engine::{Instability, Simulation};
use crate::output_lock::{LockError, OutputLock};
use crate::record::layout::{self, scalar};
use crate::record::{CellBounds, LiveTarget, RecordError, Recorder, RecorderOptions, UpAxis};
use crate::scenarios::{self, ScenarioFamily, SetupError};
use crate::thread_tuner::{BLOCK_STEPS, ThreadTuner};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Why a run stopped early.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Setup(#[from] SetupError),
    #[error(transparent)]
    Unstable(#[from] Instability),
    #[error(transparent)]
    Record(#[from] RecordError),
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// Another run writes the same output.
    #[error(transparent)]
    Locked(#[from] LockError),
    /// The scenario is too large for `--max-particles` or the memory.
    #[error("scenario {name}: {message}")]
    TooLarge { name: String, message: String },
    /// Stopped on request (SIGINT/SIGTERM) at the end of a step.
    #[error("interrupted at step {} (t = {:.4} s)", .0.steps, .0.sim_time)]
    Interrupted(Box<RunSummary>),
}

/// End-of-run figures.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSummary {
    /// Free spheres.
    pub particles: usize,
    /// Wall spheres.
    pub wall_spheres: usize,
    pub steps: u64,
    /// Simulated time [s].
    pub sim_time: f64,
    /// Wall-clock time of the stepping [s].
    pub wall_time: f64,
    /// (free + wall spheres) x steps / wall time, as LAMMPS counts atoms.
    pub particle_steps_per_second: f64,
    /// Largest overlap / d reached.
    pub peak_overlap_d: f64,
    pub neighbour_rebuilds: u64,
    /// Worker threads of the run's pool (with a [`ThreadTuner`]: of most steps).
    pub threads: usize,
    /// How a [`ThreadTuner`] chose the threads, if one did.
    pub thread_choice: Option<String>,
    /// Why the run stopped before `run.duration` (`run.stop_when`), if it did.
    pub stop_reason: Option<String>,
}

impl std::fmt::Display for RunSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "particles            {} free + {} wall spheres",
            self.particles, self.wall_spheres
        )?;
        writeln!(
            f,
            "steps                {} ({:.4} s simulated)",
            self.steps, self.sim_time
        )?;
        writeln!(f, "wall time            {:.2} s", self.wall_time)?;
        match &self.thread_choice {
            Some(how) => writeln!(f, "threads              {} ({how})", self.threads)?,
            None => writeln!(f, "threads              {}", self.threads)?,
        }
        writeln!(
            f,
            "particle-steps / s   {:.4e}",
            self.particle_steps_per_second
        )?;
        writeln!(f, "largest overlap / d  {:.5}", self.peak_overlap_d)?;
        write!(f, "neighbour rebuilds   {}", self.neighbour_rebuilds)?;
        match &self.stop_reason {
            Some(why) => write!(f, "\nstopped              {why}"),
            None => Ok(()),
        }
    }
}

/// How a run records.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Leave wall-clock figures (the performance series, the wall time of the
    /// end summary) out of the recording, so identical runs give identical
    /// data (byte-identical but for rerun's footer, see
    /// [`crate::record::RecorderOptions::footer`]).
    pub reproducible: bool,
    /// Stop at the end of the step during which this becomes true.
    pub stop: Option<Arc<AtomicBool>>,
    /// Write a checkpoint to `.1` whenever the step count is a multiple of
    /// the steps in `.0` simulated seconds (see [`Runner::save_checkpoint`]).
    pub checkpoint_every: Option<(f64, PathBuf)>,
    /// Start from the developed flow of this checkpoint instead of a packing,
    /// inserting the scenario's intruders ([`crate::scenarios::spin_up`]).
    pub start_from: Option<PathBuf>,
    /// Also stream the recording live (`--spawn`, `--connect`).
    pub live: Option<LiveTarget>,
    /// Refuse a scenario estimated to have more spheres than this.
    pub max_particles: Option<u64>,
    /// Further outputs to hold locked while the run writes (summary, checkpoint).
    pub lock_also: Vec<PathBuf>,
}

/// A scenario being run, with its optional recording.
pub struct Runner {
    pub scenario: Scenario,
    /// The scenario's family (from `scenario.kind`).
    pub family: &'static dyn ScenarioFamily,
    pub derived: Derived,
    pub sim: Simulation,
    recorder: Option<Recorder>,
    /// Diagnostics of the run (SPEC §5), observed at every frame.
    pub diagnostics: Diagnostics,
    /// Diagnostics of the latest frame.
    pub last_frame: Option<FrameReport>,
    options: RunOptions,
    steps_per_frame: u64,
    steps_per_points: u64,
    wall_time: f64,
    steps_run: u64,
    /// (steps run, wall time) at the previous frame, for the performance series.
    last_frame_clock: (u64, f64),
    /// Set when `run.stop_when` has happened.
    stop_reason: Option<String>,
    /// Locks on the outputs, held while the run writes.
    _locks: Vec<OutputLock>,
    /// Chooses the threads of each block of steps, if set.
    tuner: Option<ThreadTuner>,
}

/// Recording id: name, seed and a hash of the resolved scenario, so the same
/// inputs give the same id and different ones never merge in the viewer.
pub fn recording_id(scenario: &Scenario) -> String {
    let hash = crate::record::fnv1a(scenario.to_toml_string().as_bytes());
    format!(
        "{}-seed{}-{:08x}",
        scenario.name, scenario.seed, hash as u32
    )
}

impl Runner {
    /// Builds and packs the scenario; opens the recording at `out` if given.
    pub fn new(scenario: Scenario, out: Option<&Path>) -> Result<Self, RunError> {
        Self::with_options(scenario, out, RunOptions::default())
    }

    /// [`Self::new`] with recording options.
    pub fn with_options(
        scenario: Scenario,
        out: Option<&Path>,
        options: RunOptions,
    ) -> Result<Self, RunError> {
        let derived_before = Derived::new(&scenario);
        crate::scenarios::size_guard::check(
            &scenario,
            &derived_before,
            options.max_particles,
            crate::scenarios::size_guard::available_memory(),
        )
        .map_err(|message| RunError::TooLarge {
            name: scenario.name.clone(),
            message,
        })?;
        // The locks and the file first: a bad or busy --out fails before the packing.
        let locks = lock_outputs(out, &options.lock_also)?;
        let mut recorder = open_recorder(&scenario, out, 0, &options)?;
        let family = scenarios::family(scenario.kind);
        let built = match &options.start_from {
            Some(path) => spun_up(&scenario, path),
            None => family.build(&scenario).map_err(RunError::from),
        };
        let setup = match built {
            Ok(setup) => setup,
            Err(e) => {
                if let Some(rec) = recorder.take() {
                    rec.discard();
                }
                return Err(e);
            }
        };
        let derived = setup.derived;
        let (steps_per_frame, steps_per_points) = cadence(&scenario, &derived);
        let diagnostics = new_diagnostics(&scenario, &derived, &setup.simulation);
        if let Some(rec) = &mut recorder {
            let sim = &setup.simulation;
            log_statics(
                rec,
                &scenario,
                &derived,
                sim,
                &diagnostics.ctx,
                (steps_per_frame, steps_per_points),
            )?;
            rec.log_text(
                "INFO",
                &format!(
                    "start: {} free spheres, {} wall spheres, dt = {:.3e} s, shear rate = {:.3} 1/s, packing {} steps (residual overlap {:.2e} d)",
                    sim.n_dynamic(),
                    sim.bodies.len() - sim.n_dynamic(),
                    derived.dt,
                    diagnostics.ctx.shear_rate,
                    setup.packing.steps,
                    setup.packing.residual_overlap_d
                ),
            )?;
        }
        let mut runner = Self::assemble(
            scenario,
            derived,
            setup.simulation,
            recorder,
            diagnostics,
            options,
            (steps_per_frame, steps_per_points),
        );
        runner._locks = locks;
        runner.record_frame()?;
        Ok(runner)
    }

    /// A runner from its parts, with fresh wall-clock counters.
    fn assemble(
        scenario: Scenario,
        derived: Derived,
        sim: Simulation,
        recorder: Option<Recorder>,
        diagnostics: Diagnostics,
        options: RunOptions,
        (steps_per_frame, steps_per_points): (u64, u64),
    ) -> Self {
        Self {
            family: scenarios::family(scenario.kind),
            scenario,
            derived,
            sim,
            recorder,
            diagnostics,
            last_frame: None,
            options,
            steps_per_frame,
            steps_per_points,
            wall_time: 0.0,
            steps_run: 0,
            last_frame_clock: (0, 0.0),
            stop_reason: None,
            _locks: Vec::new(),
            tuner: None,
        }
    }

    /// Writes a checkpoint of the complete state to `path` (atomically).
    pub fn save_checkpoint(&self, path: &Path) -> Result<(), CheckpointError> {
        let trails = self.recorder.as_ref().map_or(&[][..], Recorder::trails);
        checkpoint::save(
            path,
            &self.scenario.to_toml_string(),
            &self.sim,
            &self.diagnostics,
            trails,
        )
    }

    /// Writes only the simulation (fresh diagnostics, no trails): a spun-up
    /// state for `granular run --from`, a fraction of a full checkpoint's size.
    pub fn save_spin_up(&self, path: &Path) -> Result<(), CheckpointError> {
        let fresh = new_diagnostics(&self.scenario, &self.derived, &self.sim);
        checkpoint::save(
            path,
            &self.scenario.to_toml_string(),
            &self.sim,
            &fresh,
            &[],
        )
    }

    /// Continues a run from the checkpoint at `path` without re-packing; opens
    /// a recording at `out` with the same recording id as the original run
    /// (the viewer merges both files) whose timelines continue from the
    /// checkpoint's step. No frame is logged at the resume time itself (the
    /// original recording has it); the static entities are logged again.
    pub fn resume(path: &Path, out: Option<&Path>, options: RunOptions) -> Result<Self, RunError> {
        let state = checkpoint::load(path)?;
        let scenario =
            Scenario::from_toml_str(&state.scenario_toml, &path.display().to_string(), &[])
                .map_err(|e| CheckpointError::Scenario {
                    path: path.to_owned(),
                    message: e.to_string(),
                })?;
        let derived = Derived::new(&scenario);
        let sim = state.sim;
        sim.check_consistency()
            .map_err(|message| CheckpointError::Decode {
                path: path.to_owned(),
                message,
            })?;
        let (steps_per_frame, steps_per_points) = cadence(&scenario, &derived);
        let locks = lock_outputs(out, &options.lock_also)?;
        let recorder = match open_recorder(&scenario, out, sim.step.max(1), &options)? {
            Some(mut rec) => {
                log_statics(
                    &mut rec,
                    &scenario,
                    &derived,
                    &sim,
                    &state.diagnostics.ctx,
                    (steps_per_frame, steps_per_points),
                )?;
                rec.set_time(sim.step, sim.time)?;
                rec.restore_trails(state.trails);
                rec.log_text(
                    "INFO",
                    &format!(
                        "resumed from checkpoint {} at step {} (t = {:.4} s)",
                        path.display(),
                        sim.step,
                        sim.time
                    ),
                )?;
                Some(rec)
            }
            None => None,
        };
        let mut runner = Self::assemble(
            scenario,
            derived,
            sim,
            recorder,
            state.diagnostics,
            options,
            (steps_per_frame, steps_per_points),
        );
        runner._locks = locks;
        Ok(runner)
    }

    /// Steps from the current one to the end of the scenario's `run.duration`.
    pub fn remaining_steps(&self) -> u64 {
        let end = (self.scenario.run.duration / self.derived.dt).round() as u64;
        end.saturating_sub(self.sim.step)
    }

    /// Steps between recorded frames, and between recorded particle points.
    pub fn cadence(&self) -> (u64, u64) {
        (self.steps_per_frame, self.steps_per_points)
    }

    /// One time step; records a frame when one is due. An instability is
    /// logged to `/log` and flushed before it is returned.
    pub fn step(&mut self) -> Result<(), RunError> {
        self.step_recording(false)
    }

    /// Steps between checkpoints (`RunOptions::checkpoint_every`).
    fn checkpoint_steps(&self) -> Option<u64> {
        let every = self.options.checkpoint_every.as_ref()?.0;
        Some(((every / self.derived.dt).round() as u64).max(1))
    }

    /// [`Self::step`], with the contact records when a frame or a
    /// checkpoint follows it, or `always` (the run stops after it); the
    /// other steps skip them (no one reads them).
    fn step_recording(&mut self, always: bool) -> Result<(), RunError> {
        let next = self.sim.step + 1;
        let records = always
            || self.diagnostics.reads_contacts_every_step()
            || next.is_multiple_of(self.steps_per_frame)
            || self
                .checkpoint_steps()
                .is_some_and(|e| next.is_multiple_of(e));
        let start = Instant::now();
        self.family.before_step(&mut self.sim);
        let result = self.sim.step_with_records(records);
        self.family.after_step(&mut self.sim);
        self.wall_time += start.elapsed().as_secs_f64();
        self.steps_run += 1;
        if let Err(e) = result {
            self.log_stop("ERROR", &e.to_string());
            return Err(e.into());
        }
        self.diagnostics.after_step(&self.sim);
        if self.sim.step.is_multiple_of(self.steps_per_frame) {
            self.record_frame()?;
            if self.stop_reason.is_none() {
                self.stop_reason = self.family.stop_reason(&self.scenario, &self.diagnostics);
            }
        }
        Ok(())
    }

    /// Why the run stopped early (`run.stop_when`), once it has happened.
    pub fn stop_reason(&self) -> Option<&str> {
        self.stop_reason.as_deref()
    }

    /// Runs `duration` simulated seconds; `on_frame(sim)` is called after each
    /// frame. Stops early, with [`RunError::Interrupted`], when the stop flag
    /// of [`RunOptions`] is raised.
    pub fn run_for(
        &mut self,
        duration: f64,
        on_frame: impl FnMut(&Simulation),
    ) -> Result<RunSummary, RunError> {
        let steps = (duration / self.derived.dt).round() as u64;
        self.run_steps(steps, on_frame)
    }

    /// [`Self::run_for`] by a step count. With a [`ThreadTuner`] (see
    /// [`Self::set_thread_tuner`]) the steps go to its pools in blocks.
    pub fn run_steps(
        &mut self,
        steps: u64,
        mut on_frame: impl FnMut(&Simulation),
    ) -> Result<RunSummary, RunError> {
        let checkpoint = self.options.checkpoint_every.as_ref().map(|(_, path)| {
            let every = self.checkpoint_steps().unwrap_or(1);
            (every, path.clone())
        });
        let mut tuner = self.tuner.take();
        let mut left = steps;
        let mut result = Ok(true);
        while left > 0 && matches!(result, Ok(true)) {
            let n = left.min(BLOCK_STEPS);
            let mut block = || {
                let stepping_s = self.wall_time;
                let last = left == n;
                let result = self.step_block((n, last), steps, &mut on_frame, checkpoint.as_ref());
                (result, self.wall_time - stepping_s)
            };
            result = match &mut tuner {
                Some(t) => t.run_block(n, block),
                None => block().0,
            };
            left -= n;
        }
        self.tuner = tuner;
        result?;
        let summary = self.summary();
        let text = self.summary_text(&summary);
        if let Some(rec) = &mut self.recorder {
            rec.set_time(self.sim.step, self.sim.time)?;
            rec.log_text("INFO", &format!("end:\n{text}"))?;
            rec.flush()?;
        }
        Ok(summary)
    }

    /// Up to `n` steps of a run of `requested` (`last`: the run's last
    /// block), each followed by its frame, checkpoint and stop checks; false
    /// once the run stops early. The stop flag is read before a step, which
    /// then writes its contact records for the checkpoint saved on a stop.
    fn step_block(
        &mut self,
        (n, last): (u64, bool),
        requested: u64,
        on_frame: &mut impl FnMut(&Simulation),
        checkpoint: Option<&(u64, std::path::PathBuf)>,
    ) -> Result<bool, RunError> {
        for k in 0..n {
            let stopping = self
                .options
                .stop
                .as_ref()
                .is_some_and(|f| f.load(Ordering::Relaxed));
            self.step_recording(stopping || (last && k + 1 == n))?;
            if self.sim.step.is_multiple_of(self.steps_per_frame) {
                on_frame(&self.sim);
            }
            if let Some((every, path)) = checkpoint
                && self.sim.step.is_multiple_of(*every)
            {
                self.save_checkpoint(path)?;
            }
            if stopping {
                let summary = self.summary();
                self.log_stop(
                    "WARN",
                    &format!(
                        "interrupted at step {} (t = {:.4} s) of {} requested",
                        summary.steps, summary.sim_time, requested
                    ),
                );
                return Err(RunError::Interrupted(Box::new(summary)));
            }
            if self.stop_reason.is_some() {
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// Chooses the threads while the run goes (`granular run` without `--threads`).
    pub fn set_thread_tuner(&mut self, tuner: ThreadTuner) {
        self.tuner = Some(tuner);
    }

    /// Closes the recording (buffered data, blueprint, footer); also done on drop.
    pub fn finish(&mut self) -> Result<(), RunError> {
        match self.recorder.take() {
            Some(rec) => Ok(rec.finish()?),
            None => Ok(()),
        }
    }

    /// Logs why the run stops and the summary so far, then flushes; errors
    /// are ignored since the run is failing anyway.
    fn log_stop(&mut self, level: &str, why: &str) {
        let summary = self.summary();
        let text = self.summary_text(&summary);
        if let Some(rec) = &mut self.recorder {
            let _ = rec.set_time(self.sim.step, self.sim.time);
            let _ = rec.log_text(level, why);
            let _ = rec.log_text("INFO", &format!("stopped:\n{text}"));
            let _ = rec.flush();
        }
    }

    /// The summary as the recording shows it (without wall-clock figures when reproducible).
    fn summary_text(&self, summary: &RunSummary) -> String {
        if self.options.reproducible {
            format!(
                "steps {} ({:.4} s simulated), largest overlap / d {:.5}, neighbour rebuilds {}",
                summary.steps, summary.sim_time, summary.peak_overlap_d, summary.neighbour_rebuilds
            )
        } else {
            summary.to_string()
        }
    }

    /// Figures so far.
    pub fn summary(&self) -> RunSummary {
        let all = self.sim.bodies.len();
        RunSummary {
            particles: self.sim.n_dynamic(),
            wall_spheres: all - self.sim.n_dynamic(),
            steps: self.sim.step,
            sim_time: self.sim.time,
            wall_time: self.wall_time,
            particle_steps_per_second: if self.wall_time > 0.0 {
                (all as f64) * self.steps_run as f64 / self.wall_time
            } else {
                0.0
            },
            peak_overlap_d: self.sim.peak_overlap / self.sim.params.diameter,
            neighbour_rebuilds: self.sim.neighbours.rebuilds,
            threads: self
                .tuner
                .as_ref()
                .map_or_else(rayon::current_num_threads, ThreadTuner::threads),
            thread_choice: self.tuner.as_ref().map(ThreadTuner::describe),
            stop_reason: self.stop_reason.clone(),
        }
    }

    /// Mean x-velocity / U of the lower and upper halves of the gap.
    pub fn half_gap_velocities(&self) -> (f64, f64) {
        half_gap_velocity(&self.sim, &self.diagnostics.ctx)
    }

    /// End-of-run report (long-term profiles, headline numbers).
    pub fn report(&self) -> RunReport {
        let mut report = self.diagnostics.report(&self.scenario, &self.sim);
        report.stop_reason = self.stop_reason.clone();
        report
    }

    /// Diagnoses a frame and records it: the points (at points cadence),
    /// every observer's part, and the run's health series.
    fn record_frame(&mut self) -> Result<(), RunError> {
        let frame = self.diagnostics.observe(&self.sim);
        let performance = self.frame_performance();
        if let Some(rec) = &mut self.recorder {
            let sim = &self.sim;
            rec.set_time(sim.step, sim.time)?;
            if sim.step.is_multiple_of(self.steps_per_points) {
                log_points(rec, sim)?;
            }
            self.diagnostics.log(&frame, rec)?;
            log_health(rec, sim, performance)?;
        }
        self.last_frame = Some(frame);
        Ok(())
    }

    /// Particle-steps per wall-clock second since the last frame (None when
    /// reproducible or no step ran).
    fn frame_performance(&mut self) -> Option<f64> {
        let performance = (!self.options.reproducible && self.steps_run > self.last_frame_clock.0)
            .then(|| {
                let steps = (self.steps_run - self.last_frame_clock.0) as f64;
                let wall = self.wall_time - self.last_frame_clock.1;
                (wall > 0.0).then(|| self.sim.bodies.len() as f64 * steps / wall)
            })
            .flatten();
        self.last_frame_clock = (self.steps_run, self.wall_time);
        performance
    }
}

/// `scenario` started from the spun-up state in the checkpoint at `path`.
fn spun_up(scenario: &Scenario, path: &Path) -> Result<scenarios::Setup, RunError> {
    let state = checkpoint::load(path)?;
    let base = Scenario::from_toml_str(&state.scenario_toml, &path.display().to_string(), &[])
        .map_err(|e| CheckpointError::Scenario {
            path: path.to_owned(),
            message: e.to_string(),
        })?;
    let where_from = path.display().to_string();
    Ok(scenarios::spin_up::start_from(
        scenario,
        &base,
        state.sim,
        &where_from,
    )?)
}

/// The diagnostics of the scenario's family plan.
fn new_diagnostics(scenario: &Scenario, derived: &Derived, sim: &Simulation) -> Diagnostics {
    let family = scenarios::family(scenario.kind);
    let scales = family.scales(scenario, derived);
    let ctx = DiagnosticsContext::new(scenario, derived, sim, scales);
    Diagnostics::new(ctx, &family.plan(), sim).with_coarse_grain(scenario, derived)
}

/// Free spheres, wall spheres and the intruder paths.
fn log_points(rec: &mut Recorder, sim: &Simulation) -> Result<(), RecordError> {
    let b = &sim.bodies;
    let f = |v: &crate::engine::Vec3| [v.x as f32, v.y as f32, v.z as f32];
    let n = sim.n_dynamic();
    let pos: Vec<[f32; 3]> = b.position[..n].iter().map(f).collect();
    let radii: Vec<f32> = b.radius[..n].iter().map(|r| *r as f32).collect();
    rec.log_particles(&pos, &radii, &b.species[..n])?;
    for wall in &sim.boundaries.walls {
        let name = match wall.side {
            WallSide::Lower => layout::WALL_LOWER,
            WallSide::Upper => layout::WALL_UPPER,
        };
        let r = wall.spheres.clone();
        let pos: Vec<[f32; 3]> = b.position[r.clone()].iter().map(f).collect();
        let radii: Vec<f32> = b.radius[r.clone()].iter().map(|r| *r as f32).collect();
        let ids = vec![species::WALL; r.len()];
        rec.log_spheres(name, &pos, &radii, &ids)?;
    }
    if !sim.intruders.is_empty() {
        rec.log_intruder_path()?;
    }
    Ok(())
}

/// Largest overlap, neighbour rebuilds and (unless reproducible) the speed.
fn log_health(
    rec: &mut Recorder,
    sim: &Simulation,
    performance: Option<f64>,
) -> Result<(), RecordError> {
    rec.log_scalar(
        scalar::OVERLAP_MAX_OVER_D.path,
        sim.last_max_overlap / sim.params.diameter,
    )?;
    rec.log_scalar(
        scalar::NEIGHBOUR_REBUILDS.path,
        sim.neighbours.rebuilds as f64,
    )?;
    match performance {
        Some(rate) => rec.log_scalar(scalar::PARTICLE_STEPS_PER_SECOND.path, rate),
        None => Ok(()),
    }
}

/// Steps between frames and between points frames.
fn cadence(scenario: &Scenario, derived: &Derived) -> (u64, u64) {
    let steps_per_frame = ((scenario.run.frame_interval / derived.dt).round() as u64).max(1);
    // Points frames are every k-th frame, k = points_interval / frame_interval.
    let frames_per_points = if scenario.run.points_interval > 0.0 {
        ((scenario.run.points_interval / scenario.run.frame_interval).round() as u64).max(1)
    } else {
        1
    };
    (steps_per_frame, steps_per_frame * frames_per_points)
}

/// Locks the recording `out` and the `also` outputs (see [`OutputLock`]).
fn lock_outputs(out: Option<&Path>, also: &[PathBuf]) -> Result<Vec<OutputLock>, LockError> {
    out.into_iter()
        .chain(also.iter().map(PathBuf::as_path))
        .map(OutputLock::acquire)
        .collect()
}

/// Creates the recording of `scenario` at `path` and/or the live stream of
/// `run` (none if neither); `segment` as in [`RecorderOptions::segment`].
fn open_recorder(
    scenario: &Scenario,
    path: Option<&Path>,
    segment: u64,
    run: &RunOptions,
) -> Result<Option<Recorder>, RecordError> {
    if path.is_none() && run.live.is_none() {
        return Ok(None);
    }
    let mut opts = RecorderOptions::new(recording_id(scenario));
    opts.up = match scenarios::family(scenario.kind).plan().up_axis {
        2 => UpAxis::Z,
        _ => UpAxis::Y,
    };
    opts.segment = segment;
    opts.live = run.live.clone();
    if run.reproducible {
        opts.flush_every = None;
    }
    Recorder::open(path, opts).map(Some)
}

/// Logs the static entities: scenario, derived table, cell, floor, zones.
fn log_statics(
    rec: &mut Recorder,
    scenario: &Scenario,
    derived: &Derived,
    sim: &Simulation,
    ctx: &DiagnosticsContext,
    (steps_per_frame, steps_per_points): (u64, u64),
) -> Result<(), RecordError> {
    let mut table = derived.table(ctx.shear_rate);
    table.push(("free_spheres", sim.n_dynamic() as f64));
    table.push(("wall_spheres", (sim.bodies.len() - sim.n_dynamic()) as f64));
    table.push(("steps_per_frame", steps_per_frame as f64));
    table.push(("steps_per_points_frame", steps_per_points as f64));
    table.push(("velocity_scale_m_per_s", ctx.velocity_scale));
    table.push(("force_scale_n", ctx.force_scale()));
    rec.log_scenario(&scenario.to_toml_string(), &table)?;
    let lo = sim.boundaries.domain.lo;
    let hi = sim.boundaries.domain.lo + sim.boundaries.domain.lengths;
    rec.log_cell(
        CellBounds {
            lo: [lo.x, lo.y, lo.z],
            hi: [hi.x, hi.y, hi.z],
            periodic: sim.boundaries.domain.periodic,
        },
        derived.diameter,
    )?;
    if let Some(z) = sim.boundaries.floor_z() {
        rec.log_floor(z)?;
    }
    let h = derived.lengths[1];
    let zones = scenario.run.zones.max(1);
    rec.set_zones(
        &(0..=zones)
            .map(|k| h * k as f64 / zones as f64)
            .collect::<Vec<_>>(),
    );
    Ok(())
}
