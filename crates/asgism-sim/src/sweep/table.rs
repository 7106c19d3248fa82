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

/// Checks every cell of one `samples.csv` row of campaign `c`, as `--resume`, `sweep
/// merge` and the end of a sweep do before a row counts as done.
///
/// Each cell must parse as its column's type and be written in the form [`row`] writes
/// (the shortest round-trip form of a number, `true`/`false`, a status or path name):
/// a byte changed to garbage or NUL in any cell fails. Then every field that the row
/// determines on its own is re-derived and compared:
///
/// * `seed`, `uncertainty` and the sampled values are drawn again from the campaign
///   and the index (without the path check), and must be the same text;
/// * `path` is one of `exists`, `start_blocked`, `goal_blocked`, `enclosed`;
/// * `min_clearance` is the least of the per-obstacle clearances and
///   `min_clearance_random` (which is empty exactly when the sample has no random
///   circle); `collided` is `min_clearance < 0`, and `collisions > 0` exactly then;
/// * `reached` is `final_distance ≤` the goal tolerance without a failure;
///   `time_to_goal` is present only when reached; `failure_time` only with a failure;
/// * `success` is the campaign's verdict on `reached`, `collided` and the failure.
///
/// A metric changed to another well-formed value that keeps all of these relations
/// (say `max_abs_torque` 6.1 → 6.2) is not detected: only running the sample again
/// would show it, and `samples.csv` carries no checksum column (a new column would
/// change the file's format).
#[derive(Debug)]
pub struct RowCheck<'a> {
    c: &'a Campaign,
    /// The names of the sampled-value columns.
    names: Vec<String>,
    /// The last sample drawn again: index, values and uncertainty as written, number
    /// of random circles.
    last: Option<(u64, Vec<String>, String, usize)>,
}

/// A number written as [`row`] writes it: parses, and prints back to the same text.
fn num(cell: &str, col: &str) -> Result<f64, String> {
    match cell.parse::<f64>() {
        Ok(v) if v.to_string() == cell => Ok(v),
        _ => Err(format!(
            "{col} = `{}`: not a number as asgism writes it",
            escape(cell)
        )),
    }
}

fn opt_num(cell: &str, col: &str) -> Result<Option<f64>, String> {
    if cell.is_empty() {
        Ok(None)
    } else {
        num(cell, col).map(Some)
    }
}

fn whole(cell: &str, col: &str) -> Result<u64, String> {
    match cell.parse::<u64>() {
        Ok(v) if v.to_string() == cell => Ok(v),
        _ => Err(format!("{col} = `{}`: not a whole number", escape(cell))),
    }
}

fn boolean(cell: &str, col: &str) -> Result<bool, String> {
    match cell {
        "true" => Ok(true),
        "false" => Ok(false),
        _ => Err(format!("{col} = `{}`: not true or false", escape(cell))),
    }
}

/// A cell for a message: control characters and non-ASCII bytes escaped, at most 40
/// characters.
fn escape(cell: &str) -> String {
    let mut s: String = cell
        .chars()
        .take(40)
        .flat_map(char::escape_default)
        .collect();
    if cell.chars().count() > 40 {
        s.push('…');
    }
    s
}

impl<'a> RowCheck<'a> {
    /// A checker for the rows of campaign `c`.
    pub fn new(c: &'a Campaign) -> Self {
        RowCheck {
            c,
            names: c.value_columns(),
            last: None,
        }
    }

