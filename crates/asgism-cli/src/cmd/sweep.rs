//! `asgism sweep`: seeded Monte Carlo campaigns, in parallel, resumable and shardable;
//! `asgism sweep merge`: shards into the single-process result; and the
//! `asgism run --from-sweep` rerun of one sample.
//!
//! A sweep directory holds
//!
//! * `campaign.toml` — the campaign file, verbatim; `base-scenario.toml` — its base
//!   scenario's text, verbatim (so the directory alone reproduces every sample);
//! * `sweep.json` — sample count, shard `K` of `N`, controllers;
//! * `samples.csv` — one row per (sample, controller). While the sweep runs, rows are
//!   appended (all rows of a sample in one write) as samples finish; at the end the
//!   file is rewritten sorted by (index, controller in campaign order), atomically;
//! * `summary.json`, `summary.md` and the figures `success_vs_uncertainty` and
//!   `clearance_<controller>` (SVG and PNG), computed from `samples.csv` alone.
//!
//! `--resume` reads `samples.csv`, drops a trailing line cut short and any sample
//! missing a controller's row, and runs only the samples not done: a killed sweep
//! loses and repeats no finished sample, and ends with the same bytes as an
//! uninterrupted one.

use super::common::progress_bar;
use crate::output::{write_atomic, write_string};
use crate::{NumericalFailure, UserError};
use anyhow::{Context, Result};
use asgism_sim::sweep::campaign::MAX_SAMPLES;
use asgism_sim::sweep::table::{self, Row, Table};
use asgism_sim::sweep::{self, BaseSource, Campaign};
use clap::{Args, Subcommand};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

/// Arguments of `asgism sweep`.
#[derive(Args, Debug)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    /// `merge`: combine shard directories.
    #[command(subcommand)]
    pub command: Option<SweepCommand>,
    /// Campaign file (TOML), e.g. campaigns/paper-robustness.toml.
    #[arg(required = true)]
    pub campaign: Option<PathBuf>,
    /// Output directory [default: out/<campaign name>, or out/<campaign name>/shard-K
    /// for shard K].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads [default: the number of cores].
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    /// Run N samples instead of the campaign's `samples`.
    #[arg(long, value_name = "N")]
    pub samples: Option<u64>,
    /// Run only shard K of N (samples i with i % N == K), e.g. --shard 3/8. Without it,
    /// K and N come from SLURM_ARRAY_TASK_ID (minus SLURM_ARRAY_TASK_MIN) and
    /// SLURM_ARRAY_TASK_COUNT, or from JOB_COMPLETION_INDEX (Kubernetes Indexed Job)
    /// and --shards.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Number of shards N when K comes from the environment.
    #[arg(long, value_name = "N")]
    pub shards: Option<u64>,
    /// Continue the sweep in --out: run only the samples not yet in samples.csv.
    #[arg(long)]
    pub resume: bool,
    /// Do not draw the figures.
    #[arg(long)]
    pub no_figures: bool,
}

/// Subcommands of `asgism sweep`.
#[derive(Subcommand, Debug)]
pub enum SweepCommand {
    /// Combine shard directories into exactly the single-process result.
    Merge(MergeArgs),
}

/// Arguments of `asgism sweep merge`.
#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The shard directories (every shard of one campaign, each complete).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Output directory [default: out/<campaign name>].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Do not draw the figures.
    #[arg(long)]
    pub no_figures: bool,
}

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

const FORMAT: u32 = 1;
const CAMPAIGN_FILE: &str = "campaign.toml";
const BASE_FILE: &str = "base-scenario.toml";
const MANIFEST_FILE: &str = "sweep.json";
const SAMPLES_FILE: &str = "samples.csv";

fn user(msg: impl Into<String>) -> anyhow::Error {
    UserError(msg.into()).into()
}

/// Runs `asgism sweep` or `asgism sweep merge`.
pub fn main(args: SweepArgs) -> Result<()> {
    match args.command {
        Some(SweepCommand::Merge(m)) => merge(m),
        None => sweep_main(args),
    }
}

