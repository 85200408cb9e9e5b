//! Points × replicas of a study, their scenarios and run folders.

use super::StudyError;
use super::archive::Archive;
use super::spec::{Combine, StudySpec};
use crate::config::Scenario;
use std::path::{Path, PathBuf};

/// Root of the study outputs, relative to the working directory.
pub const OUT_ROOT: &str = "studies/out";

/// A loaded and validated study.
#[derive(Clone, Debug)]
pub struct Study {
    pub spec: StudySpec,
    pub name: String,
    /// The study file.
    pub path: PathBuf,
    /// `studies/out/<name>`.
    pub out_dir: PathBuf,
    /// Every axis key, in order (the CSV columns).
    pub keys: Vec<String>,
    pub points: Vec<Point>,
    /// Seeds of the replicas.
    pub seeds: Vec<u64>,
    /// The committed results of runs finished elsewhere (a fresh checkout
    /// has no run folders): see [`super::archive`].
    pub archive: Archive,
    base_text: String,
}

/// One combination of axis values.
#[derive(Clone, Debug)]
pub struct Point {
    /// Folder name, `p000`, `p001`, ...
    pub name: String,
    /// `(key, value)` for every axis key, in the order of [`Study::keys`].
    pub assignments: Vec<(String, toml::Value)>,
}

impl Point {
    /// The axis values as CSV cells, in the order of [`Study::keys`] (how
    /// `results.csv` and `points.csv` write them, and the archive finds them).
    pub fn value_cells(&self) -> impl Iterator<Item = String> + '_ {
        self.assignments.iter().map(|(_, v)| value_text(v))
    }
}

/// One run: a point and a replica.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RunRef {
    pub point: usize,
    pub replica: usize,
}

/// A run's state on disk.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RunStatus {
    /// `done`: summary and metrics written.
    Done,
    /// `error.txt`, with its message.
    Failed(String),
    /// A checkpoint and no `done` (stopped midway).
    Interrupted,
    /// Nothing finished yet.
    Pending,
}

impl RunStatus {
    pub fn label(&self) -> &'static str {
        match self {
            Self::Done => "done",
            Self::Failed(_) => "failed",
            Self::Interrupted => "interrupted",
            Self::Pending => "pending",
        }
    }
}

impl Study {
    /// Reads the study file, expands its points and validates the scenario
    /// of every point before anything runs.
    pub fn load(path: &Path) -> Result<Self, StudyError> {
        let spec = StudySpec::load(path)?;
        let base_text = super::read_file(&spec.scenario)?;
        let name = spec.name_or(path);
        let keys: Vec<String> = spec.axis.iter().flat_map(|a| a.key_list()).collect();
        let points = expand(&spec);
        let archive = Archive::load(&name, &keys)?;
        let mut study = Self {
            out_dir: Path::new(OUT_ROOT).join(&name),
            path: path.to_owned(),
            name,
            keys,
            points,
            seeds: Vec::new(),
            archive,
            base_text,
            spec,
        };
        let base = study.check("set", &study.spec.set.clone())?;
        let seed0 = study.spec.seed0.unwrap_or(base.seed);
        study.seeds = (0..study.spec.replicas).map(|k| seed0 + k).collect();
        study.validate_points()?;
        Ok(study)
    }

    /// Every run, point by point, replica by replica.
    pub fn runs(&self) -> Vec<RunRef> {
        (0..self.points.len())
            .flat_map(|point| (0..self.seeds.len()).map(move |replica| RunRef { point, replica }))
            .collect()
    }

    /// `studies/out/<study>/<point>/seed<N>`.
    pub fn run_dir(&self, run: RunRef) -> PathBuf {
        self.out_dir
            .join(&self.points[run.point].name)
            .join(format!("seed{}", self.seeds[run.replica]))
    }

    /// The run's scenario: base file, `set`, axis values, seed, duration.
    pub fn scenario(&self, run: RunRef) -> Result<Scenario, StudyError> {
        let point = &self.points[run.point];
        let context = format!("point {} ({})", point.name, describe(&point.assignments));
        self.check(&context, &self.overrides(run))
    }

    /// The run's state: its folder's, unless the folder holds no finished
    /// result and the archive does.
    pub fn status(&self, run: RunRef) -> RunStatus {
        let dir = self.run_dir(run);
        let archived = self.archived(run).map(|a| a.status.clone());
        if self.finished_dir(run, "done").is_some() || archived == Some(RunStatus::Done) {
            RunStatus::Done
        } else if let Ok(message) = std::fs::read_to_string(dir.join("error.txt")) {
            RunStatus::Failed(message.trim().to_string())
        } else if dir.join("checkpoint").exists() {
            RunStatus::Interrupted
        } else {
            archived.unwrap_or(RunStatus::Pending)
        }
    }

