//! Contact force evaluation (parallel, deterministic).
//!
//! The free spheres are split into the cell's fixed blocks
//! ([`ForceBlock`](super::neighbours::ForceBlock)); each block
//! evaluates its spheres' listed pairs (and floor contacts), updates their
//! histories in its own pool, collects its touching contacts in pair order
//! and sums their forces and torques on its own spheres (a partner in a
//! later block gets its share in the drift). Touching contacts are queued
//! in batches of `BATCH`; the contact
//! law runs on two (SSE2) or four (AVX) of them at a time, one per SIMD
//! lane, with the scalar law's bits. What a block computes depends neither
//! on the number of threads nor on the lane width.

use std::mem::MaybeUninit;

use wide::f64x2;

use super::boundary::Domain;
use super::boundary::periodic::WrappedImage;
use super::contact::kinematics_lanes::{
    LanePairs, PairState, floor_kinematics_lanes, sphere_kinematics_lanes,
};
use super::contact::lanes::{Lane, LaneKinematics, LaneVec3, LaneWidth, mask};
use super::contact::{ContactHistory, ContactKinematics, ContactLaw};
use super::neighbours::{
    Contact, ContactSum, FLOOR, FORCE_BLOCK, ForceBlock, HistoryPool, LaterContact, NO_HISTORY,
    NeighbourList, Touched,
};
use super::particles::Vec3;
use super::team::even_runs;

/// Kinematics of two touching spheres; `None` when they do not touch.
/// `d` is the minimum-image vector from i to j. Returns the kinematics and
/// the lever arms `(R_i - alpha/2, R_j - alpha/2)`.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn sphere_kinematics(
    d: Vec3,
    ri: f64,
    rj: f64,
    vi: Vec3,
    vj: Vec3,
    wi: Vec3,
    wj: Vec3,
    dt: f64,
) -> Option<(ContactKinematics, [f64; 2])> {
    touches(d.norm_squared(), ri + rj).then(|| {
        let pair = PairState {
            d,
            radius: [ri, rj],
            velocity: [vi, vj],
            angular_velocity: [wi, wj],
        };
        touching_kinematics(&pair, dt)
    })
}

/// `0 < |d| < R_i + R_j`, from `|d|^2`.
#[inline(always)]
fn touches(dist2: f64, rsum: f64) -> bool {
    !(dist2 >= rsum * rsum || dist2 == 0.0)
}

/// [`sphere_kinematics`] of a pair known to touch.
#[inline(always)]
fn touching_kinematics(p: &PairState, dt: f64) -> (ContactKinematics, [f64; 2]) {
    let [ri, rj] = p.radius;
    let [vi, vj] = p.velocity;
    let [wi, wj] = p.angular_velocity;
    let dist = p.d.norm_squared().sqrt();
    let n = p.d / dist;
    let alpha = (ri + rj) - dist;
    let li = ri - 0.5 * alpha;
    let lj = rj - 0.5 * alpha;
    let v_rel = (vi + wi.cross(&(n * li))) - (vj - wj.cross(&(n * lj)));
    (kinematics(n, alpha, v_rel, dt), [li, lj])
}

/// Kinematics and lever arms `[R - alpha/2, 0]` of a sphere (radius `r`,
/// velocity `v`, spin `w`) on the floor with overlap `alpha > 0`: normal
/// `(0, 0, -1)`, contact-point velocity `v + w x (n l)`.
#[inline(always)]
pub fn floor_kinematics(
    alpha: f64,
    r: f64,
    v: Vec3,
    w: Vec3,
    dt: f64,
) -> (ContactKinematics, [f64; 2]) {
    let nrm = Vec3::new(0.0, 0.0, -1.0);
    let lever = r - 0.5 * alpha;
    let v_rel = v + w.cross(&(nrm * lever));
    (kinematics(nrm, alpha, v_rel, dt), [lever, 0.0])
}

/// Kinematics from the unit normal, the overlap and the relative velocity
/// at the contact point (split into `d(alpha)/dt = v . n` and the tangential rest).
#[inline]
fn kinematics(normal: Vec3, overlap: f64, v_rel: Vec3, dt: f64) -> ContactKinematics {
    let vn = v_rel.dot(&normal);
    ContactKinematics {
        normal,
        overlap,
        overlap_rate: vn,
        tangential_velocity: v_rel - normal * vn,
        dt,
    }
}

/// Largest overlaps found by a force evaluation [m], and the collisions begun.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ForceReport {
    /// Sphere–sphere.
    pub max_pair_overlap: f64,
    /// Sphere–floor.
    pub max_floor_overlap: f64,
    /// Sphere–sphere contacts that touch now and did not at the last
    /// evaluation (collision events, free–free and free–wall).
    pub collisions_begun: u64,
}

impl ForceReport {
    pub(super) fn merge(a: Self, b: Self) -> Self {
        Self {
            max_pair_overlap: a.max_pair_overlap.max(b.max_pair_overlap),
            max_floor_overlap: a.max_floor_overlap.max(b.max_floor_overlap),
            collisions_begun: a.collisions_begun + b.collisions_begun,
        }
    }
}

