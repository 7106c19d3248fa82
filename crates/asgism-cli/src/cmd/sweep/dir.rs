//! The sweep directory: its files, `sweep.json` ([`Manifest`]), loading a directory
//! back ([`load_dir`]), and the checks that rows of `samples.csv` belong to the
//! campaign and to a shard.

use crate::shard::in_shard;
use crate::UserError;
use asgism_sim::sweep::table::{Row, Table};
use asgism_sim::sweep::{self, BaseSource, Campaign};
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::path::Path;

/// `sweep.json`: what a sweep directory holds.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// Layout version of the directory.
    pub format: u32,
    /// Campaign name.
    pub campaign: String,
    /// Number of samples of the campaign (after `--samples`).
    pub samples: u64,
    /// Campaign seed.
    pub seed: u64,
    /// Controllers, in campaign order.
    pub controllers: Vec<String>,
    /// This directory's shard K.
    pub shard: u64,
    /// Number of shards N (1 = the whole campaign).
    pub shards: u64,
}

pub(super) const FORMAT: u32 = 1;
pub(super) const CAMPAIGN_FILE: &str = "campaign.toml";
pub(super) const BASE_FILE: &str = "base-scenario.toml";
pub(super) const MANIFEST_FILE: &str = "sweep.json";
pub(super) const SAMPLES_FILE: &str = "samples.csv";

/// Reads a file of the sweep directory; an unreadable file is bad input.
pub(super) fn read_text(path: &Path) -> Result<String, UserError> {
    std::fs::read_to_string(path)
        .map_err(|e| UserError(format!("{}: cannot read the file: {e}", path.display())))
}

/// Loads a sweep directory: its campaign (with the stored base scenario) and manifest.
pub fn load_dir(dir: &Path) -> Result<(Campaign, Manifest), UserError> {
    let mpath = dir.join(MANIFEST_FILE);
    if !mpath.is_file() {
        return Err(UserError(format!(
            "{}: not a sweep directory (no {MANIFEST_FILE})",
            dir.display()
        )));
    }
    let manifest: Manifest = serde_json::from_str(&read_text(&mpath)?)
        .map_err(|e| UserError(format!("{}: {e}", mpath.display())))?;
    if manifest.format != FORMAT {
        return Err(UserError(format!(
            "{}: format = {}: this asgism reads format {FORMAT}",
            mpath.display(),
            manifest.format
        )));
    }
    let cpath = dir.join(CAMPAIGN_FILE);
    let bpath = dir.join(BASE_FILE);
    let text = read_text(&cpath)?;
    let base = read_text(&bpath)?;
    let blabel = bpath.display().to_string();
    let mut c = Campaign::from_text(
        &text,
        &cpath.display().to_string(),
        &manifest.campaign,
        BaseSource::Text(&base, &blabel),
    )
    .map_err(|e| UserError(e.to_string()))?;
    c.samples = manifest.samples;
    if c.name != manifest.campaign
        || c.seed != manifest.seed
        || c.controller_names() != manifest.controllers
    {
        return Err(UserError(format!(
            "{}: does not match {}",
            mpath.display(),
            cpath.display()
        )));
    }
    Ok((c, manifest))
}

/// The manifest of shard `k` of `n` of campaign `c`.
pub(super) fn manifest_of(c: &Campaign, k: u64, n: u64) -> Manifest {
    Manifest {
        format: FORMAT,
        campaign: c.name.clone(),
        samples: c.samples,
        seed: c.seed,
        controllers: c.controller_names().iter().map(|s| s.to_string()).collect(),
        shard: k,
        shards: n,
    }
}

/// Checks that `table` holds exactly one row per (sample of shard K/N, controller),
/// all belonging to the campaign.
pub(super) fn check_complete(
    c: &Campaign,
    table: &Table,
    k: u64,
    n: u64,
    file: &str,
) -> Result<(), String> {
    let mut seen = BTreeSet::new();
    for r in &table.rows {
        check_row(c, r, k, n).map_err(|m| format!("{file}: {m}"))?;
        if !seen.insert((r.index, r.controller.clone())) {
            return Err(format!(
                "{file}: sample {} of {} appears twice",
                r.index, r.controller
            ));
        }
    }
    let want = (0..c.samples).filter(|i| in_shard(*i, k, n)).count() * c.controllers.len();
    if seen.len() != want {
        return Err(format!(
            "{file}: holds {} of the {want} rows of shard {k}/{n}",
            seen.len()
        ));
    }
    Ok(())
}

/// A row belongs to the campaign and the shard, with the sample's own seed.
pub(super) fn check_row(c: &Campaign, r: &Row, k: u64, n: u64) -> Result<(), String> {
    if r.index >= c.samples || !in_shard(r.index, k, n) {
        return Err(format!(
            "sample {} does not belong to shard {k}/{n} of {} samples",
            r.index, c.samples
        ));
    }
    if c.controller_index(&r.controller).is_none() {
        return Err(format!(
            "sample {}: controller `{}` is not in the campaign",
            r.index, r.controller
        ));
    }
    let seed = sweep::rng::sample_seed(c.seed, r.index).to_string();
    if r.line.split(',').nth(1) != Some(seed.as_str()) {
        return Err(format!(
            "sample {}: the seed is not this campaign's",
            r.index
        ));
    }
    Ok(())
}
