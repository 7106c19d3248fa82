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
        // round 2: input (issue 15, items 1, 3, 4, 7, 10, 12, 13, 14, 17; exact
        // commands of the issue that the table's appended options would change are in
        // `round2_input_section` below, and every item in tests/reliability_input.rs)
        Case { what: "item 1: more recorded rows than the cap (0.5 s at 1e-7 s)", file: None, args: &["run", "--set", "simulation.dt=1e-7", "--set", "simulation.control_period=1e-7", "--set", "simulation.record_period=1e-7"], want_exit: 2 },
        Case { what: "item 1: more integration steps than the cap", file: None, args: &["run", "--set", "simulation.dt=1e-10", "--set", "simulation.control_period=1e-10", "--set", "simulation.record_period=0.5"], want_exit: 2 },
        Case { what: "item 3: a newline in a `--set` value", file: None, args: &["run", "--set", "controller.output=a\nb"], want_exit: 2 },
        Case { what: "item 3: a newline in a `--set` key", file: None, args: &["run", "--set", "controller.a\nb=1"], want_exit: 2 },
        Case { what: "item 3: an escape sequence and a tab in a file value", file: Some("[controller]\noutput = \"a\\u001b[2J\\tb\"\n"), args: &[], want_exit: 2 },
        Case { what: "item 4: `--set name=..`", file: None, args: &["run", "--set", "name=.."], want_exit: 2 },
        Case { what: "item 4: a name that climbs out of out/", file: Some("name = \"../../x\"\n"), args: &[], want_exit: 2 },
        Case { what: "item 4: an absolute name", file: Some("name = \"/tmp/x\"\n"), args: &[], want_exit: 2 },
        Case { what: "item 4: name `.`", file: Some("name = \".\"\n"), args: &[], want_exit: 2 },
        Case { what: "item 7: a goal beyond the coordinate bound", file: None, args: &["run", "--set", "goal.x=1e308"], want_exit: 2 },
        Case { what: "item 7: an obstacle centre beyond the coordinate bound", file: None, args: &["run", "--set", "obstacles.0.center.0=1e308"], want_exit: 2 },
        Case { what: "item 7: a 1e-5 m by 1e5 m ellipse with the look-ahead output (its distance overflows)", file: None, args: &["run", "--set", "controller.output=look-ahead", "--set", "obstacles.0.a=[[1e10, 0], [0, 1e-10]]"], want_exit: 3 },
        Case { what: "item 10: a FIFO as the scenario", file: None, args: &["run", "fifo.toml"], want_exit: 2 },
        Case { what: "item 10: a directory as the scenario", file: None, args: &["run", "."], want_exit: 2 },
        Case { what: "item 10: a device as the scenario", file: None, args: &["run", "/dev/zero"], want_exit: 2 },
        Case { what: "item 12: the second of two `--set` of one field is named", file: None, args: &["run", "--set", "controller.rho0=2", "--set", "controller.rho0=true"], want_exit: 2 },
        Case { what: "item 12: a table override is named, its number short", file: None, args: &["run", "--set", "vehicle={m_c=-1e300}"], want_exit: 2 },
        Case { what: "item 13: a positive-definite ellipse of 1e100 m (scale-free test, magnitude message)", file: Some("[[obstacles]]\nkind = \"ellipse\"\ncenter = [0, 0]\na = [[1e-200, 0], [0, 1e-200]]\n"), args: &[], want_exit: 2 },
        Case { what: "item 14: dt = control_period = record_period = 10 s > duration", file: None, args: &["run", "--set", "simulation.dt=10", "--set", "simulation.control_period=10", "--set", "simulation.record_period=10"], want_exit: 2 },
        Case { what: "item 14: a record period above the duration", file: None, args: &["run", "--set", "simulation.record_period=1"], want_exit: 2 },
        Case { what: "item 17: an unknown subcommand (clap's usage error, see below)", file: None, args: &["frobnicate"], want_exit: 2 },
        Case { what: "item 17: an unknown flag (clap's usage error, see below)", file: None, args: &["run", "--frob"], want_exit: 2 },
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
        // round 2: input — a case that names `fifo.toml` gets a FIFO of that name.
        if c.args.contains(&"fifo.toml") {
            mkfifo(&tmp.path().join("fifo.toml"));
        }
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
            None => format!("`asgism {}`", shown_args(c.args)),
        };
        md.push_str(&format!(
            "| {} | {} | {code} | {} | {} | {} |\n",
            c.what,
            input,
            if wrote { "yes" } else { "no" },
            status.unwrap_or_else(|| "–".into()),
            errors[0].replace('|', "\\|").replace('<', "&lt;")
        ));
    }
    md.push_str(&round2_input_section());
    // round 2: output (its own table: these cases do not fit the form above)
    // The output cases run once per `cargo test`, in tests/reliability_output.rs; their
    // rows are recomputed here only for the full checks (.ci/run) and for a bless.
    if common::full_checks() {
        md.push_str(&output_cases::section());
    } else {
        md.push_str(&committed_output_section());
    }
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

