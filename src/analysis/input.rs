//! The inputs of the analysis, read from one run's recordings (the run and
//! its resumed continuations, merged by step) or from a plain table of a
//! trajectory (another code's output, an experiment's tracking data).
//!
//! Sample spacing: `dt = dt_s * (steps between samples)` with `dt_s` from
//! `/scenario/derived`; without it, the spacing of the `sim_time` timeline
//! (or of a table's time column). Sampling must be uniform to 0.1 %.
//! Whatever is not there is named in [`RecordedInput::missing`].

use super::pipeline::{AnalysisInput, IntruderSeries};
use crate::record::layout::{self, scalar};
use crate::record::reader::{ReadError, Recording, TimedScalar};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Fewest intruder samples the analysis takes.
pub const MIN_SAMPLES: usize = 16;
/// Relative tolerance on the sample spacing.
pub const SPACING_TOLERANCE: f64 = 1e-3;
/// Particle diameter assumed when none is given (SPEC §2) [m].
pub const DEFAULT_DIAMETER: f64 = 0.02;

/// The analysis input of one run with where it came from.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordedInput {
    pub input: AnalysisInput,
    /// Last step (or, for a table, last row index) of the data read.
    pub last_step: i64,
    /// What was not there, human-readable.
    pub missing: Vec<String>,
    /// Recording id of the run (`table:<file name>` for a table).
    pub recording_id: String,
}

