//! `study.rrd`: the study's [`Figure`]s drawn as 2-D plots for the Rerun
//! viewer (frame, ticks, one line with markers and ±1 s.e. bars per curve, a
//! legend), a table of the point means, and a blueprint with one view per
//! metric. Rerun's time-series view can only plot against a timeline, so a
//! metric against an axis value is drawn in a 2-D view, in a box of
//! [`WIDTH`] × 1 scene units with y up (the view's y points down).
//!
//! The file is a view of `aggregate.csv`, not a result: its row ids carry
//! wall-clock time, so it is not byte-identical between collects.

use super::StudyError;
use super::figures::{COLOURS, Figure};
use rerun::blueprint::{
    Blueprint, BlueprintActivation, BlueprintPanel, Grid, Horizontal, SelectionPanel,
    Spatial2DView, TextDocumentView, TimePanel,
};
use rerun::{EntityPath, EntityPathPart, LineStrips2D, Points2D, RecordingStream, TextDocument};
use std::path::Path;

/// Width of the plot box in scene units (height 1).
pub const WIDTH: f64 = 1.6;

/// Writes `path` from `figures` and the markdown `table`.
pub fn write_study_recording(
    path: &Path,
    study_name: &str,
    figures: &[Figure],
    table: &str,
) -> Result<(), StudyError> {
    let fail = |e: &dyn std::fmt::Display| StudyError::Write {
        path: path.to_owned(),
        source: std::io::Error::other(e.to_string()),
    };
    let rec = rerun::RecordingStreamBuilder::new("granular-study")
        .recording_id(format!("study-{study_name}"))
        .save(path)
        .map_err(|e| fail(&e))?;
    for f in figures {
        log_figure(&rec, f).map_err(|e| fail(&e))?;
    }
    rec.log_static("table", &TextDocument::from_markdown(table))
        .map_err(|e| fail(&e))?;
    blueprint(figures)
        .send(&rec, BlueprintActivation::default())
        .map_err(|e| fail(&e))?;
    rec.flush_blocking().map_err(|e| fail(&e))
}

/// The entity path `/plots/<metric>/<parts...>` (parts taken verbatim, so
/// dots in metric names need no escaping).
fn plot_path(metric: &str, parts: &[&str]) -> EntityPath {
    let head = ["plots", metric];
    EntityPath::new(
        head.iter()
            .chain(parts)
            .map(|p| EntityPathPart::new(*p))
            .collect(),
    )
}

/// Maps data coordinates to the scene: x into `[0, WIDTH]`, y into `[-1, 0]`.
struct Frame {
    x: (f64, f64),
    y: (f64, f64),
}

impl Frame {
    fn to_scene(&self, x: f64, y: f64) -> [f32; 2] {
        let sx = WIDTH * (x - self.x.0) / (self.x.1 - self.x.0);
        let sy = -(y - self.y.0) / (self.y.1 - self.y.0);
        [sx as f32, sy as f32]
    }
}

fn log_figure(rec: &RecordingStream, f: &Figure) -> rerun::RecordingStreamResult<()> {
    let (x, y) = f.bounds();
    let frame = Frame { x, y };
    log_axes(rec, f, &frame)?;
    for (k, c) in f.curves.iter().enumerate() {
        let [r, g, b] = COLOURS[k % COLOURS.len()];
        let colour = rerun::Color::from_rgb(r, g, b);
        let name = format!("curve{k}");
        let line: Vec<[f32; 2]> = c
            .points
            .iter()
            .map(|p| frame.to_scene(p.x, p.stats.mean))
            .collect();
        rec.log_static(
            plot_path(&f.metric, &[&name, "line"]),
            &LineStrips2D::new([line.clone()])
                .with_colors([colour])
                .with_radii([0.004]),
        )?;
        let cap = 0.012_f32;
        let bars: Vec<Vec<[f32; 2]>> = c
            .points
            .iter()
            .flat_map(|p| {
                let (lo, hi) = p.bar();
                let (a, b) = (frame.to_scene(p.x, lo), frame.to_scene(p.x, hi));
                [
                    vec![a, b],
                    vec![[a[0] - cap, a[1]], [a[0] + cap, a[1]]],
                    vec![[b[0] - cap, b[1]], [b[0] + cap, b[1]]],
                ]
            })
            .collect();
        rec.log_static(
            plot_path(&f.metric, &[&name, "error_bars"]),
            &LineStrips2D::new(bars)
                .with_colors([colour])
                .with_radii([0.002]),
        )?;
        // Hover labels: the number behind each marker.
        let labels = c.points.iter().map(|p| super::collect::mean_text(&p.stats));
        rec.log_static(
            plot_path(&f.metric, &[&name, "means"]),
            &Points2D::new(line)
                .with_colors([colour])
                .with_radii([0.012])
                .with_labels(labels)
                .with_show_labels(false),
        )?;
        let legend_at = [WIDTH as f32 + 0.15, -1.0 + 0.08 * k as f32];
        rec.log_static(
            plot_path(&f.metric, &[&name, "legend"]),
            &Points2D::new([legend_at])
                .with_colors([colour])
                .with_radii([0.015])
                .with_labels([c.label.clone()])
                .with_show_labels(true),
        )?;
    }
    Ok(())
}

