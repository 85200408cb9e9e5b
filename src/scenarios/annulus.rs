//! Gravity annulus slice (SPEC §1, §7.5): x periodic (shear), a bumpy inner
//! wall at y = 0 moving at +U, a fixed bumpy outer wall at y = D, a floor at
//! z = 0, open top, gravity along -z; intruders start on the floor and rise.

use super::setup::{self, Setup, SetupError};
use super::{ScenarioFamily, common_metrics, require, wall_scales};
use crate::config::{ConfigError, Derived, Scenario, StopWhen};
use crate::diagnostics::{DiagnosticsPlan, ObserverKind, RunReport, Scales};

/// The annulus family.
pub struct Annulus;

impl ScenarioFamily for Annulus {
    fn check(&self, s: &Scenario) -> Result<(), ConfigError> {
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
            s.walls.lower_velocity != 0.0,
            "walls.lower_velocity",
            s.walls.lower_velocity,
            "the inner wall of the annulus slice must move (U sets u/U)",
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

    fn build(&self, s: &Scenario) -> Result<Setup, SetupError> {
        let d = Derived::new(s);
        let cell = setup::with_bumpy_walls(setup::periodic_cell(s, &d), s, &d);
        let cell = setup::with_floor(cell, s, &d);
        setup::fill_and_pack(s, d, cell)
    }

    /// U the inner wall speed, shear rate U/D, D the gap.
    fn scales(&self, s: &Scenario, d: &Derived) -> Scales {
        wall_scales(s, d)
    }

    fn plan(&self) -> DiagnosticsPlan {
        DiagnosticsPlan {
            observers: &[
                ObserverKind::GapProfiles,
                ObserverKind::Walls { slip: false },
                ObserverKind::Intruders { strips: false },
                ObserverKind::Bed,
                ObserverKind::Msd,
            ],
            up_axis: 2,
        }
    }

    fn stop_conditions(&self) -> &'static [StopWhen] {
        &[StopWhen::Duration, StopWhen::IntruderReachesSurface]
    }

    fn metrics(&self, report: &RunReport) -> Vec<(String, f64)> {
        let mut m = common_metrics(report);
        if let Some(h) = report.bed_height {
            m.push(("bed_height".into(), h));
        }
        if let Some(v) = report.yz_vz_inner_over_u {
            m.push(("yz_vz_inner_over_u".into(), v));
        }
        let surfaced = report.intruders.iter().filter(|i| i.rise_time.is_some());
        m.push(("intruders_surfaced".into(), surfaced.count() as f64));
        m
    }
}
