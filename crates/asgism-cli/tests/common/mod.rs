//! Running the `asgism` binary from the CLI integration tests: the one helper module
//! every `crates/asgism-cli/tests/*.rs` file shares (`mod common;`).

// Each test file is its own crate and uses only part of this module.
#![allow(dead_code)]

use std::path::Path;
use std::process::{Command, Output};

/// The binary under test.
pub const BIN: &str = env!("CARGO_BIN_EXE_asgism");

/// Scheduler variables that would make a sweep a shard; cleared for every child.
pub const SHARD_VARS: [&str; 4] = [
    "SLURM_ARRAY_TASK_ID",
    "SLURM_ARRAY_TASK_COUNT",
    "SLURM_ARRAY_TASK_MIN",
    "JOB_COMPLETION_INDEX",
];

/// A command for the binary, with the scheduler variables of the test environment
/// cleared (so that no test runs as a shard by accident).
pub fn command() -> Command {
    let mut cmd = Command::new(BIN);
    for v in SHARD_VARS {
        cmd.env_remove(v);
    }
    cmd
}

/// The finished process, with its output decoded.
pub struct Run {
    /// Exit status (`None` if killed by a signal).
    pub code: Option<i32>,
    /// Standard output.
    pub stdout: String,
    /// Standard error.
    pub stderr: String,
}

impl Run {
    /// From a finished process.
    pub fn from_output(out: &Output) -> Run {
        Run {
            code: out.status.code(),
            stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
            stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        }
    }

    /// Exit status and both streams, for assertion messages.
    pub fn describe(&self) -> String {
        format!(
            "exit {:?}\n--- stdout\n{}\n--- stderr\n{}",
            self.code, self.stdout, self.stderr
        )
    }

    /// Asserts the exit status.
    pub fn assert_code(&self, code: i32) -> &Self {
        assert_eq!(
            self.code,
            Some(code),
            "expected exit status {code}\n{}",
            self.describe()
        );
        self
    }

    /// Asserts exit status 0.
    pub fn ok(&self) -> &Self {
        self.assert_code(0)
    }

    /// The same run with the scenario warnings (`warning: …` lines, legal extra output)
    /// removed from stderr.
    pub fn without_warnings(self) -> Run {
        let stderr = self
            .stderr
            .lines()
            .filter(|l| !l.starts_with("warning:"))
            .map(|l| format!("{l}\n"))
            .collect();
        Run { stderr, ..self }
    }

    /// The `error:` lines of stderr.
    pub fn errors(&self) -> Vec<&str> {
        self.stderr
            .lines()
            .filter(|l| l.starts_with("error:"))
            .collect()
    }
}

/// Runs `asgism args` in `cwd` with extra environment variables `env`.
pub fn asgism(cwd: &Path, args: &[&str], env: &[(&str, &str)]) -> Run {
    let mut cmd = command();
    cmd.args(args).current_dir(cwd);
    for (k, v) in env {
        cmd.env(k, v);
    }
    Run::from_output(&cmd.output().expect("cannot start the asgism binary"))
}

/// A fresh temporary directory.
pub fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().expect("cannot create a temporary directory")
}

/// A path as `&str` (temporary paths are UTF-8).
pub fn s(p: &Path) -> &str {
    p.to_str().expect("temporary paths are UTF-8")
}

/// `<workspace>/rel`.
pub fn workspace_path(rel: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

/// Whether the slow golden checks run: the full `asgism report` against the committed
/// `docs/reproduction.md` (`tests/report.rs`) and the output cases' rows of
/// `docs/reliability.md` (`tests/reliability.rs`; the cases themselves run in
/// `tests/reliability_output.rs` every time). On with `ASGISM_FULL_CHECKS=1`, which
/// `.ci/run` sets, and with `ASGISM_BLESS=1`; off in a plain `cargo test`, so that each
/// case runs once and the default test stays short.
pub fn full_checks() -> bool {
    std::env::var_os("ASGISM_FULL_CHECKS").is_some() || std::env::var_os("ASGISM_BLESS").is_some()
}
