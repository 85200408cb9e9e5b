//! Energies (SPEC §5): translational fluctuation, rotational, elastic.

use super::profiles::Zones;
use crate::engine::Simulation;
use crate::engine::particles::Vec3;

/// Energies of the free spheres [J].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Energies {
    /// `sum m v^2 / 2`.
    pub kinetic: f64,
    /// `sum m u'^2 / 2` with `u'` relative to the zone mean velocity.
    pub fluctuation: f64,
    /// `sum I w^2 / 2`.
    pub rotational: f64,
    /// Elastic energy stored in the contacts (loading branch `K1 alpha^2 / 2`).
    pub elastic: f64,
}

/// Energies, with fluctuations relative to `mean_velocity` per zone.
pub fn energies(sim: &Simulation, zones: &Zones, mean_velocity: &[Vec3]) -> Energies {
    let b = &sim.bodies;
    let (kinetic, rotational) = sim.kinetic_energy();
    let fluctuation = (0..b.n_dynamic)
        .map(|i| {
            let u = zones
                .index(b.position[i].y)
                .map(|k| mean_velocity[k])
                .unwrap_or_else(Vec3::zeros);
            0.5 * b.mass[i] * (b.velocity[i] - u).norm_squared()
        })
        .sum();
    Energies {
        kinetic,
        fluctuation,
        rotational,
        elastic: sim.elastic_energy(),
    }
}
