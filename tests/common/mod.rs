//! Shared builders for the physics tests.
#![allow(dead_code)]

use granular::engine::boundary::{Boundaries, Domain};
use granular::engine::contact::ContactModel;
use granular::engine::particles::{Bodies, Vec3, species};
use granular::engine::{Simulation, StepParameters};
use std::path::{Path, PathBuf};

/// Flow particle of SPEC §2: d = 0.02 m, rho = 2700 kg/m^3.
pub const D: f64 = 0.02;
pub const RHO: f64 = 2700.0;
pub const K1: f64 = 1.16e5;

pub fn flow_mass() -> f64 {
    RHO * std::f64::consts::PI / 6.0 * D.powi(3)
}

/// A large closed (non-periodic) box around the origin.
pub fn open_box(size: f64) -> Domain {
    Domain {
        lo: Vec3::repeat(-0.5 * size),
        lengths: Vec3::repeat(size),
        periodic: [false; 3],
        sliding: Default::default(),
    }
}

/// Simulation of the given bodies in `domain`, no gravity, skin 0.1 d.
pub fn simulation(bodies: Bodies, domain: Domain, model: ContactModel, dt: f64) -> Simulation {
    let params = StepParameters {
        overlap_limit_d: 0.5,
        ..StepParameters::new(dt, D)
    };
    Simulation::new(bodies, Boundaries::periodic_cell(domain), model, params)
}

/// Two identical free spheres on the x axis, just apart, approaching at relative speed `v0`.
pub fn head_on_pair(v0: f64) -> Bodies {
    let mut b = Bodies::default();
    let gap = 1e-6;
    let i = b.push_dynamic(
        Vec3::new(-0.5 * D - gap, 0.0, 0.0),
        0.5 * D,
        RHO,
        species::FLOW,
    );
    let j = b.push_dynamic(
        Vec3::new(0.5 * D + gap, 0.0, 0.0),
        0.5 * D,
        RHO,
        species::FLOW,
    );
    b.velocity[i] = Vec3::new(0.5 * v0, 0.0, 0.0);
    b.velocity[j] = Vec3::new(-0.5 * v0, 0.0, 0.0);
    b
}

/// Record of one binary collision.
#[derive(Debug, Default, Clone)]
pub struct Collision {
    /// Steps during which the normal force was positive.
    pub steps_with_force: u64,
    pub peak_overlap: f64,
    pub peak_force: f64,
    /// Overlap at which the normal force first returned to zero after the peak
    /// (interpolated between the last step with force and the first without).
    pub residual_overlap: f64,
}

/// Steps until spheres 0 and 1 separate; records their force and overlap.
pub fn collide(sim: &mut Simulation, max_steps: u64) -> Collision {
    let mut c = Collision::default();
    let mut touched = false;
    let mut last_force_overlap = 0.0;
    for _ in 0..max_steps {
        sim.step().expect("stable collision");
        let Some(k) = sim.neighbours.find(0, 1) else {
            if touched {
                break;
            }
            continue;
        };
        let overlap = sim.neighbours.contact_of_pair(k).map_or(0.0, |c| c.overlap);
        let normal = sim
            .neighbours
            .history_of_pair(0, k)
            .map_or(0.0, |h| h.normal_force);
        if overlap > 0.0 {
            touched = true;
            c.peak_overlap = c.peak_overlap.max(overlap);
            c.peak_force = c.peak_force.max(normal);
            if normal > 0.0 {
                c.steps_with_force += 1;
                last_force_overlap = overlap;
            } else if c.residual_overlap == 0.0 && c.steps_with_force > 0 {
                c.residual_overlap = 0.5 * (last_force_overlap + overlap);
            }
        } else if touched {
            break;
        }
    }
    c
}

/// Runs the `granular` binary with `args`.
pub fn granular(args: &[&str]) -> std::process::Output {
    granular_in(Path::new("."), args)
}

/// Runs the `granular` binary with `args` in the folder `dir`.
pub fn granular_in(dir: &Path, args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_granular"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("granular runs")
}

/// Every `scenarios/*.toml` file of the repository, sorted.
pub fn scenario_files() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<_> = std::fs::read_dir(root.join("scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
}

/// A temporary folder holding `studies/smoke.toml` and its scenario, for the
/// `granular study` tests.
pub fn smoke_study_dir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("temp dir");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for file in ["studies/smoke.toml", "scenarios/intruder.toml"] {
        let to = dir.path().join(file);
        std::fs::create_dir_all(to.parent().unwrap()).unwrap();
        std::fs::copy(root.join(file), to).unwrap();
    }
    dir
}

/// Waits until the recording `path` (still at its partial name) holds the
/// first frames (200 kB), sends SIGINT to `child` (spawned with piped
/// output) and returns its output.
pub fn interrupt_once_written(
    child: std::process::Child,
    path: &std::path::Path,
) -> std::process::Output {
    wait_for_bytes(&granular::record::partial_path(path), 200_000);
    signal(&child, "-INT");
    child.wait_with_output().expect("child exits")
}

/// Waits (at most 2 min) until the file at `path` holds `bytes` bytes.
pub fn wait_for_bytes(path: &Path, bytes: u64) {
    let start = std::time::Instant::now();
    while std::fs::metadata(path).map_or(0, |m| m.len()) < bytes {
        assert!(start.elapsed().as_secs() < 120, "no recording after 2 min");
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
}

/// Sends `signal` (e.g. `-INT`, `-9`) to `child`.
pub fn signal(child: &std::process::Child, signal: &str) {
    let kill = std::process::Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(kill.success());
}

/// The official `rerun` CLI (rerun-sdk 0.36.3): `$RERUN_BIN`, else the
/// virtual environment `.ci/run` installs, else `rerun` on PATH. Panics with
/// how to install it when there is none (tests never skip silently).
pub fn rerun_bin() -> PathBuf {
    let venv =
        std::env::var_os("HOME").map(|h| Path::new(&h).join(".cache/rerun-sdk-0.36.3/bin/rerun"));
    let on_path = std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|p| p.join("rerun"))
            .find(|p| p.is_file())
    });
    std::env::var_os("RERUN_BIN")
        .map(PathBuf::from)
        .or(venv.filter(|v| v.is_file()))
        .or(on_path)
        .expect(
            "this test needs the rerun CLI: pip install rerun-sdk==0.36.3 (or set RERUN_BIN); .ci/run installs it",
        )
}

/// `rerun rrd verify FILE`: (passed, output).
pub fn rrd_verify(file: &Path) -> (bool, String) {
    let out = std::process::Command::new(rerun_bin())
        .args(["rrd", "verify"])
        .arg(file)
        .output()
        .expect("rerun runs");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    (out.status.success(), text)
}
