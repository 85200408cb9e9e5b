//! Bad input: clear errors that name the key and the value, exit code 2.

mod common;
use granular::config::{ConfigError, Scenario};
use std::path::Path;

fn couette_with(overrides: &[&str]) -> Result<Scenario, ConfigError> {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Scenario::load(Path::new("scenarios/couette.toml"), &o)
}

fn message(overrides: &[&str]) -> String {
    couette_with(overrides)
        .expect_err("must be rejected")
        .to_string()
}

#[test]
fn out_of_range_values_name_key_value_and_range() {
    for (set, key, value) in [
        ("material.diameter=-0.02", "material.diameter", "-0.02"),
        ("material.restitution=1.5", "material.restitution", "1.5"),
        ("material.restitution=0.0", "material.restitution", "0"),
        ("material.friction=-0.1", "material.friction", "-0.1"),
        (
            "packing.solids_fraction=0.7",
            "packing.solids_fraction",
            "0.7",
        ),
        ("contact.k1=0.0", "contact.k1", "0"),
        (
            "contact.steps_per_collision=2.0",
            "contact.steps_per_collision",
            "2",
        ),
        ("geometry.length_x_d=1.5", "geometry.length_x_d", "1.5"),
        ("geometry.periodic=[\"w\"]", "geometry.periodic", "\"w\""),
        ("run.duration=nan", "run.duration", "NaN"),
        ("coarse_grain.width_d=-0.5", "coarse_grain.width_d", "-0.5"),
        ("coarse_grain.bins=0", "coarse_grain.bins", "0"),
    ] {
        let m = message(&[set]);
        assert!(
            m.contains(key) && m.contains(value),
            "{set}: message {m:?} must name {key} and {value}"
        );
        assert!(
            m.contains("must"),
            "{set}: message must say what is allowed: {m}"
        );
    }
}

#[test]
fn intruder_larger_than_gap_is_rejected() {
    let text = std::fs::read_to_string("scenarios/couette.toml").unwrap()
        + "\n[[intruder]]\nsize_ratio = 15.5\n";
    let err = Scenario::from_toml_str(&text, "inline", &[])
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("intruder[0].size_ratio")
            && err.contains("15.5")
            && err.contains("does not fit"),
        "{err}"
    );
}

#[test]
fn unknown_keys_and_wrong_types_name_the_key() {
    let m = message(&["material.diamter=0.02"]);
    assert!(m.contains("diamter"), "{m}");
    let m = message(&["material.density=\"heavy\""]);
    assert!(m.contains("density") || m.contains("invalid type"), "{m}");
    let text = std::fs::read_to_string("scenarios/couette.toml")
        .unwrap()
        .replace("[walls]", "[walls]\nspeed = 3");
    let m = Scenario::from_toml_str(&text, "typo.toml", &[])
        .unwrap_err()
        .to_string();
    assert!(m.contains("speed") && m.contains("typo.toml"), "{m}");
}

#[test]
fn overrides_change_values() {
    let s = couette_with(&[
        "material.friction=0.1",
        "walls.upper_velocity=0.5",
        "seed=42",
    ])
    .unwrap();
    assert_eq!(s.material.friction, 0.1);
    assert_eq!(s.walls.upper_velocity, 0.5);
    assert_eq!(s.seed, 42);
}

