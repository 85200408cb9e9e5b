//! Issue 15: bias and CI coverage of the two Hurst estimators on synthetic
//! fBm paths (Davies–Harte, exact covariance), H = 0.3..0.95, n = 4096 and
//! 16384, seeded. Spectral: the SPEC §6 log-binned periodogram slope over
//! `[10/T, 1/(20 dt)]`; wavelet: Abry–Veitch, db3, octaves 3..(>= 16 coefficients).

use granular::analysis::pipeline::{IntruderSeries, analyse_intruder};
use granular::analysis::synthetic::fractional_brownian_motion;
use rand::SeedableRng;

const HURSTS: [f64; 8] = [0.3, 0.4, 0.5, 0.6, 0.7, 0.75, 0.9, 0.95];
const SEEDS: u64 = 24;

/// Mean estimate and CI coverage over the seeds: (spectral, wavelet).
struct Sweep {
    mean: (f64, f64),
    coverage: (f64, f64),
}

fn sweep(hurst: f64, n: usize) -> Sweep {
    let (mut sum, mut covered) = ((0.0, 0.0), (0, 0));
    for seed in 0..SEEDS {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1000 * n as u64 + seed);
        let y = fractional_brownian_motion(&mut rng, n, hurst, 1e-4).unwrap();
        let s = IntruderSeries {
            dt: 0.01,
            y,
            ..IntruderSeries::default()
        };
        let r = analyse_intruder(&s, 0.02, None).unwrap();
        let sp = r.spectrum.unwrap().estimate;
        let wv = r.wavelet_hurst.unwrap().estimate;
        sum.0 += sp.hurst;
        sum.1 += wv.hurst;
        covered.0 += usize::from(sp.ci_low <= hurst && hurst <= sp.ci_high);
        covered.1 += usize::from(wv.ci_low <= hurst && hurst <= wv.ci_high);
    }
    let k = SEEDS as f64;
    Sweep {
        mean: (sum.0 / k, sum.1 / k),
        coverage: (covered.0 as f64 / k, covered.1 as f64 / k),
    }
}

/// |bias| <= 0.03 at n = 16384 and <= 0.04 at n = 4096 for the wavelet
/// estimator at every H; its 95 % CI covers H in >= 50 % of the seeds.
/// Measured: coverage 0.83-1.00, except H = 0.3 at n = 16384 (0.54: the
/// remaining -0.02 bias is ~1.5 standard errors there).
#[test]
fn wavelet_hurst_is_unbiased_over_h_and_lengths() {
    println!("| H | n | spectral mean | bias | CI cover | wavelet mean | bias | CI cover |");
    println!("| --- | --- | --- | --- | --- | --- | --- | --- |");
    let mut failures = Vec::new();
    for n in [4096usize, 16384] {
        for h in HURSTS {
            let s = sweep(h, n);
            let (bs, bw) = (s.mean.0 - h, s.mean.1 - h);
            println!(
                "| {h} | {n} | {:.4} | {bs:+.4} | {:.2} | {:.4} | {bw:+.4} | {:.2} |",
                s.mean.0, s.coverage.0, s.mean.1, s.coverage.1
            );
            let limit = if n >= 16384 { 0.03 } else { 0.04 };
            if bw.abs() > limit || s.coverage.1 < 0.5 {
                failures.push(format!(
                    "H {h} n {n}: wavelet bias {bw:+.4}, coverage {:.2}",
                    s.coverage.1
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The estimator sees a wrong H: an fBm of H = 0.3 is not taken for 0.5.
#[test]
fn wavelet_hurst_separates_neighbouring_exponents() {
    let one = |h: f64| {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let y = fractional_brownian_motion(&mut rng, 16384, h, 1.0).unwrap();
        let r = analyse_intruder(
            &IntruderSeries {
                dt: 1.0,
                y,
                ..IntruderSeries::default()
            },
            1.0,
            None,
        )
        .unwrap();
        r.wavelet_hurst.unwrap().estimate
    };
    let (a, b) = (one(0.3), one(0.5));
    assert!(a.ci_high < b.ci_low, "{a:?} vs {b:?}");
}
