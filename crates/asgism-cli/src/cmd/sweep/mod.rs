//! `asgism sweep`: seeded Monte Carlo campaigns, in parallel, resumable and shardable;
//! `asgism sweep merge`: shards into the single-process result. (The rerun of one
//! sample, `asgism run --from-sweep`, is `cmd/run_from_sweep.rs`.)
//!
//! A sweep directory holds
//!
//! * `campaign.toml` — the campaign file, verbatim; `base-scenario.toml` — its base
//!   scenario's text, verbatim (so the directory alone reproduces every sample);
//! * `sweep.json` — sample count, shard `K` of `N`, controllers, and for a base scenario
//!   read from a file the absolute directory its relative paths (a map) resolve against;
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
//!
//! The pieces: this file (arguments and dispatch), `run.rs` (the sweep loop),
//! `merge.rs` (`sweep merge`), `dir.rs` (the sweep directory: its files, `sweep.json`,
//! loading it back, and the checks that rows belong to a campaign and a shard),
//! `results.rs` (`summary.json`, `summary.md` and the figures, from `samples.csv`
//! alone). The shard arithmetic is `src/shard.rs`.

mod dir;
mod merge;
mod results;
mod run;

pub use dir::load_dir;
pub use results::slug;

use crate::UserError;
use anyhow::Result;
use clap::{Args, Subcommand};
use std::path::PathBuf;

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
    /// Write into --out even if it holds the result of a run or another kind of result.
    #[arg(long)]
    pub force: bool,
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
    /// Replace what --out holds even if it is another campaign's sweep or another kind
    /// of result.
    #[arg(long)]
    pub force: bool,
}

pub(super) fn user(msg: impl Into<String>) -> anyhow::Error {
    UserError(msg.into()).into()
}

/// Runs `asgism sweep` or `asgism sweep merge`.
pub fn main(args: SweepArgs) -> Result<()> {
    match args.command {
        Some(SweepCommand::Merge(m)) => merge::merge(m),
        None => run::sweep_main(args),
    }
}
