//! `granular study report CLAIMS.toml`: `REPRODUCTION.md` from the studies'
//! outputs. Each claim of the source (SPEC §7) names a study, a metric (or
//! a fit parameter) and the points it is read at; the report gives the
//! source's value, ours (mean ± s.e., n), a verdict, the command that
//! regenerates the number and the study's figure. The studies' tables and
//! figures are copied to `studies/results/<study>/` to be committed.

use super::collect::{Aggregate, RunTime, aggregate, collect, mean_text, number, significant};
use super::plan::{RunStatus, Study};
use super::{StudyError, create_dir, read_file, write_file};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub use super::archive::RESULTS_ROOT;

/// The claims file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClaimsFile {
    /// Markdown put under the title (what the report is, caveats).
    #[serde(default)]
    pub preamble: String,
    pub claim: Vec<Claim>,
}

/// One claim of the source and where our number comes from.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Claim {
    /// SPEC §7 item, e.g. "7.2".
    pub section: String,
    /// The claim, in words.
    pub claim: String,
    /// The source's value or statement, with its figure or table.
    pub source: String,
    /// The study file giving our number.
    pub study: PathBuf,
    /// A metric of the study (its mean over the matching runs), or the
    /// metric of a `[[fit]]` when `parameter` is set.
    pub metric: String,
    /// Axis values the runs must have, e.g. `{ "intruder.0.size_ratio" = 2.0 }`.
    #[serde(default)]
    pub point: toml::Table,
    /// A parameter of the study's fit of `metric` (e.g. "k"), read from
    /// `fits.csv` at `by_value`, instead of the metric's mean.
    #[serde(default)]
    pub parameter: Option<String>,
    #[serde(default)]
    pub by_value: Option<f64>,
    /// The source's number: reproduced when |ours − value| ≤ tolerance + 2 s.e.
    /// With `bound`, the source's claim is one-sided: ours above (below) it.
    #[serde(default)]
    pub value: Option<f64>,
    /// `"above"` or `"below"`: reproduced when ours is more than 2 s.e.
    /// above (below) `value`, not reproduced when more than 2 s.e. on the
    /// other side; `tolerance` is not used.
    #[serde(default)]
    pub bound: Option<Bound>,
    #[serde(default)]
    pub tolerance: f64,
    /// What was tried, what differs (markdown).
    #[serde(default)]
    pub note: String,
    /// A figure of the study to show (its file stem under `figures/`, e.g.
    /// a `profiles` entry); default the figure of `metric`.
    #[serde(default)]
    pub figure: Option<String>,
    /// Ours as this metric combined with a second mean of the same study
    /// (e.g. T* by the wall over T* in the centre).
    #[serde(default)]
    pub relative_to: Option<Relative>,
}

/// The second mean of a relative claim and how it combines with the first.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Relative {
    /// The study of the second mean (e.g. the same law at another wall
    /// speed, run longer); default the claim's study.
    #[serde(default)]
    pub study: Option<PathBuf>,
    /// Default: the claim's metric.
    #[serde(default)]
    pub metric: Option<String>,
    /// Default: the claim's point.
    #[serde(default)]
    pub point: Option<toml::Table>,
    pub op: RelativeOp,
}

/// `a / b`, `a - b` or `a + b` of two means, their s.e. combined as for
/// independent samples: `|a/b| sqrt((s_a/a)^2 + (s_b/b)^2)`, `sqrt(s_a^2 + s_b^2)`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum RelativeOp {
    Ratio,
    Difference,
    Sum,
}

impl RelativeOp {
    fn symbol(self) -> &'static str {
        match self {
            Self::Ratio => "/",
            Self::Difference => "−",
            Self::Sum => "+",
        }
    }

    /// The combined mean and s.e.; n is the smaller of the two.
    pub fn combine(self, a: &Aggregate, b: &Aggregate) -> Aggregate {
        let (mean, sem) = match self {
            Self::Ratio => {
                let r = a.mean / b.mean;
                (
                    r,
                    r.abs() * ((a.sem / a.mean).powi(2) + (b.sem / b.mean).powi(2)).sqrt(),
                )
            }
            Self::Difference => (a.mean - b.mean, a.sem.hypot(b.sem)),
            Self::Sum => (a.mean + b.mean, a.sem.hypot(b.sem)),
        };
        Aggregate {
            mean,
            sem,
            n: a.n.min(b.n),
            min: mean,
            max: mean,
        }
    }
}

