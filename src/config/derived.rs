//! Quantities derived from a scenario: masses, stiffnesses, time step (SPEC §2).

use super::{ContactModelKind, Scenario};
use std::f64::consts::PI;

/// Mass of a sphere of diameter `d` [m] and density `rho` [kg/m^3].
pub fn sphere_mass(diameter: f64, density: f64) -> f64 {
    density * PI / 6.0 * diameter.powi(3)
}

/// Hertz-matched loading stiffness (SPEC §2):
/// `alpha_max = [15 m v^2 (1 - nu^2) / (4 E sqrt(d))]^(2/5)`, `K1 = m (v / alpha_max)^2`.
/// Returns `(K1, alpha_max)`.
pub fn hertz_k1(
    mass: f64,
    diameter: f64,
    youngs_modulus: f64,
    poisson_ratio: f64,
    v_max: f64,
) -> (f64, f64) {
    let alpha_max = (15.0 * mass * v_max * v_max * (1.0 - poisson_ratio * poisson_ratio)
        / (4.0 * youngs_modulus * diameter.sqrt()))
    .powf(0.4);
    (mass * (v_max / alpha_max).powi(2), alpha_max)
}

/// Closest approach of a sphere of radius `big_r` to the centre plane of a
/// square array of touching wall spheres of radius `r`: `sqrt((R + r)^2 - 2 r^2)`.
pub fn closest_approach_square(big_r: f64, r: f64) -> f64 {
    ((big_r + r).powi(2) - 2.0 * r * r).sqrt()
}

/// Closest approach for a triangular (hexagonal) array of touching spheres:
/// the hollow sits at distance `r * 2/sqrt(3)` from the three nearest centres.
pub fn closest_approach_triangular(big_r: f64, r: f64) -> f64 {
    ((big_r + r).powi(2) - 4.0 * r * r / 3.0).sqrt()
}

/// Derived quantities of a scenario, in SI units.
#[derive(Clone, Debug, PartialEq)]
pub struct Derived {
    /// Flow particle diameter d [m].
    pub diameter: f64,
    /// Mass of a flow particle of diameter d [kg].
    pub flow_mass: f64,
    /// Loading stiffness K1 [N/m].
    pub k1: f64,
    /// Constant unloading stiffness `K2 = K1 / e^2` [N/m].
    pub k2: f64,
    /// Tangential stiffness K_T0 [N/m].
    pub kt0: f64,
    /// Linear model normal damping `eta_n` for two flow particles [kg/s].
    pub eta_n: f64,
    /// Contact duration used for the time step, `tau = pi e sqrt(m / (2 K1))` [s].
    pub tau: f64,
    /// Time step `dt = tau / n` [s].
    pub dt: f64,
    /// Exact Walton–Braun contact time of two flow particles `(pi/2) sqrt(m*/K1) (1 + e)` [s].
    pub contact_time: f64,
    /// Cell lengths Lx, H, Lz [m].
    pub lengths: [f64; 3],
    /// Impact speed used for the overlap estimate (Hertz v_max, else the wall speed difference) [m/s].
    pub v_impact: f64,
    /// Peak overlap of a flow pair at `v_impact`: `v sqrt(m*/K1)` [m].
    pub expected_overlap_pair: f64,
    /// Peak overlap of a flow particle on a wall sphere at `v_impact`: `v sqrt(m/K1)` [m].
    pub expected_overlap_wall: f64,
    /// Wall-sphere radius [m].
    pub wall_radius: f64,
    /// Closest approach of a flow particle to the wall plane `Y_m` [m].
    pub closest_approach: f64,
}

impl Derived {
    pub fn new(s: &Scenario) -> Self {
        let m = &s.material;
        let d = m.diameter;
        let flow_mass = sphere_mass(d, m.density);
        let v_wall = (s.walls.upper_velocity - s.walls.lower_velocity).abs();
        let (k1, v_impact) = match &s.contact.hertz {
            Some(h) => (
                hertz_k1(flow_mass, d, h.youngs_modulus, h.poisson_ratio, h.v_max).0,
                h.v_max,
            ),
            None => (s.contact.k1, v_wall),
        };
        let e = m.restitution;
        let reduced = flow_mass / 2.0;
        let ln_e = e.ln();
        let eta_n = -2.0 * ln_e * (reduced * k1).sqrt() / (PI * PI + ln_e * ln_e).sqrt();
        let tau = PI * e * (flow_mass / (2.0 * k1)).sqrt();
        let contact_time = match s.contact.model {
            ContactModelKind::WaltonBraun => PI / 2.0 * (reduced / k1).sqrt() * (1.0 + e),
            ContactModelKind::Linear => {
                PI / ((k1 / reduced) - (eta_n / (2.0 * reduced)).powi(2)).sqrt()
            }
        };
        let g = &s.geometry;
        let h = g.gap_y_d * d;
        let wall_radius = 0.5 * s.walls.sphere_diameter_d * d;
        let closest_approach = match s.walls.arrangement {
            super::WallArrangement::Square => closest_approach_square(0.5 * d, wall_radius),
            super::WallArrangement::Triangular => closest_approach_triangular(0.5 * d, wall_radius),
        };
        Self {
            diameter: d,
            flow_mass,
            k1,
            k2: k1 / (e * e),
            kt0: s.contact.kt_ratio * k1,
            eta_n,
            tau,
            dt: tau / s.contact.steps_per_collision,
            contact_time,
            lengths: [g.length_x_d * d, h, g.depth_z_d * d],
            v_impact,
            expected_overlap_pair: v_impact * (reduced / k1).sqrt(),
            expected_overlap_wall: v_impact * (flow_mass / k1).sqrt(),
            wall_radius,
            closest_approach,
        }
    }

    /// Name/value pairs for reports and the recording, with the family's
    /// normalisation shear rate.
    pub fn table(&self, shear_rate: f64) -> Vec<(&'static str, f64)> {
        vec![
            ("diameter_m", self.diameter),
            ("flow_mass_kg", self.flow_mass),
            ("k1_n_per_m", self.k1),
            ("k2_n_per_m", self.k2),
            ("kt0_n_per_m", self.kt0),
            ("eta_n_kg_per_s", self.eta_n),
            ("tau_s", self.tau),
            ("dt_s", self.dt),
            ("contact_time_s", self.contact_time),
            ("lx_m", self.lengths[0]),
            ("h_m", self.lengths[1]),
            ("lz_m", self.lengths[2]),
            ("shear_rate_per_s", shear_rate),
            ("v_impact_m_per_s", self.v_impact),
            (
                "expected_overlap_pair_over_d",
                self.expected_overlap_pair / self.diameter,
            ),
            (
                "expected_overlap_wall_over_d",
                self.expected_overlap_wall / self.diameter,
            ),
            ("closest_approach_m", self.closest_approach),
        ]
    }
}
