//! Tests of the analysis library (SPEC section 6). Every test states its
//! tolerance; random inputs are seeded ChaCha8 streams, so results are
//! reproducible. Run with `--nocapture` to see the measured values.

use granular::analysis::autocorrelation::{
    Normalisation, autocorrelation, autocorrelation_direct, dominant_period,
    dominant_period_in_range,
};
use granular::analysis::cwt::{
    CwtBoundary, MorletWavelet, continuous_wavelet_transform, continuous_wavelet_transform_complex,
    log_spaced_scales,
};
use granular::analysis::dwt::{
    Daubechies, ExtensionMode, WaveletDecomposition, denoise_by_dropping_details, dwt, idwt,
    max_level, reconstruct_approximation, reconstruct_detail, wavedec, waverec,
};
use granular::analysis::fit::{exponential_fit, linear_fit, power_law_fit};
use granular::analysis::msd::{
    diffusion_coefficient, mean_square_displacement, mean_square_displacement_3d,
};
use granular::analysis::spectrum::{
    Binning, PowerSpectrum, Window, hurst_exponent, power_spectral_density, spectral_slope,
};
use granular::analysis::stats::{
    histogram, histogram_uniform, mean, mean_nonzero, population_variance, rms, rms_nonzero,
    variance,
};
use granular::analysis::synthetic::{
    brownian_motion, fgn_autocovariance, fractional_brownian_motion, fractional_gaussian_noise,
    white_noise,
};
use granular::analysis::{AnalysisError, stats};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "length mismatch");
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

// ---------------------------------------------------------------- spectrum

/// Spectral fit band for unit sample spacing and N = 2^16: from
/// f = 1e-3 (bin 65; the lowest ~60 bins are few and window-smoothed) to
/// f = 5e-2 (a decade below Nyquist 0.5, where the discrete cumulative sum
/// and aliasing bend the spectrum), log-binned at 10 bins per decade.
const BAND: (f64, f64) = (1e-3, 5e-2);
const BINNING: Binning = Binning::Logarithmic {
    bins_per_decade: 10,
};
const SPECTRUM_LEN: usize = 1 << 16;

#[test]
fn psd_satisfies_parseval_and_sine_normalisation() {
    // sum_k S(f_k) df equals the population variance, odd and even N.
    for (seed, n) in [(1, 1000), (2, 1001)] {
        let x = white_noise(&mut rng(seed), n, 1.3);
        let s = power_spectral_density(&x, 0.1, Window::Rectangular).unwrap();
        let var = population_variance(&x).unwrap();
        let rel = (s.integrated_power() - var).abs() / var;
        println!("Parseval N={n}: relative error {rel:.2e} (tol 1e-10)");
        assert!(rel < 1e-10);
    }
    // A sine exactly on bin k0 puts all its power A^2/2 into that bin.
    let (n, dt, k0, amp) = (512, 0.05, 37, 2.0);
    let x: Vec<f64> = (0..n)
        .map(|i| amp * (2.0 * PI * k0 as f64 * i as f64 / n as f64).sin())
        .collect();
    let s = power_spectral_density(&x, dt, Window::Rectangular).unwrap();
    let peak_power = s.power[k0] * s.frequency_resolution();
    println!(
        "sine bin power {peak_power:.12} vs A^2/2 = {}",
        amp * amp / 2.0
    );
    assert!((peak_power - amp * amp / 2.0).abs() < 1e-10);
    assert!((s.frequency[k0] - k0 as f64 / (n as f64 * dt)).abs() < 1e-12);
}

#[test]
fn brownian_motion_spectrum_has_slope_minus_two_and_hurst_half() {
    let path = brownian_motion(&mut rng(11), SPECTRUM_LEN, 1.0);
    let s = power_spectral_density(&path, 1.0, Window::Rectangular).unwrap();
    let binned = spectral_slope(&s, BAND.0, BAND.1, BINNING).unwrap();
    let raw = spectral_slope(&s, BAND.0, BAND.1, Binning::None).unwrap();
    println!(
        "Brownian: slope {:.4} (tol -2 +- 0.15), H {:.4} (tol 0.5 +- 0.08); unbinned slope {:.4}",
        binned.slope, binned.hurst, raw.slope
    );
    assert!((binned.slope + 2.0).abs() < 0.15);
    assert!((binned.hurst - 0.5).abs() < 0.08);
    assert!((raw.slope + 2.0).abs() < 0.15);
}

#[test]
fn white_noise_spectrum_is_flat() {
    let x = white_noise(&mut rng(12), SPECTRUM_LEN, 1.0);
    let s = power_spectral_density(&x, 1.0, Window::Rectangular).unwrap();
    let fit = spectral_slope(&s, BAND.0, 0.4, BINNING).unwrap();
    println!("white noise: slope {:.4} (tol 0 +- 0.15)", fit.slope);
    assert!(fit.slope.abs() < 0.15);
}

