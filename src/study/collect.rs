//! `granular study collect`: `results.csv` (one row per run),
//! `aggregate.csv` (per point and metric: mean, standard error, n, min, max)
//! and, with `[[fit]]` tables, `fits.csv` (see [`super::fit`]).

use super::plan::{RunRef, RunStatus, Study, csv_row};
use super::{StudyError, create_dir, read_file, write_file};
use std::path::PathBuf;

/// One run's row.
#[derive(Clone, Debug)]
pub struct RunRow {
    pub run: RunRef,
    pub status: RunStatus,
    /// One entry per study metric; `None` when the run did not report it.
    pub metrics: Vec<Option<f64>>,
    /// `(wall_s, cpu_s)` of a done run, when recorded.
    pub timing: Option<(f64, f64)>,
}

/// Mean, standard error (sample sd / sqrt n), n, min, max of some values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aggregate {
    pub mean: f64,
    pub sem: f64,
    pub n: usize,
    pub min: f64,
    pub max: f64,
}

/// What `collect` wrote.
#[derive(Clone, Debug)]
pub struct Collected {
    pub rows: Vec<RunRow>,
    pub results: PathBuf,
    pub aggregate: PathBuf,
    /// `figures/<metric>.svg` and `.png`.
    pub figures: Vec<PathBuf>,
    /// `study.rrd`.
    pub recording: PathBuf,
    /// What the done runs cost (`timing.toml`).
    pub run_time: RunTime,
}

/// Summed cost of a study's done runs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RunTime {
    pub wall_s: f64,
    pub cpu_s: f64,
    pub runs: usize,
}

/// Reads every run's status and metrics; writes both CSV files.
pub fn collect(study: &Study) -> Result<Collected, StudyError> {
    let events = study.spec.event_metrics();
    let rows: Vec<RunRow> = study
        .runs()
        .into_iter()
        .map(|run| read_row(study, run, &events))
        .collect::<Result<_, _>>()?;
    create_dir(&study.out_dir)?;
    let results = study.out_dir.join("results.csv");
    let aggregate = study.out_dir.join("aggregate.csv");
    write_file(&results, &results_csv(study, &rows))?;
    write_file(&aggregate, &aggregate_csv(study, &rows))?;
    write_file(&study.out_dir.join("timing.csv"), &timing_csv(study, &rows))?;
    if !study.spec.fit.is_empty() {
        write_file(&study.out_dir.join("fits.csv"), &fits_csv(study, &rows))?;
    }
    let figs = super::figures::figures(study, &rows);
    let mut profiles = Vec::new();
    let mut profile_rows = String::from("point,profile,k,x,mean,sem,n\n");
    for path in &study.spec.profiles {
        let means = profile_aggregates(study, &rows, path)?;
        let (x_label, xs) = profile_abscissae(study, &rows, path, &means)?;
        for ((p, stats), xs) in means.iter().zip(&xs) {
            for (k, (a, x)) in stats.iter().zip(xs).enumerate() {
                let name = &study.points[*p].name;
                profile_rows += &format!("{name},{path},{k},{x},{},{},{}\n", a.mean, a.sem, a.n);
            }
        }
        profiles.extend(super::figures::profile_figure(
            study,
            path,
            (&x_label, &xs),
            &means,
        ));
    }
    if !study.spec.profiles.is_empty() {
        write_file(&study.out_dir.join("profiles.csv"), &profile_rows)?;
    }
    let all: Vec<_> = figs.iter().chain(&profiles).cloned().collect();
    let figures = super::figures::write_figures(&all, &study.out_dir.join("figures"))?;
    let recording = study.out_dir.join("study.rrd");
    super::recording::write_study_recording(
        &recording,
        &study.name,
        &figs,
        &means_table(study, &rows),
    )?;
    Ok(Collected {
        run_time: run_time(&rows),
        rows,
        results,
        aggregate,
        figures,
        recording,
    })
}

