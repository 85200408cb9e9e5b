//! Scenario families (SPEC §1, §7), the driver layer: as a MercuryDPM
//! driver owns its case, a family owns what its scenarios require of the
//! common schema, how its cell is built, its scales, the diagnostics it
//! records, its stop conditions and its summary metrics. One file each;
//! [`family`] is the only place that matches on [`ScenarioKind`].

pub mod annulus;
pub mod binary;
pub mod couette;
pub mod periodic_box;
pub mod setup;
pub mod size_guard;
pub mod spin_up;
pub mod uniform_shear;

pub use setup::{Setup, SetupError};

use crate::config::{ConfigError, Derived, Scenario, ScenarioKind, StopWhen};
use crate::diagnostics::intruder::quadrants_ii_iv;
use crate::diagnostics::{Diagnostics, DiagnosticsPlan, RunReport, Scales};
use crate::engine::Simulation;

/// One scenario family.
pub trait ScenarioFamily: Sync {
    /// Checks what the family requires of the common schema.
    fn check(&self, s: &Scenario) -> Result<(), ConfigError>;

    /// Builds and packs the cell from the setup steps of [`setup`].
    fn build(&self, s: &Scenario) -> Result<Setup, SetupError>;

    /// Velocity, shear-rate and gap scales of the normalisations (SPEC §5).
    fn scales(&self, s: &Scenario, d: &Derived) -> Scales;

    /// The diagnostics the family records.
    fn plan(&self) -> DiagnosticsPlan;

    /// Whether the family shears its cell through Lees–Edwards images (the
    /// only families that take a `[lees_edwards]` table).
    fn slides_images(&self) -> bool {
        false
    }

    /// The stop conditions (`run.stop_when`) the family supports.
    fn stop_conditions(&self) -> &'static [StopWhen] {
        &[StopWhen::Duration]
    }

    /// Called before every step.
    fn before_step(&self, _sim: &mut Simulation) {}

    /// Called after every step.
    fn after_step(&self, _sim: &mut Simulation) {}

    /// Why the run stops now, if `run.stop_when` has happened.
    fn stop_reason(&self, s: &Scenario, diagnostics: &Diagnostics) -> Option<String> {
        stop_reason(s.run.stop_when, diagnostics)
    }

    /// Names of the metrics the family reports beyond [`common_metrics`].
    fn metric_names(&self) -> &'static [&'static str] {
        &[]
    }

    /// Named summary metrics of a finished run (keys as in `summary.toml`),
    /// for studies.
    fn metrics(&self, report: &RunReport) -> Vec<(String, f64)> {
        common_metrics(report)
    }
}

/// The family of `kind`.
pub fn family(kind: ScenarioKind) -> &'static dyn ScenarioFamily {
    match kind {
        ScenarioKind::Couette => &couette::Couette,
        ScenarioKind::Binary => &binary::Binary,
        ScenarioKind::Annulus => &annulus::Annulus,
        ScenarioKind::Box => &periodic_box::PeriodicBox,
        ScenarioKind::UniformShear => &uniform_shear::UniformShear,
    }
}

/// Metric names some family reports beyond [`common_metrics`].
pub fn family_metric_names() -> impl Iterator<Item = &'static str> {
    ScenarioKind::ALL
        .into_iter()
        .flat_map(|k| family(k).metric_names().iter().copied())
}

/// Checks the family-specific requirements of a scenario, and that its
/// family supports `run.stop_when`.
pub fn check(s: &Scenario) -> Result<(), ConfigError> {
    let f = family(s.kind);
    require(
        s.lees_edwards.is_none() || f.slides_images(),
        "lees_edwards",
        format!("{:?}", s.lees_edwards),
        &format!(
            "a [lees_edwards] table needs kind = \"uniform_shear\" (this is kind = {:?})",
            s.kind
        ),
    )?;
    f.check(s)?;
    let allowed = f.stop_conditions();
    let name = |w: &StopWhen| format!("\"{}\"", w.key());
    require(
        allowed.contains(&s.run.stop_when),
        "run.stop_when",
        name(&s.run.stop_when),
        &format!(
            "this family (kind = {:?}) supports {}",
            s.kind,
            allowed.iter().map(name).collect::<Vec<_>>().join(", ")
        ),
    )?;
    require(
        s.run.stop_when.is_duration() || !s.intruder.is_empty(),
        "run.stop_when",
        name(&s.run.stop_when),
        "needs an [[intruder]]",
    )
}

/// Builds and packs a scenario with its family, at t = 0.
pub fn build(s: &Scenario) -> Result<Setup, SetupError> {
    family(s.kind).build(s)
}

