//! The bulk stress, temperature, collision frequency and velocity moments
//! of a homogeneous shear cell, per frame and long-term
//! ([`crate::diagnostics::homogeneous_shear`]).

use crate::diagnostics::context::DiagnosticsContext;
use crate::diagnostics::homogeneous_shear::{ShearCellFigures, ShearCellFrame, measure};
use crate::diagnostics::observer::{FrameReport, Logged, Observer, RunReport, UniformShearReport};
use crate::engine::Simulation;
use crate::record::Recorder;
use crate::record::layout::scalar;

/// Long-term sums and the collision count at the last frame.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct UniformShear {
    frames: usize,
    sums: ShearCellFrame,
    last_collisions: u64,
    last_time: f64,
}

impl UniformShear {
    pub fn new(sim: &Simulation) -> Self {
        Self {
            last_collisions: sim.collisions,
            last_time: sim.time,
            ..Default::default()
        }
    }

    /// The sums of the frames since `earlier` (this observer then).
    pub fn since(&self, earlier: &Self) -> Self {
        let mut sums = self.sums;
        sums.subtract(&earlier.sums);
        Self {
            frames: self.frames - earlier.frames,
            sums,
            ..self.clone()
        }
    }

    fn figures(f: &ShearCellFrame, ctx: &DiagnosticsContext, n: usize) -> ShearCellFigures {
        ShearCellFigures::new(f, ctx.shear_rate, ctx.density, ctx.diameter, n)
    }
}

impl Observer for UniformShear {
    fn observe(&mut self, sim: &Simulation, ctx: &DiagnosticsContext, frame: &mut FrameReport) {
        let mut f = measure(sim, ctx.shear_rate);
        f.collisions = sim.collisions - self.last_collisions;
        f.interval = sim.time - self.last_time;
        self.last_collisions = sim.collisions;
        self.last_time = sim.time;
        frame.uniform_shear = Some((f, sim.n_dynamic()));
    }

    fn accumulate(&mut self, frame: &FrameReport) {
        if let Some((f, _)) = &frame.uniform_shear {
            self.sums.add(f);
            self.frames += 1;
        }
    }

    fn log(&self, frame: &FrameReport, ctx: &DiagnosticsContext, rec: &mut Recorder) -> Logged {
        let Some((f, n)) = &frame.uniform_shear else {
            return Ok(());
        };
        let g = Self::figures(f, ctx, *n);
        for (series, value) in [
            (scalar::SHEAR_TEMPERATURE_STAR, g.temperature_star),
            (scalar::SHEAR_PRESSURE_STAR, g.pressure_star),
            (scalar::SHEAR_STRESS_STAR, g.shear_stress_star),
            (scalar::SHEAR_STRESS_RATIO, g.stress_ratio),
            (
                scalar::SHEAR_COLLISION_FREQUENCY_STAR,
                g.collision_frequency_star,
            ),
        ] {
            rec.log_scalar(series.path, value)?;
        }
        Ok(())
    }

    fn report(&self, sim: &Simulation, ctx: &DiagnosticsContext, report: &mut RunReport) {
        if self.frames == 0 {
            return;
        }
        let mean = self.sums.mean(self.frames);
        let scale = ctx.stress_scale();
        let star = |t: &[[f64; 3]; 3]| t.map(|row| row.map(|x| x / scale));
        report.uniform_shear = Some(UniformShearReport {
            frames: self.frames,
            mean: Self::figures(&mean, ctx, sim.n_dynamic()),
            collisions: mean.collisions,
            stress_star: star(&mean.stress()),
            kinetic_stress_star: star(&mean.kinetic_stress),
            contact_stress_star: star(&mean.contact_stress),
        });
    }
}
