//! A flat frictional floor at z = z0 with normal +z (annulus slice), a wall
//! of infinite mass at rest; contacts use the simulation's contact law.

use crate::engine::contact::ContactHistory;

/// Flat floor; one contact history per free sphere.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Floor {
    /// Height of the floor plane [m].
    pub z: f64,
    /// Contact history of each free sphere with the floor.
    pub history: Vec<ContactHistory>,
}

impl Floor {
    pub fn new(z: f64, n_dynamic: usize) -> Self {
        Self {
            z,
            history: vec![ContactHistory::default(); n_dynamic],
        }
    }
}
