//! Bulk measurements of a cell in homogeneous simple shear
//! `u_x = gamma_dot (y - y_c)` (Lees–Edwards): the fluctuation velocities
//! `c = v - u(y)`, the stress tensor `P = P_k + P_c` with
//! `P_k = (1/V) sum m c c` and `P_c = -(1/V) sum_contacts r_ij F_i`
//! (`r_ij = r_j - r_i`, F_i the force on i; positive in compression), the
//! granular temperature `T = sum m c^2 / (3 sum m)` and the moments of c.

use crate::engine::Simulation;
use crate::engine::particles::Vec3;

/// A 3 x 3 tensor, row-major [Pa].
pub type Tensor = [[f64; 3]; 3];

/// The sums of one frame of a homogeneous shear cell.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ShearCellFrame {
    /// Kinetic stress `(1/V) sum m c_a c_b` [Pa].
    pub kinetic_stress: Tensor,
    /// Contact stress `-(1/V) sum r_a F_b` [Pa].
    pub contact_stress: Tensor,
    /// Granular temperature `sum m c^2 / (3 sum m)` [m^2/s^2].
    pub temperature: f64,
    /// `<c_a^2>` per axis (number average) [m^2/s^2].
    pub c2: [f64; 3],
    /// `<c_a^4>` per axis [m^4/s^4].
    pub c4: [f64; 3],
    /// Collisions begun since the previous frame, and its time [s].
    pub collisions: u64,
    pub interval: f64,
}

/// The mean velocity of the imposed profile at height y.
#[inline]
fn imposed_velocity(shear_rate: f64, y: f64, y_centre: f64) -> Vec3 {
    Vec3::new(shear_rate * (y - y_centre), 0.0, 0.0)
}

/// Measures the frame's stresses and velocity moments; `collisions` and
/// `interval` are left for the caller.
pub fn measure(sim: &Simulation, shear_rate: f64) -> ShearCellFrame {
    let b = &sim.bodies;
    let domain = &sim.boundaries.domain;
    let volume = domain.volume();
    let y_centre = domain.lo.y + 0.5 * domain.lengths.y;
    let n = b.n_dynamic;
    let mut f = ShearCellFrame::default();
    let mut mass = 0.0;
    let mut mc2 = 0.0;
    for i in 0..n {
        let c = b.velocity[i] - imposed_velocity(shear_rate, b.position[i].y, y_centre);
        let m = b.mass[i];
        mass += m;
        mc2 += m * c.norm_squared();
        for a in 0..3 {
            f.c2[a] += c[a] * c[a];
            f.c4[a] += c[a].powi(4);
            for k in 0..3 {
                f.kinetic_stress[a][k] += m * c[a] * c[k] / volume;
            }
        }
    }
    let count = n.max(1) as f64;
    f.c2.iter_mut().for_each(|x| *x /= count);
    f.c4.iter_mut().for_each(|x| *x /= count);
    f.temperature = if mass > 0.0 { mc2 / (3.0 * mass) } else { 0.0 };
    for c in sim.neighbours.contacts() {
        let r = domain.min_image(b.position[c.j as usize] - b.position[c.i as usize]);
        for a in 0..3 {
            for k in 0..3 {
                f.contact_stress[a][k] -= r[a] * c.force[k] / volume;
            }
        }
    }
    f
}

impl ShearCellFrame {
    /// `P = P_k + P_c` [Pa].
    pub fn stress(&self) -> Tensor {
        let mut p = self.kinetic_stress;
        for (row, c) in p.iter_mut().zip(&self.contact_stress) {
            for (x, y) in row.iter_mut().zip(c) {
                *x += y;
            }
        }
        p
    }

    /// Adds `other` to these sums, and its collisions and interval to the totals.
    pub fn add(&mut self, other: &Self) {
        self.add_scaled(other, 1.0);
        self.collisions += other.collisions;
        self.interval += other.interval;
    }

