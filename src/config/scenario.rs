//! The scenario file schema (TOML, one schema for every scenario).
//!
//! Lengths with a `_d` suffix are in flow-particle diameters `d`; everything
//! else is SI. Defaults are the material values of SPEC §2.

use serde::{Deserialize, Serialize};

/// A complete scenario: what `granular run` reads.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name used for output files (`recordings/<name>.rrd`).
    pub name: String,
    /// Which scenario module sets it up and which diagnostics matter.
    #[serde(default = "default_kind")]
    pub kind: ScenarioKind,
    /// Seed of the random number generator (initial packing).
    #[serde(default = "default_seed")]
    pub seed: u64,
    #[serde(default)]
    pub material: Material,
    #[serde(default)]
    pub contact: Contact,
    pub geometry: Geometry,
    #[serde(default)]
    pub walls: Walls,
    #[serde(default)]
    pub packing: Packing,
    /// Flow species; empty means one species of diameter `d`.
    #[serde(default)]
    pub species: Vec<Species>,
    /// Optional intruders (one table per intruder).
    #[serde(default)]
    pub intruder: Vec<Intruder>,
    /// Homogeneous shear through Lees–Edwards sliding images (`kind = "uniform_shear"`).
    #[serde(default)]
    pub lees_edwards: Option<LeesEdwardsShear>,
    /// Gravity vector [m/s^2].
    #[serde(default)]
    pub gravity: [f64; 3],
    #[serde(default)]
    pub run: Run,
    /// Coarse-grained continuum fields across the gap (`[coarse_grain]`;
    /// absent: none, and left out of the resolved TOML).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coarse_grain: Option<CoarseGrain>,
}

fn default_seed() -> u64 {
    1
}

fn default_kind() -> ScenarioKind {
    ScenarioKind::Couette
}

/// Scenario family (SPEC §1, §7): one module each under `src/scenarios/`.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ScenarioKind {
    /// Zero-gravity Couette cell between bumpy walls at -U and +U (optionally intruders).
    Couette,
    /// Binary mixture in the Couette cell: size segregation.
    Binary,
    /// Gravity annulus slice: moving inner wall, fixed outer wall, floor, open top.
    Annulus,
    /// Periodic box without walls (tests, gases).
    Box,
    /// Fully periodic cell in homogeneous simple shear with Lees–Edwards
    /// images (kinetic-theory checks).
    UniformShear,
}

impl ScenarioKind {
    /// Every family.
    pub const ALL: [ScenarioKind; 5] = [
        Self::Couette,
        Self::Binary,
        Self::Annulus,
        Self::Box,
        Self::UniformShear,
    ];
}

/// Homogeneous simple shear `u_x = gamma_dot (y - L_y/2)` driven by
/// Lees–Edwards images in y sliding at `gamma_dot L_y` along x.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LeesEdwardsShear {
    /// Shear rate gamma_dot [1/s].
    pub shear_rate: f64,
    /// Initial Maxwellian velocities about the linear profile, with
    /// `T / (d gamma_dot)^2` this value.
    #[serde(default = "default_initial_temperature_star")]
    pub initial_temperature_star: f64,
}

fn default_initial_temperature_star() -> f64 {
    1.0
}

/// Flow-particle material (SPEC §2).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Material {
    /// Flow particle diameter d [m].
    pub diameter: f64,
    /// Density rho [kg/m^3].
    pub density: f64,
    /// Normal coefficient of restitution e, in (0, 1].
    pub restitution: f64,
    /// Coulomb friction coefficient mu >= 0.
    pub friction: f64,
}

impl Default for Material {
    fn default() -> Self {
        Self {
            diameter: 0.02,
            density: 2700.0,
            restitution: 0.9,
            friction: 0.02,
        }
    }
}

/// Contact law selection.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ContactModelKind {
    /// Walton–Braun latching normal spring + Walton tangential model (SPEC 3.1, 3.2).
    WaltonBraun,
    /// Linear spring–dashpot + linear tangential history (SPEC 3.3, LAMMPS `hooke`).
    Linear,
}

/// Unloading stiffness of the Walton–Braun spring.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum UnloadingKind {
    /// `K2 = K1 / e^2`: restitution exactly e.
    Constant,
    /// `K2 = K1 + S N_max` (Walton's later form).
    Variable,
}

/// Hertz matching of K1 at the largest expected impact speed (SPEC §2).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Hertz {
    /// Young's modulus E [Pa].
    pub youngs_modulus: f64,
    /// Poisson ratio nu_p.
    pub poisson_ratio: f64,
    /// Largest expected impact speed [m/s].
    pub v_max: f64,
}

/// Contact model and stiffness.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Contact {
    pub model: ContactModelKind,
    /// Loading stiffness K1 [N/m]; ignored when `hertz` is given.
    pub k1: f64,
    /// Derive K1 from Hertz theory instead of `k1`.
    pub hertz: Option<Hertz>,
    /// Tangential stiffness ratio K_T0 / K1 (default 2/7).
    pub kt_ratio: f64,
    pub unloading: UnloadingKind,
    /// S of `K2 = K1 + S N_max` [1/m], used with `unloading = "variable"`.
    pub unloading_slope: f64,
    /// Time steps per collision n: `dt = tau / n`, `tau = pi e sqrt(m / (2 K1))`.
    pub steps_per_collision: f64,
    /// Linear model: clip attractive normal forces to zero (LAMMPS `limit_damping`).
    pub limit_damping: bool,
}