/// The side of `value` a one-sided claim puts the result on.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Bound {
    Above,
    Below,
}

/// Our number for a claim.
#[derive(Clone, Debug, PartialEq)]
pub enum Ours {
    /// No finished run (or fit) gives it yet.
    NotRun,
    Mean(Aggregate),
    /// A fit parameter with its standard error.
    Fit {
        value: f64,
        std_error: Option<f64>,
        points: usize,
    },
}

impl Ours {
    /// The value and its standard error (None when unknown: one run, or a
    /// fit of two points); None without data.
    fn value_and_error(&self) -> Option<(f64, Option<f64>)> {
        match self {
            Self::NotRun => None,
            Self::Mean(a) => Some((a.mean, a.sem.is_finite().then_some(a.sem))),
            Self::Fit {
                value, std_error, ..
            } => Some((*value, *std_error)),
        }
    }

    fn text(&self) -> String {
        match self {
            Self::NotRun => "–".into(),
            Self::Mean(a) => mean_text(a),
            Self::Fit {
                value,
                std_error,
                points,
            } => format!(
                "{} ± {} (fit, {points} points)",
                significant(*value),
                std_error.map_or("?".into(), significant)
            ),
        }
    }
}

/// The verdict on one claim with a number: reproduced when
/// `|ours - value| <= tolerance + 2 s.e.`, not reproduced otherwise; but
/// inconclusive while the error is unknown (one run) or so large that the
/// test says little: `2 s.e. > max(tolerance, |value| / 4)`, and when only
/// the error bar of fewer than 3 runs brings ours within reach.
pub fn verdict(claim: &Claim, ours: &Ours) -> &'static str {
    let Some((v, e)) = ours.value_and_error() else {
        return "no data yet";
    };
    let Some(src) = claim.value else {
        return "measured (qualitative claim: see note)";
    };
    let Some(e) = e else {
        return "inconclusive (no error bar yet)";
    };
    if let Some(bound) = claim.bound {
        return one_sided_verdict(bound, v - src, e);
    }
    let diff = (v - src).abs();
    if diff > claim.tolerance + 2.0 * e {
        // Outside even with a wide error bar.
        return "not reproduced";
    }
    if 2.0 * e > claim.tolerance.max(src.abs() / 4.0) {
        return "inconclusive (error bar too wide)";
    }
    if diff <= claim.tolerance {
        "reproduced"
    } else if diff <= claim.tolerance + 2.0 * e {
        // Within the error bar only: with two runs the bar itself is too
        // uncertain to decide on.
        if matches!(ours, Ours::Mean(a) if a.n < 3) {
            "inconclusive (within 2 s.e. of n < 3)"
        } else {
            "reproduced"
        }
    } else {
        "not reproduced"
    }
}

/// Verdict of a one-sided claim, `excess` = ours − the bound, `e` its s.e.
fn one_sided_verdict(bound: Bound, excess: f64, e: f64) -> &'static str {
    let signed = match bound {
        Bound::Above => excess,
        Bound::Below => -excess,
    };
    if signed > 2.0 * e {
        "reproduced"
    } else if signed < -2.0 * e {
        "not reproduced"
    } else {
        "inconclusive (within 2 s.e. of the bound)"
    }
}

/// What the report was made from.
struct Evaluated<'a> {
    /// Position in the claims file (the anchor of its section).
    index: usize,
    claim: &'a Claim,
    study: String,
    ours: Ours,
}

