//! Coarse-grained (CG) continuum fields across the gap (Goldhirsch 2010;
//! Weinhart et al. 2012, MercuryCG), in one dimension: y, averaged over x
//! and z (and over frames by the observer).
//!
//! With a kernel `W` of width w (unit integral) and `A = Lx Lz`:
//! - density `rho(y) = (1/A) sum_i m_i W(y - y_i)`, solids fraction
//!   `nu(y) = (1/A) sum_i V_i W(y - y_i)`, momentum `p(y) = (1/A) sum_i m_i v_i W`,
//!   velocity `u = p / rho`;
//! - kinetic stress `sigma_k = (1/A) sum_i m_i v'_i (x) v'_i W`, `v'_i = v_i - u(y)`
//!   (`= M - p (x) p / rho` with the flux `M = (1/A) sum_i m_i v_i (x) v_i W`);
//! - contact stress `sigma_c = (1/A) sum_c f_ij (x) r_ij L_ij(y)`, `r_ij = r_i - r_j`,
//!   `f_ij` the force on i, `L_ij(y) = int_0^1 W(y - y_i + s r_ij,y) ds` (the
//!   kernel along the branch vector). A free–wall contact spreads from the free
//!   centre to the wall-sphere centre; a floor contact from the centre to the
//!   contact point;
//! - wall force below y, `B(y) = (1/A) sum_(boundary contacts) f C(y - y_w)`
//!   (`C` the kernel's CDF, `y_w` the wall-sphere centre): the walls' pull on
//!   the spheres, spread about the wall-sphere centres;
//! - momentum below y, `Q(y) = (1/A) sum_i m_i v_i C(y - y_i)`.
//!
//! These fields satisfy `d/dt p + d/dy (M_.y + sigma_c,.y) = dB/dy` exactly;
//! integrated from below the lowest kernel (where all vanish),
//! `M_.y + sigma_c,.y - B + dQ/dt = 0` at every y and every instant. Over a
//! window, `dQ/dt` is `(Q(t1) - Q(t0)) / (t1 - t0)`; in steady shear it
//! tends to 0, and `sigma_xy = B_x`, `sigma_yy = B_y` across the whole gap.
//!
//! Output points are bin averages `(1/dy) int_bin field dy`, exact through
//! the CDF `C` (point quantities) and its antiderivative `D(x) = int C`
//! (branch line integrals: `int_bin r_y L_ij = [D(y - y_j) - D(y - y_i)]`
//! between the bin's edges), closed forms for both kernels. So
//! `sum_k rho_k dy A` is the mass exactly; the grid covers the gap 0..H and
//! goes on beyond a wall plane in whole bins as far as a kernel reaches (the
//! smoothed spheres and branches reach past the planes). On a periodic y the
//! grid is one period and the kernel wraps (with Lees–Edwards images, the
//! image n of a sphere moving at `v + n V x`, V the images' velocity); `B`
//! and `Q` need a bounded gap.

use crate::config::CgKernel;
use crate::engine::Simulation;
use crate::engine::neighbours::FLOOR;
use crate::engine::particles::Vec3;
use std::f64::consts::PI;

/// Lucy support over the width: `c = sqrt(21/2) w` (the 1-D Lucy polynomial
/// of support c has variance `2 c^2 / 21`).
pub const LUCY_SUPPORT_PER_WIDTH: f64 = 3.240_370_349_203_93;
/// Gaussian cut-off in widths (standard deviations).
pub const GAUSSIAN_CUTOFF_PER_WIDTH: f64 = 3.0;

/// Support (half-width) of `kernel` in widths w.
pub fn support_per_width(kernel: CgKernel) -> f64 {
    match kernel {
        CgKernel::Lucy => LUCY_SUPPORT_PER_WIDTH,
        CgKernel::Gaussian => GAUSSIAN_CUTOFF_PER_WIDTH,
    }
}

