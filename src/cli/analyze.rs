//! `granular analyze FILE.rrd [FILE.from<step>.rrd ...]` or
//! `granular analyze --table FILE`: the SPEC §6 post-processing of one run's
//! recordings or of a trajectory table, printed, written back into a
//! recording with the same recording id, and written as TOML numbers
//! ([`analysis_toml`]). The inputs are read by [`crate::analysis::input`].

use super::CliError;
use crate::analysis::input::{Delimiter, RecordedInput, TableColumns, from_recordings, from_table};
use crate::analysis::pipeline::{
    AnalysisResults, Headline, HistogramResult, IntruderResults, SecondaryFlowResults, analyse,
    analysis_toml,
};
use crate::record::layout;
use crate::record::reader::Recording;
use crate::record::{Recorder, RecorderOptions};
use std::path::{Path, PathBuf};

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
    if let Some(h) = &i.y_star_histogram {
        rec.log_histogram(
            &format!("{a}/intruder/y_star_histogram"),
            &counts(h),
            (0.0, 1.0),
        )
        .map_err(record_error)?;
    }
    if let Some(h) = &i.v_y_histogram {
        rec.log_histogram(
            &format!("{a}/intruder/v_y_histogram"),
            &counts(h),
            (-1.0, 1.0),
        )
        .map_err(record_error)?;
    }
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

/// Arguments of `granular analyze`.
#[derive(clap::Args, Debug, Clone)]
pub struct AnalyzeArgs {
    /// Recording file(s) of one run, in order: the run, then its resumed
    /// continuation(s); series are merged by step (a later file's samples
    /// replace the earlier file's from its first step on).
    #[arg(required_unless_present = "table", conflicts_with = "table")]
    pub files: Vec<PathBuf>,
    /// Plain table of a trajectory instead (CSV or whitespace; `#` comments;
    /// a non-numeric first line is a header), e.g. LAMMPS `fix print` output.
    #[arg(long, value_name = "FILE")]
    pub table: Option<PathBuf>,
    /// Table column of the time [s] (columns are numbered from 1).
    #[arg(long, value_name = "N", default_value_t = 1, requires = "table")]
    pub time_col: usize,
    /// Table column of the intruder position Y [m].
    #[arg(long, value_name = "N", default_value_t = 2, requires = "table")]
    pub y_col: usize,
    /// Table column of V_y [m/s] (optional).
    #[arg(long, value_name = "N", requires = "table")]
    pub vy_col: Option<usize>,
    /// Table column of F_y [N] (optional).
    #[arg(long, value_name = "N", requires = "table")]
    pub fy_col: Option<usize>,
    /// Table field separator: auto, whitespace, comma, tab, semicolon or one character.
    #[arg(long, value_name = "SEP", default_value = "auto", requires = "table")]
    pub delimiter: Delimiter,
    /// Particle diameter d [m] of a table (RMS Y / d; default 0.02).
    #[arg(long, value_name = "M", requires = "table")]
    pub diameter: Option<f64>,
    /// Velocity scale U [m/s] of a table (V_y / U; default 1).
    #[arg(long, value_name = "U", requires = "table")]
    pub velocity_scale: Option<f64>,
    /// Force scale [N] of a table (F_y*; default 1).
    #[arg(long, value_name = "F", requires = "table")]
    pub force_scale: Option<f64>,
    /// Output recording (default FIRST.analysis.rrd; numbers in FIRST.analysis.toml).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

impl AnalyzeArgs {
    fn columns(&self) -> TableColumns {
        TableColumns {
            time: self.time_col,
            y: self.y_col,
            v_y: self.vy_col,
            f_y: self.fy_col,
            delimiter: self.delimiter,
            diameter: self.diameter,
            velocity_scale: self.velocity_scale,
            force_scale: self.force_scale,
        }
    }

    /// The input and the file the output is named after.
    fn read(&self) -> Result<(RecordedInput, PathBuf), CliError> {
        if let Some(table) = &self.table {
            return Ok((from_table(table, &self.columns())?, table.clone()));
        }
        let recordings = self
            .files
            .iter()
            .map(|f| Recording::open(f.as_path()))
            .collect::<Result<Vec<_>, _>>()?;
        Ok((from_recordings(&recordings)?, self.files[0].clone()))
    }
}

/// Prints the headline numbers and what was missing.
fn print_summary(shown: &str, h: &Headline, missing: &[String]) {
    println!("analysis of {shown}");
    let show = |name: &str, v: Option<f64>| match v {
        Some(v) => println!("  {name:28} {v:.5}"),
        None => println!("  {name:28} -"),
    };
    let ci = |low: Option<f64>, high: Option<f64>| {
        if let Some((l, h)) = low.zip(high) {
            println!("  {:28} [{l:.5}, {h:.5}]", "  95 % CI");
        }
    };
    show("Hurst exponent (spectral)", h.hurst);
    ci(h.hurst_ci_low, h.hurst_ci_high);
    show("Hurst exponent (wavelet)", h.hurst_wavelet);
    ci(h.hurst_wavelet_ci_low, h.hurst_wavelet_ci_high);
    show("spectral exponent beta", h.spectral_beta);
    show("RMS Y / d", h.rms_y_over_d);
    show("RMS V_y / U", h.rms_v_y);
    show("RMS F_y* (contacts)", h.rms_f_y_nonzero);
    show("D_y [m^2/s]", h.diffusion_y);
    show("V_y(x) wavelength / d", h.vy_wavelength_d);
    show("V_y(x) dominant db3 detail level", h.vy_dwt_level);
    for m in missing {
        println!("  missing: {m}");
    }
}

/// `granular analyze FILE... | --table FILE [--out FILE.analysis.rrd]`.
pub fn analyze(args: &AnalyzeArgs) -> Result<(), CliError> {
    let (recorded, first) = args.read()?;
    let shown = match &args.table {
        Some(t) => t.display().to_string(),
        None => args
            .files
            .iter()
            .map(|f| f.display().to_string())
            .collect::<Vec<_>>()
            .join(" + "),
    };
    let mut results =
        analyse(&recorded.input).map_err(|e| CliError::BadArgument(format!("{shown}: {e}")))?;
    let mut missing = recorded.missing.clone();
    missing.append(&mut results.missing);
    results.missing = missing;
    print_summary(&shown, &Headline::of(&results), &results.missing);
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| first.with_extension("analysis.rrd"));
    write_results(&out, &recorded.recording_id, recorded.last_step, &results)?;
    let summary = out.with_extension("toml");
    std::fs::write(&summary, analysis_toml(&results))
        .map_err(|e| CliError::BadArgument(format!("cannot write {}: {e}", summary.display())))?;
    println!("  recording                    {}", out.display());
    println!("  numbers                      {}", summary.display());
    Ok(())
}
