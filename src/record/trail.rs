//! An intruder's trajectory as line strips that never cross the cell.
//!
//! The recorder keeps one [`Trail`] per intruder and feeds it the *wrapped*
//! centre at every frame. A step that leaves the cell through a periodic face
//! (detected by the minimum-image displacement) ends the current segment on
//! that face and starts the next one on the opposite face, so every segment
//! stays inside the cell and its consecutive points are closer than half a
//! cell length on every periodic axis. Beyond `max_points` stored points the
//! trail is thinned by two, and from then on only every second (fourth, ...)
//! frame is kept, so memory and the per-frame logging cost stay bounded; the
//! current position is always the end of the last strip.

/// Cell bounds and periodicity, as the trail needs them.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CellBounds {
    /// Lower corner [m].
    pub lo: [f64; 3],
    /// Upper corner [m].
    pub hi: [f64; 3],
    /// Periodic axes.
    pub periodic: [bool; 3],
}

impl CellBounds {
    fn length(&self, axis: usize) -> f64 {
        self.hi[axis] - self.lo[axis]
    }

    /// Minimum-image displacement from `a` to `b`.
    fn min_image(&self, a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        std::array::from_fn(|k| {
            let d = b[k] - a[k];
            let l = self.length(k);
            if self.periodic[k] && l > 0.0 {
                d - l * (d / l).round()
            } else {
                d
            }
        })
    }
}

/// One intruder's trajectory so far (saved in checkpoints, so a resumed
/// recording continues the path).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Trail {
    cell: CellBounds,
    max_points: usize,
    /// Segments of stored points; the last one is open.
    segments: Vec<Vec<[f64; 3]>>,
    /// Latest position in cell coordinates of the open segment (may be
    /// outside the cell before it is split), the strip's moving end.
    head: Option<[f64; 3]>,
    /// Keep every `stride`-th frame.
    stride: u64,
    frames: u64,
    stored: usize,
}

impl Trail {
    /// An empty trail in `cell`, storing at most about `max_points` points.
    pub fn new(cell: CellBounds, max_points: usize) -> Self {
        Self {
            cell,
            max_points: max_points.max(8),
            segments: Vec::new(),
            head: None,
            stride: 1,
            frames: 0,
            stored: 0,
        }
    }

    /// Adds the wrapped position of the next frame.
    pub fn push(&mut self, wrapped: [f64; 3]) {
        let Some(head) = self.head else {
            self.segments.push(vec![wrapped]);
            self.stored += 1;
            self.head = Some(wrapped);
            self.frames = 1;
            return;
        };
        let step = self.cell.min_image(head, wrapped);
        let mut from = head;
        let mut to: [f64; 3] = std::array::from_fn(|k| head[k] + step[k]);
        // At most one face per periodic axis is crossed in a step shorter than
        // half a cell; the bound only guards against non-finite input.
        for _ in 0..3 {
            let Some((t, axis, dir)) = self.first_exit(from, to) else {
                break;
            };
            let exit: [f64; 3] = std::array::from_fn(|k| from[k] + t * (to[k] - from[k]));
            let shift = dir * self.cell.length(axis);
            let mut entry = exit;
            entry[axis] -= shift;
            to[axis] -= shift;
            self.store(exit);
            self.segments.push(vec![entry]);
            self.stored += 1;
            from = entry;
        }
        self.frames += 1;
        if self.frames.is_multiple_of(self.stride) {
            self.store(to);
        }
        self.head = Some(to);
        if self.stored > self.max_points {
            self.thin();
        }
    }

    /// The strips to draw: stored segments with the current position appended
    /// to the last one; segments of a single point are left out.
    pub fn strips(&self) -> Vec<Vec<[f32; 3]>> {
        let n = self.segments.len();
        self.segments
            .iter()
            .enumerate()
            .map(|(i, seg)| {
                let mut strip: Vec<[f32; 3]> = seg.iter().map(|p| p.map(|x| x as f32)).collect();
                if i + 1 == n
                    && let Some(head) = self.head
                    && seg.last() != Some(&head)
                {
                    strip.push(head.map(|x| x as f32));
                }
                strip
            })
            .filter(|s| s.len() >= 2)
            .collect()
    }

