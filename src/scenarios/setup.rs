//! Setup steps a family composes into its `build` (as MercuryDPM's Chute
//! composes `setupSideWalls` and `createBottom`): the periodic cell, bumpy
//! walls, a floor, then intruders, flow species and the packing (SPEC §4).

use crate::config::{ContactModelKind, Derived, IntruderStart, Scenario, Species, UnloadingKind};
use crate::engine::boundary::{Boundaries, BumpyWall, Domain, Floor, WallSide};
use crate::engine::contact::walton_braun::WaltonBraun;
use crate::engine::contact::walton_tangential::WaltonTangential;
use crate::engine::contact::{
    ContactModel, LinearHistory, LinearLaw, LinearSpringDashpot, WaltonLaw,
};
use crate::engine::packing::{PackingReport, Region, grow_radii, place_random};
use crate::engine::particles::{Bodies, Vec3, species};
use crate::engine::{Simulation, StepParameters};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

/// Why a scenario could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    #[error("{0}")]
    Placement(String),
    #[error("initial packing failed: {0}")]
    Packing(#[from] crate::engine::Instability),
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

/// The cell before it is filled: boundaries, the wall spheres (appended
/// after the free spheres), and the height the flow spheres fill.
#[derive(Debug)]
pub struct Cell {
    pub domain: Domain,
    pub walls: Vec<BumpyWall>,
    pub wall_bodies: Bodies,
    pub floor_z: Option<f64>,
    /// Height of the filled region along z [m] (the bed depth over a floor).
    pub fill_height: f64,
}

/// The contact model a scenario selects (SPEC §3).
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

/// The cell `Lx x H x Lz` at the origin, periodic on the scenario's axes, no walls.
pub fn periodic_cell(s: &Scenario, d: &Derived) -> Cell {
    let [lx, h, lz] = d.lengths;
    let axis = |a: &str| s.geometry.periodic.iter().any(|p| p == a);
    Cell {
        domain: Domain {
            lo: Vec3::zeros(),
            lengths: Vec3::new(lx, h, lz),
            periodic: [axis("x"), axis("y"), axis("z")],
            sliding: Default::default(),
        },
        walls: Vec::new(),
        wall_bodies: Bodies::default(),
        floor_z: None,
        fill_height: lz,
    }
}

/// Adds the two bumpy walls at y = 0 and y = H (SPEC §1), moving at the
/// scenario's wall speeds; the cell grows by a wall radius on each side.
pub fn with_bumpy_walls(mut cell: Cell, s: &Scenario, d: &Derived) -> Cell {
    let [lx, h, lz] = d.lengths;
    let r_w = d.wall_radius;
    cell.domain.lo.y = -r_w;
    cell.domain.lengths.y = h + 2.0 * r_w;
    for (side, y, v) in [
        (WallSide::Lower, 0.0, s.walls.lower_velocity),
        (WallSide::Upper, h, s.walls.upper_velocity),
    ] {
        cell.walls.push(BumpyWall::build(
            &mut cell.wall_bodies,
            side,
            y,
            v,
            s.walls.arrangement,
            r_w,
            s.material.density,
            lx,
            lz,
            cell.domain.periodic[2],
        ));
    }
    cell
}

/// Adds the floor z = 0 (SPEC §1, annulus); the flow fills the bed depth.
pub fn with_floor(mut cell: Cell, s: &Scenario, d: &Derived) -> Cell {
    cell.floor_z = Some(0.0);
    if s.packing.bed_height_d > 0.0 {
        cell.fill_height = s.packing.bed_height_d * d.diameter;
    }
    cell
}

/// Fills the cell (intruders, then the flow species by their share of the
/// solids volume), packs it by radius growth and sorts it in cell order.
pub fn fill_and_pack(s: &Scenario, derived: Derived, cell: Cell) -> Result<Setup, SetupError> {
    let mut bodies = Bodies::default();
    let (fixed, intruders) = place_intruders(s, &derived, &cell, &mut bodies);
    let [lx, h, _] = derived.lengths;
    let solids_left = fixed.iter().fold(
        s.packing.solids_fraction * lx * h * cell.fill_height,
        |left, (_, r)| left - 4.0 / 3.0 * PI * r.powi(3),
    );
    let flow = flow_spheres(s, &derived, solids_left.max(0.0));
    let f0 = s.packing.initial_radius_fraction;
    let region = fill_region(&cell, &derived, &flow.radius, f0);
    let mut rng = ChaCha8Rng::seed_from_u64(s.seed);
    let place_radii: Vec<f64> = flow.radius.iter().map(|r| r * f0).collect();
    let periodic = cell.domain.periodic;
    let positions = place_random(
        &mut rng,
        &place_radii,
        region,
        &fixed,
        periodic,
        cell.domain.lengths,
    )
    .map_err(|e| {
        SetupError::Placement(format!(
            "{e}; lower packing.solids_fraction or packing.initial_radius_fraction"
        ))
    })?;
    for (k, p) in positions.into_iter().enumerate() {
        bodies.push_dynamic(p, flow.radius[k], flow.density[k], flow.id[k]);
    }
    let mut sim = assemble(s, &derived, cell, bodies);
    sim.intruders = intruders;
    let n_intruders = sim.intruders.len();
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
        species_counts: flow.counts,
    })
}