/// Why the inputs could not be read.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    #[error("no recording given")]
    NoRecordings,
    #[error(transparent)]
    Read(#[from] ReadError),
    #[error(
        "{path}: recording id {id}, but {first} has {first_id}; the files of one run (a run and its resumed continuations) share one recording id"
    )]
    OtherRun {
        path: PathBuf,
        id: String,
        first: PathBuf,
        first_id: String,
    },
    #[error("{paths}: nothing to analyse (needs {y} with >= {MIN_SAMPLES} samples or {profile})")]
    NothingToAnalyse {
        paths: String,
        y: &'static str,
        profile: &'static str,
    },
    #[error(
        "{path}: no sample spacing for {entity}: no dt_s in {derived} and its samples are not on the sim_time timeline"
    )]
    NoSpacing {
        path: PathBuf,
        entity: &'static str,
        derived: &'static str,
    },
    #[error(
        "{path}: {what} is not uniformly sampled: spacing {got} at sample {at}, expected {expected} (within {SPACING_TOLERANCE})"
    )]
    NonUniform {
        path: PathBuf,
        what: String,
        at: usize,
        got: f64,
        expected: f64,
    },
    #[error("cannot read {path}: {source}")]
    TableIo {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path} line {line}: {name} column {column} is {value:?}; expected a finite number")]
    TableValue {
        path: PathBuf,
        line: usize,
        name: &'static str,
        column: usize,
        value: String,
    },
    #[error("{path} line {line}: {fields} column(s); the {name} column {column} is not there")]
    TableColumn {
        path: PathBuf,
        line: usize,
        name: &'static str,
        column: usize,
        fields: usize,
    },
    #[error("{path}: {rows} data row(s); at least {MIN_SAMPLES} needed")]
    TableTooShort { path: PathBuf, rows: usize },
    #[error("{name} column 0: columns are numbered from 1")]
    ColumnZero { name: &'static str },
    #[error("{name} = {value}: must be finite and > 0")]
    BadScale { name: &'static str, value: f64 },
}

/// A scalar series keyed by step (or by sim_time in ns where no step was logged).
type Keyed = BTreeMap<i64, (Option<f64>, f64)>;

/// The key of a sample: its step, else its sim_time in ns.
fn key_of(s: &TimedScalar) -> Option<i64> {
    s.step
        .or_else(|| s.sim_time.map(|t| (t * 1e9).round() as i64))
}

/// A series of one file, keyed; empty if the entity is not there.
fn keyed_series(rec: &Recording, entity: &str) -> Result<Keyed, InputError> {
    match rec.scalar_samples(entity) {
        Ok(samples) => Ok(samples
            .iter()
            .filter_map(|s| key_of(s).map(|k| (k, (s.sim_time, s.value))))
            .collect()),
        Err(ReadError::NoEntity { .. } | ReadError::NoData { .. }) => Ok(Keyed::new()),
        Err(e) => Err(e.into()),
    }
}

/// The intruder series the analysis reads.
const SERIES: [&str; 4] = [
    scalar::INTRUDER_Y.path,
    scalar::INTRUDER_Y_STAR.path,
    scalar::INTRUDER_V_Y.path,
    scalar::INTRUDER_F_Y.path,
];

/// Merges the files' series: from each later file's first key on, its samples
/// replace the earlier ones (an interrupted file may hold frames past the checkpoint).
fn merged_series(recordings: &[Recording]) -> Result<Vec<Keyed>, InputError> {
    let mut merged = vec![Keyed::new(); SERIES.len()];
    for rec in recordings {
        let series = SERIES
            .iter()
            .map(|e| keyed_series(rec, e))
            .collect::<Result<Vec<_>, _>>()?;
        let Some(start) = series.iter().filter_map(|s| s.keys().next()).min().copied() else {
            continue;
        };
        for (m, s) in merged.iter_mut().zip(series) {
            m.retain(|k, _| *k < start);
            m.extend(s);
        }
    }
    Ok(merged)
}

/// A value of the `/scenario/derived` table (`- name = value` lines).
pub fn derived_value(text: &str, name: &str) -> Option<f64> {
    text.lines().find_map(|l| {
        let (k, v) = l.trim_start_matches("- ").split_once(" = ")?;
        (k.trim() == name).then(|| v.trim().parse().ok()).flatten()
    })
}

/// The common spacing of `times`, checked uniform to [`SPACING_TOLERANCE`].
pub fn uniform_spacing(times: &[f64], path: &Path, what: &str) -> Result<f64, InputError> {
    let steps: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    let mut sorted = steps.clone();
    sorted.sort_by(f64::total_cmp);
    let expected = sorted.get(sorted.len() / 2).copied().unwrap_or(0.0);
    let bad = steps
        .iter()
        .position(|d| !(expected > 0.0 && (d - expected).abs() <= SPACING_TOLERANCE * expected));
    match bad {
        None => Ok(expected),
        Some(at) => Err(InputError::NonUniform {
            path: path.to_owned(),
            what: what.to_owned(),
            at: at + 1,
            got: steps[at],
            expected,
        }),
    }
}

/// The values of `series` at the keys of `y`; `None` (and a note) unless all are there.
fn aligned(series: &Keyed, y: &Keyed, entity: &str, missing: &mut Vec<String>) -> Vec<f64> {
    if series.is_empty() {
        missing.push(format!("{entity}: not in the recording"));
        return Vec::new();
    }
    let values: Vec<f64> = y
        .keys()
        .filter_map(|k| series.get(k).map(|v| v.1))
        .collect();
    if values.len() < y.len() {
        missing.push(format!(
            "{entity}: {} of the {} samples of {} are not there; not analysed",
            y.len() - values.len(),
            y.len(),
            scalar::INTRUDER_Y.path
        ));
        return Vec::new();
    }
    values
}

/// Scales from `/scenario/derived`: (dt_s, d, U, F scale), noting the defaults used.
struct Scales {
    dt_s: Option<f64>,
    diameter: f64,
    velocity: f64,
    force: f64,
}

fn scales_of(recordings: &[Recording], missing: &mut Vec<String>) -> Scales {
    let derived = recordings
        .iter()
        .find_map(|r| r.text_document(layout::SCENARIO_DERIVED).ok());
    let Some(text) = derived else {
        missing.push(format!(
            "{}: not in the recording (dt from sim_time, d = {DEFAULT_DIAMETER} m, V_y and F_y not normalised)",
            layout::SCENARIO_DERIVED
        ));
        return Scales {
            dt_s: None,
            diameter: DEFAULT_DIAMETER,
            velocity: 1.0,
            force: 1.0,
        };
    };
    let mut value = |name: &str, default: f64| {
        derived_value(&text, name).unwrap_or_else(|| {
            missing.push(format!(
                "{name}: not in {} (taken as {default})",
                layout::SCENARIO_DERIVED
            ));
            default
        })
    };
    Scales {
        dt_s: derived_value(&text, "dt_s"),
        diameter: value("diameter_m", DEFAULT_DIAMETER),
        velocity: value("velocity_scale_m_per_s", 1.0),
        force: value("force_scale_n", 1.0),
    }
}

/// Sample spacing [s] of the merged Y series: `dt_s` times its step spacing,
/// else the spacing of its sim_time.
fn spacing_of(y: &Keyed, dt_s: Option<f64>, path: &Path) -> Result<f64, InputError> {
    let keys: Vec<f64> = y.keys().map(|&k| k as f64).collect();
    let times: Option<Vec<f64>> = y.values().map(|v| v.0).collect();
    match (dt_s, times) {
        (Some(dt), _) => Ok(dt * uniform_spacing(&keys, path, "the step of Y")?),
        (None, Some(t)) => uniform_spacing(&t, path, "the sim_time of Y"),
        (None, None) => Err(InputError::NoSpacing {
            path: path.to_owned(),
            entity: scalar::INTRUDER_Y.path,
            derived: layout::SCENARIO_DERIVED,
        }),
    }
}

/// Checks that every file is of the first one's run; returns its recording id.
fn run_id(recordings: &[Recording]) -> Result<String, InputError> {
    let first = recordings.first().ok_or(InputError::NoRecordings)?;
    let first_id = first.store_id().1;
    for r in &recordings[1..] {
        let id = r.store_id().1;
        if id != first_id {
            return Err(InputError::OtherRun {
                path: r.path().to_owned(),
                id,
                first: first.path().to_owned(),
                first_id,
            });
        }
    }
    Ok(first_id)
}

/// The long-term V_y(x)/U profile of the last file holding it, its strip
/// spacing [d] and its last step.
fn profile_of(recordings: &[Recording]) -> Option<((Vec<f64>, f64), i64)> {
    recordings.iter().rev().find_map(|rec| {
        let vy = rec.bar_chart_at(layout::SECONDARY_VY_OF_X, i64::MAX).ok()?;
        let spacing = rec
            .bar_chart_abscissa_at(layout::SECONDARY_VY_OF_X, i64::MAX)
            .ok()
            .and_then(|x| (x.len() >= 2).then(|| x[1] - x[0]))
            .unwrap_or(0.5);
        let step = rec
            .entities()
            .iter()
            .find(|e| e.path == layout::SECONDARY_VY_OF_X)
            .and_then(|e| e.step_range)
            .map_or(0, |r| r.1);
        (vy.len() >= 8).then_some(((vy, spacing), step))
    })
}

/// The analysis input of one run's recordings, in order (the run, then its
/// resumed continuations), every series merged by step.
pub fn from_recordings(recordings: &[Recording]) -> Result<RecordedInput, InputError> {
    let recording_id = run_id(recordings)?;
    let path = recordings[0].path().to_owned();
    let mut missing = Vec::new();
    let scales = scales_of(recordings, &mut missing);
    let series = merged_series(recordings)?;
    let y = &series[0];
    let mut last_step = y.keys().next_back().copied().unwrap_or(0);
    let intruder = if y.len() >= MIN_SAMPLES {
        let dt = spacing_of(y, scales.dt_s, &path)?;
        let mut values = |i: usize, scale: f64| -> Vec<f64> {
            let v = aligned(&series[i], y, SERIES[i], &mut missing);
            v.into_iter().map(|v| v / scale).collect()
        };
        Some(IntruderSeries {
            dt,
            y: y.values().map(|v| v.1).collect(),
            y_star: values(1, 1.0),
            v_y: values(2, scales.velocity),
            f_y: values(3, scales.force),
        })
    } else {
        missing.push(format!(
            "{}: {} sample(s), at least {MIN_SAMPLES} needed",
            SERIES[0],
            y.len()
        ));
        None
    };
    let profile = profile_of(recordings);
    match &profile {
        Some((_, step)) => last_step = last_step.max(*step),
        None => missing.push(format!(
            "{}: not in the recording",
            layout::SECONDARY_VY_OF_X
        )),
    }
    if intruder.is_none() && profile.is_none() {
        let paths: Vec<String> = recordings
            .iter()
            .map(|r| r.path().display().to_string())
            .collect();
        return Err(InputError::NothingToAnalyse {
            paths: paths.join(", "),
            y: SERIES[0],
            profile: layout::SECONDARY_VY_OF_X,
        });
    }
    Ok(RecordedInput {
        input: AnalysisInput {
            intruder,
            vy_of_x: profile.map(|p| p.0),
            diameter: scales.diameter,
            band: None,
        },
        last_step,
        missing,
        recording_id,
    })
}

/// How the fields of a table row are separated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Delimiter {
    /// Commas if the first data line has one, else whitespace.
    #[default]
    Auto,
    /// Runs of spaces and tabs (LAMMPS `fix print`, gnuplot, awk).
    Whitespace,
    /// One character, e.g. `,` or `;` (fields are trimmed).
    Char(char),
}