fn read_text(path: &Path) -> Result<String, UserError> {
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

fn manifest_of(c: &Campaign, k: u64, n: u64) -> Manifest {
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

fn in_shard(i: u64, k: u64, n: u64) -> bool {
    i % n == k
}

/// Checks that `table` holds exactly one row per (sample of shard K/N, controller),
/// all belonging to the campaign.
fn check_complete(c: &Campaign, table: &Table, k: u64, n: u64, file: &str) -> Result<(), String> {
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
fn check_row(c: &Campaign, r: &Row, k: u64, n: u64) -> Result<(), String> {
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

fn sweep_main(args: SweepArgs) -> Result<()> {
    let path = args.campaign.clone().expect("clap requires the campaign");
    let mut c = Campaign::load(&path).map_err(|e| user(e.to_string()))?;
    if let Some(n) = args.samples {
        if n == 0 || n > MAX_SAMPLES {
            return Err(user(format!("--samples {n}: expected 1..={MAX_SAMPLES}")));
        }
        c.samples = n;
    }
    let env = |k: &str| std::env::var(k).ok().filter(|v| !v.trim().is_empty());
    let (k, n) = crate::shard::resolve(args.shard.as_deref(), args.shards, &env).map_err(user)?;
    let jobs = match args.jobs {
        Some(0) => return Err(user("--jobs 0: expected N ≥ 1")),
        Some(j) => j,
        None => std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1),
    };
    let dir = args.out.clone().unwrap_or_else(|| {
        let d = PathBuf::from("out").join(&c.name);
        if n > 1 {
            d.join(format!("shard-{k}"))
        } else {
            d
        }
    });
    if dir.exists() && !dir.is_dir() {
        return Err(user(format!(
            "--out {}: exists and is not a directory",
            dir.display()
        )));
    }
    let header = table::header(&c);
    let samples_path = dir.join(SAMPLES_FILE);
    let manifest = manifest_of(&c, k, n);

    // What is already done (with --resume).
    let mut kept: Vec<Row> = Vec::new();
    if samples_path.exists() {
        if !args.resume {
            return Err(user(format!(
                "--out {}: already holds a sweep ({SAMPLES_FILE}); pass --resume to continue it, or choose another --out",
                dir.display()
            )));
        }
        let same = |name: &str, want: &str| -> Result<()> {
            let p = dir.join(name);
            if read_text(&p)? != want {
                return Err(user(format!(
                    "--resume: {} differs from the campaign being run ({}); use another --out",
                    p.display(),
                    path.display()
                )));
            }
            Ok(())
        };
        same(CAMPAIGN_FILE, &c.text)?;
        same(BASE_FILE, &c.base_text)?;
        let mpath = dir.join(MANIFEST_FILE);
        let stored: Manifest = serde_json::from_str(&read_text(&mpath)?)
            .map_err(|e| user(format!("{}: {e}", mpath.display())))?;
        if stored != manifest {
            return Err(user(format!(
                "--resume: {} is for {} samples, shard {}/{}; this run is {} samples, shard {k}/{n}",
                mpath.display(),
                stored.samples,
                stored.shard,
                stored.shards,
                c.samples
            )));
        }
        let text = read_text(&samples_path)?;
        let label = samples_path.display().to_string();
        let (t, _partial) =
            table::parse(&text, &label, &header).map_err(|e| user(e.to_string()))?;
        let mut per_sample: BTreeMap<u64, Vec<Row>> = BTreeMap::new();
        for r in t.rows {
            check_row(&c, &r, k, n).map_err(|m| user(format!("{label}: {m}")))?;
            per_sample.entry(r.index).or_default().push(r);
        }
        for (_, rows) in per_sample {
            let names: BTreeSet<&str> = rows.iter().map(|r| r.controller.as_str()).collect();
            // A sample cut short (some controller's row missing) is run again.
            if names.len() == c.controllers.len() && rows.len() == names.len() {
                kept.extend(rows);
            }
        }
    }
    let done: BTreeSet<u64> = kept.iter().map(|r| r.index).collect();
    let todo: Vec<u64> = (0..c.samples)
        .filter(|i| in_shard(*i, k, n) && !done.contains(i))
        .collect();

    // Everything is valid: warn once about the base scenario (as `asgism run` does),
    // then write.
    for e in &c.controllers {
        for w in e.scenario.warnings() {
            eprintln!("warning: {}: {} on the base scenario: {w}", c.file, e.name);
        }
    }
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    write_string(&dir.join(CAMPAIGN_FILE), &c.text)?;
    write_string(&dir.join(BASE_FILE), &c.base_text)?;
    write_string(
        &dir.join(MANIFEST_FILE),
        &(serde_json::to_string_pretty(&manifest)? + "\n"),
    )?;
    let start_table = Table {
        header: header.clone(),
        rows: kept,
    };
    write_string(&samples_path, &start_table.to_text())?;

    let shard_note = if n > 1 {
        format!(", shard {k}/{n}")
    } else {
        String::new()
    };
    let total = (0..c.samples).filter(|i| in_shard(*i, k, n)).count();
    eprintln!(
        "{}: {} of {total} samples to run{shard_note} × {} controllers, {jobs} jobs{}",
        c.name,
        todo.len(),
        c.controllers.len(),
        if done.is_empty() {
            String::new()
        } else {
            format!(" ({} already done)", done.len())
        }
    );
    let t0 = Instant::now();
    if !todo.is_empty() {
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(&samples_path)
            .with_context(|| format!("cannot open {}", samples_path.display()))?;
        let file = Mutex::new(file);
        let failed: Mutex<Option<std::io::Error>> = Mutex::new(None);
        let pb = progress_bar(todo.len() as u64, "sampling");
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(jobs)
            .build()
            .context("cannot start the worker threads")?;
        pool.install(|| {
            todo.par_iter().with_max_len(1).for_each(|&i| {
                if failed.lock().map(|f| f.is_some()).unwrap_or(true) {
                    return;
                }
                let sample = c.sample(i);
                let mut lines = String::new();
                for ctrl in 0..c.controllers.len() {
                    let run = c.run_sample(&sample, ctrl, false);
                    lines.push_str(&table::row(&c, &sample, ctrl, &run.summary));
                }
                // All rows of a sample in one write: a kill leaves at most one
                // sample's rows cut short, which --resume drops.
                let r = file
                    .lock()
                    .map_err(|_| std::io::Error::other("poisoned lock"))
                    .and_then(|mut f| {
                        f.write_all(lines.as_bytes())?;
                        f.flush()
                    });
                if let Err(e) = r {
                    if let Ok(mut f) = failed.lock() {
                        f.get_or_insert(e);
                    }
                }
                pb.inc(1);
            })
        });
        pb.finish_and_clear();
        if let Some(e) = failed.into_inner().ok().flatten() {
            return Err(anyhow::Error::new(e)
                .context(format!("cannot append to {}", samples_path.display())));
        }
    }
    let wall = t0.elapsed().as_secs_f64();

    // The final, sorted file and the summary, from the file itself.
    let text = read_text(&samples_path)?;
    let label = samples_path.display().to_string();
    let (mut t, partial) =
        table::parse(&text, &label, &header).map_err(|e| anyhow::anyhow!("{e}"))?;
    if partial {
        anyhow::bail!("{label}: ends in a partial line after the sweep finished");
    }
    check_complete(&c, &t, k, n, &label).map_err(|m| anyhow::anyhow!(m))?;
    t.sort(&c);
    write_string(&samples_path, &t.to_text())?;
    let rep = finish(&c, &t, k, n, &dir, args.no_figures)?;
    println!(
        "{}: ran {} samples × {} controllers in {wall:.2} s ({jobs} jobs){shard_note} — {}",
        c.name,
        todo.len(),
        c.controllers.len(),
        rep
    );
    println!("wrote {}", dir.display());
    Ok(())
}

/// Writes `summary.json`, `summary.md` and the figures; returns a one-line digest.
fn finish(c: &Campaign, t: &Table, k: u64, n: u64, dir: &Path, no_figures: bool) -> Result<String> {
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

fn merge(args: MergeArgs) -> Result<()> {
    let mut loaded = Vec::new();
    for d in &args.dirs {
        let (c, m) = load_dir(d)?;
        loaded.push((d.clone(), c, m));
    }
    let (d0, c, m0) = loaded[0].clone();
    let n = m0.shards;
    let mut shards_seen = BTreeMap::new();
    for (d, ci, mi) in &loaded {
        if ci.text != c.text
            || ci.base_text != c.base_text
            || mi.samples != m0.samples
            || mi.shards != n
        {
            return Err(user(format!(
                "{}: is not a shard of the same campaign as {} (campaign, base scenario, samples and shard count must agree)",
                d.display(),
                d0.display()
            )));
        }
        if let Some(prev) = shards_seen.insert(mi.shard, d.clone()) {
            return Err(user(format!(
                "{} and {}: both hold shard {}/{n}",
                prev.display(),
                d.display(),
                mi.shard
            )));
        }
    }
    let missing: Vec<String> = (0..n)
        .filter(|k| !shards_seen.contains_key(k))
        .map(|k| k.to_string())
        .collect();
    if !missing.is_empty() {
        return Err(user(format!(
            "missing shard(s) {} of {n} (given: {})",
            missing.join(", "),
            shards_seen
                .keys()
                .map(|k| k.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
    let header = table::header(&c);
    let mut all = Table {
        header: header.clone(),
        rows: Vec::new(),
    };
    for (d, _, mi) in &loaded {
        let p = d.join(SAMPLES_FILE);
        let label = p.display().to_string();
        let (t, partial) =
            table::parse(&read_text(&p)?, &label, &header).map_err(|e| user(e.to_string()))?;
        if partial {
            return Err(user(format!(
                "{label}: ends in a partial line: finish the shard with --resume first"
            )));
        }
        check_complete(&c, &t, mi.shard, n, &label)
            .map_err(|m| user(format!("{m}: finish the shard with --resume first")))?;
        all.rows.extend(t.rows);
    }
    all.sort(&c);
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&c.name));
    if dir.exists() && !dir.is_dir() {
        return Err(user(format!(
            "--out {}: exists and is not a directory",
            dir.display()
        )));
    }
    for (d, _, _) in &loaded {
        if same_dir(d, &dir) {
            return Err(user(format!(
                "--out {}: is one of the shard directories",
                dir.display()
            )));
        }
    }
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    write_string(&dir.join(CAMPAIGN_FILE), &c.text)?;
    write_string(&dir.join(BASE_FILE), &c.base_text)?;
    write_string(
        &dir.join(MANIFEST_FILE),
        &(serde_json::to_string_pretty(&manifest_of(&c, 0, 1))? + "\n"),
    )?;
    write_string(&dir.join(SAMPLES_FILE), &all.to_text())?;
    let digest = finish(&c, &all, 0, 1, &dir, args.no_figures)?;
    println!(
        "{}: merged {n} shards, {} samples — {digest}",
        c.name, c.samples
    );
    println!("wrote {}", dir.display());
    Ok(())
}

fn same_dir(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => a == b,
    }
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
    if out.exists() && !out.is_dir() {
        return Err(user(format!(
            "--out {}: exists and is not a directory",
            out.display()
        )));
    }
    let sample = c.sample(index);
    let sc = c.scenario_for(&sample, ctrl);
    let pb = progress_bar(1, "simulating");
    let run = c.run_sample(&sample, ctrl, true);
    pb.finish_and_clear();
    let rec = run.recording.clone().unwrap_or_default();

    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    write_atomic(&out.join("trajectory.csv"), |w| rec.write_csv(w))?;
    write_string(
        &out.join("summary.json"),
        &(serde_json::to_string_pretty(&run.summary)? + "\n"),
    )?;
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
    write_string(
        &out.join("scenario.toml"),
        &format!(
            "# Sample {index} (seed {}) of campaign `{}`, controller {name}.\n# Rerun exactly: asgism run --from-sweep {} --sample {index} --controller {name}\n{note}\n{toml_text}",
            sample.seed,
            c.name,
            dir.display()
        ),
    )?;
    let row = table::row(&c, &sample, ctrl, &run.summary);
    write_string(&out.join("sample.csv"), &(table::header_line(&c) + &row))?;
    if !no_figures {
        let title = format!("{} sample {index} ({name})", c.name);
        asgism_plot::paper_figures(&rec, &sc.scene, &title, &out)
            .with_context(|| format!("cannot draw the figures into {}", out.display()))?;
    }
    let s = &run.summary;
    println!(
        "{} sample {index} (seed {}): {name} — status {}, final distance {:.3} m, reached {}, min clearance {:.3} m, time in obstacles {:.2} s, max |τ| {:.2} N m",
        c.name, sample.seed, s.status, s.final_distance, s.reached, s.min_clearance, s.time_in_obstacles, s.max_abs_torque
    );
    println!("wrote {}", out.display());
    if run.status.is_failure() {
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