/// The summed `(wall_s, cpu_s)` of the done runs that recorded them.
fn run_time(rows: &[RunRow]) -> RunTime {
    rows.iter()
        .filter(|r| r.status == RunStatus::Done)
        .filter_map(|r| r.timing)
        .fold(RunTime::default(), |t, (wall, cpu)| RunTime {
            wall_s: t.wall_s + wall,
            cpu_s: t.cpu_s + cpu,
            runs: t.runs + 1,
        })
}

/// A run folder's `timing.toml` as `(wall_s, cpu_s)` (runs finished before
/// `cpu_s` was recorded count their wall-clock time as CPU time).
fn read_timing(dir: &std::path::Path) -> Option<(f64, f64)> {
    let text = std::fs::read_to_string(dir.join("timing.toml")).ok()?;
    let table: toml::Table = text.parse().ok()?;
    let wall = table.get("wall_s")?.as_float()?;
    let cpu = table.get("cpu_s").and_then(toml::Value::as_float);
    Some((wall, cpu.unwrap_or(wall)))
}

/// A markdown table of the point means: `mean ± s.e. (n)` per metric.
pub fn means_table(study: &Study, rows: &[RunRow]) -> String {
    let header: Vec<String> = ["point".to_string()]
        .into_iter()
        .chain(study.keys.iter().cloned())
        .chain(study.spec.metrics.iter().cloned())
        .collect();
    let mut out = format!(
        "| {} |\n|{}\n",
        header.join(" | "),
        "---|".repeat(header.len())
    );
    for point in 0..study.points.len() {
        let cells: Vec<String> = point_cells(study, point)
            .into_iter()
            .chain(
                (0..study.spec.metrics.len()).map(|m| match point_aggregate(rows, point, m) {
                    Some(a) => mean_text(&a),
                    None => "–".into(),
                }),
            )
            .collect();
        out += &format!("| {} |\n", cells.join(" | "));
    }
    out
}

/// The run's metrics from its folder when it finished there, else from
/// its committed copy (`studies/results/<study>/runs/...`), else from the
/// committed `results.csv` (see [`super::archive`]).
/// `events`: the study's `event_time` metrics ([`super::spec::StudySpec::event_metrics`]).
fn read_row(
    study: &Study,
    run: RunRef,
    events: &[super::spec::EventMetric],
) -> Result<RunRow, StudyError> {
    let status = study.status(run);
    let mut metrics = vec![None; study.spec.metrics.len()];
    let mut timing = None;
    let folder = study.finished_dir(run, "metrics.toml");
    match (&status, folder, study.archived(run)) {
        (RunStatus::Done, Some(dir), _) => {
            metrics = read_folder_metrics(study, &dir)?;
            timing = read_timing(&dir);
        }
        (RunStatus::Done, None, Some(archived)) => {
            for (slot, name) in metrics.iter_mut().zip(&study.spec.metrics) {
                *slot = archived.metrics.get(name).copied();
            }
            timing = archived.timing;
        }
        _ => {}
    }
    if matches!(status, RunStatus::Done) {
        fill_event_metrics(events, &mut metrics);
    }
    Ok(RunRow {
        run,
        status,
        metrics,
        timing,
    })
}

/// A done run's `<m>.restricted` (the event time, else the run's end) and
/// `<m>.occurred` (1 or 0) of each `event_time` entry.
pub fn fill_event_metrics(events: &[super::spec::EventMetric], metrics: &mut [Option<f64>]) {
    for e in events {
        let time = metrics[e.time];
        metrics[e.restricted] = time.or(metrics[e.end]);
        metrics[e.occurred] = Some(if time.is_some() { 1.0 } else { 0.0 });
    }
}

/// The study's metrics from a finished run folder: `metrics.toml` (family
/// metrics), `summary.toml` (`summary.<path>`), `analysis.toml`
/// (`analysis.<path>`).
fn read_folder_metrics(
    study: &Study,
    dir: &std::path::Path,
) -> Result<Vec<Option<f64>>, StudyError> {
    let family = read_table(&dir.join("metrics.toml"))?;
    let summary = lazy_table(dir.join("summary.toml"));
    let analysis = lazy_table(dir.join("analysis.toml"));
    study
        .spec
        .metrics
        .iter()
        .map(|name| {
            Ok(if let Some(path) = name.strip_prefix("summary.") {
                summary.get()?.as_ref().and_then(|t| lookup(t, path))
            } else if let Some(path) = name.strip_prefix("analysis.") {
                analysis.get()?.as_ref().and_then(|t| lookup(t, path))
            } else {
                match lookup(&family, name) {
                    Some(v) => Some(v),
                    None => summary
                        .get()?
                        .as_ref()
                        .and_then(|t| derived_metric(t, name)),
                }
            })
        })
        .collect()
}

