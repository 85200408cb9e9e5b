//! Steady-state (warm-up truncation) detection: where the initial
//! transient of a run ends, so that long-term averages start after it.
//!
//! * **MSER-5** (White 1997, "An effective truncation heuristic for bias
//!   reduction in simulation output", Simulation 69(6), 323–334): the
//!   series is reduced to `n` means `Y_j` of `b = 5` consecutive samples
//!   (a trailing partial batch is dropped), and the truncation `d*` (in
//!   batches) minimises
//!
//!   ```text
//!   MSER(d) = (1/(n-d)^2) sum_{j=d+1}^{n} (Y_j - Ybar(d))^2,
//!   Ybar(d) = (1/(n-d)) sum_{j=d+1}^{n} Y_j,      0 <= d <= floor(n/2)
//!   ```
//!
//!   (ties: the smallest `d`). A minimum at the end of the allowed range
//!   means the series has not reached steady state; as noise moves the
//!   minimum of a still-decreasing `MSER(d)` a few batches off the end,
//!   "at the end" is `d* >= floor(n/2) - ceil(e floor(n/2))` with the
//!   end margin `e` (default 5 % of the range).
//!   The truncation index in samples is `b d*`. `MSER(d)` is evaluated
//!   for all `d` in `O(n)` from suffix sums of `Y` and `Y^2`.
//! * **Windowed means** ([`windowed_means_check`]): the record after a
//!   candidate index is split into `k` windows of equal length; it is
//!   steady if every window mean is within `tol |m|` or `z SE` of the
//!   overall mean `m` (the exact rule is on [`windowed_means_check`]).
//!   [`SteadyRule::WindowedMeans`] takes the earliest batch boundary in
//!   the first half that passes; [`SteadyRule::MserConfirmed`] requires
//!   the MSER-5 point to pass.
//! * **Several series** ([`detect`]): the steady-state time of a set of
//!   series sampled at the same times (kinetic energy, wall slips, wall
//!   stresses, ...) is the latest of their truncation times, and the
//!   series that set it is named.

use super::error::{AnalysisError, Result, require_series};

/// How a truncation point is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SteadyRule {
    /// MSER over batch means (MSER-5 with the default batch size).
    #[default]
    Mser,
    /// The MSER point, accepted only if [`windowed_means_check`] passes
    /// after it.
    MserConfirmed,
    /// The earliest batch boundary in the first half of the record after
    /// which [`windowed_means_check`] passes.
    WindowedMeans,
}

/// Parameters of [`detect`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyOptions {
    /// Samples per batch mean `b` (5 for MSER-5).
    pub batch_size: usize,
    /// Fewest batches `n` a series must hold (a shorter one is an error).
    pub min_batches: usize,
    /// End margin `e`: an MSER minimum in the last fraction `e` of the
    /// allowed range `0..=floor(n/2)` counts as "not reached".
    pub end_margin: f64,
    /// The truncation rule.
    pub rule: SteadyRule,
    /// Windows `k` of the windowed-means test.
    pub windows: usize,
    /// Batches per window used for the standard error of a window mean.
    pub batches_per_window: usize,
    /// Relative tolerance `tol` of a window mean (0.05 = 5 %).
    pub tolerance: f64,
    /// Standard errors `z` a window mean may deviate by.
    pub standard_errors: f64,
}

impl Default for SteadyOptions {
    fn default() -> Self {
        Self {
            batch_size: 5,
            min_batches: 20,
            end_margin: 0.05,
            rule: SteadyRule::Mser,
            windows: 4,
            batches_per_window: 10,
            tolerance: 0.05,
            standard_errors: 2.0,
        }
    }
}

/// Truncation of one series.
#[derive(Debug, Clone, PartialEq)]
pub struct Truncation {
    /// Name of the series.
    pub name: String,
    /// First steady sample (`None` if not reached).
    pub index: Option<usize>,
    /// `times[index]` (`None` if not reached or no times were given).
    pub time: Option<f64>,
    /// Whether the series reached steady state.
    pub reached: bool,
}

/// Steady state of a set of series.
#[derive(Debug, Clone, PartialEq)]
pub struct SteadyState {
    /// Steady-state time: the latest per-series truncation time.
    pub time: Option<f64>,
    /// First steady sample: the latest per-series truncation index.
    pub index: Option<usize>,
    /// The series that set it (the first one not reached, if any).
    pub set_by: String,
    /// The rule used.
    pub rule: SteadyRule,
    /// Whether every series reached steady state.
    pub reached: bool,
    /// The per-series results, in input order.
    pub series: Vec<Truncation>,
}

/// Outcome of [`windowed_means_check`].
#[derive(Debug, Clone, PartialEq)]
pub struct WindowCheck {
    /// Mean `m` over the tested samples.
    pub mean: f64,
    /// Window means `w_i`.
    pub window_means: Vec<f64>,
    /// Batch-means standard error of one window mean.
    pub standard_error: f64,
    /// Whether every window mean passed.
    pub passed: bool,
}

