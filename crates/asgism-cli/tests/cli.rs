//! Integration tests of the `asgism` command-line tool: the files a run writes, the
//! `--set` overrides, the exit statuses (0 ok, 2 bad input, 3 numerical failure) and
//! the one-line error messages.

mod common;
// Section 4, bad input (a module of this test binary, not a binary of its own).
#[path = "cli/bad_input.rs"]
mod bad_input;

use common::{s, tmp, Run};
use std::path::{Path, PathBuf};

/// Every numeric column of `trajectory.csv` for the full-state output, in order.
const FULL_STATE_HEADER: &str =
    "t,x,y,theta,phi_r,phi_l,dphi_r,dphi_l,tau_r,tau_l,cost,lyapunov,s_1,s_2,s_3,s_4,s_5";

/// The first eight bytes of every PNG file.
const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'];

/// The figure stems a run writes, each as `.svg` and `.png`.
const FIGURES: [&str; 5] = [
    "fig2_trajectory",
    "fig3_control",
    "fig4_lyapunov",
    "fig5_sliding",
    "fig6_cost",
];

/// Options that keep a run short.
const FAST: [&str; 3] = ["--no-figures", "--set", "simulation.duration=1"];

/// Runs `asgism` with `args` in `cwd` (so that a default `out/` lands there). Scenario
/// warnings (`warning: …` lines) are legal extra output; the assertions below are about
/// errors, so they see stderr without them.
fn asgism_in(cwd: &Path, args: &[&str]) -> Run {
    common::asgism(cwd, args, &[]).without_warnings()
}

/// `run` followed by `extra`, with `--out dir`.
fn run_args<'a>(dir: &'a Path, extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec!["run", "--out", s(dir)];
    v.extend_from_slice(extra);
    v
}

/// Header and numeric rows of a CSV file; panics on a field that is not an `f64`.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap_or_else(|| panic!("{} is empty", path.display()))
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .enumerate()
        .map(|(i, line)| {
            let row: Vec<f64> = line
                .split(',')
                .map(|f| {
                    f.parse::<f64>().unwrap_or_else(|e| {
                        panic!(
                            "{} row {}: `{f}` is not a number: {e}",
                            path.display(),
                            i + 1
                        )
                    })
                })
                .collect();
            assert_eq!(
                row.len(),
                header.len(),
                "{} row {}: {} fields for {} columns",
                path.display(),
                i + 1,
                row.len(),
                header.len()
            );
            row
        })
        .collect();
    (header, rows)
}

fn read_json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    serde_json::from_str(&text)
        .unwrap_or_else(|e| panic!("{} is not JSON: {e}\n{text}", path.display()))
}

fn read_toml(path: &Path) -> toml::Table {
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    toml::from_str(&text).unwrap_or_else(|e| panic!("{} is not TOML: {e}\n{text}", path.display()))
}

/// The value at a dotted path of a TOML table.
fn toml_get<'a>(t: &'a toml::Table, key: &str) -> Option<&'a toml::Value> {
    let mut segs = key.split('.');
    let mut v = t.get(segs.next()?)?;
    for seg in segs {
        v = v.as_table()?.get(seg)?;
    }
    Some(v)
}

// ---------------------------------------------------------------------------------------
// 1. A full run of the built-in scenario.
// ---------------------------------------------------------------------------------------

#[test]
fn run_builtin_writes_trajectory_summary_and_figures() {
    let t = tmp();
    let dir = t.path().join("paper");
    let r = asgism_in(
        t.path(),
        &run_args(&dir, &["--set", "simulation.duration=2"]),
    );
    r.assert_code(0);

    let (header, rows) = read_csv(&dir.join("trajectory.csv"));
    let joined = header.join(",");
    assert!(
        joined.starts_with(FULL_STATE_HEADER),
        "trajectory.csv header is `{joined}`"
    );
    assert!(rows.len() > 100, "only {} rows", rows.len());
    for (i, row) in rows.iter().enumerate() {
        assert!(
            row.iter().all(|v| v.is_finite()),
            "row {} of a completed run has a non-finite field: {row:?}",
            i + 1
        );
    }
    let times: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(times[0], 0.0, "the first row is not t = 0");
    assert!(
        times.windows(2).all(|w| w[1] > w[0]),
        "time is not increasing"
    );
    let last = *times.last().expect("rows");
    assert!(
        (last - 2.0).abs() < 1e-9,
        "the last row is at t = {last}, not at the 2 s horizon"
    );

    let summary = read_json(&dir.join("summary.json"));
    for key in [
        "status",
        "final_distance",
        "reached",
        "time_to_goal",
        "min_clearance",
        "time_in_obstacles",
        "max_abs_torque",
        "control_effort",
    ] {
        assert!(
            summary.get(key).is_some(),
            "summary.json has no `{key}`: {summary}"
        );
    }
    assert_eq!(summary["status"], "completed", "{summary}");
    assert_eq!(summary["reached"], false, "{summary}");
    let d = summary["final_distance"].as_f64().expect("final_distance");
    assert!(d > 20.0 && d < 25.0, "final_distance {d}");

    for stem in FIGURES {
        let svg = dir.join(format!("{stem}.svg"));
        let text = std::fs::read_to_string(&svg)
            .unwrap_or_else(|e| panic!("cannot read {}: {e}", svg.display()));
        assert!(
            text.contains("<svg"),
            "{} is not an SVG file",
            svg.display()
        );
        let png = dir.join(format!("{stem}.png"));
        let bytes =
            std::fs::read(&png).unwrap_or_else(|e| panic!("cannot read {}: {e}", png.display()));
        assert!(
            bytes.len() > 100 && bytes[..8] == PNG_SIGNATURE,
            "{} is not a PNG file",
            png.display()
        );
    }
    assert!(
        dir.join("scenario.toml").is_file(),
        "no scenario.toml was written"
    );
}