/// The spheres' state as the force pass reads it: by raw pointers, since
/// in the step's one region ([`super::step_region`]) the drift of earlier
/// chunks writes the same arrays while later blocks are evaluated. A block
/// reads only its own spheres, later ones (its rows hold partners `j > i`)
/// and the walls, none of which is written until its forces are done.
#[derive(Clone, Copy)]
pub(super) struct SphereState<'a> {
    position: *const Vec3,
    velocity: *const Vec3,
    spin: *const Vec3,
    /// Every sphere's radius [m] (its length is the sphere count).
    radius: &'a [f64],
    n_dynamic: usize,
}

// SAFETY: the view only reads, and only elements no thread writes while a
// block reads them (see the type's doc and `step_region`).
unsafe impl Sync for SphereState<'_> {}
unsafe impl Send for SphereState<'_> {}

impl<'a> SphereState<'a> {
    /// A view of `bodies` (position, velocity and spin taken as raw
    /// pointers; the caller keeps the arrays alive and unmoved).
    pub(super) fn new(
        position: *const Vec3,
        velocity: *const Vec3,
        spin: *const Vec3,
        radius: &'a [f64],
        n_dynamic: usize,
    ) -> Self {
        Self {
            position,
            velocity,
            spin,
            radius,
            n_dynamic,
        }
    }

    /// `j`, checked against the sphere count (one check covers every array).
    #[inline(always)]
    fn index(&self, j: usize) -> usize {
        assert!(j < self.radius.len(), "sphere {j} out of range");
        j
    }

    #[inline(always)]
    fn position(&self, j: usize) -> &Vec3 {
        // SAFETY: in range, and not written while the block reads it.
        unsafe { &*self.position.add(self.index(j)) }
    }

    #[inline(always)]
    fn velocity(&self, j: usize) -> &Vec3 {
        // SAFETY: as `position`.
        unsafe { &*self.velocity.add(self.index(j)) }
    }

    #[inline(always)]
    fn radius(&self, j: usize) -> f64 {
        self.radius[j]
    }

    /// Radius, velocity and spin of sphere `j` of a queued contact,
    /// unchecked ([`Waiting`]'s rule: the pair loop checked its indices).
    ///
    /// # Safety
    /// `j` is below the sphere count.
    #[inline(always)]
    unsafe fn queued(&self, j: usize) -> (f64, &Vec3, &Vec3) {
        debug_assert!(j < self.radius.len(), "sphere {j} out of range");
        // SAFETY: in range (the caller's promise), and not written while
        // the block reads it.
        unsafe {
            (
                *self.radius.get_unchecked(j),
                &*self.velocity.add(j),
                &*self.spin.add(j),
            )
        }
    }
}

/// What every block reads.
pub(super) struct Shared<'a, L> {
    law: &'a L,
    bodies: SphereState<'a>,
    domain: Domain,
    /// `L_y / 2` (infinite on a non-periodic y) [m].
    half_y: f64,
    partner: &'a [u32],
    /// Per listed pair, its row's sphere ([`NeighbourList::owner`]).
    owner: &'a [u32],
    row_start: &'a [u32],
    /// Free spheres per block.
    block: ForceBlock,
    floor_z: Option<f64>,
    dt: f64,
    /// [`NeighbourList::closure_bound`] [m], and as f32 rounded up: a row
    /// whose `apart_until` is above it cannot touch.
    closure_bound: f64,
    reach: f32,
    /// `1 / (pair_span + 2 closure_bound)` [1/m]: a gap is at least its
    /// `|d|^2 - (R_i + R_j)^2` times this.
    inv_span: f64,
    /// Rounding margin of a row's gap [m].
    gap_margin: f64,
    lanes: LaneWidth,
    /// Whether the contact records are written.
    records: bool,
}

/// The slices of one force block's data that its pass writes.
pub(super) struct BlockSlices<'a> {
    /// The block's index.
    pub block: usize,
    /// History slots of the block's pairs.
    pub slot: &'a mut [u32],
    /// `apart_until` of the block's spheres.
    pub apart: &'a mut [f32],
    /// Contact sums of the block's spheres, and which are set.
    pub sums: &'a mut [ContactSum],
    pub touched: &'a mut Touched,
    /// The block's history pool.
    pub pool: &'a mut HistoryPool,
    /// Floor histories of the block's spheres (empty without a floor).
    pub floor_history: &'a mut [ContactHistory],
    /// Which of them may differ from the default ([`NeighbourList::floor_touched`]).
    pub floor_touched: &'a mut Touched,
    pub contacts: &'a mut Vec<Contact>,
    pub later: &'a mut Vec<LaterContact>,
}

