//! Binary mixtures (SPEC §7.4): gap profiles per species, short- and
//! long-term, and the segregation index over time,
//! `I_s = 2 (<|y - H/2|>_small - <|y - H/2|>_large) / H`: 0 when both species
//! spread alike across the gap, up to 1 when the small spheres sit at the
//! walls and the large ones on the centre plane.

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
    }
}