    /// Checks one line (without its newline); gives the parsed [`Row`] or what is wrong.
    pub fn check(&mut self, line: &str) -> Result<Row, String> {
        let c = self.c;
        let cells: Vec<&str> = line.split(',').collect();
        let k = c.base.scene.penalties.len();
        let nv = self.names.len();
        let n = 5 + nv + HEAD_METRICS.len() + 1 + k + 1 + TAIL_METRICS.len();
        if cells.len() != n {
            return Err(format!("has {} cells, expected {n}", cells.len()));
        }
        let index = whole(cells[0], "index")?;
        if index >= c.samples {
            return Err(format!(
                "index = {index}: the campaign has samples 0..{}",
                c.samples
            ));
        }
        let controller = cells[2];
        let Some(ctrl) = c.controller_index(controller) else {
            return Err(format!(
                "controller = `{}`: not one of the campaign's",
                escape(controller)
            ));
        };
        // Re-derive the sample's own columns.
        if self.last.as_ref().map(|l| l.0) != Some(index) {
            let s = c.draw_sample(index, false);
            let values = s.values.iter().map(|(_, v)| v.to_string()).collect();
            self.last = Some((index, values, s.uncertainty.to_string(), s.circles.len()));
        }
        let (_, values, uncertainty, circles) = self.last.as_ref().expect("drawn above");
        let seed = super::rng::sample_seed(c.seed, index).to_string();
        if cells[1] != seed {
            return Err(format!(
                "sample {index}: seed = `{}`, but this campaign's sample {index} has seed {seed}",
                escape(cells[1])
            ));
        }
        if cells[3] != uncertainty {
            return Err(format!(
                "sample {index}: uncertainty = `{}`, but the sample's is {uncertainty}",
                escape(cells[3])
            ));
        }
        if !["exists", "start_blocked", "goal_blocked", "enclosed"].contains(&cells[4]) {
            return Err(format!(
                "sample {index}: path = `{}`: not exists, start_blocked, goal_blocked or enclosed",
                escape(cells[4])
            ));
        }
        for (j, want) in values.iter().enumerate() {
            if cells[5 + j] != want {
                return Err(format!(
                    "sample {index}: {} = `{}`, but the sample's is {want}",
                    self.names[j],
                    escape(cells[5 + j])
                ));
            }
        }
        // The metrics: each parses, then the relations between them hold.
        let m = &cells[5 + nv..];
        let success = boolean(m[0], "success")?;
        let status = m[1];
        if status.is_empty() || !status.bytes().all(|b| b.is_ascii_lowercase() || b == b'_') {
            return Err(format!("status = `{}`: not a status name", escape(status)));
        }
        let failure_time = opt_num(m[2], "failure_time")?;
        let _duration = num(m[3], "duration")?;
        let final_distance = num(m[4], "final_distance")?;
        let reached = boolean(m[5], "reached")?;
        let time_to_goal = opt_num(m[6], "time_to_goal")?;
        let min_clearance = num(m[7], "min_clearance")?;
        let mut least = f64::INFINITY;
        for i in 0..k {
            if let Some(v) = opt_num(m[8 + i], &format!("min_clearance_{}", i + 1))? {
                least = least.min(v);
            }
        }
        let random = opt_num(m[8 + k], "min_clearance_random")?;
        let t = &m[9 + k..];
        let time_in_obstacles = num(t[0], "time_in_obstacles")?;
        let collided = boolean(t[1], "collided")?;
        let collisions = whole(t[2], "collisions")?;
        for (j, col) in TAIL_METRICS.iter().enumerate().skip(3) {
            if *col == "control_updates" {
                whole(t[j], col)?;
            } else {
                num(t[j], col)?;
            }
        }
        let bad = |what: &str| Err(format!("sample {index} ({controller}): {what}"));
        if random.is_some() != (*circles > 0) {
            return bad(&format!(
                "min_clearance_random = `{}`, but the sample has {circles} random circles",
                escape(m[8 + k])
            ));
        }
        if let Some(r) = random {
            least = least.min(r);
        }
        if !min_clearance.is_nan() && !least.is_nan() && least != min_clearance {
            return bad(&format!(
                "min_clearance = {min_clearance}, but the least per-obstacle clearance is {least}"
            ));
        }
        if collided != (min_clearance < 0.0) || collided != (collisions > 0) {
            return bad(&format!(
                "collided = {collided} does not agree with min_clearance = {min_clearance} and collisions = {collisions}"
            ));
        }
        if time_in_obstacles > 0.0 && !collided {
            return bad("time_in_obstacles > 0 without a collision");
        }
        let failed = failure_time.is_some() || !matches!(status, "completed" | "stopped");
        if failure_time.is_some() && matches!(status, "completed" | "stopped") {
            return bad(&format!("failure_time is set, but status = {status}"));
        }
        let tolerance = c.controllers[ctrl].scenario.scene.goal_tolerance;
        if reached != (final_distance <= tolerance && !failed) {
            return bad(&format!(
                "reached = {reached}, but final_distance = {final_distance} (goal tolerance {tolerance}) with status {status}"
            ));
        }
        if time_to_goal.is_some() && !reached {
            return bad("time_to_goal is set, but reached = false");
        }
        if success != c.success.judge(reached, collided, failed) {
            return bad(&format!(
                "success = {success} is not the campaign's verdict on reached = {reached}, collided = {collided}, status {status}"
            ));
        }
        Ok(Row {
            index,
            controller: controller.to_string(),
            line: line.to_string(),
        })
    }
}