/// A 1-D CG kernel of unit integral, with its CDF and the CDF's antiderivative.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Kernel {
    pub kind: CgKernel,
    /// Width w: standard deviation (of the untruncated Gaussian) [m].
    pub width: f64,
    /// Support c: `W(x) = 0` for `|x| >= c` [m].
    pub support: f64,
    /// Gaussian: `erf(k / sqrt 2)`, the mass inside the cut-off `k w`.
    norm: f64,
}

impl Kernel {
    pub fn new(kind: CgKernel, width: f64) -> Self {
        let k = support_per_width(kind);
        Self {
            kind,
            width,
            support: k * width,
            norm: libm::erf(k / std::f64::consts::SQRT_2),
        }
    }

    /// `W(x)` [1/m]: Lucy `(5 / 4c) (1 - 6 s^2 + 8 |s|^3 - 3 s^4)`, `s = x / c`;
    /// Gaussian `exp(-x^2 / 2w^2) / (sqrt(2 pi) w erf(k / sqrt 2))`.
    pub fn value(&self, x: f64) -> f64 {
        let c = self.support;
        if x.abs() >= c {
            return 0.0;
        }
        match self.kind {
            CgKernel::Lucy => {
                let s = (x / c).abs();
                1.25 / c * (1.0 + s * s * (-6.0 + s * (8.0 - 3.0 * s)))
            }
            CgKernel::Gaussian => {
                let t = x / self.width;
                (-0.5 * t * t).exp() / ((2.0 * PI).sqrt() * self.width * self.norm)
            }
        }
    }

    /// CDF `C(x) = int_-inf^x W`: Lucy `1/2 + sgn(s) (5/4) (u - 2u^3 + 2u^4 - 3u^5/5)`,
    /// `u = |s|`; Gaussian `1/2 + erf(x / (sqrt 2 w)) / (2 erf(k / sqrt 2))`.
    #[inline]
    pub fn cdf(&self, x: f64) -> f64 {
        let c = self.support;
        if x <= -c {
            return 0.0;
        }
        if x >= c {
            return 1.0;
        }
        match self.kind {
            CgKernel::Lucy => {
                let s = x / c;
                let u = s.abs();
                let half = 1.25 * u * (1.0 + u * u * (-2.0 + u * (2.0 - 0.6 * u)));
                0.5 + half.copysign(s)
            }
            CgKernel::Gaussian => {
                0.5 + libm::erf(x / (std::f64::consts::SQRT_2 * self.width)) / (2.0 * self.norm)
            }
        }
    }

    /// `D(x) = int_-inf^x C` [m]: 0 below `-c`, `x` above `c` (zero mean);
    /// Lucy `c/8 + x/2 + (5c/4) (u^2/2 - u^4/2 + 2u^5/5 - u^6/10)`;
    /// Gaussian `x/2 + [x erf(x/a) + (a / sqrt pi) (exp(-x^2/a^2) - exp(-k^2/2))] / (2 erf(k / sqrt 2))`, `a = sqrt 2 w`.
    #[inline]
    pub fn cdf_integral(&self, x: f64) -> f64 {
        let c = self.support;
        if x <= -c {
            return 0.0;
        }
        if x >= c {
            return x;
        }
        match self.kind {
            CgKernel::Lucy => {
                let u = (x / c).abs();
                let u2 = u * u;
                let e = 1.25 * c * u2 * (0.5 + u2 * (-0.5 + u * (0.4 - 0.1 * u)));
                0.125 * c + 0.5 * x + e
            }
            CgKernel::Gaussian => {
                let a = std::f64::consts::SQRT_2 * self.width;
                let k = support_per_width(CgKernel::Gaussian);
                let tail = (-0.5 * k * k).exp();
                let t = x / a;
                0.5 * x
                    + (x * libm::erf(t) + a / PI.sqrt() * ((-t * t).exp() - tail))
                        / (2.0 * self.norm)
            }
        }
    }
}

