//! The sweep directory: its files, `sweep.json` ([`Manifest`]), loading a directory
//! back ([`load_dir`]), and the checks that rows of `samples.csv` belong to the
//! campaign and to a shard.

use crate::shard::in_shard;
use crate::UserError;
use asgism_sim::sweep::table::{self, Row, Table};
use asgism_sim::sweep::{BaseSource, Campaign};
use serde::{Deserialize, Serialize};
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
    /// The absolute directory a relative path of the base scenario (a map) is resolved
    /// against ([`Campaign::base_dir`]); absent for `builtin:paper` and in sweeps written
    /// before it existed (then the sweep directory, as before).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_dir: Option<String>,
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
        BaseSource::Stored {
            text: &base,
            label: &blabel,
            dir: manifest.base_dir.as_deref().map(Path::new),
        },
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
        base_dir: c
            .base_dir
            .as_ref()
            .map(|d| std::path::absolute(d).unwrap_or_else(|_| d.clone()))
            .map(|d| d.display().to_string()),
    }
}

/// The files a sweep directory holds besides the figures.
const SWEEP_FILES: [&str; 6] = [
    CAMPAIGN_FILE,
    BASE_FILE,
    MANIFEST_FILE,
    SAMPLES_FILE,
    "summary.json",
    "summary.md",
];

/// Every file name a sweep of `c` writes into its directory (checked by
/// [`crate::outdir::prepare`] before anything runs).
pub(super) fn output_names(c: &Campaign) -> Vec<String> {
    let mut names: Vec<String> = SWEEP_FILES.iter().map(|s| s.to_string()).collect();
    let mut stems = vec!["success_vs_uncertainty".to_string()];
    stems.extend(
        c.controllers
            .iter()
            .map(|e| format!("clearance_{}", super::slug(&e.name))),
    );
    for s in stems {
        names.push(format!("{s}.svg"));
        names.push(format!("{s}.png"));
    }
    names
}

/// Checks that `table` (sorted by [`Table::sort`]) holds exactly one row per (sample
/// of shard K/N, controller), each passing [`table::RowCheck`] (every cell parsed,
/// every re-derivable field re-derived).
pub(super) fn check_complete(
    c: &Campaign,
    table: &Table,
    k: u64,
    n: u64,
    file: &str,
) -> Result<(), String> {
    let mut check = table::RowCheck::new(c);
    let mut prev: Option<&Row> = None;
    for r in &table.rows {
        check_row(&mut check, r, k, n).map_err(|m| format!("{file}: {m}"))?;
        if prev.is_some_and(|p| p.index == r.index && p.controller == r.controller) {
            return Err(format!(
                "{file}: sample {} of {} appears twice",
                r.index, r.controller
            ));
        }
        prev = Some(r);
    }
    let want = (0..c.samples).filter(|i| in_shard(*i, k, n)).count() * c.controllers.len();
    if table.rows.len() != want {
        return Err(format!(
            "{file}: holds {} of the {want} rows of shard {k}/{n}",
            table.rows.len()
        ));
    }
    Ok(())
}

/// A row belongs to the shard and passes [`table::RowCheck`].
pub(super) fn check_row(
    check: &mut table::RowCheck,
    r: &Row,
    k: u64,
    n: u64,
) -> Result<(), String> {
    if !in_shard(r.index, k, n) {
        return Err(format!(
            "sample {} does not belong to shard {k}/{n}",
            r.index
        ));
    }
    check.check(&r.line).map(|_| ())
}

/// Writes `samples.csv` (atomically) from its header and rows, a row at a time (no
/// second copy of the file in memory).
pub(super) fn write_rows(path: &Path, header: &[String], rows: &[Row]) -> anyhow::Result<()> {
    crate::output::write_atomic(path, |w| {
        w.write_all(header.join(",").as_bytes())?;
        w.write_all(b"\n")?;
        for r in rows {
            w.write_all(r.line.as_bytes())?;
            w.write_all(b"\n")?;
        }
        Ok(())
    })
}

/// One bit per sample index: the samples done, without a list of them.
pub(super) struct Bits(Vec<u64>);

impl Bits {
    /// `n` bits, all clear.
    pub(super) fn new(n: u64) -> Bits {
        Bits(vec![0; n.div_ceil(64) as usize])
    }
    /// Sets bit `i`.
    pub(super) fn set(&mut self, i: u64) {
        self.0[(i / 64) as usize] |= 1 << (i % 64);
    }
    /// Bit `i`.
    pub(super) fn get(&self, i: u64) -> bool {
        self.0[(i / 64) as usize] & (1 << (i % 64)) != 0
    }
    /// The number of bits set.
    pub(super) fn count(&self) -> usize {
        self.0.iter().map(|w| w.count_ones() as usize).sum()
    }
}
