//! Benchmark harness behind `granular bench`: pack, warm up (untimed), time a
//! number of steps without recording, report particle-steps per second, peak
//! memory and a hash of the final state (for the 1- vs 2-thread bit-identity
//! check). Optionally replicates the warmed cell along x and z, writes it as
//! a LAMMPS data file, and samples y-zone velocity profiles in the format of
//! LAMMPS `fix ave/chunk` so both codes are compared with one script.

use crate::config::{Derived, Scenario};
use crate::engine::boundary::{Boundaries, BumpyWall, Domain, Floor};
use crate::engine::particles::{Bodies, Vec3, species};
use crate::engine::{Instability, Simulation};
use crate::scenarios::{SetupError, build};
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

/// What to run.
#[derive(Clone, Debug)]
pub struct BenchOptions {
    /// Simulated seconds of warm-up after packing (untimed).
    pub warmup: f64,
    /// Copies of the warmed cell along x and z.
    pub replicate: [usize; 2],
    /// Untimed steps after replication (lets the copies' histories refill).
    pub settle_steps: u64,
    /// Timed steps.
    pub steps: u64,
    /// Write the state after warm-up (and replication) as a LAMMPS data file.
    pub lammps_data: Option<PathBuf>,
    /// Write y-zone profiles sampled during the timed steps.
    pub profiles: Option<PathBuf>,
    /// Steps between profile samples.
    pub sample_every: u64,
    /// Samples per output block.
    pub samples_per_block: u64,
    /// Timed steps before the first profile sample.
    pub profile_skip_steps: u64,
    /// Contacts per SIMD evaluation of the law.
    pub lanes: crate::engine::contact::lanes::LaneWidth,
}

