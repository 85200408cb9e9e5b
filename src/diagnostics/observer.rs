//! The per-run diagnostics: everything SPEC §5 asks for each frame, the
//! long-term averages from `run.average_from`, and the end-of-run report.

use super::energy::{Energies, energies};
use super::intruder::{IntruderSample, IntruderStats, sample_intruder};
use super::msd::MsdAccumulator;
use super::profiles::{ZoneProfiles, Zones, zone_profiles_of};
use super::secondary::vy_of_x;
use super::walls::{WallStress, slip, wall_stresses};
use crate::analysis::stats::rms;
use crate::config::{Derived, Scenario};
use crate::engine::Simulation;
use crate::engine::particles::species;
use serde::Serialize;

/// Fixed context of the diagnostics of one run.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DiagnosticsContext {
    pub zones: Zones,
    /// Velocity scale U for u/U [m/s] (largest wall speed; 1 without walls).
    pub velocity_scale: f64,
    /// Shear rate for normalisation [1/s] (1 without walls).
    pub shear_rate: f64,
    pub diameter: f64,
    pub density: f64,
    /// Gap H [m].
    pub gap: f64,
    pub lower_velocity: f64,
    pub upper_velocity: f64,
    /// Wall-sphere radius and in-plane hollow radius rho of the wall lattice, for Y_m.
    pub wall_radius: f64,
    pub hollow_radius: f64,
    /// Per-species profiles: (species id, name), when the scenario has several species.
    pub species: Vec<(u16, String)>,
    pub average_from: f64,
    /// Strips along x for V_y(x).
    pub vy_strips: usize,
    pub msd_interval: f64,
    pub msd_max_lag: usize,
    /// Gravity scenario with a floor (annulus).
    pub floor: bool,
}

impl DiagnosticsContext {
    pub fn new(s: &Scenario, d: &Derived, sim: &Simulation) -> Self {
        let [lx, h, lz] = d.lengths;
        let wall_speed = s
            .walls
            .lower_velocity
            .abs()
            .max(s.walls.upper_velocity.abs());
        let bumpy = s.walls.bumpy;
        let mut species = vec![];
        if s.species.len() > 1 {
            let dmin = s
                .species
                .iter()
                .map(|x| x.diameter_d)
                .fold(f64::INFINITY, f64::min);
            let dmax = s.species.iter().map(|x| x.diameter_d).fold(0.0, f64::max);
            for sp in &s.species {
                let id = if sp.diameter_d == dmin {
                    species::SMALL
                } else if sp.diameter_d == dmax {
                    species::LARGE
                } else {
                    species::FLOW
                };
                species.push((id, sp.name.clone()));
            }
        }
        let radius = 0.5 * d.diameter;
        Self {
            zones: Zones {
                y0: 0.0,
                y1: h,
                count: s.run.zones,
                area: lx * lz,
            },
            velocity_scale: if bumpy && wall_speed > 0.0 {
                wall_speed
            } else {
                1.0
            },
            shear_rate: if d.shear_rate > 0.0 {
                d.shear_rate
            } else {
                1.0
            },
            diameter: d.diameter,
            density: s.material.density,
            gap: h,
            lower_velocity: s.walls.lower_velocity,
            upper_velocity: s.walls.upper_velocity,
            wall_radius: d.wall_radius,
            hollow_radius: sim
                .walls
                .first()
                .map(|w| w.hollow_radius(s.walls.arrangement))
                .unwrap_or(0.0),
            species,
            average_from: s.run.average_from,
            vy_strips: if s.run.vy_strips > 0 {
                s.run.vy_strips
            } else {
                ((lx / radius).floor() as usize).max(1)
            },
            msd_interval: s.run.msd_interval,
            msd_max_lag: s.run.msd_max_lag,
            floor: s.walls.floor,
        }
    }

    /// Closest approach `Y_m = sqrt((r + r_w)^2 - rho^2)` of a sphere of radius `r`
    /// to a wall plane, for the lattice actually built [m].
    pub fn closest_approach(&self, r: f64) -> f64 {
        ((r + self.wall_radius).powi(2) - self.hollow_radius.powi(2))
            .max(0.0)
            .sqrt()
    }

