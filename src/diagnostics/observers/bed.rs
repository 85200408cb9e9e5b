//! The annulus bed (SPEC §7.5): bed height, intruder height `z` and `z/bed`,
//! the rise time to the free surface (a `/log` event and a step series),
//! profiles over height (nu, u_x/U, T) and the long-term YZ map of the
//! mean-removed velocity (SPEC §5, the source's Fig. 6.6).

use crate::diagnostics::context::DiagnosticsContext;
use crate::diagnostics::observer::{FrameReport, Logged, Observer, RunReport};
use crate::diagnostics::profiles::sphere_slab_volume;
use crate::diagnostics::secondary::velocity_map;
use crate::engine::Simulation;
use crate::engine::particles::species;
use crate::record::layout::{self, scalar};
use crate::record::{RecordError, Recorder};

/// Profiles over `layers` horizontal layers of the cell height (flow spheres).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HeightProfiles {
    /// Solids fraction (exact slab volumes).
    pub solids_fraction: Vec<f64>,
    /// Mass-weighted mean u_x / U.
    pub velocity: Vec<f64>,
    /// Granular temperature `<u'.u'>/3 / (d gamma_dot)^2`.
    pub temperature: Vec<f64>,
}

impl HeightProfiles {
    fn fields_mut(&mut self) -> [&mut Vec<f64>; 3] {
        [
            &mut self.solids_fraction,
            &mut self.velocity,
            &mut self.temperature,
        ]
    }

    fn add(&mut self, other: &Self) {
        let others = [&other.solids_fraction, &other.velocity, &other.temperature];
        for (a, b) in self.fields_mut().into_iter().zip(others) {
            a.resize(b.len(), 0.0);
            a.iter_mut().zip(b).for_each(|(x, y)| *x += y);
        }
    }

    fn minus(&self, other: &Self) -> Self {
        let mut out = self.clone();
        let others = [&other.solids_fraction, &other.velocity, &other.temperature];
        for (a, b) in out.fields_mut().into_iter().zip(others) {
            a.iter_mut().zip(b).for_each(|(x, y)| *x -= y);
        }
        out
    }

    fn scaled(&self, n: f64) -> Self {
        let mut out = self.clone();
        for a in out.fields_mut() {
            a.iter_mut().for_each(|x| *x /= n);
        }
        out
    }
}

/// Flow-sphere profiles over `layers` equal layers of `0 <= z < height`.
pub fn height_profiles(
    sim: &Simulation,
    ctx: &DiagnosticsContext,
    layers: usize,
) -> HeightProfiles {
    let b = &sim.bodies;
    let width = ctx.height / layers as f64;
    let volume = width * ctx.length_x * ctx.gap;
    let (mut mass, mut momentum, mut solid) =
        (vec![0.0; layers], vec![0.0; layers], vec![0.0; layers]);
    let flow: Vec<usize> = (0..b.n_dynamic)
        .filter(|&i| b.species[i] != species::INTRUDER)
        .collect();
    let layer = |z: f64| {
        let k = (z / width).floor();
        (k >= 0.0 && k < layers as f64).then_some(k as usize)
    };
    for &i in &flow {
        let (z, r) = (b.position[i].z, b.radius[i]);
        if let Some(k) = layer(z) {
            mass[k] += b.mass[i];
            momentum[k] += b.mass[i] * b.velocity[i].x;
        }
        for (k, s) in solid.iter_mut().enumerate() {
            *s += sphere_slab_volume(z, r, k as f64 * width, (k + 1) as f64 * width);
        }
    }
    let u: Vec<f64> = momentum
        .iter()
        .zip(&mass)
        .map(|(p, m)| if *m > 0.0 { p / m } else { 0.0 })
        .collect();
    let (mut fluct, mut count) = (vec![0.0; layers], vec![0usize; layers]);
    for &i in &flow {
        if let Some(k) = layer(b.position[i].z) {
            let v = b.velocity[i];
            fluct[k] += ((v.x - u[k]).powi(2) + v.y * v.y + v.z * v.z) / 3.0;
            count[k] += 1;
        }
    }
    let ts = ctx.temperature_scale();
    HeightProfiles {
        solids_fraction: solid.iter().map(|s| s / volume).collect(),
        velocity: u.iter().map(|v| v / ctx.velocity_scale).collect(),
        temperature: fluct
            .iter()
            .zip(&count)
            .map(|(t, &c)| if c > 0 { t / c as f64 / ts } else { 0.0 })
            .collect(),
    }
}

