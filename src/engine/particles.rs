//! Sphere state (6 DOF) in structure-of-arrays form.
//!
//! Indices `0..n_dynamic` are free spheres; `n_dynamic..` are wall spheres
//! with imposed velocity (infinite mass: `inv_mass = 0`).

use nalgebra::Vector3;

pub type Vec3 = Vector3<f64>;

/// Species ids used for colouring and per-species diagnostics.
pub mod species {
    pub const FLOW: u16 = 0;
    pub const INTRUDER: u16 = 1;
    pub const LARGE: u16 = 2;
    pub const SMALL: u16 = 3;
    pub const WALL: u16 = 4;

    /// Name of a species id.
    pub fn name(id: u16) -> &'static str {
        match id {
            FLOW => "flow",
            INTRUDER => "intruder",
            LARGE => "large",
            SMALL => "small",
            WALL => "wall",
            _ => "unknown",
        }
    }

    /// Species id of each flow species of diameters `diameters`, in order:
    /// one species is `FLOW`; of several, the smallest is `SMALL`, the
    /// largest `LARGE`, any other `FLOW`.
    pub fn roles(diameters: &[f64]) -> Vec<u16> {
        let d_min = diameters.iter().copied().fold(f64::INFINITY, f64::min);
        let d_max = diameters.iter().copied().fold(0.0, f64::max);
        diameters
            .iter()
            .map(|&d| match diameters.len() {
                1 => FLOW,
                _ if d == d_min => SMALL,
                _ if d == d_max => LARGE,
                _ => FLOW,
            })
            .collect()
    }
}

/// Mass of a sphere, `m = rho 4/3 pi R^3` [kg].
fn sphere_mass(radius: f64, density: f64) -> f64 {
    density * 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3)
}

/// All spheres of a simulation.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct Bodies {
    /// Centre positions [m] (wrapped into the cell on periodic axes).
    pub position: Vec<Vec3>,
    /// Translational velocity [m/s], at half steps for free spheres (leapfrog).
    pub velocity: Vec<Vec3>,
    /// Angular velocity [rad/s], at half steps.
    pub angular_velocity: Vec<Vec3>,
    /// Radius [m].
    pub radius: Vec<f64>,
    /// Mass [kg] (wall spheres: their nominal mass, unused by the dynamics).
    pub mass: Vec<f64>,
    /// 1 / mass [1/kg]; 0 for wall spheres.
    pub inv_mass: Vec<f64>,
    /// 1 / (2/5 m R^2) [1/(kg m^2)]; 0 for wall spheres.
    pub inv_inertia: Vec<f64>,
    /// Species id (see [`species`]).
    pub species: Vec<u16>,
    /// Periodic image counters of free spheres, for unwrapped coordinates.
    pub image: Vec<[i32; 3]>,
    /// Number of free spheres.
    pub n_dynamic: usize,
}

impl Bodies {
    /// Appends a free sphere; returns its index. Must precede all wall spheres.
    pub fn push_dynamic(
        &mut self,
        position: Vec3,
        radius: f64,
        density: f64,
        species: u16,
    ) -> usize {
        self.push_dynamic_with_mass(position, radius, sphere_mass(radius, density), species)
    }

    /// Appends a sphere of given mass (free).
    pub fn push_dynamic_with_mass(
        &mut self,
        position: Vec3,
        radius: f64,
        mass: f64,
        species: u16,
    ) -> usize {
        assert_eq!(
            self.n_dynamic,
            self.len(),
            "free spheres must precede wall spheres"
        );
        self.push(
            position,
            Vec3::zeros(),
            radius,
            mass,
            1.0 / mass,
            1.0 / (0.4 * mass * radius * radius),
            species,
        );
        self.n_dynamic += 1;
        self.n_dynamic - 1
    }

    /// Appends a wall sphere moving at `velocity`; returns its index.
    pub fn push_wall(
        &mut self,
        position: Vec3,
        velocity: Vec3,
        radius: f64,
        density: f64,
    ) -> usize {
        let mass = sphere_mass(radius, density);
        self.push(position, velocity, radius, mass, 0.0, 0.0, species::WALL);
        self.len() - 1
    }

    #[allow(clippy::too_many_arguments)]
    fn push(
        &mut self,
        position: Vec3,
        velocity: Vec3,
        radius: f64,
        mass: f64,
        inv_mass: f64,
        inv_inertia: f64,
        species: u16,
    ) {
        self.position.push(position);
        self.velocity.push(velocity);
        self.angular_velocity.push(Vec3::zeros());
        self.radius.push(radius);
        self.mass.push(mass);
        self.inv_mass.push(inv_mass);
        self.inv_inertia.push(inv_inertia);
        self.species.push(species);
        self.image.push([0; 3]);
    }

    /// Number of spheres (free and wall).
    pub fn len(&self) -> usize {
        self.position.len()
    }

    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// Range of the wall spheres.
    pub fn wall_range(&self) -> std::ops::Range<usize> {
        self.n_dynamic..self.len()
    }

    /// Largest radius over all spheres [m].
    pub fn max_radius(&self) -> f64 {
        self.radius.iter().copied().fold(0.0, f64::max)
    }

    /// Unwrapped position of free sphere `i` given the periodic lengths.
    pub fn unwrapped_position(&self, i: usize, lengths: &[f64; 3]) -> Vec3 {
        let im = self.image[i];
        self.position[i]
            + Vec3::new(
                im[0] as f64 * lengths[0],
                im[1] as f64 * lengths[1],
                im[2] as f64 * lengths[2],
            )
    }
}
