//! Section 8 of `asgism report`, "Beyond the paper: asg-ism-safe": the variant that
//! keeps the seed's integral sliding mode and replaces its desired dynamics and its
//! `sign` switching (`docs/safe-variant.md`), next to the literal law and every
//! baseline, on four scenes, from random starts, in the robustness campaign and on the
//! hard scenes of issue #23 (`scenarios/hard/`).
//!
//! Everything here is deterministic: the scenes and the campaign are compiled in, the
//! random starts come from a fixed seed, and no wall-clock time is printed.

use asgism_core::control::asg_ism_safe::bounding_circle;
use asgism_sim::controllers;
use asgism_sim::scenario::{self, Scenario};
use asgism_sim::sweep::{report, table, BaseSource, Campaign};
use asgism_sim::{run, RunOptions, RunResult};
use nalgebra::Vector2;
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::Path;

/// The name of the variant in the registry.
pub const SAFE: &str = "asg-ism-safe";
/// Footprint disc radius of every run of this section (m).
pub const FOOTPRINT: f64 = 0.2;

/// The scenes: name and TOML source (compiled in, so the report reads no file).
pub const SCENES: [(&str, &str); 4] = [
    ("paper", scenario::PAPER_TOML),
    (
        "narrow-passage",
        include_str!("../../../../../scenarios/narrow-passage.toml"),
    ),
    (
        "cluttered",
        include_str!("../../../../../scenarios/cluttered.toml"),
    ),
    (
        "dead-end",
        include_str!("../../../../../scenarios/dead-end.toml"),
    ),
];

/// The hard scenes of issue #23 (`scenarios/hard/`, compiled in): name and TOML source.
pub const HARD: [(&str, &str); 11] = [
    (
        "bigscene-gap0.9-no-path",
        include_str!("../../../../../scenarios/hard/bigscene-gap0.9-no-path.toml"),
    ),
    (
        "channel-mouth-g0.8",
        include_str!("../../../../../scenarios/hard/channel-mouth-g0.8.toml"),
    ),
    (
        "cylinder-field",
        include_str!("../../../../../scenarios/hard/cylinder-field.toml"),
    ),
    (
        "gap0.65-no-path",
        include_str!("../../../../../scenarios/hard/gap0.65-no-path.toml"),
    ),
    (
        "gap0.7-actuator5ms-rate100-collision",
        include_str!("../../../../../scenarios/hard/gap0.7-actuator5ms-rate100-collision.toml"),
    ),
    (
        "goal-in-band-limit-cycle",
        include_str!("../../../../../scenarios/hard/goal-in-band-limit-cycle.toml"),
    ),
    (
        "maze-c1.0-w0.2",
        include_str!("../../../../../scenarios/hard/maze-c1.0-w0.2.toml"),
    ),
    (
        "paper-tl3-collision",
        include_str!("../../../../../scenarios/hard/paper-tl3-collision.toml"),
    ),
    (
        "paper-x2-tl5-collision",
        include_str!("../../../../../scenarios/hard/paper-x2-tl5-collision.toml"),
    ),
    (
        "spiral-c1.0",
        include_str!("../../../../../scenarios/hard/spiral-c1.0.toml"),
    ),
    (
        "thinwall-2cm-60m",
        include_str!("../../../../../scenarios/hard/thinwall-2cm-60m.toml"),
    ),
];

/// Horizon of every run on the hard scenes (s), each stopping at its goal: asg-ism-safe
/// reaches all of them within 64 s; a controller that has not reached by then is
/// reported as not reached (this keeps the section's cost bounded).
pub const HARD_HORIZON: f64 = 70.0;

/// The section's cbf runs skip scenes with more obstacles than this: the QP of
/// `asgism_baselines::cbf` has one constraint per obstacle and is solved by enumerating
/// active sets, so the dense cylinder field costs minutes of CPU a run (the report would
/// take a quarter of an hour for one cell).
const CBF_MAX_OBSTACLES: usize = 100;

/// The campaign of the section (the committed one, with fewer samples).
const CAMPAIGN: &str = include_str!("../../../../../campaigns/paper-robustness.toml");

