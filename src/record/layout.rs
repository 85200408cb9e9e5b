//! The recording layout: entity paths, timelines and scales that tests,
//! analyses and the default blueprint rely on (docs/recording.md).
//!
//! Everything is SI. Paths are absolute entity paths.

/// Application id of every recording.
pub const APPLICATION_ID: &str = "granular_sandbox";

/// Sequence timeline: the time step index.
pub const TIMELINE_STEP: &str = "step";
/// Duration timeline: simulated time [s] (stored in nanoseconds).
pub const TIMELINE_SIM_TIME: &str = "sim_time";

/// Resolved scenario, a static markdown TextDocument holding the TOML.
pub const SCENARIO: &str = "/scenario";
/// Derived quantities (dt, K1, K2, shear rate, N, ...), a static TextDocument.
pub const SCENARIO_DERIVED: &str = "/scenario/derived";
/// TextLog: start, warnings, errors, end summary.
pub const LOG: &str = "/log";

/// Root of the 3-D scene (static ViewCoordinates).
pub const WORLD: &str = "/world";
/// Cell outline, static Boxes3D.
pub const CELL: &str = "/world/cell";
/// Free spheres, Points3D (positions, radii, class ids) every points frame.
pub const PARTICLES: &str = "/world/particles";
/// Parent of the wall entities.
pub const WORLD_WALLS: &str = "/world/walls";
/// Parent of the intruder entities.
pub const WORLD_INTRUDER: &str = "/world/intruder";
/// Lower bumpy wall spheres, Points3D every points frame.
pub const WALL_LOWER: &str = "/world/walls/lower";
/// Upper bumpy wall spheres, Points3D every points frame.
pub const WALL_UPPER: &str = "/world/walls/upper";
/// Flat floor (annulus slice), static solid Boxes3D of zero thickness.
pub const FLOOR: &str = "/world/floor";
/// Intruder trajectories so far, LineStrips3D every points frame: one strip per
/// periodic image visited (never a line across the cell), class id `intruder`.
pub const INTRUDER_PATH: &str = "/world/intruder/path";
/// Net contact force on each intruder, Arrows3D from its centre.
pub const INTRUDER_FORCE: &str = "/world/intruder/force";
/// Arrow length per newton of [`INTRUDER_FORCE`] [m/N]: 1 mm per N, so a
/// 20 N contact force (K1 = 1.16e5 N/m at 1 % d overlap, d = 2 cm) draws one d.
pub const INTRUDER_FORCE_SCALE: f64 = 1e-3;
/// Most points kept per intruder trajectory; beyond it the stored path is
/// thinned by two (uniformly, segment ends kept) so logging stays O(1) per frame.
pub const INTRUDER_PATH_MAX_POINTS: usize = 2048;

/// Root of the profile BarCharts over the y-zones (abscissa: zone centre y [m]).
pub const PROFILES: &str = "/profiles";
/// Profiles averaged since the long-term start: `/profiles/long_term/<quantity>`.
pub const PROFILES_LONG_TERM: &str = "long_term";

