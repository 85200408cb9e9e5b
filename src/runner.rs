//! Library API for scripted runs: build a scenario, step it, record frames,
//! read diagnostics. The `granular` CLI is a thin layer over this.

use crate::config::{Derived, Scenario};
use crate::diagnostics::{Diagnostics, DiagnosticsContext, FrameReport, RunReport, zone_profiles};
use crate::engine::particles::species;
use crate::engine::{Instability, SetupError, Simulation, build};
use crate::record::{RecordError, Recorder};
use std::path::Path;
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

/// A scenario being run, with its optional recording.
pub struct Runner {
    pub scenario: Scenario,
    pub derived: Derived,
    pub sim: Simulation,
    recorder: Option<Recorder>,
    pub diagnostics: Diagnostics,
    /// Diagnostics of the latest frame.
    pub last_frame: Option<FrameReport>,
    steps_per_frame: u64,
    steps_per_points: u64,
    wall_time: f64,
    steps_run: u64,
}

impl Runner {
    /// Builds and packs the scenario; opens the recording at `out` if given.
    pub fn new(scenario: Scenario, out: Option<&Path>) -> Result<Self, RunError> {
        let setup = build(&scenario)?;
        let derived = setup.derived;
        let steps_per_frame = ((scenario.run.frame_interval / derived.dt).round() as u64).max(1);
        let steps_per_points = if scenario.run.points_interval > 0.0 {
            ((scenario.run.points_interval / derived.dt).round() as u64).max(1)
        } else {
            steps_per_frame
        };
        let recorder = match out {
            Some(path) => {
                let rec =
                    Recorder::create(path, &format!("{}-seed{}", scenario.name, scenario.seed))?;
                rec.log_scenario(&scenario.to_toml_string(), &derived.table())?;
                let sim = &setup.simulation;
                let lo = sim.domain.lo;
                let hi = sim.domain.lo + sim.domain.lengths;
                rec.log_cell([lo.x, lo.y, lo.z], [hi.x, hi.y, hi.z])?;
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
                Some(rec)
            }
            None => None,
        };
        let diagnostics = Diagnostics::new(
            DiagnosticsContext::new(&scenario, &derived, &setup.simulation),
            &setup.simulation,
        );
        let mut runner = Self {
            scenario,
            derived,
            sim: setup.simulation,
            recorder,
            diagnostics,
            last_frame: None,
            steps_per_frame,
            steps_per_points,
            wall_time: 0.0,
            steps_run: 0,
        };
        runner.record_frame()?;
        Ok(runner)
    }

    /// One time step; records a frame when one is due.
    pub fn step(&mut self) -> Result<(), RunError> {
        let start = Instant::now();
        let result = self.sim.step();
        self.wall_time += start.elapsed().as_secs_f64();
        self.steps_run += 1;
        if let Err(e) = result {
            if let Some(rec) = &self.recorder {
                let _ = rec.log_text("ERROR", &e.to_string());
                let _ = rec.flush();
            }
            return Err(e.into());
        }
        if self.sim.step.is_multiple_of(self.steps_per_frame) {
            self.record_frame()?;
        }
        Ok(())
    }

    /// Runs `duration` simulated seconds; `on_frame(sim_time)` is called after each frame.
    pub fn run_for(
        &mut self,
        duration: f64,
        mut on_frame: impl FnMut(&Simulation),
    ) -> Result<RunSummary, RunError> {
        let steps = (duration / self.derived.dt).round() as u64;
        for _ in 0..steps {
            self.step()?;
            if self.sim.step.is_multiple_of(self.steps_per_frame) {
                on_frame(&self.sim);
            }
        }
        let summary = self.summary();
        if let Some(rec) = &self.recorder {
            rec.log_text("INFO", &format!("end:\n{summary}"))?;
            rec.flush()?;
        }
        Ok(summary)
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
        let h = self.derived.lengths[1];
        let p = zone_profiles(&self.sim, 2, 0.0, h);
        let u =
            0.5 * (self.scenario.walls.upper_velocity - self.scenario.walls.lower_velocity).abs();
        let u = if u > 0.0 { u } else { 1.0 };
        (p.mean_velocity_x[0] / u, p.mean_velocity_x[1] / u)
    }

    /// End-of-run report (long-term profiles, headline numbers).
    pub fn report(&self) -> RunReport {
        self.diagnostics.report(&self.scenario, &self.sim)
    }

    fn record_frame(&mut self) -> Result<(), RunError> {
        self.last_frame = Some(self.diagnostics.observe(&self.sim));
        let Some(rec) = &self.recorder else {
            return Ok(());
        };
        let sim = &self.sim;
        rec.set_time(sim.step, sim.time);
        let f = |v: &crate::engine::Vec3| [v.x as f32, v.y as f32, v.z as f32];
        if sim.step.is_multiple_of(self.steps_per_points) {
            let n = sim.n_dynamic();
            let b = &sim.bodies;
            let pos: Vec<[f32; 3]> = b.position[..n].iter().map(f).collect();
            let radii: Vec<f32> = b.radius[..n].iter().map(|r| *r as f32).collect();
            rec.log_spheres("/world/particles", &pos, &radii, &b.species[..n])?;
            for (k, wall) in sim.walls.iter().enumerate() {
                let name = if k == 0 {
                    "/world/walls/lower"
                } else {
                    "/world/walls/upper"
                };
                let r = wall.spheres.clone();
                let pos: Vec<[f32; 3]> = b.position[r.clone()].iter().map(f).collect();
                let radii: Vec<f32> = b.radius[r.clone()].iter().map(|r| *r as f32).collect();
                let ids = vec![species::WALL; r.len()];
                rec.log_spheres(name, &pos, &radii, &ids)?;
            }
        }
        let (trans, rot) = sim.kinetic_energy();
        rec.log_scalar("/scalars/energy/kinetic", trans)?;
        rec.log_scalar("/scalars/energy/rotational", rot)?;
        rec.log_scalar(
            "/scalars/overlap/max_over_d",
            sim.last_max_overlap / sim.diameter,
        )?;
        rec.log_scalar(
            "/scalars/neighbours/rebuilds",
            sim.neighbours.rebuilds as f64,
        )?;
        let (lower, upper) = self.half_gap_velocities();
        rec.log_scalar("/scalars/velocity/lower_half_u_over_U", lower)?;
        rec.log_scalar("/scalars/velocity/upper_half_u_over_U", upper)?;
        Ok(())
    }
}
