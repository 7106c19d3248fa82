//! The sweep loop of `asgism sweep CAMPAIGN.toml`: resolve the shard, keep what
//! `--resume` finds done, run the remaining samples in parallel (appending each
//! sample's rows in one write), then rewrite `samples.csv` sorted and write the results.

use super::dir::{
    check_complete, check_row, manifest_of, read_text, Manifest, BASE_FILE, CAMPAIGN_FILE,
    MANIFEST_FILE, SAMPLES_FILE,
};
use super::results::finish;
use super::{user, SweepArgs};
use crate::cmd::common::progress_bar;
use crate::output::write_string;
use crate::shard::in_shard;
use anyhow::{Context, Result};
use asgism_sim::sweep::campaign::MAX_SAMPLES;
use asgism_sim::sweep::table::{self, Row, Table};
use asgism_sim::sweep::Campaign;
use rayon::prelude::*;
use std::collections::{BTreeMap, BTreeSet};
use std::io::Write;
use std::path::PathBuf;
use std::sync::Mutex;
use std::time::Instant;

/// Runs `asgism sweep CAMPAIGN.toml`.
pub(super) fn sweep_main(args: SweepArgs) -> Result<()> {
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
    crate::output::prepare_dir(&dir)?;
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
