//! Every scene of `scenarios/hard/` (issue #23; copied from the session's shared
//! `scenes/hard/`) for
//! `asg-ism-safe` and `plan-track`: reached with no collision, or — for the scenes whose
//! actuator is limited (torque or rate limits, lags; issue #23 item 4) — listed in
//! [`SATURATION`] — with no collision and either reached or warned about: the scenario
//! check must say that the actuator cannot reject the disturbance
//! (`Scenario::warnings`). asg-ism-safe (with its anti-windup) must reach those too.
//! plan-track keeps its own, wider disc (margin 0.15 m): where the only door is
//! narrower than that disc it must end `no_path` at `t = 0` without moving.
//!
//! `cargo test --release -p asgism-sim --test hard_scenes -- --nocapture`

use asgism_sim::metrics::Status;
use asgism_sim::run::{run, RunOptions};
use asgism_sim::scenario;
use std::path::PathBuf;

/// Scenes whose collisions came from actuator saturation (issue #23, item 4): no
/// collision, a positive body clearance, and reached or warned about.
const SATURATION: [&str; 3] = [
    "paper-tl3-collision",
    "paper-x2-tl5-collision",
    "gap0.7-actuator5ms-rate100-collision",
];

/// Scenes whose only passage is narrower than plan-track's own disc (body 0.2 m +
/// margin 0.15 m) plus the plan's slack of one grid step (0.75 m): plan-track ends
/// `no_path` at `t = 0` there, which is right for its disc (asg-ism-safe's disc is
/// 0.3 m, and it reaches).
const NARROWER_THAN_PLAN_TRACK: [&str; 2] =
    ["gap0.65-no-path", "gap0.7-actuator5ms-rate100-collision"];

fn scenes() -> Vec<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/hard");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    assert!(v.len() >= 11, "{}: {} scenes", dir.display(), v.len());
    v
}

fn check(kind: &str) {
    let mut failures = Vec::new();
    for path in scenes() {
        let name = path.file_stem().unwrap().to_string_lossy().to_string();
        // The goal near a wall must settle: that run goes to its horizon, and must end
        // inside the tolerance; the others stop at the goal.
        let settle = name == "goal-in-band-limit-cycle";
        let sets = vec![
            ("controller.kind".to_string(), kind.to_string()),
            ("simulation.footprint_radius".to_string(), "0.2".to_string()),
            ("simulation.stop_at_goal".to_string(), (!settle).to_string()),
        ];
        let sc = scenario::load(&path, &sets).unwrap_or_else(|e| panic!("{name}: {e}"));
        let r = run(&sc, RunOptions::default());
        let s = &r.summary;
        println!(
            "{kind:13} {name:40} status={:?} reached={} t_goal={:?} final={:.3} min_clear={:.3} collisions={} peak_tau={:.1}",
            s.status, s.reached, s.time_to_goal, s.final_distance, s.min_clearance, s.collisions, s.max_abs_torque
        );
        let saturating = SATURATION.contains(&name.as_str());
        let narrow = kind == "plan-track" && NARROWER_THAN_PLAN_TRACK.contains(&name.as_str());
        let ok = if narrow {
            s.status == Status::NoPath && s.collisions == 0 && s.failure_time == Some(0.0)
        } else if saturating && kind != "asg-ism-safe" {
            let warned = sc.warnings().iter().any(|w| w.contains("torque"));
            s.collisions == 0 && s.min_clearance > 0.0 && (s.reached || warned)
        } else {
            s.reached
                && s.collisions == 0
                && s.min_clearance > 0.0
                && (!settle || s.final_distance <= sc.scene.goal_tolerance)
        };
        if !ok {
            failures.push(name);
        }
    }
    assert!(failures.is_empty(), "{kind}: {failures:?}");
}

#[test]
fn asg_ism_safe_on_the_hard_scenes() {
    check("asg-ism-safe");
}

#[test]
fn plan_track_on_the_hard_scenes() {
    check("plan-track");
}
