//! Long-term coarse-grained fields across the gap (`[coarse_grain]`; see
//! [`crate::diagnostics::coarse_grain`]): each frame's bin sums are added
//! to the long-term sums from `run.average_from` on; the means are logged
//! under `/profiles/cg/long_term/<quantity>` and reported in `summary.toml`.

use crate::config::{self, Derived, Scenario};
use crate::diagnostics::coarse_grain::{
    CgBin, CgFields, CgGrid, Kernel, add_momentum_below, add_state, cumulative_averages,
};
use crate::diagnostics::context::DiagnosticsContext;
use crate::diagnostics::observer::{FrameReport, Logged, Observer, RunReport};
use crate::engine::Simulation;
use crate::record::Recorder;
use crate::record::layout::cg;
use serde::Serialize;

/// Kernel, grid, the frame's sums and the long-term sums.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CoarseGrain {
    pub kernel: Kernel,
    pub grid: CgGrid,
    /// Flow-particle diameter d, for the report [m].
    diameter: f64,
    /// Gap H (the period on a periodic y) [m].
    gap: f64,
    /// Frames in the long-term sums.
    pub frames: usize,
    sums: Vec<CgBin>,
    /// The last frame's sums (scratch, reused).
    #[serde(skip)]
    frame: Vec<CgBin>,
    /// The last frame's momentum below y: bin integrals (scratch) and bin averages.
    #[serde(skip)]
    frame_q: [Vec<[f64; 3]>; 3],
    /// Momentum below y, Q [kg/(m s)], at the window's first and latest
    /// frames, and their times [s].
    first_q: Vec<[f64; 3]>,
    last_q: Vec<[f64; 3]>,
    first_time: f64,
    last_time: f64,
}

impl CoarseGrain {
    /// The observer of the `[coarse_grain]` table of `s`: the gap is y, from
    /// the geometry (0..H, periodic or between walls), over `A = Lx Lz`.
    pub fn new(cg: &config::CoarseGrain, s: &Scenario, d: &Derived) -> Self {
        let [lx, gap, lz] = d.lengths;
        let kernel = Kernel::new(cg.kernel, cg.width_d * d.diameter);
        let periodic = s.geometry.periodic.iter().any(|a| a == "y");
        let grid = CgGrid::across_gap(gap, cg.bins, lx * lz, periodic, kernel.support);
        Self {
            kernel,
            grid,
            diameter: d.diameter,
            gap,
            frames: 0,
            sums: vec![CgBin::default(); grid.bins],
            frame: vec![CgBin::default(); grid.bins],
            frame_q: Default::default(),
            first_q: vec![],
            last_q: vec![],
            first_time: 0.0,
            last_time: 0.0,
        }
    }

    /// The sums of the frames since `earlier` (this observer then).
    pub fn since(&self, earlier: &Self) -> Self {
        let mut out = self.clone();
        out.frames -= earlier.frames;
        for (a, b) in out.sums.iter_mut().zip(&earlier.sums) {
            a.add_scaled(b, -1.0);
        }
        if earlier.frames > 0 {
            // The window starts after the earlier one's latest frame.
            out.first_q.clone_from(&earlier.last_q);
            out.first_time = earlier.last_time;
        }
        out
    }

    /// Long-term mean fields (None before `average_from`), with `dQ/dt`
    /// over the window when it spans time.
    pub fn long_term(&self) -> Option<CgFields> {
        (self.frames > 0).then(|| {
            let mut f = CgFields::new(&self.grid, &self.sums, self.frames);
            let span = self.last_time - self.first_time;
            if span > 0.0 && self.grid.period.is_none() {
                f.momentum_rate_below = (self.last_q.iter().zip(&self.first_q))
                    .map(|(l, e)| std::array::from_fn(|a| (l[a] - e[a]) / span))
                    .collect();
            }
            f
        })
    }

    /// The fields of the last observed frame.
    pub fn last_frame(&self) -> CgFields {
        CgFields::new(&self.grid, &self.frame, 1)
    }

    /// The last observed frame's momentum below y, Q [kg/(m s)] per bin.
    pub fn last_frame_momentum_below(&self) -> &[[f64; 3]] {
        &self.frame_q[2]
    }

