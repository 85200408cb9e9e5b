//! Discrete wavelet transform: Mallat filter bank with Daubechies
//! `db1..db6` (SPEC section 6: db3, 5 levels, `A1..A5`, `D1..D5`).
//!
//! Conventions follow MATLAB `wavedec`/`waverec`/`wrcoef` and PyWavelets
//! exactly. With the decomposition filters `g` (low-pass) and `h`
//! (high-pass) of length `F`, one analysis step of `x` (length `N`) is
//!
//! ```text
//! cA[i] = sum_j g[j] x~[2i + s - j],   cD[i] = sum_j h[j] x~[2i + s - j]
//! ```
//!
//! * [`ExtensionMode::Symmetric`] (MATLAB's default `'sym'`, PyWavelets
//!   `mode='symmetric'`): half-point symmetric extension
//!   `x~[-1-k] = x[k]`, `x~[N+k] = x[N-1-k]` (repeated for short signals),
//!   `s = 1`, giving `floor((N + F - 1) / 2)` coefficients. Redundant
//!   near the ends, hence *not* exactly energy preserving.
//! * [`ExtensionMode::Periodization`] (MATLAB `'per'`, PyWavelets
//!   `mode='periodization'`): `x~` periodic, `s = F/2`, `N/2` coefficients;
//!   an orthogonal transform (energy preserving). Requires `N` divisible
//!   by `2^levels`.
//!
//! Synthesis is the transpose of the analysis restricted to the `N`
//! original samples, `x[m] = sum_i cA[i] g[2i + s - m] + cD[i] h[2i + s - m]`,
//! which is PyWavelets' `idwt` (upsampling convolution with the
//! reconstruction filters, keeping the centre). It inverts the analysis
//! exactly in both modes.
//!
//! `A_j` and `D_j` ([`reconstruct_approximation`], [`reconstruct_detail`],
//! as MATLAB `wrcoef`) are obtained by [`waverec`] with every other
//! coefficient array treated as zero. By linearity
//! `x = A_J + D_J + ... + D_1` and `A_{j-1} = A_j + D_j` hold to rounding.

use super::error::{AnalysisError, Result, require_series};

/// Scaling (reconstruction low-pass) filters `h_0..h_{2N-1}` in the
/// standard order of Daubechies' table, `sum h = sqrt(2)`.
const DB1: [f64; 2] = [
    std::f64::consts::FRAC_1_SQRT_2,
    std::f64::consts::FRAC_1_SQRT_2,
];
const DB2: [f64; 4] = [
    0.48296291314453416,
    0.8365163037378079,
    0.2241438680420134,
    -0.12940952255126037,
];
const DB3: [f64; 6] = [
    0.33267055295008263,
    0.8068915093110925,
    0.45987750211849154,
    -0.13501102001025458,
    -0.08544127388202666,
    0.03522629188570953,
];
const DB4: [f64; 8] = [
    0.2303778133088965,
    0.7148465705529157,
    0.6308807679298589,
    -0.027983769416859854,
    -0.18703481171909309,
    0.030841381835560764,
    0.0328830116668852,
    -0.010597401785069032,
];
const DB5: [f64; 10] = [
    0.16010239797419293,
    0.6038292697971896,
    0.7243085284377729,
    0.13842814590132074,
    -0.24229488706638203,
    -0.032244869584638375,
    0.07757149384004572,
    -0.006241490212798274,
    -0.012580751999081999,
    0.0033357252854737712,
];
const DB6: [f64; 12] = [
    0.11154074335010947,
    0.49462389039845306,
    0.7511339080210954,
    0.31525035170919763,
    -0.22626469396543983,
    -0.12976686756726194,
    0.09750160558732304,
    0.027522865530305727,
    -0.03158203931748603,
    0.0005538422011614961,
    0.004777257510945511,
    -0.0010773010853084796,
];

