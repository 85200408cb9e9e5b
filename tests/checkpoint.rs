//! Checkpoints: restart and resume to the bit, corrupt files refused, CLI
//! `run --checkpoint-every` / `resume`, SIGINT leaves a resumable checkpoint.

mod common;
use granular::checkpoint::{self, CheckpointError, FORMAT_VERSION};
use granular::config::Scenario;
use granular::record::reader::Recording;
use granular::runner::{RunOptions, Runner, recording_id};
use std::path::{Path, PathBuf};

fn scenario(file: &str, extra: &[&str]) -> Scenario {
    let mut overrides = vec!["packing.growth_steps=300".to_string()];
    overrides.extend(extra.iter().map(|s| s.to_string()));
    Scenario::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join(file),
        &overrides,
    )
    .unwrap()
}

/// The complete state as bytes: the saved simulation (positions, velocities,
/// angular velocities, walls, neighbour pairs and contact histories, ...)
/// and the diagnostics.
fn state_bytes(r: &Runner) -> (Vec<u8>, Vec<u8>) {
    (
        bincode::serialize(&r.sim).unwrap(),
        bincode::serialize(&r.diagnostics).unwrap(),
    )
}

/// Bit patterns of the headline arrays (a readable first failure).
fn bits(r: &Runner) -> Vec<u64> {
    let b = &r.sim.bodies;
    let mut v: Vec<u64> = Vec::new();
    for a in [&b.position, &b.velocity, &b.angular_velocity] {
        v.extend(a.iter().flat_map(|p| p.iter().map(|x| x.to_bits())));
    }
    let n = &r.sim.neighbours;
    for (i, j, h) in n.histories() {
        v.extend([i as u64, j as u64]);
        v.extend([h.alpha_max.to_bits(), h.normal_force.to_bits()]);
        v.extend(h.tangential.iter().map(|x| x.to_bits()));
    }
    v
}

/// Runs 0.1 s whole and as 0.05 s + checkpoint + resume + 0.05 s; returns the whole run.
fn resume_matches_uninterrupted(s: Scenario) -> Runner {
    let dir = tempfile::tempdir().unwrap();
    let ckpt = dir.path().join("run.checkpoint");

    let mut whole = Runner::new(s.clone(), None).unwrap();
    whole.run_for(0.1, |_| {}).unwrap();

    let mut first = Runner::new(s, None).unwrap();
    first.run_for(0.05, |_| {}).unwrap();
    first.save_checkpoint(&ckpt).unwrap();
    drop(first);
    let mut resumed = Runner::resume(&ckpt, None, RunOptions::default()).unwrap();
    assert_eq!(resumed.sim.step, (0.05 / resumed.derived.dt).round() as u64);
    resumed.run_for(0.05, |_| {}).unwrap();

    assert_eq!(resumed.sim.step, whole.sim.step);
    assert!(
        whole.sim.neighbours.histories().next().is_some(),
        "contacts exist"
    );
    assert_eq!(
        resumed.diagnostics.intruder_stats().len(),
        resumed.sim.intruders.len()
    );
    assert_eq!(resumed.sim.time.to_bits(), whole.sim.time.to_bits());
    assert!(
        bits(&resumed) == bits(&whole),
        "positions/velocities/histories differ"
    );
    let (sim_a, diag_a) = state_bytes(&resumed);
    let (sim_b, diag_b) = state_bytes(&whole);
    assert!(sim_a == sim_b, "simulation state differs");
    assert!(diag_a == diag_b, "diagnostics differ");
    assert_eq!(
        format!("{:?}", resumed.report()),
        format!("{:?}", whole.report())
    );

    // Resuming on another thread count gives the same bits.
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let single = one.install(|| {
        let mut r = Runner::resume(&ckpt, None, RunOptions::default()).unwrap();
        r.run_for(0.05, |_| {}).unwrap();
        r
    });
    assert!(
        state_bytes(&single) == (sim_b, diag_b),
        "1-thread resume differs"
    );
    whole
}

