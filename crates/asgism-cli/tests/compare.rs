//! `asgism compare`: on the paper scene it writes the comparison table (CSV and
//! Markdown, one row per controller) and the four overlay figure files; its numbers do
//! not depend on the number of threads; bad input exits with status 2 and writes nothing.

mod common;

use common::Run;
use std::path::Path;

const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'];

const HEADER: &str = "controller,status,reached,time_to_goal_s,final_distance_m,min_clearance_m,\
time_in_obstacles_s,collisions,control_effort_N2m2s,peak_torque_Nm,chattering_Nm_per_s,mean_update_us";

fn asgism(cwd: &Path, args: &[&str], threads: Option<&str>) -> Run {
    match threads {
        Some(n) => common::asgism(cwd, args, &[("RAYON_NUM_THREADS", n)]),
        None => common::asgism(cwd, args, &[]),
    }
}

#[test]
fn compare_on_the_paper_scene_writes_the_table_and_the_figures() {
    let tmp = tempfile::tempdir().unwrap();
    let o = asgism(tmp.path(), &["compare"], None);
    o.ok();
    let dir = tmp.path().join("out/paper/compare");

    let csv = std::fs::read_to_string(dir.join("comparison.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], HEADER);
    let names: Vec<&str> = lines[1..]
        .iter()
        .map(|l| l.split(',').next().unwrap())
        .collect();
    // The registry's list, in its order (a new controller needs no edit here).
    assert_eq!(names, asgism_sim::controllers::compare_default());
    for l in &lines[1..] {
        assert_eq!(l.split(',').count(), 12, "{l}");
    }

    let md = std::fs::read_to_string(dir.join("comparison.md")).unwrap();
    assert!(md.contains("footprint disc radius 0.2 m"), "{md}");
    for n in &names {
        assert!(md.contains(&format!("| {n} |")), "{n} missing from\n{md}");
    }
    assert!(o.stdout.contains("| controller | status |"));

    for stem in ["compare_paths", "compare_torques"] {
        let png = std::fs::read(dir.join(format!("{stem}.png"))).unwrap();
        assert_eq!(png[..8], PNG_SIGNATURE, "{stem}.png");
        let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).unwrap();
        assert!(svg.contains("<svg"), "{stem}.svg");
    }
    assert!(dir.join("scenario.toml").is_file());
}

/// Every column but the wall-clock update time is the same on one thread and on two.
#[test]
fn results_do_not_depend_on_the_thread_count() {
    let tmp = tempfile::tempdir().unwrap();
    let table = |threads: &str| {
        let out = format!("t{threads}");
        let o = asgism(
            tmp.path(),
            &[
                "compare",
                "--controllers",
                "asg-ism/look-ahead,cbf,dwa,smc",
                "--no-figures",
                "--out",
                &out,
            ],
            Some(threads),
        );
        o.ok();
        let csv = std::fs::read_to_string(tmp.path().join(&out).join("comparison.csv")).unwrap();
        csv.lines()
            .map(|l| l.rsplit_once(',').unwrap().0.to_string())
            .collect::<Vec<_>>()
    };
    assert_eq!(table("1"), table("2"));
}

#[test]
fn bad_input_exits_2_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    for (args, want) in [
        (
            vec!["compare", "--controllers", "apf,pid"],
            "--controllers pid: unknown controller",
        ),
        (
            vec!["compare", "--controllers", "apf,apf"],
            "--controllers: apf is listed twice",
        ),
        (
            vec!["compare", "--footprint", "-1"],
            "--footprint -1: must be a finite number ≥ 0",
        ),
        (
            vec!["compare", "--set", "controller.cbf.k0=-1"],
            "controller.cbf.k0 = -1",
        ),
    ] {
        let o = asgism(tmp.path(), &args, None);
        assert_eq!(o.code, Some(2), "{args:?}\n{}", o.describe());
        let err = &o.stderr;
        let errors = o.errors();
        assert_eq!(errors.len(), 1, "{args:?}: {err}");
        assert!(errors[0].contains(want), "{args:?}: {err}");
    }
    assert!(!tmp.path().join("out").exists());
}

