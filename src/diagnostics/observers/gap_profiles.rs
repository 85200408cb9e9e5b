//! Profiles over the y-zones across the gap (SPEC §5), short- and long-term,
//! with the energies and the zone-mean temperature measured against them.

use crate::diagnostics::context::DiagnosticsContext;
use crate::diagnostics::energy::energies;
use crate::diagnostics::normalised::{NormalisedProfiles, log_profiles};
use crate::diagnostics::observer::{FrameReport, Logged, Observer, RunReport};
use crate::diagnostics::profiles::{ZoneProfiles, Zones, zone_profiles_of};
use crate::engine::Simulation;
use crate::engine::particles::species;
use crate::record::Recorder;
use crate::record::layout::{self, scalar};

/// Long-term sums of the gap profiles.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GapProfiles {
    frames: usize,
    profiles: NormalisedProfiles,
    mean_temperature: f64,
}

impl GapProfiles {
    /// The sums of the frames since `earlier` (this observer then).
    pub fn since(&self, earlier: &Self) -> Self {
        Self {
            frames: self.frames - earlier.frames,
            profiles: self.profiles.minus(&earlier.profiles),
            mean_temperature: self.mean_temperature - earlier.mean_temperature,
        }
    }

    /// Long-term mean profiles so far (None before `average_from`).
    pub fn long_term(&self) -> Option<NormalisedProfiles> {
        (self.frames > 0).then(|| self.profiles.scaled(self.frames as f64))
    }
}

/// Number-weighted zone mean of the temperature / `d^2 gamma_dot^2`.
fn mean_temperature(p: &ZoneProfiles, ctx: &DiagnosticsContext) -> f64 {
    let total: usize = p.count.iter().sum();
    if total == 0 {
        return 0.0;
    }
    p.temperature
        .iter()
        .zip(&p.count)
        .map(|(t, &c)| t * c as f64)
        .sum::<f64>()
        / total as f64
        / ctx.temperature_scale()
}

/// Mass-weighted mean u_x / U of all free spheres in the two halves of the gap.
/// (Only the momentum and mass sums of `zone_profiles` over two zones, in
/// the same order, so the same bits without its slab volumes and stresses.)
pub fn half_gap_velocity(sim: &Simulation, ctx: &DiagnosticsContext) -> (f64, f64) {
    let b = &sim.bodies;
    let halves = Zones {
        y0: 0.0,
        y1: ctx.gap,
        count: 2,
        area: ctx.zones.area,
    };
    let (mut mass, mut momentum) = ([0.0; 2], [0.0; 2]);
    for i in 0..b.n_dynamic {
        if let Some(k) = halves.index(b.position[i].y) {
            mass[k] += b.mass[i];
            momentum[k] += b.velocity[i].x * b.mass[i];
        }
    }
    let u = ctx.velocity_scale;
    let mean = |k: usize| {
        if mass[k] > 0.0 {
            momentum[k] / mass[k]
        } else {
            0.0
        }
    };
    (mean(0) / u, mean(1) / u)
}

impl Observer for GapProfiles {
    fn observe(&mut self, sim: &Simulation, ctx: &DiagnosticsContext, frame: &mut FrameReport) {
        let b = &sim.bodies;
        let profiles = zone_profiles_of(sim, &ctx.zones, |i| b.species[i] != species::INTRUDER);
        frame.normalised = NormalisedProfiles::from(&profiles, ctx);
        frame.energies = energies(sim, &ctx.zones, &profiles.mean_velocity);
        frame.mean_temperature = mean_temperature(&profiles, ctx);
        frame.half_gap_velocity = half_gap_velocity(sim, ctx);
        frame.profiles = profiles;
    }

    fn accumulate(&mut self, frame: &FrameReport) {
        self.frames += 1;
        self.profiles.accumulate(&frame.normalised);
        self.mean_temperature += frame.mean_temperature;
    }

    fn log(&self, frame: &FrameReport, _ctx: &DiagnosticsContext, rec: &mut Recorder) -> Logged {
        rec.log_scalar(scalar::ENERGY_KINETIC.path, frame.energies.kinetic)?;
        rec.log_scalar(scalar::ENERGY_ROTATIONAL.path, frame.energies.rotational)?;
        rec.log_scalar(scalar::TEMPERATURE_MEAN.path, frame.mean_temperature)?;
        let (lower, upper) = frame.half_gap_velocity;
        rec.log_scalar(scalar::VELOCITY_LOWER_HALF.path, lower)?;
        rec.log_scalar(scalar::VELOCITY_UPPER_HALF.path, upper)?;
        log_profiles(rec, "", &frame.normalised)?;
        match self.long_term() {
            Some(lt) => log_profiles(rec, layout::PROFILES_LONG_TERM, &lt),
            None => Ok(()),
        }
    }

    fn report(&self, _sim: &Simulation, ctx: &DiagnosticsContext, report: &mut RunReport) {
        let n = self.frames.max(1) as f64;
        report.frames_averaged = self.frames;
        report.zone_centres_over_h = ctx.zones.centres().iter().map(|y| y / ctx.gap).collect();
        report.long_term = self.long_term().unwrap_or_default();
        report.mean_temperature = self.mean_temperature / n;
    }
}
