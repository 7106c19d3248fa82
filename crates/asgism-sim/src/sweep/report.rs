//! The campaign summary (`summary.json`, `summary.md`), computed from the rows of
//! `samples.csv` alone, so a merged set of shards gives the same summary as one process.

use super::campaign::Campaign;
use super::table::{cell_value, Table};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// The metrics whose quantiles are reported: column, unit, description.
pub const QUANTILE_METRICS: [(&str, &str, &str); 10] = [
    ("final_distance", "m", "distance to the goal at the end"),
    (
        "time_to_goal",
        "s",
        "time from which the goal tolerance was kept (reached runs only)",
    ),
    (
        "min_clearance",
        "m",
        "least signed clearance to an obstacle (< 0: inside)",
    ),
    ("time_in_obstacles", "s", "time spent inside obstacles"),
    ("max_abs_torque", "N m", "peak |τ_i|"),
    ("control_effort", "N² m² s", "∫‖τ‖² dt"),
    ("chattering", "N m/s", "total variation of τ per second"),
    ("final_cost", "", "cost F(δ) at the last update"),
    ("max_norm_s", "", "sup ‖s_t‖"),
    ("final_norm_s", "", "‖s_t‖ at the end"),
];

/// Quantiles of one metric over one controller's runs (finite values only).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Quantiles {
    /// Metric column.
    pub metric: String,
    /// Unit.
    pub unit: String,
    /// Number of finite values.
    pub n: usize,
    /// 5th percentile (linear interpolation between order statistics).
    pub p5: Option<f64>,
    /// Median.
    pub p50: Option<f64>,
    /// 95th percentile.
    pub p95: Option<f64>,
    /// Largest value.
    pub max: Option<f64>,
}

/// Success rate in one bin of the uncertainty level.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Bin {
    /// Lower edge (dimensionless relative deviation).
    pub lo: f64,
    /// Upper edge.
    pub hi: f64,
    /// Runs in the bin.
    pub runs: usize,
    /// Successful runs.
    pub successes: usize,
    /// `successes / runs` (absent for an empty bin).
    pub success_rate: Option<f64>,
    /// Runs that never entered an obstacle.
    pub collision_free: usize,
    /// `collision_free / runs` (absent for an empty bin).
    pub collision_free_rate: Option<f64>,
}

/// One controller's results.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ControllerReport {
    /// Controller name.
    pub controller: String,
    /// Runs (samples) of this controller.
    pub runs: usize,
    /// Successful runs.
    pub successes: usize,
    /// `successes / runs`.
    pub success_rate: f64,
    /// Runs that ended within the goal tolerance.
    pub reached: usize,
    /// Runs whose footprint entered an obstacle.
    pub collided: usize,
    /// Runs that ended in a numerical failure.
    pub numerical_failures: usize,
    /// Runs per end status.
    pub statuses: BTreeMap<String, usize>,
    /// Quantiles of each metric.
    pub metrics: Vec<Quantiles>,
    /// Success rate against the uncertainty level.
    pub by_uncertainty: Vec<Bin>,
    /// Indices of the samples that did not succeed, ascending.
    pub failures: Vec<u64>,
    /// Runs on samples where a collision-free path of the footprint disc exists
    /// (`path = exists` in `samples.csv`).
    pub runs_with_path: usize,
    /// Successful runs among those.
    pub successes_with_path: usize,
    /// `successes_with_path / runs_with_path` (absent when no sample has a path).
    pub success_rate_with_path: Option<f64>,
    /// Runs that collided among those.
    pub collided_with_path: usize,
}

/// The contents of `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CampaignReport {
    /// Campaign name.
    pub campaign: String,
    /// Base scenario as named in the campaign.
    pub scenario: String,
    /// Number of samples of the campaign.
    pub samples: u64,
    /// Campaign seed.
    pub seed: u64,
    /// `K/N` when this covers one shard only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shard: Option<String>,
    /// Samples covered by these rows.
    pub samples_done: usize,
    /// The success criterion.
    pub success: String,
    /// What the uncertainty level is.
    pub uncertainty: String,
    /// Samples on which no collision-free path of the footprint disc exists, by
    /// reason (`start_blocked`, `goal_blocked`, `enclosed`): their indices, ascending.
    /// They are counted apart: a controller cannot be asked to reach their goal.
    pub without_path: BTreeMap<String, Vec<u64>>,
    /// Per controller, in campaign order.
    pub controllers: Vec<ControllerReport>,
}

