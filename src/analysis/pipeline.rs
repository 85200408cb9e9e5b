//! The post-processing of SPEC §6 applied to the series a run records:
//! intruder Y(t), V_y(t), F_y(t) and the secondary-flow profile V_y(x).
//! Plain data in, plain (serialisable) results out; `granular analyze` reads
//! the inputs from a recording and writes these results back.

use super::autocorrelation::{Normalisation, autocorrelation, dominant_period_in_range};
use super::cwt::{CwtBoundary, MorletWavelet, continuous_wavelet_transform, log_spaced_scales};
use super::dwt::{
    Daubechies, ExtensionMode, max_level, reconstruct_approximation, reconstruct_detail, wavedec,
};
use super::msd::{diffusion_coefficient, mean_square_displacement};
use super::spectrum::{Binning, Window, power_spectral_density, spectral_slope};
use super::stats::{histogram_uniform, rms, rms_nonzero};
use super::{AnalysisError, Result};
use serde::Serialize;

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
}

/// Histogram on fixed bins.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HistogramResult {
    pub edges: Vec<f64>,
    pub counts: Vec<u64>,
}

/// Results of the intruder series.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct IntruderResults {
    pub samples: usize,
    pub spectrum: Option<SpectrumResult>,
    /// Y* histogram, 100 bins on [0, 1].
    pub y_star_histogram: HistogramResult,
    /// V_y / U histogram, 50 bins on [-1, 1].
    pub v_y_histogram: HistogramResult,
    /// RMS of Y about its mean, in d.
    pub rms_y_over_d: f64,
    pub rms_v_y: f64,
    /// RMS of F_y over samples with a contact.
    pub rms_f_y_nonzero: f64,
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
    /// Complex Morlet (cmor1.5-1) scalogram: `scales` (in strips) x positions, row-major.
    pub scales: Vec<f64>,
    pub scalogram: Vec<f64>,
}

/// Everything `granular analyze` computes.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct AnalysisResults {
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

/// Intruder analyses of SPEC §6: PSD + Hurst, histograms, RMS, MSD.
pub fn analyse_intruder(
    s: &IntruderSeries,
    diameter: f64,
    band: Option<(f64, f64)>,
) -> Result<IntruderResults> {
    if s.y.len() < 16 {
        return Err(AnalysisError::TooShort {
            what: "intruder series",
            needed: 16,
            got: s.y.len(),
        });
    }
    let record = s.y.len() as f64 * s.dt;
    let band = band.unwrap_or((10.0 / record, 1.0 / (20.0 * s.dt)));
    let spectrum = power_spectral_density(&s.y, s.dt, Window::Hann)?;
    let spectrum = match spectral_slope(
        &spectrum,
        band.0,
        band.1,
        Binning::Logarithmic {
            bins_per_decade: 10,
        },
    ) {
        Ok(fit) => Some(SpectrumResult {
            frequency: spectrum.frequency.clone(),
            power: spectrum.power.clone(),
            band,
            slope: fit.slope,
            beta: fit.beta,
            hurst: fit.hurst,
        }),
        Err(_) => None,
    };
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
    Ok(IntruderResults {
        samples: s.y.len(),
        spectrum,
        y_star_histogram: histogram_result(&s.y_star, 0.0, 1.0, 100)?,
        v_y_histogram: histogram_result(&s.v_y, -1.0, 1.0, 50)?,
        rms_y_over_d: rms(&dev)? / diameter,
        rms_v_y: rms(&s.v_y)?,
        rms_f_y_nonzero: rms_nonzero(&s.f_y).unwrap_or(0.0),
        msd_y,
        diffusion_y,
    })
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
        scales,
        scalogram: scalogram.magnitude,
    })
}

/// Runs every analysis whose input is present.
pub fn analyse(input: &AnalysisInput) -> Result<AnalysisResults> {
    Ok(AnalysisResults {
        intruder: input
            .intruder
            .as_ref()
            .map(|s| analyse_intruder(s, input.diameter, input.band))
            .transpose()?,
        secondary_flow: input
            .vy_of_x
            .as_ref()
            .map(|(v, dx)| analyse_secondary_flow(v, *dx))
            .transpose()?,
    })
}