/// Readies `list` for a force pass over `n_dynamic` free spheres: sizes
/// the per-block outputs, and marks every row for testing where the
/// rows' bounds are unknown (not saved in checkpoints).
pub(super) fn prepare_force_pass(list: &mut NeighbourList, n_dynamic: usize, records: bool) {
    let n_blocks = list.contact_blocks.len();
    if list.owner.len() != list.partner.len() {
        list.fill_owners();
    }
    list.contact_records_missing = !records;
    list.later_contacts.resize_with(n_blocks, Vec::new);
    list.contact_sums.resize(n_dynamic, ContactSum::default());
    list.contact_touched.resize(n_blocks, Touched::default());
    if list.floor_touched.len() != n_blocks {
        list.floor_touched.clear();
        list.floor_touched
            .resize(n_blocks, [u64::MAX; FORCE_BLOCK / 64]);
    }
    if list.apart_until.len() != n_dynamic || list.pair_span <= 0.0 {
        list.apart_until.clear();
        list.apart_until.resize(n_dynamic, 0.0);
        list.closure_bound = f64::INFINITY;
    }
}

impl<'a, L> Shared<'a, L> {
    /// What every block of a pass reads: the law, the spheres, the cell
    /// and `list`'s rows and bounds ([`prepare_force_pass`] first); the
    /// laws run `lanes` contacts at once, and write records with `records`.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn new(
        law: &'a L,
        bodies: SphereState<'a>,
        domain: &Domain,
        (partner, owner, row_start): (&'a [u32], &'a [u32], &'a [u32]),
        (block, closure_bound, pair_span): (ForceBlock, f64, f64),
        floor_z: Option<f64>,
        dt: f64,
        (lanes, records): (LaneWidth, bool),
    ) -> Self {
        Self {
            law,
            bodies,
            domain: *domain,
            half_y: domain.half_y(),
            partner,
            owner,
            row_start,
            block,
            floor_z,
            dt,
            closure_bound,
            reach: (closure_bound as f32).next_up(),
            inv_span: 1.0 / (pair_span + 2.0 * closure_bound),
            gap_margin: 1e-9 * pair_span,
            lanes,
            records,
        }
    }

    /// Free spheres `lo..hi` of block `b`.
    pub(super) fn spheres_of(&self, b: usize) -> (usize, usize) {
        self.block.spheres(b..b + 1, self.bodies.n_dynamic)
    }
}

/// Work of a contact in [`cut_runs`], in units of a listed pair's
/// distance test (law, kinematics and record: ~250 instructions against ~35).
const CONTACT_WORK: usize = 8;

/// Work of a free sphere in [`cut_runs`], in the same units: its row and
/// floor tests (~1) and its drift (~120 instructions: 3), which the thread
/// that evaluated its block does in the same region.
const SPHERE_WORK: usize = 4;

/// Where `threads` runs of consecutive blocks with about the same work each
/// begin: block indices, rising from 0 to the block count (`threads + 1` of
/// them). Work is listed pairs, spheres, and the sphere pairs the blocks
/// had in contact at the last evaluation (the histories in use; a dense
/// bed's bottom blocks hold most of them). Which thread runs a block does
/// not change what it computes. `[before, starts]`: the work before each
/// block (scratch), and the runs' starts (both cleared first).
pub(super) fn cut_runs(
    row_start: &[u32],
    (block, n_free): (ForceBlock, usize),
    pools: &[HistoryPool],
    threads: usize,
    [before, starts]: [&mut Vec<usize>; 2],
) {
    before.clear();
    before.push(0);
    for (c, pool) in pools.iter().enumerate() {
        let (lo, hi) = block.spheres(c..c + 1, n_free);
        let pairs = (row_start[hi] - row_start[lo]) as usize;
        before.push(before[c] + pairs + SPHERE_WORK * (hi - lo) + CONTACT_WORK * pool.in_use());
    }
    even_runs(before, threads, starts);
}

/// [`block_forces`] of a single block.
pub(super) fn one_block<L: ContactLaw>(s: &Shared<L>, b: BlockSlices) -> ForceReport {
    #[cfg(target_arch = "x86_64")]
    if s.lanes.avx() {
        // SAFETY: the CPU has AVX (`LaneWidth::avx`).
        return unsafe { one_block_avx(s, b) };
    }
    one_block_baseline(s, b)
}

/// [`one_block_baseline`] compiled for AVX (three-operand forms: fewer
/// register copies; no fused multiply-adds, so the same bits).
///
/// # Safety
/// The CPU has AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
#[inline(never)]
unsafe fn one_block_avx<L: ContactLaw>(s: &Shared<L>, b: BlockSlices) -> ForceReport {
    one_block_baseline(s, b)
}

#[inline(always)]
fn one_block_baseline<L: ContactLaw>(s: &Shared<L>, b: BlockSlices) -> ForceReport {
    let image = s.domain.wrapped_image();
    match (image.y_periodic(), image.z_periodic()) {
        (true, _) => block_forces::<L, true, true>(s, b),
        (false, true) => block_forces::<L, false, true>(s, b),
        (false, false) => block_forces::<L, false, false>(s, b),
    }
}

