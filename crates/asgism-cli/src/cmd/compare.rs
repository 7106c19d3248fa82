//! `asgism compare`: ASG-ISM (both outputs) and the baselines side by side on one scene.
//!
//! Every controller runs the same scenario — vehicle, plant, disturbance, obstacles,
//! timing — with only `controller.kind` (and, for ASG-ISM, `controller.output`)
//! changed; their parameters come from the scenario's `[controller]` and
//! `[controller.apf]`, `[controller.cbf]`, `[controller.smc]`, `[controller.dwa]`
//! tables. The runs are independent and run in parallel; every number in the table but
//! the mean update time is the same whatever the number of threads.

use super::common::{load_scenario, progress_bar};
use crate::outln;
use crate::output::write_string;
use crate::UserError;
use anyhow::{Context, Result};
use asgism_sim::controllers;
use asgism_sim::scenario::Scenario;
use asgism_sim::simulation::Timing;
use asgism_sim::{run, RunOptions, RunResult, Summary};
use clap::Args;
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Footprint radius used when neither `--footprint` nor the scenario gives one (m).
pub const DEFAULT_FOOTPRINT: f64 = 0.2;

/// Arguments of `asgism compare`.
#[derive(Args, Debug)]
pub struct CompareArgs {
    /// Scenario file (TOML). Without it, the built-in paper example (`asgism scenario`).
    pub scenario: Option<PathBuf>,
    // The help lists the registry's names, so that it cannot fall behind it.
    #[arg(long, value_delimiter = ',', value_name = "A,B,...", help = controllers_help())]
    pub controllers: Option<Vec<String>>,
    /// Output directory [default: out/<scenario name>/compare].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Override a scenario field by its dotted path, e.g. `--set controller.cbf.k0=2`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Radius of the vehicle footprint disc for the clearances (m) [default: the
    /// scenario's simulation.footprint_radius, or 0.2 when that is 0].
    #[arg(long, value_name = "METRES", allow_negative_numbers = true)]
    pub footprint: Option<f64>,
    /// Do not draw the figures.
    #[arg(long)]
    pub no_figures: bool,
    /// Write into --out even if it holds a sweep or another kind of result.
    #[arg(long)]
    pub force: bool,
    /// Also run every compared controller measured exactly and through 4096, 1024 and
    /// 500 counts/rev encoders with each wheel-rate estimator (observer, levant,
    /// backward-difference), and append that table to comparison.md (issue 24; 10 runs
    /// per controller).
    #[arg(long)]
    pub measurement: bool,
}

/// The files `asgism compare` writes into its directory.
const OUTPUT_NAMES: [&str; 8] = [
    "comparison.csv",
    "comparison.md",
    "scenario.toml",
    "compare_paths.png",
    "compare_paths.svg",
    "compare_torques.png",
    "compare_torques.svg",
    "compare.html",
];

/// The help of `--controllers`: every registered controller that compare runs by
/// default, in order.
fn controllers_help() -> String {
    format!(
        "Comma-separated controllers, from {} [default: all, in that order]",
        controllers::compare_default().join(", ")
    )
}

/// The controllers asked for, checked: known names, no duplicates.
fn controllers(args: &CompareArgs) -> Result<Vec<String>, UserError> {
    let names: Vec<String> = match &args.controllers {
        None => controllers::compare_default()
            .iter()
            .map(|s| s.to_string())
            .collect(),
        Some(v) => v.iter().map(|s| s.trim().to_string()).collect(),
    };
    if names.is_empty() || names.iter().any(|n| n.is_empty()) {
        return Err(UserError(format!(
            "--controllers: expected a comma-separated list from {}",
            controllers::names().join(", ")
        )));
    }
    for (i, n) in names.iter().enumerate() {
        if controllers::descriptor(n).is_none() {
            return Err(UserError(format!(
                "--controllers {n}: unknown controller; known: {}",
                controllers::names().join(", ")
            )));
        }
        if names[..i].contains(n) {
            return Err(UserError(format!("--controllers: {n} is listed twice")));
        }
    }
    Ok(names)
}

/// One row of the comparison.
struct Row {
    name: String,
    result: RunResult,
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map(|x| format!("{x:.digits$}")).unwrap_or_default()
}

