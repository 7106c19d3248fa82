//! Writing results: every file goes to a temporary name and is renamed into place, so
//! an interrupted run leaves either the previous file or the complete new one. The
//! implementation (temporary names, `fsync` of file and directory, the cleanup of
//! temporaries of killed runs) is [`asgism_plot::atomic`], shared with the figures.

use anyhow::{Context, Result};
use asgism_plot::atomic;
use std::io::Write;
use std::path::Path;

/// Writes `path` atomically through `f`.
pub fn write_atomic(
    path: &Path,
    f: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<()> {
    atomic::write_with(path, f).with_context(|| format!("cannot write {}", path.display()))
}

/// Writes a string atomically.
pub fn write_string(path: &Path, s: &str) -> Result<()> {
    write_atomic(path, |w| w.write_all(s.as_bytes()))
}

/// Creates `dir` if needed and removes the temporaries left there by killed earlier
/// runs whose process is gone ([`atomic::clean_stale`]; a live run's are kept).
/// Every command that writes a directory calls it first.
pub fn prepare_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    // A directory that cannot be listed is reported when the first file is written.
    let _ = atomic::clean_stale(dir);
    Ok(())
}
