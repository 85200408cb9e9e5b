//! Mean square displacement per species of unwrapped positions, sampled
//! every `run.msd_interval`, and the diffusion coefficients (SPEC §5) from
//! the long lags and from the short ones.

use crate::diagnostics::context::DiagnosticsContext;
use crate::diagnostics::msd::MsdAccumulator;
use crate::diagnostics::observer::{DiffusionReport, FrameReport, Logged, Observer, RunReport};
use crate::engine::Simulation;
use crate::engine::particles::species;
use crate::record::Recorder;

/// One accumulator per species id present.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Msd {
    pub per_species: Vec<(u16, MsdAccumulator)>,
    next_sample: f64,
}

impl Msd {
    pub fn new(ctx: &DiagnosticsContext, sim: &Simulation) -> Self {
        let mut ids: Vec<u16> = sim.bodies.species[..sim.n_dynamic()].to_vec();
        ids.sort_unstable();
        ids.dedup();
        Self {
            per_species: ids
                .into_iter()
                .map(|id| (id, MsdAccumulator::new(ctx.msd_interval, ctx.msd_max_lag)))
                .collect(),
            next_sample: 0.0,
        }
    }
}

impl Observer for Msd {
    fn observe(&mut self, sim: &Simulation, ctx: &DiagnosticsContext, _frame: &mut FrameReport) {
        if sim.time + 1e-12 < self.next_sample {
            return;
        }
        self.next_sample += ctx.msd_interval;
        let b = &sim.bodies;
        let l = sim.boundaries.domain.lengths;
        let lengths = [l.x, l.y, l.z];
        for (id, acc) in &mut self.per_species {
            let positions = (0..sim.n_dynamic())
                .filter(|&i| b.species[i] == *id)
                .map(|i| b.unwrapped_position(i, &lengths))
                .collect();
            acc.add(positions);
        }
    }

    fn log(&self, _: &FrameReport, _: &DiagnosticsContext, _: &mut Recorder) -> Logged {
        Ok(())
    }

    fn report(&self, _sim: &Simulation, _ctx: &DiagnosticsContext, report: &mut RunReport) {
        report.diffusion = self
            .per_species
            .iter()
            .filter_map(|(id, acc)| {
                let short = acc.short_lag_diffusion();
                acc.diffusion().map(|(d3, dy)| DiffusionReport {
                    species: species::name(*id).to_string(),
                    d_3d: d3,
                    d_y: dy,
                    d_3d_short: short.map(|s| s.0),
                    d_y_short: short.map(|s| s.1),
                    lag_interval_s: acc.interval,
                    msd_y: acc.msd_y(),
                })
            })
            .collect();
    }
}
