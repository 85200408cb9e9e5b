//! What a scenario family records: its normalisation scales and the
//! observers of its diagnostics plan, in the order they observe and log.

/// Normalisation scales of a family (SPEC §5).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Scales {
    /// Velocity scale U for u/U and V/U [m/s].
    pub velocity: f64,
    /// Shear rate for `T / (d gamma_dot)^2` and `P / (rho d^2 gamma_dot^2)` [1/s].
    pub shear_rate: f64,
    /// Gap H (or D) across which the shear acts [m].
    pub gap: f64,
}

/// One observer of a plan (each is a file in `diagnostics/observers/`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ObserverKind {
    /// Profiles over y-zones across the gap, short- and long-term, and the
    /// energies and mean temperature measured against them (SPEC §5).
    GapProfiles,
    /// Wall stresses; with `slip`, the slip velocity at both walls.
    Walls { slip: bool },
    /// Intruder position, velocity, force; with `strips`, the collision angles,
    /// the contact counts per y-strip and T_c (SPEC §5).
    Intruders { strips: bool },
    /// Long-term V_y(x) in strips along x (SPEC §5).
    SecondaryFlow,
    /// Mean square displacement per species (SPEC §5).
    Msd,
    /// Per-species gap profiles and the segregation index (SPEC §7.4).
    Species,
    /// Bed height, intruder height and rise time, profiles over height and
    /// the long-term YZ map of the mean-removed velocity (SPEC §7.5).
    Bed,
    /// Bulk stress tensor, temperature, collision frequency and velocity
    /// moments of a homogeneous (Lees–Edwards) shear cell.
    UniformShear,
    /// Long-term Y* histogram of the flow spheres' centres and its layer
    /// peaks (SPEC §7.2: the limit of the tracer's histogram).
    Layering,
}

/// The diagnostics a family records.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DiagnosticsPlan {
    /// Observers, in order.
    pub observers: &'static [ObserverKind],
    /// Axis that points up in the viewer: 1 (y, across the gap) or 2 (z, against gravity).
    pub up_axis: usize,
}

impl DiagnosticsPlan {
    /// Whether the plan has an observer of `kind`.
    pub fn has(&self, kind: ObserverKind) -> bool {
        self.observers.contains(&kind)
    }
}