/// A family metric that an older run's `metrics.toml` lacks, derived from
/// its `summary.toml` as the family derives it now:
/// `intruder.<k>.quadrants_ii_iv` from the collision-angle histogram.
fn derived_metric(summary: &toml::Table, name: &str) -> Option<f64> {
    let k: usize = name
        .strip_prefix("intruder.")?
        .strip_suffix(".quadrants_ii_iv")?
        .parse()
        .ok()?;
    let histogram: Vec<f64> = summary
        .get("intruders")?
        .as_array()?
        .get(k)?
        .get("collision_angle_histogram")?
        .as_array()?
        .iter()
        .filter_map(number)
        .collect();
    crate::diagnostics::intruder::quadrants_ii_iv(&histogram)
}

/// A TOML file read on first use; `None` when it does not exist.
struct LazyTable {
    path: PathBuf,
    table: std::cell::OnceCell<Option<toml::Table>>,
}

fn lazy_table(path: PathBuf) -> LazyTable {
    LazyTable {
        path,
        table: std::cell::OnceCell::new(),
    }
}

impl LazyTable {
    fn get(&self) -> Result<&Option<toml::Table>, StudyError> {
        if self.table.get().is_none() {
            let t = if self.path.exists() {
                Some(read_table(&self.path)?)
            } else {
                None
            };
            let _ = self.table.set(t);
        }
        Ok(self.table.get().unwrap_or(&None))
    }
}

fn read_table(path: &std::path::Path) -> Result<toml::Table, StudyError> {
    read_file(path)?
        .parse()
        .map_err(|e: toml::de::Error| StudyError::Parse {
            path: path.to_owned(),
            message: e.to_string(),
        })
}

/// The number at a dotted `path` of `table`: a whole key first (family
/// metrics are flat keys with dots), else table keys and array indices,
/// e.g. `steady_state.time` or `intruders.0.critical_time`.
pub fn lookup(table: &toml::Table, path: &str) -> Option<f64> {
    number(lookup_value(table, path)?)
}

/// The value at a dotted `path` of `table`, as [`lookup`] finds it.
fn lookup_value<'a>(table: &'a toml::Table, path: &str) -> Option<&'a toml::Value> {
    if let Some(v) = table.get(path) {
        return Some(v);
    }
    let (head, rest) = path.split_once('.')?;
    let mut value = table.get(head)?;
    for part in rest.split('.') {
        value = match value {
            toml::Value::Table(t) => t.get(part)?,
            toml::Value::Array(a) => a.get(part.parse::<usize>().ok()?)?,
            _ => return None,
        };
    }
    Some(value)
}

/// Per point, the element-wise statistics of the summary array `path`
/// (`summary.<path>`) over the done runs whose summary has it, all of the
/// length of the first found; points with no such run are left out.
pub(crate) fn profile_aggregates(
    study: &Study,
    rows: &[RunRow],
    path: &str,
) -> Result<Vec<(usize, Vec<Aggregate>)>, StudyError> {
    let inner = path.strip_prefix("summary.").unwrap_or(path);
    let mut per_point: Vec<Vec<Vec<f64>>> = vec![Vec::new(); study.points.len()];
    for row in rows.iter().filter(|r| r.status == RunStatus::Done) {
        let Some(dir) = study.finished_dir(row.run, "summary.toml") else {
            continue;
        };
        let table = read_table(&dir.join("summary.toml"))?;
        if let Some(toml::Value::Array(a)) = lookup_value(&table, inner) {
            let values: Vec<f64> = a.iter().filter_map(number).collect();
            if values.len() == a.len() && !values.is_empty() {
                per_point[row.run.point].push(values);
            }
        }
    }
    Ok(per_point
        .into_iter()
        .enumerate()
        .filter_map(|(p, runs)| {
            let n = runs.first()?.len();
            let runs: Vec<&Vec<f64>> = runs.iter().filter(|r| r.len() == n).collect();
            let stats = (0..n)
                .map(|k| aggregate(&runs.iter().map(|r| r[k]).collect::<Vec<_>>()))
                .collect::<Option<Vec<_>>>()?;
            Some((p, stats))
        })
        .collect())
}

