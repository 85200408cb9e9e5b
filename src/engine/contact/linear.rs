//! Linear spring–dashpot with linear tangential history (SPEC 3.3), the model
//! of LAMMPS `pair_style granular hooke kn eta_n tangential linear_history kt 0 mu
//! damping velocity`: `N = kn alpha + eta_n d(alpha)/dt`, `F_t = -kt xi`,
//! capped at `mu |N|` with the spring rescaled on sliding.

use crate::engine::particles::Vec3;

/// Normal spring–dashpot.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LinearSpringDashpot {
    /// Normal stiffness kn [N/m].
    pub kn: f64,
    /// Normal damping eta_n [kg/s] (fixed, as LAMMPS `hooke`).
    pub eta_n: f64,
    /// Clip attractive normal forces to zero.
    pub limit_damping: bool,
}

/// `eta_n = -2 ln(e) sqrt(m* kn) / sqrt(pi^2 + ln(e)^2)`.
pub fn damping_for_restitution(kn: f64, restitution: f64, reduced_mass: f64) -> f64 {
    let ln_e = restitution.ln();
    -2.0 * ln_e * (reduced_mass * kn).sqrt() / (std::f64::consts::PI.powi(2) + ln_e * ln_e).sqrt()
}

impl LinearSpringDashpot {
    /// Spring–dashpot whose damping gives restitution `e` for reduced mass `m*`.
    pub fn for_restitution(
        kn: f64,
        restitution: f64,
        reduced_mass: f64,
        limit_damping: bool,
    ) -> Self {
        Self {
            kn,
            eta_n: damping_for_restitution(kn, restitution, reduced_mass),
            limit_damping,
        }
    }

    /// Normal force [N], positive = repulsive.
    #[inline]
    pub fn normal_force(&self, alpha: f64, alpha_rate: f64) -> f64 {
        let n = self.kn * alpha + self.eta_n * alpha_rate;
        if self.limit_damping { n.max(0.0) } else { n }
    }
}

/// Linear tangential spring with history and Coulomb cap.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LinearHistory {
    /// Tangential stiffness kt [N/m].
    pub kt: f64,
    /// Friction coefficient mu.
    pub friction: f64,
}

impl LinearHistory {
    pub fn new(kt: f64, friction: f64) -> Self {
        Self { kt, friction }
    }

    /// Rotates the spring `xi` into the tangent plane (magnitude kept), adds
    /// `v_t dt`, and returns the tangential force on i, `-kt xi`, capped at `mu |N|`.
    #[inline]
    pub fn update(&self, xi: &mut Vec3, normal_force: f64, n: Vec3, v_t: Vec3, dt: f64) -> Vec3 {
        let mag = xi.norm();
        *xi -= n * xi.dot(&n);
        let in_plane = xi.norm();
        if in_plane > 0.0 {
            *xi *= mag / in_plane;
        }
        *xi += v_t * dt;
        let mut force = *xi * -self.kt;
        let limit = self.friction * normal_force.abs();
        let f = force.norm();
        if f > limit {
            force *= if f > 0.0 { limit / f } else { 0.0 };
            *xi = force / -self.kt;
        }
        force
    }
}