#[test]
fn fractional_brownian_motion_hurst_is_recovered() {
    for (seed, hurst) in [(13, 0.7), (14, 0.9)] {
        let path = fractional_brownian_motion(&mut rng(seed), SPECTRUM_LEN, hurst, 1.0).unwrap();
        // Hann window: the rectangular window leaks f^-2 and would flatten
        // these steeper (beta = 2.4, 2.8) spectra.
        let est = hurst_exponent(&path, 1.0, BAND.0, BAND.1, Window::Hann, BINNING).unwrap();
        println!(
            "fBm H={hurst}: beta {:.4} (expected {:.1}), H estimate {:.4} (tol +- 0.1)",
            est.beta,
            2.0 * hurst + 1.0,
            est.hurst
        );
        assert!((est.hurst - hurst).abs() < 0.1);
    }
}

#[test]
fn averaged_spectra_tighten_the_brownian_estimate() {
    let mut r = rng(15);
    let spectra: Vec<PowerSpectrum> = (0..8)
        .map(|_| {
            let path = brownian_motion(&mut r, 1 << 14, 1.0);
            power_spectral_density(&path, 1.0, Window::Hann).unwrap()
        })
        .collect();
    let mean_spectrum = PowerSpectrum::average(&spectra).unwrap();
    let fit = spectral_slope(&mean_spectrum, 4e-3, 5e-2, BINNING).unwrap();
    println!(
        "8 averaged Brownian spectra: H {:.4} (tol 0.5 +- 0.05)",
        fit.hurst
    );
    assert!((fit.hurst - 0.5).abs() < 0.05);
}

#[test]
fn fractional_gaussian_noise_has_the_exact_covariance() {
    // Sample variance and lag-1 correlation of Davies–Harte fGn against
    // gamma(0) = 1 and gamma(1) = 2^(2H-1) - 1.
    for hurst in [0.3, 0.5, 0.7, 0.9] {
        let x = fractional_gaussian_noise(&mut rng(16), 1 << 16, hurst, 1.0).unwrap();
        let r = autocorrelation(&x, 1, Normalisation::Biased, true).unwrap();
        let expected_rho1 = fgn_autocovariance(hurst, 1);
        println!(
            "fGn H={hurst}: var {:.4} (tol 1 +- 0.06), rho(1) {:.4} vs {:.4} (tol +- 0.02)",
            r[0],
            r[1] / r[0],
            expected_rho1
        );
        // H = 0.9 is strongly persistent: the sample mean wanders, so the
        // variance about it is low by O(N^(2H-2)); allow 6 %.
        assert!((r[0] - 1.0).abs() < 0.06);
        assert!((r[1] / r[0] - expected_rho1).abs() < 0.02);
    }
    assert!(matches!(
        fractional_gaussian_noise(&mut rng(1), 10, 1.0, 1.0),
        Err(AnalysisError::InvalidParameter { .. })
    ));
}

#[test]
fn box_muller_white_noise_is_standard_normal() {
    let x = white_noise(&mut rng(17), 200_000, 2.0);
    let m = mean(&x).unwrap();
    let v = variance(&x).unwrap();
    let within_one_sigma = x.iter().filter(|v| v.abs() < 2.0).count() as f64 / x.len() as f64;
    println!(
        "white noise: mean {m:.4} (tol 0 +- 0.02), variance {v:.4} (tol 4 +- 0.05), P(|z|<1) {within_one_sigma:.4} (tol 0.6827 +- 0.005)"
    );
    assert!(m.abs() < 0.02);
    assert!((v - 4.0).abs() < 0.05);
    assert!((within_one_sigma - 0.682_689).abs() < 0.005);
}

// --------------------------------------------------------- autocorrelation

#[test]
fn fft_autocorrelation_equals_direct_sum() {
    let mut r = rng(21);
    for n in [1000, 777] {
        let x: Vec<f64> = white_noise(&mut r, n, 1.0)
            .into_iter()
            .enumerate()
            .map(|(i, v)| v + 0.5 + (i as f64 * 0.05).sin())
            .collect();
        for norm in [Normalisation::Biased, Normalisation::Unbiased] {
            for remove_mean in [true, false] {
                let fast = autocorrelation(&x, n - 1, norm, remove_mean).unwrap();
                let slow = autocorrelation_direct(&x, n - 1, norm, remove_mean).unwrap();
                let err = max_abs_diff(&fast, &slow);
                println!(
                    "ACF N={n} {norm:?} mean removed {remove_mean}: max |FFT - direct| {err:.2e} (tol 1e-10)"
                );
                assert!(err < 1e-10);
            }
        }
    }
    // Definition check: biased R(1) of [1, 2, 3] = (1*2 + 2*3) / 3.
    let r = autocorrelation(&[1.0, 2.0, 3.0], 2, Normalisation::Biased, false).unwrap();
    assert!((r[1] - 8.0 / 3.0).abs() < 1e-12 && (r[2] - 1.0).abs() < 1e-12);
    let r = autocorrelation(&[1.0, 2.0, 3.0], 2, Normalisation::Unbiased, false).unwrap();
    assert!((r[1] - 4.0).abs() < 1e-12 && (r[2] - 3.0).abs() < 1e-12);
}

