//! Reliability: bad inputs get one-line messages and exit 2 with nothing written;
//! numerical failures end with a named status and exit 3; a run killed mid-write leaves
//! the previous file or the complete new one. The table of what was tried and what
//! happened is `docs/reliability.md`; this test produces it (set `ASGISM_BLESS=1` to
//! rewrite the file) and fails if the committed file differs.

mod common;
// round 2: output
#[path = "output_cases/mod.rs"]
mod output_cases;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

struct Case {
    what: &'static str,
    file: Option<&'static str>,
    args: &'static [&'static str],
    want_exit: i32,
}

fn cases() -> Vec<Case> {
    vec![
        Case { what: "missing scenario file", file: None, args: &["run", "nonexistent.toml"], want_exit: 2 },
        Case { what: "malformed TOML", file: Some("name = \"x\"\n[vehicle\n"), args: &[], want_exit: 2 },
        Case { what: "unknown top-level field", file: Some("frobnicate = 12345\n"), args: &[], want_exit: 2 },
        Case { what: "unknown field in [vehicle]", file: Some("[vehicle]\nwheels = 7777\n"), args: &[], want_exit: 2 },
        Case { what: "wrong type", file: Some("[vehicle]\nm_c = \"heavy\"\n"), args: &[], want_exit: 2 },
        Case { what: "negative mass", file: Some("[vehicle]\nm_c = -1.0\n"), args: &[], want_exit: 2 },
        Case { what: "zero wheel radius", file: Some("[vehicle]\nr = 0\n"), args: &[], want_exit: 2 },
        Case { what: "zero inertia", file: Some("[vehicle]\ni_w = 0.0\n"), args: &[], want_exit: 2 },
        Case { what: "zero time step", file: Some("[simulation]\ndt = 0.0\n"), args: &[], want_exit: 2 },
        Case { what: "control period not a multiple of dt", file: Some("[simulation]\ncontrol_period = 0.0015\n"), args: &[], want_exit: 2 },
        Case { what: "indefinite ellipse matrix", file: Some("[[obstacles]]\nkind = \"ellipse\"\ncenter = [0, 0]\na = [[1, 0], [0, -1]]\n"), args: &[], want_exit: 2 },
        Case { what: "non-symmetric ellipse matrix", file: Some("[[obstacles]]\nkind = \"ellipse\"\ncenter = [0, 0]\na = [[1, 0.5], [0, 1]]\n"), args: &[], want_exit: 2 },
        Case { what: "unbounded polygon", file: Some("[[obstacles]]\nkind = \"polygon\"\nhalf_planes = [[1, 0, 1], [0, 1, 1], [1, 1, 3]]\n"), args: &[], want_exit: 2 },
        Case { what: "unknown obstacle kind", file: Some("[[obstacles]]\nkind = \"blob\"\n"), args: &[], want_exit: 2 },
        Case { what: "unknown controller output", file: None, args: &["run", "--set", "controller.output=sideways"], want_exit: 2 },
        Case { what: "`--set` path that does not exist", file: None, args: &["run", "--set", "controller.nope=1"], want_exit: 2 },
        Case { what: "`--set` value that does not parse", file: None, args: &["run", "--set", "simulation.dt=fast"], want_exit: 2 },
        Case { what: "`--set` without `=`", file: None, args: &["run", "--set", "controller.rho0"], want_exit: 2 },
        Case { what: "`--set` array index out of range", file: None, args: &["run", "--set", "obstacles.7.mu=1"], want_exit: 2 },
        Case { what: "fault: ρ = 0 with the full-state output (SSᵀ + ρI singular)", file: None, args: &["run", "--set", "controller.rho=0"], want_exit: 3 },
        Case { what: "fault: ℓ = 0 with ρ = 0 (JJᵀ singular)", file: None, args: &["run", "--set", "controller.output=look-ahead", "--set", "controller.lookahead=0"], want_exit: 3 },
        Case { what: "fault: state beyond the divergence bound", file: None, args: &["run", "--set", "simulation.divergence_bound=5"], want_exit: 3 },
        Case { what: "fault: non-finite torque (F⁺ = 1e308)", file: None, args: &["run", "--set", "controller.f_plus=1e308"], want_exit: 3 },
    ]
}

fn sandbox() -> tempfile::TempDir {
    tempfile::tempdir().unwrap()
}

fn status_of(dir: &Path) -> Option<String> {
    let s = std::fs::read_to_string(dir.join("summary.json")).ok()?;
    let v: serde_json::Value = serde_json::from_str(&s).ok()?;
    v["status"].as_str().map(str::to_string)
}

