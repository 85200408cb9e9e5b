//! Diagnostics computed inside the run (SPEC §5): the measurements (zone
//! profiles, stresses, energies, walls, intruder, MSD, secondary flow) and
//! the observers a family's plan builds from them.

pub mod coarse_grain;
pub mod context;
pub mod energy;
pub mod homogeneous_shear;
pub mod intruder;
pub mod layers;
pub mod msd;
pub mod normalised;
pub mod observer;
pub mod observers;
pub mod plan;
pub mod profiles;
pub mod secondary;
pub mod steady;
pub mod walls;

pub use context::DiagnosticsContext;
pub use normalised::NormalisedProfiles;
pub use observer::{Diagnostics, FrameReport, Observer, RunReport};
pub use plan::{DiagnosticsPlan, ObserverKind, Scales};
pub use profiles::{ZoneProfiles, Zones, zone_profiles, zone_profiles_of};
