//! `granular theory uniform-shear`: the kinetic theory of steady simple
//! shear (Lun et al. 1984) tabulated on a grid of nu and e, or beside a
//! uniform-shear study's means.

use super::CliError;
use crate::study::Study;
use crate::study::verification::{markdown, study_rows, theory_grid, write_outputs};
use crate::theory::RadialDistribution;
use clap::Subcommand;
use std::path::PathBuf;

#[derive(Subcommand, Debug)]
pub enum TheoryCommand {
    /// T*, tau/p, p* and the collision frequency of smooth inelastic spheres in
    /// steady simple shear (Lun, Savage, Jeffrey & Chepurniy 1984); with
    /// --study, beside the study's mean ± s.e. and their ratio.
    UniformShear(UniformShearArgs),
}

/// Arguments of `granular theory uniform-shear`.
#[derive(clap::Args, Debug, Clone)]
pub struct UniformShearArgs {
    /// Solids fractions (comma-separated), each in (0, 0.6].
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "0.05,0.1,0.2,0.3,0.4,0.5"
    )]
    pub nu: Vec<f64>,
    /// Normal restitution coefficients (comma-separated), each in (0, 1).
    #[arg(long, value_delimiter = ',', default_value = "0.9")]
    pub e: Vec<f64>,
    /// Radial distribution at contact.
    #[arg(long, value_enum, default_value = "carnahan-starling")]
    pub g0: RadialDistribution,
    /// A uniform-shear study (TOML): its points replace --nu and --e.
    #[arg(long)]
    pub study: Option<PathBuf>,
    /// Allowed |simulation / theory - 1| marked in the table.
    #[arg(long, default_value_t = 0.15)]
    pub tolerance: f64,
    /// Write uniform_shear_theory.csv and figures/ here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write the Markdown table to this file (else to standard output).
    #[arg(long)]
    pub markdown: Option<PathBuf>,
}

fn check_values(
    key: &str,
    values: &[f64],
    ok: impl Fn(f64) -> bool,
    allowed: &str,
) -> Result<(), CliError> {
    match values.iter().find(|&&v| !ok(v)) {
        Some(v) => Err(CliError::BadArgument(format!(
            "{key} = {v}: expected {allowed}"
        ))),
        None => Ok(()),
    }
}

pub fn execute(command: TheoryCommand) -> Result<(), CliError> {
    let TheoryCommand::UniformShear(args) = command;
    check_values(
        "--nu",
        &args.nu,
        |v| v > 0.0 && v <= 0.6,
        "a solids fraction in (0, 0.6]",
    )?;
    check_values(
        "--e",
        &args.e,
        |v| v > 0.0 && v < 1.0,
        "a restitution in (0, 1) (at e = 1 nothing dissipates)",
    )?;
    let rows = match &args.study {
        Some(path) => study_rows(&Study::load(path)?, args.g0)?,
        None => theory_grid(&args.nu, &args.e, args.g0),
    };
    if let Some(dir) = &args.out {
        write_outputs(&rows, dir)?;
    }
    let table = markdown(&rows, args.g0, args.tolerance);
    match &args.markdown {
        Some(path) => crate::atomic_file::write(path, table.as_bytes())
            .map_err(|e| CliError::BadArgument(format!("cannot write {}: {e}", path.display())))?,
        None => print!("{table}"),
    }
    Ok(())
}
