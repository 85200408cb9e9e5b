//! The fixed context of a run's diagnostics: zones, the family's scales,
//! the wall lattice for `Y_m`, averaging start and cadences (SPEC §5).

use super::plan::Scales;
use super::profiles::Zones;
use crate::config::{Derived, Scenario};
use crate::engine::Simulation;
use crate::engine::particles::species;

/// Fixed context of the diagnostics of one run.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DiagnosticsContext {
    pub zones: Zones,
    /// Velocity scale U for u/U [m/s] (the family's).
    pub velocity_scale: f64,
    /// Shear rate for normalisation [1/s] (the family's).
    pub shear_rate: f64,
    pub diameter: f64,
    pub density: f64,
    /// Gap H [m].
    pub gap: f64,
    pub lower_velocity: f64,
    pub upper_velocity: f64,
    /// Wall-sphere radius and in-plane hollow radius rho of the wall lattice, for Y_m.
    pub wall_radius: f64,
    pub hollow_radius: f64,
    /// Per-species profiles: (species id, name), when the scenario has several species.
    pub species: Vec<(u16, String)>,
    /// Fixed start of the long-term averages [s] (0 with `"steady"`).
    pub average_from: f64,
    /// Whether the averages start at the detected steady state.
    pub steady: bool,
    /// Strips along x for V_y(x).
    pub vy_strips: usize,
    pub msd_interval: f64,
    pub msd_max_lag: usize,
    /// Cell length along x [m].
    pub length_x: f64,
    /// Cell height along z [m] (the annulus bed's container).
    pub height: f64,
}

impl DiagnosticsContext {
    pub fn new(s: &Scenario, d: &Derived, sim: &Simulation, scales: Scales) -> Self {
        let [lx, h, lz] = d.lengths;
        let species = if s.species.len() > 1 {
            let diameters: Vec<f64> = s.species.iter().map(|x| x.diameter_d).collect();
            species::roles(&diameters)
                .into_iter()
                .zip(&s.species)
                .map(|(id, sp)| (id, sp.name.clone()))
                .collect()
        } else {
            vec![]
        };
        let radius = 0.5 * d.diameter;
        Self {
            zones: Zones {
                y0: 0.0,
                y1: h,
                count: s.run.zones,
                area: lx * lz,
            },
            velocity_scale: scales.velocity,
            shear_rate: scales.shear_rate,
            diameter: d.diameter,
            density: s.material.density,
            gap: h,
            lower_velocity: s.walls.lower_velocity,
            upper_velocity: s.walls.upper_velocity,
            wall_radius: d.wall_radius,
            hollow_radius: sim
                .boundaries
                .walls
                .first()
                .map(|w| w.hollow_radius(s.walls.arrangement))
                .unwrap_or(0.0),
            species,
            average_from: s.run.average_from.time().unwrap_or(0.0),
            steady: s.run.average_from.time().is_none(),
            vy_strips: if s.run.vy_strips > 0 {
                s.run.vy_strips
            } else {
                ((lx / radius).floor() as usize).max(1)
            },
            msd_interval: s.run.msd_interval,
            msd_max_lag: s.run.msd_max_lag,
            length_x: lx,
            height: lz,
        }
    }

    /// Closest approach `Y_m = sqrt((r + r_w)^2 - rho^2)` of a sphere of radius `r`
    /// to a wall plane, for the lattice actually built [m].
    pub fn closest_approach(&self, r: f64) -> f64 {
        ((r + self.wall_radius).powi(2) - self.hollow_radius.powi(2))
            .max(0.0)
            .sqrt()
    }

    /// Stress normalisation `rho d^2 gamma_dot^2` [Pa].
    pub fn stress_scale(&self) -> f64 {
        self.density * self.diameter.powi(2) * self.shear_rate.powi(2)
    }

    /// Temperature normalisation `d^2 gamma_dot^2` [m^2/s^2].
    pub fn temperature_scale(&self) -> f64 {
        (self.diameter * self.shear_rate).powi(2)
    }

    /// Force normalisation `rho d^4 (U/H)^2` [N].
    pub fn force_scale(&self) -> f64 {
        self.density * self.diameter.powi(4) * (self.velocity_scale / self.gap).powi(2)
    }
}
