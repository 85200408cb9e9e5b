//! The kinematics of two touching sphere pairs at once, one per SSE2 lane:
//! the operations of the scalar `forces::sphere_kinematics` in its order
//! (SPEC §3: `n = d/|d|`, `alpha = R_i + R_j - |d|`, lever arms
//! `R - alpha/2`, contact-point velocity `v_i + w_i x (n l_i) - (v_j - w_j x
//! (n l_j))`), so each lane gives its bits (tested in `forces.rs`).

use wide::f64x2;

use super::lanes::{KinematicsX2, Vec3x2};
use crate::engine::particles::Vec3;

/// One touching pair: `d` the minimum image from i to j, the radii, the
/// velocities (j's with its sliding image's) and spins.
#[derive(Clone, Copy, Debug)]
pub struct PairState {
    pub d: Vec3,
    pub radius: [f64; 2],
    pub velocity: [Vec3; 2],
    pub angular_velocity: [Vec3; 2],
}

/// The kinematics and lever arms `[l_i, l_j]` of two touching pairs
/// (`0 < |d| < R_i + R_j`), one per lane.
#[inline(always)]
pub fn sphere_kinematics_x2(p: [&PairState; 2], dt: f64) -> (KinematicsX2, [f64x2; 2]) {
    let lanes = |f: fn(&PairState) -> f64| f64x2::new([f(p[0]), f(p[1])]);
    let vec = |f: fn(&PairState) -> &Vec3| Vec3x2::gather(f(p[0]), f(p[1]));
    let (ri, rj) = (lanes(|s| s.radius[0]), lanes(|s| s.radius[1]));
    let d = vec(|s| &s.d);
    let rsum = ri + rj;
    let dist = d.dot(d).sqrt();
    let n = d.div(dist);
    let alpha = rsum - dist;
    let half = f64x2::splat(0.5);
    let li = ri - half * alpha;
    let lj = rj - half * alpha;
    let vi = vec(|s| &s.velocity[0]);
    let vj = vec(|s| &s.velocity[1]);
    let wi = vec(|s| &s.angular_velocity[0]);
    let wj = vec(|s| &s.angular_velocity[1]);
    let v_rel = vi
        .add(wi.cross(n.scale(li)))
        .sub(vj.sub(wj.cross(n.scale(lj))));
    let vn = v_rel.dot(n);
    let kin = KinematicsX2 {
        normal: n,
        overlap: alpha,
        overlap_rate: vn,
        tangential_velocity: v_rel.sub(n.scale(vn)),
        dt: f64x2::splat(dt),
    };
    (kin, [li, lj])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::contact::ContactKinematics;
    use crate::engine::contact::lanes::check::{rng, unit};
    use crate::engine::forces::sphere_kinematics;
    use rand::Rng;

    fn bits(k: &ContactKinematics, lever: &[f64; 2]) -> Vec<u64> {
        let (n, t) = (k.normal, k.tangential_velocity);
        [
            n.x,
            n.y,
            n.z,
            k.overlap,
            k.overlap_rate,
            t.x,
            t.y,
            t.z,
            k.dt,
            lever[0],
            lever[1],
        ]
        .map(f64::to_bits)
        .to_vec()
    }

    /// Touching pairs of unequal radii, spinning or not, moving or at rest.
    fn pair(rng: &mut impl Rng) -> PairState {
        let radius = [rng.gen_range(0.5e-3..3e-3), rng.gen_range(0.5e-3..3e-3)];
        let dist = (radius[0] + radius[1]) * rng.gen_range(0.9..0.99999);
        PairState {
            d: unit(rng) * dist,
            radius,
            velocity: [motion(rng, 1.0), motion(rng, 1.0)],
            angular_velocity: [motion(rng, 500.0), motion(rng, 500.0)],
        }
    }

    fn motion(rng: &mut impl Rng, scale: f64) -> Vec3 {
        if rng.gen_bool(0.2) {
            Vec3::zeros()
        } else {
            unit(rng) * scale * rng.gen_range(0.0..1.0)
        }
    }

    #[test]
    fn two_lanes_give_the_scalar_kinematics_bits() {
        let mut rng = rng(11);
        let dt = 2.5e-6;
        for _ in 0..50000 {
            let p = [pair(&mut rng), pair(&mut rng)];
            let (kin, [li, lj]) = sphere_kinematics_x2([&p[0], &p[1]], dt);
            let (li, lj) = (li.to_array(), lj.to_array());
            for (l, (q, kin)) in p.iter().zip(kin.lanes()).enumerate() {
                let [vi, vj] = q.velocity;
                let [wi, wj] = q.angular_velocity;
                let (k, lever) =
                    sphere_kinematics(q.d, q.radius[0], q.radius[1], vi, vj, wi, wj, dt).unwrap();
                assert_eq!(bits(&kin, &[li[l], lj[l]]), bits(&k, &lever), "{q:?}");
            }
        }
    }
}