impl std::str::FromStr for Delimiter {
    type Err = String;
    /// `auto`, `whitespace`, `comma`, `tab`, `semicolon` or a single character.
    fn from_str(s: &str) -> Result<Self, String> {
        Ok(match s {
            "auto" => Self::Auto,
            "whitespace" | "space" => Self::Whitespace,
            "comma" => Self::Char(','),
            "tab" => Self::Char('\t'),
            "semicolon" => Self::Char(';'),
            _ => match s.chars().collect::<Vec<_>>()[..] {
                [c] if !c.is_alphanumeric() && c != '.' && c != '-' => Self::Char(c),
                _ => {
                    return Err(format!(
                        "{s:?}: expected auto, whitespace, comma, tab, semicolon or one non-numeric character"
                    ));
                }
            },
        })
    }
}

/// The columns of a trajectory table (numbered from 1) and its scales.
#[derive(Clone, Debug, PartialEq)]
pub struct TableColumns {
    /// Time [s].
    pub time: usize,
    /// Intruder gap position Y [m].
    pub y: usize,
    /// V_y [m/s], divided by `velocity_scale`.
    pub v_y: Option<usize>,
    /// F_y [N], divided by `force_scale`.
    pub f_y: Option<usize>,
    pub delimiter: Delimiter,
    /// Particle diameter d [m] (RMS Y / d); default [`DEFAULT_DIAMETER`].
    pub diameter: Option<f64>,
    /// U [m/s]; default 1 (V_y as given).
    pub velocity_scale: Option<f64>,
    /// rho d^4 (U/H)^2 [N]; default 1 (F_y as given).
    pub force_scale: Option<f64>,
}

