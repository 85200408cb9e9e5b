//! Zero-gravity granular Couette cell (SPEC §1, §7.1-7.3): bumpy walls at
//! y = 0 and y = H moving at -U and +U, periodic in x and z, optional intruders.

use super::{DiagnosticsPlan, require};
use crate::config::{ConfigError, Scenario};

pub const PLAN: DiagnosticsPlan = DiagnosticsPlan {
    intruder_strips: true,
    species_profiles: false,
    rise: false,
    velocity_map_axes: (0, 1),
};

pub fn check(s: &Scenario) -> Result<(), ConfigError> {
    require(
        s.walls.bumpy,
        "walls.bumpy",
        false,
        "a Couette cell (kind = \"couette\") needs bumpy walls",
    )?;
    require(
        !s.walls.floor,
        "walls.floor",
        true,
        "a Couette cell has no floor (use kind = \"annulus\")",
    )?;
    let periodic = |a: &str| s.geometry.periodic.iter().any(|p| p == a);
    require(
        periodic("x") && periodic("z"),
        "geometry.periodic",
        format!("{:?}", s.geometry.periodic),
        "a Couette cell is periodic in x and z",
    )?;
    Ok(())
}
