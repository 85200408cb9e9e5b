//! Profiles over the y-zones across the gap (SPEC §5), short- and long-term,
//! with the energies and the zone-mean temperature measured against them.
//!
//! Two temperatures: the profiles' `T` is each frame's deviation about that
//! frame's zone mean, averaged over frames (as the source's snapshots, and
//! as `bench/independent.py` reads LAMMPS `ave/chunk` one snapshot at a
//! time); [`GapProfiles::temperature_about_long_term_mean`] is the deviation
//! about the long-term zone mean, `T_lt = (<|v|^2> - |<v>|^2) / 3` over all
//! sphere-frames of the window (LAMMPS `ave/chunk` averaged over time),
//! which also holds the slow motion of the zone means (secondary flow).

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
    /// Per zone: sphere-frames, `sum v` and `sum |v|^2` over them.
    samples: Vec<f64>,
    velocity_sum: Vec<[f64; 3]>,
    speed_squared_sum: Vec<f64>,
}

impl GapProfiles {
    /// The sums of the frames since `earlier` (this observer then).
    pub fn since(&self, earlier: &Self) -> Self {
        Self {
            frames: self.frames - earlier.frames,
            profiles: self.profiles.minus(&earlier.profiles),
            mean_temperature: self.mean_temperature - earlier.mean_temperature,
            samples: minus(&self.samples, &earlier.samples),
            velocity_sum: self
                .velocity_sum
                .iter()
                .enumerate()
                .map(|(k, v)| {
                    let e = earlier.velocity_sum.get(k).copied().unwrap_or_default();
                    [v[0] - e[0], v[1] - e[1], v[2] - e[2]]
                })
                .collect(),
            speed_squared_sum: minus(&self.speed_squared_sum, &earlier.speed_squared_sum),
        }
    }

    /// `T_lt / (d gamma_dot)^2` per zone: `(<|v|^2> - |<v>|^2) / 3` over the
    /// sphere-frames of the window (0 for an empty zone); None before it starts.
    pub fn temperature_about_long_term_mean(&self, temperature_scale: f64) -> Option<Vec<f64>> {
        (self.frames > 0).then(|| {
            (0..self.samples.len())
                .map(|k| {
                    let n = self.samples[k];
                    if n == 0.0 {
                        return 0.0;
                    }
                    let v = self.velocity_sum[k];
                    let mean_sq = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) / (n * n);
                    (self.speed_squared_sum[k] / n - mean_sq) / 3.0 / temperature_scale
                })
                .collect()
        })
    }

    /// Long-term mean profiles so far (None before `average_from`).
    pub fn long_term(&self) -> Option<NormalisedProfiles> {
        (self.frames > 0).then(|| self.profiles.scaled(self.frames as f64))
    }
}

/// `a - b` element-wise (`b` may be shorter: an observer before any frame).
fn minus(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter()
        .enumerate()
        .map(|(k, x)| x - b.get(k).copied().unwrap_or(0.0))
        .collect()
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
        let p = &frame.profiles;
        let m = p.count.len();
        self.samples.resize(m, 0.0);
        self.velocity_sum.resize(m, [0.0; 3]);
        self.speed_squared_sum.resize(m, 0.0);
        for k in 0..m {
            self.samples[k] += p.count[k] as f64;
            for a in 0..3 {
                self.velocity_sum[k][a] += p.velocity_sum[k][a];
            }
            self.speed_squared_sum[k] += p.speed_squared_sum[k];
        }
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
        report.temperature_about_long_term_mean = self
            .temperature_about_long_term_mean(ctx.temperature_scale())
            .unwrap_or_default();
        report.mean_temperature = self.mean_temperature / n;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::particles::Vec3;

    /// One zone of `n` spheres all moving at `v`: zero temperature in the frame.
    fn frame(n: usize, v: Vec3) -> FrameReport {
        let mut f = FrameReport::default();
        f.profiles.count = vec![n];
        f.profiles.velocity_sum = vec![v * n as f64];
        f.profiles.speed_squared_sum = vec![v.norm_squared() * n as f64];
        f
    }

    #[test]
    fn long_term_mean_temperature_holds_the_motion_of_the_zone_mean() {
        // Frames at u_x = +1 and -1 m/s: each frame's T is 0, but about the
        // long-term mean 0 every sphere deviates by 1, so T_lt = 1/3.
        let mut g = GapProfiles::default();
        assert_eq!(g.temperature_about_long_term_mean(1.0), None);
        g.accumulate(&frame(10, Vec3::new(1.0, 0.0, 0.0)));
        g.accumulate(&frame(30, Vec3::new(-1.0, 0.0, 0.0)));
        // <|v|^2> = 1, <v> = (10 - 30)/40 = -0.5: T_lt = (1 - 0.25)/3, over the scale 0.5.
        let t = g.temperature_about_long_term_mean(0.5).unwrap();
        assert!((t[0] - 0.25 / 0.5).abs() < 1e-15, "{t:?}");
        // The window after a snapshot holds only the later frames: one velocity, T = 0.
        let snapshot = g.clone();
        g.accumulate(&frame(20, Vec3::new(0.0, 2.0, 0.0)));
        let t = g
            .since(&snapshot)
            .temperature_about_long_term_mean(1.0)
            .unwrap();
        assert!(t[0].abs() < 1e-15, "{t:?}");
    }
}