impl Default for Contact {
    fn default() -> Self {
        Self {
            model: ContactModelKind::WaltonBraun,
            k1: 1.16e5,
            hertz: None,
            kt_ratio: 2.0 / 7.0,
            unloading: UnloadingKind::Constant,
            unloading_slope: 0.0,
            steps_per_collision: 30.0,
            limit_damping: false,
        }
    }
}

/// Cell geometry (SPEC §1).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Geometry {
    /// Cell length Lx along the shear direction, in d.
    pub length_x_d: f64,
    /// Gap H along y between the wall-sphere centre planes, in d
    /// (the box length in y when y is periodic).
    pub gap_y_d: f64,
    /// Cell extent Lz along z, in d (depth for Couette, height for the annulus).
    pub depth_z_d: f64,
    /// Periodic axes, any of "x", "y", "z".
    #[serde(default = "default_periodic")]
    pub periodic: Vec<String>,
    /// Neighbour search distance (skin) in d.
    #[serde(default = "default_skin")]
    pub skin_d: f64,
}

fn default_periodic() -> Vec<String> {
    vec!["x".into(), "z".into()]
}

fn default_skin() -> f64 {
    crate::engine::parameters::DEFAULT_SKIN_D
}

/// Arrangement of the wall spheres.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum WallArrangement {
    /// Touching spheres on a square lattice (area fraction pi/4).
    Square,
    /// Hexagonal close arrangement.
    Triangular,
}

/// Bumpy walls of fixed spheres in the planes y = 0 and y = H, and an optional floor.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Walls {
    /// Bumpy walls present (false: none, e.g. a periodic gas box).
    pub bumpy: bool,
    pub arrangement: WallArrangement,
    /// Wall-sphere diameter, in d.
    pub sphere_diameter_d: f64,
    /// Lower wall (y = 0) velocity along x [m/s].
    pub lower_velocity: f64,
    /// Upper wall (y = H) velocity along x [m/s].
    pub upper_velocity: f64,
    /// Flat frictional floor at z = 0 (annulus slice).
    pub floor: bool,
}

impl Default for Walls {
    fn default() -> Self {
        Self {
            bumpy: true,
            arrangement: WallArrangement::Square,
            sphere_diameter_d: 1.0,
            lower_velocity: -0.32,
            upper_velocity: 0.32,
            floor: false,
        }
    }
}

/// Initial packing by radius growth (SPEC §4).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Packing {
    /// Mean solids fraction nu = flow-sphere volume / (Lx Lz H).
    pub solids_fraction: f64,
    /// Radii start at this fraction of their target.
    pub initial_radius_fraction: f64,
    /// Steps over which the radii grow to their target.
    pub growth_steps: u64,
    /// Largest steps of relaxation after growth.
    pub relax_steps: u64,
    /// Height of the packing region in d when there is a floor (bed depth); 0 = whole cell.
    pub bed_height_d: f64,
}

impl Default for Packing {
    fn default() -> Self {
        Self {
            solids_fraction: 0.4,
            initial_radius_fraction: 0.5,
            growth_steps: 2000,
            relax_steps: 20000,
            bed_height_d: 0.0,
        }
    }
}

/// One flow species.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Species {
    pub name: String,
    /// Diameter in d.
    #[serde(default = "one")]
    pub diameter_d: f64,
    /// Density [kg/m^3]; default the material density.
    pub density: Option<f64>,
    /// Share of the total solids volume (shares must add up to 1).
    #[serde(default = "one")]
    pub volume_share: f64,
}

fn one() -> f64 {
    1.0
}

/// Where an intruder starts.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum IntruderStart {
    /// At the closest approach `Y_m` to the lower wall.
    LowerWall,
    /// At the closest approach to the upper wall.
    UpperWall,
    /// On the centre plane.
    Centre,
    /// Resting on the floor (z = R).
    Floor,
}

/// A large particle placed at a requested position.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Intruder {
    /// Size ratio phi = D / d.
    pub size_ratio: f64,
    /// Density ratio to the flow particles (default 1); exclusive with `mass_ratio`.
    pub density_ratio: Option<f64>,
    /// Mass ratio to a flow particle; exclusive with `density_ratio`.
    pub mass_ratio: Option<f64>,
    /// Start position preset.
    #[serde(default = "default_start")]
    pub start: IntruderStart,
    /// Explicit start position in d (overrides `start`).
    pub position_d: Option<[f64; 3]>,
}

fn default_start() -> IntruderStart {
    IntruderStart::LowerWall
}

