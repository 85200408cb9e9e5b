//! The study file (`studies/*.toml`): base scenario, axes, replicas, metrics.

use super::StudyError;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// A study as written in its TOML file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudySpec {
    /// Output folder name (default: the study file's stem).
    #[serde(default)]
    pub name: Option<String>,
    /// Base scenario file, relative to the working directory.
    pub scenario: PathBuf,
    /// The axes of the sweep (none: one point).
    #[serde(default)]
    pub axis: Vec<Axis>,
    /// How axes combine into points.
    #[serde(default)]
    pub combine: Combine,
    /// Runs per point, with seeds `seed0 + k`.
    #[serde(default = "one")]
    pub replicas: u64,
    /// First seed (default: the base scenario's `seed`).
    #[serde(default)]
    pub seed0: Option<u64>,
    /// Simulated seconds per run (default: the scenario's `run.duration`).
    #[serde(default)]
    pub duration: Option<f64>,
    /// Overrides applied to every run, as for `--set`.
    #[serde(default)]
    pub set: Vec<String>,
    /// Which runs keep their `.rrd` recording.
    #[serde(default)]
    pub keep_recording: KeepRecording,
    /// Checkpoint every S simulated seconds (an interrupted run always writes one).
    #[serde(default)]
    pub checkpoint_every: Option<f64>,
    /// Metric names to collect (see `granular::scenarios::ScenarioFamily::metrics`).
    #[serde(default)]
    pub metrics: Vec<String>,
    /// Start every run from this spun-up state (`granular run --from`), the
    /// intruders inserted at seed-drawn x, z; default: a fresh packing per
    /// run, as the source did.
    #[serde(default)]
    pub start_from: Option<PathBuf>,
    /// Fits made by `collect` (`fits.csv`).
    #[serde(default)]
    pub fit: Vec<super::fit::FitSpec>,
    /// Arrays of the run summaries (`summary.<path>`, e.g.
    /// `summary.long_term.velocity`) that `collect` draws per point, each
    /// entry a mean ± s.e. over the replicas against `(k + 1/2) / n`.
    #[serde(default)]
    pub profiles: Vec<String>,
    /// Abscissae of `profiles` entries not indexed by `(k + 1/2) / n`, by
    /// entry (e.g. an MSD against its lag).
    #[serde(default)]
    pub profile_x: std::collections::BTreeMap<String, ProfileAxis>,
    /// Event times censored at the run's end, as `metric = "end metric"`
    /// (e.g. `"intruder.0.crossing_time" = "simulated_time"`). Each adds
    /// two metrics: `<metric>.restricted`, the event time or, for a run
    /// that ended without the event, its end (the mean of min(T, end): the
    /// restricted mean, a lower bound of the mean of T); and
    /// `<metric>.occurred`, 1 or 0 (its mean: the fraction of runs with
    /// the event).
    #[serde(default)]
    pub event_time: std::collections::BTreeMap<String, String>,
}

/// The metrics an `event_time` entry adds, by position in `metrics`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EventMetric {
    /// The event time (blank without the event).
    pub time: usize,
    /// The run's end time.
    pub end: usize,
    /// `<time>.restricted`.
    pub restricted: usize,
    /// `<time>.occurred`.
    pub occurred: usize,
}

/// Suffixes of the metrics an `event_time` entry adds.
const EVENT_SUFFIXES: [&str; 2] = [".restricted", ".occurred"];

/// The abscissa of a profile's element k: `(k + first) * step`, `step` a
/// scalar of each run's summary (`summary.<path>`), e.g. an MSD's lag
/// interval with `first = 1` (its element k is the lag `(k + 1) * interval`).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProfileAxis {
    /// Summary scalar giving the spacing of the elements, `summary.<path>`.
    pub step: String,
    /// Abscissa of element 0 in steps.
    #[serde(default)]
    pub first: f64,
    /// Axis label of the figure, with its unit.
    pub label: String,
}

/// One axis: a key (or keys changing together) and its values.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// A `--set` key path, e.g. `intruder.0.size_ratio`.
    #[serde(default)]
    pub key: Option<String>,
    /// Keys that change together; each value is then a list, one entry per key.
    #[serde(default)]
    pub keys: Option<Vec<String>>,
    pub values: Vec<toml::Value>,
    /// The key of a group that the figures plot (default: the first of `keys`).
    #[serde(default)]
    pub plot: Option<String>,
}

