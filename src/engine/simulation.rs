//! The simulation state and its time step: neighbour upkeep, pair forces,
//! leapfrog integration, moving walls, stability checks.

use super::boundary::Boundaries;
use super::contact::lanes::LaneWidth;
use super::contact::{ContactHistory, ContactLaw, ContactModel};
use super::counters::{Laps, StepCounters};
use super::forces::ForceReport;
use super::integrator::{IntegrationReport, StepContext};
use super::neighbours::{FLOOR, ForceBlock, NeighbourList};
use super::parameters::StepParameters;
use super::particles::{Bodies, Vec3};
use super::stability::{Instability, arr};
use super::step_region::{RegionScratch, StepInputs, forces_and_drift};
use super::team::{Team, with_team};

/// The largest free-sphere displacement since the last build is measured
/// exactly at every this many steps; in between it is bounded by `max |v| dt`
/// per step (the drift then reads no stored displacement).
pub const EXACT_REACH_EVERY: u64 = 16;

/// Everything that evolves, plus the fixed parameters of the run.
/// Serialisable for checkpoints; wall-clock timers are not saved.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Simulation {
    pub bodies: Bodies,
    pub boundaries: Boundaries,
    pub model: ContactModel,
    pub params: StepParameters,
    pub neighbours: NeighbourList,
    /// Simulated time [s].
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    /// Allowed region on non-periodic axes.
    pub bounds: (Vec3, Vec3),
    /// Indices of intruders (free spheres).
    pub intruders: Vec<usize>,
    /// Largest overlap of the last step [m].
    pub last_max_overlap: f64,
    /// Largest overlap since the start (or the last reset) [m].
    pub peak_overlap: f64,
    /// Extra reach from radius growth since the last build (packing) [m]
    /// ([`Self::radii_grew_by`]).
    growth_since_build: f64,
    /// Sphere–sphere collisions begun since the start (contacts that touch
    /// at a step and did not at the one before).
    pub collisions: u64,
    /// Time spent per stage since the start (or a reset).
    #[serde(skip)]
    pub counters: StepCounters,
    /// Contacts per SIMD evaluation of the law (the widest this CPU runs;
    /// the bits do not depend on it).
    #[serde(skip)]
    pub lane_width: LaneWidth,
    /// Free sphere positions at the last neighbour build.
    build_position: Vec<Vec3>,
    /// Upper bound on the displacement of any free sphere since the last
    /// build [m]: measured every [`EXACT_REACH_EVERY`] steps, else grown by
    /// `max |v| dt` per step.
    free_reach: f64,
    /// The step region's scratch (the drift's lists, the board, the runs).
    #[serde(skip)]
    region: RegionScratch,
    wall_shift_since_build: f64,
    /// Distance the sliding images moved since the last build [m].
    sliding_shift_since_build: f64,
    needs_rebuild: bool,
}

impl Simulation {
    /// A simulation from its parts; builds the neighbour list.
    pub fn new(
        bodies: Bodies,
        boundaries: Boundaries,
        model: ContactModel,
        params: StepParameters,
    ) -> Self {
        let domain = &boundaries.domain;
        let margin = params.diameter;
        let lo = domain.lo - Vec3::repeat(margin);
        let mut hi = domain.lo + domain.lengths + Vec3::repeat(margin);
        if boundaries.floor.is_some() {
            // Open top: a sphere may fly above the cell under gravity.
            hi.z = domain.lo.z + 10.0 * domain.lengths.z;
        }
        let mut sim = Self {
            bodies,
            boundaries,
            model,
            neighbours: NeighbourList::new(params.skin),
            params,
            time: 0.0,
            step: 0,
            bounds: (lo, hi),
            intruders: Vec::new(),
            last_max_overlap: 0.0,
            peak_overlap: 0.0,
            growth_since_build: 0.0,
            collisions: 0,
            counters: StepCounters::default(),
            lane_width: LaneWidth::fastest(),
            build_position: Vec::new(),
            free_reach: 0.0,
            region: RegionScratch::default(),
            wall_shift_since_build: 0.0,
            sliding_shift_since_build: 0.0,
            needs_rebuild: true,
        };
        sim.neighbours.block = sim.force_block();
        sim.rebuild_neighbours();
        sim
    }