/// Prefix sums `P_i = sum_{j<i} (x_j - c)` with `c = x_0`, for `O(1)`
/// means of any range.
struct Prefix {
    sums: Vec<f64>,
    shift: f64,
}

impl Prefix {
    fn new(series: &[f64]) -> Self {
        let shift = series.first().copied().unwrap_or(0.0);
        let mut sums = Vec::with_capacity(series.len() + 1);
        sums.push(0.0);
        let mut acc = 0.0;
        for &x in series {
            acc += x - shift;
            sums.push(acc);
        }
        Self { sums, shift }
    }

    /// Mean of samples `a..b` (`a < b`).
    fn mean(&self, a: usize, b: usize) -> f64 {
        (self.sums[b] - self.sums[a]) / (b - a) as f64 + self.shift
    }
}

/// Means of consecutive batches of `batch_size` samples; a trailing
/// partial batch is dropped.
pub fn batch_means(series: &[f64], batch_size: usize) -> Result<Vec<f64>> {
    require_batch_size(batch_size)?;
    Ok(series
        .chunks_exact(batch_size)
        .map(|c| c.iter().sum::<f64>() / batch_size as f64)
        .collect())
}

/// `MSER(d)` for `d = 0..=floor(n/2)` over batch means `Y` (module
/// docs), from suffix sums of `Y - c` and `(Y - c)^2` with `c` the mean.
pub fn mser_statistic(batches: &[f64]) -> Result<Vec<f64>> {
    require_series("MSER batch means", batches, 2)?;
    let n = batches.len();
    let c = batches.iter().sum::<f64>() / n as f64;
    let (mut s, mut q) = (0.0, 0.0);
    let mut out = vec![0.0; n / 2 + 1];
    for d in (0..n).rev() {
        let y = batches[d] - c;
        s += y;
        q += y * y;
        if d <= n / 2 {
            let m = (n - d) as f64;
            out[d] = (q - s * s / m).max(0.0) / (m * m);
        }
    }
    Ok(out)
}

/// MSER truncation in samples: `b d*` with `d*` the minimiser of
/// [`mser_statistic`] over the batch means of size `batch_size`, or
/// `None` if `d* >= floor(n/2) - ceil(end_margin floor(n/2))` (not
/// steady).
pub fn mser_truncation(
    series: &[f64],
    batch_size: usize,
    end_margin: f64,
) -> Result<Option<usize>> {
    require_fraction("end_margin", end_margin)?;
    let batches = batch_means(series, batch_size)?;
    let stat = mser_statistic(&batches)?;
    // `min_by` returns the first of equal minima: ties go to the smallest d.
    let best = stat
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .map_or(0, |(d, _)| d);
    let half = stat.len() - 1;
    let end = half - (end_margin * half as f64).ceil() as usize;
    Ok((best < end).then_some(best * batch_size))
}

/// Windowed-means test of `series[start..]`.
///
/// The `L = len - start` samples after `start` are cut into
/// `B = k * batches_per_window` batches of `floor(L/B)` samples (the
/// remainder at the end is dropped) and grouped into `k` windows of
/// `batches_per_window` batches. With `m` the mean of the tested samples,
/// `w_i` the window means, `s` the sample standard deviation of the `B`
/// batch means and `SE = s / sqrt(batches_per_window)` the batch-means
/// standard error of one window mean, the record is steady if for every
/// window
///
/// ```text
/// |w_i - m| <= max(tol |m|, z SE).
/// ```
pub fn windowed_means_check(
    series: &[f64],
    start: usize,
    opts: &SteadyOptions,
) -> Result<WindowCheck> {
    require_series("windowed-means series", series, 1)?;
    validate(opts)?;
    check_at(&Prefix::new(series), start, opts)
}

fn check_at(prefix: &Prefix, start: usize, opts: &SteadyOptions) -> Result<WindowCheck> {
    let len = prefix.sums.len() - 1;
    let per_window = opts.batches_per_window;
    let total = opts.windows * per_window;
    let batch = len.saturating_sub(start) / total;
    if batch == 0 {
        return Err(AnalysisError::TooShort {
            what: "windowed-means test (samples after the start)",
            needed: total,
            got: len.saturating_sub(start),
        });
    }
    let at = |j: usize| start + j * batch;
    let means: Vec<f64> = (0..total).map(|j| prefix.mean(at(j), at(j + 1))).collect();
    let mean = means.iter().sum::<f64>() / total as f64;
    let var = means.iter().map(|y| (y - mean).powi(2)).sum::<f64>() / (total - 1) as f64;
    let standard_error = (var / per_window as f64).sqrt();
    let window_means: Vec<f64> = (0..opts.windows)
        .map(|i| prefix.mean(at(i * per_window), at((i + 1) * per_window)))
        .collect();
    let allowed = (opts.tolerance * mean.abs()).max(opts.standard_errors * standard_error);
    let passed = window_means.iter().all(|w| (w - mean).abs() <= allowed);
    Ok(WindowCheck {
        mean,
        window_means,
        standard_error,
        passed,
    })
}