#[test]
fn reliability_table_matches_docs() {
    let mut md = String::from(
        "# Reliability: bad inputs and injected faults\n\n\
         Produced by `crates/asgism-cli/tests/reliability.rs` (`ASGISM_BLESS=1 cargo test --release -p asgism-cli --test reliability` rewrites it); the test fails when this file and the behaviour differ. Each case runs `asgism` in an empty directory with `--out out --no-figures --set simulation.duration=0.5`; bad input must exit 2, print one line and write nothing; a numerical failure must exit 3 and still write `summary.json` with a named status.\n\n\
         | case | input | exit | wrote `out/`? | status | message (first line of stderr) |\n|---|---|---|---|---|---|\n",
    );
    for c in cases() {
        let tmp = sandbox();
        let mut args: Vec<String> = c.args.iter().map(|s| s.to_string()).collect();
        if let Some(text) = c.file {
            std::fs::write(tmp.path().join("bad.toml"), text).unwrap();
            args = vec!["run".into(), "bad.toml".into()];
        }
        args.extend(
            [
                "--out",
                "out",
                "--no-figures",
                "--set",
                "simulation.duration=0.5",
            ]
            .map(String::from),
        );
        let out = common::command()
            .args(&args)
            .current_dir(tmp.path())
            .output()
            .unwrap();
        let code = out.status.code().unwrap_or(-1);
        let stderr = String::from_utf8_lossy(&out.stderr);
        let errors: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
        assert_eq!(
            code, c.want_exit,
            "{}: exit {code}, stderr {stderr}",
            c.what
        );
        assert_eq!(
            errors.len(),
            1,
            "{}: expected one error line, got {stderr}",
            c.what
        );
        let wrote = tmp.path().join("out").exists();
        let status = status_of(&tmp.path().join("out"));
        if c.want_exit == 2 {
            assert!(!wrote, "{}: bad input wrote the output directory", c.what);
        } else {
            assert!(
                status.as_deref().is_some_and(|s| s != "completed"),
                "{}: status {status:?}",
                c.what
            );
        }
        let input = match c.file {
            Some(t) => format!("`{}`", t.trim_end().replace('\n', "⏎").replace('|', "\\|")),
            None => format!("`asgism {}`", c.args.join(" ")),
        };
        md.push_str(&format!(
            "| {} | {} | {code} | {} | {} | {} |\n",
            c.what,
            input,
            if wrote { "yes" } else { "no" },
            status.unwrap_or_else(|| "–".into()),
            errors[0].replace('|', "\\|")
        ));
    }
    // round 2: output (its own table: these cases do not fit the form above)
    md.push_str(&output_cases::section());
    let kill = kill_mid_write_trials();
    md.push_str(&format!(
        "\n## A run killed mid-write\n\n`asgism run` writing a 60,000-row `trajectory.csv` over a previous complete run was killed with SIGKILL after {} different delays ({}–{} ms). Had none of those kills landed mid-write, up to 40 more runs would have been killed the moment a temporary file appeared in the output directory (here: {}). Every time, each output file was either byte-identical to the previous run's or the complete new one: {} kills left the old files, {} left complete new ones, {} left a mixture of complete old and new files, and none left a truncated file. {} kills interrupted a write (a temporary file was left behind).\n",
        kill.timed, kill.min_ms, kill.max_ms, kill.trials - kill.timed, kill.all_old, kill.all_new, kill.mixed, kill.interrupted
    ));
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/reliability.md");
    // The kill timings depend on the machine: compare the table, not the kill counts.
    let table = |s: &str| {
        s.split("\n## A run killed")
            .next()
            .unwrap_or("")
            .to_string()
    };
    if std::env::var_os("ASGISM_BLESS").is_some() {
        std::fs::write(&path, &md).unwrap();
    } else {
        let committed = std::fs::read_to_string(&path).unwrap_or_default();
        assert_eq!(
            table(&committed),
            table(&md),
            "docs/reliability.md is stale: rerun with ASGISM_BLESS=1"
        );
    }
}

struct KillStats {
    trials: usize,
    /// Trials killed after a fixed delay (the others: when a temporary appeared).
    timed: usize,
    /// Kills that left a temporary file behind: they landed mid-write.
    interrupted: usize,
    min_ms: u64,
    max_ms: u64,
    all_old: usize,
    all_new: usize,
    mixed: usize,
}

