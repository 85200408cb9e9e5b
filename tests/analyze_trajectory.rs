//! Issue 15: `granular analyze` on any trajectory — a LAMMPS table
//! (tests/data/lammps_intruder.txt, from bench/lammps_intruder.sh), the same
//! samples in our own format, a recording written by the official Rerun
//! Python SDK without `/scenario/derived`, and one run in two files.

mod common;
use granular::analysis::input::{TableColumns, from_recordings, from_table};
use granular::analysis::pipeline::{Headline, analyse};
use granular::analysis::synthetic::fractional_brownian_motion;
use granular::record::layout::scalar;
use granular::record::reader::Recording;
use granular::record::{Recorder, RecorderOptions};
use rand::SeedableRng;
use std::path::{Path, PathBuf};

const LAMMPS: &str = "tests/data/lammps_intruder.txt";
/// Steps between the samples of the LAMMPS table.
const LAMMPS_EVERY: u64 = 24;

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("granular-traj-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn lammps_columns() -> TableColumns {
    TableColumns {
        v_y: Some(3),
        f_y: Some(4),
        ..TableColumns::default()
    }
}

fn headline_of(text: &str) -> Headline {
    toml::from_str(text).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

#[test]
fn lammps_table_and_our_format_give_the_same_hurst_exponents() {
    let table = from_table(Path::new(LAMMPS), &lammps_columns()).unwrap();
    let series = table.input.intruder.clone().unwrap();
    assert_eq!(series.y.len(), 4097);
    // The same samples in our format: steps, sim_time, no /scenario/derived.
    let dir = temp_dir("lammps");
    let rrd = dir.join("lammps.rrd");
    let mut rec = Recorder::create_with(&rrd, RecorderOptions::new("lammps")).unwrap();
    for k in 0..series.y.len() {
        rec.set_time(k as u64 * LAMMPS_EVERY, k as f64 * series.dt)
            .unwrap();
        rec.log_scalar(scalar::INTRUDER_Y.path, series.y[k])
            .unwrap();
        rec.log_scalar(scalar::INTRUDER_V_Y.path, series.v_y[k])
            .unwrap();
        rec.log_scalar(scalar::INTRUDER_F_Y.path, series.f_y[k])
            .unwrap();
    }
    rec.finish().unwrap();
    let ours = from_recordings(&[Recording::open(&rrd).unwrap()]).unwrap();
    let i = ours.input.intruder.as_ref().unwrap();
    assert_eq!(i.y, series.y, "the samples round-trip exactly");
    // sim_time is stored in whole ns: dt agrees to 1 ns in 0.5 ms.
    assert!(
        (i.dt / series.dt - 1.0).abs() < 2e-6,
        "dt {} vs {}",
        i.dt,
        series.dt
    );
    let a = Headline::of(&analyse(&table.input).unwrap());
    let b = Headline::of(&analyse(&ours.input).unwrap());
    let (h, hw) = (a.hurst.unwrap(), a.hurst_wavelet.unwrap());
    assert!(
        (h - b.hurst.unwrap()).abs() < 1e-9,
        "spectral H {h} vs {:?}",
        b.hurst
    );
    assert!(
        (hw - b.hurst_wavelet.unwrap()).abs() < 1e-12,
        "wavelet H {hw} vs {:?}",
        b.hurst_wavelet
    );
    assert!((a.rms_v_y.unwrap() - b.rms_v_y.unwrap()).abs() < 1e-15);
    assert!(a.hurst_ci_low.unwrap() < h && h < a.hurst_ci_high.unwrap());
    eprintln!(
        "LAMMPS intruder: H spectral {h:.4} [{:.4}, {:.4}], wavelet {hw:.4} [{:.4}, {:.4}]",
        a.hurst_ci_low.unwrap(),
        a.hurst_ci_high.unwrap(),
        a.hurst_wavelet_ci_low.unwrap(),
        a.hurst_wavelet_ci_high.unwrap()
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn analyze_reads_the_lammps_table() {
    let dir = temp_dir("cli-table");
    let out = dir.join("lammps.analysis.rrd");
    let o = common::granular(&[
        "analyze",
        "--table",
        LAMMPS,
        "--vy-col",
        "3",
        "--fy-col",
        "4",
        "--velocity-scale",
        "0.32",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        stdout.contains("Hurst exponent (wavelet)") && stdout.contains("missing: Y*"),
        "{stdout}"
    );
    let text = std::fs::read_to_string(dir.join("lammps.analysis.toml")).unwrap();
    let h = headline_of(&text);
    let direct = Headline::of(
        &analyse(
            &from_table(
                Path::new(LAMMPS),
                &TableColumns {
                    velocity_scale: Some(0.32),
                    ..lammps_columns()
                },
            )
            .unwrap()
            .input,
        )
        .unwrap(),
    );
    assert_eq!(h, direct, "the TOML headline is the library's");
    assert_eq!(
        Recording::open(&out).unwrap().store_id().1,
        "table:lammps_intruder.txt"
    );
    // A bad column: exit 2, the file and the column named.
    let o = common::granular(&[
        "analyze",
        "--table",
        LAMMPS,
        "--y-col",
        "9",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("lammps_intruder.txt line 2") && stderr.contains("y column 9"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A Python with the rerun SDK: `$GRANULAR_PYTHON`, else the venv `.ci/run`
/// makes (`~/.cache/rerun-sdk-0.36.3`), else `python3`.
fn sdk_python() -> PathBuf {
    if let Some(p) = std::env::var_os("GRANULAR_PYTHON") {
        return p.into();
    }
    let venv = std::env::var_os("HOME")
        .map(|h| PathBuf::from(h).join(".cache/rerun-sdk-0.36.3/bin/python3"))
        .filter(|p| p.exists());
    venv.unwrap_or_else(|| "python3".into())
}

/// fBm samples of H = 0.75 written to `path` by the official Python SDK, on
/// the sim_time timeline only (0.01 s apart), with nothing else.
fn write_with_python_sdk(path: &Path, y: &[f64]) {
    let values = path.with_extension("txt");
    std::fs::write(
        &values,
        y.iter().map(|v| format!("{v:e}\n")).collect::<String>(),
    )
    .unwrap();
    let script = r#"
import sys, rerun as rr
values = [float(v) for v in open(sys.argv[1])]
rr.init("sdk_fbm", recording_id="sdk-fbm-075", spawn=False)
rr.save(sys.argv[2])
for k, v in enumerate(values):
    rr.set_time("sim_time", duration=0.01 * k)
    rr.log("/scalars/intruder/y", rr.Scalars(v))
"#;
    let o = std::process::Command::new(sdk_python())
        .args([
            "-c",
            script,
            values.to_str().unwrap(),
            path.to_str().unwrap(),
        ])
        .output()
        .expect("python3 runs");
    assert!(
        o.status.success(),
        "the rerun SDK (pip install rerun-sdk) wrote the file: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn analyze_passes_on_an_sdk_recording_without_scenario_derived() {
    let dir = temp_dir("sdk");
    let rrd = dir.join("sdk_fbm.rrd");
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(75);
    let y = fractional_brownian_motion(&mut rng, 16384, 0.75, 1e-4).unwrap();
    write_with_python_sdk(&rrd, &y);
    let o = common::granular(&["analyze", rrd.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(stdout.contains("missing: /scenario/derived"), "{stdout}");
    let text = std::fs::read_to_string(dir.join("sdk_fbm.analysis.toml")).unwrap();
    let h = headline_of(&text);
    // One realisation: the wavelet H within 3 of its standard errors (~0.016) of 0.75.
    let hw = h.hurst_wavelet.unwrap();
    assert!((hw - 0.75).abs() < 0.05, "wavelet H {hw}");
    assert!(h.hurst_wavelet_ci_low.unwrap() < hw && hw < h.hurst_wavelet_ci_high.unwrap());
    // dt = 0.01 s from sim_time: the default band ends at 1/(20 dt) = 5 Hz.
    let value: toml::Value = toml::from_str(&text).unwrap();
    let band = value["intruder"]["spectrum"]["band"].as_array().unwrap();
    let f_high = band[1].as_float().unwrap();
    assert!((f_high - 5.0).abs() < 1e-9, "band {band:?}");
    assert_eq!(
        Recording::open(&dir.join("sdk_fbm.analysis.rrd"))
            .unwrap()
            .store_id()
            .1,
        "sdk-fbm-075"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// One run in two files: frames 0..300 and, resumed from frame 200, 200..500.
#[test]
fn analyze_takes_a_run_and_its_resumed_file() {
    let dir = temp_dir("resumed");
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let y = fractional_brownian_motion(&mut rng, 500, 0.6, 1e-4).unwrap();
    let write = |path: &Path, frames: std::ops::Range<usize>| {
        let mut rec = Recorder::create_with(path, RecorderOptions::new("one-run")).unwrap();
        for k in frames {
            rec.set_time(k as u64 * 5, k as f64 * 0.01).unwrap();
            rec.log_scalar(scalar::INTRUDER_Y.path, y[k]).unwrap();
        }
        rec.finish().unwrap();
    };
    let (full, first, resumed) = (
        dir.join("full.rrd"),
        dir.join("run.rrd"),
        dir.join("run.from1000.rrd"),
    );
    write(&full, 0..500);
    write(&first, 0..300);
    write(&resumed, 200..500);
    let o = common::granular(&[
        "analyze",
        first.to_str().unwrap(),
        resumed.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = common::granular(&["analyze", full.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let two = std::fs::read_to_string(dir.join("run.analysis.toml")).unwrap();
    let one = std::fs::read_to_string(dir.join("full.analysis.toml")).unwrap();
    assert_eq!(two, one, "same numbers from the two files as from the one");
    std::fs::remove_dir_all(&dir).ok();
}