/// Where a contact's history lives: a slot of the block's pool, or the
/// floor history of the block's `k`-th sphere.
#[derive(Clone, Copy)]
enum HistoryAt {
    Pool(u32),
    Floor(usize),
}

/// What a queued contact's kinematics come from (the rest is read from the
/// bodies when the law runs).
#[derive(Clone, Copy)]
enum Geometry {
    /// A sphere pair and `d`, the minimum image from i to j.
    Pair(Vec3),
    /// The floor, with the overlap `alpha = R_i - (z_i - z_0)`.
    Floor(f64),
}

/// A touching contact whose kinematics and law are evaluated with the
/// rest of its batch. Small (a few words): it is copied by value.
///
/// Rule (the lane gathers read its spheres unchecked): made only by
/// [`pair_contact`] and [`floor_contact`], with i a sphere of the block
/// and, for a pair, j a partner whose position the pair loop has read
/// (checked against the sphere count).
#[derive(Clone, Copy)]
struct Waiting {
    geometry: Geometry,
    ids: (u32, u32, u32),
    history: HistoryAt,
}

/// Touching contacts queued before their laws run (even: the batch is
/// evaluated in pairs).
const BATCH: usize = 64;

/// What the contact laws of one block write: histories and contacts, the
/// records kept in pair order; and the largest sphere–sphere overlap. The
/// pair loop queues touching contacts ([`Queue`]); a full batch (and the
/// rest at the block's end) is evaluated [`LaneWidth`] contacts at a time
/// ([`sphere_kinematics_lanes`], [`ContactLaw::contact_forces_lanes`]).
struct BlockOut<'a> {
    pool: &'a mut HistoryPool,
    /// Contact sums of the block's spheres, from its first, `lo`, and which
    /// are set.
    sums: &'a mut [ContactSum],
    touched: &'a mut Touched,
    /// The block's spheres `lo..hi`, of `n_free` free ones.
    lo: u32,
    hi: u32,
    n_free: u32,
    floor_history: &'a mut [ContactHistory],
    floor_touched: &'a mut Touched,
    contacts: &'a mut Vec<Contact>,
    /// Contacts with a free partner of a later block, for the drift.
    later: &'a mut Vec<LaterContact>,
    /// Whether every sum was started at the block's beginning (a dense
    /// block: [`ContactSum::start_all`]).
    all_started: bool,
    /// Largest overlap of the sphere pairs recorded [m].
    max_pair_overlap: f64,
}

/// Touching contacts not yet evaluated: the first `queued`, in pair order
/// (the rest uninitialised: a 3 KB fill per block cost the dilute cell
/// ~1.5 % of its step). Apart from [`BlockOut`], so that the groups read
/// the entries in place while the outputs are written.
struct Queue {
    batch: [MaybeUninit<Waiting>; BATCH],
    queued: usize,
}

impl Queue {
    /// Queues a touching contact; evaluates the batch once it is full.
    #[inline(always)]
    fn add<L: ContactLaw>(&mut self, out: &mut BlockOut, s: &Shared<L>, c: Waiting) {
        self.batch[self.queued % BATCH] = MaybeUninit::new(c);
        self.queued += 1;
        if self.queued == BATCH {
            self.flush(out, s);
        }
    }

    /// Evaluates the queued contacts in order, [`LaneWidth`] at a time.
    /// Out of line (each width its own function): the pair loop keeps its
    /// registers (inlined, the law cost the dilute Couette cell's loop +12 %
    /// instructions per step).
    #[inline(never)]
    fn flush<L: ContactLaw>(&mut self, out: &mut BlockOut, s: &Shared<L>) {
        #[cfg(target_arch = "x86_64")]
        match s.lanes.lanes() {
            // SAFETY: a width of 4 is made only where the CPU has AVX
            // (`LaneWidth::new`).
            4 => return unsafe { self.flush_avx(out, s) },
            // SAFETY: a width of 8 only where it has AVX-512F and DQ.
            8 => return unsafe { self.flush_avx512(out, s) },
            _ => {}
        }
        self.flush_lanes::<L, f64x2>(out, s);
    }

    /// [`Self::flush_lanes`] in AVX-512's eight lanes.
    ///
    /// # Safety
    /// The CPU has AVX, AVX-512F and AVX-512DQ.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx,avx512f,avx512dq")]
    #[inline(never)]
    unsafe fn flush_avx512<L: ContactLaw>(&mut self, out: &mut BlockOut, s: &Shared<L>) {
        self.flush_lanes::<L, super::contact::lanes_avx512::F64x8>(out, s);
    }

    /// [`Self::flush_lanes`] in AVX's four lanes, compiled for AVX.
    ///
    /// # Safety
    /// The CPU has AVX.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    #[inline(never)]
    unsafe fn flush_avx<L: ContactLaw>(&mut self, out: &mut BlockOut, s: &Shared<L>) {
        self.flush_lanes::<L, super::contact::lanes_avx::F64x4>(out, s);
    }

