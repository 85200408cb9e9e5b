//! Boundaries: the periodic cell, bumpy walls of moving spheres, a flat floor.

pub mod bumpy_wall;
pub mod floor;
pub mod periodic;

pub use bumpy_wall::{BumpyWall, WallSide};
pub use floor::Floor;
pub use periodic::Domain;