    /// Points stored (excluding the moving end).
    pub fn stored_points(&self) -> usize {
        self.stored
    }

    /// The first periodic face crossed on the way `from -> to`:
    /// (fraction of the way, axis, +1 upper face / -1 lower face).
    fn first_exit(&self, from: [f64; 3], to: [f64; 3]) -> Option<(f64, usize, f64)> {
        let mut best: Option<(f64, usize, f64)> = None;
        for k in 0..3 {
            if !self.cell.periodic[k] {
                continue;
            }
            let (face, dir) = if to[k] > self.cell.hi[k] {
                (self.cell.hi[k], 1.0)
            } else if to[k] < self.cell.lo[k] {
                (self.cell.lo[k], -1.0)
            } else {
                continue;
            };
            let span = to[k] - from[k];
            let t = if span != 0.0 {
                ((face - from[k]) / span).clamp(0.0, 1.0)
            } else {
                0.0
            };
            if t.is_finite() && best.is_none_or(|(bt, _, _)| t < bt) {
                best = Some((t, k, dir));
            }
        }
        best
    }

    fn store(&mut self, p: [f64; 3]) {
        if let Some(seg) = self.segments.last_mut()
            && seg.last() != Some(&p)
        {
            seg.push(p);
            self.stored += 1;
        }
    }

    /// Halves the stored points (every segment keeps its ends) and the rate
    /// at which new frames are stored.
    fn thin(&mut self) {
        for seg in &mut self.segments {
            if seg.len() <= 2 {
                continue;
            }
            let last = seg.len() - 1;
            let mut k = 0;
            seg.retain(|_| {
                let keep = k == 0 || k == last || k % 2 == 0;
                k += 1;
                keep
            });
        }
        // Drop the oldest segments if the trail is made of very many short ones.
        let mut stored: usize = self.segments.iter().map(Vec::len).sum();
        while stored > self.max_points && self.segments.len() > 1 {
            stored -= self.segments.remove(0).len();
        }
        self.stored = stored;
        self.stride = self.stride.saturating_mul(2);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cell() -> CellBounds {
        CellBounds {
            lo: [0.0; 3],
            hi: [1.0, 1.0, 0.5],
            periodic: [true, false, true],
        }
    }

    #[test]
    fn wrap_in_x_splits_on_the_faces() {
        let mut t = Trail::new(cell(), 100);
        t.push([0.8, 0.5, 0.25]);
        t.push([0.95, 0.5, 0.25]);
        t.push([0.05, 0.6, 0.25]);
        let s = t.strips();
        assert_eq!(s.len(), 2);
        assert_eq!(s[0].last().unwrap()[0], 1.0);
        assert_eq!(s[1][0][0], 0.0);
        assert!((s[1][0][1] - 0.55).abs() < 1e-6);
        assert_eq!(*s[1].last().unwrap(), [0.05, 0.6, 0.25]);
    }

    #[test]
    fn corner_crossing_gives_three_segments() {
        let mut t = Trail::new(cell(), 100);
        t.push([0.9, 0.5, 0.45]);
        t.push([0.1, 0.5, 0.01]);
        let s = t.strips();
        assert_eq!(s.len(), 3, "{s:?}");
        for strip in &s {
            for p in strip {
                assert!((0.0..=1.0).contains(&p[0]) && (0.0..=0.5).contains(&p[2]));
            }
        }
    }

    #[test]
    fn thinning_bounds_the_points() {
        let mut t = Trail::new(cell(), 64);
        for i in 0..10_000 {
            let x = (i as f64 * 0.003) % 1.0;
            t.push([x, 0.5 + 0.3 * (i as f64 * 0.01).sin(), 0.25]);
        }
        assert!(t.stored_points() <= 65, "{}", t.stored_points());
        let s = t.strips();
        let end = *s.last().unwrap().last().unwrap();
        assert!((end[0] - ((9999.0 * 0.003) % 1.0) as f32).abs() < 1e-5);
    }
}
