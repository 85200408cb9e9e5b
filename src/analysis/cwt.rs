//! Continuous wavelet transform with the complex Morlet wavelet
//! (SPEC section 6: scalogram of `V_y(x)`).
//!
//! The wavelet is MATLAB's `cmor<f_b>-<f_c>`:
//!
//! ```text
//! psi(t)  = (pi f_b)^(-1/2) exp(2 pi i f_c t) exp(-t^2 / f_b)
//! Psi(f)  = exp(-pi^2 f_b (f - f_c)^2)          (its Fourier transform)
//! ```
//!
//! For samples `x_m` and a scale `a` measured in samples, the transform is
//! the `L2`-normalised correlation
//!
//! ```text
//! W(a, b) = a^(-1/2) sum_m x_m conj(psi((m - b) / a)),
//! ```
//!
//! computed for every position `b` at once by FFT convolution:
//! `W(a, .) = IFFT( X(f_k) sqrt(a) sum_j Psi(a (f_k + j)) )`, with the
//! analytic `Psi` at the signed DFT frequencies `f_k` (cycles/sample).
//! The sum over the images `j` (only the few that are not negligible) is
//! the spectrum of the *sampled* wavelet (Poisson summation), so the FFT
//! result equals the discrete sum above to rounding even at small scales,
//! where `Psi(a/2)` is not negligible and the sampled wavelet is aliased
//! (such scales, below about `2 (f_c + 1/sqrt(f_b))`, resolve little).
//! With [`CwtBoundary::ZeroPadded`] (default) the series is zero-padded to
//! a power of two `>= 2N`, so the convolution is linear (no wrap-around);
//! values within about `2 sqrt(f_b) a` samples of either end (the cone of
//! influence) are affected by the zero padding. [`CwtBoundary::Periodic`]
//! treats the series as one period of a periodic signal (no padding).
//! The pseudo-frequency of scale `a` is `f = f_c / (a dt)`, in cycles per
//! unit of the caller's `sample_spacing` `dt`. The series' mean is not
//! removed (`Psi(0) = exp(-pi^2 f_b f_c^2)` is negligible for the usual
//! `f_b f_c^2 >~ 1`).

use rustfft::FftPlanner;
use rustfft::num_complex::Complex;
use std::f64::consts::PI;

use super::error::{AnalysisError, Result, require_positive, require_series};

/// Complex Morlet wavelet `cmor f_b - f_c`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MorletWavelet {
    /// Bandwidth parameter `f_b` (variance-like; larger = more cycles).
    pub bandwidth: f64,
    /// Centre frequency `f_c` in cycles per unit of `t`.
    pub centre_frequency: f64,
}

impl Default for MorletWavelet {
    /// `cmor1.5-1`, the MATLAB documentation's example.
    fn default() -> Self {
        Self {
            bandwidth: 1.5,
            centre_frequency: 1.0,
        }
    }
}

impl MorletWavelet {
    /// `cmor f_b - f_c`; both parameters must be finite and `> 0`.
    pub fn new(bandwidth: f64, centre_frequency: f64) -> Result<Self> {
        require_positive("bandwidth", bandwidth)?;
        require_positive("centre_frequency", centre_frequency)?;
        Ok(Self {
            bandwidth,
            centre_frequency,
        })
    }

    /// `psi(t) = (pi f_b)^(-1/2) exp(2 pi i f_c t) exp(-t^2 / f_b)`.
    pub fn value(&self, t: f64) -> Complex<f64> {
        let envelope = (PI * self.bandwidth).powf(-0.5) * (-t * t / self.bandwidth).exp();
        Complex::from_polar(envelope, 2.0 * PI * self.centre_frequency * t)
    }

    /// `Psi(f) = integral psi(t) exp(-2 pi i f t) dt = exp(-pi^2 f_b (f - f_c)^2)`.
    pub fn fourier_transform(&self, f: f64) -> f64 {
        let d = f - self.centre_frequency;
        (-PI * PI * self.bandwidth * d * d).exp()
    }
}

/// How the series is continued beyond its ends for the FFT convolution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CwtBoundary {
    /// Zero padding to a power of two `>= 2N` (linear convolution).
    #[default]
    ZeroPadded,
    /// Periodic continuation (circular convolution of length `N`).
    Periodic,
}

/// `|W(a, b)|` on a scale × position grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Scalogram {
    /// Scales `a`, in samples.
    pub scales: Vec<f64>,
    /// Pseudo-frequencies `f_c / (a dt)`, one per scale.
    pub pseudo_frequencies: Vec<f64>,
    /// Number of positions `b` (= series length).
    pub positions: usize,
    /// `|W|`, row-major: `magnitude[i * positions + b]` is scale `i`.
    pub magnitude: Vec<f64>,
}

impl Scalogram {
    /// `|W(a_i, b)|` for all positions `b`, or `None` if `i` is out of range.
    pub fn row(&self, scale_index: usize) -> Option<&[f64]> {
        let start = scale_index.checked_mul(self.positions)?;
        self.magnitude.get(start..start + self.positions)
    }

    /// `|W(a_i, b)|`, or `None` outside the grid.
    pub fn get(&self, scale_index: usize, position: usize) -> Option<f64> {
        if position >= self.positions {
            return None;
        }
        self.row(scale_index).map(|r| r[position])
    }

