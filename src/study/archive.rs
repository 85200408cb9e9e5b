//! The committed record of a study's finished runs,
//! `studies/results/<study>/results.csv` (copied there by `granular study
//! report`). Run folders under `studies/out` are not committed, so a fresh
//! checkout has none: a run without a finished folder takes its status,
//! metrics and cost from this record, and `study run` goes on from where
//! the committed results stand instead of running everything again.
//!
//! Rows are matched to runs by their axis values and seed (not by point
//! name, which changes when an axis gains a value); metrics by column name
//! (a metric added since has no archived value).

use super::StudyError;
use super::plan::RunStatus;
use std::collections::HashMap;
use std::path::Path;

/// Where the committed copies of the studies' results go.
pub const RESULTS_ROOT: &str = "studies/results";

/// A finished run as `results.csv` recorded it.
#[derive(Clone, Debug, PartialEq)]
pub struct ArchivedRun {
    /// `Done`, or `Failed` with its message.
    pub status: RunStatus,
    /// Metric name → value (empty cells left out).
    pub metrics: HashMap<String, f64>,
    /// `(wall_s, cpu_s)`, when the row has them.
    pub timing: Option<(f64, f64)>,
}

/// The archived runs of one study, keyed by axis values and seed.
#[derive(Clone, Debug, Default)]
pub struct Archive {
    runs: HashMap<(Vec<String>, String), ArchivedRun>,
}

/// Rows of a CSV by (axis values, seed): each row's cells by column name.
type Rows = HashMap<(Vec<String>, String), HashMap<String, String>>;

impl Archive {
    /// `studies/results/<name>/results.csv` (and `timing.csv`) read for the
    /// axis `keys`; empty when there is no such file, or when it lacks one
    /// of the keys (the study's axes changed: its rows no longer name our
    /// runs).
    pub fn load(name: &str, keys: &[String]) -> Result<Self, StudyError> {
        let dir = Path::new(RESULTS_ROOT).join(name);
        let read = |file: &str| -> Result<Option<String>, StudyError> {
            let path = dir.join(file);
            path.exists().then(|| super::read_file(&path)).transpose()
        };
        let Some(results) = read("results.csv")? else {
            return Ok(Self::default());
        };
        let timing = read("timing.csv")?;
        Self::parse(&results, timing.as_deref(), keys).map_err(|message| StudyError::Parse {
            path: dir.join("results.csv"),
            message,
        })
    }

    /// Parses `results.csv` text (point, keys..., seed, status, metrics...,
    /// error) and `timing.csv` text (point, keys..., seed, wall_s, cpu_s).
    pub fn parse(results: &str, timing: Option<&str>, keys: &[String]) -> Result<Self, String> {
        let (header, rows) = rows_by_run(results, keys)?;
        let timing = match timing {
            Some(text) => rows_by_run(text, keys)?.1,
            None => Rows::new(),
        };
        let first_metric = header
            .iter()
            .position(|h| h == "status")
            .map_or(0, |i| i + 1);
        let metric_names: Vec<&String> = header[first_metric..]
            .iter()
            .filter(|h| *h != "error")
            .collect();
        let runs = rows
            .into_iter()
            .filter_map(|(key, cells)| {
                let cell = |name: &str| cells.get(name).map_or("", String::as_str);
                let status = match cell("status") {
                    "done" => RunStatus::Done,
                    "failed" => RunStatus::Failed(cell("error").to_string()),
                    _ => return None,
                };
                let metrics = metric_names
                    .iter()
                    .filter_map(|m| Some(((*m).clone(), cell(m).parse::<f64>().ok()?)))
                    .collect();
                let timing = timing.get(&key).and_then(|t| {
                    let number = |name: &str| t.get(name)?.parse::<f64>().ok();
                    Some((number("wall_s")?, number("cpu_s")?))
                });
                let run = ArchivedRun {
                    status,
                    metrics,
                    timing,
                };
                Some((key, run))
            })
            .collect();
        Ok(Self { runs })
    }

    /// The archived run with these axis values (CSV cells) and seed.
    pub fn get(&self, axis_values: Vec<String>, seed: u64) -> Option<&ArchivedRun> {
        self.runs.get(&(axis_values, seed.to_string()))
    }

    /// How many runs the archive holds.
    pub fn len(&self) -> usize {
        self.runs.len()
    }

    pub fn is_empty(&self) -> bool {
        self.runs.is_empty()
    }
}

/// The header and the rows of a CSV with `keys` and `seed` columns; no
/// rows when a key is missing.
fn rows_by_run(text: &str, keys: &[String]) -> Result<(Vec<String>, Rows), String> {
    let mut reader = csv::ReaderBuilder::new()
        .flexible(true)
        .from_reader(text.as_bytes());
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| e.to_string())?
        .iter()
        .map(String::from)
        .collect();
    let column = |name: &str| header.iter().position(|h| h == name);
    let Some(seed) = column("seed") else {
        return Err("no `seed` column".into());
    };
    let Some(key_columns) = keys.iter().map(|k| column(k)).collect::<Option<Vec<_>>>() else {
        return Ok((header, Rows::new()));
    };
    let mut rows = Rows::new();
    for record in reader.records() {
        let record = record.map_err(|e| e.to_string())?;
        let cell = |i: usize| record.get(i).unwrap_or("").to_string();
        let key = key_columns.iter().map(|&i| cell(i)).collect();
        let cells = header
            .iter()
            .cloned()
            .zip(record.iter().map(String::from))
            .collect();
        rows.insert((key, cell(seed)), cells);
    }
    Ok((header, rows))
}

#[cfg(test)]
mod tests {
    use super::*;

    const CSV: &str = "point,walls.upper_velocity,seed,status,slip_lower,t,error\n\
        p000,0.16,1,done,0.35,,\n\
        p000,0.16,2,failed,,,\"overlap, 5 %\"\n\
        p001,0.32,1,pending,,,\n\
        p001,0.32,2,done,0.4,7,\n";
    const TIMING: &str = "point,walls.upper_velocity,seed,wall_s,cpu_s\n\
        p000,0.16,1,2.5,2.0\n";

    #[test]
    fn rows_are_found_by_axis_values_and_seed() {
        let keys = vec!["walls.upper_velocity".to_string()];
        let a = Archive::parse(CSV, Some(TIMING), &keys).unwrap();
        assert_eq!(a.len(), 3, "the pending row is not archived");
        let done = a.get(vec!["0.16".into()], 1).unwrap();
        assert_eq!(done.status, RunStatus::Done);
        assert_eq!(done.metrics.get("slip_lower"), Some(&0.35));
        assert_eq!(done.metrics.get("t"), None, "an empty cell has no value");
        assert_eq!(done.timing, Some((2.5, 2.0)));
        let failed = a.get(vec!["0.16".into()], 2).unwrap();
        assert_eq!(failed.status, RunStatus::Failed("overlap, 5 %".into()));
        let old = a.get(vec!["0.32".into()], 2).unwrap();
        assert_eq!(old.metrics.get("t"), Some(&7.0));
        assert_eq!(old.timing, None, "a run without a timing row");
        assert!(a.get(vec!["0.32".into()], 1).is_none());
        assert!(a.get(vec!["0.64".into()], 1).is_none());
    }

    #[test]
    fn a_changed_axis_key_archives_nothing() {
        let keys = vec!["contact.mu".to_string()];
        assert!(Archive::parse(CSV, Some(TIMING), &keys).unwrap().is_empty());
    }
}
