//! Reliability round 2, the output side (issue 15, items 2, 5, 6, 8, 9, 11, 15, 16):
//! output directories, closed pipes and full disks, the sweep lock and resumed rows.
//!
//! Each case runs the binary, asserts what must hold, and returns its row of the table
//! in `docs/reliability.md`. `tests/reliability_output.rs` runs each case as its own
//! test (named after the case); `tests/reliability.rs` writes the rows into the table
//! (both include this module with `#[path]`).

// Each including test crate uses a part: the rows (reliability.rs) or the assertions.
#![allow(dead_code)]

use crate::common::{self, Run};
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};

/// One row of the table.
pub struct Row {
    /// What was tried (names the item of issue 15).
    pub what: String,
    /// The command, as a user would type it.
    pub input: String,
    /// Exit status.
    pub exit: i32,
    /// What happened to the files.
    pub files: String,
    /// The first line of stderr (`–` when empty).
    pub message: String,
}

/// Every case, in the table's order.
pub fn all() -> Vec<Row> {
    vec![
        closed_pipe("run"),
        full_disk("run"),
        closed_pipe("sweep"),
        full_disk("sweep"),
        closed_pipe("sweep merge"),
        full_disk("sweep merge"),
        closed_pipe("scenario"),
        full_disk("scenario"),
        closed_pipe("compare"),
        full_disk("compare"),
        run_out_is_the_input_directory(),
        merge_into_another_campaigns_sweep(),
        run_into_a_sweep_directory(),
        jobs_above_the_cap(),
        second_sweep_into_one_directory(),
        stale_lock_of_a_killed_sweep(),
        out_below_a_file(),
        out_is_a_dangling_symlink(),
        output_name_is_a_directory(),
        resume_with_corrupted_rows(),
    ]
}

/// The table section of these rows, for `docs/reliability.md`.
pub fn section() -> String {
    let mut md = String::from(
        "\n## Round 2: output directories, pipes, the sweep lock, resumed rows\n\n\
         Produced by the same test from `crates/asgism-cli/tests/output_cases/mod.rs` (each case also runs alone in `tests/reliability_output.rs`). Campaigns here run the literal look-ahead law on the paper scene: `small.toml` two samples of 0.2 s (four for item 15), `slow.toml` 200 samples of 30 s on one job (a few seconds). `N` stands for the process id of the first sweep, `P` for the number of cores.\n\n\
         | case | input | exit | files | message (first `error:` line of stderr) |\n|---|---|---|---|---|\n",
    );
    for r in all() {
        md.push_str(&format!(
            "| {} | `{}` | {} | {} | {} |\n",
            r.what,
            r.input,
            r.exit,
            r.files,
            r.message.replace('|', "\\|")
        ));
    }
    md.push_str(MEMORY);
    md
}

/// Item 16: the measured memory of a sweep (numbers from `bash bench/sweep_memory.sh`,
/// which no test runs: it takes minutes and gigabytes).
const MEMORY: &str = "\n### Measured memory of a sweep (item 16)\n\n\
Peak resident memory (`/usr/bin/time`, max RSS) from `bash bench/sweep_memory.sh` on the 2-core development machine (24 GB), release build:\n\n\
| what | before round 2 | now |\n|---|---:|---:|\n\
| first 30 s of `asgism sweep` with `--samples 100000000` (one-step runs; measured at commit 8e7cd65, before the cap below, now refused) | 790 MB | 9.9 MB |\n\
| first 30 s with `--samples 1000000` (five controllers of one-step runs) | – | 10.0 MB |\n\
| first 60 s of `campaigns/paper-robustness.toml` with `--samples 1000000`, `--jobs 2` | 56 MB | 51 MB |\n\
| end of a sweep of 10⁶ samples × 1 controller (`--resume` with nothing left to run: check, sort, summary; `samples.csv` 253 MB) | 1.55 GB | 0.94 GB |\n\
| the same, 10⁶ samples × 5 controllers (`samples.csv` 1.2 GB) | – | 3.41 GB |\n\n\
While sampling, memory no longer grows with the sample count: the samples done are one bit each, and the workers take the next index from a shared counter instead of a list of the samples to run (8 bytes a sample before, 790 MB at 10⁸). The end of a sweep still holds every row (the resume check, the sort of `samples.csv` and the exact quantiles of `summary.json` need them all), 2.8 to 3.7 times the size of `samples.csv` (it was 6); a `--samples 100000000` sweep of the paper campaign would write about 140 GB of rows (issue 15's projection), which could not be summarised. So the largest `samples` (and `--samples`) is now 10⁶, the size measured to work above. The rows of a sample are written as it finishes, and a killed sweep resumes without repeating a finished sample, as before.\n";

