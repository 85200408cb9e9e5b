//! Peaks of a histogram and their topographic prominence (SPEC §7.2: the
//! tracer's Y* histogram with its layer peaks).
//!
//! A peak is a local maximum `h_i > h_{i-1}`, `h_i >= h_{i+1}` (a plateau
//! counts once, at its left end). Its prominence is
//! `h_i - max(min(h[l..i]), min(h[i..r]))`, `l` and `r` the nearest bins on
//! either side higher than `h_i` (or the ends), as SciPy's `peak_prominences`.

/// One peak: bin index, height and prominence.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Peak {
    pub index: usize,
    pub height: f64,
    pub prominence: f64,
}

/// Every local maximum of `h` with its prominence.
pub fn peaks(h: &[f64]) -> Vec<Peak> {
    let mut out = Vec::new();
    let mut i = 1;
    while i + 1 < h.len() {
        if h[i] > h[i - 1] {
            // Walk over a plateau to the first lower bin.
            let mut j = i;
            while j + 1 < h.len() && h[j + 1] == h[i] {
                j += 1;
            }
            if j + 1 < h.len() && h[j + 1] < h[i] {
                out.push(Peak {
                    index: i,
                    height: h[i],
                    prominence: prominence(h, i),
                });
            }
            i = j + 1;
        } else {
            i += 1;
        }
    }
    out
}

/// Topographic prominence of the bin `i` of `h`.
fn prominence(h: &[f64], i: usize) -> f64 {
    let base = |range: &mut dyn Iterator<Item = usize>| {
        let mut low = h[i];
        for k in range {
            if h[k] > h[i] {
                break;
            }
            low = low.min(h[k]);
        }
        low
    };
    let left = base(&mut (0..i).rev());
    let right = base(&mut (i + 1..h.len()));
    h[i] - left.max(right)
}

/// The peaks of `h` smoothed by a 3-bin running mean (ends: 2-bin means)
/// whose prominence is at least `min_relative_prominence` times the
/// highest smoothed bin: the layers of a particle's position histogram.
pub fn prominent_peaks(h: &[f64], min_relative_prominence: f64) -> Vec<Peak> {
    let smoothed = running_mean3(h);
    let top = smoothed.iter().copied().fold(0.0, f64::max);
    peaks(&smoothed)
        .into_iter()
        .filter(|p| top > 0.0 && p.prominence >= min_relative_prominence * top)
        .collect()
}

/// Three-bin running mean; the end bins average with their one neighbour.
fn running_mean3(h: &[f64]) -> Vec<f64> {
    (0..h.len())
        .map(|k| {
            let lo = k.saturating_sub(1);
            let hi = (k + 2).min(h.len());
            h[lo..hi].iter().sum::<f64>() / (hi - lo) as f64
        })
        .collect()
}

/// Mean distance between consecutive peaks, in bins (`None` below two peaks).
pub fn mean_spacing(peaks: &[Peak]) -> Option<f64> {
    (peaks.len() >= 2)
        .then(|| (peaks[peaks.len() - 1].index - peaks[0].index) as f64 / (peaks.len() - 1) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic noise in [-1, 1] (a linear congruential sequence).
    fn noise(n: usize) -> Vec<f64> {
        let mut s: u64 = 12345;
        (0..n)
            .map(|_| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
            })
            .collect()
    }

    /// `count` Gaussian layers `spacing` bins apart (width 0.15 spacing)
    /// plus noise of `noise_amp` of the peak height.
    fn layered(count: usize, spacing: f64, first: f64, noise_amp: f64) -> Vec<f64> {
        let e = noise(100);
        (0..100)
            .map(|k| {
                let x = k as f64;
                let layers: f64 = (0..count)
                    .map(|j| {
                        let c = first + j as f64 * spacing;
                        (-0.5 * ((x - c) / (0.15 * spacing)).powi(2)).exp()
                    })
                    .sum();
                100.0 * (0.3 + layers + noise_amp * e[k])
            })
            .collect()
    }

    #[test]
    fn prominence_matches_a_hand_worked_profile() {
        // Peaks at 1 (height 3, bases 0 | 1 -> 3 - 1 = 2) and 3 (height 5,
        // left walks to the end: min 0, right min 2 -> 5 - 2 = 3).
        let h = [0.0, 3.0, 1.0, 5.0, 2.0];
        let p = peaks(&h);
        assert_eq!(p.len(), 2);
        assert_eq!((p[0].index, p[0].prominence), (1, 2.0));
        assert_eq!((p[1].index, p[1].prominence), (3, 3.0));
        // A plateau is one peak; edges are not peaks.
        assert_eq!(peaks(&[1.0, 2.0, 2.0, 1.0]).len(), 1);
        assert!(peaks(&[3.0, 2.0, 1.0]).is_empty());
    }

    #[test]
    fn seven_layers_in_noise_give_seven_peaks_and_their_spacing() {
        // Layers 6.25 bins apart (one d in 100 bins over 16 d), 5 % noise.
        let h = layered(7, 6.25, 10.0, 0.05);
        let p = prominent_peaks(&h, 0.2);
        assert_eq!(p.len(), 7, "{p:?}");
        let s = mean_spacing(&p).unwrap();
        assert!((s - 6.25).abs() < 0.25, "spacing {s}");
    }

    #[test]
    fn noise_and_a_single_hump_are_not_layers() {
        let flat = layered(0, 6.25, 10.0, 0.05);
        assert!(prominent_peaks(&flat, 0.2).is_empty());
        let hump: Vec<f64> = (0..100)
            .map(|k| (-0.5 * ((k as f64 - 50.0) / 15.0).powi(2)).exp())
            .collect();
        let p = prominent_peaks(&hump, 0.2);
        assert_eq!(p.len(), 1);
        assert!(mean_spacing(&p).is_none());
    }
}