    /// Takes `other` (the same sums at an earlier frame) off these.
    pub fn subtract(&mut self, other: &Self) {
        self.add_scaled(other, -1.0);
        self.collisions -= other.collisions;
        self.interval -= other.interval;
    }

    /// These sums over `frames` frames as a mean frame; the collisions and
    /// the interval stay totals (a rate is their ratio).
    pub fn mean(&self, frames: usize) -> Self {
        let mut m = Self {
            collisions: self.collisions,
            interval: self.interval,
            ..Self::default()
        };
        m.add_scaled(self, 1.0 / frames.max(1) as f64);
        m
    }

    /// Adds `w` times the stress, temperature and moment sums of `other`.
    fn add_scaled(&mut self, other: &Self, w: f64) {
        for a in 0..3 {
            for k in 0..3 {
                self.kinetic_stress[a][k] += w * other.kinetic_stress[a][k];
                self.contact_stress[a][k] += w * other.contact_stress[a][k];
            }
            self.c2[a] += w * other.c2[a];
            self.c4[a] += w * other.c4[a];
        }
        self.temperature += w * other.temperature;
    }
}

/// The normalised bulk figures of a (mean) frame: `rho_p` the material
/// density [kg/m^3], `d` [m], `n` free spheres.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct ShearCellFigures {
    /// `T / (d gamma_dot)^2`.
    pub temperature_star: f64,
    /// `p / (rho_p d^2 gamma_dot^2)`, `p = tr(P) / 3`.
    pub pressure_star: f64,
    /// Kinetic and contact parts of `pressure_star`.
    pub pressure_kinetic_star: f64,
    pub pressure_contact_star: f64,
    /// `tau / (rho_p d^2 gamma_dot^2)`, `tau = -P_xy`.
    pub shear_stress_star: f64,
    /// `tau / p`.
    pub stress_ratio: f64,
    /// Normal stress differences `(P_xx - P_yy) / p` and `(P_yy - P_zz) / p`.
    pub normal_stress_difference_1: f64,
    pub normal_stress_difference_2: f64,
    /// Collisions per sphere per unit time over `gamma_dot` (each collision
    /// counts for both spheres).
    pub collision_frequency_star: f64,
    /// `<c_a^4> / <c_a^2>^2` per axis (3 for a Maxwellian).
    pub flatness: [f64; 3],
    /// `<c_a^2> / (3 T)` per axis (1/3 when isotropic).
    pub anisotropy: [f64; 3],
}

impl ShearCellFigures {
    pub fn new(f: &ShearCellFrame, shear_rate: f64, density: f64, d: f64, n: usize) -> Self {
        let stress_scale = density * d * d * shear_rate * shear_rate;
        let p = f.stress();
        let trace = |t: &Tensor| (t[0][0] + t[1][1] + t[2][2]) / 3.0;
        let pressure = trace(&p);
        let c2_sum: f64 = f.c2.iter().sum();
        let collisions_per_time = if f.interval > 0.0 {
            2.0 * f.collisions as f64 / (n.max(1) as f64 * f.interval)
        } else {
            0.0
        };
        Self {
            temperature_star: f.temperature / (d * shear_rate).powi(2),
            pressure_star: pressure / stress_scale,
            pressure_kinetic_star: trace(&f.kinetic_stress) / stress_scale,
            pressure_contact_star: trace(&f.contact_stress) / stress_scale,
            shear_stress_star: -p[0][1] / stress_scale,
            stress_ratio: -p[0][1] / pressure,
            normal_stress_difference_1: (p[0][0] - p[1][1]) / pressure,
            normal_stress_difference_2: (p[1][1] - p[2][2]) / pressure,
            collision_frequency_star: collisions_per_time / shear_rate,
            flatness: std::array::from_fn(|a| f.c4[a] / (f.c2[a] * f.c2[a])),
            anisotropy: std::array::from_fn(|a| f.c2[a] / c2_sum),
        }
    }
}
