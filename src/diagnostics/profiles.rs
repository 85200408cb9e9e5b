//! y-zone (depth) profiles: M layers parallel to the walls (SPEC §5).
//!
//! Number and velocities by sphere centre; solids fraction by the exact
//! volume of each sphere inside each slab; mass-weighted mean velocity;
//! granular temperature `T = <u'.u'>/3` of the deviatoric velocity; kinetic
//! stress `P_k = (1/V) sum m u' (x) u'`; collisional stress
//! `P_c = (1/V) sum_pairs (r_i - r_j) (x) F_ij` with each pair assigned to the
//! zone of its contact point.

use crate::engine::Simulation;
use crate::engine::particles::Vec3;
use nalgebra::Matrix3;
use std::f64::consts::PI;

/// Volume of the part of a sphere (centre `yc`, radius `r`) between the planes `a < b`:
/// `pi [r^2 t - t^3/3]` from `t1 = max(a, yc - r) - yc` to `t2 = min(b, yc + r) - yc`.
pub fn sphere_slab_volume(yc: f64, r: f64, a: f64, b: f64) -> f64 {
    let t1 = (a.max(yc - r)) - yc;
    let t2 = (b.min(yc + r)) - yc;
    if t2 <= t1 {
        return 0.0;
    }
    let f = |t: f64| r * r * t - t * t * t / 3.0;
    PI * (f(t2) - f(t1))
}

/// Equal zones across the gap.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Zones {
    /// Lower edge [m].
    pub y0: f64,
    /// Upper edge [m].
    pub y1: f64,
    /// Number of zones M.
    pub count: usize,
    /// Cross-section area of a zone, Lx Lz [m^2].
    pub area: f64,
}

impl Zones {
    pub fn width(&self) -> f64 {
        (self.y1 - self.y0) / self.count as f64
    }

    /// Volume of one zone [m^3].
    pub fn volume(&self) -> f64 {
        self.width() * self.area
    }

    /// Zone holding `y`, if inside.
    #[inline]
    pub fn index(&self, y: f64) -> Option<usize> {
        let k = ((y - self.y0) / self.width()).floor();
        (k >= 0.0 && k < self.count as f64).then_some(k as usize)
    }

    /// Zone centres [m].
    pub fn centres(&self) -> Vec<f64> {
        (0..self.count)
            .map(|k| self.y0 + (k as f64 + 0.5) * self.width())
            .collect()
    }
}

/// Profiles of one frame over the zones, for one selection of spheres.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ZoneProfiles {
    /// Zone edges in y [m] (`M + 1` values).
    pub edges: Vec<f64>,
    /// Number of sphere centres in each zone.
    pub count: Vec<usize>,
    /// Solids fraction (exact slab volume of the selected spheres / zone volume).
    pub solids_fraction: Vec<f64>,
    /// Mass-weighted mean velocity [m/s].
    pub mean_velocity: Vec<Vec3>,
    /// Mean x-velocity, convenience copy of `mean_velocity[k].x` [m/s].
    pub mean_velocity_x: Vec<f64>,
    /// Granular temperature components `<u'_a^2>` for a = x, y, z [m^2/s^2].
    pub temperature_components: Vec<[f64; 3]>,
    /// Granular temperature `<u'.u'>/3` [m^2/s^2].
    pub temperature: Vec<f64>,
    /// Kinetic stress tensor [Pa].
    pub kinetic_stress: Vec<Matrix3<f64>>,
    /// Collisional stress tensor [Pa] (all contacts, not per species).
    pub collisional_stress: Vec<Matrix3<f64>>,
    /// Local shear rate du_x/dy by central differences [1/s].
    pub shear_rate: Vec<f64>,
    /// Number sums `sum v_i` of the spheres centred in each zone [m/s].
    pub velocity_sum: Vec<Vec3>,
    /// Number sums `sum |v_i|^2` [m^2/s^2].
    pub speed_squared_sum: Vec<f64>,
}

