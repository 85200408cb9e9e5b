//! `granular repair FILE`: a cut-short recording (a killed run's
//! `.partial.rrd`) rewritten as a complete one, which `rerun rrd verify`
//! accepts: every complete message, in order, then rerun's footer.

use super::CliError;
use crate::record::reader::{self, ReadError};
use std::path::{Path, PathBuf};

/// The default output: `X.rrd` for `X.partial.rrd`, else `X.repaired.rrd`.
pub fn default_output(file: &Path) -> PathBuf {
    let name = file.file_name().and_then(|n| n.to_str()).unwrap_or("");
    match name.strip_suffix(".partial.rrd") {
        Some(stem) => file.with_file_name(format!("{stem}.rrd")),
        None => file.with_extension("repaired.rrd"),
    }
}

/// Rewrites `file` to `out` (or [`default_output`]).
pub fn repair(file: &Path, out: Option<&Path>) -> Result<(), CliError> {
    let out = out.map_or_else(|| default_output(file), Path::to_owned);
    if out == file {
        return Err(CliError::BadArgument(format!(
            "repair {}: --out must differ from the file repaired",
            file.display()
        )));
    }
    let (messages, completeness) = reader::read_messages(file)?;
    if completeness.chunks == 0 {
        return Err(CliError::Read(ReadError::NoRecording {
            path: file.to_owned(),
            stores: 0,
        }));
    }
    write_messages(&out, messages).map_err(|e| {
        CliError::BadArgument(format!("repair: cannot write {}: {e}", out.display()))
    })?;
    println!("{}: {completeness}", file.display());
    println!("repaired             {}", out.display());
    Ok(())
}

/// Writes `messages` with rerun's file writer (footer included) at a
/// temporary name beside `out`, then renames it.
fn write_messages(
    out: &Path,
    messages: Vec<rerun::log::LogMsg>,
) -> Result<(), Box<dyn std::error::Error>> {
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    let tmp = crate::record::partial_path(out);
    let sink = rerun::sink::FileSink::new(&tmp)?;
    for msg in messages {
        sink.send(msg);
    }
    sink.flush_blocking(std::time::Duration::from_secs(600))?;
    drop(sink);
    std::fs::rename(&tmp, out)?;
    Ok(())
}
