//! Synthetic test signals with known spectral properties.
//!
//! * Gaussian white noise (`S(f)` flat, `beta = 0`), drawn by the
//!   Box–Muller transform from a caller-supplied [`rand::Rng`]:
//!   `z_0 = sqrt(-2 ln u_1) cos(2 pi u_2)`, `z_1 = sqrt(-2 ln u_1) sin(2 pi u_2)`.
//! * Brownian motion, the cumulative sum of white noise
//!   (`S ~ f^-2`, `H = 1/2`).
//! * Fractional Gaussian noise (fGn) with Hurst exponent `H`, by the
//!   exact Davies–Harte circulant embedding of its autocovariance
//!   `gamma(k) = (|k+1|^2H - 2|k|^2H + |k-1|^2H) / 2`, and its cumulative
//!   sum, fractional Brownian motion (fBm, `S ~ f^-(2H+1)`).
//!
//! Davies–Harte: embed `gamma(0..=M/2)` in a symmetric circulant of size
//! `M = 2 * 2^ceil(log2 N)`, take its eigenvalues `lambda_k = FFT(c)_k`
//! (non-negative for fGn), draw complex `Z_k` with independent `N(0, 1)`
//! real and imaginary parts and form `Y = FFT(sqrt(lambda / M) Z)`;
//! `Re Y_0..Y_{N-1}` (and, independently, `Im Y`) has exactly the fGn
//! covariance.

use rand::Rng;
use rustfft::FftPlanner;
use rustfft::num_complex::Complex;
use std::f64::consts::PI;

use super::error::{AnalysisError, Result};

/// A pair of independent standard normal deviates (Box–Muller).
pub fn standard_normal_pair<R: Rng + ?Sized>(rng: &mut R) -> (f64, f64) {
    // u1 in (0, 1] so that ln(u1) is finite.
    let u1 = 1.0 - rng.r#gen::<f64>();
    let u2 = rng.r#gen::<f64>();
    let radius = (-2.0 * u1.ln()).sqrt();
    let (s, c) = (2.0 * PI * u2).sin_cos();
    (radius * c, radius * s)
}

/// Fills `out` with independent `N(0, 1)` deviates.
pub fn fill_standard_normal<R: Rng + ?Sized>(rng: &mut R, out: &mut [f64]) {
    let mut chunks = out.chunks_exact_mut(2);
    for pair in &mut chunks {
        let (a, b) = standard_normal_pair(rng);
        pair[0] = a;
        pair[1] = b;
    }
    if let [last] = chunks.into_remainder() {
        *last = standard_normal_pair(rng).0;
    }
}

/// `len` samples of Gaussian white noise with standard deviation
/// `std_dev` (zero mean).
pub fn white_noise<R: Rng + ?Sized>(rng: &mut R, len: usize, std_dev: f64) -> Vec<f64> {
    let mut out = vec![0.0; len];
    fill_standard_normal(rng, &mut out);
    out.iter_mut().for_each(|x| *x *= std_dev);
    out
}

/// Running sum `y_i = sum_{j<=i} x_j`.
pub fn cumulative_sum(increments: &[f64]) -> Vec<f64> {
    increments
        .iter()
        .scan(0.0, |acc, &x| {
            *acc += x;
            Some(*acc)
        })
        .collect()
}

/// Brownian motion (Gaussian random walk): cumulative sum of `len`
/// white-noise steps of standard deviation `step_std_dev`.
pub fn brownian_motion<R: Rng + ?Sized>(rng: &mut R, len: usize, step_std_dev: f64) -> Vec<f64> {
    let mut path = white_noise(rng, len, step_std_dev);
    let mut acc = 0.0;
    for x in path.iter_mut() {
        acc += *x;
        *x = acc;
    }
    path
}

/// Autocovariance of unit-variance fGn at lag `k`.
pub fn fgn_autocovariance(hurst: f64, k: usize) -> f64 {
    let two_h = 2.0 * hurst;
    let k = k as f64;
    0.5 * ((k + 1.0).powf(two_h) - 2.0 * k.powf(two_h) + (k - 1.0).abs().powf(two_h))
}

/// `len` samples of fractional Gaussian noise with Hurst exponent
/// `hurst` in `(0, 1)` and standard deviation `std_dev`
/// (Davies–Harte; `hurst = 0.5` is white noise).
pub fn fractional_gaussian_noise<R: Rng + ?Sized>(
    rng: &mut R,
    len: usize,
    hurst: f64,
    std_dev: f64,
) -> Result<Vec<f64>> {
    if !(hurst > 0.0 && hurst < 1.0) {
        return Err(AnalysisError::InvalidParameter {
            name: "hurst",
            reason: "must be in (0, 1)",
        });
    }
    if !(std_dev.is_finite() && std_dev >= 0.0) {
        return Err(AnalysisError::InvalidParameter {
            name: "std_dev",
            reason: "must be finite and >= 0",
        });
    }
    if len == 0 {
        return Ok(Vec::new());
    }
    let half = len.next_power_of_two();
    let m = 2 * half;
    let mut buffer: Vec<Complex<f64>> = (0..m)
        .map(|k| Complex::new(fgn_autocovariance(hurst, k.min(m - k)), 0.0))
        .collect();
    let mut planner = FftPlanner::new();
    let fft = planner.plan_fft_forward(m);
    fft.process(&mut buffer);
    let largest = buffer.iter().map(|l| l.re).fold(0.0, f64::max);
    for eigen in buffer.iter_mut() {
        let lambda = eigen.re;
        if lambda < -1e-9 * largest {
            return Err(AnalysisError::Degenerate {
                what: "circulant embedding has a negative eigenvalue",
            });
        }
        let (a, b) = standard_normal_pair(rng);
        *eigen = Complex::new(a, b) * (lambda.max(0.0) / m as f64).sqrt();
    }
    fft.process(&mut buffer);
    Ok(buffer[..len].iter().map(|y| y.re * std_dev).collect())
}

/// Fractional Brownian motion path: cumulative sum of
/// [`fractional_gaussian_noise`] (`S ~ f^-(2H+1)`).
pub fn fractional_brownian_motion<R: Rng + ?Sized>(
    rng: &mut R,
    len: usize,
    hurst: f64,
    std_dev: f64,
) -> Result<Vec<f64>> {
    let noise = fractional_gaussian_noise(rng, len, hurst, std_dev)?;
    Ok(cumulative_sum(&noise))
}