/// Collects every study the claims name, evaluates the claims, copies the
/// results and writes the report to `out`. Returns (claims, reproduced).
pub fn report(claims_path: &Path, out: &Path) -> Result<(usize, usize), StudyError> {
    let text = read_file(claims_path)?;
    let claims: ClaimsFile = toml::from_str(&text).map_err(|e| StudyError::Parse {
        path: claims_path.to_owned(),
        message: e.to_string(),
    })?;
    let mut studies: BTreeMap<PathBuf, (Study, Vec<super::collect::RunRow>, RunTime)> =
        BTreeMap::new();
    for c in &claims.claim {
        let other = c.relative_to.as_ref().and_then(|r| r.study.as_ref());
        for path in std::iter::once(&c.study).chain(other) {
            if !studies.contains_key(path) {
                let study = Study::load(path)?;
                let collected = collect(&study)?;
                copy_results(&study)?;
                studies.insert(path.clone(), (study, collected.rows, collected.run_time));
            }
        }
    }
    let evaluated: Vec<Evaluated<'_>> = claims
        .claim
        .iter()
        .enumerate()
        .map(|(index, c)| {
            let (study, rows, _) = &studies[&c.study];
            let other = c.relative_to.as_ref().and_then(|r| r.study.as_ref());
            let (other_study, other_rows, _) = &studies[other.unwrap_or(&c.study)];
            Ok(Evaluated {
                index,
                claim: c,
                study: study.name.clone(),
                ours: evaluate(c, (study, rows), (other_study, other_rows))?,
            })
        })
        .collect::<Result<_, StudyError>>()?;
    let cost = Cost {
        cpu_s: studies.values().map(|s| s.2.cpu_s).sum(),
        timed: studies.values().map(|s| s.2.runs).sum(),
        done: studies
            .values()
            .flat_map(|s| &s.1)
            .filter(|r| r.status == RunStatus::Done)
            .count(),
    };
    write_file(out, &markdown(&claims, &evaluated, claims_path, &cost))?;
    let reproduced = evaluated
        .iter()
        .filter(|e| verdict(e.claim, &e.ours) == "reproduced")
        .count();
    Ok((evaluated.len(), reproduced))
}

/// Our number for `claim`: the fit parameter, or the metric over the
/// done runs of the matching points (all their replicas pooled), combined
/// with the second mean from `other` (the study of `relative_to`).
fn evaluate(
    claim: &Claim,
    (study, rows): (&Study, &[super::collect::RunRow]),
    (other_study, other_rows): (&Study, &[super::collect::RunRow]),
) -> Result<Ours, StudyError> {
    let m = metric_index(study, "claim.metric", &claim.metric)?;
    if let Some(parameter) = &claim.parameter {
        return fit_parameter(study, claim, parameter);
    }
    let Some(a) = metric_aggregate(study, rows, m, &claim.point) else {
        return Ok(Ours::NotRun);
    };
    let Some(rel) = &claim.relative_to else {
        return Ok(Ours::Mean(a));
    };
    let other = rel.metric.as_ref().unwrap_or(&claim.metric);
    let k = metric_index(other_study, "claim.relative_to.metric", other)?;
    let point = rel.point.as_ref().unwrap_or(&claim.point);
    Ok(metric_aggregate(other_study, other_rows, k, point)
        .map_or(Ours::NotRun, |b| Ours::Mean(rel.op.combine(&a, &b))))
}

/// The index of `name` among the study's metrics; an error naming `key` if absent.
fn metric_index(study: &Study, key: &str, name: &str) -> Result<usize, StudyError> {
    study
        .spec
        .metrics
        .iter()
        .position(|x| x == name)
        .ok_or_else(|| {
            let allowed = format!(
                "a metric of {}: {:?}",
                study.path.display(),
                study.spec.metrics
            );
            StudyError::invalid(key, format!("{name:?}"), &allowed)
        })
}

/// Metric `m` over the done runs of the points matching `filter` (their
/// replicas pooled).
fn metric_aggregate(
    study: &Study,
    rows: &[super::collect::RunRow],
    m: usize,
    filter: &toml::Table,
) -> Option<Aggregate> {
    let points: Vec<usize> = (0..study.points.len())
        .filter(|&p| matches_point(study, p, filter))
        .collect();
    let values: Vec<f64> = rows
        .iter()
        .filter(|r| points.contains(&r.run.point))
        .filter_map(|r| r.metrics[m])
        .filter(|x| x.is_finite())
        .collect();
    aggregate(&values)
}

/// True when `point` has every `key = value` of `filter`.
fn matches_point(study: &Study, point: usize, filter: &toml::Table) -> bool {
    filter.iter().all(|(key, want)| {
        let key = super::spec::set_key(key);
        study.points[point]
            .assignments
            .iter()
            .any(|(k, v)| *k == key && values_equal(v, want))
    })
}