/// Profile quantities: `/profiles/<quantity>`, `/profiles/long_term/<quantity>`,
/// `/profiles/<species>/<quantity>` (species names as in [`super::CLASSES`]).
pub mod profile {
    /// Mass-weighted mean velocity u_x / U.
    pub const VELOCITY: &str = "velocity";
    /// Granular temperature T = <u'.u'>/3 [m^2/s^2].
    pub const TEMPERATURE: &str = "temperature";
    /// Solids fraction of the zone.
    pub const SOLIDS_FRACTION: &str = "solids_fraction";
    /// Kinetic stress P_yy [Pa].
    pub const PYY_KINETIC: &str = "pyy_kinetic";
    /// Collisional stress P_yy [Pa].
    pub const PYY_COLLISIONAL: &str = "pyy_collisional";
    /// Plot title of a profile quantity (also for the histograms).
    pub fn title(quantity: &str) -> Option<&'static str> {
        Some(match quantity {
            VELOCITY => "Velocity u/U over y [m]",
            TEMPERATURE => "Granular temperature [m^2/s^2] over y [m]",
            SOLIDS_FRACTION => "Solids fraction over y [m]",
            PYY_KINETIC => "Kinetic P_yy [Pa] over y [m]",
            PYY_COLLISIONAL => "Collisional P_yy [Pa] over y [m]",
            "collision_angle" => "Intruder collision angle [deg]",
            "contacts_upper" => "Contacts, upper half, per strip",
            "contacts_lower" => "Contacts, lower half, per strip",
            _ => return None,
        })
    }

    /// All profile quantities, in display order.
    pub const ALL: [&str; 5] = [
        VELOCITY,
        TEMPERATURE,
        SOLIDS_FRACTION,
        PYY_KINETIC,
        PYY_COLLISIONAL,
    ];
}

/// Entity path of a profile: `quantity_path` is relative to [`PROFILES`],
/// e.g. `velocity`, `long_term/velocity`, `large/temperature`.
pub fn profile_path(quantity_path: &str) -> String {
    format!("{PROFILES}/{}", quantity_path.trim_matches('/'))
}

/// `long_term/<quantity>`, the relative path of a long-term profile.
pub fn long_term(quantity: &str) -> String {
    format!("{PROFILES_LONG_TERM}/{quantity}")
}

/// `<species>/<quantity>`, the relative path of a per-species profile.
pub fn species_profile(species: &str, quantity: &str) -> String {
    format!("{species}/{quantity}")
}

/// Coarse-grained long-term fields across the gap (BarCharts over y [m],
/// bin centres as abscissa; SI units): `/profiles/cg/long_term/<quantity>`.
pub mod cg {
    pub const DENSITY: &str = "density";
    pub const SOLIDS_FRACTION: &str = "solids_fraction";
    pub const VELOCITY_X: &str = "velocity_x";
    pub const TEMPERATURE: &str = "temperature";
    pub const KINETIC_STRESS_YY: &str = "kinetic_stress_yy";
    pub const CONTACT_STRESS_YY: &str = "contact_stress_yy";
    pub const KINETIC_STRESS_XY: &str = "kinetic_stress_xy";
    pub const CONTACT_STRESS_XY: &str = "contact_stress_xy";
    pub const STRESS_YY: &str = "stress_yy";
    pub const STRESS_XY: &str = "stress_xy";
    /// Root of the coarse-grained profiles.
    pub const ROOT: &str = "/profiles/cg";

    /// Entity path of a long-term coarse-grained quantity.
    pub fn path(quantity: &str) -> String {
        format!("{ROOT}/long_term/{quantity}")
    }

    /// Plot title of a coarse-grained quantity.
    pub fn title(quantity: &str) -> Option<&'static str> {
        Some(match quantity {
            DENSITY => "CG density [kg/m^3] over y [m]",
            SOLIDS_FRACTION => "CG solids fraction over y [m]",
            VELOCITY_X => "CG velocity u_x [m/s] over y [m]",
            TEMPERATURE => "CG temperature [m^2/s^2] over y [m]",
            KINETIC_STRESS_YY => "CG kinetic sigma_yy [Pa] over y [m]",
            CONTACT_STRESS_YY => "CG contact sigma_yy [Pa] over y [m]",
            KINETIC_STRESS_XY => "CG kinetic sigma_xy [Pa] over y [m]",
            CONTACT_STRESS_XY => "CG contact sigma_xy [Pa] over y [m]",
            STRESS_YY => "CG total sigma_yy [Pa] over y [m]",
            STRESS_XY => "CG total sigma_xy [Pa] over y [m]",
            _ => return None,
        })
    }

    /// All quantities, in display order.
    pub const ALL: [&str; 10] = [
        DENSITY,
        SOLIDS_FRACTION,
        VELOCITY_X,
        TEMPERATURE,
        KINETIC_STRESS_YY,
        CONTACT_STRESS_YY,
        STRESS_YY,
        KINETIC_STRESS_XY,
        CONTACT_STRESS_XY,
        STRESS_XY,
    ];
}

