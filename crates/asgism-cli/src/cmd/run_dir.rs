//! [`write_run_dir`], the one writer of a run directory: `asgism run` (`cmd/run.rs`) and
//! `asgism run --from-sweep` (`cmd/run_from_sweep.rs`) both write through it.

use crate::outdir;
use anyhow::{Context, Result};
use asgism_plot::replay::VehicleShape;
use asgism_sim::{Recording, Scene, Summary};
use std::path::Path;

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
