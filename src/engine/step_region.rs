//! The force pass and the drift of one step in one team region (SPEC §4).
//!
//! Force block b reads only its own spheres, later ones (its rows hold
//! partners `j > i`) and the walls; it writes only its own outputs. Chunk
//! c's drift (the spheres of block c) needs the contacts of every block up
//! to c and writes only chunk c. Each thread owns a run of consecutive
//! blocks: it evaluates them in order and, as each ends (its data still in
//! cache), indexes the block's contacts with later blocks by the chunk of
//! their partner j, into its own row of lists. A run of every block (one
//! thread) then drifts the block's chunk at once, every block before it
//! having its forces. On more threads a run's chunks drift once every run
//! up to it is indexed, by the thread that takes the run's drift (its
//! owner, unless that one has not come yet). No barrier between the two
//! passes; the walls move once every block has its forces. A chunk's sums are completed from the
//! rows in run order, each in block order: the order of two separate
//! passes, so the bits depend neither on the thread count nor on which
//! thread ran what.

use std::marker::PhantomData;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

use super::boundary::Domain;
use super::contact::lanes::LaneWidth;
use super::contact::{ContactHistory, ContactLaw};
use super::forces::{
    BlockSlices, ForceReport, Shared, SphereState, cut_runs, one_block, prepare_force_pass,
};
use super::integrator::{
    ChunkSlices, DriftShared, IntegrationReport, StepContext, drift_chunk, index_block, move_walls,
};
use super::neighbours::{
    Contact, ContactSum, ForceBlock, HistoryPool, LaterContact, NeighbourList, Touched,
};
use super::particles::{Bodies, Vec3};
use super::team::{Team, wait_until};

/// What a step's region reads besides the spheres and the list.
pub struct StepInputs<'a> {
    /// The cell as the force pass sees it (before the sliding images move).
    pub force_domain: Domain,
    /// The drift's environment (the cell after the images moved).
    pub drift: StepContext<'a>,
    /// Lane width of the laws, and whether contact records are written.
    pub lanes_records: (LaneWidth, bool),
    /// Whether the drift measures each sphere's distance from
    /// `build_position` (its position at the last list build).
    pub measure_displacement: bool,
    pub build_position: &'a [Vec3],
}

/// What the region observed, and when the calling thread had done its
/// share of the force pass (for the phase timers).
pub struct StepOutcome {
    pub forces: ForceReport,
    pub motion: IntegrationReport,
    pub forces_done_at: Instant,
}

/// What a thread observed in a step's region, and when it had done its
/// share of the force pass.
type ThreadReport = (ForceReport, IntegrationReport, Instant);

/// What the step's region keeps from step to step, so that a step
/// allocates nothing once these have their sizes: the drift's scratch (a
/// row of lists per run, one list per block), the board, the runs' cuts and
/// the threads' reports. A clone starts empty (it is scratch).
#[derive(Default)]
pub struct RegionScratch {
    /// Run r's row at `r * blocks ..`: per chunk c, the `(block, index)`
    /// references of run r's contacts with a partner j in chunk c.
    incoming: Vec<Vec<[u32; 2]>>,
    board: Board,
    /// Work before each block, and where each thread's run begins.
    runs: [Vec<usize>; 2],
    /// Per thread index.
    outcome: Vec<Mutex<Option<ThreadReport>>>,
}

impl Clone for RegionScratch {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl std::fmt::Debug for RegionScratch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("RegionScratch")
    }
}

