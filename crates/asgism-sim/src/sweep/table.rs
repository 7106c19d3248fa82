//! `samples.csv`: one row per (sample, controller).
//!
//! Columns: `index, seed, controller, uncertainty, path` (`exists`, `start_blocked`,
//! `goal_blocked` or `enclosed`: whether a collision-free path of the footprint disc
//! joins start and goal, see [`super::sample::Sample::path`]), the sampled values (named by their
//! campaign field, e.g. `plant.m_c`), `success`, then the metrics of `summary.json`
//! (see [`crate::metrics::Summary`]): `status, failure_time, duration, final_distance,
//! reached, time_to_goal, min_clearance, min_clearance_1 … min_clearance_K` (the base
//! scenario's obstacles, in order), `min_clearance_random` (the campaign's random
//! circles; empty when a sample has none), `time_in_obstacles, collided, collisions, max_abs_torque,
//! control_effort, chattering, final_cost, max_norm_s, final_norm_s, control_updates`.
//! The wall-clock `mean_update_ns` is left out: every cell is deterministic.
//!
//! Numbers are written with Rust's shortest round-trip formatting (`NaN`, `inf` for
//! non-finite values), absent values as empty cells, so parsing a cell gives back the
//! exact `f64`. No cell contains a comma or a quote.

use super::campaign::Campaign;
use super::sample::Sample;
use crate::metrics::Summary;
use std::fmt::Write as _;

/// The metric columns after the sampled values, before the per-obstacle clearances.
const HEAD_METRICS: [&str; 7] = [
    "success",
    "status",
    "failure_time",
    "duration",
    "final_distance",
    "reached",
    "time_to_goal",
];

/// The metric columns after the per-obstacle clearances.
const TAIL_METRICS: [&str; 10] = [
    "time_in_obstacles",
    "collided",
    "collisions",
    "max_abs_torque",
    "control_effort",
    "chattering",
    "final_cost",
    "max_norm_s",
    "final_norm_s",
    "control_updates",
];

/// The header of `samples.csv` for a campaign.
pub fn header(c: &Campaign) -> Vec<String> {
    let mut h: Vec<String> = ["index", "seed", "controller", "uncertainty", "path"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    h.extend(c.value_columns());
    h.extend(HEAD_METRICS.iter().map(|s| s.to_string()));
    h.push("min_clearance".into());
    for k in 1..=c.base.scene.penalties.len() {
        h.push(format!("min_clearance_{k}"));
    }
    h.push("min_clearance_random".into());
    h.extend(TAIL_METRICS.iter().map(|s| s.to_string()));
    h
}

/// The header line (with its newline).
pub fn header_line(c: &Campaign) -> String {
    header(c).join(",") + "\n"
}

fn opt(v: Option<f64>) -> String {
    v.map(|x| x.to_string()).unwrap_or_default()
}

/// The row of one (sample, controller) run, with its newline.
pub fn row(c: &Campaign, sample: &Sample, controller: usize, s: &Summary) -> String {
    let mut line = String::with_capacity(512);
    let _ = write!(
        line,
        "{},{},{},{},{}",
        sample.index,
        sample.seed,
        c.controllers[controller].name,
        sample.uncertainty,
        sample.path.name()
    );
    for (_, v) in &sample.values {
        let _ = write!(line, ",{v}");
    }
    let failed = s.failure_time.is_some() || !matches!(s.status.as_str(), "completed" | "stopped");
    let success = c.success.judge(s.reached, s.collided, failed);
    let _ = write!(
        line,
        ",{success},{},{},{},{},{},{},{}",
        s.status,
        opt(s.failure_time),
        s.duration,
        s.final_distance,
        s.reached,
        opt(s.time_to_goal),
        s.min_clearance
    );
    let k = c.base.scene.penalties.len();
    for i in 0..k {
        let _ = write!(
            line,
            ",{}",
            opt(s.min_clearance_per_obstacle.get(i).copied())
        );
    }
    let random = s
        .min_clearance_per_obstacle
        .iter()
        .skip(k)
        .copied()
        .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.min(v))));
    let _ = write!(
        line,
        ",{},{},{},{},{},{},{},{},{},{},{}",
        opt(random),
        s.time_in_obstacles,
        s.collided,
        s.collisions,
        s.max_abs_torque,
        s.control_effort,
        s.chattering,
        s.final_cost,
        s.max_norm_s,
        s.final_norm_s,
        s.control_updates
    );
    line.push('\n');
    line
}