/// What `--resume` keeps of an existing `samples.csv`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Resumed {
    /// The rows of the samples that are done: every controller's row present once and
    /// every row passing [`RowCheck`], in file order.
    pub rows: Vec<Row>,
    /// One message per line dropped (its sample runs again): `FILE:LINE: why`.
    pub dropped: Vec<String>,
    /// Whether the file ended in a line cut short (dropped, not in `dropped`).
    pub partial: bool,
}

/// Reads `samples.csv` text for `--resume`: the header must be this campaign's (an
/// error otherwise); every row is checked with [`RowCheck`] and by `belongs` (e.g. the
/// shard), and a sample with a bad, duplicated or missing row is dropped whole, with a
/// message per bad line, so that it runs again.
pub fn resume(
    text: &str,
    file: &str,
    c: &Campaign,
    belongs: impl Fn(u64) -> Result<(), String>,
) -> Result<Resumed, TableError> {
    let header = header(c);
    let (complete, partial) = match text.rfind('\n') {
        Some(k) => (&text[..=k], k + 1 < text.len()),
        None => ("", !text.is_empty()),
    };
    let mut lines = complete.lines();
    let want = header.join(",");
    match lines.next() {
        None => {
            return Err(TableError {
                file: file.into(),
                line: 1,
                message: "the header line is missing".into(),
            })
        }
        Some(head) if head != want => {
            return Err(TableError {
                file: file.into(),
                line: 1,
                message: format!(
                    "the header differs from this campaign's: found `{}`, expected `{want}`",
                    escape(head)
                ),
            })
        }
        Some(_) => {}
    }
    let mut check = RowCheck::new(c);
    let mut dropped = Vec::new();
    // Per sample: its rows, and whether one of them was bad.
    let mut per_sample: std::collections::BTreeMap<u64, (Vec<Row>, bool)> = Default::default();
    for (k, line) in lines.enumerate() {
        let lineno = k + 2;
        let r = check.check(line).and_then(|r| belongs(r.index).map(|()| r));
        match r {
            Ok(r) => per_sample.entry(r.index).or_default().0.push(r),
            Err(m) => {
                // The index of a bad row, if it can be read, marks its sample bad.
                if let Some(i) = line.split(',').next().and_then(|s| s.parse::<u64>().ok()) {
                    per_sample.entry(i).or_default().1 = true;
                }
                dropped.push(format!("{file}:{lineno}: {m}"));
            }
        }
    }
    let mut rows = Vec::new();
    let n = c.controllers.len();
    for (_, (rs, bad)) in per_sample {
        let names: std::collections::BTreeSet<&str> =
            rs.iter().map(|r| r.controller.as_str()).collect();
        // A sample cut short (some controller's row missing), with a row twice, or with
        // a bad row runs again.
        if !bad && names.len() == n && rs.len() == n {
            rows.extend(rs);
        }
    }
    Ok(Resumed {
        rows,
        dropped,
        partial,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A short campaign with random circles and sampled values, and its rows.
    fn short() -> (Campaign, Vec<String>) {
        let text = r#"
set = ["simulation.duration=0.2"]
controllers = ["asg-ism/look-ahead", "asg-ism/full-state"]
samples = 4
seed = 5
[plant]
m_c = { rel = 0.3 }
[obstacles]
count = { choice = [0, 2] }
radius = { uniform = [0.3, 0.6] }
"#;
        let c = Campaign::from_text(
            text,
            "t.toml",
            "t",
            super::super::BaseSource::Text(crate::scenario::PAPER_TOML, "paper"),
        )
        .unwrap();
        let mut rows = Vec::new();
        for i in 0..c.samples {
            let s = c.sample(i);
            for k in 0..c.controllers.len() {
                let r = c.run_sample(&s, k, false);
                rows.push(row(&c, &s, k, &r.summary).trim_end().to_string());
            }
        }
        (c, rows)
    }

    /// Replaces cell `col` of a row.
    fn with_cell(line: &str, col: usize, v: &str) -> String {
        let mut cells: Vec<&str> = line.split(',').collect();
        cells[col] = v;
        cells.join(",")
    }

    /// Every row as written passes; each kind of corruption of one cell fails, and
    /// names the column.
    #[test]
    fn row_check_accepts_written_rows_and_names_each_corrupted_cell() {
        let (c, rows) = short();
        let h = header(&c);
        let col = |n: &str| h.iter().position(|x| x == n).unwrap();
        let mut check = RowCheck::new(&c);
        for r in &rows {
            check.check(r).unwrap_or_else(|e| panic!("{r}: {e}"));
        }
        let r = &rows[2];
        let fd = with_cell(r, col("final_distance"), "");
        let fd_cell = r.split(',').nth(col("final_distance")).unwrap().to_string();
        let cases: Vec<(String, &str)> = vec![
            (
                with_cell(r, col("final_distance"), &format!("{fd_cell}\0")),
                "final_distance",
            ),
            (
                with_cell(r, col("max_abs_torque"), "garbage"),
                "max_abs_torque",
            ),
            (
                with_cell(r, col("max_abs_torque"), "6.10"),
                "max_abs_torque",
            ),
            (fd, "final_distance"),
            (
                with_cell(r, col("control_updates"), "1.5"),
                "control_updates",
            ),
            (with_cell(r, col("plant.m_c"), "16.5"), "plant.m_c"),
            (with_cell(r, col("uncertainty"), "0.01"), "uncertainty"),
            (with_cell(r, col("seed"), "12"), "seed"),
            (with_cell(r, col("path"), "maybe"), "path"),
            (with_cell(r, col("status"), "compl\x1beted"), "status"),
            (with_cell(r, col("controller"), "apf"), "controller"),
            (with_cell(r, col("index"), "99"), "index"),
            (with_cell(r, col("success"), "true"), "success"),
            (with_cell(r, col("collided"), "true"), "collided"),
            (with_cell(r, col("reached"), "true"), "reached"),
            (with_cell(r, col("min_clearance"), "-0.5"), "min_clearance"),
        ];
        for (bad, name) in cases {
            let e = RowCheck::new(&c).check(&bad).expect_err(&bad);
            assert!(e.contains(name), "{bad}: `{e}` does not name {name}");
        }
    }

    /// `resume` keeps the samples whose rows all pass, drops a sample with a bad row
    /// whole (with one message naming file and line), and a sample missing a row.
    #[test]
    fn resume_drops_a_sample_with_a_bad_row_and_keeps_the_rest() {
        let (c, rows) = short();
        let h = header_line(&c);
        let fd = header(&c)
            .iter()
            .position(|x| x == "final_distance")
            .unwrap();
        let mut lines = rows.clone();
        lines[3] = with_cell(&lines[3], fd, "x\0y");
        lines.remove(4); // sample 2 loses a row
        let text = h + &lines.join("\n") + "\n";
        let r = resume(&text, "s.csv", &c, |_| Ok(())).unwrap();
        let kept: Vec<u64> = r.rows.iter().map(|r| r.index).collect();
        assert_eq!(kept, vec![0, 0, 3, 3]);
        assert_eq!(r.dropped.len(), 1, "{:?}", r.dropped);
        assert!(
            r.dropped[0].starts_with("s.csv:5: final_distance"),
            "{:?}",
            r.dropped
        );
        assert!(!r.partial);
    }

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