/// Long-term secondary-flow profile V_y(x) / U in strips along x (BarChart,
/// abscissa x / d); read back by `granular analyze`.
pub const SECONDARY_VY_OF_X: &str = "/profiles/long_term/vy_of_x";

/// Root of the profile BarCharts over height z (annulus; abscissa: layer centre z [m]):
/// `/height_profiles/<quantity>`, `/height_profiles/long_term/<quantity>`, with
/// quantities `solids_fraction`, `velocity` (u_x / U) and `temperature` (T / (d gamma_dot)^2).
pub const HEIGHT_PROFILES: &str = "/height_profiles";

/// Entity path of a height profile (`quantity_path` as for [`profile_path`]).
pub fn height_profile(quantity_path: &str) -> String {
    format!("{HEIGHT_PROFILES}/{}", quantity_path.trim_matches('/'))
}

/// Root of the long-term velocity maps (Tensors with named axes).
pub const MAPS: &str = "/maps";
/// Long-term mean-removed v_y / U on the YZ grid of cells of about d (annulus),
/// rows z (top first, so z points up in the viewer), columns y.
pub const MAP_YZ_VY: &str = "/maps/yz/v_y";
/// Long-term v_z / U on the same grid.
pub const MAP_YZ_VZ: &str = "/maps/yz/v_z";

/// Root of the results written by `granular analyze`.
pub const ANALYSIS: &str = "/analysis";

/// Root of the histogram BarCharts.
pub const HISTOGRAMS: &str = "/histograms";
/// Collision angle of intruder contacts in the XY plane, 30 bins of 12 degrees
/// over 0-360 (abscissa: bin centre [deg]).
pub const HISTOGRAM_COLLISION_ANGLE: &str = "/histograms/collision_angle";
/// Number of collision-angle bins.
pub const COLLISION_ANGLE_BINS: usize = 30;
/// Contacts on the upper half (0-180 deg) of the intruder per strip across the gap.
pub const HISTOGRAM_CONTACTS_UPPER: &str = "/histograms/contacts_upper";
/// Contacts on the lower half (180-360 deg) of the intruder per strip across the gap.
pub const HISTOGRAM_CONTACTS_LOWER: &str = "/histograms/contacts_lower";
/// `Delta(k) = 2 (T_up - T_low) / (T_up + T_low)` per strip of the contacts per frame.
pub const HISTOGRAM_ASYMMETRY: &str = "/histograms/asymmetry";
/// Collision events (first touches) on the upper half of the intruder per
/// second spent in each strip, counted at every step.
pub const HISTOGRAM_EVENTS_UPPER: &str = "/histograms/events_upper";
/// Collision events on the lower half of the intruder per second spent in each strip.
pub const HISTOGRAM_EVENTS_LOWER: &str = "/histograms/events_lower";
/// `Delta(k)` per strip of the collision events.
pub const HISTOGRAM_ASYMMETRY_EVENTS: &str = "/histograms/asymmetry_events";
/// Long-term fraction of the flow spheres' centres per Y* bin (100 bins over [0, 1]).
pub const HISTOGRAM_CENTRES_Y_STAR: &str = "/histograms/centres_y_star";

/// Root of the Scalars time series.
pub const SCALARS: &str = "/scalars";

/// One documented scalar series: its entity, the legend name (static
/// SeriesLines), and where the default blueprint plots it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ScalarSeries {
    /// Entity path under [`SCALARS`].
    pub path: &'static str,
    /// Human name with unit, shown in the plot legend.
    pub name: &'static str,
    /// Blueprint tab.
    pub group: &'static str,
    /// Blueprint plot title; series with the same title share a plot.
    pub plot: &'static str,
}

