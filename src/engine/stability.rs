//! Instability diagnosis: what went wrong and what to change.

use super::particles::Vec3;

/// A run that cannot continue.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Instability {
    #[error(
        "unstable at step {step} (t = {time:.6} s): spheres {i} and {j} overlap by {overlap_d:.4} d \
         (limit {limit_d} d). The contacts are too soft for the impact speeds: raise contact.k1 to at least \
         {suggested_k1:.3e} N/m (overlap scales as K1^-1/2; dt follows from contact.steps_per_collision), \
         or lower the wall speeds"
    )]
    Overlap {
        step: u64,
        time: f64,
        i: usize,
        /// Partner index, or `usize::MAX` for the floor.
        j: usize,
        overlap_d: f64,
        limit_d: f64,
        suggested_k1: f64,
    },
    #[error(
        "unstable at step {step} (t = {time:.6} s): sphere {i} has a non-finite state \
         (position {position:?}). The time step dt = {dt:.3e} s is too large for the stiffness: \
         raise contact.steps_per_collision (now {steps_per_collision}) or lower contact.k1"
    )]
    NonFinite {
        step: u64,
        time: f64,
        i: usize,
        position: [f64; 3],
        dt: f64,
        steps_per_collision: f64,
    },
    #[error(
        "unstable at step {step} (t = {time:.6} s): sphere {i} left the cell at {position:?} \
         (allowed {lo:?} .. {hi:?}). It was pushed through a wall: raise contact.k1 or \
         contact.steps_per_collision, or use a denser wall arrangement"
    )]
    LeftCell {
        step: u64,
        time: f64,
        i: usize,
        position: [f64; 3],
        lo: [f64; 3],
        hi: [f64; 3],
    },
}

pub(crate) fn arr(v: &Vec3) -> [f64; 3] {
    [v.x, v.y, v.z]
}