/// Evaluates every listed pair and floor contact (histories, records,
/// contact sums; [`super::forces`]) and advances every sphere one leapfrog
/// step ([`super::integrator`]), the walls too, in one region of `team`.
/// `floor` is the floor's height and its histories, one per free sphere.
pub fn forces_and_drift<L: ContactLaw>(
    law: &L,
    bodies: &mut Bodies,
    list: &mut NeighbourList,
    floor: Option<(f64, &mut [ContactHistory])>,
    scratch: &mut RegionScratch,
    inputs: &StepInputs,
    team: &Team,
) -> StepOutcome {
    let n_free = bodies.n_dynamic;
    prepare_force_pass(list, n_free, inputs.lanes_records.1);
    let RegionScratch {
        incoming,
        board,
        runs: [before, starts],
        outcome,
    } = scratch;
    let n_blocks = list.contact_blocks.len();
    incoming.resize_with(n_blocks * team.threads(), Vec::new);
    board.reset(n_blocks, team.threads());
    outcome.resize_with(team.threads(), || Mutex::new(None));
    // Empty (a step that panicked left its threads' reports).
    for slot in outcome.iter_mut() {
        *slot.get_mut().unwrap_or_else(|e| e.into_inner()) = None;
    }
    let (floor_z, floor_history) = match floor {
        Some((z, history)) => (Some(z), history),
        None => (None, &mut [][..]),
    };
    let block = list.block;
    let bounds = (block, list.closure_bound, list.pair_span);
    cut_runs(
        &list.row_start,
        (block, n_free),
        &list.pools,
        team.threads(),
        [before, starts],
    );
    let (parts, [partner, owner]) = ListParts::split(list, floor_history, incoming);
    let row_start = parts.row_start;
    let Bodies {
        position,
        velocity,
        angular_velocity,
        radius,
        inv_mass,
        inv_inertia,
        image,
        ..
    } = bodies;
    let arrays = Arrays::new([position, velocity, angular_velocity], image, n_free, parts);
    let spheres = SphereState::new(
        arrays.position,
        arrays.velocity,
        arrays.spin,
        radius,
        n_free,
    );
    let shared = Shared::new(
        law,
        spheres,
        &inputs.force_domain,
        (partner, owner, row_start),
        bounds,
        floor_z,
        inputs.drift.dt,
        inputs.lanes_records,
    );
    let drift = DriftShared {
        inv_mass,
        inv_inertia,
        later: &[],
        gravity_dt: inputs.drift.gravity * inputs.drift.dt,
        measure_displacement: inputs.measure_displacement,
        ctx: &inputs.drift,
        chunk: block,
        avx: inputs.lanes_records.0.avx(),
    };
    let region = Region {
        board,
        arrays,
        starts,
        shared,
        drift,
        build_position: inputs.build_position,
        outcome,
    };
    team.run(&|t| region.thread(t));
    region.outcome()
}

/// Who has taken which piece of the region, which blocks have their
/// forces and which runs are indexed.
#[derive(Default)]
struct Board {
    force_taken: Vec<AtomicBool>,
    force_done: Vec<AtomicBool>,
    /// Blocks `0..done_before` are known to have their forces (a lower
    /// bound, raised by [`Self::forces_done`]: no poll rescans them).
    done_before: AtomicUsize,
    /// A block's force pass panicked (the drift is then skipped; the team
    /// resumes the panic).
    poisoned: AtomicBool,
    /// Per run: taken by the thread that evaluates and indexes it in order
    /// (its owner, or a thread that finds it left).
    run_taken: Vec<AtomicBool>,
    /// Per run: every block has its forces and is indexed into the run's row.
    indexed: Vec<AtomicBool>,
    /// Per run.
    drift_taken: Vec<AtomicBool>,
    walls_taken: Vec<AtomicBool>,
}

impl Board {
    /// Every flag cleared, for `n_blocks` blocks and `threads` threads.
    fn reset(&mut self, n_blocks: usize, threads: usize) {
        let clear = |flags: &mut Vec<AtomicBool>, n: usize| {
            flags.resize_with(n, AtomicBool::default);
            flags.iter_mut().for_each(|f| *f.get_mut() = false);
        };
        clear(&mut self.force_taken, n_blocks);
        clear(&mut self.force_done, n_blocks);
        clear(&mut self.run_taken, threads);
        clear(&mut self.indexed, threads);
        clear(&mut self.drift_taken, threads);
        clear(&mut self.walls_taken, threads);
        *self.done_before.get_mut() = 0;
        *self.poisoned.get_mut() = false;
    }

    /// Whether this call took `flag` (first to it).
    fn take(flag: &AtomicBool) -> bool {
        !flag.swap(true, Ordering::AcqRel)
    }

    /// Whether blocks `0..end` all have their forces.
    fn forces_done(&self, end: usize) -> bool {
        let known = self.done_before.load(Ordering::Acquire);
        if known >= end {
            return true;
        }
        let missing = self.force_done[known..end]
            .iter()
            .position(|f| !f.load(Ordering::Acquire));
        let done_to = missing.map_or(end, |m| known + m);
        self.done_before.fetch_max(done_to, Ordering::AcqRel);
        done_to >= end
    }

    fn poisoned(&self) -> bool {
        self.poisoned.load(Ordering::Acquire)
    }
}

/// Sets a flag of the board when dropped, and the board poisoned if that
/// happens in a panic.
struct SetOnDrop<'a>(&'a Board, &'a AtomicBool);

