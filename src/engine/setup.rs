//! Builds a ready-to-run [`Simulation`] from a [`Scenario`]: cell, walls,
//! species counts from the solids fraction, intruders, packing.

use super::boundary::{BumpyWall, Domain, WallSide};
use super::contact::ContactModel;
use super::contact::walton_braun::WaltonBraun;
use super::contact::walton_tangential::WaltonTangential;
use super::contact::{LinearHistory, LinearLaw, LinearSpringDashpot, WaltonLaw};
use super::packing::{PackingReport, Region, grow_radii, place_random};
use super::particles::{Bodies, Vec3, species};
use super::simulation::Simulation;
use crate::config::{ContactModelKind, Derived, IntruderStart, Scenario, UnloadingKind};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Why a scenario could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    #[error("{0}")]
    Placement(String),
    #[error("initial packing failed: {0}")]
    Packing(#[from] super::stability::Instability),
}

/// A built scenario and how its packing went.
#[derive(Debug)]
pub struct Setup {
    pub simulation: Simulation,
    pub derived: Derived,
    pub packing: PackingReport,
    /// Number of free spheres of each flow species, in scenario order.
    pub species_counts: Vec<usize>,
}

/// The contact model a scenario selects.
pub fn contact_model(s: &Scenario, d: &Derived) -> ContactModel {
    let e = s.material.restitution;
    let mu = s.material.friction;
    match s.contact.model {
        ContactModelKind::WaltonBraun => ContactModel::Walton(WaltonLaw {
            normal: match s.contact.unloading {
                UnloadingKind::Constant => WaltonBraun::constant(d.k1, e),
                UnloadingKind::Variable => WaltonBraun::variable(d.k1, s.contact.unloading_slope),
            },
            tangential: WaltonTangential::new(d.kt0, mu),
        }),
        ContactModelKind::Linear => ContactModel::Linear(LinearLaw {
            normal: LinearSpringDashpot {
                kn: d.k1,
                eta_n: d.eta_n,
                limit_damping: s.contact.limit_damping,
            },
            tangential: LinearHistory::new(d.kt0, mu),
        }),
    }
}

