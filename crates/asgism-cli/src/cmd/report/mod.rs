//! `asgism report`: run a fixed list of scenarios and ablations and write
//! `reproduction.md` with its figures: what the seed paper claims next to what was
//! measured. The markdown is deterministic (no timings).
//!
//! The pieces: this file (arguments, the runs and checks the report needs), `cases.rs`
//! (the closed-loop cases, by name), `figures.rs`, `markdown.rs` (sections 1–7) and
//! `beyond.rs` (section 8, "Beyond the paper: asg-ism-safe", 8.1-8.4), `maps.rs` (8.5,
//! which uses beyond's table writer), `effects.rs` (section 9,
//! "Robustness to unmodelled effects") and `mujoco.rs` (section 10, the committed MuJoCo
//! co-simulation fragment).

mod beyond;
mod cases;
mod effects;
mod figures;
mod maps;
mod markdown;
pub(crate) mod measurement;
mod mujoco;

use crate::cmd::common::progress_bar;
use crate::outln;
use crate::output::write_string;
use anyhow::Result;
use asgism_core::{Penalty, PenaltyCost};
use asgism_sim::checks::{cost_minimum, lemma1, lemma1_of_recording, LemmaCheck};
use asgism_sim::constrained::{self, CrossSample};
use asgism_sim::desired::{self, DesiredSample};
use asgism_sim::scenario::{self, Scenario};
use cases::{Cases, Outcome};
use clap::Args;
use nalgebra::{SVector, Vector2, Vector5};
use std::path::{Path, PathBuf};

pub(crate) use markdown::f3;

/// Arguments of `asgism report`.
#[derive(Args, Debug)]
pub struct ReportArgs {
    /// Output directory for reproduction.md and its figures.
    #[arg(long, default_value = "out/report")]
    pub out: PathBuf,
    /// Skip the 10 µs control-period runs (for tests; the committed report uses all).
    #[arg(long, hide = true)]
    pub fast: bool,
}

/// Runs the subcommand.
pub fn main(args: ReportArgs) -> Result<()> {
    let dir = args.out;
    // An unusable --out (below a file, not writable, a directory where reproduction.md
    // goes) is a one-line error before the report's runs, not after them.
    crate::outdir::prepare(&dir, &["reproduction.md"])?;
    let _lock = crate::lock::lock_dir(&dir, "report")?;
    crate::output::prepare_dir(&dir)?;
    let md = build(&dir, args.fast)?;
    write_string(&dir.join("reproduction.md"), &md)?;
    outln!("wrote {}", dir.join("reproduction.md").display())?;
    Ok(())
}

/// The paper's cost (49) on the plane with these penalties.
fn cost2(goal: Vector2<f64>, pens: Vec<Penalty>) -> PenaltyCost<Vec<Penalty>, 2> {
    PenaltyCost::new(Vector2::new(1.0, 1.0), goal, pens)
}

/// The ideal desired dynamics (37) with θ from `delta0`, 60 s at 1 ms.
fn ideal_from(
    goal: Vector2<f64>,
    pens: Vec<Penalty>,
    theta: f64,
    delta0: Vector2<f64>,
) -> Vec<DesiredSample<2>> {
    desired::integrate(
        &cost2(goal, pens),
        theta,
        delta0,
        SVector::<f64, 2>::zeros(),
        60.0,
        1e-3,
        10,
    )
}

/// Everything the report measured: the closed loops and the checks beside them.
pub(super) struct Measured {
    /// The base (paper) scenario.
    pub base: Scenario,
    /// θ of the ideal desired dynamics.
    pub theta: f64,
    /// The closed-loop cases.
    pub outcomes: Cases<Outcome>,
    /// The ideal desired dynamics (37) with the paper's penalties.
    pub ideal: Vec<DesiredSample<2>>,
    /// The same with the goal-only cost.
    pub ideal_free: Vec<DesiredSample<2>>,
    /// `F*` of the paper's cost and where it is attained.
    pub f_star_paper: (f64, Vector2<f64>),
    /// The constrained-model cross-check of the reduction.
    pub cross: Vec<CrossSample>,
    /// The Lemma 1 rows.
    pub lemma: LemmaRows,
}