/// Bed height: 95th percentile of flow-sphere centre heights plus d/2 [m].
pub fn bed_height(sim: &Simulation) -> f64 {
    let b = &sim.bodies;
    let mut z: Vec<f64> = (0..b.n_dynamic)
        .filter(|&i| b.species[i] != species::INTRUDER)
        .map(|i| b.position[i].z)
        .collect();
    if z.is_empty() {
        return 0.0;
    }
    z.sort_by(f64::total_cmp);
    z[((z.len() as f64 * 0.95) as usize).min(z.len() - 1)] + 0.5 * sim.params.diameter
}

/// State of the bed observer.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Bed {
    /// (start height [m], rise time [s]) per intruder.
    rise: Vec<(f64, Option<f64>)>,
    /// Intruders that reached the surface at the last frame.
    surfaced_now: Vec<usize>,
    /// Profiles and (v_y, v_z) / U maps of the last frame.
    profiles: HeightProfiles,
    map: (Vec<f64>, Vec<f64>),
    /// (columns over y, rows over z) of the YZ map.
    map_shape: (usize, usize),
    frames: usize,
    bed_height: f64,
    long_term: HeightProfiles,
    /// Sums of the mean-removed v_y and of v_z / U per map cell (row-major, z rows).
    map_vy: Vec<f64>,
    map_vz: Vec<f64>,
}

impl Bed {
    pub fn new(ctx: &DiagnosticsContext, sim: &Simulation) -> Self {
        let cells = |l: f64| ((l / ctx.diameter).round() as usize).max(1);
        Self {
            rise: sim
                .intruders
                .iter()
                .map(|&i| (sim.bodies.position[i].z, None))
                .collect(),
            surfaced_now: vec![],
            profiles: HeightProfiles::default(),
            map: (vec![], vec![]),
            map_shape: (cells(ctx.gap), cells(ctx.height)),
            frames: 0,
            bed_height: 0.0,
            long_term: HeightProfiles::default(),
            map_vy: vec![],
            map_vz: vec![],
        }
    }

    /// The sums of the frames since `earlier` (this observer then).
    pub fn since(&self, earlier: &Self) -> Self {
        let minus = |a: &[f64], b: &[f64]| -> Vec<f64> {
            a.iter()
                .enumerate()
                .map(|(k, x)| x - b.get(k).copied().unwrap_or(0.0))
                .collect()
        };
        Self {
            frames: self.frames - earlier.frames,
            bed_height: self.bed_height - earlier.bed_height,
            long_term: self.long_term.minus(&earlier.long_term),
            map_vy: minus(&self.map_vy, &earlier.map_vy),
            map_vz: minus(&self.map_vz, &earlier.map_vz),
            ..self.clone()
        }
    }

    /// When intruder `k` reached the free surface [s].
    pub fn rise_time(&self, k: usize) -> Option<f64> {
        self.rise.get(k).and_then(|r| r.1)
    }

    /// Layers of the height profiles (one d each).
    fn layers(&self) -> usize {
        self.map_shape.1
    }

    fn map_vz_vy(&self, sim: &Simulation, ctx: &DiagnosticsContext) -> (Vec<f64>, Vec<f64>) {
        let (cols, rows) = self.map_shape;
        let m = velocity_map(sim, 1, 2, cols, rows);
        let u = ctx.velocity_scale;
        (
            m.second.iter().map(|v| v / u).collect(),
            m.first.iter().map(|v| v / u).collect(),
        )
    }
}

impl Observer for Bed {
    fn observe(&mut self, sim: &Simulation, ctx: &DiagnosticsContext, frame: &mut FrameReport) {
        let h = bed_height(sim);
        frame.bed_height = Some(h);
        self.surfaced_now.clear();
        for (k, f) in frame.intruders.iter_mut().enumerate() {
            f.height_over_bed = Some(f.sample.position.z / h);
            let r = sim.bodies.radius[sim.intruders[k]];
            if self.rise[k].1.is_none() && f.sample.position.z + r >= h {
                self.rise[k].1 = Some(sim.time);
                self.surfaced_now.push(k);
            }
        }
        self.profiles = height_profiles(sim, ctx, self.layers());
        let (vz, vy) = self.map_vz_vy(sim, ctx);
        self.map = (vy, vz);
    }

    fn accumulate(&mut self, frame: &FrameReport) {
        self.frames += 1;
        self.bed_height += frame.bed_height.unwrap_or(0.0);
        self.long_term.add(&self.profiles.clone());
        for (sum, v) in [
            (&mut self.map_vy, &self.map.0),
            (&mut self.map_vz, &self.map.1),
        ] {
            sum.resize(v.len(), 0.0);
            sum.iter_mut().zip(v).for_each(|(a, b)| *a += b);
        }
    }

