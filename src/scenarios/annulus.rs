//! Gravity annulus slice (SPEC §1, §7.5): x periodic (shear), a bumpy inner
//! wall at y = 0 moving at +U, a fixed bumpy outer wall at y = D, a floor at
//! z = 0, open top, gravity along -z; intruders start on the floor and rise.

use super::{DiagnosticsPlan, require};
use crate::config::{ConfigError, Scenario};

pub const PLAN: DiagnosticsPlan = DiagnosticsPlan {
    intruder_strips: false,
    species_profiles: false,
    rise: true,
    velocity_map_axes: (1, 2),
};

pub fn check(s: &Scenario) -> Result<(), ConfigError> {
    require(
        s.walls.bumpy,
        "walls.bumpy",
        false,
        "the annulus slice needs its two bumpy walls",
    )?;
    require(
        s.walls.floor,
        "walls.floor",
        false,
        "the annulus slice needs walls.floor = true",
    )?;
    require(
        s.gravity[2] < 0.0,
        "gravity",
        format!("{:?}", s.gravity),
        "the annulus slice needs gravity along -z, e.g. [0, 0, -9.81]",
    )?;
    require(
        s.geometry.periodic == ["x"],
        "geometry.periodic",
        format!("{:?}", s.geometry.periodic),
        "the annulus slice is periodic in x only",
    )?;
    require(
        s.walls.upper_velocity == 0.0,
        "walls.upper_velocity",
        s.walls.upper_velocity,
        "the outer wall of the annulus slice is fixed (0)",
    )?;
    require(
        s.packing.bed_height_d > 0.0,
        "packing.bed_height_d",
        s.packing.bed_height_d,
        "must give the bed depth (> 0) for the annulus slice",
    )?;
    require(
        s.packing.bed_height_d <= s.geometry.depth_z_d,
        "packing.bed_height_d",
        s.packing.bed_height_d,
        "must be <= geometry.depth_z_d (the cell height)",
    )
}