#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Combine {
    /// Every combination; the first axis varies slowest.
    #[default]
    Product,
    /// The k-th value of every axis together (equal lengths).
    Zip,
}

#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum KeepRecording {
    #[default]
    None,
    All,
    /// The first replica of each point.
    First,
}

impl KeepRecording {
    /// Whether the run of replica `replica` keeps its recording.
    pub fn keeps(self, replica: usize) -> bool {
        match self {
            Self::None => false,
            Self::All => true,
            Self::First => replica == 0,
        }
    }
}

/// Metric names every family may report.
const COMMON_METRICS: &[&str] = &[
    "simulated_time",
    "slip_lower",
    "slip_upper",
    "mean_temperature",
    "segregation_index",
    "segregation_time_90",
    "large_fraction_centre",
    "large_fraction_wall",
    "bed_height",
    "intruders_surfaced",
    "yz_vz_inner_over_u",
    "centre_layer_peaks",
    "centre_layer_spacing_d",
];

/// Per-intruder metric names, as `intruder.<k>.<name>`.
const INTRUDER_METRICS: &[&str] = &[
    "final_y_star",
    "rms_vy_over_u",
    "rms_fy_nonzero_normalised",
    "crossing_time",
    "rise_time",
    "rise_speed",
    "quadrants_ii_iv",
    "layer_peaks",
    "layer_spacing_d",
];

/// Per-intruder, per-strip metric names, as `intruder.<k>.<name>.<strip>`:
/// Delta of the contacts per frame and of the collision events.
const INTRUDER_STRIP_METRICS: &[&str] = &["asymmetry", "asymmetry_events"];

/// Whether `q` (after `intruder.<k>.`) names a per-intruder metric.
fn is_intruder_metric(q: &str) -> bool {
    INTRUDER_METRICS.contains(&q)
        || q.rsplit_once('.').is_some_and(|(name, strip)| {
            INTRUDER_STRIP_METRICS.contains(&name) && strip.parse::<usize>().is_ok()
        })
}

fn one() -> u64 {
    1
}

impl StudySpec {
    /// Reads and checks a study file.
    pub fn load(path: &Path) -> Result<Self, StudyError> {
        let text = super::read_file(path)?;
        let mut spec: Self = toml::from_str(&text).map_err(|e| StudyError::Parse {
            path: path.to_owned(),
            message: e.to_string(),
        })?;
        spec.add_event_metrics()?;
        spec.validate()?;
        Ok(spec)
    }

    /// Checks the `event_time` entries and appends the metrics they add.
    fn add_event_metrics(&mut self) -> Result<(), StudyError> {
        for (time, end) in &self.event_time {
            for name in [time, end] {
                if !self.metrics.contains(name) {
                    let key = format!("event_time.\"{time}\"");
                    let allowed = format!("metrics of the study {:?}", self.metrics);
                    return Err(StudyError::invalid(&key, format!("{name:?}"), &allowed));
                }
            }
        }
        let added: Vec<String> = self
            .event_time
            .keys()
            .flat_map(|m| EVENT_SUFFIXES.map(|s| format!("{m}{s}")))
            .filter(|m| !self.metrics.contains(m))
            .collect();
        self.metrics.extend(added);
        Ok(())
    }

    /// The positions of each `event_time` entry's metrics.
    pub fn event_metrics(&self) -> Vec<EventMetric> {
        let index = |name: &str| self.metrics.iter().position(|m| m == name);
        self.event_time
            .iter()
            .filter_map(|(time, end)| {
                Some(EventMetric {
                    time: index(time)?,
                    end: index(end)?,
                    restricted: index(&format!("{time}{}", EVENT_SUFFIXES[0]))?,
                    occurred: index(&format!("{time}{}", EVENT_SUFFIXES[1]))?,
                })
            })
            .collect()
    }

    /// Whether `name` is a metric that an `event_time` entry adds.
    fn is_event_metric(&self, name: &str) -> bool {
        EVENT_SUFFIXES.iter().any(|s| {
            name.strip_suffix(s)
                .is_some_and(|m| self.event_time.contains_key(m))
        })
    }

