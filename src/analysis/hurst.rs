//! Wavelet (Abry–Veitch) estimate of the Hurst exponent of a path, with a
//! confidence interval, and the confidence interval of the spectral one.
//!
//! For a fBm-like path `Y` (`S ~ 1/f^(2H+1)`, SPEC §6) the Daubechies detail
//! coefficients `d_j,k` at octave `j` (scale `2^j` samples) have
//!
//! ```text
//! E d_j,k^2 = C 2^(j (2H+1))
//! ```
//!
//! Abry & Veitch (1998) fit, over octaves `j1..=j2`,
//!
//! ```text
//! y_j = log2( (1/n_j) sum_k d_j,k^2 ) - g_j,   g_j = psi(n_j/2)/ln 2 - log2(n_j/2)
//! y_j = (2H+1) j + c,   weights w_j = 1/sigma_j^2,  sigma_j^2 = zeta(2, n_j/2) / ln^2 2
//! ```
//!
//! (`g_j` removes the bias of the log of a chi-square mean, `sigma_j^2` is
//! its variance for independent Gaussian `d_j,k`). The weighted slope
//! `alpha` has `Var alpha = S0 / (S0 S2 - S1^2)` (`S_m = sum w_j j^m`), so
//! `H = (alpha - 1)/2 ± z Var(alpha)^(1/2) / 2`.
//!
//! The pyramid keeps only the coefficients whose filter support lies inside
//! the data (no boundary extension): a path does not wrap round, and the
//! jump a periodic or symmetric extension creates at its ends would add
//! spurious energy at every octave. The samples themselves are the octave-0
//! approximation; the finest octaves, which that biases, are left out
//! ([`WaveletHurstOptions::default`]).

use super::dwt::Daubechies;
use super::error::{AnalysisError, Result, require_series};
use super::fit::LinearFit;

/// Two-sided 95 % normal quantile.
pub const Z_95: f64 = 1.959_963_984_540_054;

/// A Hurst exponent with its 95 % confidence interval.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HurstEstimate {
    pub hurst: f64,
    /// Standard error of `H`.
    pub std_error: f64,
    pub ci_low: f64,
    pub ci_high: f64,
}

impl HurstEstimate {
    /// `H ± q se`.
    pub fn new(hurst: f64, std_error: f64, quantile: f64) -> Self {
        Self {
            hurst,
            std_error,
            ci_low: hurst - quantile * std_error,
            ci_high: hurst + quantile * std_error,
        }
    }
}

/// Result of the Abry–Veitch regression.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WaveletHurst {
    pub estimate: HurstEstimate,
    /// Fitted `alpha = 2H + 1`.
    pub alpha: f64,
    /// Octaves fitted, `j1..=j2`.
    pub octaves: (usize, usize),
    /// Bias-corrected `y_j` and the coefficient count `n_j` of every octave
    /// computed (from 1).
    pub log2_variance: Vec<f64>,
    pub counts: Vec<usize>,
}

/// Abry–Veitch options: the wavelet and the octaves fitted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WaveletHurstOptions {
    pub wavelet: Daubechies,
    /// Finest octave fitted (1 = the finest).
    pub first_octave: usize,
    /// Coarsest octaves are used while they hold at least this many coefficients.
    pub min_coefficients: usize,
}

impl Default for WaveletHurstOptions {
    /// db3 (3 vanishing moments: decorrelated details for any `H < 1`),
    /// octaves from 3, down to 16 coefficients per octave. Octaves 1 and 2
    /// carry the initialisation error of taking the samples as the octave-0
    /// approximation (aliased power; on fBm of n = 16384 the mean H is low by
    /// 0.13 (H = 0.3) to 0.05 (H = 0.95) from octave 1, 0.05 to 0.003 from 2,
    /// within 0.02 from 3).
    fn default() -> Self {
        Self {
            wavelet: Daubechies::Db3,
            first_octave: 3,
            min_coefficients: 16,
        }
    }
}