/// The rows of the Lemma 1 table, by name.
pub(super) struct LemmaRows {
    /// Ideal desired dynamics (37), goal-only cost.
    pub ideal_free: LemmaCheck,
    /// Look-ahead closed loop, goal-only cost.
    pub look_ahead_free: LemmaCheck,
    /// Full-state closed loop, goal-only cost.
    pub full_state_free: LemmaCheck,
    /// Ideal desired dynamics (37), paper cost.
    pub ideal_paper: LemmaCheck,
    /// Look-ahead closed loop, paper cost.
    pub look_ahead_paper: LemmaCheck,
}

impl LemmaRows {
    /// The rows with their labels, in table order.
    pub fn rows(&self) -> [(&'static str, &LemmaCheck); 5] {
        [
            (
                "ideal desired dynamics (37), goal-only cost",
                &self.ideal_free,
            ),
            (
                "look-ahead closed loop, goal-only cost",
                &self.look_ahead_free,
            ),
            (
                "full-state closed loop, goal-only cost",
                &self.full_state_free,
            ),
            (
                "ideal desired dynamics (37), paper cost (not convex)",
                &self.ideal_paper,
            ),
            (
                "look-ahead closed loop, paper cost (not convex)",
                &self.look_ahead_paper,
            ),
        ]
    }
}

fn measure(fast: bool) -> Measured {
    let base = scenario::paper();
    let goal = base.scene.goal;
    let theta = 0.1;

    let cases = Cases::new(fast);
    let pb = progress_bar(cases.len() as u64 + 2, "report");
    pb.set_message("report");
    let outcomes = cases.run(&pb);

    // Ideal desired dynamics (37) on their own.
    let d0 = base.scene.start - goal;
    let ideal = ideal_from(goal, base.scene.penalties.clone(), theta, d0);
    let ideal_free = ideal_from(goal, vec![], theta, d0);
    let f_star_paper = cost_minimum(
        &cost2(goal, base.scene.penalties.clone()),
        Vector2::new(-15.0, -15.0),
        Vector2::new(25.0, 25.0),
        0.05,
    );
    pb.inc(1);

    // Cross-check of the reduction.
    let torque = |t: f64| Vector2::new(0.6 * (0.7 * t).sin() + 0.2, 0.5 * (1.3 * t).cos() - 0.1);
    let cross = constrained::cross_check(
        &base.nominal,
        Vector5::new(-8.0, -5.0, 0.0, 0.0, 0.0),
        Vector2::zeros(),
        torque,
        10.0,
        1e-3,
        10,
    );
    pb.inc(1);
    pb.finish_and_clear();

    // Lemma 1 checks.
    let eta_axle = -d0;
    let zero = SVector::<f64, 2>::zeros();
    let free: Vec<(f64, f64)> = ideal_free.iter().map(|s| (s.t, s.cost)).collect();
    let with: Vec<(f64, f64)> = ideal.iter().map(|s| (s.t, s.cost)).collect();
    let ds = f_star_paper.1 - goal;
    let lemma = LemmaRows {
        ideal_free: lemma1(&free, 0.0, theta, &zero, &eta_axle),
        look_ahead_free: lemma1_of_recording(
            &outcomes.lemma_look_ahead.recording,
            goal,
            0.0,
            theta,
            &zero,
        ),
        full_state_free: lemma1_of_recording(
            &outcomes.lemma_full_state.recording,
            goal,
            0.0,
            theta,
            &zero,
        ),
        ideal_paper: lemma1(&with, f_star_paper.0, theta, &ds, &eta_axle),
        look_ahead_paper: lemma1_of_recording(
            &outcomes.look_ahead.recording,
            goal,
            f_star_paper.0,
            theta,
            &ds,
        ),
    };
    Measured {
        base,
        theta,
        outcomes,
        ideal,
        ideal_free,
        f_star_paper,
        cross,
        lemma,
    }
}

fn build(dir: &Path, fast: bool) -> Result<String> {
    let m = measure(fast);
    figures::draw(&m, dir)?;
    let mut md = markdown::sections(&m)?;
    md.push_str(&beyond::section(dir, fast)?);
    maps::section(&mut md, fast)?; // section 8.5, after beyond's 8.1-8.4
    md.push_str(&effects::section(fast)?);
    md.push_str(&measurement::section(fast)?);
    md.push_str(&mujoco::section());
    Ok(md)
}
