//! asg-ism-safe behind a lagging, rate-limited actuator (issue #23, "What it must
//! show": "torque limits down to the smallest the validation accepts, rate limits and
//! lags: 0 collisions on the four scenes and the doors"; the torque limits are
//! `safe_torque_sweep.rs`).
//!
//! `[plant.actuator]` is the plant's first-order lag with a rate limit,
//! `τ̇_a = sat_ρ((τ_c − τ_a)/T_a)` per wheel (`time_constant` `T_a`, `rate_limit` `ρ`);
//! the law does not know it (its anti-windup re-anchors `s` on the layer's edge when
//! the actuator did not deliver: `docs/safe-variant.md`, Proposition 1″). The sweep
//! runs the four scenes and the doors of 0.65 m, 0.7 m and 0.9 m of `scenarios/hard/`
//! (footprint 0.2 m, each scene's disturbance, stopping at the goal, 120 s) over lags
//! from the smallest time constant the check accepts (`simulation.dt / 2.5`, found by
//! bisection on the check) to 0.1 s without a rate limit, and over rate limits from
//! 1,000 down to the smallest the check accepts for asg-ism-safe behind the default
//! 5 ms lag (`2 k_v τ_acc` = 80.2 N m/s: the torque `τ_acc` that accelerates at
//! `ref_accel`, swung from accelerating to braking within `1/k_v`; below it the check
//! refuses, one line naming `plant.actuator.rate_limit`). Every run must have no collision and a positive body clearance, and be
//! reached or warned about.
//!
//! `cargo test --release -p asgism-sim --test safe_actuator_sweep -- --nocapture`

mod safe_common;

use asgism_sim::run::{run, RunOptions};
use asgism_sim::scenario::Scenario;
use rayon::prelude::*;
use safe_common::{smallest_accepted, sweep_scene, Round, SWEEP_SCENES};

/// The scenes: all of the sweeps'.
const SCENES: [(&str, Option<&str>); 7] = SWEEP_SCENES;

fn load(path: Option<&str>, lag: f64, rate: f64) -> Result<Scenario, String> {
    sweep_scene(
        path,
        &[
            ("plant.actuator.time_constant", lag.to_string()),
            ("plant.actuator.rate_limit", rate.to_string()),
        ],
    )
}

/// The smallest value in `(lo, hi)` (to 10⁻⁶ relative, rounded up to 4 significant
/// digits) at which `accepted` holds, by bisection; `accepted` must be monotone.
fn smallest(accepted: impl Fn(f64) -> bool, lo: f64, hi: f64) -> f64 {
    smallest_accepted(accepted, lo, hi, Round::Digits(4))
}

fn sweep(settings: &[(f64, f64)]) {
    let cases: Vec<((f64, f64), usize)> = settings
        .iter()
        .flat_map(|&s| (0..SCENES.len()).map(move |k| (s, k)))
        .collect();
    let rows: Vec<(bool, String)> = cases
        .par_iter()
        .map(|&((lag, rate), k)| {
            let (name, path) = SCENES[k];
            let sc = load(path, lag, rate).expect("accepted");
            let warnings = sc.warnings().len();
            let s = run(&sc, RunOptions::default()).summary;
            let ok = s.collisions == 0 && s.min_clearance > 0.0 && (s.reached || warnings > 0);
            let line = format!(
                "| {lag} | {rate} | {name} | {} | {} | {:.3} | {} | {:.3} | {:.1} | {warnings} |",
                if s.reached { "yes" } else { "no" },
                s.time_to_goal
                    .map(|x| format!("{x:.2}"))
                    .unwrap_or("–".into()),
                s.final_distance,
                s.collisions,
                s.min_clearance,
                s.max_abs_torque,
            );
            (ok, line)
        })
        .collect();
    println!("| time constant (s) | rate limit (N m/s) | scene | reached | time to goal (s) | final distance (m) | collisions | min body clearance (m) | peak torque (N m) | warnings |");
    println!("|---:|---:|---|---|---:|---:|---:|---:|---:|---:|");
    let mut bad = Vec::new();
    for (ok, line) in &rows {
        println!("{line}");
        if !ok {
            bad.push(line.clone());
        }
    }
    assert!(bad.is_empty(), "failures:\n{}", bad.join("\n"));
}

#[test]
fn lags_from_the_smallest_accepted() {
    let t_min = smallest(
        |t| SCENES.iter().all(|(_, p)| load(*p, t, 0.0).is_ok()),
        1e-6,
        0.1,
    );
    println!("smallest accepted time constant: {t_min} s");
    let lags = [t_min, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1];
    sweep(&lags.map(|t| (t, 0.0)));
}

#[test]
fn rate_limits_down_to_the_smallest_accepted() {
    let r_min = smallest(
        |r| SCENES.iter().all(|(_, p)| load(*p, 0.005, r).is_ok()),
        1e-3,
        1000.0,
    );
    println!("smallest accepted rate limit: {r_min} N m/s");
    // The check's message names the field and the value.
    let e = load(None, 0.005, 0.5 * r_min).unwrap_err();
    assert!(e.contains("plant.actuator.rate_limit"), "{e}");
    let rates = [1000.0, 300.0, 100.0, 2.0 * r_min, 1.25 * r_min, r_min];
    sweep(&rates.map(|r| (0.005, r)));
}