#[test]
fn dominant_period_of_noisy_sine_within_two_percent() {
    // V_y(x)-like profile sampled every 0.25 particle diameters.
    let dx = 0.25;
    let mut r = rng(22);
    for wavelength in [12.7, 31.4, 5.3] {
        let noise = white_noise(&mut r, 4096, 0.5);
        let profile: Vec<f64> = noise
            .iter()
            .enumerate()
            .map(|(i, e)| 0.3 + (2.0 * PI * i as f64 * dx / wavelength + 0.7).sin() + e)
            .collect();
        let found = dominant_period(&profile, dx).unwrap();
        let rel = (found.period - wavelength).abs() / wavelength;
        println!(
            "dominant period: {:.4} d vs {wavelength} d, relative error {rel:.2e} (tol 2e-2)",
            found.period
        );
        assert!(rel < 0.02);
    }
    // A range that excludes the sine finds something else or errors, never panics.
    let sine: Vec<f64> = (0..256).map(|i| (i as f64 * 0.3).sin()).collect();
    assert!(dominant_period_in_range(&sine, 1.0, 1.0, 0.5).is_err());
    assert!(dominant_period(&[1.0; 16], 1.0).is_err());
}

// ---------------------------------------------------------------------- dwt

/// Reads the `name count / values` blocks written by
/// `tests/data/make_dwt_reference.py`.
fn read_reference() -> std::collections::HashMap<String, Vec<f64>> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/dwt_db3_reference.txt"
    );
    let text = std::fs::read_to_string(path).expect("reference file");
    let mut lines = text.lines();
    let mut blocks = std::collections::HashMap::new();
    while let Some(header) = lines.next() {
        let mut parts = header.split_whitespace();
        let name = parts.next().expect("block name").to_string();
        let count: usize = parts.next().expect("count").parse().expect("count");
        let values = (0..count)
            .map(|_| lines.next().expect("value").trim().parse().expect("float"))
            .collect();
        blocks.insert(name, values);
    }
    blocks
}

#[test]
fn db3_filter_equals_closed_form_and_all_filters_are_orthonormal() {
    // Daubechies' closed form for db3 (scaling filter h_0..h_5).
    let s10 = 10f64.sqrt();
    let r = (5.0 + 2.0 * s10).sqrt();
    let d = 16.0 * 2f64.sqrt();
    let expected = [
        (1.0 + s10 + r) / d,
        (5.0 + s10 + 3.0 * r) / d,
        (10.0 - 2.0 * s10 + 2.0 * r) / d,
        (10.0 - 2.0 * s10 - 2.0 * r) / d,
        (5.0 + s10 - 3.0 * r) / d,
        (1.0 + s10 - r) / d,
    ];
    let err = max_abs_diff(Daubechies::Db3.scaling_filter(), &expected);
    println!("db3 vs closed form: {err:.2e} (tol 1e-12)");
    assert!(err < 1e-12);
    let bank = Daubechies::Db3.filter_bank();
    let expected_dec_lo: Vec<f64> = expected.iter().rev().copied().collect();
    assert!(max_abs_diff(&bank.dec_lo, &expected_dec_lo) < 1e-12);

    for order in 1..=6 {
        let w = Daubechies::from_order(order).unwrap();
        let h = w.scaling_filter();
        assert_eq!(h.len(), 2 * order);
        // sum h = sqrt 2; sum h_k h_{k+2m} = delta_m; sum (-1)^k k^p h_k = 0.
        let mut worst: f64 = (h.iter().sum::<f64>() - 2f64.sqrt()).abs();
        for m in 0..order {
            let dot: f64 = (0..h.len() - 2 * m).map(|k| h[k] * h[k + 2 * m]).sum();
            worst = worst.max((dot - if m == 0 { 1.0 } else { 0.0 }).abs());
        }
        for p in 0..order as i32 {
            let moment: f64 = h
                .iter()
                .enumerate()
                .map(|(k, v)| if k % 2 == 0 { 1.0 } else { -1.0 } * (k as f64).powi(p) * v)
                .sum();
            let scale = ((h.len() - 1) as f64).powi(p);
            worst = worst.max(moment.abs() / scale);
        }
        println!("db{order}: worst orthonormality/moment residual {worst:.2e} (tol 1e-12)");
        assert!(worst < 1e-12);
    }
    assert!(Daubechies::from_order(7).is_err());
}

