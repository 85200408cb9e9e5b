//! Exact checks of the coarse-graining: kernels against quadrature, a
//! lattice's density, mass, the branch integrals and the static momentum
//! balance of a chain of spheres between two walls.

use super::*;
use crate::engine::boundary::{Boundaries, Domain};
use crate::engine::contact::ContactModel;
use crate::engine::neighbours::Contact;
use crate::engine::particles::{Bodies, species};
use crate::engine::{Simulation, StepParameters};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const D: f64 = 0.02;
const RHO: f64 = 2700.0;
const KERNELS: [CgKernel; 2] = [CgKernel::Lucy, CgKernel::Gaussian];

/// `int_a^b f` by composite Simpson with `n` (even) intervals.
fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let h = (b - a) / n as f64;
    let inner: f64 = (1..n)
        .map(|k| f(a + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 })
        .sum();
    (f(a) + f(b) + inner) * h / 3.0
}

/// A simulation of `bodies` in a cell of `lengths`, periodic in x and z
/// (and y when `periodic_y`).
fn sim_of(bodies: Bodies, lengths: Vec3, periodic_y: bool) -> Simulation {
    let domain = Domain {
        lo: Vec3::zeros(),
        lengths,
        periodic: [true, periodic_y, true],
        sliding: Default::default(),
    };
    Simulation::new(
        bodies,
        Boundaries::periodic_cell(domain),
        ContactModel::walton(1e5, 0.9, 3e4, 0.1),
        StepParameters::new(1e-5, D),
    )
}

fn frame_sums(sim: &Simulation, kernel: &Kernel, grid: &CgGrid) -> Vec<CgBin> {
    let mut out = vec![CgBin::default(); grid.bins];
    add_state(sim, kernel, grid, &mut out);
    out
}

#[test]
fn kernel_cdf_and_its_integral_match_quadrature() {
    for kind in KERNELS {
        let k = Kernel::new(kind, 0.3 * D);
        let c = k.support;
        // Just inside the support: the Gaussian's cut-off is a jump.
        let inside = c * (1.0 - 1e-14);
        let total = simpson(|x| k.value(x), -inside, inside, 20_000);
        assert!((total - 1.0).abs() < 1e-12, "{kind:?}: int W = {total}");
        if kind == CgKernel::Lucy {
            let variance = simpson(|x| x * x * k.value(x), -inside, inside, 20_000);
            assert!((variance / k.width.powi(2) - 1.0).abs() < 1e-12);
        }
        for x in [
            -0.99 * c,
            -0.4 * c,
            -1e-3 * c,
            0.0,
            0.27 * c,
            0.8 * c,
            1.2 * c,
        ] {
            let cdf = simpson(|t| k.value(t), -inside, x.min(inside), 20_000);
            assert!((k.cdf(x) - cdf).abs() < 1e-12, "{kind:?} C({x})");
            let d = simpson(|t| k.cdf(t), -c, x.min(c), 20_000) + (x - c).max(0.0);
            assert!(
                (k.cdf_integral(x) - d).abs() < 1e-12 * c,
                "{kind:?} D({x}) = {} vs {d}",
                k.cdf_integral(x)
            );
        }
    }
}

/// `n` x `ny` x `n` simple-cubic lattice of spacing `a`, layers at
/// `y = (l + 0.37) a`, all moving at `v`.
fn lattice(n: usize, ny: usize, a: f64, v: Vec3) -> Simulation {
    let mut b = Bodies::default();
    for ix in 0..n {
        for iy in 0..ny {
            for iz in 0..n {
                let p = Vec3::new(ix as f64 + 0.5, iy as f64 + 0.37, iz as f64 + 0.5) * a;
                let i = b.push_dynamic(p, 0.5 * D, RHO, species::FLOW);
                b.velocity[i] = v;
            }
        }
    }
    sim_of(b, Vec3::new(n as f64, ny as f64, n as f64) * a, false)
}

#[test]
fn simple_cubic_lattice_gives_its_exact_density() {
    // Bins of the lattice spacing: sum_l [C(e + a - y_l) - C(e - y_l)]
    // telescopes to 1 for every bin whose edges are a kernel's reach inside
    // the lattice, at any alignment and any width, so rho = m n^2 / (A a) there.
    let (n, ny, a) = (4, 12, 1.1 * D);
    let v = Vec3::new(0.3, -0.1, 0.2);
    let sim = lattice(n, ny, a, v);
    let area = (n as f64 * a).powi(2);
    let mean = sim.bodies.mass[0] * (n * n) as f64 / (area * a);
    for kind in KERNELS {
        let kernel = Kernel::new(kind, 0.8 * a);
        let grid = CgGrid::across_gap(ny as f64 * a, ny, area, false, kernel.support);
        let f = CgFields::new(&grid, &frame_sums(&sim, &kernel, &grid), 1);
        let (first, last) = (0.37 * a, (ny as f64 - 0.63) * a);
        let mut interior = 0;
        for k in 0..grid.bins {
            let e = grid.edge(k);
            if e >= first - a + kernel.support - 1e-12 && e <= last - kernel.support + 1e-12 {
                interior += 1;
                assert!(
                    (f.density[k] / mean - 1.0).abs() < 1e-12,
                    "{kind:?} bin {k}: {} vs {mean}",
                    f.density[k]
                );
            }
            if f.density[k] > 0.0 {
                // Uniform motion: u = v, no kinetic stress, no temperature.
                for c in 0..3 {
                    assert!((f.velocity[k][c] - v[c]).abs() < 1e-12, "{kind:?} u");
                }
                let scale = f.density[k] * v.norm_squared();
                assert!(f.kinetic_stress[k].iter().all(|s| s.abs() < 1e-12 * scale));
            }
        }
        assert!(interior >= 6, "{kind:?}: {interior} interior bins");
        // Near the lattice's ends the smoothed density falls off.
        assert!(f.density[grid.extension] < 0.9 * mean);
    }
}