/// Places the intruders (SPEC §1: at the closest approach `Y_m` to a wall, on
/// the floor, on the centre plane or where given); returns them as fixed
/// spheres for the placement and their indices.
fn place_intruders(
    s: &Scenario,
    derived: &Derived,
    cell: &Cell,
    bodies: &mut Bodies,
) -> (Vec<(Vec3, f64)>, Vec<usize>) {
    let d = derived.diameter;
    let [lx, _, lz] = derived.lengths;
    let mut fixed = Vec::new();
    let mut indices = Vec::new();
    for intruder in &s.intruder {
        let radius = 0.5 * intruder.size_ratio * d;
        let centre = (0.5 * lx, 0.5 * lz);
        let position = intruder_position(s, derived, &cell.walls, intruder, radius, centre);
        let i = match (intruder.mass_ratio, intruder.density_ratio) {
            (Some(mr), _) => bodies.push_dynamic_with_mass(
                position,
                radius,
                mr * derived.flow_mass,
                species::INTRUDER,
            ),
            (None, dr) => bodies.push_dynamic(
                position,
                radius,
                s.material.density * dr.unwrap_or(1.0),
                species::INTRUDER,
            ),
        };
        fixed.push((position, radius));
        indices.push(i);
    }
    (fixed, indices)
}

/// Start position of one intruder of radius `radius` [m]: where given, else
/// at its closest approach `Y_m` to a wall in the hollow nearest to `(x, z)`,
/// on the floor or on the centre plane at `(x, z)`.
pub fn intruder_position(
    s: &Scenario,
    derived: &Derived,
    walls: &[BumpyWall],
    intruder: &crate::config::Intruder,
    radius: f64,
    (x, z): (f64, f64),
) -> Vec3 {
    let d = derived.diameter;
    let h = derived.lengths[1];
    let arrangement = s.walls.arrangement;
    let y_m = walls
        .first()
        .map(|w| w.closest_approach(arrangement, derived.wall_radius, radius))
        .unwrap_or(radius);
    let gap = 1e-3 * d;
    match (intruder.position_d, intruder.start) {
        (Some(p), _) => Vec3::new(p[0], p[1], p[2]) * d,
        (None, IntruderStart::LowerWall | IntruderStart::UpperWall) if !walls.is_empty() => {
            let (side, y) = if intruder.start == IntruderStart::LowerWall {
                (0, y_m + gap)
            } else {
                (1, h - y_m - gap)
            };
            let (x, z) = walls[side].hollow_near(arrangement, x, z);
            Vec3::new(x, y, z)
        }
        (None, IntruderStart::Floor) => Vec3::new(x, 0.5 * h, radius + gap),
        (None, _) => Vec3::new(x, 0.5 * h, z),
    }
}

/// Target radius, density and species id of every flow sphere.
struct FlowSpheres {
    radius: Vec<f64>,
    density: Vec<f64>,
    id: Vec<u16>,
    counts: Vec<usize>,
}

/// Flow spheres by species: counts from each share of the solids volume `solids` [m^3].
fn flow_spheres(s: &Scenario, derived: &Derived, solids: f64) -> FlowSpheres {
    let default_species = [Species {
        name: "flow".into(),
        diameter_d: 1.0,
        density: None,
        volume_share: 1.0,
    }];
    let list: &[Species] = if s.species.is_empty() {
        &default_species
    } else {
        &s.species
    };
    let mut flow = FlowSpheres {
        radius: vec![],
        density: vec![],
        id: vec![],
        counts: vec![],
    };
    let diameters: Vec<f64> = list.iter().map(|sp| sp.diameter_d).collect();
    for (sp, id) in list.iter().zip(species::roles(&diameters)) {
        let radius = 0.5 * sp.diameter_d * derived.diameter;
        let volume = 4.0 / 3.0 * PI * radius.powi(3);
        let count = (sp.volume_share * solids / volume).round() as usize;
        flow.counts.push(count);
        for _ in 0..count {
            flow.radius.push(radius);
            flow.density.push(sp.density.unwrap_or(s.material.density));
            flow.id.push(id);
        }
    }
    flow
}

/// Where the centres are drawn: clear of the wall spheres in y and of the
/// floor and the bed surface in z, for spheres placed at `f0` of their radius.
fn fill_region(cell: &Cell, derived: &Derived, radius: &[f64], f0: f64) -> Region {
    let [lx, h, lz] = derived.lengths;
    let r_place_max = radius.iter().copied().fold(0.0, f64::max) * f0;
    let margin = if cell.walls.is_empty() {
        0.0
    } else {
        derived.wall_radius + r_place_max
    };
    let (z_lo, z_hi) = match cell.floor_z {
        Some(_) => (r_place_max, cell.fill_height - r_place_max),
        None => (0.0, lz),
    };
    Region {
        lo: Vec3::new(0.0, margin, z_lo),
        hi: Vec3::new(lx, h - margin, z_hi),
    }
}

/// The simulation of the filled cell: wall spheres after the free spheres,
/// boundaries, contact model and step parameters of the scenario.
fn assemble(s: &Scenario, derived: &Derived, cell: Cell, mut bodies: Bodies) -> Simulation {
    let wb = &cell.wall_bodies;
    for k in 0..wb.len() {
        bodies.push_wall(
            wb.position[k],
            wb.velocity[k],
            wb.radius[k],
            s.material.density,
        );
    }
    let offset = bodies.n_dynamic;
    let mut walls = cell.walls;
    for w in &mut walls {
        w.spheres = (w.spheres.start + offset)..(w.spheres.end + offset);
    }
    let d = derived.diameter;
    let params = StepParameters {
        dt: derived.dt,
        gravity: Vec3::new(s.gravity[0], s.gravity[1], s.gravity[2]),
        skin: s.geometry.skin_d * d,
        diameter: d,
        overlap_limit_d: s.run.max_overlap_d,
    };
    let boundaries = Boundaries {
        domain: cell.domain,
        walls,
        floor: cell.floor_z.map(|z| Floor::new(z, bodies.n_dynamic)),
    };
    Simulation::new(bodies, boundaries, contact_model(s, derived), params)
}