/// The output grid: `bins` equal bins from `lo` (the gap's plus, beyond bounded
/// ends, `extension` bins on each side), over the cross-section `area`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CgGrid {
    /// Lower edge of bin 0 [m].
    pub lo: f64,
    /// Bin width dy [m].
    pub bin_width: f64,
    /// Bins in all.
    pub bins: usize,
    /// Bins beyond each wall plane (0 on a periodic y).
    pub extension: usize,
    /// Cross-section `A = Lx Lz` [m^2].
    pub area: f64,
    /// Period of y [m], when y is periodic.
    pub period: Option<f64>,
}

impl CgGrid {
    /// `gap_bins` bins over the gap `0..gap` (one period when `periodic`),
    /// extended beyond bounded ends as far as `support` reaches.
    pub fn across_gap(gap: f64, gap_bins: usize, area: f64, periodic: bool, support: f64) -> Self {
        let bin_width = gap / gap_bins as f64;
        let extension = if periodic {
            0
        } else {
            (support / bin_width).ceil() as usize
        };
        Self {
            lo: -(extension as f64) * bin_width,
            bin_width,
            bins: gap_bins + 2 * extension,
            extension,
            area,
            period: periodic.then_some(gap),
        }
    }

    /// Edge `k` (0..=bins) [m].
    #[inline]
    pub fn edge(&self, k: usize) -> f64 {
        self.lo + k as f64 * self.bin_width
    }

    /// Bin centres [m].
    pub fn centres(&self) -> Vec<f64> {
        (0..self.bins)
            .map(|k| self.edge(k) + 0.5 * self.bin_width)
            .collect()
    }

    /// Volume of a bin `A dy` [m^3].
    pub fn bin_volume(&self) -> f64 {
        self.area * self.bin_width
    }

    /// Bins that `[a, b]` reaches (empty when outside).
    #[inline]
    fn range(&self, a: f64, b: f64) -> std::ops::Range<usize> {
        let k = |y: f64| ((y - self.lo) / self.bin_width).floor();
        let lo = k(a).max(0.0);
        let hi = (k(b) + 1.0).min(self.bins as f64);
        if hi <= lo {
            return 0..0;
        }
        lo as usize..hi as usize
    }

    /// A contribution's periodic images `(n, shift n L)`: n = 0, and -1, +1 on a periodic y.
    #[inline]
    fn images(&self) -> impl Iterator<Item = (f64, f64)> {
        let l = self.period.unwrap_or(0.0);
        let n = if self.period.is_some() { 3 } else { 1 };
        [(0.0, 0.0), (-1.0, -l), (1.0, l)].into_iter().take(n)
    }
}

/// `add(k, int_bin W(y - y0) dy)` for every bin the kernel about `y0` reaches
/// (the CDF between the bin's edges, so the weights add up to 1).
#[inline]
pub fn spread_point(kernel: &Kernel, grid: &CgGrid, y0: f64, mut add: impl FnMut(usize, f64)) {
    spread_point_images(kernel, grid, y0, |k, w, _| add(k, w));
}

/// [`spread_point`], with `add(k, w, n)` told the image n (-1, 0, +1) the
/// weight comes from (on a periodic y, the kernel's part beyond an end).
#[inline]
pub fn spread_point_images(
    kernel: &Kernel,
    grid: &CgGrid,
    y0: f64,
    mut add: impl FnMut(usize, f64, f64),
) {
    let c = kernel.support;
    for (image, shift) in grid.images() {
        let y = y0 + shift;
        let range = grid.range(y - c, y + c);
        let mut below = kernel.cdf(grid.edge(range.start) - y);
        for k in range {
            let next = kernel.cdf(grid.edge(k + 1) - y);
            add(k, next - below, image);
            below = next;
        }
    }
}

/// Below this `|r_y| / c` a branch is spread as a point at its midpoint
/// (error `O((r_y/c)^2)`, below the cancellation error of the exact form).
const FLAT_BRANCH: f64 = 1e-5;

