//! The post-processing of SPEC §6 applied to the series a run records:
//! intruder Y(t), V_y(t), F_y(t) and the secondary-flow profile V_y(x).
//! Plain data in, plain (serialisable) results out; `granular analyze` reads
//! the inputs from a recording and writes these results back.

use super::autocorrelation::{Normalisation, autocorrelation, dominant_period_in_range};
use super::cwt::{CwtBoundary, MorletWavelet, continuous_wavelet_transform, log_spaced_scales};
use super::dwt::{
    Daubechies, ExtensionMode, max_level, reconstruct_approximation, reconstruct_detail, wavedec,
};
use super::hurst::{
    HurstEstimate, WaveletHurst, WaveletHurstOptions, spectral_hurst_estimate, wavelet_hurst,
};
use super::msd::{diffusion_coefficient, mean_square_displacement};
use super::spectrum::{Binning, Window, power_spectral_density, spectral_slope};
use super::stats::{histogram_uniform, rms, rms_nonzero};
use super::{AnalysisError, Result};
use serde::{Deserialize, Serialize};

/// Intruder series sampled every `dt` seconds.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct IntruderSeries {
    /// Sample spacing [s].
    pub dt: f64,
    /// Gap position Y [m].
    pub y: Vec<f64>,
    /// Normalised gap position Y*.
    pub y_star: Vec<f64>,
    /// V_y / U.
    pub v_y: Vec<f64>,
    /// F_y / (rho d^4 (U/H)^2); 0 where the intruder has no contact.
    pub f_y: Vec<f64>,
}

/// What the analysis works on.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AnalysisInput {
    pub intruder: Option<IntruderSeries>,
    /// Long-term V_y(x) / U with its strip spacing in particle diameters.
    pub vy_of_x: Option<(Vec<f64>, f64)>,
    /// Particle diameter d [m] (for Y in d).
    pub diameter: f64,
    /// Frequency band [Hz] of the spectral slope fit; None = `[10/T, 1/(20 dt)]`.
    pub band: Option<(f64, f64)>,
}

/// Spectrum of Y(t) and its log-log slope.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SpectrumResult {
    pub frequency: Vec<f64>,
    pub power: Vec<f64>,
    pub band: (f64, f64),
    pub slope: f64,
    pub beta: f64,
    /// `H` from `S ~ 1/f^(2H+1)`.
    pub hurst: f64,
    /// `H` with its 95 % CI from the slope's standard error,
    /// `H ± t_{0.975, m-2} se(slope) / 2` over the `m` log bins.
    pub estimate: HurstEstimate,
}

/// Histogram on fixed bins.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HistogramResult {
    pub edges: Vec<f64>,
    pub counts: Vec<u64>,
}

/// Results of the intruder series; `None` where the series was not there.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct IntruderResults {
    pub samples: usize,
    pub spectrum: Option<SpectrumResult>,
    /// Abry–Veitch (db3) Hurst exponent of Y(t) with its 95 % CI.
    pub wavelet_hurst: Option<WaveletHurst>,
    /// Y* histogram, 100 bins on [0, 1].
    pub y_star_histogram: Option<HistogramResult>,
    /// V_y / U histogram, 50 bins on [-1, 1].
    pub v_y_histogram: Option<HistogramResult>,
    /// RMS of Y about its mean, in d.
    pub rms_y_over_d: f64,
    pub rms_v_y: Option<f64>,
    /// RMS of F_y over samples with a contact.
    pub rms_f_y_nonzero: Option<f64>,
    /// `<dY^2>` [m^2] at lags `dt, 2 dt, ...`.
    pub msd_y: Vec<f64>,
    /// `D_y` [m^2/s] from `<dY^2> = 2 D_y t` over the second half of the lags.
    pub diffusion_y: Option<f64>,
}

/// Results of the secondary flow profile V_y(x).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SecondaryFlowResults {
    pub spacing_d: f64,
    /// Biased autocorrelation of V_y(x), lags in strips.
    pub autocorrelation: Vec<f64>,
    /// Dominant wavelength from the FFT of the autocorrelation [d].
    pub wavelength_d: Option<f64>,
    /// db3 approximations A1..A5 and details D1..D5 at full length (as `wrcoef`).
    pub approximations: Vec<Vec<f64>>,
    pub details: Vec<Vec<f64>>,
    /// The detail level j (1..5) of largest energy `sum D_j^2`: the DWT's
    /// periodicity (SPEC §7.3: D5, D3, D2 at 2U/H = 1, 2, 4 1/s); level j
    /// holds periods of 2^j to 2^(j+1) strips.
    pub dominant_detail_level: Option<usize>,
    /// Complex Morlet (cmor1.5-1) scalogram: `scales` (in strips) x positions, row-major.
    pub scales: Vec<f64>,
    pub scalogram: Vec<f64>,
}

/// Everything `granular analyze` computes.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct AnalysisResults {
    /// What was not there or could not be analysed, human-readable.
    pub missing: Vec<String>,
    pub intruder: Option<IntruderResults>,
    pub secondary_flow: Option<SecondaryFlowResults>,
}