const fn series(
    path: &'static str,
    name: &'static str,
    group: &'static str,
    plot: &'static str,
) -> ScalarSeries {
    ScalarSeries {
        path,
        name,
        group,
        plot,
    }
}

/// The scalar series of the layout.
pub mod scalar {
    use super::{ScalarSeries, series};

    /// Blueprint tab of the homogeneous shear cell series.
    pub const GROUP_SHEAR: &str = "Shear cell";
    /// Blueprint tab of the annulus series (bed and intruder heights, rise).
    pub const GROUP_RISE: &str = "Rise";
    /// Blueprint tab of the binary-mixture series.
    pub const GROUP_SEGREGATION: &str = "Segregation";
    /// Blueprint tab of the intruder series.
    pub const GROUP_INTRUDER: &str = "Intruder";
    /// Blueprint tab of the energy and temperature series.
    pub const GROUP_ENERGY: &str = "Energy";
    /// Blueprint tab of the wall series.
    pub const GROUP_WALLS: &str = "Walls";
    /// Blueprint tab of flow-field series.
    pub const GROUP_FLOW: &str = "Flow";
    /// Blueprint tab of run-health series (overlap, neighbour list, speed).
    pub const GROUP_RUN: &str = "Run";
    /// Tabs in display order (unknown groups follow): a family's own first.
    pub const GROUPS: [&str; 8] = [
        GROUP_SHEAR,
        GROUP_RISE,
        GROUP_SEGREGATION,
        GROUP_INTRUDER,
        GROUP_ENERGY,
        GROUP_WALLS,
        GROUP_FLOW,
        GROUP_RUN,
    ];

