//! Diagnostics computed from the simulation state (SPEC §5).

pub mod profiles;

pub use profiles::{ZoneProfiles, zone_profiles};
