//! A persistent team of threads for the parallel phases of a step.
//!
//! A step has a few parallel phases of a few µs each in a small cell (force
//! pass, drift, walls). A rayon fork-join costs ~1.3 µs per phase on the
//! 2-vCPU benchmark machine (the idle worker has to notice the job and steal
//! it), which is why 2 threads gained little below a few thousand spheres.
//! Here the helpers of a [`Team`] spin on an epoch counter for a while after
//! each phase (then yield, then park), and a phase hands each thread its own
//! run of pieces first ([`Team::map`]): a phase costs ~0.1 µs to start and
//! end. A helper joins a phase only until the caller, done with its own
//! pieces and those left, closes it: the caller never waits for a helper
//! the host has not run. Rayon has no spin-then-park team with an owned
//! split of the work, hence this file.
//!
//! Which thread runs a piece never changes what the piece computes: the
//! caller fixes the pieces, and the results come back in piece order.

use std::any::Any;
use std::cell::{Cell, RefCell, UnsafeCell};
use std::marker::PhantomData;
use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex, OnceLock};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How long an idle helper spins on the epoch before it yields [µs]: a
/// step's serial part between two phases is a few µs.
const SPIN_US: u64 = 50;
/// How long it then yields before it parks [µs].
const YIELD_US: u64 = 2000;

/// [`Shared::phase`]'s flag of a closed phase.
const CLOSED: u64 = 1 << 31;

/// A job of one phase: called with a thread's index, on the caller's thread
/// and on each helper that joins in time (so a job must not need every index:
/// [`Team::map`] lets each thread claim the pieces left).
type Job<'a> = &'a (dyn Fn(usize) + Sync);

/// What the calling thread and its helpers share.
struct Shared {
    threads: usize,
    /// Bumped by the caller to start a phase (and to stop the helpers).
    epoch: AtomicU64,
    /// The current phase: its epoch (high 32 bits), [`CLOSED`] once the
    /// caller has done every piece left, and the helpers that joined it
    /// before (low bits). A helper that comes later skips the phase.
    phase: AtomicU64,
    /// Helpers that joined the current phase and are done with it.
    finished: AtomicUsize,
    /// The current phase's job: written by the caller before it bumps the
    /// epoch, read by helpers after they see the bump, cleared after every
    /// helper has finished.
    job: UnsafeCell<Option<Job<'static>>>,
    stop: AtomicBool,
    /// A helper's panic, resumed on the calling thread.
    panic: Mutex<Option<Box<dyn Any + Send>>>,
    /// Helpers parked on `wake`.
    parked: AtomicUsize,
    lock: Mutex<()>,
    wake: Condvar,
}

// SAFETY: `job` is written only by the calling thread while no helper reads
// it (before the epoch's release bump, after every helper's release of
// `finished`), and read by helpers only in between.
unsafe impl Sync for Shared {}

/// The calling thread plus `threads - 1` helper threads.
pub struct Team {
    shared: Arc<Shared>,
    helpers: Vec<JoinHandle<()>>,
    /// A phase is running (a job that starts another phase runs it inline).
    busy: Cell<bool>,
    /// Used from its creating thread only.
    _not_sync: PhantomData<Cell<()>>,
}

impl Team {
    /// A team of `threads` (at least 1; 1 runs every piece inline).
    pub fn new(threads: usize) -> Self {
        let threads = threads.max(1);
        let shared = Arc::new(Shared {
            threads,
            epoch: AtomicU64::new(0),
            phase: AtomicU64::new(0),
            finished: AtomicUsize::new(0),
            job: UnsafeCell::new(None),
            stop: AtomicBool::new(false),
            panic: Mutex::new(None),
            parked: AtomicUsize::new(0),
            lock: Mutex::new(()),
            wake: Condvar::new(),
        });
        let helpers = (1..threads)
            .map(|index| {
                let shared = Arc::clone(&shared);
                std::thread::Builder::new()
                    .name(format!("granular-team-{index}"))
                    .spawn(move || helper(&shared, index))
                    .expect("cannot start a team thread")
            })
            .collect();
        Self {
            shared,
            helpers,
            busy: Cell::new(false),
            _not_sync: PhantomData,
        }
    }

    /// Threads of the team, the calling one included.
    pub fn threads(&self) -> usize {
        self.shared.threads
    }

