//! Fits declared in a study file (`[[fit]]`), made by `collect` on the point
//! means of a metric against an axis value, optionally one fit per value of
//! a second axis (`by`); unweighted least squares (`analysis::fit`):
//! `linear` `y = a + b x`, `exponential` `y = T_0 exp(-k (x - 1))` (the
//! source's `T_c(phi)`), `power_law` `y = A x^p`; the exponential and the
//! power law are straight lines in log space, whose slope error gives the
//! error of `k` and `p`, and whose intercept error that of `T_0` and `A`
//! (to first order).

use crate::analysis::fit::linear_fit;
use serde::Deserialize;

/// The fitted models.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum FitModel {
    Linear,
    Exponential,
    PowerLaw,
}

impl FitModel {
    /// The name as written in a study file.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Linear => "linear",
            Self::Exponential => "exponential",
            Self::PowerLaw => "power_law",
        }
    }
}

/// One `[[fit]]` table.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitSpec {
    /// A metric of the study.
    pub metric: String,
    /// The axis key giving the abscissa.
    pub x: String,
    pub model: FitModel,
    /// An axis key: one fit per value of it.
    #[serde(default)]
    pub by: Option<String>,
}

/// A fit's parameters: `(name, value, standard error if known)`, and `R^2`.
#[derive(Clone, Debug, PartialEq)]
pub struct FitResult {
    pub parameters: Vec<(&'static str, f64, Option<f64>)>,
    pub r_squared: f64,
    pub points: usize,
}

/// Fits `model` to the points `(x, y)` (non-positive values dropped for the log models).
pub fn fit(model: FitModel, x: &[f64], y: &[f64]) -> Option<FitResult> {
    let (xs, ys): (Vec<f64>, Vec<f64>) = x
        .iter()
        .zip(y)
        .filter(|(a, b)| match model {
            FitModel::Linear => a.is_finite() && b.is_finite(),
            FitModel::Exponential => a.is_finite() && **b > 0.0,
            FitModel::PowerLaw => **a > 0.0 && **b > 0.0,
        })
        .map(|(a, b)| match model {
            FitModel::Linear => (*a, *b),
            FitModel::Exponential => (a - 1.0, b.ln()),
            FitModel::PowerLaw => (a.log10(), b.log10()),
        })
        .unzip();
    let line = linear_fit(&xs, &ys).ok()?;
    let se = (line.points > 2).then_some(line.slope_std_error);
    let se_a = (line.points > 2).then_some(line.intercept_std_error);
    // T_0 = e^a and A = 10^a: first-order propagation of se(a),
    // se(T_0) = T_0 se(a), se(A) = A ln(10) se(a).
    let (t0, prefactor) = (line.intercept.exp(), 10f64.powf(line.intercept));
    let parameters = match model {
        FitModel::Linear => vec![
            ("intercept", line.intercept, se_a),
            ("slope", line.slope, se),
        ],
        FitModel::Exponential => vec![("t0", t0, se_a.map(|s| t0 * s)), ("k", -line.slope, se)],
        FitModel::PowerLaw => vec![
            (
                "prefactor",
                prefactor,
                se_a.map(|s| prefactor * 10f64.ln() * s),
            ),
            ("exponent", line.slope, se),
        ],
    };
    Some(FitResult {
        parameters,
        r_squared: line.r_squared,
        points: line.points,
    })
}