#[test]
fn cli_check_exits_2_with_the_key_named() {
    let dir = std::env::temp_dir().join(format!("granular-errors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let typo = dir.join("typo.toml");
    std::fs::write(
        &typo,
        std::fs::read_to_string("scenarios/couette.toml")
            .unwrap()
            .replace("friction =", "fricton ="),
    )
    .unwrap();
    let out = common::granular(&["check", typo.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("fricton"), "{err}");

    let negative = dir.join("negative.toml");
    std::fs::write(
        &negative,
        std::fs::read_to_string("scenarios/couette.toml")
            .unwrap()
            .replace("diameter = 0.02", "diameter = -0.02"),
    )
    .unwrap();
    let out = common::granular(&["check", negative.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("material.diameter") && err.contains("-0.02"),
        "{err}"
    );

    let out = common::granular(&["check", "no/such/file.toml"]);
    assert_eq!(out.status.code(), Some(2));

    let out = common::granular(&["check", "scenarios/couette.toml"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("free_spheres") && text.contains("1565"),
        "{text}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn cli_run_writes_a_recording_and_summary() {
    let dir = std::env::temp_dir().join(format!("granular-run-{}", std::process::id()));
    let out_path = dir.join("short.rrd");
    let out = common::granular(&[
        "run",
        "scenarios/couette.toml",
        "--duration",
        "0.02",
        "--quiet",
        "--set",
        "packing.growth_steps=300",
        "--out",
        out_path.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("particle-steps / s") && text.contains("largest overlap / d"),
        "{text}"
    );
    assert!(std::fs::metadata(&out_path).unwrap().len() > 10_000);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn an_output_path_that_cannot_be_written_exits_2() {
    let out = common::granular(&[
        "run",
        "scenarios/couette.toml",
        "--quiet",
        "--duration",
        "0.01",
        "--out",
        "/proc/granular-no-such-dir/run.rrd",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("/proc/granular-no-such-dir/run.rrd"), "{err}");
}

#[test]
fn coarse_grain_kernel_and_periodic_width_are_checked() {
    let m = message(&["coarse_grain.kernel=\"tophat\""]);
    assert!(
        m.contains("tophat") && m.contains("lucy") && m.contains("gaussian"),
        "{m}"
    );
    // A periodic y (no walls): the Lucy support 3.24 w must fit in half of 16 d.
    let m = message(&[
        "walls.bumpy=false",
        "geometry.periodic=[\"x\", \"y\", \"z\"]",
        "coarse_grain.width_d=3.0",
    ]);
    assert!(
        m.contains("coarse_grain.width_d") && m.contains("3") && m.contains("must be <="),
        "{m}"
    );
    couette_with(&[
        "coarse_grain.width_d=0.5",
        "coarse_grain.kernel=\"gaussian\"",
    ])
    .expect("a valid [coarse_grain]");
}

fn uniform_shear_with(overrides: &[&str]) -> String {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Scenario::load(Path::new("scenarios/uniform_shear.toml"), &o)
        .expect_err("must be rejected")
        .to_string()
}

#[test]
fn lees_edwards_errors_name_the_key_and_what_is_allowed() {
    let m = uniform_shear_with(&["lees_edwards.shear_rate=-5.0"]);
    assert!(
        m.contains("lees_edwards.shear_rate") && m.contains("-5"),
        "{m}"
    );
    let m = uniform_shear_with(&["lees_edwards.initial_temperature_star=-1.0"]);
    assert!(m.contains("lees_edwards.initial_temperature_star"), "{m}");
    // The family needs a fully periodic cell without walls or gravity.
    let m = uniform_shear_with(&["geometry.periodic=[\"x\", \"z\"]"]);
    assert!(
        m.contains("geometry.periodic") && m.contains("x, y and z"),
        "{m}"
    );
    let m = uniform_shear_with(&["walls.bumpy=true"]);
    assert!(m.contains("walls.bumpy"), "{m}");
    let m = uniform_shear_with(&["gravity=[0.0, -9.81, 0.0]"]);
    assert!(m.contains("gravity"), "{m}");
    // A [lees_edwards] table belongs to kind = "uniform_shear" only.
    let m = message(&["lees_edwards.shear_rate=5.0"]);
    assert!(
        m.contains("lees_edwards") && m.contains("uniform_shear"),
        "{m}"
    );
    // And that kind needs one.
    let text = std::fs::read_to_string("scenarios/uniform_shear.toml").unwrap();
    let without: String =
        text.split("[lees_edwards]").next().unwrap().to_string() + "[run]\nduration = 1.0\n";
    let m = Scenario::from_toml_str(&without, "inline", &[])
        .unwrap_err()
        .to_string();
    assert!(
        m.contains("lees_edwards") && m.contains("shear_rate"),
        "{m}"
    );
}