    /// Runs `job(t)` for every thread index `t` (the caller's is 0) and
    /// returns when all have returned; a panic in any is resumed here.
    pub fn run(&self, job: &(dyn Fn(usize) + Sync)) {
        let s = &*self.shared;
        if s.threads == 1 || self.busy.get() {
            (0..s.threads).for_each(job);
            return;
        }
        self.busy.set(true);
        // SAFETY: no helper reads `job` now (the last phase ended with every
        // helper's `finished`); the reference outlives the phase, which ends
        // below before this function returns, panics included.
        unsafe { *s.job.get() = Some(std::mem::transmute::<Job<'_>, Job<'static>>(job)) };
        s.finished.store(0, Ordering::Relaxed);
        let epoch = s.epoch.load(Ordering::Relaxed) + 1;
        s.phase.store((epoch & 0xffff_ffff) << 32, Ordering::SeqCst);
        s.epoch.store(epoch, Ordering::SeqCst);
        if s.parked.load(Ordering::SeqCst) > 0 {
            let _guard = s.lock.lock().unwrap_or_else(|e| e.into_inner());
            s.wake.notify_all();
        }
        let mine = catch_unwind(AssertUnwindSafe(|| job(0)));
        // Helpers not in by now skip the phase; wait for those that are.
        let joined = (s.phase.fetch_or(CLOSED, Ordering::SeqCst) & (CLOSED - 1)) as usize;
        wait_until(|| s.finished.load(Ordering::Acquire) == joined);
        // SAFETY: every helper has finished with the job.
        unsafe { *s.job.get() = None };
        self.busy.set(false);
        let theirs = s.panic.lock().unwrap_or_else(|e| e.into_inner()).take();
        if let Some(p) = theirs {
            resume_unwind(p);
        }
        if let Err(p) = mine {
            resume_unwind(p);
        }
    }

    /// `f` of each piece, in piece order. Thread `t` owns the `t`-th of
    /// `threads` runs of consecutive pieces, of about equal counts (see
    /// [`Team::map_runs`]).
    pub fn map<P: Send, R: Send>(&self, pieces: Vec<P>, f: impl Fn(P) -> R + Sync) -> Vec<R> {
        let (n, threads) = (pieces.len(), self.threads());
        self.map_runs(pieces, |t| t * n / threads, f)
    }

    /// `f` of each piece, in piece order. Thread `t` owns the pieces
    /// `run_start(t)..run_start(t + 1)` (`run_start` rising from 0 at
    /// `t = 0` to the piece count at `t = threads`) and does them first, in
    /// order; then it claims those left at the ends of the other runs, from
    /// the last run's last piece back, each run until a piece already taken
    /// (a helper the host has not run yet, or a slower one, leaves its
    /// pieces to the others; a thread done early takes the tail of a longer
    /// run). An owner takes its run from the front, so a taken piece met
    /// from the back ends what is left to claim there (with more thieves it
    /// may end it early: the owner does the rest).
    pub fn map_runs<P: Send, R: Send>(
        &self,
        pieces: Vec<P>,
        run_start: impl Fn(usize) -> usize + Sync,
        f: impl Fn(P) -> R + Sync,
    ) -> Vec<R> {
        if self.threads() == 1 || pieces.len() <= 1 {
            return pieces.into_iter().map(f).collect();
        }
        let (n, threads) = (pieces.len(), self.threads());
        let pieces: Vec<Mutex<Option<P>>> =
            pieces.into_iter().map(|p| Mutex::new(Some(p))).collect();
        let results: Vec<Mutex<Option<R>>> = (0..n).map(|_| Mutex::new(None)).collect();
        // A piece is claimed by taking it: a later taker finds `None`.
        let piece = |k: usize| {
            let p = pieces[k].lock().unwrap_or_else(|e| e.into_inner()).take();
            p.map(|p| {
                let r = f(p);
                *results[k].lock().unwrap_or_else(|e| e.into_inner()) = Some(r);
            })
        };
        let run = |t: usize| run_start(t).min(n)..run_start(t + 1).min(n);
        self.run(&|t| {
            run(t).for_each(|k| {
                piece(k);
            });
            for other in (0..threads).rev().filter(|&r| r != t) {
                for k in run(other).rev() {
                    if piece(k).is_none() {
                        break;
                    }
                }
            }
        });
        results
            .into_iter()
            .map(|r| {
                let r = r.into_inner().unwrap_or_else(|e| e.into_inner());
                r.expect("every piece ran")
            })
            .collect()
    }
}

impl Drop for Team {
    fn drop(&mut self) {
        let s = &*self.shared;
        s.stop.store(true, Ordering::SeqCst);
        s.epoch.fetch_add(1, Ordering::SeqCst);
        {
            let _guard = s.lock.lock().unwrap_or_else(|e| e.into_inner());
            s.wake.notify_all();
        }
        for h in self.helpers.drain(..) {
            let _ = h.join();
        }
    }
}

