//! The results of a sweep directory, computed from `samples.csv` alone:
//! `summary.json`, `summary.md` and the figures.

use crate::output::write_string;
use anyhow::{Context, Result};
use asgism_sim::sweep::table::{self, Table};
use asgism_sim::sweep::{self, Campaign};
use std::path::Path;

/// Writes `summary.json`, `summary.md` and the figures; returns a one-line digest.
pub(super) fn finish(
    c: &Campaign,
    t: &Table,
    k: u64,
    n: u64,
    dir: &Path,
    no_figures: bool,
) -> Result<String> {
    let rep = sweep::report(c, t, Some((k, n)));
    write_string(
        &dir.join("summary.json"),
        &(serde_json::to_string_pretty(&rep)? + "\n"),
    )?;
    write_string(&dir.join("summary.md"), &sweep::markdown(&rep))?;
    if !no_figures {
        figures(&rep, t, dir)
            .with_context(|| format!("cannot draw the figures into {}", dir.display()))?;
    }
    Ok(rep
        .controllers
        .iter()
        .map(|r| {
            format!(
                "{}: success {:.1} % of {}",
                r.controller,
                100.0 * r.success_rate,
                r.runs
            )
        })
        .collect::<Vec<_>>()
        .join(", "))
}

/// A file-name-safe form of a controller name.
pub fn slug(name: &str) -> String {
    name.chars()
        .map(|ch| if ch.is_ascii_alphanumeric() { ch } else { '-' })
        .collect()
}

fn figures(rep: &sweep::CampaignReport, t: &Table, dir: &Path) -> Result<()> {
    // Per controller: the success rate and the collision-free rate per non-empty bin.
    let mut labels = Vec::new();
    let mut points = Vec::new();
    for r in &rep.controllers {
        let pick = |f: fn(&sweep::report::Bin) -> Option<f64>| -> Vec<(f64, f64)> {
            r.by_uncertainty
                .iter()
                .filter_map(|b| f(b).map(|v| (50.0 * (b.lo + b.hi), 100.0 * v)))
                .collect()
        };
        labels.push(format!("{}: success", r.controller));
        points.push(pick(|b| b.success_rate));
        labels.push(format!("{}: collision-free", r.controller));
        points.push(pick(|b| b.collision_free_rate));
    }
    let series: Vec<(&str, Vec<(f64, f64)>)> =
        labels.iter().map(String::as_str).zip(points).collect();
    asgism_plot::line_chart(
        &series,
        &format!(
            "{} — success and collision-free rates against parameter uncertainty",
            rep.campaign
        ),
        "uncertainty level: largest relative plant-parameter deviation, bin centre (%)",
        "rate over the runs in the bin (%)",
        false,
        dir,
        "success_vs_uncertainty",
    )?;
    let col = t.column("min_clearance").expect("min_clearance column");
    for r in &rep.controllers {
        let values: Vec<f64> = t
            .rows
            .iter()
            .filter(|row| row.controller == r.controller)
            .filter_map(|row| row.line.split(',').nth(col).and_then(table::cell_value))
            .collect();
        asgism_plot::histogram(
            &values,
            30,
            &format!(
                "{} — {}: least clearance over each run",
                rep.campaign, r.controller
            ),
            "least signed clearance to an obstacle (m; < 0 = inside)",
            dir,
            &format!("clearance_{}", slug(&r.controller)),
        )?;
    }
    Ok(())
}
