//! The `granular analyze` pipeline on series with known answers.

use granular::analysis::pipeline::{AnalysisInput, IntruderSeries, analyse};
use granular::analysis::synthetic::brownian_motion;
use rand::SeedableRng;

#[test]
fn pipeline_recovers_hurst_wavelength_and_reconstruction() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
    let n = 1 << 15;
    let y: Vec<f64> = brownian_motion(&mut rng, n, 1e-4)
        .iter()
        .map(|v| 0.16 + v)
        .collect();
    let f_y: Vec<f64> = (0..n).map(|k| if k % 3 == 0 { 0.0 } else { 2.0 }).collect();
    let intruder = IntruderSeries {
        dt: 0.01,
        y_star: y.iter().map(|v| (v - 0.1).clamp(0.0, 1.0)).collect(),
        v_y: vec![0.1; n],
        f_y,
        y,
    };
    let wavelength = 7.5;
    let spacing = 0.5;
    let vy: Vec<f64> = (0..256)
        .map(|k| 0.05 * (2.0 * std::f64::consts::PI * k as f64 * spacing / wavelength).sin())
        .collect();
    let r = analyse(&AnalysisInput {
        intruder: Some(intruder),
        vy_of_x: Some((vy.clone(), spacing)),
        diameter: 0.02,
        band: None,
    })
    .unwrap();
    let i = r.intruder.unwrap();
    let h = i.spectrum.as_ref().unwrap().hurst;
    assert!((h - 0.5).abs() < 0.08, "Hurst of Brownian motion {h}");
    assert!(
        (i.rms_f_y_nonzero.unwrap() - 2.0).abs() < 1e-12,
        "RMS over non-zero samples"
    );
    assert!((i.rms_v_y.unwrap() - 0.1).abs() < 1e-12);
    assert_eq!(i.y_star_histogram.as_ref().unwrap().counts.len(), 100);
    // Brownian steps of 1e-4 m at dt = 0.01 s: D_y = s^2 / (2 dt) = 5e-7 m^2/s (one realisation: 25 %).
    let d = i.diffusion_y.unwrap();
    assert!((d / 5e-7 - 1.0).abs() < 0.25, "D_y {d}");
    let s = r.secondary_flow.unwrap();
    let w = s.wavelength_d.unwrap();
    assert!(
        (w / wavelength - 1.0).abs() < 0.02,
        "wavelength {w} d vs {wavelength} d"
    );
    assert_eq!(s.details.len(), 5);
    for (k, v) in vy.iter().enumerate() {
        let sum = s.approximations[4][k] + s.details.iter().map(|d| d[k]).sum::<f64>();
        assert!((sum - v).abs() < 1e-10, "A5 + D1..D5 at {k}");
    }
    assert_eq!(s.scalogram.len(), s.scales.len() * vy.len());
}

/// The dominant db3 detail level of V_y(x) is the one whose band, periods
/// of 2^j to 2^(j+1) strips, holds the wave: the source's D5, D3 and D2 for
/// its 35 d, 7.5 d and 4 d wavelengths at strips of d/2 (70, 15, 8 strips).
#[test]
fn dominant_dwt_level_holds_the_wavelength() {
    let spacing = 0.5;
    for (wavelength_d, level) in [(35.0, 5), (7.5, 3), (3.0, 2)] {
        let vy: Vec<f64> = (0..512)
            .map(|k| (2.0 * std::f64::consts::PI * k as f64 * spacing / wavelength_d).sin())
            .collect();
        let s = granular::analysis::pipeline::analyse_secondary_flow(&vy, spacing).unwrap();
        assert_eq!(
            s.dominant_detail_level,
            Some(level),
            "wavelength {wavelength_d} d ({} strips)",
            wavelength_d / spacing
        );
    }
}
