//! Intruder diagnostics (SPEC §5): position, Y*, velocity, net contact force,
//! contacts, collision angles in the XY plane, upper/lower contacts per strip
//! (sampled at frames) and collision events per strip (counted at every
//! step), critical time T_c.

use crate::engine::Simulation;
use crate::engine::neighbours::{Contact, FLOOR, NeighbourList};
use crate::engine::particles::Vec3;

/// Number of collision-angle bins (12 degrees each).
pub const ANGLE_BINS: usize = 30;

/// Fractions of the collision angles in the quadrants I (0-90 deg), II,
/// III, IV (270-360 deg) of the XY plane, from the 12-deg histogram: the
/// bins across 90 and 270 deg split half and half. Zeros with no contact.
pub fn quadrant_fractions(histogram: &[f64]) -> [f64; 4] {
    let width = 360.0 / histogram.len().max(1) as f64;
    let mut q = [0.0; 4];
    for (k, &n) in histogram.iter().enumerate() {
        // Split the bin [a, b) over the quadrants it overlaps.
        let (a, b) = (k as f64 * width, (k + 1) as f64 * width);
        for (j, slot) in q.iter_mut().enumerate() {
            let (lo, hi) = (90.0 * j as f64, 90.0 * (j + 1) as f64);
            let overlap = (b.min(hi) - a.max(lo)).max(0.0);
            *slot += n * overlap / width;
        }
    }
    let total: f64 = q.iter().sum();
    if total > 0.0 {
        q.iter_mut().for_each(|x| *x /= total);
    }
    q
}

/// The share of the collision angles in quadrants II and IV (SPEC §7.2),
/// `None` without a contact.
pub fn quadrants_ii_iv(histogram: &[f64]) -> Option<f64> {
    let q = quadrant_fractions(histogram);
    (q.iter().sum::<f64>() > 0.0).then(|| q[1] + q[3])
}

/// The intruder's state and contacts at one frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct IntruderSample {
    /// Wrapped position [m].
    pub position: Vec3,
    /// Unwrapped position [m].
    pub unwrapped: Vec3,
    pub velocity: Vec3,
    pub angular_velocity: Vec3,
    /// Sum of contact forces [N].
    pub net_force: Vec3,
    /// Number of touching contacts.
    pub contacts: usize,
    /// Collision angle theta of each contact in the XY plane [deg, 0..360),
    /// the direction from the intruder centre to the contact.
    pub angles_deg: Vec<f64>,
}

impl IntruderSample {
    /// Mean force per contact `F_net = (1/N_c) sum F_j` [N].
    pub fn mean_force(&self) -> Vec3 {
        if self.contacts > 0 {
            self.net_force / self.contacts as f64
        } else {
            Vec3::zeros()
        }
    }

    /// Contacts on the upper (0-180 deg) and lower (180-360 deg) halves.
    pub fn upper_lower(&self) -> (usize, usize) {
        let up = self.angles_deg.iter().filter(|&&a| a < 180.0).count();
        (up, self.angles_deg.len() - up)
    }
}

/// Samples free sphere `i` (the intruder) from the last force evaluation.
pub fn sample_intruder(sim: &Simulation, i: usize) -> IntruderSample {
    let b = &sim.bodies;
    let nl = &sim.neighbours;
    let l = sim.boundaries.domain.lengths;
    let mut s = IntruderSample {
        position: b.position[i],
        unwrapped: b.unwrapped_position(i, &[l.x, l.y, l.z]),
        velocity: b.velocity[i],
        angular_velocity: b.angular_velocity[i],
        ..Default::default()
    };
    let mut add = |force_on_intruder: Vec3, towards_partner: Vec3| {
        s.net_force += force_on_intruder;
        s.contacts += 1;
        let theta = towards_partner.y.atan2(towards_partner.x).to_degrees();
        s.angles_deg
            .push(if theta < 0.0 { theta + 360.0 } else { theta });
    };
    // Contacts where the intruder is i first, then those where it is j (the
    // order in which the drift applies their impulses).
    for o in nl.contacts().filter(|o| o.i as usize == i) {
        let j = o.j as usize;
        add(
            o.force,
            sim.boundaries
                .domain
                .min_image(b.position[j] - b.position[i]),
        );
    }
    for o in nl.contacts().filter(|o| o.j as usize == i) {
        let j = o.i as usize;
        add(
            -o.force,
            sim.boundaries
                .domain
                .min_image(b.position[j] - b.position[i]),
        );
    }
    if let Some(z) = sim.boundaries.floor_z()
        && b.radius[i] - (b.position[i].z - z) > 0.0
    {
        // Floor contact: force along +z, no XY angle (the normal is vertical).
        s.net_force += Vec3::new(
            0.0,
            0.0,
            sim.boundaries
                .floor
                .as_ref()
                .map_or(0.0, |f| f.history[i].normal_force),
        );
        s.contacts += 1;
    }
    s
}