    /// Stress normalisation `rho d^2 gamma_dot^2` [Pa].
    pub fn stress_scale(&self) -> f64 {
        self.density * self.diameter.powi(2) * self.shear_rate.powi(2)
    }

    /// Temperature normalisation `d^2 gamma_dot^2` [m^2/s^2].
    pub fn temperature_scale(&self) -> f64 {
        (self.diameter * self.shear_rate).powi(2)
    }

    /// Force normalisation `rho d^4 (U/H)^2` [N].
    pub fn force_scale(&self) -> f64 {
        self.density * self.diameter.powi(4) * (self.velocity_scale / self.gap).powi(2)
    }
}

/// Dimensionless profiles (SPEC §5 normalisations).
#[derive(Clone, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct NormalisedProfiles {
    /// u_x / U.
    pub velocity: Vec<f64>,
    /// T / (d^2 gamma_dot^2).
    pub temperature: Vec<f64>,
    /// Components T_xx, T_yy, T_zz / (d^2 gamma_dot^2).
    pub temperature_xx: Vec<f64>,
    pub temperature_yy: Vec<f64>,
    pub temperature_zz: Vec<f64>,
    pub solids_fraction: Vec<f64>,
    /// P_yy / (rho d^2 gamma_dot^2), kinetic and collisional.
    pub pyy_kinetic: Vec<f64>,
    pub pyy_collisional: Vec<f64>,
    /// P_xy / (rho d^2 gamma_dot^2), kinetic and collisional.
    pub pxy_kinetic: Vec<f64>,
    pub pxy_collisional: Vec<f64>,
    /// Local shear rate / gamma_dot.
    pub shear_rate: Vec<f64>,
}

impl NormalisedProfiles {
    fn from(p: &ZoneProfiles, ctx: &DiagnosticsContext) -> Self {
        let ts = ctx.temperature_scale();
        let ps = ctx.stress_scale();
        Self {
            velocity: p
                .mean_velocity_x
                .iter()
                .map(|u| u / ctx.velocity_scale)
                .collect(),
            temperature: p.temperature.iter().map(|t| t / ts).collect(),
            temperature_xx: p.temperature_components.iter().map(|t| t[0] / ts).collect(),
            temperature_yy: p.temperature_components.iter().map(|t| t[1] / ts).collect(),
            temperature_zz: p.temperature_components.iter().map(|t| t[2] / ts).collect(),
            solids_fraction: p.solids_fraction.clone(),
            pyy_kinetic: p.kinetic_stress.iter().map(|s| s[(1, 1)] / ps).collect(),
            pyy_collisional: p
                .collisional_stress
                .iter()
                .map(|s| s[(1, 1)] / ps)
                .collect(),
            pxy_kinetic: p.kinetic_stress.iter().map(|s| s[(0, 1)] / ps).collect(),
            pxy_collisional: p
                .collisional_stress
                .iter()
                .map(|s| s[(0, 1)] / ps)
                .collect(),
            shear_rate: p.shear_rate.iter().map(|g| g / ctx.shear_rate).collect(),
        }
    }

    fn fields_mut(&mut self) -> [&mut Vec<f64>; 11] {
        [
            &mut self.velocity,
            &mut self.temperature,
            &mut self.temperature_xx,
            &mut self.temperature_yy,
            &mut self.temperature_zz,
            &mut self.solids_fraction,
            &mut self.pyy_kinetic,
            &mut self.pyy_collisional,
            &mut self.pxy_kinetic,
            &mut self.pxy_collisional,
            &mut self.shear_rate,
        ]
    }

    fn fields(&self) -> [&Vec<f64>; 11] {
        [
            &self.velocity,
            &self.temperature,
            &self.temperature_xx,
            &self.temperature_yy,
            &self.temperature_zz,
            &self.solids_fraction,
            &self.pyy_kinetic,
            &self.pyy_collisional,
            &self.pxy_kinetic,
            &self.pxy_collisional,
            &self.shear_rate,
        ]
    }

