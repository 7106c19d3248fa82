//! `asgism run --from-sweep DIR --sample I [--controller NAME]`: rerun one sample of a
//! sweep alone, with the same metrics as its row of `DIR/samples.csv`.

use super::common::progress_bar;
use super::run_dir::{write_run_dir, RunDir};
use super::sweep::{load_dir, slug};
use crate::{outln, NumericalFailure, UserError};
use anyhow::{Context, Result};
use asgism_sim::sweep::table;
use std::path::Path;

fn user(msg: impl Into<String>) -> anyhow::Error {
    UserError(msg.into()).into()
}

/// `asgism run --from-sweep DIR --sample I [--controller NAME]`: reruns one sample
/// alone and writes what `asgism run` writes, plus `sample.csv` (the header and this
/// run's row, in the format of the sweep's `samples.csv`).
pub fn rerun(
    dir: &Path,
    index: Option<u64>,
    controller: Option<&str>,
    out: Option<&Path>,
    no_figures: bool,
    force: bool,
) -> Result<()> {
    let (c, _) = load_dir(dir)?;
    let index = index.ok_or_else(|| user("--from-sweep needs --sample I"))?;
    if index >= c.samples {
        return Err(user(format!(
            "--sample {index}: the sweep in {} has samples 0..{}",
            dir.display(),
            c.samples
        )));
    }
    let ctrl = match controller {
        Some(name) => c.controller_index(name).ok_or_else(|| {
            user(format!(
                "--controller {name}: the sweep ran {}",
                c.controller_names().join(", ")
            ))
        })?,
        None => 0,
    };
    let name = c.controllers[ctrl].name.clone();
    let out = out
        .map(Path::to_path_buf)
        .unwrap_or_else(|| dir.join(format!("sample-{index}-{}", slug(&name))));
    // Checked before the simulation, as `asgism run` does (`crate::outdir`).
    crate::outdir::check_kind(&out, &crate::outdir::Holds::Run, force)?;
    crate::outdir::prepare(&out, &crate::outdir::run_names(&["sample.csv"]))?;
    let _lock = crate::lock::lock_dir(&out, "run --from-sweep")?;
    let sample = c.sample(index);
    let sc = c.scenario_for(&sample, ctrl);
    let pb = progress_bar(1, "simulating");
    let run = c.run_sample(&sample, ctrl, true);
    pb.finish_and_clear();
    let rec = run.recording.clone().unwrap_or_default();

    let mut extra = Vec::new();
    if sample.disturbance[1] != asgism_core::Disturbance::None {
        extra.push("the piecewise-constant random torque");
    }
    if sample.disturbance[2] != asgism_core::Disturbance::None {
        extra.push("the extra sinusoidal torque");
    }
    if sample.noise.is_some() {
        extra.push("the measurement noise");
    }
    let note = if extra.is_empty() {
        String::new()
    } else {
        format!(
            "# Not expressible in a scenario file, so not in this one: {}.\n",
            extra.join(", ")
        )
    };
    let toml_text = toml::to_string(&sc.file).context("cannot serialise the scenario")?;
    let scenario_toml = format!(
        "# Sample {index} (seed {}) of campaign `{}`, controller {name}.\n# Rerun exactly: asgism run --from-sweep {} --sample {index} --controller {name}\n{note}\n{toml_text}",
        sample.seed,
        c.name,
        dir.display()
    );
    let row = table::row(&c, &sample, ctrl, &run.summary);
    let title = format!("{} sample {index} ({name})", c.name);
    write_run_dir(
        &out,
        &RunDir {
            recording: &rec,
            summary: &run.summary,
            scenario_toml: &scenario_toml,
            extra: &[("sample.csv", table::header_line(&c) + &row)],
            figures: !no_figures,
            scene: &sc.scene,
            title: &title,
            replay: None,
        },
    )?;
    let s = &run.summary;
    outln!(
        "{} sample {index} (seed {}): {name} — status {}, final distance {:.3} m, reached {}, min clearance {:.3} m, time in obstacles {:.2} s, max |τ| {:.2} N m",
        c.name, sample.seed, s.status, s.final_distance, s.reached, s.min_clearance, s.time_in_obstacles, s.max_abs_torque
    )?;
    outln!("wrote {}", out.display())?;
    // The summary's status: also a run whose metrics are not finite.
    if s.status.is_failure() {
        return Err(NumericalFailure(format!(
            "sample {index}: the run ended with status `{}` at t = {:.4} s (see {})",
            s.status,
            s.failure_time.unwrap_or(f64::NAN),
            out.join("summary.json").display()
        ))
        .into());
    }
    Ok(())
}