/// A short campaign (`samples` samples, 0.2 s each) named `name`.
pub fn campaign(name: &str, samples: u64, seed: u64) -> String {
    campaign_of(name, samples, seed, 0.2)
}

/// A campaign of `samples` runs of `duration` seconds.
pub fn campaign_of(name: &str, samples: u64, seed: u64, duration: f64) -> String {
    format!(
        "name = \"{name}\"\nset = [\"simulation.duration={duration}\"]\ncontrollers = [\"asg-ism/look-ahead\"]\nsamples = {samples}\nseed = {seed}\n[plant]\nm_c = {{ rel = 0.3 }}\n[obstacles]\ncount = {{ choice = [0, 2] }}\nradius = {{ uniform = [0.3, 0.6] }}\n"
    )
}

/// The first `error:` line of stderr, or `–`.
fn first_error(r: &Run) -> String {
    r.errors()
        .first()
        .map(|l| l.to_string())
        .unwrap_or_else(|| "–".into())
}

/// A sandbox with `small.toml` (2 samples) in it.
fn sandbox() -> (tempfile::TempDir, PathBuf) {
    let t = common::tmp();
    let d = t.path().to_path_buf();
    std::fs::write(d.join("small.toml"), campaign("small", 2, 3)).unwrap();
    (t, d)
}

fn asgism(cwd: &Path, args: &[&str]) -> Run {
    common::asgism(cwd, args, &[])
}

/// The arguments of each printing command, with a sweep `sw` prepared for merge.
fn command_args(cmd: &str, cwd: &Path) -> Vec<&'static str> {
    match cmd {
        "run" => vec![
            "run",
            "--no-figures",
            "--set",
            "simulation.duration=0.2",
            "--out",
            "r",
        ],
        "sweep" => vec!["sweep", "small.toml", "--no-figures", "--out", "sw"],
        "sweep merge" => {
            asgism(
                cwd,
                &["sweep", "small.toml", "--no-figures", "--out", "part"],
            )
            .ok();
            vec!["sweep", "merge", "part", "--no-figures", "--out", "merged"]
        }
        "compare" => vec![
            "compare",
            "--no-figures",
            "--controllers",
            "apf",
            "--set",
            "simulation.duration=0.2",
            "--out",
            "c",
        ],
        _ => vec!["scenario"],
    }
}