impl Default for TableColumns {
    /// time in column 1, Y in column 2, nothing else.
    fn default() -> Self {
        Self {
            time: 1,
            y: 2,
            v_y: None,
            f_y: None,
            delimiter: Delimiter::Auto,
            diameter: None,
            velocity_scale: None,
            force_scale: None,
        }
    }
}

impl TableColumns {
    /// The columns read, with their names, in output order.
    fn named(&self) -> Vec<(&'static str, usize)> {
        let mut c = vec![("time", self.time), ("y", self.y)];
        c.extend(self.v_y.map(|n| ("v_y", n)));
        c.extend(self.f_y.map(|n| ("f_y", n)));
        c
    }

    fn check(&self) -> Result<(), InputError> {
        if let Some((name, _)) = self.named().into_iter().find(|c| c.1 == 0) {
            return Err(InputError::ColumnZero { name });
        }
        let scales = [
            ("diameter", self.diameter),
            ("velocity scale", self.velocity_scale),
            ("force scale", self.force_scale),
        ];
        for (name, v) in scales {
            if let Some(value) = v.filter(|v| !(v.is_finite() && *v > 0.0)) {
                return Err(InputError::BadScale { name, value });
            }
        }
        Ok(())
    }
}

/// The fields of `line` split by `delimiter` (`Auto` already resolved).
fn fields(line: &str, delimiter: Delimiter) -> Vec<&str> {
    match delimiter {
        Delimiter::Char(c) => line.split(c).map(str::trim).collect(),
        _ => line.split_whitespace().collect(),
    }
}