/// Daubechies orthogonal wavelet `dbN` with `N` vanishing moments and
/// filters of length `2N`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Daubechies {
    Db1,
    Db2,
    Db3,
    Db4,
    Db5,
    Db6,
}

impl Daubechies {
    /// `dbN` for `N` in `1..=6`.
    pub fn from_order(order: usize) -> Result<Self> {
        Ok(match order {
            1 => Self::Db1,
            2 => Self::Db2,
            3 => Self::Db3,
            4 => Self::Db4,
            5 => Self::Db5,
            6 => Self::Db6,
            _ => {
                return Err(AnalysisError::InvalidParameter {
                    name: "order",
                    reason: "Daubechies order must be in 1..=6",
                });
            }
        })
    }

    /// Number of vanishing moments `N`.
    pub fn order(self) -> usize {
        self.scaling_filter().len() / 2
    }

    /// Filter length `F = 2N`.
    pub fn filter_length(self) -> usize {
        self.scaling_filter().len()
    }

    /// Scaling filter `h_k` (= reconstruction low-pass, MATLAB/PyWavelets
    /// `rec_lo`), normalised to `sum h = sqrt(2)`, `sum h^2 = 1`.
    pub fn scaling_filter(self) -> &'static [f64] {
        match self {
            Self::Db1 => &DB1,
            Self::Db2 => &DB2,
            Self::Db3 => &DB3,
            Self::Db4 => &DB4,
            Self::Db5 => &DB5,
            Self::Db6 => &DB6,
        }
    }

    /// The four quadrature-mirror filters.
    pub fn filter_bank(self) -> FilterBank {
        let rec_lo = self.scaling_filter().to_vec();
        let f = rec_lo.len();
        let dec_lo: Vec<f64> = rec_lo.iter().rev().copied().collect();
        // dec_hi[k] = (-1)^(k+1) dec_lo[F-1-k] = (-1)^(k+1) h[k].
        let dec_hi: Vec<f64> = (0..f)
            .map(|k| if k % 2 == 0 { -rec_lo[k] } else { rec_lo[k] })
            .collect();
        let rec_hi = dec_hi.iter().rev().copied().collect();
        FilterBank {
            dec_lo,
            dec_hi,
            rec_lo,
            rec_hi,
        }
    }
}

/// Decomposition and reconstruction filters, in MATLAB `wfilters` /
/// PyWavelets `Wavelet.filter_bank` order.
#[derive(Debug, Clone, PartialEq)]
pub struct FilterBank {
    pub dec_lo: Vec<f64>,
    pub dec_hi: Vec<f64>,
    pub rec_lo: Vec<f64>,
    pub rec_hi: Vec<f64>,
}

/// Boundary handling of the filter bank.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ExtensionMode {
    /// Half-point symmetric extension (MATLAB `'sym'`, PyWavelets
    /// `'symmetric'`).
    #[default]
    Symmetric,
    /// Periodic, non-redundant (MATLAB `'per'`, PyWavelets
    /// `'periodization'`); orthogonal.
    Periodization,
}

impl ExtensionMode {
    /// Offset `s` of the analysis sum for filter length `f`.
    fn shift(self, f: usize) -> usize {
        match self {
            Self::Symmetric => 1,
            Self::Periodization => f / 2,
        }
    }

    /// Number of coefficients produced from `n` samples.
    fn coefficient_len(self, n: usize, f: usize) -> usize {
        match self {
            Self::Symmetric => (n + f - 1) / 2,
            Self::Periodization => n / 2,
        }
    }

    /// Index into the original signal of extended index `k` (may be
    /// negative or `>= n`).
    fn source_index(self, k: isize, n: usize) -> usize {
        let n = n as isize;
        match self {
            Self::Symmetric => {
                let m = k.rem_euclid(2 * n);
                (if m >= n { 2 * n - 1 - m } else { m }) as usize
            }
            Self::Periodization => k.rem_euclid(n) as usize,
        }
    }
}

