//! `granular analyze FILE.rrd`: the SPEC §6 post-processing of a recording,
//! printed, written back into a recording with the same recording id, and
//! written as TOML numbers.

use super::CliError;
use crate::analysis::pipeline::{
    AnalysisInput, AnalysisResults, HistogramResult, IntruderResults, IntruderSeries,
    SecondaryFlowResults, analyse,
};
use crate::record::layout::{self, scalar};
use crate::record::reader::Recording;
use crate::record::{Recorder, RecorderOptions};
use std::path::Path;

/// A value of the `/scenario/derived` table (`- name = value` lines).
fn derived_value(text: &str, name: &str) -> Option<f64> {
    text.lines().find_map(|l| {
        let (k, v) = l.trim_start_matches("- ").split_once(" = ")?;
        (k.trim() == name).then(|| v.trim().parse().ok()).flatten()
    })
}

/// Reads the inputs of the analysis from a recording with the layout's entity paths.
pub fn read_input(rec: &Recording) -> Result<(AnalysisInput, i64), CliError> {
    let derived = rec
        .text_document(layout::SCENARIO_DERIVED)
        .unwrap_or_default();
    let dt = derived_value(&derived, "dt_s");
    let diameter = derived_value(&derived, "diameter_m").unwrap_or(0.02);
    // V_y and F_y are recorded in m/s and N; the analysis works on V_y/U and F_y*.
    let u = derived_value(&derived, "velocity_scale_m_per_s").unwrap_or(1.0);
    let force_scale = derived_value(&derived, "force_scale_n").unwrap_or(1.0);
    let y = rec
        .scalar_series(scalar::INTRUDER_Y.path)
        .unwrap_or_default();
    let mut last_step = y.last().map(|s| s.0).unwrap_or(0);
    let intruder = if y.len() >= 16 {
        let dt = dt.ok_or_else(|| {
            CliError::BadArgument(format!(
                "{}: no dt_s in {}",
                rec.path().display(),
                layout::SCENARIO_DERIVED
            ))
        })?;
        let frame_steps = (y[1].0 - y[0].0).max(1) as f64;
        let values = |path: &str, scale: f64| -> Vec<f64> {
            rec.scalar_series(path)
                .unwrap_or_default()
                .into_iter()
                .map(|s| s.1 / scale)
                .collect()
        };
        Some(IntruderSeries {
            dt: dt * frame_steps,
            y: y.iter().map(|s| s.1).collect(),
            y_star: values(scalar::INTRUDER_Y_STAR.path, 1.0),
            v_y: values(scalar::INTRUDER_V_Y.path, u),
            f_y: values(scalar::INTRUDER_F_Y.path, force_scale),
        })
    } else {
        None
    };
    let vy = rec
        .bar_chart_at(layout::SECONDARY_VY_OF_X, i64::MAX)
        .unwrap_or_default();
    if let Some(e) = rec
        .entities()
        .iter()
        .find(|e| e.path == layout::SECONDARY_VY_OF_X)
    {
        last_step = last_step.max(e.step_range.map(|r| r.1).unwrap_or(0));
    }
    let lx_d = rec
        .bar_chart_abscissa_at(layout::SECONDARY_VY_OF_X, i64::MAX)
        .ok()
        .and_then(|x| (x.len() >= 2).then(|| x[1] - x[0]));
    let vy_of_x = (vy.len() >= 8).then(|| (vy, lx_d.unwrap_or(0.5)));
    if intruder.is_none() && vy_of_x.is_none() {
        return Err(CliError::BadArgument(format!(
            "{}: nothing to analyse (needs {} with >= 16 samples or {})",
            rec.path().display(),
            scalar::INTRUDER_Y.path,
            layout::SECONDARY_VY_OF_X
        )));
    }
    Ok((
        AnalysisInput {
            intruder,
            vy_of_x,
            diameter,
            band: None,
        },
        last_step,
    ))
}

/// A recording failure of `granular analyze`.
fn record_error(e: crate::record::RecordError) -> CliError {
    CliError::Run(crate::runner::RunError::Record(e))
}

/// Writes the results as BarCharts under `/analysis` at `step`.
fn write_results(
    out: &Path,
    recording_id: &str,
    step: i64,
    r: &AnalysisResults,
) -> Result<(), CliError> {
    let mut rec = Recorder::create_with(out, RecorderOptions::new(recording_id.to_string()))
        .map_err(crate::runner::RunError::from)?;
    rec.set_time(step.max(0) as u64, 0.0)
        .map_err(record_error)?;
    if let Some(i) = &r.intruder {
        write_intruder(&mut rec, i)?;
    }
    if let Some(s) = &r.secondary_flow {
        write_secondary_flow(&mut rec, s)?;
    }
    rec.log_text(
        "INFO",
        &format!(
            "analysis:\n{}",
            toml::to_string(&Headline::of(r)).unwrap_or_default()
        ),
    )
    .map_err(record_error)?;
    rec.finish().map_err(record_error)
}

