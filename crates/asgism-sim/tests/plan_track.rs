//! `plan-track` (a fast-marching path over the obstacles inflated by the body radius
//! plus a margin, tracked by regulated pure pursuit) in closed loop on the torque-level
//! vehicle with the paper's viscous disturbance.
//!
//! Its safety rests on two premises, each checked on its own, and then the result:
//! 1. the plan: every point of the extracted path has clearance at least
//!    `body_radius + margin − grid_step` (the grid's resolution);
//! 2. the tracking: the axle midpoint stays closer to the path than the path's smallest
//!    clearance minus `body_radius`, so the body disc stays clear (a 1-Lipschitz
//!    clearance);
//! 3. the result: on the paper scene, `narrow-passage`, `cluttered` and `dead-end` the
//!    goal is reached with no collision of the 0.2 m body disc, and on the paper scene in
//!    a time within 15 % of the 28 s of the kinematic A* + pure-pursuit peer (issue 17).
//!
//! A margin that closes every path ends the run with the status `no_path` before the
//! vehicle moves; impossible tuning is a one-line error naming the field.

use asgism_core::Controller;
use asgism_sim::controllers::plan_track::{PlanTrackController, Spec};
use asgism_sim::scenario::{self, Scenario};
use asgism_sim::{run, RunOptions};
use nalgebra::Vector2;

fn sets(pairs: &[(&str, &str)]) -> Vec<(String, String)> {
    pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

const BASE: &[(&str, &str)] = &[
    ("controller.kind", "plan-track"),
    ("simulation.footprint_radius", "0.2"),
];

fn scene(name: &str, extra: &[(&str, &str)]) -> Scenario {
    let mut pairs = BASE.to_vec();
    pairs.extend_from_slice(extra);
    if name == "paper" {
        return scenario::from_str(scenario::PAPER_TOML, "paper", &sets(&pairs)).unwrap();
    }
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name);
    scenario::load(&path, &sets(&pairs)).unwrap()
}

const SCENES: [&str; 4] = [
    "paper",
    "narrow-passage.toml",
    "cluttered.toml",
    "dead-end.toml",
];

fn spec(sc: &Scenario) -> Spec {
    *sc.controller.get::<Spec>().expect("a plan-track scenario")
}

/// The controller as the run builds it, reset at the start (path extracted).
fn planned(sc: &Scenario) -> PlanTrackController {
    let s = spec(sc);
    let obs: Vec<_> = sc.scene.obstacles().copied().collect();
    let mut c = PlanTrackController::new(
        s.params,
        sc.nominal,
        &obs,
        sc.scene.goal,
        &[sc.scene.start],
        &s.plan_params_for(sc),
    );
    let st = sc.initial_state();
    c.reset(0.0, &st);
    c
}

fn clearance(sc: &Scenario, p: &Vector2<f64>) -> f64 {
    sc.scene
        .obstacles()
        .map(|o| o.signed_distance(p))
        .fold(f64::INFINITY, f64::min)
}