fn values_equal(a: &toml::Value, b: &toml::Value) -> bool {
    match (number(a), number(b)) {
        (Some(x), Some(y)) => x == y,
        _ => a == b,
    }
}

/// A row of the study's `fits.csv`: `metric, model, x, by, by_value,
/// parameter, value, std_error, r_squared, points`.
fn fit_parameter(study: &Study, claim: &Claim, parameter: &str) -> Result<Ours, StudyError> {
    let path = study.out_dir.join("fits.csv");
    let text = if path.exists() {
        read_file(&path)?
    } else {
        String::new()
    };
    let by_value = claim.by_value.map(|v| v.to_string()).unwrap_or_default();
    let found = text.lines().skip(1).find_map(|line| {
        let c: Vec<&str> = line.split(',').collect();
        (c.len() == 10 && c[0] == claim.metric && c[4] == by_value && c[5] == parameter).then(
            || Ours::Fit {
                value: c[6].parse().unwrap_or(f64::NAN),
                std_error: c[7].parse().ok(),
                points: c[9].parse().unwrap_or(0),
            },
        )
    });
    Ok(found.unwrap_or(Ours::NotRun))
}

/// Copies the study's CSV files, PNG figures and its finished runs' small
/// files to `studies/results/<study>/`.
fn copy_results(study: &Study) -> Result<(), StudyError> {
    let to = Path::new(RESULTS_ROOT).join(&study.name);
    create_dir(&to.join("figures"))?;
    let copy = |from: PathBuf, to: PathBuf| -> Result<(), StudyError> {
        if from.exists() {
            std::fs::copy(&from, &to).map_err(|source| StudyError::Write { path: to, source })?;
        }
        Ok(())
    };
    for name in [
        "results.csv",
        "timing.csv",
        "aggregate.csv",
        "fits.csv",
        "points.csv",
    ] {
        copy(study.out_dir.join(name), to.join(name))?;
    }
    let figures = study.out_dir.join("figures");
    for entry in std::fs::read_dir(&figures).into_iter().flatten().flatten() {
        let p = entry.path();
        if p.extension().is_some_and(|e| e == "png") {
            copy(p.clone(), to.join("figures").join(entry.file_name()))?;
        }
    }
    for run in study.runs() {
        let from = study.run_dir(run);
        if from.join("done").exists() {
            let dest = study.archived_run_dir(run);
            create_dir(&dest)?;
            for name in RUN_FILES {
                copy(from.join(name), dest.join(name))?;
            }
            // The headline table only: the full results (spectra,
            // scalograms) run to hundreds of kB, and metrics read the headline.
            let analysis = super::analysis::ANALYSIS_FILE;
            if let Ok(text) = std::fs::read_to_string(from.join(analysis)) {
                let kept = match text.split_once(FULL_RESULTS) {
                    Some((headline, _)) => format!("{headline}\n"),
                    None => text,
                };
                write_file(&dest.join(analysis), &kept)?;
            }
        }
    }
    Ok(())
}

/// Where `analysis.toml`'s headline table ends.
const FULL_RESULTS: &str = "\n# full results\n";

/// The small files of a finished run that `study report` commits (not its
/// recordings or checkpoints): a later checkout reads new `summary.` and
/// `analysis.` metrics from them without running again.
/// `analysis.toml` is written apart, cut to its headline.
const RUN_FILES: [&str; 4] = ["summary.toml", "metrics.toml", "timing.toml", "done"];

/// The machine: CPU model and core count (Linux `/proc/cpuinfo`).
fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, m)| m.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    format!("{cpu}, {cores} cores")
}

/// What the studies' done runs cost, as far as it was recorded.
struct Cost {
    cpu_s: f64,
    /// Done runs with a recorded cost.
    timed: usize,
    done: usize,
}