#[test]
fn dwt_matches_pywavelets_reference() {
    let reference = read_reference();
    let x = &reference["signal"];
    let dec = wavedec(x, Daubechies::Db3, 5, ExtensionMode::Symmetric).unwrap();
    let mut worst: f64 = max_abs_diff(&dec.approximation, &reference["cA5"]);
    for level in 1..=5 {
        worst = worst.max(max_abs_diff(
            dec.detail(level).unwrap(),
            &reference[&format!("cD{level}")],
        ));
        let a = reconstruct_approximation(&dec, level).unwrap();
        let d = reconstruct_detail(&dec, level).unwrap();
        worst = worst.max(max_abs_diff(&a, &reference[&format!("A{level}")]));
        worst = worst.max(max_abs_diff(&d, &reference[&format!("D{level}")]));
    }
    println!("db3 symmetric vs PyWavelets: max difference {worst:.2e} (tol 1e-10)");
    assert!(worst < 1e-10);
    assert_eq!(dec.lengths, vec![200, 102, 53, 29, 17, 11]);
    // pywt.dwt_max_level(n, 2 * order) for these (n, order).
    for (n, order, level) in [
        (5, 1, 2),
        (5, 3, 0),
        (200, 1, 7),
        (200, 3, 5),
        (200, 6, 4),
        (1000, 3, 7),
        (1000, 6, 6),
        (37, 3, 2),
        (37, 6, 1),
    ] {
        assert_eq!(max_level(n, Daubechies::from_order(order).unwrap()), level);
    }

    let xp = &reference["per_signal"];
    let per = wavedec(xp, Daubechies::Db3, 4, ExtensionMode::Periodization).unwrap();
    let mut worst: f64 = max_abs_diff(&per.approximation, &reference["per_cA4"]);
    for level in 1..=4 {
        worst = worst.max(max_abs_diff(
            per.detail(level).unwrap(),
            &reference[&format!("per_cD{level}")],
        ));
    }
    println!("db3 periodization vs PyWavelets: max difference {worst:.2e} (tol 1e-10)");
    assert!(worst < 1e-10);
}

fn full_reconstruction_error(dec: &WaveletDecomposition, x: &[f64]) -> f64 {
    let mut sum = reconstruct_approximation(dec, dec.levels()).unwrap();
    for level in 1..=dec.levels() {
        for (s, d) in sum.iter_mut().zip(reconstruct_detail(dec, level).unwrap()) {
            *s += d;
        }
    }
    max_abs_diff(&sum, x)
}

#[test]
fn dwt_reconstructs_perfectly() {
    let mut r = rng(31);
    let mut worst_sum: f64 = 0.0;
    let mut worst_rec: f64 = 0.0;
    for order in 1..=6 {
        let w = Daubechies::from_order(order).unwrap();
        for n in [200, 201, 1000, 37] {
            let x = brownian_motion(&mut r, n, 1.0);
            let levels = max_level(n, w).clamp(1, 5);
            let dec = wavedec(&x, w, levels, ExtensionMode::Symmetric).unwrap();
            worst_rec = worst_rec.max(max_abs_diff(&waverec(&dec).unwrap(), &x));
            worst_sum = worst_sum.max(full_reconstruction_error(&dec, &x));
        }
        // Deeper than max_level and shorter than the filter still inverts.
        let x = [1.0, -2.0, 0.5];
        let dec = wavedec(&x, w, 4, ExtensionMode::Symmetric).unwrap();
        worst_rec = worst_rec.max(max_abs_diff(&waverec(&dec).unwrap(), &x));
    }
    // The SPEC case: db3, 5 levels, A5 + D1 + ... + D5.
    let x = brownian_motion(&mut r, 5000, 1.0);
    let dec = wavedec(&x, Daubechies::Db3, 5, ExtensionMode::Symmetric).unwrap();
    let spec_case = full_reconstruction_error(&dec, &x);
    println!(
        "A5+D1..D5 (db3, N=5000): {spec_case:.2e}; worst A_J+sum D over db1..db6: {worst_sum:.2e}; worst waverec(wavedec(x)) - x: {worst_rec:.2e} (tol 1e-10)"
    );
    assert!(spec_case < 1e-10 && worst_sum < 1e-10 && worst_rec < 1e-10);

    // A_{j-1} = A_j + D_j.
    let a4 = reconstruct_approximation(&dec, 4).unwrap();
    let a5 = reconstruct_approximation(&dec, 5).unwrap();
    let d5 = reconstruct_detail(&dec, 5).unwrap();
    let sum: Vec<f64> = a5.iter().zip(&d5).map(|(a, d)| a + d).collect();
    assert!(max_abs_diff(&a4, &sum) < 1e-10);

    // Single level round trip through the public dwt/idwt pair.
    let (ca, cd) = dwt(&x[..101], Daubechies::Db4, ExtensionMode::Symmetric).unwrap();
    let back = idwt(
        Some(&ca),
        Some(&cd),
        Daubechies::Db4,
        ExtensionMode::Symmetric,
        101,
    )
    .unwrap();
    assert!(max_abs_diff(&back, &x[..101]) < 1e-10);
    assert!(
        idwt(
            Some(&ca),
            Some(&cd),
            Daubechies::Db4,
            ExtensionMode::Symmetric,
            90
        )
        .is_err()
    );
}