/// Why a benchmark stopped.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    #[error(transparent)]
    Setup(#[from] SetupError),
    #[error(transparent)]
    Unstable(#[from] Instability),
    #[error("{0}")]
    Io(#[from] std::io::Error),
}

/// Results of one benchmark.
#[derive(Clone, Debug)]
pub struct BenchReport {
    pub free: usize,
    pub wall: usize,
    pub steps: u64,
    /// Wall-clock time of the timed steps [s].
    pub seconds: f64,
    /// (free + wall spheres) x steps / seconds.
    pub particle_steps_per_second: f64,
    /// CPU time of the calling thread during the timed steps [s]
    /// (`/proc/thread-self/schedstat`): with 1 thread, a figure that ignores
    /// time lost to other processes on a shared machine.
    pub thread_cpu_seconds: f64,
    /// Peak resident memory of the process [KiB] (VmHWM).
    pub peak_rss_kib: u64,
    /// FNV-1a hash of positions, velocities, spins and contact histories.
    pub state_hash: u64,
    pub rebuilds_timed: u64,
    pub pairs: usize,
    pub contacts: usize,
    /// With a floor: the bed height after the timed steps (95th percentile
    /// of the flow spheres' z + d/2) [m], for the comparison with LAMMPS.
    pub bed_height: Option<f64>,
    /// Seconds of the timed steps per phase.
    pub phases: crate::engine::counters::StepCounters,
    /// Particle-steps per second of the quietest runs of steps: the timed
    /// steps cut into [`QUIET_WINDOWS`] equal runs, the 10th-percentile run's
    /// rate (a shared host's bursts left out; rebuilds stay in each run).
    pub quiet_particle_steps_per_second: f64,
    /// [`cache_line_round_trip_ns`](crate::engine::team::cache_line_round_trip_ns)
    /// before and after the timed steps [ns] (`None` on one core): on a
    /// shared host it tells which placement of the cores a multi-thread
    /// figure was timed in.
    pub core_round_trip_ns: Option<[f64; 2]>,
}

/// Runs of steps in [`BenchReport::quiet_particle_steps_per_second`].
pub const QUIET_WINDOWS: usize = 20;

/// (particles x steps) per second of the 10th-percentile run of `step_seconds`
/// cut into `windows` equal runs (the last steps, fewer than a run, left out).
fn quiet_rate(step_seconds: &[f64], particles: usize, windows: usize) -> f64 {
    let per = (step_seconds.len() / windows.max(1)).max(1);
    let mut runs: Vec<f64> = step_seconds
        .chunks_exact(per)
        .map(|c| c.iter().sum())
        .collect();
    if runs.is_empty() {
        return 0.0;
    }
    runs.sort_by(f64::total_cmp);
    let t = runs[runs.len() / 10];
    if t > 0.0 {
        (particles * per) as f64 / t
    } else {
        0.0
    }
}

impl std::fmt::Display for BenchReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "atoms                {}", self.free + self.wall)?;
        writeln!(f, "free_spheres         {}", self.free)?;
        writeln!(f, "wall_spheres         {}", self.wall)?;
        writeln!(f, "timed_steps          {}", self.steps)?;
        writeln!(f, "seconds              {:.4}", self.seconds)?;
        writeln!(
            f,
            "particle_steps_per_s {:.4e}",
            self.particle_steps_per_second
        )?;
        writeln!(
            f,
            "quiet_steps_per_s    {:.4e}  (particle-steps/s, 10th-percentile run of {QUIET_WINDOWS})",
            self.quiet_particle_steps_per_second
        )?;
        writeln!(
            f,
            "thread_cpu_s         {:.4}  (per CPU second: {:.4e} particle-steps)",
            self.thread_cpu_seconds,
            (self.free + self.wall) as f64 * self.steps as f64
                / self.thread_cpu_seconds.max(1e-300)
        )?;
        writeln!(f, "peak_rss_kib         {}", self.peak_rss_kib)?;
        writeln!(f, "rebuilds_timed       {}", self.rebuilds_timed)?;
        writeln!(f, "pairs_listed         {}", self.pairs)?;
        writeln!(f, "contacts             {}", self.contacts)?;
        writeln!(
            f,
            "contacts_per_free    {:.4}",
            self.contacts as f64 / self.free.max(1) as f64
        )?;
        if let Some(h) = self.bed_height {
            writeln!(f, "bed_height_m         {h:.6}")?;
        }
        // The force pass and the drift share one region: the calling
        // thread's forces come with the drift of its own blocks (all of it
        // on one thread); the rest is the other runs' drift, walls, checks.
        let [(n, pn), (p, pp), (i, pi)] = self.phases.shares();
        writeln!(
            f,
            "phases_s             neigh {n:.4} ({pn:.1} %)  pair+own_drift {p:.4} ({pp:.1} %)  rest {i:.4} ({pi:.1} %)"
        )?;
        if let Some([before, after]) = self.core_round_trip_ns {
            writeln!(
                f,
                "core_round_trip_ns   {before:.0} {after:.0}  (a cache line between two threads, before and after the timed steps)"
            )?;
        }
        write!(f, "state_hash           {:016x}", self.state_hash)
    }
}

