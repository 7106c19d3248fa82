//! The sweep loop of `asgism sweep CAMPAIGN.toml`: resolve the shard, keep what
//! `--resume` finds done, run the remaining samples in parallel (appending each
//! sample's rows in one write), then rewrite `samples.csv` sorted and write the results.

use super::dir::{
    check_complete, manifest_of, output_names, read_text, write_rows, Bits, Manifest, BASE_FILE,
    CAMPAIGN_FILE, MANIFEST_FILE, SAMPLES_FILE,
};
use super::results::finish;
use super::{user, SweepArgs};
use crate::cmd::common::progress_bar;
use crate::outdir::Holds;
use crate::outln;
use crate::output::write_string;
use crate::shard::in_shard;
use anyhow::{Context, Result};
use asgism_sim::sweep::campaign::MAX_SAMPLES;
use asgism_sim::sweep::table::{self, Row};
use asgism_sim::sweep::Campaign;
use std::io::Write;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// `--jobs` is at most this many threads per available core: a run is CPU-bound, so
/// more threads only cost memory (and thousands of them hang or fail to start).
const MAX_JOBS_PER_CORE: usize = 4;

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
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    let jobs = match args.jobs {
        Some(j) if j == 0 || j > MAX_JOBS_PER_CORE * cores => {
            return Err(user(format!(
                "--jobs {j}: expected 1 to {} ({MAX_JOBS_PER_CORE} × the {cores} available cores; more threads only slow a sweep down)",
                MAX_JOBS_PER_CORE * cores
            )))
        }
        Some(j) => j,
        None => cores,
    };
    let dir = args.out.clone().unwrap_or_else(|| {
        let d = PathBuf::from("out").join(&c.name);
        if n > 1 {
            d.join(format!("shard-{k}"))
        } else {
            d
        }
    });
    // The directory: usable, not another kind of result, and ours alone (the lock is
    // held to the end of the process).
    crate::outdir::prepare(&dir, &output_names(&c))?;
    if !matches!(crate::outdir::holds(&dir), Holds::Sweep(_)) {
        crate::outdir::check_kind(&dir, &Holds::Sweep(None), args.force)?;
    }
    let _lock = crate::lock::lock_dir(&dir, "sweep")?;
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
        // Every row is checked cell by cell (table::RowCheck); a sample with a bad,
        // missing or repeated row is run again, and each bad line is named.
        let r = table::resume(&text, &label, &c, |i| {
            if in_shard(i, k, n) {
                Ok(())
            } else {
                Err(format!("sample {i} does not belong to shard {k}/{n}"))
            }
        })
        .map_err(|e| user(e.to_string()))?;
        drop(text);
        for m in &r.dropped {
            eprintln!("warning: {m}: the line is dropped and its sample runs again");
        }
        kept = r.rows;
    }
    // One bit per sample: memory before the first sample does not grow with the
    // sample count (8 bytes a sample with a list, 790 MB at 10⁸).
    let mut done = Bits::new(c.samples);
    for r in &kept {
        done.set(r.index);
    }
    let done_count = done.count();
    let total = (0..c.samples).filter(|i| in_shard(*i, k, n)).count();
    let todo_count = total - done_count;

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
    write_rows(&samples_path, &header, &kept)?;
    drop(kept);

    let shard_note = if n > 1 {
        format!(", shard {k}/{n}")
    } else {
        String::new()
    };
    eprintln!(
        "{}: {todo_count} of {total} samples to run{shard_note} × {} controllers, {jobs} jobs{}",
        c.name,
        c.controllers.len(),
        if done_count == 0 {
            String::new()
        } else {
            format!(" ({done_count} already done)")
        }
    );
    // Samples with the same scene, goal, grid and planner parameters (a campaign
    // without random circles or start draws, or controllers that plan alike) share
    // their plans: the process-wide cache `asgism serve` keeps too, keyed and bounded
    // the same way; a kept plan is the one a new build gives, bit for bit.
    asgism_nav::set_plan_cache(asgism_web::PLAN_CACHE_NODES);
    let t0 = Instant::now();
    if todo_count > 0 {
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(&samples_path)
            .with_context(|| format!("cannot open {}", samples_path.display()))?;
        let file = Mutex::new(file);
        let failed: Mutex<Option<std::io::Error>> = Mutex::new(None);
        let pb = progress_bar(todo_count as u64, "sampling");
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(jobs)
            .build()
            .context("cannot start the worker threads")?;
        // Each worker takes the next sample not done, in index order: no list of the
        // samples to run is built.
        let next = AtomicU64::new(0);
        pool.broadcast(|_| loop {
            let i = next.fetch_add(1, Ordering::Relaxed);
            if i >= c.samples || failed.lock().map(|f| f.is_some()).unwrap_or(true) {
                return;
            }
            if !in_shard(i, k, n) || done.get(i) {
                continue;
            }
            {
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
            }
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
    drop(text);
    if partial {
        anyhow::bail!("{label}: ends in a partial line after the sweep finished");
    }
    t.sort(&c);
    check_complete(&c, &t, k, n, &label).map_err(|m| anyhow::anyhow!(m))?;
    write_rows(&samples_path, &header, &t.rows)?;
    let rep = finish(&c, &t, k, n, &dir, args.no_figures)?;
    drop(t);
    outln!(
        "{}: ran {todo_count} samples × {} controllers in {wall:.2} s ({jobs} jobs){shard_note} — {}",
        c.name,
        c.controllers.len(),
        rep
    )?;
    outln!("wrote {}", dir.display())?;
    Ok(())
}
