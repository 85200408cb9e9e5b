//! granular sandbox: 3-D soft-sphere DEM of boundary-driven granular shear
//! flow (Walton–Braun / Walton contacts), recorded with Rerun.
//!
//! Data flow: [`config`] (scenario) → [`engine`] → [`diagnostics`] →
//! [`record`] → analysis. The `granular` binary is a thin layer over
//! [`runner`].

pub mod analysis;
pub mod atomic_file;
pub mod bench;
pub mod checkpoint;
pub mod cli;
pub mod config;
pub mod diagnostics;
pub mod engine;
pub mod output_lock;
pub mod record;
pub mod runner;
pub mod scenarios;
pub mod study;
pub mod theory;
pub mod thread_tuner;