/// Runs the benchmark of scenario `s` (inside the caller's rayon pool).
pub fn run(s: &Scenario, opt: &BenchOptions) -> Result<BenchReport, BenchError> {
    let derived = Derived::new(s);
    let mut sim = build(s)?.simulation;
    sim.lane_width = opt.lanes;
    sim.run_for(opt.warmup)?;
    if opt.replicate != [1, 1] {
        sim = replicate(&sim, opt.replicate);
        for _ in 0..opt.settle_steps {
            sim.step()?;
        }
    }
    if let Some(path) = &opt.lammps_data {
        write_lammps_data(&sim, s.material.density, path)?;
    }
    let mut sampler = opt.profiles.as_ref().map(|_| {
        ZoneSampler::new(
            s.run.zones,
            0.0,
            derived.lengths[1],
            opt.samples_per_block.max(1),
        )
    });
    let mut blocks = String::new();
    let rebuilds0 = sim.neighbours.rebuilds;
    sim.counters.reset();
    let round_trip_before = core_round_trip();
    let mut seconds = 0.0;
    let mut step_seconds = Vec::with_capacity(opt.steps as usize);
    let cpu0 = thread_cpu_seconds();
    for k in 1..=opt.steps {
        let t0 = Instant::now();
        // Records on the last step only: the report counts its contacts.
        timed_step(&mut sim, k == opt.steps)?;
        let dt = t0.elapsed().as_secs_f64();
        seconds += dt;
        step_seconds.push(dt);
        if let Some(z) = &mut sampler
            && k > opt.profile_skip_steps
            && (k - opt.profile_skip_steps).is_multiple_of(opt.sample_every.max(1))
            && z.sample(&sim)
        {
            z.write_block(sim.step, &mut blocks);
        }
    }
    let cpu = thread_cpu_seconds() - cpu0;
    let core_round_trip_ns = round_trip_before
        .zip(core_round_trip())
        .map(|(a, b)| [a, b]);
    if let Some(path) = &opt.profiles {
        let mut f = std::fs::File::create(path)?;
        writeln!(
            f,
            "# Chunk-averaged data for granular bench (format of LAMMPS fix ave/chunk)"
        )?;
        writeln!(f, "# Timestep Number-of-chunks Total-count")?;
        writeln!(f, "# Chunk Coord1 Ncount vx vy vz v_vx2 v_vy2 v_vz2")?;
        f.write_all(blocks.as_bytes())?;
    }
    let all = sim.bodies.len();
    Ok(BenchReport {
        free: sim.n_dynamic(),
        wall: all - sim.n_dynamic(),
        steps: opt.steps,
        seconds,
        particle_steps_per_second: if seconds > 0.0 {
            all as f64 * opt.steps as f64 / seconds
        } else {
            0.0
        },
        quiet_particle_steps_per_second: quiet_rate(&step_seconds, all, QUIET_WINDOWS),
        thread_cpu_seconds: cpu,
        core_round_trip_ns,
        peak_rss_kib: peak_rss_kib(),
        state_hash: state_hash(&sim),
        rebuilds_timed: sim.neighbours.rebuilds - rebuilds0,
        phases: sim.counters,
        pairs: sim.neighbours.len(),
        contacts: sim.neighbours.contacts().count(),
        bed_height: sim
            .boundaries
            .floor
            .is_some()
            .then(|| crate::diagnostics::observers::bed::bed_height(&sim)),
    })
}

/// [`cache_line_round_trip_ns`](crate::engine::team::cache_line_round_trip_ns)
/// of 5 batches of 4000 round trips (2-10 ms).
fn core_round_trip() -> Option<f64> {
    crate::engine::team::cache_line_round_trip_ns(4000, 5)
}

/// One timed step, with contact records or without (a named frame for
/// `valgrind --toggle-collect=*timed_step*`).
#[inline(never)]
pub fn timed_step(sim: &mut Simulation, records: bool) -> Result<(), Instability> {
    sim.step_with_records(records)
}

/// Peak resident set size of this process [KiB], from `/proc/self/status` (0 if unknown).
pub fn peak_rss_kib() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|v| v.parse().ok())
        })
        .unwrap_or(0)
}

/// CPU time of the calling thread [s] (0 if unknown).
pub fn thread_cpu_seconds() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(0.0, |ns| ns * 1e-9)
}

/// FNV-1a over the bits of every sphere's position, velocity and spin (in
/// sphere order) and every listed pair with its history (in list order).
pub fn state_hash(sim: &Simulation) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |x: u64| {
        for b in x.to_le_bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    };
    let b = &sim.bodies;
    for v in b
        .position
        .iter()
        .chain(&b.velocity)
        .chain(&b.angular_velocity)
    {
        v.iter().for_each(|x| eat(x.to_bits()));
    }
    let nl = &sim.neighbours;
    for (k, (i, j)) in nl.pairs().enumerate() {
        eat(((i as u64) << 32) | j as u64);
        let hist = nl
            .history_of_pair(i as usize, k)
            .copied()
            .unwrap_or_default();
        eat(hist.alpha_max.to_bits());
        eat(hist.normal_force.to_bits());
        hist.tangential.iter().for_each(|x| eat(x.to_bits()));
        eat(hist.turning_point.to_bits());
    }
    h
}