    /// The force-pass block of this cell ([`ForceBlock::for_cell`]).
    pub fn force_block(&self) -> ForceBlock {
        ForceBlock::for_cell(self.bodies.n_dynamic, self.boundaries.floor.is_some())
    }

    /// Checks that the arrays of a deserialised state fit together (so that
    /// stepping it cannot index out of bounds); names the first mismatch.
    pub fn check_consistency(&self) -> Result<(), String> {
        let b = &self.bodies;
        let n = b.len();
        let nd = b.n_dynamic;
        let lens = [
            ("velocity", b.velocity.len()),
            ("angular_velocity", b.angular_velocity.len()),
            ("radius", b.radius.len()),
            ("mass", b.mass.len()),
            ("inv_mass", b.inv_mass.len()),
            ("inv_inertia", b.inv_inertia.len()),
            ("species", b.species.len()),
            ("image", b.image.len()),
        ];
        if let Some((name, len)) = lens.iter().find(|(_, len)| *len != n) {
            return Err(format!("{name} has {len} entries for {n} spheres"));
        }
        let floor_ok = self
            .boundaries
            .floor
            .as_ref()
            .is_none_or(|f| f.history.len() == nd);
        if nd > n || self.build_position.len() != nd || !floor_ok {
            return Err(format!("inconsistent free sphere count {nd} of {n}"));
        }
        if let Some(i) = self.intruders.iter().find(|&&i| i >= nd) {
            return Err(format!("intruder index {i} beyond {nd} free spheres"));
        }
        if self
            .boundaries
            .walls
            .iter()
            .any(|w| w.spheres.end > n || w.spheres.start < nd)
        {
            return Err("wall sphere range outside the wall spheres".into());
        }
        let nl = &self.neighbours;
        let pairs = nl.partner.len();
        let block = nl.block.get();
        let blocks = nd.div_ceil(block);
        let ok = nl.block == self.force_block()
            && nl.slot.len() == pairs
            && nl.pools.len() == blocks
            && nl.row_start.len() == nd + 1
            && nl.partner.iter().all(|&j| (j as usize) < n)
            && nl.slots_fit_pools(block)
            && nl.pools.iter().all(|p| {
                p.free.len() <= p.slots.len()
                    && p.free.iter().all(|&s| (s as usize) < p.slots.len())
            })
            && nl.contact_blocks.len() == blocks
            && nl.contact_blocks.iter().flatten().all(|c| {
                (c.i as usize) < nd
                    && ((c.j as usize) < n || c.j == FLOOR)
                    && (c.j == FLOOR || (c.pair as usize) < pairs)
            });
        if !ok {
            return Err("inconsistent neighbour list".into());
        }
        Ok(())
    }

    /// Number of free spheres.
    pub fn n_dynamic(&self) -> usize {
        self.bodies.n_dynamic
    }

    /// Radii grew by at most `dr` [m] before this step (packing, spin-up):
    /// the rebuild reach widens by it, and the bound on how far two spheres
    /// have closed by it as well (a gap closes by at most `2 dr`).
    pub fn radii_grew_by(&mut self, dr: f64) {
        self.growth_since_build += dr;
        self.neighbours.closure_bound += dr;
    }

    /// Rebuilds the neighbour list now (histories kept).
    pub fn rebuild_neighbours(&mut self) {
        self.neighbours
            .rebuild(&self.bodies, &self.boundaries.domain);
        self.build_position.clear();
        self.build_position
            .extend_from_slice(&self.bodies.position[..self.bodies.n_dynamic]);
        self.free_reach = 0.0;
        self.wall_shift_since_build = 0.0;
        self.sliding_shift_since_build = 0.0;
        self.growth_since_build = 0.0;
        self.needs_rebuild = false;
    }

