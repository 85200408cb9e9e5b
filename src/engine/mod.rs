//! The DEM engine: spheres, contact laws, neighbour lists, boundaries,
//! integrator, packing, and the simulation that ties them together.

pub mod boundary;
pub mod contact;
pub mod forces;
pub mod integrator;
pub mod neighbours;
pub mod packing;
pub mod particles;
pub mod setup;
pub mod simulation;
pub mod stability;

pub use particles::{Bodies, Vec3};
pub use setup::{Setup, SetupError, build};
pub use simulation::Simulation;
pub use stability::Instability;