/// One analysis step without extension: `a'[k] = sum_m lo[m] a[2k + F - 1 - m]`
/// and the same with `hi`, for every `k` whose support is inside `a`.
fn valid_step(a: &[f64], lo: &[f64], hi: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let f = lo.len();
    if a.len() < f {
        return (Vec::new(), Vec::new());
    }
    let n = (a.len() - f) / 2 + 1;
    (0..n)
        .map(|k| {
            let window = &a[2 * k..2 * k + f];
            let dot = |c: &[f64]| -> f64 { c.iter().rev().zip(window).map(|(c, x)| c * x).sum() };
            (dot(lo), dot(hi))
        })
        .unzip()
}

/// Digamma `psi(x)`, `x > 0`: recurrence to `x >= 10`, then the asymptotic series.
pub fn digamma(mut x: f64) -> f64 {
    let mut acc = 0.0;
    while x < 10.0 {
        acc -= 1.0 / x;
        x += 1.0;
    }
    let r = 1.0 / (x * x);
    acc + x.ln() - 0.5 / x - r * (1.0 / 12.0 - r * (1.0 / 120.0 - r * (1.0 / 252.0 - r / 240.0)))
}

/// Trigamma `zeta(2, x) = sum_k 1/(x+k)^2`, `x > 0` (recurrence, then asymptotic series).
pub fn trigamma(mut x: f64) -> f64 {
    let mut acc = 0.0;
    while x < 10.0 {
        acc += 1.0 / (x * x);
        x += 1.0;
    }
    let r = 1.0 / (x * x);
    acc + 1.0 / x + 0.5 * r + r / x * (1.0 / 6.0 - r * (1.0 / 30.0 - r / 42.0))
}

/// Weighted least squares `y = c + alpha j` with weights `w`:
/// `(alpha, Var alpha)`, `Var alpha = S0 / (S0 S2 - S1^2)`.
fn weighted_slope(j: &[f64], y: &[f64], w: &[f64]) -> Result<(f64, f64)> {
    let s = |f: &dyn Fn(usize) -> f64| (0..j.len()).map(f).sum::<f64>();
    let (s0, s1, s2) = (
        s(&|i| w[i]),
        s(&|i| w[i] * j[i]),
        s(&|i| w[i] * j[i] * j[i]),
    );
    let (t0, t1) = (s(&|i| w[i] * y[i]), s(&|i| w[i] * j[i] * y[i]));
    let det = s0 * s2 - s1 * s1;
    if det.is_nan() || det <= 0.0 {
        return Err(AnalysisError::Degenerate {
            what: "wavelet regression over fewer than two octaves",
        });
    }
    Ok(((s0 * t1 - s1 * t0) / det, s0 / det))
}

/// Abry–Veitch estimate of `H` of the path `path` (see the module docs).
pub fn wavelet_hurst(path: &[f64], options: &WaveletHurstOptions) -> Result<WaveletHurst> {
    require_series("wavelet Hurst estimate", path, 64)?;
    let bank = options.wavelet.filter_bank();
    let (mut log2_variance, mut counts) = (Vec::new(), Vec::new());
    let mut approx = path.to_vec();
    loop {
        let (a, d) = valid_step(&approx, &bank.dec_lo, &bank.dec_hi);
        if d.len() < options.min_coefficients.max(2) {
            break;
        }
        let n = d.len() as f64;
        let mu = d.iter().map(|x| x * x).sum::<f64>() / n;
        if mu.is_nan() || mu <= 0.0 {
            return Err(AnalysisError::InvalidData {
                what: "wavelet Hurst estimate",
                reason: "a constant path has no detail energy",
            });
        }
        let g = digamma(n / 2.0) / std::f64::consts::LN_2 - (n / 2.0).log2();
        log2_variance.push(mu.log2() - g);
        counts.push(d.len());
        approx = a;
    }
    let j1 = options.first_octave.max(1);
    let j2 = counts.len();
    if j2 < j1 + 1 {
        return Err(AnalysisError::TooShort {
            what: "wavelet Hurst estimate (octaves)",
            needed: j1 + 1,
            got: j2,
        });
    }
    let j: Vec<f64> = (j1..=j2).map(|j| j as f64).collect();
    let y = &log2_variance[j1 - 1..];
    let ln2_sq = std::f64::consts::LN_2.powi(2);
    let w: Vec<f64> = counts[j1 - 1..]
        .iter()
        .map(|&n| ln2_sq / trigamma(n as f64 / 2.0))
        .collect();
    let (alpha, var) = weighted_slope(&j, y, &w)?;
    Ok(WaveletHurst {
        estimate: HurstEstimate::new(0.5 * (alpha - 1.0), 0.5 * var.sqrt(), Z_95),
        alpha,
        octaves: (j1, j2),
        log2_variance,
        counts,
    })
}

