//! Steady-state (warm-up truncation) detection on series with known
//! transients. Random inputs are seeded ChaCha8 streams; run with
//! `--nocapture` to see the detected times.

use granular::analysis::AnalysisError;
use granular::analysis::steady_state::{
    SteadyOptions, SteadyRule, detect, mser_statistic, mser_truncation, truncation_index,
    windowed_means_check,
};
use granular::analysis::synthetic::white_noise;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const DT: f64 = 0.01;
const SEEDS: u64 = 10;

fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

fn times(n: usize) -> Vec<f64> {
    (0..n).map(|i| i as f64 * DT).collect()
}

/// `f(t_i) + noise_i`.
fn with_noise(noise: &[f64], f: impl Fn(f64) -> f64) -> Vec<f64> {
    noise
        .iter()
        .enumerate()
        .map(|(i, e)| f(i as f64 * DT) + e)
        .collect()
}

/// Unit-variance AR(1) `x_i = rho x_{i-1} + sqrt(1 - rho^2) e_i`, started
/// stationary.
fn ar1(seed: u64, n: usize, rho: f64) -> Vec<f64> {
    let e = white_noise(&mut rng(seed), n, 1.0);
    let scale = (1.0 - rho * rho).sqrt();
    let mut x = e[0];
    std::iter::once(x)
        .chain(e[1..].iter().map(|&v| {
            x = rho * x + scale * v;
            x
        }))
        .collect()
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

fn one(t: &[f64], name: &str, y: &[f64], opts: &SteadyOptions) -> (Option<f64>, Option<usize>) {
    let s = detect(t, &[(name, y)], opts).unwrap();
    assert_eq!(s.reached, s.index.is_some());
    (s.time, s.index)
}

/// `y = 0.35 + 0.3 exp(-t/6) + N(0, 0.02)`, `dt = 0.01`, 60 s.
///
/// Bounds: MSER-5 keeps a batch while its bias is below about one batch
/// standard deviation, `sigma_b = 0.02 / sqrt(5) = 0.0089`, which gives
/// `0.3 exp(-t/tau) = sigma_b` at `t = tau ln(33.5) = 3.5 tau = 21 s`.
/// At `2 tau` the bias is still `0.3 e^-2 = 0.041 = 4.6 sigma_b` (too
/// early); at `6 tau` it is `0.3 e^-6 = 7.4e-4 = 0.08 sigma_b`, far below
/// the noise, and cutting later only throws data away (too late).
///
/// The mean after `t*` keeps a residual bias
/// `0.3 tau (e^(-t*/tau) - e^(-T/tau)) / (T - t*)`, which at `t* = 3.5 tau`
/// is 4 standard errors of the mean (`0.02 / sqrt(3900)`): MSER balances
/// per-batch bias against per-batch noise, not against the standard error
/// of the long average. So the mean is checked against 0.35 within 3
/// standard errors *plus* that analytic residual bias.
#[test]
fn exponential_approach_is_truncated_between_two_and_six_time_constants() {
    let (tau, sigma, n) = (6.0, 0.02, 6000);
    let t = times(n);
    let mut detected = Vec::new();
    for seed in 0..SEEDS {
        let noise = white_noise(&mut rng(seed), n, sigma);
        let y = with_noise(&noise, |t| 0.35 + 0.3 * (-t / tau).exp());
        let (time, index) = one(&t, "slip", &y, &SteadyOptions::default());
        let (time, index) = (time.unwrap(), index.unwrap());
        assert!(
            (2.0 * tau..=6.0 * tau).contains(&time),
            "seed {seed}: t* = {time}"
        );
        let tail = &y[index..];
        let end = n as f64 * DT;
        let residual = 0.3 * tau * ((-time / tau).exp() - (-end / tau).exp()) / (end - time);
        let se = sigma / (tail.len() as f64).sqrt();
        let m = mean(tail);
        println!(
            "seed {seed}: t* {time:.2} s, mean - 0.35 = {:.5}, se {se:.5}, residual {residual:.5}",
            m - 0.35
        );
        assert!(
            (m - 0.35).abs() <= 3.0 * se + residual,
            "seed {seed}: mean {m} after t* = {time}, se {se}, residual {residual}"
        );
        detected.push(time);
    }
    let avg = mean(&detected);
    let (lo, hi) = detected
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(l, h), &v| (l.min(v), h.max(v)));
    println!("exponential: t* mean {avg:.2} s, range [{lo:.2}, {hi:.2}] s: {detected:?}");
}