    /// The committed copy of a finished run's small files (`summary.toml`,
    /// `metrics.toml`, `analysis.toml`, `timing.toml`, `done`), written by
    /// `study report`: `studies/results/<study>/runs/<key=value,...>/seed<N>`,
    /// named by axis values (point names change when an axis gains a value).
    pub fn archived_run_dir(&self, run: RunRef) -> PathBuf {
        let values: Vec<String> = self.points[run.point]
            .assignments
            .iter()
            .map(|(k, v)| format!("{k}={}", value_text(v)))
            .collect();
        let name = if values.is_empty() {
            "base".to_string()
        } else {
            values.join(",").replace(['/', '\\', ' ', '"'], "_")
        };
        Path::new(super::archive::RESULTS_ROOT)
            .join(&self.name)
            .join("runs")
            .join(name)
            .join(format!("seed{}", self.seeds[run.replica]))
    }

    /// The folder holding `run`'s finished files (`done` and `file`): its
    /// run folder, else its committed copy ([`Self::archived_run_dir`]).
    pub fn finished_dir(&self, run: RunRef, file: &str) -> Option<PathBuf> {
        [self.run_dir(run), self.archived_run_dir(run)]
            .into_iter()
            .find(|dir| dir.join("done").exists() && dir.join(file).exists())
    }

    /// The archived record of `run`, if `results.csv` has one.
    pub fn archived(&self, run: RunRef) -> Option<&super::archive::ArchivedRun> {
        let values = self.points[run.point].value_cells().collect();
        self.archive.get(values, self.seeds[run.replica])
    }

    /// `points.csv`: point name and axis values.
    pub fn points_csv(&self) -> String {
        let mut out =
            csv_row(std::iter::once("point".to_string()).chain(self.keys.iter().cloned()));
        for p in &self.points {
            out += &csv_row(std::iter::once(p.name.clone()).chain(p.value_cells()));
        }
        out
    }

    fn overrides(&self, run: RunRef) -> Vec<String> {
        let mut o = self.spec.set.clone();
        o.extend(
            self.points[run.point]
                .assignments
                .iter()
                .map(|(k, v)| format!("{k}={v}")),
        );
        o.push(format!("seed={}", self.seeds[run.replica]));
        if let Some(d) = self.spec.duration {
            o.push(format!("run.duration={d:?}"));
        }
        o
    }

    /// The base scenario with `overrides`; errors name `context`.
    fn check(&self, context: &str, overrides: &[String]) -> Result<Scenario, StudyError> {
        let origin = self.spec.scenario.display().to_string();
        Scenario::from_toml_str(&self.base_text, &origin, overrides).map_err(|source| {
            StudyError::Scenario {
                context: format!("study {}: {context}", self.path.display()),
                source,
            }
        })
    }

    /// Each axis value alone (errors name the key), then every run.
    fn validate_points(&self) -> Result<(), StudyError> {
        for axis in &self.spec.axis {
            for i in 0..axis.values.len() {
                for (key, value) in axis.assignments(i) {
                    let mut o = self.spec.set.clone();
                    o.push(format!("{key}={value}"));
                    self.check(&format!("axis key {key} = {value}"), &o)?;
                }
            }
        }
        for run in self.runs() {
            self.scenario(run)?;
        }
        Ok(())
    }
}

/// The points of the axes under `spec.combine`.
fn expand(spec: &StudySpec) -> Vec<Point> {
    let lengths: Vec<usize> = spec.axis.iter().map(|a| a.values.len()).collect();
    let indices: Vec<Vec<usize>> = match spec.combine {
        Combine::Zip => (0..lengths.first().copied().unwrap_or(1))
            .map(|i| vec![i; lengths.len()])
            .collect(),
        Combine::Product => lengths.iter().fold(vec![Vec::new()], |acc, &n| {
            acc.into_iter()
                .flat_map(|prefix| {
                    (0..n).map(move |i| {
                        let mut next = prefix.clone();
                        next.push(i);
                        next
                    })
                })
                .collect()
        }),
    };
    let width = (indices.len().max(1) - 1).to_string().len().max(3);
    indices
        .iter()
        .enumerate()
        .map(|(p, idx)| Point {
            name: format!("p{p:0width$}"),
            assignments: spec
                .axis
                .iter()
                .zip(idx)
                .flat_map(|(a, &i)| a.assignments(i))
                .collect(),
        })
        .collect()
}

/// `key = value, ...`.
fn describe(assignments: &[(String, toml::Value)]) -> String {
    if assignments.is_empty() {
        return "no axes".into();
    }
    assignments
        .iter()
        .map(|(k, v)| format!("{k} = {v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// A value as a CSV cell: strings without their TOML quotes.
pub fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// One CSV line; cells with commas, quotes or newlines are quoted.
pub fn csv_row(cells: impl IntoIterator<Item = String>) -> String {
    let cells: Vec<String> = cells
        .into_iter()
        .map(|c| {
            if c.contains([',', '"', '\n']) {
                format!("\"{}\"", c.replace('"', "\"\""))
            } else {
                c
            }
        })
        .collect();
    cells.join(",") + "\n"
}
