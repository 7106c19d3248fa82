//! Atomic file replacement, the one implementation used by the figures of this crate
//! and by every file the `asgism` binary writes.
//!
//! A file `dir/STEM.EXT` is written to a temporary `dir/.STEM.tmp-HOST-PID-N.EXT` in
//! the same directory (`HOST` the machine's host name reduced to `[A-Za-z0-9]`, at most
//! 32 characters; `PID` the writing process; `N` a counter of the process; the
//! extension is kept because the PNG encoder picks its format from it), its data
//! flushed to disk (`fsync`), then renamed onto `dir/STEM.EXT`, and the directory is
//! flushed so that the rename itself survives a crash. A reader therefore sees either
//! the previous complete file or the new complete one, never a truncated file. A write
//! that fails removes its temporary.
//!
//! A process killed mid-write leaves its temporary behind. [`clean_stale`] removes, from
//! one directory, the temporaries of this scheme (and of the older `.NAME.tmpPID`
//! scheme of asgism's CLI) whose process is gone: on this host, and no process with
//! that PID exists (`/proc/PID`, Linux). It never removes the temporary of a live
//! process, so two runs writing into the same directory at the same time do not
//! disturb each other. Where liveness cannot be told it removes nothing: on systems
//! without `/proc` (macOS, Windows, the BSDs without linprocfs), for temporaries
//! written on another host (a shared file system), and for unrecognised names. A PID
//! reused by an unrelated live process keeps a stale temporary (the safe side).
//!
//! References: POSIX `rename(2)` (atomic replacement of the destination within one
//! file system) and `fsync(2)`; flushing the directory after a rename is the
//! documented way to make the rename durable on Linux (`fsync(2)`, NOTES).

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::OnceLock;

/// The marker between the file stem and the host, PID and counter of a temporary.
const MARK: &str = ".tmp-";

/// This machine's host name reduced to `[A-Za-z0-9]` (at most 32 characters), or
/// `host` when it cannot be read.
pub fn host_tag() -> &'static str {
    static TAG: OnceLock<String> = OnceLock::new();
    TAG.get_or_init(|| {
        let raw = fs::read_to_string("/proc/sys/kernel/hostname")
            .or_else(|_| fs::read_to_string("/etc/hostname"))
            .ok()
            .or_else(|| std::env::var("HOSTNAME").ok())
            .or_else(|| std::env::var("COMPUTERNAME").ok())
            .unwrap_or_default();
        let tag: String = raw
            .chars()
            .filter(char::is_ascii_alphanumeric)
            .take(32)
            .collect();
        if tag.is_empty() {
            "host".into()
        } else {
            tag
        }
    })
}

/// A fresh temporary path beside `dest`: `.STEM.tmp-HOST-PID-N.EXT` (`.NAME.tmp-HOST-PID-N`
/// for a name without extension).
pub fn temp_path(dest: &Path) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let dir = parent(dest);
    let name = dest
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let (stem, ext) = match name.rsplit_once('.') {
        Some((s, e)) if !s.is_empty() && !e.is_empty() => (s.to_string(), format!(".{e}")),
        _ => (name.clone(), String::new()),
    };
    let pid = std::process::id();
    dir.join(format!(".{stem}{MARK}{}-{pid}-{n}{ext}", host_tag()))
}

