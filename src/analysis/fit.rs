//! Least-squares fits returning parameters and the coefficient of
//! determination `R^2 = 1 - SS_res / SS_tot`.
//!
//! * [`linear_fit`]: `y = a + b x`.
//! * [`exponential_fit`]: `T_c = T_0 exp(-k (phi - 1))` (SPEC section 6,
//!   size-ratio sweep), fitted as the straight line
//!   `ln T_c = ln T_0 - k (phi - 1)`.
//! * [`power_law_fit`]: `y = A x^p`, fitted as
//!   `log10 y = log10 A + p log10 x`.
//!
//! The log-space fits minimise the squared *log* residuals (relative
//! errors), as MATLAB `polyfit` on the logged data does; both the log-space
//! and the linear-space `R^2` are reported.

use super::error::{AnalysisError, Result};

/// `y = intercept + slope * x`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearFit {
    pub intercept: f64,
    pub slope: f64,
    /// Coefficient of determination of the fitted data.
    pub r_squared: f64,
    /// Standard error of the slope, `sqrt(SS_res / ((n - 2) S_xx))`
    /// (zero when only two points are given).
    pub slope_std_error: f64,
    /// Standard error of the intercept,
    /// `sqrt(SS_res / (n - 2) (1/n + <x>^2 / S_xx))` (zero for two points).
    pub intercept_std_error: f64,
    /// Number of points fitted.
    pub points: usize,
}

impl LinearFit {
    /// Value of the fitted line at `x`.
    pub fn predict(&self, x: f64) -> f64 {
        self.intercept + self.slope * x
    }
}

/// `T_c = t0 * exp(-k (phi - 1))`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExponentialFit {
    /// `T_0`, the value at `phi = 1`.
    pub t0: f64,
    /// Decay rate `k`.
    pub k: f64,
    /// `R^2` of the straight-line fit of `ln T_c` against `phi - 1` (the
    /// quantity actually minimised).
    pub r_squared_log: f64,
    /// `R^2` of the fitted curve against the data in linear space.
    pub r_squared: f64,
}

impl ExponentialFit {
    /// Value of the fitted curve at size ratio `phi`.
    pub fn predict(&self, phi: f64) -> f64 {
        self.t0 * (-self.k * (phi - 1.0)).exp()
    }
}

/// `y = prefactor * x^exponent`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerLawFit {
    pub prefactor: f64,
    pub exponent: f64,
    /// `R^2` of the straight-line fit of `log10 y` against `log10 x`.
    pub r_squared_log: f64,
    /// `R^2` of the fitted curve against the data in linear space.
    pub r_squared: f64,
}

impl PowerLawFit {
    /// Value of the fitted curve at `x`.
    pub fn predict(&self, x: f64) -> f64 {
        self.prefactor * x.powf(self.exponent)
    }
}

fn check_pair(x: &[f64], y: &[f64]) -> Result<()> {
    if x.len() != y.len() {
        return Err(AnalysisError::LengthMismatch {
            what: "fit ordinates",
            expected: x.len(),
            got: y.len(),
        });
    }
    if x.len() < 2 {
        return Err(AnalysisError::TooShort {
            what: "fit",
            needed: 2,
            got: x.len(),
        });
    }
    if x.iter().chain(y).any(|v| !v.is_finite()) {
        return Err(AnalysisError::InvalidData {
            what: "fit",
            reason: "contains NaN or infinite values",
        });
    }
    Ok(())
}

/// Ordinary least squares `y = a + b x` on paired points.
///
/// Uses centred sums (`b = S_xy / S_xx`, `a = <y> - b <x>`) for accuracy.
pub fn linear_fit(x: &[f64], y: &[f64]) -> Result<LinearFit> {
    check_pair(x, y)?;
    linear_fit_iter(x.iter().copied().zip(y.iter().copied()), x.len())
}

