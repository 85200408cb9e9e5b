//! Autocorrelation and dominant period (SPEC section 6).
//!
//! For `N` samples `f_t` (mean removed on request),
//!
//! ```text
//! biased:    R(tau) = (1/N)         sum_{t=0}^{N-1-tau} f_t f_{t+tau}
//! unbiased:  R(tau) = (1/(N - tau)) sum_{t=0}^{N-1-tau} f_t f_{t+tau}
//! ```
//!
//! The biased form is the source's `R(tau) = (1/T) sum f(t) f(t+tau)`; it is
//! positive semi-definite and its Fourier transform is the periodogram.
//! [`autocorrelation`] computes it in `O(N log N)` through the
//! Wiener–Khinchin theorem with zero padding to at least `2N - 1` (so the
//! circular correlation equals the linear one);
//! [`autocorrelation_direct`] is the `O(N * max_lag)` reference sum.
//!
//! The dominant period ([`dominant_period`]) is found, as in the source,
//! from the Fourier transform of the biased autocorrelation
//! (Blackman–Tukey estimate `P(f) = dt sum_{|tau|<N} R(tau) e^(-2 pi i f tau dt)`),
//! evaluated on a grid oversampled at least 4× by zero padding, with the
//! highest peak refined by parabolic interpolation through its two
//! neighbours. The result is in the caller's units of `sample_spacing`
//! (e.g. particle diameters for `V_y(x)`).

use rustfft::FftPlanner;
use rustfft::num_complex::Complex;

use super::error::{AnalysisError, Result, require_positive, require_series};

/// Normalisation of the lagged sum.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Normalisation {
    /// Divide by `N` (the source's `1/T`).
    #[default]
    Biased,
    /// Divide by the number of products `N - tau`.
    Unbiased,
}

fn check_lag(series: &[f64], max_lag: usize) -> Result<()> {
    require_series("autocorrelation", series, 1)?;
    if max_lag >= series.len() {
        return Err(AnalysisError::InvalidParameter {
            name: "max_lag",
            reason: "must be smaller than the series length",
        });
    }
    Ok(())
}

fn offset(series: &[f64], remove_mean: bool) -> f64 {
    if remove_mean {
        series.iter().sum::<f64>() / series.len() as f64
    } else {
        0.0
    }
}

fn normalise(lagged_sums: &mut [f64], n: usize, normalisation: Normalisation) {
    for (tau, r) in lagged_sums.iter_mut().enumerate() {
        *r /= match normalisation {
            Normalisation::Biased => n as f64,
            Normalisation::Unbiased => (n - tau) as f64,
        };
    }
}

/// `R(tau)` for `tau = 0..=max_lag` by FFT (zero-padded, so exact up to
/// rounding). `max_lag` must be `< series.len()`.
pub fn autocorrelation(
    series: &[f64],
    max_lag: usize,
    normalisation: Normalisation,
    remove_mean: bool,
) -> Result<Vec<f64>> {
    correlate(series, max_lag, normalisation, remove_mean, fft_lagged_sums)
}

/// `R(tau)` for `tau = 0..=max_lag` by the direct lagged sum
/// (`O(N * max_lag)`; reference for [`autocorrelation`]).
pub fn autocorrelation_direct(
    series: &[f64],
    max_lag: usize,
    normalisation: Normalisation,
    remove_mean: bool,
) -> Result<Vec<f64>> {
    correlate(
        series,
        max_lag,
        normalisation,
        remove_mean,
        direct_lagged_sums,
    )
}

/// Checks `max_lag`, removes the mean if asked, and normalises the lagged
/// sums `sum_t (f_t - mean)(f_{t+tau} - mean)` that `lagged_sums(series,
/// max_lag, mean)` gives.
fn correlate(
    series: &[f64],
    max_lag: usize,
    normalisation: Normalisation,
    remove_mean: bool,
    lagged_sums: fn(&[f64], usize, f64) -> Vec<f64>,
) -> Result<Vec<f64>> {
    check_lag(series, max_lag)?;
    let mean = offset(series, remove_mean);
    let mut r = lagged_sums(series, max_lag, mean);
    normalise(&mut r, series.len(), normalisation);
    Ok(r)
}

