//! `dwa` at parity with PythonRobotics' `dynamic_window_approach.py` (issue 17).
//!
//! * The objective is the published one, term by term: an independent Euler rollout
//!   in this file gives the same cost `0.15·|heading error at the end| + 1·(v_max − v) +
//!   1/min distance`, `∞` on a collision; the window is its `np.arange` sampling; its
//!   stuck escape turns at `−max_delta_yaw_rate`; with no admissible sample the
//!   vehicle brakes (a stated deviation).
//! * On the paper scene without the paper's disturbance the torque-level vehicle does
//!   what PythonRobotics' kinematic run does (issue 17: 32.2 s, minimum disc clearance
//!   1.26 m, swinging wide below ellipse 1): it reaches the goal in 32.9 s with a
//!   minimum disc clearance of 1.28 m for the 0.2 m disc, after swinging below
//!   ellipse 1 (heading below 0.3 rad at 6 s).
//! * With the paper's viscous force `F̄ = −0.1 Θ q̇` it does not reach the goal within
//!   the 60 s horizon, and this file shows exactly why: `Θ`'s rows differ (1, 1 against
//!   3, 2), so until the PI loop's integral has caught up the vehicle turns left of its
//!   command (heading 0.63 rad at 2 s, below 0.5 without the force), which brings it
//!   head-on to ellipse 1; there the published objective has a local minimum (the best
//!   sample creeps below 0.05 m/s for 4.4 s with more than 1.5 m of disc clearance),
//!   the stuck rule eventually turns it away, and it takes the longer route left of the
//!   triangle: 7.19 m from the goal at 60 s, reached (collision-free) at 69.6 s with a
//!   100 s horizon. (`cargo test --release -p asgism-sim --test dwa_parity --
//!   --nocapture` prints these numbers.)

use asgism_core::{Dwa, DwaParams, Obstacle};
use asgism_sim::scenario::{self, Scenario};
use asgism_sim::{run, RunOptions};
use nalgebra::Vector2;

fn paper_with(pairs: &[(&str, &str)]) -> Scenario {
    let mut all = vec![
        ("controller.kind", "dwa"),
        ("simulation.footprint_radius", "0.2"),
    ];
    all.extend_from_slice(pairs);
    let v: Vec<(String, String)> = all
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    scenario::from_str(scenario::PAPER_TOML, "paper", &v).unwrap()
}

fn circle(x: f64, y: f64, r: f64) -> Obstacle {
    Obstacle::Circle {
        center: Vector2::new(x, y),
        radius: r,
        chi: 0.0,
    }
}

fn dwa(goal: (f64, f64), obs: Vec<Obstacle>) -> Dwa<Vec<Obstacle>> {
    Dwa::new(
        DwaParams::default(),
        asgism_core::DiffDriveParams::default(),
        Vector2::new(goal.0, goal.1),
        obs,
    )
}

/// PythonRobotics' cost of one sample, written out again: `predict_trajectory` (Euler,
/// heading first, `while time <= 3.0`: 30 steps of 0.1 s), `calc_to_goal_cost`, the speed cost and
/// `calc_obstacle_cost` with the distance to a circle's boundary.
fn reference_cost(
    pose: (f64, f64, f64),
    v: f64,
    w: f64,
    goal: (f64, f64),
    c: (f64, f64, f64),
) -> f64 {
    let (mut x, mut y, mut th) = pose;
    let dist = |x: f64, y: f64| ((x - c.0).powi(2) + (y - c.1).powi(2)).sqrt() - c.2;
    let mut min_r = dist(x, y);
    let mut time = 0.0;
    while time <= 3.0 {
        th += w * 0.1;
        x += v * th.cos() * 0.1;
        y += v * th.sin() * 0.1;
        let r = dist(x, y);
        if r <= 0.3 {
            return f64::INFINITY;
        }
        min_r = min_r.min(r);
        time += 0.1;
    }
    let a = (goal.1 - y).atan2(goal.0 - x) - th;
    let heading = a.sin().atan2(a.cos()).abs();
    0.15 * heading + 1.0 * (1.0 - v) + 1.0 / min_r
}

