//! Secondary velocity field (SPEC §5): V_y(x) in strips along x averaged
//! through y and z, and mean-removed velocity maps (XY for Couette, YZ for the annulus).

use crate::engine::Simulation;

/// Mean `v_y` of the free spheres in `strips` equal strips along x [m/s].
pub fn vy_of_x(sim: &Simulation, strips: usize) -> Vec<f64> {
    let b = &sim.bodies;
    let lx = sim.boundaries.domain.lengths.x;
    let x0 = sim.boundaries.domain.lo.x;
    let mut sum = vec![0.0; strips];
    let mut n = vec![0usize; strips];
    for i in 0..b.n_dynamic {
        let k = (((b.position[i].x - x0) / lx * strips as f64).floor() as usize).min(strips - 1);
        sum[k] += b.velocity[i].y;
        n[k] += 1;
    }
    sum.iter()
        .zip(&n)
        .map(|(s, &c)| if c > 0 { s / c as f64 } else { 0.0 })
        .collect()
}

/// A velocity map on a 2-D grid of the cell (row-major, `rows x cols`).
#[derive(Clone, Debug, PartialEq)]
pub struct VelocityMap {
    pub rows: usize,
    pub cols: usize,
    /// Mean in-plane velocity components per cell, minus the row mean of the
    /// first component (the mean flow) [m/s].
    pub first: Vec<f64>,
    pub second: Vec<f64>,
}

/// Mean velocity map over axes `(col_axis, row_axis)` (0 = x, 1 = y, 2 = z),
/// velocity components along the same axes, with each row's mean of the
/// first component removed (the shear flow) so that the secondary flow shows.
pub fn velocity_map(
    sim: &Simulation,
    col_axis: usize,
    row_axis: usize,
    cols: usize,
    rows: usize,
) -> VelocityMap {
    let b = &sim.bodies;
    let lo = sim.boundaries.domain.lo;
    let l = sim.boundaries.domain.lengths;
    let mut sum_a = vec![0.0; rows * cols];
    let mut sum_b = vec![0.0; rows * cols];
    let mut n = vec![0usize; rows * cols];
    for i in 0..b.n_dynamic {
        let p = b.position[i];
        let c = (((p[col_axis] - lo[col_axis]) / l[col_axis] * cols as f64)
            .floor()
            .max(0.0) as usize)
            .min(cols - 1);
        let r = (((p[row_axis] - lo[row_axis]) / l[row_axis] * rows as f64)
            .floor()
            .max(0.0) as usize)
            .min(rows - 1);
        let k = r * cols + c;
        sum_a[k] += b.velocity[i][col_axis];
        sum_b[k] += b.velocity[i][row_axis];
        n[k] += 1;
    }
    let mut first: Vec<f64> = sum_a
        .iter()
        .zip(&n)
        .map(|(s, &c)| if c > 0 { s / c as f64 } else { 0.0 })
        .collect();
    let second: Vec<f64> = sum_b
        .iter()
        .zip(&n)
        .map(|(s, &c)| if c > 0 { s / c as f64 } else { 0.0 })
        .collect();
    for r in 0..rows {
        let row = &mut first[r * cols..(r + 1) * cols];
        let mean = row.iter().sum::<f64>() / cols as f64;
        row.iter_mut().for_each(|v| *v -= mean);
    }
    VelocityMap {
        rows,
        cols,
        first,
        second,
    }
}