    /// Renumbers the free spheres in cell order (cells of edge
    /// `2 R_max + skin`) so that spheres close in space are close in memory;
    /// wall spheres keep their indices. x, the flow direction, is fastest:
    /// shear mixes x quickly but y and z only by diffusion, so the order
    /// stays local for long. The slowest axis is the longer of the box's y
    /// (wall-sphere centres included) and z, z on a tie: a sphere's
    /// neighbours then lie within three layers of the fewest cells, and a
    /// split of the order into threads' runs cuts the cell across its
    /// longest axis. Couette 1k (16 d gap, 8 d depth), y slowest against z:
    /// 1.16x on 2 threads, 1.09x CPU on 1; 30k (32 d depth), y against z:
    /// 0.65x on 2 threads. The permutation depends only on the positions and
    /// the box (not on the thread count); intruder indices are remapped.
    /// Contact histories are cleared: call it when they are empty (after
    /// packing).
    pub fn sort_free_spheres_by_cell(&mut self) {
        let n = self.n_dynamic();
        let b = &self.bodies;
        let width = 2.0 * b.max_radius() + self.neighbours.skin;
        let domain = &self.boundaries.domain;
        let cells = |a: usize| ((domain.lengths[a] / width).floor() as usize).max(1);
        let (nx, nz) = (cells(0), cells(2));
        let cell = |p: &Vec3, a: usize, m: usize| -> usize {
            let k = (p[a] - domain.lo[a]) / width;
            if k <= 0.0 { 0 } else { (k as usize).min(m - 1) }
        };
        let ny = cells(1);
        let (slow, middle) = if domain.lengths[1] > domain.lengths[2] {
            ((1, ny), (2, nz))
        } else {
            ((2, nz), (1, ny))
        };
        let key = |i: usize| {
            let p = &b.position[i];
            (cell(p, slow.0, slow.1) * middle.1 + cell(p, middle.0, middle.1)) * nx + cell(p, 0, nx)
        };
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by_key(|&i| key(i)); // stable: ties keep their order
        let mut new_index = vec![0usize; n];
        for (new, &old) in order.iter().enumerate() {
            new_index[old] = new;
        }
        fn permute<T: Copy>(v: &mut [T], order: &[usize]) {
            let old: Vec<T> = v[..order.len()].to_vec();
            for (new, &o) in order.iter().enumerate() {
                v[new] = old[o];
            }
        }
        let b = &mut self.bodies;
        permute(&mut b.position, &order);
        permute(&mut b.velocity, &order);
        permute(&mut b.angular_velocity, &order);
        permute(&mut b.radius, &order);
        permute(&mut b.mass, &order);
        permute(&mut b.inv_mass, &order);
        permute(&mut b.inv_inertia, &order);
        permute(&mut b.species, &order);
        permute(&mut b.image, &order);
        for i in &mut self.intruders {
            *i = new_index[*i];
        }
        self.clear_floor_history();
        let rebuilds = self.neighbours.rebuilds;
        self.neighbours = NeighbourList::new(self.neighbours.skin);
        self.neighbours.block = self.force_block();
        self.rebuild_neighbours();
        self.neighbours.rebuilds = rebuilds;
    }

    /// Clears every contact history (after packing).
    pub fn clear_contact_history(&mut self) {
        self.neighbours.clear_histories();
        self.clear_floor_history();
    }

    fn clear_floor_history(&mut self) {
        if let Some(f) = &mut self.boundaries.floor {
            f.history.fill(ContactHistory::default());
        }
    }

    /// Advances one time step (its parallel phases on this thread's
    /// [`Team`] for the current rayon pool's width).
    pub fn step(&mut self) -> Result<(), Instability> {
        with_team(|team| self.step_on_team(team, true))
    }

    /// [`Self::step`], writing the contact records or not: without them
    /// ([`NeighbourList::contacts`] then panics until the next recorded
    /// step) for the steps between a run's observations. The same motion,
    /// bit for bit; the dense annulus saves ~25 instructions a contact.
    pub fn step_with_records(&mut self, records: bool) -> Result<(), Instability> {
        with_team(|team| self.step_on_team(team, records))
    }

