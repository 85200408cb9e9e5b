//! Mean square displacement per species from unwrapped positions (SPEC §5),
//! accumulated over time origins at a fixed snapshot cadence:
//! `<dY^2>(lag)` and `<|dr|^2>(lag)`; `D` from `<|dr|^2> = 6 D t`, `<dY^2> = 2 D_y t`.

use crate::engine::particles::Vec3;
use std::collections::VecDeque;

/// Lag window of [`MsdAccumulator::short_lag_diffusion`] [s].
pub const SHORT_LAGS_S: (f64, f64) = (0.2, 1.0);

/// Time-origin-averaged MSD of one group of spheres.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MsdAccumulator {
    /// Snapshot interval [s].
    pub interval: f64,
    /// Past snapshots, oldest first.
    history: VecDeque<Vec<Vec3>>,
    /// Sums of dy^2 and |dr|^2 per lag (index 0 = lag 1), over spheres and origins.
    sum_y: Vec<f64>,
    sum_r: Vec<f64>,
    /// Number of (origin, sphere) samples per lag.
    samples: Vec<f64>,
}

impl MsdAccumulator {
    pub fn new(interval: f64, max_lag: usize) -> Self {
        Self {
            interval,
            history: VecDeque::with_capacity(max_lag),
            sum_y: vec![0.0; max_lag],
            sum_r: vec![0.0; max_lag],
            samples: vec![0.0; max_lag],
        }
    }

    /// Adds a snapshot of unwrapped positions (same spheres every time).
    pub fn add(&mut self, positions: Vec<Vec3>) {
        let stored = self.history.len();
        for lag in 1..=stored {
            let past = &self.history[stored - lag];
            let (mut sy, mut sr) = (0.0, 0.0);
            for (p, q) in positions.iter().zip(past) {
                let d = p - q;
                sy += d.y * d.y;
                sr += d.norm_squared();
            }
            self.sum_y[lag - 1] += sy;
            self.sum_r[lag - 1] += sr;
            self.samples[lag - 1] += positions.len() as f64;
        }
        if stored == self.sum_y.len() {
            self.history.pop_front();
        }
        self.history.push_back(positions);
    }

    /// Lag times [s] with data.
    pub fn lags(&self) -> Vec<f64> {
        (1..=self.filled())
            .map(|l| l as f64 * self.interval)
            .collect()
    }

    fn filled(&self) -> usize {
        self.samples.iter().take_while(|&&n| n > 0.0).count()
    }

    /// `<dY^2>` per lag [m^2].
    pub fn msd_y(&self) -> Vec<f64> {
        (0..self.filled())
            .map(|k| self.sum_y[k] / self.samples[k])
            .collect()
    }

    /// `<|dr|^2>` per lag [m^2].
    pub fn msd_3d(&self) -> Vec<f64> {
        (0..self.filled())
            .map(|k| self.sum_r[k] / self.samples[k])
            .collect()
    }

    /// Diffusion coefficients `(D_3d, D_y)` [m^2/s] from a least-squares slope over
    /// the second half of the lags (the long-time part).
    pub fn diffusion(&self) -> Option<(f64, f64)> {
        let n = self.filled();
        (n >= 4).then(|| self.diffusion_over_lags(n / 2, n))
    }

    /// `(D_3d, D_y)` [m^2/s] from the slope over the lags in
    /// [`SHORT_LAGS_S`]: past the velocity correlation time and before the
    /// MSD of a sphere trapped in the centre bends over (at `~<dY^2> / D`),
    /// so a trapped intruder's local diffusivity. None without 3 such lags.
    pub fn short_lag_diffusion(&self) -> Option<(f64, f64)> {
        let (t0, t1) = SHORT_LAGS_S;
        let lags = self.lags();
        let from = lags.iter().position(|&t| t >= t0 - 1e-12)?;
        let to = lags.iter().rposition(|&t| t <= t1 + 1e-12)? + 1;
        (to >= from + 3).then(|| self.diffusion_over_lags(from, to))
    }

    /// `(D_3d, D_y)` from the least-squares slopes of the MSDs over lags `from..to`.
    fn diffusion_over_lags(&self, from: usize, to: usize) -> (f64, f64) {
        let lags = self.lags();
        let slope = |y: &[f64]| {
            let x = &lags[from..to];
            let y = &y[from..to];
            let n = x.len() as f64;
            let mx = x.iter().sum::<f64>() / n;
            let my = y.iter().sum::<f64>() / n;
            let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
            let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
            sxy / sxx
        };
        (slope(&self.msd_3d()) / 6.0, slope(&self.msd_y()) / 2.0)
    }
}
