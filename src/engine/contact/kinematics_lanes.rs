//! The kinematics of touching sphere pairs, one per SIMD lane: the
//! operations of the scalar `forces::sphere_kinematics` in its order
//! (SPEC §3: `n = d/|d|`, `alpha = R_i + R_j - |d|`, lever arms
//! `R - alpha/2`, contact-point velocity `v_i + w_i x (n l_i) - (v_j - w_j x
//! (n l_j))`), so each lane gives its bits (tested in `forces.rs`).

use super::lanes::{Lane, LaneKinematics, LaneVec3};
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

/// [`PairState`]s, one per lane.
#[derive(Clone, Copy)]
pub struct LanePairs<T> {
    pub d: LaneVec3<T>,
    pub radius: [T; 2],
    pub velocity: [LaneVec3<T>; 2],
    pub angular_velocity: [LaneVec3<T>; 2],
}

#[cfg(test)]
impl<T: Lane> LanePairs<T> {
    /// Lane `l` is `p[l]` (`p.len() >= T::N`; the force pass gathers
    /// from the bodies field by field instead).
    pub fn gather(p: &[PairState]) -> Self {
        let p = &p[..T::N];
        Self {
            d: LaneVec3::gather(|l| &p[l].d),
            radius: [0, 1].map(|m| T::from_fn(|l| p[l].radius[m])),
            velocity: [0, 1].map(|m| LaneVec3::gather(|l| &p[l].velocity[m])),
            angular_velocity: [0, 1].map(|m| LaneVec3::gather(|l| &p[l].angular_velocity[m])),
        }
    }
}

/// The kinematics and lever arms `[l_i, l_j]` of `T::N` touching pairs
/// (`0 < |d| < R_i + R_j`), one per lane.
#[inline(always)]
pub fn sphere_kinematics_lanes<T: Lane>(p: &LanePairs<T>, dt: f64) -> (LaneKinematics<T>, [T; 2]) {
    let [ri, rj] = p.radius;
    let d = p.d;
    let rsum = ri + rj;
    let dist = d.dot(d).sqrt();
    let n = d.div(dist);
    let alpha = rsum - dist;
    let half = T::splat(0.5);
    let li = ri - half * alpha;
    let lj = rj - half * alpha;
    let [vi, vj] = p.velocity;
    let [wi, wj] = p.angular_velocity;
    let v_rel = vi
        .add(wi.cross(n.scale(li)))
        .sub(vj.sub(wj.cross(n.scale(lj))));
    (split_velocity(n, alpha, v_rel, dt), [li, lj])
}

/// The kinematics of unit normals `n`, overlaps `alpha` and contact-point
/// velocities `v_rel`: `d(alpha)/dt = v_rel . n` and the tangential rest
/// (the scalar `forces::kinematics`' operations).
#[inline(always)]
fn split_velocity<T: Lane>(
    n: LaneVec3<T>,
    alpha: T,
    v_rel: LaneVec3<T>,
    dt: f64,
) -> LaneKinematics<T> {
    let vn = v_rel.dot(n);
    LaneKinematics {
        normal: n,
        overlap: alpha,
        overlap_rate: vn,
        tangential_velocity: v_rel.sub(n.scale(vn)),
        dt: T::splat(dt),
    }
}

/// The floor's kinematics and lever arms `[R - alpha/2, 0]` of `T::N`
/// spheres (radii `r`, velocities `v`, spins `w`) with overlaps `alpha`,
/// one per lane: the operations of the scalar `forces::floor_kinematics`
/// in its order (normal `(0, 0, -1)`).
#[inline(always)]
pub fn floor_kinematics_lanes<T: Lane>(
    alpha: T,
    r: T,
    v: LaneVec3<T>,
    w: LaneVec3<T>,
    dt: f64,
) -> (LaneKinematics<T>, T) {
    let n = LaneVec3 {
        x: T::ZERO,
        y: T::ZERO,
        z: T::splat(-1.0),
    };
    let lever = r - T::splat(0.5) * alpha;
    let v_rel = v.add(w.cross(n.scale(lever)));
    (split_velocity(n, alpha, v_rel, dt), lever)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::contact::ContactKinematics;
    use crate::engine::contact::lanes::check::{rng, unit};
    use crate::engine::contact::lanes::mask;
    use crate::engine::forces::{floor_kinematics, sphere_kinematics};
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

    fn lanes_give_the_scalar_kinematics_bits<T: Lane>() {
        let mut rng = rng(11);
        let dt = 2.5e-6;
        for _ in 0..50000 {
            let p: Vec<PairState> = (0..T::N).map(|_| pair(&mut rng)).collect();
            // Some lanes on the floor instead (sphere i's state), as a mixed
            // group of the force pass takes them.
            let on_floor: Vec<bool> = (0..T::N).map(|_| rng.gen_bool(0.3)).collect();
            let alpha: Vec<f64> = (0..T::N).map(|_| rng.gen_range(1e-9..1e-4)).collect();
            let lanes = LanePairs::gather(&p);
            let (kin, [li, lj]) = sphere_kinematics_lanes::<T>(&lanes, dt);
            let (r, v, w) = (
                lanes.radius[0],
                lanes.velocity[0],
                lanes.angular_velocity[0],
            );
            let (floor, lever) = floor_kinematics_lanes(T::from_fn(|l| alpha[l]), r, v, w, dt);
            let m = mask::<T>(|l| on_floor[l]);
            let kin = LaneKinematics::select(m, &floor, &kin);
            let [li, lj] = [m.blend(lever, li), m.blend(T::ZERO, lj)];
            for (l, q) in p.iter().enumerate() {
                let [vi, vj] = q.velocity;
                let [wi, wj] = q.angular_velocity;
                let (k, lever) = if on_floor[l] {
                    floor_kinematics(alpha[l], q.radius[0], vi, wi, dt)
                } else {
                    sphere_kinematics(q.d, q.radius[0], q.radius[1], vi, vj, wi, wj, dt).unwrap()
                };
                let lanes = [li.lane(l), lj.lane(l)];
                assert_eq!(bits(&kin.lane(l), &lanes), bits(&k, &lever), "{q:?}");
            }
        }
    }

    #[test]
    fn two_lanes_give_the_scalar_kinematics_bits() {
        lanes_give_the_scalar_kinematics_bits::<wide::f64x2>();
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn four_lanes_give_the_scalar_kinematics_bits() {
        if crate::engine::contact::lanes_avx::available() {
            lanes_give_the_scalar_kinematics_bits::<crate::engine::contact::lanes_avx::F64x4>();
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn eight_lanes_give_the_scalar_kinematics_bits() {
        if crate::engine::contact::lanes_avx512::available() {
            lanes_give_the_scalar_kinematics_bits::<crate::engine::contact::lanes_avx512::F64x8>();
        }
    }
}
