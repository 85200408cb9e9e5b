//! Layering of the flow spheres across the gap (SPEC §7.2): the long-term
//! histogram of their centres' Y* over 100 bins, and its layer peaks. Over
//! a long enough run a tracer samples this distribution (it is one of the
//! flow spheres), so this is the limit the tracer's Y* histogram tends to.

use crate::diagnostics::context::DiagnosticsContext;
use crate::diagnostics::layers::{Y_STAR_BINS, YStar, layer_peaks};
use crate::diagnostics::observer::{FrameReport, LayeringReport, Logged, Observer, RunReport};
use crate::engine::Simulation;
use crate::engine::particles::species;
use crate::record::Recorder;
use crate::record::layout;

/// Long-term sum of the flow spheres' centres per Y* bin.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Layering {
    frames: usize,
    counts: Vec<f64>,
}

/// Flow-sphere centres (not intruders) per Y* bin of a unit sphere.
pub fn centre_counts(sim: &Simulation, ctx: &DiagnosticsContext) -> Vec<f64> {
    let b = &sim.bodies;
    let y_star = YStar::new(ctx, 0.5 * ctx.diameter);
    let mut counts = vec![0.0; Y_STAR_BINS];
    for i in 0..b.n_dynamic {
        if b.species[i] != species::INTRUDER {
            counts[y_star.bin(b.position[i].y)] += 1.0;
        }
    }
    counts
}

impl Layering {
    /// The sums of the frames since `earlier` (this observer then).
    pub fn since(&self, earlier: &Self) -> Self {
        let mut counts = self.counts.clone();
        counts
            .iter_mut()
            .zip(&earlier.counts)
            .for_each(|(a, b)| *a -= b);
        Self {
            frames: self.frames - earlier.frames,
            counts,
        }
    }

    /// Long-term fraction of the centres per bin (sums to 1); None before
    /// `average_from`.
    pub fn long_term(&self) -> Option<Vec<f64>> {
        let total: f64 = self.counts.iter().sum();
        (self.frames > 0 && total > 0.0).then(|| self.counts.iter().map(|c| c / total).collect())
    }
}

impl Observer for Layering {
    fn observe(&mut self, sim: &Simulation, ctx: &DiagnosticsContext, frame: &mut FrameReport) {
        frame.centre_counts = centre_counts(sim, ctx);
    }

    fn accumulate(&mut self, frame: &FrameReport) {
        self.frames += 1;
        self.counts.resize(frame.centre_counts.len(), 0.0);
        self.counts
            .iter_mut()
            .zip(&frame.centre_counts)
            .for_each(|(a, c)| *a += c);
    }

    fn log(&self, _frame: &FrameReport, _ctx: &DiagnosticsContext, rec: &mut Recorder) -> Logged {
        match self.long_term() {
            Some(h) => rec.log_histogram(layout::HISTOGRAM_CENTRES_Y_STAR, &h, (0.0, 1.0)),
            None => Ok(()),
        }
    }

    fn report(&self, _sim: &Simulation, ctx: &DiagnosticsContext, report: &mut RunReport) {
        let Some(histogram) = self.long_term() else {
            return;
        };
        let bin_d = YStar::new(ctx, 0.5 * ctx.diameter).bin_over_d(ctx.diameter);
        let (peaks, spacing_d) = layer_peaks(&histogram, bin_d);
        report.layering = Some(LayeringReport {
            frames: self.frames,
            centre_histogram: histogram,
            layer_peaks: peaks,
            layer_spacing_d: spacing_d,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(counts: &[f64]) -> FrameReport {
        FrameReport {
            centre_counts: counts.to_vec(),
            ..Default::default()
        }
    }

    #[test]
    fn the_long_term_histogram_is_the_fraction_per_bin_since_a_snapshot() {
        let mut l = Layering::default();
        assert_eq!(l.long_term(), None);
        l.accumulate(&frame(&[3.0, 1.0, 0.0]));
        let snapshot = l.clone();
        l.accumulate(&frame(&[0.0, 2.0, 2.0]));
        l.accumulate(&frame(&[0.0, 2.0, 2.0]));
        // All three frames: 3, 5, 4 of 12.
        let h = l.long_term().unwrap();
        for (got, want) in h.iter().zip([3.0 / 12.0, 5.0 / 12.0, 4.0 / 12.0]) {
            assert!((got - want).abs() < 1e-15, "{h:?}");
        }
        // The two frames after the snapshot: 0, 4, 4 of 8.
        assert_eq!(l.since(&snapshot).long_term().unwrap(), vec![0.0, 0.5, 0.5]);
        assert_eq!(l.since(&snapshot).frames, 2);
    }
}
