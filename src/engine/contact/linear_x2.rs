//! The linear spring–dashpot with linear tangential history (SPEC 3.3) on
//! two contacts at once, one per SSE2 lane: the operations of the scalar
//! [`LinearLaw`] in its order, branches as per-lane selects, so each lane
//! gives its bits (tested below).

use wide::{CmpGt, f64x2};

use super::lanes::{ForceX2, KinematicsX2, Vec3x2};
use super::{ContactHistory, LinearLaw};

impl LinearLaw {
    /// [`ContactLaw::contact_force`](super::ContactLaw::contact_force) of two
    /// touching contacts, lane by lane; the same bits as two scalar calls.
    #[inline(always)]
    pub(super) fn forces_x2(&self, k: &KinematicsX2, h: [&mut ContactHistory; 2]) -> ForceX2 {
        let [h0, h1] = h;
        let (sd, th) = (&self.normal, &self.tangential);
        let (alpha, rate) = (k.overlap, k.overlap_rate);
        let n = f64x2::splat(sd.kn) * alpha + f64x2::splat(sd.eta_n) * rate;
        // `f64::max(n, 0)`, NaN included.
        let n = if sd.limit_damping {
            n.cmp_gt(f64x2::ZERO).blend(n, f64x2::ZERO)
        } else {
            n
        };
        let normal = k.normal;
        // The spring rotated into the tangent plane, magnitude kept.
        let xi = Vec3x2::gather(&h0.tangential, &h1.tangential);
        let mag = xi.norm();
        let xi = xi.sub(normal.scale(xi.dot(normal)));
        let in_plane = xi.norm();
        let xi = Vec3x2::select(in_plane.cmp_gt(f64x2::ZERO), xi.scale(mag / in_plane), xi);
        let xi = xi.add(k.tangential_velocity.scale(k.dt));
        let minus_kt = f64x2::splat(-th.kt);
        let force = xi.scale(minus_kt);
        let limit = f64x2::splat(th.friction) * n.abs();
        let f = force.norm();
        let sliding = f.cmp_gt(limit);
        let ratio = f.cmp_gt(f64x2::ZERO).blend(limit / f, f64x2::ZERO);
        let capped = force.scale(ratio);
        let force = Vec3x2::select(sliding, capped, force);
        let xi = Vec3x2::select(sliding, capped.div(minus_kt), xi);
        let (n_l, xi, alpha) = (n.to_array(), xi.lanes(), alpha.to_array());
        for (l, h) in [h0, h1].into_iter().enumerate() {
            h.alpha_max = h.alpha_max.max(alpha[l]);
            h.tangential = xi[l];
            h.normal_force = n_l[l];
        }
        ForceX2 {
            normal: n,
            tangential: force,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::contact::lanes::check::{lanes_match_scalar, rng, unit};
    use crate::engine::contact::{ContactKinematics, ContactModel};
    use rand::Rng;

    /// Fresh, sticking, sliding, spring along the normal, approaching and
    /// separating contacts (attractive N without the damping limit).
    fn case(rng: &mut impl Rng) -> (ContactKinematics, ContactHistory) {
        let normal = unit(rng);
        let kind = rng.gen_range(0..5);
        let mut h = ContactHistory::default();
        if kind > 0 {
            h.alpha_max = 1e-5;
            h.tangential = match kind {
                1 => normal * 1e-7,
                _ => unit(rng) * 10f64.powi(rng.gen_range(-9..-5)),
            };
        }
        let vt = unit(rng) * rng.gen_range(-1.0..1.0) * 10f64.powi(rng.gen_range(-5..1));
        let k = ContactKinematics {
            normal,
            overlap: 1e-5 * rng.gen_range(0.01..2.0),
            overlap_rate: rng.gen_range(-1.0..1.0),
            tangential_velocity: vt - normal * vt.dot(&normal),
            dt: 1e-6,
        };
        (k, h)
    }

    #[test]
    fn two_lanes_give_the_scalar_laws_bits() {
        let mut rng = rng(3);
        for (friction, limit) in [(0.2, true), (0.5, false), (0.0, true)] {
            let ContactModel::Linear(law) =
                ContactModel::linear(2.0e5, 5.0, 1.6e5, friction, limit)
            else {
                unreachable!()
            };
            lanes_match_scalar(&law, &mut rng, case, 20000);
        }
    }
}
