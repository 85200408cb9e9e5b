//! Walton's incremental tangential model, approximating Mindlin–Deresiewicz (SPEC 3.2).
//!
//! Each step T is rotated into the tangent plane (magnitude kept), scaled with
//! N/N_old when N falls, and incremented by `K_T ds` with, for gamma = 1/3,
//! `K_T = K_T0 (1 - (T - T*)/(mu N - T*))^gamma` while |T| increases and
//! `K_T = K_T0 (1 - (T* - T)/(mu N + T*))^gamma` while it decreases;
//! `|T| <= mu N`. T and T* are signed along the current direction of T.

use super::ContactHistory;
use super::cube_root::cube_root;
use crate::engine::particles::Vec3;

/// Parameters of Walton's tangential model.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WaltonTangential {
    /// Initial tangential stiffness K_T0 [N/m].
    pub kt0: f64,
    /// Friction coefficient mu.
    pub friction: f64,
}

impl WaltonTangential {
    pub fn new(kt0: f64, friction: f64) -> Self {
        Self { kt0, friction }
    }

    /// Stiffness factor `(1 - x)^(1/3)`, x clamped to [0, 1]: 0 for a
    /// sliding contact (x >= 1), 1 for a fresh one or T at its turning point
    /// (x <= 0), else [`cube_root`] (within 2e-14 of the exact root).
    #[inline]
    pub(super) fn softening(x: f64) -> f64 {
        if x >= 1.0 {
            return 0.0;
        }
        if x <= 0.0 {
            return 1.0;
        }
        cube_root(1.0 - x)
    }

    /// Advances the tangential force on sphere `i` by the relative tangential
    /// displacement `ds` of i with respect to j in this step; `normal_force`
    /// is the new N, `h.normal_force` the previous one. Returns T on i.
    #[inline]
    pub fn update(&self, h: &mut ContactHistory, normal_force: f64, n: Vec3, ds: Vec3) -> Vec3 {
        let mu_n = self.friction * normal_force;
        if mu_n <= 0.0 {
            h.tangential = Vec3::zeros();
            h.turning_point = 0.0;
            h.loading = true;
            return h.tangential;
        }
        let mut t = h.tangential;
        // Scale T and T* with N/N_old while N falls (T = 0 for a fresh contact).
        // Scaling them up while N grows would create tangential force without
        // displacement: collisions would gain energy (+24 % kinetic energy in an
        // oblique impact at mu = 0.75, found by tests/properties.rs).
        if h.normal_force > 0.0 {
            let scale = (normal_force / h.normal_force).min(1.0);
            t *= scale;
            h.turning_point *= scale;
        } else {
            t = Vec3::zeros();
            h.turning_point = 0.0;
        }
        // Rotate into the current tangent plane, keeping the magnitude: |T|
        // is `t_mag_old` (0 if no in-plane part is left), and whether |T|
        // grows is the sign of the in-plane part against the push, taken
        // before the rescaling (a positive factor). Neither waits for the
        // rescaling's square root and division (session 17: the law's chain
        // of dependent roots and divisions is what a contact's time is).
        let t_mag_old = t.norm();
        t -= n * t.dot(&n);
        let t_in_plane = t.norm();
        // The force on i opposes the displacement of i relative to j.
        let ds_t = ds - n * ds.dot(&n);
        let push = -ds_t;
        let t_mag = if t_in_plane > 0.0 { t_mag_old } else { 0.0 };
        let increasing = t_mag == 0.0 || t.dot(&push) >= 0.0;
        if t_in_plane > 0.0 {
            t *= t_mag_old / t_in_plane;
        }
        if increasing != h.loading {
            // Turning point: T* is the force magnitude at the reversal.
            h.turning_point = t_mag;
            h.loading = increasing;
        }
        let t_star = h.turning_point;
        let x = if increasing {
            let span = mu_n - t_star;
            if span > 0.0 {
                (t_mag - t_star) / span
            } else {
                1.0
            }
        } else {
            let span = mu_n + t_star;
            if span > 0.0 {
                (t_star - t_mag) / span
            } else {
                1.0
            }
        };
        let kt = self.kt0 * Self::softening(x);
        let mut t_new = t + push * kt;
        if t_mag > 0.0 && t_new.dot(&t) < 0.0 {
            // T passed through zero: its direction flips, and so do T* and the branch.
            h.turning_point = -h.turning_point;
            h.loading = true;
        }
        let t_new_mag = t_new.norm();
        if t_new_mag > mu_n {
            t_new *= mu_n / t_new_mag;
        }
        h.tangential = t_new;
        t_new
    }
}
