//! Diagnostics computed inside the run (SPEC §5): zone profiles, stresses,
//! energies, walls, intruder, MSD, secondary flow, long-term averages.

pub mod energy;
pub mod intruder;
pub mod msd;
pub mod observer;
pub mod profiles;
pub mod secondary;
pub mod walls;

pub use observer::{Diagnostics, DiagnosticsContext, FrameReport, NormalisedProfiles, RunReport};
pub use profiles::{ZoneProfiles, Zones, zone_profiles, zone_profiles_of};
