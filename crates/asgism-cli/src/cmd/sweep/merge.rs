//! `asgism sweep merge DIR...`: complete shard directories of one campaign into
//! exactly the single-process result.

use super::dir::{
    check_complete, load_dir, manifest_of, read_text, BASE_FILE, CAMPAIGN_FILE, MANIFEST_FILE,
    SAMPLES_FILE,
};
use super::results::finish;
use super::{user, MergeArgs};
use crate::output::write_string;
use anyhow::Result;
use asgism_sim::sweep::table::{self, Table};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Runs `asgism sweep merge`.
pub(super) fn merge(args: MergeArgs) -> Result<()> {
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
    crate::output::prepare_dir(&dir)?;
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
