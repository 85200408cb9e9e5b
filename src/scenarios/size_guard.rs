//! The size guard: before packing, estimate how many spheres a scenario
//! makes and the memory they need, and refuse a cell that cannot fit.
//!
//! Free spheres: `N = nu Lx Ly Lz / (pi d^3 / 6)` (the packing's target
//! solids fraction, flow diameter d). Wall spheres: one per `d_w^2` of each
//! bumpy wall plane, `2 Lx Lz / d_w^2`. Memory: [`BYTES_PER_SPHERE`] each.

use crate::config::{Derived, Scenario};

/// Bytes of state per sphere: the body arrays (~30 f64), its neighbour-list
/// and contact-history entries (~12 neighbours) and the recorder's copy of
/// its position; measured RSS growth is 0.5-0.8 kB per sphere.
pub const BYTES_PER_SPHERE: f64 = 1024.0;

/// What a scenario would make.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SizeEstimate {
    /// Free plus wall spheres.
    pub spheres: f64,
    /// Bytes of memory.
    pub bytes: f64,
}

/// The estimate for `s` (cell lengths from `d`).
pub fn estimate(s: &Scenario, d: &Derived) -> SizeEstimate {
    let [lx, ly, lz] = d.lengths;
    let sphere_volume = std::f64::consts::PI / 6.0 * d.diameter.powi(3);
    let free = s.packing.solids_fraction * lx * ly * lz / sphere_volume;
    let wall_d = s.walls.sphere_diameter_d * d.diameter;
    let walls = if s.walls.bumpy && wall_d > 0.0 {
        2.0 * lx * lz / (wall_d * wall_d)
    } else {
        0.0
    };
    let spheres = free + walls;
    SizeEstimate {
        spheres,
        bytes: spheres * BYTES_PER_SPHERE,
    }
}

/// Memory the system can give now (Linux `MemAvailable`), if known.
pub fn available_memory() -> Option<f64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024.0)
}

/// Refuses `s` when its estimate exceeds `max_spheres` or the available
/// memory; the message names the keys that set the size.
pub fn check(
    s: &Scenario,
    d: &Derived,
    max_spheres: Option<u64>,
    available: Option<f64>,
) -> Result<SizeEstimate, String> {
    let e = estimate(s, d);
    let g = &s.geometry;
    let what = format!(
        "geometry.length_x_d = {}, geometry.gap_y_d = {}, geometry.depth_z_d = {}, packing.solids_fraction = {} make about {:.3e} spheres needing about {}",
        g.length_x_d,
        g.gap_y_d,
        g.depth_z_d,
        s.packing.solids_fraction,
        e.spheres,
        gib(e.bytes)
    );
    if let Some(max) = max_spheres
        && e.spheres > max as f64
    {
        return Err(format!(
            "{what}: more than --max-particles {max}; make the cell smaller or raise --max-particles"
        ));
    }
    if let Some(free) = available
        && (e.bytes > free || e.bytes.is_nan())
    {
        return Err(format!(
            "{what}: more than the {} of memory available; make the cell smaller",
            gib(free)
        ));
    }
    Ok(e)
}

/// `bytes` as GiB (or MiB below one GiB).
fn gib(bytes: f64) -> String {
    let gib = bytes / (1u64 << 30) as f64;
    if gib >= 1.0 {
        format!("{gib:.3e} GiB")
    } else {
        format!("{:.1} MiB", bytes / (1u64 << 20) as f64)
    }
}
