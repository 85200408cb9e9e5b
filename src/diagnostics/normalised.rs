//! Dimensionless zone profiles (SPEC §5 normalisations), their long-term
//! sums, and how they are logged under `/profiles`.

use super::context::DiagnosticsContext;
use super::profiles::ZoneProfiles;
use crate::record::layout;
use crate::record::{RecordError, Recorder};
use serde::Serialize;

/// Dimensionless profiles (SPEC §5 normalisations).
#[derive(Clone, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct NormalisedProfiles {
    /// u_x / U.
    pub velocity: Vec<f64>,
    /// T / (d^2 gamma_dot^2).
    pub temperature: Vec<f64>,
    /// Components T_xx, T_yy, T_zz / (d^2 gamma_dot^2).
    pub temperature_xx: Vec<f64>,
    pub temperature_yy: Vec<f64>,
    pub temperature_zz: Vec<f64>,
    pub solids_fraction: Vec<f64>,
    /// P_yy / (rho d^2 gamma_dot^2), kinetic and collisional.
    pub pyy_kinetic: Vec<f64>,
    pub pyy_collisional: Vec<f64>,
    /// P_xy / (rho d^2 gamma_dot^2), kinetic and collisional.
    pub pxy_kinetic: Vec<f64>,
    pub pxy_collisional: Vec<f64>,
    /// Local shear rate / gamma_dot.
    pub shear_rate: Vec<f64>,
}

impl NormalisedProfiles {
    pub fn from(p: &ZoneProfiles, ctx: &DiagnosticsContext) -> Self {
        let ts = ctx.temperature_scale();
        let ps = ctx.stress_scale();
        Self {
            velocity: p
                .mean_velocity_x
                .iter()
                .map(|u| u / ctx.velocity_scale)
                .collect(),
            temperature: p.temperature.iter().map(|t| t / ts).collect(),
            temperature_xx: p.temperature_components.iter().map(|t| t[0] / ts).collect(),
            temperature_yy: p.temperature_components.iter().map(|t| t[1] / ts).collect(),
            temperature_zz: p.temperature_components.iter().map(|t| t[2] / ts).collect(),
            solids_fraction: p.solids_fraction.clone(),
            pyy_kinetic: p.kinetic_stress.iter().map(|s| s[(1, 1)] / ps).collect(),
            pyy_collisional: p
                .collisional_stress
                .iter()
                .map(|s| s[(1, 1)] / ps)
                .collect(),
            pxy_kinetic: p.kinetic_stress.iter().map(|s| s[(0, 1)] / ps).collect(),
            pxy_collisional: p
                .collisional_stress
                .iter()
                .map(|s| s[(0, 1)] / ps)
                .collect(),
            shear_rate: p.shear_rate.iter().map(|g| g / ctx.shear_rate).collect(),
        }
    }

    fn fields_mut(&mut self) -> [&mut Vec<f64>; 11] {
        [
            &mut self.velocity,
            &mut self.temperature,
            &mut self.temperature_xx,
            &mut self.temperature_yy,
            &mut self.temperature_zz,
            &mut self.solids_fraction,
            &mut self.pyy_kinetic,
            &mut self.pyy_collisional,
            &mut self.pxy_kinetic,
            &mut self.pxy_collisional,
            &mut self.shear_rate,
        ]
    }

    fn fields(&self) -> [&Vec<f64>; 11] {
        [
            &self.velocity,
            &self.temperature,
            &self.temperature_xx,
            &self.temperature_yy,
            &self.temperature_zz,
            &self.solids_fraction,
            &self.pyy_kinetic,
            &self.pyy_collisional,
            &self.pxy_kinetic,
            &self.pxy_collisional,
            &self.shear_rate,
        ]
    }

    /// Element-wise `self += other`.
    pub fn accumulate(&mut self, other: &Self) {
        for (a, b) in self.fields_mut().into_iter().zip(other.fields()) {
            if a.is_empty() {
                *a = vec![0.0; b.len()];
            }
            a.iter_mut().zip(b).for_each(|(x, y)| *x += y);
        }
    }

    /// Element-wise `self - other` (`other` empty: `self`).
    pub fn minus(&self, other: &Self) -> Self {
        let mut out = self.clone();
        for (a, b) in out.fields_mut().into_iter().zip(other.fields()) {
            a.iter_mut().zip(b).for_each(|(x, y)| *x -= y);
        }
        out
    }

    /// Element-wise `self / n`.
    pub fn scaled(&self, n: f64) -> Self {
        let mut out = self.clone();
        for a in out.fields_mut() {
            a.iter_mut().for_each(|x| *x /= n);
        }
        out
    }
}

/// The five SPEC §5 profiles under `/profiles/<prefix>/<quantity>`.
pub fn log_profiles(
    rec: &mut Recorder,
    prefix: &str,
    p: &NormalisedProfiles,
) -> Result<(), RecordError> {
    let path = |q: &str| {
        if prefix.is_empty() {
            q.to_string()
        } else {
            format!("{prefix}/{q}")
        }
    };
    rec.log_profile(&path(layout::profile::VELOCITY), &p.velocity)?;
    rec.log_profile(&path(layout::profile::TEMPERATURE), &p.temperature)?;
    rec.log_profile(&path(layout::profile::SOLIDS_FRACTION), &p.solids_fraction)?;
    rec.log_profile(&path(layout::profile::PYY_KINETIC), &p.pyy_kinetic)?;
    rec.log_profile(&path(layout::profile::PYY_COLLISIONAL), &p.pyy_collisional)
}