/// The cell repeated `n[0]` times along x and `n[1]` times along z (both
/// periodic): free spheres copy by copy, then each wall's spheres copy by
/// copy; time, step and lane width carry over. Contact histories start
/// empty; the neighbour list is rebuilt.
pub fn replicate(sim: &Simulation, n: [usize; 2]) -> Simulation {
    let src = &sim.bodies;
    let l = sim.boundaries.domain.lengths;
    let shifts: Vec<Vec3> = (0..n[1])
        .flat_map(|kz| (0..n[0]).map(move |kx| Vec3::new(kx as f64 * l.x, 0.0, kz as f64 * l.z)))
        .collect();
    let mut b = Bodies::default();
    let copy = |b: &mut Bodies, k: usize, shift: Vec3| {
        b.position.push(src.position[k] + shift);
        b.velocity.push(src.velocity[k]);
        b.angular_velocity.push(src.angular_velocity[k]);
        b.radius.push(src.radius[k]);
        b.mass.push(src.mass[k]);
        b.inv_mass.push(src.inv_mass[k]);
        b.inv_inertia.push(src.inv_inertia[k]);
        b.species.push(src.species[k]);
        b.image.push(src.image[k]);
    };
    let mut intruders = Vec::new();
    for &s in &shifts {
        for k in 0..src.n_dynamic {
            if sim.intruders.contains(&k) {
                intruders.push(b.len());
            }
            copy(&mut b, k, s);
        }
    }
    b.n_dynamic = b.len();
    let mut walls = Vec::new();
    for w in &sim.boundaries.walls {
        let start = b.len();
        for &s in &shifts {
            for k in w.spheres.clone() {
                copy(&mut b, k, s);
            }
        }
        walls.push(BumpyWall {
            spheres: start..b.len(),
            ..w.clone()
        });
    }
    debug_assert!(b.species[b.n_dynamic..].iter().all(|&s| s == species::WALL));
    let domain = Domain {
        lengths: Vec3::new(l.x * n[0] as f64, l.y, l.z * n[1] as f64),
        ..sim.boundaries.domain
    };
    let floor = sim.boundaries.floor_z().map(|z| Floor::new(z, b.n_dynamic));
    let boundaries = Boundaries {
        domain,
        walls,
        floor,
    };
    let mut out = Simulation::new(b, boundaries, sim.model, sim.params);
    out.intruders = intruders;
    out.sort_free_spheres_by_cell();
    out.time = sim.time;
    out.step = sim.step;
    out.lane_width = sim.lane_width;
    out
}

/// Writes the state as a LAMMPS data file (`atom_style sphere`, SI units):
/// type 1 free spheres, type 2 lower wall, type 3 upper wall; velocities and
/// spins in the `Velocities` section.
pub fn write_lammps_data(
    sim: &Simulation,
    density: f64,
    path: &std::path::Path,
) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    let b = &sim.bodies;
    let lo = sim.boundaries.domain.lo;
    let hi = sim.boundaries.domain.lo + sim.boundaries.domain.lengths;
    let mut kind = vec![1u8; b.len()];
    for (w, t) in sim.boundaries.walls.iter().zip([2u8, 3]) {
        kind[w.spheres.clone()].iter_mut().for_each(|k| *k = t);
    }
    writeln!(
        f,
        "LAMMPS data file written by granular bench (step {}, t = {:.6} s)\n",
        sim.step, sim.time
    )?;
    writeln!(f, "{} atoms", b.len())?;
    writeln!(f, "3 atom types\n")?;
    writeln!(f, "{:.17e} {:.17e} xlo xhi", lo.x, hi.x)?;
    writeln!(f, "{:.17e} {:.17e} ylo yhi", lo.y, hi.y)?;
    writeln!(f, "{:.17e} {:.17e} zlo zhi\n", lo.z, hi.z)?;
    writeln!(f, "Atoms # sphere\n")?;
    for (i, &t) in kind.iter().enumerate() {
        let p = b.position[i];
        // Per-sphere density so that LAMMPS' 4/3 pi r^3 rho equals our mass.
        let rho = if b.inv_mass[i] > 0.0 {
            b.mass[i] / (4.0 / 3.0 * std::f64::consts::PI * b.radius[i].powi(3))
        } else {
            density
        };
        writeln!(
            f,
            "{} {} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} 0 0 0",
            i + 1,
            t,
            2.0 * b.radius[i],
            rho,
            p.x,
            p.y,
            p.z
        )?;
    }
    writeln!(f, "\nVelocities\n")?;
    for i in 0..b.len() {
        let (v, w) = (b.velocity[i], b.angular_velocity[i]);
        writeln!(
            f,
            "{} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e} {:.17e}",
            i + 1,
            v.x,
            v.y,
            v.z,
            w.x,
            w.y,
            w.z
        )?;
    }
    f.flush()
}

