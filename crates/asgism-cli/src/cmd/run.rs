//! `asgism run`: one scenario, end to end, written by [`write_run_dir`] (`cmd/run_dir.rs`,
//! which `asgism run --from-sweep`, `cmd/run_from_sweep.rs`, shares).

use super::common::{load_scenario, progress_bar};
use super::run_dir::{write_run_dir, RunDir};
use crate::outdir::{self, Holds};
use crate::{outln, NumericalFailure};
use anyhow::{Context, Result};
use asgism_sim::{run, RunOptions};
use clap::Args;
use std::path::PathBuf;

/// Arguments of `asgism run`.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// Scenario file (TOML). Without it, the built-in paper example (`asgism scenario`).
    pub scenario: Option<PathBuf>,
    /// Output directory [default: out/<scenario name>].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Override a scenario field by its dotted path, e.g. `--set controller.output=look-ahead`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Do not draw the figures.
    #[arg(long)]
    pub no_figures: bool,
    /// Rerun one sample of the sweep in DIR alone (with --sample, optionally
    /// --controller), with the same metrics as its row of DIR/samples.csv.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["scenario", "sets"], requires = "sample")]
    pub from_sweep: Option<PathBuf>,
    /// Sample index for --from-sweep.
    #[arg(long, value_name = "I", requires = "from_sweep")]
    pub sample: Option<u64>,
    /// Controller for --from-sweep [default: the campaign's first].
    #[arg(long, value_name = "NAME", requires = "from_sweep")]
    pub controller: Option<String>,
    /// Write into --out even if it holds a sweep or another kind of result.
    #[arg(long)]
    pub force: bool,
}

/// Runs the subcommand.
pub fn main(args: RunArgs) -> Result<()> {
    if let Some(dir) = &args.from_sweep {
        return super::run_from_sweep::rerun(
            dir,
            args.sample,
            args.controller.as_deref(),
            args.out.as_deref(),
            args.no_figures,
            args.force,
        );
    }
    let sc = load_scenario(args.scenario.as_deref(), &args.sets)?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&sc.name));
    // The output directory, checked before the simulation: never the input scenario,
    // not another kind of result (unless --force), creatable, writable, no directory in
    // place of an output file.
    if let Some(input) = args.scenario.as_deref() {
        outdir::check_not_input(&dir, &["scenario.toml"], &[input])?;
    }
    outdir::check_kind(&dir, &Holds::Run, args.force)?;
    outdir::prepare(&dir, &outdir::run_names(&[]))?;
    let _lock = crate::lock::lock_dir(&dir, "run")?;
    let scenario_toml = toml::to_string(&sc.file).context("cannot serialise the scenario")?;

    let pb = progress_bar((sc.sim.duration * 1000.0).round() as u64, "simulating");
    let mut on_progress = |t: f64| pb.set_position((t * 1000.0) as u64);
    let result = run(
        &sc,
        RunOptions {
            progress: Some(&mut on_progress),
            ..RunOptions::default()
        },
    );
    pb.finish_and_clear();

    let title = format!("{} ({})", sc.name, sc.controller.label());
    let label = sc.controller.label();
    write_run_dir(
        &dir,
        &RunDir {
            recording: &result.recording,
            summary: &result.summary,
            scenario_toml: &scenario_toml,
            extra: &[],
            figures: !args.no_figures,
            scene: &sc.scene,
            title: &title,
            replay: Some((&label, sc.plant.into())),
        },
    )?;
    let s = &result.summary;
    outln!(
        "{}: {} — status {}, final distance {:.3} m, reached {}, min clearance {:.3} m, time in obstacles {:.2} s, max |τ| {:.2} N m",
        sc.name,
        sc.controller.label(),
        s.status,
        s.final_distance,
        s.reached,
        s.min_clearance,
        s.time_in_obstacles,
        s.max_abs_torque
    )?;
    outln!("wrote {}", dir.display())?;
    // The summary's status: also a run whose metrics are not finite.
    if s.status.is_failure() {
        return Err(NumericalFailure(format!(
            "{}: the run ended with status `{}` at t = {:.4} s (see {})",
            sc.name,
            s.status,
            s.failure_time.unwrap_or(f64::NAN),
            dir.join("summary.json").display()
        ))
        .into());
    }
    Ok(())
}