/// Quantile `p ∈ [0, 1]` of sorted values (linear interpolation, "type 7").
pub fn quantile(sorted: &[f64], p: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let h = (sorted.len() - 1) as f64 * p;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    Some(sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo]))
}

/// Computes the report of `table` (rows of `campaign`), for `shard` if given.
pub fn report(c: &Campaign, table: &Table, shard: Option<(u64, u64)>) -> CampaignReport {
    let col = |n: &str| {
        table
            .column(n)
            .expect("samples.csv has every metric column")
    };
    let (c_success, c_status, c_reached, c_collided, c_unc, c_path) = (
        col("success"),
        col("status"),
        col("reached"),
        col("collided"),
        col("uncertainty"),
        col("path"),
    );
    let mut without_path: BTreeMap<String, std::collections::BTreeSet<u64>> = BTreeMap::new();
    let bins = c.bins;
    let bound = c.uncertainty_bound;
    let mut samples_done = std::collections::BTreeSet::new();
    let mut controllers = Vec::new();
    for entry in &c.controllers {
        let rows: Vec<Vec<&str>> = table
            .rows
            .iter()
            .filter(|r| r.controller == entry.name)
            .map(|r| r.line.split(',').collect())
            .collect();
        let index_of = |cells: &Vec<&str>| cells[0].parse::<u64>().unwrap_or(u64::MAX);
        samples_done.extend(rows.iter().map(index_of));
        let runs = rows.len();
        let count = |k: usize| rows.iter().filter(|r| r[k] == "true").count();
        let successes = count(c_success);
        let mut statuses = BTreeMap::new();
        for r in &rows {
            *statuses.entry(r[c_status].to_string()).or_insert(0) += 1;
        }
        let numerical_failures = rows
            .iter()
            .filter(|r| !matches!(r[c_status], "completed" | "stopped"))
            .count();
        let metrics = QUANTILE_METRICS
            .iter()
            .map(|(m, unit, _)| {
                let k = col(m);
                let mut v: Vec<f64> = rows
                    .iter()
                    .filter_map(|r| cell_value(r[k]))
                    .filter(|x| x.is_finite())
                    .collect();
                v.sort_by(f64::total_cmp);
                Quantiles {
                    metric: m.to_string(),
                    unit: unit.to_string(),
                    n: v.len(),
                    p5: quantile(&v, 0.05),
                    p50: quantile(&v, 0.5),
                    p95: quantile(&v, 0.95),
                    max: v.last().copied(),
                }
            })
            .collect();
        let nb = if bound > 0.0 { bins } else { 1 };
        let width = if bound > 0.0 { bound / nb as f64 } else { 0.0 };
        let mut by_uncertainty: Vec<Bin> = (0..nb)
            .map(|b| Bin {
                lo: b as f64 * width,
                hi: if b + 1 == nb {
                    bound
                } else {
                    (b + 1) as f64 * width
                },
                runs: 0,
                successes: 0,
                success_rate: None,
                collision_free: 0,
                collision_free_rate: None,
            })
            .collect();
        for r in &rows {
            let u = cell_value(r[c_unc]).unwrap_or(0.0);
            let b = if width > 0.0 {
                ((u / width).floor().max(0.0) as usize).min(nb - 1)
            } else {
                0
            };
            by_uncertainty[b].runs += 1;
            if r[c_success] == "true" {
                by_uncertainty[b].successes += 1;
            }
            if r[c_collided] == "false" {
                by_uncertainty[b].collision_free += 1;
            }
        }
        for b in &mut by_uncertainty {
            b.success_rate = (b.runs > 0).then(|| b.successes as f64 / b.runs as f64);
            b.collision_free_rate = (b.runs > 0).then(|| b.collision_free as f64 / b.runs as f64);
        }
        let mut failures: Vec<u64> = rows
            .iter()
            .filter(|r| r[c_success] != "true")
            .map(index_of)
            .collect();
        failures.sort_unstable();
        let with_path: Vec<&Vec<&str>> = rows.iter().filter(|r| r[c_path] == "exists").collect();
        for r in rows.iter().filter(|r| r[c_path] != "exists") {
            without_path
                .entry(r[c_path].to_string())
                .or_default()
                .insert(index_of(r));
        }
        let runs_with_path = with_path.len();
        let successes_with_path = with_path.iter().filter(|r| r[c_success] == "true").count();
        controllers.push(ControllerReport {
            controller: entry.name.clone(),
            runs,
            successes,
            success_rate: if runs > 0 {
                successes as f64 / runs as f64
            } else {
                0.0
            },
            reached: count(c_reached),
            collided: count(c_collided),
            numerical_failures,
            statuses,
            metrics,
            by_uncertainty,
            failures,
            runs_with_path,
            successes_with_path,
            success_rate_with_path: (runs_with_path > 0)
                .then(|| successes_with_path as f64 / runs_with_path as f64),
            collided_with_path: with_path.iter().filter(|r| r[c_collided] == "true").count(),
        });
    }
    CampaignReport {
        campaign: c.name.clone(),
        scenario: c.scenario_ref.clone(),
        samples: c.samples,
        seed: c.seed,
        shard: shard.filter(|(_, n)| *n > 1).map(|(k, n)| format!("{k}/{n}")),
        samples_done: samples_done.len(),
        success: format!("{}: {}", c.success.name(), c.success.describe()),
        uncertainty: "largest relative deviation |p/p0 - 1| of a plant parameter p from the controller's nominal p0".into(),
        without_path: without_path
            .into_iter()
            .map(|(k, v)| (k, v.into_iter().collect()))
            .collect(),
        controllers,
    }
}