    /// [`Self::step_with_records`] on `team`, of any width (more threads
    /// than cores included: the state is the same bits).
    pub fn step_on_team(&mut self, team: &Team, records: bool) -> Result<(), Instability> {
        let mut laps = Laps::start();
        if self.needs_rebuild {
            self.rebuild_neighbours();
        }
        let slide_before = self.sliding_shift_since_build;
        laps.lap(&mut self.counters.neighbours);
        let (forces, report) = match self.model {
            ContactModel::Walton(law) => self.forces_and_motion(&law, &mut laps, team, records),
            ContactModel::Linear(law) => self.forces_and_motion(&law, &mut laps, team, records),
        };
        let wall_speed = report.max_wall_speed;
        self.wall_shift_since_build += wall_speed * self.params.dt;
        self.neighbours.closure_bound += self.params.dt * report.max_speed.max(wall_speed)
            + (self.sliding_shift_since_build - slide_before);
        laps.lap(&mut self.counters.integrate);
        self.counters.steps += 1;
        self.time += self.params.dt;
        self.step += 1;

        self.collisions += forces.collisions_begun;
        let max_overlap = forces.max_pair_overlap.max(forces.max_floor_overlap);
        self.last_max_overlap = max_overlap;
        self.peak_overlap = self.peak_overlap.max(max_overlap);
        if let Some(i) = report.first_bad {
            return Err(self.bad_sphere(i));
        }
        if max_overlap > self.params.overlap_limit_d * self.params.diameter {
            return Err(self.overlap_instability(max_overlap, forces.max_floor_overlap));
        }
        self.free_reach = report
            .max_displacement
            .unwrap_or(self.free_reach + report.max_speed * self.params.dt);
        let reach = self.free_reach.max(self.wall_shift_since_build) + self.growth_since_build;
        // A pair through y closes by both displacements and the images'
        // slide s; a sphere that crossed y since the build has its measured
        // displacement off by up to s more: 2 (reach + s) + s.
        if 2.0 * reach + 3.0 * self.sliding_shift_since_build > self.neighbours.skin {
            self.needs_rebuild = true;
        }
        Ok(())
    }

    fn forces_and_motion<L: ContactLaw>(
        &mut self,
        law: &L,
        laps: &mut Laps,
        team: &Team,
        records: bool,
    ) -> (ForceReport, IntegrationReport) {
        let force_domain = self.boundaries.domain;
        self.advance_sliding_images();
        let floor = self
            .boundaries
            .floor
            .as_mut()
            .map(|f| (f.z, &mut f.history[..]));
        let inputs = StepInputs {
            force_domain,
            drift: StepContext {
                domain: &self.boundaries.domain,
                gravity: self.params.gravity,
                dt: self.params.dt,
                bounds: self.bounds,
            },
            lanes_records: (self.lane_width, records),
            // Measured when the step number reached by this step is a multiple.
            measure_displacement: (self.step + 1).is_multiple_of(EXACT_REACH_EVERY),
            build_position: &self.build_position,
        };
        let outcome = forces_and_drift(
            law,
            &mut self.bodies,
            &mut self.neighbours,
            floor,
            &mut self.region,
            &inputs,
            team,
        );
        // The pass and the drift share one region: the split is where the
        // calling thread had done its part of the forces.
        laps.lap_at(&mut self.counters.pairs, outcome.forces_done_at);
        (outcome.forces, outcome.motion)
    }

    /// Slides the Lees–Edwards images to the end of the step (before the
    /// drift, which wraps positions with the new offset).
    fn advance_sliding_images(&mut self) {
        let domain = &mut self.boundaries.domain;
        if domain.sliding.is_active() {
            let dt = self.params.dt;
            domain.sliding.advance(dt, domain.lengths.x);
            self.sliding_shift_since_build += domain.sliding.image_velocity.abs() * dt;
        }
    }

    fn bad_sphere(&self, i: usize) -> Instability {
        let p = self.bodies.position[i];
        let v = self.bodies.velocity[i];
        let w = self.bodies.angular_velocity[i];
        if p.iter()
            .chain(v.iter())
            .chain(w.iter())
            .all(|x| x.is_finite())
        {
            Instability::LeftCell {
                step: self.step,
                time: self.time,
                i,
                position: arr(&p),
                lo: arr(&self.bounds.0),
                hi: arr(&self.bounds.1),
            }
        } else {
            let steps_per_collision = self.steps_per_collision();
            Instability::NonFinite {
                step: self.step,
                time: self.time,
                i,
                position: arr(&p),
                dt: self.params.dt,
                steps_per_collision,
            }
        }
    }

