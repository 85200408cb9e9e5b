//! Wall stresses of the bumpy walls and, in a Couette cell, the slip
//! velocity `(U - u(sigma_m))/U` one mean diameter from each wall (SPEC §5).

use crate::diagnostics::context::DiagnosticsContext;
use crate::diagnostics::observer::{FrameReport, Logged, Observer, RunReport};
use crate::diagnostics::walls::{slip, wall_stresses};
use crate::engine::Simulation;
use crate::engine::boundary::WallSide;
use crate::record::Recorder;
use crate::record::layout::scalar;

/// Long-term sums of the wall figures.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Walls {
    /// Whether the slip is measured (both walls move against the flow).
    slip: bool,
    frames: usize,
    slip_lower: f64,
    slip_upper: f64,
    /// (normal, shear) / (rho d^2 gamma_dot^2) per wall.
    stresses: Vec<(f64, f64)>,
    sides: Vec<WallSide>,
}

impl Walls {
    pub fn new(slip: bool, sim: &Simulation) -> Self {
        Self {
            slip,
            sides: sim.boundaries.walls.iter().map(|w| w.side).collect(),
            ..Default::default()
        }
    }
}

impl Walls {
    /// The sums of the frames since `earlier` (this observer then).
    pub fn since(&self, earlier: &Self) -> Self {
        let mut stresses = self.stresses.clone();
        for (a, b) in stresses.iter_mut().zip(&earlier.stresses) {
            a.0 -= b.0;
            a.1 -= b.1;
        }
        Self {
            frames: self.frames - earlier.frames,
            slip_lower: self.slip_lower - earlier.slip_lower,
            slip_upper: self.slip_upper - earlier.slip_upper,
            stresses,
            ..self.clone()
        }
    }
}

impl Observer for Walls {
    fn observe(&mut self, sim: &Simulation, ctx: &DiagnosticsContext, frame: &mut FrameReport) {
        frame.walls = wall_stresses(sim);
        let ps = ctx.stress_scale();
        frame.walls_normalised = frame
            .walls
            .iter()
            .map(|w| (w.normal / ps, w.shear / ps))
            .collect();
        if self.slip {
            let centres = ctx.zones.centres();
            let u = &frame.profiles.mean_velocity_x;
            let sigma = ctx.diameter;
            frame.slip_lower = slip(&centres, u, 0.0, ctx.lower_velocity, sigma, true);
            frame.slip_upper = slip(&centres, u, ctx.gap, ctx.upper_velocity, sigma, false);
        }
    }

    fn accumulate(&mut self, frame: &FrameReport) {
        self.frames += 1;
        self.slip_lower += frame.slip_lower;
        self.slip_upper += frame.slip_upper;
        if self.stresses.is_empty() {
            self.stresses = vec![(0.0, 0.0); frame.walls_normalised.len()];
        }
        for (a, w) in self.stresses.iter_mut().zip(&frame.walls_normalised) {
            a.0 += w.0;
            a.1 += w.1;
        }
    }

    fn log(&self, frame: &FrameReport, _ctx: &DiagnosticsContext, rec: &mut Recorder) -> Logged {
        for (side, (normal, shear)) in self.sides.iter().zip(&frame.walls_normalised) {
            let (n_path, s_path) = match side {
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
        if self.slip && self.sides.len() == 2 {
            rec.log_scalar(scalar::WALL_SLIP_LOWER.path, frame.slip_lower)?;
            rec.log_scalar(scalar::WALL_SLIP_UPPER.path, frame.slip_upper)?;
        }
        Ok(())
    }

    fn report(&self, _sim: &Simulation, _ctx: &DiagnosticsContext, report: &mut RunReport) {
        let n = self.frames.max(1) as f64;
        report.slip_lower = self.slip_lower / n;
        report.slip_upper = self.slip_upper / n;
        report.wall_normal_stress = self.stresses.iter().map(|w| w.0 / n).collect();
        report.wall_shear_stress = self.stresses.iter().map(|w| w.1 / n).collect();
    }
}
