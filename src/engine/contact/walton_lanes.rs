//! Walton–Braun + Walton (SPEC 3.1 + 3.2) on the contacts of a SIMD
//! register's lanes ([`Lane`]: two in SSE2, four in AVX).
//!
//! The operations and their order are those of the scalar
//! [`WaltonBraun::normal_force`] and [`WaltonTangential::update`]. Each branch
//! becomes a per-lane select, so every lane gives the scalar law's bits
//! (tested below). The contacts' chains of square roots, divisions and cube
//! roots then overlap, where one contact's chain alone is latency-bound.

use super::cube_root::cube_root_lanes;
use super::lanes::{Lane, LaneForce, LaneKinematics, LaneVec3, lane_set, mask, per_contact};
use super::{ContactHistory, WaltonLaw};

impl WaltonLaw {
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
        let old = &old[..T::N];
        let alpha_max = per_contact(|h| h.alpha_max, old);
        let (n, alpha_max) = self.normal_lanes(k.overlap, alpha_max);
        let ds = k.tangential_velocity.scale(k.dt);
        let (t, turning_point, loading) = self.tangential_lanes(old, n, k.normal, ds);
        for l in 0..T::N {
            new(
                l,
                ContactHistory {
                    alpha_max: alpha_max.lane(l),
                    normal_force: n.lane(l),
                    tangential: t.lane(l),
                    turning_point: turning_point.lane(l),
                    loading: lane_set(loading, l),
                },
            );
        }
        LaneForce {
            normal: n,
            tangential: t,
        }
    }

    /// [`WaltonBraun::normal_force`](super::WaltonBraun::normal_force) per
    /// lane: N and the new `alpha_max`.
    #[inline(always)]
    fn normal_lanes<T: Lane>(&self, alpha: T, alpha_max: T) -> (T, T) {
        let w = &self.normal;
        let k1 = T::splat(w.k1);
        let loading = alpha.cmp_ge(alpha_max);
        let k2 = if w.slope > 0.0 {
            k1 + T::splat(w.slope * w.k1) * alpha_max
        } else {
            T::splat(w.k2)
        };
        let alpha0 = alpha_max * (T::ONE - k1 / k2);
        let unloading = k2 * (alpha - alpha0);
        // `f64::max(unloading, 0)`, NaN included.
        let unloading = unloading.cmp_gt(T::ZERO).blend(unloading, T::ZERO);
        (
            loading.blend(k1 * alpha, unloading),
            loading.blend(alpha, alpha_max),
        )
    }

    /// [`WaltonTangential::update`](super::WaltonTangential::update) per
    /// lane: T on i, T* and the loading flags (a mask).
    #[inline(always)]
    fn tangential_lanes<T: Lane>(
        &self,
        old: &[ContactHistory],
        n: T,
        normal: LaneVec3<T>,
        ds: LaneVec3<T>,
    ) -> (LaneVec3<T>, T, T) {
        let zero3 = LaneVec3::ZERO;
        let mu_n = T::splat(self.tangential.friction) * n;
        let reset = mu_n.cmp_le(T::ZERO);
        // T and T* scaled with min(N/N_old, 1), or 0 for a fresh contact.
        let n_old: T = per_contact(|h| h.normal_force, old);
        let had_force = n_old.cmp_gt(T::ZERO);
        let scale = n / n_old;
        let scale = scale.cmp_lt(T::ONE).blend(scale, T::ONE);
        let t = LaneVec3::gather(|l| &old[l].tangential);
        let t = LaneVec3::select(had_force, t.scale(scale), zero3);
        let tp: T = per_contact(|h| h.turning_point, old);
        let tp = had_force.blend(tp * scale, T::ZERO);
        // Rotated into the tangent plane, magnitude kept; |T| and whether
        // it grows come before the rescaling.
        let t_mag_old = t.norm();
        let t = t.sub(normal.scale(t.dot(normal)));
        let t_in_plane = t.norm();
        let in_plane = t_in_plane.cmp_gt(T::ZERO);
        let push = ds.sub(normal.scale(ds.dot(normal))).neg();
        let t_mag = in_plane.blend(t_mag_old, T::ZERO);
        let increasing = t_mag.cmp_eq(T::ZERO) | t.dot(push).cmp_ge(T::ZERO);
        let t = LaneVec3::select(in_plane, t.scale(t_mag_old / t_in_plane), t);
        let was_loading = mask(|l| old[l].loading);
        let tp = (increasing ^ was_loading).blend(t_mag, tp);
        let num = increasing.blend(t_mag - tp, tp - t_mag);
        let span = increasing.blend(mu_n - tp, mu_n + tp);
        let x = span.cmp_gt(T::ZERO).blend(num / span, T::ONE);
        // `WaltonTangential::softening` per lane (the root of every lane
        // taken, the clamped ones then replaced).
        let soft = cube_root_lanes(T::ONE - x);
        let soft = x.cmp_le(T::ZERO).blend(T::ONE, soft);
        let soft = x.cmp_ge(T::ONE).blend(T::ZERO, soft);
        let kt = T::splat(self.tangential.kt0) * soft;
        let t_new = t.add(push.scale(kt));
        let flip = t_mag.cmp_gt(T::ZERO) & t_new.dot(t).cmp_lt(T::ZERO);
        let tp = flip.blend(tp ^ T::splat(-0.0), tp);
        let loading = increasing | flip | reset;
        let t_new_mag = t_new.norm();
        let t_new = LaneVec3::select(t_new_mag.cmp_gt(mu_n), t_new.scale(mu_n / t_new_mag), t_new);
        (
            LaneVec3::select(reset, zero3, t_new),
            reset.blend(T::ZERO, tp),
            loading,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::contact::lanes::check::{contact, every_width_matches_scalar, rng, unit};
    use crate::engine::contact::{ContactKinematics, ContactModel};
    use crate::engine::particles::Vec3;
    use rand::Rng;

    fn law(friction: f64, slope: f64) -> WaltonLaw {
        let ContactModel::Walton(mut l) = ContactModel::walton(2.0e5, 0.9, 1.6e5, friction) else {
            unreachable!()
        };
        if slope > 0.0 {
            l.normal = super::super::WaltonBraun::variable(2.0e5, slope);
        }
        l
    }

    /// A contact in one of the law's cases: fresh, loading, unloading,
    /// sliding, T zero, T along the normal, reversing.
    fn case(rng: &mut impl Rng) -> (ContactKinematics, ContactHistory) {
        let normal = unit(rng);
        let overlap = 1e-5 * rng.gen_range(0.01..2.0);
        let mut h = ContactHistory::default();
        let kind = rng.gen_range(0..8);
        if kind > 0 {
            h.alpha_max = 1e-5 * rng.gen_range(0.01..2.0);
            h.normal_force = 2.0e5 * h.alpha_max * rng.gen_range(0.0..1.2);
            let t = unit(rng) * h.normal_force * rng.gen_range(0.0..0.25);
            h.tangential = match kind {
                1 => Vec3::zeros(),
                2 => normal * h.normal_force * 0.1,
                _ => t,
            };
            h.turning_point = h.tangential.norm() * rng.gen_range(-1.0..1.0);
            h.loading = rng.gen_bool(0.5);
        }
        let v = rng.gen_range(-1.0..1.0) * 10f64.powi(rng.gen_range(-6..1));
        let vt = if kind == 7 {
            Vec3::zeros()
        } else {
            unit(rng) * v
        };
        (contact(normal, overlap, 0.0, vt), h)
    }

    #[test]
    fn every_lane_gives_the_scalar_laws_bits() {
        let mut rng = rng(17);
        for (friction, slope) in [(0.2, 0.0), (0.6, 0.0), (0.0, 0.0), (0.3, 2.0e3)] {
            let law = law(friction, slope);
            every_width_matches_scalar(&law, &mut rng, case, 10000);
        }
    }
}