fn histogram_result(data: &[f64], min: f64, max: f64, bins: usize) -> Result<HistogramResult> {
    let h = histogram_uniform(data, min, max, bins)?;
    Ok(HistogramResult {
        edges: h.edges.clone(),
        counts: h.counts.clone(),
    })
}

/// Spectrum of Y(t) and its log-log slope over `band` (default
/// `[10/T, 1/(20 dt)]`, log-binned, Hann window).
fn spectrum_of(s: &IntruderSeries, band: Option<(f64, f64)>) -> Result<SpectrumResult> {
    let record = s.y.len() as f64 * s.dt;
    let band = band.unwrap_or((10.0 / record, 1.0 / (20.0 * s.dt)));
    let spectrum = power_spectral_density(&s.y, s.dt, Window::Hann)?;
    let binning = Binning::Logarithmic {
        bins_per_decade: 10,
    };
    let fit = spectral_slope(&spectrum, band.0, band.1, binning)?;
    Ok(SpectrumResult {
        frequency: spectrum.frequency,
        power: spectrum.power,
        band,
        slope: fit.slope,
        beta: fit.beta,
        hurst: fit.hurst,
        estimate: spectral_hurst_estimate(fit.hurst, &fit.fit),
    })
}

/// `Some(f(data))` for a non-empty series; the reason otherwise (or on failure).
fn if_present<T>(
    name: &str,
    data: &[f64],
    notes: &mut Vec<String>,
    f: impl FnOnce(&[f64]) -> Result<T>,
) -> Option<T> {
    if data.is_empty() {
        notes.push(format!("{name}: no samples"));
        return None;
    }
    f(data).map_err(|e| notes.push(format!("{name}: {e}"))).ok()
}

/// Intruder analyses of SPEC §6: PSD + Hurst (spectral and wavelet), histograms,
/// RMS, MSD, with a note for each analysis whose series was empty or failed.
pub fn analyse_intruder_noted(
    s: &IntruderSeries,
    diameter: f64,
    band: Option<(f64, f64)>,
) -> Result<(IntruderResults, Vec<String>)> {
    if s.y.len() < 16 {
        return Err(AnalysisError::TooShort {
            what: "intruder series",
            needed: 16,
            got: s.y.len(),
        });
    }
    let mut notes = Vec::new();
    let spectrum = if_present("spectral Hurst of Y", &s.y, &mut notes, |_| {
        spectrum_of(s, band)
    });
    let wavelet = if_present("wavelet Hurst of Y", &s.y, &mut notes, |y| {
        wavelet_hurst(y, &WaveletHurstOptions::default())
    });
    let mean_y = s.y.iter().sum::<f64>() / s.y.len() as f64;
    let dev: Vec<f64> = s.y.iter().map(|y| y - mean_y).collect();
    let max_lag = (s.y.len() / 4).max(1);
    let msd_y = mean_square_displacement(&s.y, max_lag)?;
    let diffusion_y = if max_lag >= 8 {
        diffusion_coefficient(&msd_y, s.dt, 1, max_lag / 2..=max_lag - 1)
            .ok()
            .map(|f| f.diffusion_coefficient)
    } else {
        None
    };
    let results = IntruderResults {
        samples: s.y.len(),
        spectrum,
        wavelet_hurst: wavelet,
        y_star_histogram: if_present("Y* histogram", &s.y_star, &mut notes, |v| {
            histogram_result(v, 0.0, 1.0, 100)
        }),
        v_y_histogram: if_present("V_y histogram", &s.v_y, &mut notes, |v| {
            histogram_result(v, -1.0, 1.0, 50)
        }),
        rms_y_over_d: rms(&dev)? / diameter,
        rms_v_y: if_present("RMS V_y", &s.v_y, &mut notes, rms),
        rms_f_y_nonzero: if_present("RMS F_y", &s.f_y, &mut notes, |f| {
            Ok(rms_nonzero(f).unwrap_or(0.0))
        }),
        msd_y,
        diffusion_y,
    };
    Ok((results, notes))
}

/// [`analyse_intruder_noted`] without the notes.
pub fn analyse_intruder(
    s: &IntruderSeries,
    diameter: f64,
    band: Option<(f64, f64)>,
) -> Result<IntruderResults> {
    analyse_intruder_noted(s, diameter, band).map(|(r, _)| r)
}

