//! asg-ism-safe under torque limits down to the smallest one the scenario check accepts
//! (issue #23, "What it must show": torque limits down to the smallest the validation
//! accepts, 0 collisions on the four scenes and the doors).
//!
//! The smallest accepted limit is found by bisection on the scenario check itself (so
//! the sweep follows the validation if it changes). For each limit and scene (the four
//! scenes, the 0.65 m door and the 0.9 m gap of `scenarios/hard/`; footprint 0.2 m, each
//! scene's own disturbance, stopping at the goal, a 120 s horizon) the run must have no
//! collision and a positive body clearance, and be either reached or warned about (the
//! check says that the limit is below what the disturbance needs). The table of
//! `docs/safe-variant.md` ("Torque-limit sweep") is what this prints:
//!
//! `cargo test --release -p asgism-sim --test safe_torque_sweep -- --nocapture`

mod safe_common;

use asgism_sim::run::{run, RunOptions};
use asgism_sim::scenario::Scenario;
use rayon::prelude::*;
use safe_common::{smallest_accepted, sweep_scene, Round, RATE_DOOR, SWEEP_SCENES};

/// The scenes: those of the sweeps but the door that sets its own actuator.
fn scenes() -> Vec<(&'static str, Option<&'static str>)> {
    SWEEP_SCENES
        .into_iter()
        .filter(|(n, _)| *n != RATE_DOOR)
        .collect()
}

fn load(path: Option<&str>, limit: f64) -> Result<Scenario, String> {
    sweep_scene(path, &[("simulation.torque_limit", limit.to_string())])
}

/// The smallest torque limit (to 10⁻³ N m, rounded up) the check accepts on every
/// scene: accepted at the returned value, refused 10⁻³ N m below it.
fn smallest_accepted_limit() -> f64 {
    let scenes = scenes();
    smallest_accepted(
        |t| scenes.iter().all(|(_, p)| load(*p, t).is_ok()),
        0.001,
        100.0,
        Round::Decimals(3),
    )
}

#[test]
fn torque_limit_sweep_down_to_the_smallest_accepted() {
    let t_min = smallest_accepted_limit();
    let scenes = scenes();
    println!("smallest accepted torque limit: {t_min} N m");
    let limits = [t_min, 2.5, 3.0, 4.0, 5.0, 8.0, 12.0, 25.0];
    let cases: Vec<(f64, usize)> = limits
        .iter()
        .flat_map(|&t| (0..scenes.len()).map(move |k| (t, k)))
        .collect();
    let rows: Vec<(f64, usize, bool, String)> = cases
        .par_iter()
        .map(|&(t, k)| {
            let (name, path) = scenes[k];
            let sc = load(path, t).expect("accepted");
            let warnings: Vec<String> = sc
                .warnings()
                .iter()
                .filter(|w| w.contains("torque"))
                .cloned()
                .collect();
            let s = run(&sc, RunOptions::default()).summary;
            let ok =
                s.collisions == 0 && s.min_clearance > 0.0 && (s.reached || !warnings.is_empty());
            let line = format!(
                "| {t} | {name} | {} | {} | {:.3} | {} | {:.3} | {} |",
                if s.reached { "yes" } else { "no" },
                s.time_to_goal
                    .map(|x| format!("{x:.2}"))
                    .unwrap_or("–".into()),
                s.final_distance,
                s.collisions,
                s.min_clearance,
                if warnings.is_empty() {
                    "–".to_string()
                } else {
                    warnings.len().to_string()
                },
            );
            (t, k, ok, line)
        })
        .collect();
    println!("| torque limit (N m) | scene | reached | time to goal (s) | final distance (m) | collisions | min body clearance (m) | torque warnings |");
    println!("|---:|---|---|---:|---:|---:|---:|---:|");
    let mut bad = Vec::new();
    for (_, _, ok, line) in &rows {
        println!("{line}");
        if !ok {
            bad.push(line.clone());
        }
    }
    for w in load(None, t_min).unwrap().warnings() {
        println!("warning at {t_min} N m (paper): {w}");
    }
    assert!(bad.is_empty(), "failures:\n{}", bad.join("\n"));
}