impl Drop for SetOnDrop<'_> {
    fn drop(&mut self) {
        if std::thread::panicking() {
            self.0.poisoned.store(true, Ordering::Release);
        }
        self.1.store(true, Ordering::Release);
    }
}

/// One step's region: what its threads share.
struct Region<'a, L> {
    arrays: Arrays<'a>,
    board: &'a Board,
    /// Block indices where each thread's run begins (and the count last).
    starts: &'a [usize],
    shared: Shared<'a, L>,
    /// The drift's constants (`later` is set per chunk).
    drift: DriftShared<'a>,
    build_position: &'a [Vec3],
    /// Per thread index, what it observed.
    outcome: &'a [Mutex<Option<ThreadReport>>],
}

impl<L: ContactLaw> Region<'_, L> {
    /// Thread `t`'s share: its run of blocks (forces and index; alone, the
    /// drift too); blocks left at the ends of the others' runs; runs no
    /// thread has taken (a helper the host has not run); then the drift of
    /// its run and of runs whose drift no thread has taken; then the walls.
    fn thread(&self, t: usize) {
        let threads = self.starts.len() - 1;
        let others = move || (0..threads).rev().filter(move |&r| r != t);
        let mut forces = ForceReport::default();
        let mut motion = IntegrationReport::default();
        if Board::take(&self.board.run_taken[t]) {
            self.own_run(t, &mut forces, &mut motion);
        }
        for r in others() {
            for b in self.run(r).rev() {
                if !self.evaluate(b, &mut forces) {
                    break;
                }
            }
        }
        let forces_done_at = Instant::now();
        // In run order: a run's drift waits for the rows before it.
        for r in (0..threads).filter(|&r| r != t) {
            if Board::take(&self.board.run_taken[r]) {
                self.own_run(r, &mut forces, &mut motion);
            }
        }
        for r in std::iter::once(t).chain(others()) {
            self.drift_run(r, &mut motion);
        }
        for k in std::iter::once(t).chain(others()) {
            self.move_walls(k, threads, &mut motion);
        }
        let mut slot = self.outcome[t].lock().unwrap_or_else(|e| e.into_inner());
        *slot = Some((forces, motion, forces_done_at));
    }

    /// The blocks of thread `r`'s run.
    fn run(&self, r: usize) -> std::ops::Range<usize> {
        self.starts[r]..self.starts[r + 1]
    }

    /// Block b's force pass, unless another thread took it.
    fn evaluate(&self, b: usize, forces: &mut ForceReport) -> bool {
        if !Board::take(&self.board.force_taken[b]) {
            return false;
        }
        let _done = SetOnDrop(self.board, &self.board.force_done[b]);
        // SAFETY: block b was taken once, by this call.
        let slices = unsafe { self.arrays.block(b) };
        *forces = ForceReport::merge(*forces, one_block(&self.shared, slices));
        true
    }

    /// Run r's blocks in order, by the thread that took the run: each
    /// block's forces (or, if another thread took it, a wait for them),
    /// then its contacts with later chunks indexed into row r. A run of
    /// every block then drifts chunk b at once (blocks `0..=b` have their
    /// forces; its spheres are still in cache). Marks the run indexed at
    /// the end.
    fn own_run(&self, r: usize, forces: &mut ForceReport, motion: &mut IntegrationReport) {
        let _indexed = SetOnDrop(self.board, &self.board.indexed[r]);
        let run = self.run(r);
        // A run of every block drifts each chunk as its block ends.
        let alone = run.len() == self.arrays.n_blocks && Board::take(&self.board.drift_taken[r]);
        // SAFETY: row r is taken with run r, once, by this call.
        let row = unsafe { self.arrays.row(r, run.start) };
        row.iter_mut().for_each(Vec::clear);
        for b in run.clone() {
            if !self.evaluate(b, forces) {
                wait_until(|| self.board.force_done[b].load(Ordering::Acquire));
            }
            if self.board.poisoned() {
                return;
            }
            // SAFETY: block b has its forces; its later list is read only.
            let later = unsafe { self.arrays.later(b) };
            index_block(b, later, self.drift.chunk, run.start, row);
            if alone {
                let report = self.drift_chunk(b, std::iter::once(&row[b - run.start][..]));
                *motion = IntegrationReport::merge(*motion, report);
            }
        }
    }

    /// The drift of run r's chunks, once every run up to r is indexed,
    /// unless another thread took it.
    fn drift_run(&self, r: usize, motion: &mut IntegrationReport) {
        let indexed = |q: usize| self.board.indexed[q].load(Ordering::Acquire);
        wait_until(|| (0..=r).all(indexed) || self.board.poisoned());
        if self.board.poisoned() || !Board::take(&self.board.drift_taken[r]) {
            return;
        }
        for c in self.run(r) {
            // SAFETY: rows 0..=r are indexed: no longer written.
            let lists = (0..=r).map(|q| unsafe { self.arrays.incoming(q, c) });
            let report = self.drift_chunk(c, lists);
            *motion = IntegrationReport::merge(*motion, report);
        }
    }

    /// Chunk c's drift, with `from_partners` the references of the earlier
    /// blocks' contacts with its spheres, in contact order. The caller has
    /// taken the chunk, and every block up to c has its forces.
    fn drift_chunk<'p>(
        &self,
        c: usize,
        from_partners: impl IntoIterator<Item = &'p [[u32; 2]]>,
    ) -> IntegrationReport {
        // SAFETY: chunk c is the caller's, and no force pass of a block up
        // to c runs any more.
        let (spheres, later) = unsafe { self.arrays.chunk(c, self.build_position) };
        let shared = DriftShared {
            later,
            ..self.drift
        };
        drift_chunk(c, spheres, from_partners, &shared)
    }

    /// Piece k of `pieces` of the walls, unless another thread took it,
    /// once every block has its forces.
    fn move_walls(&self, k: usize, pieces: usize, motion: &mut IntegrationReport) {
        if !Board::take(&self.board.walls_taken[k]) {
            return;
        }
        let n_blocks = self.arrays.n_blocks;
        wait_until(|| self.board.forces_done(n_blocks));
        if self.board.poisoned.load(Ordering::Acquire) {
            return;
        }
        // SAFETY: piece k was taken once, by this call, and no force pass
        // reads the walls any more.
        let (ps, vs) = unsafe { self.arrays.walls(k, pieces) };
        let v2 = move_walls(ps, vs, self.drift.ctx.domain, self.drift.ctx.dt);
        motion.max_wall_speed = motion.max_wall_speed.max(v2);
    }

    /// The merged reports (speeds and distances from their squares).
    fn outcome(self) -> StepOutcome {
        let mut forces = ForceReport::default();
        let mut motion = IntegrationReport::default();
        let mut forces_done_at = None;
        for slot in self.outcome {
            let slot = slot.lock().unwrap_or_else(|e| e.into_inner()).take();
            if let Some((f, m, at)) = slot {
                forces = ForceReport::merge(forces, f);
                motion = IntegrationReport::merge(motion, m);
                forces_done_at = forces_done_at.or(Some(at));
            }
        }
        motion.max_speed = motion.max_speed.sqrt();
        motion.max_wall_speed = motion.max_wall_speed.sqrt();
        motion.max_displacement = motion.max_displacement.map(f64::sqrt);
        StepOutcome {
            forces,
            motion,
            forces_done_at: forces_done_at.unwrap_or_else(Instant::now),
        }
    }
}