/// `add(k, int_bin L, int_bin r_y L)` for every bin the branch kernel
/// `L(y) = int_0^1 W(y - y_i + s (y_i - y_j)) ds` reaches: with
/// `G(e) = D(e - y_j) - D(e - y_i)`, `int_bin r_y L = G(top) - G(bottom)`
/// (exact) and `int_bin L` that over `r_y` (the midpoint's weight when the
/// branch is flat in y).
#[inline]
pub fn spread_branch(
    kernel: &Kernel,
    grid: &CgGrid,
    yi0: f64,
    yj0: f64,
    mut add: impl FnMut(usize, f64, f64),
) {
    let c = kernel.support;
    let ry = yi0 - yj0;
    if ry.abs() < FLAT_BRANCH * c {
        spread_point(kernel, grid, 0.5 * (yi0 + yj0), |k, w| add(k, w, ry * w));
        return;
    }
    for (_, shift) in grid.images() {
        let (yi, yj) = (yi0 + shift, yj0 + shift);
        let range = grid.range(yi.min(yj) - c, yi.max(yj) + c);
        let g = |e: f64| kernel.cdf_integral(e - yj) - kernel.cdf_integral(e - yi);
        let mut below = g(grid.edge(range.start));
        for k in range {
            let next = g(grid.edge(k + 1));
            let wy = next - below;
            add(k, wy / ry, wy);
            below = next;
        }
    }
}

/// `add(k, int_bin C(y - y0) dy, 0)` for the bins about `y0` where `C` is
/// neither 0 nor 1, and `add(k, 0, 1)` at the first bin wholly above (the
/// integral is `dy` there and in every bin above): the bin integrals of a
/// cumulative field.
#[inline]
pub fn spread_cumulative(
    kernel: &Kernel,
    grid: &CgGrid,
    y0: f64,
    mut add: impl FnMut(usize, f64, f64),
) {
    let c = kernel.support;
    for (_, shift) in grid.images() {
        let y = y0 + shift;
        let range = grid.range(y - c, y + c);
        let mut below = kernel.cdf_integral(grid.edge(range.start) - y);
        for k in range.clone() {
            let next = kernel.cdf_integral(grid.edge(k + 1) - y);
            add(k, next - below, 0.0);
            below = next;
        }
        if range.end < grid.bins && range.end > 0 {
            add(range.end, 0.0, 1.0);
        } else if range.is_empty() && y < grid.lo {
            add(0, 0.0, 1.0);
        }
    }
}

/// Sums of one bin: each is the bin integral `A int_bin (field) dy` (SI
/// units of the field times m^3).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CgBin {
    /// `sum m W` [kg].
    pub mass: f64,
    /// `sum V W` [m^3].
    pub volume: f64,
    /// `sum m v W` [kg m/s].
    pub momentum: [f64; 3],
    /// `sum m v (x) v W`, row-major [kg m^2/s^2].
    pub momentum_flux: [f64; 9],
    /// `sum f (x) r L`, row-major [N m].
    pub contact_stress: [f64; 9],
    /// `sum f int C` over boundary contacts inside the kernel's reach [N m].
    pub wall_force_partial: [f64; 3],
    /// Boundary forces whose kernel lies wholly below this bin [N]; the
    /// running sum over bins, times dy, completes `wall_force_partial`.
    pub wall_force_step: [f64; 3],
}

impl CgBin {
    fn fields_mut(&mut self) -> impl Iterator<Item = &mut f64> {
        std::iter::once(&mut self.mass)
            .chain(std::iter::once(&mut self.volume))
            .chain(self.momentum.iter_mut())
            .chain(self.momentum_flux.iter_mut())
            .chain(self.contact_stress.iter_mut())
            .chain(self.wall_force_partial.iter_mut())
            .chain(self.wall_force_step.iter_mut())
    }

    /// Element-wise `self += scale * other`.
    pub fn add_scaled(&mut self, other: &CgBin, scale: f64) {
        let mut other = *other;
        for (a, b) in self.fields_mut().zip(other.fields_mut()) {
            *a += scale * *b;
        }
    }
}