#[test]
fn periodized_dwt_preserves_energy() {
    let x = white_noise(&mut rng(32), 1024, 1.0);
    let energy: f64 = x.iter().map(|v| v * v).sum();
    for order in 1..=6 {
        let w = Daubechies::from_order(order).unwrap();
        let dec = wavedec(&x, w, 5, ExtensionMode::Periodization).unwrap();
        let rel = (dec.coefficient_energy() - energy).abs() / energy;
        let rec = max_abs_diff(&waverec(&dec).unwrap(), &x);
        println!(
            "db{order} periodization: energy relative error {rel:.2e}, reconstruction {rec:.2e} (tol 1e-10)"
        );
        assert!(rel < 1e-10 && rec < 1e-10);
    }
    // Symmetric extension is redundant at the ends: energy is only
    // approximately preserved (here within 5 % for a smooth-ish signal).
    let path = brownian_motion(&mut rng(33), 1024, 1.0);
    let e: f64 = path.iter().map(|v| v * v).sum();
    let dec = wavedec(&path, Daubechies::Db3, 5, ExtensionMode::Symmetric).unwrap();
    let rel = (dec.coefficient_energy() - e).abs() / e;
    println!("db3 symmetric: energy relative difference {rel:.2e} (not exact; bound 5e-2)");
    assert!(rel < 0.05);
    assert!(wavedec(&x[..1000], Daubechies::Db3, 5, ExtensionMode::Periodization).is_err());
}

#[test]
fn denoising_drops_exactly_the_chosen_details() {
    let x = brownian_motion(&mut rng(34), 640, 1.0);
    let dec = wavedec(&x, Daubechies::Db3, 5, ExtensionMode::Symmetric).unwrap();
    let denoised = denoise_by_dropping_details(&dec, &[1, 2]).unwrap();
    let d1 = reconstruct_detail(&dec, 1).unwrap();
    let d2 = reconstruct_detail(&dec, 2).unwrap();
    let expected: Vec<f64> = (0..x.len()).map(|i| x[i] - d1[i] - d2[i]).collect();
    let err = max_abs_diff(&denoised, &expected);
    println!("denoise drop D1,D2: {err:.2e} (tol 1e-10)");
    assert!(err < 1e-10);
    // Dropping D1 and D2 is A2.
    assert!(max_abs_diff(&denoised, &reconstruct_approximation(&dec, 2).unwrap()) < 1e-10);
    assert!(denoise_by_dropping_details(&dec, &[6]).is_err());
    assert!(reconstruct_detail(&dec, 0).is_err());
}

// ---------------------------------------------------------------------- cwt

#[test]
fn cwt_of_sine_peaks_at_matching_scale() {
    let wavelet = MorletWavelet::new(1.5, 1.0).unwrap();
    let dt = 0.5; // e.g. half a particle diameter per sample
    let scales = log_spaced_scales(2.0, 128.0, 61).unwrap();
    let step = (scales[1] / scales[0]).ln();
    for period in [9.0, 20.0, 47.0] {
        // period in the caller's units; frequency 1/period.
        let n = 2048;
        let x: Vec<f64> = (0..n)
            .map(|i| (2.0 * PI * i as f64 * dt / period).sin())
            .collect();
        let sc = continuous_wavelet_transform(&x, dt, &scales, &wavelet, CwtBoundary::ZeroPadded)
            .unwrap();
        let energy = sc.scale_energy(400..n - 400).unwrap();
        let peak = (0..scales.len())
            .max_by(|&a, &b| energy[a].total_cmp(&energy[b]))
            .unwrap();
        let expected_scale = wavelet.centre_frequency * period / dt;
        let off = (sc.scales[peak] / expected_scale).ln() / step;
        println!(
            "CWT period {period}: peak scale {:.2} (pseudo-period {:.2}) vs {:.2}, offset {off:.2} scale steps (tol 1)",
            sc.scales[peak],
            1.0 / sc.pseudo_frequencies[peak],
            expected_scale
        );
        assert!(off.abs() <= 1.0);
        assert_eq!(sc.magnitude.len(), scales.len() * n);
    }
}