/// `comparison.csv`: a header, then one row per controller (SI units; empty
/// `time_to_goal_s` when the goal was not reached).
fn csv(rows: &[Row]) -> String {
    let mut s = String::from(
        "controller,status,reached,time_to_goal_s,final_distance_m,min_clearance_m,\
         time_in_obstacles_s,collisions,control_effort_N2m2s,peak_torque_Nm,\
         chattering_Nm_per_s,mean_update_us\n",
    );
    for r in rows {
        let m = &r.result.summary;
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{}",
            r.name,
            m.status,
            m.reached,
            m.time_to_goal.map(|v| v.to_string()).unwrap_or_default(),
            m.final_distance,
            m.min_clearance,
            m.time_in_obstacles,
            m.collisions,
            m.control_effort,
            m.max_abs_torque,
            m.chattering,
            m.mean_update_ns / 1000.0
        );
    }
    s
}

fn md_row(name: &str, m: &Summary) -> String {
    format!(
        "| {name} | {} | {} | {} | {:.3} | {:.3} | {:.2} | {} | {:.1} | {:.2} | {:.1} | {:.2} |",
        m.status,
        if m.reached { "yes" } else { "no" },
        opt(m.time_to_goal, 2),
        m.final_distance,
        m.min_clearance,
        m.time_in_obstacles,
        m.collisions,
        m.control_effort,
        m.max_abs_torque,
        m.chattering,
        m.mean_update_ns / 1000.0
    )
}

/// `comparison.md`: what was run, the table, and what each column means.
fn markdown(sc: &Scenario, footprint: f64, rows: &[Row]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Comparison on `{}`\n", sc.name);
    if !sc.file.description.is_empty() {
        let _ = writeln!(s, "{}\n", sc.file.description);
    }
    let _ = writeln!(
        s,
        "{} s simulated at dt = {} s (control period {} s); footprint disc radius {} m; \
         goal tolerance {} m.\n",
        sc.sim.duration,
        sc.sim.dt,
        sc.sim.control_period(),
        footprint,
        sc.scene.goal_tolerance
    );
    s.push_str(
        "| controller | status | reached | time to goal (s) | final distance (m) | \
         min clearance (m) | time in obstacles (s) | collisions | control effort (N² m² s) | \
         peak torque (N m) | chattering (N m/s) | mean update (µs) |\n",
    );
    s.push_str("|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for r in rows {
        s.push_str(&md_row(&r.name, &r.result.summary));
        s.push('\n');
    }
    s.push_str(
        "\nFinal distance: axle midpoint to goal at the end. Min clearance: exact Euclidean \
         distance from the footprint disc (centred on the axle midpoint) to the nearest \
         obstacle boundary over the run, negative when they overlap. Collisions: entries of \
         the footprint into an obstacle, counted per obstacle. Control effort: ∫‖τ‖² dt. \
         Peak torque: max |τ_i|. Chattering: total variation Σ|Δτ| over the control updates \
         per second simulated. Mean update: wall-clock time of one control update on this \
         machine, with the runs in parallel (the only column that is not reproducible).\n",
    );
    s
}