/// Item 2: stdout is a pipe whose reader has gone (`asgism … | true`): no panic, no
/// message, exit 0, the results written.
pub fn closed_pipe(cmd: &str) -> Row {
    let (_t, d) = sandbox();
    let args = command_args(cmd, &d);
    // A pipe whose reading end is closed before the child starts: its first write
    // to stdout fails with EPIPE, whatever the timing.
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let out = common::command()
        .args(&args)
        .current_dir(&d)
        .stdout(writer)
        .output()
        .unwrap();
    let r = Run::from_output(&out);
    assert_eq!(r.code, Some(0), "{cmd} | true: {}", r.describe());
    // Warnings and the sweep's progress line may come; no error, no panic.
    assert!(
        r.errors().is_empty() && !r.stderr.contains("panicked"),
        "{cmd} | true: {}",
        r.describe()
    );
    let files = match cmd {
        "run" => d.join("r/summary.json").is_file(),
        "sweep" => d.join("sw/summary.json").is_file(),
        "sweep merge" => d.join("merged/summary.json").is_file(),
        "compare" => d.join("c/comparison.csv").is_file(),
        _ => true,
    };
    assert!(files, "{cmd} | true: results missing");
    Row {
        what: format!("item 2: `{cmd}` into a closed pipe"),
        input: format!("asgism {} \\| true", args.join(" ")),
        exit: 0,
        files: if cmd == "scenario" {
            "–".into()
        } else {
            "written".into()
        },
        message: first_error(&r),
    }
}

/// Item 2: stdout is `/dev/full`: one line, exit 2 (the result files are written
/// before the digest is printed).
pub fn full_disk(cmd: &str) -> Row {
    let (_t, d) = sandbox();
    let args = command_args(cmd, &d);
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let out = common::command()
        .args(&args)
        .current_dir(&d)
        .stdout(full)
        .output()
        .unwrap();
    let r = Run::from_output(&out);
    assert_eq!(r.code, Some(2), "{cmd} > /dev/full: {}", r.describe());
    assert_eq!(r.errors().len(), 1, "{cmd}: {}", r.describe());
    assert!(
        r.stderr.contains("standard output"),
        "{cmd}: {}",
        r.describe()
    );
    Row {
        what: format!("item 2: `{cmd}` with stdout on a full disk"),
        input: format!("asgism {} > /dev/full", args.join(" ")),
        exit: 2,
        files: if cmd == "scenario" {
            "–".into()
        } else {
            "written".into()
        },
        message: first_error(&r),
    }
}

/// Item 5: `run d/scenario.toml --out d` would replace the user's scenario with the
/// effective one: refused, the file untouched.
pub fn run_out_is_the_input_directory() -> Row {
    let (_t, d) = sandbox();
    std::fs::create_dir(d.join("d")).unwrap();
    let text = "# my notes\nname = \"mine\"\n[simulation]\nduration = 0.2\n";
    std::fs::write(d.join("d/scenario.toml"), text).unwrap();
    let args = ["run", "d/scenario.toml", "--out", "d", "--no-figures"];
    let r = asgism(&d, &args);
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert_eq!(r.errors().len(), 1, "{}", r.describe());
    assert_eq!(
        std::fs::read_to_string(d.join("d/scenario.toml")).unwrap(),
        text
    );
    assert!(!d.join("d/summary.json").exists());
    Row {
        what: "item 5: `--out` is the directory of the input scenario".into(),
        input: format!("asgism {}", args.join(" ")),
        exit: 2,
        files: "input untouched, nothing written".into(),
        message: first_error(&r),
    }
}

/// Item 6: `sweep merge … --out D` where D holds another campaign's sweep: refused
/// (D untouched) unless `--force`.
pub fn merge_into_another_campaigns_sweep() -> Row {
    let (_t, d) = sandbox();
    std::fs::write(d.join("other.toml"), campaign("other", 2, 4)).unwrap();
    asgism(&d, &["sweep", "other.toml", "--no-figures", "--out", "D"]).ok();
    asgism(
        &d,
        &["sweep", "small.toml", "--no-figures", "--out", "part"],
    )
    .ok();
    let before = std::fs::read(d.join("D/samples.csv")).unwrap();
    let args = ["sweep", "merge", "part", "--no-figures", "--out", "D"];
    let r = asgism(&d, &args);
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert_eq!(r.errors().len(), 1, "{}", r.describe());
    assert!(r.stderr.contains("--force"), "{}", r.describe());
    assert_eq!(std::fs::read(d.join("D/samples.csv")).unwrap(), before);
    let mut forced = args.to_vec();
    forced.push("--force");
    asgism(&d, &forced).ok();
    assert_eq!(
        std::fs::read(d.join("D/samples.csv")).unwrap(),
        std::fs::read(d.join("part/samples.csv")).unwrap()
    );
    Row {
        what: "item 6: `sweep merge` into another campaign's sweep".into(),
        input: format!("asgism {}", args.join(" ")),
        exit: 2,
        files: "untouched (replaced with `--force`)".into(),
        message: first_error(&r),
    }
}

