//! Coarse-grained fields in the default Couette cell started from its steady
//! state (`tests/data/couette_spun_up.checkpoint`): the exact instantaneous
//! momentum balance in every bin; over 2 s, the steady balance across the
//! whole gap, walls included, against the zone stresses (which fail it near
//! the walls); the CG density and velocity tending to the zone profiles as w
//! shrinks; and the recording and summary. Measured (2 s, 4005 frames):
//! residual / bulk stress CG 0.046 (xy), 0.0068 (yy) in every bin; zones
//! within 1.5 d of the walls 2.38 (xy), 2.65 (yy), bulk zones 0.15; at
//! w = 0.05 d density within 0.7 % and u within 5e-4 U of the zone profiles
//! (w = 0.5 d: 3.2 %, 4.5e-3 U).

use granular::config::{CgKernel, CoarseGrain as CgConfig, Scenario};
use granular::diagnostics::observers::AnyObserver;
use granular::diagnostics::observers::coarse_grain::CoarseGrain;
use granular::diagnostics::{FrameReport, Observer};
use granular::engine::Simulation;
use granular::runner::{RunOptions, Runner};
use std::path::Path;

/// Simulated averaging time [s] (about 11 s of wall time on 2 cores).
const AVERAGE_S: f64 = 2.0;
/// Zones of d across H = 16 d for the comparison with the centre-based zone sums.
const ZONES: usize = 16;

/// The default cell with `overrides`, started from its steady state,
/// recording to `out` (reproducibly) when given.
fn steady_cell(overrides: &[&str], out: Option<&Path>) -> Runner {
    let overrides: Vec<String> = overrides.iter().map(|o| o.to_string()).collect();
    let s = Scenario::load(Path::new("scenarios/couette.toml"), &overrides).unwrap();
    let options = RunOptions {
        start_from: Some("tests/data/couette_spun_up.checkpoint".into()),
        reproducible: out.is_some(),
        ..Default::default()
    };
    Runner::with_options(s, out, options).unwrap()
}

#[test]
fn steady_couette_momentum_balance_and_the_zone_limit() {
    let mut runner = steady_cell(
        &[
            "run.average_from=0.0",
            "coarse_grain.kernel=\"lucy\"",
            "coarse_grain.width_d=0.25",
            "coarse_grain.bins=64",
            "run.zones=64",
            "run.frame_interval=0.0005",
        ],
        None,
    );
    // Zone-aligned CG observers (bins = zones) of shrinking width.
    let widths_d = [0.5, 0.2, 0.1, 0.05];
    for w in widths_d {
        let cfg = CgConfig {
            width_d: w,
            kernel: CgKernel::Gaussian,
            bins: ZONES,
        };
        let o = CoarseGrain::new(&cfg, &runner.scenario, &runner.derived);
        runner
            .diagnostics
            .observers
            .push(AnyObserver::CoarseGrain(o));
    }
    let h = runner.derived.lengths[1];
    let dz = h / ZONES as f64;
    // Centre-based zone sums of the same frames (the first at t = 0): mass and x-momentum.
    let (mut mass, mut momentum, mut frames) = (vec![0.0; ZONES], vec![0.0; ZONES], 0usize);
    let mut add_frame = |sim: &Simulation| {
        frames += 1;
        let b = &sim.bodies;
        for i in 0..b.n_dynamic {
            let k = (b.position[i].y / dz).floor();
            if (0.0..ZONES as f64).contains(&k) {
                mass[k as usize] += b.mass[i];
                momentum[k as usize] += b.mass[i] * b.velocity[i].x;
            }
        }
    };
    add_frame(&runner.sim);
    runner.run_for(AVERAGE_S, &mut add_frame).unwrap();
    let r = runner.report();
    let cg: Vec<&CoarseGrain> = runner.diagnostics.coarse_grain().collect();
    assert_eq!(cg.len(), 1 + widths_d.len());
    assert_eq!(cg[0].frames, frames);
    let report = r.coarse_grain.as_ref().expect("summary has [coarse_grain]");
    assert_eq!(report.frames, frames);
    let ps = runner.diagnostics.ctx.stress_scale();
    momentum_balance(cg[0], &r.long_term, ps);
    let area = runner.derived.lengths[0] * runner.derived.lengths[2];
    let u_wall = runner.scenario.walls.upper_velocity;
    let mut worst = vec![];
    for (w, o) in widths_d.iter().zip(&cg[1..]) {
        let f = o.long_term().unwrap();
        let ext = o.grid.extension;
        // Away from the walls: zones 2..=13 (more than 2 d from the wall planes).
        let (mut drho, mut du) = (0.0_f64, 0.0_f64);
        for k in 2..ZONES - 2 {
            let rho_zone = mass[k] / (frames as f64 * area * dz);
            let u_zone = momentum[k] / mass[k];
            drho = drho.max((f.density[ext + k] / rho_zone - 1.0).abs());
            du = du.max((f.velocity[ext + k][0] - u_zone).abs() / u_wall);
        }
        eprintln!(
            "w = {w} d: max |rho_cg / rho_zone - 1| {drho:.4}, max |u_cg - u_zone| / U {du:.5}"
        );
        worst.push((drho, du));
    }
    // The narrowest kernel (w = d/20, bins of d) gives the zone profiles.
    let (drho, du) = worst[worst.len() - 1];
    assert!(drho < 0.015, "w = 0.05 d: density off by {drho}");
    assert!(du < 0.002, "w = 0.05 d: velocity off by {du} U");
    // ...and closer than the widest (w = d/2).
    assert!(
        drho < 0.5 * worst[0].0 && du < 0.5 * worst[0].1,
        "{worst:?}"
    );
}

