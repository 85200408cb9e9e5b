//! A fully periodic box without walls (gases, tests).

use super::setup::{self, Setup, SetupError};
use super::{ScenarioFamily, require};
use crate::config::{ConfigError, Derived, Scenario};
use crate::diagnostics::{DiagnosticsPlan, ObserverKind, Scales};

/// The periodic-box family.
pub struct PeriodicBox;

impl ScenarioFamily for PeriodicBox {
    fn check(&self, s: &Scenario) -> Result<(), ConfigError> {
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

    fn build(&self, s: &Scenario) -> Result<Setup, SetupError> {
        let d = Derived::new(s);
        let cell = setup::periodic_cell(s, &d);
        setup::fill_and_pack(s, d, cell)
    }

    /// No imposed shear: unit scales, so the profiles are in SI (u in m/s,
    /// T in m^2/s^2, P in Pa / (rho d^2)).
    fn scales(&self, _s: &Scenario, d: &Derived) -> Scales {
        Scales {
            velocity: 1.0,
            shear_rate: 1.0,
            gap: d.lengths[1],
        }
    }

    fn plan(&self) -> DiagnosticsPlan {
        DiagnosticsPlan {
            observers: &[ObserverKind::GapProfiles, ObserverKind::Msd],
            up_axis: 1,
        }
    }
}