#[test]
fn defaults_are_the_published_ones() {
    let p = DwaParams::default();
    assert_eq!(
        (p.to_goal_cost_gain, p.speed_cost_gain, p.obstacle_cost_gain),
        (0.15, 1.0, 1.0)
    );
    assert_eq!((p.horizon, p.rollout_step, p.period), (3.0, 0.1, 0.1));
    assert_eq!((p.v_min, p.stuck_threshold), (-0.5, 0.001));
    assert_eq!(
        (p.v_max, p.omega_max, p.accel, p.yaw_accel),
        (1.0, 1.5, 1.0, 2.0)
    );
}

#[test]
fn the_cost_is_the_published_objective_term_by_term() {
    let c = (3.0, 1.2, 0.5);
    let d = dwa((10.0, 2.0), vec![circle(c.0, c.1, c.2)]);
    let pose = (0.0, 0.0, 0.2);
    let r0 = d.distance_below(&Vector2::new(0.0, 0.0), f64::INFINITY);
    let mut finite = 0;
    let mut infinite = 0;
    for (v, w) in [
        (0.5, 0.1),
        (0.9, -0.3),
        (0.2, 0.0),
        (-0.3, 0.5),
        (1.0, 0.0),
        (0.8, 0.4),
    ] {
        let want = reference_cost(pose, v, w, (10.0, 2.0), c);
        match d.cost(pose, r0, v, w) {
            Some(j) => {
                assert!((j - want).abs() < 1e-9, "({v}, {w}): {j} vs {want}");
                finite += 1;
            }
            None => {
                assert!(want.is_infinite(), "({v}, {w}): collision vs {want}");
                infinite += 1;
            }
        }
    }
    assert!(
        finite >= 3 && infinite >= 1,
        "{finite} finite, {infinite} collisions"
    );
}

/// From rest at the paper's start (goal bearing 0.84 rad to the left) the window is
/// `np.arange(−0.1, 0.1, 0.02) × np.arange(−0.2, 0.2, 0.02)`, whose largest samples
/// are 0.08 m/s and 0.18 rad/s: the first command.
#[test]
fn the_window_is_np_arange_around_the_previous_command() {
    let sc = paper_with(&[]);
    let obs: Vec<Obstacle> = sc.scene.obstacles().copied().collect();
    let d = dwa((sc.scene.goal.x, sc.scene.goal.y), obs);
    let ((v, w), j) = d.plan((-8.0, -5.0, 0.0), 0.0, 0.0);
    assert!(j.is_some());
    assert!((v - 0.08).abs() < 1e-12, "v = {v}");
    assert!((w - 0.18).abs() < 1e-12, "ω = {w}");
}

/// At rest 0.4 m in front of a wall, standing still is the best sample, and the stuck
/// rule turns at `−min(max_delta_yaw_rate·1 s, ω_max)` = −1.5 rad/s.
#[test]
fn the_stuck_rule_turns_at_minus_max_delta_yaw_rate() {
    let d = dwa((10.0, 0.0), vec![circle(0.9, 0.0, 0.5)]);
    let ((v, w), j) = d.plan((0.0, 0.0, 0.0), 0.0, 0.0);
    assert!(j.is_some());
    assert!(v.abs() < 1e-3, "v = {v}");
    assert_eq!(w, -1.5);
    // Farther away it drives on instead.
    let ((v, w), _) = d.plan((-3.0, 0.0, 0.0), 0.0, 0.0);
    assert!(v > 0.05 && w != -1.5, "({v}, {w})");
}

/// Driving at 0.5 m/s at a wall 0.35 m ahead every sample collides: the command is
/// the hardest braking the window allows (PythonRobotics would keep its last sample).
#[test]
fn no_admissible_sample_brakes() {
    let d = dwa((10.0, 0.0), vec![circle(0.85, 0.0, 0.5)]);
    let ((v, w), j) = d.plan((0.0, 0.0, 0.0), 0.5, 0.0);
    assert_eq!(j, None);
    assert!((v - 0.4).abs() < 1e-12 && w == 0.0, "({v}, {w})");
}

fn heading_at(r: &asgism_sim::RunResult, t: f64) -> f64 {
    let s = r
        .recording
        .samples
        .iter()
        .find(|s| s.t >= t - 1e-9)
        .unwrap();
    s.q[2]
}