    /// Sum of the last frame's bin masses [kg].
    pub fn last_frame_mass(&self) -> f64 {
        self.frame.iter().map(|b| b.mass).sum()
    }
}

impl Observer for CoarseGrain {
    fn observe(&mut self, sim: &Simulation, _ctx: &DiagnosticsContext, _frame: &mut FrameReport) {
        let n = self.grid.bins;
        self.frame.clear();
        self.frame.resize(n, CgBin::default());
        add_state(sim, &self.kernel, &self.grid, &mut self.frame);
        let [partial, step, q] = &mut self.frame_q;
        for v in [&mut *partial, &mut *step, &mut *q] {
            v.clear();
            v.resize(n, [0.0; 3]);
        }
        if self.grid.period.is_none() {
            // Momentum below y: a bounded gap only (on a periodic y it has no bottom).
            add_momentum_below(sim, &self.kernel, &self.grid, partial, step);
            cumulative_averages(&self.grid, partial, step, q);
        }
    }

    fn accumulate(&mut self, frame: &FrameReport) {
        if self.frames == 0 {
            self.first_q.clone_from(&self.frame_q[2]);
            self.first_time = frame.time;
        }
        self.last_q.clone_from(&self.frame_q[2]);
        self.last_time = frame.time;
        self.frames += 1;
        for (a, b) in self.sums.iter_mut().zip(&self.frame) {
            a.add_scaled(b, 1.0);
        }
    }

    fn log(&self, _frame: &FrameReport, _ctx: &DiagnosticsContext, rec: &mut Recorder) -> Logged {
        let Some(f) = self.long_term() else {
            return Ok(());
        };
        let edges: Vec<f64> = (0..=self.grid.bins).map(|k| self.grid.edge(k)).collect();
        let comp = |v: &[[f64; 9]], n: usize| v.iter().map(|s| s[n]).collect::<Vec<_>>();
        let vel = |a: usize| f.velocity.iter().map(|u| u[a]).collect::<Vec<_>>();
        let series: [(&str, Vec<f64>); 10] = [
            (cg::DENSITY, f.density.clone()),
            (cg::SOLIDS_FRACTION, f.solids_fraction.clone()),
            (cg::VELOCITY_X, vel(0)),
            (cg::TEMPERATURE, f.temperature.clone()),
            (cg::KINETIC_STRESS_YY, comp(&f.kinetic_stress, 4)),
            (cg::CONTACT_STRESS_YY, comp(&f.contact_stress, 4)),
            (cg::KINETIC_STRESS_XY, comp(&f.kinetic_stress, 1)),
            (cg::CONTACT_STRESS_XY, comp(&f.contact_stress, 1)),
            (cg::STRESS_YY, f.stress(1, 1)),
            (cg::STRESS_XY, f.stress(0, 1)),
        ];
        for (q, values) in series {
            rec.log_bars_over(&cg::path(q), &values, &edges)?;
        }
        Ok(())
    }

    fn report(&self, _sim: &Simulation, _ctx: &DiagnosticsContext, report: &mut RunReport) {
        // The scenario's observer is the first; any added later are not reported.
        if report.coarse_grain.is_none() {
            report.coarse_grain = Some(CoarseGrainReport::new(self));
        }
    }
}

