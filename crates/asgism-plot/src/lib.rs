//! # asgism-plot
//!
//! Figures of asgism runs, each written as an SVG and a PNG (1000 × 750 px):
//!
//! * [`paper_figures`] — the seed paper's Figures 2–6 (section 8.2): trajectory,
//!   control input, Lyapunov function, sliding variables and cost;
//! * [`overlay_paths`], [`overlay_torques`] — several runs on one figure;
//! * [`line_chart`], [`histogram`] — generic charts for reports.
//!
//! Every chart is drawn once, generically over the plotters backend, and rendered to
//! both formats. Files are written under a temporary name in the target directory
//! and renamed into place ([`atomic`], the one atomic writer of asgism, also used by
//! the CLI), so a reader never sees a half-written figure. Text uses
//! the embedded DejaVu Sans font (no system fonts are needed).
//!
//! Long recordings are thinned before drawing (at most about 4000 points per series;
//! time series keep each bucket's minimum and maximum so spikes stay visible).
//! Non-finite values are skipped (they break a line), and empty inputs give figures
//! that say "no data" instead of failing.

use std::path::{Path, PathBuf};

use asgism_sim::{Recording, Scene};

pub mod atomic;
mod charts;
mod data;
pub mod layers;
mod render;
pub mod replay;

pub use render::PAUSE_VAR;

use charts::{color, Histogram, Line, LineChart, SceneFigure, Stacked};
use data::Thin;
use render::write_figure;

/// Why a figure could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlotError {
    /// Creating the directory, or writing or renaming a file, failed (also: an
    /// invalid file stem).
    #[error("I/O error while writing a figure: {0}")]
    Io(#[from] std::io::Error),
    /// Drawing or encoding failed (the message of the plotting backend).
    #[error("drawing failed: {0}")]
    Draw(String),
}

/// File stems of the figures written by [`paper_figures`], in order.
pub const PAPER_FIGURE_STEMS: [&str; 5] = [
    "fig2_trajectory",
    "fig3_control",
    "fig4_lyapunov",
    "fig5_sliding",
    "fig6_cost",
];

/// `"{title} — {what}"`, or `what` alone when `title` is empty.
fn titled(title: &str, what: &str) -> String {
    if title.trim().is_empty() {
        what.to_string()
    } else {
        format!("{title} — {what}")
    }
}

/// Whether the output point ever differs from the axle midpoint.
fn output_differs(rec: &Recording) -> bool {
    rec.samples.iter().any(|s| {
        let d = (s.output_point[0] - s.q[0]).hypot(s.output_point[1] - s.q[1]);
        d.is_finite() && d > 1e-9 * (1.0 + s.q[0].abs().max(s.q[1].abs()))
    })
}

/// The axle-midpoint path of `rec`.
fn axle_path(rec: &Recording) -> impl Iterator<Item = (f64, f64)> + '_ {
    rec.samples.iter().map(|s| (s.q[0], s.q[1]))
}

/// Writes the paper's Figures 2–6, each as `DIR/<stem>.svg` and `DIR/<stem>.png`
/// (1000 × 750 px), creating `dir` if needed:
///
/// * `fig2_trajectory` — obstacle forbidden areas (`(p − c)ᵀA(p − c) ≤ 1 − χ`,
///   `‖p − c‖ ≤ r√(1 − χ)`, polygons) filled lightly, the start marker with its heading,
///   the goal with its tolerance circle, the path of the axle midpoint and, if it
///   differs, the output point's path (dashed, thin); equal aspect ratio;
/// * `fig3_control` — `τ_R`, `τ_L` (N m) against time;
/// * `fig4_lyapunov` — `V = ½‖s‖²` against time, on a log axis when the values are
///   non-negative and the positive ones span more than three decades (zeros are
///   clamped to the smallest positive value, at most 12 decades below the largest);
/// * `fig5_sliding` — each `s_i` against time, legend `s_1 … s_n`; with
///   `n_sliding == 0` a figure saying "no sliding variable";
/// * `fig6_cost` — `F(δ_t)` against time.
///
/// `title` (typically the scenario name) prefixes every figure title. Returns the
/// paths written (SVG then PNG per figure, in the order above; see
/// [`PAPER_FIGURE_STEMS`]).
pub fn paper_figures(
    rec: &Recording,
    scene: &Scene,
    title: &str,
    dir: &Path,
) -> Result<Vec<PathBuf>, PlotError> {
    let mut written = Vec::with_capacity(10);
    let [f2, f3, f4, f5, f6] = PAPER_FIGURE_STEMS;

    // Fig. 2: trajectory.
    let mut paths = vec![Line::new(
        "axle midpoint path",
        axle_path(rec),
        Thin::Stride,
        color(0),
    )];
    if output_differs(rec) {
        let mut out = Line::new(
            "output point path",
            rec.samples
                .iter()
                .map(|s| (s.output_point[0], s.output_point[1])),
            Thin::Stride,
            color(1),
        );
        out.width = 1;
        out.dashed = true;
        paths.push(out);
    }
    let fig = SceneFigure {
        title: titled(title, "2D trajectory (Fig. 2)"),
        scene,
        paths,
    };
    written.extend(write_figure(&fig, dir, f2)?);

    // Fig. 3: control input.
    let mut fig = LineChart::new(
        titled(title, "control input τ_t (Fig. 3)"),
        "t (s)",
        "torque (N m)",
    );
    fig.zero_line = true;
    for (i, name) in ["τ_R (right wheel)", "τ_L (left wheel)"]
        .into_iter()
        .enumerate()
    {
        fig.lines.push(Line::new(
            name,
            rec.samples.iter().map(|s| (s.t, s.tau[i])),
            Thin::MinMax,
            color(i),
        ));
    }
    written.extend(write_figure(&fig, dir, f3)?);

    // Fig. 4: Lyapunov function.
    let values: Vec<f64> = rec.samples.iter().map(|s| s.lyapunov).collect();
    let mut fig = LineChart::new(
        titled(title, "Lyapunov function V = ½‖s‖² (Fig. 4)"),
        "t (s)",
        "V = ½‖s‖² (units of s, squared)",
    );
    fig.log_y = data::wants_log(&values);
    fig.lines.push(Line::new(
        "V",
        rec.samples.iter().map(|s| (s.t, s.lyapunov)),
        Thin::MinMax,
        color(0),
    ));
    written.extend(write_figure(&fig, dir, f4)?);

    // Fig. 5: sliding variables.
    let n = rec.n_sliding.min(asgism_sim::Sample::default().s.len());
    let mut fig = LineChart::new(
        titled(title, "sliding variables s_t (Fig. 5)"),
        "t (s)",
        "s_i (m/s for positions, rad/s for angles)",
    );
    fig.zero_line = true;
    for i in 0..n {
        fig.lines.push(Line::new(
            format!("s_{}", i + 1),
            rec.samples.iter().map(|s| (s.t, s.s[i])),
            Thin::MinMax,
            color(i),
        ));
    }
    if n == 0 {
        fig.empty_note = Some("no sliding variable (n = 0)".to_string());
    }
    written.extend(write_figure(&fig, dir, f5)?);

    // Fig. 6: cost.
    let mut fig = LineChart::new(
        titled(title, "cost function F(δ_t) (Fig. 6)"),
        "t (s)",
        "F(δ_t) (m, plus penalty terms)",
    );
    fig.lines.push(Line::new(
        "F(δ_t)",
        rec.samples.iter().map(|s| (s.t, s.cost)),
        Thin::MinMax,
        color(0),
    ));
    written.extend(write_figure(&fig, dir, f6)?);

    Ok(written)
}