/// A parsed `samples.csv`: its header and rows of cells.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    /// Column names.
    pub header: Vec<String>,
    /// Rows, each with `header.len()` cells.
    pub rows: Vec<Row>,
}

/// One parsed row.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Sample index.
    pub index: u64,
    /// Controller name.
    pub controller: String,
    /// The line as written, without its newline.
    pub line: String,
}

/// Why `samples.csv` could not be read.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{file}:{line}: {message}")]
pub struct TableError {
    /// File name.
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

/// Parses `samples.csv` text against the expected header. A last line without its
/// newline (a row cut short when a sweep was killed) is dropped and reported in the
/// second value; any other malformed line is an error.
pub fn parse(
    text: &str,
    file: &str,
    expected_header: &[String],
) -> Result<(Table, bool), TableError> {
    let err = |line: usize, message: String| TableError {
        file: file.into(),
        line,
        message,
    };
    let (complete, partial) = match text.rfind('\n') {
        Some(k) => (&text[..=k], k + 1 < text.len()),
        None => ("", !text.is_empty()),
    };
    let mut lines = complete.lines();
    let head = lines
        .next()
        .ok_or_else(|| err(1, "the header line is missing".into()))?;
    let want = expected_header.join(",");
    if head != want {
        return Err(err(
            1,
            format!("the header differs from this campaign's: found `{head}`, expected `{want}`"),
        ));
    }
    let n = expected_header.len();
    let ctrl_col = 2;
    let mut rows = Vec::new();
    for (k, line) in lines.enumerate() {
        let cells: Vec<&str> = line.split(',').collect();
        if cells.len() != n {
            return Err(err(
                k + 2,
                format!("has {} cells, expected {n}", cells.len()),
            ));
        }
        let index = cells[0]
            .parse::<u64>()
            .map_err(|_| err(k + 2, format!("index `{}` is not a whole number", cells[0])))?;
        rows.push(Row {
            index,
            controller: cells[ctrl_col].to_string(),
            line: line.to_string(),
        });
    }
    Ok((
        Table {
            header: expected_header.to_vec(),
            rows,
        },
        partial,
    ))
}

impl Table {
    /// Position of a column.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// Sorts by (index, controller position in the campaign).
    pub fn sort(&mut self, c: &Campaign) {
        let pos = |n: &str| c.controller_index(n).unwrap_or(usize::MAX);
        self.rows.sort_by_key(|r| (r.index, pos(&r.controller)));
    }

    /// The whole file: header and rows, each line ending in a newline.
    pub fn to_text(&self) -> String {
        let mut s = self.header.join(",");
        s.push('\n');
        for r in &self.rows {
            s.push_str(&r.line);
            s.push('\n');
        }
        s
    }
}

/// A parsed cell: a number, or `None` for an empty cell; `true`/`false` give 1/0.
pub fn cell_value(cell: &str) -> Option<f64> {
    match cell {
        "" => None,
        "true" => Some(1.0),
        "false" => Some(0.0),
        s => s.parse().ok(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every field of `summary.json` has its column (the per-obstacle vector as
    /// `min_clearance_k` and `min_clearance_random`), except the wall-clock
    /// `mean_update_ns`. A metric added to `Summary` fails here until it gets one.
    #[test]
    fn every_summary_metric_has_a_column() {
        let c = Campaign::from_text(
            "",
            "t.toml",
            "t",
            super::super::BaseSource::Text(crate::scenario::PAPER_TOML, "paper"),
        )
        .unwrap();
        let h = header(&c);
        let s = crate::scenario::paper();
        let r = crate::run(
            &s,
            crate::RunOptions {
                record: false,
                ..crate::RunOptions::default()
            },
        );
        let v = serde_json::to_value(&r.summary).unwrap();
        for k in v.as_object().unwrap().keys() {
            match k.as_str() {
                "mean_update_ns" => assert!(!h.contains(k)),
                "min_clearance_per_obstacle" => assert!(h.contains(&"min_clearance_1".to_string())),
                _ => assert!(
                    h.contains(k),
                    "summary field `{k}` has no samples.csv column"
                ),
            }
        }
    }
}
