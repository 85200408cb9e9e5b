//! Intruders (SPEC §5): position, Y*, V/U, net contact force, contacts, the
//! trail and force arrow in the 3-D view; in the Couette cell also the
//! collision-angle histogram, contacts per y-strip at frames and collision
//! events per y-strip at every step, Delta(k) of both, and T_c.

use crate::analysis::stats::rms;
use crate::diagnostics::context::DiagnosticsContext;
use crate::diagnostics::intruder::{IntruderStats, quadrant_fractions, sample_intruder};
use crate::diagnostics::layers::{Y_STAR_BINS, YStar, layer_peaks};
use crate::diagnostics::observer::{
    FrameReport, IntruderFrame, IntruderReport, Logged, Observer, RunReport, StripAsymmetry,
};
use crate::engine::Simulation;
use crate::record::layout::{self, scalar};
use crate::record::{RecordError, Recorder};

/// Statistics of every intruder.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Intruders {
    /// Whether the y-strip contact counts and collision angles are logged.
    strips: bool,
    pub stats: Vec<IntruderStats>,
}

impl Intruders {
    pub fn new(strips: bool, ctx: &DiagnosticsContext, sim: &Simulation) -> Self {
        let n = ctx.zones.count;
        Self {
            strips,
            stats: sim
                .intruders
                .iter()
                .map(|_| IntruderStats::new(n))
                .collect(),
        }
    }
}

/// Intruder `i`'s frame, normalised by the context's scales.
fn intruder_frame(sim: &Simulation, ctx: &DiagnosticsContext, i: usize) -> IntruderFrame {
    let sample = sample_intruder(sim, i);
    let y_m = ctx.closest_approach(sim.bodies.radius[i]);
    let u = ctx.velocity_scale;
    let fs = ctx.force_scale();
    let (v, f) = (sample.velocity, sample.net_force);
    IntruderFrame {
        y_star: (sample.position.y - y_m) / (ctx.gap - 2.0 * y_m),
        v_over_u: [v.x / u, v.y / u, v.z / u],
        force_normalised: [f.x / fs, f.y / fs, f.z / fs],
        height_over_bed: None,
        sample,
    }
}

/// RMS of the deviation from the mean.
fn rms_about_mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let m = v.iter().sum::<f64>() / v.len() as f64;
    (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
}

/// The Y* histogram of an intruder's frames and its layer peaks.
struct LayerHistogram {
    counts: Vec<f64>,
    peaks: usize,
    spacing_d: Option<f64>,
}

impl LayerHistogram {
    /// From the intruder's y at each frame; `radius` its radius [m].
    fn new(ys: &[f64], radius: f64, ctx: &DiagnosticsContext) -> Self {
        let y_star = YStar::new(ctx, radius);
        let mut counts = vec![0.0; Y_STAR_BINS];
        for &y in ys {
            counts[y_star.bin(y)] += 1.0;
        }
        let (peaks, spacing_d) = layer_peaks(&counts, y_star.bin_over_d(ctx.diameter));
        Self {
            counts,
            peaks,
            spacing_d,
        }
    }
}

/// Headline numbers of intruder `i` from its statistics `st`.
fn intruder_report(
    sim: &Simulation,
    ctx: &DiagnosticsContext,
    i: usize,
    st: &IntruderStats,
) -> IntruderReport {
    let column = |c: usize| -> Vec<f64> { st.series.iter().map(|s| s[c]).collect() };
    let (ys, vys, fys) = (column(1), column(2), column(3));
    let nonzero: Vec<f64> = fys.iter().copied().filter(|f| *f != 0.0).collect();
    let y_m = ctx.closest_approach(sim.bodies.radius[i]);
    let y = sim.bodies.position[i].y;
    let layers = LayerHistogram::new(&ys, sim.bodies.radius[i], ctx);
    IntruderReport {
        size_ratio: 2.0 * sim.bodies.radius[i] / ctx.diameter,
        critical_time: st.critical_time,
        final_y_star: (y - y_m) / (ctx.gap - 2.0 * y_m),
        rms_y_over_d: rms_about_mean(&ys) / ctx.diameter,
        rms_vy_over_u: rms(&vys).unwrap_or(0.0) / ctx.velocity_scale,
        rms_fy_nonzero_normalised: rms(&nonzero).unwrap_or(0.0) / ctx.force_scale(),
        mean_contacts: st.series.iter().map(|s| s[4]).sum::<f64>() / st.series.len().max(1) as f64,
        collision_angle_histogram: st.angle_histogram.clone(),
        collision_quadrants: quadrant_fractions(&st.angle_histogram),
        layer_peaks: layers.peaks,
        layer_spacing_d: layers.spacing_d,
        y_star_histogram: layers.counts,
        contacts_per_frame: {
            let (up, low) = st.contacts_per_frame();
            StripAsymmetry::new(up, low, st.samples.clone())
        },
        events_per_second: {
            let (up, low) = st.events.per_second();
            StripAsymmetry::new(up, low, st.events.seconds.clone())
        },
        rise_time: None,
        rise_speed: None,
    }
}