/// Earliest batch boundary `b d`, `0 <= d < floor(n/2)`, after which
/// [`windowed_means_check`] passes, or `None`.
fn windowed_truncation(series: &[f64], opts: &SteadyOptions) -> Result<Option<usize>> {
    let prefix = Prefix::new(series);
    let half = series.len() / opts.batch_size / 2;
    for d in 0..half {
        if check_at(&prefix, d * opts.batch_size, opts)?.passed {
            return Ok(Some(d * opts.batch_size));
        }
    }
    Ok(None)
}

/// Truncation index of one series under `opts.rule`.
pub fn truncation_index(series: &[f64], opts: &SteadyOptions) -> Result<Option<usize>> {
    validate(opts)?;
    require_series(
        "steady-state series",
        series,
        opts.batch_size * opts.min_batches,
    )?;
    match opts.rule {
        SteadyRule::Mser => mser_truncation(series, opts.batch_size, opts.end_margin),
        SteadyRule::MserConfirmed => {
            match mser_truncation(series, opts.batch_size, opts.end_margin)? {
                Some(i) => Ok(windowed_means_check(series, i, opts)?.passed.then_some(i)),
                None => Ok(None),
            }
        }
        SteadyRule::WindowedMeans => windowed_truncation(series, opts),
    }
}

/// Steady state of `series` (name, samples), all sampled at `times`
/// (pass an empty `times` for indices only): the latest per-series
/// truncation under `opts.rule`, named by the series that set it. Not
/// reached if any series is not; then `set_by` names the first such.
pub fn detect(
    times: &[f64],
    series: &[(&str, &[f64])],
    opts: &SteadyOptions,
) -> Result<SteadyState> {
    let Some((_, first)) = series.first() else {
        return Err(no_series());
    };
    let len = first.len();
    check_lengths(times, series, len)?;
    let results = series
        .iter()
        .map(|(name, data)| {
            let index = truncation_index(data, opts)?;
            Ok(Truncation {
                name: (*name).to_string(),
                index,
                time: index.and_then(|i| times.get(i).copied()),
                reached: index.is_some(),
            })
        })
        .collect::<Result<Vec<_>>>()?;
    combine(results, opts.rule)
}

fn check_lengths(times: &[f64], series: &[(&str, &[f64])], len: usize) -> Result<()> {
    if let Some((_, data)) = series.iter().find(|(_, d)| d.len() != len) {
        return Err(AnalysisError::LengthMismatch {
            what: "steady-state series",
            expected: len,
            got: data.len(),
        });
    }
    if !times.is_empty() {
        if times.len() != len {
            return Err(AnalysisError::LengthMismatch {
                what: "steady-state sample times",
                expected: len,
                got: times.len(),
            });
        }
        require_series("steady-state sample times", times, 0)?;
    }
    Ok(())
}

/// The first unreached series, else the first with the latest index
/// (`max_by_key` keeps the last maximum, hence `rev`).
fn combine(series: Vec<Truncation>, rule: SteadyRule) -> Result<SteadyState> {
    let unreached = series.iter().find(|t| !t.reached);
    let latest = series.iter().rev().max_by_key(|t| t.index);
    let Some(decisive) = unreached.or(latest) else {
        return Err(no_series());
    };
    let reached = unreached.is_none();
    Ok(SteadyState {
        time: if reached { decisive.time } else { None },
        index: if reached { decisive.index } else { None },
        set_by: decisive.name.clone(),
        rule,
        reached,
        series,
    })
}

fn no_series() -> AnalysisError {
    AnalysisError::InvalidParameter {
        name: "series",
        reason: "at least one series is needed",
    }
}

fn require_batch_size(batch_size: usize) -> Result<()> {
    if batch_size == 0 {
        return Err(AnalysisError::InvalidParameter {
            name: "batch_size",
            reason: "must be >= 1",
        });
    }
    Ok(())
}

fn require_fraction(name: &'static str, value: f64) -> Result<()> {
    if (0.0..1.0).contains(&value) {
        Ok(())
    } else {
        Err(AnalysisError::InvalidParameter {
            name,
            reason: "must be in [0, 1)",
        })
    }
}

fn validate(opts: &SteadyOptions) -> Result<()> {
    require_batch_size(opts.batch_size)?;
    let invalid = |name, reason| Err(AnalysisError::InvalidParameter { name, reason });
    if opts.min_batches < 2 {
        return invalid("min_batches", "must be >= 2");
    }
    require_fraction("end_margin", opts.end_margin)?;
    if opts.windows < 2 || opts.batches_per_window < 1 {
        return invalid("windows", "need windows >= 2 and batches_per_window >= 1");
    }
    if !(opts.tolerance.is_finite() && opts.tolerance >= 0.0) {
        return invalid("tolerance", "must be finite and >= 0");
    }
    if !(opts.standard_errors.is_finite() && opts.standard_errors >= 0.0) {
        return invalid("standard_errors", "must be finite and >= 0");
    }
    Ok(())
}