/// `a = 1` for `t < t0 = 20 s`, `b = 1.5` after, noise `0.05`, 60 s: the
/// mean shift is 10 batch standard deviations, so MSER cuts exactly at the
/// step or within a few batches after it (never before it: a pre-step
/// batch is off by 0.5).
#[test]
fn step_change_is_truncated_within_a_few_batches_after_the_step() {
    let (n, t0) = (6000, 20.0);
    let t = times(n);
    for seed in 0..SEEDS {
        let noise = white_noise(&mut rng(100 + seed), n, 0.05);
        let y = with_noise(&noise, |t| if t < t0 { 1.0 } else { 1.5 });
        let time = one(&t, "ke", &y, &SteadyOptions::default()).0.unwrap();
        assert!(
            time >= t0 - 1e-9 && time <= t0 + 3.0 * 5.0 * DT + 1e-9,
            "seed {seed}: t* = {time}"
        );
    }
}

/// Stationary series must not be cut: reached on every seed, truncation
/// at most 10 % of the record for at least 9 of 10 seeds and never more
/// than half.
fn assert_not_cut(name: &str, series: impl Fn(u64) -> Vec<f64>, opts: &SteadyOptions) {
    let mut small = 0;
    let mut cuts = Vec::new();
    for seed in 0..SEEDS {
        let y = series(seed);
        let index = truncation_index(&y, opts).unwrap();
        let index = index.unwrap_or_else(|| panic!("{name} seed {seed}: not reached"));
        assert!(index <= y.len() / 2, "{name} seed {seed}: {index}");
        small += usize::from(index <= y.len() / 10);
        cuts.push(index);
    }
    println!("{name} ({:?}): truncation indices {cuts:?}", opts.rule);
    assert!(small >= 9, "{name}: only {small} of {SEEDS} cut <= 10 %");
}

#[test]
fn stationary_white_and_ar1_noise_are_not_truncated() {
    let n = 6000;
    for rule in [SteadyRule::Mser, SteadyRule::WindowedMeans] {
        let opts = SteadyOptions {
            rule,
            ..SteadyOptions::default()
        };
        let white = |seed| white_noise(&mut rng(200 + seed), n, 1.0);
        assert_not_cut("white", white, &opts);
        let red = |seed| ar1(300 + seed, n, 0.9);
        assert_not_cut("AR(1) 0.9", red, &opts);
    }
}

/// The confirmation of a zero-mean stationary series rests on the 2-SE
/// test alone (`tol |m|` is about 0). The deviation `w_i - m` of a window
/// mean has standard deviation `SE sqrt(1 - 1/k)`, so each of the `k = 4`
/// windows fails with `P(|t_39| > 2 / sqrt(3/4) = 2.31) = 2.6 %`, and the
/// confirmation rejects about 1 stationary record in 10. Over 200 AR(1)
/// records the rejection rate must lie in [3 %, 20 %]: too low means the
/// standard error is overestimated, too high that it is underestimated.
#[test]
fn confirmation_rejects_stationary_noise_at_the_rate_of_its_2_se_test() {
    let opts = SteadyOptions {
        rule: SteadyRule::MserConfirmed,
        ..SteadyOptions::default()
    };
    let records = 200;
    let mut rejected = 0;
    for seed in 0..records {
        let y = ar1(1000 + seed, 6000, 0.9);
        match truncation_index(&y, &opts).unwrap() {
            Some(i) => assert!(i <= 3000, "seed {seed}: {i}"),
            None => rejected += 1,
        }
    }
    let rate = rejected as f64 / records as f64;
    println!("confirmation rejects {rejected} of {records} stationary AR(1) records");
    assert!((0.03..=0.2).contains(&rate), "rejection rate {rate}");
}

