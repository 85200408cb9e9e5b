//! Bumpy walls: fixed spheres whose centres lie in a plane normal to y,
//! moving along x at an imposed speed and wrapping periodically (SPEC §1).

use crate::config::WallArrangement;
use crate::engine::particles::{Bodies, Vec3};

/// Which wall.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum WallSide {
    /// Centre plane y = 0.
    Lower,
    /// Centre plane y = H.
    Upper,
}

/// One wall: its spheres are a contiguous range of the bodies.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BumpyWall {
    pub side: WallSide,
    /// y of the centre plane [m].
    pub plane_y: f64,
    /// Velocity along x [m/s].
    pub velocity_x: f64,
    /// Indices of the wall spheres in [`Bodies`].
    pub spheres: std::ops::Range<usize>,
    /// Lattice spacings along x and z actually used [m].
    pub spacing: [f64; 2],
}

impl BumpyWall {
    /// Adds the spheres of a wall of extent `lx` x `lz` to `bodies`.
    ///
    /// Square: touching spheres on an `nx x nz` lattice with `nx = round(lx / d_w)`
    /// (spacing adjusted to tile the periodic length exactly). Triangular: rows
    /// along x spaced `d_w sqrt(3)/2` in z, alternate rows offset by half a
    /// spacing, an even number of rows when z is periodic.
    #[allow(clippy::too_many_arguments)]
    pub fn build(
        bodies: &mut Bodies,
        side: WallSide,
        plane_y: f64,
        velocity_x: f64,
        arrangement: WallArrangement,
        sphere_radius: f64,
        density: f64,
        lx: f64,
        lz: f64,
        z_periodic: bool,
    ) -> Self {
        let dw = 2.0 * sphere_radius;
        let nx = (lx / dw).round().max(1.0) as usize;
        let sx = lx / nx as f64;
        let start = bodies.len();
        let velocity = Vec3::new(velocity_x, 0.0, 0.0);
        let spacing_z = match arrangement {
            WallArrangement::Square => {
                let nz = (lz / dw).round().max(1.0) as usize;
                let sz = lz / nz as f64;
                for iz in 0..nz {
                    for ix in 0..nx {
                        let p = Vec3::new((ix as f64 + 0.5) * sx, plane_y, (iz as f64 + 0.5) * sz);
                        bodies.push_wall(p, velocity, sphere_radius, density);
                    }
                }
                sz
            }
            WallArrangement::Triangular => {
                let row = dw * 3.0_f64.sqrt() / 2.0;
                let mut nz = (lz / row).round().max(1.0) as usize;
                if z_periodic && nz % 2 == 1 {
                    nz += 1;
                }
                let sz = if z_periodic { lz / nz as f64 } else { row };
                for iz in 0..nz {
                    let offset = if iz % 2 == 1 { 0.5 } else { 0.0 };
                    for ix in 0..nx {
                        let p = Vec3::new(
                            (ix as f64 + 0.25 + offset) * sx,
                            plane_y,
                            (iz as f64 + 0.5) * sz,
                        );
                        bodies.push_wall(p, velocity, sphere_radius, density);
                    }
                }
                sz
            }
        };
        Self {
            side,
            plane_y,
            velocity_x,
            spheres: start..bodies.len(),
            spacing: [sx, spacing_z],
        }
    }

    /// In-plane distance from a hollow of the lattice to its nearest sphere
    /// centres (square: centre of 4; triangular: circumcentre of 3) [m].
    pub fn hollow_radius(&self, arrangement: WallArrangement) -> f64 {
        let [sx, sz] = self.spacing;
        match arrangement {
            WallArrangement::Square => (0.25 * sx * sx + 0.25 * sz * sz).sqrt(),
            WallArrangement::Triangular => {
                // Isosceles triangle: base sx, apex one row (sz) away; circumcentre
                // at height sz/2 - sx^2 / (8 sz) above the base.
                let h = 0.5 * sz - sx * sx / (8.0 * sz);
                (0.25 * sx * sx + h * h).sqrt()
            }
        }
    }

    /// Centre of the hollow nearest to `(x, z)` in the wall plane.
    pub fn hollow_near(&self, arrangement: WallArrangement, x: f64, z: f64) -> (f64, f64) {
        let [sx, sz] = self.spacing;
        match arrangement {
            WallArrangement::Square => ((x / sx).round() * sx, (z / sz).round() * sz),
            // Triangle (0.25, 0.5), (1.25, 0.5), (0.75, 1.5) in lattice units.
            WallArrangement::Triangular => {
                let cell_x = (x / sx).floor();
                let cell_z = ((z / sz) / 2.0).floor() * 2.0;
                let h = 0.5 * sz - sx * sx / (8.0 * sz);
                ((cell_x + 0.75) * sx, (cell_z + 0.5) * sz + h)
            }
        }
    }

    /// Closest approach `Y_m = sqrt((R + r)^2 - rho^2)` of a sphere of radius `big_r`
    /// to the centre plane, resting in a hollow of in-plane radius rho.
    pub fn closest_approach(
        &self,
        arrangement: WallArrangement,
        sphere_radius: f64,
        big_r: f64,
    ) -> f64 {
        let rho = self.hollow_radius(arrangement);
        ((big_r + sphere_radius).powi(2) - rho * rho)
            .max(0.0)
            .sqrt()
    }

    /// Number of spheres.
    pub fn len(&self) -> usize {
        self.spheres.len()
    }

    pub fn is_empty(&self) -> bool {
        self.spheres.is_empty()
    }
}