/// The chosen columns of one data row, or the error naming the first bad one.
fn parse_row(
    line: &str,
    delimiter: Delimiter,
    columns: &[(&'static str, usize)],
    at: (&Path, usize),
) -> Result<Vec<f64>, InputError> {
    let f = fields(line, delimiter);
    columns
        .iter()
        .map(|&(name, column)| {
            let text = f.get(column - 1).ok_or_else(|| InputError::TableColumn {
                path: at.0.to_owned(),
                line: at.1,
                name,
                column,
                fields: f.len(),
            })?;
            text.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| InputError::TableValue {
                    path: at.0.to_owned(),
                    line: at.1,
                    name,
                    column,
                    value: (*text).to_owned(),
                })
        })
        .collect()
}

/// The rows of the chosen columns; `#` comments and blank lines are skipped,
/// and a first data line that does not parse is taken as a header.
fn table_rows(path: &Path, columns: &TableColumns) -> Result<Vec<Vec<f64>>, InputError> {
    let text = std::fs::read_to_string(path).map_err(|source| InputError::TableIo {
        path: path.to_owned(),
        source,
    })?;
    let named = columns.named();
    let mut delimiter = columns.delimiter;
    let mut rows = Vec::new();
    let mut first = true;
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        if delimiter == Delimiter::Auto {
            delimiter = if line.contains(',') {
                Delimiter::Char(',')
            } else {
                Delimiter::Whitespace
            };
        }
        match parse_row(line, delimiter, &named, (path, i + 1)) {
            Ok(row) => rows.push(row),
            Err(InputError::TableValue { .. }) if first => {}
            Err(e) => return Err(e),
        }
        first = false;
    }
    Ok(rows)
}

/// The analysis input of a trajectory table: time and Y, optionally V_y and
/// F_y, in the given columns (see [`TableColumns`]).
pub fn from_table(path: &Path, columns: &TableColumns) -> Result<RecordedInput, InputError> {
    columns.check()?;
    let rows = table_rows(path, columns)?;
    if rows.len() < MIN_SAMPLES {
        return Err(InputError::TableTooShort {
            path: path.to_owned(),
            rows: rows.len(),
        });
    }
    let col = |i: usize, scale: f64| rows.iter().map(|r| r[i] / scale).collect::<Vec<_>>();
    let dt = uniform_spacing(&col(0, 1.0), path, "the time column")?;
    let mut missing = vec!["Y*: not in a table (no histogram of Y*)".to_string()];
    let mut next = 2;
    let mut optional = |present: bool, scale: Option<f64>, name: &str| -> Vec<f64> {
        if !present {
            missing.push(format!("{name}: no column given"));
            return Vec::new();
        }
        next += 1;
        col(next - 1, scale.unwrap_or(1.0))
    };
    let v_y = optional(columns.v_y.is_some(), columns.velocity_scale, "V_y");
    let f_y = optional(columns.f_y.is_some(), columns.force_scale, "F_y");
    if columns.diameter.is_none() {
        missing.push(format!("diameter: not given (d = {DEFAULT_DIAMETER} m)"));
    }
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
    Ok(RecordedInput {
        input: AnalysisInput {
            intruder: Some(IntruderSeries {
                dt,
                y: col(1, 1.0),
                y_star: Vec::new(),
                v_y,
                f_y,
            }),
            vy_of_x: None,
            diameter: columns.diameter.unwrap_or(DEFAULT_DIAMETER),
            band: None,
        },
        last_step: rows.len() as i64 - 1,
        missing,
        recording_id: format!("table:{}", name.unwrap_or_default()),
    })
}