/// Where `threads` runs of consecutive pieces with about the same work each
/// begin, from `before[k]`, the work of the pieces before piece `k` (rising,
/// one more entry than pieces): piece indices rising from 0 to the piece
/// count, `threads + 1` of them; each cut is the piece boundary nearest its
/// even share, at least one piece after the previous cut. Written to
/// `starts` (cleared first: no allocation once it has the capacity).
pub fn even_runs(before: &[usize], threads: usize, starts: &mut Vec<usize>) {
    let n = before.len().saturating_sub(1);
    let total = before.last().copied().unwrap_or(0);
    starts.clear();
    starts.push(0);
    for k in 1..threads {
        let target = total * k / threads;
        let start = *starts.last().unwrap_or(&0);
        let past = (start + 1..n).find(|&c| before[c] >= target).unwrap_or(n);
        let cut = if past > start + 1 && target - before[past - 1] < before[past] - target {
            past - 1
        } else {
            past
        };
        starts.push(cut.min(n));
    }
    starts.push(n);
}

/// Spins, then yields, until `done()`.
pub(super) fn wait_until(done: impl Fn() -> bool) {
    if done() {
        return;
    }
    let start = Instant::now();
    let mut k = 0u32;
    while !done() {
        k = k.wrapping_add(1);
        if !k.is_multiple_of(64) || start.elapsed() < Duration::from_micros(SPIN_US) {
            std::hint::spin_loop();
        } else {
            std::thread::yield_now();
        }
    }
}

/// A helper's life: wait for the next epoch, run the job with `index`, report.
fn helper(s: &Shared, index: usize) {
    let mut seen = 0;
    loop {
        seen = next_epoch(s, seen);
        if s.stop.load(Ordering::Acquire) {
            return;
        }
        if !join_phase(s, seen) {
            continue;
        }
        // SAFETY: the caller wrote the job before the epoch we have seen,
        // and, as we joined before it closed the phase, clears it only after
        // our `finished` below.
        let job = unsafe { *s.job.get() };
        if let Some(job) = job
            && let Err(p) = catch_unwind(AssertUnwindSafe(|| job(index)))
        {
            *s.panic.lock().unwrap_or_else(|e| e.into_inner()) = Some(p);
        }
        s.finished.fetch_add(1, Ordering::Release);
    }
}

/// Joins the phase of `epoch` unless the caller has closed it (or started
/// a later one).
fn join_phase(s: &Shared, epoch: u64) -> bool {
    let mut now = s.phase.load(Ordering::SeqCst);
    loop {
        if now >> 32 != epoch & 0xffff_ffff || now & CLOSED != 0 {
            return false;
        }
        match s
            .phase
            .compare_exchange_weak(now, now + 1, Ordering::SeqCst, Ordering::SeqCst)
        {
            Ok(_) => return true,
            Err(v) => now = v,
        }
    }
}

/// Waits for an epoch after `seen` (spin, yield, then park) and returns it.
fn next_epoch(s: &Shared, seen: u64) -> u64 {
    let start = Instant::now();
    let mut k = 0u32;
    loop {
        let e = s.epoch.load(Ordering::Acquire);
        if e != seen {
            return e;
        }
        k = k.wrapping_add(1);
        if !k.is_multiple_of(64) {
            std::hint::spin_loop();
            continue;
        }
        let idle = start.elapsed();
        if idle < Duration::from_micros(SPIN_US) {
            std::hint::spin_loop();
        } else if idle < Duration::from_micros(YIELD_US) {
            std::thread::yield_now();
        } else {
            let guard = s.lock.lock().unwrap_or_else(|e| e.into_inner());
            s.parked.fetch_add(1, Ordering::SeqCst);
            let mut guard = guard;
            while s.epoch.load(Ordering::SeqCst) == seen {
                guard = s.wake.wait(guard).unwrap_or_else(|e| e.into_inner());
            }
            s.parked.fetch_sub(1, Ordering::SeqCst);
        }
    }
}

/// A cache line of its own.
#[repr(align(64))]
struct Line(AtomicU64);