    /// Energy per scale over positions `range`, `sum_b |W(a_i, b)|^2`
    /// (use an interior range to exclude the cone of influence).
    pub fn scale_energy(&self, range: std::ops::Range<usize>) -> Result<Vec<f64>> {
        if range.start >= range.end || range.end > self.positions {
            return Err(AnalysisError::InvalidParameter {
                name: "range",
                reason: "must be a non-empty range of positions",
            });
        }
        Ok(self
            .magnitude
            .chunks_exact(self.positions)
            .map(|row| row[range.clone()].iter().map(|m| m * m).sum())
            .collect())
    }
}

/// `count` scales geometrically spaced from `smallest` to `largest`
/// (inclusive), in samples.
pub fn log_spaced_scales(smallest: f64, largest: f64, count: usize) -> Result<Vec<f64>> {
    require_positive("smallest", smallest)?;
    if !(largest.is_finite() && largest > smallest) {
        return Err(AnalysisError::InvalidParameter {
            name: "largest",
            reason: "must be finite and > smallest",
        });
    }
    if count < 2 {
        return Err(AnalysisError::InvalidParameter {
            name: "count",
            reason: "must be >= 2",
        });
    }
    let ratio = (largest / smallest).ln() / (count - 1) as f64;
    Ok((0..count)
        .map(|i| smallest * (ratio * i as f64).exp())
        .collect())
}

/// Complex coefficients `W(a_i, b)`, row-major (scale × position).
pub fn continuous_wavelet_transform_complex(
    series: &[f64],
    scales: &[f64],
    wavelet: &MorletWavelet,
    boundary: CwtBoundary,
) -> Result<Vec<Complex<f64>>> {
    let mut out = Vec::with_capacity(series.len() * scales.len());
    transform_rows(series, scales, wavelet, boundary, |row| {
        out.extend_from_slice(row)
    })?;
    Ok(out)
}

/// Scalogram `|W(a, b)|` of a uniformly sampled series for the given
/// `scales` (in samples); `sample_spacing` only sets the
/// pseudo-frequencies `f_c / (a dt)`.
pub fn continuous_wavelet_transform(
    series: &[f64],
    sample_spacing: f64,
    scales: &[f64],
    wavelet: &MorletWavelet,
    boundary: CwtBoundary,
) -> Result<Scalogram> {
    require_positive("sample_spacing", sample_spacing)?;
    let mut magnitude = Vec::with_capacity(series.len() * scales.len());
    transform_rows(series, scales, wavelet, boundary, |row| {
        magnitude.extend(row.iter().map(|c| c.norm()))
    })?;
    Ok(Scalogram {
        scales: scales.to_vec(),
        pseudo_frequencies: scales
            .iter()
            .map(|a| wavelet.centre_frequency / (a * sample_spacing))
            .collect(),
        positions: series.len(),
        magnitude,
    })
}

/// Runs the FFT convolution and hands each scale's `N` coefficients to
/// `emit`; one buffer is reused for all scales.
fn transform_rows(
    series: &[f64],
    scales: &[f64],
    wavelet: &MorletWavelet,
    boundary: CwtBoundary,
    mut emit: impl FnMut(&[Complex<f64>]),
) -> Result<()> {
    require_series("continuous wavelet transform", series, 2)?;
    require_positive("bandwidth", wavelet.bandwidth)?;
    require_positive("centre_frequency", wavelet.centre_frequency)?;
    if scales.is_empty() {
        return Err(AnalysisError::TooShort {
            what: "scales",
            needed: 1,
            got: 0,
        });
    }
    for &a in scales {
        require_positive("scales", a)?;
    }
    let n = series.len();
    let m = match boundary {
        CwtBoundary::ZeroPadded => (2 * n).next_power_of_two(),
        CwtBoundary::Periodic => n,
    };
    let mut planner = FftPlanner::new();
    let forward = planner.plan_fft_forward(m);
    let inverse = planner.plan_fft_inverse(m);

    let mut spectrum = vec![Complex::new(0.0, 0.0); m];
    for (s, &x) in spectrum.iter_mut().zip(series) {
        s.re = x;
    }
    forward.process(&mut spectrum);

    let signed_frequency = |k: usize| {
        if 2 * k <= m {
            k as f64 / m as f64
        } else {
            (k as f64 - m as f64) / m as f64
        }
    };
    // Images j with a (|j| - 1/2) - f_c beyond `cutoff` contribute less
    // than exp(-40) ~ 4e-18 of the peak response and are skipped.
    let cutoff = (40.0 / (PI * PI * wavelet.bandwidth)).sqrt();
    let mut buffer = vec![Complex::new(0.0, 0.0); m];
    for &a in scales {
        let gain = a.sqrt() / m as f64;
        let images = ((cutoff + wavelet.centre_frequency) / a + 0.5).ceil() as i64;
        for (k, (b, &x)) in buffer.iter_mut().zip(&spectrum).enumerate() {
            let f = signed_frequency(k);
            let response: f64 = (-images..=images)
                .map(|j| wavelet.fourier_transform(a * (f + j as f64)))
                .sum();
            *b = x * (gain * response);
        }
        inverse.process(&mut buffer);
        emit(&buffer[..n]);
    }
    Ok(())
}
