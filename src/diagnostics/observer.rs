//! The per-run diagnostics as a list of observers built from the family's
//! plan (as MercuryDPM builds CG objects in a cgHandler): after every step an
//! observer may count what frames would miss (collision events); each frame
//! every observer adds its part to the [`FrameReport`], from `run.average_from` on
//! adds it to its long-term averages, logs it, and at the end adds its
//! numbers to the [`RunReport`].

use super::context::DiagnosticsContext;
use super::energy::Energies;
use super::homogeneous_shear::{ShearCellFigures, ShearCellFrame, Tensor};
use super::intruder::{IntruderSample, IntruderStats};
use super::normalised::NormalisedProfiles;
use super::observers::AnyObserver;
use super::observers::coarse_grain::{CoarseGrain, CoarseGrainReport};
use super::plan::DiagnosticsPlan;
use super::plan::ObserverKind;
use super::profiles::ZoneProfiles;
use super::steady::{Detected, SteadyTracker};
use super::walls::WallStress;
use crate::config::Scenario;
use crate::engine::Simulation;
use crate::record::{RecordError, Recorder};
use serde::Serialize;
use std::borrow::Cow;

/// What logging a part of a frame returns.
pub type Logged = Result<(), RecordError>;

/// One diagnostic of a run (SPEC §5).
pub trait Observer {
    /// Counts what happens between frames, after every step (cheap and
    /// allocation-free in steady state; most observers do nothing).
    fn after_step(&mut self, _sim: &Simulation, _ctx: &DiagnosticsContext) {}
    /// Whether [`Self::after_step`] reads the step's contact records (the
    /// runner then writes them at every step, not only at frames).
    fn reads_contacts_every_step(&self) -> bool {
        false
    }
    /// Diagnoses the state at a frame into its part of `frame`.
    fn observe(&mut self, sim: &Simulation, ctx: &DiagnosticsContext, frame: &mut FrameReport);
    /// Adds the frame to the long-term averages (frames from `run.average_from` on).
    fn accumulate(&mut self, _frame: &FrameReport) {}
    /// Logs its part of the frame and its long-term averages so far.
    fn log(&self, frame: &FrameReport, ctx: &DiagnosticsContext, rec: &mut Recorder) -> Logged;
    /// Adds its end-of-run numbers.
    fn report(&self, sim: &Simulation, ctx: &DiagnosticsContext, report: &mut RunReport);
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

/// Everything diagnosed at one frame; each observer fills its part.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameReport {
    pub step: u64,
    pub time: f64,
    pub profiles: ZoneProfiles,
    pub normalised: NormalisedProfiles,
    /// Per-species normalised profiles (name, profiles).
    pub species: Vec<(String, NormalisedProfiles)>,
    /// Segregation index of a binary mixture (SPEC §7.4).
    pub segregation_index: Option<f64>,
    pub energies: Energies,
    /// Zone-mean temperature normalised by `d^2 gamma_dot^2` (number-weighted).
    pub mean_temperature: f64,
    /// Mean u_x / U of the lower and upper halves of the gap.
    pub half_gap_velocity: (f64, f64),
    pub walls: Vec<WallStress>,
    /// Wall stresses normalised by `rho d^2 gamma_dot^2`: (normal, shear) per wall.
    pub walls_normalised: Vec<(f64, f64)>,
    pub slip_lower: f64,
    pub slip_upper: f64,
    pub intruders: Vec<IntruderFrame>,
    /// V_y(x) / U strips.
    pub vy_of_x: Vec<f64>,
    /// Flow-sphere centres per Y* bin (`observers::layering`).
    pub centre_counts: Vec<f64>,
    /// Bed height (annulus): 95th percentile of flow-sphere heights plus d/2 [m].
    pub bed_height: Option<f64>,
    /// A steady state detected (or moved) at this frame.
    pub steady_state: Option<Detected>,
    /// Homogeneous shear cell: the frame's sums and the free-sphere count.
    pub uniform_shear: Option<(ShearCellFrame, usize)>,
}

/// Stateful diagnostics of a run: the context and the plan's observers.
/// Serialisable for checkpoints.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Diagnostics {
    pub ctx: DiagnosticsContext,
    pub observers: Vec<AnyObserver>,
    /// With `run.average_from = "steady"`: the detection series and snapshots.
    pub steady: Option<SteadyTracker>,
    /// Whether the wall slips are among the detection series.
    slip: bool,
}