/// README: `compare` exits 0 once the table is written, whatever each controller's
/// status; a baseline that fails (`infeasible`) is a row with its status. The CBF
/// configuration is the one whose inflated obstacles contradict each other at the start
/// (`crates/asgism-sim/tests/baselines.rs`).
#[test]
fn a_failing_baseline_is_a_row_and_compare_exits_0() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = common::workspace_path("scenarios/narrow-passage.toml");
    let o = asgism(
        tmp.path(),
        &[
            "compare",
            common::s(&scene),
            "--controllers",
            "cbf,asg-ism/look-ahead",
            "--set",
            "controller.cbf.margin=1.0",
            "--set",
            "start.x=-0.15",
            "--set",
            "start.y=0.0",
            "--set",
            "simulation.duration=2",
            "--no-figures",
            "--out",
            "cmp",
        ],
        None,
    );
    o.ok();
    let csv = std::fs::read_to_string(tmp.path().join("cmp/comparison.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 2, "{csv}");
    assert_eq!(rows[0][..3], ["cbf", "infeasible", "false"], "{csv}");
    assert_eq!(rows[1][..2], ["asg-ism/look-ahead", "completed"], "{csv}");
    let md = std::fs::read_to_string(tmp.path().join("cmp/comparison.md")).unwrap();
    assert!(md.contains("| cbf | infeasible |"), "{md}");
}

/// `asgism compare --help` names every controller that compare runs by default (the
/// list comes from the registry, so a new controller cannot be missing from it), and
/// the one-line summary of `asgism --help` points to that list instead of copying it.
#[test]
fn help_lists_every_registered_controller() {
    let out = common::command()
        .args(["compare", "--help"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let help = String::from_utf8(out.stdout).unwrap();
    for name in asgism_sim::controllers::compare_default() {
        assert!(help.contains(name), "{name} missing from:\n{help}");
    }
    // The one-line summary lists no names that could go stale: it points to the list.
    let out = common::command().arg("--help").output().unwrap();
    let top = String::from_utf8(out.stdout).unwrap();
    assert!(
        top.contains("every registered controller") && top.contains("`--controllers` lists them"),
        "{top}"
    );
}

/// `--measurement` appends the grid of issue 24: each compared controller measured
/// exactly and through 4096/1024/500 counts with each estimator (10 rows per
/// controller), and the generated reading; the cells are those of `asgism run` with the
/// same `--set`s (here: 4096 counts, the observer, 3 s).
#[test]
fn measurement_appends_every_chain_for_every_controller() {
    let tmp = tempfile::tempdir().unwrap();
    let args = [
        "compare",
        "--controllers",
        "asg-ism-safe,cbf",
        "--set",
        "simulation.duration=3",
        "--measurement",
        "--no-figures",
        "--out",
        "c",
    ];
    asgism(tmp.path(), &args, None).ok();
    let md = std::fs::read_to_string(tmp.path().join("c/comparison.md")).unwrap();
    let rows: Vec<&str> = md
        .lines()
        .filter(|l| l.starts_with("| exact |") || (l.starts_with("| ") && l.contains(" counts, ")))
        .collect();
    assert_eq!(rows.len(), 20, "{md}");
    for est in ["observer", "levant", "backward-difference"] {
        for n in ["4096", "1024", "500"] {
            for c in ["asg-ism-safe", "cbf"] {
                let head = format!("| {n} counts, {est} | {c} |");
                assert!(rows.iter().any(|r| r.starts_with(&head)), "{head}\n{md}");
            }
        }
    }
    assert!(md.contains("**Least chattering among the controllers that reach the goal**"));
    // The 4096-count observer row of asg-ism-safe is `asgism run`'s summary.
    asgism(
        tmp.path(),
        &[
            "run",
            "--set",
            "controller.kind=asg-ism-safe",
            "--set",
            "simulation.duration=3",
            "--set",
            "sensors.encoder.counts=4096",
            "--out",
            "r",
        ],
        None,
    )
    .ok();
    let s = std::fs::read_to_string(tmp.path().join("r/summary.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&s).unwrap();
    let chat = v["chattering"].as_f64().unwrap();
    let row = rows
        .iter()
        .find(|r| r.starts_with("| 4096 counts, observer | asg-ism-safe |"))
        .unwrap();
    let cell: f64 = row.split('|').nth(6).unwrap().trim().parse().unwrap();
    assert!(
        (cell - chat).abs() <= 5e-4 * chat.max(1.0),
        "{cell} vs {chat}"
    );
}
