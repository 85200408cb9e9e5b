//! A fully periodic box without walls (gases, tests).

use super::{DiagnosticsPlan, require};
use crate::config::{ConfigError, Scenario};

pub const PLAN: DiagnosticsPlan = DiagnosticsPlan {
    intruder_strips: false,
    species_profiles: false,
    rise: false,
    velocity_map_axes: (0, 1),
};

pub fn check(s: &Scenario) -> Result<(), ConfigError> {
    require(
        !s.walls.bumpy,
        "walls.bumpy",
        true,
        "a periodic box (kind = \"box\") has no walls",
    )?;
    require(
        s.geometry.periodic.len() == 3,
        "geometry.periodic",
        format!("{:?}", s.geometry.periodic),
        "a periodic box is periodic in x, y and z",
    )
}