/// The longest stretch after 5 s and farther than 1 m from the goal with the forward
/// speed below 0.05 m/s (s), and the smallest disc clearance during it (m).
fn longest_stall(sc: &Scenario, r: &asgism_sim::RunResult) -> (f64, f64) {
    let model = sc.nominal;
    let mut best = (0.0, f64::INFINITY);
    let mut start: Option<f64> = None;
    let mut clear = f64::INFINITY;
    for s in &r.recording.samples {
        let v = 0.5 * model.r * (s.dphi[0] + s.dphi[1]);
        let p = Vector2::new(s.q[0], s.q[1]);
        if s.t > 5.0 && v.abs() < 0.05 && (p - sc.scene.goal).norm() > 1.0 {
            let c = sc
                .scene
                .obstacles()
                .map(|o| o.signed_distance(&p))
                .fold(f64::INFINITY, f64::min)
                - 0.2;
            clear = clear.min(c);
            let t0 = *start.get_or_insert(s.t);
            if s.t - t0 > best.0 {
                best = (s.t - t0, clear);
            }
        } else {
            start = None;
            clear = f64::INFINITY;
        }
    }
    best
}

#[test]
fn without_the_paper_disturbance_it_reaches_the_goal_below_ellipse_1() {
    let sc = paper_with(&[("disturbance.kind", "none")]);
    let r = run(&sc, RunOptions::default());
    let m = &r.summary;
    assert_eq!(m.status, asgism_sim::Status::Completed);
    assert!(m.reached, "final distance {}", m.final_distance);
    assert_eq!(m.collisions, 0);
    assert!(m.min_clearance > 1.0, "{}", m.min_clearance);
    let t = m.time_to_goal.unwrap();
    assert!(t < 40.0, "time to goal {t} s");
    // Swung right, below ellipse 1 (its lower tip is at (2.8, −1.4)).
    assert!(heading_at(&r, 6.0) < 0.3, "{}", heading_at(&r, 6.0));
    assert!(heading_at(&r, 2.0) < 0.5);
    assert!(longest_stall(&sc, &r).0 < 1.0);
    eprintln!(
        "no disturbance: time to goal {t} s, min disc clearance {}",
        m.min_clearance
    );
}

#[test]
fn with_the_paper_disturbance_it_stalls_head_on_to_ellipse_1() {
    let sc = paper_with(&[]);
    let r = run(&sc, RunOptions::default());
    let m = &r.summary;
    assert_eq!(m.status, asgism_sim::Status::Completed);
    assert_eq!(m.collisions, 0);
    assert!(!m.reached, "final distance {}", m.final_distance);
    // The disturbance turns it left of its command early on ...
    let h2 = heading_at(&r, 2.0);
    assert!(h2 > 0.55, "heading at 2 s: {h2}");
    // ... head-on to ellipse 1, where the objective's minimum creeps.
    let (stall, clear) = longest_stall(&sc, &r);
    assert!(
        stall > 4.0 && clear > 1.0,
        "stall {stall} s at clearance {clear} m"
    );
    // At the stall the best sample is slow although nothing is near.
    let s = r.recording.samples.iter().find(|s| s.t >= 14.0).unwrap();
    let obs: Vec<Obstacle> = sc.scene.obstacles().copied().collect();
    let d = dwa((sc.scene.goal.x, sc.scene.goal.y), obs);
    let (v, w) = sc.nominal.body_rates(&Vector2::new(s.dphi[0], s.dphi[1]));
    let ((vc, _), j) = d.plan((s.q[0], s.q[1], s.q[2]), v, w);
    assert!(j.is_some() && vc < 0.05, "best speed {vc} m/s");
    // Given the time, it gets there by the left route, collision-free.
    let long = paper_with(&[("simulation.duration", "100")]);
    let r = run(&long, RunOptions::default());
    assert!(r.summary.reached && r.summary.collisions == 0);
    eprintln!(
        "paper disturbance: heading {h2:.3} rad at 2 s, stall {stall:.2} s at disc clearance ≥ {clear:.3} m, \
         final distance {:.3} m at 60 s, time to goal with 100 s: {:?}",
        m.final_distance, r.summary.time_to_goal
    );
}
