//! The thread count of a run chosen while it runs (issue 14): blocks of
//! steps go alternately to one thread and to the all-cores team until
//! each has [`TRIALS`] timings, then the pool with the lower median time
//! per step ([`ALL_CORES_BELOW`]) takes every block until the next round of trials
//! (the machine's load changes): [`FIRST_RETRIAL_AFTER_S`] of wall time
//! later, the wait doubling each round up to [`RETRIAL_AFTER_S`]. On the
//! shared 2-vCPU host the second core's speed comes and goes for seconds at a
//! time, so one round at a run's start (0.14 s in the annulus) could keep a
//! 10 s run on the width that lost only then (session 17: the dense annulus
//! timed 2 threads 143 us/step against 91 in its first round, where 2 threads
//! step 1.4x faster most of the time).
//! A block's time is its steps' alone: frames and checkpoints are left out.
//! The default cell records a frame every 481 steps, which fell in every
//! all-cores trial block of 250 (steps 481, 962, 1443 in blocks 1, 3, 5)
//! and made all cores time ~30 % slower than they stepped, so the cell ran
//! on one thread where `--threads 2` was ~1.25x faster (session 16).
//! A step's results do not depend on the thread count (fixed blocks, sums
//! in a fixed order), so switching pools keeps every bit.

use std::time::Instant;

/// Steps per block handed to one pool.
pub const BLOCK_STEPS: u64 = 250;
/// Timed blocks per pool in a round of trials.
pub const TRIALS: usize = 3;
/// Wall-clock seconds between the first round of trials and the second.
pub const FIRST_RETRIAL_AFTER_S: f64 = 1.0;
/// Most wall-clock seconds between rounds of trials.
pub const RETRIAL_AFTER_S: f64 = 10.0;
/// All cores are chosen only if their median time per step is below this
/// fraction of one thread's: a near tie goes to one thread, which uses
/// half the CPU (and the machine's noise is a few %).
pub const ALL_CORES_BELOW: f64 = 0.95;

/// Which of two widths runs the next block, from the blocks timed so far
/// (no pools, no clock: the decision alone).
#[derive(Clone, Debug)]
pub struct TrialRounds {
    /// Seconds per step of this round's trial blocks, per width.
    samples: [Vec<f64>; 2],
    /// The width chosen by the last complete round (0 or 1).
    chosen: usize,
    /// Whether a round of trials is going on.
    trying: bool,
    /// Wall time [s] at which the next round starts.
    next_round_s: f64,
    /// Seconds from the end of the next complete round to the one after.
    interval_s: f64,
    /// Median seconds per step of each width in the last complete round.
    pub last_medians: Option<[f64; 2]>,
}

impl Default for TrialRounds {
    fn default() -> Self {
        Self {
            samples: [Vec::new(), Vec::new()],
            chosen: 1,
            trying: true,
            next_round_s: 0.0,
            interval_s: FIRST_RETRIAL_AFTER_S,
            last_medians: None,
        }
    }
}

impl TrialRounds {
    /// The width (0 or 1) of the next block at wall time `now_s`.
    pub fn next(&mut self, now_s: f64) -> usize {
        if !self.trying && now_s >= self.next_round_s {
            self.trying = true;
            self.samples = [Vec::new(), Vec::new()];
        }
        if !self.trying {
            return self.chosen;
        }
        // Alternate: the width with fewer timings, one thread first on a tie.
        usize::from(self.samples[1].len() < self.samples[0].len())
    }

    /// Records that width `k` took `seconds_per_step` for a block ending at `now_s`.
    pub fn record(&mut self, k: usize, seconds_per_step: f64, now_s: f64) {
        if !self.trying {
            return;
        }
        self.samples[k].push(seconds_per_step);
        if self.samples.iter().all(|s| s.len() >= TRIALS) {
            let medians = [median(&self.samples[0]), median(&self.samples[1])];
            self.chosen = usize::from(medians[1] < ALL_CORES_BELOW * medians[0]);
            self.last_medians = Some(medians);
            self.trying = false;
            self.next_round_s = now_s + self.interval_s;
            self.interval_s = (2.0 * self.interval_s).min(RETRIAL_AFTER_S);
        }
    }
}

fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    }
}

/// The choice between one thread and the all-cores pool the run is in.
pub struct ThreadTuner {
    /// Threads of the pool the run is in.
    cores: usize,
    rounds: TrialRounds,
    start: Instant,
    /// Steps run on one thread and on all cores.
    steps_on: [u64; 2],
}

impl ThreadTuner {
    /// A tuner for a run inside a pool of `cores` threads (`cores` >= 2).
    /// Both widths run on the calling thread: the all-cores blocks with its
    /// team, the 1-thread blocks with the team of one
    /// ([`crate::engine::team::one_thread`]). A block sent to another pool
    /// left this pool's thread waiting beside it (rayon's cross-pool
    /// `install`): as a second all-cores pool it timed ~1.6x slower than
    /// `--threads 2`; as a 1-thread pool it spun on the second core, and a
    /// recorded default run that chose one thread took 1.1-1.2x the wall
    /// time of `--threads 1` (session 16).
    pub fn new(cores: usize) -> Self {
        Self {
            cores,
            rounds: TrialRounds::default(),
            start: Instant::now(),
            steps_on: [0, 0],
        }
    }

