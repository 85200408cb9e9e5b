//! Binary mixture in the zero-gravity Couette cell (SPEC §7.4): two species
//! well mixed at t = 0; small spheres gather at the walls, large in the centre.

use super::{DiagnosticsPlan, require};
use crate::config::{ConfigError, Scenario};

pub const PLAN: DiagnosticsPlan = DiagnosticsPlan {
    intruder_strips: false,
    species_profiles: true,
    rise: false,
    velocity_map_axes: (0, 1),
};

pub fn check(s: &Scenario) -> Result<(), ConfigError> {
    super::couette::check(s)?;
    require(
        s.species.len() == 2,
        "species",
        s.species.len(),
        "a binary mixture (kind = \"binary\") has exactly two [[species]] tables",
    )?;
    require(
        s.species[0].diameter_d != s.species[1].diameter_d,
        "species[1].diameter_d",
        s.species[1].diameter_d,
        "the two species of a binary mixture must differ in size",
    )
}