/// The stop reason of `when` from the diagnostics so far.
pub fn stop_reason(when: StopWhen, diagnostics: &Diagnostics) -> Option<String> {
    match when {
        StopWhen::Duration => None,
        StopWhen::IntruderCrossesCentre => diagnostics
            .intruder_stats()
            .first()
            .and_then(|st| st.critical_time)
            .map(|t| format!("intruder 0 crossed the centre plane at t = {t:.4} s (T_c)")),
        StopWhen::IntruderReachesSurface => diagnostics
            .first_rise_time()
            .map(|t| format!("intruder 0 reached the free surface at t = {t:.4} s")),
    }
}

/// The metrics every family reports: slips, mean temperature, the layer
/// peaks of the flow spheres' Y* histogram and their spacing / d, and per
/// intruder `intruder.<k>.critical_time`, rise time and speed, RMS figures,
/// the fraction of collision angles in quadrants II and IV, the layer
/// peaks of the Y* histogram and their spacing / d, and, per
/// strip s it was in, the contact asymmetry `intruder.<k>.asymmetry.<s>`
/// (contacts per frame) and `intruder.<k>.asymmetry_events.<s>` (events).
pub fn common_metrics(r: &RunReport) -> Vec<(String, f64)> {
    let mut m = vec![("simulated_time".to_string(), r.simulated_time)];
    // Long-term means exist only over averaged frames: a run whose steady
    // state never came reports none (not the zeros of an empty average).
    if r.frames_averaged > 0 {
        m.extend([
            ("slip_lower".to_string(), r.slip_lower),
            ("slip_upper".into(), r.slip_upper),
            ("mean_temperature".into(), r.mean_temperature),
        ]);
    }
    if let Some(l) = &r.layering {
        m.push(("centre_layer_peaks".into(), l.layer_peaks as f64));
        if let Some(s) = l.layer_spacing_d {
            m.push(("centre_layer_spacing_d".into(), s));
        }
    }
    for (k, i) in r.intruders.iter().enumerate() {
        let key = |q: &str| format!("intruder.{k}.{q}");
        m.push((key("final_y_star"), i.final_y_star));
        m.push((key("rms_vy_over_u"), i.rms_vy_over_u));
        m.push((
            key("rms_fy_nonzero_normalised"),
            i.rms_fy_nonzero_normalised,
        ));
        if let Some(t) = i.critical_time {
            m.push((key("crossing_time"), t));
        }
        if let Some(t) = i.rise_time {
            m.push((key("rise_time"), t));
        }
        if let Some(v) = i.rise_speed {
            m.push((key("rise_speed"), v));
        }
        if let Some(share) = quadrants_ii_iv(&i.collision_angle_histogram) {
            m.push((key("quadrants_ii_iv"), share));
        }
        m.push((key("layer_peaks"), i.layer_peaks as f64));
        if let Some(s) = i.layer_spacing_d {
            m.push((key("layer_spacing_d"), s));
        }
        for (name, strips) in [
            ("asymmetry", &i.contacts_per_frame),
            ("asymmetry_events", &i.events_per_second),
        ] {
            m.extend(
                strips
                    .measured()
                    .map(|(s, delta)| (key(&format!("{name}.{s}")), delta)),
            );
        }
    }
    m
}

/// The scales of a cell sheared between two bumpy walls: U the faster wall
/// speed, `gamma_dot = |U_upper - U_lower| / H`, H the gap.
pub fn wall_scales(s: &Scenario, d: &Derived) -> Scales {
    let v_wall = (s.walls.upper_velocity - s.walls.lower_velocity).abs();
    Scales {
        velocity: s
            .walls
            .lower_velocity
            .abs()
            .max(s.walls.upper_velocity.abs()),
        shear_rate: v_wall / d.lengths[1],
        gap: d.lengths[1],
    }
}

pub(crate) fn require(
    ok: bool,
    key: &str,
    value: impl std::fmt::Display,
    allowed: &str,
) -> Result<(), ConfigError> {
    if ok {
        Ok(())
    } else {
        Err(ConfigError::invalid(key, value, allowed))
    }
}

#[cfg(test)]
mod tests {
    use super::common_metrics;
    use crate::diagnostics::observer::RunReport;

    #[test]
    fn a_run_without_averaged_frames_reports_no_long_term_means() {
        let names = |r: &RunReport| -> Vec<String> {
            common_metrics(r).into_iter().map(|(k, _)| k).collect()
        };
        let mut r = RunReport {
            slip_lower: 0.0,
            ..RunReport::default()
        };
        assert_eq!(names(&r), ["simulated_time"]);
        r.frames_averaged = 10;
        r.slip_lower = 0.35;
        assert_eq!(
            names(&r),
            [
                "simulated_time",
                "slip_lower",
                "slip_upper",
                "mean_temperature"
            ]
        );
        assert_eq!(common_metrics(&r)[1].1, 0.35);
    }
}
