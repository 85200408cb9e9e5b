//! Zero-gravity granular Couette cell (SPEC §1, §7.1-7.3): bumpy walls at
//! y = 0 and y = H moving at -U and +U, periodic in x and z, optional intruders.

use super::setup::{self, Setup, SetupError};
use super::{ScenarioFamily, require, wall_scales};
use crate::config::{ConfigError, Derived, Scenario, StopWhen};
use crate::diagnostics::{DiagnosticsPlan, ObserverKind, Scales};

/// The Couette family.
pub struct Couette;

/// Profiles, walls with slip, intruders with strips, V_y(x), MSD, layering.
pub const OBSERVERS: &[ObserverKind] = &[
    ObserverKind::GapProfiles,
    ObserverKind::Walls { slip: true },
    ObserverKind::Intruders { strips: true },
    ObserverKind::SecondaryFlow,
    ObserverKind::Msd,
    ObserverKind::Layering,
];

/// The requirements of a cell sheared between two bumpy walls, periodic in x and z.
pub fn check_sheared_cell(s: &Scenario) -> Result<(), ConfigError> {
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
    require(
        s.walls.lower_velocity != 0.0 || s.walls.upper_velocity != 0.0,
        "walls.upper_velocity",
        s.walls.upper_velocity,
        "a Couette cell needs a moving wall (U sets the velocity scale u/U)",
    )
}

/// The two-wall cell, filled and packed.
pub fn build_sheared_cell(s: &Scenario) -> Result<Setup, SetupError> {
    let d = Derived::new(s);
    let cell = setup::with_bumpy_walls(setup::periodic_cell(s, &d), s, &d);
    setup::fill_and_pack(s, d, cell)
}

impl ScenarioFamily for Couette {
    fn check(&self, s: &Scenario) -> Result<(), ConfigError> {
        check_sheared_cell(s)
    }

    fn build(&self, s: &Scenario) -> Result<Setup, SetupError> {
        build_sheared_cell(s)
    }

    fn scales(&self, s: &Scenario, d: &Derived) -> Scales {
        wall_scales(s, d)
    }

    fn plan(&self) -> DiagnosticsPlan {
        DiagnosticsPlan {
            observers: OBSERVERS,
            up_axis: 1,
        }
    }

    fn stop_conditions(&self) -> &'static [StopWhen] {
        &[StopWhen::Duration, StopWhen::IntruderCrossesCentre]
    }
}
