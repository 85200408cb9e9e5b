//! The single error type of the analysis library.

use std::fmt;

/// Bad input to an analysis routine.
#[derive(Debug, Clone, PartialEq)]
pub enum AnalysisError {
    /// A series (or point set) has fewer samples than the method needs.
    TooShort {
        what: &'static str,
        needed: usize,
        got: usize,
    },
    /// Two inputs that must have the same length do not.
    LengthMismatch {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    /// A parameter is out of its valid range (non-positive spacing, Hurst
    /// exponent outside (0, 1), unsupported wavelet order, ...).
    InvalidParameter {
        name: &'static str,
        reason: &'static str,
    },
    /// A frequency band or fit window contains too few points to fit.
    EmptyBand { low: f64, high: f64, points: usize },
    /// Input data contain NaN or infinite values, or values outside the
    /// domain of a transform (e.g. non-positive values for a log fit).
    InvalidData {
        what: &'static str,
        reason: &'static str,
    },
    /// The problem is degenerate (e.g. all abscissae equal in a fit).
    Degenerate { what: &'static str },
}

/// Result alias used throughout [`crate::analysis`].
pub type Result<T> = std::result::Result<T, AnalysisError>;

impl fmt::Display for AnalysisError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::TooShort { what, needed, got } => {
                write!(f, "{what}: need at least {needed} samples, got {got}")
            }
            Self::LengthMismatch {
                what,
                expected,
                got,
            } => write!(f, "{what}: expected length {expected}, got {got}"),
            Self::InvalidParameter { name, reason } => {
                write!(f, "invalid parameter `{name}`: {reason}")
            }
            Self::EmptyBand { low, high, points } => write!(
                f,
                "band [{low}, {high}] holds {points} usable point(s), at least 2 needed"
            ),
            Self::InvalidData { what, reason } => write!(f, "invalid data in {what}: {reason}"),
            Self::Degenerate { what } => write!(f, "degenerate problem: {what}"),
        }
    }
}

impl std::error::Error for AnalysisError {}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn require_positive(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(AnalysisError::InvalidParameter {
            name,
            reason: "must be finite and > 0",
        })
    }
}

/// Checks that `series` has at least `needed` samples, all finite.
pub(crate) fn require_series(what: &'static str, series: &[f64], needed: usize) -> Result<()> {
    if series.len() < needed {
        return Err(AnalysisError::TooShort {
            what,
            needed,
            got: series.len(),
        });
    }
    if series.iter().any(|v| !v.is_finite()) {
        return Err(AnalysisError::InvalidData {
            what,
            reason: "contains NaN or infinite values",
        });
    }
    Ok(())
}