/// Runs a long-CSV run over a previous one and kills it at many delays.
fn kill_mid_write_trials() -> KillStats {
    let tmp = sandbox();
    let dir = tmp.path().join("out");
    let base = [
        "run",
        "--no-figures",
        "--set",
        "simulation.record_period=0.001",
        "--out",
    ];
    let ok = common::command().args(base).arg(&dir).output().unwrap();
    assert!(ok.status.success());
    let names = ["trajectory.csv", "summary.json", "scenario.toml"];
    let old: Vec<Vec<u8>> = names
        .iter()
        .map(|n| std::fs::read(dir.join(n)).unwrap())
        .collect();
    let mut stats = KillStats {
        trials: 0,
        timed: 0,
        interrupted: 0,
        min_ms: 0,
        max_ms: 0,
        all_old: 0,
        all_new: 0,
        mixed: 0,
    };
    let delays: Vec<u64> = (0..40).map(|k| 20 + 8 * k).collect();
    stats.min_ms = delays[0];
    stats.max_ms = *delays.last().unwrap();
    let mut new_files: Option<Vec<Vec<u8>>> = None;
    // A temporary is any entry of the directory that is not one of the finished files.
    let temporaries = |dir: &Path| -> Vec<String> {
        std::fs::read_dir(dir)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| !names.contains(&n.as_str()))
            // The writability probe of the output-directory check is no output file.
            .filter(|n| !n.starts_with(".asgism-probe"))
            .collect()
    };
    // 40 kills after fixed delays, then up to 40 killed as soon as a temporary shows
    // (polled every 0.2 ms) until one of those lands mid-write: at least one kill must
    // have interrupted a write, or the test would show nothing.
    let mut plan: Vec<Option<u64>> = delays.iter().map(|&d| Some(d)).collect();
    plan.extend(std::iter::repeat_n(None, 40));
    for delay in plan {
        if delay.is_none() && stats.interrupted > 0 {
            break;
        }
        let ms = delay.unwrap_or(0);
        let mut child = common::command()
            .args(base)
            .arg(&dir)
            .args(["--set", "controller.rho0=2"])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        match delay {
            Some(ms) => std::thread::sleep(Duration::from_millis(ms)),
            None => {
                let t0 = Instant::now();
                while temporaries(&dir).is_empty()
                    && child.try_wait().unwrap().is_none()
                    && t0.elapsed() < Duration::from_secs(60)
                {
                    std::thread::sleep(Duration::from_micros(200));
                }
            }
        }
        let _ = child.kill();
        let _ = child.wait();
        let left = temporaries(&dir);
        if !left.is_empty() {
            stats.interrupted += 1;
        }
        for n in &left {
            let _ = std::fs::remove_file(dir.join(n));
        }
        let now: Vec<Vec<u8>> = names
            .iter()
            .map(|n| std::fs::read(dir.join(n)).unwrap())
            .collect();
        let mut olds = 0;
        for (k, bytes) in now.iter().enumerate() {
            if *bytes == old[k] {
                olds += 1;
            } else {
                // Not the old file: it must be the complete new one.
                let complete = match names[k] {
                    "trajectory.csv" => {
                        bytes.ends_with(b"\n")
                            && bytes.iter().filter(|&&b| b == b'\n').count()
                                == old[k].iter().filter(|&&b| b == b'\n').count()
                    }
                    "summary.json" => serde_json::from_slice::<serde_json::Value>(bytes).is_ok(),
                    _ => bytes.ends_with(b"\n"),
                };
                assert!(
                    complete,
                    "killed after {ms} ms: {} is neither the old nor a complete new file",
                    names[k]
                );
            }
        }
        match olds {
            3 => stats.all_old += 1,
            0 => stats.all_new += 1,
            _ => stats.mixed += 1,
        }
        if olds == 0 {
            new_files = Some(now);
        }
        // Restore the old state for the next trial.
        for (k, n) in names.iter().enumerate() {
            std::fs::write(dir.join(n), &old[k]).unwrap();
        }
        stats.trials += 1;
        if delay.is_some() {
            stats.timed += 1;
        }
    }
    assert!(
        stats.interrupted > 0,
        "none of {} kills landed while a file was being written",
        stats.trials
    );
    // A finished new run is deterministic: all complete new files are the same bytes.
    if let Some(n) = new_files {
        let again = common::command()
            .args(base)
            .arg(&dir)
            .args(["--set", "controller.rho0=2"])
            .output()
            .unwrap();
        assert!(again.status.success());
        for (k, name) in names.iter().enumerate() {
            if *name != "scenario.toml" {
                assert_eq!(
                    std::fs::read(dir.join(name)).unwrap(),
                    n[k],
                    "{name} differs between complete runs"
                );
            }
        }
    }
    stats
}
