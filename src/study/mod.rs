//! Studies: ensembles and parameter sweeps of one scenario
//! (`granular study run|collect`).
//!
//! [`spec`] reads the study file, [`plan`] expands it into points ×
//! replicas and validates every run's scenario, [`run`] executes the runs
//! (several at once, resumable), [`collect`] aggregates their metrics,
//! [`figures`] and [`recording`] plot them (SVG/PNG and `study.rrd`) and
//! [`slurm`] writes job scripts for a cluster.

pub mod analysis;
pub mod archive;
pub mod collect;
pub mod figures;
pub mod fit;
pub mod plan;
pub mod recording;
pub mod report;
pub mod run;
pub mod slurm;
pub mod spec;
pub mod verification;

pub use plan::{RunRef, RunStatus, Study};
pub use spec::StudySpec;

use crate::config::ConfigError;
use std::path::PathBuf;

/// Why a study cannot be read, planned, run or collected.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    #[error("cannot read {path}: {source}")]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot write {path}: {source}")]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("study {path}: {message}")]
    Parse { path: PathBuf, message: String },
    #[error("study key {key} = {value}: expected {allowed}")]
    Invalid {
        key: String,
        value: String,
        allowed: String,
    },
    /// A run's scenario (base file, `set`, axis values) is invalid.
    #[error("{context}: {source}")]
    Scenario {
        context: String,
        source: ConfigError,
    },
    #[error("{0}")]
    BadArgument(String),
    /// Stopped by SIGINT/SIGTERM; interrupted runs left checkpoints.
    #[error("study interrupted: {0}")]
    Interrupted(String),
}

impl StudyError {
    pub(crate) fn invalid(key: &str, value: impl std::fmt::Display, allowed: &str) -> Self {
        Self::Invalid {
            key: key.to_string(),
            value: value.to_string(),
            allowed: allowed.to_string(),
        }
    }

    /// True for errors in the study's input (exit status 2).
    pub fn is_bad_input(&self) -> bool {
        !matches!(self, Self::Write { .. } | Self::Interrupted(_))
    }
}

/// Writes `text` to `path` atomically (a temporary file, then a rename),
/// naming the path on failure.
pub(crate) fn write_file(path: &std::path::Path, text: &str) -> Result<(), StudyError> {
    crate::atomic_file::write(path, text.as_bytes()).map_err(|source| StudyError::Write {
        path: path.to_owned(),
        source,
    })
}

/// Reads `path`, naming it on failure.
pub(crate) fn read_file(path: &std::path::Path) -> Result<String, StudyError> {
    std::fs::read_to_string(path).map_err(|source| StudyError::Read {
        path: path.to_owned(),
        source,
    })
}

/// Creates `dir` and its parents, naming it on failure.
pub(crate) fn create_dir(dir: &std::path::Path) -> Result<(), StudyError> {
    std::fs::create_dir_all(dir).map_err(|source| StudyError::Write {
        path: dir.to_owned(),
        source,
    })
}