    /// The study's name: `name`, else the file stem.
    pub fn name_or(&self, path: &Path) -> String {
        self.name.clone().unwrap_or_else(|| {
            path.file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "study".into())
        })
    }

    fn validate(&self) -> Result<(), StudyError> {
        if self.replicas == 0 {
            return Err(StudyError::invalid("replicas", 0, "at least 1"));
        }
        if let Some(d) = self.duration.filter(|d| !(d.is_finite() && *d > 0.0)) {
            return Err(StudyError::invalid(
                "duration",
                d,
                "a positive number of seconds",
            ));
        }
        if let Some(e) = self
            .checkpoint_every
            .filter(|e| !(e.is_finite() && *e > 0.0))
        {
            let allowed = "a positive number of seconds";
            return Err(StudyError::invalid("checkpoint_every", e, allowed));
        }
        for (k, axis) in self.axis.iter().enumerate() {
            axis.validate(k)?;
        }
        if self.combine == Combine::Zip {
            self.check_zip_lengths()?;
        }
        for m in self.metrics.iter().filter(|m| !self.is_event_metric(m)) {
            check_metric(m)?;
        }
        for (k, p) in self.profiles.iter().enumerate() {
            if p.strip_prefix("summary.").is_none_or(str::is_empty) {
                let allowed = "an array of the run summary, as summary.<path> (e.g. summary.long_term.velocity)";
                return Err(StudyError::invalid(&format!("profiles[{k}]"), p, allowed));
            }
        }
        for (path, axis) in &self.profile_x {
            if !self.profiles.contains(path) {
                let allowed = "an entry of profiles";
                return Err(StudyError::invalid("profile_x", path, allowed));
            }
            if axis.step.strip_prefix("summary.").is_none_or(str::is_empty) {
                let key = format!("profile_x.\"{path}\".step");
                let allowed = "a scalar of the run summary, as summary.<path>";
                return Err(StudyError::invalid(&key, &axis.step, allowed));
            }
        }
        self.validate_fits()
    }

    /// A fit names a collected metric and axis keys of the study.
    fn validate_fits(&self) -> Result<(), StudyError> {
        let keys: Vec<String> = self
            .axis
            .iter()
            .flat_map(|a| a.key.iter().chain(a.keys.iter().flatten()).cloned())
            .collect();
        for (k, f) in self.fit.iter().enumerate() {
            if !self.metrics.contains(&f.metric) {
                let allowed = format!("one of the study's metrics {:?}", self.metrics);
                return Err(StudyError::invalid(
                    &format!("fit[{k}].metric"),
                    &f.metric,
                    &allowed,
                ));
            }
            for (field, key) in [("x", Some(&f.x)), ("by", f.by.as_ref())] {
                if let Some(key) = key.filter(|key| !keys.contains(key)) {
                    let allowed = format!("an axis key of the study {keys:?}");
                    return Err(StudyError::invalid(
                        &format!("fit[{k}].{field}"),
                        key,
                        &allowed,
                    ));
                }
            }
        }
        Ok(())
    }

    fn check_zip_lengths(&self) -> Result<(), StudyError> {
        let Some(first) = self.axis.first() else {
            return Ok(());
        };
        match self
            .axis
            .iter()
            .position(|a| a.values.len() != first.values.len())
        {
            Some(k) => Err(StudyError::invalid(
                &format!("axis[{k}].values"),
                format!("{} values", self.axis[k].values.len()),
                &format!(
                    "combine = \"zip\" needs every axis to have as many values as axis[0] ({})",
                    first.values.len()
                ),
            )),
            None => Ok(()),
        }
    }
}

impl Axis {
    /// The keys this axis sets, in order.
    pub fn key_list(&self) -> Vec<String> {
        match (&self.key, &self.keys) {
            (Some(k), _) => vec![set_key(k)],
            (None, Some(ks)) => ks.iter().map(|k| set_key(k)).collect(),
            (None, None) => Vec::new(),
        }
    }

    /// The key the figures take this axis's values from: `plot`, else the first key.
    pub fn plot_key(&self) -> String {
        self.plot
            .as_deref()
            .map(set_key)
            .unwrap_or_else(|| self.key_list()[0].clone())
    }

    /// The `(key, value)` pairs of value `i`.
    pub fn assignments(&self, i: usize) -> Vec<(String, toml::Value)> {
        let keys = self.key_list();
        match (&self.keys, &self.values[i]) {
            (Some(_), toml::Value::Array(vs)) => keys.into_iter().zip(vs.iter().cloned()).collect(),
            (_, v) => vec![(keys[0].clone(), v.clone())],
        }
    }