    /// Element-wise `self += other`.
    fn accumulate(&mut self, other: &Self) {
        for (a, b) in self.fields_mut().into_iter().zip(other.fields()) {
            if a.is_empty() {
                *a = vec![0.0; b.len()];
            }
            a.iter_mut().zip(b).for_each(|(x, y)| *x += y);
        }
    }

    /// Element-wise `self / n`.
    fn scaled(&self, n: f64) -> Self {
        let mut out = self.clone();
        for a in out.fields_mut() {
            a.iter_mut().for_each(|x| *x /= n);
        }
        out
    }
}

/// Intruder quantities of one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct IntruderFrame {
    pub sample: IntruderSample,
    /// Normalised gap position `Y* = (Y - Y_m) / (H - 2 Y_m)`.
    pub y_star: f64,
    /// `V / U`.
    pub v_over_u: [f64; 3],
    /// `F_net / (rho d^4 (U/H)^2)`.
    pub force_normalised: [f64; 3],
    /// Height over the bed height (annulus).
    pub height_over_bed: Option<f64>,
}

/// Everything diagnosed at one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameReport {
    pub step: u64,
    pub time: f64,
    pub profiles: ZoneProfiles,
    pub normalised: NormalisedProfiles,
    /// Per-species normalised profiles (name, profiles).
    pub species: Vec<(String, NormalisedProfiles)>,
    pub energies: Energies,
    /// Zone-mean temperature normalised by `d^2 gamma_dot^2` (number-weighted).
    pub mean_temperature: f64,
    pub walls: Vec<WallStress>,
    /// Wall stresses normalised by `rho d^2 gamma_dot^2`: (normal, shear) per wall.
    pub walls_normalised: Vec<(f64, f64)>,
    pub slip_lower: f64,
    pub slip_upper: f64,
    pub intruders: Vec<IntruderFrame>,
    /// V_y(x) / U strips.
    pub vy_of_x: Vec<f64>,
    /// Bed height (annulus): 95th percentile of flow-sphere heights plus d/2 [m].
    pub bed_height: Option<f64>,
}

/// Long-term accumulators.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
struct LongTerm {
    frames: usize,
    profiles: NormalisedProfiles,
    species: Vec<NormalisedProfiles>,
    slip_lower: f64,
    slip_upper: f64,
    walls: Vec<(f64, f64)>,
    vy_of_x: Vec<f64>,
    mean_temperature: f64,
}

/// Stateful diagnostics of a run.
/// Serialisable for checkpoints.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Diagnostics {
    pub ctx: DiagnosticsContext,
    long_term: LongTerm,
    pub intruder_stats: Vec<IntruderStats>,
    /// MSD per species id.
    pub msd: Vec<(u16, MsdAccumulator)>,
    next_msd: f64,
    /// Annulus: (start height, rise time) per intruder.
    rise: Vec<(f64, Option<f64>)>,
}

impl Diagnostics {
    pub fn new(ctx: DiagnosticsContext, sim: &Simulation) -> Self {
        let mut ids: Vec<u16> = sim.bodies.species[..sim.n_dynamic()].to_vec();
        ids.sort_unstable();
        ids.dedup();
        let msd = ids
            .into_iter()
            .map(|id| (id, MsdAccumulator::new(ctx.msd_interval, ctx.msd_max_lag)))
            .collect();
        let strips = ctx.zones.count;
        Self {
            intruder_stats: sim
                .intruders
                .iter()
                .map(|_| IntruderStats::new(strips))
                .collect(),
            rise: sim
                .intruders
                .iter()
                .map(|&i| (sim.bodies.position[i].z, None))
                .collect(),
            ctx,
            long_term: LongTerm::default(),
            msd,
            next_msd: 0.0,
        }
    }

