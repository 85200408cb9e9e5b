//! Post-processing of simulation output (SPEC section 6).
//!
//! Everything here works on plain `&[f64]` slices of uniformly sampled
//! series, so it can be fed from any recorded channel (free-surface height
//! `Y(t)`, force `F_y(t)`, velocity profile `V_y(x)`, trajectories, ...).
//! It reproduces the MATLAB post-processing of the source thesis.
//!
//! | module | what | equation |
//! | --- | --- | --- |
//! | [`spectrum`] | power spectral density, log-log slope, Hurst exponent | `S(f) = \|FFT(Y)\|^2 / T`, `S ~ 1/f^(2H+1)` |
//! | [`hurst`] | Abry–Veitch wavelet Hurst exponent, confidence intervals | `log2 <d_j^2> = (2H+1) j + c` |
//! | [`autocorrelation`] | autocorrelation and dominant period | `R(tau) = (1/T) sum f(t) f(t+tau)` |
//! | [`cwt`] | complex Morlet continuous wavelet transform (scalogram) | `psi(t) = (pi f_b)^(-1/2) e^(2 pi i f_c t) e^(-t^2/f_b)` |
//! | [`dwt`] | Daubechies Mallat filter bank, `wavedec`/`waverec`/`wrcoef`, denoising | `x = A_J + D_J + ... + D_1` |
//! | [`stats`] | histograms, mean, variance, RMS (also over non-zero samples) | `rms = sqrt(<x^2>)` |
//! | [`peaks`] | histogram peaks and their prominence (layers of Y*) | `h_i - max(left base, right base)` |
//! | [`msd`] | mean square displacement and diffusion coefficient | `<\|dr\|^2> = 2 d D t` |
//! | [`fit`] | least-squares linear, exponential and power-law fits | `T_c = T_0 exp(-k (phi - 1))` |
//! | [`input`] | analysis inputs from recordings (merged by step) or plain tables | dt from `dt_s` or `sim_time` |
//! | [`synthetic`] | white noise, Brownian motion, fractional Gaussian noise / fBm | Davies–Harte |
//!
//! Bad input (too-short series, empty frequency bands, mismatched lengths,
//! non-finite parameters) is reported as [`AnalysisError`]; nothing here
//! panics on user input.

pub mod autocorrelation;
pub mod cwt;
pub mod dwt;
mod error;
pub mod fit;
pub mod hurst;
pub mod input;
pub mod msd;
pub mod peaks;
pub mod pipeline;
pub mod spectrum;
pub mod stats;
pub mod steady_state;
pub mod synthetic;

pub use error::{AnalysisError, Result};