#[test]
fn no_figures_writes_no_figures() {
    let t = tmp();
    let dir = t.path().join("o");
    asgism_in(t.path(), &run_args(&dir, &FAST)).assert_code(0);
    assert!(dir.join("trajectory.csv").is_file());
    for stem in FIGURES {
        for ext in ["svg", "png"] {
            let p = dir.join(format!("{stem}.{ext}"));
            assert!(!p.exists(), "{} written despite --no-figures", p.display());
        }
    }
}

#[test]
fn default_out_dir_is_out_slash_scenario_name() {
    let t = tmp();
    let file = t.path().join("mine.toml");
    std::fs::write(&file, "name = \"my-run\"\n").unwrap();
    let mut args = vec!["run", s(&file)];
    args.extend_from_slice(&FAST);
    asgism_in(t.path(), &args).assert_code(0);
    let dir = t.path().join("out").join("my-run");
    assert!(
        dir.join("summary.json").is_file(),
        "{} has no summary.json",
        dir.display()
    );
}

// ---------------------------------------------------------------------------------------
// 2. The look-ahead output.
// ---------------------------------------------------------------------------------------

#[test]
fn look_ahead_output_has_two_sliding_columns() {
    let t = tmp();
    let dir = t.path().join("la");
    let mut extra = FAST.to_vec();
    extra.extend_from_slice(&["--set", "controller.output=look-ahead"]);
    asgism_in(t.path(), &run_args(&dir, &extra)).assert_code(0);
    let (header, rows) = read_csv(&dir.join("trajectory.csv"));
    assert!(
        header.iter().any(|h| h == "s_1") && header.iter().any(|h| h == "s_2"),
        "header {header:?} lacks s_1, s_2"
    );
    assert!(
        !header.iter().any(|h| h == "s_3"),
        "header {header:?} has s_3 for a 2-dimensional output"
    );
    assert!(rows.len() > 50, "only {} rows", rows.len());
    let summary = read_json(&dir.join("summary.json"));
    assert_eq!(summary["status"], "completed", "{summary}");
}

// ---------------------------------------------------------------------------------------
// 3. `asgism scenario`.
// ---------------------------------------------------------------------------------------

#[test]
fn scenario_prints_a_runnable_scenario() {
    let t = tmp();
    let r = asgism_in(t.path(), &["scenario"]);
    r.assert_code(0);
    let shipped = include_str!("../../../scenarios/paper.toml");
    assert_eq!(
        r.stdout, shipped,
        "`asgism scenario` is not scenarios/paper.toml"
    );
    let parsed: toml::Table = toml::from_str(&r.stdout).expect("`asgism scenario` is not TOML");
    assert_eq!(parsed["name"].as_str(), Some("paper"));

    let file = t.path().join("copy.toml");
    std::fs::write(&file, &r.stdout).unwrap();
    let dir = t.path().join("copy-out");
    let mut extra = vec![s(&file)];
    extra.extend_from_slice(&FAST);
    asgism_in(t.path(), &run_args(&dir, &extra)).assert_code(0);
    assert_eq!(read_json(&dir.join("summary.json"))["status"], "completed");
}

#[test]
fn written_scenario_toml_reproduces_the_run() {
    let t = tmp();
    let a = t.path().join("a");
    let b = t.path().join("b");
    let mut extra = FAST.to_vec();
    extra.extend_from_slice(&["--set", "controller.rho0=2", "--set", "vehicle.m_c=18"]);
    asgism_in(t.path(), &run_args(&a, &extra)).assert_code(0);
    let written = a.join("scenario.toml");
    asgism_in(t.path(), &run_args(&b, &[s(&written), "--no-figures"])).assert_code(0);
    let ta = std::fs::read(a.join("trajectory.csv")).unwrap();
    let tb = std::fs::read(b.join("trajectory.csv")).unwrap();
    assert!(
        ta == tb,
        "re-running the written scenario.toml gives a different trajectory"
    );
    assert_eq!(
        std::fs::read_to_string(&written).unwrap(),
        std::fs::read_to_string(b.join("scenario.toml")).unwrap(),
        "the effective scenario is not a fixed point"
    );
}