    /// Diagnoses the current state (call after a step, at frame cadence).
    pub fn observe(&mut self, sim: &Simulation) -> FrameReport {
        let ctx = &self.ctx;
        let b = &sim.bodies;
        let flow = |i: usize| b.species[i] != species::INTRUDER;
        let profiles = zone_profiles_of(sim, &ctx.zones, flow);
        let normalised = NormalisedProfiles::from(&profiles, ctx);
        let species_profiles: Vec<(String, NormalisedProfiles)> = ctx
            .species
            .iter()
            .map(|(id, name)| {
                let p = zone_profiles_of(sim, &ctx.zones, |i| b.species[i] == *id);
                (name.clone(), NormalisedProfiles::from(&p, ctx))
            })
            .collect();
        let energies = energies(sim, &ctx.zones, &profiles.mean_velocity);
        let total: usize = profiles.count.iter().sum();
        let mean_temperature = if total > 0 {
            profiles
                .temperature
                .iter()
                .zip(&profiles.count)
                .map(|(t, &c)| t * c as f64)
                .sum::<f64>()
                / total as f64
                / ctx.temperature_scale()
        } else {
            0.0
        };
        let walls = wall_stresses(sim);
        let ps = ctx.stress_scale();
        let walls_normalised: Vec<(f64, f64)> = walls
            .iter()
            .map(|w| (w.normal / ps, w.shear / ps))
            .collect();
        let centres = ctx.zones.centres();
        let sigma = ctx.diameter;
        let slip_lower = slip(
            &centres,
            &profiles.mean_velocity_x,
            0.0,
            ctx.lower_velocity,
            sigma,
            true,
        );
        let slip_upper = slip(
            &centres,
            &profiles.mean_velocity_x,
            ctx.gap,
            ctx.upper_velocity,
            sigma,
            false,
        );
        let bed_height = ctx.floor.then(|| bed_height(sim));
        let intruders: Vec<IntruderFrame> = sim
            .intruders
            .iter()
            .map(|&i| {
                let sample = sample_intruder(sim, i);
                let y_m = ctx.closest_approach(b.radius[i]);
                let y_star = (sample.position.y - y_m) / (ctx.gap - 2.0 * y_m);
                let u = ctx.velocity_scale;
                let fs = ctx.force_scale();
                IntruderFrame {
                    y_star,
                    v_over_u: [
                        sample.velocity.x / u,
                        sample.velocity.y / u,
                        sample.velocity.z / u,
                    ],
                    force_normalised: [
                        sample.net_force.x / fs,
                        sample.net_force.y / fs,
                        sample.net_force.z / fs,
                    ],
                    height_over_bed: bed_height.map(|h| sample.position.z / h),
                    sample,
                }
            })
            .collect();
        let vy: Vec<f64> = vy_of_x(sim, ctx.vy_strips)
            .iter()
            .map(|v| v / ctx.velocity_scale)
            .collect();

        // Accumulate intruder statistics, rise times and MSD.
        for (k, f) in intruders.iter().enumerate() {
            let strip = ctx.zones.index(f.sample.position.y);
            self.intruder_stats[k].add(sim.time, &f.sample, strip, 0.5 * ctx.gap);
            if let (Some(h), (_, rise @ None)) = (bed_height, &mut self.rise[k]) {
                let i = sim.intruders[k];
                if f.sample.position.z + b.radius[i] >= h {
                    *rise = Some(sim.time);
                }
            }
        }
        if sim.time + 1e-12 >= self.next_msd {
            self.next_msd += ctx.msd_interval;
            let l = sim.domain.lengths;
            let lengths = [l.x, l.y, l.z];
            for (id, acc) in &mut self.msd {
                let positions = (0..sim.n_dynamic())
                    .filter(|&i| b.species[i] == *id)
                    .map(|i| b.unwrapped_position(i, &lengths))
                    .collect();
                acc.add(positions);
            }
        }
        let report = FrameReport {
            step: sim.step,
            time: sim.time,
            profiles,
            normalised,
            species: species_profiles,
            energies,
            mean_temperature,
            walls,
            walls_normalised,
            slip_lower,
            slip_upper,
            intruders,
            vy_of_x: vy,
            bed_height,
        };
        if sim.time + 1e-12 >= self.ctx.average_from {
            let lt = &mut self.long_term;
            lt.frames += 1;
            lt.profiles.accumulate(&report.normalised);
            if lt.species.is_empty() {
                lt.species = vec![NormalisedProfiles::default(); report.species.len()];
            }
            for (acc, (_, p)) in lt.species.iter_mut().zip(&report.species) {
                acc.accumulate(p);
            }
            lt.slip_lower += report.slip_lower;
            lt.slip_upper += report.slip_upper;
            if lt.walls.is_empty() {
                lt.walls = vec![(0.0, 0.0); report.walls_normalised.len()];
            }
            for (a, w) in lt.walls.iter_mut().zip(&report.walls_normalised) {
                a.0 += w.0;
                a.1 += w.1;
            }
            if lt.vy_of_x.is_empty() {
                lt.vy_of_x = vec![0.0; report.vy_of_x.len()];
            }
            lt.vy_of_x
                .iter_mut()
                .zip(&report.vy_of_x)
                .for_each(|(a, v)| *a += v);
            lt.mean_temperature += report.mean_temperature;
        }
        report
    }

