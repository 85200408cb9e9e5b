//! The study's figures: every metric against the first axis, one curve per
//! value of the second, each point a mean with ±1 standard error over the
//! replicas. One plain model ([`Figure`]) drawn twice: to SVG and PNG with
//! `plotters` (for reports) and to `study.rrd` ([`super::recording`]).

use super::collect::{Aggregate, RunRow, axis_number, point_aggregate};
use super::plan::Study;
use super::{StudyError, create_dir};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// One point of a curve: abscissa and the statistics of the metric there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlotPoint {
    pub x: f64,
    pub stats: Aggregate,
}

impl PlotPoint {
    /// `mean ± sem`, with no bar where the error is unknown (n = 1).
    pub fn bar(&self) -> (f64, f64) {
        let e = if self.stats.sem.is_finite() {
            self.stats.sem
        } else {
            0.0
        };
        (self.stats.mean - e, self.stats.mean + e)
    }
}

/// One curve: the points of one value of the second axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// `key = value` of the second axis, or the metric's name with one axis.
    pub label: String,
    /// In increasing x.
    pub points: Vec<PlotPoint>,
}

/// A metric against the first axis.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    pub metric: String,
    /// The abscissa's key (the first axis's plot key).
    pub x_key: String,
    pub curves: Vec<Curve>,
}

impl Figure {
    /// `[x_lo, x_hi] × [y_lo, y_hi]` covering every point and error bar,
    /// padded by 5 % (a degenerate range is widened by ±1, or ±5 % of its value).
    pub fn bounds(&self) -> ((f64, f64), (f64, f64)) {
        let pts = self.curves.iter().flat_map(|c| &c.points);
        let (mut x, mut y) = (
            (f64::INFINITY, f64::NEG_INFINITY),
            (f64::INFINITY, f64::NEG_INFINITY),
        );
        for p in pts {
            let (lo, hi) = p.bar();
            x = (x.0.min(p.x), x.1.max(p.x));
            y = (y.0.min(lo), y.1.max(hi));
        }
        (pad(x), pad(y))
    }
}

fn pad((lo, hi): (f64, f64)) -> (f64, f64) {
    let span = hi - lo;
    if span > 0.0 {
        (lo - 0.05 * span, hi + 0.05 * span)
    } else {
        let w = if lo != 0.0 { 0.05 * lo.abs() } else { 1.0 };
        (lo - w, hi + w)
    }
}

/// One figure per metric with at least one finite point mean. The x value
/// of a point is its number at the first axis's plot key; the curves are
/// the values of the second axis's plot key (one curve with fewer axes).
/// Points whose abscissa is not a number are left out.
pub fn figures(study: &Study, rows: &[RunRow]) -> Vec<Figure> {
    let Some(first) = study.spec.axis.first() else {
        return Vec::new();
    };
    let x_key = first.plot_key();
    let (keys, shown) = curve_keys(study);
    let mut groups = curve_groups(study, &keys);
    if keys.len() > shown {
        variant_labels(study, &mut groups, &keys, shown);
    }
    study
        .spec
        .metrics
        .iter()
        .enumerate()
        .filter_map(|(m, metric)| {
            let curves: Vec<Curve> = groups
                .iter()
                .filter_map(|(label, points)| {
                    let mut pts: Vec<PlotPoint> = points
                        .iter()
                        .filter_map(|&p| {
                            let x = axis_number(study, p, &x_key)?;
                            let stats = point_aggregate(rows, p, m)?;
                            Some(PlotPoint { x, stats })
                        })
                        .collect();
                    pts.sort_by(|a, b| a.x.total_cmp(&b.x));
                    let label = label.clone().unwrap_or_else(|| metric.clone());
                    (!pts.is_empty()).then_some(Curve { label, points: pts })
                })
                .collect();
            (!curves.is_empty()).then(|| Figure {
                metric: metric.clone(),
                x_key: x_key.clone(),
                curves,
            })
        })
        .collect()
}

