//! The simulation cell: bounds, periodic axes, minimum image and wrapping.

use crate::engine::particles::Vec3;

/// Axis-aligned cell `[lo, lo + lengths)`, periodic on selected axes.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Domain {
    /// Lower corner [m].
    pub lo: Vec3,
    /// Edge lengths [m].
    pub lengths: Vec3,
    /// Periodic flags for x, y, z.
    pub periodic: [bool; 3],
}

impl Domain {
    /// Minimum image, fast for the separation of two positions wrapped into
    /// the cell (`|d| < L` on periodic axes): a compare-and-shift per axis
    /// instead of `round()`, a library call on baseline x86-64 (any other
    /// `d` falls back to it). Equals [`Self::min_image`] except at the tie
    /// `|d| = L/2`, where both are minimal.
    #[inline(always)]
    pub fn min_image_wrapped(&self, mut d: Vec3) -> Vec3 {
        for a in 0..3 {
            if self.periodic[a] {
                let l = self.lengths[a];
                let h = 0.5 * l;
                if d[a] > h {
                    d[a] -= l;
                } else if d[a] < -h {
                    d[a] += l;
                }
                if d[a].abs() > h {
                    // Not wrapped (|d| > 1.5 L): the general reduction.
                    d[a] -= l * (d[a] / l).round();
                }
            }
        }
        d
    }

    /// The branch-free minimum image of this cell, for hot loops over
    /// separations of wrapped positions.
    pub fn wrapped_image(&self) -> WrappedImage {
        WrappedImage::new(self)
    }

    /// Minimum-image separation vector (`r_j - r_i` reduced on periodic axes).
    #[inline]
    pub fn min_image(&self, mut d: Vec3) -> Vec3 {
        for a in 0..3 {
            if self.periodic[a] {
                let l = self.lengths[a];
                d[a] -= l * (d[a] / l).round();
            }
        }
        d
    }

    /// Wraps a position into the cell on periodic axes; updates the image counters.
    #[inline(always)]
    pub fn wrap(&self, p: &mut Vec3, image: &mut [i32; 3]) {
        let outside = |a: usize| {
            self.periodic[a] & ((p[a] < self.lo[a]) | (p[a] >= self.lo[a] + self.lengths[a]))
        };
        if outside(0) | outside(1) | outside(2) {
            self.wrap_slow(p, image);
        }
    }

    /// The wrapping itself, for a position found outside the cell.
    #[cold]
    #[inline(never)]
    fn wrap_slow(&self, p: &mut Vec3, image: &mut [i32; 3]) {
        for a in 0..3 {
            if self.periodic[a] {
                let l = self.lengths[a];
                let lo = self.lo[a];
                if p[a] >= lo + l {
                    let k = ((p[a] - lo) / l).floor();
                    p[a] -= k * l;
                    image[a] += k as i32;
                } else if p[a] < lo {
                    let k = ((lo - p[a]) / l).ceil();
                    p[a] += k * l;
                    image[a] -= k as i32;
                }
                // Guard against p == lo + l after rounding.
                if p[a] >= lo + l {
                    p[a] -= l;
                    image[a] += 1;
                }
            }
        }
    }

    /// Cell volume [m^3].
    pub fn volume(&self) -> f64 {
        self.lengths.x * self.lengths.y * self.lengths.z
    }
}

/// Minimum image for positions wrapped into the cell, branch-free: per
/// axis, `d -= L` if `d > L/2`, `d += L` if `d < -L/2` (`L/2 = inf` on a
/// non-periodic axis). Equals [`Domain::min_image_wrapped`] for wrapped positions
/// (without its fallback for unwrapped ones); built by [`Domain::wrapped_image`].
#[derive(Clone, Copy, Debug)]
pub struct WrappedImage {
    length: Vec3,
    half: Vec3,
}

impl WrappedImage {
    fn new(domain: &Domain) -> Self {
        let mut half = Vec3::repeat(f64::INFINITY);
        let mut length = Vec3::zeros();
        for a in 0..3 {
            if domain.periodic[a] {
                length[a] = domain.lengths[a];
                half[a] = 0.5 * domain.lengths[a];
            }
        }
        Self { length, half }
    }

    #[inline(always)]
    pub fn apply(&self, mut d: Vec3) -> Vec3 {
        for a in 0..3 {
            let up = if d[a] < -self.half[a] {
                self.length[a]
            } else {
                0.0
            };
            let down = if d[a] > self.half[a] {
                self.length[a]
            } else {
                0.0
            };
            d[a] += up - down;
        }
        d
    }
}
