//! Histograms and moments (SPEC section 6: histograms of `Y*` and `V_y`,
//! RMS of `Y`, `F_y` and `V_y`).
//!
//! * mean `<x> = (1/N) sum x`
//! * variance `(1/(N-1)) sum (x - <x>)^2` (MATLAB `var` default) and the
//!   population form `(1/N) sum (x - <x>)^2`
//! * `rms = sqrt((1/N) sum x^2)` (not mean-removed, as MATLAB `rms`)
//! * the `*_nonzero` variants use only samples `x != 0`: the contact force
//!   `F_y` is exactly zero while the particle has no contact, and the
//!   source averages over samples with a contact only.

use super::error::{AnalysisError, Result, require_series};

/// Counts in fixed bins `[e_i, e_{i+1})`, the last bin closed
/// `[e_{n-1}, e_n]` (MATLAB `histcounts`, NumPy `histogram`).
#[derive(Debug, Clone, PartialEq)]
pub struct Histogram {
    /// Bin edges, strictly increasing, `counts.len() + 1` of them.
    pub edges: Vec<f64>,
    /// Samples per bin.
    pub counts: Vec<u64>,
    /// Samples below the first edge.
    pub below: u64,
    /// Samples above the last edge.
    pub above: u64,
    /// NaN samples (counted nowhere else).
    pub not_a_number: u64,
}

impl Histogram {
    /// Samples that fell in a bin.
    pub fn in_range(&self) -> u64 {
        self.counts.iter().sum()
    }

    /// Bin centres `(e_i + e_{i+1}) / 2`.
    pub fn centres(&self) -> Vec<f64> {
        self.edges.windows(2).map(|e| 0.5 * (e[0] + e[1])).collect()
    }

    /// Probability density `count_i / (N_in * width_i)` (MATLAB
    /// `'Normalization','pdf'` over the in-range samples), integrating to 1;
    /// all zeros if no sample is in range.
    pub fn density(&self) -> Vec<f64> {
        let total = self.in_range();
        self.counts
            .iter()
            .zip(self.edges.windows(2))
            .map(|(&c, e)| {
                if total == 0 {
                    0.0
                } else {
                    c as f64 / (total as f64 * (e[1] - e[0]))
                }
            })
            .collect()
    }

    /// Fraction of in-range samples per bin (`'Normalization','probability'`).
    pub fn probability(&self) -> Vec<f64> {
        let total = self.in_range().max(1) as f64;
        self.counts.iter().map(|&c| c as f64 / total).collect()
    }
}

/// `bins + 1` equally spaced edges from `min` to `max`.
pub fn uniform_edges(min: f64, max: f64, bins: usize) -> Result<Vec<f64>> {
    if !(min.is_finite() && max.is_finite() && max > min) {
        return Err(AnalysisError::InvalidParameter {
            name: "max",
            reason: "bin range must be finite with max > min",
        });
    }
    if bins == 0 {
        return Err(AnalysisError::InvalidParameter {
            name: "bins",
            reason: "must be >= 1",
        });
    }
    let width = (max - min) / bins as f64;
    let mut edges: Vec<f64> = (0..=bins).map(|i| min + width * i as f64).collect();
    edges[bins] = max;
    Ok(edges)
}

/// Histogram of `data` over the given strictly increasing `edges`.
pub fn histogram(data: &[f64], edges: &[f64]) -> Result<Histogram> {
    if edges.len() < 2 {
        return Err(AnalysisError::TooShort {
            what: "histogram edges",
            needed: 2,
            got: edges.len(),
        });
    }
    if edges.iter().any(|e| !e.is_finite()) || edges.windows(2).any(|e| e[1] <= e[0]) {
        return Err(AnalysisError::InvalidParameter {
            name: "edges",
            reason: "must be finite and strictly increasing",
        });
    }
    let bins = edges.len() - 1;
    let (first, last) = (edges[0], edges[bins]);
    let mut h = Histogram {
        edges: edges.to_vec(),
        counts: vec![0; bins],
        below: 0,
        above: 0,
        not_a_number: 0,
    };
    for &x in data {
        if x.is_nan() {
            h.not_a_number += 1;
        } else if x < first {
            h.below += 1;
        } else if x > last {
            h.above += 1;
        } else {
            // Index of the last edge <= x, capped so x == last lands in
            // the final (closed) bin.
            let bin = edges.partition_point(|&e| e <= x).saturating_sub(1);
            h.counts[bin.min(bins - 1)] += 1;
        }
    }
    Ok(h)
}

/// Histogram with `bins` equal bins on `[min, max]` (the source uses 100
/// bins for `Y*`).
pub fn histogram_uniform(data: &[f64], min: f64, max: f64, bins: usize) -> Result<Histogram> {
    histogram(data, &uniform_edges(min, max, bins)?)
}

/// Arithmetic mean.
pub fn mean(data: &[f64]) -> Result<f64> {
    require_series("mean", data, 1)?;
    Ok(data.iter().sum::<f64>() / data.len() as f64)
}

fn sum_squared_deviations(data: &[f64]) -> Result<f64> {
    let m = mean(data)?;
    Ok(data.iter().map(|x| (x - m) * (x - m)).sum())
}

/// Sample variance `(1/(N-1)) sum (x - <x>)^2` (needs two samples).
pub fn variance(data: &[f64]) -> Result<f64> {
    require_series("variance", data, 2)?;
    Ok(sum_squared_deviations(data)? / (data.len() - 1) as f64)
}

/// Population variance `(1/N) sum (x - <x>)^2`.
pub fn population_variance(data: &[f64]) -> Result<f64> {
    Ok(sum_squared_deviations(data)? / data.len() as f64)
}

/// Root mean square `sqrt((1/N) sum x^2)`.
pub fn rms(data: &[f64]) -> Result<f64> {
    require_series("rms", data, 1)?;
    Ok((data.iter().map(|x| x * x).sum::<f64>() / data.len() as f64).sqrt())
}

fn nonzero(data: &[f64]) -> Result<(usize, f64, f64)> {
    require_series("non-zero samples", data, 0)?;
    let (count, sum, sum_sq) = data
        .iter()
        .filter(|&&x| x != 0.0)
        .fold((0usize, 0.0, 0.0), |(n, s, q), &x| {
            (n + 1, s + x, q + x * x)
        });
    if count == 0 {
        return Err(AnalysisError::TooShort {
            what: "non-zero samples",
            needed: 1,
            got: 0,
        });
    }
    Ok((count, sum, sum_sq))
}

/// Mean over the non-zero samples only.
pub fn mean_nonzero(data: &[f64]) -> Result<f64> {
    let (n, sum, _) = nonzero(data)?;
    Ok(sum / n as f64)
}

/// RMS over the non-zero samples only, `sqrt(sum_{x != 0} x^2 / N_{x != 0})`
/// (the source's RMS of `F_y` over samples with a contact).
pub fn rms_nonzero(data: &[f64]) -> Result<f64> {
    let (n, _, sum_sq) = nonzero(data)?;
    Ok((sum_sq / n as f64).sqrt())
}

/// Number of non-zero samples (e.g. samples with a contact).
pub fn count_nonzero(data: &[f64]) -> usize {
    data.iter().filter(|&&x| x != 0.0).count()
}
