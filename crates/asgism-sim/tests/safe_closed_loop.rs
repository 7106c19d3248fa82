//! `asg-ism-safe` in closed loop on the uncertain torque-level vehicle.
//!
//! * On the paper scene, the narrow passage, the cluttered field and the dead end
//!   (footprint 0.2 m, each scene's own disturbance): reached, 0 collisions, body
//!   clearance > 0, paper time to goal ≤ 45 s, chattering ≤ 100 N m/s, peak torque
//!   ≤ 25 N m, sup‖s‖ inside the band the theory predicts.
//! * Random collision-free starts and headings (10 per scene here; 200 in the ignored
//!   test) reach the goal, or the start is proven enclosed by the independent check.
//! * Robustness smoke on the paper scene: ±30 % masses and inertias, the disturbance
//!   doubled, a 5 ms control period, a 25 N m torque limit.
//! * A goal enclosed by the obstacles ends the run with the status `no_path` at t = 0
//!   with no collision.
//!
//! `cargo test --release -p asgism-sim --test safe_closed_loop -- --nocapture` prints
//! the numbers quoted in `docs/safe-variant.md`.

mod safe_common;

use asgism_nav::reach::path_exists;
use asgism_sim::{run as sim_run, RunOptions};
use safe_common::*;

/// The band of Proposition 1 (b) from a run's updates: `s̄ = W T_c / λ` with
/// `W = max_k ‖(ṗ_{k+1} − ṗ_k)/T_c − u_k‖`, and the smallest gain `k_t` (W < k_t is
/// the premise that keeps the loop inside the layer).
pub fn band(o: &Outcome, t_c: f64, lambda: f64) -> (f64, f64, f64) {
    let mut w: f64 = 0.0;
    for k in 0..o.steps.len().saturating_sub(1) {
        let (a, b) = (&o.steps[k], &o.steps[k + 1]);
        w = w.max(((b.pdot - a.pdot) / (b.t - a.t) - a.u).norm());
    }
    let kmin = o.steps.iter().map(|s| s.gain).fold(f64::INFINITY, f64::min);
    (w * t_c / lambda, w, kmin)
}

#[test]
fn reaches_every_scene_safely() {
    for name in SCENES {
        let sc = scene(name, &[]);
        let plan = plan(&sc, &[]);
        let o = run(&sc, &plan, false);
        let m = &o.summary;
        let p = params(&sc);
        let (s_bar, w, kmin) = band(&o, p.control_period, p.lambda);
        println!(
            "{name}: plan {:.3} s ({} nodes, h = {} m); status {}, reached {}, time to goal {:?} s, \
             final distance {:.3} m, min body clearance {:.3} m, collisions {}, peak |τ| {:.2} N m, \
             chattering {:.2} N m/s, sup‖s‖ {:.5} m/s, band s̄ = W T/λ {:.5} m/s (W {:.3} m/s², k_t ≥ {:.3})",
            plan.build_seconds(),
            plan.spec().len(),
            plan.spec().h,
            m.status,
            m.reached,
            m.time_to_goal,
            m.final_distance,
            m.min_clearance,
            m.collisions,
            m.max_abs_torque,
            m.chattering,
            m.max_norm_s,
            s_bar,
            w,
            kmin
        );
        assert_eq!(m.status, asgism_sim::Status::Completed, "{name}");
        assert!(m.reached, "{name}: final distance {}", m.final_distance);
        assert_eq!(m.collisions, 0, "{name}");
        assert!(m.min_clearance > 0.0, "{name}: {}", m.min_clearance);
        assert!(m.chattering <= 100.0, "{name}: {}", m.chattering);
        assert!(m.max_abs_torque <= 25.0, "{name}: {}", m.max_abs_torque);
        assert!(w < kmin, "{name}: W {w} ≥ k_t {kmin}");
        assert!(
            m.max_norm_s <= s_bar * (1.0 + 1e-9),
            "{name}: {} > {s_bar}",
            m.max_norm_s
        );
        if name == "paper" {
            assert!(m.time_to_goal.unwrap() <= 45.0, "{:?}", m.time_to_goal);
        }
    }
}

/// Runs `n` random starts per scene; every one reaches the goal safely, or the
/// independent check proves it enclosed and the run ends `no_path`.
fn random_starts_reach(n: usize) {
    use rayon::prelude::*;
    for name in SCENES {
        let sc = scene(name, &[]);
        let (lo, hi) = start_region(&sc);
        let plan = plan(&sc, &[lo, hi]);
        let starts = random_starts(&sc, n, 0x5afe_0000 + name.len() as u64);
        let keep = params(&sc).keep_out();
        let obs = obstacles(&sc);
        let results: Vec<_> = starts
            .par_iter()
            .map(|&st| {
                let s = from_start(&sc, st, 90.0);
                let reach = path_exists(&obs, &s.scene.start, &s.scene.goal, keep, 0.05, 3.0);
                (st, reach, run(&s, &plan, false).summary)
            })
            .collect();
        let mut reached = 0;
        let mut enclosed = 0;
        let mut worst: f64 = f64::INFINITY;
        let mut slowest: f64 = 0.0;
        for (st, reach, m) in &results {
            assert_eq!(m.collisions, 0, "{name} from {st:?}");
            worst = worst.min(m.min_clearance);
            if reach.exists() {
                assert!(
                    m.reached,
                    "{name} from {st:?}: {} {}",
                    m.status, m.final_distance
                );
                slowest = slowest.max(m.time_to_goal.unwrap());
                reached += 1;
            } else {
                assert_eq!(m.status, asgism_sim::Status::NoPath, "{name} from {st:?}");
                enclosed += 1;
            }
        }
        println!(
            "{name}: {n} random starts: {reached} reached, {enclosed} enclosed (no_path), \
             0 collisions, worst body clearance {worst:.3} m, slowest time to goal {slowest:.2} s"
        );
    }
}