/// The abscissa of profile `path`: its label and, per point of `means`, the
/// abscissa of each element. With a `profile_x` entry element k lies at
/// `(k + first) * step`, the step read from the point's first finished run;
/// else at `(k + 1/2) / n` (the zone centre `y/H`, or the bin centre of `Y*`).
fn profile_abscissae(
    study: &Study,
    rows: &[RunRow],
    path: &str,
    means: &[(usize, Vec<Aggregate>)],
) -> Result<(String, Vec<Vec<f64>>), StudyError> {
    let Some(axis) = study.spec.profile_x.get(path) else {
        let xs = means
            .iter()
            .map(|(_, s)| {
                (0..s.len())
                    .map(|k| (k as f64 + 0.5) / s.len() as f64)
                    .collect()
            })
            .collect();
        return Ok(("(k + 1/2) / n: y/H of a zone, Y* of a bin".into(), xs));
    };
    let inner = axis.step.strip_prefix("summary.").unwrap_or(&axis.step);
    let step_of = |point: usize| -> Result<f64, StudyError> {
        let summary = rows
            .iter()
            .filter(|r| r.status == RunStatus::Done && r.run.point == point)
            .find_map(|r| study.finished_dir(r.run, "summary.toml"));
        let table = summary
            .map(|dir| read_table(&dir.join("summary.toml")))
            .transpose()?;
        table
            .as_ref()
            .and_then(|t| lookup_value(t, inner))
            .and_then(number)
            .ok_or_else(|| {
                let key = format!("profile_x.\"{path}\".step");
                StudyError::invalid(&key, &axis.step, "a number in the run summaries")
            })
    };
    let mut xs = Vec::with_capacity(means.len());
    for (p, stats) in means {
        let step = step_of(*p)?;
        xs.push(
            (0..stats.len())
                .map(|k| (k as f64 + axis.first) * step)
                .collect(),
        );
    }
    Ok((axis.label.clone(), xs))
}

/// The point name and axis values of a point, as CSV cells.
fn point_cells(study: &Study, point: usize) -> Vec<String> {
    let p = &study.points[point];
    std::iter::once(p.name.clone())
        .chain(p.value_cells())
        .collect()
}

fn results_csv(study: &Study, rows: &[RunRow]) -> String {
    let header = ["point".to_string()]
        .into_iter()
        .chain(study.keys.iter().cloned())
        .chain(["seed".into(), "status".into()])
        .chain(study.spec.metrics.iter().cloned())
        .chain(["error".into()]);
    let mut out = csv_row(header);
    for r in rows {
        let error = match &r.status {
            RunStatus::Failed(message) => message.clone(),
            _ => String::new(),
        };
        let cells = point_cells(study, r.run.point)
            .into_iter()
            .chain([
                study.seeds[r.run.replica].to_string(),
                r.status.label().to_string(),
            ])
            .chain(
                r.metrics
                    .iter()
                    .map(|m| m.map(|x| x.to_string()).unwrap_or_default()),
            )
            .chain([error]);
        out += &csv_row(cells);
    }
    out
}

/// `timing.csv`: what each done run with a recorded cost took (kept apart
/// from `results.csv`, whose bytes depend on the results only).
fn timing_csv(study: &Study, rows: &[RunRow]) -> String {
    let header = ["point".to_string()]
        .into_iter()
        .chain(study.keys.iter().cloned())
        .chain(["seed", "wall_s", "cpu_s"].map(String::from));
    let mut out = csv_row(header);
    for r in rows.iter().filter(|r| r.status == RunStatus::Done) {
        if let Some((wall, cpu)) = r.timing {
            let cells = point_cells(study, r.run.point).into_iter().chain([
                study.seeds[r.run.replica].to_string(),
                wall.to_string(),
                cpu.to_string(),
            ]);
            out += &csv_row(cells);
        }
    }
    out
}