/// Accumulates intruder statistics over frames.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct IntruderStats {
    /// Cumulative collision-angle histogram (30 bins of 12 deg).
    pub angle_histogram: Vec<f64>,
    /// Upper-half contacts per strip.
    pub upper: Vec<f64>,
    /// Lower-half contacts per strip.
    pub lower: Vec<f64>,
    /// Frames sampled per strip.
    pub samples: Vec<f64>,
    /// First time the intruder crossed the centre plane [s].
    pub critical_time: Option<f64>,
    start_side: Option<bool>,
    /// Time series: (time, y, v_y, F_y, contacts).
    pub series: Vec<[f64; 5]>,
    /// Collision events per strip, counted at every step.
    pub events: CollisionEvents,
}

impl IntruderStats {
    pub fn new(strips: usize) -> Self {
        Self {
            angle_histogram: vec![0.0; ANGLE_BINS],
            upper: vec![0.0; strips],
            lower: vec![0.0; strips],
            samples: vec![0.0; strips],
            critical_time: None,
            start_side: None,
            series: Vec::new(),
            events: CollisionEvents::new(strips),
        }
    }

    /// Adds one frame; `strip` is the intruder's strip across the gap, `centre_y` the centre plane.
    pub fn add(&mut self, time: f64, s: &IntruderSample, strip: Option<usize>, centre_y: f64) {
        for a in &s.angles_deg {
            let k = ((a / 12.0).floor() as usize).min(ANGLE_BINS - 1);
            self.angle_histogram[k] += 1.0;
        }
        if let Some(k) = strip {
            let (up, low) = s.upper_lower();
            self.upper[k] += up as f64;
            self.lower[k] += low as f64;
            self.samples[k] += 1.0;
        }
        let above = s.position.y > centre_y;
        match self.start_side {
            None => self.start_side = Some(above),
            Some(side) if side != above && self.critical_time.is_none() => {
                self.critical_time = Some(time);
            }
            _ => {}
        }
        self.series.push([
            time,
            s.position.y,
            s.velocity.y,
            s.net_force.y,
            s.contacts as f64,
        ]);
    }

    /// `T_up(k)`, `T_low(k)`: mean upper/lower contacts per frame spent in strip k.
    pub fn contacts_per_frame(&self) -> (Vec<f64>, Vec<f64>) {
        let per = |v: &[f64]| {
            v.iter()
                .zip(&self.samples)
                .map(|(c, n)| if *n > 0.0 { c / n } else { 0.0 })
                .collect::<Vec<f64>>()
        };
        (per(&self.upper), per(&self.lower))
    }

    /// `Delta(k) = 2 (T_up - T_low) / (T_up + T_low)` per strip of the
    /// contacts per frame (0 where no contacts).
    pub fn asymmetry(&self) -> Vec<f64> {
        let (up, low) = self.contacts_per_frame();
        asymmetry(&up, &low)
    }
}

/// `Delta(k) = 2 (T_up(k) - T_low(k)) / (T_up(k) + T_low(k))` per strip (0 where both are 0).
pub fn asymmetry(upper: &[f64], lower: &[f64]) -> Vec<f64> {
    upper
        .iter()
        .zip(lower)
        .map(|(u, l)| {
            if u + l > 0.0 {
                2.0 * (u - l) / (u + l)
            } else {
                0.0
            }
        })
        .collect()
}

/// Collision events of one intruder, counted at every step: an event is the
/// first touch of a partner sphere j (flow or wall), a j whose contact with
/// the intruder exists after this step's force evaluation and did not after
/// the previous one. It is upper when j's centre is above the intruder's
/// (`y_j > y`, minimum image), lower otherwise, and counts in the strip of
/// the intruder's y at that step. Partners are tracked by sphere index, which
/// neighbour-list rebuilds keep (pair indices they do not).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CollisionEvents {
    /// Upper-half events per strip.
    pub upper: Vec<f64>,
    /// Lower-half events per strip.
    pub lower: Vec<f64>,
    /// Time spent in each strip [s] (the time steps taken there).
    pub seconds: Vec<f64>,
    /// Partners touching after the previous step, sorted by index (saved in
    /// checkpoints: a resumed run must not count them again).
    touching: Vec<u32>,
    /// Scratch: partners touching now, with whether each is above (empty between steps).
    #[serde(skip)]
    now: Vec<(u32, bool)>,
    /// Scratch: where to look for the intruder's contacts.
    #[serde(skip)]
    finder: PartnerFinder,
}