impl Diagnostics {
    /// The observers of `plan` for the run of `sim`.
    pub fn new(ctx: DiagnosticsContext, plan: &DiagnosticsPlan, sim: &Simulation) -> Self {
        let observers = plan
            .observers
            .iter()
            .map(|&kind| AnyObserver::new(kind, &ctx, sim))
            .collect();
        Self {
            steady: ctx.steady.then(SteadyTracker::new),
            slip: plan.has(ObserverKind::Walls { slip: true }),
            ctx,
            observers,
        }
    }

    /// Whether an observer reads the contact records after every step.
    pub fn reads_contacts_every_step(&self) -> bool {
        self.observers.iter().any(|o| o.reads_contacts_every_step())
    }

    /// Lets every observer count the step just taken (call after every step).
    pub fn after_step(&mut self, sim: &Simulation) {
        for o in &mut self.observers {
            o.after_step(sim, &self.ctx);
        }
    }

    /// With `[coarse_grain]` in `scenario`: adds its observer (last, after the plan's).
    pub fn with_coarse_grain(
        mut self,
        scenario: &Scenario,
        derived: &crate::config::Derived,
    ) -> Self {
        if let Some(cg) = &scenario.coarse_grain {
            let o = CoarseGrain::new(cg, scenario, derived);
            self.observers.push(AnyObserver::CoarseGrain(o));
        }
        self
    }

    /// The coarse-grained observers (one with `[coarse_grain]`; tests may add more).
    pub fn coarse_grain(&self) -> impl Iterator<Item = &CoarseGrain> {
        self.observers.iter().filter_map(|o| match o {
            AnyObserver::CoarseGrain(cg) => Some(cg),
            _ => None,
        })
    }

    /// Diagnoses the current state (call after a step, at frame cadence).
    pub fn observe(&mut self, sim: &Simulation) -> FrameReport {
        let mut frame = FrameReport {
            step: sim.step,
            time: sim.time,
            ..Default::default()
        };
        for o in &mut self.observers {
            o.observe(sim, &self.ctx, &mut frame);
        }
        if sim.time + 1e-12 >= self.ctx.average_from {
            if let Some(tracker) = &mut self.steady {
                tracker.before_accumulate(sim.time, &self.observers);
            }
            for o in &mut self.observers {
                o.accumulate(&frame);
            }
        }
        if let Some(tracker) = &mut self.steady {
            frame.steady_state = tracker.after_frame(&frame, self.slip).cloned();
        }
        frame
    }

    /// The observers as reported: with `"steady"`, their long-term averages
    /// from the detected steady state (none before it).
    fn effective(&self, tracker: Option<&SteadyTracker>) -> Vec<Cow<'_, AnyObserver>> {
        match tracker {
            Some(t) => t.from_steady(&self.observers),
            None => self.observers.iter().map(Cow::Borrowed).collect(),
        }
    }

    /// Logs every observer's part of `frame`, and the steady-state marker.
    pub fn log(&self, frame: &FrameReport, rec: &mut Recorder) -> Result<(), RecordError> {
        for o in self.effective(self.steady.as_ref()) {
            o.log(frame, &self.ctx, rec)?;
        }
        let Some(tracker) = &self.steady else {
            return Ok(());
        };
        let reached = tracker.detected.as_ref().map_or(0.0, |d| d.time);
        rec.log_scalar(
            crate::record::layout::scalar::STEADY_STATE_TIME.path,
            reached,
        )?;
        match &frame.steady_state {
            Some(d) => rec.log_text("INFO", &steady_message(d)),
            None => Ok(()),
        }
    }

    /// The intruder statistics, when the plan observes intruders.
    pub fn intruder_stats(&self) -> &[IntruderStats] {
        self.observers
            .iter()
            .find_map(AnyObserver::intruder_stats)
            .unwrap_or(&[])
    }

    /// When the first intruder reached the free surface, when the plan
    /// observes the bed.
    pub fn first_rise_time(&self) -> Option<f64> {
        self.observers.iter().find_map(|o| match o {
            AnyObserver::Bed(bed) => bed.rise_time(0),
            _ => None,
        })
    }

    /// The end-of-run report; with `"steady"`, the steady state detected on
    /// the whole record and the averages from it.
    pub fn report(&self, scenario: &Scenario, sim: &Simulation) -> RunReport {
        let tracker = self.steady.clone().map(|mut t| {
            t.detect();
            t
        });
        self.report_with(scenario, sim, tracker.as_ref())
    }

    /// The report with the steady state of `tracker` (`None`: fixed start).
    pub fn report_with(
        &self,
        scenario: &Scenario,
        sim: &Simulation,
        tracker: Option<&SteadyTracker>,
    ) -> RunReport {
        let detected = tracker.as_ref().and_then(|t| t.detected.clone());
        let mut report = RunReport {
            name: scenario.name.clone(),
            simulated_time: sim.time,
            steps: sim.step,
            average_from: detected
                .as_ref()
                .map_or(self.ctx.average_from, |d| d.average_from),
            steady_state: tracker.map(|t| SteadyStateReport {
                reached: detected.is_some(),
                series_times: t
                    .per_series
                    .iter()
                    .filter_map(|(n, time)| Some((n.clone(), (*time)?)))
                    .collect(),
                not_reached: t
                    .per_series
                    .iter()
                    .filter(|(_, time)| time.is_none())
                    .map(|(n, _)| n.clone())
                    .collect(),
                time: detected.as_ref().map(|d| d.time),
                set_by: detected.as_ref().map(|d| d.set_by.clone()),
                rule: "MSER-5 (White 1997) on kinetic energy and, where the run has them, the shear cell temperature, wall slips and wall shear stresses"
                    .into(),
            }),
            shear_rate: self.ctx.shear_rate,
            ..Default::default()
        };
        for o in self.effective(tracker) {
            o.report(sim, &self.ctx, &mut report);
        }
        report
    }
}