fn aggregate_csv(study: &Study, rows: &[RunRow]) -> String {
    let header = ["point".to_string()]
        .into_iter()
        .chain(study.keys.iter().cloned())
        .chain(["metric", "mean", "sem", "n", "min", "max"].map(String::from));
    let mut out = csv_row(header);
    for point in 0..study.points.len() {
        for (m, name) in study.spec.metrics.iter().enumerate() {
            let stats = match point_aggregate(rows, point, m) {
                Some(a) => vec![a.mean, a.sem, a.n as f64, a.min, a.max]
                    .into_iter()
                    .map(|x| x.to_string())
                    .collect(),
                None => vec!["".into(), "".into(), "0".into(), "".into(), "".into()],
            };
            let cells = point_cells(study, point)
                .into_iter()
                .chain([name.clone()])
                .chain(stats);
            out += &csv_row(cells);
        }
    }
    out
}

/// The value of `key` at `point` as a number (None if not numeric).
pub(crate) fn axis_number(study: &Study, point: usize, key: &str) -> Option<f64> {
    let (_, v) = study.points[point]
        .assignments
        .iter()
        .find(|(k, _)| k == key)?;
    number(v)
}

/// A TOML float or integer as a number (None for anything else).
pub fn number(v: &toml::Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

/// The statistics of metric `m` over the finished runs of `point`.
pub(crate) fn point_aggregate(rows: &[RunRow], point: usize, m: usize) -> Option<Aggregate> {
    let values: Vec<f64> = rows
        .iter()
        .filter(|r| r.run.point == point)
        .filter_map(|r| r.metrics[m])
        .filter(|x| x.is_finite())
        .collect();
    aggregate(&values)
}

/// One block of rows per `[[fit]]` and value of its `by` key.
fn fits_csv(study: &Study, rows: &[RunRow]) -> String {
    let header = "metric,model,x,by,by_value,parameter,value,std_error,r_squared,points";
    let mut out = format!("{header}\n");
    for f in &study.spec.fit {
        let Some(m) = study.spec.metrics.iter().position(|x| *x == f.metric) else {
            continue;
        };
        let mut groups: Vec<Option<f64>> = (0..study.points.len())
            .map(|p| f.by.as_ref().and_then(|b| axis_number(study, p, b)))
            .collect();
        groups.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
        groups.dedup();
        for group in groups {
            let (x, y): (Vec<f64>, Vec<f64>) = (0..study.points.len())
                .filter(|&p| f.by.as_ref().and_then(|b| axis_number(study, p, b)) == group)
                .filter_map(|p| {
                    let mean = point_aggregate(rows, p, m)?.mean;
                    Some((axis_number(study, p, &f.x)?, mean))
                })
                .unzip();
            let Some(result) = super::fit::fit(f.model, &x, &y) else {
                continue;
            };
            let by = f.by.clone().unwrap_or_default();
            let by_value = group.map(|g| g.to_string()).unwrap_or_default();
            for (name, value, se) in &result.parameters {
                let se = se.map(|e| e.to_string()).unwrap_or_default();
                out += &format!(
                    "{},{},{},{by},{by_value},{name},{value},{se},{},{}\n",
                    f.metric,
                    f.model.name(),
                    f.x,
                    result.r_squared,
                    result.points
                );
            }
        }
    }
    out
}

/// Mean, standard error, n, min and max of `values` (none when empty; the
/// standard error of a single value is NaN).
pub fn aggregate(values: &[f64]) -> Option<Aggregate> {
    if values.is_empty() {
        return None;
    }
    let n = values.len();
    let mean = values.iter().sum::<f64>() / n as f64;
    let var = values.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n as f64 - 1.0);
    Some(Aggregate {
        mean,
        sem: (var / n as f64).sqrt(),
        n,
        min: values.iter().copied().fold(f64::INFINITY, f64::min),
        max: values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    })
}