/// Item 6: `run --out SWEEPDIR` would replace the sweep's `summary.json`: refused
/// unless `--force`.
pub fn run_into_a_sweep_directory() -> Row {
    let (_t, d) = sandbox();
    asgism(&d, &["sweep", "small.toml", "--no-figures", "--out", "sw"]).ok();
    let before = std::fs::read(d.join("sw/summary.json")).unwrap();
    let args = [
        "run",
        "--no-figures",
        "--set",
        "simulation.duration=0.2",
        "--out",
        "sw",
    ];
    let r = asgism(&d, &args);
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert_eq!(r.errors().len(), 1, "{}", r.describe());
    assert_eq!(std::fs::read(d.join("sw/summary.json")).unwrap(), before);
    assert!(!d.join("sw/trajectory.csv").exists());
    let mut forced = args.to_vec();
    forced.push("--force");
    asgism(&d, &forced).ok();
    assert!(d.join("sw/trajectory.csv").is_file());
    Row {
        what: "item 6: `run` into a sweep directory".into(),
        input: format!("asgism {}", args.join(" ")),
        exit: 2,
        files: "untouched (written with `--force`)".into(),
        message: first_error(&r),
    }
}

/// Item 8: `--jobs` far above the cores: refused at once (no thread started).
pub fn jobs_above_the_cap() -> Row {
    let (_t, d) = sandbox();
    let args = ["sweep", "small.toml", "--jobs", "20000", "--out", "sw"];
    let r = asgism(&d, &args);
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert_eq!(r.errors().len(), 1, "{}", r.describe());
    assert!(!d.join("sw").exists());
    let huge = asgism(
        &d,
        &["sweep", "small.toml", "--jobs", "18446744073709551615"],
    );
    assert_eq!(huge.code, Some(2), "{}", huge.describe());
    // The cap depends on the machine: the table shows it as 4 × P.
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let message = first_error(&r).replace(
        &format!("1 to {} (4 × the {cores} ", 4 * cores),
        "1 to 4P (4 × the P ",
    );
    Row {
        what: "item 8: `--jobs` above 4 × the available cores".into(),
        input: format!("asgism {}", args.join(" ")),
        exit: 2,
        files: "nothing written".into(),
        message,
    }
}

/// Samples of the slow sweep.
const SLOW: usize = 200;

/// A sweep that runs for a few seconds (200 runs of 30 s, one job) into `dir`,
/// started in `cwd`.
fn slow_sweep(cwd: &Path, dir: &str) -> std::process::Child {
    std::fs::write(
        cwd.join("slow.toml"),
        campaign_of("slow", SLOW as u64, 3, 30.0),
    )
    .unwrap();
    common::command()
        .args([
            "sweep",
            "slow.toml",
            "--no-figures",
            "--jobs",
            "1",
            "--resume",
            "--out",
            dir,
        ])
        .current_dir(cwd)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}