/// Secondary-flow analyses of SPEC §6: autocorrelation wavelength, db3 DWT
/// (5 levels, symmetric extension) and the Morlet scalogram of V_y(x).
pub fn analyse_secondary_flow(vy: &[f64], spacing_d: f64) -> Result<SecondaryFlowResults> {
    let n = vy.len();
    let autocorrelation = autocorrelation(vy, n - 1, Normalisation::Biased, true)?;
    let wavelength_d =
        dominant_period_in_range(vy, spacing_d, 2.0 * spacing_d, n as f64 * spacing_d)
            .ok()
            .map(|p| p.period);
    let levels = max_level(n, Daubechies::Db3).clamp(1, 5);
    let dec = wavedec(vy, Daubechies::Db3, levels, ExtensionMode::Symmetric)?;
    let approximations = (1..=levels)
        .map(|j| reconstruct_approximation(&dec, j))
        .collect::<Result<Vec<_>>>()?;
    let details = (1..=levels)
        .map(|j| reconstruct_detail(&dec, j))
        .collect::<Result<Vec<_>>>()?;
    let dominant_detail_level = dominant_level(&details);
    let scales = log_spaced_scales(2.0, (n as f64 / 2.0).max(3.0), 32)?;
    let wavelet = MorletWavelet::new(1.5, 1.0)?;
    let scalogram =
        continuous_wavelet_transform(vy, spacing_d, &scales, &wavelet, CwtBoundary::Periodic)?;
    Ok(SecondaryFlowResults {
        spacing_d,
        autocorrelation,
        wavelength_d,
        approximations,
        details,
        dominant_detail_level,
        scales,
        scalogram: scalogram.magnitude,
    })
}

/// 1 + the index of the detail of largest energy; `None` without energy.
fn dominant_level(details: &[Vec<f64>]) -> Option<usize> {
    let energy = |d: &Vec<f64>| d.iter().map(|x| x * x).sum::<f64>();
    details
        .iter()
        .enumerate()
        .map(|(j, d)| (j + 1, energy(d)))
        .filter(|(_, e)| *e > 0.0)
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(j, _)| j)
}

/// Runs every analysis whose input is present; `missing` names what could not run.
pub fn analyse(input: &AnalysisInput) -> Result<AnalysisResults> {
    let mut missing = Vec::new();
    let intruder = match &input.intruder {
        Some(s) => {
            let (r, notes) = analyse_intruder_noted(s, input.diameter, input.band)?;
            missing.extend(notes);
            Some(r)
        }
        None => {
            missing.push("intruder analyses: no intruder Y series".into());
            None
        }
    };
    let secondary_flow = match &input.vy_of_x {
        Some((v, dx)) => Some(analyse_secondary_flow(v, *dx)?),
        None => {
            missing.push("secondary-flow analyses: no V_y(x) profile".into());
            None
        }
    };
    Ok(AnalysisResults {
        missing,
        intruder,
        secondary_flow,
    })
}

/// The headline numbers of an analysis (the top of `.analysis.toml`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Headline {
    /// Spectral `H` from `S ~ 1/f^(2H+1)` and its 95 % CI.
    pub hurst: Option<f64>,
    pub hurst_ci_low: Option<f64>,
    pub hurst_ci_high: Option<f64>,
    /// Abry–Veitch (db3) `H` and its 95 % CI.
    pub hurst_wavelet: Option<f64>,
    pub hurst_wavelet_ci_low: Option<f64>,
    pub hurst_wavelet_ci_high: Option<f64>,
    pub spectral_beta: Option<f64>,
    pub rms_y_over_d: Option<f64>,
    pub rms_v_y: Option<f64>,
    pub rms_f_y_nonzero: Option<f64>,
    pub diffusion_y: Option<f64>,
    pub vy_wavelength_d: Option<f64>,
    /// The db3 detail level of largest energy in V_y(x) (1..5).
    pub vy_dwt_level: Option<f64>,
}

impl Headline {
    /// The headline numbers of `r`; `None` where an analysis did not run.
    pub fn of(r: &AnalysisResults) -> Self {
        let i = r.intruder.as_ref();
        let spectrum = i.and_then(|i| i.spectrum.as_ref()).map(|s| s.estimate);
        let wavelet = i.and_then(|i| i.wavelet_hurst.as_ref()).map(|w| w.estimate);
        Self {
            hurst: spectrum.map(|e| e.hurst),
            hurst_ci_low: spectrum.map(|e| e.ci_low),
            hurst_ci_high: spectrum.map(|e| e.ci_high),
            hurst_wavelet: wavelet.map(|e| e.hurst),
            hurst_wavelet_ci_low: wavelet.map(|e| e.ci_low),
            hurst_wavelet_ci_high: wavelet.map(|e| e.ci_high),
            spectral_beta: i.and_then(|i| i.spectrum.as_ref()).map(|s| s.beta),
            rms_y_over_d: i.map(|i| i.rms_y_over_d),
            rms_v_y: i.and_then(|i| i.rms_v_y),
            rms_f_y_nonzero: i.and_then(|i| i.rms_f_y_nonzero),
            diffusion_y: i.and_then(|i| i.diffusion_y),
            vy_wavelength_d: r.secondary_flow.as_ref().and_then(|s| s.wavelength_d),
            vy_dwt_level: r
                .secondary_flow
                .as_ref()
                .and_then(|s| s.dominant_detail_level)
                .map(|j| j as f64),
        }
    }
}

/// The text of `<out>.analysis.toml`: the [`Headline`] table, then the full results.
pub fn analysis_toml(results: &AnalysisResults) -> String {
    let mut text = toml::to_string(&Headline::of(results)).unwrap_or_default();
    text.push_str("\n# full results\n");
    text.push_str(&toml::to_string(results).unwrap_or_default());
    text
}