/// `mean ± s.e. (n N)` with three significant digits.
pub fn mean_text(a: &Aggregate) -> String {
    if !a.sem.is_finite() {
        // One run: no standard error.
        return format!("{} (n {}, no s.e.)", significant(a.mean), a.n);
    }
    format!(
        "{} ± {} (n {})",
        significant(a.mean),
        significant(a.sem),
        a.n
    )
}

/// `x` with three significant digits (scientific outside 1e-3 ≤ |x| < 1e5).
pub fn significant(x: f64) -> String {
    let m = x.abs();
    if !x.is_finite() || m == 0.0 {
        return format!("{x}");
    }
    if !(1e-3..1e5).contains(&m) {
        return format!("{x:.2e}");
    }
    let decimals = (2.0 - m.log10().floor()).max(0.0) as usize;
    format!("{x:.decimals$}")
}

#[cfg(test)]
mod tests {
    use super::{aggregate, fill_event_metrics, lookup, significant};
    use crate::study::spec::EventMetric;

    /// Two runs cross at 12 s and 30 s, two end at 100 s without crossing:
    /// restricted mean (12 + 30 + 100 + 100) / 4 = 60.5, s.e. = sd / 2 with
    /// sd = sqrt(((48.5^2 + 30.5^2) + 2 * 39.5^2) / 3) = 44.07...; 2 of 4 occurred.
    #[test]
    fn censored_event_times_count_at_the_runs_end() {
        let e = [EventMetric {
            time: 0,
            end: 1,
            restricted: 2,
            occurred: 3,
        }];
        let runs = [
            (Some(12.0), 12.0),
            (None, 100.0),
            (Some(30.0), 30.0),
            (None, 100.0),
        ];
        let rows: Vec<Vec<Option<f64>>> = runs
            .iter()
            .map(|&(t, end)| {
                let mut m = vec![t, Some(end), None, None];
                fill_event_metrics(&e, &mut m);
                m
            })
            .collect();
        assert_eq!(rows[1][2], Some(100.0));
        assert_eq!(rows[0][3], Some(1.0));
        assert_eq!(rows[1][3], Some(0.0));
        let column = |k: usize| -> Vec<f64> { rows.iter().filter_map(|r| r[k]).collect() };
        let restricted = aggregate(&column(2)).unwrap();
        let sd = ((48.5f64.powi(2) + 30.5f64.powi(2) + 2.0 * 39.5f64.powi(2)) / 3.0).sqrt();
        assert_eq!((restricted.mean, restricted.n), (60.5, 4));
        assert!(
            (restricted.sem - sd / 2.0).abs() < 1e-12,
            "{}",
            restricted.sem
        );
        let occurred = aggregate(&column(3)).unwrap();
        assert_eq!((occurred.mean, occurred.n), (0.5, 4));
        // Without the end time there is no restricted value.
        let mut m = vec![None, None, None, None];
        fill_event_metrics(&e, &mut m);
        assert_eq!((m[2], m[3]), (None, Some(0.0)));
    }

    #[test]
    fn lookup_walks_tables_and_arrays() {
        let t: toml::Table = "\"intruder.0.rms\" = 1.5\n[steady_state]\ntime = 30.1\n\
             [[intruders]]\ncritical_time = 12\n[[intruders]]\nphi = 2.0\n"
            .parse()
            .unwrap();
        assert_eq!(lookup(&t, "intruder.0.rms"), Some(1.5));
        assert_eq!(lookup(&t, "steady_state.time"), Some(30.1));
        assert_eq!(lookup(&t, "intruders.0.critical_time"), Some(12.0));
        assert_eq!(lookup(&t, "intruders.1.phi"), Some(2.0));
        assert_eq!(lookup(&t, "intruders.2.phi"), None);
        assert_eq!(lookup(&t, "steady_state.missing"), None);
    }

    #[test]
    fn three_significant_digits() {
        assert_eq!(significant(0.95613), "0.956");
        assert_eq!(significant(2276.69), "2277");
        assert_eq!(significant(12.345), "12.3");
        assert_eq!(significant(0.0023456), "0.00235");
        assert_eq!(significant(4.27e-5), "4.27e-5");
        assert_eq!(significant(0.0), "0");
    }
}