    fn log(&self, frame: &FrameReport, ctx: &DiagnosticsContext, rec: &mut Recorder) -> Logged {
        if let Some(h) = frame.bed_height {
            rec.log_scalar(scalar::BED_HEIGHT.path, h)?;
        }
        if let Some(f) = frame.intruders.first() {
            rec.log_scalar(scalar::INTRUDER_HEIGHT.path, f.sample.position.z)?;
            if let Some(z) = f.height_over_bed {
                rec.log_scalar(scalar::INTRUDER_HEIGHT_OVER_BED.path, z)?;
            }
        }
        let surfaced = self.rise.iter().filter(|r| r.1.is_some()).count();
        rec.log_scalar(scalar::INTRUDERS_SURFACED.path, surfaced as f64)?;
        for &k in &self.surfaced_now {
            rec.log_text(
                "INFO",
                &format!(
                    "intruder {k} reached the free surface at t = {:.4} s",
                    frame.time
                ),
            )?;
        }
        self.log_profiles(rec, ctx)
    }

    fn report(&self, sim: &Simulation, ctx: &DiagnosticsContext, report: &mut RunReport) {
        for ((rep, rise), &i) in report
            .intruders
            .iter_mut()
            .zip(&self.rise)
            .zip(&sim.intruders)
        {
            rep.rise_time = rise.1;
            rep.rise_speed = rise
                .1
                .map(|t| (sim.bodies.position[i].z - rise.0) / t.max(1e-12));
        }
        report.bed_height = (self.frames > 0).then(|| self.bed_height / self.frames as f64);
        report.yz_vz_inner_over_u = report.bed_height.and_then(|h| self.inner_wall_vz(h, ctx));
    }
}

impl Bed {
    /// Long-term mean v_z / U of the YZ map cells next to the moving wall
    /// (centres at y < 2 d) inside the bed (1 d < z < `bed_height` - 1 d):
    /// the upward (> 0) or downward leg of the YZ secondary flow (SPEC §7.5).
    fn inner_wall_vz(&self, bed_height: f64, ctx: &DiagnosticsContext) -> Option<f64> {
        let (cols, rows) = self.map_shape;
        if self.frames == 0 || self.map_vz.len() != cols * rows {
            return None;
        }
        let d = ctx.diameter;
        let (width, height) = (ctx.gap / cols as f64, ctx.height / rows as f64);
        let wall_cols = ((2.0 * d / width).round() as usize).clamp(1, cols);
        let in_bed = |r: usize| {
            let z = (r as f64 + 0.5) * height;
            z > d && z < bed_height - d
        };
        let cells: Vec<f64> = (0..rows)
            .filter(|&r| in_bed(r))
            .flat_map(|r| (0..wall_cols).map(move |c| r * cols + c))
            .map(|k| self.map_vz[k] / self.frames as f64)
            .collect();
        (!cells.is_empty()).then(|| cells.iter().sum::<f64>() / cells.len() as f64)
    }

    /// Height profiles (this frame and long-term) and the long-term YZ maps.
    fn log_profiles(
        &self,
        rec: &mut Recorder,
        ctx: &DiagnosticsContext,
    ) -> Result<(), RecordError> {
        let range = (0.0, ctx.height);
        let quantities = |p: &HeightProfiles| {
            [
                ("solids_fraction", p.solids_fraction.clone()),
                ("velocity", p.velocity.clone()),
                ("temperature", p.temperature.clone()),
            ]
        };
        for (q, values) in quantities(&self.profiles) {
            rec.log_histogram(&layout::height_profile(q), &values, range)?;
        }
        if self.frames == 0 {
            return Ok(());
        }
        let n = self.frames as f64;
        for (q, values) in quantities(&self.long_term.scaled(n)) {
            rec.log_histogram(
                &layout::height_profile(&layout::long_term(q)),
                &values,
                range,
            )?;
        }
        let (cols, rows) = self.map_shape;
        for (path, sum) in [
            (layout::MAP_YZ_VY, &self.map_vy),
            (layout::MAP_YZ_VZ, &self.map_vz),
        ] {
            // Top row first, so that z points up in the tensor view.
            let mean: Vec<f64> = sum
                .chunks(cols)
                .rev()
                .flat_map(|row| row.iter().map(|v| v / n))
                .collect();
            rec.log_matrix(path, [rows, cols], &mean, ["z (top first)", "y"])?;
        }
        Ok(())
    }
}
