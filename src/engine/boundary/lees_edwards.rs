//! Lees–Edwards sliding images (Lees & Edwards 1972): the periodic images
//! in y of a cell sheared at rate `gamma_dot` along x move at `±gamma_dot L_y`
//! along x. The image above (`y + L_y`) is shifted by `offset` in x and moves
//! at `image_velocity`; a sphere that leaves through the top re-enters at
//! the bottom with `x -= offset` and `v_x -= image_velocity` (and the
//! reverse through the bottom). Enters the engine through
//! [`super::Domain::min_image`], [`super::Domain::wrap`] and the neighbour grid.

/// The sliding-image state of a cell sheared along x across y (inactive:
/// both 0, a plain periodic cell).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LeesEdwards {
    /// x velocity of the image above relative to the cell, `gamma_dot L_y` [m/s].
    pub image_velocity: f64,
    /// x offset of the image above, `gamma_dot L_y t` reduced into
    /// `[-L_x/2, L_x/2)` [m].
    pub offset: f64,
}

impl LeesEdwards {
    /// Images sliding at `shear_rate` [1/s] across a cell of height `l_y` [m], at t = 0.
    pub fn new(shear_rate: f64, l_y: f64) -> Self {
        Self {
            image_velocity: shear_rate * l_y,
            offset: 0.0,
        }
    }

    /// Whether the images slide.
    #[inline(always)]
    pub fn is_active(&self) -> bool {
        self.image_velocity != 0.0
    }

    /// Advances the offset by `image_velocity dt`, reduced into `[-L_x/2, L_x/2)`.
    pub fn advance(&mut self, dt: f64, l_x: f64) {
        let mut o = self.offset + self.image_velocity * dt;
        let h = 0.5 * l_x;
        if o >= h {
            o -= l_x * ((o + h) / l_x).floor();
        } else if o < -h {
            o += l_x * ((h - o) / l_x).floor();
        }
        if o >= h {
            o -= l_x;
        }
        self.offset = o;
    }

    /// x velocity to add to sphere j as seen from sphere i, given the raw
    /// y separation `y_j - y_i` of wrapped positions and `L_y / 2`: the image
    /// above moves at `+V`, the one below at `-V`.
    #[inline(always)]
    pub fn image_velocity_x(&self, raw_dy: f64, half_y: f64) -> f64 {
        if raw_dy < -half_y {
            self.image_velocity
        } else if raw_dy > half_y {
            -self.image_velocity
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::LeesEdwards;

    #[test]
    fn offset_advances_and_stays_in_the_half_open_cell() {
        let mut le = LeesEdwards::new(2.0, 0.5); // V = 1 m/s
        let l_x = 0.8;
        for _ in 0..3 {
            le.advance(0.1, l_x);
        }
        assert!((le.offset - 0.3).abs() < 1e-15);
        le.advance(0.15, l_x); // 0.45 -> 0.45 - 0.8 = -0.35
        assert!((le.offset + 0.35).abs() < 1e-15, "{}", le.offset);
        let mut back = LeesEdwards {
            image_velocity: -1.0,
            offset: -0.35,
        };
        back.advance(0.1, l_x); // -0.45 -> 0.35
        assert!((back.offset - 0.35).abs() < 1e-15, "{}", back.offset);
        for k in 0..1000 {
            le.advance(0.0137 * k as f64, l_x);
            assert!(le.offset >= -0.4 && le.offset < 0.4, "{}", le.offset);
        }
    }

    #[test]
    fn image_velocity_has_the_sign_of_the_image_side() {
        let le = LeesEdwards::new(4.0, 1.0);
        assert_eq!(le.image_velocity_x(-0.7, 0.5), 4.0); // j is the image above
        assert_eq!(le.image_velocity_x(0.7, 0.5), -4.0);
        assert_eq!(le.image_velocity_x(0.2, 0.5), 0.0);
    }
}
