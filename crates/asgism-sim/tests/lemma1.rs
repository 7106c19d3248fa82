//! Lemma 1 (39)–(40) on a convex cost (goal term only, no obstacles): along the ideal
//! desired dynamics (37) and along the `look-ahead` closed loop,
//! `F(δ_t) − F* ≤ Φ_0/(t + θ)` for all t, with `F* = 0`, `δ* = 0`, `η` from (45).

use asgism_core::{Penalty, PenaltyCost};
use asgism_sim::checks::{lemma1, lemma1_of_recording, LemmaCheck};
use asgism_sim::controllers::asg_ism::AsgIsmSpec;
use asgism_sim::scenario;
use asgism_sim::{desired, run, RunOptions};
use nalgebra::{SVector, Vector2};

fn no_obstacles(output: &str) -> scenario::Scenario {
    let mut f = scenario::file::ScenarioFile {
        obstacles: vec![],
        ..Default::default()
    };
    f.controller.output = output.into();
    let sc = scenario::validate(f, "no-obstacles").unwrap();
    assert!(sc.scene.penalties.is_empty());
    sc
}

/// The bound holds, and the cost fell by more than 85 % (slowly: the bound only
/// promises O(1/t)), so the check is not vacuous.
fn assert_lemma1_holds(check: &LemmaCheck, f0: f64) {
    assert!(
        check.worst_ratio <= 1.0,
        "Lemma 1 violated: ratio {} at t = {}",
        check.worst_ratio,
        check.worst_t
    );
    assert!(check.final_gap < 0.15 * f0, "final gap {}", check.final_gap);
}

#[test]
fn lemma1_holds_along_the_ideal_desired_dynamics() {
    let sc = no_obstacles("look-ahead");
    let theta = 0.1;
    let cost = PenaltyCost::new(Vector2::new(1.0, 1.0), sc.scene.goal, Vec::<Penalty>::new());
    let y0 = Vector2::new(-8.0 + 0.3, -5.0) - sc.scene.goal;
    let traj = desired::integrate(&cost, theta, y0, SVector::<f64, 2>::zeros(), 60.0, 1e-3, 10);
    let samples: Vec<(f64, f64)> = traj.iter().map(|s| (s.t, s.cost)).collect();
    let eta = -y0;
    let check = lemma1(&samples, 0.0, theta, &SVector::<f64, 2>::zeros(), &eta);
    assert_lemma1_holds(&check, samples[0].1);
}

#[test]
fn lemma1_holds_along_the_look_ahead_closed_loop() {
    let sc = no_obstacles("look-ahead");
    let r = run(&sc, RunOptions::default());
    assert_eq!(r.summary.status, asgism_sim::Status::Completed);
    let Some(&AsgIsmSpec { params, .. }) = sc.controller.get::<AsgIsmSpec>() else {
        unreachable!("the scenario is ASG-ISM")
    };
    let check = lemma1_of_recording(
        &r.recording,
        sc.scene.goal,
        0.0,
        params.theta,
        &SVector::<f64, 2>::zeros(),
    );
    assert_lemma1_holds(&check, r.recording.samples[0].cost);
}

/// The check can fail: a cost that does not decrease violates the bound.
#[test]
fn lemma1_check_detects_a_violation() {
    let samples: Vec<(f64, f64)> = (0..100).map(|k| (k as f64, 10.0)).collect();
    let check = lemma1(
        &samples,
        0.0,
        0.1,
        &SVector::<f64, 2>::zeros(),
        &Vector2::new(1.0, 1.0),
    );
    assert!(check.worst_ratio > 1.0);
}

/// Finding (docs/reproduction.md, section 4): with the published penalties (μ_j = 1,
/// ε₀ = 0.5) the ideal desired dynamics (37) themselves pass through the first ellipse
/// and the triangle; with μ_j = 10 they stay out of every obstacle.
#[test]
fn desired_dynamics_with_published_penalties_enter_obstacles() {
    use asgism_sim::checks::desired_clearance;
    let sc = scenario::paper();
    let goal = sc.scene.goal;
    let d0 = sc.scene.start - goal;
    let run_with = |mu: f64| {
        let mut pens = sc.scene.penalties.clone();
        for p in &mut pens {
            p.mu = mu;
        }
        let cost = PenaltyCost::new(Vector2::new(1.0, 1.0), goal, pens.clone());
        let tr = desired::integrate(&cost, 0.1, d0, SVector::<f64, 2>::zeros(), 60.0, 1e-3, 10);
        desired_clearance(&tr, goal, &pens, 0.01)
    };
    let published = run_with(1.0);
    assert!(
        published.min_per_obstacle[0] < 0.0 && published.min_per_obstacle[2] < 0.0,
        "{published:?}"
    );
    assert!(published.time_inside > 5.0, "{published:?}");
    let strong = run_with(10.0);
    assert_eq!(strong.time_inside, 0.0, "{strong:?}");
}
