//! Argument handling shared by subcommands.

use crate::UserError;
use asgism_sim::input::split_key_value;
use asgism_sim::scenario::{self, Scenario};
use std::path::Path;

/// Splits `KEY=VALUE` overrides.
pub fn parse_sets(sets: &[String]) -> Result<Vec<(String, String)>, UserError> {
    sets.iter()
        .map(|s| {
            split_key_value(s).ok_or_else(|| {
                UserError(format!(
                    "--set {s}: expected KEY=VALUE, e.g. --set controller.rho0=2"
                ))
            })
        })
        .collect()
}

/// Loads a scenario file (or the built-in paper scenario) with overrides.
pub fn load_scenario(path: Option<&Path>, sets: &[String]) -> Result<Scenario, UserError> {
    let sets = parse_sets(sets)?;
    let r = match path {
        Some(p) => scenario::load(p, &sets),
        None => scenario::from_str(scenario::PAPER_TOML, "built-in paper scenario", &sets),
    };
    let sc = r.map_err(|e| UserError(e.to_string()))?;
    let name = path
        .map(|p| p.display().to_string())
        .unwrap_or_else(|| "built-in paper scenario".into());
    for w in sc.warnings() {
        eprintln!(
            "warning: {}",
            asgism_sim::input::printable(&format!("{name}: {w}"))
        );
    }
    Ok(sc)
}

/// A progress bar on a terminal (hidden otherwise).
pub fn progress_bar(len: u64, what: &str) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(len);
    pb.set_style(
        indicatif::ProgressStyle::with_template("{msg:>12} [{bar:40}] {pos}/{len} {unit} ({eta})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    pb.set_message(what.to_string());
    pb
}
