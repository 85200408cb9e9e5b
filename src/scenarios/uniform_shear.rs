//! Homogeneous simple shear in a fully periodic cell driven by Lees–Edwards
//! sliding images (Lees & Edwards 1972; Walton & Braun 1986; Campbell
//! 1989): `u_x = gamma_dot (y - L_y/2)`, no walls, no gravity. Starts from
//! the linear profile plus Maxwellian velocities; the bulk stress,
//! temperature and collision frequency are compared with the kinetic theory
//! of Lun et al. 1984 ([`crate::theory`]).

use super::setup::{self, Setup, SetupError};
use super::{ScenarioFamily, require};
use crate::config::{ConfigError, Derived, LeesEdwardsShear, Scenario};
use crate::diagnostics::{DiagnosticsPlan, ObserverKind, RunReport, Scales};
use crate::engine::Simulation;
use crate::engine::boundary::LeesEdwards;
use crate::engine::particles::Vec3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// The uniform-shear family.
pub struct UniformShear;

/// The bulk metrics (long-term means, normalised by `rho_p`, `d`, `gamma_dot`).
const METRICS: [&str; 8] = [
    "temperature_star",
    "pressure_star",
    "pressure_kinetic_star",
    "pressure_contact_star",
    "shear_stress_star",
    "stress_ratio",
    "collision_frequency_star",
    "flatness_x",
];

/// Stream of the velocity draws (the packing uses the scenario seed itself).
const VELOCITY_STREAM: u64 = 0x5EED_1EE5;

fn shear(s: &Scenario) -> Result<&LeesEdwardsShear, ConfigError> {
    s.lees_edwards.as_ref().ok_or_else(|| {
        ConfigError::invalid(
            "lees_edwards",
            "missing",
            "kind = \"uniform_shear\" needs a [lees_edwards] table with shear_rate [1/s]",
        )
    })
}

impl ScenarioFamily for UniformShear {
    fn check(&self, s: &Scenario) -> Result<(), ConfigError> {
        shear(s)?;
        require(
            !s.walls.bumpy,
            "walls.bumpy",
            true,
            "a uniform shear cell has no walls (set walls.bumpy = false)",
        )?;
        require(
            !s.walls.floor,
            "walls.floor",
            true,
            "a uniform shear cell has no floor",
        )?;
        require(
            s.geometry.periodic.len() == 3,
            "geometry.periodic",
            format!("{:?}", s.geometry.periodic),
            "a uniform shear cell is periodic in x, y and z",
        )?;
        require(
            s.gravity == [0.0; 3],
            "gravity",
            format!("{:?}", s.gravity),
            "a homogeneous shear cell has no gravity ([0, 0, 0])",
        )?;
        require(
            s.intruder.is_empty(),
            "intruder",
            s.intruder.len(),
            "a uniform shear cell takes no intruders",
        )
    }

    fn slides_images(&self) -> bool {
        true
    }

    fn build(&self, s: &Scenario) -> Result<Setup, SetupError> {
        let d = Derived::new(s);
        let cell = setup::periodic_cell(s, &d);
        let mut built = setup::fill_and_pack(s, d, cell)?;
        let le = shear(s).map_err(|e| SetupError::Placement(e.to_string()))?;
        let sim = &mut built.simulation;
        let domain = &mut sim.boundaries.domain;
        domain.sliding = LeesEdwards::new(le.shear_rate, domain.lengths.y);
        let thermal = le.initial_temperature_star.sqrt() * le.shear_rate * built.derived.diameter;
        start_velocities(sim, le.shear_rate, thermal, s.seed);
        Ok(built)
    }

    /// `U = gamma_dot L_y / 2` (the images' half speed), `gamma_dot`, `L_y`.
    fn scales(&self, s: &Scenario, d: &Derived) -> Scales {
        let rate = s.lees_edwards.as_ref().map_or(1.0, |l| l.shear_rate);
        Scales {
            velocity: 0.5 * rate * d.lengths[1],
            shear_rate: rate,
            gap: d.lengths[1],
        }
    }

    fn plan(&self) -> DiagnosticsPlan {
        DiagnosticsPlan {
            observers: &[ObserverKind::GapProfiles, ObserverKind::UniformShear],
            up_axis: 1,
        }
    }

    fn metric_names(&self) -> &'static [&'static str] {
        &METRICS
    }

    /// The common metrics and the long-term bulk figures of [`METRICS`].
    fn metrics(&self, report: &RunReport) -> Vec<(String, f64)> {
        let mut m = super::common_metrics(report);
        if let Some(u) = &report.uniform_shear {
            let g = &u.mean;
            let values = [
                g.temperature_star,
                g.pressure_star,
                g.pressure_kinetic_star,
                g.pressure_contact_star,
                g.shear_stress_star,
                g.stress_ratio,
                g.collision_frequency_star,
                g.flatness[0],
            ];
            m.extend(METRICS.iter().map(|n| n.to_string()).zip(values));
        }
        m
    }
}

/// `v = gamma_dot (y - L_y/2) x + c`, c Maxwellian with `thermal` [m/s]
/// per component and zero mean; no spin.
fn start_velocities(sim: &mut Simulation, shear_rate: f64, thermal: f64, seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ VELOCITY_STREAM);
    let n = sim.n_dynamic();
    let domain = sim.boundaries.domain;
    let y_centre = domain.lo.y + 0.5 * domain.lengths.y;
    let b = &mut sim.bodies;
    let mut draw = || -> f64 { StandardNormal.sample(&mut rng) };
    let c: Vec<Vec3> = (0..n)
        .map(|_| Vec3::new(draw(), draw(), draw()) * thermal)
        .collect();
    let mean = c.iter().fold(Vec3::zeros(), |a, x| a + x) / n.max(1) as f64;
    for (i, c) in c.iter().enumerate() {
        let profile = Vec3::new(shear_rate * (b.position[i].y - y_centre), 0.0, 0.0);
        b.velocity[i] = profile + c - mean;
        b.angular_velocity[i] = Vec3::zeros();
    }
}