    /// The queued contacts, `T::N` at a time; a last group with fewer
    /// fills its other lanes with its last contact, whose copies' results
    /// are dropped.
    #[inline(always)]
    fn flush_lanes<L: ContactLaw, T: Lane>(&mut self, out: &mut BlockOut, s: &Shared<L>) {
        let n = std::mem::take(&mut self.queued).min(BATCH);
        // SAFETY: the first `n` entries were written by `add` since the
        // last flush (`MaybeUninit<T>` has `T`'s layout).
        let queued =
            unsafe { &*(&self.batch[..n] as *const [MaybeUninit<Waiting>] as *const [Waiting]) };
        let mut groups = queued.chunks_exact(T::N);
        for w in &mut groups {
            out.evaluate_lanes::<L, T>(s, w, T::N);
        }
        let rest = groups.remainder();
        if let Some(&last) = rest.last() {
            if T::N > 2 && rest.len() <= 2 {
                // Two lanes (the same bits) for a short rest: in a dilute
                // cell most blocks end on one contact.
                let w = [rest[0], last];
                return out.evaluate_lanes::<L, f64x2>(s, &w, rest.len());
            }
            // Four for a rest that fits them (eight lanes run only where
            // AVX does).
            #[cfg(target_arch = "x86_64")]
            if T::N > 4 && rest.len() <= 4 {
                let w = std::array::from_fn::<_, 4, _>(|l| *rest.get(l).unwrap_or(&last));
                return out.evaluate_lanes::<L, super::contact::lanes_avx::F64x4>(
                    s,
                    &w,
                    rest.len(),
                );
            }
            let w = T::array_from_fn(|l| *rest.get(l).unwrap_or(&last));
            out.evaluate_lanes::<L, T>(s, w.as_ref(), rest.len());
        }
    }
}

impl BlockOut<'_> {
    #[inline(always)]
    fn history(&mut self, at: HistoryAt) -> &mut ContactHistory {
        match at {
            HistoryAt::Pool(k) => &mut self.pool.slots[k as usize],
            HistoryAt::Floor(k) => &mut self.floor_history[k],
        }
    }

    #[inline(always)]
    fn history_at(&self, at: HistoryAt) -> ContactHistory {
        match at {
            HistoryAt::Pool(k) => self.pool.slots[k as usize],
            HistoryAt::Floor(k) => self.floor_history[k],
        }
    }

    /// The kinematics, laws and records of the contacts `w` (`T::N` of
    /// them), one per lane; the first `count` are kept.
    #[inline(always)]
    fn evaluate_lanes<L: ContactLaw, T: Lane>(
        &mut self,
        s: &Shared<L>,
        w: &[Waiting],
        count: usize,
    ) {
        let w = &w[..T::N];
        let (kin, [li, lj]) = s.lane_kinematics::<T>(w);
        let old = T::array_from_fn(|l| self.history_at(w[l].history));
        // Written straight to the slots (a copy out of a buffer the law had
        // just written field by field stalls on store forwarding).
        let f = s.law.contact_forces_lanes::<T>(&kin, old.as_ref(), |l, h| {
            if l < count {
                *self.history(w[l].history) = h;
            }
        });
        // The contact record in lanes: force `T - N n` and `n x T` on i.
        let [fx, fy, fz] = f.tangential.sub(kin.normal.scale(f.normal)).to_lanes();
        let [mx, my, mz] = kin.normal.cross(f.tangential).to_lanes();
        let (alpha, li, lj) = (kin.overlap.to_lanes(), li.to_lanes(), lj.to_lanes());
        let (fx, fy, fz) = (fx.as_ref(), fy.as_ref(), fz.as_ref());
        let (mx, my, mz) = (mx.as_ref(), my.as_ref(), mz.as_ref());
        let (alpha, li, lj) = (alpha.as_ref(), li.as_ref(), lj.as_ref());
        for (l, q) in w[..count].iter().enumerate() {
            if let Geometry::Pair(_) = q.geometry {
                self.max_pair_overlap = larger(self.max_pair_overlap, alpha[l]);
            }
            let (i, j, pair) = q.ids;
            let force = Vec3::new(fx[l], fy[l], fz[l]);
            let moment = Vec3::new(mx[l], my[l], mz[l]);
            self.add_to_sums(i, j, force, moment, [li[l], lj[l]]);
            if s.records {
                self.contacts.push(Contact {
                    i,
                    j,
                    pair,
                    force,
                    moment,
                    overlap: alpha[l],
                    lever: [li[l], lj[l]],
                });
            }
        }
    }

    /// Adds a contact's force `F` and torques `l n x F_t` to sphere i's sum
    /// and, when j is a free sphere of this block, `-F` and its torque to
    /// j's (the floor and walls are not in the block; a free j of a later
    /// block gets them in the drift, from `later`).
    #[inline(always)]
    fn add_to_sums(&mut self, i: u32, j: u32, force: Vec3, moment: Vec3, lever: [f64; 2]) {
        let ki = i.wrapping_sub(self.lo) as usize;
        self.add_to_sum(ki, force, moment * lever[0]);
        let kj = j.wrapping_sub(self.lo) as usize;
        if kj < self.sums.len() {
            self.add_to_sum(kj, -force, moment * lever[1]);
        } else if (j >= self.hi) & (j < self.n_free) {
            self.later.push(LaterContact {
                j,
                force_j: -force,
                torque_j: moment * lever[1],
            });
        }
    }
}

