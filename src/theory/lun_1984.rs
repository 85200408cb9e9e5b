//! Steady simple shear of smooth inelastic spheres in the kinetic theory of
//! Lun, Savage, Jeffrey & Chepurniy (J. Fluid Mech. 140, 1984), with
//! `eta = (1 + e)/2`, solids fraction `nu` and `g0 = g0(nu)`:
//!
//! - pressure `p = rho_p f1 T`, `f1 = nu (1 + 4 eta nu g0)`;
//! - shear stress `tau = rho_p d f2 T^(1/2) gamma_dot`,
//!   `f2 = 5 sqrt(pi)/96 [(1 + 8/5 eta nu g0)(1 + 8/5 eta (3 eta - 2) nu g0) / (eta (2 - eta) g0)
//!   + 768/(25 pi) eta nu^2 g0]`;
//! - dissipation `Gamma = rho_p f5 T^(3/2) / d`, `f5 = 48/sqrt(pi) eta (1 - eta) nu^2 g0`.
//!
//! In steady homogeneous shear the work of the shear stress is dissipated,
//! `tau gamma_dot = Gamma`, so `T* = T / (d gamma_dot)^2 = f2 / f5`,
//! `p* = p / (rho_p d^2 gamma_dot^2) = f1 T*`, `tau* = f2 sqrt(T*)` and
//! `tau / p = f2 / (f1 sqrt(T*))`. T is the granular temperature `<C^2>/3`.
//! The Enskog collision frequency per sphere is
//! `omega = 24 nu g0 sqrt(T / pi) / d`.

use super::RadialDistribution;
use std::f64::consts::PI;

/// `f1(nu, e)`: pressure over `rho_p T`.
pub fn f1(nu: f64, e: f64, g0: f64) -> f64 {
    let eta = 0.5 * (1.0 + e);
    nu * (1.0 + 4.0 * eta * nu * g0)
}

/// `f2(nu, e)`: shear stress over `rho_p d T^(1/2) gamma_dot`.
pub fn f2(nu: f64, e: f64, g0: f64) -> f64 {
    let eta = 0.5 * (1.0 + e);
    let kinetic = (1.0 + 1.6 * eta * nu * g0) * (1.0 + 1.6 * eta * (3.0 * eta - 2.0) * nu * g0)
        / (eta * (2.0 - eta) * g0);
    let collisional = 768.0 / (25.0 * PI) * eta * nu * nu * g0;
    5.0 * PI.sqrt() / 96.0 * (kinetic + collisional)
}

/// `f5(nu, e)`: collisional dissipation over `rho_p T^(3/2) / d`.
pub fn f5(nu: f64, e: f64, g0: f64) -> f64 {
    let eta = 0.5 * (1.0 + e);
    48.0 / PI.sqrt() * eta * (1.0 - eta) * nu * nu * g0
}

/// The steady simple-shear state of the theory, normalised by `rho_p`, `d`
/// and `gamma_dot`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct SimpleShear {
    pub nu: f64,
    pub restitution: f64,
    pub g0: f64,
    /// `T / (d gamma_dot)^2`.
    pub temperature_star: f64,
    /// `p / (rho_p d^2 gamma_dot^2)`.
    pub pressure_star: f64,
    /// `tau / (rho_p d^2 gamma_dot^2)`.
    pub shear_stress_star: f64,
    /// `tau / p`.
    pub stress_ratio: f64,
    /// Collisions per sphere per unit time over `gamma_dot`.
    pub collision_frequency_star: f64,
}