/// The box, ticks, tick labels, the axis names and the title.
fn log_axes(rec: &RecordingStream, f: &Figure, frame: &Frame) -> rerun::RecordingStreamResult<()> {
    let w = WIDTH as f32;
    let mut strips = vec![vec![
        [0.0, 0.0],
        [w, 0.0],
        [w, -1.0],
        [0.0, -1.0],
        [0.0, 0.0],
    ]];
    let (mut at, mut labels) = (Vec::new(), Vec::new());
    for (v, text) in nice_ticks(frame.x.0, frame.x.1) {
        let [sx, _] = frame.to_scene(v, frame.y.0);
        strips.push(vec![[sx, 0.0], [sx, 0.02]]);
        at.push([sx, 0.05]);
        labels.push(text);
    }
    for (v, text) in nice_ticks(frame.y.0, frame.y.1) {
        let [_, sy] = frame.to_scene(frame.x.0, v);
        strips.push(vec![[0.0, sy], [-0.02, sy]]);
        at.push([-0.12, sy]);
        labels.push(text);
    }
    at.extend([[w / 2.0, 0.14], [0.0, -1.1], [w / 2.0, -1.25]]);
    labels.extend([
        f.x_key.clone(),
        f.metric.clone(),
        format!("{} against {} (mean ± 1 s.e.)", f.metric, f.x_key),
    ]);
    let grey = rerun::Color::from_rgb(90, 90, 90);
    rec.log_static(
        plot_path(&f.metric, &["axes"]),
        &LineStrips2D::new(strips)
            .with_colors([grey])
            .with_radii([0.002]),
    )?;
    rec.log_static(
        plot_path(&f.metric, &["axis_labels"]),
        &Points2D::new(at)
            .with_colors([grey])
            .with_radii([0.001])
            .with_labels(labels)
            .with_show_labels(true),
    )
}

/// About five ticks at 1, 2 or 5 × 10^k inside `[lo, hi]`, with labels
/// of as many decimals as the step needs.
pub fn nice_ticks(lo: f64, hi: f64) -> Vec<(f64, String)> {
    let span = hi - lo;
    if !(span > 0.0 && span.is_finite()) {
        return Vec::new();
    }
    let raw = span / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last)
        .map(|i| {
            let v = i as f64 * step;
            (v, format!("{v:.decimals$}"))
        })
        .collect()
}

/// One 2-D view per figure in a grid, beside the table of point means.
fn blueprint(figures: &[Figure]) -> Blueprint {
    let views: Vec<rerun::blueprint::ContainerLike> = figures
        .iter()
        .map(|f| {
            Spatial2DView::new(f.metric.as_str())
                .with_origin(plot_path(&f.metric, &[]))
                .into()
        })
        .collect();
    let table = TextDocumentView::new("point means").with_origin("table");
    let collapsed = || rerun::blueprint::components::PanelState::Collapsed;
    Blueprint::new(
        Horizontal::new([Grid::new(views).into(), table.into()]).with_column_shares([3.0, 1.0]),
    )
    .with_auto_views(false)
    .with_blueprint_panel(BlueprintPanel::from_state(collapsed()))
    .with_selection_panel(SelectionPanel::from_state(collapsed()))
    .with_time_panel(TimePanel::new().with_state(collapsed()))
}

#[cfg(test)]
mod tests {
    use super::nice_ticks;

    #[test]
    fn ticks_are_one_two_five_steps_inside_the_range() {
        let t: Vec<String> = nice_ticks(1.42, 3.08).into_iter().map(|t| t.1).collect();
        assert_eq!(t, ["1.5", "2.0", "2.5", "3.0"]);
        let t: Vec<f64> = nice_ticks(0.0, 1000.0).into_iter().map(|t| t.0).collect();
        assert_eq!(t, [0.0, 200.0, 400.0, 600.0, 800.0, 1000.0]);
        let t: Vec<String> = nice_ticks(0.9534, 0.9601)
            .into_iter()
            .map(|t| t.1)
            .collect();
        assert_eq!(t, ["0.954", "0.956", "0.958", "0.960"]);
        assert!(nice_ticks(1.0, 1.0).is_empty());
    }
}
