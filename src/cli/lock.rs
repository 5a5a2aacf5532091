//! An exclusive lock on an output folder, so that two runs never write into one folder
//! at once (front from one, summary from the other).
//!
//! The lock is an OS advisory lock (`flock` on Unix) on `DIR/.bogieopt.lock`, held for as
//! long as the [`FolderLock`] lives; the OS releases it when the process ends, however it
//! ends, so a killed run never leaves the folder locked. The lock file itself stays (removing
//! it would let a third run lock a different file of the same name).

use super::usage;
use std::fs::{File, OpenOptions, TryLockError};
use std::path::Path;

pub const LOCK_FILE: &str = ".bogieopt.lock";

/// Held for the life of the value.
#[derive(Debug)]
pub struct FolderLock {
    _file: File,
}

impl FolderLock {
    /// Takes the lock of `dir` (which must exist) without waiting; another live run holding
    /// it is a user error (exit 2) naming the folder.
    pub fn acquire(dir: &Path, flag: &str) -> anyhow::Result<FolderLock> {
        let path = dir.join(LOCK_FILE);
        let file = OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&path)
            .map_err(|e| usage(format!("{flag}: cannot create the lock file {}: {e}", path.display())))?;
        match file.try_lock() {
            Ok(()) => Ok(FolderLock { _file: file }),
            Err(TryLockError::WouldBlock) => Err(usage(format!(
                "{flag}: {} is in use by another bogieopt run (it holds {}); wait for it to end or choose another folder",
                dir.display(),
                path.display()
            ))),
            Err(TryLockError::Error(e)) => Err(usage(format!("{flag}: cannot lock {}: {e}", path.display()))),
        }
    }
}