/// The theory's steady simple shear at solids fraction `nu` and restitution
/// `e < 1` (at `e = 1` nothing dissipates: no steady state, T* infinite).
pub fn simple_shear(nu: f64, e: f64, g0: RadialDistribution) -> SimpleShear {
    let g = g0.at_contact(nu);
    let (a1, a2, a5) = (f1(nu, e, g), f2(nu, e, g), f5(nu, e, g));
    let temperature_star = a2 / a5;
    let sqrt_t = temperature_star.sqrt();
    SimpleShear {
        nu,
        restitution: e,
        g0: g,
        temperature_star,
        pressure_star: a1 * temperature_star,
        shear_stress_star: a2 * sqrt_t,
        stress_ratio: a2 / (a1 * sqrt_t),
        collision_frequency_star: 24.0 * nu * g * sqrt_t / PI.sqrt(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values worked by hand (to 4-5 digits) at nu = 0.2, e = 0.9 with
    /// Carnahan–Starling: g0 = 1.8 / (2 * 0.512) = 1.7578125, eta = 0.95.
    #[test]
    fn functions_equal_hand_values() {
        let g0 = RadialDistribution::CarnahanStarling.at_contact(0.2);
        assert!((g0 - 1.7578125).abs() < 1e-15);
        // f1 = 0.2 (1 + 4 * 0.95 * 0.2 * 1.7578125) = 0.2 * 2.3359375
        assert!((f1(0.2, 0.9, g0) - 0.4671875).abs() < 1e-15);
        // f5 = 48/sqrt(pi) * 0.95 * 0.05 * 0.04 * 1.7578125 = 0.0904466
        assert!((f5(0.2, 0.9, g0) - 0.0904466).abs() < 1e-7);
        // f2: kinetic bracket (1 + 0.534375)(1 + 0.4542984) / (0.95 * 1.05 * 1.7578125)
        // = 1.534375 * 1.454219 / 1.753418 = 1.272553; collisional
        // 768/(25 pi) * 0.95 * 0.04 * 1.7578125 = 0.653172; f2 = 0.0923153 * 1.925725
        assert!(
            (f2(0.2, 0.9, g0) - 0.177774).abs() < 1e-6,
            "{}",
            f2(0.2, 0.9, g0)
        );
        let s = simple_shear(0.2, 0.9, RadialDistribution::CarnahanStarling);
        assert!((s.temperature_star - 1.96551).abs() < 1e-4);
        assert!((s.pressure_star - 0.4671875 * s.temperature_star).abs() < 1e-12);
        assert!((s.stress_ratio - s.shear_stress_star / s.pressure_star).abs() < 1e-12);
    }

    #[test]
    fn elastic_limit_is_enskog() {
        // eta = 1: f2 / (5 sqrt(pi)/96) = 1/g0 + 3.2 nu + (2.56 + 768/(25 pi)) nu^2 g0
        let (nu, g0) = (0.3, 2.0);
        let expected = 1.0 / g0 + 3.2 * nu + (2.56 + 768.0 / (25.0 * PI)) * nu * nu * g0;
        assert!((f2(nu, 1.0, g0) / (5.0 * PI.sqrt() / 96.0) - expected).abs() < 1e-12);
        assert_eq!(f5(nu, 1.0, g0), 0.0);
        // Jenkins–Savage dissipation 12 (1 - e^2) nu^2 g0 / sqrt(pi).
        let e: f64 = 0.8;
        let js = 12.0 * (1.0 - e * e) * nu * nu * g0 / PI.sqrt();
        assert!((f5(nu, e, g0) - js).abs() < 1e-12);
    }

    #[test]
    fn lun_savage_g0_diverges_at_close_packing() {
        let g = RadialDistribution::LunSavage;
        assert!((g.at_contact(0.0) - 1.0).abs() < 1e-15);
        // (1 - 0.3/0.64356)^(-1.6089) by hand: 0.533843^-1.6089 = 2.74514
        assert!(
            (g.at_contact(0.3) - 2.74514).abs() < 1e-4,
            "{}",
            g.at_contact(0.3)
        );
        assert!(g.at_contact(0.6436).is_nan());
        // Both closures agree in the dilute limit to first order: 1 + 2.5 nu.
        let cs = RadialDistribution::CarnahanStarling.at_contact(1e-4);
        assert!((cs - g.at_contact(1e-4)).abs() < 1e-6);
    }

    #[test]
    fn temperature_falls_with_density_and_inelasticity() {
        let cs = RadialDistribution::CarnahanStarling;
        let t = |nu, e| simple_shear(nu, e, cs).temperature_star;
        assert!(t(0.1, 0.9) > t(0.3, 0.9) && t(0.3, 0.9) > t(0.5, 0.9));
        assert!(t(0.2, 0.9) > t(0.2, 0.8));
    }
}