#[test]
fn cwt_fft_equals_direct_convolution() {
    let wavelet = MorletWavelet::default();
    let x = white_noise(&mut rng(41), 300, 1.0);
    let scales = [1.5, 3.0, 8.0, 20.0];
    for boundary in [CwtBoundary::ZeroPadded, CwtBoundary::Periodic] {
        let w = continuous_wavelet_transform_complex(&x, &scales, &wavelet, boundary).unwrap();
        let mut worst: f64 = 0.0;
        for (i, &a) in scales.iter().enumerate() {
            for b in [0usize, 37, 150, 299] {
                // W(a,b) = a^-1/2 sum_m x_m conj(psi((m - b)/a)), with the
                // periodic images of the series for the periodic boundary.
                let images: &[i64] = match boundary {
                    CwtBoundary::ZeroPadded => &[0],
                    CwtBoundary::Periodic => &[-1, 0, 1],
                };
                let mut direct = rustfft::num_complex::Complex::new(0.0, 0.0);
                for &img in images {
                    for (m, &xm) in x.iter().enumerate() {
                        let t = (m as f64 + img as f64 * x.len() as f64 - b as f64) / a;
                        direct += xm * wavelet.value(t).conj() / a.sqrt();
                    }
                }
                worst = worst.max((w[i * x.len() + b] - direct).norm());
            }
        }
        println!("CWT {boundary:?}: max |FFT - direct| {worst:.2e} (tol 1e-12)");
        assert!(worst < 1e-12);
    }
}

// ---------------------------------------------------------------------- msd

#[test]
fn ballistic_msd_is_v_squared_t_squared() {
    let (dt, v) = (0.01, [0.3, -1.7, 2.9]);
    let traj: Vec<[f64; 3]> = (0..500)
        .map(|i| {
            let t = i as f64 * dt;
            [v[0] * t, v[1] * t, v[2] * t]
        })
        .collect();
    let msd = mean_square_displacement_3d(&traj, 200).unwrap();
    let v2: f64 = v.iter().map(|c| c * c).sum();
    let mut worst: f64 = 0.0;
    for k in 1..=200 {
        let t = k as f64 * dt;
        worst = worst.max((msd.total[k] - v2 * t * t).abs() / (v2 * t * t));
        for (component, vc) in msd.components.iter().zip(v) {
            let exact = vc * vc * t * t;
            worst = worst.max((component[k] - exact).abs() / exact);
        }
    }
    println!("ballistic MSD: worst relative error {worst:.2e} (tol 1e-12)");
    assert!(worst < 1e-12);
    assert_eq!(msd.total[0], 0.0);
}

#[test]
fn random_walk_diffusion_coefficient() {
    let (s, dt, n) = (0.2, 0.01, 1 << 19);
    let expected = s * s / (2.0 * dt);
    let mut r = rng(51);
    let walks: Vec<Vec<f64>> = (0..3).map(|_| brownian_motion(&mut r, n, s)).collect();
    let traj: Vec<[f64; 3]> = (0..n)
        .map(|i| [walks[0][i], walks[1][i], walks[2][i]])
        .collect();
    let msd = mean_square_displacement_3d(&traj, 100).unwrap();
    for (c, (component, walk)) in msd.components.iter().zip(&walks).enumerate() {
        let fit = diffusion_coefficient(component, dt, 1, 10..=100).unwrap();
        let rel = (fit.diffusion_coefficient - expected).abs() / expected;
        println!(
            "random walk component {c}: D {:.4} vs {expected} (relative {rel:.3}, tol 0.05)",
            fit.diffusion_coefficient
        );
        assert!(rel < 0.05);
        // Per-component MSD from the 1-D routine is identical.
        let one_d = mean_square_displacement(walk, 100).unwrap();
        assert!(max_abs_diff(&one_d, component) < 1e-12);
    }
    let fit3 = diffusion_coefficient(&msd.total, dt, 3, 10..=100).unwrap();
    let rel = (fit3.diffusion_coefficient - expected).abs() / expected;
    println!(
        "random walk 3-D (6 D t): D {:.4} (relative {rel:.3}, tol 0.05)",
        fit3.diffusion_coefficient
    );
    assert!(rel < 0.05);
    assert!(diffusion_coefficient(&msd.total, dt, 3, 50..=500).is_err());
}

// -------------------------------------------------------------------- stats

#[test]
fn histogram_counts_are_exact() {
    let data = [
        0.0,
        0.1,
        0.25,
        0.5,
        0.5,
        0.74,
        0.75,
        0.99,
        1.0,
        -0.01,
        1.01,
        f64::NAN,
    ];
    let h = histogram(&data, &[0.0, 0.25, 0.5, 0.75, 1.0]).unwrap();
    println!("histogram counts {:?}", h.counts);
    assert_eq!(h.counts, vec![2, 1, 3, 3]);
    assert_eq!((h.below, h.above, h.not_a_number), (1, 1, 1));
    let integral: f64 = h.density().iter().map(|d| d * 0.25).sum();
    assert!((integral - 1.0).abs() < 1e-12);
    assert_eq!(h.centres(), vec![0.125, 0.375, 0.625, 0.875]);

    // 100 bins, as for Y*: samples at (i + 1/2)/100 put exactly 10 in each bin.
    let y: Vec<f64> = (0..1000).map(|i| (i as f64 + 0.5) / 100.0).collect();
    let h = histogram_uniform(&y, 0.0, 10.0, 100).unwrap();
    assert!(h.counts.iter().all(|&c| c == 10));
    assert!(histogram(&data, &[1.0, 1.0]).is_err());
    assert!(histogram_uniform(&data, 1.0, 0.0, 10).is_err());
}

