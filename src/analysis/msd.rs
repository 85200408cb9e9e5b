//! Mean square displacement and diffusion coefficient.
//!
//! For an *unwrapped* trajectory `r_i = r(i dt)`, `i = 0..N-1`, the
//! time-origin averaged MSD at lag `k` is
//!
//! ```text
//! MSD(k dt) = (1 / (N - k)) sum_{i=0}^{N-1-k} |r_{i+k} - r_i|^2
//! ```
//!
//! per component and summed over components (3-D). At long times a
//! diffusive motion has `MSD = 2 d D t` in `d` dimensions
//! (`6 D t` in 3-D, `2 D t` per component); [`diffusion_coefficient`] fits
//! `MSD = c + 2 d D t` over a chosen window of lags by least squares (the
//! intercept absorbs a short-time ballistic offset). The direct sum costs
//! `O(N * max_lag)` and has no cancellation error, so a ballistic
//! trajectory gives `v^2 t^2` to rounding.

use std::ops::RangeInclusive;

use super::error::{AnalysisError, Result, require_positive};
use super::fit::{LinearFit, linear_fit_iter};

fn check_lags(len: usize, max_lag: usize) -> Result<()> {
    if len < 2 {
        return Err(AnalysisError::TooShort {
            what: "trajectory",
            needed: 2,
            got: len,
        });
    }
    if max_lag >= len {
        return Err(AnalysisError::InvalidParameter {
            name: "max_lag",
            reason: "must be smaller than the trajectory length",
        });
    }
    Ok(())
}

/// MSD of one coordinate for lags `0..=max_lag` (entry `k` is lag `k`).
pub fn mean_square_displacement(positions: &[f64], max_lag: usize) -> Result<Vec<f64>> {
    check_lags(positions.len(), max_lag)?;
    if positions.iter().any(|x| !x.is_finite()) {
        return Err(AnalysisError::InvalidData {
            what: "trajectory",
            reason: "contains NaN or infinite values",
        });
    }
    let n = positions.len();
    Ok((0..=max_lag)
        .map(|k| {
            let sum: f64 = positions[k..]
                .iter()
                .zip(&positions[..n - k])
                .map(|(a, b)| (a - b) * (a - b))
                .sum();
            sum / (n - k) as f64
        })
        .collect())
}

/// MSD of a 3-D trajectory, per component and in total.
#[derive(Debug, Clone, PartialEq)]
pub struct MeanSquareDisplacement3d {
    /// `<(x_{i+k} - x_i)^2>`, `<(y...)^2>`, `<(z...)^2>` for `k = 0..=max_lag`.
    pub components: [Vec<f64>; 3],
    /// `<|r_{i+k} - r_i|^2>`, the sum of the components.
    pub total: Vec<f64>,
}

/// MSD of a 3-D unwrapped trajectory for lags `0..=max_lag`.
pub fn mean_square_displacement_3d(
    positions: &[[f64; 3]],
    max_lag: usize,
) -> Result<MeanSquareDisplacement3d> {
    check_lags(positions.len(), max_lag)?;
    if positions.iter().flatten().any(|x| !x.is_finite()) {
        return Err(AnalysisError::InvalidData {
            what: "trajectory",
            reason: "contains NaN or infinite values",
        });
    }
    let n = positions.len();
    let mut components = [
        vec![0.0; max_lag + 1],
        vec![0.0; max_lag + 1],
        vec![0.0; max_lag + 1],
    ];
    for k in 0..=max_lag {
        let mut sums = [0.0; 3];
        for (later, earlier) in positions[k..].iter().zip(&positions[..n - k]) {
            for c in 0..3 {
                let d = later[c] - earlier[c];
                sums[c] += d * d;
            }
        }
        for c in 0..3 {
            components[c][k] = sums[c] / (n - k) as f64;
        }
    }
    let total = (0..=max_lag)
        .map(|k| components[0][k] + components[1][k] + components[2][k])
        .collect();
    Ok(MeanSquareDisplacement3d { components, total })
}

/// Lag times `k dt`, `k = 0..=max_lag`.
pub fn lag_times(sample_spacing: f64, max_lag: usize) -> Vec<f64> {
    (0..=max_lag).map(|k| k as f64 * sample_spacing).collect()
}

/// Diffusion coefficient from a linear fit of the MSD.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiffusionFit {
    /// `D = slope / (2 d)`.
    pub diffusion_coefficient: f64,
    /// Fit of `MSD` against lag time `t` (intercept, slope `2 d D`, `R^2`).
    pub fit: LinearFit,
}

/// Fit `MSD(t) = c + 2 d D t` over the lags in `fit_lags` (indices into
/// `msd`, inclusive, e.g. `10..=100` for the long-time part), with
/// `dimensions = d` (1 per component, 3 for the total 3-D MSD).
pub fn diffusion_coefficient(
    msd: &[f64],
    sample_spacing: f64,
    dimensions: usize,
    fit_lags: RangeInclusive<usize>,
) -> Result<DiffusionFit> {
    require_positive("sample_spacing", sample_spacing)?;
    if dimensions == 0 {
        return Err(AnalysisError::InvalidParameter {
            name: "dimensions",
            reason: "must be >= 1",
        });
    }
    let (first, last) = (*fit_lags.start(), *fit_lags.end());
    if last >= msd.len() || first >= last {
        return Err(AnalysisError::EmptyBand {
            low: first as f64 * sample_spacing,
            high: last as f64 * sample_spacing,
            points: (last + 1).min(msd.len()).saturating_sub(first),
        });
    }
    if msd[first..=last].iter().any(|v| !v.is_finite()) {
        return Err(AnalysisError::InvalidData {
            what: "msd",
            reason: "contains NaN or infinite values",
        });
    }
    let points = (first..=last).map(|k| (k as f64 * sample_spacing, msd[k]));
    let fit = linear_fit_iter(points, last - first + 1)?;
    Ok(DiffusionFit {
        diffusion_coefficient: fit.slope / (2.0 * dimensions as f64),
        fit,
    })
}