    /// Runs `block` (`steps` steps) on one thread or on all cores, as the
    /// rounds choose. The block returns its result and the seconds its
    /// steps took, leaving out frames and checkpoints: that is its time.
    pub fn run_block<R>(&mut self, steps: u64, block: impl FnOnce() -> (R, f64)) -> R {
        let k = self.rounds.next(self.start.elapsed().as_secs_f64());
        let (result, seconds) = if k == 0 {
            crate::engine::team::one_thread(block)
        } else {
            block()
        };
        let now = self.start.elapsed().as_secs_f64();
        self.rounds.record(k, seconds / steps.max(1) as f64, now);
        self.steps_on[k] += steps;
        result
    }

    /// The threads that ran most of the steps.
    pub fn threads(&self) -> usize {
        if self.steps_on[1] > self.steps_on[0] {
            self.cores
        } else {
            1
        }
    }

    /// What was chosen and why, for the run summary.
    pub fn describe(&self) -> String {
        let (total, n) = (self.steps_on.iter().sum::<u64>().max(1), self.cores);
        let share = 100.0 * self.steps_on[1] as f64 / total as f64;
        let timed = match self.rounds.last_medians {
            Some([a, b]) => format!(
                "1 thread {:.1} us/step, {n} threads {:.1} us/step",
                a * 1e6,
                b * 1e6
            ),
            None => "no round of trials finished".into(),
        };
        format!("chosen while running: {timed}; {share:.0} % of steps on {n} threads")
    }
}

#[cfg(test)]
mod tests {
    use super::{FIRST_RETRIAL_AFTER_S, RETRIAL_AFTER_S, TRIALS, TrialRounds};

    /// Trials alternate 1, N, 1, N, ...; the faster median wins until the
    /// next round, which starts FIRST_RETRIAL_AFTER_S later and can change the choice.
    #[test]
    fn rounds_alternate_then_keep_the_faster_until_the_next_round() {
        let mut r = TrialRounds::default();
        let mut order = Vec::new();
        // Width 1 (all cores) is faster: 30 us against 40 us, with one outlier.
        for b in 0..2 * TRIALS {
            let k = r.next(b as f64);
            order.push(k);
            let t = if k == 0 {
                40e-6
            } else if b == 1 {
                90e-6
            } else {
                30e-6
            };
            r.record(k, t, b as f64);
        }
        assert_eq!(order, vec![0, 1, 0, 1, 0, 1]);
        assert_eq!(r.last_medians, Some([40e-6, 30e-6]));
        let t_end = (2 * TRIALS - 1) as f64;
        assert_eq!(r.next(t_end + 0.5 * FIRST_RETRIAL_AFTER_S), 1);
        assert_eq!(r.next(t_end + FIRST_RETRIAL_AFTER_S - 0.01), 1);
        // A new round: now one thread is faster (the other core got busy).
        let start = t_end + FIRST_RETRIAL_AFTER_S;
        for b in 0..2 * TRIALS {
            let now = start + b as f64;
            let k = r.next(now);
            r.record(k, if k == 0 { 40e-6 } else { 70e-6 }, now);
        }
        assert_eq!(r.last_medians, Some([40e-6, 70e-6]));
        assert_eq!(r.next(start + 2.0 * TRIALS as f64), 0);
    }

    /// The wait between rounds doubles from FIRST_RETRIAL_AFTER_S up to
    /// RETRIAL_AFTER_S, then stays.
    #[test]
    fn the_wait_between_rounds_doubles_up_to_its_most() {
        let mut r = TrialRounds::default();
        let mut now = 0.0;
        let mut waits = Vec::new();
        for _ in 0..7 {
            for _ in 0..2 * TRIALS {
                let k = r.next(now);
                r.record(k, 1.0, now);
            }
            let end = now;
            // The first time the next block is a trial again.
            now = (1..10_000)
                .map(|m| end + 0.01 * m as f64)
                .find(|&t| {
                    let mut probe = r.clone();
                    probe.next(t);
                    probe.trying
                })
                .unwrap();
            waits.push(((now - end) * 100.0).round() / 100.0);
        }
        let first = FIRST_RETRIAL_AFTER_S;
        let most = RETRIAL_AFTER_S;
        let expected: Vec<f64> = (0..7).map(|k| (first * 2f64.powi(k)).min(most)).collect();
        assert_eq!(waits, expected);
    }

    /// All cores 4 % faster is a tie: one thread; 6 % faster: all cores.
    #[test]
    fn a_near_tie_goes_to_one_thread() {
        for (all_cores, chosen) in [(0.96, 0), (0.94, 1)] {
            let mut r = TrialRounds::default();
            for b in 0..2 * TRIALS {
                let k = r.next(b as f64);
                r.record(k, if k == 0 { 1.0 } else { all_cores }, b as f64);
            }
            // Before the next round (FIRST_RETRIAL_AFTER_S after the last block).
            assert_eq!(
                r.next((2 * TRIALS) as f64 - 0.5),
                chosen,
                "all cores at {all_cores}"
            );
        }
    }
}