/// Largest `|x|` of `v` over `bins`.
fn max_abs(v: &[f64], bins: impl Iterator<Item = usize>) -> f64 {
    bins.map(|k| v[k].abs()).fold(0.0, f64::max)
}

/// `sigma_.y - B + dQ/dt` in every CG bin (walls and beyond included)
/// against the zone stresses in the same bins.
fn momentum_balance(o: &CoarseGrain, zones: &granular::diagnostics::NormalisedProfiles, ps: f64) {
    let f = o.long_term().unwrap();
    let n = f.density.len();
    let ext = o.grid.extension;
    let gap_bins = n - 2 * ext;
    let bulk = (ext + gap_bins / 4)..(ext + 3 * gap_bins / 4);
    // Zone bins within 1.5 d of a wall plane (the zones have the CG bins' edges).
    let near = (gap_bins as f64 * 1.5 / 16.0).round() as usize;
    let near_wall = || (0..near).chain(gap_bins - near..gap_bins);
    for (a, name) in [(0, "xy"), (1, "yy")] {
        let sigma = f.stress(a, 1);
        let scale = bulk.clone().map(|k| sigma[k]).sum::<f64>().abs() / bulk.len() as f64;
        let cg = f.balance_residual(a);
        let cg_all = max_abs(&cg, 0..n) / scale;
        let (kinetic, collisional) = match a {
            0 => (&zones.pxy_kinetic, &zones.pxy_collisional),
            _ => (&zones.pyy_kinetic, &zones.pyy_collisional),
        };
        let zone: Vec<f64> = (0..gap_bins)
            .map(|z| {
                let k = ext + z;
                let p = (kinetic[z] + collisional[z]) * ps;
                p - f.wall_force_below[k][a] + f.momentum_rate_below[k][a]
            })
            .collect();
        let zone_walls = max_abs(&zone, near_wall()) / scale;
        let zone_bulk = max_abs(&zone, bulk.clone().map(|k| k - ext)) / scale;
        let cg_walls = max_abs(&cg, near_wall().map(|z| z + ext)) / scale;
        eprintln!(
            "sigma_{name}: bulk {scale:.3} Pa; max residual / bulk: CG all bins {cg_all:.4} (near walls {cg_walls:.4}); zones near walls {zone_walls:.3}, bulk {zone_bulk:.3}"
        );
        assert!(cg_all < 0.08, "CG sigma_{name} balance residual {cg_all}");
        assert!(
            zone_walls > 0.5,
            "zone sigma_{name} near the walls: {zone_walls}"
        );
        assert!(zone_walls > 8.0 * cg_walls);
    }
}

/// At every instant the CG fields obey `M_.y + sigma_c,.y - B + dQ/dt = 0`
/// in every bin: `dQ/dt` from two consecutive steps (to O(dt)).
#[test]
fn instantaneous_momentum_balance_in_every_bin() {
    let mut runner = steady_cell(&[], None);
    let ctx = runner.diagnostics.ctx.clone();
    let dt = runner.derived.dt;
    let mut frame = FrameReport::default();
    let mut wall_forces = 0;
    for kernel in [CgKernel::Lucy, CgKernel::Gaussian] {
        let cfg = CgConfig {
            width_d: 0.25,
            kernel,
            bins: 64,
        };
        let mut o = CoarseGrain::new(&cfg, &runner.scenario, &runner.derived);
        for _ in 0..4 {
            for _ in 0..50 {
                runner.step().unwrap();
            }
            o.observe(&runner.sim, &ctx, &mut frame);
            let q0 = o.last_frame_momentum_below().to_vec();
            runner.step().unwrap();
            o.observe(&runner.sim, &ctx, &mut frame);
            let q1 = o.last_frame_momentum_below();
            let f = o.last_frame();
            for a in [0, 1] {
                let phi = f.momentum_flux(a);
                let scale = max_abs(&phi, 0..phi.len());
                let worst = (0..phi.len())
                    .map(|k| (phi[k] - f.wall_force_below[k][a] + (q1[k][a] - q0[k][a]) / dt).abs())
                    .fold(0.0, f64::max);
                assert!(
                    worst < 1e-3 * scale,
                    "{kernel:?} component {a}: residual {worst} Pa of {scale} Pa"
                );
                wall_forces += usize::from(f.wall_force_below[phi.len() - 1][a] != 0.0);
            }
        }
    }
    assert!(wall_forces > 0, "no instant with a wall contact");
}