impl CollisionEvents {
    pub fn new(strips: usize) -> Self {
        Self {
            upper: vec![0.0; strips],
            lower: vec![0.0; strips],
            seconds: vec![0.0; strips],
            ..Default::default()
        }
    }

    /// Counts the first touches of free sphere `i` after the step just taken
    /// by `sim`, in `strip` (the strip of its y). No allocation once the
    /// buffers have grown to the intruder's largest number of neighbours.
    pub fn observe_step(&mut self, sim: &Simulation, i: usize, strip: Option<usize>) {
        let (now, finder) = (&mut self.now, &mut self.finder);
        now.clear();
        let domain = &sim.boundaries.domain;
        let p = &sim.bodies.position;
        finder.for_each_partner(&sim.neighbours, i, |j| {
            now.push((j as u32, domain.min_image(p[j] - p[i]).y > 0.0));
        });
        self.count_first_touches(strip, sim.params.dt);
    }

    /// Counts the first touches among `touching` (partner index, whether it
    /// is above), the partners touching the intruder after a step of `dt`
    /// seconds taken in `strip`.
    pub fn add_step(&mut self, strip: Option<usize>, dt: f64, touching: &[(u32, bool)]) {
        self.now.clear();
        self.now.extend_from_slice(touching);
        self.count_first_touches(strip, dt);
    }

    /// Events among `self.now` against the previous step's partners; then
    /// `now` becomes the previous step's.
    fn count_first_touches(&mut self, strip: Option<usize>, dt: f64) {
        if let Some(k) = strip {
            for &(j, above) in &self.now {
                if self.touching.binary_search(&j).is_err() {
                    let side = if above {
                        &mut self.upper
                    } else {
                        &mut self.lower
                    };
                    side[k] += 1.0;
                }
            }
            self.seconds[k] += dt;
        }
        self.touching.clear();
        self.touching.extend(self.now.iter().map(|&(j, _)| j));
        self.touching.sort_unstable();
        self.now.clear();
    }

    /// Upper and lower events per second spent in each strip (0 where the
    /// intruder never was).
    pub fn per_second(&self) -> (Vec<f64>, Vec<f64>) {
        let per = |v: &[f64]| -> Vec<f64> {
            v.iter()
                .zip(&self.seconds)
                .map(|(c, t)| if *t > 0.0 { c / t } else { 0.0 })
                .collect()
        };
        (per(&self.upper), per(&self.lower))
    }

    /// `Delta(k)` of the events: with rates per unit time in the strip, the
    /// time cancels, so it is `2 (N_up - N_low) / (N_up + N_low)`.
    pub fn asymmetry(&self) -> Vec<f64> {
        asymmetry(&self.upper, &self.lower)
    }
}

/// Where the contacts of a free sphere i lie in the last force evaluation:
/// its own row (partners j > i) in its block's contacts, and the rows of the
/// free spheres k < i that list i, found once per neighbour-list rebuild.
#[derive(Clone, Debug, Default, PartialEq)]
struct PartnerFinder {
    /// The sphere and the rebuild count the rows were found for.
    built_for: Option<(usize, u64)>,
    /// Free spheres k < i whose rows list i.
    lower_rows: Vec<u32>,
}

impl PartnerFinder {
    /// Calls `f(j)` for every sphere j touching free sphere `i` (the floor left out).
    fn for_each_partner(&mut self, nl: &NeighbourList, i: usize, mut f: impl FnMut(usize)) {
        if nl.row_start.len() <= i + 1 {
            return; // No list built yet.
        }
        if self.built_for != Some((i, nl.rebuilds)) {
            self.lower_rows.clear();
            self.lower_rows.extend(
                (0..i)
                    .filter(|&k| nl.find(k, i).is_some())
                    .map(|k| k as u32),
            );
            self.built_for = Some((i, nl.rebuilds));
        }
        contacts_as_first(nl, i)
            .filter(|c| c.j != FLOOR)
            .for_each(|c| f(c.j as usize));
        for &k in &self.lower_rows {
            if contacts_as_first(nl, k as usize).any(|c| c.j as usize == i) {
                f(k as usize);
            }
        }
    }
}

/// Contacts of the last force evaluation with free sphere `i` as first
/// member (its block's contacts are in pair order, so sorted by i).
fn contacts_as_first(nl: &NeighbourList, i: usize) -> impl Iterator<Item = &Contact> + '_ {
    let block = nl
        .contact_records()
        .get(i >> nl.block.shift())
        .map_or(&[][..], Vec::as_slice);
    let start = block.partition_point(|c| (c.i as usize) < i);
    block[start..].iter().take_while(move |c| c.i as usize == i)
}