/// Run length and output cadence.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Run {
    /// Simulated duration [s].
    pub duration: f64,
    /// Interval between recorded frames (scalars, profiles) [s].
    pub frame_interval: f64,
    /// Interval between recorded particle points [s]; 0 = every frame.
    pub points_interval: f64,
    /// Number of y-zones for profiles.
    pub zones: usize,
    /// Largest overlap / d that stops the run as unstable.
    pub max_overlap_d: f64,
    /// Where the long-term averages start: `"steady"` (the steady-state time
    /// detected on the run's own series, `analysis::steady_state`), or a
    /// simulated time [s].
    pub average_from: AverageFrom,
    /// Interval between mean-square-displacement snapshots [s].
    pub msd_interval: f64,
    /// Longest MSD lag, in snapshots.
    pub msd_max_lag: usize,
    /// Strips along x for the secondary flow V_y(x); 0 = Lx / R (width R).
    pub vy_strips: usize,
    /// Stop before `duration` when this happens (left out of the resolved
    /// TOML when it is the default, so older recording ids stay).
    #[serde(skip_serializing_if = "StopWhen::is_duration")]
    pub stop_when: StopWhen,
}

/// Start of the long-term averages: `"steady"` or a time [s].
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
#[serde(untagged)]
pub enum AverageFrom {
    /// A fixed simulated time [s].
    Time(f64),
    /// The detected steady-state time.
    Steady(SteadyKeyword),
}

/// The word `"steady"`.
#[derive(Clone, Copy, Debug, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum SteadyKeyword {
    Steady,
}

impl<'de> Deserialize<'de> for AverageFrom {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl serde::de::Visitor<'_> for Visitor {
            type Value = AverageFrom;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a time in seconds (e.g. 30.0) or \"steady\"")
            }
            fn visit_f64<E>(self, v: f64) -> Result<AverageFrom, E> {
                Ok(AverageFrom::Time(v))
            }
            fn visit_i64<E>(self, v: i64) -> Result<AverageFrom, E> {
                Ok(AverageFrom::Time(v as f64))
            }
            fn visit_u64<E>(self, v: u64) -> Result<AverageFrom, E> {
                Ok(AverageFrom::Time(v as f64))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<AverageFrom, E> {
                match v {
                    "steady" => Ok(AverageFrom::Steady(SteadyKeyword::Steady)),
                    _ => Err(E::invalid_value(serde::de::Unexpected::Str(v), &self)),
                }
            }
        }
        d.deserialize_any(Visitor)
    }
}

impl AverageFrom {
    /// The fixed start time, if not `"steady"`.
    pub fn time(&self) -> Option<f64> {
        match self {
            Self::Time(t) => Some(*t),
            Self::Steady(_) => None,
        }
    }
}

impl std::fmt::Display for AverageFrom {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Time(t) => write!(f, "{t}"),
            Self::Steady(_) => write!(f, "\"steady\""),
        }
    }
}

/// When a run stops (besides `run.duration` and instabilities).
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum StopWhen {
    /// At `run.duration`.
    #[default]
    Duration,
    /// When the first intruder first crosses the centre plane y = H/2 (the
    /// source's critical time T_c, SPEC §5; Couette families).
    IntruderCrossesCentre,
    /// When the first intruder reaches the free surface (annulus rise time).
    IntruderReachesSurface,
}

impl StopWhen {
    pub fn is_duration(&self) -> bool {
        *self == Self::Duration
    }

    /// The value as written in a scenario file.
    pub fn key(&self) -> &'static str {
        match self {
            Self::Duration => "duration",
            Self::IntruderCrossesCentre => "intruder_crosses_centre",
            Self::IntruderReachesSurface => "intruder_reaches_surface",
        }
    }
}

impl Default for Run {
    fn default() -> Self {
        Self {
            duration: 5.0,
            frame_interval: 0.01,
            points_interval: 0.0,
            zones: 16,
            max_overlap_d: crate::engine::parameters::DEFAULT_OVERLAP_LIMIT_D,
            average_from: AverageFrom::Steady(SteadyKeyword::Steady),
            msd_interval: 0.05,
            msd_max_lag: 200,
            vy_strips: 0,
            stop_when: StopWhen::Duration,
        }
    }
}

/// Kernel of the coarse-graining (`coarse_grain.kernel`).
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum CgKernel {
    /// Lucy polynomial, compact support `c = sqrt(21/2) w`.
    Lucy,
    /// Gaussian of standard deviation w, cut off at `3 w` and renormalised.
    Gaussian,
}

impl CgKernel {
    /// The value as written in a scenario file.
    pub fn key(&self) -> &'static str {
        match self {
            Self::Lucy => "lucy",
            Self::Gaussian => "gaussian",
        }
    }
}

/// `[coarse_grain]`: 1-D coarse-grained fields across the gap (y), averaged
/// over x, z and time (Goldhirsch 2010; Weinhart et al. 2012).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct CoarseGrain {
    /// Kernel width w in d: the kernel's standard deviation.
    pub width_d: f64,
    pub kernel: CgKernel,
    /// Output bins across the gap 0..H (the grid goes on beyond the wall
    /// planes in bins of the same width as far as the kernel reaches).
    pub bins: usize,
}

impl Default for CoarseGrain {
    fn default() -> Self {
        Self {
            width_d: 0.25,
            kernel: CgKernel::Lucy,
            bins: 64,
        }
    }
}