    /// Long-term mean profiles so far (None before `average_from`).
    pub fn long_term_profiles(&self) -> Option<NormalisedProfiles> {
        let n = self.long_term.frames;
        (n > 0).then(|| self.long_term.profiles.scaled(n as f64))
    }

    /// Long-term mean V_y(x) / U per strip (None before `average_from`).
    pub fn long_term_vy_of_x(&self) -> Option<Vec<f64>> {
        let n = self.long_term.frames;
        (n > 0).then(|| {
            self.long_term
                .vy_of_x
                .iter()
                .map(|v| v / n as f64)
                .collect()
        })
    }

    /// Long-term per-species profiles.
    pub fn long_term_species(&self) -> Vec<(String, NormalisedProfiles)> {
        let n = self.long_term.frames.max(1) as f64;
        self.ctx
            .species
            .iter()
            .zip(&self.long_term.species)
            .map(|((_, name), p)| (name.clone(), p.scaled(n)))
            .collect()
    }

    /// The end-of-run report.
    pub fn report(&self, scenario: &Scenario, sim: &Simulation) -> RunReport {
        let lt = &self.long_term;
        let n = lt.frames.max(1) as f64;
        let centres: Vec<f64> = self
            .ctx
            .zones
            .centres()
            .iter()
            .map(|y| y / self.ctx.gap)
            .collect();
        let intruders = self
            .intruder_stats
            .iter()
            .zip(&self.rise)
            .enumerate()
            .map(|(k, (st, rise))| {
                let ys: Vec<f64> = st.series.iter().map(|s| s[1]).collect();
                let vys: Vec<f64> = st.series.iter().map(|s| s[2]).collect();
                let fys: Vec<f64> = st.series.iter().map(|s| s[3]).collect();
                let nonzero: Vec<f64> = fys.iter().copied().filter(|f| *f != 0.0).collect();
                let i = sim.intruders[k];
                let y_m = self.ctx.closest_approach(sim.bodies.radius[i]);
                let y = sim.bodies.position[i].y;
                IntruderReport {
                    size_ratio: 2.0 * sim.bodies.radius[i] / self.ctx.diameter,
                    critical_time: st.critical_time,
                    final_y_star: (y - y_m) / (self.ctx.gap - 2.0 * y_m),
                    rms_y_over_d: rms_about_mean(&ys) / self.ctx.diameter,
                    rms_vy_over_u: rms(&vys).unwrap_or(0.0) / self.ctx.velocity_scale,
                    rms_fy_nonzero_normalised: rms(&nonzero).unwrap_or(0.0)
                        / self.ctx.force_scale(),
                    mean_contacts: st.series.iter().map(|s| s[4]).sum::<f64>()
                        / st.series.len().max(1) as f64,
                    collision_angle_histogram: st.angle_histogram.clone(),
                    contact_asymmetry: st.asymmetry(),
                    rise_time: rise.1,
                    rise_speed: rise
                        .1
                        .map(|t| (sim.bodies.position[i].z - rise.0) / t.max(1e-12)),
                }
            })
            .collect();
        RunReport {
            name: scenario.name.clone(),
            simulated_time: sim.time,
            steps: sim.step,
            average_from: self.ctx.average_from,
            frames_averaged: lt.frames,
            shear_rate: self.ctx.shear_rate,
            zone_centres_over_h: centres,
            long_term: self.long_term_profiles().unwrap_or_default(),
            long_term_species: self.long_term_species().into_iter().collect(),
            slip_lower: lt.slip_lower / n,
            slip_upper: lt.slip_upper / n,
            wall_normal_stress: lt.walls.iter().map(|w| w.0 / n).collect(),
            wall_shear_stress: lt.walls.iter().map(|w| w.1 / n).collect(),
            mean_temperature: lt.mean_temperature / n,
            vy_of_x: lt.vy_of_x.iter().map(|v| v / n).collect(),
            intruders,
            diffusion: self
                .msd
                .iter()
                .filter_map(|(id, acc)| {
                    acc.diffusion().map(|(d3, dy)| DiffusionReport {
                        species: species::name(*id).to_string(),
                        d_3d: d3,
                        d_y: dy,
                    })
                })
                .collect(),
        }
    }
}