// round 2: input — helpers and the section of commands run as written.

/// Arguments as the table shows them: control characters escaped (`\n`), `|` escaped.
fn shown_args(args: &[&str]) -> String {
    let one = |a: &str| -> String {
        a.chars()
            .map(|ch| {
                if ch.is_control() {
                    ch.escape_debug().to_string()
                } else {
                    ch.to_string()
                }
            })
            .collect()
    };
    args.iter()
        .map(|a| one(a))
        .collect::<Vec<_>>()
        .join(" ")
        .replace('|', "\\|")
}

/// Makes a FIFO (named pipe) at `path`.
fn mkfifo(path: &Path) {
    let st = std::process::Command::new("mkfifo")
        .arg(path)
        .status()
        .expect("mkfifo runs");
    assert!(st.success(), "mkfifo {}", path.display());
}

/// The contents of a [`Verbatim`] file that is made a FIFO instead.
const FIFO: &str = "<a FIFO>";

/// A command of the round-2 section, run as written in an empty directory.
struct Verbatim {
    what: &'static str,
    /// Files written into the directory first: (name, contents).
    files: &'static [(&'static str, &'static str)],
    args: &'static [&'static str],
    want_exit: i32,
}

fn verbatim_cases() -> Vec<Verbatim> {
    vec![
        Verbatim {
            what: "item 1: the issue's run of 1e6 s recorded every 1 ms (1e9 rows)",
            files: &[],
            args: &[
                "run",
                "--no-figures",
                "--set",
                "simulation.duration=1e6",
                "--set",
                "simulation.record_period=0.001",
                "--out",
                "out",
            ],
            want_exit: 2,
        },
        Verbatim {
            what: "item 1: 1e5 s recorded every 1 ms, in a file",
            files: &[(
                "long.toml",
                "[simulation]\nduration = 1e5\nrecord_period = 0.001\n",
            )],
            args: &["run", "long.toml", "--no-figures", "--out", "out"],
            want_exit: 2,
        },
        Verbatim {
            what: "item 1: `compare` holds one recording per controller (125,001 rows for each controller)",
            files: &[],
            args: &[
                "compare",
                "--no-figures",
                "--set",
                "simulation.duration=125",
                "--set",
                "simulation.record_period=0.001",
                "--out",
                "out",
            ],
            want_exit: 2,
        },
        Verbatim {
            what: "item 4: the default output folder of `--set name=..`",
            files: &[],
            args: &[
                "run",
                "--no-figures",
                "--set",
                "name=..",
                "--set",
                "simulation.duration=0.5",
            ],
            want_exit: 2,
        },
        Verbatim {
            what: "item 12: the second of two `--set simulation.duration` is named",
            files: &[],
            args: &[
                "run",
                "--no-figures",
                "--set",
                "simulation.duration=0.5",
                "--set",
                "simulation.duration=true",
                "--out",
                "out",
            ],
            want_exit: 2,
        },
        Verbatim {
            what: "item 12: the issue's table override of 1e300 s",
            files: &[],
            args: &[
                "run",
                "--no-figures",
                "--set",
                "simulation={duration=1e300}",
                "--out",
                "out",
            ],
            want_exit: 2,
        },
        Verbatim {
            what: "item 3: a newline in a campaign's controller name",
            files: &[(
                "c.toml",
                "controllers = [\"asg-ism-safe\\nx\"]\nsamples = 2\n",
            )],
            args: &["sweep", "c.toml", "--out", "out"],
            want_exit: 2,
        },
        Verbatim {
            what: "item 3: an escape sequence in a campaign's `set`",
            files: &[(
                "c.toml",
                "set = [\"controller.switching=a\\u001b[2Jb\"]\nsamples = 2\n",
            )],
            args: &["sweep", "c.toml", "--out", "out"],
            want_exit: 2,
        },
        Verbatim {
            what: "item 4: a campaign named `..` (default output folder)",
            files: &[("c.toml", "name = \"..\"\nsamples = 2\n")],
            args: &["sweep", "c.toml"],
            want_exit: 2,
        },
        Verbatim {
            what: "item 4: a campaign with an absolute name",
            files: &[("c.toml", "name = \"/tmp/x\"\nsamples = 2\n")],
            args: &["sweep", "c.toml"],
            want_exit: 2,
        },
        Verbatim {
            what: "item 10: a FIFO as the campaign",
            files: &[("c.toml", FIFO)],
            args: &["sweep", "c.toml", "--out", "out"],
            want_exit: 2,
        },
        Verbatim {
            what: "item 10: a FIFO as the campaign's base scenario",
            files: &[
                ("c.toml", "scenario = \"base.toml\"\nsamples = 2\n"),
                ("base.toml", FIFO),
            ],
            args: &["sweep", "c.toml", "--out", "out"],
            want_exit: 2,
        },
        Verbatim {
            what: "item 14: dt = control_period = record_period = 10 s, duration 0.5 s, in a file",
            files: &[(
                "steps.toml",
                "[simulation]\nduration = 0.5\ndt = 10\ncontrol_period = 10\nrecord_period = 10\n",
            )],
            args: &["run", "steps.toml", "--no-figures", "--out", "out"],
            want_exit: 2,
        },
    ]
}