/// Profiles of the free spheres for which `select(i)` holds.
pub fn zone_profiles_of(
    sim: &Simulation,
    zones: &Zones,
    select: impl Fn(usize) -> bool,
) -> ZoneProfiles {
    let b = &sim.bodies;
    let m = zones.count;
    let volume = zones.volume();
    let mut count = vec![0usize; m];
    let mut mass = vec![0.0; m];
    let mut momentum = vec![Vec3::zeros(); m];
    let mut velocity_sum = vec![Vec3::zeros(); m];
    let mut speed_squared_sum = vec![0.0; m];
    let mut solid = vec![0.0; m];
    let width = zones.width();
    let selected: Vec<usize> = (0..b.n_dynamic).filter(|&i| select(i)).collect();
    for &i in &selected {
        let y = b.position[i].y;
        let r = b.radius[i];
        if let Some(k) = zones.index(y) {
            count[k] += 1;
            mass[k] += b.mass[i];
            momentum[k] += b.velocity[i] * b.mass[i];
            velocity_sum[k] += b.velocity[i];
            speed_squared_sum[k] += b.velocity[i].norm_squared();
        }
        // Exact slab volumes of every zone the sphere reaches.
        let k_lo = ((y - r - zones.y0) / width).floor().max(0.0) as usize;
        let k_hi = (((y + r - zones.y0) / width).floor().max(0.0) as usize).min(m - 1);
        for (k, s) in solid.iter_mut().enumerate().take(k_hi + 1).skip(k_lo) {
            let a = zones.y0 + k as f64 * width;
            *s += sphere_slab_volume(y, r, a, a + width);
        }
    }
    let mean_velocity: Vec<Vec3> = momentum
        .iter()
        .zip(&mass)
        .map(|(p, mk)| if *mk > 0.0 { p / *mk } else { Vec3::zeros() })
        .collect();
    let mut temp = vec![[0.0; 3]; m];
    let mut kinetic = vec![Matrix3::zeros(); m];
    for &i in &selected {
        if let Some(k) = zones.index(b.position[i].y) {
            let u = b.velocity[i] - mean_velocity[k];
            for a in 0..3 {
                temp[k][a] += u[a] * u[a];
            }
            kinetic[k] += u * u.transpose() * (b.mass[i] / volume);
        }
    }
    let temperature_components: Vec<[f64; 3]> = temp
        .iter()
        .zip(&count)
        .map(|(t, &c)| {
            if c > 0 {
                [t[0] / c as f64, t[1] / c as f64, t[2] / c as f64]
            } else {
                [0.0; 3]
            }
        })
        .collect();
    let mean_velocity_x: Vec<f64> = mean_velocity.iter().map(|v| v.x).collect();
    ZoneProfiles {
        edges: (0..=m).map(|k| zones.y0 + width * k as f64).collect(),
        count,
        solids_fraction: solid.iter().map(|v| v / volume).collect(),
        temperature: temperature_components
            .iter()
            .map(|t| (t[0] + t[1] + t[2]) / 3.0)
            .collect(),
        temperature_components,
        kinetic_stress: kinetic,
        collisional_stress: collisional_stress(sim, zones),
        shear_rate: central_differences(&mean_velocity_x, width),
        velocity_sum,
        speed_squared_sum,
        mean_velocity,
        mean_velocity_x,
    }
}

/// Profiles of all free spheres.
pub fn zone_profiles(sim: &Simulation, count: usize, y0: f64, y1: f64) -> ZoneProfiles {
    let l = sim.boundaries.domain.lengths;
    let zones = Zones {
        y0,
        y1,
        count,
        area: l.x * l.z,
    };
    zone_profiles_of(sim, &zones, |_| true)
}

/// `P_c = (1/V) sum (r_i - r_j) (x) F_i` over the contacts of the last force
/// evaluation, each assigned to the zone of its contact point.
pub fn collisional_stress(sim: &Simulation, zones: &Zones) -> Vec<Matrix3<f64>> {
    let b = &sim.bodies;
    let nl = &sim.neighbours;
    let volume = zones.volume();
    let mut out = vec![Matrix3::zeros(); zones.count];
    for o in nl.contacts() {
        let (i, j) = (o.i as usize, o.j as usize);
        let d = sim
            .boundaries
            .domain
            .min_image(b.position[j] - b.position[i]);
        let n = d / d.norm();
        let contact_y = b.position[i].y + n.y * (b.radius[i] - 0.5 * o.overlap);
        if let Some(k) = zones.index(contact_y) {
            out[k] += (-d) * o.force.transpose() / volume;
        }
    }
    out
}

/// du/dy by central differences (one-sided at the ends).
pub fn central_differences(u: &[f64], dy: f64) -> Vec<f64> {
    let m = u.len();
    (0..m)
        .map(|k| match (k, m) {
            (_, 0 | 1) => 0.0,
            (0, _) => (u[1] - u[0]) / dy,
            (k, m) if k == m - 1 => (u[k] - u[k - 1]) / dy,
            (k, _) => (u[k + 1] - u[k - 1]) / (2.0 * dy),
        })
        .collect()
}