fn markdown(claims: &ClaimsFile, evaluated: &[Evaluated<'_>], path: &Path, cost: &Cost) -> String {
    let mut md = String::from("# Reproduction of the source's results (SPEC §7)\n\n");
    md += "<!-- Generated: do not edit. Edit the claims file and rerun the command below. -->\n\n";
    md += &format!(
        "Regenerate: `granular study report {}` (after `granular study run` of each study \
         below). Machine: {}. CPU time of the studies' runs: {:.0} s ({:.2} h) over the {} \
         of {} done runs whose cost is recorded (runs finished before CPU time was recorded \
         count their wall-clock time; runs restored from an earlier session's `results.csv`, \
         written before it kept the cost, count none).\n\n",
        path.display(),
        machine(),
        cost.cpu_s,
        cost.cpu_s / 3600.0,
        cost.timed,
        cost.done
    );
    md += &claims.preamble;
    md += "\n\n| § | claim | source | ours (mean ± s.e. (n)) | verdict | study |\n|---|---|---|---|---|---|\n";
    for e in evaluated {
        md += &format!(
            "| {} | {} | {} | {} | {} | [{}](#{}) |\n",
            e.claim.section,
            e.claim.claim,
            e.claim.source,
            e.ours.text(),
            verdict(e.claim, &e.ours),
            e.study,
            anchor(e)
        );
    }
    for e in evaluated {
        md += &details(e);
    }
    md
}

fn anchor(e: &Evaluated<'_>) -> String {
    format!("claim-{}", e.index + 1)
}

/// One claim's section: the command, the points, the note and the figure.
fn details(e: &Evaluated<'_>) -> String {
    let c = e.claim;
    let mut md = format!(
        "\n<a id=\"{}\"></a>\n### §{} {}\n\n",
        anchor(e),
        c.section,
        c.claim
    );
    md += &format!(
        "- Source: {}\n- Ours: {} — **{}**\n",
        c.source,
        e.ours.text(),
        verdict(c, &e.ours)
    );
    md += &format!(
        "- From: `{}` metric `{}`{}{}\n",
        c.study.display(),
        c.metric,
        if c.point.is_empty() {
            String::new()
        } else {
            format!(" at {}", inline_table(&c.point))
        },
        c.parameter.as_ref().map_or(String::new(), |p| format!(
            ", fit parameter `{p}`{}",
            c.by_value.map_or(String::new(), |b| format!(" at {b}"))
        ))
    );
    if let Some(r) = &c.relative_to {
        let point = r.point.as_ref().unwrap_or(&c.point);
        md += &format!(
            "- Combined: {} metric `{}`{}{} (independent s.e. combined)\n",
            r.op.symbol(),
            r.metric.as_ref().unwrap_or(&c.metric),
            r.study
                .as_ref()
                .map_or(String::new(), |s| format!(" of `{}`", s.display())),
            if point.is_empty() {
                String::new()
            } else {
                format!(" at {}", inline_table(point))
            }
        );
    }
    if let Some(test) = criterion(c) {
        md += &format!("- Test: {test}\n");
    }
    let other = c.relative_to.as_ref().and_then(|r| r.study.as_ref());
    let commands: Vec<String> = std::iter::once(&c.study)
        .chain(other.filter(|o| **o != c.study))
        .map(|s| {
            format!(
                "granular study run {0} && granular study collect {0}",
                s.display()
            )
        })
        .collect();
    md += &format!("- Command: `{}`\n", commands.join(" && "));
    if !c.note.is_empty() {
        md += &format!("\n{}\n", c.note.trim());
    }
    let figure = Path::new(RESULTS_ROOT)
        .join(&e.study)
        .join("figures")
        .join(format!("{}.png", c.figure.as_ref().unwrap_or(&c.metric)));
    if figure.exists() {
        let what = match &c.figure {
            Some(f) => format!("{f} per point"),
            None => format!("{} against the first axis", c.metric),
        };
        md += &format!("\n![{what}]({})\n", figure.display());
    }
    md
}

/// The claim's numeric test, in words (none for a qualitative claim).
fn criterion(c: &Claim) -> Option<String> {
    let v = significant(c.value?);
    Some(match c.bound {
        Some(Bound::Above) => format!("ours more than 2 s.e. above {v}"),
        Some(Bound::Below) => format!("ours more than 2 s.e. below {v}"),
        None => format!(
            "|ours − {v}| ≤ {} (+ 2 s.e. with n ≥ 3)",
            significant(c.tolerance)
        ),
    })
}

fn inline_table(t: &toml::Table) -> String {
    t.iter()
        .map(|(k, v)| format!("{k} = {v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::{Claim, Ours, verdict};
    use crate::study::collect::Aggregate;

    fn claim(value: f64, tolerance: f64) -> Claim {
        toml::from_str(&format!(
            "section = \"7.5\"\nclaim = \"c\"\nsource = \"s\"\nstudy = \"x.toml\"\n\
             metric = \"m\"\nvalue = {value}\ntolerance = {tolerance}\n"
        ))
        .unwrap()
    }

    fn mean(mean: f64, sem: f64, n: usize) -> Ours {
        Ours::Mean(Aggregate {
            mean,
            sem,
            n,
            min: mean,
            max: mean,
        })
    }

    #[test]
    fn two_runs_within_their_error_bar_only_are_inconclusive() {
        let c = claim(5.0, 5.0);
        // 13.8 ± 2.0: within tolerance + 2 s.e. (9.0) but not the tolerance (5).
        assert_eq!(
            verdict(&c, &mean(13.8, 2.0, 2)),
            "inconclusive (within 2 s.e. of n < 3)"
        );
        assert_eq!(verdict(&c, &mean(13.8, 2.0, 3)), "reproduced");
        assert_eq!(verdict(&c, &mean(9.0, 2.0, 2)), "reproduced");
        assert_eq!(verdict(&c, &mean(20.0, 2.0, 2)), "not reproduced");
        assert_eq!(
            verdict(&c, &mean(9.0, f64::NAN, 1)),
            "inconclusive (no error bar yet)"
        );
    }

    #[test]
    fn relative_claims_combine_means_and_standard_errors() {
        use super::RelativeOp;
        let agg = |mean: f64, sem: f64, n: usize| Aggregate {
            mean,
            sem,
            n,
            min: mean,
            max: mean,
        };
        // 2.0 ± 0.2 over 0.5 ± 0.05: ratio 4 ± 4 sqrt(0.01 + 0.01).
        let r = RelativeOp::Ratio.combine(&agg(2.0, 0.2, 3), &agg(0.5, 0.05, 4));
        assert!((r.mean - 4.0).abs() < 1e-12 && (r.sem - 4.0 * 0.02f64.sqrt()).abs() < 1e-12);
        assert_eq!(r.n, 3);
        let d = RelativeOp::Difference.combine(&agg(2.0, 0.3, 3), &agg(0.5, 0.4, 3));
        assert!((d.mean - 1.5).abs() < 1e-12 && (d.sem - 0.5).abs() < 1e-12);
        let s = RelativeOp::Sum.combine(&agg(-0.689, 0.3, 3), &agg(0.694, 0.4, 3));
        assert!((s.mean - 0.005).abs() < 1e-12 && (s.sem - 0.5).abs() < 1e-12);
    }

    #[test]
    fn a_result_far_outside_a_wide_error_bar_is_not_reproduced() {
        // Steady after 35.9 ± 3.0 s against the source's 3.5 ± 0.5 s: the bar
        // is wide (2 s.e. > 0.875), but the gap is 10 s.e.
        let c = claim(3.5, 0.5);
        assert_eq!(verdict(&c, &mean(35.9, 3.02, 3)), "not reproduced");
        assert_eq!(
            verdict(&c, &mean(8.0, 3.02, 3)),
            "inconclusive (error bar too wide)"
        );
    }

    #[test]
    fn one_sided_claims_need_two_standard_errors_on_their_side() {
        let mut above = claim(0.5, 0.0);
        above.bound = Some(super::Bound::Above);
        // 0.62 ± 0.05: 2.4 s.e. above 0.5.
        assert_eq!(verdict(&above, &mean(0.62, 0.05, 3)), "reproduced");
        assert_eq!(
            verdict(&above, &mean(0.58, 0.05, 3)),
            "inconclusive (within 2 s.e. of the bound)"
        );
        assert_eq!(verdict(&above, &mean(0.38, 0.05, 3)), "not reproduced");
        let mut below = above.clone();
        below.bound = Some(super::Bound::Below);
        assert_eq!(verdict(&below, &mean(0.38, 0.05, 3)), "reproduced");
        assert_eq!(verdict(&below, &mean(0.62, 0.05, 3)), "not reproduced");
    }
}