/// Adds the state of `sim` (all free spheres, every contact of the last
/// force evaluation) to `out` (one [`CgBin`] per grid bin), in a fixed order:
/// spheres by index, then contacts in list order. With Lees–Edwards images
/// in y, the image n of a sphere moves at `v + n V x` (V the images' velocity).
pub fn add_state(sim: &Simulation, kernel: &Kernel, grid: &CgGrid, out: &mut [CgBin]) {
    let b = &sim.bodies;
    let image_velocity = sim.boundaries.domain.sliding.image_velocity;
    for i in 0..b.n_dynamic {
        let m = b.mass[i];
        let volume = 4.0 / 3.0 * PI * b.radius[i].powi(3);
        spread_point_images(kernel, grid, b.position[i].y, |k, w, image| {
            let mut v = b.velocity[i];
            v.x += image * image_velocity;
            let bin = &mut out[k];
            bin.mass += m * w;
            bin.volume += volume * w;
            for a in 0..3 {
                bin.momentum[a] += m * v[a] * w;
                for c in 0..3 {
                    bin.momentum_flux[3 * a + c] += m * v[a] * v[c] * w;
                }
            }
        });
    }
    add_contacts(sim, kernel, grid, out);
}

/// The contact stress of every contact, and the boundary forces of the
/// wall-sphere and floor contacts.
fn add_contacts(sim: &Simulation, kernel: &Kernel, grid: &CgGrid, out: &mut [CgBin]) {
    let b = &sim.bodies;
    for contact in sim.neighbours.contact_records().iter().flatten() {
        let i = contact.i as usize;
        let ri = b.position[i];
        let (branch, boundary_y) = if contact.j == FLOOR {
            // From the centre to the contact point on the floor below it.
            (Vec3::new(0.0, 0.0, contact.lever[0]), Some(ri.y))
        } else {
            let j = contact.j as usize;
            let d = sim.boundaries.domain.min_image(b.position[j] - ri);
            (-d, (j >= b.n_dynamic).then_some(ri.y + d.y))
        };
        let f = contact.force;
        spread_branch(kernel, grid, ri.y, ri.y - branch.y, |k, w_line, w_y| {
            let s = &mut out[k].contact_stress;
            for a in 0..3 {
                s[3 * a] += f[a] * branch.x * w_line;
                s[3 * a + 1] += f[a] * w_y;
                s[3 * a + 2] += f[a] * branch.z * w_line;
            }
        });
        if let Some(yw) = boundary_y {
            spread_cumulative(kernel, grid, yw, |k, w, step| {
                for a in 0..3 {
                    out[k].wall_force_partial[a] += f[a] * w;
                    out[k].wall_force_step[a] += f[a] * step;
                }
            });
        }
    }
}

/// Adds the bin integrals `A int_bin Q dy` of the momentum below y of the
/// free spheres to `partial` (inside the kernels' reach) and `step` (the
/// momenta whose kernel lies wholly below a bin, at the first such bin).
pub fn add_momentum_below(
    sim: &Simulation,
    kernel: &Kernel,
    grid: &CgGrid,
    partial: &mut [[f64; 3]],
    step: &mut [[f64; 3]],
) {
    let b = &sim.bodies;
    for i in 0..b.n_dynamic {
        let p = b.velocity[i] * b.mass[i];
        spread_cumulative(kernel, grid, b.position[i].y, |k, w, s| {
            for a in 0..3 {
                partial[k][a] += p[a] * w;
                step[k][a] += p[a] * s;
            }
        });
    }
}

/// Bin averages of a cumulative field from its bin integrals `partial` and
/// `step` (see [`spread_cumulative`]), written to `out` [field units].
pub fn cumulative_averages(
    grid: &CgGrid,
    partial: &[[f64; 3]],
    step: &[[f64; 3]],
    out: &mut [[f64; 3]],
) {
    let scale = 1.0 / grid.bin_volume();
    let mut running = [0.0; 3];
    for k in 0..out.len() {
        for a in 0..3 {
            running[a] += step[k][a];
            out[k][a] = (partial[k][a] + running[a] * grid.bin_width) * scale;
        }
    }
}

