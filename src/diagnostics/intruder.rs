//! Intruder diagnostics (SPEC §5): position, Y*, velocity, net contact force,
//! contacts, collision angles in the XY plane, upper/lower contacts per strip,
//! critical time T_c.

use crate::engine::Simulation;
use crate::engine::particles::Vec3;

/// Number of collision-angle bins (12 degrees each).
pub const ANGLE_BINS: usize = 30;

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

    /// `Delta(k) = 2 (T_up - T_low) / (T_up + T_low)` per strip (0 where no contacts).
    pub fn asymmetry(&self) -> Vec<f64> {
        let (up, low) = self.contacts_per_frame();
        up.iter()
            .zip(&low)
            .map(|(u, l)| {
                if u + l > 0.0 {
                    2.0 * (u - l) / (u + l)
                } else {
                    0.0
                }
            })
            .collect()
    }
}