/// Waits until the sweep in `dir` has appended a row (so it holds the lock).
fn wait_for_rows(dir: &Path, child: &mut std::process::Child) {
    let t0 = Instant::now();
    loop {
        let rows = std::fs::read_to_string(dir.join("samples.csv"))
            .map(|t| t.lines().count())
            .unwrap_or(0);
        if rows > 1 {
            return;
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "the first sweep ended early"
        );
        assert!(t0.elapsed() < Duration::from_secs(120), "no row appeared");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Item 9: a second sweep into a directory a running sweep writes: refused at once
/// with the holder's PID; the first sweep ends with every row.
pub fn second_sweep_into_one_directory() -> Row {
    let (_t, d) = sandbox();
    let mut first = slow_sweep(&d, "sw");
    wait_for_rows(&d.join("sw"), &mut first);
    let args = [
        "sweep",
        "slow.toml",
        "--no-figures",
        "--resume",
        "--out",
        "sw",
    ];
    let r = asgism(&d, &args);
    let alive = first.try_wait().unwrap().is_none();
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert_eq!(r.errors().len(), 1, "{}", r.describe());
    let pid = first.id().to_string();
    let msg = first_error(&r);
    if alive {
        assert!(msg.contains(&format!("PID {pid}")), "{msg}");
    }
    assert!(first.wait().unwrap().success());
    let text = std::fs::read_to_string(d.join("sw/samples.csv")).unwrap();
    assert_eq!(text.lines().count(), SLOW + 1, "rows lost");
    Row {
        what: "item 9: a second sweep into the directory of a running one".into(),
        input: format!("asgism {}", args.join(" ")),
        exit: 2,
        files: "untouched; the first sweep ends complete".into(),
        message: msg.replace(&format!("PID {pid}"), "PID N"),
    }
}

/// Item 9: a sweep killed with SIGKILL leaves its lock file; the kernel released the
/// lock, so `--resume` continues at once.
pub fn stale_lock_of_a_killed_sweep() -> Row {
    let (_t, d) = sandbox();
    let mut first = slow_sweep(&d, "sw");
    wait_for_rows(&d.join("sw"), &mut first);
    first.kill().unwrap();
    first.wait().unwrap();
    assert!(d.join("sw/.asgism.lock").is_file(), "no lock file");
    let args = [
        "sweep",
        "slow.toml",
        "--no-figures",
        "--resume",
        "--out",
        "sw",
    ];
    let r = asgism(&d, &args);
    assert_eq!(r.code, Some(0), "{}", r.describe());
    let text = std::fs::read_to_string(d.join("sw/samples.csv")).unwrap();
    assert_eq!(text.lines().count(), SLOW + 1);
    Row {
        what: "item 9: `--resume` after the sweep holding the lock was killed (SIGKILL)".into(),
        input: format!("asgism {}", args.join(" ")),
        exit: 0,
        files: "resumed to the complete set".into(),
        message: "–".into(),
    }
}

/// Runs `run … --out OUT` and checks a one-line exit 2 before any simulation.
fn bad_out(d: &Path, out: &str) -> Run {
    let args = [
        "run",
        "--no-figures",
        "--set",
        "simulation.duration=0.2",
        "--out",
        out,
    ];
    let r = asgism(d, &args);
    assert_eq!(r.code, Some(2), "--out {out}: {}", r.describe());
    assert_eq!(r.errors().len(), 1, "--out {out}: {}", r.describe());
    r
}

/// Item 11: `--out FILE/sub`: exit 2 before simulating.
pub fn out_below_a_file() -> Row {
    let (_t, d) = sandbox();
    std::fs::write(d.join("notes.txt"), "mine\n").unwrap();
    let r = bad_out(&d, "notes.txt/sub");
    assert_eq!(
        std::fs::read_to_string(d.join("notes.txt")).unwrap(),
        "mine\n"
    );
    Row {
        what: "item 11: `--out` below a regular file".into(),
        input: "asgism run --no-figures --set simulation.duration=0.2 --out notes.txt/sub".into(),
        exit: 2,
        files: "nothing written".into(),
        message: first_error(&r),
    }
}

/// Item 11: `--out` is a dangling symlink: exit 2 before simulating.
pub fn out_is_a_dangling_symlink() -> Row {
    let (_t, d) = sandbox();
    std::os::unix::fs::symlink("nowhere/else", d.join("link")).unwrap();
    let r = bad_out(&d, "link");
    assert!(!d.join("nowhere").exists());
    Row {
        what: "item 11: `--out` is a dangling symlink".into(),
        input: "asgism run --no-figures --set simulation.duration=0.2 --out link".into(),
        exit: 2,
        files: "nothing written".into(),
        message: first_error(&r),
    }
}

/// Item 11: `DIR/summary.json` is a directory: exit 2 before simulating, the previous
/// complete set untouched.
pub fn output_name_is_a_directory() -> Row {
    let (_t, d) = sandbox();
    let base = [
        "run",
        "--no-figures",
        "--set",
        "simulation.duration=0.2",
        "--out",
        "r",
    ];
    asgism(&d, &base).ok();
    let before = std::fs::read(d.join("r/trajectory.csv")).unwrap();
    std::fs::remove_file(d.join("r/summary.json")).unwrap();
    std::fs::create_dir(d.join("r/summary.json")).unwrap();
    let mut args = base.to_vec();
    args.extend(["--set", "controller.rho0=2"]);
    let r = asgism(&d, &args);
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert_eq!(r.errors().len(), 1, "{}", r.describe());
    assert_eq!(std::fs::read(d.join("r/trajectory.csv")).unwrap(), before);
    Row {
        what: "item 11: an output name in `--out` is a directory (`r/summary.json/`)".into(),
        input: format!("asgism {}", args.join(" ")),
        exit: 2,
        files: "previous set untouched".into(),
        message: first_error(&r),
    }
}

/// Item 15: `samples.csv` with a NUL byte in a metric and a changed sampled value
/// (the column count unchanged): `--resume` drops both samples, says so, runs them
/// again and ends with the bytes of an uninterrupted sweep.
pub fn resume_with_corrupted_rows() -> Row {
    let (_t, d) = sandbox();
    std::fs::write(d.join("small.toml"), campaign("small", 4, 3)).unwrap();
    asgism(
        &d,
        &["sweep", "small.toml", "--no-figures", "--out", "good"],
    )
    .ok();
    asgism(&d, &["sweep", "small.toml", "--no-figures", "--out", "bad"]).ok();
    let text = std::fs::read_to_string(d.join("bad/samples.csv")).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let edit = |line: &str, c: usize, f: &dyn Fn(&str) -> String| -> String {
        let mut cells: Vec<String> = line.split(',').map(str::to_string).collect();
        cells[c] = f(&cells[c]);
        cells.join(",")
    };
    lines[2] = edit(&lines[2], col("final_distance"), &|v| format!("{v}\0"));
    lines[4] = edit(&lines[4], col("plant.m_c"), &|_| "16.5".into());
    std::fs::write(d.join("bad/samples.csv"), lines.join("\n") + "\n").unwrap();
    let args = [
        "sweep",
        "small.toml",
        "--no-figures",
        "--resume",
        "--out",
        "bad",
    ];
    let r = asgism(&d, &args);
    assert_eq!(r.code, Some(0), "{}", r.describe());
    let warnings: Vec<&str> = r
        .stderr
        .lines()
        .filter(|l| l.starts_with("warning:"))
        .collect();
    assert_eq!(warnings.len(), 2, "{}", r.describe());
    assert!(
        r.stderr.contains("2 of 4 samples to run"),
        "{}",
        r.describe()
    );
    for f in ["samples.csv", "summary.json"] {
        assert_eq!(
            std::fs::read(d.join("bad").join(f)).unwrap(),
            std::fs::read(d.join("good").join(f)).unwrap(),
            "{f}"
        );
    }
    Row {
        what: "item 15: `samples.csv` with a NUL byte in a metric and a changed sampled value, then `--resume`".into(),
        input: format!("asgism {}", args.join(" ")),
        exit: 0,
        files: "both samples run again; the bytes of an uninterrupted sweep".into(),
        message: warnings[0].replace(&*d.to_string_lossy(), "."),
    }
}
