//! Library API for scripted runs: build a scenario, step it, record frames,
//! read diagnostics. The `granular` CLI is a thin layer over this.

use crate::checkpoint::{self, CheckpointError};
use crate::config::{Derived, Scenario};
use crate::diagnostics::{
    Diagnostics, DiagnosticsContext, FrameReport, NormalisedProfiles, RunReport, zone_profiles,
};
use crate::engine::boundary::WallSide;
use crate::engine::particles::species;
use crate::engine::{Instability, SetupError, Simulation, build};
use crate::record::layout::{self, scalar};
use crate::record::{CellBounds, RecordError, Recorder, RecorderOptions, UpAxis};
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
        writeln!(
            f,
            "particle-steps / s   {:.4e}",
            self.particle_steps_per_second
        )?;
        writeln!(f, "largest overlap / d  {:.5}", self.peak_overlap_d)?;
        write!(f, "neighbour rebuilds   {}", self.neighbour_rebuilds)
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
}

/// A scenario being run, with its optional recording.
pub struct Runner {
    pub scenario: Scenario,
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
        // The file first: a bad --out fails before the packing, not after.
        let mut recorder = match out {
            Some(path) => Some(open_recorder(&scenario, path, 0)?),
            None => None,
        };
        let setup = match build(&scenario) {
            Ok(setup) => setup,
            Err(e) => {
                if let (Some(rec), Some(path)) = (recorder.take(), out) {
                    drop(rec);
                    let _ = std::fs::remove_file(path);
                }
                return Err(e.into());
            }
        };
        let derived = setup.derived;
        let (steps_per_frame, steps_per_points) = cadence(&scenario, &derived);
        if let Some(rec) = &mut recorder {
            let sim = &setup.simulation;
            log_statics(
                rec,
                &scenario,
                &derived,
                sim,
                (steps_per_frame, steps_per_points),
            )?;
            rec.log_text(
                "INFO",
                &format!(
                    "start: {} free spheres, {} wall spheres, dt = {:.3e} s, shear rate = {:.3} 1/s, packing {} steps (residual overlap {:.2e} d)",
                    sim.n_dynamic(),
                    sim.bodies.len() - sim.n_dynamic(),
                    derived.dt,
                    derived.shear_rate,
                    setup.packing.steps,
                    setup.packing.residual_overlap_d
                ),
            )?;
        }
        let diagnostics = Diagnostics::new(
            DiagnosticsContext::new(&scenario, &derived, &setup.simulation),
            &setup.simulation,
        );
        let mut runner = Self::assemble(
            scenario,
            derived,
            setup.simulation,
            recorder,
            diagnostics,
            options,
            (steps_per_frame, steps_per_points),
        );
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
        let recorder = match out {
            Some(out) => {
                let mut rec = open_recorder(&scenario, out, sim.step.max(1))?;
                log_statics(
                    &mut rec,
                    &scenario,
                    &derived,
                    &sim,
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
        Ok(Self::assemble(
            scenario,
            derived,
            sim,
            recorder,
            state.diagnostics,
            options,
            (steps_per_frame, steps_per_points),
        ))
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
        let start = Instant::now();
        let result = self.sim.step();
        self.wall_time += start.elapsed().as_secs_f64();
        self.steps_run += 1;
        if let Err(e) = result {
            self.log_stop("ERROR", &e.to_string());
            return Err(e.into());
        }
        if self.sim.step.is_multiple_of(self.steps_per_frame) {
            self.record_frame()?;
        }
        Ok(())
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

    /// [`Self::run_for`] by a step count.
    pub fn run_steps(
        &mut self,
        steps: u64,
        mut on_frame: impl FnMut(&Simulation),
    ) -> Result<RunSummary, RunError> {
        let checkpoint = self.options.checkpoint_every.as_ref().map(|(every, path)| {
            (
                ((every / self.derived.dt).round() as u64).max(1),
                path.clone(),
            )
        });
        for _ in 0..steps {
            self.step()?;
            if self.sim.step.is_multiple_of(self.steps_per_frame) {
                on_frame(&self.sim);
            }
            if let Some((every, path)) = &checkpoint
                && self.sim.step.is_multiple_of(*every)
            {
                self.save_checkpoint(path)?;
            }
            if self
                .options
                .stop
                .as_ref()
                .is_some_and(|f| f.load(Ordering::Relaxed))
            {
                let summary = self.summary();
                self.log_stop(
                    "WARN",
                    &format!(
                        "interrupted at step {} (t = {:.4} s) of {} requested",
                        summary.steps, summary.sim_time, steps
                    ),
                );
                return Err(RunError::Interrupted(Box::new(summary)));
            }
        }
        let summary = self.summary();
        let text = self.summary_text(&summary);
        if let Some(rec) = &mut self.recorder {
            rec.set_time(self.sim.step, self.sim.time)?;
            rec.log_text("INFO", &format!("end:\n{text}"))?;
            rec.flush()?;
        }
        Ok(summary)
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
            peak_overlap_d: self.sim.peak_overlap / self.sim.diameter,
            neighbour_rebuilds: self.sim.neighbours.rebuilds,
        }
    }

    /// Mean x-velocity / U of the lower and upper halves of the gap.
    pub fn half_gap_velocities(&self) -> (f64, f64) {
        let p = self.velocity_profile(2);
        (p[0], p[1])
    }

    /// Mass-weighted mean x-velocity / U in `zones` equal y-zones of the gap.
    fn velocity_profile(&self, zones: usize) -> Vec<f64> {
        let h = self.derived.lengths[1];
        let p = zone_profiles(&self.sim, zones, 0.0, h);
        let u =
            0.5 * (self.scenario.walls.upper_velocity - self.scenario.walls.lower_velocity).abs();
        let u = if u > 0.0 { u } else { 1.0 };
        p.mean_velocity_x.iter().map(|v| v / u).collect()
    }

    /// End-of-run report (long-term profiles, headline numbers).
    pub fn report(&self) -> RunReport {
        self.diagnostics.report(&self.scenario, &self.sim)
    }

    fn record_frame(&mut self) -> Result<(), RunError> {
        let frame = self.diagnostics.observe(&self.sim);
        if self.recorder.is_none() {
            self.last_frame = Some(frame);
            return Ok(());
        }
        let points_frame = self.sim.step.is_multiple_of(self.steps_per_points);
        let (lower_half, upper_half) = self.half_gap_velocities();
        let performance = (!self.options.reproducible && self.steps_run > self.last_frame_clock.0)
            .then(|| {
                let steps = (self.steps_run - self.last_frame_clock.0) as f64;
                let wall = self.wall_time - self.last_frame_clock.1;
                (wall > 0.0).then(|| self.sim.bodies.len() as f64 * steps / wall)
            })
            .flatten();
        self.last_frame_clock = (self.steps_run, self.wall_time);
        let long_term = self.diagnostics.long_term_profiles();
        let long_term_species = self.diagnostics.long_term_species();

        let Some(rec) = &mut self.recorder else {
            return Ok(());
        };
        let sim = &self.sim;
        let b = &sim.bodies;
        rec.set_time(sim.step, sim.time)?;
        let f = |v: &crate::engine::Vec3| [v.x as f32, v.y as f32, v.z as f32];
        let centres: Vec<[f64; 3]> = sim
            .intruders
            .iter()
            .map(|&i| [b.position[i].x, b.position[i].y, b.position[i].z])
            .collect();
        if !centres.is_empty() {
            rec.track_intruders(&centres)?;
            let forces: Vec<[f64; 3]> = frame
                .intruders
                .iter()
                .map(|i| {
                    [
                        i.sample.net_force.x,
                        i.sample.net_force.y,
                        i.sample.net_force.z,
                    ]
                })
                .collect();
            rec.log_intruder_forces(&centres, &forces)?;
        }
        if points_frame {
            let n = sim.n_dynamic();
            let pos: Vec<[f32; 3]> = b.position[..n].iter().map(f).collect();
            let radii: Vec<f32> = b.radius[..n].iter().map(|r| *r as f32).collect();
            rec.log_particles(&pos, &radii, &b.species[..n])?;
            for wall in &sim.walls {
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
            if !centres.is_empty() {
                rec.log_intruder_path()?;
            }
        }

        rec.log_scalar(scalar::ENERGY_KINETIC.path, frame.energies.kinetic)?;
        rec.log_scalar(scalar::ENERGY_ROTATIONAL.path, frame.energies.rotational)?;
        rec.log_scalar(scalar::TEMPERATURE_MEAN.path, frame.mean_temperature)?;
        if let Some(i) = frame.intruders.first() {
            rec.log_scalar(scalar::INTRUDER_Y.path, i.sample.position.y)?;
            if !sim.walls.is_empty() {
                rec.log_scalar(scalar::INTRUDER_Y_STAR.path, i.y_star)?;
            }
            rec.log_scalar(scalar::INTRUDER_V_Y.path, i.sample.velocity.y)?;
            rec.log_scalar(scalar::INTRUDER_F_Y.path, i.sample.net_force.y)?;
            rec.log_scalar(scalar::INTRUDER_CONTACTS.path, i.sample.contacts as f64)?;
        }
        for (wall, (normal, shear)) in sim.walls.iter().zip(&frame.walls_normalised) {
            let (n_path, s_path) = match wall.side {
                WallSide::Lower => (
                    scalar::WALL_NORMAL_STRESS_LOWER.path,
                    scalar::WALL_SHEAR_STRESS_LOWER.path,
                ),
                WallSide::Upper => (
                    scalar::WALL_NORMAL_STRESS_UPPER.path,
                    scalar::WALL_SHEAR_STRESS_UPPER.path,
                ),
            };
            rec.log_scalar(n_path, *normal)?;
            rec.log_scalar(s_path, *shear)?;
        }
        if sim.walls.len() == 2 {
            rec.log_scalar(scalar::WALL_SLIP_LOWER.path, frame.slip_lower)?;
            rec.log_scalar(scalar::WALL_SLIP_UPPER.path, frame.slip_upper)?;
        }
        rec.log_scalar(
            scalar::OVERLAP_MAX_OVER_D.path,
            sim.last_max_overlap / sim.diameter,
        )?;
        rec.log_scalar(
            scalar::NEIGHBOUR_REBUILDS.path,
            sim.neighbours.rebuilds as f64,
        )?;
        rec.log_scalar(scalar::VELOCITY_LOWER_HALF.path, lower_half)?;
        rec.log_scalar(scalar::VELOCITY_UPPER_HALF.path, upper_half)?;
        if let Some(rate) = performance {
            rec.log_scalar(scalar::PARTICLE_STEPS_PER_SECOND.path, rate)?;
        }
        log_profiles(rec, "", &frame.normalised)?;
        if let Some(lt) = &long_term {
            log_profiles(rec, layout::PROFILES_LONG_TERM, lt)?;
        }
        for (name, p) in &frame.species {
            log_profiles(rec, name, p)?;
        }
        if long_term.is_some() {
            for (name, p) in &long_term_species {
                log_profiles(rec, &format!("{}/{name}", layout::PROFILES_LONG_TERM), p)?;
            }
        }
        if let Some(vy) = self.diagnostics.long_term_vy_of_x() {
            let lx_d = sim.domain.lengths.x / sim.diameter;
            rec.log_histogram(layout::SECONDARY_VY_OF_X, &vy, (0.0, lx_d))?;
        }
        if let Some(stats) = self.diagnostics.intruder_stats.first() {
            rec.log_histogram(
                layout::HISTOGRAM_COLLISION_ANGLE,
                &stats.angle_histogram,
                (0.0, 360.0),
            )?;
            let (up, low) = stats.contacts_per_frame();
            rec.log_histogram(layout::HISTOGRAM_CONTACTS_UPPER, &up, (0.0, 1.0))?;
            rec.log_histogram(layout::HISTOGRAM_CONTACTS_LOWER, &low, (0.0, 1.0))?;
        }
        self.last_frame = Some(frame);
        Ok(())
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

/// Creates the recording of `scenario` at `path`; `segment` as in [`RecorderOptions::segment`].
fn open_recorder(scenario: &Scenario, path: &Path, segment: u64) -> Result<Recorder, RecordError> {
    let mut opts = RecorderOptions::new(recording_id(scenario));
    opts.up = if scenario.walls.floor {
        UpAxis::Z
    } else {
        UpAxis::Y
    };
    opts.segment = segment;
    Recorder::create_with(path, opts)
}

/// Logs the static entities: scenario, derived table, cell, floor, zones.
fn log_statics(
    rec: &mut Recorder,
    scenario: &Scenario,
    derived: &Derived,
    sim: &Simulation,
    (steps_per_frame, steps_per_points): (u64, u64),
) -> Result<(), RecordError> {
    let mut table = derived.table();
    table.push(("free_spheres", sim.n_dynamic() as f64));
    table.push(("wall_spheres", (sim.bodies.len() - sim.n_dynamic()) as f64));
    table.push(("steps_per_frame", steps_per_frame as f64));
    table.push(("steps_per_points_frame", steps_per_points as f64));
    let ctx = DiagnosticsContext::new(scenario, derived, sim);
    table.push(("velocity_scale_m_per_s", ctx.velocity_scale));
    table.push(("force_scale_n", ctx.force_scale()));
    rec.log_scenario(&scenario.to_toml_string(), &table)?;
    let lo = sim.domain.lo;
    let hi = sim.domain.lo + sim.domain.lengths;
    rec.log_cell(
        CellBounds {
            lo: [lo.x, lo.y, lo.z],
            hi: [hi.x, hi.y, hi.z],
            periodic: sim.domain.periodic,
        },
        derived.diameter,
    )?;
    if let Some(z) = sim.floor_z {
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

/// The five SPEC §5 profiles under `/profiles/<prefix>/<quantity>`.
fn log_profiles(
    rec: &mut Recorder,
    prefix: &str,
    p: &NormalisedProfiles,
) -> Result<(), RecordError> {
    let path = |q: &str| {
        if prefix.is_empty() {
            q.to_string()
        } else {
            format!("{prefix}/{q}")
        }
    };
    rec.log_profile(&path(layout::profile::VELOCITY), &p.velocity)?;
    rec.log_profile(&path(layout::profile::TEMPERATURE), &p.temperature)?;
    rec.log_profile(&path(layout::profile::SOLIDS_FRACTION), &p.solids_fraction)?;
    rec.log_profile(&path(layout::profile::PYY_KINETIC), &p.pyy_kinetic)?;
    rec.log_profile(&path(layout::profile::PYY_COLLISIONAL), &p.pyy_collisional)
}