/// The figure of a summary array (`profiles` of the study file): one curve
/// per point, element k at `xs[curve][k]`, mean ± s.e. over the point's
/// replicas; `x_label` names the abscissa.
pub fn profile_figure(
    study: &Study,
    path: &str,
    (x_label, xs): (&str, &[Vec<f64>]),
    means: &[(usize, Vec<Aggregate>)],
) -> Option<Figure> {
    let curves: Vec<Curve> = means
        .iter()
        .zip(xs)
        .map(|((p, stats), x)| {
            let label = point_label(study, *p, &study.keys);
            Curve {
                label: if label.is_empty() {
                    path.to_string()
                } else {
                    label
                },
                points: stats
                    .iter()
                    .zip(x)
                    .map(|(&s, &x)| PlotPoint { x, stats: s })
                    .collect(),
            }
        })
        .collect();
    (!curves.is_empty()).then(|| Figure {
        metric: path.to_string(),
        x_key: x_label.to_string(),
        curves,
    })
}

/// The points of each value of `key` in first-seen order, labelled
/// `key = value`; one unlabelled group of every point without a key.
fn curve_groups(study: &Study, keys: &[String]) -> Vec<(Option<String>, Vec<usize>)> {
    let all: Vec<usize> = (0..study.points.len()).collect();
    if keys.is_empty() {
        return vec![(None, all)];
    }
    let mut groups: Vec<(Option<String>, Vec<usize>)> = Vec::new();
    for p in all {
        let label = Some(point_label(study, p, keys));
        match groups.iter_mut().find(|(l, _)| *l == label) {
            Some((_, points)) => points.push(p),
            None => groups.push((label, vec![p])),
        }
    }
    groups
}

/// `key = value, ...` of point `p` for `keys`.
fn point_label(study: &Study, p: usize, keys: &[String]) -> String {
    keys.iter()
        .map(|key| {
            let value = study.points[p]
                .assignments
                .iter()
                .find(|(k, _)| k == key)
                .map(|(_, v)| super::plan::value_text(v))
                .unwrap_or_default();
            format!("{key} = {value}")
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The keys whose values split the points into curves: the second axis's
/// plot key, and the first axis's other keys where its plot key alone
/// repeats within a curve (variants of a key group at one abscissa, which
/// one line would zigzag through).
fn curve_keys(study: &Study) -> (Vec<String>, usize) {
    let mut keys: Vec<String> = study
        .spec
        .axis
        .get(1)
        .map(|a| a.plot_key())
        .into_iter()
        .collect();
    let shown = keys.len();
    let Some(first) = study.spec.axis.first() else {
        return (keys, shown);
    };
    let x_key = first.plot_key();
    let repeats = curve_groups(study, &keys).iter().any(|(_, points)| {
        let mut xs: Vec<String> = points
            .iter()
            .map(|&p| point_label(study, p, std::slice::from_ref(&x_key)))
            .collect();
        xs.sort();
        xs.windows(2).any(|w| w[0] == w[1])
    });
    if repeats {
        keys.extend(first.key_list().into_iter().filter(|k| *k != x_key));
    }
    (keys, shown)
}

/// Shorter legend labels for curves split by variant keys: the first
/// `shown` keys always, the others only where the curve's value is not the
/// most common one over the points (the variants of a baseline).
fn variant_labels(
    study: &Study,
    groups: &mut [(Option<String>, Vec<usize>)],
    keys: &[String],
    shown: usize,
) {
    let first_point: Vec<usize> = groups.iter().map(|(_, pts)| pts[0]).collect();
    let label_of = |p: usize, k: &String| point_label(study, p, std::slice::from_ref(k));
    // The most common value over every point (ties: the first seen).
    let modal: Vec<String> = keys
        .iter()
        .map(|k| {
            let values: Vec<String> = (0..study.points.len()).map(|p| label_of(p, k)).collect();
            let count = |v: &String| values.iter().filter(|w| *w == v).count();
            let mut best = values.first().cloned().unwrap_or_default();
            for v in &values {
                if count(v) > count(&best) {
                    best = v.clone();
                }
            }
            best
        })
        .collect();
    for ((label, _), &p) in groups.iter_mut().zip(&first_point) {
        let parts: Vec<String> = keys
            .iter()
            .enumerate()
            .map(|(i, k)| (i, label_of(p, k)))
            .filter(|(i, v)| *i < shown || *v != modal[*i])
            .map(|(_, v)| v)
            .collect();
        // The baseline: its values when they are few, else what they are.
        *label = Some(match (parts.is_empty(), keys.len() - shown <= 2) {
            (false, _) => parts.join(", "),
            (true, true) => modal[shown..].join(", "),
            (true, false) => "the most common value of every key".into(),
        });
    }
}

/// Curve colours (colour-blind safe, Okabe–Ito), reused in order.
pub const COLOURS: [[u8; 3]; 7] = [
    [0, 114, 178],
    [213, 94, 0],
    [0, 158, 115],
    [204, 121, 167],
    [230, 159, 0],
    [86, 180, 233],
    [0, 0, 0],
];

/// Figure size in pixels.
const SIZE: (u32, u32) = (720, 480);

/// The one font of the figures (DejaVu Sans, `fonts/LICENSE`), so text
/// renders the same on every machine without system fonts.
static FONT: &[u8] = include_bytes!("fonts/DejaVuSans.ttf");

fn register_font() -> Result<(), StudyError> {
    static REGISTERED: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).is_ok()
    });
    ok.then_some(())
        .ok_or_else(|| StudyError::BadArgument("the figures' font does not load".into()))
}