#[test]
fn density_integrates_to_the_mass_between_walls_and_on_a_periodic_y() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (l, h) = (6.0 * D, 10.0 * D);
    let mut b = Bodies::default();
    for _ in 0..200 {
        let p = Vec3::new(
            rng.r#gen::<f64>() * l,
            rng.r#gen::<f64>() * h,
            rng.r#gen::<f64>() * l,
        );
        let r = (0.3 + 0.4 * rng.r#gen::<f64>()) * D;
        b.push_dynamic(p, r, RHO, species::FLOW);
    }
    let total: f64 = b.mass.iter().sum();
    for periodic in [false, true] {
        let sim = sim_of(b.clone(), Vec3::new(l, h, l), periodic);
        for kind in KERNELS {
            let kernel = Kernel::new(kind, 0.7 * D);
            let grid = CgGrid::across_gap(h, 37, l * l, periodic, kernel.support);
            let f = CgFields::new(&grid, &frame_sums(&sim, &kernel, &grid), 1);
            let mass: f64 = f.density.iter().sum::<f64>() * grid.bin_volume();
            assert!(
                (mass / total - 1.0).abs() < 1e-12,
                "{kind:?} periodic {periodic}: {mass} vs {total}"
            );
        }
    }
}

#[test]
fn a_branch_spreads_its_whole_length_and_wraps_on_a_periodic_y() {
    let h = 8.0 * D;
    for kind in KERNELS {
        let kernel = Kernel::new(kind, 0.4 * D);
        for (periodic, yi, yj) in [
            (false, 3.1 * D, 2.2 * D),
            (false, 0.6 * D, 0.0),
            (true, 0.2 * D, -0.7 * D),
            (false, 4.0 * D, 4.0 * D + 1e-9 * D),
        ] {
            let grid = CgGrid::across_gap(h, 29, 1.0, periodic, kernel.support);
            let (mut line, mut along_y) = (0.0, 0.0);
            spread_branch(&kernel, &grid, yi, yj, |_, w, wy| {
                line += w;
                along_y += wy;
            });
            assert!((line - 1.0).abs() < 1e-9, "{kind:?} int L = {line}");
            assert!(
                (along_y - (yi - yj)).abs() < 1e-12 * D,
                "{kind:?} int r_y L = {along_y} vs {}",
                yi - yj
            );
        }
    }
}

/// A chain of spheres between a wall sphere at y = 0 and one at y = H,
/// every link carrying the same force `f` (on the lower member from the
/// upper): each free sphere is in equilibrium.
fn loaded_chain(f: Vec3) -> (Simulation, f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let (l, n) = (4.0 * D, 9);
    let mut b = Bodies::default();
    let mut y = 0.0;
    for _ in 0..n {
        y += (0.8 + 0.2 * rng.r#gen::<f64>()) * D;
        let p = Vec3::new(
            (1.5 + rng.r#gen::<f64>()) * D,
            y,
            (1.5 + rng.r#gen::<f64>()) * D,
        );
        b.push_dynamic(p, 0.5 * D, RHO, species::FLOW);
    }
    let h = y + 0.9 * D;
    b.push_wall(
        Vec3::new(2.0 * D, 0.0, 2.0 * D),
        Vec3::zeros(),
        0.5 * D,
        RHO,
    );
    b.push_wall(Vec3::new(2.0 * D, h, 2.0 * D), Vec3::zeros(), 0.5 * D, RHO);
    let mut sim = sim_of(b, Vec3::new(l, h, l), false);
    let link = |i: usize, j: usize, force: Vec3| Contact {
        i: i as u32,
        j: j as u32,
        force,
        overlap: 1e-4 * D,
        ..Default::default()
    };
    let mut contacts = vec![link(0, n, -f)];
    contacts.extend((0..n - 1).map(|k| link(k, k + 1, f)));
    contacts.push(link(n - 1, n + 1, f));
    sim.neighbours.contact_blocks = vec![contacts];
    (sim, h)
}

#[test]
fn a_static_chain_balances_its_walls_in_every_bin() {
    // d sigma_.y / dy = dB/dy exactly, and both vanish below the lowest kernel:
    // sigma_xy = B_x and sigma_yy = B_y in every bin, walls included.
    let f = Vec3::new(0.7, -2.0, 0.3);
    let (sim, h) = loaded_chain(f);
    let area = (4.0 * D) * (4.0 * D);
    for kind in KERNELS {
        let kernel = Kernel::new(kind, 0.35 * D);
        let grid = CgGrid::across_gap(h, 41, area, false, kernel.support);
        let fields = CgFields::new(&grid, &frame_sums(&sim, &kernel, &grid), 1);
        let scale = f.norm() / area;
        for k in 0..grid.bins {
            let b = fields.wall_force_below[k];
            for (a, sigma) in [(0, fields.stress(0, 1)[k]), (1, fields.stress(1, 1)[k])] {
                assert!(
                    (sigma - b[a]).abs() < 1e-12 * scale,
                    "{kind:?} bin {k} component {a}: sigma {sigma} vs B {}",
                    b[a]
                );
            }
        }
        // Mid-gap: the stress the chain carries, -f_x and -f_y per area.
        let mid = grid.bins / 2;
        assert!((fields.stress(1, 1)[mid] - (-f.y) / area).abs() < 1e-12 * scale);
        assert!((fields.stress(0, 1)[mid] - (-f.x) / area).abs() < 1e-12 * scale);
    }
}