/// The arrays a step's region writes, as raw parts: which thread may use
/// which part changes within the region (see the module doc). Each piece
/// is made into slices by the one thread that took it.
struct Arrays<'a> {
    /// Every sphere's (free ones, then walls): written by the drift and the
    /// walls' motion, read by the force pass.
    position: *mut Vec3,
    velocity: *mut Vec3,
    spin: *mut Vec3,
    image: *mut [i32; 3],
    n_all: usize,
    n_free: usize,
    /// Per listed pair.
    slot: *mut u32,
    /// Per free sphere.
    apart: *mut f32,
    sums: *mut ContactSum,
    floor_history: *mut ContactHistory,
    has_floor: bool,
    /// Per block.
    touched: *mut Touched,
    floor_touched: *mut Touched,
    pools: *mut HistoryPool,
    contacts: *mut Vec<Contact>,
    later: *mut Vec<LaterContact>,
    /// Per run and block (a row per run).
    incoming: *mut Vec<[u32; 2]>,
    n_incoming: usize,
    n_blocks: usize,
    row_start: &'a [u32],
    /// Free spheres per block.
    block: ForceBlock,
    _borrows: PhantomData<&'a mut ()>,
}

// SAFETY: the parts are used only through `block`, `chunks` and `walls`,
// whose callers hold the piece alone (the region's board).
unsafe impl Sync for Arrays<'_> {}

