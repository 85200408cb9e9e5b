//! The cluster path on a real Slurm (issue 11): `granular study slurm
//! --submit` on the one-node cluster that `.ci/run` starts with
//! `studies/slurm-local.sh start`, waited for, and its aggregate compared
//! byte for byte with the same study run locally. Ignored by a plain
//! `cargo test` (it needs the cluster); `.ci/run` runs it with `--ignored`,
//! and it fails, saying why, when the cluster is not there.

mod common;

use common::{granular_in, smoke_study_dir as workdir};
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

fn granular(dir: &Path, args: &[&str]) -> String {
    let out = granular_in(dir, args);
    assert!(
        out.status.success(),
        "granular {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Jobs of ours still queued or running.
fn queued(ids: &[&str]) -> usize {
    let out = Command::new("squeue")
        .args(["-h", "-o", "%i", "-j", &ids.join(",")])
        .output()
        .expect("squeue runs");
    String::from_utf8_lossy(&out.stdout).lines().count()
}

#[test]
#[ignore = "needs the local Slurm cluster that .ci/run starts (bash studies/slurm-local.sh start)"]
fn study_on_slurm_equals_the_local_study() {
    let sinfo = Command::new("sinfo").args(["-h", "-o", "%T"]).output();
    let up = sinfo
        .as_ref()
        .map(|o| o.status.success() && !o.stdout.is_empty())
        .unwrap_or(false);
    assert!(
        up,
        "no Slurm cluster answers sinfo ({sinfo:?}): start one with `bash studies/slurm-local.sh start`"
    );
    let cluster = workdir();
    let out = granular(
        cluster.path(),
        &[
            "study",
            "slurm",
            "studies/smoke.toml",
            "--runs-per-task",
            "1",
            "--submit",
        ],
    );
    let line = out
        .lines()
        .find(|l| l.starts_with("submitted"))
        .expect(&out);
    let ids: Vec<&str> = line
        .split(|c: char| !c.is_ascii_digit())
        .filter(|s| !s.is_empty())
        .take(2)
        .collect();
    assert_eq!(ids.len(), 2, "{line}");
    let start = Instant::now();
    while queued(&ids) > 0 {
        assert!(
            start.elapsed() < Duration::from_secs(600),
            "jobs {ids:?} still queued after 600 s"
        );
        std::thread::sleep(Duration::from_millis(500));
    }
    let aggregate = cluster.path().join("studies/out/smoke/aggregate.csv");
    let on_cluster = std::fs::read_to_string(&aggregate).unwrap_or_else(|e| {
        let logs = cluster.path().join("studies/out/smoke");
        panic!(
            "{}: {e} (job logs under {})",
            aggregate.display(),
            logs.display()
        )
    });
    let local = workdir();
    granular(
        local.path(),
        &["study", "run", "studies/smoke.toml", "--quiet"],
    );
    granular(local.path(), &["study", "collect", "studies/smoke.toml"]);
    let here =
        std::fs::read_to_string(local.path().join("studies/out/smoke/aggregate.csv")).unwrap();
    assert_eq!(on_cluster.lines().count(), 11, "{on_cluster}");
    assert_eq!(
        on_cluster, here,
        "the cluster's aggregate differs from the local one"
    );
}
