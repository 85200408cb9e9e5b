//! Scenario modules (SPEC §1, §7): what each family of scenario requires of
//! the common schema, and which diagnostics matter for it. One file each.

pub mod annulus;
pub mod binary;
pub mod couette;
pub mod periodic_box;

use crate::config::{ConfigError, Scenario, ScenarioKind};

/// Which of the diagnostics a scenario family records.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DiagnosticsPlan {
    /// Intruder contacts per strip, collision angles, T_c.
    pub intruder_strips: bool,
    /// Profiles per species.
    pub species_profiles: bool,
    /// Intruder height and rise time over the bed.
    pub rise: bool,
    /// Axes (columns, rows) of the mean-removed velocity map: XY or YZ.
    pub velocity_map_axes: (usize, usize),
}

/// Checks the family-specific requirements of a scenario.
pub fn check(s: &Scenario) -> Result<(), ConfigError> {
    match s.kind {
        ScenarioKind::Couette => couette::check(s),
        ScenarioKind::Binary => binary::check(s),
        ScenarioKind::Annulus => annulus::check(s),
        ScenarioKind::Box => periodic_box::check(s),
    }
}

/// The diagnostics of a scenario family.
pub fn plan(kind: ScenarioKind) -> DiagnosticsPlan {
    match kind {
        ScenarioKind::Couette => couette::PLAN,
        ScenarioKind::Binary => binary::PLAN,
        ScenarioKind::Annulus => annulus::PLAN,
        ScenarioKind::Box => periodic_box::PLAN,
    }
}

pub(crate) fn require(
    ok: bool,
    key: &str,
    value: impl std::fmt::Display,
    allowed: &str,
) -> Result<(), ConfigError> {
    if ok {
        Ok(())
    } else {
        Err(ConfigError::invalid(key, value, allowed))
    }
}