/// The list's per-pair, per-sphere and per-block arrays a region writes.
struct ListParts<'a> {
    slot: &'a mut [u32],
    apart: &'a mut [f32],
    sums: &'a mut [ContactSum],
    /// Per free sphere, or empty without a floor.
    floor_history: &'a mut [ContactHistory],
    touched: &'a mut [Touched],
    floor_touched: &'a mut [Touched],
    pools: &'a mut [HistoryPool],
    contacts: &'a mut [Vec<Contact>],
    later: &'a mut [Vec<LaterContact>],
    incoming: &'a mut [Vec<[u32; 2]>],
    row_start: &'a [u32],
    block: ForceBlock,
}

impl<'a> ListParts<'a> {
    /// `list`'s parts (with the floor's histories and the drift's scratch),
    /// and its pairs' partners and owners.
    fn split(
        list: &'a mut NeighbourList,
        floor_history: &'a mut [ContactHistory],
        incoming: &'a mut [Vec<[u32; 2]>],
    ) -> (Self, [&'a [u32]; 2]) {
        let block = list.block;
        let NeighbourList {
            partner,
            owner,
            slot,
            row_start,
            apart_until,
            pools,
            contact_blocks,
            later_contacts,
            contact_sums,
            contact_touched,
            floor_touched,
            ..
        } = list;
        let parts = Self {
            slot,
            apart: apart_until,
            sums: contact_sums,
            floor_history,
            touched: contact_touched,
            floor_touched,
            pools,
            contacts: contact_blocks,
            later: later_contacts,
            incoming,
            row_start,
            block,
        };
        (parts, [partner, owner])
    }
}

impl<'a> Arrays<'a> {
    /// The raw parts of the spheres' `[position, velocity, spin]` and
    /// images (`n_free` free ones first) and of the list's arrays, their
    /// lengths checked.
    fn new(
        [position, velocity, spin]: [&'a mut Vec<Vec3>; 3],
        image: &'a mut [[i32; 3]],
        n_free: usize,
        list: ListParts<'a>,
    ) -> Self {
        let n_all = position.len();
        let n_blocks = list.contacts.len();
        assert!(velocity.len() == n_all && spin.len() == n_all && image.len() == n_all);
        assert!(list.pools.len() == n_blocks && n_free.div_ceil(list.block.get()) == n_blocks);
        assert!(list.later.len() == n_blocks && list.touched.len() == n_blocks);
        assert!(list.floor_touched.len() == n_blocks);
        assert!(list.incoming.len().is_multiple_of(n_blocks.max(1)) && list.sums.len() == n_free);
        assert!(list.slot.len() == list.row_start[n_free] as usize && list.apart.len() == n_free);
        assert!(list.floor_history.is_empty() || list.floor_history.len() == n_free);
        Self {
            position: position.as_mut_ptr(),
            velocity: velocity.as_mut_ptr(),
            spin: spin.as_mut_ptr(),
            image: image.as_mut_ptr(),
            n_all,
            n_free,
            slot: list.slot.as_mut_ptr(),
            apart: list.apart.as_mut_ptr(),
            sums: list.sums.as_mut_ptr(),
            has_floor: !list.floor_history.is_empty(),
            floor_history: list.floor_history.as_mut_ptr(),
            touched: list.touched.as_mut_ptr(),
            floor_touched: list.floor_touched.as_mut_ptr(),
            pools: list.pools.as_mut_ptr(),
            contacts: list.contacts.as_mut_ptr(),
            later: list.later.as_mut_ptr(),
            n_incoming: list.incoming.len(),
            incoming: list.incoming.as_mut_ptr(),
            n_blocks,
            row_start: list.row_start,
            block: list.block,
            _borrows: PhantomData,
        }
    }

    /// Free spheres `lo..hi` of the blocks `blocks`.
    fn spheres(&self, blocks: std::ops::Range<usize>) -> (usize, usize) {
        self.block.spheres(blocks, self.n_free)
    }

    /// Block b's outputs.
    ///
    /// # Safety
    /// No other reference to block b's parts lives while these do.
    unsafe fn block(&self, b: usize) -> BlockSlices<'_> {
        assert!(b < self.n_blocks);
        let (lo, hi) = self.spheres(b..b + 1);
        let (r0, r1) = (self.row_start[lo] as usize, self.row_start[hi] as usize);
        let floor = if self.has_floor {
            (lo, hi - lo)
        } else {
            (0, 0)
        };
        // SAFETY: in bounds (checked when the parts were taken), and the
        // caller's alone.
        unsafe {
            BlockSlices {
                block: b,
                slot: std::slice::from_raw_parts_mut(self.slot.add(r0), r1 - r0),
                apart: std::slice::from_raw_parts_mut(self.apart.add(lo), hi - lo),
                sums: std::slice::from_raw_parts_mut(self.sums.add(lo), hi - lo),
                touched: &mut *self.touched.add(b),
                pool: &mut *self.pools.add(b),
                floor_history: std::slice::from_raw_parts_mut(
                    self.floor_history.add(floor.0),
                    floor.1,
                ),
                floor_touched: &mut *self.floor_touched.add(b),
                contacts: &mut *self.contacts.add(b),
                later: &mut *self.later.add(b),
            }
        }
    }

