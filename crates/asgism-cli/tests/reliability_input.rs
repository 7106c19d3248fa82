//! Bad input at the command line (issue 15, items 3, 4, 7, 10): what the binary
//! prints, its exit status, and that nothing is written anywhere. The rows of
//! `docs/reliability.md` for these items come from `tests/reliability.rs`; the library
//! side of each item is tested in `crates/asgism-sim/tests/input_limits.rs`.

mod common;

use std::path::Path;
use std::process::Stdio;
use std::time::{Duration, Instant};

/// Runs the binary in `dir` with a watchdog: a process still running after 60 s is
/// killed and the test fails (a FIFO read would block forever).
fn run_in(dir: &Path, args: &[&str]) -> (i32, String) {
    let mut child = common::command()
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if t0.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("asgism {args:?} still running after 60 s");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let out = child.wait_with_output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// The one `error:` line of stderr (warnings may precede it); no line has a control
/// character.
fn one_error_line(stderr: &str) -> &str {
    assert!(
        stderr.lines().all(|l| !l.chars().any(char::is_control)),
        "{stderr:?}"
    );
    let errors: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("error: "))
        .collect();
    assert_eq!(errors.len(), 1, "expected one error line, got {stderr:?}");
    errors[0]
}

#[test]
fn item3_the_clis_own_messages_escape_control_characters() {
    let tmp = tempfile::tempdir().unwrap();
    let (code, err) = run_in(
        tmp.path(),
        &[
            "compare",
            "--no-figures",
            "--controllers",
            "smc,a\nb\u{1b}[2J",
        ],
    );
    assert_eq!(code, 2);
    let line = one_error_line(&err);
    assert!(
        line.starts_with(r"error: --controllers a\nb\u{1b}[2J: unknown controller"),
        "{line}"
    );
    std::fs::write(tmp.path().join("x\ny"), "a file").unwrap();
    let (code, err) = run_in(tmp.path(), &["run", "--no-figures", "--out", "x\ny"]);
    assert_eq!(code, 2);
    let line = one_error_line(&err);
    assert!(line.contains(r"x\ny"), "{line}");
    assert_eq!(entries(tmp.path()), ["x\ny"]);
}

#[test]
fn item4_a_name_that_climbs_out_of_out_writes_nothing_anywhere() {
    let tmp = tempfile::tempdir().unwrap();
    let cwd = tmp.path().join("a/b");
    std::fs::create_dir_all(&cwd).unwrap();
    for name in ["../../x", "..", ".", "/tmp/asgism-abs-name"] {
        let (code, err) = run_in(
            &cwd,
            &[
                "run",
                "--no-figures",
                "--set",
                &format!("name=\"{name}\""),
                "--set",
                "simulation.duration=0.5",
            ],
        );
        assert_eq!(code, 2, "{name}: {err}");
        let line = one_error_line(&err);
        assert!(line.contains("must be one safe path component"), "{line}");
        assert!(
            entries(&cwd).is_empty(),
            "{name}: wrote {:?}",
            entries(&cwd)
        );
        assert_eq!(entries(tmp.path()), ["a"]);
        assert_eq!(entries(&tmp.path().join("a")), ["b"]);
    }
    assert!(!Path::new("/tmp/asgism-abs-name").exists());
}

#[test]
fn item7_a_run_with_a_non_finite_metric_exits_3_and_names_it_in_summary_json() {
    let tmp = tempfile::tempdir().unwrap();
    let (code, err) = run_in(
        tmp.path(),
        &[
            "run",
            "--no-figures",
            "--out",
            "out",
            "--set",
            "simulation.duration=0.5",
            "--set",
            "controller.output=look-ahead",
            "--set",
            "obstacles.0.a=[[1e10, 0], [0, 1e-10]]",
        ],
    );
    assert_eq!(code, 3, "{err}");
    let line = one_error_line(&err);
    assert!(
        line.contains("the run ended with status `non_finite_metric` at t = 0.0000 s"),
        "{line}"
    );
    let s: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(tmp.path().join("out/summary.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(s["status"], "non_finite_metric");
    assert_eq!(s["reached"], false);
    assert_eq!(s["failure_time"], 0.0);
}

#[test]
fn item10_a_fifo_scenario_or_campaign_is_refused_at_once() {
    let tmp = tempfile::tempdir().unwrap();
    let fifo = tmp.path().join("f.toml");
    let st = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(st.success());
    for args in [
        &["run", "f.toml", "--out", "out"][..],
        &["compare", "f.toml", "--out", "out"],
        &["sweep", "f.toml", "--out", "out"],
    ] {
        let (code, err) = run_in(tmp.path(), args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert_eq!(
            one_error_line(&err),
            "error: f.toml: cannot read the file: it is a FIFO (named pipe), not a regular file"
        );
        assert_eq!(entries(tmp.path()), ["f.toml"]);
    }
}
