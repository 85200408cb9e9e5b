//! Boundaries: the periodic cell (optionally with Lees–Edwards sliding
//! images), bumpy walls of moving spheres, a flat floor.

pub mod bumpy_wall;
pub mod floor;
pub mod lees_edwards;
pub mod periodic;

pub use bumpy_wall::{BumpyWall, WallSide};
pub use floor::Floor;
pub use lees_edwards::LeesEdwards;
pub use periodic::Domain;

/// Every boundary of a simulation: the cell with its periodic axes, the
/// bumpy walls, and an optional floor. Sliding (Lees–Edwards) images are
/// part of the domain: they enter through `Domain::min_image` and `wrap`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Boundaries {
    pub domain: Domain,
    pub walls: Vec<BumpyWall>,
    pub floor: Option<Floor>,
}

impl Boundaries {
    /// A cell without walls or floor.
    pub fn periodic_cell(domain: Domain) -> Self {
        Self {
            domain,
            walls: Vec::new(),
            floor: None,
        }
    }

    /// Height of the floor plane, if there is one [m].
    pub fn floor_z(&self) -> Option<f64> {
        self.floor.as_ref().map(|f| f.z)
    }
}
