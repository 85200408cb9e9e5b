//! Stage timers of the step (rapier's `counters/`): a [`Timer`] per stage,
//! advanced by a [`Laps`] clock that reads the time once per stage boundary,
//! so the stages add up to the step and none is found by subtraction.

use std::time::{Duration, Instant};

/// Accumulated wall-clock time of one stage.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Timer {
    seconds: f64,
}

impl Timer {
    /// Seconds accumulated since the start or the last reset.
    pub fn seconds(&self) -> f64 {
        self.seconds
    }

    pub fn add(&mut self, d: Duration) {
        self.seconds += d.as_secs_f64();
    }
}

/// The stages of [`super::Simulation::step`] (LAMMPS prints them as Neigh / Pair / Modify).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepCounters {
    /// Neighbour-list rebuilds.
    pub neighbours: Timer,
    /// Pair and floor force pass, as the calling thread sees it: until it
    /// has done its share (which includes the drift of its own run of
    /// blocks, each right after its forces; `engine::step_region`).
    pub pairs: Timer,
    /// The rest of the step's region: impulse index, leapfrog drift of the
    /// other runs, wall motion and checks.
    pub integrate: Timer,
    /// Steps timed.
    pub steps: u64,
}

impl StepCounters {
    /// Seconds in all stages.
    pub fn total(&self) -> f64 {
        self.neighbours.seconds() + self.pairs.seconds() + self.integrate.seconds()
    }

    /// `(seconds, percent of the total)` of each stage: neighbours, pairs, integrate.
    pub fn shares(&self) -> [(f64, f64); 3] {
        let total = self.total().max(1e-300);
        [self.neighbours, self.pairs, self.integrate]
            .map(|t| (t.seconds(), 100.0 * t.seconds() / total))
    }

    pub fn reset(&mut self) {
        *self = Self::default();
    }
}

/// A clock for consecutive stages: each [`Laps::lap`] charges the time since
/// the previous boundary to one stage.
#[derive(Clone, Copy, Debug)]
pub struct Laps {
    last: Instant,
}

impl Laps {
    pub fn start() -> Self {
        Self {
            last: Instant::now(),
        }
    }

    /// Charges the time from the last boundary to `at` (not before it) to
    /// `stage`, and makes `at` the boundary.
    pub fn lap_at(&mut self, stage: &mut Timer, at: Instant) {
        let at = at.max(self.last);
        stage.add(at - self.last);
        self.last = at;
    }

    /// Charges the time since the last boundary to `stage`.
    pub fn lap(&mut self, stage: &mut Timer) {
        let now = Instant::now();
        stage.add(now - self.last);
        self.last = now;
    }
}
