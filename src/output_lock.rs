//! Exclusive outputs: a run holds an advisory lock on `<target>.lock` for
//! each file it writes, so a second run with the same output refuses at
//! once instead of interleaving its bytes with the first one's.
//!
//! The lock is the OS's (`flock` on Unix, `LockFileEx` on Windows, through
//! `std::fs::File::try_lock`), so it goes away with the process however the
//! process ends; the lock file is removed on a clean release.

use std::fs::{File, TryLockError};
use std::path::{Path, PathBuf};

/// Why an output could not be locked.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    /// Another process holds the lock.
    #[error(
        "{target} is being written by another run (it holds {lock}); wait for that run, or give this one another output with --out FILE"
    )]
    Busy { target: PathBuf, lock: PathBuf },
    /// The lock file could not be created.
    #[error("cannot lock {target} (lock file {lock}): {source}")]
    Io {
        target: PathBuf,
        lock: PathBuf,
        source: std::io::Error,
    },
}

/// A held lock on an output path; released (and its file removed) on drop.
#[derive(Debug)]
pub struct OutputLock {
    file: File,
    path: PathBuf,
}

/// The lock file of `target`.
pub fn lock_path(target: &Path) -> PathBuf {
    let mut name = target.as_os_str().to_owned();
    name.push(".lock");
    PathBuf::from(name)
}

impl OutputLock {
    /// Locks `target` without waiting, creating its folder.
    pub fn acquire(target: &Path) -> Result<Self, LockError> {
        let lock = lock_path(target);
        let io = |source| LockError::Io {
            target: target.to_owned(),
            lock: lock.clone(),
            source,
        };
        if let Some(dir) = target.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        // A holder may remove the file between our open and our lock: retry
        // until the locked file is the one at the path.
        loop {
            let file = File::options()
                .create(true)
                .truncate(false)
                .write(true)
                .open(&lock)
                .map_err(io)?;
            match file.try_lock() {
                Ok(()) => {}
                Err(TryLockError::WouldBlock) => {
                    return Err(LockError::Busy {
                        target: target.to_owned(),
                        lock,
                    });
                }
                Err(TryLockError::Error(e)) => return Err(io(e)),
            }
            if same_file(&file, &lock) {
                return Ok(Self { file, path: lock });
            }
        }
    }
}

/// Whether the open `file` is still the file at `path`.
#[cfg(unix)]
fn same_file(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_file(_file: &File, path: &Path) -> bool {
    path.exists()
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        // Remove while still holding the lock, so no one locks a file about to vanish.
        let _ = std::fs::remove_file(&self.path);
        let _ = self.file.unlock();
    }
}
