//! The stop rules of `[simulation]` that end a run before its horizon (issue #27):
//! `settle_time` (inside the goal tolerance that long without a break) and
//! `stop_at_collision`. Each premise on its own: the stop happens where the rule says,
//! the truncated summary is that of the full run's first part, success is unchanged
//! where the rule claims it, and a rule that never fires changes nothing, bit for bit.

use asgism_sim::run::{run, RunOptions};
use asgism_sim::scenario::{self, Scenario};
use asgism_sim::sweep::campaign::Success;
use asgism_sim::{RunStatus, Summary};

fn paper(sets: &[(&str, &str)]) -> Scenario {
    let sets: Vec<(String, String)> = sets
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    scenario::from_str(scenario::PAPER_TOML, "paper", &sets).unwrap()
}

fn summary(sc: &Scenario) -> (RunStatus, Summary) {
    let r = run(
        sc,
        RunOptions {
            record: false,
            ..RunOptions::default()
        },
    );
    (r.status, r.summary)
}

/// `reached-safe` and `safe`, the success criteria the collision stop keeps.
fn successes(s: &Summary) -> [bool; 2] {
    let failed = s.status.is_failure();
    [Success::ReachedSafe, Success::Safe].map(|c| c.judge(s.reached, s.collided, failed))
}

fn bits(s: &Summary) -> String {
    format!("{s:#?}")
}

/// asg-ism-safe on the paper scene reaches the goal and stays (premise, checked): with
/// `settle_time = 3` the run stops at the first step 3 s after it entered the
/// tolerance, reached, with the same `time_to_goal`, and with a summary of the first
/// part (less effort, no smaller clearance).
#[test]
fn settle_time_stops_where_it_says_with_the_first_part_of_the_summary() {
    let base = [("controller.kind", "asg-ism-safe")];
    let (full_status, full) = summary(&paper(&base));
    assert_eq!(full_status, RunStatus::Completed);
    assert!(full.reached, "premise: the full run reaches the goal");
    let t_in = full.time_to_goal.expect("reached");
    assert!(
        t_in + 3.0 < 60.0,
        "premise: it enters 3 s before the horizon"
    );

    let (status, cut) = summary(&paper(&[base[0], ("simulation.settle_time", "3")]));
    let RunStatus::Stopped { t } = status else {
        panic!("not stopped: {status:?}");
    };
    assert_eq!(cut.status.as_str(), "stopped");
    assert!(cut.reached && successes(&cut) == [true, true]);
    assert_eq!(
        cut.time_to_goal,
        Some(t_in),
        "same entry into the tolerance"
    );
    assert!(
        t - t_in >= 3.0 && t - t_in < 3.0 + 1.5e-3,
        "stopped at {t}, entered at {t_in}"
    );
    assert_eq!(cut.duration, t);
    assert!(cut.control_effort < full.control_effort);
    assert!(cut.min_clearance >= full.min_clearance);
    assert!(cut.control_updates < full.control_updates);
}

/// A settle time longer than what is left of the horizon never fires: the summary is
/// the full run's, bit for bit.
#[test]
fn a_settle_time_that_never_fires_changes_nothing() {
    let base = [("controller.kind", "asg-ism-safe")];
    let (_, full) = summary(&paper(&base));
    let (status, same) = summary(&paper(&[base[0], ("simulation.settle_time", "59")]));
    assert_eq!(status, RunStatus::Completed);
    assert_eq!(bits(&same), bits(&full));
}

/// With a 1.5 m body disc the literal look-ahead law collides (premise, checked): with
/// `stop_at_collision` the run stops at that step (one step inside), collided, not a
/// success, as over the full horizon.
#[test]
fn stop_at_collision_stops_at_the_first_collision_with_the_same_success() {
    let base = [
        ("controller.output", "look-ahead"),
        ("simulation.footprint_radius", "1.5"),
    ];
    let (_, full) = summary(&paper(&base));
    assert!(full.collided, "premise: the full run collides");
    assert!(
        full.time_in_obstacles > 0.01,
        "premise: for more than a step"
    );

    let (status, cut) = summary(&paper(&[
        base[0],
        base[1],
        ("simulation.stop_at_collision", "true"),
    ]));
    assert!(matches!(status, RunStatus::Stopped { .. }), "{status:?}");
    assert!(cut.collided);
    assert_eq!(cut.collisions, 1);
    assert_eq!(
        cut.time_in_obstacles, 0.001,
        "stopped at the first step inside"
    );
    assert_eq!(successes(&cut), successes(&full));
    assert_eq!(successes(&cut), [false, false]);
    assert!(cut.duration < full.duration);
}

/// Without a collision (asg-ism-safe with a 0.2 m disc, premise checked) the rule never fires: the summary is the full run's, bit for
/// bit.
#[test]
fn stop_at_collision_without_a_collision_changes_nothing() {
    let base = [
        ("controller.kind", "asg-ism-safe"),
        ("simulation.footprint_radius", "0.2"),
    ];
    let (_, full) = summary(&paper(&base));
    assert!(!full.collided, "premise: no collision");
    let (status, same) = summary(&paper(&[
        base[0],
        base[1],
        ("simulation.stop_at_collision", "true"),
    ]));
    assert_eq!(status, RunStatus::Completed);
    assert_eq!(bits(&same), bits(&full));
}