#[test]
fn moments_and_nonzero_rms() {
    let x = [1.0, 2.0, 3.0, 4.0];
    assert!((mean(&x).unwrap() - 2.5).abs() < 1e-15);
    assert!((variance(&x).unwrap() - 5.0 / 3.0).abs() < 1e-15);
    assert!((population_variance(&x).unwrap() - 1.25).abs() < 1e-15);
    assert!((rms(&x).unwrap() - 7.5f64.sqrt()).abs() < 1e-15);
    // F_y with no contact in three of five samples.
    let force = [0.0, 3.0, 0.0, -4.0, 0.0];
    let rms_contact = rms_nonzero(&force).unwrap();
    println!(
        "rms_nonzero {rms_contact} vs sqrt(12.5) (tol 1e-15); rms over all {}",
        rms(&force).unwrap()
    );
    assert!((rms_contact - 12.5f64.sqrt()).abs() < 1e-15);
    assert!((rms(&force).unwrap() - 5f64.sqrt()).abs() < 1e-15);
    assert!((mean_nonzero(&force).unwrap() + 0.5).abs() < 1e-15);
    assert_eq!(stats::count_nonzero(&force), 2);
    assert!(rms_nonzero(&[0.0, 0.0]).is_err());
    assert!(mean(&[]).is_err());
    assert!(variance(&[1.0]).is_err());
}

// ---------------------------------------------------------------------- fit

#[test]
fn fits_recover_exact_parameters() {
    let x: Vec<f64> = (0..20).map(|i| 0.3 + 0.45 * i as f64).collect();
    let y: Vec<f64> = x.iter().map(|v| 1.5 - 0.7 * v).collect();
    let lin = linear_fit(&x, &y).unwrap();
    assert!((lin.intercept - 1.5).abs() < 1e-10 && (lin.slope + 0.7).abs() < 1e-10);
    assert!((lin.r_squared - 1.0).abs() < 1e-10);

    let phi: Vec<f64> = (0..15).map(|i| 1.0 + 0.15 * i as f64).collect();
    let tc: Vec<f64> = phi
        .iter()
        .map(|p| 120.0 * (-2.3 * (p - 1.0)).exp())
        .collect();
    let exp_fit = exponential_fit(&phi, &tc).unwrap();
    assert!((exp_fit.t0 - 120.0).abs() / 120.0 < 1e-10 && (exp_fit.k - 2.3).abs() < 1e-10);
    assert!((exp_fit.r_squared - 1.0).abs() < 1e-10 && (exp_fit.r_squared_log - 1.0).abs() < 1e-10);

    let px: Vec<f64> = (1..30).map(|i| i as f64 * 0.7).collect();
    let py: Vec<f64> = px.iter().map(|v| 3.0 * v.powf(-1.7)).collect();
    let pow = power_law_fit(&px, &py).unwrap();
    println!(
        "exact fits: linear ({:.3e}, {:.3e}), exponential (T0 {:.12}, k {:.12}), power (A {:.12}, p {:.12}); tol 1e-10",
        lin.intercept - 1.5,
        lin.slope + 0.7,
        exp_fit.t0,
        exp_fit.k,
        pow.prefactor,
        pow.exponent
    );
    assert!((pow.prefactor - 3.0).abs() < 1e-10 && (pow.exponent + 1.7).abs() < 1e-10);
    assert!(linear_fit(&[1.0, 1.0], &[0.0, 1.0]).is_err());
    assert!(exponential_fit(&[1.0, 2.0], &[1.0, -1.0]).is_err());
    assert!(linear_fit(&[1.0, 2.0], &[1.0]).is_err());
}

#[test]
fn linear_fit_standard_errors_match_hand_computed_values() {
    // x = 0..3, y = 1, 3, 2, 5: slope 1.1, intercept 1.1, SS_res 2.7,
    // s^2 = 1.35, S_xx = 5, <x> = 1.5: se(b) = sqrt(1.35 / 5) = 0.519615,
    // se(a) = sqrt(1.35 (1/4 + 2.25 / 5)) = sqrt(0.945) = 0.972111.
    let lin = linear_fit(&[0.0, 1.0, 2.0, 3.0], &[1.0, 3.0, 2.0, 5.0]).unwrap();
    assert!((lin.slope - 1.1).abs() < 1e-12 && (lin.intercept - 1.1).abs() < 1e-12);
    assert!((lin.slope_std_error - 0.27f64.sqrt()).abs() < 1e-12);
    assert!((lin.intercept_std_error - 0.945f64.sqrt()).abs() < 1e-12);
}