/// The median over `batches` of the mean time [ns] for a cache line to go
/// from one spinning thread to another and back (`round_trips` bounces a
/// batch): the least a team phase's start and end cost. `None` on one core.
/// Waits first for idle helpers to park, so that no third thread spins.
/// On the shared 2-vCPU benchmark host it is ~110 ns or ~480 ns, as the host
/// places the two vCPUs, and changes within seconds; 2 threads step the
/// 706-sphere annulus 1.46-1.50x or 0.82-0.89x as fast as one accordingly
/// (BENCHMARKS.md, session 23).
pub fn cache_line_round_trip_ns(round_trips: u64, batches: usize) -> Option<f64> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    if cores < 2 || round_trips == 0 || batches == 0 {
        return None;
    }
    std::thread::sleep(Duration::from_micros(SPIN_US + YIELD_US + 1000));
    let line = Line(AtomicU64::new(0));
    let mut means: Vec<f64> = std::thread::scope(|scope| {
        // The other thread turns each odd value into the next even one.
        scope.spawn(|| {
            for k in 0..round_trips * batches as u64 {
                while line.0.load(Ordering::Acquire) != 2 * k + 1 {
                    std::hint::spin_loop();
                }
                line.0.store(2 * k + 2, Ordering::Release);
            }
        });
        (0..batches as u64)
            .map(|b| {
                let start = Instant::now();
                for k in b * round_trips..(b + 1) * round_trips {
                    line.0.store(2 * k + 1, Ordering::Release);
                    while line.0.load(Ordering::Acquire) != 2 * k + 2 {
                        std::hint::spin_loop();
                    }
                }
                start.elapsed().as_secs_f64() * 1e9 / round_trips as f64
            })
            .collect()
    });
    means.sort_by(f64::total_cmp);
    Some(means[means.len() / 2])
}

thread_local! {
    static TEAM: RefCell<Option<Team>> = const { RefCell::new(None) };
    /// This thread's team of one (no helpers), for [`one_thread`].
    static SOLO: Team = Team::new(1);
    /// Whether [`with_team`] gives the team of one ([`one_thread`]).
    static ALONE: Cell<bool> = const { Cell::new(false) };
}