    pub const ENERGY_KINETIC: ScalarSeries = series(
        "/scalars/energy/kinetic",
        "translational kinetic energy [J]",
        GROUP_ENERGY,
        "Kinetic energy [J]",
    );
    pub const ENERGY_ROTATIONAL: ScalarSeries = series(
        "/scalars/energy/rotational",
        "rotational kinetic energy [J]",
        GROUP_ENERGY,
        "Rotational energy [J]",
    );
    pub const TEMPERATURE_MEAN: ScalarSeries = series(
        "/scalars/temperature/mean",
        "mean granular temperature [m^2/s^2]",
        GROUP_ENERGY,
        "Granular temperature [m^2/s^2]",
    );
    pub const INTRUDER_Y: ScalarSeries = series(
        "/scalars/intruder/y",
        "intruder Y [m]",
        GROUP_INTRUDER,
        "Intruder Y [m]",
    );
    pub const INTRUDER_Y_STAR: ScalarSeries = series(
        "/scalars/intruder/y_star",
        "intruder Y* = (Y - Y_m) / (H - 2 Y_m)",
        GROUP_INTRUDER,
        "Intruder Y*",
    );
    pub const INTRUDER_V_Y: ScalarSeries = series(
        "/scalars/intruder/v_y",
        "intruder V_y [m/s]",
        GROUP_INTRUDER,
        "Intruder V_y [m/s]",
    );
    pub const INTRUDER_F_Y: ScalarSeries = series(
        "/scalars/intruder/f_y",
        "intruder net contact force F_y [N]",
        GROUP_INTRUDER,
        "Intruder F_y [N]",
    );
    pub const INTRUDER_CONTACTS: ScalarSeries = series(
        "/scalars/intruder/contacts",
        "intruder contacts",
        GROUP_INTRUDER,
        "Intruder contacts",
    );
    pub const WALL_NORMAL_STRESS_LOWER: ScalarSeries = series(
        "/scalars/walls/normal_stress_lower",
        "lower wall normal stress [Pa]",
        GROUP_WALLS,
        "Wall normal stress [Pa]",
    );
    pub const WALL_NORMAL_STRESS_UPPER: ScalarSeries = series(
        "/scalars/walls/normal_stress_upper",
        "upper wall normal stress [Pa]",
        GROUP_WALLS,
        "Wall normal stress [Pa]",
    );
    pub const WALL_SHEAR_STRESS_LOWER: ScalarSeries = series(
        "/scalars/walls/shear_stress_lower",
        "lower wall shear stress [Pa]",
        GROUP_WALLS,
        "Wall shear stress [Pa]",
    );
    pub const WALL_SHEAR_STRESS_UPPER: ScalarSeries = series(
        "/scalars/walls/shear_stress_upper",
        "upper wall shear stress [Pa]",
        GROUP_WALLS,
        "Wall shear stress [Pa]",
    );
    pub const WALL_SLIP_LOWER: ScalarSeries = series(
        "/scalars/walls/slip_lower",
        "lower wall slip (U - u(sigma_m)) / U",
        GROUP_WALLS,
        "Wall slip",
    );
    pub const WALL_SLIP_UPPER: ScalarSeries = series(
        "/scalars/walls/slip_upper",
        "upper wall slip (U - u(sigma_m)) / U",
        GROUP_WALLS,
        "Wall slip",
    );
    pub const VELOCITY_LOWER_HALF: ScalarSeries = series(
        "/scalars/velocity/lower_half_u_over_U",
        "mean u/U, lower half of the gap",
        GROUP_FLOW,
        "Half-gap mean velocity u/U",
    );
    pub const VELOCITY_UPPER_HALF: ScalarSeries = series(
        "/scalars/velocity/upper_half_u_over_U",
        "mean u/U, upper half of the gap",
        GROUP_FLOW,
        "Half-gap mean velocity u/U",
    );
    pub const OVERLAP_MAX_OVER_D: ScalarSeries = series(
        "/scalars/overlap/max_over_d",
        "largest overlap / d in the frame's last step",
        GROUP_RUN,
        "Largest overlap / d",
    );
    pub const NEIGHBOUR_REBUILDS: ScalarSeries = series(
        "/scalars/neighbours/rebuilds",
        "neighbour-list rebuilds since the start",
        GROUP_RUN,
        "Neighbour rebuilds",
    );
    pub const BED_HEIGHT: ScalarSeries = series(
        "/scalars/bed/height",
        "bed height (95th percentile of flow-sphere z + d/2) [m]",
        GROUP_RISE,
        "Bed and intruder height [m]",
    );
    pub const INTRUDER_HEIGHT: ScalarSeries = series(
        "/scalars/intruder/height",
        "intruder height z [m]",
        GROUP_RISE,
        "Bed and intruder height [m]",
    );
    pub const INTRUDER_HEIGHT_OVER_BED: ScalarSeries = series(
        "/scalars/intruder/height_over_bed",
        "intruder height / bed height",
        GROUP_RISE,
        "Intruder height / bed height",
    );
    pub const INTRUDERS_SURFACED: ScalarSeries = series(
        "/scalars/intruder/surfaced",
        "intruders that have reached the free surface",
        GROUP_RISE,
        "Intruders at the surface",
    );
    pub const SEGREGATION_INDEX: ScalarSeries = series(
        "/scalars/segregation/index",
        "segregation index 2 (<|y - H/2|>_small - <|y - H/2|>_large) / H",
        GROUP_SEGREGATION,
        "Segregation index",
    );
    pub const STEADY_STATE_TIME: ScalarSeries = series(
        "/scalars/steady_state/time",
        "detected steady-state time so far [s] (0: not yet)",
        GROUP_RUN,
        "Steady-state time [s]",
    );
    pub const SHEAR_TEMPERATURE_STAR: ScalarSeries = series(
        "/scalars/uniform_shear/temperature_star",
        "T / (d gamma_dot)^2 about u = gamma_dot (y - L_y/2)",
        GROUP_SHEAR,
        "T*",
    );
    pub const SHEAR_PRESSURE_STAR: ScalarSeries = series(
        "/scalars/uniform_shear/pressure_star",
        "p / (rho d^2 gamma_dot^2), kinetic + contact",
        GROUP_SHEAR,
        "Stresses / (rho d^2 gamma_dot^2)",
    );
    pub const SHEAR_STRESS_STAR: ScalarSeries = series(
        "/scalars/uniform_shear/shear_stress_star",
        "tau = -P_xy / (rho d^2 gamma_dot^2)",
        GROUP_SHEAR,
        "Stresses / (rho d^2 gamma_dot^2)",
    );
    pub const SHEAR_STRESS_RATIO: ScalarSeries = series(
        "/scalars/uniform_shear/stress_ratio",
        "tau / p",
        GROUP_SHEAR,
        "tau / p",
    );
    pub const SHEAR_COLLISION_FREQUENCY_STAR: ScalarSeries = series(
        "/scalars/uniform_shear/collision_frequency_star",
        "collisions per sphere per second / gamma_dot",
        GROUP_SHEAR,
        "Collision frequency / gamma_dot",
    );
    /// Wall-clock derived: left out of reproducible recordings.
    pub const PARTICLE_STEPS_PER_SECOND: ScalarSeries = series(
        "/scalars/performance/particle_steps_per_second",
        "particle-steps per wall-clock second",
        GROUP_RUN,
        "Particle-steps / s",
    );