pub(super) fn f3(v: f64) -> String {
    super::f3(v)
}

fn scene(src: &str, name: &str) -> Scenario {
    let sets = vec![(
        "simulation.footprint_radius".to_string(),
        FOOTPRINT.to_string(),
    )];
    scenario::from_str(src, name, &sets).expect("the shipped scenes are valid")
}

/// Deterministic starts: uniform over the scene's box, heading uniform, kept when the
/// footprint disc plus `keep_out` clears every obstacle (SplitMix64 from `seed`).
pub fn random_starts(
    sc: &Scenario,
    n: usize,
    keep_out: f64,
    seed: u64,
) -> Vec<(Vector2<f64>, f64)> {
    let mut state = seed;
    let mut next = move || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut lo = sc.scene.start.inf(&sc.scene.goal);
    let mut hi = sc.scene.start.sup(&sc.scene.goal);
    for p in &sc.scene.penalties {
        let (c, r) = bounding_circle(&p.obstacle);
        lo = lo.inf(&(c - Vector2::repeat(r)));
        hi = hi.sup(&(c + Vector2::repeat(r)));
    }
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let p = Vector2::new(lo.x + (hi.x - lo.x) * next(), lo.y + (hi.y - lo.y) * next());
        let heading = std::f64::consts::PI * (2.0 * next() - 1.0);
        let clear = sc
            .scene
            .obstacles()
            .all(|o| o.signed_distance(&p) >= keep_out);
        if clear && (p - sc.scene.goal).norm() > sc.scene.goal_tolerance {
            out.push((p, heading));
        }
    }
    out
}

struct SceneRows {
    name: &'static str,
    sc: Scenario,
    rows: Vec<(String, RunResult)>,
}

fn scene_rows(fast: bool) -> Vec<SceneRows> {
    let names = controllers::compare_default();
    SCENES
        .iter()
        .map(|(name, src)| {
            let sc = scene(src, name);
            let duration = if fast { 20.0 } else { sc.sim.duration };
            let rows = names
                .par_iter()
                .map(|c| {
                    let mut s = sc.with_controller(c).expect("registered");
                    s.sim.duration = duration;
                    let r = run(&s, RunOptions::default());
                    (c.to_string(), r)
                })
                .collect();
            SceneRows { name, sc, rows }
        })
        .collect()
}

