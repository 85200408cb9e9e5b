//! Live streaming: `granular run --connect` to a headless receiver
//! (`rerun --port P --save FILE`, which saves what it receives) delivers
//! the entities and rows of the file the same run writes; a viewer that is
//! not there never stops the run.

mod common;
use granular::record::reader::Recording;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A port nothing listens on now.
fn free_port() -> u16 {
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    listener.local_addr().unwrap().port()
}

/// Runs the intruder scenario briefly, streaming to `url` and writing `out`.
fn run_connected(url: &str, out: &std::path::Path) -> std::process::Output {
    common::granular(&[
        "run",
        "scenarios/intruder.toml",
        "--quiet",
        "--duration",
        "0.2",
        "--set",
        "packing.growth_steps=300",
        "--set",
        "packing.relax_steps=300",
        "--connect",
        url,
        "--out",
        out.to_str().unwrap(),
    ])
}

#[test]
fn connect_streams_what_the_file_holds() {
    let dir = tempfile::tempdir().unwrap();
    let got = dir.path().join("got.rrd");
    let port = free_port();
    let mut receiver = Command::new(common::rerun_bin())
        .args(["--port", &port.to_string(), "--save"])
        .arg(&got)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("rerun starts");
    let start = Instant::now();
    while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "receiver never listened"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    let file = dir.path().join("sent.rrd");
    let url = format!("rerun+http://127.0.0.1:{port}/proxy");
    let out = run_connected(&url, &file);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The receiver writes as it receives; give it a moment, then stop it.
    std::thread::sleep(Duration::from_secs(2));
    common::signal(&receiver, "-INT");
    let _ = receiver.wait();
    let sent = Recording::open(&file).unwrap();
    let received = Recording::open(&got).expect("the receiver saved the stream");
    assert_eq!(received.store_id(), sent.store_id());
    let rows = |r: &Recording| {
        r.entities()
            .into_iter()
            .map(|e| (e.path, e.static_rows, e.temporal_rows))
            .collect::<Vec<_>>()
    };
    assert!(rows(&sent).len() > 20);
    assert_eq!(rows(&received), rows(&sent));
    assert_eq!(received.blueprint(), sent.blueprint());
}

#[test]
fn a_missing_viewer_never_stops_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("alone.rrd");
    let url = format!("rerun+http://127.0.0.1:{}/proxy", free_port());
    let out = run_connected(&url, &file);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rec = Recording::open(&file).unwrap();
    assert!(!rec.completeness().cut_short());
    let (ok, text) = common::rrd_verify(&file);
    assert!(ok, "{text}");
}