/// Distance from `p` to the polyline `path`.
fn to_polyline(path: &[Vector2<f64>], p: &Vector2<f64>) -> f64 {
    path.windows(2)
        .map(|w| {
            let d = w[1] - w[0];
            let s = if d.norm_squared() > 0.0 {
                ((p - w[0]).dot(&d) / d.norm_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (w[0] + d * s - p).norm()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Premise 1: the plan keeps `body_radius + margin` up to the grid's resolution.
#[test]
fn the_path_keeps_the_inflated_clearance() {
    for name in SCENES {
        let sc = scene(name, &[]);
        let s = spec(&sc);
        let c = planned(&sc);
        let path = c.path();
        assert!(path.len() > 10, "{name}: {} points", path.len());
        assert_eq!(*path.last().unwrap(), sc.scene.goal, "{name}");
        let worst = path
            .iter()
            .map(|p| clearance(&sc, p))
            .fold(f64::INFINITY, f64::min);
        let need = s.body_radius + s.margin - s.grid_step;
        assert!(worst >= need, "{name}: path clearance {worst} < {need}");
        eprintln!(
            "{name}: path {} points, {:.2} m, clearance ≥ {worst:.3} m, planned in {:.3} s",
            path.len(),
            c.law().remaining(),
            c.planning_seconds()
        );
    }
}

/// Premise 2 and the result: the vehicle stays closer to the path than the path's
/// clearance minus the body radius, reaches the goal and its body disc never touches an
/// obstacle.
#[test]
fn reaches_the_goal_on_four_scenes_without_collision() {
    for name in SCENES {
        let sc = scene(name, &[]);
        let s = spec(&sc);
        let path = planned(&sc).path().to_vec();
        let path_clear = path
            .iter()
            .map(|p| clearance(&sc, p))
            .fold(f64::INFINITY, f64::min);
        let r = run(&sc, RunOptions::default());
        let m = &r.summary;
        assert_eq!(m.status, asgism_sim::Status::Completed, "{name}");
        assert!(m.reached, "{name}: final distance {}", m.final_distance);
        assert_eq!(m.collisions, 0, "{name}");
        assert!(m.min_clearance > 0.0, "{name}: {}", m.min_clearance);
        let dev = r
            .recording
            .samples
            .iter()
            .map(|x| to_polyline(&path, &Vector2::new(x.q[0], x.q[1])))
            .fold(0.0, f64::max);
        assert!(
            dev < path_clear - s.body_radius,
            "{name}: tracking error {dev} m ≥ path clearance {path_clear} m − body radius"
        );
        eprintln!(
            "{name}: time to goal {:?} s, min disc clearance {:.3} m, tracking error ≤ {dev:.3} m",
            m.time_to_goal, m.min_clearance
        );
        if name == "paper" {
            let t = m.time_to_goal.unwrap();
            assert!((t - 28.0).abs() <= 0.15 * 28.0, "time to goal {t} s");
        }
    }
}

/// A margin that closes every path: status `no_path` at the first update, the vehicle
/// has not moved. The paper's goal (8, 13) is 5.66 m from the triangle's corner (4, 9),
/// so a disc of radius 0.2 + 6.5 m cannot stand on it, nor anywhere within the plan's
/// goal slack (0.9 × the 0.5 m tolerance) of it.
#[test]
fn a_margin_that_closes_every_path_ends_with_no_path() {
    let sc = scene("paper", &[("controller.plan_track.margin", "6.5")]);
    let c = planned(&sc);
    assert!(!c.reach().unwrap().exists());
    assert!(c.path().is_empty());
    let r = run(&sc, RunOptions::default());
    assert_eq!(r.summary.status, asgism_sim::Status::NoPath);
    assert_eq!(r.summary.collisions, 0);
    let start = sc.scene.start;
    let last = r.recording.samples.last().unwrap();
    assert!((Vector2::new(last.q[0], last.q[1]) - start).norm() < 1e-9);
    // The same disc with the default margin has a path.
    assert!(planned(&scene("paper", &[])).reach().unwrap().exists());
}

/// Impossible tuning is a one-line error naming the field and the value.
#[test]
fn impossible_tuning_is_a_one_line_error() {
    let cases = [
        ("controller.plan_track.look_ahead", "0.0"),
        ("controller.plan_track.look_ahead", "-1.0"),
        ("controller.plan_track.grid_step", "0.0"),
        ("controller.plan_track.grid_step", "0.3"),
    ];
    for (k, v) in cases {
        let mut pairs = BASE.to_vec();
        pairs.push((k, v));
        let e = scenario::from_str(scenario::PAPER_TOML, "paper.toml", &sets(&pairs))
            .unwrap_err()
            .to_string();
        assert!(e.contains(k), "{k} = {v}: {e}");
        assert!(!e.contains('\n'), "{e}");
    }
    // Every kind's table is checked, whichever kind is selected.
    let e = scenario::from_str(
        scenario::PAPER_TOML,
        "paper.toml",
        &sets(&[("controller.plan_track.grid_step", "0.25")]),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("body_radius"), "{e}");
}

/// The law alone: an initial state facing away from the path rotates in place first
/// (no forward speed until the heading error is below the threshold).
#[test]
fn starting_backwards_turns_in_place_first() {
    let sc = scene("paper", &[("start.heading", "3.3")]);
    let r = run(&sc, RunOptions::default());
    let first = &r.recording.samples[..50];
    let moved = first
        .iter()
        .map(|x| (Vector2::new(x.q[0], x.q[1]) - sc.scene.start).norm())
        .fold(0.0, f64::max);
    assert!(moved < 0.01, "moved {moved} m while turning");
    assert!(r.summary.reached);
    assert_eq!(r.summary.collisions, 0);
}
