//! Long-term averages that start at the steady state (`run.average_from =
//! "steady"`): the run's own series (kinetic energy, wall slips, wall shear
//! stresses) are kept per frame and checked with MSER-5
//! ([`crate::analysis::steady_state`]) every [`CHECK_INTERVAL`]; the
//! averaging observers are snapshotted every [`SNAPSHOT_INTERVAL`], so that
//! the averages from the detected time `t_ss` are `(sums now - sums at the
//! first snapshot at or after t_ss) / (frames since)`.

use super::observer::FrameReport;
use super::observers::AnyObserver;
use crate::analysis::steady_state::{SteadyOptions, detect};
use std::borrow::Cow;

/// Simulated time between snapshots of the long-term sums [s]: the
/// resolution of the averaging start.
pub const SNAPSHOT_INTERVAL: f64 = 0.5;

/// Simulated time between steady-state checks during the run [s].
pub const CHECK_INTERVAL: f64 = 1.0;

/// A detected steady state.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Detected {
    /// MSER-5 truncation time: the latest over the series [s].
    pub time: f64,
    /// The series that set it.
    pub set_by: String,
    /// Start of the averages: the first snapshot at or after `time` [s].
    pub average_from: f64,
}

/// Series, snapshots and the latest detection.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct SteadyTracker {
    names: Vec<String>,
    times: Vec<f64>,
    values: Vec<Vec<f64>>,
    /// (time, the averaging observers with the sums of the frames before it).
    snapshots: Vec<(f64, Vec<Option<AnyObserver>>)>,
    next_snapshot: f64,
    next_check: f64,
    pub detected: Option<Detected>,
    /// Per series at the last check: (name, truncation time if reached).
    pub per_series: Vec<(String, Option<f64>)>,
}

/// The detection series of a frame: kinetic energy, then (with two walls)
/// the slips and the wall shear stresses.
fn frame_series(frame: &FrameReport, slip: bool) -> Vec<(String, f64)> {
    let mut v = vec![("kinetic energy".to_string(), frame.energies.kinetic)];
    if let Some((f, _)) = &frame.uniform_shear {
        v.push(("temperature".into(), f.temperature));
    }
    if slip {
        v.push(("slip lower".into(), frame.slip_lower));
        v.push(("slip upper".into(), frame.slip_upper));
    }
    for (k, w) in frame.walls_normalised.iter().enumerate() {
        v.push((format!("wall {k} shear stress"), w.1));
    }
    v
}

impl SteadyTracker {
    pub fn new() -> Self {
        Self {
            names: vec![],
            times: vec![],
            values: vec![],
            snapshots: vec![],
            next_snapshot: 0.0,
            next_check: CHECK_INTERVAL,
            detected: None,
            per_series: vec![],
        }
    }

    /// Before a frame is accumulated: a snapshot of the sums when one is due.
    pub fn before_accumulate(&mut self, time: f64, observers: &[AnyObserver]) {
        if time + 1e-12 >= self.next_snapshot {
            let sums = observers.iter().map(AnyObserver::long_term_part).collect();
            self.snapshots.push((time, sums));
            self.next_snapshot += SNAPSHOT_INTERVAL;
        }
    }

    /// After a frame: its series, and a check when one is due. Returns the
    /// detection when it is new or has moved.
    pub fn after_frame(&mut self, frame: &FrameReport, slip: bool) -> Option<&Detected> {
        let series = frame_series(frame, slip);
        if self.names.is_empty() {
            self.names = series.iter().map(|(n, _)| n.clone()).collect();
            self.values = vec![vec![]; series.len()];
        }
        self.times.push(frame.time);
        for (acc, (_, v)) in self.values.iter_mut().zip(series) {
            acc.push(v);
        }
        if frame.time + 1e-12 < self.next_check {
            return None;
        }
        self.next_check += CHECK_INTERVAL;
        let before = self.detected.clone();
        self.detect();
        if self.detected == before {
            return None;
        }
        self.detected.as_ref()
    }

    /// MSER-5 on the series so far (too short a record detects nothing).
    pub fn detect(&mut self) {
        let series: Vec<(&str, &[f64])> = self
            .names
            .iter()
            .map(String::as_str)
            .zip(self.values.iter().map(Vec::as_slice))
            .collect();
        let result = detect(&self.times, &series, &SteadyOptions::default()).ok();
        self.per_series = result.as_ref().map_or_else(Vec::new, |r| {
            r.series
                .iter()
                .map(|t| (t.name.clone(), t.time.filter(|_| t.reached)))
                .collect()
        });
        self.detected = result.filter(|s| s.reached).and_then(|s| {
            let time = s.time?;
            let start = self.snapshots.iter().find(|(t, _)| *t + 1e-12 >= time)?.0;
            Some(Detected {
                time,
                set_by: s.set_by,
                average_from: start,
            })
        });
    }

    /// The observers, those with long-term sums restricted to the frames
    /// from the detected start (to none before a detection).
    pub fn from_steady<'a>(&self, observers: &'a [AnyObserver]) -> Vec<Cow<'a, AnyObserver>> {
        let snapshot = self.detected.as_ref().and_then(|d| {
            self.snapshots
                .iter()
                .find(|(t, _)| *t + 1e-12 >= d.average_from)
        });
        observers
            .iter()
            .enumerate()
            .map(|(k, o)| {
                if !o.has_long_term() {
                    return Cow::Borrowed(o);
                }
                match snapshot.and_then(|(_, s)| s[k].as_ref()) {
                    Some(earlier) => Cow::Owned(o.since(earlier)),
                    None => Cow::Owned(o.since(o)),
                }
            })
            .collect()
    }
}

impl Default for SteadyTracker {
    fn default() -> Self {
        Self::new()
    }
}