/// Multi-level decomposition `[cA_J; cD_J, ..., cD_1]`.
#[derive(Debug, Clone, PartialEq)]
pub struct WaveletDecomposition {
    pub wavelet: Daubechies,
    pub mode: ExtensionMode,
    /// Approximation coefficients `cA_J` of the coarsest level `J`.
    pub approximation: Vec<f64>,
    /// Detail coefficients, **finest first**: `details[j - 1]` is `cD_j`
    /// (the reverse of MATLAB's `C` vector / PyWavelets' list order).
    pub details: Vec<Vec<f64>>,
    /// Length of the approximation at each level, `lengths[0] = N` (the
    /// signal), `lengths[j]` = length of `cA_j` (MATLAB's `L`, reversed).
    pub lengths: Vec<usize>,
}

impl WaveletDecomposition {
    /// Number of levels `J`.
    pub fn levels(&self) -> usize {
        self.details.len()
    }

    /// Length `N` of the decomposed signal.
    pub fn signal_len(&self) -> usize {
        self.lengths[0]
    }

    /// `cD_level`, or `None` outside `1..=J`.
    pub fn detail(&self, level: usize) -> Option<&[f64]> {
        level
            .checked_sub(1)
            .and_then(|i| self.details.get(i))
            .map(Vec::as_slice)
    }

    /// `sum cA_J^2 + sum_j sum cD_j^2` (equals `sum x^2` in periodization
    /// mode).
    pub fn coefficient_energy(&self) -> f64 {
        self.approximation
            .iter()
            .chain(self.details.iter().flatten())
            .map(|c| c * c)
            .sum()
    }
}

/// Largest useful level, `floor(log2(N / (F - 1)))` (MATLAB `wmaxlev`,
/// PyWavelets `dwt_max_level`); 0 if `N < F - 1`.
pub fn max_level(signal_len: usize, wavelet: Daubechies) -> usize {
    let f = wavelet.filter_length();
    if signal_len < f - 1 {
        return 0;
    }
    // Level l + 1 is allowed while N / 2^(l+1) >= F - 1, which for the
    // integer F - 1 is the same as floor(N / 2^(l+1)) >= F - 1.
    let mut level = 0;
    while (signal_len >> (level + 1)) >= f - 1 {
        level += 1;
    }
    level
}

/// One analysis step into `approx` and `detail`, using `extended` as
/// scratch for the extended signal.
fn analysis_step(
    signal: &[f64],
    bank: &FilterBank,
    mode: ExtensionMode,
    extended: &mut Vec<f64>,
    approx: &mut Vec<f64>,
    detail: &mut Vec<f64>,
) {
    let n = signal.len();
    let f = bank.dec_lo.len();
    let pad = f - 1;
    extended.clear();
    extended
        .extend((0..n + 2 * pad).map(|k| signal[mode.source_index(k as isize - pad as isize, n)]));
    let shift = mode.shift(f);
    let out_len = mode.coefficient_len(n, f);
    approx.clear();
    detail.clear();
    for i in 0..out_len {
        // Extended index of x~[2i + s - j] is 2i + s - j + pad.
        let top = 2 * i + shift + pad;
        let window = &extended[top + 1 - f..=top];
        let (mut a, mut d) = (0.0, 0.0);
        for ((&x, &lo), &hi) in window.iter().rev().zip(&bank.dec_lo).zip(&bank.dec_hi) {
            a += lo * x;
            d += hi * x;
        }
        approx.push(a);
        detail.push(d);
    }
}

