//! Power spectral density and spectral (Hurst) exponents (SPEC section 6).
//!
//! For a series `y_n`, `n = 0..N-1`, sampled every `dt` (record length
//! `T = N dt`), the one-sided periodogram is
//!
//! ```text
//! X_k  = sum_n w_n (y_n - <y>) exp(-2 pi i k n / N)
//! S(f_k) = c_k dt |X_k|^2 / (N U),   f_k = k / T,  k = 0..=N/2
//! ```
//!
//! i.e. `S(f) = |FFT(Y)|^2 / T` with the FFT scaled by `dt` to approximate
//! the continuous Fourier transform; `c_k = 2` folds the negative
//! frequencies (`c_0 = c_{N/2} = 1`) and `U = <w_n^2>` compensates the
//! window's power (`U = 1` without a window). With this normalisation
//! `sum_k S(f_k) / T` equals the (windowed) variance of the series
//! (Parseval).
//!
//! **Exponent convention.** A spectrum `S ~ f^slope` has
//! `beta = -slope`. For a fractional Brownian motion *path* with Hurst
//! exponent `H`, `S ~ 1/f^(2H+1)`, so `beta = 2H + 1` and
//! `H = (beta - 1) / 2` (Brownian motion: `beta = 2`, `H = 1/2`; white
//! noise: `beta = 0`). Apply [`hurst_from_beta`] only to path-like
//! (integrated) signals; for fractional Gaussian *noise* `beta = 2H - 1`.
//!
//! **Fitting.** The slope is a least-squares line of `log10 S` against
//! `log10 f` over a band `[f_low, f_high]`. Keep away from the lowest few
//! frequencies (few, strongly scattered and window-smoothed estimates)
//! and from the top decade below the Nyquist frequency `1/(2 dt)` where
//! aliasing and the discrete-difference response bend the spectrum.
//! Log-binning ([`Binning::Logarithmic`]) is recommended: the raw
//! periodogram has far more points at high `f`, which then dominate an
//! unbinned fit; binning gives every band of frequencies equal weight.
//! Bins average `log10 f` and `log10 S` (not `S`): each periodogram
//! ordinate is `S_true * chi^2_2 / 2`, so averaging logs has the same
//! (constant) bias in every bin, whatever its occupancy, and the slope is
//! unbiased. Use [`Window::Hann`] for steep spectra (`beta > 2`): the
//! rectangular window leaks power as `f^-2` and flattens them.

use rustfft::FftPlanner;
use rustfft::num_complex::Complex;

use super::error::{AnalysisError, Result, require_positive, require_series};
use super::fit::{LinearFit, linear_fit_iter};

/// Data taper applied before the FFT.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Window {
    /// No taper (rectangular window).
    #[default]
    Rectangular,
    /// Periodic Hann window `w_n = (1 - cos(2 pi n / N)) / 2`
    /// (MATLAB `hann(N, 'periodic')`).
    Hann,
}

impl Window {
    /// Window weight of sample `n` of `len`.
    pub fn weight(self, n: usize, len: usize) -> f64 {
        match self {
            Self::Rectangular => 1.0,
            Self::Hann => 0.5 * (1.0 - (2.0 * std::f64::consts::PI * n as f64 / len as f64).cos()),
        }
    }
}

/// One-sided power spectral density `S(f_k)` at `f_k = k / (N dt)`.
#[derive(Debug, Clone, PartialEq)]
pub struct PowerSpectrum {
    /// Frequencies `f_k`, `k = 0..=N/2`, in cycles per unit of `dt`.
    pub frequency: Vec<f64>,
    /// Power spectral density at each frequency (units of `y^2 dt`).
    pub power: Vec<f64>,
    /// Number of samples `N` of the analysed series.
    pub samples: usize,
    /// Sample spacing `dt`.
    pub sample_spacing: f64,
}

impl PowerSpectrum {
    /// Frequency resolution `df = 1 / T = 1 / (N dt)`.
    pub fn frequency_resolution(&self) -> f64 {
        1.0 / (self.samples as f64 * self.sample_spacing)
    }

    /// `sum_k S(f_k) df`, which equals the series' variance (Parseval)
    /// for the rectangular window.
    pub fn integrated_power(&self) -> f64 {
        self.power.iter().sum::<f64>() * self.frequency_resolution()
    }