/// The intruder results: log10 power spectrum (without f = 0), histograms
/// of Y* and V_y, MSD of Y.
fn write_intruder(rec: &mut Recorder, i: &IntruderResults) -> Result<(), CliError> {
    let a = layout::ANALYSIS;
    if let Some(s) = &i.spectrum {
        let log_power: Vec<f64> = s
            .power
            .iter()
            .skip(1)
            .map(|p| p.max(1e-300).log10())
            .collect();
        let f_max = s.frequency.last().copied().unwrap_or(1.0);
        rec.log_histogram(
            &format!("{a}/intruder/log10_power_spectrum"),
            &log_power,
            (s.frequency[1], f_max),
        )
        .map_err(record_error)?;
    }
    let counts = |h: &HistogramResult| h.counts.iter().map(|&c| c as f64).collect::<Vec<_>>();
    rec.log_histogram(
        &format!("{a}/intruder/y_star_histogram"),
        &counts(&i.y_star_histogram),
        (0.0, 1.0),
    )
    .map_err(record_error)?;
    rec.log_histogram(
        &format!("{a}/intruder/v_y_histogram"),
        &counts(&i.v_y_histogram),
        (-1.0, 1.0),
    )
    .map_err(record_error)?;
    rec.log_histogram(
        &format!("{a}/intruder/msd_y"),
        &i.msd_y,
        (0.0, i.msd_y.len() as f64),
    )
    .map_err(record_error)
}

/// The V_y(x) results: autocorrelation, DWT approximations and details
/// `A_j`, `D_j`, and the Morlet scalogram as a (scale, x) matrix.
fn write_secondary_flow(rec: &mut Recorder, s: &SecondaryFlowResults) -> Result<(), CliError> {
    let a = layout::ANALYSIS;
    let len = s.autocorrelation.len() as f64 * s.spacing_d;
    rec.log_histogram(
        &format!("{a}/secondary_flow/autocorrelation"),
        &s.autocorrelation,
        (0.0, len),
    )
    .map_err(record_error)?;
    for (j, (ap, de)) in s.approximations.iter().zip(&s.details).enumerate() {
        rec.log_histogram(
            &format!("{a}/secondary_flow/dwt/A{}", j + 1),
            ap,
            (0.0, len),
        )
        .map_err(record_error)?;
        rec.log_histogram(
            &format!("{a}/secondary_flow/dwt/D{}", j + 1),
            de,
            (0.0, len),
        )
        .map_err(record_error)?;
    }
    if !s.scales.is_empty() {
        let shape = [s.scales.len(), s.scalogram.len() / s.scales.len()];
        rec.log_matrix(
            &format!("{a}/secondary_flow/morlet_scalogram"),
            shape,
            &s.scalogram,
            ["scale", "x"],
        )
        .map_err(record_error)?;
    }
    Ok(())
}

/// The headline numbers of an analysis.
#[derive(serde::Serialize)]
struct Headline {
    hurst: Option<f64>,
    spectral_beta: Option<f64>,
    rms_y_over_d: Option<f64>,
    rms_v_y: Option<f64>,
    rms_f_y_nonzero: Option<f64>,
    diffusion_y: Option<f64>,
    vy_wavelength_d: Option<f64>,
}

impl Headline {
    fn of(r: &AnalysisResults) -> Self {
        let i = r.intruder.as_ref();
        let spectrum = i.and_then(|i| i.spectrum.as_ref());
        Self {
            hurst: spectrum.map(|s| s.hurst),
            spectral_beta: spectrum.map(|s| s.beta),
            rms_y_over_d: i.map(|i| i.rms_y_over_d),
            rms_v_y: i.map(|i| i.rms_v_y),
            rms_f_y_nonzero: i.map(|i| i.rms_f_y_nonzero),
            diffusion_y: i.and_then(|i| i.diffusion_y),
            vy_wavelength_d: r.secondary_flow.as_ref().and_then(|s| s.wavelength_d),
        }
    }
}

/// `granular analyze FILE [--out FILE.analysis.rrd]`.
pub fn analyze(file: &Path, out: Option<&Path>) -> Result<(), CliError> {
    let rec = Recording::open(file)?;
    let (input, step) = read_input(&rec)?;
    let results =
        analyse(&input).map_err(|e| CliError::BadArgument(format!("{}: {e}", file.display())))?;
    let headline = Headline::of(&results);
    println!("analysis of {}", file.display());
    let show = |name: &str, v: Option<f64>| match v {
        Some(v) => println!("  {name:28} {v:.5}"),
        None => println!("  {name:28} -"),
    };
    show("Hurst exponent of Y(t)", headline.hurst);
    show("spectral exponent beta", headline.spectral_beta);
    show("RMS Y / d", headline.rms_y_over_d);
    show("RMS V_y / U", headline.rms_v_y);
    show("RMS F_y* (contacts)", headline.rms_f_y_nonzero);
    show("D_y [m^2/s]", headline.diffusion_y);
    show("V_y(x) wavelength / d", headline.vy_wavelength_d);
    let out = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| file.with_extension("analysis.rrd"));
    write_results(&out, &rec.store_id().1, step, &results)?;
    let summary = out.with_extension("toml");
    let mut text = toml::to_string(&headline).unwrap_or_default();
    text.push_str(&format!(
        "\n# full results\n{}",
        toml::to_string(&results).unwrap_or_default()
    ));
    std::fs::write(&summary, text)
        .map_err(|e| CliError::BadArgument(format!("cannot write {}: {e}", summary.display())))?;
    println!("  recording                    {}", out.display());
    println!("  numbers                      {}", summary.display());
    Ok(())
}