/// Indices as compact ranges: `0-3, 5, 7-9`.
pub fn ranges(v: &[u64]) -> String {
    let mut out = String::new();
    let mut i = 0;
    while i < v.len() {
        let mut j = i;
        while j + 1 < v.len() && v[j + 1] == v[j] + 1 {
            j += 1;
        }
        if !out.is_empty() {
            out.push_str(", ");
        }
        if j == i {
            let _ = write!(out, "{}", v[i]);
        } else {
            let _ = write!(out, "{}-{}", v[i], v[j]);
        }
        i = j + 1;
    }
    out
}

/// A number for tables: four significant digits, scientific outside `[10⁻³, 10⁵)`.
pub fn fmt_num(v: Option<f64>) -> String {
    let Some(v) = v else { return "–".into() };
    if v == 0.0 {
        return "0".into();
    }
    if !v.is_finite() {
        return v.to_string();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        return format!("{v:.3e}");
    }
    let digits = (3 - a.log10().floor() as i32).max(0) as usize;
    format!("{v:.digits$}")
}

fn pct(x: f64) -> String {
    format!("{:.1} %", 100.0 * x)
}

/// The per-controller table of `summary.md` (runs, success, reached, collided,
/// numerical failures, success and collisions where a path exists) and the list of
/// samples without a path.
pub fn markdown_controllers(r: &CampaignReport) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| controller | runs | success | reached | collided | numerical failures | success where a path exists | collided where a path exists |"
    );
    let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|---:|");
    for c in &r.controllers {
        let with_path = match c.success_rate_with_path {
            Some(rate) => format!(
                "{} of {} ({})",
                c.successes_with_path,
                c.runs_with_path,
                pct(rate)
            ),
            None => "–".into(),
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} ({}) | {} | {} | {} | {with_path} | {} |",
            c.controller,
            c.runs,
            c.successes,
            pct(c.success_rate),
            c.reached,
            c.collided,
            c.numerical_failures,
            c.collided_with_path
        );
    }
    s.push('\n');
    if r.without_path.is_empty() {
        let _ = writeln!(
            s,
            "A collision-free path of the footprint disc joins start and goal on every sample (flood fill on a {} m grid, independent of the controllers).\n",
            super::sample::PATH_CHECK_RESOLUTION
        );
    } else {
        let _ = writeln!(
            s,
            "Samples with no collision-free path of the footprint disc (flood fill on a {} m grid, independent of the controllers), counted apart:\n",
            super::sample::PATH_CHECK_RESOLUTION
        );
        for (why, v) in &r.without_path {
            let _ = writeln!(s, "- {why} ({}): {}", v.len(), ranges(v));
        }
        s.push('\n');
    }
    s
}