/// Bin-averaged CG fields (SI), from sums over `frames` frames.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct CgFields {
    /// Bin centres [m].
    pub centres: Vec<f64>,
    /// Density rho [kg/m^3].
    pub density: Vec<f64>,
    pub solids_fraction: Vec<f64>,
    /// Velocity `u = p / rho` [m/s] (0 where rho = 0).
    pub velocity: Vec<[f64; 3]>,
    /// Kinetic stress `M - p (x) p / rho`, row-major [Pa].
    pub kinetic_stress: Vec<[f64; 9]>,
    /// Contact stress, row-major [Pa].
    pub contact_stress: Vec<[f64; 9]>,
    /// Temperature `tr(sigma_k) / (3 rho)` [m^2/s^2].
    pub temperature: Vec<f64>,
    /// Wall force per area on the spheres below y, B [Pa].
    pub wall_force_below: Vec<[f64; 3]>,
    /// Rate of change of the momentum below y over the window, dQ/dt [Pa]
    /// (empty when not known).
    pub momentum_rate_below: Vec<[f64; 3]>,
}

impl CgFields {
    /// Time means of `sums` (over `frames` frames) as bin averages.
    pub fn new(grid: &CgGrid, sums: &[CgBin], frames: usize) -> Self {
        let scale = 1.0 / (grid.bin_volume() * frames.max(1) as f64);
        let mut out = Self {
            centres: grid.centres(),
            ..Default::default()
        };
        let partial: Vec<[f64; 3]> = sums.iter().map(|b| b.wall_force_partial).collect();
        let step: Vec<[f64; 3]> = sums.iter().map(|b| b.wall_force_step).collect();
        out.wall_force_below = vec![[0.0; 3]; sums.len()];
        cumulative_averages(grid, &partial, &step, &mut out.wall_force_below);
        let per_frame = 1.0 / frames.max(1) as f64;
        for b in &mut out.wall_force_below {
            *b = b.map(|x| x * per_frame);
        }
        for bin in sums {
            let rho = bin.mass * scale;
            let p = bin.momentum.map(|x| x * scale);
            let u = if rho > 0.0 {
                p.map(|x| x / rho)
            } else {
                [0.0; 3]
            };
            let kinetic: [f64; 9] =
                std::array::from_fn(|n| bin.momentum_flux[n] * scale - p[n / 3] * u[n % 3]);
            out.temperature.push(if rho > 0.0 {
                (kinetic[0] + kinetic[4] + kinetic[8]) / (3.0 * rho)
            } else {
                0.0
            });
            out.density.push(rho);
            out.solids_fraction.push(bin.volume * scale);
            out.velocity.push(u);
            out.kinetic_stress.push(kinetic);
            out.contact_stress
                .push(bin.contact_stress.map(|x| x * scale));
        }
        out
    }

    /// Momentum balance residual `sigma_a,y - B_a + dQ_a/dt` per bin [Pa]
    /// (0 in every bin but for the sampling of the frames; `dQ/dt` taken as 0
    /// when not known).
    pub fn balance_residual(&self, a: usize) -> Vec<f64> {
        let sigma = self.stress(a, 1);
        (0..sigma.len())
            .map(|k| {
                let rate = self.momentum_rate_below.get(k).map_or(0.0, |q| q[a]);
                sigma[k] - self.wall_force_below[k][a] + rate
            })
            .collect()
    }

    /// Momentum flux through a y-plane `M_a,y + sigma_c,a,y = sigma_a,y + rho u_a u_y`
    /// per bin [Pa].
    pub fn momentum_flux(&self, a: usize) -> Vec<f64> {
        let sigma = self.stress(a, 1);
        (0..sigma.len())
            .map(|k| sigma[k] + self.density[k] * self.velocity[k][a] * self.velocity[k][1])
            .collect()
    }

    /// Total stress component `(a, b)` (kinetic + contact) per bin [Pa].
    pub fn stress(&self, a: usize, b: usize) -> Vec<f64> {
        self.kinetic_stress
            .iter()
            .zip(&self.contact_stress)
            .map(|(k, c)| k[3 * a + b] + c[3 * a + b])
            .collect()
    }
}

#[cfg(test)]
mod tests;