impl BlockOut<'_> {
    /// Adds to the sum of the block's `k`-th sphere (without the started
    /// bits where all are started: the branch is the block's, predicted).
    #[inline(always)]
    fn add_to_sum(&mut self, k: usize, force: Vec3, torque: Vec3) {
        if self.all_started {
            ContactSum::add_started(self.sums, k, force, torque);
        } else {
            ContactSum::add(self.sums, self.touched, k, force, torque);
        }
    }
}

impl<L> Shared<'_, L> {
    /// The velocity of partner j as i sees it: its sliding image's (through
    /// y, `+-gamma_dot L_y` more along x).
    #[inline(always)]
    fn velocity_j(&self, i: usize, j: usize) -> Vec3 {
        let b = self.bodies;
        let mut vj = *b.velocity(j);
        if self.domain.sliding.is_active() {
            let dy = b.position(j).y - b.position(i).y;
            let image_vx = self.domain.sliding.image_velocity_x(dy, self.half_y);
            if image_vx != 0.0 {
                vj.x += image_vx;
            }
        }
        vj
    }

    /// The [`PairState`]s of the contacts `w`, one per lane, gathered field
    /// by field (sphere pairs; with `MIXED`, floor contacts too, whose lanes
    /// hold sphere i twice and `d = 0`).
    #[inline(always)]
    fn lane_pairs<T: Lane, const MIXED: bool>(&self, w: &[Waiting]) -> LanePairs<T> {
        debug_assert!(MIXED || w.iter().all(|q| matches!(q.geometry, Geometry::Pair(_))));
        let b = self.bodies;
        let i = |l: usize| w[l].ids.0 as usize;
        // A floor lane (in a mixed group) reads sphere i as its partner.
        let j = |l: usize| match w[l].geometry {
            Geometry::Floor(_) if MIXED => w[l].ids.0 as usize,
            _ => w[l].ids.1 as usize,
        };
        // SAFETY: `Waiting`'s rule: a queued pair's i and j were checked
        // when the pair loop queued it.
        let si = |l: usize| unsafe { b.queued(i(l)) };
        let sj = |l: usize| unsafe { b.queued(j(l)) };
        const NO_IMAGE: Vec3 = Vec3::new(0.0, 0.0, 0.0);
        // j's velocity read in place unless a sliding image shifts it.
        let vj = if self.domain.sliding.is_active() {
            LaneVec3::from_fn(|l| self.velocity_j(i(l), j(l)))
        } else {
            LaneVec3::gather(|l| sj(l).1)
        };
        LanePairs {
            d: LaneVec3::gather(|l| match &w[l].geometry {
                Geometry::Pair(d) => d,
                Geometry::Floor(_) => &NO_IMAGE,
            }),
            radius: [T::from_fn(|l| si(l).0), T::from_fn(|l| sj(l).0)],
            velocity: [LaneVec3::gather(|l| si(l).1), vj],
            angular_velocity: [LaneVec3::gather(|l| si(l).2), LaneVec3::gather(|l| sj(l).2)],
        }
    }

    /// Kinematics and lever arms of the contacts `w` (`T::N`), one per
    /// lane, all in lanes: a group with floor contacts takes both the pair
    /// and the floor kinematics, each lane its own.
    #[inline(always)]
    fn lane_kinematics<T: Lane>(&self, w: &[Waiting]) -> (LaneKinematics<T>, [T; 2]) {
        let w = &w[..T::N];
        let floor = |l: usize| matches!(w[l].geometry, Geometry::Floor(_));
        if !(0..T::N).any(floor) {
            return sphere_kinematics_lanes(&self.lane_pairs::<T, false>(w), self.dt);
        }
        let p = self.lane_pairs::<T, true>(w);
        let (pair, [li, lj]) = sphere_kinematics_lanes(&p, self.dt);
        let alpha = T::from_fn(|l| match w[l].geometry {
            Geometry::Floor(alpha) => alpha,
            Geometry::Pair(_) => 0.0,
        });
        let (r, v, spin) = (p.radius[0], p.velocity[0], p.angular_velocity[0]);
        let (on_floor, lever) = floor_kinematics_lanes(alpha, r, v, spin, self.dt);
        let m = mask::<T>(floor);
        let kin = LaneKinematics::select(m, &on_floor, &pair);
        (kin, [m.blend(lever, li), m.blend(T::ZERO, lj)])
    }
}