    /// Steps per collision implied by dt: `tau / dt` with `tau = pi e sqrt(m / (2 K1))`
    /// approximated by the undamped `pi sqrt(m / (2 K1))`.
    fn steps_per_collision(&self) -> f64 {
        let m = self.bodies.mass.first().copied().unwrap_or(1.0);
        std::f64::consts::PI * (m / (2.0 * self.model.k1())).sqrt() / self.params.dt
    }

    fn overlap_instability(&self, max_overlap: f64, floor_overlap: f64) -> Instability {
        let (i, j) = if floor_overlap >= max_overlap {
            let i = (0..self.n_dynamic())
                .find(|&i| {
                    self.boundaries.floor_z().is_some_and(|z| {
                        self.bodies.radius[i] - (self.bodies.position[i].z - z) >= max_overlap
                    })
                })
                .unwrap_or(0);
            (i, usize::MAX)
        } else if self.neighbours.contact_records_missing {
            self.deepest_pair()
        } else {
            self.neighbours
                .contacts()
                .find(|c| c.overlap >= max_overlap)
                .map_or((0, 0), |c| (c.i as usize, c.j as usize))
        };
        let (d, limit_d) = (self.params.diameter, self.params.overlap_limit_d);
        let limit = limit_d * d;
        Instability::Overlap {
            step: self.step,
            time: self.time,
            i,
            j,
            overlap_d: max_overlap / d,
            limit_d,
            suggested_k1: self.model.k1() * (max_overlap / (0.5 * limit)).powi(2),
        }
    }

    /// The listed pair that overlaps most at the current positions (after a
    /// step without records: the pair of deepest overlap in its force pass
    /// has moved by at most `|v| dt` since).
    fn deepest_pair(&self) -> (usize, usize) {
        let (p, r) = (&self.bodies.position, &self.bodies.radius);
        let overlap = |&(i, j): &(u32, u32)| {
            let (i, j) = (i as usize, j as usize);
            r[i] + r[j] - self.boundaries.domain.min_image(p[j] - p[i]).norm()
        };
        self.neighbours
            .pairs()
            .max_by(|a, b| overlap(a).total_cmp(&overlap(b)))
            .map_or((0, 0), |(i, j)| (i as usize, j as usize))
    }

    /// Runs for `duration` seconds of simulated time.
    pub fn run_for(&mut self, duration: f64) -> Result<(), Instability> {
        let steps = (duration / self.params.dt).round() as u64;
        for _ in 0..steps {
            self.step()?;
        }
        Ok(())
    }

    /// Total translational + rotational kinetic energy of the free spheres [J],
    /// with the half-step velocities.
    pub fn kinetic_energy(&self) -> (f64, f64) {
        let b = &self.bodies;
        let mut trans = 0.0;
        let mut rot = 0.0;
        for i in 0..b.n_dynamic {
            trans += 0.5 * b.mass[i] * b.velocity[i].norm_squared();
            let inertia = 0.4 * b.mass[i] * b.radius[i] * b.radius[i];
            rot += 0.5 * inertia * b.angular_velocity[i].norm_squared();
        }
        (trans, rot)
    }

    /// Total linear momentum of the free spheres [kg m/s].
    pub fn momentum(&self) -> Vec3 {
        let b = &self.bodies;
        (0..b.n_dynamic).fold(Vec3::zeros(), |acc, i| acc + b.velocity[i] * b.mass[i])
    }

    /// Elastic energy stored in the contacts [J]: `K1 alpha^2 / 2` on loading
    /// (for the linear model `kn alpha^2 / 2`).
    pub fn elastic_energy(&self) -> f64 {
        let k1 = self.model.k1();
        let pairs: f64 = self
            .neighbours
            .contacts()
            .map(|c| 0.5 * k1 * c.overlap * c.overlap)
            .sum();
        let floor: f64 = match self.boundaries.floor_z() {
            Some(z) => (0..self.n_dynamic())
                .map(|i| {
                    let a = self.bodies.radius[i] - (self.bodies.position[i].z - z);
                    if a > 0.0 { 0.5 * k1 * a * a } else { 0.0 }
                })
                .sum(),
            None => 0.0,
        };
        pairs + floor
    }
}