/// The section's markdown, with its figures written into `dir`.
pub fn section(dir: &Path, fast: bool) -> anyhow::Result<String> {
    let mut w = String::new();
    writeln!(w, "## 8. Beyond the paper: asg-ism-safe\n")?;
    writeln!(
        w,
        "`asg-ism-safe` keeps the seed's integral sliding mode (s_{{t0}} = 0, the gain k_t = ‖J D⁻¹‖F⁺ + …, the nominal-model torque map) and replaces the two parts that fail above: the desired dynamics (37) by a barrier-filtered descent of a geodesic navigation cost, and `sign` by a boundary layer sized to the control period. Its law, the proposition it satisfies (the invariant set, the disturbance bound and the sliding band) and the tests of each premise are in [`safe-variant.md`](safe-variant.md). Every run below uses a footprint disc of radius {FOOTPRINT} m centred on the axle midpoint, the scene's own disturbance and the same vehicle for every controller.\n"
    )?;

    // ---- Every controller on four scenes ----------------------------------------------
    let scenes = scene_rows(fast);
    writeln!(w, "### 8.1 Four scenes, every controller\n")?;
    for s in &scenes {
        writeln!(w, "**{}**\n", s.name)?;
        writeln!(w, "| controller | status | reached | time to goal (s) | final distance (m) | min clearance (m) | collisions | chattering (N m/s) | peak torque (N m) | sup‖s‖ |")?;
        writeln!(w, "|---|---|---|---:|---:|---:|---:|---:|---:|---:|")?;
        for (c, r) in &s.rows {
            let m = &r.summary;
            writeln!(
                w,
                "| {c} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                m.status,
                if m.reached { "yes" } else { "no" },
                m.time_to_goal.map(f3).unwrap_or_default(),
                f3(m.final_distance),
                f3(m.min_clearance),
                m.collisions,
                f3(m.chattering),
                f3(m.max_abs_torque),
                f3(m.max_norm_s)
            )?;
        }
        w.push('\n');
        let runs: Vec<(&str, &asgism_sim::Recording)> = s
            .rows
            .iter()
            .map(|(c, r)| (c.as_str(), &r.recording))
            .collect();
        let stem = format!("beyond_{}", s.name);
        asgism_plot::overlay_paths(
            &runs,
            &s.sc.scene,
            &format!("{}: axle-midpoint paths, every controller", s.name),
            dir,
            &stem,
        )?;
        writeln!(w, "![{}]({stem}.svg)\n", s.name)?;
    }

    // ---- Random starts --------------------------------------------------------------
    let n = if fast { 3 } else { 200 };
    writeln!(w, "### 8.2 {n} random starts per scene\n")?;
    writeln!(w, "Starts uniform over the box of the scene's obstacles, start and goal, headings uniform in [−π, π), kept when the footprint disc clears every obstacle by the law's design margin (seeded, the same on every run).\n")?;
    writeln!(w, "| scene | starts | reached | no_path | collisions | least min clearance (m) | largest time to goal (s) |")?;
    writeln!(w, "|---|---:|---:|---:|---:|---:|---:|")?;
    for (name, src) in SCENES {
        let base = scene(src, name).with_controller(SAFE)?;
        let keep_out = FOOTPRINT + 0.1;
        let starts = random_starts(&base, n, keep_out, 20261215);
        let results: Vec<RunResult> = starts
            .par_iter()
            .map(|(p, h)| {
                let mut s = base.clone();
                s.scene.start = *p;
                s.scene.start_heading = *h;
                if fast {
                    s.sim.duration = 20.0;
                }
                run(
                    &s,
                    RunOptions {
                        record: false,
                        ..RunOptions::default()
                    },
                )
            })
            .collect();
        let reached = results.iter().filter(|r| r.summary.reached).count();
        let no_path = results
            .iter()
            .filter(|r| r.summary.status == asgism_sim::Status::NoPath)
            .count();
        let collided = results.iter().filter(|r| r.summary.collided).count();
        let least = results
            .iter()
            .map(|r| r.summary.min_clearance)
            .fold(f64::INFINITY, f64::min);
        let slowest = results
            .iter()
            .filter_map(|r| r.summary.time_to_goal)
            .fold(f64::NAN, f64::max);
        writeln!(
            w,
            "| {name} | {} | {reached} | {no_path} | {collided} | {} | {} |",
            results.len(),
            f3(least),
            f3(slowest)
        )?;
    }
    w.push('\n');

    // ---- The campaign ----------------------------------------------------------------
    let samples = if fast { 4 } else { 100 };
    let mut c = Campaign::from_text(
        CAMPAIGN,
        "campaigns/paper-robustness.toml",
        "paper-robustness",
        BaseSource::Text(scenario::PAPER_TOML, "builtin:paper"),
    )?;
    c.samples = samples;
    let mut text = table::header_line(&c);
    let lines: Vec<String> = (0..samples)
        .into_par_iter()
        .flat_map_iter(|i| {
            let sample = c.sample(i);
            (0..c.controllers.len())
                .map(|k| {
                    let r = c.run_sample(&sample, k, false);
                    table::row(&c, &sample, k, &r.summary)
                })
                .collect::<Vec<_>>()
        })
        .collect();
    for l in &lines {
        text.push_str(l);
    }
    let (t, _) = table::parse(&text, "samples.csv", &table::header(&c))?;
    let r = report::report(&c, &t, None);
    writeln!(
        w,
        "### 8.3 The robustness campaign ({samples} of its draws)\n"
    )?;
    writeln!(w, "`campaigns/paper-robustness.toml` (±30 % masses and inertias, Bouc–Wen hysteresis, dry friction, actuator lag 0–10 ms, 500–4096-count encoders, the scaled viscous force plus random and sinusoidal torques, sensor noise, control periods 1–5 ms, torque limits none/40/25 N m, start pose, up to three random circles), its first {samples} samples; the full 1,000 are in the README (`asgism sweep campaigns/paper-robustness.toml`).\n")?;
    w.push_str(&report::markdown_controllers(&r));
    w.push('\n');

    hard_scenes(&mut w, fast)?;
    Ok(w)
}