    fn validate(&self, k: usize) -> Result<(), StudyError> {
        let name = |f: &str| format!("axis[{k}].{f}");
        match (&self.key, &self.keys) {
            (Some(_), Some(_)) | (None, None) => {
                return Err(StudyError::invalid(
                    &name("key"),
                    "key and keys",
                    "exactly one of key = \"a.b\" or keys = [\"a.b\", ...]",
                ));
            }
            (None, Some(ks)) if ks.is_empty() => {
                return Err(StudyError::invalid(&name("keys"), "[]", "at least one key"));
            }
            _ => {}
        }
        if let Some(p) = &self.plot
            && !self.key_list().contains(&set_key(p))
        {
            return Err(StudyError::invalid(
                &name("plot"),
                format!("{p:?}"),
                &format!("one of this axis's keys: {}", self.key_list().join(", ")),
            ));
        }
        if self.values.is_empty() {
            return Err(StudyError::invalid(
                &name("values"),
                "[]",
                "at least one value",
            ));
        }
        let Some(keys) = &self.keys else {
            return Ok(());
        };
        for (i, v) in self.values.iter().enumerate() {
            match v {
                toml::Value::Array(vs) if vs.len() == keys.len() => {}
                _ => {
                    return Err(StudyError::invalid(
                        &format!("axis[{k}].values[{i}]"),
                        v,
                        &format!("a list of {} values, one per key of keys", keys.len()),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// `intruder[0].size_ratio` in the `--set` form `intruder.0.size_ratio`.
pub fn set_key(key: &str) -> String {
    key.replace('[', ".").replace(']', "")
}

/// Headline numbers of `granular analyze` (`analysis.toml`), as `analysis.<name>`.
pub const ANALYSIS_METRICS: &[&str] = &[
    "hurst",
    "hurst_ci_low",
    "hurst_ci_high",
    "hurst_wavelet",
    "hurst_wavelet_ci_low",
    "hurst_wavelet_ci_high",
    "spectral_beta",
    "rms_y_over_d",
    "rms_v_y",
    "rms_f_y_nonzero",
    "diffusion_y",
    "vy_wavelength_d",
    "vy_dwt_level",
];

fn check_metric(name: &str) -> Result<(), StudyError> {
    if name.strip_prefix("summary.").is_some_and(|p| !p.is_empty())
        || name
            .strip_prefix("analysis.")
            .is_some_and(|p| ANALYSIS_METRICS.contains(&p))
    {
        return Ok(());
    }
    let intruder = name
        .strip_prefix("intruder.")
        .and_then(|rest| rest.split_once('.'))
        .is_some_and(|(k, q)| k.parse::<usize>().is_ok() && is_intruder_metric(q));
    let family = crate::scenarios::family_metric_names().any(|m| m == name);
    if COMMON_METRICS.contains(&name) || intruder || family {
        return Ok(());
    }
    Err(StudyError::invalid(
        "metrics",
        format!("{name:?}"),
        &format!(
            "one of {}, a family's ({}), intruder.<k>.<q> with q one of {} or <name>.<strip> \
             with name one of {}, summary.<path> (a number in summary.toml, e.g. \
             summary.steady_state.time) or analysis.<q> with q one of {}",
            COMMON_METRICS.join(", "),
            crate::scenarios::family_metric_names()
                .collect::<Vec<_>>()
                .join(", "),
            INTRUDER_METRICS.join(", "),
            INTRUDER_STRIP_METRICS.join(", "),
            ANALYSIS_METRICS.join(", ")
        ),
    ))
}

#[cfg(test)]
mod tests {
    use super::ANALYSIS_METRICS;
    use crate::analysis::pipeline::Headline;

    #[test]
    fn every_analysis_metric_is_a_headline_number() {
        let text: String = ANALYSIS_METRICS
            .iter()
            .map(|m| format!("{m} = 0.5\n"))
            .collect();
        let headline: Headline = toml::from_str(&text).unwrap();
        let back = toml::to_string(&headline).unwrap();
        for m in ANALYSIS_METRICS {
            assert!(
                back.contains(&format!("{m} = 0.5")),
                "{m} is not a Headline field:\n{back}"
            );
        }
    }
}
