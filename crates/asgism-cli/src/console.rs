//! Standard output, checked. `println!` panics when stdout cannot be written (exit
//! 101 and a backtrace hint under `asgism run … | head -1`); every digest line of
//! `run`, `compare`, `report`, `sweep`, `sweep merge` and `scenario` goes through [`print()`] instead:
//!
//! * a closed pipe (`EPIPE`: the reader went away, as with `| head -1` or `| true`)
//!   ends the process quietly with status 0, as ripgrep does: the reader has what it
//!   wanted, and the result files were written before the digest is printed;
//! * any other failure (`/dev/full`: `ENOSPC`) is a one-line error, exit status 2.
//!
//! Rust ignores `SIGPIPE` in its programs, so a write to a closed pipe returns `EPIPE`
//! instead of killing the process.

use crate::UserError;
use std::io::Write;

/// The reader of standard output went away: end quietly, exit status 0.
#[derive(Debug)]
pub struct StdoutClosed;

impl std::fmt::Display for StdoutClosed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("standard output was closed")
    }
}

impl std::error::Error for StdoutClosed {}

/// Writes `text` to standard output and flushes it; see the module docs for errors.
pub fn print(text: &str) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(StdoutClosed.into()),
        Err(e) => Err(UserError(format!("cannot write to standard output: {e}")).into()),
    }
}

/// `println!` through [`print()`]: `outln!(…)?`.
#[macro_export]
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::console::print(&format!("{}\n", format_args!($($arg)*)))
    };
}
