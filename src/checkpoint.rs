//! Versioned checkpoints of a run, for restart and resume to the bit.
//!
//! A checkpoint holds the resolved scenario (TOML text), the whole
//! [`Simulation`] (bodies with wall spheres, walls, floor histories, time,
//! step, peak overlap, intruder indices, the neighbour list with its pairs,
//! history slots and pools and last contacts, the positions at the last
//! rebuild and the reach bound), the accumulated [`Diagnostics`] and the
//! recording's intruder trails (so a resumed path continues). Scratch buffers and
//! wall-clock timers are left out. No random number generator state is
//! saved: the RNG is only used for the initial packing, which a resume skips.
//!
//! File layout (little-endian):
//! `MAGIC` (8 bytes) | format version (u32) | crate version length (u32) |
//! crate version (UTF-8) | payload length (u64) | CRC32 of the payload (u32) |
//! payload (bincode). Files are written atomically ([`crate::atomic_file`]).

use crate::diagnostics::Diagnostics;
use crate::engine::Simulation;
use crate::engine::neighbours::{FORCE_BLOCK, FORCE_BLOCK_OF_FORMAT_5};
use crate::record::Trail;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// First bytes of every checkpoint file.
pub const MAGIC: &[u8; 8] = b"GRANCKPT";
/// Version of the payload layout; bumped whenever a saved struct changes.
/// 7: history pools per block of the cell's
/// [`ForceBlock`](crate::engine::neighbours::ForceBlock); formats 6 (the same
/// structs, blocks of [`FORCE_BLOCK`], 128) and 5 (blocks of 256) are read and
/// regrouped.
pub const FORMAT_VERSION: u32 = 7;
/// The older versions still read, with the block their pools were saved in.
const FORMATS_REGROUPED: [(u32, usize); 2] = [(6, FORCE_BLOCK), (5, FORCE_BLOCK_OF_FORMAT_5)];

/// Why a checkpoint could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    #[error("cannot read checkpoint {path}: {source}")]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot write checkpoint {path}: {source}")]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path} is not a granular checkpoint (wrong magic bytes)")]
    BadMagic { path: PathBuf },
    #[error(
        "checkpoint {path} has format version {found} (written by granular {writer}); this granular ({ours_crate}) reads format version {expected}"
    )]
    Version {
        path: PathBuf,
        found: u32,
        expected: u32,
        writer: String,
        ours_crate: &'static str,
    },
    #[error("checkpoint {path} is truncated: {what}")]
    Truncated { path: PathBuf, what: String },
    #[error(
        "checkpoint {path} is corrupt: checksum mismatch (stored {stored:08x}, computed {computed:08x})"
    )]
    Checksum {
        path: PathBuf,
        stored: u32,
        computed: u32,
    },
    #[error("checkpoint {path}: cannot decode the payload: {message}")]
    Decode { path: PathBuf, message: String },
    #[error("checkpoint {path}: cannot encode the state: {message}")]
    Encode { path: PathBuf, message: String },
    #[error("checkpoint {path}: its scenario is invalid: {message}")]
    Scenario { path: PathBuf, message: String },
}

/// The saved state.
#[derive(Serialize, Deserialize)]
pub struct CheckpointState {
    /// Resolved scenario, as [`crate::config::Scenario::to_toml_string`] writes it.
    pub scenario_toml: String,
    pub sim: Simulation,
    pub diagnostics: Diagnostics,
    /// Intruder trajectories of the recording (empty without one).
    pub trails: Vec<Trail>,
}

/// Borrowed form of [`CheckpointState`] for saving without copies.
#[derive(Serialize)]
struct CheckpointRef<'a> {
    scenario_toml: &'a str,
    sim: &'a Simulation,
    diagnostics: &'a Diagnostics,
    trails: &'a [Trail],
}

