//! Issue 15: the analysis inputs of any trajectory — one run's recordings
//! merged by step, a recording without `/scenario/derived`, plain tables.

use granular::analysis::input::{Delimiter, InputError, TableColumns, from_recordings, from_table};
use granular::analysis::pipeline::{Headline, analyse};
use granular::record::layout::{self, scalar};
use granular::record::reader::Recording;
use granular::record::{Recorder, RecorderOptions};
use std::path::{Path, PathBuf};

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("granular-input-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Frame `k` of the reference run: steps 10 k, Y, Y*, V_y [m/s], F_y [N].
fn frame(k: u64) -> [f64; 4] {
    let x = k as f64;
    [
        0.16 + 1e-3 * (0.37 * x).sin(),
        0.5 + 0.1 * (0.11 * x).cos(),
        0.032 * (0.05 * x).sin(),
        if k.is_multiple_of(3) {
            0.0
        } else {
            2.0 + x * 1e-3
        },
    ]
}

const DT_S: f64 = 2.0e-5;
const FRAME_STEPS: u64 = 10;

/// A recording of frames `frames` with id `id`; frames from `garbage_from` on hold wrong values.
fn write_run(
    path: &Path,
    id: &str,
    frames: std::ops::Range<u64>,
    garbage_from: u64,
    derived: bool,
) {
    let mut rec = Recorder::create_with(path, RecorderOptions::new(id)).unwrap();
    if derived {
        rec.log_scenario(
            "name = \"t\"",
            &[
                ("dt_s", DT_S),
                ("diameter_m", 0.02),
                ("velocity_scale_m_per_s", 0.32),
                ("force_scale_n", 0.5),
            ],
        )
        .unwrap();
    }
    for k in frames {
        let step = k * FRAME_STEPS;
        rec.set_time(step, step as f64 * DT_S).unwrap();
        let bad = if k >= garbage_from { 1.0 } else { 0.0 };
        let f = frame(k);
        let entities = [
            scalar::INTRUDER_Y.path,
            scalar::INTRUDER_Y_STAR.path,
            scalar::INTRUDER_V_Y.path,
            scalar::INTRUDER_F_Y.path,
        ];
        for (e, v) in entities.iter().zip(f) {
            rec.log_scalar(e, v + bad).unwrap();
        }
    }
    rec.finish().unwrap();
}

fn open(paths: &[&Path]) -> Vec<Recording> {
    paths.iter().map(|p| Recording::open(p).unwrap()).collect()
}

#[test]
fn a_resumed_run_merges_to_the_uninterrupted_one() {
    let dir = temp_dir("merge");
    let (full, first, resumed) = (
        dir.join("full.rrd"),
        dir.join("run.rrd"),
        dir.join("run.from2000.rrd"),
    );
    write_run(&full, "run-a", 0..400, u64::MAX, true);
    // Checkpoint at frame 200 (step 2000); the interrupted file went on to
    // frame 300 with frames the resumed file replaces (garbage here, so a
    // merge that kept them would differ).
    write_run(&first, "run-a", 0..300, 200, true);
    write_run(&resumed, "run-a", 200..400, u64::MAX, true);
    let one = from_recordings(&open(&[&full])).unwrap();
    let two = from_recordings(&open(&[&first, &resumed])).unwrap();
    assert_eq!(two, one, "merged input equals the uninterrupted file's");
    assert_eq!(one.last_step, 399 * FRAME_STEPS as i64);
    let i = one.input.intruder.as_ref().unwrap();
    assert_eq!(i.y.len(), 400);
    assert!(
        (i.dt - DT_S * FRAME_STEPS as f64).abs() < 1e-15,
        "dt = dt_s x 10 steps: {}",
        i.dt
    );
    // V_y / U and F_y / force scale.
    assert!((i.v_y[7] - frame(7)[2] / 0.32).abs() < 1e-12);
    assert!((i.f_y[7] - frame(7)[3] / 0.5).abs() < 1e-12);
    // The interrupted file alone holds the garbage frames: it must differ.
    let alone = from_recordings(&open(&[&first])).unwrap();
    assert!((alone.input.intruder.unwrap().y[250] - frame(250)[0] - 1.0).abs() < 1e-12);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn files_of_different_runs_are_refused() {
    let dir = temp_dir("ids");
    let (a, b) = (dir.join("a.rrd"), dir.join("b.rrd"));
    write_run(&a, "run-a", 0..40, u64::MAX, true);
    write_run(&b, "run-b", 40..80, u64::MAX, true);
    let e = from_recordings(&open(&[&a, &b])).unwrap_err();
    assert!(matches!(e, InputError::OtherRun { .. }), "{e}");
    assert!(
        e.to_string().contains("b.rrd") && e.to_string().contains("run-b"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_recording_with_only_y_takes_dt_from_sim_time_and_names_what_is_missing() {
    let dir = temp_dir("only-y");
    let path = dir.join("y.rrd");
    let mut rec = Recorder::create_with(&path, RecorderOptions::new("only-y")).unwrap();
    for k in 0..512u64 {
        rec.set_time(k * 7, k as f64 * 0.01).unwrap();
        rec.log_scalar(scalar::INTRUDER_Y.path, frame(k)[0])
            .unwrap();
    }
    rec.finish().unwrap();
    let r = from_recordings(&open(&[&path])).unwrap();
    let i = r.input.intruder.as_ref().unwrap();
    assert!((i.dt - 0.01).abs() < 1e-9, "dt from sim_time: {}", i.dt);
    assert!(i.v_y.is_empty() && i.f_y.is_empty() && i.y_star.is_empty());
    for m in [
        layout::SCENARIO_DERIVED,
        scalar::INTRUDER_V_Y.path,
        scalar::INTRUDER_F_Y.path,
        scalar::INTRUDER_Y_STAR.path,
        layout::SECONDARY_VY_OF_X,
    ] {
        assert!(
            r.missing.iter().any(|x| x.starts_with(m)),
            "{m} in {:?}",
            r.missing
        );
    }
    // What is there is analysed (this used to fail in rms of an empty V_y).
    let results = analyse(&r.input).unwrap();
    let h = Headline::of(&results);
    assert!(
        h.rms_y_over_d.is_some() && h.hurst_wavelet.is_some() && h.rms_v_y.is_none(),
        "{h:?}"
    );
    assert!(
        results.missing.iter().any(|m| m.starts_with("RMS V_y")),
        "{:?}",
        results.missing
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn non_uniform_sampling_is_refused_with_where() {
    let dir = temp_dir("gap");
    let path = dir.join("gap.rrd");
    let mut rec = Recorder::create_with(&path, RecorderOptions::new("gap")).unwrap();
    for k in (0..64u64).filter(|k| *k != 30) {
        rec.set_time(k, k as f64 * 0.01).unwrap();
        rec.log_scalar(scalar::INTRUDER_Y.path, frame(k)[0])
            .unwrap();
    }
    rec.finish().unwrap();
    let e = from_recordings(&open(&[&path])).unwrap_err();
    let text = e.to_string();
    assert!(matches!(e, InputError::NonUniform { at: 30, .. }), "{text}");
    assert!(
        text.contains("gap.rrd") && text.contains("sim_time"),
        "{text}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A table of `rows` lines `t y vy fy` at spacing 0.5 ms with a header.
fn write_table(path: &Path, rows: usize, sep: &str) {
    let mut text = "# a tracked bead\ntime,y,vy,fy\n".replace(',', sep);
    for k in 0..rows {
        let f = frame(k as u64);
        text.push_str(
            &[k as f64 * 5e-4, f[0], f[2], f[3]]
                .map(|v| format!("{v:.9e}"))
                .join(sep),
        );
        text.push('\n');
    }
    std::fs::write(path, text).unwrap();
}

#[test]
fn tables_are_read_in_csv_and_whitespace() {
    let dir = temp_dir("table");
    for (name, sep, delimiter) in [
        ("t.csv", ",", Delimiter::Auto),
        ("t.txt", "  ", Delimiter::Auto),
        ("t.ssv", ";", Delimiter::Char(';')),
    ] {
        let path = dir.join(name);
        write_table(&path, 100, sep);
        let columns = TableColumns {
            v_y: Some(3),
            f_y: Some(4),
            delimiter,
            velocity_scale: Some(0.32),
            ..TableColumns::default()
        };
        let r = from_table(&path, &columns).unwrap();
        let i = r.input.intruder.unwrap();
        assert_eq!(i.y.len(), 100, "{name}");
        assert!((i.dt - 5e-4).abs() < 1e-12, "{name}: dt {}", i.dt);
        assert!(
            (i.y[9] - frame(9)[0]).abs() < 1e-9 && (i.v_y[9] - frame(9)[2] / 0.32).abs() < 1e-9,
            "{name}"
        );
        assert!((i.f_y[10] - frame(10)[3]).abs() < 1e-9, "{name}");
        assert_eq!(r.last_step, 99);
    }
    // Y and time in other columns (swapped).
    let path = dir.join("swapped.txt");
    std::fs::write(
        &path,
        (0..20)
            .map(|k| format!("{} {}\n", 0.1 + k as f64, 0.5 * k as f64))
            .collect::<String>(),
    )
    .unwrap();
    let r = from_table(
        &path,
        &TableColumns {
            time: 2,
            y: 1,
            ..TableColumns::default()
        },
    )
    .unwrap();
    let i = r.input.intruder.unwrap();
    assert!((i.dt - 0.5).abs() < 1e-12 && (i.y[3] - 3.1).abs() < 1e-12);
    assert!(
        r.missing.iter().any(|m| m.starts_with("V_y")),
        "{:?}",
        r.missing
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_tables_name_the_file_line_and_column() {
    let dir = temp_dir("bad-table");
    let path = dir.join("bad.txt");
    let cols = TableColumns {
        v_y: Some(3),
        ..TableColumns::default()
    };
    let check = |text: &str, columns: &TableColumns, wanted: &[&str]| {
        std::fs::write(&path, text).unwrap();
        let e = from_table(&path, columns).unwrap_err().to_string();
        for w in wanted {
            assert!(e.contains(w), "{w:?} in {e:?}");
        }
    };
    let rows = |n: usize| (0..n).map(|k| format!("{k} 0.1 0.2\n")).collect::<String>();
    check(
        &(rows(20) + "20 0.1 oops\n"),
        &cols,
        &["bad.txt line 21", "v_y column 3", "\"oops\""],
    );
    check(
        &(rows(20) + "20 0.1\n"),
        &cols,
        &["line 21", "2 column(s)", "v_y column 3"],
    );
    check(&rows(10), &cols, &["bad.txt", "10 data row(s)", "16"]);
    check(
        &(rows(20) + "25 0.1 0.2\n"),
        &cols,
        &[
            "bad.txt",
            "time column",
            "not uniformly sampled",
            "spacing 6 at sample 20",
        ],
    );
    check(
        &rows(20),
        &TableColumns {
            y: 0,
            ..TableColumns::default()
        },
        &["y column 0", "from 1"],
    );
    check(
        &rows(20),
        &TableColumns {
            diameter: Some(-1.0),
            ..TableColumns::default()
        },
        &["diameter = -1", "> 0"],
    );
    let e = from_table(&dir.join("none.txt"), &cols)
        .unwrap_err()
        .to_string();
    assert!(e.contains("cannot read") && e.contains("none.txt"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}