/// One synthesis step (transpose of [`analysis_step`]) into `out`, whose
/// length is the reconstructed length; `None` channels are zero.
fn synthesis_step(
    approx: Option<&[f64]>,
    detail: Option<&[f64]>,
    bank: &FilterBank,
    mode: ExtensionMode,
    out: &mut [f64],
) {
    out.iter_mut().for_each(|v| *v = 0.0);
    let n = out.len();
    let f = bank.dec_lo.len();
    let shift = mode.shift(f);
    for (coefficients, filter) in [(approx, &bank.dec_lo), (detail, &bank.dec_hi)] {
        let Some(coefficients) = coefficients else {
            continue;
        };
        for (i, &c) in coefficients.iter().enumerate() {
            for (j, &g) in filter.iter().enumerate() {
                let m = (2 * i + shift) as isize - j as isize;
                match mode {
                    ExtensionMode::Symmetric => {
                        if m >= 0 && (m as usize) < n {
                            out[m as usize] += c * g;
                        }
                    }
                    ExtensionMode::Periodization => {
                        out[m.rem_euclid(n as isize) as usize] += c * g;
                    }
                }
            }
        }
    }
}

/// Single-level DWT: `(cA, cD)` of `signal`.
pub fn dwt(
    signal: &[f64],
    wavelet: Daubechies,
    mode: ExtensionMode,
) -> Result<(Vec<f64>, Vec<f64>)> {
    let decomposition = wavedec(signal, wavelet, 1, mode)?;
    let WaveletDecomposition {
        approximation,
        mut details,
        ..
    } = decomposition;
    Ok((approximation, details.remove(0)))
}

/// Single-level inverse DWT of `(cA, cD)` to `output_len` samples (the
/// length of the signal that produced them); `None` means all-zero.
///
/// `output_len` must be compatible: `2n - F + 1` or `2n - F + 2` in
/// symmetric mode, `2n` in periodization mode, for `n` coefficients.
pub fn idwt(
    approx: Option<&[f64]>,
    detail: Option<&[f64]>,
    wavelet: Daubechies,
    mode: ExtensionMode,
    output_len: usize,
) -> Result<Vec<f64>> {
    let n = match (approx, detail) {
        (Some(a), Some(d)) if a.len() != d.len() => {
            return Err(AnalysisError::LengthMismatch {
                what: "idwt detail coefficients",
                expected: a.len(),
                got: d.len(),
            });
        }
        (Some(a), _) => a.len(),
        (None, Some(d)) => d.len(),
        (None, None) => {
            return Err(AnalysisError::InvalidParameter {
                name: "approx/detail",
                reason: "at least one coefficient array is needed",
            });
        }
    };
    if output_len == 0 || mode.coefficient_len(output_len, wavelet.filter_length()) != n {
        return Err(AnalysisError::InvalidParameter {
            name: "output_len",
            reason: "incompatible with the number of coefficients",
        });
    }
    let mut out = vec![0.0; output_len];
    synthesis_step(approx, detail, &wavelet.filter_bank(), mode, &mut out);
    Ok(out)
}

/// Multi-level decomposition (MATLAB `wavedec(x, levels, 'dbN')`,
/// PyWavelets `wavedec(x, 'dbN', mode, level)`).
///
/// Any `levels >= 1` is accepted (as in MATLAB); beyond [`max_level`] the
/// coarse coefficients are dominated by the boundary extension.
pub fn wavedec(
    signal: &[f64],
    wavelet: Daubechies,
    levels: usize,
    mode: ExtensionMode,
) -> Result<WaveletDecomposition> {
    require_series("wavelet decomposition", signal, 2)?;
    if levels == 0 {
        return Err(AnalysisError::InvalidParameter {
            name: "levels",
            reason: "must be >= 1",
        });
    }
    if mode == ExtensionMode::Periodization
        && (levels >= usize::BITS as usize || !signal.len().is_multiple_of(1usize << levels))
    {
        return Err(AnalysisError::InvalidParameter {
            name: "levels",
            reason: "periodization needs a length divisible by 2^levels",
        });
    }
    let bank = wavelet.filter_bank();
    let mut lengths = Vec::with_capacity(levels + 1);
    lengths.push(signal.len());
    let mut details = Vec::with_capacity(levels);
    let mut current = signal.to_vec();
    let mut extended = Vec::new();
    let mut approx = Vec::new();
    for _ in 0..levels {
        let mut detail = Vec::new();
        analysis_step(
            &current,
            &bank,
            mode,
            &mut extended,
            &mut approx,
            &mut detail,
        );
        lengths.push(approx.len());
        details.push(detail);
        std::mem::swap(&mut current, &mut approx);
    }
    Ok(WaveletDecomposition {
        wavelet,
        mode,
        approximation: current,
        details,
        lengths,
    })
}