/// The section after the table: commands the table's appended options would change,
/// the measured memory of the largest allowed run, and clap's usage errors (item 17).
fn round2_input_section() -> String {
    let mut md = String::from(
        "\n## More bad input, run as written\n\n\
         These commands run in an empty directory exactly as shown (the table above appends `--out out --no-figures --set simulation.duration=0.5`, which would change them). Each must exit 2 with one line and write nothing: neither `out/` nor anything else in the directory.\n\n\
         | case | input | exit | wrote anything? | message (first line of stderr) |\n|---|---|---|---|---|\n",
    );
    for c in verbatim_cases() {
        let tmp = sandbox();
        for (name, text) in c.files {
            if *text == FIFO {
                mkfifo(&tmp.path().join(name));
            } else {
                std::fs::write(tmp.path().join(name), text).unwrap();
            }
        }
        let out = common::command()
            .args(c.args)
            .current_dir(tmp.path())
            .output()
            .unwrap();
        let code = out.status.code().unwrap_or(-1);
        let stderr = String::from_utf8_lossy(&out.stderr);
        // One error line (a warning about the scenario may precede it), no control
        // character in any line.
        let lines: Vec<&str> = stderr.lines().filter(|l| l.starts_with("error:")).collect();
        assert_eq!(
            code, c.want_exit,
            "{}: exit {code}, stderr {stderr}",
            c.what
        );
        assert!(
            lines.len() == 1 && !stderr.chars().any(|ch| ch.is_control() && ch != '\n'),
            "{}: expected one error line, got {stderr}",
            c.what
        );
        // Nothing but the inputs, here or in the parent (`name = ..`).
        let entries: Vec<String> = std::fs::read_dir(tmp.path())
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| !c.files.iter().any(|(f, _)| f == n))
            .collect();
        assert!(entries.is_empty(), "{}: wrote {entries:?}", c.what);
        let mut input = format!("`asgism {}`", shown_args(c.args));
        for (name, text) in c.files.iter().rev() {
            let text = match *text {
                FIFO => "a FIFO".to_string(),
                t => format!("`{}`", t.trim_end().replace('\n', "⏎").replace('|', "\\|")),
            };
            input = format!("{name}: {text}; {input}");
        }
        md.push_str(&format!(
            "| {} | {} | {code} | no | {} |\n",
            c.what,
            input,
            lines[0].replace('|', "\\|").replace('<', "&lt;")
        ));
    }
    md.push_str(&format!(
        "\nThe caps (`crates/asgism-sim/src/scenario/mod.rs`): at most {} integration steps (`simulation.duration / simulation.dt`; memory does not grow with them) and at most {} recorded rows (`duration / record_period + 1`, 152 bytes each in memory, summed over the controllers of `asgism compare`); coordinates (start, goal, obstacle centres, half-plane offsets) within ±1e6 m, ellipse semi-axes within [1e-6, 1e6] m; `dt`, `control_period` and `record_period` at most the duration.\n",
        asgism_sim::scenario::MAX_STEPS,
        asgism_sim::scenario::MAX_RECORDED_ROWS
    ));
    md.push_str(MEASURED_MEMORY);
    md.push_str(&clap_usage_paragraph());
    md
}