/// The `/log` line of a steady-state detection.
pub fn steady_message(d: &Detected) -> String {
    format!(
        "steady state from t = {:.2} s (MSER-5, set by {}); long-term averages from t = {:.2} s",
        d.time, d.set_by, d.average_from
    )
}

/// The steady state of a run with `run.average_from = "steady"`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SteadyStateReport {
    /// Whether the run reached it; if not, no long-term average is steady and none is given.
    pub reached: bool,
    /// Detected steady-state (truncation) time [s].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time: Option<f64>,
    /// The series whose transient lasted longest.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub set_by: Option<String>,
    pub rule: String,
    /// The series that have not reached steady state.
    pub not_reached: Vec<String>,
    /// Truncation time of each series that has [s].
    pub series_times: std::collections::BTreeMap<String, f64>,
}

/// Per-intruder headline numbers.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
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
    /// Fractions of those angles in the quadrants I..IV (SPEC §7.2: II, IV).
    pub collision_quadrants: [f64; 4],
    /// Frames per bin of Y*, 100 bins over [0, 1] (SPEC §6).
    pub y_star_histogram: Vec<f64>,
    /// Layer peaks of that histogram (prominence >= 20 % of its highest
    /// smoothed bin, `analysis::peaks`), and their mean spacing / d.
    pub layer_peaks: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub layer_spacing_d: Option<f64>,
    /// Upper/lower contacts per strip sampled at frames: T = contacts per
    /// frame spent in the strip.
    pub contacts_per_frame: StripAsymmetry,
    /// Upper/lower collision events (first touches) per strip, counted at
    /// every step: T = events per second spent in the strip.
    pub events_per_second: StripAsymmetry,
    /// Annulus: time to reach the free surface [s].
    pub rise_time: Option<f64>,
    /// Annulus: mean rise speed up to the surface [m/s].
    pub rise_speed: Option<f64>,
}

/// Long-term layering of the flow spheres across the gap (SPEC §7.2).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct LayeringReport {
    pub frames: usize,
    /// Fraction of the centres per Y* bin, 100 bins over [0, 1] (Y* of a unit sphere).
    pub centre_histogram: Vec<f64>,
    /// Layer peaks of that histogram (as the intruder's) and their mean spacing / d.
    pub layer_peaks: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub layer_spacing_d: Option<f64>,
}

/// Long-term bulk figures of a homogeneous shear cell.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct UniformShearReport {
    pub frames: usize,
    /// Normalised by `d`, `gamma_dot` and `rho_p`.
    pub mean: ShearCellFigures,
    /// Collisions begun over the averaged frames.
    pub collisions: u64,
    /// `P / (rho_p d^2 gamma_dot^2)`, and its kinetic and contact parts.
    pub stress_star: Tensor,
    pub kinetic_stress_star: Tensor,
    pub contact_stress_star: Tensor,
}

