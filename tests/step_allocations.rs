//! A step allocates nothing once its scratch has its sizes (the force pass,
//! the drift and the region's board reuse their buffers), on 1 and 2
//! threads, with and without contact records, but for the amortised growth
//! of a buffer to a new high (a block's history pool or contact list).
//! Steps that rebuild the neighbour list may allocate and are not counted.

use granular::config::Scenario;
use granular::engine::Simulation;
use granular::scenarios::build;
use std::alloc::{GlobalAlloc, Layout, System};
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// The system allocator, counting the allocations made while `COUNTING`.
struct Counting;

static COUNTING: AtomicBool = AtomicBool::new(false);
static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

// SAFETY: forwards to the system allocator unchanged.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: the caller's contract is the system allocator's.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as `alloc`.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.load(Ordering::Relaxed) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: as `alloc`.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// A scenario file with a short packing.
fn packed(file: &str) -> Simulation {
    let overrides = [
        "packing.growth_steps=300".to_string(),
        "packing.relax_steps=300".to_string(),
    ];
    let s = Scenario::load(Path::new(file), &overrides).unwrap();
    build(&s).unwrap().simulation
}

/// Allocations in each of `steps` steps that do not rebuild the list
/// (after 50 steps that size the scratch), and how many steps those were.
fn allocations_per_step(sim: &mut Simulation, steps: usize, records: bool) -> (Vec<u64>, usize) {
    for _ in 0..50 {
        sim.step_with_records(records).unwrap();
    }
    let mut counts = Vec::new();
    for _ in 0..steps {
        let rebuilds = sim.neighbours.rebuilds;
        ALLOCATIONS.store(0, Ordering::Relaxed);
        COUNTING.store(true, Ordering::Relaxed);
        sim.step_with_records(records).unwrap();
        COUNTING.store(false, Ordering::Relaxed);
        if sim.neighbours.rebuilds == rebuilds {
            counts.push(ALLOCATIONS.load(Ordering::Relaxed));
        }
    }
    let n = counts.len();
    (counts, n)
}

#[test]
fn steps_without_a_rebuild_allocate_nothing() {
    for file in ["scenarios/annulus.toml", "scenarios/couette.toml"] {
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let mut sim = packed(file);
                for records in [false, true] {
                    let (counts, n) = allocations_per_step(&mut sim, 300, records);
                    assert!(n >= 100, "{file}: only {n} of 300 steps without a rebuild");
                    let total: u64 = counts.iter().sum();
                    // Growth to a new high (a pool's slots, a block's
                    // contacts) is amortised: a few steps in a hundred.
                    assert!(
                        total <= n as u64 / 10,
                        "{file}, {threads} threads, records {records}: {total} allocations in {n} steps"
                    );
                }
            });
        }
    }
}