/// The force pass of one block of free spheres. The loop over pairs only
/// tests distances and releases the histories of ended contacts; touching
/// pairs are queued ([`pair_contact`]) and their laws run in batches; the
/// floor contacts follow, in sphere order. Every sphere's sum takes its
/// contacts in the same order either way: its pairs as j (rows before its
/// own), its own row, then its floor.
/// `Y_PERIODIC`, `Z_PERIODIC`: whether the cell is periodic in y (the
/// minimum image then has a y step) and in z (not on a floor; implied by
/// `Y_PERIODIC`: [`WrappedImage::apply_for`]).
#[inline(always)]
fn block_forces<L: ContactLaw, const Y_PERIODIC: bool, const Z_PERIODIC: bool>(
    s: &Shared<L>,
    b: BlockSlices,
) -> ForceReport {
    let (lo, hi) = s.spheres_of(b.block);
    let contacts = b.contacts;
    contacts.clear();
    let later = b.later;
    later.clear();
    let touched = b.touched;
    *touched = Touched::default();
    let mut out = BlockOut {
        pool: b.pool,
        sums: &mut b.sums[..hi - lo],
        touched,
        lo: lo as u32,
        hi: hi as u32,
        n_free: s.bodies.n_dynamic as u32,
        floor_history: b.floor_history,
        floor_touched: b.floor_touched,
        contacts,
        later,
        all_started: false,
        max_pair_overlap: 0.0,
    };
    let mut queue = Queue {
        batch: [const { MaybeUninit::uninit() }; BATCH],
        queued: 0,
    };
    let mut pass = PairPass {
        s,
        out: &mut out,
        queue: &mut queue,
        image: s.domain.wrapped_image(),
        base: s.row_start[lo] as usize,
        collisions_begun: 0,
    };
    if pass.out.pool.in_use() * DENSE_BLOCK >= hi - lo {
        ContactSum::start_all(pass.out.sums, pass.out.touched);
        pass.out.all_started = true;
        pass.every_pair::<Y_PERIODIC, Z_PERIODIC>((lo, hi), b.slot, b.apart);
    } else {
        pass.rows::<Y_PERIODIC, Z_PERIODIC>((lo, hi), b.slot, b.apart);
    }
    let mut report = ForceReport {
        collisions_begun: pass.collisions_begun,
        ..ForceReport::default()
    };
    if let Some(z0) = s.floor_z {
        for i in lo..hi {
            let overlap = floor_contact(s, &mut out, &mut queue, i, i - lo, z0);
            report.max_floor_overlap = larger(report.max_floor_overlap, overlap);
        }
    }
    queue.flush(&mut out, s);
    report.max_pair_overlap = out.max_pair_overlap;
    report
}

/// A block whose contacts at the last evaluation number at least
/// `1 / DENSE_BLOCK` per sphere tests every pair in one loop
/// ([`PairPass::every_pair`]), not row by row: its rows are seldom known
/// apart, and a row's end is a mispredicted branch (the annulus, 4 listed
/// pairs and 1.5 contacts a sphere: 4-5 % of its step; BENCHMARKS.md,
/// session 31). Either loop gives the same bits.
const DENSE_BLOCK: usize = 4;

/// The pair loop of one block: what it writes, the cell's minimum image,
/// and where the block's pairs begin in the list (`base`).
struct PairPass<'p, 'o, 's, L> {
    s: &'p Shared<'s, L>,
    out: &'p mut BlockOut<'o>,
    queue: &'p mut Queue,
    image: WrappedImage,
    base: usize,
    collisions_begun: u64,
}