/// Accumulates per-zone counts and velocity moments of the free spheres
/// (zones by centre y in `[y0, y1]`), written per block of samples like
/// LAMMPS `fix ave/chunk ... norm all`.
struct ZoneSampler {
    zones: usize,
    y0: f64,
    width: f64,
    per_block: u64,
    samples: u64,
    count: Vec<f64>,
    /// Sums of vx, vy, vz, vx^2, vy^2, vz^2 per zone.
    sums: Vec<[f64; 6]>,
}

impl ZoneSampler {
    fn new(zones: usize, y0: f64, y1: f64, per_block: u64) -> Self {
        Self {
            zones,
            y0,
            width: (y1 - y0) / zones as f64,
            per_block,
            samples: 0,
            count: vec![0.0; zones],
            sums: vec![[0.0; 6]; zones],
        }
    }

    /// Adds one sample; true when a block is complete.
    fn sample(&mut self, sim: &Simulation) -> bool {
        let b = &sim.bodies;
        for i in 0..b.n_dynamic {
            let k = ((b.position[i].y - self.y0) / self.width).floor();
            if k < 0.0 || k >= self.zones as f64 {
                continue;
            }
            let v = b.velocity[i];
            let s = &mut self.sums[k as usize];
            self.count[k as usize] += 1.0;
            for a in 0..3 {
                s[a] += v[a];
                s[3 + a] += v[a] * v[a];
            }
        }
        self.samples += 1;
        self.samples.is_multiple_of(self.per_block)
    }

    /// Appends the finished block and resets the sums.
    fn write_block(&mut self, step: u64, out: &mut String) {
        use std::fmt::Write as _;
        let total: f64 = self.count.iter().sum::<f64>() / self.per_block as f64;
        let _ = writeln!(out, "{step} {} {}", self.zones, total.round());
        for k in 0..self.zones {
            let c = self.count[k];
            let m = |x: f64| if c > 0.0 { x / c } else { 0.0 };
            let s = self.sums[k];
            let _ = writeln!(
                out,
                "  {} {:.6e} {:.6e} {:.9e} {:.9e} {:.9e} {:.9e} {:.9e} {:.9e}",
                k + 1,
                self.y0 + (k as f64 + 0.5) * self.width,
                c / self.per_block as f64,
                m(s[0]),
                m(s[1]),
                m(s[2]),
                m(s[3]),
                m(s[4]),
                m(s[5])
            );
        }
        self.count.iter_mut().for_each(|c| *c = 0.0);
        self.sums.iter_mut().for_each(|s| *s = [0.0; 6]);
    }
}

#[cfg(test)]
mod tests {
    use super::quiet_rate;

    #[test]
    fn the_quiet_rate_leaves_the_bursts_out_and_keeps_each_runs_steps() {
        // 40 steps of 1 ms, two of them 1 s (a burst); 20 runs of 2 steps.
        let mut steps = vec![1e-3; 40];
        steps[7] = 1.0;
        steps[30] = 1.0;
        let rate = quiet_rate(&steps, 10, 20);
        assert!((rate - 10.0 * 2.0 / 2e-3).abs() < 1e-6, "{rate}");
        // A slow step inside every run counts in each: 10 runs of 4, one 5 ms step each.
        let steps: Vec<f64> = (0..40)
            .map(|k| if k % 4 == 0 { 5e-3 } else { 1e-3 })
            .collect();
        let rate = quiet_rate(&steps, 10, 10);
        assert!((rate - 10.0 * 4.0 / 8e-3).abs() < 1e-6, "{rate}");
        // Fewer steps than runs: one step a run, the 10th percentile of 5 is the fastest.
        assert!((quiet_rate(&[3e-3, 1e-3, 2e-3, 4e-3, 5e-3], 1, 20) - 1e3).abs() < 1e-9);
        assert_eq!(quiet_rate(&[], 1, 20), 0.0);
    }
}
