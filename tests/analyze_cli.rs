//! `granular analyze` on a recording written by `granular run`.

mod common;
use granular::record::reader::Recording;

#[test]
fn analyze_writes_results_with_the_same_recording_id() {
    let dir = std::env::temp_dir().join(format!("granular-analyze-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let rrd = dir.join("intruder.rrd");
    let out = common::granular(&[
        "run",
        "scenarios/intruder.toml",
        "--quiet",
        "--duration",
        "0.4",
        "--out",
        rrd.to_str().unwrap(),
        "--set",
        "packing.growth_steps=300",
        "--set",
        "run.average_from=0.1",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = common::granular(&["analyze", rrd.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("RMS Y / d") && text.contains("V_y(x) wavelength"),
        "{text}"
    );
    let analysis = dir.join("intruder.analysis.rrd");
    let a = Recording::open(&analysis).unwrap();
    let r = Recording::open(&rrd).unwrap();
    assert_eq!(a.store_id().1, r.store_id().1, "same recording id");
    let paths: Vec<String> = a.entities().into_iter().map(|e| e.path).collect();
    assert!(
        paths
            .iter()
            .any(|p| p == "/analysis/intruder/y_star_histogram"),
        "{paths:?}"
    );
    assert!(
        paths.iter().any(|p| p == "/analysis/secondary_flow/dwt/D1"),
        "{paths:?}"
    );
    let scalogram = a
        .entities()
        .into_iter()
        .find(|e| e.path == "/analysis/secondary_flow/morlet_scalogram")
        .expect("the Morlet scalogram is in the recording");
    assert!(
        scalogram.archetypes.iter().any(|x| x == "Tensor"),
        "{:?}",
        scalogram.archetypes
    );
    let bp = a
        .blueprint()
        .expect("the analysis recording has a blueprint");
    assert!(
        bp.views.iter().any(|(class, _, origin)| class == "Tensor"
            && origin == "/analysis/secondary_flow/morlet_scalogram"),
        "{:?}",
        bp.views
    );
    let numbers = std::fs::read_to_string(dir.join("intruder.analysis.toml")).unwrap();
    assert!(numbers.contains("rms_y_over_d"), "{numbers}");

    // A recording without the series: exit 2 with a message.
    let empty = dir.join("couette.rrd");
    let out = common::granular(&[
        "run",
        "scenarios/couette.toml",
        "--quiet",
        "--duration",
        "0.02",
        "--out",
        empty.to_str().unwrap(),
        "--set",
        "packing.growth_steps=300",
    ]);
    assert!(out.status.success());
    let out = common::granular(&["analyze", empty.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("nothing to analyse"));
    std::fs::remove_dir_all(&dir).ok();
}