    /// The drift's parts of chunk c: its spheres' state and sums, and the
    /// later-contact lists of every block up to c.
    ///
    /// # Safety
    /// No other reference to the chunk's parts lives while these do, and
    /// no force pass of a block up to c runs any more.
    unsafe fn chunk<'s>(
        &'s self,
        c: usize,
        build_position: &'s [Vec3],
    ) -> (ChunkSlices<'s>, &'s [Vec<LaterContact>]) {
        assert!(c < self.n_blocks && build_position.len() >= self.n_free);
        let (lo, hi) = self.spheres(c..c + 1);
        // SAFETY: in bounds, and the caller's alone; the later lists of the
        // blocks up to c are no longer written.
        unsafe {
            let spheres = ChunkSlices {
                ps: std::slice::from_raw_parts_mut(self.position.add(lo), hi - lo),
                vs: std::slice::from_raw_parts_mut(self.velocity.add(lo), hi - lo),
                ws: std::slice::from_raw_parts_mut(self.spin.add(lo), hi - lo),
                ims: std::slice::from_raw_parts_mut(self.image.add(lo), hi - lo),
                p0s: &build_position[lo..hi],
                sums: std::slice::from_raw_parts_mut(self.sums.add(lo), hi - lo),
                touched: std::slice::from_raw_parts_mut(self.touched.add(c), 1),
            };
            let later = std::slice::from_raw_parts(self.later, c + 1);
            (spheres, later)
        }
    }

    /// Block b's contacts with a partner j in a later block.
    ///
    /// # Safety
    /// Block b's force pass has ended.
    unsafe fn later(&self, b: usize) -> &[LaterContact] {
        assert!(b < self.n_blocks);
        // SAFETY: in bounds, and no longer written.
        unsafe { &*self.later.add(b) }
    }

    /// Run r's row of the drift's scratch, its chunks `from..`.
    ///
    /// # Safety
    /// No other reference to it lives while this does.
    #[allow(clippy::mut_from_ref)] // the board hands each row out once
    unsafe fn row(&self, r: usize, from: usize) -> &mut [Vec<[u32; 2]>] {
        assert!(from <= self.n_blocks && (r + 1) * self.n_blocks <= self.n_incoming);
        // SAFETY: in bounds, and the caller's alone.
        unsafe {
            let row = self.incoming.add(r * self.n_blocks + from);
            std::slice::from_raw_parts_mut(row, self.n_blocks - from)
        }
    }

    /// Run r's references for chunk c.
    ///
    /// # Safety
    /// Row r is no longer written.
    unsafe fn incoming(&self, r: usize, c: usize) -> &[[u32; 2]] {
        assert!(c < self.n_blocks && (r + 1) * self.n_blocks <= self.n_incoming);
        // SAFETY: in bounds, and read only.
        unsafe { &*self.incoming.add(r * self.n_blocks + c) }
    }

    /// Piece k of `pieces` of the walls: positions (written) and velocities.
    ///
    /// # Safety
    /// No other reference to that piece lives while these do, and no force
    /// pass runs any more.
    #[allow(clippy::mut_from_ref)] // the board hands each piece out once
    unsafe fn walls(&self, k: usize, pieces: usize) -> (&mut [Vec3], &[Vec3]) {
        let n_walls = self.n_all - self.n_free;
        let per = n_walls.div_ceil(pieces.max(1)).max(1);
        let lo = self.n_free + (k * per).min(n_walls);
        let hi = self.n_free + ((k + 1) * per).min(n_walls);
        // SAFETY: in bounds, and the caller's alone.
        unsafe {
            (
                std::slice::from_raw_parts_mut(self.position.add(lo), hi - lo),
                std::slice::from_raw_parts(self.velocity.add(lo), hi - lo),
            )
        }
    }
}
