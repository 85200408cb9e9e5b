//! The simulation cell: bounds, periodic axes, minimum image and wrapping,
//! with Lees–Edwards sliding images in y when the cell is sheared.

use super::lees_edwards::LeesEdwards;
use crate::engine::contact::lanes::{Lane, LaneVec3};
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
    /// Sliding images in y (inactive unless the cell is sheared).
    pub sliding: LeesEdwards,
}

impl Domain {
    /// Minimum image, fast for the separation of two positions wrapped into
    /// the cell (`|d| < L` on periodic axes): a compare-and-shift per axis
    /// instead of `round()`, a library call on baseline x86-64 (any other
    /// `d` falls back to it). Equals [`Self::min_image`] except at the tie
    /// `|d| = L/2`, where both are minimal.
    #[inline(always)]
    pub fn min_image_wrapped(&self, mut d: Vec3) -> Vec3 {
        // y first: crossing to a sliding image shifts x by its offset.
        if self.periodic[1] {
            let l = self.lengths.y;
            let h = 0.5 * l;
            let mut images = 0.0;
            if d.y > h {
                d.y -= l;
                images = -1.0;
            } else if d.y < -h {
                d.y += l;
                images = 1.0;
            }
            if d.y.abs() > h {
                let k = (d.y / l).round();
                d.y -= l * k;
                images -= k;
            }
            if images != 0.0 && self.sliding.is_active() {
                d.x += images * self.sliding.offset;
            }
        }
        for a in [0, 2] {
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

    /// Minimum-image separation vector (`r_j - r_i` reduced on periodic
    /// axes; through y to the sliding image, shifted by its offset in x).
    #[inline]
    pub fn min_image(&self, mut d: Vec3) -> Vec3 {
        if self.periodic[1] {
            let l = self.lengths.y;
            let k = (d.y / l).round();
            d.y -= l * k;
            if k != 0.0 && self.sliding.is_active() {
                d.x -= k * self.sliding.offset;
            }
        }
        for a in [0, 2] {
            if self.periodic[a] {
                let l = self.lengths[a];
                d[a] -= l * (d[a] / l).round();
            }
        }
        d
    }

    /// `L_y / 2` on a periodic y axis, infinite otherwise [m].
    pub fn half_y(&self) -> f64 {
        if self.periodic[1] {
            0.5 * self.lengths.y
        } else {
            f64::INFINITY
        }
    }

    /// Wraps a position into the cell on periodic axes; updates the image
    /// counters, and through y with sliding images the x position and
    /// velocity `v` (Lees–Edwards).
    #[inline(always)]
    pub fn wrap(&self, p: &mut Vec3, v: &mut Vec3, image: &mut [i32; 3]) {
        let outside = |a: usize| {
            self.periodic[a] & ((p[a] < self.lo[a]) | (p[a] >= self.lo[a] + self.lengths[a]))
        };
        if outside(0) | outside(1) | outside(2) {
            self.wrap_slow(p, v, image);
        }
    }

    /// The wrapping itself, for a position found outside the cell: y first,
    /// since a sliding image moves x.
    #[cold]
    #[inline(never)]
    fn wrap_slow(&self, p: &mut Vec3, v: &mut Vec3, image: &mut [i32; 3]) {
        for a in [1, 0, 2] {
            if !self.periodic[a] {
                continue;
            }
            let k = self.wrap_axis(p, a);
            image[a] += k;
            if a == 1 && k != 0 && self.sliding.is_active() {
                // Leaving through the top (k > 0) into the image below.
                p.x -= k as f64 * self.sliding.offset;
                v.x -= k as f64 * self.sliding.image_velocity;
            }
        }
    }

    /// Wraps axis `a` of `p` into `[lo, lo + L)`; returns the lengths moved.
    fn wrap_axis(&self, p: &mut Vec3, a: usize) -> i32 {
        let l = self.lengths[a];
        let lo = self.lo[a];
        let mut moved = 0;
        if p[a] >= lo + l {
            let k = ((p[a] - lo) / l).floor();
            p[a] -= k * l;
            moved += k as i32;
        } else if p[a] < lo {
            let k = ((lo - p[a]) / l).ceil();
            p[a] += k * l;
            moved -= k as i32;
        }
        // Guard against p == lo + l after rounding.
        if p[a] >= lo + l {
            p[a] -= l;
            moved += 1;
        }
        moved
    }

    /// Cell volume [m^3].
    pub fn volume(&self) -> f64 {
        self.lengths.x * self.lengths.y * self.lengths.z
    }
}

/// Minimum image for positions wrapped into the cell, branch-free: per
/// axis, `d -= L` if `d > L/2`, `d += L` if `d < -L/2` (`L/2 = inf` on a
/// non-periodic axis), y first with the sliding-image offset added to x.
/// Equals [`Domain::min_image_wrapped`] for wrapped positions (without its
/// fallback for unwrapped ones); built by [`Domain::wrapped_image`].
#[derive(Clone, Copy, Debug)]
pub struct WrappedImage {
    length: Vec3,
    half: Vec3,
    /// x offset of the sliding image above [m] (0 without).
    offset: f64,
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
        let offset = if domain.sliding.is_active() {
            domain.sliding.offset
        } else {
            0.0
        };
        Self {
            length,
            half,
            offset,
        }
    }

    #[inline(always)]
    fn images(&self, d: &Vec3, a: usize) -> f64 {
        let up = if d[a] < -self.half[a] { 1.0 } else { 0.0 };
        let down = if d[a] > self.half[a] { 1.0 } else { 0.0 };
        up - down
    }

    /// Whether y is periodic (a Lees–Edwards or fully periodic cell).
    pub fn y_periodic(&self) -> bool {
        self.half.y.is_finite()
    }

    /// Whether z is periodic (not where a floor bounds the cell).
    pub fn z_periodic(&self) -> bool {
        self.half.z.is_finite()
    }

    /// [`Self::apply`] for a cell periodic in y when `Y_PERIODIC`, else
    /// without the y step, which there adds only `0 * L_y` to y and
    /// `0 * offset` to x (a difference of wrapped positions is never -0, so
    /// the bits are the same); saves ~9 instructions per call. Without
    /// `Z_PERIODIC` (and y), z is not periodic and its step, `+ 0 * 0`, is
    /// left out too: ~6 instructions more, and z's bits as
    /// [`Domain::min_image_wrapped`] leaves them.
    #[inline(always)]
    pub fn apply_for<const Y_PERIODIC: bool, const Z_PERIODIC: bool>(&self, mut d: Vec3) -> Vec3 {
        if Y_PERIODIC {
            return self.apply(d);
        }
        d.x += self.images(&d, 0) * self.length.x;
        if Z_PERIODIC {
            d.z += self.images(&d, 2) * self.length.z;
        }
        d
    }

    /// [`Self::apply_for`] in lanes: each lane's bits are the scalar's.
    #[inline(always)]
    pub fn apply_lanes<T: Lane, const Y_PERIODIC: bool>(&self, mut d: LaneVec3<T>) -> LaneVec3<T> {
        let images = |x: T, a: usize| {
            let up = x.cmp_lt(T::splat(-self.half[a])) & T::ONE;
            let down = x.cmp_gt(T::splat(self.half[a])) & T::ONE;
            up - down
        };
        if Y_PERIODIC {
            let sy = images(d.y, 1);
            d.y = d.y + sy * T::splat(self.length.y);
            d.x = d.x + sy * T::splat(self.offset);
        }
        d.x = d.x + images(d.x, 0) * T::splat(self.length.x);
        d.z = d.z + images(d.z, 2) * T::splat(self.length.z);
        d
    }

    #[inline(always)]
    pub fn apply(&self, mut d: Vec3) -> Vec3 {
        let sy = self.images(&d, 1);
        d.y += sy * self.length.y;
        d.x += sy * self.offset;
        for a in [0, 2] {
            d[a] += self.images(&d, a) * self.length[a];
        }
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The branch-free image ([`WrappedImage::apply_for`]) of a cell
    /// periodic in x and z, z only, or all three with sliding images in y,
    /// gives [`Domain::min_image_wrapped`]'s bits for wrapped positions,
    /// ties `|d| = L/2` included.
    #[test]
    fn wrapped_image_gives_the_min_image_bits() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(29);
        let lengths = Vec3::new(0.3, 0.25, 0.2);
        let sheared = LeesEdwards {
            image_velocity: 1.0,
            offset: 0.07,
        };
        for (periodic, sliding) in [
            ([true, false, true], LeesEdwards::default()),
            ([false, false, true], LeesEdwards::default()),
            ([true, false, false], LeesEdwards::default()),
            ([true; 3], sheared),
        ] {
            let domain = Domain {
                lo: Vec3::zeros(),
                lengths,
                periodic,
                sliding,
            };
            let image = domain.wrapped_image();
            let mut shifted = 0;
            for k in 0..200_000 {
                let p = |rng: &mut rand_chacha::ChaCha8Rng| {
                    Vec3::from_fn(|a, _| rng.gen_range(0.0..lengths[a]))
                };
                let (pi, mut pj) = (p(&mut rng), p(&mut rng));
                if k % 100 == 0 {
                    // A tie: `pj - pi = L/2` exactly along x and z.
                    pj.x = pi.x + 0.5 * lengths.x;
                    pj.z = pi.z - 0.5 * lengths.z;
                }
                let d = pj - pi;
                let a = match (periodic[1], periodic[2]) {
                    (true, _) => image.apply_for::<true, true>(d),
                    (false, true) => image.apply_for::<false, true>(d),
                    (false, false) => image.apply_for::<false, false>(d),
                };
                assert_eq!(image.z_periodic(), periodic[2]);
                let b = domain.min_image_wrapped(d);
                assert_eq!(
                    a.map(f64::to_bits),
                    b.map(f64::to_bits),
                    "{periodic:?} {pi:?} {pj:?}"
                );
                // In lanes (the neighbour search's), beside an unshifted lane.
                let lanes =
                    LaneVec3::<wide::f64x2>::from_fn(|l| if l == 0 { d } else { Vec3::zeros() });
                let lanes = if periodic[1] {
                    image.apply_lanes::<_, true>(lanes)
                } else {
                    image.apply_lanes::<_, false>(lanes)
                };
                assert_eq!(
                    lanes.lane(0).map(f64::to_bits),
                    b.map(f64::to_bits),
                    "{periodic:?} lanes"
                );
                assert_eq!(lanes.lane(1), Vec3::zeros());
                shifted += usize::from(a != d);
            }
            // Not a vacuous check: a quarter of the pairs or more (z only,
            // or x only) cross a face.
            assert!(shifted > 40_000, "{shifted} shifted");
        }
    }
}