/// Section 8.4: every controller on the hard scenes of issue #23.
fn hard_scenes(w: &mut String, fast: bool) -> anyhow::Result<()> {
    let horizon = if fast { 10.0 } else { HARD_HORIZON };
    let scenes: Vec<(&str, Scenario)> = HARD
        .iter()
        .map(|&(name, src)| {
            let mut s = scene(src, name);
            s.sim.duration = s.sim.duration.min(horizon);
            (name, s)
        })
        .collect();
    writeln!(
        w,
        "### 8.4 The hard scenes of issue #23, every controller
"
    )?;
    writeln!(w, "`scenarios/hard/`: a 0.9 m gap in a large scene, a 0.8 m channel mouth after a wide turn, 279 touching cylinders of 0.075 m, a 0.65 m door, a 0.7 m door behind a 5 ms actuator with a 100 N m/s rate limit, a goal 0.4 m from a wall, a 5 × 5 maze of 1 m corridors, the paper scene with a 3 N m torque limit and with the disturbance doubled at 5 N m, a square spiral of 1 m corridors, a 2 cm × 60 m wall. Each cell: reached (time to goal, s) or the status; min body clearance (m); collisions. Horizon: the scene's, at most {horizon} s, stopping at the goal. plan-track plans for its own disc (0.2 m + 0.15 m), wider than either door of 0.65–0.7 m.\n")?;
    every_controller_table(w, &scenes)?;
    writeln!(
        w,
        "\nNot run: cbf on scenes of more than {CBF_MAX_OBSTACLES} obstacles (the 279 cylinders): its exact QP enumerates active sets over one constraint per obstacle, minutes of CPU per run with the 0.2 m footprint; `asgism run scenarios/hard/cylinder-field.toml --set controller.kind=cbf --set simulation.footprint_radius=0.2` runs it."
    )?;
    w.push('\n');
    Ok(())
}

/// The table of every controller of `compare` on `scenes` (each run stopping at its
/// goal, over the scene's own duration): one row per scene, a cell per controller,
/// "reached (time to goal) or the status; min body clearance; collisions". cbf is not
/// run on scenes of more than [`CBF_MAX_OBSTACLES`] obstacles ("not run").
pub(super) fn every_controller_table(
    w: &mut String,
    scenes: &[(&str, Scenario)],
) -> anyhow::Result<()> {
    let names = controllers::compare_default();
    let cases: Vec<(usize, &str)> = (0..scenes.len())
        .flat_map(|k| names.iter().map(move |c| (k, *c)))
        .collect();
    let results: Vec<Option<asgism_sim::Summary>> = cases
        .par_iter()
        .map(|&(k, c)| {
            let mut s = scenes[k].1.with_controller(c).expect("registered");
            if c == "cbf" && s.scene.obstacles().count() > CBF_MAX_OBSTACLES {
                return None;
            }
            s.stop_at_goal = true;
            Some(
                run(
                    &s,
                    RunOptions {
                        record: false,
                        ..RunOptions::default()
                    },
                )
                .summary,
            )
        })
        .collect();
    write!(w, "| scene |")?;
    for c in &names {
        write!(w, " {c} |")?;
    }
    writeln!(w)?;
    write!(w, "|---|")?;
    for _ in &names {
        write!(w, "---|")?;
    }
    writeln!(w)?;
    for (k, (name, _)) in scenes.iter().enumerate() {
        write!(w, "| {name} |")?;
        for (j, _) in names.iter().enumerate() {
            let Some(m) = &results[k * names.len() + j] else {
                write!(w, " not run (see below) |")?;
                continue;
            };
            let head = match m.time_to_goal {
                Some(t) if m.reached => format!("yes {}", f3(t)),
                _ => format!("no ({})", m.status),
            };
            write!(w, " {head}; {}; {} |", f3(m.min_clearance), m.collisions)?;
        }
        writeln!(w)?;
    }
    Ok(())
}