/// Writes `<dir>/<metric>.svg` and `.png` for every figure; returns the paths.
pub fn write_figures(figures: &[Figure], dir: &Path) -> Result<Vec<PathBuf>, StudyError> {
    register_font()?;
    create_dir(dir)?;
    let mut written = Vec::new();
    for f in figures {
        let svg = dir.join(format!("{}.svg", f.metric));
        draw(SVGBackend::new(&svg, SIZE).into_drawing_area(), f).map_err(|e| failed(&svg, e))?;
        let png = dir.join(format!("{}.png", f.metric));
        draw(BitMapBackend::new(&png, SIZE).into_drawing_area(), f).map_err(|e| failed(&png, e))?;
        written.extend([svg, png]);
    }
    Ok(written)
}

fn failed(path: &Path, message: String) -> StudyError {
    StudyError::Write {
        path: path.to_owned(),
        source: std::io::Error::other(message),
    }
}

/// One figure: mesh, a line with markers and ±1 s.e. bars per curve, legend.
fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, f: &Figure) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let ((x0, x1), (y0, y1)) = f.bounds();
    let mut chart = ChartBuilder::on(&root)
        .caption(format!("{} (mean ± 1 s.e.)", f.metric), ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(f.x_key.as_str())
        .y_desc(f.metric.as_str())
        .light_line_style(WHITE.mix(0.0))
        .draw()
        .map_err(err)?;
    for (k, c) in f.curves.iter().enumerate() {
        let [r, g, b] = COLOURS[k % COLOURS.len()];
        let colour = RGBColor(r, g, b);
        let line: Vec<(f64, f64)> = c.points.iter().map(|p| (p.x, p.stats.mean)).collect();
        chart
            .draw_series(LineSeries::new(line.clone(), colour.stroke_width(2)))
            .map_err(err)?
            .label(c.label.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        let bars = c.points.iter().map(|p| {
            let (lo, hi) = p.bar();
            ErrorBar::new_vertical(p.x, lo, p.stats.mean, hi, colour.stroke_width(1), 8)
        });
        chart.draw_series(bars).map_err(err)?;
        // Markers only where they do not crowd (not on a 100-bin profile).
        if line.len() <= 32 {
            chart
                .draw_series(line.iter().map(|&xy| Circle::new(xy, 4, colour.filled())))
                .map_err(err)?;
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(err)?;
    root.present().map_err(err)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::{RunRef, RunStatus};

    /// φ ∈ {1.5, 2} × U ∈ {0.16, 0.32} × 2 replicas, metric value 10 p + r.
    fn two_axis_study() -> (Study, Vec<RunRow>, tempfile::TempDir) {
        let dir = tempfile::tempdir().unwrap();
        let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/intruder.toml");
        let text = format!(
            "scenario = {scenario:?}\nreplicas = 2\nmetrics = [\"slip_lower\"]\n\
             [[axis]]\nkey = \"intruder.0.size_ratio\"\nvalues = [1.5, 2.0]\n\
             [[axis]]\nkeys = [\"walls.lower_velocity\", \"walls.upper_velocity\"]\n\
             plot = \"walls.upper_velocity\"\nvalues = [[-0.16, 0.16], [-0.32, 0.32]]\n"
        );
        let path = dir.path().join("two.toml");
        std::fs::write(&path, text).unwrap();
        let study = Study::load(&path).unwrap();
        let rows = (0..4)
            .flat_map(|point| {
                (0..2).map(move |replica| RunRow {
                    run: RunRef { point, replica },
                    status: RunStatus::Done,
                    timing: None,
                    metrics: vec![Some(10.0 * point as f64 + replica as f64)],
                })
            })
            .collect();
        (study, rows, dir)
    }

    #[test]
    fn one_curve_per_second_axis_value_with_mean_and_standard_error() {
        let (study, rows, _dir) = two_axis_study();
        let figs = figures(&study, &rows);
        assert_eq!(figs.len(), 1);
        let f = &figs[0];
        assert_eq!(f.x_key, "intruder.0.size_ratio");
        let labels: Vec<&str> = f.curves.iter().map(|c| c.label.as_str()).collect();
        assert_eq!(
            labels,
            ["walls.upper_velocity = 0.16", "walls.upper_velocity = 0.32"]
        );
        // Points are product-ordered: p = 2 i_phi + i_U. Values 10 p + {0, 1}:
        // mean 10 p + 0.5, sd 1/sqrt 2, s.e. 1/2.
        for (k, c) in f.curves.iter().enumerate() {
            let xs: Vec<f64> = c.points.iter().map(|p| p.x).collect();
            assert_eq!(xs, [1.5, 2.0]);
            for (i, p) in c.points.iter().enumerate() {
                let point = 2 * i + k;
                assert!((p.stats.mean - (10.0 * point as f64 + 0.5)).abs() < 1e-12);
                assert!((p.stats.sem - 0.5).abs() < 1e-12, "{}", p.stats.sem);
                assert_eq!(p.stats.n, 2);
                let (lo, hi) = p.bar();
                assert!((hi - lo - 1.0).abs() < 1e-12);
            }
        }
        let ((x0, x1), (y0, y1)) = f.bounds();
        assert!(x0 < 1.5 && x1 > 2.0 && y0 < 0.0 && y1 > 31.0);
    }

    #[test]
    fn variants_of_a_key_group_at_one_abscissa_are_separate_curves() {
        let dir = tempfile::tempdir().unwrap();
        let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/annulus.toml");
        let text = format!(
            "scenario = {scenario:?}\nmetrics = [\"bed_height\"]\n[[axis]]\n\
             keys = [\"packing.bed_height_d\", \"walls.arrangement\"]\n\
             values = [[8.0, \"square\"], [6.0, \"square\"], [8.0, \"triangular\"]]\n"
        );
        let path = dir.path().join("variants.toml");
        std::fs::write(&path, text).unwrap();
        let study = Study::load(&path).unwrap();
        let rows: Vec<RunRow> = (0..3)
            .map(|point| RunRow {
                run: RunRef { point, replica: 0 },
                status: RunStatus::Done,
                timing: None,
                metrics: vec![Some(point as f64)],
            })
            .collect();
        let f = &figures(&study, &rows)[0];
        let curves: Vec<(&str, Vec<f64>)> = f
            .curves
            .iter()
            .map(|c| (c.label.as_str(), c.points.iter().map(|p| p.x).collect()))
            .collect();
        assert_eq!(
            curves,
            [
                ("walls.arrangement = square", vec![6.0, 8.0]),
                ("walls.arrangement = triangular", vec![8.0]),
            ]
        );
    }

    #[test]
    fn figures_write_svg_and_png() {
        let (study, rows, dir) = two_axis_study();
        let files = write_figures(&figures(&study, &rows), dir.path()).unwrap();
        assert_eq!(files.len(), 2);
        let svg = std::fs::read_to_string(&files[0]).unwrap();
        assert!(svg.contains("<svg") && svg.contains("walls.upper_velocity = 0.32"));
        let png = std::fs::read(&files[1]).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    }
}