/// Two-sided 95 % Student-t quantile with `nu` degrees of freedom
/// (Cornish–Fisher expansion about `Z_95`; within 0.3 % for `nu >= 3`).
pub fn student_t_95(nu: usize) -> f64 {
    let (z, v) = (Z_95, nu.max(1) as f64);
    let (z3, z5, z7) = (z.powi(3), z.powi(5), z.powi(7));
    z + (z3 + z) / (4.0 * v)
        + (5.0 * z5 + 16.0 * z3 + 3.0 * z) / (96.0 * v * v)
        + (3.0 * z7 + 19.0 * z5 + 17.0 * z3 - 15.0 * z) / (384.0 * v.powi(3))
}

/// CI of the spectral `H = (beta - 1)/2` from the log-log fit's slope
/// standard error: `H ± t_{0.975, m-2} se(slope) / 2` over its `m` points.
pub fn spectral_hurst_estimate(hurst: f64, fit: &LinearFit) -> HurstEstimate {
    let se = 0.5 * fit.slope_std_error;
    HurstEstimate::new(hurst, se, student_t_95(fit.points.saturating_sub(2)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn digamma_and_trigamma_match_known_values() {
        // psi(1) = -gamma_E, psi(1/2) = -gamma_E - 2 ln 2; zeta(2, 1) = pi^2/6,
        // zeta(2, 1/2) = pi^2/2; the series truncated at x >= 10 is good to ~1e-10.
        let euler = 0.577_215_664_901_532_9;
        assert!((digamma(1.0) + euler).abs() < 1e-10);
        assert!((digamma(0.5) + euler + 2.0 * std::f64::consts::LN_2).abs() < 1e-10);
        assert!((trigamma(1.0) - std::f64::consts::PI.powi(2) / 6.0).abs() < 1e-10);
        assert!((trigamma(0.5) - std::f64::consts::PI.powi(2) / 2.0).abs() < 1e-10);
    }

    #[test]
    fn student_t_quantiles_match_tables() {
        // t_{0.975}: nu = 5: 2.5706, 10: 2.2281, 30: 2.0423.
        for (nu, t) in [(5, 2.5706), (10, 2.2281), (30, 2.0423)] {
            assert!((student_t_95(nu) - t).abs() < 0.01, "nu {nu}");
        }
    }

    #[test]
    fn valid_step_of_a_polynomial_has_no_detail() {
        // db3 has 3 vanishing moments: details of a quadratic vanish.
        let x: Vec<f64> = (0..40)
            .map(|k| 1.0 + 0.3 * k as f64 - 0.01 * (k * k) as f64)
            .collect();
        let b = Daubechies::Db3.filter_bank();
        let (a, d) = valid_step(&x, &b.dec_lo, &b.dec_hi);
        assert_eq!(a.len(), (40 - 6) / 2 + 1);
        assert!(d.iter().all(|v| v.abs() < 1e-10), "{d:?}");
    }
}