/// Overlay of several runs' axle-midpoint paths on one scene (obstacles, start, goal
/// as in `fig2_trajectory`; legend = the labels), written as `DIR/<stem>.svg` and
/// `DIR/<stem>.png`. Returns the paths written.
pub fn overlay_paths(
    runs: &[(&str, &Recording)],
    scene: &Scene,
    title: &str,
    dir: &Path,
    stem: &str,
) -> Result<Vec<PathBuf>, PlotError> {
    let paths = runs
        .iter()
        .enumerate()
        .map(|(i, (label, rec))| Line::new(*label, axle_path(rec), Thin::Stride, color(i)))
        .collect();
    let fig = SceneFigure {
        title: title.to_string(),
        scene,
        paths,
    };
    write_figure(&fig, dir, stem)
}

/// Overlay of several runs' torques against time: `τ_R` and `τ_L` in two stacked
/// panels, one line per run (legend = the labels), written as `DIR/<stem>.svg` and
/// `DIR/<stem>.png`. Returns the paths written.
pub fn overlay_torques(
    runs: &[(&str, &Recording)],
    title: &str,
    dir: &Path,
    stem: &str,
) -> Result<Vec<PathBuf>, PlotError> {
    let panels = ["right wheel torque τ_R", "left wheel torque τ_L"]
        .into_iter()
        .enumerate()
        .map(|(w, name)| {
            let mut c = LineChart::new(name, "t (s)", "torque (N m)");
            c.zero_line = true;
            c.lines = runs
                .iter()
                .enumerate()
                .map(|(i, (label, rec))| {
                    Line::new(
                        *label,
                        rec.samples.iter().map(|s| (s.t, s.tau[w])),
                        Thin::MinMax,
                        color(i),
                    )
                })
                .collect();
            c
        })
        .collect();
    write_figure(
        &Stacked {
            title: title.to_string(),
            panels,
        },
        dir,
        stem,
    )
}

/// Generic line chart of `series` (label, points `(x, y)`), with axis descriptions
/// `x_label`, `y_label` (include units) and optionally a log `y` axis (values at or
/// below zero are clamped to the smallest positive value; with no positive value the
/// axis stays linear). A legend is drawn when there is more than one series. Written
/// as `DIR/<stem>.svg` and `DIR/<stem>.png`; returns the paths written.
pub fn line_chart(
    series: &[(&str, Vec<(f64, f64)>)],
    title: &str,
    x_label: &str,
    y_label: &str,
    log_y: bool,
    dir: &Path,
    stem: &str,
) -> Result<Vec<PathBuf>, PlotError> {
    let mut fig = LineChart::new(title, x_label, y_label);
    fig.log_y = log_y;
    fig.lines = series
        .iter()
        .enumerate()
        .map(|(i, (label, pts))| Line::new(*label, pts.iter().copied(), Thin::MinMax, color(i)))
        .collect();
    write_figure(&fig, dir, stem)
}

/// Histogram of the finite `values` in `bins` equal-width bins (clamped to
/// `1..=10_000`) over their range, `y` axis "count", with the number of values shown
/// (and of skipped non-finite ones). Written as `DIR/<stem>.svg` and
/// `DIR/<stem>.png`; returns the paths written.
pub fn histogram(
    values: &[f64],
    bins: usize,
    title: &str,
    x_label: &str,
    dir: &Path,
    stem: &str,
) -> Result<Vec<PathBuf>, PlotError> {
    let fig = Histogram::new(values, bins, title.to_string(), x_label.to_string());
    write_figure(&fig, dir, stem)
}
