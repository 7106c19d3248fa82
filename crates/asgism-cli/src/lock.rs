//! An exclusive advisory lock on an output directory, so that two `asgism` processes
//! never write into one directory at once (two `asgism sweep --resume` of one shard
//! started together would otherwise lose one process's rows to an unlinked file).
//!
//! The lock is `flock(2)` (`LOCK_EX | LOCK_NB`, through [`std::fs::File::try_lock`]) on
//! the file `DIR/.asgism.lock`, opened for writing. The kernel releases it when the
//! process ends, however it ends (a SIGKILL, a lost node), so a lock file left by a
//! dead process never blocks: the next process locks it and writes its own PID into
//! it. The PID in the file (and the command, `PID COMMAND`) is only for the message of a second process ("in use by
//! PID N"); the lock itself is the kernel's.
//!
//! The holder removes the file when it lets go ([`DirLock`]'s `Drop`), while it still
//! holds the lock, so a command that ends normally leaves no `.asgism.lock` behind. A
//! process that opened the old file just before it was removed may then lock that
//! unlinked file; so after taking the lock, a process checks that the path still names
//! the file it locked (same device and inode) and otherwise starts over on the new path.
//! Two processes thus never both hold "the" lock of a directory.
//!
//! On NFS, Linux emulates `flock` with byte-range (`fcntl`) locks held by the server,
//! which is why the file is opened for writing: a shard directory on a cluster's
//! shared filesystem is locked across nodes too, as long as the server supports
//! locking (NFSv4, or NFSv3 with `lockd`; a mount with `nolock` gives local locks only).

use crate::UserError;
use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::Path;

/// The name of the lock file inside a locked directory.
pub const LOCK_FILE: &str = ".asgism.lock";

/// An exclusive lock on a directory, held until dropped (or the process ends).
#[derive(Debug)]
pub struct DirLock {
    // Held for its lock; closing the file releases it.
    _file: File,
    /// The lock file, removed on drop.
    path: std::path::PathBuf,
}

impl Drop for DirLock {
    /// Removes the lock file while the lock is still held (then the file closes and
    /// the lock goes with it). A removal that fails leaves the file, which never blocks.
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// Whether `path` still names the open `file` (same device and inode).
#[cfg(unix)]
fn same_file(path: &Path, file: &File) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (std::fs::metadata(path), file.metadata()) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

/// Elsewhere: whether the path still exists.
#[cfg(not(unix))]
fn same_file(path: &Path, _file: &File) -> bool {
    path.exists()
}

/// Takes the exclusive lock on `dir` (which must exist) for `what` (e.g. "sweep"), or
/// fails at once with a one-line [`UserError`] naming the process that holds it.
pub fn lock_dir(dir: &Path, what: &str) -> Result<DirLock, UserError> {
    // The file may be removed by its holder between our open and our lock; then
    // start over (a few times: each round needs another process to let go).
    for _ in 0..16 {
        if let Some(lock) = try_lock_dir(dir, what)? {
            return Ok(lock);
        }
    }
    Err(UserError(format!(
        "{}: cannot lock the output directory: its lock file keeps being replaced",
        dir.join(LOCK_FILE).display()
    )))
}

/// One attempt of [`lock_dir`]: `None` when the locked file was no longer the one at
/// the path.
fn try_lock_dir(dir: &Path, what: &str) -> Result<Option<DirLock>, UserError> {
    let path = dir.join(LOCK_FILE);
    let io = |e: std::io::Error| {
        UserError(format!(
            "{}: cannot lock the output directory: {e}",
            path.display()
        ))
    };
    let mut file = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .map_err(io)?;
    match file.try_lock() {
        Ok(()) => {}
        Err(TryLockError::WouldBlock) => {
            let mut text = String::new();
            let _ = file.read_to_string(&mut text);
            // The holder wrote "PID COMMAND" (older versions: "PID").
            let mut words = text.split_whitespace();
            let holder = match words.next().map(str::parse::<u32>) {
                Some(Ok(pid)) => format!("PID {pid}"),
                _ => "another process".to_string(),
            };
            let theirs = words.collect::<Vec<_>>().join(" ");
            let theirs = if theirs.is_empty() {
                "command"
            } else {
                theirs.as_str()
            };
            return Err(UserError(format!(
                "{}: in use by {holder} (another asgism {} writes there); wait for it to end or choose another --out",
                dir.display(),
                asgism_sim::input::printable(theirs)
            )));
        }
        Err(TryLockError::Error(e)) => return Err(io(e)),
    }
    if !same_file(&path, &file) {
        return Ok(None);
    }
    // Ours now: record our PID for the message of a second process.
    let pid = std::process::id();
    (|| -> std::io::Result<()> {
        file.set_len(0)?;
        file.seek(SeekFrom::Start(0))?;
        writeln!(file, "{pid} {what}")?;
        file.flush()
    })()
    .map_err(io)?;
    Ok(Some(DirLock { _file: file, path }))
}
