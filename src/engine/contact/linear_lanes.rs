//! The linear spring–dashpot with linear tangential history (SPEC 3.3) on
//! the contacts of a SIMD register's lanes ([`Lane`]): the operations of
//! the scalar [`LinearLaw`] in its order, branches as per-lane selects, so
//! each lane gives its bits (tested below).

use super::lanes::{Lane, LaneForce, LaneKinematics, LaneVec3};
use super::{ContactHistory, LinearLaw};

impl LinearLaw {
    /// [`ContactLaw::contact_force`](super::ContactLaw::contact_force) of
    /// `T::N` touching contacts (histories `old[..T::N]`, the new ones
    /// given to `new`), lane by lane; the same bits as scalar calls.
    #[inline(always)]
    pub(super) fn forces_lanes<T: Lane>(
        &self,
        k: &LaneKinematics<T>,
        old: &[ContactHistory],
        mut new: impl FnMut(usize, ContactHistory),
    ) -> LaneForce<T> {
        let h = &old[..T::N];
        let (sd, th) = (&self.normal, &self.tangential);
        let (alpha, rate) = (k.overlap, k.overlap_rate);
        let n = T::splat(sd.kn) * alpha + T::splat(sd.eta_n) * rate;
        // `f64::max(n, 0)`, NaN included.
        let n = if sd.limit_damping {
            n.cmp_gt(T::ZERO).blend(n, T::ZERO)
        } else {
            n
        };
        let normal = k.normal;
        // The spring rotated into the tangent plane, magnitude kept.
        let xi = LaneVec3::gather(|l| &h[l].tangential);
        let mag = xi.norm();
        let xi = xi.sub(normal.scale(xi.dot(normal)));
        let in_plane = xi.norm();
        let xi = LaneVec3::select(in_plane.cmp_gt(T::ZERO), xi.scale(mag / in_plane), xi);
        let xi = xi.add(k.tangential_velocity.scale(k.dt));
        let minus_kt = T::splat(-th.kt);
        let force = xi.scale(minus_kt);
        let limit = T::splat(th.friction) * n.abs();
        let f = force.norm();
        let sliding = f.cmp_gt(limit);
        let ratio = f.cmp_gt(T::ZERO).blend(limit / f, T::ZERO);
        let capped = force.scale(ratio);
        let force = LaneVec3::select(sliding, capped, force);
        let xi = LaneVec3::select(sliding, capped.div(minus_kt), xi);
        for (l, h) in h.iter().enumerate() {
            new(
                l,
                ContactHistory {
                    alpha_max: h.alpha_max.max(alpha.lane(l)),
                    tangential: xi.lane(l),
                    normal_force: n.lane(l),
                    ..*h
                },
            );
        }
        LaneForce {
            normal: n,
            tangential: force,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::contact::lanes::check::{contact, every_width_matches_scalar, rng, unit};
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
        let overlap = 1e-5 * rng.gen_range(0.01..2.0);
        (contact(normal, overlap, rng.gen_range(-1.0..1.0), vt), h)
    }

    #[test]
    fn every_lane_gives_the_scalar_laws_bits() {
        let mut rng = rng(3);
        for (friction, limit) in [(0.2, true), (0.5, false), (0.0, true)] {
            let ContactModel::Linear(law) =
                ContactModel::linear(2.0e5, 5.0, 1.6e5, friction, limit)
            else {
                unreachable!()
            };
            every_width_matches_scalar(&law, &mut rng, case, 10000);
        }
    }
}