/// The intruder's upper and lower contact counts per strip k across the
/// gap by one definition, `T_up(k)`, `T_low(k)`, and
/// `Delta(k) = 2 (T_up - T_low) / (T_up + T_low)` (0 where both are 0).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct StripAsymmetry {
    pub upper: Vec<f64>,
    pub lower: Vec<f64>,
    pub asymmetry: Vec<f64>,
    /// What T is per, in each strip: frames sampled there (contacts per
    /// frame), or seconds spent there (events per second).
    pub exposure: Vec<f64>,
}

impl StripAsymmetry {
    /// From `T_up`, `T_low` and the exposure of each strip.
    pub fn new(upper: Vec<f64>, lower: Vec<f64>, exposure: Vec<f64>) -> Self {
        Self {
            asymmetry: super::intruder::asymmetry(&upper, &lower),
            upper,
            lower,
            exposure,
        }
    }

    /// `(k, Delta(k))` of the strips the intruder was in with a count on either half.
    pub fn measured(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        (0..self.asymmetry.len())
            .filter(|&k| self.exposure[k] > 0.0 && self.upper[k] + self.lower[k] > 0.0)
            .map(|k| (k, self.asymmetry[k]))
    }
}

/// Diffusion coefficients of one species [m^2/s].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DiffusionReport {
    pub species: String,
    /// From the long-lag slopes (second half of the lags) [m^2/s].
    pub d_3d: f64,
    pub d_y: f64,
    /// From the slopes over the short lags `msd::SHORT_LAGS_S` [m^2/s].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub d_3d_short: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub d_y_short: Option<f64>,
    /// Lag step [s] and `<dY^2>` [m^2] at lags 1, 2, ... of it.
    pub lag_interval_s: f64,
    pub msd_y: Vec<f64>,
}

/// End-of-run numbers written to `recordings/<name>.summary.toml`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct RunReport {
    pub name: String,
    pub simulated_time: f64,
    pub steps: u64,
    /// Why the run stopped before `run.duration` (`run.stop_when`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stop_reason: Option<String>,
    /// Start of the long-term averages [s].
    pub average_from: f64,
    pub frames_averaged: usize,
    pub shear_rate: f64,
    pub slip_lower: f64,
    pub slip_upper: f64,
    pub mean_temperature: f64,
    /// Binary mixture: long-term mean segregation index.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub segregation_index: Option<f64>,
    /// Binary mixture: first time the 1 s running mean of the index reaches
    /// 90 % of that long-term mean [s].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub segregation_time_90: Option<f64>,
    /// Binary mixture: the index averaged over each second of the run,
    /// `[0, 1)`, `[1, 2)` ... s (empty otherwise).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub segregation_index_per_second: Vec<f64>,
    /// Binary mixture: the large species' share of the solids volume,
    /// long-term, in the two wall zones and in the two centre zones.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub large_share_wall_centre: Option<[f64; 2]>,
    /// Annulus: long-term mean bed height [m].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bed_height: Option<f64>,
    /// Annulus: long-term mean v_z / U in the bed next to the moving wall.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub yz_vz_inner_over_u: Option<f64>,
    pub wall_normal_stress: Vec<f64>,
    pub wall_shear_stress: Vec<f64>,
    pub zone_centres_over_h: Vec<f64>,
    pub vy_of_x: Vec<f64>,
    /// With `run.average_from = "steady"`: the detected steady state.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub steady_state: Option<SteadyStateReport>,
    pub long_term: NormalisedProfiles,
    /// `T / (d gamma_dot)^2` per zone about the long-term zone mean (LAMMPS
    /// `ave/chunk` over time); `long_term.temperature` is about each frame's.
    pub temperature_about_long_term_mean: Vec<f64>,
    pub long_term_species: Vec<(String, NormalisedProfiles)>,
    pub intruders: Vec<IntruderReport>,
    pub diffusion: Vec<DiffusionReport>,
    /// Homogeneous shear cell: the long-term bulk figures.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub uniform_shear: Option<UniformShearReport>,
    /// Couette cell: the layering of the flow spheres across the gap.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub layering: Option<LayeringReport>,
    /// With `[coarse_grain]`: the long-term coarse-grained fields.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coarse_grain: Option<CoarseGrainReport>,
}

impl RunReport {
    /// TOML text of the report.
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_else(|e| format!("# cannot serialise report: {e}\n"))
    }
}