/// The `[coarse_grain]` part of `summary.toml`: long-term bin averages (SI).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct CoarseGrainReport {
    pub kernel: String,
    /// Kernel width w (standard deviation) / d.
    pub width_d: f64,
    /// Kernel support c / d.
    pub support_d: f64,
    /// Bin width / d.
    pub bin_width_d: f64,
    pub frames: usize,
    /// Bin centres / H (below 0 and above 1: beyond the wall planes).
    pub centres_over_h: Vec<f64>,
    /// [kg/m^3].
    pub density: Vec<f64>,
    pub solids_fraction: Vec<f64>,
    /// u_x [m/s].
    pub velocity_x: Vec<f64>,
    /// `tr(sigma_k) / (3 rho)` [m^2/s^2].
    pub temperature: Vec<f64>,
    /// Stress components [Pa]: kinetic and contact, xx yy zz xy.
    pub kinetic_stress_xx: Vec<f64>,
    pub kinetic_stress_yy: Vec<f64>,
    pub kinetic_stress_zz: Vec<f64>,
    pub kinetic_stress_xy: Vec<f64>,
    pub contact_stress_xx: Vec<f64>,
    pub contact_stress_yy: Vec<f64>,
    pub contact_stress_zz: Vec<f64>,
    pub contact_stress_xy: Vec<f64>,
    /// Wall force per area on the spheres below y, x and y components [Pa].
    pub wall_force_below_x: Vec<f64>,
    pub wall_force_below_y: Vec<f64>,
    /// Rate of change of the momentum below y over the window, x and y [Pa]
    /// (empty on a periodic y).
    pub momentum_rate_below_x: Vec<f64>,
    pub momentum_rate_below_y: Vec<f64>,
    /// Largest momentum-balance residual `|sigma_.y - B + dQ/dt|` over the
    /// bins, x and y, over the largest `|sigma_.y|` (periodic y: the largest
    /// `|sigma_.y - mean|`) [-].
    pub balance_residual_x: f64,
    pub balance_residual_y: f64,
}

impl CoarseGrainReport {
    pub fn new(o: &CoarseGrain) -> Self {
        let f = o.long_term().unwrap_or_default();
        let comp = |v: &[[f64; 9]], n: usize| v.iter().map(|s| s[n]).collect::<Vec<_>>();
        let d = o.diameter;
        Self {
            kernel: o.kernel.kind.key().into(),
            width_d: o.kernel.width / d,
            support_d: o.kernel.support / d,
            bin_width_d: o.grid.bin_width / d,
            frames: o.frames,
            centres_over_h: o.grid.centres().iter().map(|y| y / o.gap).collect(),
            velocity_x: f.velocity.iter().map(|u| u[0]).collect(),
            kinetic_stress_xx: comp(&f.kinetic_stress, 0),
            kinetic_stress_yy: comp(&f.kinetic_stress, 4),
            kinetic_stress_zz: comp(&f.kinetic_stress, 8),
            kinetic_stress_xy: comp(&f.kinetic_stress, 1),
            contact_stress_xx: comp(&f.contact_stress, 0),
            contact_stress_yy: comp(&f.contact_stress, 4),
            contact_stress_zz: comp(&f.contact_stress, 8),
            contact_stress_xy: comp(&f.contact_stress, 1),
            wall_force_below_x: f.wall_force_below.iter().map(|b| b[0]).collect(),
            wall_force_below_y: f.wall_force_below.iter().map(|b| b[1]).collect(),
            momentum_rate_below_x: f.momentum_rate_below.iter().map(|q| q[0]).collect(),
            momentum_rate_below_y: f.momentum_rate_below.iter().map(|q| q[1]).collect(),
            balance_residual_x: relative_residual(&f, 0, o.grid.period.is_some()),
            balance_residual_y: relative_residual(&f, 1, o.grid.period.is_some()),
            density: f.density,
            solids_fraction: f.solids_fraction,
            temperature: f.temperature,
        }
    }
}

/// `max_k |sigma_a,y - B_a + dQ_a/dt| / max_k |sigma_a,y|` between walls; on
/// a periodic y (no walls, steady: `d sigma_a,y / dy = 0`) `max_k |sigma_a,y -
/// mean| / max_k |sigma_a,y|` (0 without stress).
pub fn relative_residual(f: &CgFields, a: usize, periodic: bool) -> f64 {
    let sigma = f.stress(a, 1);
    let largest = sigma.iter().fold(0.0_f64, |m, s| m.max(s.abs()));
    let residual = if periodic {
        let mean = sigma.iter().sum::<f64>() / sigma.len().max(1) as f64;
        sigma.iter().map(|s| s - mean).collect()
    } else {
        f.balance_residual(a)
    };
    let worst = residual.iter().fold(0.0_f64, |m, r| m.max(r.abs()));
    if largest > 0.0 { worst / largest } else { 0.0 }
}
