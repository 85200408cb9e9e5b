//! Walton–Braun + Walton (SPEC 3.1 + 3.2) on two contacts at once, one per
//! SSE2 lane of `wide::f64x2`.
//!
//! The operations and their order are those of the scalar
//! [`WaltonBraun::normal_force`] and [`WaltonTangential::update`]. Each branch
//! becomes a per-lane select, so both lanes give the scalar law's bits (tested
//! below). The two contacts' chains of square roots, divisions and cube
//! roots then overlap, where one contact's chain alone is latency-bound.

use wide::{CmpEq, CmpGe, CmpGt, CmpLe, CmpLt, f64x2};

use super::cube_root::cube_root_x2;
use super::lanes::{ForceX2, KinematicsX2, Vec3x2, lane_bools, mask, pair};
use super::{ContactHistory, WaltonLaw};

impl WaltonLaw {
    /// [`ContactLaw::contact_force`](super::ContactLaw::contact_force) of two
    /// touching contacts, lane by lane; the same bits as two scalar calls.
    #[inline(always)]
    pub(super) fn forces_x2(&self, k: &KinematicsX2, h: [&mut ContactHistory; 2]) -> ForceX2 {
        let [h0, h1] = h;
        let old = [&*h0, &*h1];
        let alpha_max = pair(|h| h.alpha_max, old);
        let (n, alpha_max) = self.normal_x2(k.overlap, alpha_max);
        let ds = k.tangential_velocity.scale(k.dt);
        let (t, turning_point, loading) = self.tangential_x2(old, n, k.normal, ds);
        let (n_l, alpha_max, turning_point) =
            (n.to_array(), alpha_max.to_array(), turning_point.to_array());
        let t_l = t.lanes();
        for (l, h) in [h0, h1].into_iter().enumerate() {
            *h = ContactHistory {
                alpha_max: alpha_max[l],
                normal_force: n_l[l],
                tangential: t_l[l],
                turning_point: turning_point[l],
                loading: loading[l],
            };
        }
        ForceX2 {
            normal: n,
            tangential: t,
        }
    }

    /// [`WaltonBraun::normal_force`](super::WaltonBraun::normal_force) per
    /// lane: N and the new `alpha_max`.
    #[inline(always)]
    fn normal_x2(&self, alpha: f64x2, alpha_max: f64x2) -> (f64x2, f64x2) {
        let w = &self.normal;
        let k1 = f64x2::splat(w.k1);
        let loading = alpha.cmp_ge(alpha_max);
        let k2 = if w.slope > 0.0 {
            k1 + f64x2::splat(w.slope * w.k1) * alpha_max
        } else {
            f64x2::splat(w.k2)
        };
        let alpha0 = alpha_max * (f64x2::ONE - k1 / k2);
        let unloading = k2 * (alpha - alpha0);
        // `f64::max(unloading, 0)`, NaN included.
        let unloading = unloading.cmp_gt(f64x2::ZERO).blend(unloading, f64x2::ZERO);
        (
            loading.blend(k1 * alpha, unloading),
            loading.blend(alpha, alpha_max),
        )
    }

    /// [`WaltonTangential::update`](super::WaltonTangential::update) per
    /// lane: T on i, T* and the loading flag.
    #[inline(always)]
    fn tangential_x2(
        &self,
        old: [&ContactHistory; 2],
        n: f64x2,
        normal: Vec3x2,
        ds: Vec3x2,
    ) -> (Vec3x2, f64x2, [bool; 2]) {
        let zero3 = Vec3x2::ZERO;
        let mu_n = f64x2::splat(self.tangential.friction) * n;
        let reset = mu_n.cmp_le(f64x2::ZERO);
        // T and T* scaled with min(N/N_old, 1), or 0 for a fresh contact.
        let n_old = pair(|h| h.normal_force, old);
        let had_force = n_old.cmp_gt(f64x2::ZERO);
        let scale = n / n_old;
        let scale = scale.cmp_lt(f64x2::ONE).blend(scale, f64x2::ONE);
        let t = Vec3x2::gather(&old[0].tangential, &old[1].tangential);
        let t = Vec3x2::select(had_force, t.scale(scale), zero3);
        let tp = pair(|h| h.turning_point, old);
        let tp = had_force.blend(tp * scale, f64x2::ZERO);
        // Rotated into the tangent plane, magnitude kept; |T| and whether
        // it grows come before the rescaling.
        let t_mag_old = t.norm();
        let t = t.sub(normal.scale(t.dot(normal)));
        let t_in_plane = t.norm();
        let in_plane = t_in_plane.cmp_gt(f64x2::ZERO);
        let push = ds.sub(normal.scale(ds.dot(normal))).neg();
        let t_mag = in_plane.blend(t_mag_old, f64x2::ZERO);
        let increasing = t_mag.cmp_eq(f64x2::ZERO) | t.dot(push).cmp_ge(f64x2::ZERO);
        let t = Vec3x2::select(in_plane, t.scale(t_mag_old / t_in_plane), t);
        let was_loading = mask([old[0].loading, old[1].loading]);
        let tp = (increasing ^ was_loading).blend(t_mag, tp);
        let num = increasing.blend(t_mag - tp, tp - t_mag);
        let span = increasing.blend(mu_n - tp, mu_n + tp);
        let x = span.cmp_gt(f64x2::ZERO).blend(num / span, f64x2::ONE);
        // `WaltonTangential::softening` per lane (the root of every lane
        // taken, the clamped ones then replaced).
        let soft = cube_root_x2(f64x2::ONE - x);
        let soft = x.cmp_le(f64x2::ZERO).blend(f64x2::ONE, soft);
        let soft = x.cmp_ge(f64x2::ONE).blend(f64x2::ZERO, soft);
        let kt = f64x2::splat(self.tangential.kt0) * soft;
        let t_new = t.add(push.scale(kt));
        let flip = t_mag.cmp_gt(f64x2::ZERO) & t_new.dot(t).cmp_lt(f64x2::ZERO);
        let tp = flip.blend(tp ^ f64x2::splat(-0.0), tp);
        let loading = increasing | flip | reset;
        let t_new_mag = t_new.norm();
        let t_new = Vec3x2::select(t_new_mag.cmp_gt(mu_n), t_new.scale(mu_n / t_new_mag), t_new);
        (
            Vec3x2::select(reset, zero3, t_new),
            reset.blend(f64x2::ZERO, tp),
            lane_bools(loading),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::contact::lanes::check::{lanes_match_scalar, rng, unit};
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
        let k = ContactKinematics {
            normal,
            overlap,
            overlap_rate: 0.0,
            tangential_velocity: vt - normal * vt.dot(&normal),
            dt: 1e-6,
        };
        (k, h)
    }

    #[test]
    fn two_lanes_give_the_scalar_laws_bits() {
        let mut rng = rng(17);
        for (friction, slope) in [(0.2, 0.0), (0.6, 0.0), (0.0, 0.0), (0.3, 2.0e3)] {
            let law = law(friction, slope);
            lanes_match_scalar(&law, &mut rng, case, 20000);
        }
    }
}
