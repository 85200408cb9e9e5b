//! Binary mixture in the zero-gravity Couette cell (SPEC §7.4): two species
//! well mixed at t = 0; small spheres gather at the walls, large in the centre.

use super::couette::{Couette, OBSERVERS as COUETTE, check_sheared_cell};
use super::setup::{Setup, SetupError};
use super::{ScenarioFamily, common_metrics, require};
use crate::config::{ConfigError, Derived, Scenario, StopWhen};
use crate::diagnostics::{DiagnosticsPlan, ObserverKind, RunReport, Scales};

/// The binary-mixture family.
pub struct Binary;

/// The Couette observers, then the per-species profiles and the segregation index.
const OBSERVERS: &[ObserverKind] = &[
    COUETTE[0],
    COUETTE[1],
    COUETTE[2],
    COUETTE[3],
    COUETTE[4],
    ObserverKind::Species,
];

impl ScenarioFamily for Binary {
    fn check(&self, s: &Scenario) -> Result<(), ConfigError> {
        check_sheared_cell(s)?;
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

    fn build(&self, s: &Scenario) -> Result<Setup, SetupError> {
        Couette.build(s)
    }

    fn scales(&self, s: &Scenario, d: &Derived) -> Scales {
        Couette.scales(s, d)
    }

    fn plan(&self) -> DiagnosticsPlan {
        DiagnosticsPlan {
            observers: OBSERVERS,
            ..Couette.plan()
        }
    }

    fn stop_conditions(&self) -> &'static [StopWhen] {
        Couette.stop_conditions()
    }

    fn metrics(&self, report: &RunReport) -> Vec<(String, f64)> {
        let mut m = common_metrics(report);
        if let Some(i) = report.segregation_index {
            m.push(("segregation_index".into(), i));
        }
        if let Some(t) = report.segregation_time_90 {
            m.push(("segregation_time_90".into(), t));
        }
        if let Some([wall, centre]) = report.large_share_wall_centre {
            m.push(("large_fraction_wall".into(), wall));
            m.push(("large_fraction_centre".into(), centre));
        }
        m
    }
}