#[test]
fn fits_of_noisy_data_are_within_tolerance() {
    let mut r = rng(61);
    let x: Vec<f64> = (0..200).map(|i| i as f64 * 0.05).collect();
    let noise = white_noise(&mut r, 200, 0.05);
    let y: Vec<f64> = x
        .iter()
        .zip(&noise)
        .map(|(v, e)| 1.5 - 0.7 * v + e)
        .collect();
    let lin = linear_fit(&x, &y).unwrap();
    println!(
        "noisy linear: slope {:.4} +- {:.4} (tol -0.7 +- 0.01), intercept {:.4} (tol 1.5 +- 0.03), R^2 {:.5}",
        lin.slope, lin.slope_std_error, lin.intercept, lin.r_squared
    );
    assert!((lin.slope + 0.7).abs() < 0.01 && (lin.intercept - 1.5).abs() < 0.03);
    assert!(lin.r_squared > 0.99);

    // T_c with 3 % multiplicative noise over a size-ratio sweep.
    let phi: Vec<f64> = (0..12).map(|i| 1.0 + 0.2 * i as f64).collect();
    let noise = white_noise(&mut r, phi.len(), 0.03);
    let tc: Vec<f64> = phi
        .iter()
        .zip(&noise)
        .map(|(p, e)| 120.0 * (-2.3 * (p - 1.0)).exp() * (1.0 + e))
        .collect();
    let fit = exponential_fit(&phi, &tc).unwrap();
    println!(
        "noisy exponential: T0 {:.3} (tol 120 +- 5 %), k {:.4} (tol 2.3 +- 3 %), R^2 log {:.5}",
        fit.t0, fit.k, fit.r_squared_log
    );
    assert!((fit.t0 - 120.0).abs() / 120.0 < 0.05 && (fit.k - 2.3).abs() / 2.3 < 0.03);

    let px: Vec<f64> = (1..100).map(|i| i as f64).collect();
    let noise = white_noise(&mut r, px.len(), 0.05);
    let py: Vec<f64> = px
        .iter()
        .zip(&noise)
        .map(|(v, e)| 3.0 * v.powf(-1.7) * e.exp())
        .collect();
    let pow = power_law_fit(&px, &py).unwrap();
    println!(
        "noisy power law: A {:.4} (tol 3 +- 5 %), p {:.4} (tol -1.7 +- 0.02)",
        pow.prefactor, pow.exponent
    );
    assert!((pow.prefactor - 3.0).abs() / 3.0 < 0.05 && (pow.exponent + 1.7).abs() < 0.02);
}

// ------------------------------------------------------------- bad input

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let short = [1.0];
    assert!(matches!(
        power_spectral_density(&short, 1.0, Window::Hann),
        Err(AnalysisError::TooShort { .. })
    ));
    assert!(power_spectral_density(&[1.0, f64::NAN], 1.0, Window::Hann).is_err());
    assert!(power_spectral_density(&[1.0, 2.0], 0.0, Window::Hann).is_err());
    let x = white_noise(&mut rng(71), 64, 1.0);
    let s = power_spectral_density(&x, 1.0, Window::Rectangular).unwrap();
    let e = spectral_slope(&s, 0.2, 0.201, Binning::None).unwrap_err();
    assert!(matches!(e, AnalysisError::EmptyBand { .. }));
    println!("empty band error message: {e}");
    assert!(spectral_slope(&s, 0.3, 0.1, BINNING).is_err());
    assert!(spectral_slope(&s, 0.0, 0.1, BINNING).is_err());
    assert!(autocorrelation(&x, 64, Normalisation::Biased, true).is_err());
    assert!(autocorrelation(&[], 0, Normalisation::Biased, true).is_err());
    assert!(
        continuous_wavelet_transform(
            &x,
            1.0,
            &[],
            &MorletWavelet::default(),
            CwtBoundary::Periodic
        )
        .is_err()
    );
    assert!(
        continuous_wavelet_transform(
            &x,
            1.0,
            &[-1.0],
            &MorletWavelet::default(),
            CwtBoundary::Periodic
        )
        .is_err()
    );
    assert!(MorletWavelet::new(0.0, 1.0).is_err());
    assert!(wavedec(&short, Daubechies::Db3, 1, ExtensionMode::Symmetric).is_err());
    assert!(wavedec(&x, Daubechies::Db3, 0, ExtensionMode::Symmetric).is_err());
    assert!(mean_square_displacement(&x, 64).is_err());
    assert!(mean_square_displacement_3d(&[[0.0; 3]], 0).is_err());
    let _: &dyn std::error::Error = &e;
}
