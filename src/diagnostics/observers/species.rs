//! Binary mixtures (SPEC §7.4): gap profiles per species, short- and
//! long-term, and the segregation index over time,
//! `I_s = 2 (<|y - H/2|>_small - <|y - H/2|>_large) / H`: 0 when both species
//! spread alike across the gap, up to 1 when the small spheres sit at the
//! walls and the large ones on the centre plane; the time the index takes
//! to reach 90 % of its long-term value, and the large species' share of the
//! solids in the wall and centre zones.

use crate::diagnostics::context::DiagnosticsContext;
use crate::diagnostics::normalised::{NormalisedProfiles, log_profiles};
use crate::diagnostics::observer::{FrameReport, Logged, Observer, RunReport};
use crate::diagnostics::profiles::zone_profiles_of;
use crate::engine::Simulation;
use crate::engine::particles::species;
use crate::record::Recorder;
use crate::record::layout::{self, scalar};

/// Long-term sums per species and of the segregation index.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SpeciesProfiles {
    frames: usize,
    profiles: Vec<NormalisedProfiles>,
    segregation_index: f64,
    /// `(t [s], I_s)` at every frame from t = 0.
    index_series: Vec<[f64; 2]>,
}

/// Window of the running mean of `I_s(t)` before its 90 % time [s].
const T90_WINDOW_S: f64 = 1.0;

/// First time the centred running mean (over `window` s) of `series`
/// reaches `fraction` of `final_value` (> 0); `None` if it never does.
pub fn time_to_fraction(
    series: &[[f64; 2]],
    final_value: f64,
    fraction: f64,
    window: f64,
) -> Option<f64> {
    if final_value.is_nan() || final_value <= 0.0 || series.is_empty() {
        return None;
    }
    let half = 0.5 * window;
    let (mut lo, mut hi, mut sum) = (0, 0, 0.0);
    for &[t, _] in series {
        while hi < series.len() && series[hi][0] <= t + half {
            sum += series[hi][1];
            hi += 1;
        }
        while series[lo][0] < t - half {
            sum -= series[lo][1];
            lo += 1;
        }
        if sum / (hi - lo) as f64 >= fraction * final_value {
            return Some(t);
        }
    }
    None
}

/// Means of `(t, value)` samples over each whole second `[k, k + 1)` s.
fn means_per_second(series: &[[f64; 2]]) -> Vec<f64> {
    let mut sums: Vec<(f64, usize)> = Vec::new();
    for &[t, v] in series {
        let k = t.max(0.0).floor() as usize;
        if sums.len() <= k {
            sums.resize(k + 1, (0.0, 0));
        }
        sums[k].0 += v;
        sums[k].1 += 1;
    }
    sums.iter()
        .map(|&(s, n)| if n > 0 { s / n as f64 } else { f64::NAN })
        .collect()
}

/// The large species' share of the solids, `nu_L / (nu_L + nu_S)`, over
/// the two wall zones and over the two centre zones (`None` without both).
fn large_share(
    ctx: &DiagnosticsContext,
    profiles: &[(String, NormalisedProfiles)],
) -> Option<[f64; 2]> {
    let nu = |id: u16| {
        let k = ctx.species.iter().position(|(s, _)| *s == id)?;
        Some(&profiles.get(k)?.1.solids_fraction)
    };
    let (large, small) = (nu(species::LARGE)?, nu(species::SMALL)?);
    let n = large.len();
    if n < 2 || small.len() != n {
        return None;
    }
    let share = |zones: [usize; 2]| {
        let l: f64 = zones.iter().map(|&k| large[k]).sum();
        let s: f64 = zones.iter().map(|&k| small[k]).sum();
        (l + s > 0.0).then(|| l / (l + s))
    };
    Some([share([0, n - 1])?, share([(n - 1) / 2, n / 2])?])
}

/// `I_s` of the free spheres (`None` without both a small and a large species).
pub fn segregation_index(sim: &Simulation, gap: f64) -> Option<f64> {
    let b = &sim.bodies;
    let mean_distance = |id: u16| {
        let d: Vec<f64> = (0..b.n_dynamic)
            .filter(|&i| b.species[i] == id)
            .map(|i| (b.position[i].y - 0.5 * gap).abs())
            .collect();
        (!d.is_empty()).then(|| d.iter().sum::<f64>() / d.len() as f64)
    };
    let small = mean_distance(species::SMALL)?;
    let large = mean_distance(species::LARGE)?;
    Some(2.0 * (small - large) / gap)
}