impl Observer for Intruders {
    /// With strips: the collision events of every intruder at this step.
    fn after_step(&mut self, sim: &Simulation, ctx: &DiagnosticsContext) {
        if !self.strips {
            return;
        }
        for (st, &i) in self.stats.iter_mut().zip(&sim.intruders) {
            let strip = ctx.zones.index(sim.bodies.position[i].y);
            st.events.observe_step(sim, i, strip);
        }
    }

    /// The strips' collision events come from each step's contacts.
    fn reads_contacts_every_step(&self) -> bool {
        self.strips
    }

    fn observe(&mut self, sim: &Simulation, ctx: &DiagnosticsContext, frame: &mut FrameReport) {
        frame.intruders = sim
            .intruders
            .iter()
            .map(|&i| intruder_frame(sim, ctx, i))
            .collect();
        for (st, f) in self.stats.iter_mut().zip(&frame.intruders) {
            let strip = ctx.zones.index(f.sample.position.y);
            st.add(sim.time, &f.sample, strip, 0.5 * ctx.gap);
        }
    }

    fn log(&self, frame: &FrameReport, _ctx: &DiagnosticsContext, rec: &mut Recorder) -> Logged {
        let Some(first) = frame.intruders.first() else {
            return Ok(());
        };
        let xyz = |v: &crate::engine::Vec3| [v.x, v.y, v.z];
        let centres: Vec<[f64; 3]> = frame
            .intruders
            .iter()
            .map(|f| xyz(&f.sample.position))
            .collect();
        let forces: Vec<[f64; 3]> = frame
            .intruders
            .iter()
            .map(|f| xyz(&f.sample.net_force))
            .collect();
        rec.track_intruders(&centres)?;
        rec.log_intruder_forces(&centres, &forces)?;
        rec.log_scalar(scalar::INTRUDER_Y.path, first.sample.position.y)?;
        if self.strips {
            rec.log_scalar(scalar::INTRUDER_Y_STAR.path, first.y_star)?;
        }
        rec.log_scalar(scalar::INTRUDER_V_Y.path, first.sample.velocity.y)?;
        rec.log_scalar(scalar::INTRUDER_F_Y.path, first.sample.net_force.y)?;
        rec.log_scalar(scalar::INTRUDER_CONTACTS.path, first.sample.contacts as f64)?;
        match (self.strips, self.stats.first()) {
            (true, Some(stats)) => log_strips(rec, stats),
            _ => Ok(()),
        }
    }

    fn report(&self, sim: &Simulation, ctx: &DiagnosticsContext, report: &mut RunReport) {
        report.intruders = sim
            .intruders
            .iter()
            .zip(&self.stats)
            .map(|(&i, st)| intruder_report(sim, ctx, i, st))
            .collect();
    }
}

/// Collision-angle histogram, contacts per frame and events per second per
/// strip of the first intruder, and Delta(k) of both.
fn log_strips(rec: &mut Recorder, stats: &IntruderStats) -> Result<(), RecordError> {
    rec.log_histogram(
        layout::HISTOGRAM_COLLISION_ANGLE,
        &stats.angle_histogram,
        (0.0, 360.0),
    )?;
    let (up, low) = stats.contacts_per_frame();
    rec.log_histogram(layout::HISTOGRAM_CONTACTS_UPPER, &up, (0.0, 1.0))?;
    rec.log_histogram(layout::HISTOGRAM_CONTACTS_LOWER, &low, (0.0, 1.0))?;
    rec.log_histogram(layout::HISTOGRAM_ASYMMETRY, &stats.asymmetry(), (0.0, 1.0))?;
    let (up, low) = stats.events.per_second();
    rec.log_histogram(layout::HISTOGRAM_EVENTS_UPPER, &up, (0.0, 1.0))?;
    rec.log_histogram(layout::HISTOGRAM_EVENTS_LOWER, &low, (0.0, 1.0))?;
    rec.log_histogram(
        layout::HISTOGRAM_ASYMMETRY_EVENTS,
        &stats.events.asymmetry(),
        (0.0, 1.0),
    )
}