/// Writes a checkpoint of `sim`, `diagnostics` and the recording's intruder
/// `trails` atomically to `path`.
pub fn save(
    path: &Path,
    scenario_toml: &str,
    sim: &Simulation,
    diagnostics: &Diagnostics,
    trails: &[Trail],
) -> Result<(), CheckpointError> {
    let payload = bincode::serialize(&CheckpointRef {
        scenario_toml,
        sim,
        diagnostics,
        trails,
    })
    .map_err(|e| CheckpointError::Encode {
        path: path.to_owned(),
        message: e.to_string(),
    })?;
    let version = env!("CARGO_PKG_VERSION").as_bytes();
    let mut bytes = Vec::with_capacity(payload.len() + 64);
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    bytes.extend_from_slice(&(version.len() as u32).to_le_bytes());
    bytes.extend_from_slice(version);
    bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    bytes.extend_from_slice(&crc32fast::hash(&payload).to_le_bytes());
    bytes.extend_from_slice(&payload);

    crate::atomic_file::write(path, &bytes).map_err(|source| CheckpointError::Write {
        path: path.to_owned(),
        source,
    })
}

/// Reads and checks a checkpoint.
pub fn load(path: &Path) -> Result<CheckpointState, CheckpointError> {
    let bytes = std::fs::read(path).map_err(|source| CheckpointError::Read {
        path: path.to_owned(),
        source,
    })?;
    decode(path, &bytes)
}

/// Decodes checkpoint `bytes`; `path` names it in errors.
pub fn decode(path: &Path, bytes: &[u8]) -> Result<CheckpointState, CheckpointError> {
    let mut r = Reader { bytes, at: 0, path };
    let n = bytes.len().min(MAGIC.len());
    if bytes[..n] != MAGIC[..n] {
        return Err(CheckpointError::BadMagic {
            path: path.to_owned(),
        });
    }
    r.take(MAGIC.len(), "magic bytes")?;
    let found = r.u32("format version")?;
    let writer_len = r.u32("crate version length")? as usize;
    let writer = String::from_utf8_lossy(r.take(writer_len, "crate version")?).into_owned();
    // The block an older format's pools were saved in (none for ours).
    let saved_block = FORMATS_REGROUPED.iter().find(|f| f.0 == found).map(|f| f.1);
    if found != FORMAT_VERSION && saved_block.is_none() {
        return Err(CheckpointError::Version {
            path: path.to_owned(),
            found,
            expected: FORMAT_VERSION,
            writer,
            ours_crate: env!("CARGO_PKG_VERSION"),
        });
    }
    let len = r.u64("payload length")?;
    let stored = r.u32("checksum")?;
    let rest = bytes.len() - r.at;
    if (rest as u64) < len {
        return Err(r.truncated(&format!("payload has {rest} of {len} bytes")));
    }
    let payload = r.take(len as usize, "payload")?;
    let computed = crc32fast::hash(payload);
    if computed != stored {
        return Err(CheckpointError::Checksum {
            path: path.to_owned(),
            stored,
            computed,
        });
    }
    let mut state: CheckpointState =
        bincode::deserialize(payload).map_err(|e| CheckpointError::Decode {
            path: path.to_owned(),
            message: e.to_string(),
        })?;
    let block = state.sim.force_block();
    if let Some(saved) = saved_block {
        state.sim.neighbours.regroup(saved, block.get());
    }
    state.sim.neighbours.block = block;
    Ok(state)
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
    path: &'a Path,
}

impl<'a> Reader<'a> {
    fn truncated(&self, what: &str) -> CheckpointError {
        CheckpointError::Truncated {
            path: self.path.to_owned(),
            what: what.to_string(),
        }
    }

    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], CheckpointError> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len());
        match end {
            Some(end) => {
                let s = &self.bytes[self.at..end];
                self.at = end;
                Ok(s)
            }
            None => Err(self.truncated(&format!("ends inside the {what}"))),
        }
    }

    fn u32(&mut self, what: &str) -> Result<u32, CheckpointError> {
        let b = self.take(4, what)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    fn u64(&mut self, what: &str) -> Result<u64, CheckpointError> {
        let b = self.take(8, what)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Ok(u64::from_le_bytes(a))
    }
}