impl SpeciesProfiles {
    /// The sums of the frames since `earlier` (this observer then).
    pub fn since(&self, earlier: &Self) -> Self {
        let empty = NormalisedProfiles::default();
        Self {
            frames: self.frames - earlier.frames,
            profiles: self
                .profiles
                .iter()
                .enumerate()
                .map(|(k, p)| p.minus(earlier.profiles.get(k).unwrap_or(&empty)))
                .collect(),
            segregation_index: self.segregation_index - earlier.segregation_index,
            index_series: self.index_series.clone(),
        }
    }

    fn long_term(&self, ctx: &DiagnosticsContext) -> Vec<(String, NormalisedProfiles)> {
        let n = self.frames.max(1) as f64;
        ctx.species
            .iter()
            .zip(&self.profiles)
            .map(|((_, name), p)| (name.clone(), p.scaled(n)))
            .collect()
    }
}

impl Observer for SpeciesProfiles {
    fn observe(&mut self, sim: &Simulation, ctx: &DiagnosticsContext, frame: &mut FrameReport) {
        let b = &sim.bodies;
        frame.species = ctx
            .species
            .iter()
            .map(|(id, name)| {
                let p = zone_profiles_of(sim, &ctx.zones, |i| b.species[i] == *id);
                (name.clone(), NormalisedProfiles::from(&p, ctx))
            })
            .collect();
        frame.segregation_index = segregation_index(sim, ctx.gap);
        if let Some(i) = frame.segregation_index {
            self.index_series.push([sim.time, i]);
        }
    }

    fn accumulate(&mut self, frame: &FrameReport) {
        self.frames += 1;
        if self.profiles.is_empty() {
            self.profiles = vec![NormalisedProfiles::default(); frame.species.len()];
        }
        for (acc, (_, p)) in self.profiles.iter_mut().zip(&frame.species) {
            acc.accumulate(p);
        }
        self.segregation_index += frame.segregation_index.unwrap_or(0.0);
    }

    fn log(&self, frame: &FrameReport, ctx: &DiagnosticsContext, rec: &mut Recorder) -> Logged {
        if let Some(index) = frame.segregation_index {
            rec.log_scalar(scalar::SEGREGATION_INDEX.path, index)?;
        }
        for (name, p) in &frame.species {
            log_profiles(rec, name, p)?;
        }
        if self.frames > 0 {
            for (name, p) in &self.long_term(ctx) {
                log_profiles(rec, &format!("{}/{name}", layout::PROFILES_LONG_TERM), p)?;
            }
        }
        Ok(())
    }

    fn report(&self, _sim: &Simulation, ctx: &DiagnosticsContext, report: &mut RunReport) {
        report.long_term_species = self.long_term(ctx);
        report.segregation_index =
            (self.frames > 0).then(|| self.segregation_index / self.frames as f64);
        report.segregation_index_per_second = means_per_second(&self.index_series);
        report.segregation_time_90 = report
            .segregation_index
            .and_then(|i| time_to_fraction(&self.index_series, i, 0.9, T90_WINDOW_S));
        if self.frames > 0 {
            report.large_share_wall_centre = large_share(ctx, &report.long_term_species);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{means_per_second, time_to_fraction};

    #[test]
    fn means_per_second_average_each_whole_second() {
        let series: Vec<[f64; 2]> = (0..250).map(|k| [k as f64 * 0.01, k as f64]).collect();
        // 0-0.99 s: mean of 0..99 = 49.5; 1-1.99 s: 149.5; 2-2.49 s: 224.5.
        assert_eq!(means_per_second(&series), vec![49.5, 149.5, 224.5]);
    }

    #[test]
    fn ninety_percent_time_of_an_exponential_approach_is_tau_ln_10() {
        // I(t) = I_f (1 - exp(-t / tau)): I = 0.9 I_f at t = tau ln 10.
        let (tau, i_f) = (4.0, 0.2);
        let series: Vec<[f64; 2]> = (0..4000)
            .map(|k| {
                let t = k as f64 * 0.01;
                [t, i_f * (1.0 - (-t / tau).exp())]
            })
            .collect();
        let t90 = time_to_fraction(&series, i_f, 0.9, 1.0).unwrap();
        assert!((t90 - tau * 10f64.ln()).abs() < 0.05, "t90 {t90}");
        // A noisy series: the 1 s running mean hides a +-50 % spike.
        let mut spiky = series.clone();
        spiky[100][1] = 0.5;
        let t = time_to_fraction(&spiky, i_f, 0.9, 1.0).unwrap();
        assert!((t - t90).abs() < 0.05, "{t} vs {t90}");
        assert!(time_to_fraction(&series, 1.0, 0.9, 1.0).is_none());
        assert!(time_to_fraction(&series, 0.0, 0.9, 1.0).is_none());
    }
}
