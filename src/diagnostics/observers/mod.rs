//! The observers a diagnostics plan is built from, one file each, and
//! [`AnyObserver`], the serialisable enum the run holds them in (static
//! dispatch; frames are rare, but checkpoints need the concrete types).

pub mod bed;
pub mod coarse_grain;
pub mod gap_profiles;
pub mod intruders;
pub mod layering;
pub mod msd;
pub mod secondary_flow;
pub mod species;
pub mod uniform_shear;
pub mod walls;

use super::context::DiagnosticsContext;
use super::intruder::IntruderStats;
use super::observer::{FrameReport, Logged, Observer, RunReport};
use super::plan::ObserverKind;
use crate::engine::Simulation;
use crate::record::Recorder;

/// One observer of any kind.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub enum AnyObserver {
    GapProfiles(gap_profiles::GapProfiles),
    Walls(walls::Walls),
    Intruders(intruders::Intruders),
    SecondaryFlow(secondary_flow::SecondaryFlow),
    Msd(msd::Msd),
    Species(species::SpeciesProfiles),
    Bed(bed::Bed),
    UniformShear(uniform_shear::UniformShear),
    /// Added last: checkpoints without it keep their variant indices.
    CoarseGrain(coarse_grain::CoarseGrain),
    /// Added after CoarseGrain, for the same reason.
    Layering(layering::Layering),
}

impl AnyObserver {
    /// A fresh observer of `kind` for the run of `sim`.
    pub fn new(kind: ObserverKind, ctx: &DiagnosticsContext, sim: &Simulation) -> Self {
        match kind {
            ObserverKind::GapProfiles => Self::GapProfiles(Default::default()),
            ObserverKind::Walls { slip } => Self::Walls(walls::Walls::new(slip, sim)),
            ObserverKind::Intruders { strips } => {
                Self::Intruders(intruders::Intruders::new(strips, ctx, sim))
            }
            ObserverKind::SecondaryFlow => Self::SecondaryFlow(Default::default()),
            ObserverKind::Msd => Self::Msd(msd::Msd::new(ctx, sim)),
            ObserverKind::Species => Self::Species(Default::default()),
            ObserverKind::Bed => Self::Bed(bed::Bed::new(ctx, sim)),
            ObserverKind::UniformShear => Self::UniformShear(uniform_shear::UniformShear::new(sim)),
            ObserverKind::Layering => Self::Layering(Default::default()),
        }
    }

    /// Whether it keeps long-term averages (sums over frames).
    pub fn has_long_term(&self) -> bool {
        !matches!(self, Self::Intruders(_) | Self::Msd(_))
    }

    /// A copy of an observer with long-term sums (`None` for the others).
    pub fn long_term_part(&self) -> Option<AnyObserver> {
        self.has_long_term().then(|| self.clone())
    }

    /// This observer with the long-term sums of `earlier` (the same
    /// observer at an earlier frame) taken off: its averages over the frames
    /// since. Observers without sums are returned as they are.
    pub fn since(&self, earlier: &AnyObserver) -> AnyObserver {
        match (self, earlier) {
            (Self::GapProfiles(a), Self::GapProfiles(b)) => Self::GapProfiles(a.since(b)),
            (Self::Walls(a), Self::Walls(b)) => Self::Walls(a.since(b)),
            (Self::SecondaryFlow(a), Self::SecondaryFlow(b)) => Self::SecondaryFlow(a.since(b)),
            (Self::Species(a), Self::Species(b)) => Self::Species(a.since(b)),
            (Self::Bed(a), Self::Bed(b)) => Self::Bed(a.since(b)),
            (Self::UniformShear(a), Self::UniformShear(b)) => Self::UniformShear(a.since(b)),
            (Self::CoarseGrain(a), Self::CoarseGrain(b)) => Self::CoarseGrain(a.since(b)),
            (Self::Layering(a), Self::Layering(b)) => Self::Layering(a.since(b)),
            _ => self.clone(),
        }
    }

    /// The intruder statistics of an intruder observer.
    pub fn intruder_stats(&self) -> Option<&[IntruderStats]> {
        match self {
            Self::Intruders(o) => Some(&o.stats),
            _ => None,
        }
    }
}

/// `$body` with `$o` bound to the observer inside `$any`, whatever its kind.
macro_rules! each_kind {
    ($any:expr, $o:ident => $body:expr) => {
        match $any {
            AnyObserver::GapProfiles($o) => $body,
            AnyObserver::Walls($o) => $body,
            AnyObserver::Intruders($o) => $body,
            AnyObserver::SecondaryFlow($o) => $body,
            AnyObserver::Msd($o) => $body,
            AnyObserver::Species($o) => $body,
            AnyObserver::Bed($o) => $body,
            AnyObserver::UniformShear($o) => $body,
            AnyObserver::CoarseGrain($o) => $body,
            AnyObserver::Layering($o) => $body,
        }
    };
}

impl Observer for AnyObserver {
    fn after_step(&mut self, sim: &Simulation, ctx: &DiagnosticsContext) {
        each_kind!(self, o => o.after_step(sim, ctx))
    }

    fn reads_contacts_every_step(&self) -> bool {
        each_kind!(self, o => o.reads_contacts_every_step())
    }

    fn observe(&mut self, sim: &Simulation, ctx: &DiagnosticsContext, frame: &mut FrameReport) {
        each_kind!(self, o => o.observe(sim, ctx, frame))
    }

    fn accumulate(&mut self, frame: &FrameReport) {
        each_kind!(self, o => o.accumulate(frame))
    }

    fn log(&self, frame: &FrameReport, ctx: &DiagnosticsContext, rec: &mut Recorder) -> Logged {
        each_kind!(self, o => o.log(frame, ctx, rec))
    }

    fn report(&self, sim: &Simulation, ctx: &DiagnosticsContext, report: &mut RunReport) {
        each_kind!(self, o => o.report(sim, ctx, report))
    }
}