    /// Average of spectra of equal length and spacing (e.g. of several
    /// realisations), which reduces the scatter of each ordinate.
    pub fn average(spectra: &[PowerSpectrum]) -> Result<PowerSpectrum> {
        let first = spectra.first().ok_or(AnalysisError::TooShort {
            what: "spectra to average",
            needed: 1,
            got: 0,
        })?;
        let mut mean = first.clone();
        for s in &spectra[1..] {
            if s.power.len() != mean.power.len() || s.sample_spacing != mean.sample_spacing {
                return Err(AnalysisError::LengthMismatch {
                    what: "averaged spectra",
                    expected: mean.power.len(),
                    got: s.power.len(),
                });
            }
            for (m, p) in mean.power.iter_mut().zip(&s.power) {
                *m += p;
            }
        }
        let count = spectra.len() as f64;
        mean.power.iter_mut().for_each(|m| *m /= count);
        Ok(mean)
    }
}

/// One-sided PSD `S(f) = |FFT(Y)|^2 / T` of a uniformly sampled series,
/// mean removed, optionally tapered (see the module docs for the exact
/// normalisation).
///
/// `sample_spacing` is `dt` in whatever unit the caller uses (time steps,
/// seconds, particle diameters); frequencies come out in its inverse.
pub fn power_spectral_density(
    series: &[f64],
    sample_spacing: f64,
    window: Window,
) -> Result<PowerSpectrum> {
    require_series("power spectral density", series, 2)?;
    require_positive("sample_spacing", sample_spacing)?;
    let n = series.len();
    let mean = series.iter().sum::<f64>() / n as f64;
    let mut buffer = Vec::with_capacity(n);
    let mut window_power = 0.0;
    for (i, &y) in series.iter().enumerate() {
        let w = window.weight(i, n);
        window_power += w * w;
        buffer.push(Complex::new(w * (y - mean), 0.0));
    }
    window_power /= n as f64;
    FftPlanner::new().plan_fft_forward(n).process(&mut buffer);

    let scale = sample_spacing / (n as f64 * window_power);
    let df = 1.0 / (n as f64 * sample_spacing);
    let half = n / 2;
    let (frequency, power) = (0..=half)
        .map(|k| {
            let fold = if k == 0 || (n.is_multiple_of(2) && k == half) {
                1.0
            } else {
                2.0
            };
            (k as f64 * df, fold * scale * buffer[k].norm_sqr())
        })
        .unzip();
    Ok(PowerSpectrum {
        frequency,
        power,
        samples: n,
        sample_spacing,
    })
}

/// How spectral ordinates are grouped before the log-log fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Binning {
    /// Fit every periodogram ordinate in the band.
    None,
    /// Average `log10 f` and `log10 S` in logarithmically spaced bins,
    /// `bins_per_decade` per decade starting at `f_low` (recommended,
    /// e.g. 10 per decade).
    Logarithmic { bins_per_decade: usize },
}

/// Log-binned spectrum: per non-empty bin, the mean of `log10 f`, the
/// mean of `log10 S` and the number of ordinates averaged.
#[derive(Debug, Clone, PartialEq)]
pub struct LogBinnedSpectrum {
    pub log10_frequency: Vec<f64>,
    pub log10_power: Vec<f64>,
    pub counts: Vec<usize>,
}

/// Result of a log-log slope fit `log10 S = intercept + slope log10 f`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpectralSlope {
    /// Fitted log-log slope of `S(f)`.
    pub slope: f64,
    /// Spectral exponent `beta = -slope` (`S ~ 1/f^beta`).
    pub beta: f64,
    /// `H = (beta - 1) / 2`, meaningful for path-like (fBm) signals.
    pub hurst: f64,
    /// The underlying straight-line fit in log10 space.
    pub fit: LinearFit,
}

fn check_band(f_low: f64, f_high: f64) -> Result<()> {
    require_positive("f_low", f_low)?;
    if !(f_high.is_finite() && f_high > f_low) {
        return Err(AnalysisError::InvalidParameter {
            name: "f_high",
            reason: "must be finite and > f_low",
        });
    }
    Ok(())
}

/// Relative slack on band and bin edges, so that an ordinate on an edge
/// (`f_k = 10/T` is the default `f_low`; decades of it are bin edges) falls
/// on the same side whatever the rounding of `dt`: the fit is then the same
/// for the same samples in any time unit or file format.
const EDGE_SLACK: f64 = 1e-9;

