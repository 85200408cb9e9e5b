//! The `analysis.<q>` metrics of a study: `granular analyze` of a finished
//! run's recordings (the run and its resumed continuations, merged by step),
//! written to the run's `analysis.toml` (the text `granular analyze` writes).
//! A study with such metrics records every run; recordings it does not keep
//! (`keep_recording`) are deleted once analysed.

use super::plan::{RunRef, RunStatus, Study};
use super::write_file;
use crate::analysis::input::from_recordings;
use crate::analysis::pipeline::{analyse, analysis_toml};
use crate::record::reader::Recording;
use std::path::{Path, PathBuf};

/// The file a run's analysis goes to.
pub const ANALYSIS_FILE: &str = "analysis.toml";
/// Why a run's analysis failed (the run itself is done).
pub const ANALYSIS_ERROR_FILE: &str = "analysis_error.txt";

/// True when the study asks for an `analysis.<q>` metric.
pub fn needs_analysis(study: &Study) -> bool {
    study
        .spec
        .metrics
        .iter()
        .any(|m| m.starts_with("analysis."))
}

/// The run's recordings in order: `run.rrd`, then `run.resumed-1.rrd`, `-2`,
/// ...; a killed segment is read from its `.partial.rrd` (footer-less: the
/// reader recovers its complete chunks).
pub fn recordings_of(dir: &Path) -> Vec<PathBuf> {
    std::iter::once("run".to_string())
        .chain((1..).map(|k| format!("run.resumed-{k}")))
        .map_while(|stem| segment(dir, &stem))
        .collect()
}

/// `<stem>.rrd`, else `<stem>.partial.rrd`, if either exists.
fn segment(dir: &Path, stem: &str) -> Option<PathBuf> {
    [format!("{stem}.rrd"), format!("{stem}.partial.rrd")]
        .into_iter()
        .map(|name| dir.join(name))
        .find(|p| p.exists())
}

/// The next free name for a resumed run's recording.
pub fn next_resumed_recording(dir: &Path) -> PathBuf {
    (1..)
        .map(|k| format!("run.resumed-{k}"))
        .find(|stem| segment(dir, stem).is_none())
        .map(|stem| dir.join(format!("{stem}.rrd")))
        .unwrap_or_else(|| dir.join("run.resumed.rrd"))
}

/// Analyses the run in `dir` into `analysis.toml`; a failure goes to
/// `analysis_error.txt` (the metrics are then left empty) and is returned.
pub fn analyse_run(dir: &Path) -> Result<(), String> {
    let result = (|| -> Result<String, String> {
        let files = recordings_of(dir);
        let recordings: Vec<Recording> = files
            .iter()
            .map(|f| Recording::open(f).map_err(|e| e.to_string()))
            .collect::<Result<_, _>>()?;
        let read = from_recordings(&recordings).map_err(|e| e.to_string())?;
        let results = analyse(&read.input).map_err(|e| format!("{}: {e}", dir.display()))?;
        Ok(analysis_toml(&results))
    })();
    match result {
        Ok(text) => {
            let _ = std::fs::remove_file(dir.join(ANALYSIS_ERROR_FILE));
            write_file(&dir.join(ANALYSIS_FILE), &text).map_err(|e| e.to_string())
        }
        Err(message) => {
            let _ = write_file(&dir.join(ANALYSIS_ERROR_FILE), &format!("{message}\n"));
            Err(message)
        }
    }
}

/// Deletes the run's recordings unless the study keeps them.
pub fn drop_unkept_recordings(study: &Study, run: RunRef, dir: &Path) {
    if !study.spec.keep_recording.keeps(run.replica) {
        for f in recordings_of(dir) {
            let _ = std::fs::remove_file(f);
        }
    }
}

/// Analyses the done runs of `runs` that have recordings but no analysis
/// yet (finished before the study asked for one); returns how many.
pub fn analyse_done_runs(study: &Study, runs: &[RunRef]) -> usize {
    if !needs_analysis(study) {
        return 0;
    }
    runs.iter()
        .filter(|r| study.status(**r) == RunStatus::Done)
        .map(|r| (*r, study.run_dir(*r)))
        .filter(|(_, d)| !d.join(ANALYSIS_FILE).exists() && !recordings_of(d).is_empty())
        .filter(|(r, d)| {
            let ok = analyse_run(d).is_ok();
            drop_unkept_recordings(study, *r, d);
            ok
        })
        .count()
}