/// Runs `f` with this thread's team for the current rayon pool's width
/// (at most the machine's cores), made on first use; inside
/// [`one_thread`], the team of one.
pub fn with_team<R>(f: impl FnOnce(&Team) -> R) -> R {
    static CORES: OnceLock<usize> = OnceLock::new();
    if ALONE.get() {
        return SOLO.with(f);
    }
    let cores = *CORES.get_or_init(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let threads = rayon::current_num_threads().min(cores).max(1);
    TEAM.with(|cell| {
        let fits = cell
            .borrow()
            .as_ref()
            .is_some_and(|t| t.threads() == threads);
        if !fits {
            // A busy team (a phase that asks for the team again) is kept.
            if let Ok(mut slot) = cell.try_borrow_mut() {
                *slot = Some(Team::new(threads));
            }
        }
        match cell.borrow().as_ref() {
            Some(team) => f(team),
            None => f(&Team::new(1)),
        }
    })
}

/// Runs `f` on this thread alone: every [`with_team`] inside it gets the
/// team of one, and this thread's wider team (if any) stays parked. Unlike
/// a 1-thread rayon pool's `install`, no other thread waits (or spins) for it.
pub fn one_thread<R>(f: impl FnOnce() -> R) -> R {
    struct Restore(bool);
    impl Drop for Restore {
        fn drop(&mut self) {
            ALONE.set(self.0);
        }
    }
    let _restore = Restore(ALONE.replace(true));
    f()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A round trip takes time, and less than a scheduler's time slice
    /// (two threads spinning on two cores; one core gives `None`).
    #[test]
    fn a_cache_line_round_trip_is_measured_between_two_threads() {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        match cache_line_round_trip_ns(2000, 5) {
            Some(ns) => {
                assert!(cores >= 2);
                assert!(ns.is_finite() && ns > 1.0 && ns < 1e6, "{ns} ns");
            }
            None => assert_eq!(cores, 1),
        }
        assert_eq!(cache_line_round_trip_ns(0, 5), None);
    }

    #[test]
    fn every_piece_runs_once_and_results_keep_piece_order() {
        for threads in [1, 2, 3] {
            let team = Team::new(threads);
            for n in [0, 1, 2, 5, 17] {
                let out = team.map((0..n).collect(), |k: usize| k * k);
                assert_eq!(out, (0..n).map(|k| k * k).collect::<Vec<_>>());
            }
        }
    }

    /// Uneven runs: every piece once, in order; a thread done with its own
    /// short run takes the tail of the long one.
    #[test]
    fn a_thread_done_early_takes_the_tail_of_a_longer_run() {
        let team = Team::new(2);
        let starts = [0, 1, 5];
        let out = team.map_runs((0..5).collect(), |t| starts[t], |k: usize| k + 10);
        assert_eq!(out, vec![10, 11, 12, 13, 14]);
        let caller = std::thread::current().id();
        let shared_tail = (0..20).any(|_| {
            let ran = team.map_runs(
                (0..5).collect(),
                |t| starts[t],
                |k: usize| {
                    if k > 0 {
                        std::thread::sleep(Duration::from_millis(2));
                    }
                    std::thread::current().id()
                },
            );
            // The helper began its run (piece 1); the caller, done with
            // piece 0 at once, claimed the last.
            ran[1] != caller && ran[4] == caller
        });
        assert!(shared_tail || std::thread::available_parallelism().map_or(1, |n| n.get()) < 2);
    }

    /// Cuts at the boundary nearest each even share, one piece on at least.
    #[test]
    fn even_runs_cut_at_the_nearest_boundary_of_each_share() {
        let even_runs = |before: &[usize], threads| {
            let mut starts = vec![7; 9];
            even_runs(before, threads, &mut starts);
            starts
        };
        // The annulus 706 force blocks: 3257, 2498, 2137, 767.
        let before = [0, 3257, 5755, 7892, 8659];
        assert_eq!(even_runs(&before, 2), vec![0, 1, 4]);
        assert_eq!(even_runs(&before, 3), vec![0, 1, 2, 4]);
        assert_eq!(even_runs(&[0, 10, 20, 30, 40], 2), vec![0, 2, 4]);
        // More threads than pieces: empty runs at the end.
        assert_eq!(even_runs(&[0, 5], 3), vec![0, 1, 1, 1]);
        assert_eq!(even_runs(&[0], 2), vec![0, 0, 0]);
    }

    #[test]
    fn each_index_runs_at_most_once_per_phase_and_the_callers_always() {
        let team = Team::new(3);
        let mut joined = 0;
        for _ in 0..1000 {
            let hits: Vec<AtomicUsize> = (0..3).map(|_| AtomicUsize::new(0)).collect();
            team.run(&|t| {
                hits[t].fetch_add(1, Ordering::Relaxed);
                std::thread::sleep(Duration::from_micros(20));
            });
            let hits: Vec<usize> = hits.iter().map(|h| h.load(Ordering::Relaxed)).collect();
            assert_eq!(hits[0], 1);
            assert!(hits.iter().all(|&h| h <= 1), "{hits:?}");
            joined += hits[1] + hits[2];
        }
        // The helpers spin between phases: they join (most, on an idle machine).
        assert!(joined > 0, "helpers joined {joined} of 2000 phases");
    }

    #[test]
    fn a_helpers_panic_reaches_the_caller_and_the_team_goes_on() {
        let team = Team::new(2);
        // A helper joins a phase unless it comes after the caller's part.
        let failed = (0..100).any(|_| {
            let r = catch_unwind(AssertUnwindSafe(|| {
                team.run(&|t| {
                    if t == 0 {
                        std::thread::sleep(Duration::from_millis(1));
                    }
                    assert_ne!(t, 1, "helper fails");
                });
            }));
            r.is_err()
        });
        assert!(failed);
        assert_eq!(team.map(vec![1, 2], |x| x + 1), vec![2, 3]);
    }

    #[test]
    fn a_parked_helper_wakes_for_the_next_phase() {
        let team = Team::new(2);
        team.run(&|_| {});
        std::thread::sleep(Duration::from_micros(2 * YIELD_US + 2000));
        assert_eq!(team.map(vec![3, 4], |x| 2 * x), vec![6, 8]);
    }

    /// Inside `one_thread` every `with_team` (nested too) is the team of
    /// one, on the calling thread; after it, the pool's width again.
    #[test]
    fn one_thread_gives_the_team_of_one_then_the_pool_width() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        pool.install(|| {
            let wide = with_team(|t| t.threads());
            assert_eq!(wide, 2.min(cores));
            let caller = std::thread::current().id();
            let inside = one_thread(|| {
                let ids = with_team(|t| t.map(vec![0, 1, 2], |_| std::thread::current().id()));
                assert!(
                    ids.iter().all(|&id| id == caller),
                    "a piece left the thread"
                );
                (
                    with_team(|t| t.threads()),
                    one_thread(|| with_team(|t| t.threads())),
                )
            });
            assert_eq!(inside, (1, 1));
            assert_eq!(with_team(|t| t.threads()), wide);
        });
    }
}