impl<L: ContactLaw> PairPass<'_, '_, '_, L> {
    /// Listed pair `k` (of the list), from sphere i at `pi` (radius `ri`)
    /// to j, with its slot: queued if it touches, its history released if
    /// it has one and does not. Returns `|d|^2 - (R_i + R_j)^2` [m^2].
    #[inline(always)]
    fn test<const Y_PERIODIC: bool, const Z_PERIODIC: bool>(
        &mut self,
        (i, pi, ri): (usize, Vec3, f64),
        (k, j): (usize, u32),
        slot: &mut u32,
    ) -> f64 {
        let bodies = self.s.bodies;
        let (pj, rj) = (*bodies.position(j as usize), bodies.radius(j as usize));
        let d = self.image.apply_for::<Y_PERIODIC, Z_PERIODIC>(pj - pi);
        let rsum = ri + rj;
        let dist2 = d.norm_squared();
        if (dist2 < rsum * rsum) | (*slot != NO_HISTORY) {
            let ids = (i as u32, j, k as u32);
            if touches(dist2, rsum) {
                self.collisions_begun += u64::from(*slot == NO_HISTORY);
                pair_contact(self.s, self.out, self.queue, slot, ids, d);
            } else {
                // The contact has ended: its history goes back to the pool.
                self.out.pool.release(*slot);
                *slot = NO_HISTORY;
            }
        }
        dist2 - rsum * rsum
    }

    /// Spheres `lo..hi`'s rows one by one (their pairs' history `slots`);
    /// a row known apart is skipped, and each row tested gets its new bound
    /// in `apart`.
    #[inline(always)]
    fn rows<const Y_PERIODIC: bool, const Z_PERIODIC: bool>(
        &mut self,
        (lo, hi): (usize, usize),
        slots: &mut [u32],
        apart: &mut [f32],
    ) {
        let s = self.s;
        for (i, apart) in (lo..hi).zip(apart) {
            // Skipped while the row is known apart: it was at its last test (so
            // no pair has a history), and closed by at most twice the bound's
            // growth since. (Tested unless provably apart: NaN is tested.)
            if *apart > s.reach {
                continue;
            }
            let sphere = (i, *s.bodies.position(i), s.bodies.radius(i));
            let (r0, r1) = (s.row_start[i] as usize, s.row_start[i + 1] as usize);
            let row = &mut slots[r0 - self.base..r1 - self.base];
            // Least `|d|^2 - (R_i + R_j)^2` of the row, negative if a pair
            // touches [m^2].
            let mut excess = f64::INFINITY;
            // Zipped, not indexed: no bounds check on the slots in the hot loop.
            for (m, (&j, slot)) in s.partner[r0..r1].iter().zip(row).enumerate() {
                let e = self.test::<Y_PERIODIC, Z_PERIODIC>(sphere, (r0 + m, j), slot);
                // Not `f64::min`: one `minsd` (a NaN state stops the run anyway).
                excess = if e < excess { e } else { excess };
            }
            *apart = apart_until(s.closure_bound, excess * s.inv_span - s.gap_margin);
        }
    }

    /// Every listed pair of spheres `lo..hi` (history `slots`) in one loop,
    /// each with its row's sphere from `owner`; every row is then to be
    /// tested (`apart` 0).
    #[inline(always)]
    fn every_pair<const Y_PERIODIC: bool, const Z_PERIODIC: bool>(
        &mut self,
        (lo, hi): (usize, usize),
        slots: &mut [u32],
        apart: &mut [f32],
    ) {
        let s = self.s;
        let (r0, r1) = (self.base, s.row_start[hi] as usize);
        let pairs = s.partner[r0..r1].iter().zip(&s.owner[r0..r1]);
        for (m, ((&j, &i), slot)) in pairs.zip(slots).enumerate() {
            let i = i as usize;
            let sphere = (i, *s.bodies.position(i), s.bodies.radius(i));
            self.test::<Y_PERIODIC, Z_PERIODIC>(sphere, (r0 + m, j), slot);
        }
        apart[..hi - lo].fill(0.0);
    }
}

/// `f64::max(m, x)` for a running maximum `m` that is not NaN (a NaN `x`
/// leaves it, as `max` does): one compare, not `max`'s NaN handling.
#[inline(always)]
fn larger(m: f64, x: f64) -> f64 {
    if x > m { x } else { m }
}

/// The [`NeighbourList::apart_until`] of a row whose nearest gap is at least
/// `gap` (less a margin for rounding, and for radii reset to within rounding
/// without a rebuild): `bound + gap / 2`, as f32 one step below the nearest
/// (always: a branch on the rounding's direction is mispredicted half the
/// time, which cost the dense annulus 16 %).
#[inline(always)]
fn apart_until(closure_bound: f64, gap: f64) -> f32 {
    ((closure_bound + 0.5 * gap) as f32).next_down()
}

/// A touching pair: its history slot taken if new, its kinematics queued
/// for the law.
#[inline(always)]
fn pair_contact<L: ContactLaw>(
    s: &Shared<L>,
    out: &mut BlockOut,
    queue: &mut Queue,
    slot: &mut u32,
    ids: (u32, u32, u32),
    d: Vec3,
) {
    if *slot == NO_HISTORY {
        *slot = out.pool.take();
    }
    let waiting = Waiting {
        geometry: Geometry::Pair(d),
        ids,
        history: HistoryAt::Pool(*slot),
    };
    queue.add(out, s, waiting);
}

/// Sphere i (the block's `k`-th) against the floor plane `z = z0`. Returns
/// the overlap (0 if none). Inlined (out of line, its call cost the dense
/// annulus ~25 instructions a sphere).
#[inline(always)]
fn floor_contact<L: ContactLaw>(
    s: &Shared<L>,
    out: &mut BlockOut,
    queue: &mut Queue,
    i: usize,
    k: usize,
    z0: f64,
) -> f64 {
    let b = s.bodies;
    let alpha = b.radius(i) - (b.position(i).z - z0);
    let (word, bit) = (k / 64, 1u64 << (k % 64));
    if alpha <= 0.0 {
        if out.floor_touched[word] & bit != 0 {
            out.floor_history[k] = ContactHistory::default();
            out.floor_touched[word] &= !bit;
        }
        return 0.0;
    }
    out.floor_touched[word] |= bit;
    let waiting = Waiting {
        geometry: Geometry::Floor(alpha),
        ids: (i as u32, FLOOR, 0),
        history: HistoryAt::Floor(k),
    };
    queue.add(out, s, waiting);
    alpha
}
