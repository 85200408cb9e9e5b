//! The same scenario and seed give bit-identical states on 1 and 2 threads, and twice.

use granular::config::Scenario;
use granular::engine::Simulation;
use granular::engine::contact::lanes::LaneWidth;
use granular::runner::Runner;
use granular::scenarios::build;
use granular::thread_tuner::{BLOCK_STEPS, TRIALS, ThreadTuner};
use std::path::Path;

/// The default Couette cell with `seed` and a short packing.
fn couette(seed: u64) -> Scenario {
    Scenario::load(
        Path::new("scenarios/couette.toml"),
        &[format!("seed={seed}"), "packing.growth_steps=500".into()],
    )
    .unwrap()
}

/// The gravity annulus with a short packing and `extra` overrides.
fn short_annulus(extra: &[String]) -> Scenario {
    let mut overrides = vec![
        "packing.growth_steps=300".to_string(),
        "packing.relax_steps=300".to_string(),
    ];
    overrides.extend_from_slice(extra);
    Scenario::load(Path::new("scenarios/annulus.toml"), &overrides).unwrap()
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

fn short_couette(seed: u64, threads: usize) -> Simulation {
    let s = couette(seed);
    pool(threads).install(|| {
        let mut sim = build(&s).unwrap().simulation;
        sim.run_for(0.1).unwrap();
        sim
    })
}

fn state_bits(sim: &Simulation) -> Vec<u64> {
    let b = &sim.bodies;
    b.position
        .iter()
        .chain(&b.velocity)
        .chain(&b.angular_velocity)
        .flat_map(|v| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>())
        .chain(sim.neighbours.histories().flat_map(|(_, _, h)| {
            [
                h.alpha_max.to_bits(),
                h.tangential.x.to_bits(),
                h.tangential.z.to_bits(),
                h.turning_point.to_bits(),
            ]
        }))
        .collect()
}

#[test]
fn one_and_two_threads_give_identical_states() {
    let one = short_couette(5, 1);
    let two = short_couette(5, 2);
    assert!(one.step > 4000);
    assert_eq!(
        state_bits(&one),
        state_bits(&two),
        "1-thread and 2-thread runs differ"
    );
}

#[test]
fn same_seed_twice_is_identical_and_seeds_differ() {
    let a = short_couette(9, 2);
    let b = short_couette(9, 2);
    assert_eq!(state_bits(&a), state_bits(&b), "same seed twice differs");
    let c = short_couette(10, 2);
    assert_ne!(
        state_bits(&a),
        state_bits(&c),
        "different seeds must give different packings"
    );
}

/// A run whose blocks of steps switch between 1 and 2 threads (the
/// default of `granular run`, [`ThreadTuner`]) ends in the state of a
/// 1-thread run, bit for bit.
#[test]
fn steps_switching_between_1_and_2_threads_give_the_1_thread_state() {
    let s = couette(7);
    let steps = (2 * TRIALS as u64 + 2) * BLOCK_STEPS;
    let one = pool(1).install(|| {
        let mut r = Runner::new(s.clone(), None).unwrap();
        r.run_steps(steps, |_| {}).unwrap();
        r
    });
    let switched = pool(2).install(|| {
        let mut r = Runner::new(s.clone(), None).unwrap();
        r.set_thread_tuner(ThreadTuner::new(2));
        let summary = r.run_steps(steps, |_| {}).unwrap();
        let how = summary.thread_choice.expect("the tuner reports its choice");
        assert!(
            how.contains("1 thread") && how.contains("2 threads"),
            "{how}"
        );
        r
    });
    assert_eq!(switched.sim.step, one.sim.step);
    assert_eq!(
        state_bits(&switched.sim),
        state_bits(&one.sim),
        "a run switching threads differs from the 1-thread run"
    );
}

/// The tuner times a block's steps alone: a frame that takes 0.3 s (here a
/// sleep in the frame callback; in a recorded run, logging) is not counted.
/// Frames every 481 steps fall in the 2-thread trial blocks of 250 steps
/// (steps 481, 962, 1443 in blocks 1, 3, 5), so counting them would add ~1.2 ms a step to that
/// median, where a step of this 1.8k cell takes tens of µs.
#[test]
fn the_thread_tuner_leaves_frames_out_of_a_block_time() {
    let s = couette(7);
    let steps = 2 * TRIALS as u64 * BLOCK_STEPS;
    let how = pool(2).install(|| {
        let mut r = Runner::new(s, None).unwrap();
        assert_eq!(r.cadence().0, 481, "frames every 481 steps");
        r.set_thread_tuner(ThreadTuner::new(2));
        let summary = r
            .run_steps(steps, |_| {
                std::thread::sleep(std::time::Duration::from_millis(300))
            })
            .unwrap();
        summary.thread_choice.expect("the tuner reports its choice")
    });
    // "chosen while running: 1 thread A us/step, 2 threads B us/step; ..."
    let us_per_step: Vec<f64> = how
        .split(" us/step")
        .filter_map(|part| part.rsplit(' ').next()?.parse().ok())
        .collect();
    assert_eq!(us_per_step.len(), 2, "{how}");
    for us in us_per_step {
        assert!(us < 600.0, "a block's time counts its frames: {how}");
    }
}

/// The dense annulus bed: its few force blocks hold uneven work (the bottom
/// ones most contacts), so on 2 and 3 threads they are handed out one by one
/// and taken from the ends of the runs; the state stays the 1-thread one.
#[test]
fn the_dense_annulus_gives_the_same_state_on_1_2_and_3_threads() {
    let s = short_annulus(&[]);
    let run = |threads: usize| {
        pool(threads).install(|| {
            let mut sim = build(&s).unwrap().simulation;
            sim.run_for(0.05).unwrap();
            assert!(sim.neighbours.contacts().count() > sim.n_dynamic());
            state_bits(&sim)
        })
    };
    let one = run(1);
    assert_eq!(one, run(2), "1-thread and 2-thread annulus runs differ");
    assert_eq!(one, run(3), "1-thread and 3-thread annulus runs differ");
}

/// Teams wider than the machine (4 and 5 threads on 2 cores): helpers join
/// a step's region late or not at all, and the others take their blocks,
/// drift their runs and move the walls (`engine::step_region`); the bits
/// stay the 1-thread ones, in the dense annulus and the dilute Couette cell.
#[test]
fn teams_wider_than_the_machine_give_the_1_thread_state() {
    use granular::engine::team::Team;
    for (s, warm_up) in [(short_annulus(&[]), 0.03), (couette(3), 0.05)] {
        let start = granular::engine::team::one_thread(|| {
            let mut sim = build(&s).unwrap().simulation;
            sim.run_for(warm_up).unwrap();
            sim
        });
        let run = |threads: usize| {
            let team = Team::new(threads);
            let mut sim = start.clone();
            for k in 0..400 {
                sim.step_on_team(&team, k % 50 == 0).unwrap();
            }
            state_bits(&sim)
        };
        let one = run(1);
        for threads in [2, 4, 5] {
            assert!(one == run(threads), "1 and {threads} threads differ");
        }
    }
}

/// Steps without contact records move the spheres as recorded steps do, to
/// the bit, on 1 and 2 threads, and the next recorded step writes the same
/// records; in between, reading them panics (no stale or empty records).
#[test]
fn steps_without_contact_records_give_the_same_state() {
    let s = short_annulus(&[]);
    let run = |threads: usize, records: bool| {
        pool(threads).install(|| {
            let mut sim = build(&s).unwrap().simulation;
            sim.run_for(0.04).unwrap();
            for _ in 0..200 {
                sim.step_with_records(records).unwrap();
            }
            let read = std::panic::AssertUnwindSafe(|| sim.neighbours.contacts().count());
            let unreadable = std::panic::catch_unwind(read).is_err();
            sim.step().unwrap();
            let contacts: Vec<_> = sim.neighbours.contacts().copied().collect();
            (state_bits(&sim), contacts, unreadable, sim.n_dynamic())
        })
    };
    let (bits, contacts, unreadable, free) = run(1, true);
    assert!(!unreadable, "records unreadable after recorded steps");
    assert!(contacts.len() > free, "{} contacts", contacts.len());
    for threads in [1, 2] {
        let without = run(threads, false);
        assert!(
            without.2,
            "{threads} threads: records read after steps without"
        );
        assert!(without.0 == bits, "{threads} threads: the states differ");
        assert!(
            without.1 == contacts,
            "{threads} threads: the records differ"
        );
    }
}

/// The contact laws in SSE2's two lanes, AVX's four and AVX-512's eight
/// give the same states, Walton–Braun and linear, in the dense annulus
/// (floor contacts in mixed groups, groups cut short at each block's end).
/// Where the CPU lacks AVX there is one width and nothing to compare.
#[test]
fn two_four_and_eight_lanes_give_the_same_state() {
    let wider: Vec<LaneWidth> = [4, 8]
        .into_iter()
        .filter_map(|n| LaneWidth::new(n).ok())
        .collect();
    if wider.is_empty() {
        eprintln!("no AVX on this CPU: only 2 lanes run");
        return;
    }
    for model in ["\"walton_braun\"", "\"linear\""] {
        let s = short_annulus(&[format!("contact.model={model}")]);
        let run = |lanes: LaneWidth| {
            pool(1).install(|| {
                let mut sim = build(&s).unwrap().simulation;
                sim.lane_width = lanes;
                sim.run_for(0.05).unwrap();
                assert!(sim.neighbours.contacts().count() > sim.n_dynamic());
                state_bits(&sim)
            })
        };
        let two = run(LaneWidth::TWO);
        for &lanes in &wider {
            assert_eq!(
                two,
                run(lanes),
                "{model}: 2 and {} lanes differ",
                lanes.lanes()
            );
        }
    }
}
