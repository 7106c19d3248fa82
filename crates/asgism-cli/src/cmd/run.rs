//! `asgism run`: one scenario, end to end; and [`write_run_dir`], the one writer of a
//! run directory (also used by `asgism run --from-sweep`, `cmd/run_from_sweep.rs`).

use super::common::{load_scenario, progress_bar};
use crate::outdir::{self, Holds};
use crate::{outln, NumericalFailure};
use anyhow::{Context, Result};
use asgism_plot::replay::VehicleShape;
use asgism_sim::{run, Recording, RunOptions, Scene, Summary};
use clap::Args;
use std::path::{Path, PathBuf};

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

/// What a run directory holds: `trajectory.csv`, `summary.json`, `scenario.toml`, any
/// extra text files, and (unless `figures` is false) the paper's figures and
/// optionally `replay.html`.
pub struct RunDir<'a> {
    /// The recorded run (`trajectory.csv`, the figures).
    pub recording: &'a Recording,
    /// Its summary (`summary.json`).
    pub summary: &'a Summary,
    /// The text of `scenario.toml`.
    pub scenario_toml: &'a str,
    /// More files: (file name, text).
    pub extra: &'a [(&'a str, String)],
    /// Whether to draw the figures (and the replay).
    pub figures: bool,
    /// The scene, for the figures.
    pub scene: &'a Scene,
    /// The figures' title.
    pub title: &'a str,
    /// `replay.html`: the run's label and the vehicle drawn; `None` writes no replay.
    pub replay: Option<(&'a str, VehicleShape)>,
}

/// Writes a run directory `dir` (created if needed; temporaries of killed runs in it
/// are removed first), every file atomically.
pub fn write_run_dir(dir: &Path, r: &RunDir<'_>) -> Result<()> {
    crate::output::prepare_dir(dir)?;
    // The data files replace the previous ones together or not at all: each is written
    // in full under its temporary name before any is renamed into place.
    let mut set = outdir::FileSet::new();
    set.stage(&dir.join("trajectory.csv"), |w| r.recording.write_csv(w))?;
    let json = serde_json::to_string_pretty(r.summary)? + "\n";
    set.stage(&dir.join("summary.json"), |w| w.write_all(json.as_bytes()))?;
    set.stage(&dir.join("scenario.toml"), |w| {
        w.write_all(r.scenario_toml.as_bytes())
    })?;
    for (name, text) in r.extra {
        set.stage(&dir.join(name), |w| w.write_all(text.as_bytes()))?;
    }
    set.commit()?;
    if !r.figures {
        return Ok(());
    }
    asgism_plot::paper_figures(r.recording, r.scene, r.title, dir)
        .with_context(|| format!("cannot draw the figures into {}", dir.display()))?;
    if let Some((label, vehicle)) = r.replay {
        let run = asgism_plot::replay::ReplayRun {
            label,
            recording: r.recording,
            summary: Some(r.summary),
        };
        asgism_plot::replay::write_replay(&[run], r.scene, vehicle, r.title, dir, "replay.html")
            .with_context(|| format!("cannot write the replay into {}", dir.display()))?;
    }
    Ok(())
}