// ---------------------------------------------------------------------------------------
// 5. The documented `--set` keys are accepted and end up in scenario.toml.
// ---------------------------------------------------------------------------------------

/// Runs the built-in scenario for 0.5 s with `--set key=value` and checks that the
/// effective scenario.toml holds `value` at `key`.
fn assert_set_accepted(key: &str, value: &str) {
    let t = tmp();
    let dir = t.path().join("o");
    let set = format!("{key}={value}");
    let r = asgism_in(
        t.path(),
        &run_args(
            &dir,
            &[
                "--no-figures",
                "--set",
                "simulation.duration=0.5",
                "--set",
                &set,
            ],
        ),
    );
    r.assert_code(0);
    let sc = read_toml(&dir.join("scenario.toml"));
    let got = toml_get(&sc, key).unwrap_or_else(|| panic!("scenario.toml has no `{key}`:\n{sc}"));
    match value.parse::<f64>() {
        Ok(want) => {
            let got = match got {
                toml::Value::Float(f) => *f,
                toml::Value::Integer(i) => *i as f64,
                other => panic!("`{key}` in scenario.toml is {other:?}, not a number"),
            };
            assert!(
                (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                "`{key}` in scenario.toml is {got}, not {want}"
            );
        }
        Err(_) => assert_eq!(
            got.as_str(),
            Some(value),
            "`{key}` in scenario.toml is {got:?}"
        ),
    }
    assert_eq!(read_json(&dir.join("summary.json"))["status"], "completed");
}

macro_rules! set_accepted {
    ($($name:ident: $key:literal = $value:literal;)*) => {
        $(
            #[test]
            fn $name() {
                assert_set_accepted($key, $value);
            }
        )*
    };
}

set_accepted! {
    set_output_look_ahead: "controller.output" = "look-ahead";
    set_lookahead: "controller.lookahead" = "0.4";
    set_theta: "controller.theta" = "0.2";
    set_rho: "controller.rho" = "0.02";
    set_rho0: "controller.rho0" = "2";
    set_f_plus: "controller.f_plus" = "5";
    set_duration: "simulation.duration" = "0.7";
    set_dt: "simulation.dt" = "0.0005";
    set_vehicle_m_c: "vehicle.m_c" = "17.5";
    set_vehicle_m_w: "vehicle.m_w" = "1.25";
    set_vehicle_i_c: "vehicle.i_c" = "0.15";
    set_vehicle_i_w: "vehicle.i_w" = "0.05";
    set_vehicle_i_m: "vehicle.i_m" = "0.025";
    set_vehicle_d: "vehicle.d" = "0.05";
    set_vehicle_l: "vehicle.l" = "0.17";
    set_vehicle_r: "vehicle.r" = "0.1";
}

/// `--set controller.output=full-state` on a look-ahead scenario (not the default it
/// would be on the built-in one) switches the law: five sliding columns, the full-state
/// header.
#[test]
fn set_output_full_state_switches_a_look_ahead_scenario() {
    let t = tmp();
    let dir = t.path().join("o");
    let file = common::workspace_path("scenarios/paper-lookahead.toml");
    let args = [
        "run",
        s(&file),
        "--out",
        s(&dir),
        "--no-figures",
        "--set",
        "simulation.duration=0.5",
        "--set",
        "controller.output=full-state",
    ];
    asgism_in(t.path(), &args).assert_code(0);
    let (header, _) = read_csv(&dir.join("trajectory.csv"));
    assert!(
        header.join(",").starts_with(FULL_STATE_HEADER),
        "{header:?}"
    );
    let sc = read_toml(&dir.join("scenario.toml"));
    assert_eq!(
        toml_get(&sc, "controller.output").and_then(|v| v.as_str()),
        Some("full-state")
    );
    // Without the override the same file runs the look-ahead output (2 sliding columns).
    let dir2 = t.path().join("o2");
    let args = [
        "run",
        s(&file),
        "--out",
        s(&dir2),
        "--no-figures",
        "--set",
        "simulation.duration=0.5",
    ];
    asgism_in(t.path(), &args).assert_code(0);
    let (header, _) = read_csv(&dir2.join("trajectory.csv"));
    assert!(header.iter().any(|h| h == "s_2") && !header.iter().any(|h| h == "s_3"));
}

/// The last `--set simulation.duration` wins over an earlier one (0.5 s, then 0.7 s):
/// the run lasts 0.7 s, with 700 control updates at 1 ms.
#[test]
fn set_duration_sets_the_horizon() {
    let t = tmp();
    let dir = t.path().join("o");
    let extra = [
        "--no-figures",
        "--set",
        "simulation.duration=0.5",
        "--set",
        "simulation.duration=0.7",
    ];
    asgism_in(t.path(), &run_args(&dir, &extra)).assert_code(0);
    let summary = read_json(&dir.join("summary.json"));
    let duration = summary["duration"].as_f64().unwrap();
    assert!((duration - 0.7).abs() < 1e-9, "{summary}");
    assert_eq!(summary["control_updates"], 700, "{summary}");
    let (_, rows) = read_csv(&dir.join("trajectory.csv"));
    let last_t = rows.last().unwrap()[0];
    assert!((last_t - 0.7).abs() < 1e-9, "last row at t = {last_t}");
}

#[test]
fn set_dt_changes_the_integration_step() {
    // With dt = 0.0005 and the default control period 0.001, 1 s has 1000 updates.
    let t = tmp();
    let dir = t.path().join("o");
    let mut extra = FAST.to_vec();
    extra.extend_from_slice(&["--set", "simulation.dt=0.0005"]);
    asgism_in(t.path(), &run_args(&dir, &extra)).assert_code(0);
    let summary = read_json(&dir.join("summary.json"));
    assert_eq!(summary["control_updates"], 1000, "{summary}");
}

// ---------------------------------------------------------------------------------------
// 6. Numerical failures: exit 3, results written with the failure status.
// ---------------------------------------------------------------------------------------

fn assert_numerical_failure(sets: &[&str], status: &str) {
    let t = tmp();
    let dir = t.path().join("fail");
    let mut extra = FAST.to_vec();
    for set in sets {
        extra.extend_from_slice(&["--set", set]);
    }
    let r = asgism_in(t.path(), &run_args(&dir, &extra));
    r.assert_code(3);
    assert!(
        r.stderr.starts_with("error:") && r.stderr.lines().count() == 1,
        "stderr is not one `error:` line:\n{}",
        r.describe()
    );
    let summary = read_json(&dir.join("summary.json"));
    assert_ne!(summary["status"], "completed", "{summary}");
    assert_eq!(summary["status"], status, "{summary}");
    assert_eq!(summary["reached"], false, "{summary}");
    let (header, _) = read_csv(&dir.join("trajectory.csv"));
    assert_eq!(header[0], "t");
    assert!(dir.join("scenario.toml").is_file());
}

#[test]
fn singular_look_ahead_jacobian_exits_3() {
    assert_numerical_failure(
        &["controller.output=look-ahead", "controller.lookahead=0"],
        "singular",
    );
}

#[test]
fn singular_full_state_without_regularisation_exits_3() {
    assert_numerical_failure(
        &["controller.output=full-state", "controller.rho=0"],
        "singular",
    );
}

// ---------------------------------------------------------------------------------------
// 7. Existing output directories.
// ---------------------------------------------------------------------------------------

#[test]
fn run_keeps_unrelated_files_in_the_output_directory() {
    let t = tmp();
    let dir = t.path().join("existing");
    std::fs::create_dir(&dir).unwrap();
    std::fs::write(dir.join("keep.txt"), "user notes\n").unwrap();
    asgism_in(t.path(), &run_args(&dir, &FAST)).assert_code(0);
    assert_eq!(
        std::fs::read_to_string(dir.join("keep.txt")).unwrap(),
        "user notes\n"
    );
    assert!(dir.join("trajectory.csv").is_file());
    let leftovers: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.file_name()
                .is_some_and(|n| n.to_string_lossy().contains(".tmp"))
        })
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
}

#[test]
fn failed_run_leaves_previous_results_untouched() {
    let t = tmp();
    let dir = t.path().join("existing");
    asgism_in(t.path(), &run_args(&dir, &FAST)).assert_code(0);
    let names = ["trajectory.csv", "summary.json", "scenario.toml"];
    let before: Vec<Vec<u8>> = names
        .iter()
        .map(|n| std::fs::read(dir.join(n)).unwrap())
        .collect();

    let mut extra = FAST.to_vec();
    extra.extend_from_slice(&["--set", "vehicle.m_c=-1"]);
    asgism_in(t.path(), &run_args(&dir, &extra)).assert_code(2);
    let bad = t.path().join("bad.toml");
    std::fs::write(&bad, "[vehicle\n").unwrap();
    let mut extra = vec![s(&bad)];
    extra.extend_from_slice(&FAST);
    asgism_in(t.path(), &run_args(&dir, &extra)).assert_code(2);

    for (n, b) in names.iter().zip(&before) {
        let after = std::fs::read(dir.join(n)).unwrap();
        assert!(after == *b, "{n} changed after a bad-input run");
    }
}
