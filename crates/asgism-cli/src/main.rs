//! `asgism`: run the seed paper's ASG-ISM controller on scenario files, write
//! trajectories, summaries and figures.
//!
//! Exit status: 0 ok (also when the reader of stdout went away), 2 bad input (and an
//! output that cannot be written), 3 numerical failure.

// The argument docs are clap's help text, where `<campaign name>` is meant literally.
#![allow(rustdoc::invalid_html_tags)]
mod cmd;
mod console;
mod lock;
mod outdir;
mod output;
mod shard;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// ASG-ISM control of a nonholonomic differential-drive vehicle avoiding obstacles
/// (Vargas, Meda, Poznyak): simulate, check, compare.
#[derive(Parser, Debug)]
#[command(
    name = "asgism",
    version,
    about = "ASG-ISM control of a nonholonomic differential-drive vehicle avoiding obstacles (Vargas, Meda, Poznyak): simulate, check the paper's claims, compare with baselines, run robustness campaigns",
    long_about = None
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run a scenario and write trajectory.csv, summary.json and the paper's figures.
    Run(cmd::run::RunArgs),
    /// Print the built-in paper scenario as TOML, ready to copy and edit.
    Scenario,
    /// Run every registered controller (the paper's ASG-ISM, its variants and the
    /// baselines: `--controllers` lists them) on one scene and write comparison.csv,
    /// comparison.md and overlay figures.
    Compare(cmd::compare::CompareArgs),
    /// Run a seeded Monte Carlo robustness campaign (in parallel, resumable,
    /// shardable), or merge its shards: `asgism sweep CAMPAIGN.toml`, `asgism sweep merge DIR...`.
    Sweep(cmd::sweep::SweepArgs),
    /// Check the seed paper's claims: run a fixed list of scenarios and ablations and
    /// write reproduction.md with its figures.
    Report(cmd::report::ReportArgs),
    /// Serve the local web playground and its JSON API (loopback by default).
    Serve(cmd::serve::ServeArgs),
    /// The scenario's controller (`asgism ros2 control`) or plant (`asgism ros2 sim`)
    /// as a ROS 2 node over DDS, no ROS install needed (docs/ros2.md).
    Ros2(cmd::ros2::Ros2Args),
}

/// Bad input from the user: exit status 2.
#[derive(Debug)]
pub struct UserError(pub String);

impl std::fmt::Display for UserError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UserError {}

/// A numerical failure of a run (the outputs were written): exit status 3.
#[derive(Debug)]
pub struct NumericalFailure(pub String);

impl std::fmt::Display for NumericalFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for NumericalFailure {}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(args) => cmd::run::main(args),
        Command::Compare(args) => cmd::compare::main(args),
        Command::Sweep(args) => cmd::sweep::main(args),
        Command::Report(args) => cmd::report::main(args),
        Command::Serve(args) => cmd::serve::main(args),
        Command::Ros2(args) => cmd::ros2::main(args),
        Command::Scenario => console::print(asgism_sim::scenario::PAPER_TOML),
    };
    // Every message is one line: user text in it (a path, a key, a value) is shown with
    // its control characters escaped and long numerals short.
    let show = asgism_sim::input::printable;
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            if e.downcast_ref::<console::StdoutClosed>().is_some() {
                // The reader of stdout went away (`| head`): not an error.
                ExitCode::SUCCESS
            } else if let Some(u) = e.downcast_ref::<UserError>() {
                eprintln!("error: {}", show(&u.0));
                ExitCode::from(2)
            } else if let Some(n) = e.downcast_ref::<NumericalFailure>() {
                eprintln!("error: {}", show(&n.0));
                ExitCode::from(3)
            } else {
                eprintln!("error: {}", show(&format!("{e:#}")));
                ExitCode::from(1)
            }
        }
    }
}