/// The directory of `path` (`.` for a bare file name).
fn parent(path: &Path) -> &Path {
    path.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// Flushes a directory, so that a rename into it is durable. Errors are ignored: some
/// systems (Windows) cannot open a directory as a file, and the rename has happened.
fn sync_dir(dir: &Path) {
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
}

/// Flushes the finished temporary `tmp`, renames it onto `dest` and flushes the
/// directory; removes `tmp` on failure. For a temporary from [`temp_path`] that a
/// third party (such as an image encoder) wrote by path.
pub fn commit(tmp: &Path, dest: &Path) -> io::Result<()> {
    let res = (|| {
        File::open(tmp)?.sync_data()?;
        fs::rename(tmp, dest)
    })();
    match res {
        Ok(()) => {
            sync_dir(parent(dest));
            Ok(())
        }
        Err(e) => {
            let _ = fs::remove_file(tmp);
            Err(e)
        }
    }
}

/// Writes the content of `dest` through `f` (given a buffered writer) to a fresh
/// temporary beside it ([`temp_path`]), flushed to disk, and returns the temporary's
/// path for [`commit`]; removes the temporary on failure. Staging several files before
/// committing any replaces them as a set.
pub fn stage(dest: &Path, f: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> io::Result<PathBuf> {
    let tmp = temp_path(dest);
    let res = (|| {
        let file = File::create(&tmp)?;
        let mut w = BufWriter::with_capacity(1 << 16, file);
        f(&mut w)?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_data()
    })();
    match res {
        Ok(()) => Ok(tmp),
        Err(e) => {
            let _ = fs::remove_file(&tmp);
            Err(e)
        }
    }
}

/// Writes `dest` atomically through `f` (given a buffered writer to the temporary).
pub fn write_with(dest: &Path, f: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> io::Result<()> {
    let tmp = stage(dest, f)?;
    commit(&tmp, dest)
}

/// Writes `bytes` to `dest` atomically.
pub fn write_bytes(dest: &Path, bytes: &[u8]) -> io::Result<()> {
    write_with(dest, |w| w.write_all(bytes))
}

/// A temporary file name of this scheme or of the older CLI scheme, parsed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TempName {
    /// The host tag (`None` for the older scheme, which had none).
    pub host: Option<String>,
    /// The writing process.
    pub pid: u32,
}

/// Parses a directory entry's name as a temporary: `.STEM.tmp-HOST-PID-N[.EXT]`, or
/// the older `.NAME.tmpPID`. `None` for any other name.
pub fn parse_temp_name(name: &str) -> Option<TempName> {
    let rest = name.strip_prefix('.')?;
    if let Some((stem, tail)) = rest.rsplit_once(MARK) {
        if stem.is_empty() {
            return None;
        }
        let core = tail.split_once('.').map_or(tail, |(c, _)| c);
        let mut parts = core.rsplitn(3, '-');
        let (n, pid, host) = (parts.next()?, parts.next()?, parts.next()?);
        let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
        if !digits(n) || !digits(pid) || host.is_empty() {
            return None;
        }
        return Some(TempName {
            host: Some(host.to_string()),
            pid: pid.parse().ok()?,
        });
    }
    // The older CLI scheme: `.NAME.tmpPID`.
    let (stem, pid) = rest.rsplit_once(".tmp")?;
    if stem.is_empty() || pid.is_empty() || !pid.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    Some(TempName {
        host: None,
        pid: pid.parse().ok()?,
    })
}

/// Whether process `pid` exists: `Some` on systems with `/proc` (Linux), `None` where
/// it cannot be told.
pub fn pid_alive(pid: u32) -> Option<bool> {
    if !Path::new("/proc/self").exists() {
        return None;
    }
    Some(Path::new(&format!("/proc/{pid}")).exists())
}

/// Removes from `dir` (not its subdirectories) the temporaries left by processes that
/// are gone (see the module documentation for what is never removed); returns how many
/// were removed. A missing `dir` removes nothing.
pub fn clean_stale(dir: &Path) -> io::Result<usize> {
    let entries = match fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(0),
        Err(e) => return Err(e),
    };
    let me = std::process::id();
    let mut removed = 0;
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(t) = parse_temp_name(&name) else {
            continue;
        };
        let here = t.host.as_deref().is_none_or(|h| h == host_tag());
        if !here || t.pid == me || pid_alive(t.pid) != Some(false) {
            continue;
        }
        if e.file_type().map(|f| f.is_file()).unwrap_or(false) && fs::remove_file(e.path()).is_ok()
        {
            removed += 1;
        }
    }
    Ok(removed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temp_names_parse_back() {
        let p = temp_path(Path::new("d/trajectory.csv"));
        let name = p.file_name().unwrap().to_str().unwrap();
        assert!(
            name.starts_with(".trajectory.tmp-") && name.ends_with(".csv"),
            "{name}"
        );
        let t = parse_temp_name(name).unwrap();
        assert_eq!(t.pid, std::process::id());
        assert_eq!(t.host.as_deref(), Some(host_tag()));
        let bare = temp_path(Path::new("README"));
        assert!(parse_temp_name(bare.file_name().unwrap().to_str().unwrap()).is_some());
        assert_eq!(
            parse_temp_name(".summary.json.tmp4242"),
            Some(TempName {
                host: None,
                pid: 4242
            })
        );
        for other in [
            "summary.json",
            ".hidden",
            ".x.tmp",
            ".x.tmpabc",
            ".x.tmp-host-12.svg",
            ".x.tmp-host-a-1.svg",
            ".tmp-host-1-2.svg",
            "paths.svg",
        ] {
            assert_eq!(parse_temp_name(other), None, "{other}");
        }
    }

    #[test]
    fn a_failed_write_leaves_neither_file_nor_temporary() {
        let dir = std::env::temp_dir().join(format!("asgism-atomic-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let dest = dir.join("a.txt");
        fs::write(&dest, "old").unwrap();
        let r = write_with(&dest, |w| {
            w.write_all(b"new, half")?;
            Err(io::Error::other("stop"))
        });
        assert!(r.is_err());
        assert_eq!(fs::read_to_string(&dest).unwrap(), "old");
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 1);
        write_bytes(&dest, b"new").unwrap();
        assert_eq!(fs::read_to_string(&dest).unwrap(), "new");
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 1);
        fs::remove_dir_all(&dir).unwrap();
    }
}