fn check_decomposition(d: &WaveletDecomposition) -> Result<()> {
    let levels = d.details.len();
    let f = d.wavelet.filter_length();
    let consistent = levels >= 1
        && d.lengths.len() == levels + 1
        && d.approximation.len() == d.lengths[levels]
        && (1..=levels).all(|j| {
            d.details[j - 1].len() == d.lengths[j]
                && d.mode.coefficient_len(d.lengths[j - 1], f) == d.lengths[j]
        });
    if consistent {
        Ok(())
    } else {
        Err(AnalysisError::InvalidData {
            what: "wavelet decomposition",
            reason: "coefficient lengths are inconsistent",
        })
    }
}

/// Inverse transform keeping `cA_J` if `keep_approximation` and `cD_j`
/// where `keep_detail(j)`; everything else is zero.
fn reconstruct_selected(
    d: &WaveletDecomposition,
    keep_approximation: bool,
    keep_detail: impl Fn(usize) -> bool,
) -> Result<Vec<f64>> {
    check_decomposition(d)?;
    let bank = d.wavelet.filter_bank();
    let mut current: Option<Vec<f64>> = keep_approximation.then(|| d.approximation.clone());
    for level in (1..=d.levels()).rev() {
        let detail = keep_detail(level).then(|| d.details[level - 1].as_slice());
        if current.is_none() && detail.is_none() {
            continue;
        }
        let mut out = vec![0.0; d.lengths[level - 1]];
        synthesis_step(current.as_deref(), detail, &bank, d.mode, &mut out);
        current = Some(out);
    }
    Ok(current.unwrap_or_else(|| vec![0.0; d.signal_len()]))
}

fn check_level(d: &WaveletDecomposition, level: usize) -> Result<()> {
    if level == 0 || level > d.levels() {
        return Err(AnalysisError::InvalidParameter {
            name: "level",
            reason: "must be in 1..=levels of the decomposition",
        });
    }
    Ok(())
}

/// Full inverse transform (MATLAB `waverec`): the original signal.
pub fn waverec(decomposition: &WaveletDecomposition) -> Result<Vec<f64>> {
    reconstruct_selected(decomposition, true, |_| true)
}

/// Approximation `A_level` at full signal length (MATLAB
/// `wrcoef('a', C, L, w, level)`): `cA_J` and `cD_J..cD_{level+1}` kept,
/// finer details zeroed, so `A_level = A_J + D_J + ... + D_{level+1}`.
pub fn reconstruct_approximation(
    decomposition: &WaveletDecomposition,
    level: usize,
) -> Result<Vec<f64>> {
    check_level(decomposition, level)?;
    reconstruct_selected(decomposition, true, |j| j > level)
}

/// Detail `D_level` at full signal length (MATLAB
/// `wrcoef('d', C, L, w, level)`): only `cD_level` kept.
pub fn reconstruct_detail(decomposition: &WaveletDecomposition, level: usize) -> Result<Vec<f64>> {
    check_level(decomposition, level)?;
    reconstruct_selected(decomposition, false, |j| j == level)
}

/// Denoised signal: the inverse transform with the detail levels in
/// `dropped_levels` set to zero (e.g. `&[1, 2]` removes the two finest
/// scales), i.e. `x - sum_{j in dropped} D_j`.
pub fn denoise_by_dropping_details(
    decomposition: &WaveletDecomposition,
    dropped_levels: &[usize],
) -> Result<Vec<f64>> {
    for &level in dropped_levels {
        check_level(decomposition, level)?;
    }
    reconstruct_selected(decomposition, true, |j| !dropped_levels.contains(&j))
}