/// Least squares on `n` points produced twice by a cloneable iterator;
/// lets log fits avoid building temporary vectors.
pub(crate) fn linear_fit_iter<I>(points: I, n: usize) -> Result<LinearFit>
where
    I: Iterator<Item = (f64, f64)> + Clone,
{
    if n < 2 {
        return Err(AnalysisError::TooShort {
            what: "fit",
            needed: 2,
            got: n,
        });
    }
    let nf = n as f64;
    let (sx, sy) = points
        .clone()
        .fold((0.0, 0.0), |(sx, sy), (x, y)| (sx + x, sy + y));
    let (mx, my) = (sx / nf, sy / nf);
    let (sxx, sxy, syy) = points.clone().fold((0.0, 0.0, 0.0), |(a, b, c), (x, y)| {
        let (dx, dy) = (x - mx, y - my);
        (a + dx * dx, b + dx * dy, c + dy * dy)
    });
    if sxx <= 0.0 || !sxx.is_finite() {
        return Err(AnalysisError::Degenerate {
            what: "all abscissae are equal",
        });
    }
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let ss_res: f64 = points
        .map(|(x, y)| {
            let r = y - (intercept + slope * x);
            r * r
        })
        .sum();
    let r_squared = r_squared_from(ss_res, syy);
    let residual_variance = if n > 2 { ss_res / (nf - 2.0) } else { 0.0 };
    let slope_std_error = (residual_variance / sxx).sqrt();
    let intercept_std_error = (residual_variance * (1.0 / nf + mx * mx / sxx)).sqrt();
    Ok(LinearFit {
        intercept,
        slope,
        r_squared,
        slope_std_error,
        intercept_std_error,
        points: n,
    })
}

fn r_squared_from(ss_res: f64, ss_tot: f64) -> f64 {
    if ss_tot > 0.0 {
        1.0 - ss_res / ss_tot
    } else if ss_res == 0.0 {
        1.0
    } else {
        0.0
    }
}

/// `R^2` of a model `predict` against data `(x, y)` in linear space.
fn r_squared_of_model(x: &[f64], y: &[f64], predict: impl Fn(f64) -> f64) -> f64 {
    let my = y.iter().sum::<f64>() / y.len() as f64;
    let (ss_res, ss_tot) = x.iter().zip(y).fold((0.0, 0.0), |(r, t), (&xi, &yi)| {
        let e = yi - predict(xi);
        (r + e * e, t + (yi - my) * (yi - my))
    });
    r_squared_from(ss_res, ss_tot)
}

/// Fit `T_c = T_0 exp(-k (phi - 1))` to a size-ratio sweep.
///
/// The fit is linear least squares of `ln T_c` against `phi - 1`; all
/// `T_c` must be strictly positive.
pub fn exponential_fit(phi: &[f64], t_c: &[f64]) -> Result<ExponentialFit> {
    check_pair(phi, t_c)?;
    if t_c.iter().any(|&t| t <= 0.0) {
        return Err(AnalysisError::InvalidData {
            what: "exponential fit",
            reason: "T_c must be > 0 to take its logarithm",
        });
    }
    let line = linear_fit_iter(
        phi.iter().zip(t_c).map(|(&p, &t)| (p - 1.0, t.ln())),
        phi.len(),
    )?;
    let mut fit = ExponentialFit {
        t0: line.intercept.exp(),
        k: -line.slope,
        r_squared_log: line.r_squared,
        r_squared: 0.0,
    };
    fit.r_squared = r_squared_of_model(phi, t_c, |p| fit.predict(p));
    Ok(fit)
}

/// Fit `y = A x^p` by least squares on `log10 y` vs `log10 x`
/// (requires `x > 0`, `y > 0`).
pub fn power_law_fit(x: &[f64], y: &[f64]) -> Result<PowerLawFit> {
    check_pair(x, y)?;
    if x.iter().chain(y).any(|&v| v <= 0.0) {
        return Err(AnalysisError::InvalidData {
            what: "power-law fit",
            reason: "x and y must be > 0 to take logarithms",
        });
    }
    let line = linear_fit_iter(
        x.iter().zip(y).map(|(&a, &b)| (a.log10(), b.log10())),
        x.len(),
    )?;
    let mut fit = PowerLawFit {
        prefactor: 10f64.powf(line.intercept),
        exponent: line.slope,
        r_squared_log: line.r_squared,
        r_squared: 0.0,
    };
    fit.r_squared = r_squared_of_model(x, y, |v| fit.predict(v));
    Ok(fit)
}
