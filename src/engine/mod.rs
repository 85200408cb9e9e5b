//! The DEM engine: spheres, contact laws, neighbour lists, boundaries,
//! integrator, packing, and the simulation that ties them together.

pub mod boundary;
pub mod contact;
pub mod counters;
pub mod forces;
pub mod integrator;
pub mod neighbours;
pub mod packing;
pub mod parameters;
pub mod particles;
pub mod simulation;
pub mod stability;
mod step_region;
pub mod team;

pub use boundary::Boundaries;
pub use parameters::StepParameters;
pub use particles::{Bodies, Vec3};

pub use simulation::Simulation;
pub use stability::Instability;