/// Spectral ordinates usable in a log fit: inside `[f_low, f_high]` (to
/// [`EDGE_SLACK`]) with strictly positive power, as `(log10 f, log10 S)`.
fn band_points(
    spectrum: &PowerSpectrum,
    f_low: f64,
    f_high: f64,
) -> impl Iterator<Item = (f64, f64)> + Clone + '_ {
    spectrum
        .frequency
        .iter()
        .zip(&spectrum.power)
        .filter(move |&(&f, &s)| {
            f >= f_low * (1.0 - EDGE_SLACK)
                && f <= f_high * (1.0 + EDGE_SLACK)
                && s > 0.0
                && s.is_finite()
        })
        .map(|(&f, &s)| (f.log10(), s.log10()))
}

/// Average `log10 f` and `log10 S` over logarithmic bins in
/// `[f_low, f_high]` (bin `i` covers
/// `[f_low 10^(i/b), f_low 10^((i+1)/b))`, the last one closed at
/// `f_high`). Empty bins are omitted.
pub fn log_binned_spectrum(
    spectrum: &PowerSpectrum,
    f_low: f64,
    f_high: f64,
    bins_per_decade: usize,
) -> Result<LogBinnedSpectrum> {
    check_band(f_low, f_high)?;
    if bins_per_decade == 0 {
        return Err(AnalysisError::InvalidParameter {
            name: "bins_per_decade",
            reason: "must be >= 1",
        });
    }
    let b = bins_per_decade as f64;
    let log_low = f_low.log10();
    let bin_count = (((f_high.log10() - log_low) * b).ceil() as usize).max(1);
    let mut sums = vec![(0.0, 0.0, 0usize); bin_count];
    for (lf, ls) in band_points(spectrum, f_low, f_high) {
        let bin = (((lf - log_low) * b + EDGE_SLACK).floor().max(0.0) as usize).min(bin_count - 1);
        let entry = &mut sums[bin];
        entry.0 += lf;
        entry.1 += ls;
        entry.2 += 1;
    }
    let mut binned = LogBinnedSpectrum {
        log10_frequency: Vec::with_capacity(bin_count),
        log10_power: Vec::with_capacity(bin_count),
        counts: Vec::with_capacity(bin_count),
    };
    for (sf, ss, c) in sums.into_iter().filter(|s| s.2 > 0) {
        binned.log10_frequency.push(sf / c as f64);
        binned.log10_power.push(ss / c as f64);
        binned.counts.push(c);
    }
    Ok(binned)
}

/// Least-squares slope of `log10 S` against `log10 f` over
/// `[f_low, f_high]`, with `beta = -slope` and `H = (beta - 1) / 2`.
///
/// Ordinates with zero power are skipped. Fails with
/// [`AnalysisError::EmptyBand`] when fewer than two points (or non-empty
/// bins) remain.
pub fn spectral_slope(
    spectrum: &PowerSpectrum,
    f_low: f64,
    f_high: f64,
    binning: Binning,
) -> Result<SpectralSlope> {
    check_band(f_low, f_high)?;
    let empty = |points| AnalysisError::EmptyBand {
        low: f_low,
        high: f_high,
        points,
    };
    let fit = match binning {
        Binning::None => {
            let points = band_points(spectrum, f_low, f_high);
            let n = points.clone().count();
            if n < 2 {
                return Err(empty(n));
            }
            linear_fit_iter(points, n)?
        }
        Binning::Logarithmic { bins_per_decade } => {
            let binned = log_binned_spectrum(spectrum, f_low, f_high, bins_per_decade)?;
            let n = binned.counts.len();
            if n < 2 {
                return Err(empty(n));
            }
            let points = binned
                .log10_frequency
                .iter()
                .copied()
                .zip(binned.log10_power.iter().copied());
            linear_fit_iter(points, n)?
        }
    };
    let beta = -fit.slope;
    Ok(SpectralSlope {
        slope: fit.slope,
        beta,
        hurst: hurst_from_beta(beta),
        fit,
    })
}

/// Hurst exponent of a fractional-Brownian-motion-like path from its
/// spectral exponent: `S ~ 1/f^(2H+1)`, so `H = (beta - 1) / 2`.
pub fn hurst_from_beta(beta: f64) -> f64 {
    0.5 * (beta - 1.0)
}

/// Convenience: PSD of `series` followed by [`spectral_slope`] over
/// `[f_low, f_high]`; `.hurst` of the result is the Hurst exponent of a
/// path-like series.
pub fn hurst_exponent(
    series: &[f64],
    sample_spacing: f64,
    f_low: f64,
    f_high: f64,
    window: Window,
    binning: Binning,
) -> Result<SpectralSlope> {
    let spectrum = power_spectral_density(series, sample_spacing, window)?;
    spectral_slope(&spectrum, f_low, f_high, binning)
}