/// Lagged sums by Wiener–Khinchin: the inverse FFT of `|F|^2`, zero-padded
/// to at least `2N - 1` points.
fn fft_lagged_sums(series: &[f64], max_lag: usize, mean: f64) -> Vec<f64> {
    let padded = (2 * series.len()).next_power_of_two();
    let mut buffer = vec![Complex::new(0.0, 0.0); padded];
    for (b, &y) in buffer.iter_mut().zip(series) {
        b.re = y - mean;
    }
    let mut planner = FftPlanner::new();
    planner.plan_fft_forward(padded).process(&mut buffer);
    for b in buffer.iter_mut() {
        *b = Complex::new(b.norm_sqr(), 0.0);
    }
    planner.plan_fft_inverse(padded).process(&mut buffer);
    buffer[..=max_lag]
        .iter()
        .map(|b| b.re / padded as f64)
        .collect()
}

/// Lagged sums term by term (`O(N * max_lag)`).
fn direct_lagged_sums(series: &[f64], max_lag: usize, mean: f64) -> Vec<f64> {
    let n = series.len();
    (0..=max_lag)
        .map(|tau| {
            series[..n - tau]
                .iter()
                .zip(&series[tau..])
                .map(|(&a, &b)| (a - mean) * (b - mean))
                .sum()
        })
        .collect()
}

/// The strongest periodicity of a series.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DominantPeriod {
    /// Period (wavelength) in units of `sample_spacing`.
    pub period: f64,
    /// `1 / period`.
    pub frequency: f64,
    /// Interpolated peak of the Blackman–Tukey spectrum
    /// `P(f) = dt sum_tau R(tau) exp(-2 pi i f tau dt)` (two-sided).
    pub peak_power: f64,
}

/// Dominant period from the FFT of the biased, mean-removed
/// autocorrelation, searched over periods between two samples and the
/// record length `N dt`.
pub fn dominant_period(series: &[f64], sample_spacing: f64) -> Result<DominantPeriod> {
    require_positive("sample_spacing", sample_spacing)?;
    let record = series.len() as f64 * sample_spacing;
    dominant_period_in_range(series, sample_spacing, 2.0 * sample_spacing, record)
}

/// As [`dominant_period`], restricted to periods in `[shortest, longest]`
/// (same units as `sample_spacing`), e.g. to ignore a slow drift.
pub fn dominant_period_in_range(
    series: &[f64],
    sample_spacing: f64,
    shortest: f64,
    longest: f64,
) -> Result<DominantPeriod> {
    require_series("dominant period", series, 4)?;
    require_positive("sample_spacing", sample_spacing)?;
    require_positive("shortest", shortest)?;
    if !(longest.is_finite() && longest > shortest) {
        return Err(AnalysisError::InvalidParameter {
            name: "longest",
            reason: "must be finite and > shortest",
        });
    }
    let n = series.len();
    let r = autocorrelation(series, n - 1, Normalisation::Biased, true)?;
    if r[0] <= 0.0 {
        return Err(AnalysisError::Degenerate {
            what: "constant series has no period",
        });
    }
    // Even extension R(-tau) = R(tau) on a zero-padded circular grid; its
    // FFT is real.
    let grid = (4 * n).next_power_of_two();
    let mut buffer = vec![Complex::new(0.0, 0.0); grid];
    buffer[0].re = r[0];
    for (tau, &value) in r.iter().enumerate().skip(1) {
        buffer[tau].re = value;
        buffer[grid - tau].re = value;
    }
    FftPlanner::new()
        .plan_fft_forward(grid)
        .process(&mut buffer);
    let spectrum = |k: usize| buffer[k].re;

    // Frequency index range: f_k = k / (grid dt).
    let df = 1.0 / (grid as f64 * sample_spacing);
    let nyquist_index = grid / 2;
    let k_min = ((1.0 / longest) / df).ceil().max(1.0) as usize;
    let k_max = (((1.0 / shortest) / df).floor() as usize).min(nyquist_index);
    if k_min > k_max {
        return Err(AnalysisError::EmptyBand {
            low: 1.0 / longest,
            high: 1.0 / shortest,
            points: 0,
        });
    }
    let k_peak = (k_min..=k_max)
        .max_by(|&a, &b| spectrum(a).total_cmp(&spectrum(b)))
        .unwrap_or(k_min);

    // Parabolic refinement through (k-1, k, k+1).
    let (mut shift, mut peak) = (0.0, spectrum(k_peak));
    if k_peak >= 1 && k_peak < nyquist_index {
        let (a, b, c) = (spectrum(k_peak - 1), peak, spectrum(k_peak + 1));
        let curvature = a - 2.0 * b + c;
        if curvature < 0.0 {
            shift = (0.5 * (a - c) / curvature).clamp(-0.5, 0.5);
            peak = b - 0.25 * (a - c) * shift;
        }
    }
    let frequency = (k_peak as f64 + shift) * df;
    Ok(DominantPeriod {
        period: 1.0 / frequency,
        frequency,
        peak_power: peak * sample_spacing,
    })
}