/// Measured by hand with the commands it names (not re-measured by the test).
const MEASURED_MEMORY: &str = "\n### Measured memory of the largest allowed run\n\n\
The largest run the caps allow records 1,000,000 rows: `/usr/bin/time -v asgism run --no-figures --set simulation.duration=9999.99 --set simulation.record_period=0.01 --out run` (the paper scene, 9,999,990 steps) peaked at 155 MB resident (154,956 kB, \"Maximum resident set size\") and wrote a 363 MB `trajectory.csv` of 1,000,001 lines, in 28 s on the loaded 2-core machine; the same run with the figures and `replay.html` (without `--no-figures`) peaked at 182 MB (182,492 kB) in 31 s. Memory grows with the recorded rows only (152 bytes each), not with the steps. (Measured by hand with that command, not by this test.)\n";

/// Item 17: what clap prints for a usage error, counted here.
fn clap_usage_paragraph() -> String {
    let lines_of = |args: &[&str]| -> (i32, usize, String) {
        let tmp = sandbox();
        let out = common::command()
            .args(args)
            .current_dir(tmp.path())
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
        assert!(std::fs::read_dir(tmp.path()).unwrap().next().is_none());
        let first = stderr.lines().next().unwrap_or("").to_string();
        (
            out.status.code().unwrap_or(-1),
            stderr.lines().filter(|l| !l.trim().is_empty()).count(),
            first,
        )
    };
    let (c1, n1, f1) = lines_of(&["frobnicate"]);
    let (c2, n2, f2) = lines_of(&["run", "--frob"]);
    assert_eq!((c1, c2), (2, 2), "clap usage errors exit 2");
    assert!(f1.starts_with("error: ") && f2.starts_with("error: "));
    format!(
        "\n### Usage errors of the command line (item 17)\n\n\
         A mistyped subcommand or flag is a usage error of the command line, not bad input in a scenario or campaign, and keeps clap's standard form: `asgism frobnicate` prints {n1} non-empty lines (`{f1}`, a tip where clap has one, the usage line and `For more information, try '--help'.`), `asgism run --frob` prints {n2}; both exit 2 and write nothing. We keep it because the usage line and the tip (\"a similar subcommand exists\") are what a user needs to correct the command, and the first line alone is still the error with the `error:` prefix every other message has. The README's one-line promise is scoped accordingly: bad input in a scenario or campaign file, a `--set` override or an option's value gets one line; a command line clap cannot parse gets clap's usage message.\n"
    )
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
            // Nor is the directory's lock file (crates/asgism-cli/src/lock.rs).
            .filter(|n| n != ".asgism.lock")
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

/// The output cases' section of the committed `docs/reliability.md` (from its heading
/// to the kill section), standing in for [`output_cases::section`] when the full checks
/// are off.
fn committed_output_section() -> String {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/reliability.md");
    let doc = std::fs::read_to_string(path).unwrap_or_default();
    let start = doc
        .find("\n## Round 2: output directories")
        .unwrap_or(doc.len());
    let end = doc[start..]
        .find("\n## A run killed")
        .map_or(doc.len(), |i| start + i);
    doc[start..end].to_string()
}
