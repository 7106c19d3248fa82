//! `asg-ism-safe` through the controller registry: `controller.kind = "asg-ism-safe"`
//! builds it from a scenario (table `[controller.asg_ism_safe]`), it reaches the goal on
//! the paper scene, and bad settings are one-line errors naming the field and the value.

use asgism_sim::scenario;
use asgism_sim::{run, RunOptions};

fn sets(pairs: &[(&str, &str)]) -> Vec<(String, String)> {
    pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

#[test]
fn the_registry_builds_and_runs_it() {
    let sc = scenario::from_str(
        scenario::PAPER_TOML,
        "paper",
        &sets(&[("controller.kind", "asg-ism-safe")]),
    )
    .unwrap();
    assert_eq!(sc.controller.name(), "asg-ism-safe");
    assert_eq!(sc.controller.sliding_dim(), 2);
    let same = scenario::paper().with_controller("asg-ism-safe").unwrap();
    assert_eq!(same.controller, sc.controller);
    let r = run(
        &sc,
        RunOptions {
            record: false,
            ..RunOptions::default()
        },
    );
    let m = &r.summary;
    assert_eq!(m.status, asgism_sim::Status::Completed);
    assert!(
        m.reached && m.collisions == 0 && m.min_clearance > 0.0,
        "{m:?}"
    );
    assert!(m.time_to_goal.unwrap() <= 45.0);
}

#[test]
fn bad_settings_are_one_line_errors() {
    for (pairs, want) in [
        (
            vec![("controller.asg_ism_safe.lambda", "0")],
            "controller.asg_ism_safe.lambda = 0",
        ),
        (
            vec![("controller.asg_ism_safe.k_v", "-1")],
            "controller.asg_ism_safe.k_v = -1",
        ),
        (
            vec![
                ("controller.kind", "asg-ism-safe"),
                ("simulation.control_period", "0.1"),
            ],
            "controller.asg_ism_safe.k_v = 20",
        ),
        (
            vec![
                ("controller.kind", "asg-ism-safe"),
                ("start.x", "-0.5"),
                ("start.y", "0.0"),
            ],
            "start = (-0.5, 0)",
        ),
        (
            vec![
                ("controller.kind", "asg-ism-safe"),
                ("simulation.torque_limit", "0.05"),
            ],
            "simulation.torque_limit = 0.05: too low for asg-ism-safe",
        ),
    ] {
        let e = scenario::from_str(scenario::PAPER_TOML, "paper", &sets(&pairs))
            .unwrap_err()
            .to_string();
        assert!(e.contains(want) && !e.contains('\n'), "{e}");
    }
    // The campaign's limits (25 N m, 40 N m) are far above what the reference needs.
    for limit in ["25", "40"] {
        let pairs = [
            ("controller.kind", "asg-ism-safe"),
            ("simulation.torque_limit", limit),
        ];
        assert!(scenario::from_str(scenario::PAPER_TOML, "paper", &sets(&pairs)).is_ok());
    }
}
