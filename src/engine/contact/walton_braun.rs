//! Walton–Braun partially latching normal spring (SPEC 3.1).
//!
//! Loading (`alpha >= alpha_max`): `N = K1 alpha`. Unloading/reloading:
//! `N = K2 (alpha - alpha0)`, `alpha0 = alpha_max (1 - K1/K2)`, never attractive.
//! `K2 = K1 / e^2` (constant) or `K2 = K1 + S N_max` (variable).

/// Parameters of the latching spring.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WaltonBraun {
    /// Loading stiffness K1 [N/m].
    pub k1: f64,
    /// Constant unloading stiffness K2 [N/m] (used when `slope == 0`).
    pub k2: f64,
    /// S of `K2 = K1 + S N_max` [1/m]; 0 selects the constant K2.
    pub slope: f64,
}

impl WaltonBraun {
    /// Constant unloading stiffness `K2 = K1 / e^2`: restitution exactly e.
    pub fn constant(k1: f64, restitution: f64) -> Self {
        Self {
            k1,
            k2: k1 / (restitution * restitution),
            slope: 0.0,
        }
    }

    /// Variable unloading stiffness `K2 = K1 + S N_max`.
    pub fn variable(k1: f64, slope: f64) -> Self {
        Self { k1, k2: k1, slope }
    }

    /// Unloading stiffness for a contact whose largest overlap is `alpha_max`.
    #[inline]
    pub fn unloading_stiffness(&self, alpha_max: f64) -> f64 {
        if self.slope > 0.0 {
            self.k1 + self.slope * self.k1 * alpha_max
        } else {
            self.k2
        }
    }

    /// Normal force N >= 0 [N] at overlap `alpha` [m]; updates `alpha_max`.
    #[inline]
    pub fn normal_force(&self, alpha: f64, alpha_max: &mut f64) -> f64 {
        if alpha >= *alpha_max {
            *alpha_max = alpha;
            return self.k1 * alpha;
        }
        let k2 = self.unloading_stiffness(*alpha_max);
        let alpha0 = *alpha_max * (1.0 - self.k1 / k2);
        (k2 * (alpha - alpha0)).max(0.0)
    }

    /// Residual overlap at which the unloading force vanishes, `alpha_max (1 - K1/K2)`.
    pub fn residual_overlap(&self, alpha_max: f64) -> f64 {
        alpha_max * (1.0 - self.k1 / self.unloading_stiffness(alpha_max))
    }
}