#[test]
fn couette_resume_is_bit_identical() {
    // With the coarse-grained observer: its sums and momentum snapshots resume too.
    let whole = resume_matches_uninterrupted(scenario(
        "scenarios/couette.toml",
        &["run.average_from=0.02", "coarse_grain.bins=16"],
    ));
    assert!(whole.report().coarse_grain.is_some_and(|cg| cg.frames > 0));
}

#[test]
fn intruder_resume_is_bit_identical_with_diagnostics() {
    let s = scenario(
        "scenarios/intruder.toml",
        &[
            "geometry.length_x_d=8.0",
            "geometry.gap_y_d=10.0",
            "geometry.depth_z_d=6.0",
            "run.average_from=0.02",
        ],
    );
    assert_eq!(s.intruder.len(), 1);
    let whole = resume_matches_uninterrupted(s);
    assert_eq!(whole.sim.intruders.len(), 1);
    assert!(!whole.diagnostics.intruder_stats()[0].series.is_empty());
    // Collision events were counted, so the partners touching at the
    // checkpoint were restored (else the resumed run counts them again).
    let events = &whole.diagnostics.intruder_stats()[0].events;
    assert!(events.upper.iter().chain(&events.lower).sum::<f64>() > 0.0);
    assert_eq!(whole.report().intruders.len(), 1);
}

#[test]
fn uniform_shear_resume_is_bit_identical() {
    // A small dense cell sheared fast: spheres cross y through the sliding
    // images within the 0.1 s, and the images' offset is part of the state.
    let s = scenario(
        "scenarios/uniform_shear.toml",
        &[
            "geometry.length_x_d=6.0",
            "geometry.gap_y_d=6.0",
            "geometry.depth_z_d=6.0",
            "packing.solids_fraction=0.4",
            "lees_edwards.shear_rate=20.0",
            "run.average_from=0.02",
        ],
    );
    let whole = resume_matches_uninterrupted(s);
    assert!(whole.sim.boundaries.domain.sliding.offset != 0.0);
    assert!(
        whole.sim.bodies.image.iter().any(|k| k[1] != 0),
        "a sphere crossed y"
    );
    assert!(whole.report().uniform_shear.is_some());
}

/// A small checkpoint file and its bytes.
fn small_checkpoint(dir: &Path) -> (PathBuf, Vec<u8>) {
    let s = scenario(
        "scenarios/couette.toml",
        &[
            "geometry.length_x_d=6.0",
            "geometry.gap_y_d=6.0",
            "geometry.depth_z_d=4.0",
        ],
    );
    let r = Runner::new(s, None).unwrap();
    let path = dir.join("small.checkpoint");
    r.save_checkpoint(&path).unwrap();
    let leftovers: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("small.checkpoint.tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary renamed: {leftovers:?}");
    let bytes = std::fs::read(&path).unwrap();
    (path, bytes)
}

fn load_bytes(dir: &Path, bytes: &[u8]) -> Result<checkpoint::CheckpointState, CheckpointError> {
    let p = dir.join("edited.checkpoint");
    std::fs::write(&p, bytes).unwrap();
    checkpoint::load(&p)
}

#[test]
fn damaged_checkpoints_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (_, bytes) = small_checkpoint(dir.path());
    assert!(load_bytes(dir.path(), &bytes).is_ok());

    let mut flipped = bytes.clone();
    let k = bytes.len() - 10;
    flipped[k] ^= 0x40;
    let e = load_bytes(dir.path(), &flipped).err().unwrap();
    assert!(matches!(e, CheckpointError::Checksum { .. }), "{e}");
    assert!(e.to_string().contains("checksum"), "{e}");

    for len in [0, 5, 14, bytes.len() / 2, bytes.len() - 1] {
        let e = load_bytes(dir.path(), &bytes[..len]).err().unwrap();
        assert!(matches!(e, CheckpointError::Truncated { .. }), "{len}: {e}");
        assert!(e.to_string().contains("truncated"), "{e}");
    }

    let mut other = bytes.clone();
    other[8..12].copy_from_slice(&99u32.to_le_bytes());
    let e = load_bytes(dir.path(), &other).err().unwrap();
    assert!(
        matches!(e, CheckpointError::Version { found: 99, .. }),
        "{e}"
    );
    let msg = e.to_string();
    assert!(
        msg.contains("version 99") && msg.contains(&format!("version {FORMAT_VERSION}")),
        "{msg}"
    );

    let mut foreign = bytes.clone();
    foreign[..4].copy_from_slice(b"RRF2");
    let e = load_bytes(dir.path(), &foreign).err().unwrap();
    assert!(matches!(e, CheckpointError::BadMagic { .. }), "{e}");
}

