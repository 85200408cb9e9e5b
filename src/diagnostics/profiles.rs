//! y-zone (depth) profiles: M layers parallel to the walls (SPEC §5).

use crate::engine::Simulation;

/// Profiles over `M` equal zones of the gap `[y0, y1]`, by sphere centre.
#[derive(Clone, Debug, PartialEq)]
pub struct ZoneProfiles {
    /// Zone edges in y [m] (`M + 1` values).
    pub edges: Vec<f64>,
    /// Number of free sphere centres in each zone.
    pub count: Vec<usize>,
    /// Mass-weighted mean velocity `u_x` in each zone [m/s] (0 for an empty zone).
    pub mean_velocity_x: Vec<f64>,
}

/// Zone profiles of the free spheres between `y0` and `y1`.
pub fn zone_profiles(sim: &Simulation, zones: usize, y0: f64, y1: f64) -> ZoneProfiles {
    let b = &sim.bodies;
    let width = (y1 - y0) / zones as f64;
    let mut mass = vec![0.0; zones];
    let mut momentum = vec![0.0; zones];
    let mut count = vec![0usize; zones];
    for i in 0..b.n_dynamic {
        let k = ((b.position[i].y - y0) / width).floor();
        if k < 0.0 || k >= zones as f64 {
            continue;
        }
        let k = k as usize;
        mass[k] += b.mass[i];
        momentum[k] += b.mass[i] * b.velocity[i].x;
        count[k] += 1;
    }
    ZoneProfiles {
        edges: (0..=zones).map(|k| y0 + width * k as f64).collect(),
        count,
        mean_velocity_x: momentum
            .iter()
            .zip(&mass)
            .map(|(p, m)| if *m > 0.0 { p / m } else { 0.0 })
            .collect(),
    }
}