/// A linear ramp over the whole record has no steady part: the MSER
/// minimum sits at the end of the allowed range. Beside a stationary
/// series, the ramp is named as the one that was not reached.
#[test]
fn linear_ramp_never_reaches_steady_state() {
    let n = 6000;
    let t = times(n);
    for rule in [
        SteadyRule::Mser,
        SteadyRule::MserConfirmed,
        SteadyRule::WindowedMeans,
    ] {
        let opts = SteadyOptions {
            rule,
            ..SteadyOptions::default()
        };
        for seed in 0..3 {
            let noise = white_noise(&mut rng(400 + seed), n, 0.01);
            let y = with_noise(&noise, |t| 0.04 + 0.0015 * t);
            let flat = with_noise(&noise, |_| 0.35);
            let s = detect(&t, &[("slip", &flat), ("ke", &y)], &opts).unwrap();
            assert!(!s.reached, "{rule:?} seed {seed}: {s:?}");
            assert_eq!((s.time, s.index), (None, None));
            assert_eq!(s.set_by, "ke");
            assert!(s.series[0].reached && !s.series[1].reached);
        }
    }
}

#[test]
fn mser_of_a_noiseless_ramp_is_minimal_at_the_end_of_the_range() {
    let y: Vec<f64> = (0..200).map(f64::from).collect();
    assert_eq!(mser_truncation(&y, 5, 0.0).unwrap(), None);
    let stat = mser_statistic(&[1.0, 1.0, 3.0, 3.0, 3.0, 3.0]).unwrap();
    // d = 0: mean 2.333, squared deviations 2 (16/9) + 4 (4/9) = 48/9.
    assert!((stat[0] - 48.0 / 9.0 / 36.0).abs() < 1e-12, "{stat:?}");
    // d = 1: mean 2.6, squared deviations 2.56 + 4 (0.16) = 3.2.
    assert!((stat[1] - 3.2 / 25.0).abs() < 1e-12, "{stat:?}");
    assert_eq!(stat.len(), 4);
    assert!(stat[2..].iter().all(|v| v.abs() < 1e-12), "{stat:?}");
}

/// Kinetic energy settles at 15 s, the lower slip at 25 s, the upper
/// slip and the stress at once: the lower slip sets the time.
#[test]
fn latest_series_sets_the_steady_state_time_and_is_named() {
    let n = 6000;
    let t = times(n);
    let mut r = rng(500);
    let settle = |t0: f64, from: f64, to: f64| {
        move |t: f64| {
            if t < t0 {
                from + (to - from) * t / t0
            } else {
                to
            }
        }
    };
    let ke = with_noise(&white_noise(&mut r, n, 0.002), settle(15.0, 0.04, 0.135));
    let lower = with_noise(&white_noise(&mut r, n, 0.01), settle(25.0, 0.65, 0.35));
    let upper = with_noise(&white_noise(&mut r, n, 0.01), |_| 0.3);
    let stress = with_noise(&white_noise(&mut r, n, 5.0), |_| 120.0);
    let series: [(&str, &[f64]); 4] = [
        ("kinetic energy", &ke),
        ("slip lower", &lower),
        ("slip upper", &upper),
        ("wall stress", &stress),
    ];
    let s = detect(&t, &series, &SteadyOptions::default()).unwrap();
    println!("{s:?}");
    assert!(s.reached);
    assert_eq!(s.set_by, "slip lower");
    assert_eq!(s.rule, SteadyRule::Mser);
    let time = s.time.unwrap();
    assert!((24.0..=26.0).contains(&time), "{time}");
    assert_eq!(s.index, s.series[1].index);
    let ke_time = s.series[0].time.unwrap();
    assert!((14.0..=16.0).contains(&ke_time), "{ke_time}");
    assert!(s.series[2].time.unwrap() < 6.0 && s.series[3].time.unwrap() < 6.0);
}