fn granular() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_granular"))
}

/// `granular resume --quiet --duration D CKPT --out OUT`; asserts exit 0.
fn resume_cli(ckpt: &Path, duration: &str, out: &Path) {
    let status = granular()
        .args(["resume", "--quiet", "--duration", duration])
        .arg(ckpt)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert_eq!(status.status.code(), Some(0), "{status:?}");
}

fn couette_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/couette.toml")
}

#[test]
fn cli_run_with_checkpoints_then_resume_keeps_the_recording_id() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("first.rrd");
    let ckpt = dir.path().join("run.checkpoint");
    let out = granular()
        .args([
            "run",
            "--quiet",
            "--duration",
            "0.05",
            "--checkpoint-every",
            "0.02",
        ])
        .args(["--set", "packing.growth_steps=300", "--out"])
        .arg(&rrd)
        .arg("--checkpoint")
        .arg(&ckpt)
        .arg(couette_path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{out:?}");
    let state = checkpoint::load(&ckpt).unwrap();
    let dt = granular::config::Derived::new(
        &Scenario::from_toml_str(&state.scenario_toml, "ckpt", &[]).unwrap(),
    )
    .dt;
    let every = (0.02 / dt).round() as u64;
    assert_eq!(state.sim.step % every, 0, "written at a multiple of 0.02 s");
    let at = state.sim.step;

    let resumed = dir.path().join("second.rrd");
    resume_cli(&ckpt, "0.03", &resumed);
    let a = Recording::open(&rrd).unwrap();
    let b = Recording::open(&resumed).unwrap();
    assert_eq!(a.store_id(), b.store_id());
    let s = Scenario::load(
        &couette_path(),
        &[
            "packing.growth_steps=300".into(),
            "run.duration=0.05".into(),
        ],
    )
    .unwrap();
    assert_eq!(b.store_id().1, recording_id(&s));
    // The resumed timeline starts after the checkpoint's step (no duplicate frame).
    let ke = b
        .scalar_series(granular::record::layout::scalar::ENERGY_KINETIC.path)
        .unwrap();
    let first = ke.first().expect("resumed frames").0;
    assert!(first > at as i64, "first resumed frame {first} <= {at}");
    let per_frame = (0.01 / dt).round() as i64;
    assert_eq!(
        first,
        (at as i64 / per_frame + 1) * per_frame,
        "next frame step"
    );

    // A corrupt checkpoint: exit 2 naming the problem.
    let mut bytes = std::fs::read(&ckpt).unwrap();
    let k = bytes.len() - 3;
    bytes[k] ^= 1;
    let bad = dir.path().join("bad.checkpoint");
    std::fs::write(&bad, &bytes).unwrap();
    let out = granular()
        .args(["resume", "--quiet"])
        .arg(&bad)
        .arg("--out")
        .arg(dir.path().join("never.rrd"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{out:?}");
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("checksum"),
        "{out:?}"
    );
    assert!(!dir.path().join("never.rrd").exists());
}

#[test]
fn sigint_leaves_a_resumable_checkpoint() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("interrupted.rrd");
    let ckpt = dir.path().join("interrupted.checkpoint");
    let child = granular()
        .args(["run", "--quiet", "--duration", "30"])
        .args(["--set", "packing.growth_steps=300", "--out"])
        .arg(&rrd)
        .arg("--checkpoint")
        .arg(&ckpt)
        .arg(couette_path())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let out = common::interrupt_once_written(child, &rrd);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(130), "{stdout}");
    assert!(stdout.contains("granular resume"), "{stdout}");
    let first = Recording::open(&rrd).unwrap();
    let state = checkpoint::load(&ckpt).unwrap();
    assert!(state.sim.step > 0);

    let resumed = dir.path().join("resumed.rrd");
    resume_cli(&ckpt, "0.02", &resumed);
    let second = Recording::open(&resumed).unwrap();
    assert_eq!(first.store_id(), second.store_id());
}

