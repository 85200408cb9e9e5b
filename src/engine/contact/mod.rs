//! Contact laws behind one small interface (SPEC §3), one file each.
//!
//! A law maps the kinematics of one contact and its history to the normal
//! force magnitude and the tangential force on sphere `i`. Laws are used by
//! static dispatch (generic force loop), never through a trait object.

pub mod cube_root;
pub mod kinematics_lanes;
pub mod lanes;
pub mod lanes_avx;
pub mod lanes_avx512;
pub mod linear;
mod linear_lanes;
pub mod walton_braun;
mod walton_lanes;
pub mod walton_tangential;

use super::particles::Vec3;
use lanes::{Lane, LaneForce, LaneKinematics};
pub use linear::{LinearHistory, LinearSpringDashpot};
pub use walton_braun::WaltonBraun;
pub use walton_tangential::WaltonTangential;

/// History of one contact, kept from first touch until separation (alpha <= 0).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ContactHistory {
    /// Largest overlap reached so far [m] (Walton–Braun).
    pub alpha_max: f64,
    /// Normal force of the previous step [N] (for the N/N_old scaling).
    pub normal_force: f64,
    /// Tangential force on sphere `i` (Walton), or the tangential spring
    /// displacement `xi` (linear model) [N or m].
    pub tangential: Vec3,
    /// Tangential force at the last turning point T*, signed along the current
    /// tangential force direction [N] (Walton).
    pub turning_point: f64,
    /// True while |T| is increasing (loading branch), Walton.
    pub loading: bool,
}

impl ContactHistory {
    /// True once the pair has touched (any history stored).
    pub fn is_active(&self) -> bool {
        self.alpha_max > 0.0
    }
}

/// Kinematics of a contact at the current step.
#[derive(Clone, Copy, Debug)]
pub struct ContactKinematics {
    /// Unit normal from sphere i to sphere j.
    pub normal: Vec3,
    /// Overlap alpha = R_i + R_j - |r_j - r_i| > 0 [m].
    pub overlap: f64,
    /// Rate of overlap d(alpha)/dt = (v_i - v_j) . n [m/s].
    pub overlap_rate: f64,
    /// Relative tangential velocity of i with respect to j at the contact point [m/s].
    pub tangential_velocity: Vec3,
    /// Time step [s].
    pub dt: f64,
}

/// Result of a contact law: forces on sphere `i` (sphere `j` gets the opposite).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactForce {
    /// Normal force magnitude N [N], positive = repulsive; force on i is `-N n`.
    pub normal: f64,
    /// Tangential force on i [N], in the tangent plane.
    pub tangential: Vec3,
}

/// One contact law: normal and tangential parts together.
pub trait ContactLaw: Sync + Send {
    /// Forces of a touching contact (`k.overlap > 0`); updates the history.
    fn contact_force(&self, k: &ContactKinematics, h: &mut ContactHistory) -> ContactForce;

    /// `T::N` touching contacts at once, one per SIMD lane, with histories
    /// `old[..T::N]`; `new(l, h)` receives lane `l`'s updated history. The
    /// same bits as calls of [`Self::contact_force`] (their computations
    /// overlap).
    fn contact_forces_lanes<T: Lane>(
        &self,
        k: &LaneKinematics<T>,
        old: &[ContactHistory],
        new: impl FnMut(usize, ContactHistory),
    ) -> LaneForce<T>;
}

/// Walton–Braun normal spring with Walton's tangential model (SPEC 3.1 + 3.2).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WaltonLaw {
    pub normal: WaltonBraun,
    pub tangential: WaltonTangential,
}

impl ContactLaw for WaltonLaw {
    #[inline]
    fn contact_force(&self, k: &ContactKinematics, h: &mut ContactHistory) -> ContactForce {
        let n = self.normal.normal_force(k.overlap, &mut h.alpha_max);
        let t = self
            .tangential
            .update(h, n, k.normal, k.tangential_velocity * k.dt);
        h.normal_force = n;
        ContactForce {
            normal: n,
            tangential: t,
        }
    }

    #[inline(always)]
    fn contact_forces_lanes<T: Lane>(
        &self,
        k: &LaneKinematics<T>,
        old: &[ContactHistory],
        new: impl FnMut(usize, ContactHistory),
    ) -> LaneForce<T> {
        self.forces_lanes(k, old, new)
    }
}

/// Linear spring–dashpot with linear tangential history (SPEC 3.3).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LinearLaw {
    pub normal: LinearSpringDashpot,
    pub tangential: LinearHistory,
}

impl ContactLaw for LinearLaw {
    #[inline]
    fn contact_force(&self, k: &ContactKinematics, h: &mut ContactHistory) -> ContactForce {
        let n = self.normal.normal_force(k.overlap, k.overlap_rate);
        // Mark the contact as active for history bookkeeping.
        h.alpha_max = h.alpha_max.max(k.overlap);
        let t = self
            .tangential
            .update(&mut h.tangential, n, k.normal, k.tangential_velocity, k.dt);
        h.normal_force = n;
        ContactForce {
            normal: n,
            tangential: t,
        }
    }

    #[inline(always)]
    fn contact_forces_lanes<T: Lane>(
        &self,
        k: &LaneKinematics<T>,
        old: &[ContactHistory],
        new: impl FnMut(usize, ContactHistory),
    ) -> LaneForce<T> {
        self.forces_lanes(k, old, new)
    }
}

/// The contact model of a simulation (enum: dispatched once per step).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum ContactModel {
    Walton(WaltonLaw),
    Linear(LinearLaw),
}

impl ContactModel {
    /// Walton–Braun + Walton with constant `K2 = K1/e^2`.
    pub fn walton(k1: f64, restitution: f64, kt0: f64, friction: f64) -> Self {
        Self::Walton(WaltonLaw {
            normal: WaltonBraun::constant(k1, restitution),
            tangential: WaltonTangential::new(kt0, friction),
        })
    }

    /// Linear spring–dashpot with fixed damping `eta_n` [kg/s] (as LAMMPS `hooke`).
    pub fn linear(kn: f64, eta_n: f64, kt: f64, friction: f64, limit_damping: bool) -> Self {
        Self::Linear(LinearLaw {
            normal: LinearSpringDashpot {
                kn,
                eta_n,
                limit_damping,
            },
            tangential: LinearHistory::new(kt, friction),
        })
    }

    /// Loading stiffness [N/m].
    pub fn k1(&self) -> f64 {
        match self {
            Self::Walton(l) => l.normal.k1,
            Self::Linear(l) => l.normal.kn,
        }
    }
}