/// RMS of the deviation from the mean.
fn rms_about_mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let m = v.iter().sum::<f64>() / v.len() as f64;
    (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
}

/// Bed height: 95th percentile of flow-sphere centre heights plus d/2 [m].
pub fn bed_height(sim: &Simulation) -> f64 {
    let b = &sim.bodies;
    let mut z: Vec<f64> = (0..b.n_dynamic)
        .filter(|&i| b.species[i] != species::INTRUDER)
        .map(|i| b.position[i].z)
        .collect();
    if z.is_empty() {
        return 0.0;
    }
    z.sort_by(f64::total_cmp);
    z[((z.len() as f64 * 0.95) as usize).min(z.len() - 1)] + 0.5 * sim.diameter
}

/// Per-intruder headline numbers.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct IntruderReport {
    pub size_ratio: f64,
    /// First crossing of the centre plane [s].
    pub critical_time: Option<f64>,
    pub final_y_star: f64,
    /// RMS of Y about its mean / d.
    pub rms_y_over_d: f64,
    /// RMS of V_y / U.
    pub rms_vy_over_u: f64,
    /// RMS of F_y over frames with a contact / (rho d^4 (U/H)^2).
    pub rms_fy_nonzero_normalised: f64,
    pub mean_contacts: f64,
    /// Cumulative collision-angle counts, 30 bins of 12 deg.
    pub collision_angle_histogram: Vec<f64>,
    /// Delta(k) per strip.
    pub contact_asymmetry: Vec<f64>,
    /// Annulus: time to reach the free surface [s].
    pub rise_time: Option<f64>,
    /// Annulus: mean rise speed up to the surface [m/s].
    pub rise_speed: Option<f64>,
}

/// Diffusion coefficients of one species [m^2/s].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DiffusionReport {
    pub species: String,
    pub d_3d: f64,
    pub d_y: f64,
}

/// End-of-run numbers written to `recordings/<name>.summary.toml`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunReport {
    pub name: String,
    pub simulated_time: f64,
    pub steps: u64,
    pub average_from: f64,
    pub frames_averaged: usize,
    pub shear_rate: f64,
    pub slip_lower: f64,
    pub slip_upper: f64,
    pub mean_temperature: f64,
    pub wall_normal_stress: Vec<f64>,
    pub wall_shear_stress: Vec<f64>,
    pub zone_centres_over_h: Vec<f64>,
    pub vy_of_x: Vec<f64>,
    pub long_term: NormalisedProfiles,
    pub long_term_species: Vec<(String, NormalisedProfiles)>,
    pub intruders: Vec<IntruderReport>,
    pub diffusion: Vec<DiffusionReport>,
}

impl RunReport {
    /// TOML text of the report.
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_else(|e| format!("# cannot serialise report: {e}\n"))
    }
}