#[test]
fn intruder_path_continues_across_resume() {
    let dir = tempfile::tempdir().unwrap();
    let intruder = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/intruder.toml");
    let run = |duration: &str, out: &Path, extra: &[&str]| {
        let status = granular()
            .args(["run", "--quiet", "--duration", duration])
            .args(["--set", "packing.growth_steps=300"])
            .args(extra)
            .arg("--out")
            .arg(out)
            .arg(&intruder)
            .output()
            .unwrap();
        assert_eq!(status.status.code(), Some(0), "{status:?}");
    };
    let whole = dir.path().join("whole.rrd");
    run("0.1", &whole, &[]);
    let ckpt = dir.path().join("run.checkpoint");
    let first = dir.path().join("first.rrd");
    let ckpt_arg = ckpt.to_str().unwrap();
    run(
        "0.05",
        &first,
        &["--checkpoint-every", "0.025", "--checkpoint", ckpt_arg],
    );
    assert!(
        !checkpoint::load(&ckpt).unwrap().trails.is_empty(),
        "the checkpoint holds the trail"
    );
    let second = dir.path().join("second.rrd");
    resume_cli(&ckpt, "0.03", &second);
    let path = granular::record::layout::INTRUDER_PATH;
    let (w, b) = (
        Recording::open(&whole).unwrap(),
        Recording::open(&second).unwrap(),
    );
    let ke = b
        .scalar_series(granular::record::layout::scalar::ENERGY_KINETIC.path)
        .unwrap();
    let last = ke.last().expect("resumed frames").0;
    let resumed = b.line_strips_at(path, last).unwrap();
    let points: usize = resumed.iter().map(Vec::len).sum();
    let frames_after_resume = ke.len();
    assert!(
        points > frames_after_resume + 1,
        "the path starts before the resume: {points} points, {frames_after_resume} frames"
    );
    assert_eq!(
        resumed,
        w.line_strips_at(path, last).unwrap(),
        "resumed path at step {last} = uninterrupted path"
    );
}

/// A format-6 checkpoint (pools in blocks of 128) of a small bed on a floor,
/// whose blocks are now 64, is regrouped on loading and steps on to the bit.
#[test]
fn a_format_6_checkpoint_of_a_small_bed_is_regrouped_and_keeps_the_bits() {
    use granular::engine::neighbours::{FORCE_BLOCK, SMALL_BED_FORCE_BLOCK};
    let mut r = Runner::new(scenario("scenarios/annulus.toml", &[]), None).unwrap();
    r.run_for(0.02, |_| {}).unwrap();
    assert_eq!(r.sim.neighbours.block.get(), SMALL_BED_FORCE_BLOCK);
    let mut old = r.sim.clone();
    old.neighbours.regroup(SMALL_BED_FORCE_BLOCK, FORCE_BLOCK);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("format6.checkpoint");
    checkpoint::save(&path, "", &old, &r.diagnostics, &[]).unwrap();
    // The version follows the 8 magic bytes; the checksum covers the payload only.
    let mut bytes = std::fs::read(&path).unwrap();
    bytes[8..12].copy_from_slice(&6u32.to_le_bytes());
    std::fs::write(&path, &bytes).unwrap();
    let mut loaded = checkpoint::load(&path).unwrap().sim;
    assert_eq!(loaded.neighbours.block.get(), SMALL_BED_FORCE_BLOCK);
    assert_eq!(loaded.neighbours.pools.len(), r.sim.neighbours.pools.len());
    loaded.check_consistency().unwrap();
    for _ in 0..200 {
        r.sim.step().unwrap();
        loaded.step().unwrap();
    }
    assert_eq!(
        granular::bench::state_hash(&loaded),
        granular::bench::state_hash(&r.sim)
    );
}