/// `summary.md`: the tables of the report.
pub fn markdown(r: &CampaignReport) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Campaign `{}`\n", r.campaign);
    let shard = r
        .shard
        .as_ref()
        .map(|k| format!(" — shard {k} only"))
        .unwrap_or_default();
    let _ = writeln!(
        s,
        "Base scenario `{}`, {} samples (seed {}), {} done{shard}. Success: {}.\n",
        r.scenario, r.samples, r.seed, r.samples_done, r.success
    );
    s.push_str(&markdown_controllers(r));
    let _ = writeln!(
        s,
        "Quantiles over the runs (finite values; `n` = how many):\n"
    );
    let _ = write!(s, "| metric | unit |");
    for c in &r.controllers {
        let _ = write!(s, " {} p5 / p50 / p95 / max (n) |", c.controller);
    }
    s.push('\n');
    let _ = write!(s, "|---|---|");
    for _ in &r.controllers {
        s.push_str("---|");
    }
    s.push('\n');
    for (k, (m, unit, _)) in QUANTILE_METRICS.iter().enumerate() {
        let _ = write!(s, "| {m} | {unit} |");
        for c in &r.controllers {
            let q = &c.metrics[k];
            let _ = write!(
                s,
                " {} / {} / {} / {} ({}) |",
                fmt_num(q.p5),
                fmt_num(q.p50),
                fmt_num(q.p95),
                fmt_num(q.max),
                q.n
            );
        }
        s.push('\n');
    }
    s.push('\n');
    let _ = writeln!(
        s,
        "Success rate (and collision-free rate) against the uncertainty level ({}):\n",
        r.uncertainty
    );
    let _ = write!(s, "| level |");
    for c in &r.controllers {
        let _ = write!(s, " {} |", c.controller);
    }
    s.push('\n');
    let _ = write!(s, "|---|");
    for _ in &r.controllers {
        s.push_str("---:|");
    }
    s.push('\n');
    if let Some(first) = r.controllers.first() {
        for (b, bin) in first.by_uncertainty.iter().enumerate() {
            let _ = write!(s, "| {:.1}–{:.1} % |", 100.0 * bin.lo, 100.0 * bin.hi);
            for c in &r.controllers {
                let x = &c.by_uncertainty[b];
                match (x.success_rate, x.collision_free_rate) {
                    (Some(rate), Some(free)) => {
                        let _ = write!(
                            s,
                            " {} of {} ({}; collision-free {}) |",
                            x.successes,
                            x.runs,
                            pct(rate),
                            pct(free)
                        );
                    }
                    _ => s.push_str(" – |"),
                }
            }
            s.push('\n');
        }
    }
    s.push('\n');
    let _ = writeln!(s, "Samples that did not succeed, by index:\n");
    for c in &r.controllers {
        let list = if c.failures.is_empty() {
            "none".to_string()
        } else {
            ranges(&c.failures)
        };
        let _ = writeln!(s, "- {} ({}): {list}", c.controller, c.failures.len());
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(quantile(&v, 0.5), Some(3.0));
        assert_eq!(quantile(&v, 0.05), Some(1.2));
        assert_eq!(quantile(&v, 1.0), Some(5.0));
        assert_eq!(quantile(&[], 0.5), None);
        assert_eq!(quantile(&[7.0], 0.95), Some(7.0));
    }

    #[test]
    fn ranges_compact_runs() {
        assert_eq!(ranges(&[0, 1, 2, 3, 5, 7, 8, 9]), "0-3, 5, 7-9");
        assert_eq!(ranges(&[4]), "4");
        assert_eq!(ranges(&[]), "");
    }

    #[test]
    fn numbers_have_four_significant_digits() {
        assert_eq!(fmt_num(Some(24.0712)), "24.07");
        assert_eq!(fmt_num(Some(0.005891)), "0.005891");
        assert_eq!(fmt_num(Some(-1.7751)), "-1.775");
        assert_eq!(fmt_num(Some(123456.0)), "1.235e5");
        assert_eq!(fmt_num(None), "–");
    }
}