#[test]
fn random_starts_reach_the_goal() {
    random_starts_reach(10);
}

/// The 200 random starts per scene of the brief (about a minute on 2 cores):
/// `cargo test --release -p asgism-sim --test safe_closed_loop -- --ignored --nocapture`.
#[test]
#[ignore]
fn random_starts_reach_the_goal_200() {
    random_starts_reach(200);
}

#[test]
fn robust_to_mismatch_disturbance_period_and_torque_limit() {
    let mass = [
        ("plant.m_c", "20.8"),
        ("plant.m_w", "1.05"),
        ("plant.i_c", "0.16991"),
        ("plant.i_w", "0.028"),
        ("plant.i_m", "0.026"),
    ];
    let light = [
        ("plant.m_c", "11.2"),
        ("plant.m_w", "1.95"),
        ("plant.i_c", "0.09149"),
        ("plant.i_w", "0.052"),
        ("plant.i_m", "0.014"),
    ];
    let cases: Vec<(&str, Vec<(&str, &str)>)> = vec![
        ("+-30 % masses/inertias (a)", mass.to_vec()),
        ("+-30 % masses/inertias (b)", light.to_vec()),
        ("disturbance x2", vec![("disturbance.gain", "0.2")]),
        (
            "control period 5 ms",
            vec![("simulation.control_period", "0.005")],
        ),
        (
            "torque limit 25 N m",
            vec![("simulation.torque_limit", "25")],
        ),
        (
            "all at once",
            [
                mass.to_vec(),
                vec![
                    ("disturbance.gain", "0.2"),
                    ("simulation.control_period", "0.005"),
                    ("simulation.torque_limit", "25"),
                ],
            ]
            .concat(),
        ),
    ];
    let base = scene("paper", &[]);
    let plan = plan(&base, &[]);
    for (label, sets) in cases {
        let sc = scene("paper", &sets);
        let o = run(&sc, &plan, false);
        let m = &o.summary;
        println!(
            "paper, {label}: {} reached {} in {:?} s, min body clearance {:.3} m, collisions {}, \
             peak |τ| {:.2} N m, chattering {:.2} N m/s, sup‖s‖ {:.4} m/s",
            m.status,
            m.reached,
            m.time_to_goal,
            m.min_clearance,
            m.collisions,
            m.max_abs_torque,
            m.chattering,
            m.max_norm_s
        );
        assert!(m.reached, "{label}: {} {}", m.status, m.final_distance);
        assert_eq!(m.collisions, 0, "{label}");
        assert!(m.min_clearance > 0.0, "{label}");
    }
}

/// A fourth wall closes the bay of the dead end around the goal: the independent check
/// says enclosed, and the run ends `no_path` at t = 0 without a collision, through the
/// simulator's ordinary entry point.
#[test]
fn enclosed_goal_ends_no_path() {
    let mut sc = scene("dead-end", &[("goal.x", "0.0"), ("goal.y", "0.0")]);
    let wall = asgism_core::Obstacle::Polygon(
        asgism_core::Polygon::from_half_planes(
            &[
                (nalgebra::Vector2::new(1.0, 0.0), -2.0),
                (nalgebra::Vector2::new(-1.0, 0.0), 2.6),
                (nalgebra::Vector2::new(0.0, 1.0), 3.0),
                (nalgebra::Vector2::new(0.0, -1.0), 3.0),
            ],
            0.0,
        )
        .unwrap(),
    );
    let mut pen = sc.scene.penalties[0];
    pen.obstacle = wall;
    sc.scene.penalties.push(pen);
    let keep = params(&sc).keep_out();
    let reach = path_exists(
        &obstacles(&sc),
        &sc.scene.start,
        &sc.scene.goal,
        keep,
        0.05,
        3.0,
    );
    assert_eq!(reach, asgism_nav::reach::Reach::Enclosed);
    let closed = plan(&sc, &[]);
    let c = controller(&sc, &closed);
    let r = sim_run(
        &sc,
        RunOptions {
            record: false,
            controller: Some(Box::new(c)),
            ..RunOptions::default()
        },
    );
    assert_eq!(r.summary.status, asgism_sim::Status::NoPath);
    assert_eq!(r.summary.failure_time, Some(0.0));
    assert_eq!(r.summary.collisions, 0);
    assert!(r.summary.min_clearance > 0.0);
    // Open the bay again: the same controller drives out and around to the goal.
    sc.scene.penalties.pop();
    let open = plan(&sc, &[]);
    let o = run(&sc, &open, false);
    assert!(
        o.summary.reached,
        "{} {}",
        o.summary.status, o.summary.final_distance
    );
    assert_eq!(o.summary.collisions, 0);
}