#[test]
fn windowed_means_check_applies_the_tolerance_or_the_standard_error() {
    let opts = SteadyOptions {
        tolerance: 0.05,
        standard_errors: 0.0,
        ..SteadyOptions::default()
    };
    // Four windows of 1.0, 1.0, 1.0, 1.2 (10 samples per batch): overall
    // mean 1.05, the last window is off by 0.15 > 0.05 * 1.05.
    let mut y = vec![1.0; 300];
    y.extend([1.2; 100]);
    let c = windowed_means_check(&y, 0, &opts).unwrap();
    assert_eq!(c.window_means.len(), 4);
    assert!((c.mean - 1.05).abs() < 1e-12);
    assert!(!c.passed);
    let loose = SteadyOptions {
        tolerance: 0.15,
        ..opts
    };
    assert!(windowed_means_check(&y, 0, &loose).unwrap().passed);
    // Batch means: 30 of 1.0 and 10 of 1.2, s = 0.0877, SE = s / sqrt(10).
    let se = (10.0f64 * 30.0 * 0.04 / 40.0 / 39.0 / 10.0).sqrt();
    assert!(
        (c.standard_error - se).abs() < 1e-12,
        "{}",
        c.standard_error
    );
    let by_se = SteadyOptions {
        standard_errors: 0.15 / se + 0.01,
        ..opts
    };
    assert!(windowed_means_check(&y, 0, &by_se).unwrap().passed);
    // From sample 300 on, all windows are 1.2.
    assert!(windowed_means_check(&y, 300, &opts).unwrap().passed);
}

#[test]
fn confirmed_and_windowed_rules_find_the_exponential_transient() {
    let (n, tau) = (6000, 6.0);
    let t = times(n);
    let noise = white_noise(&mut rng(7), n, 0.02);
    let y = with_noise(&noise, |t| 0.35 + 0.3 * (-t / tau).exp());
    let mser = one(&t, "slip", &y, &SteadyOptions::default()).0.unwrap();
    let confirmed = SteadyOptions {
        rule: SteadyRule::MserConfirmed,
        ..SteadyOptions::default()
    };
    assert_eq!(one(&t, "slip", &y, &confirmed).0, Some(mser));
    // 5 % of 0.35 is 0.0175: the first window after t* must be within it,
    // so the bias at t* is at least of that order and below ~0.3 e^-1.
    let windowed = SteadyOptions {
        rule: SteadyRule::WindowedMeans,
        ..SteadyOptions::default()
    };
    let w = one(&t, "slip", &y, &windowed).0.unwrap();
    println!("MSER {mser} s, windowed means {w} s");
    assert!((tau..=4.0 * tau).contains(&w), "{w}");
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let opts = SteadyOptions::default();
    let t = times(1000);
    let y = vec![1.0; 1000];
    let short = vec![1.0; 99];
    assert!(matches!(
        detect(&t[..99], &[("a", &short)], &opts),
        Err(AnalysisError::TooShort {
            needed: 100,
            got: 99,
            ..
        })
    ));
    let mut nan = y.clone();
    nan[500] = f64::NAN;
    assert!(matches!(
        detect(&t, &[("a", &y), ("b", &nan)], &opts),
        Err(AnalysisError::InvalidData { .. })
    ));
    assert!(matches!(
        detect(&t, &[("a", &y[..]), ("b", &y[..999])], &opts),
        Err(AnalysisError::LengthMismatch {
            expected: 1000,
            got: 999,
            ..
        })
    ));
    assert!(matches!(
        detect(&t[..999], &[("a", &y)], &opts),
        Err(AnalysisError::LengthMismatch { .. })
    ));
    let mut bad_t = t.clone();
    bad_t[3] = f64::INFINITY;
    assert!(matches!(
        detect(&bad_t, &[("a", &y)], &opts),
        Err(AnalysisError::InvalidData { .. })
    ));
    assert!(matches!(
        detect(&t, &[], &opts),
        Err(AnalysisError::InvalidParameter { .. })
    ));
    let zero_batch = SteadyOptions {
        batch_size: 0,
        ..opts
    };
    assert!(matches!(
        detect(&t, &[("a", &y)], &zero_batch),
        Err(AnalysisError::InvalidParameter { .. })
    ));
    assert!(windowed_means_check(&y, 990, &opts).is_err());
    let constant = detect(&[], &[("a", &y)], &opts).unwrap();
    assert_eq!((constant.index, constant.time), (Some(0), None));
}
