//! Theory to check flows against: kinetic theory of smooth inelastic
//! spheres in steady simple shear (Lun, Savage, Jeffrey & Chepurniy 1984).

pub mod lun_1984;
pub mod radial_distribution;

pub use lun_1984::{SimpleShear, simple_shear};
pub use radial_distribution::RadialDistribution;
