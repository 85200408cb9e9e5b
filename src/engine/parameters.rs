//! The stepping constants of a simulation (rapier's `IntegrationParameters`):
//! a plain struct, one default each, separate from the evolving state.

use super::particles::Vec3;

/// Default neighbour search distance (skin), in flow diameters d.
pub const DEFAULT_SKIN_D: f64 = 0.1;

/// Default largest overlap / d before a run stops as unstable (SPEC §2: overlaps
/// should stay below 1-2 % of d).
pub const DEFAULT_OVERLAP_LIMIT_D: f64 = 0.05;

/// Constants of every step.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StepParameters {
    /// Time step [s] (`dt = tau / n`, SPEC §2).
    pub dt: f64,
    /// Gravity [m/s^2].
    pub gravity: Vec3,
    /// Neighbour search distance beyond contact [m].
    pub skin: f64,
    /// Reference (flow) diameter d for overlap ratios [m].
    pub diameter: f64,
    /// Largest overlap / d that stops the run.
    pub overlap_limit_d: f64,
}

impl StepParameters {
    /// Parameters for time step `dt` [s] and flow diameter `diameter` [m]:
    /// no gravity, skin [`DEFAULT_SKIN_D`] d, overlap limit [`DEFAULT_OVERLAP_LIMIT_D`] d.
    pub fn new(dt: f64, diameter: f64) -> Self {
        Self {
            dt,
            gravity: Vec3::zeros(),
            skin: DEFAULT_SKIN_D * diameter,
            diameter,
            overlap_limit_d: DEFAULT_OVERLAP_LIMIT_D,
        }
    }
}
