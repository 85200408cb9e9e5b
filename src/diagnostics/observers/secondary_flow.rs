//! The secondary flow (SPEC §5, §7.3): V_y(x) / U in strips along x,
//! averaged through y and z, as a long-term mean.

use crate::diagnostics::context::DiagnosticsContext;
use crate::diagnostics::observer::{FrameReport, Logged, Observer, RunReport};
use crate::diagnostics::secondary::vy_of_x;
use crate::engine::Simulation;
use crate::record::Recorder;
use crate::record::layout;

/// Long-term sum of V_y(x) / U.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SecondaryFlow {
    frames: usize,
    vy_of_x: Vec<f64>,
}

impl SecondaryFlow {
    /// The sums of the frames since `earlier` (this observer then).
    pub fn since(&self, earlier: &Self) -> Self {
        let mut vy_of_x = self.vy_of_x.clone();
        vy_of_x
            .iter_mut()
            .zip(&earlier.vy_of_x)
            .for_each(|(a, b)| *a -= b);
        Self {
            frames: self.frames - earlier.frames,
            vy_of_x,
        }
    }

    /// Long-term mean V_y(x) / U per strip (None before `average_from`).
    pub fn long_term(&self) -> Option<Vec<f64>> {
        let n = self.frames as f64;
        (self.frames > 0).then(|| self.vy_of_x.iter().map(|v| v / n).collect())
    }
}

impl Observer for SecondaryFlow {
    fn observe(&mut self, sim: &Simulation, ctx: &DiagnosticsContext, frame: &mut FrameReport) {
        frame.vy_of_x = vy_of_x(sim, ctx.vy_strips)
            .iter()
            .map(|v| v / ctx.velocity_scale)
            .collect();
    }

    fn accumulate(&mut self, frame: &FrameReport) {
        self.frames += 1;
        if self.vy_of_x.is_empty() {
            self.vy_of_x = vec![0.0; frame.vy_of_x.len()];
        }
        self.vy_of_x
            .iter_mut()
            .zip(&frame.vy_of_x)
            .for_each(|(a, v)| *a += v);
    }

    fn log(&self, _frame: &FrameReport, ctx: &DiagnosticsContext, rec: &mut Recorder) -> Logged {
        match self.long_term() {
            Some(vy) => {
                let lx_d = ctx.length_x / ctx.diameter;
                rec.log_histogram(layout::SECONDARY_VY_OF_X, &vy, (0.0, lx_d))
            }
            None => Ok(()),
        }
    }

    fn report(&self, _sim: &Simulation, _ctx: &DiagnosticsContext, report: &mut RunReport) {
        let n = self.frames.max(1) as f64;
        report.vy_of_x = self.vy_of_x.iter().map(|v| v / n).collect();
    }
}