/// With `[coarse_grain]` the recording has every `/profiles/cg/long_term`
/// quantity (density integrating to the mass) and the summary its table.
#[test]
fn coarse_grained_fields_are_recorded_and_reported() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cg.rrd");
    let mut runner = steady_cell(
        &["run.average_from=0.0", "coarse_grain.bins=32"],
        Some(&out),
    );
    runner.run_for(0.05, |_| {}).unwrap();
    let report = runner.report();
    runner.finish().unwrap();
    let o = runner.diagnostics.coarse_grain().next().unwrap();
    let mass: f64 = runner.sim.bodies.mass[..runner.sim.n_dynamic()]
        .iter()
        .sum();
    // The last frame's bins hold the mass (the cell is closed).
    assert!((o.last_frame_mass() / mass - 1.0).abs() < 1e-12);
    let rec = granular::record::reader::Recording::open(&out).unwrap();
    for q in granular::record::layout::cg::ALL {
        let path = granular::record::layout::cg::path(q);
        let values = rec.bar_chart_at(&path, i64::MAX).unwrap();
        assert_eq!(values.len(), o.grid.bins, "{path}");
    }
    let density = rec
        .bar_chart_at(&granular::record::layout::cg::path("density"), i64::MAX)
        .unwrap();
    let logged_mass: f64 = density.iter().sum::<f64>() * o.grid.bin_volume();
    assert!(
        (logged_mass / mass - 1.0).abs() < 1e-12,
        "{logged_mass} vs {mass}"
    );
    let toml = report.to_toml();
    assert!(
        toml.contains("[coarse_grain]") && toml.contains("balance_residual_y"),
        "{toml}"
    );
    let cg = report.coarse_grain.unwrap();
    assert_eq!(cg.kernel, "lucy");
    assert_eq!(cg.density.len(), o.grid.bins);
}

/// The CG sums are serial, in sphere and contact-list order: bit-identical
/// on 1 and 2 threads.
#[test]
fn coarse_grained_fields_are_bit_identical_on_1_and_2_threads() {
    let fields = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut runner = steady_cell(
                &["run.average_from=0.0", "coarse_grain.kernel=\"gaussian\""],
                None,
            );
            runner.run_for(0.05, |_| {}).unwrap();
            let report = runner.report().coarse_grain.unwrap();
            [
                report.density,
                report.velocity_x,
                report.kinetic_stress_xy,
                report.contact_stress_xy,
                report.contact_stress_yy,
                report.wall_force_below_y,
                report.momentum_rate_below_x,
            ]
            .concat()
            .iter()
            .map(|x| x.to_bits())
            .collect::<Vec<u64>>()
        })
    };
    let one = fields(1);
    assert!(one.iter().any(|&b| b != 0));
    assert_eq!(one, fields(2));
}

/// On a periodic y with Lees–Edwards images the kernel wraps, and the image
/// n of a sphere moves at `v + n gamma_dot L_y`: the CG velocity follows the
/// linear profile `gamma_dot (y - L_y / 2)` into the end bins (where, without
/// the image velocity, half the kernel would carry the other end's velocity).
#[test]
fn uniform_shear_cg_velocity_is_linear_through_the_sliding_images() {
    let s = Scenario::load(
        Path::new("scenarios/uniform_shear.toml"),
        &[
            "packing.growth_steps=1000".into(),
            "run.average_from=0.0".into(),
            "coarse_grain.width_d=0.5".into(),
            "coarse_grain.bins=16".into(),
        ],
    )
    .unwrap();
    let mut runner = Runner::new(s, None).unwrap();
    runner.run_for(0.2, |_| {}).unwrap();
    let o = runner.diagnostics.coarse_grain().next().unwrap();
    assert_eq!(o.grid.extension, 0);
    let mass: f64 = runner.sim.bodies.mass[..runner.sim.n_dynamic()]
        .iter()
        .sum();
    assert!((o.last_frame_mass() / mass - 1.0).abs() < 1e-12);
    let f = o.long_term().unwrap();
    let l_y = runner.derived.lengths[1];
    let v = runner.sim.boundaries.domain.sliding.image_velocity;
    assert!(v > 0.0);
    for (k, (&y, u)) in f.centres.iter().zip(&f.velocity).enumerate() {
        let line = v * (y / l_y - 0.5);
        eprintln!("bin {k}: u_x {:.4} line {line:.4}", u[0]);
        assert!(
            (u[0] - line).abs() < 0.05 * 0.5 * v,
            "bin {k}: u_x {} vs {line}",
            u[0]
        );
    }
}
