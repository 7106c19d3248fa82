//! Section 9 of `asgism report`, "Robustness to unmodelled effects" (issue 16): every
//! registered controller on the paper scene with one plant-side effect at a time
//! (actuator lag, quantised encoders, dry friction, Bouc–Wen hysteresis; models and
//! units in `docs/effects.md`), at a few strengths each. The controllers keep their
//! nominal model and never see the effects. The reading under the tables is generated
//! from the numbers.

use asgism_sim::controllers;
use asgism_sim::scenario::{self, Scenario};
use asgism_sim::{run, RunOptions, Summary};
use rayon::prelude::*;
use std::fmt::Write as _;

use super::beyond::FOOTPRINT;
use super::f3;

/// The law whose band and chattering the reading follows.
pub const LOOK_AHEAD: &str = "asg-ism/look-ahead";

/// One strength of one effect: its label and the `--set` keys that switch it on.
struct Level {
    effect: &'static str,
    label: String,
    sets: Vec<(String, String)>,
}

fn set(k: &str, v: f64) -> (String, String) {
    (k.to_string(), v.to_string())
}

/// The levels: none, then each effect alone.
fn levels() -> Vec<Level> {
    let mut l = vec![Level {
        effect: "none",
        label: "none".into(),
        sets: vec![],
    }];
    for ta in [0.002, 0.005, 0.010] {
        l.push(Level {
            effect: "actuator lag",
            label: format!("T_a = {} ms", ta * 1e3),
            sets: vec![set("plant.actuator.time_constant", ta)],
        });
    }
    for n in [4096.0, 1024.0, 500.0] {
        l.push(Level {
            effect: "encoder",
            label: format!("{n} counts/rev"),
            sets: vec![set("sensors.encoder.counts", n)],
        });
    }
    for s in [1.0, 3.0] {
        l.push(Level {
            effect: "dry friction",
            label: format!("τ_S = {} N m", f3(0.3 * s)),
            sets: vec![
                set("plant.friction.breakaway", 0.3 * s),
                set("plant.friction.coulomb", 0.2 * s),
            ],
        });
    }
    for k in [4.0, 20.0] {
        l.push(Level {
            effect: "hysteresis",
            // The hysteretic torque is at most k z₀, z₀ = A/(β + γ) = 0.05 rad.
            label: format!("k = {k} N m/rad (k z₀ = {} N m)", f3(k * 0.05)),
            sets: vec![set("plant.hysteresis.k", k)],
        });
    }
    l
}

/// A success as in the campaigns' default `reached-safe`: the goal reached, no
/// collision of the footprint disc, no numerical failure.
fn success(m: &Summary) -> bool {
    m.reached
        && !m.collided
        && !matches!(
            m.status.as_str(),
            "non_finite" | "diverged" | "singular" | "infeasible" | "no_path" | "control_failed"
        )
}

fn scene(level: &Level, controller: &str, fast: bool) -> Scenario {
    let mut sets = vec![set("simulation.footprint_radius", FOOTPRINT)];
    sets.extend(level.sets.iter().cloned());
    let sc = scenario::from_str(scenario::PAPER_TOML, "paper", &sets)
        .expect("the effect levels are valid");
    let mut sc = sc.with_controller(controller).expect("registered");
    if fast {
        sc.sim.duration = 10.0;
    }
    sc
}

/// The section's markdown.
pub fn section(fast: bool) -> anyhow::Result<String> {
    let names = controllers::names();
    let levels = levels();
    let jobs: Vec<(usize, &str)> = (0..levels.len())
        .flat_map(|l| names.iter().map(move |c| (l, *c)))
        .collect();
    let results: Vec<Summary> = jobs
        .par_iter()
        .map(|&(l, c)| {
            run(
                &scene(&levels[l], c, fast),
                RunOptions {
                    record: false,
                    ..RunOptions::default()
                },
            )
            .summary
        })
        .collect();
    let get = |l: usize, c: &str| at(&results, &names, l, c);
    let duration = scene(&levels[0], names[0], fast).sim.duration;

    let mut w = String::new();
    writeln!(w, "## 9. Robustness to unmodelled effects\n")?;
    writeln!(
        w,
        "Every registered controller on the paper scene ({duration} s, footprint disc {FOOTPRINT} m, the paper's disturbance), with one plant-side effect at a time at a few strengths: a first-order actuator lag `T_a`, quantised wheel encoders (angles to `2π/counts`, rates by the default estimator of `[sensors.estimator]`, the observer at {bw} rad/s, over the 1 ms control period (section 9.1 compares the estimators), pose by dead reckoning), Coulomb + Stribeck + viscous friction (`τ_C = 2/3 τ_S`, `ω_S = 0.5 rad/s`, `b = 0.01 N m s/rad`, regularisation width 0.01 rad/s) and Bouc–Wen hysteresis (`A = 1`, `β = 15`, `γ = 5`, `n = 1`, `α = 0`). The controllers keep their nominal model and never see the effects; the models, units and tests are in [`effects.md`](effects.md). A cell is *success* (goal reached, no collision, no numerical failure) · min clearance (m) · sup‖s‖ · chattering (N m/s, total variation of the commanded torque per second); sup‖s‖ is 0 for the laws without a sliding variable.\n",
        bw = asgism_core::RECOMMENDED_BANDWIDTH
    )?;
    let effects = ["actuator lag", "encoder", "dry friction", "hysteresis"];
    for effect in effects {
        let cols: Vec<usize> = std::iter::once(0)
            .chain((0..levels.len()).filter(|&l| levels[l].effect == effect))
            .collect();
        writeln!(w, "**{effect}**\n")?;
        let head: Vec<&str> = cols.iter().map(|&l| levels[l].label.as_str()).collect();
        writeln!(w, "| controller | {} |", head.join(" | "))?;
        writeln!(w, "|---|{}", "---|".repeat(cols.len()))?;
        for c in &names {
            let cells: Vec<String> = cols
                .iter()
                .map(|&l| {
                    let m = get(l, c);
                    format!(
                        "{} · {} · {} · {}",
                        if success(m) { "yes" } else { "no" },
                        f3(m.min_clearance),
                        f3(m.max_norm_s),
                        f3(m.chattering)
                    )
                })
                .collect();
            writeln!(w, "| {c} | {} |", cells.join(" | "))?;
        }
        w.push('\n');
    }
    w.push_str(&reading(&levels, &results, &names));
    Ok(w)
}

