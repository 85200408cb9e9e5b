//! Wall stresses and slip velocities (SPEC §5).

use crate::engine::Simulation;
use crate::engine::boundary::WallSide;
use crate::engine::particles::Vec3;

/// Stress a bumpy wall receives from the flow.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WallStress {
    /// Total contact force on the wall's spheres [N].
    pub force: Vec3,
    /// Normal stress: the force component pushing the wall away from the flow, per area [Pa].
    pub normal: f64,
    /// Shear stress: force along x per area [Pa].
    pub shear: f64,
}

/// Forces on each bumpy wall from the last force evaluation, per wall area `Lx Lz`.
pub fn wall_stresses(sim: &Simulation) -> Vec<WallStress> {
    let area = sim.boundaries.domain.lengths.x * sim.boundaries.domain.lengths.z;
    let nl = &sim.neighbours;
    sim.boundaries
        .walls
        .iter()
        .map(|wall| {
            let mut force = Vec3::zeros();
            for o in nl.contacts() {
                if wall.spheres.contains(&(o.j as usize)) {
                    force -= o.force;
                }
            }
            // The lower wall is pushed towards -y, the upper towards +y.
            let outward = match wall.side {
                WallSide::Lower => -1.0,
                WallSide::Upper => 1.0,
            };
            WallStress {
                force,
                normal: outward * force.y / area,
                shear: force.x / area,
            }
        })
        .collect()
}

/// Linear interpolation of a zone profile (values at `centres`) at `y`.
pub fn interpolate(centres: &[f64], values: &[f64], y: f64) -> f64 {
    match centres.len() {
        0 => 0.0,
        1 => values[0],
        n => {
            let k = centres
                .iter()
                .position(|&c| c > y)
                .unwrap_or(n - 1)
                .clamp(1, n - 1);
            let t = (y - centres[k - 1]) / (centres[k] - centres[k - 1]);
            values[k - 1] + t * (values[k] - values[k - 1])
        }
    }
}

/// Slip `(U_wall - u(y_wall ± sigma))/U_wall` at one mean diameter `sigma` from
/// the wall plane, with `u` interpolated from the zone profile.
pub fn slip(
    centres: &[f64],
    u_x: &[f64],
    wall_y: f64,
    wall_velocity: f64,
    sigma: f64,
    lower: bool,
) -> f64 {
    if wall_velocity == 0.0 {
        return 0.0;
    }
    let y = if lower {
        wall_y + sigma
    } else {
        wall_y - sigma
    };
    (wall_velocity - interpolate(centres, u_x, y)) / wall_velocity
}