/// Builds the simulation of a scenario, packs it, and returns it at t = 0.
pub fn build(s: &Scenario) -> Result<Setup, SetupError> {
    let derived = Derived::new(s);
    let d = derived.diameter;
    let [lx, h, lz] = derived.lengths;
    let periodic = [
        s.geometry.periodic.iter().any(|a| a == "x"),
        s.geometry.periodic.iter().any(|a| a == "y"),
        s.geometry.periodic.iter().any(|a| a == "z"),
    ];
    let r_w = derived.wall_radius;
    let (lo_y, len_y) = if s.walls.bumpy {
        (-r_w, h + 2.0 * r_w)
    } else {
        (0.0, h)
    };
    let domain = Domain {
        lo: Vec3::new(0.0, lo_y, 0.0),
        lengths: Vec3::new(lx, len_y, lz),
        periodic,
    };
    let floor_z = s.walls.floor.then_some(0.0);
    let bed_height = if s.walls.floor && s.packing.bed_height_d > 0.0 {
        s.packing.bed_height_d * d
    } else {
        lz
    };
    let rho = s.material.density;

    // Wall geometry first (needed for intruder placement); the spheres are
    // appended after the free spheres.
    let mut wall_bodies = Bodies::default();
    let mut walls = Vec::new();
    if s.walls.bumpy {
        for (side, y, v) in [
            (WallSide::Lower, 0.0, s.walls.lower_velocity),
            (WallSide::Upper, h, s.walls.upper_velocity),
        ] {
            walls.push(BumpyWall::build(
                &mut wall_bodies,
                side,
                y,
                v,
                s.walls.arrangement,
                r_w,
                rho,
                lx,
                lz,
                periodic[2],
            ));
        }
    }

    let mut bodies = Bodies::default();
    let mut fixed: Vec<(Vec3, f64)> = Vec::new();
    let mut intruders = Vec::new();
    let mut solids_left = s.packing.solids_fraction * lx * h * bed_height;
    for intruder in &s.intruder {
        let radius = 0.5 * intruder.size_ratio * d;
        let y_m = walls
            .first()
            .map(|w| w.closest_approach(s.walls.arrangement, r_w, radius))
            .unwrap_or(radius);
        let gap = 1e-3 * d;
        let position = match (intruder.position_d, intruder.start) {
            (Some(p), _) => Vec3::new(p[0], p[1], p[2]) * d,
            (None, IntruderStart::LowerWall | IntruderStart::UpperWall) if !walls.is_empty() => {
                let (side, y) = if intruder.start == IntruderStart::LowerWall {
                    (0, y_m + gap)
                } else {
                    (1, h - y_m - gap)
                };
                let (x, z) = walls[side].hollow_near(s.walls.arrangement, 0.5 * lx, 0.5 * lz);
                Vec3::new(x, y, z)
            }
            (None, IntruderStart::Floor) => Vec3::new(0.5 * lx, 0.5 * h, radius + gap),
            (None, _) => Vec3::new(0.5 * lx, 0.5 * h, 0.5 * lz),
        };
        let i = match (intruder.mass_ratio, intruder.density_ratio) {
            (Some(mr), _) => bodies.push_dynamic_with_mass(
                position,
                radius,
                mr * derived.flow_mass,
                species::INTRUDER,
            ),
            (None, dr) => {
                bodies.push_dynamic(position, radius, rho * dr.unwrap_or(1.0), species::INTRUDER)
            }
        };
        solids_left -= 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
        fixed.push((position, radius));
        intruders.push(i);
    }
    let solids_left = solids_left.max(0.0);

    // Flow species: counts from their share of the solids volume.
    let default_species = [crate::config::Species {
        name: "flow".into(),
        diameter_d: 1.0,
        density: None,
        volume_share: 1.0,
    }];
    let species_list: &[crate::config::Species] = if s.species.is_empty() {
        &default_species
    } else {
        &s.species
    };
    let d_min = species_list
        .iter()
        .map(|sp| sp.diameter_d)
        .fold(f64::INFINITY, f64::min);
    let d_max = species_list
        .iter()
        .map(|sp| sp.diameter_d)
        .fold(0.0, f64::max);
    let mut target_radius = vec![];
    let mut density = vec![];
    let mut ids = vec![];
    let mut species_counts = vec![];
    for sp in species_list {
        let radius = 0.5 * sp.diameter_d * d;
        let volume = 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
        let count = (sp.volume_share * solids_left / volume).round() as usize;
        let id = if species_list.len() == 1 {
            species::FLOW
        } else if sp.diameter_d == d_min {
            species::SMALL
        } else if sp.diameter_d == d_max {
            species::LARGE
        } else {
            species::FLOW
        };
        species_counts.push(count);
        for _ in 0..count {
            target_radius.push(radius);
            density.push(sp.density.unwrap_or(rho));
            ids.push(id);
        }
    }

    // Random placement at reduced radii inside the free region.
    let f0 = s.packing.initial_radius_fraction;
    let r_place_max = target_radius.iter().copied().fold(0.0, f64::max) * f0;
    let margin = if s.walls.bumpy {
        r_w + r_place_max
    } else {
        0.0
    };
    let z_lo = if s.walls.floor { r_place_max } else { 0.0 };
    let z_hi = if s.walls.floor {
        bed_height - r_place_max
    } else {
        lz
    };
    let region = Region {
        lo: Vec3::new(0.0, margin, z_lo),
        hi: Vec3::new(lx, h - margin, z_hi),
    };
    let mut rng = ChaCha8Rng::seed_from_u64(s.seed);
    let place_radii: Vec<f64> = target_radius.iter().map(|r| r * f0).collect();
    let positions = place_random(
        &mut rng,
        &place_radii,
        region,
        &fixed,
        periodic,
        domain.lengths,
    )
    .map_err(|e| {
        SetupError::Placement(format!(
            "{e}; lower packing.solids_fraction or packing.initial_radius_fraction"
        ))
    })?;
    for (k, p) in positions.into_iter().enumerate() {
        bodies.push_dynamic(p, target_radius[k], density[k], ids[k]);
    }
    for k in 0..wall_bodies.len() {
        bodies.push_wall(
            wall_bodies.position[k],
            wall_bodies.velocity[k],
            wall_bodies.radius[k],
            rho,
        );
    }
    let n_intruders = intruders.len();
    let offset = bodies.n_dynamic;
    for w in &mut walls {
        w.spheres = (w.spheres.start + offset)..(w.spheres.end + offset);
    }

    let model = contact_model(s, &derived);
    let gravity = Vec3::new(s.gravity[0], s.gravity[1], s.gravity[2]);
    let mut sim = Simulation::new(
        bodies,
        domain,
        walls,
        floor_z,
        gravity,
        model,
        derived.dt,
        s.geometry.skin_d * d,
        d,
    );
    sim.overlap_limit_d = s.run.max_overlap_d;
    sim.intruders = intruders;
    let all_targets: Vec<f64> = sim.bodies.radius[..sim.n_dynamic()].to_vec();
    let pinned: Vec<usize> = (0..n_intruders).collect();
    let packing = grow_radii(
        &mut sim,
        &all_targets,
        &pinned,
        f0,
        s.packing.growth_steps,
        s.packing.relax_steps,
    )?;
    // Memory order = spatial order, for cache locality (histories are empty here).
    sim.sort_free_spheres_by_cell();
    Ok(Setup {
        simulation: sim,
        derived,
        packing,
        species_counts,
    })
}
