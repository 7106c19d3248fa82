//! Scenario inputs a user can type that must be refused at validation, before any
//! simulation, with one printable line naming the file, the field and the value
//! (issue 15, items 1, 3, 4, 7, 10, 12, 13, 14), and the typed end status of a run
//! whose metrics are not finite (item 7).

use asgism_sim::input::{self, escape_control, printable, short_num, short_numbers};
use asgism_sim::scenario::{self, MAX_RECORDED_ROWS, MAX_STEPS};
use asgism_sim::{run, RunOptions, ScenarioError, Status};
use std::path::{Path, PathBuf};

const PAPER: &str = "built-in paper scenario";

fn sets(pairs: &[(&str, &str)]) -> Vec<(String, String)> {
    pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

/// The error of the paper scenario with these overrides, as a message.
fn err(pairs: &[(&str, &str)]) -> String {
    let e = scenario::from_str(scenario::PAPER_TOML, PAPER, &sets(pairs))
        .expect_err("the overrides must be refused");
    let m = e.to_string();
    assert_one_printable_line(&m);
    m
}

/// The error of a scenario text.
fn err_text(text: &str) -> String {
    let m = scenario::from_str(text, "s.toml", &[])
        .expect_err("the file must be refused")
        .to_string();
    assert_one_printable_line(&m);
    m
}

fn assert_one_printable_line(m: &str) {
    assert!(
        !m.chars().any(char::is_control),
        "a control character in {m:?}"
    );
    assert!(
        !m.contains("0000000000000000000000000"),
        "a long numeral in {m:?}"
    );
}

fn ok(pairs: &[(&str, &str)]) -> asgism_sim::Scenario {
    scenario::from_str(scenario::PAPER_TOML, PAPER, &sets(pairs))
        .unwrap_or_else(|e| panic!("{pairs:?} must be accepted: {e}"))
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("asgism-input-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

// ---- item 1: recorded rows and steps are capped at validation ----

#[test]
fn item1_recorded_rows_above_the_cap_are_refused_naming_the_fields_and_the_cap() {
    let m = err(&[
        ("simulation.duration", "1e6"),
        ("simulation.record_period", "0.001"),
    ]);
    assert!(
        m.starts_with(
            "built-in paper scenario, --set simulation.record_period=0.001: simulation.record_period = 0.001: records 1000000001 rows"
        ),
        "{m}"
    );
    assert!(
        m.contains("simulation.duration = 1000000") && m.contains("cap of 1000000 rows"),
        "{m}"
    );
}

#[test]
fn item1_the_row_cap_is_exact() {
    // 60 s at dt = 1 ms: rows = steps / record_every + 1. At the cap: accepted.
    let steps = (MAX_RECORDED_ROWS - 1) as f64;
    let at_cap = ok(&[
        ("simulation.record_period", "0.001"),
        ("simulation.duration", &(steps * 0.001).to_string()),
    ]);
    assert_eq!(
        scenario::recorded_rows(at_cap.sim.n_steps(), at_cap.record_every),
        MAX_RECORDED_ROWS
    );
    let m = err(&[
        ("simulation.record_period", "0.001"),
        ("simulation.duration", &((steps + 1.0) * 0.001).to_string()),
    ]);
    assert!(
        m.contains(&format!("records {} rows", MAX_RECORDED_ROWS + 1)),
        "{m}"
    );
    // What is recorded is what was counted (a short run, same arithmetic).
    let sc = ok(&[
        ("simulation.duration", "0.0105"),
        ("simulation.dt", "0.0005"),
        ("simulation.control_period", "0.0005"),
        ("simulation.record_period", "0.002"),
    ]);
    let r = run(&sc, RunOptions::default());
    assert_eq!(
        r.recording.samples.len(),
        scenario::recorded_rows(sc.sim.n_steps(), sc.record_every)
    );
}

#[test]
fn item1_steps_above_the_cap_are_refused_on_the_duration_in_short_form() {
    let m = err(&[
        ("simulation.duration", "2e6"),
        ("simulation.record_period", "10"),
    ]);
    assert!(
        m.contains("simulation.duration = 2000000: gives 2000000000 integration steps of simulation.dt = 0.001, more than the cap of 1000000000"),
        "{m}"
    );
    assert_eq!(MAX_STEPS, 1_000_000_000);
}

// ---- item 3: control characters are escaped in every message ----

#[test]
fn item3_a_newline_in_a_set_value_is_escaped() {
    let m = err(&[("controller.output", "a\nb")]);
    assert!(m.contains(r#"controller.output = "a\nb""#), "{m}");
}

#[test]
fn item3_a_newline_tab_nul_or_escape_in_a_set_key_is_escaped() {
    let m = err(&[("controller.a\tb\u{1b}[31m\0", "1")]);
    assert!(
        m.starts_with(r"--set controller.a\tb\u{1b}[31m\0=1: "),
        "{m}"
    );
}

#[test]
fn item3_control_characters_in_a_file_value_are_escaped() {
    let m = err_text("[controller]\noutput = \"x\\u001b[2Jy\\r\\nz\"\n");
    assert!(
        m.contains(r#"controller.output = "x\u{1b}[2Jy\r\nz""#),
        "{m}"
    );
}

#[test]
fn item3_a_newline_in_a_file_name_is_escaped() {
    let e = scenario::load(Path::new("no\nsuch\u{7}.toml"), &[]).unwrap_err();
    let m = e.to_string();
    assert_one_printable_line(&m);
    assert!(
        m.starts_with(r"no\nsuch\u{7}.toml: cannot read the file"),
        "{m}"
    );
}

#[test]
fn item3_escaping_keeps_printable_text_and_bidi_controls_are_escaped() {
    assert_eq!(escape_control(r"C:\dir é ∂ \n"), r"C:\dir é ∂ \n");
    assert_eq!(escape_control("a\u{202e}b\u{7f}"), r"a\u{202e}b\u{7f}");
    assert_eq!(printable("x\n"), r"x\n");
}

// ---- item 4: a name is one safe path component ----

#[test]
fn item4_names_that_are_not_one_safe_path_component_are_refused() {
    for bad in [
        "..", ".", "", "../../x", "/tmp/x", "a/b", "a\\b", "c:x", "a\nb", "a\0b",
    ] {
        let m = err(&[("name", &format!("\"{}\"", bad.escape_default()))]);
        assert!(
            m.contains("name = ") && m.contains("must be one safe path component"),
            "{bad:?}: {m}"
        );
        assert!(m.starts_with("built-in paper scenario, --set name="), "{m}");
    }
    let m = err_text("name = \"../../x\"\n");
    assert!(
        m.starts_with("s.toml:1:8: name = \"../../x\": must be one safe path component"),
        "{m}"
    );
    let long = "x".repeat(256);
    assert!(err_text(&format!("name = \"{long}\"\n")).contains("longer than 255 bytes"));
    for good in ["paper-2", "run 1 (copy)", ".hidden", "é", &"x".repeat(255)] {
        let sc = ok(&[("name", &format!("\"{good}\""))]);
        assert_eq!(sc.name, good);
    }
}

// ---- item 7: coordinate bounds, and never `completed` with a non-finite metric ----

#[test]
fn item7_coordinates_beyond_1e6_m_are_refused() {
    for (k, v) in [
        ("goal.x", "1e308"),
        ("start.y", "-1.000001e6"),
        ("obstacles.0.center.0", "1e308"),
    ] {
        let m = err(&[(k, v)]);
        assert!(m.contains("must be a coordinate within ±1e6 m"), "{k}: {m}");
    }
    let m = err(&[("goal.x", "1e308")]);
    assert!(m.contains("goal.x = 1e308:"), "{m}");
    ok(&[("goal.x", "1e6"), ("start.x", "-1e6")]);
    let m = err(&[("obstacles.2.half_planes.0", "[1, 0, 2e6]")]);
    assert!(
        m.contains("obstacles[2].half_planes[0] = [1.0, 0.0, 2000000.0]: lies farther than 1e6 m"),
        "{m}"
    );
}

#[test]
fn item7_a_run_with_a_non_finite_metric_ends_non_finite_metric_not_completed() {
    // Validation refuses such a goal; a library user can still build one.
    let mut sc = ok(&[("simulation.duration", "0.05")]);
    sc.scene.goal.x = 1e308;
    sc.scene.goal.y = 1e308;
    let r = run(&sc, RunOptions::default());
    assert_eq!(r.status, asgism_sim::RunStatus::Completed);
    assert_eq!(r.summary.status, Status::NonFiniteMetric);
    assert!(r.summary.status.is_failure());
    assert_eq!(r.summary.failure_time, Some(0.0));
    assert!(!r.summary.reached);
    // The same run with a finite goal completes.
    let sc = ok(&[("simulation.duration", "0.05")]);
    let r = run(&sc, RunOptions::default());
    assert_eq!(r.summary.status, Status::Completed);
    assert_eq!(r.summary.failure_time, None);
}

#[test]
fn item7_an_extreme_ellipse_with_the_look_ahead_output_never_completes_with_a_non_finite_metric() {
    let sc = ok(&[
        ("controller.output", "look-ahead"),
        ("simulation.duration", "2"),
        ("obstacles.0.a", "[[1e10, 0], [0, 1e-10]]"),
    ]);
    let s = run(&sc, RunOptions::default()).summary;
    eprintln!("extreme ellipse, look-ahead: {s:?}");
    if !s.status.is_failure() {
        for v in s.min_clearance_per_obstacle.iter().copied().chain([
            s.final_distance,
            s.min_clearance,
            s.control_effort,
            s.chattering,
            s.final_cost,
            s.max_norm_s,
        ]) {
            assert!(v.is_finite(), "{} with {s:?}", s.status);
        }
    }
}

#[test]
fn status_serialises_to_the_names_of_summary_json() {
    for st in Status::ALL {
        let json = serde_json::to_string(&st).unwrap();
        assert_eq!(json, format!("\"{}\"", st.as_str()));
        assert_eq!(serde_json::from_str::<Status>(&json).unwrap(), st);
        assert_eq!(st.as_str().parse::<Status>().unwrap(), st);
        assert_eq!(st.to_string(), st.as_str());
    }
    let names: Vec<&str> = Status::ALL.iter().map(|s| s.as_str()).collect();
    assert_eq!(
        names,
        [
            "completed",
            "stopped",
            "non_finite",
            "diverged",
            "singular",
            "infeasible",
            "no_path",
            "control_failed",
            "non_finite_metric"
        ]
    );
    assert!("frobnicated".parse::<Status>().is_err());
    assert!(!Status::Completed.is_failure() && !Status::Stopped.is_failure());
}

// ---- item 10: non-regular files are refused before they are opened ----

#[test]
fn item10_a_fifo_a_directory_and_a_device_are_refused_without_blocking() {
    let d = scratch("fifo");
    let fifo = d.join("f.toml");
    let st = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .expect("mkfifo runs");
    assert!(st.success());
    let (tx, rx) = std::sync::mpsc::channel();
    let f2 = fifo.clone();
    std::thread::spawn(move || {
        let _ = tx.send(scenario::load(&f2, &[]).map(|_| ()));
    });
    let r = rx
        .recv_timeout(std::time::Duration::from_secs(20))
        .expect("loading a FIFO must not block");
    let m = r.unwrap_err().to_string();
    assert_eq!(
        m,
        format!(
            "{}: cannot read the file: it is a FIFO (named pipe), not a regular file",
            fifo.display()
        )
    );
    let m = scenario::load(&d, &[]).unwrap_err().to_string();
    assert!(
        m.ends_with("cannot read the file: it is a directory, not a regular file"),
        "{m}"
    );
    let m = scenario::load(Path::new("/dev/zero"), &[])
        .unwrap_err()
        .to_string();
    assert_eq!(
        m,
        "/dev/zero: cannot read the file: it is a character device, not a regular file"
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn item10_a_file_above_16_mib_is_refused_and_a_symlink_to_a_file_is_read() {
    let d = scratch("big");
    let big = d.join("big.toml");
    let f = std::fs::File::create(&big).unwrap();
    f.set_len(input::MAX_INPUT_BYTES + 1).unwrap();
    let m = scenario::load(&big, &[]).unwrap_err().to_string();
    assert!(m.contains("more than the 16777216 bytes (16 MiB)"), "{m}");
    let small = d.join("s.toml");
    std::fs::write(&small, "name = \"linked\"\n").unwrap();
    let link = d.join("l.toml");
    std::os::unix::fs::symlink(&small, &link).unwrap();
    assert_eq!(scenario::load(&link, &[]).unwrap().name, "linked");
    std::fs::remove_dir_all(&d).unwrap();
}

// ---- item 12: the override at fault is named; numbers are short ----

#[test]
fn item12_the_last_set_of_a_field_is_the_one_named() {
    let m = err(&[
        ("simulation.duration", "0.5"),
        ("simulation.duration", "true"),
    ]);
    assert!(m.starts_with("--set simulation.duration=true: "), "{m}");
    let m = err(&[
        ("simulation.duration", "-1"),
        ("controller.rho0", "2"),
        ("simulation.duration", "-2"),
    ]);
    assert!(
        m.starts_with(
            "built-in paper scenario, --set simulation.duration=-2: simulation.duration = -2: must be a finite number > 0"
        ),
        "{m}"
    );
}

#[test]
fn item12_a_table_override_is_named_and_its_number_is_short() {
    let m = err(&[("simulation", "{duration=1e300}")]);
    assert!(
        m.starts_with(
            "built-in paper scenario, --set simulation={duration=1e300}: simulation.duration = 1e300: gives 1e303 integration steps"
        ),
        "{m}"
    );
    // A field the message names: the override of simulation.dt is the one at fault.
    let m = err(&[("simulation.dt", "0.0015")]);
    assert!(
        m.starts_with("built-in paper scenario, --set simulation.dt=0.0015: simulation.control_period = 0.001: must be a whole multiple of simulation.dt = 0.0015"),
        "{m}"
    );
}

#[test]
fn item12_numbers_in_messages_are_short() {
    assert_eq!(short_num(1e300), "1e300");
    assert_eq!(short_num(1e-200), "1e-200");
    assert_eq!(short_num(0.001), "0.001");
    assert_eq!(short_num(60.0), "60");
    assert_eq!(short_num(-1e16), "-1e16");
    let long = format!("{}", 1e300);
    assert_eq!(short_numbers(&format!("x = {long}: y")), "x = 1e300: y");
    // Not inside a quoted string, a name or a path.
    let quoted = format!("\"{long}\" `{long}` run_{long} /tmp/{long}");
    assert_eq!(short_numbers(&quoted), quoted);
    let m = err_text(&format!("[vehicle]\nm_c = -{long}.0\n"));
    assert!(
        m.ends_with("vehicle.m_c = -1e300: must be a finite number > 0"),
        "{m}"
    );
    let m = err_text("[goal]\ntolerance = -1e-320\n");
    assert!(m.contains("goal.tolerance = -1e-320"), "{m}");
}

// ---- item 13: positive definiteness does not depend on the scale ----

#[test]
fn item13_definiteness_is_scale_free() {
    use nalgebra::Matrix2;
    for k in [1e-200, 1e-10, 1.0, 1e10, 1e200] {
        assert!(
            scenario::positive_definite(&(Matrix2::identity() * k)),
            "{k}"
        );
        assert!(
            !scenario::positive_definite(&Matrix2::new(k, 0.0, 0.0, -k)),
            "{k}"
        );
        assert!(
            !scenario::positive_definite(&Matrix2::new(k, 2.0 * k, 2.0 * k, k)),
            "{k}"
        );
        assert!(
            !scenario::positive_definite(&Matrix2::new(-k, 0.0, 0.0, -k)),
            "{k}"
        );
    }
    assert!(!scenario::positive_definite(&Matrix2::zeros()));
}

#[test]
fn item13_a_tiny_positive_definite_ellipse_gets_a_magnitude_message() {
    let m = err_text(
        "[[obstacles]]\nkind = \"ellipse\"\ncenter = [0, 0]\na = [[1e-200, 0], [0, 1e-200]]\n",
    );
    assert!(!m.contains("positive definite"), "{m}");
    assert!(
        m.contains("a = [[1e-200, 0], [0, 1e-200]]: gives semi-axes 1e100 m and 1e100 m: each must be within [1e-6, 1e6] m"),
        "{m}"
    );
    let m = err_text(
        "[[obstacles]]\nkind = \"ellipse\"\ncenter = [0, 0]\na = [[1e-200, 0], [0, -1e-200]]\n",
    );
    assert!(m.ends_with("must be positive definite"), "{m}");
}

// ---- item 14: steps and periods no longer than the duration ----

#[test]
fn item14_dt_and_periods_above_the_duration_are_refused() {
    let base = [("simulation.duration", "0.5")];
    for (field, extra) in [
        (
            "simulation.dt",
            vec![
                ("simulation.dt", "10"),
                ("simulation.control_period", "10"),
                ("simulation.record_period", "10"),
            ],
        ),
        (
            "simulation.control_period",
            vec![("simulation.control_period", "1")],
        ),
        (
            "simulation.record_period",
            vec![("simulation.record_period", "1")],
        ),
    ] {
        let mut p = base.to_vec();
        p.extend(extra);
        let m = err(&p);
        assert!(
            m.contains(&format!("{field} = "))
                && m.ends_with("must be at most simulation.duration = 0.5"),
            "{field}: {m}"
        );
    }
    // Equal to the duration: one step, one update, two rows.
    let sc = ok(&[
        ("simulation.duration", "0.5"),
        ("simulation.dt", "0.5"),
        ("simulation.control_period", "0.5"),
        ("simulation.record_period", "0.5"),
    ]);
    assert_eq!(sc.sim.n_steps(), 1);
    let r = run(&sc, RunOptions::default());
    assert_eq!(r.recording.samples.len(), 2);
}

#[test]
fn every_validation_error_is_invalid_with_the_field() {
    let e = scenario::from_str("name = \"..\"\n", "s.toml", &[]).unwrap_err();
    assert!(matches!(e, ScenarioError::Invalid { ref field, .. } if field == "name"));
}

// ---- campaigns: items 3, 4, 10 ----

mod campaigns {
    use super::assert_one_printable_line;
    use asgism_sim::sweep::{BaseSource, Campaign};
    use std::path::Path;

    fn campaign_err(text: &str) -> String {
        let m = Campaign::from_text(text, "c.toml", "c", BaseSource::Resolve(Path::new(".")))
            .expect_err("the campaign must be refused")
            .to_string();
        assert_one_printable_line(&m);
        m
    }

    #[test]
    fn item4_campaign_names_that_are_not_one_safe_path_component_are_refused() {
        for bad in ["..", ".", "", "  ", "../x", "/tmp/x", "a\\\\b", "a\\nb"] {
            let m = campaign_err(&format!("name = \"{bad}\"\nsamples = 2\n"));
            assert!(
                m.contains("must be one safe path component"),
                "{bad:?}: {m}"
            );
        }
        let m = campaign_err("name = \"..\"\nsamples = 2\n");
        assert!(m.starts_with("c.toml:1:8: name = \"..\": "), "{m}");
        // The default, the file stem, is checked too.
        let e = Campaign::from_text(
            "samples = 2\n",
            "c.toml",
            "..",
            BaseSource::Resolve(Path::new(".")),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("name = \"..\""), "{e}");
        let ok = Campaign::from_text(
            "name = \"run 1\"\nsamples = 2\n",
            "c.toml",
            "c",
            BaseSource::Resolve(Path::new(".")),
        )
        .unwrap();
        assert_eq!(ok.name, "run 1");
    }

    #[test]
    fn item3_control_characters_in_campaign_controllers_and_set_are_escaped() {
        let m = campaign_err("controllers = [\"asg-ism-safe\\nx\"]\nsamples = 2\n");
        assert!(
            m.contains(r#"controllers[0] = "asg-ism-safe\nx": must be a controller name"#),
            "{m}"
        );
        let m = campaign_err("set = [\"controller.switching=a\\u001b[2Jb\\tc\"]\nsamples = 2\n");
        assert!(m.contains(r"a\u{1b}[2Jb\tc"), "{m}");
        let m = campaign_err("set = [\"controller.sw\\nitching=1\"]\nsamples = 2\n");
        assert!(m.contains(r"controller.sw\nitching"), "{m}");
    }

    #[test]
    fn item10_a_fifo_as_the_campaign_or_its_base_scenario_is_refused() {
        let d = super::scratch("campaign-fifo");
        for name in ["c.toml", "base.toml"] {
            let st = std::process::Command::new("mkfifo")
                .arg(d.join(name))
                .status()
                .unwrap();
            assert!(st.success());
        }
        // Loaded on a thread: a FIFO opened for reading would block it forever.
        let load = |p: std::path::PathBuf| -> String {
            let (tx, rx) = std::sync::mpsc::channel();
            std::thread::spawn(move || {
                let _ = tx.send(Campaign::load(&p).map(|_| ()));
            });
            rx.recv_timeout(std::time::Duration::from_secs(20))
                .expect("loading a FIFO must not block")
                .unwrap_err()
                .to_string()
        };
        let m = load(d.join("c.toml"));
        assert!(
            m.ends_with(
                "c.toml: cannot read the file: it is a FIFO (named pipe), not a regular file"
            ),
            "{m}"
        );
        std::fs::remove_file(d.join("c.toml")).unwrap();
        std::fs::write(d.join("c.toml"), "scenario = \"base.toml\"\nsamples = 2\n").unwrap();
        let m = load(d.join("c.toml"));
        assert!(
            m.ends_with(
                "base.toml: cannot read the file: it is a FIFO (named pipe), not a regular file"
            ),
            "{m}"
        );
        std::fs::remove_dir_all(&d).unwrap();
    }
}