    /// Every documented scalar series.
    pub const ALL: [ScalarSeries; 30] = [
        SHEAR_TEMPERATURE_STAR,
        SHEAR_PRESSURE_STAR,
        SHEAR_STRESS_STAR,
        SHEAR_STRESS_RATIO,
        SHEAR_COLLISION_FREQUENCY_STAR,
        BED_HEIGHT,
        INTRUDER_HEIGHT,
        INTRUDER_HEIGHT_OVER_BED,
        INTRUDERS_SURFACED,
        SEGREGATION_INDEX,
        ENERGY_KINETIC,
        ENERGY_ROTATIONAL,
        TEMPERATURE_MEAN,
        INTRUDER_Y,
        INTRUDER_Y_STAR,
        INTRUDER_V_Y,
        INTRUDER_F_Y,
        INTRUDER_CONTACTS,
        WALL_NORMAL_STRESS_LOWER,
        WALL_NORMAL_STRESS_UPPER,
        WALL_SHEAR_STRESS_LOWER,
        WALL_SHEAR_STRESS_UPPER,
        WALL_SLIP_LOWER,
        WALL_SLIP_UPPER,
        VELOCITY_LOWER_HALF,
        VELOCITY_UPPER_HALF,
        OVERLAP_MAX_OVER_D,
        NEIGHBOUR_REBUILDS,
        STEADY_STATE_TIME,
        PARTICLE_STEPS_PER_SECOND,
    ];

    /// The documented series at `path`, if any.
    pub fn find(path: &str) -> Option<ScalarSeries> {
        ALL.iter().copied().find(|s| s.path == path)
    }

    /// Blueprint tab of any series under `/scalars`: the documented one, else
    /// chosen by the first path segment.
    pub fn group_of(path: &str) -> &'static str {
        if let Some(s) = find(path) {
            return s.group;
        }
        let rel = path
            .trim_start_matches(super::SCALARS)
            .trim_start_matches('/');
        match rel.split('/').next() {
            Some("uniform_shear") => GROUP_SHEAR,
            Some("bed") => GROUP_RISE,
            Some("segregation") => GROUP_SEGREGATION,
            Some("intruder") => GROUP_INTRUDER,
            Some("energy" | "temperature") => GROUP_ENERGY,
            Some("walls") => GROUP_WALLS,
            Some("velocity") => GROUP_FLOW,
            _ => GROUP_RUN,
        }
    }
}