/// The summary of controller `c` at level `l` (results are level-major).
fn at<'a>(results: &'a [Summary], names: &[&str], l: usize, c: &str) -> &'a Summary {
    let i = names.iter().position(|n| *n == c).expect("registered");
    &results[l * names.len() + i]
}

/// The generated one-paragraph reading of the look-ahead law's band and chattering
/// against each effect's strength (lag, encoder resolution, dry friction, hysteresis),
/// and who keeps succeeding.
fn reading(levels: &[Level], results: &[Summary], names: &[&'static str]) -> String {
    let get = |l: usize, c: &str| at(results, names, l, c);
    let base = get(0, LOOK_AHEAD);
    let ratio = |a: f64, b: f64| if b > 0.0 { a / b } else { f64::INFINITY };
    let mut s = format!(
        "**Reading** (generated from the table). Without effects `{LOOK_AHEAD}` has sup‖s‖ = {} and chattering {} N m/s.",
        f3(base.max_norm_s),
        f3(base.chattering)
    );
    for (effect, what) in [
        ("actuator lag", "actuator lag"),
        ("encoder", "encoder resolution"),
        ("dry friction", "dry friction"),
        ("hysteresis", "hysteresis"),
    ] {
        let ls: Vec<usize> = (0..levels.len())
            .filter(|&l| levels[l].effect == effect)
            .collect();
        let parts: Vec<String> = ls
            .iter()
            .map(|&l| {
                let m = get(l, LOOK_AHEAD);
                format!(
                    "{}: sup‖s‖ ×{}, chattering ×{}",
                    levels[l].label,
                    f3(ratio(m.max_norm_s, base.max_norm_s)),
                    f3(ratio(m.chattering, base.chattering))
                )
            })
            .collect();
        let first = |pick: &dyn Fn(&Summary) -> f64, base: f64| {
            ls.iter()
                .find(|&&l| ratio(pick(get(l, LOOK_AHEAD)), base) > 2.0)
                .map_or("at no level tried".to_string(), |&l| {
                    format!("first at {}", levels[l].label)
                })
        };
        let verdict = format!(
            "the band sup‖s‖ more than doubles {}, the chattering {}",
            first(&|m| m.max_norm_s, base.max_norm_s),
            first(&|m| m.chattering, base.chattering)
        );
        let _ = write!(s, " With {what} ({}) {verdict}.", parts.join("; "));
    }
    // Who succeeds at every level, who fails at some.
    let always: Vec<&str> = names
        .iter()
        .copied()
        .filter(|c| (0..levels.len()).all(|l| success(get(l, c))))
        .collect();
    let _ = write!(
        s,
        " Controllers that succeed at every level of every effect: {}.",
        if always.is_empty() {
            "none".to_string()
        } else {
            always
                .iter()
                .map(|c| format!("`{c}`"))
                .collect::<Vec<_>>()
                .join(", ")
        }
    );
    let lost: Vec<String> = names
        .iter()
        .filter(|c| success(get(0, c)))
        .filter_map(|c| {
            let bad: Vec<&str> = (1..levels.len())
                .filter(|&l| !success(get(l, c)))
                .map(|l| levels[l].label.as_str())
                .collect();
            (!bad.is_empty()).then(|| format!("`{c}` at {}", bad.join(", ")))
        })
        .collect();
    if !lost.is_empty() {
        let _ = write!(
            s,
            " Successes without effects that are lost: {}.",
            lost.join("; ")
        );
    }
    s.push_str("\n\n");
    s
}