/// Runs the subcommand.
pub fn main(args: CompareArgs) -> Result<()> {
    let names = controllers(&args)?;
    if let Some(f) = args.footprint {
        if !(f.is_finite() && f >= 0.0) {
            return Err(
                UserError(format!("--footprint {f}: must be a finite number ≥ 0 (m)")).into(),
            );
        }
    }
    let mut sc = load_scenario(args.scenario.as_deref(), &args.sets)?;
    let footprint = match args.footprint {
        Some(f) => f,
        None if sc.scene.footprint_radius > 0.0 => sc.scene.footprint_radius,
        None => DEFAULT_FOOTPRINT,
    };
    sc.file.simulation.footprint_radius = footprint;
    sc.scene.footprint_radius = footprint;
    let scenarios = names
        .iter()
        .map(|n| sc.with_controller(n))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| UserError(e.to_string()))?;
    // Every controller's recording is held until the table is written.
    let origin = args.scenario.as_ref().map_or_else(
        || "built-in paper scenario".to_string(),
        |p| p.display().to_string(),
    );
    sc.check_recorded_rows(names.len(), &origin)
        .map_err(|e| UserError(e.to_string()))?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&sc.name).join("compare"));
    // Checked before anything runs, as `asgism run` does (`crate::outdir`): never the
    // input scenario's own file, not another kind of result (unless --force), creatable,
    // writable, no directory in place of an output file; then ours alone to the end.
    if let Some(input) = args.scenario.as_deref() {
        crate::outdir::check_not_input(&dir, &["scenario.toml"], &[input])?;
    }
    crate::outdir::check_kind(&dir, &crate::outdir::Holds::Compare, args.force)?;
    crate::outdir::prepare(&dir, &OUTPUT_NAMES)?;
    let _lock = crate::lock::lock_dir(&dir, "compare")?;
    let scenario_toml = toml::to_string(&sc.file).context("cannot serialise the scenario")?;

    let per_run = (sc.sim.duration * 1000.0).round() as u64;
    let pb = progress_bar(per_run * names.len() as u64, "comparing");
    let rows: Vec<Row> = names
        .par_iter()
        .zip(scenarios.par_iter())
        .map(|(name, s)| {
            let pb = pb.clone();
            let mut done = 0u64;
            let mut on_progress = |t: f64| {
                let now = (t * 1000.0) as u64;
                pb.inc(now.saturating_sub(done));
                done = done.max(now);
            };
            let result = run(
                s,
                RunOptions {
                    timing: Timing::Measure,
                    progress: Some(&mut on_progress),
                    ..RunOptions::default()
                },
            );
            pb.inc(per_run.saturating_sub(done));
            Row {
                name: name.clone(),
                result,
            }
        })
        .collect();
    pb.finish_and_clear();

    let measured = if args.measurement {
        let g = crate::cmd::report::measurement::grid(&sc, &names)
            .map_err(|e| UserError(e.to_string()))?;
        Some(crate::cmd::report::measurement::table(&g))
    } else {
        None
    };

    crate::output::prepare_dir(&dir)?;
    let mut table = markdown(&sc, footprint, &rows);
    if let Some(m) = measured {
        table.push_str(
            "\n## Measured through encoders and a wheel-rate estimator\n\n\
             Each controller again, measured exactly or through quantised wheel encoders \
             with each estimator of `[sensors.estimator]` at its defaults (the scene's \
             other settings, noise and pose source kept; docs/effects.md).\n\n",
        );
        table.push_str(&m);
    }
    write_string(&dir.join("comparison.csv"), &csv(&rows))?;
    write_string(&dir.join("comparison.md"), &table)?;
    write_string(&dir.join("scenario.toml"), &scenario_toml)?;
    if !args.no_figures {
        let runs: Vec<(&str, &asgism_sim::Recording)> = rows
            .iter()
            .map(|r| (r.name.as_str(), &r.result.recording))
            .collect();
        asgism_plot::overlay_paths(
            &runs,
            &sc.scene,
            &format!("{}: axle-midpoint paths", sc.name),
            &dir,
            "compare_paths",
        )
        .with_context(|| format!("cannot draw the figures into {}", dir.display()))?;
        asgism_plot::overlay_torques(
            &runs,
            &format!("{}: wheel torques", sc.name),
            &dir,
            "compare_torques",
        )
        .with_context(|| format!("cannot draw the figures into {}", dir.display()))?;
        let runs: Vec<_> = rows
            .iter()
            .map(|r| asgism_plot::replay::ReplayRun {
                label: &r.name,
                recording: &r.result.recording,
                summary: Some(&r.result.summary),
            })
            .collect();
        // The page also draws the plan and the grown obstacles, and the map (if any).
        let mut page =
            asgism_plot::replay::replay_value(&runs, &sc.scene, sc.plant.into(), &sc.name);
        asgism_plot::layers::add_layers(&mut page, &sc, asgism_plot::layers::shows_plan(&names));
        asgism_plot::replay::write_replay_value(&page, &dir, "compare.html")
            .with_context(|| format!("cannot write the replay into {}", dir.display()))?;
    }
    crate::console::print(&table)?;
    outln!("wrote {}", dir.display())?;
    Ok(())
}
