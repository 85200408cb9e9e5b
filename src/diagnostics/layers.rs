//! Layering across the gap (SPEC §6, §7.2): histograms of Y* over 100 bins
//! and their layer peaks. `Y* = (y - Y_m) / (H - 2 Y_m)`, with `Y_m` a
//! sphere's closest approach to a wall, so 0 and 1 are the two walls.

use crate::analysis::peaks::{mean_spacing, prominent_peaks};
use crate::diagnostics::context::DiagnosticsContext;

/// Bins of a Y* histogram (SPEC §6).
pub const Y_STAR_BINS: usize = 100;

/// Least prominence of a layer peak, as a fraction of the highest smoothed bin.
pub const LAYER_PROMINENCE: f64 = 0.2;

/// Y* of a sphere of radius `radius` at height `y`, and the span `H - 2 Y_m` [m].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct YStar {
    y_m: f64,
    span: f64,
}

impl YStar {
    pub fn new(ctx: &DiagnosticsContext, radius: f64) -> Self {
        let y_m = ctx.closest_approach(radius);
        Self {
            y_m,
            span: ctx.gap - 2.0 * y_m,
        }
    }

    /// Y* of centre height `y` (unclamped).
    pub fn of(&self, y: f64) -> f64 {
        (y - self.y_m) / self.span
    }

    /// Its bin of [`Y_STAR_BINS`] over [0, 1]; a centre pressed into a wall
    /// (Y* just outside [0, 1]) counts in the bin next to it.
    pub fn bin(&self, y: f64) -> usize {
        let k = (self.of(y) * Y_STAR_BINS as f64).floor();
        k.clamp(0.0, (Y_STAR_BINS - 1) as f64) as usize
    }

    /// Width of one bin / d.
    pub fn bin_over_d(&self, diameter: f64) -> f64 {
        self.span / Y_STAR_BINS as f64 / diameter
    }
}

/// The layer peaks of a Y* histogram (`analysis::peaks`, prominence
/// [`LAYER_PROMINENCE`]) and their mean spacing / d (`bin_d` = one bin / d).
pub fn layer_peaks(counts: &[f64], bin_d: f64) -> (usize, Option<f64>) {
    let peaks = prominent_peaks(counts, LAYER_PROMINENCE);
    (peaks.len(), mean_spacing(&peaks).map(|s| s * bin_d))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn y_star(gap: f64, y_m: f64) -> YStar {
        YStar {
            y_m,
            span: gap - 2.0 * y_m,
        }
    }

    #[test]
    fn the_walls_are_the_first_and_last_bins_and_the_centre_is_bin_50() {
        let s = y_star(0.016, 0.0005);
        assert_eq!(s.bin(0.0005), 0);
        assert_eq!(s.bin(0.0003), 0); // pressed into the lower wall
        assert_eq!(s.bin(0.0155), Y_STAR_BINS - 1);
        assert_eq!(s.bin(0.0157), Y_STAR_BINS - 1);
        assert_eq!(s.bin(0.008 + 1e-9), 50);
        assert!((s.of(0.008) - 0.5).abs() < 1e-12);
        // 0.015 m / 100 bins = 0.15 mm = 0.15 d at d = 1 mm.
        assert!((s.bin_over_d(0.001) - 0.15).abs() < 1e-12);
    }

    #[test]
    fn layers_one_diameter_apart_give_one_peak_each_at_that_spacing() {
        // Centres in 7 layers 1.2 d apart (d = 1 mm) across a 15 d span,
        // each spread uniformly over +- 0.2 d: 7 peaks, 1.2 d apart to a bin.
        let d = 0.001;
        let s = y_star(0.016, 0.0005);
        let mut counts = vec![0.0; Y_STAR_BINS];
        for layer in 0..7 {
            let centre = 0.0005 + (1.5 + 1.2 * layer as f64) * d;
            for j in 0..=40 {
                let y = centre + (j as f64 / 40.0 - 0.5) * 0.4 * d;
                counts[s.bin(y)] += 1.0;
            }
        }
        let (n, spacing) = layer_peaks(&counts, s.bin_over_d(d));
        assert_eq!(n, 7);
        let spacing = spacing.unwrap();
        assert!((spacing - 1.2).abs() < s.bin_over_d(d), "{spacing}");
    }
}
