//! `asgism report`: run a fixed list of scenarios and ablations and write
//! `reproduction.md` with its figures: what the seed paper claims next to what was
//! measured. The markdown is deterministic (no timings).

use super::common::progress_bar;
use crate::output::write_string;
use anyhow::Result;
use asgism_core::{Penalty, PenaltyCost};
use asgism_sim::checks::{
    cost_minimum, desired_clearance, lemma1, lemma1_of_recording, path_clearance, LemmaCheck,
    PathClearance,
};
use asgism_sim::scenario::{self, Scenario};
use asgism_sim::{constrained, desired, run, Recording, RunOptions, Sample, Summary};
use clap::Args;
use nalgebra::{SVector, Vector2, Vector5};
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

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

type Sets = Vec<(String, String)>;

fn sets(pairs: &[(&str, String)]) -> Sets {
    pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect()
}

fn scenario_with(s: &Sets) -> Scenario {
    scenario::from_str(scenario::PAPER_TOML, "paper", s).expect("report scenarios are valid")
}

/// One closed-loop case of the report.
struct Case {
    label: String,
    sets: Sets,
}

struct Outcome {
    sc: Scenario,
    summary: Summary,
    recording: Recording,
    gain: f64,
    final_v: f64,
    max_v: f64,
}

fn run_case(c: &Case) -> Outcome {
    let sc = scenario_with(&c.sets);
    let r = run(&sc, RunOptions::default());
    let mut ctl = sc.controller();
    let x0 = sc.initial_state();
    ctl.reset(0.0, &x0);
    let gain = ctl
        .update(0.0, &x0)
        .map(|_| ctl.diagnostics().gain)
        .unwrap_or(f64::NAN);
    let max_v = r
        .recording
        .samples
        .iter()
        .map(|s| s.lyapunov)
        .fold(0.0, f64::max);
    let final_v = r
        .recording
        .samples
        .last()
        .map(|s| s.lyapunov)
        .unwrap_or(f64::NAN);
    Outcome {
        sc,
        summary: r.summary,
        recording: r.recording,
        gain,
        final_v,
        max_v,
    }
}

pub(crate) fn f3(v: f64) -> String {
    if v.is_nan() {
        "–".into()
    } else if v.is_infinite() {
        "∞".into()
    } else if v != 0.0 && (v.abs() < 1e-3 || v.abs() >= 1e5) {
        format!("{v:.2e}")
    } else {
        format!("{v:.3}")
    }
}

fn yes(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "**no**"
    }
}

/// Share of recorded samples with ‖s‖ ≤ band.
fn share_in_band(rec: &Recording, band: f64) -> f64 {
    if rec.samples.is_empty() {
        return f64::NAN;
    }
    let n = rec.n_sliding;
    let inside = rec
        .samples
        .iter()
        .filter(|s| s.s[..n].iter().map(|v| v * v).sum::<f64>().sqrt() <= band)
        .count();
    inside as f64 / rec.samples.len() as f64
}

fn desired_recording(traj: &[desired::DesiredSample<2>], goal: Vector2<f64>) -> Recording {
    let samples = traj
        .iter()
        .map(|d| {
            let p = d.delta + goal;
            Sample {
                t: d.t,
                q: [p.x, p.y, 0.0, 0.0, 0.0],
                cost: d.cost,
                output_point: [p.x, p.y],
                ..Sample::default()
            }
        })
        .collect();
    Recording {
        n_sliding: 0,
        samples,
    }
}

/// Runs the subcommand.
pub fn main(args: ReportArgs) -> Result<()> {
    let dir = args.out;
    crate::output::prepare_dir(&dir)?;
    let md = build(&dir, args.fast)?;
    write_string(&dir.join("reproduction.md"), &md)?;
    println!("wrote {}", dir.join("reproduction.md").display());
    Ok(())
}

fn la() -> (&'static str, String) {
    ("controller.output", "look-ahead".to_string())
}

#[allow(clippy::vec_init_then_push)]
fn build(dir: &Path, fast: bool) -> Result<String> {
    let base = scenario::paper();
    let goal = base.scene.goal;
    let theta = 0.1;

    // ---- The closed-loop cases -------------------------------------------------------
    let mut cases: Vec<Case> = Vec::new();
    cases.push(Case {
        label: "full-state (literal)".into(),
        sets: vec![],
    });
    cases.push(Case {
        label: "look-ahead ℓ = 0.3 m".into(),
        sets: sets(&[la()]),
    });
    // Goal-only (convex) cost for Lemma 1.
    let no_obs = |o: &str| -> Sets {
        let mut s = sets(&[("controller.output", o.to_string())]);
        s.push(("obstacles".into(), "[]".into()));
        s
    };
    cases.push(Case {
        label: "lemma/full-state".into(),
        sets: no_obs("full-state"),
    });
    cases.push(Case {
        label: "lemma/look-ahead".into(),
        sets: no_obs("look-ahead"),
    });
    // Theorem 1 against the control period and the switching function.
    let periods: &[f64] = if fast {
        &[1e-4, 1e-3, 1e-2]
    } else {
        &[1e-5, 1e-4, 1e-3, 1e-2]
    };
    let theorem_first = cases.len();
    for out in ["full-state", "look-ahead"] {
        for sw in ["sign", "saturation"] {
            for &tc in periods {
                let dt = tc.min(1e-3);
                cases.push(Case {
                    label: format!("thm1/{out}/{sw}/{tc}"),
                    sets: sets(&[
                        ("controller.output", out.into()),
                        ("controller.switching", sw.into()),
                        ("simulation.dt", dt.to_string()),
                        ("simulation.control_period", tc.to_string()),
                        ("simulation.record_period", "0.01".into()),
                    ]),
                });
            }
        }
    }
    // Obstacle avoidance against the penalty parameters.
    let penalties: [(f64, f64); 4] = [(1.0, 0.5), (10.0, 0.5), (1.0, 0.05), (10.0, 0.05)];
    let avoid_first = cases.len();
    for out in ["full-state", "look-ahead"] {
        for &(mu, eps) in &penalties {
            let mut s = sets(&[
                ("controller.output", out.into()),
                ("cost.eps", eps.to_string()),
            ]);
            for k in 0..3 {
                s.push((format!("obstacles.{k}.mu"), mu.to_string()));
            }
            cases.push(Case {
                label: format!("avoid/{out}/{mu}/{eps}"),
                sets: s,
            });
        }
    }
    // Ablations over ρ, ρ₀, F⁺.
    let ablation_first = cases.len();
    let mut ablations: Vec<(String, String, String)> = Vec::new();
    for (out, rhos) in [
        ("full-state", vec!["0.001", "0.01", "0.1", "1"]),
        ("look-ahead", vec!["0", "0.0001", "0.001", "0.01"]),
    ] {
        for r in rhos {
            ablations.push((out.into(), "controller.rho".into(), r.into()));
        }
        for r in ["0.1", "1", "10"] {
            ablations.push((out.into(), "controller.rho0".into(), r.into()));
        }
        for f in ["0", "10", "50"] {
            ablations.push((out.into(), "controller.f_plus".into(), f.into()));
        }
    }
    for (out, k, v) in &ablations {
        cases.push(Case {
            label: format!("abl/{out}/{k}/{v}"),
            sets: sets(&[("controller.output", out.clone()), (k, v.clone())]),
        });
    }

    let pb = progress_bar(cases.len() as u64 + 2, "report");
    pb.set_message("report");
    let outcomes: Vec<Outcome> = cases
        .par_iter()
        .map(|c| {
            pb.set_message(c.label.clone());
            let o = run_case(c);
            pb.inc(1);
            o
        })
        .collect();

    // ---- Ideal desired dynamics (37) on their own --------------------------------------
    let cost2 = |pens: Vec<Penalty>| PenaltyCost::new(Vector2::new(1.0, 1.0), goal, pens);
    let d0 = base.scene.start - goal;
    let ideal = desired::integrate(
        &cost2(base.scene.penalties.clone()),
        theta,
        d0,
        SVector::<f64, 2>::zeros(),
        60.0,
        1e-3,
        10,
    );
    let ideal_free = desired::integrate(
        &cost2(vec![]),
        theta,
        d0,
        SVector::<f64, 2>::zeros(),
        60.0,
        1e-3,
        10,
    );
    let f_star_paper = cost_minimum(
        &cost2(base.scene.penalties.clone()),
        Vector2::new(-15.0, -15.0),
        Vector2::new(25.0, 25.0),
        0.05,
    );
    pb.inc(1);

    // ---- Cross-check of the reduction --------------------------------------------------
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

    // ---- Figures -----------------------------------------------------------------------
    for (k, sub) in [(0usize, "full-state"), (1, "look-ahead")] {
        let o = &outcomes[k];
        let d = dir.join(sub);
        asgism_plot::paper_figures(
            &o.recording,
            &o.sc.scene,
            &format!("paper ({})", o.sc.controller.label()),
            &d,
        )?;
    }
    let ideal_rec = desired_recording(&ideal, goal);
    asgism_plot::overlay_paths(
        &[
            ("full-state (literal)", &outcomes[0].recording),
            ("look-ahead ℓ = 0.3 m", &outcomes[1].recording),
            ("ideal desired dynamics (37)", &ideal_rec),
        ],
        &base.scene,
        "Paths on the paper scene (Fig. 2)",
        dir,
        "paths",
    )?;

    // Theorem 1: ‖s_t‖ along both closed loops.
    {
        let norm_s = |o: &Outcome| -> Vec<(f64, f64)> {
            let n = o.recording.n_sliding;
            o.recording
                .samples
                .iter()
                .map(|x| (x.t, x.s[..n].iter().map(|v| v * v).sum::<f64>().sqrt()))
                .collect()
        };
        let series = vec![
            ("full-state (literal)", norm_s(&outcomes[0])),
            ("look-ahead ℓ = 0.3 m", norm_s(&outcomes[1])),
        ];
        asgism_plot::line_chart(
            &series,
            "Theorem 1: ‖s_t‖ should stay 0 from t = 0",
            "t (s)",
            "‖s_t‖ (units of s)",
            true,
            dir,
            "theorem1_norm_s",
        )?;
    }

    // Lemma 1 checks.
    let eta_axle = -d0;
    let lemma_rows: Vec<(String, LemmaCheck)> = {
        let mut rows = Vec::new();
        let free: Vec<(f64, f64)> = ideal_free.iter().map(|s| (s.t, s.cost)).collect();
        rows.push((
            "ideal desired dynamics (37), goal-only cost".to_string(),
            lemma1(&free, 0.0, theta, &SVector::<f64, 2>::zeros(), &eta_axle),
        ));
        let zero = SVector::<f64, 2>::zeros();
        for (k, name) in [
            (3usize, "look-ahead closed loop, goal-only cost"),
            (2, "full-state closed loop, goal-only cost"),
        ] {
            rows.push((
                name.to_string(),
                lemma1_of_recording(&outcomes[k].recording, goal, 0.0, theta, &zero),
            ));
        }
        let with: Vec<(f64, f64)> = ideal.iter().map(|s| (s.t, s.cost)).collect();
        let ds = f_star_paper.1 - goal;
        rows.push((
            "ideal desired dynamics (37), paper cost (not convex)".to_string(),
            lemma1(&with, f_star_paper.0, theta, &ds, &eta_axle),
        ));
        rows.push((
            "look-ahead closed loop, paper cost (not convex)".to_string(),
            lemma1_of_recording(&outcomes[1].recording, goal, f_star_paper.0, theta, &ds),
        ));
        rows
    };
    {
        let series: Vec<(&str, Vec<(f64, f64)>)> = vec![
            (
                "ideal (37), goal-only",
                ideal_free
                    .iter()
                    .map(|s| (s.t, (s.cost) * (s.t + theta) / lemma_rows[0].1.phi0))
                    .collect(),
            ),
            (
                "look-ahead loop, goal-only",
                outcomes[3]
                    .recording
                    .samples
                    .iter()
                    .map(|s| (s.t, s.cost * (s.t + theta) / lemma_rows[1].1.phi0))
                    .collect(),
            ),
            (
                "full-state loop, goal-only",
                outcomes[2]
                    .recording
                    .samples
                    .iter()
                    .map(|s| (s.t, s.cost * (s.t + theta) / lemma_rows[2].1.phi0))
                    .collect(),
            ),
        ];
        asgism_plot::line_chart(
            &series,
            "Lemma 1: (F(δ_t) − F*)(t + θ)/Φ₀ must stay ≤ 1",
            "t (s)",
            "ratio (1)",
            false,
            dir,
            "lemma1_ratio",
        )?;
    }

    // ---- Markdown ----------------------------------------------------------------------
    let mut md = String::new();
    let w = &mut md;
    writeln!(
        w,
        "# Reproduction report: what the seed paper claims, and what asgism measures\n"
    )?;
    writeln!(w, "Generated by `asgism report` (`cargo run --release --bin asgism -- report --out docs`). Every number below comes from that command; rerun it to regenerate this file. Seed paper: Vargas, Meda, Poznyak, *ASG Version of Integral Sliding Mode Robust Controller for AV Nonholonomic 2D Models Avoiding Obstacles* (section 8 example). Scenario: `scenarios/paper.toml` (60 s, RK4 at 1 ms, control period 1 ms, the paper's viscous disturbance acting on the plant only). Deviations from the printed text: `docs/errata.md`.\n")?;

    // Claims table.
    let fs = &outcomes[0];
    let lk = &outcomes[1];
    let ideal_last = ideal.last().expect("samples");
    let ideal_dist = (ideal_last.delta).norm();
    let ideal_c = desired_clearance(&ideal, goal, &base.scene.penalties, 0.01);
    let (ideal_clear, ideal_inside) = (ideal_c.min_per_obstacle.clone(), ideal_c.time_inside);
    let f_star = f_star_paper.0;
    writeln!(w, "## 1. The paper's claims against measurement\n")?;
    writeln!(w, "`F*` = {} (the infimum of the paper's cost (49) over the free plane, grid search, at ({}, {}) m). \"V → 0\" and \"s → 0\" read the last recorded sample; the sliding variable of the ideal dynamics is 0 by construction.\n", f3(f_star), f3(f_star_paper.1.x), f3(f_star_paper.1.y))?;
    writeln!(w, "| claim (seed) | full-state (literal) | look-ahead ℓ = 0.3 m | ideal desired dynamics (37) |")?;
    writeln!(w, "|---|---|---|---|")?;
    writeln!(
        w,
        "| goal reached within {} m (Fig. 2, (35)) | {} | {} | {} |",
        base.scene.goal_tolerance,
        yes(fs.summary.reached),
        yes(lk.summary.reached),
        yes(ideal_dist <= base.scene.goal_tolerance)
    )?;
    writeln!(
        w,
        "| final distance to goal (m) | {} | {} | {} |",
        f3(fs.summary.final_distance),
        f3(lk.summary.final_distance),
        f3(ideal_dist)
    )?;
    writeln!(
        w,
        "| V = ½‖s‖² → 0 (Fig. 4): final V / max V | {} / {} | {} / {} | 0 (by construction) |",
        f3(fs.final_v),
        f3(fs.max_v),
        f3(lk.final_v),
        f3(lk.max_v)
    )?;
    writeln!(
        w,
        "| s_t = 0 from t = 0 (Thm 1, Fig. 5): sup‖s‖ | {} | {} | 0 |",
        f3(fs.summary.max_norm_s),
        f3(lk.summary.max_norm_s)
    )?;
    writeln!(
        w,
        "| F(δ_t) → F* (Fig. 6, (39)): final F − F* | {} | {} | {} |",
        f3(fs.summary.final_cost - f_star),
        f3(lk.summary.final_cost - f_star),
        f3(ideal_last.cost - f_star)
    )?;
    writeln!(
        w,
        "| obstacles avoided (Fig. 2): time inside (s) | {} | {} | {} |",
        f3(fs.summary.time_in_obstacles),
        f3(lk.summary.time_in_obstacles),
        f3(ideal_inside)
    )?;
    let min_ideal = ideal_clear.iter().cloned().fold(f64::INFINITY, f64::min);
    writeln!(
        w,
        "| min signed clearance (m; < 0 = inside) | {} | {} | {} |",
        f3(fs.summary.min_clearance),
        f3(lk.summary.min_clearance),
        f3(min_ideal)
    )?;
    writeln!(
        w,
        "| peak torque (N m) | {} | {} | – |\n",
        f3(fs.summary.max_abs_torque),
        f3(lk.summary.max_abs_torque)
    )?;
    writeln!(
        w,
        "Figures 2–6 of each run: `full-state/`, `look-ahead/`; all three paths: `paths.png`.\n"
    )?;
    writeln!(w, "![paths](paths.png)\n")?;

    // Lemma 1.
    writeln!(w, "## 2. Lemma 1: F(δ_t) − F* ≤ Φ₀/(t + θ) (39)–(40)\n")?;
    writeln!(w, "The bound holds iff the worst ratio (F(δ_t) − F*)(t + θ)/Φ₀ is ≤ 1. The decay exponent α is a least-squares fit of F − F* ≈ C(t + θ)^(−α) over t ≥ 1 s (the lemma's envelope has α = 1). With obstacles the cost is not convex (E8) and the lemma does not apply; those rows are measured anyway.\n")?;
    writeln!(
        w,
        "| trajectory | Φ₀ | worst ratio | at t (s) | holds? | α | final F − F* |"
    )?;
    writeln!(w, "|---|---|---|---|---|---|---|")?;
    for (name, c) in &lemma_rows {
        writeln!(
            w,
            "| {name} | {} | {} | {} | {} | {} | {} |",
            f3(c.phi0),
            f3(c.worst_ratio),
            f3(c.worst_t),
            yes(c.worst_ratio <= 1.0),
            f3(c.decay_exponent),
            f3(c.final_gap)
        )?;
    }
    writeln!(w, "\n![lemma 1](lemma1_ratio.png)\n")?;

    // Theorem 1.
    writeln!(w, "## 3. Theorem 1: s_t = 0 from t = 0, against the control period and the switching function\n")?;
    writeln!(w, "A sampled-data sliding mode cannot hold s = 0 exactly; it can hold ‖s‖ within a band of order k_t·T_c. \"In band\" is the share of recorded samples with ‖s‖ ≤ 2√n·k_t·T_c (n = dimension of s). Saturation uses the boundary layer φ = 0.05. The integration step is min(T_c, 1 ms).\n")?;
    writeln!(w, "| output | switching | T_c (s) | k_t | sup‖s‖ | final ‖s‖ | in band | reached | final distance (m) | peak τ (N m) |")?;
    writeln!(w, "|---|---|---|---|---|---|---|---|---|---|")?;
    let mut idx = theorem_first;
    for out in ["full-state", "look-ahead"] {
        for sw in ["sign", "saturation"] {
            for &tc in periods {
                let o = &outcomes[idx];
                idx += 1;
                let n = o.recording.n_sliding as f64;
                let band = 2.0 * n.sqrt() * o.gain * tc;
                writeln!(
                    w,
                    "| {out} | {sw} | {tc:e} | {} | {} | {} | {:.1} % | {} | {} | {} |",
                    f3(o.gain),
                    f3(o.summary.max_norm_s),
                    f3(o.summary.final_norm_s),
                    100.0 * share_in_band(&o.recording, band),
                    yes(o.summary.reached),
                    f3(o.summary.final_distance),
                    f3(o.summary.max_abs_torque)
                )?;
            }
        }
    }
    writeln!(w, "\n![theorem 1](theorem1_norm_s.png)\n")?;

    // Obstacle avoidance.
    writeln!(w, "## 4. Obstacle avoidance (Fig. 2)\n")?;
    writeln!(w, "For each obstacle: the minimum signed clearance (m) of the axle midpoint to its forbidden area (exact Euclidean distance; negative = inside) / the time spent inside it (s), both from the 10 ms samples; then the time inside any obstacle (closed loops: from every 1 ms step). Published values: μ_j = 1, ε₀ = 0.5.\n")?;
    writeln!(w, "| trajectory | μ | ε | ellipse 1 | ellipse 2 | triangle | time inside any (s) | reached | final distance (m) |")?;
    writeln!(w, "|---|---|---|---|---|---|---|---|---|")?;
    let cell = |c: &PathClearance, k: usize| {
        format!(
            "{} / {}",
            f3(c.min_per_obstacle[k]),
            f3(c.time_per_obstacle[k])
        )
    };
    for &(mu, eps) in &penalties {
        let mut s = base.scene.penalties.clone();
        for p in &mut s {
            p.mu = mu;
            p.eps = eps;
        }
        let tr = desired::integrate(
            &cost2(s.clone()),
            theta,
            d0,
            SVector::<f64, 2>::zeros(),
            60.0,
            1e-3,
            10,
        );
        let c = desired_clearance(&tr, goal, &s, 0.01);
        let dist = tr.last().map(|x| x.delta.norm()).unwrap_or(f64::NAN);
        writeln!(
            w,
            "| ideal desired dynamics (37) | {mu} | {eps} | {} | {} | {} | {} | {} | {} |",
            cell(&c, 0),
            cell(&c, 1),
            cell(&c, 2),
            f3(c.time_inside),
            yes(dist <= base.scene.goal_tolerance),
            f3(dist)
        )?;
    }
    let mut idx = avoid_first;
    for out in ["full-state", "look-ahead"] {
        for &(mu, eps) in &penalties {
            let o = &outcomes[idx];
            idx += 1;
            let c = path_clearance(
                o.recording
                    .samples
                    .iter()
                    .map(|x| Vector2::new(x.q[0], x.q[1])),
                &o.sc.scene.penalties,
                0.01,
            );
            writeln!(
                w,
                "| {out} closed loop | {mu} | {eps} | {} | {} | {} | {} | {} | {} |",
                cell(&c, 0),
                cell(&c, 1),
                cell(&c, 2),
                f3(o.summary.time_in_obstacles),
                yes(o.summary.reached),
                f3(o.summary.final_distance)
            )?;
        }
    }
    writeln!(w, "\nWith the published values the ideal desired dynamics themselves {} the obstacles (time inside {} s, minimum clearance {} m).\n", if ideal_inside > 0.0 { "**do not avoid**" } else { "avoid" }, f3(ideal_inside), f3(min_ideal))?;

    // Ablations.
    writeln!(w, "## 5. Ablations over ρ, ρ₀ and F⁺ (eq. (43))\n")?;
    writeln!(w, "Defaults: full-state ρ = 0.01, look-ahead ρ = 0, ρ₀ = 1, F⁺ = 10. Control period and switching: section 3; penalty parameters: section 4.\n")?;
    writeln!(w, "| output | parameter | value | k_t | reached | final distance (m) | sup‖s‖ | final V | time in obstacles (s) | peak τ (N m) | chattering (N m/s) |")?;
    writeln!(w, "|---|---|---|---|---|---|---|---|---|---|---|")?;
    for (k, (out, key, v)) in ablations.iter().enumerate() {
        let o = &outcomes[ablation_first + k];
        let status = if o.summary.status == "completed" {
            String::new()
        } else {
            format!(" ({})", o.summary.status)
        };
        writeln!(
            w,
            "| {out} | `{}` | {v}{status} | {} | {} | {} | {} | {} | {} | {} | {} |",
            key.trim_start_matches("controller."),
            f3(o.gain),
            yes(o.summary.reached),
            f3(o.summary.final_distance),
            f3(o.summary.max_norm_s),
            f3(o.final_v),
            f3(o.summary.time_in_obstacles),
            f3(o.summary.max_abs_torque),
            f3(o.summary.chattering)
        )?;
    }
    writeln!(w)?;

    // Cross-check.
    let worst_q = cross
        .iter()
        .map(|s| (s.q_reduced - s.q_full).abs().max())
        .fold(0.0, f64::max);
    let res_full = cross.iter().map(|s| s.residual_full).fold(0.0, f64::max);
    let res_red = cross.iter().map(|s| s.residual_reduced).fold(0.0, f64::max);
    writeln!(w, "## 6. Cross-check of the reduction (22) → (28)\n")?;
    writeln!(w, "The full constrained Euler–Lagrange equations (22) in q ∈ R⁵ with the multipliers λ solved at every evaluation (no use of S), against the reduced model (28), under the same held torques τ(t) = (0.6 sin 0.7t + 0.2, 0.5 cos 1.3t − 0.1) N m for 10 s from rest at the paper's start, RK4 at 1 ms, no constraint stabilisation:\n")?;
    writeln!(
        w,
        "| max ‖q_reduced − q_full‖_∞ | max ‖Λ(q)q̇‖ reduced | max ‖Λ(q)q̇‖ constrained |"
    )?;
    writeln!(w, "|---|---|---|")?;
    writeln!(
        w,
        "| {} | {} | {} |\n",
        f3(worst_q),
        f3(res_red),
        f3(res_full)
    )?;

    let find = |out: &str, key: &str, v: &str| -> f64 {
        ablations
            .iter()
            .position(|(o, k, x)| o == out && k == key && x == v)
            .map(|i| outcomes[ablation_first + i].summary.max_norm_s)
            .unwrap_or(f64::NAN)
    };
    let rho_bad = find("look-ahead", "controller.rho", "0.01");
    let fplus0_bad = find("look-ahead", "controller.f_plus", "0");
    // Tracking of the ideal dynamics by the look-ahead loop, from its own start.
    let y0 = lk.recording.samples[0].output_point;
    let ideal_la = desired::integrate(
        &cost2(base.scene.penalties.clone()),
        theta,
        Vector2::new(y0[0], y0[1]) - goal,
        SVector::<f64, 2>::zeros(),
        60.0,
        1e-3,
        10,
    );
    let track = |until: f64| {
        lk.recording
            .samples
            .iter()
            .zip(&ideal_la)
            .filter(|(s, _)| s.t <= until + 1e-9)
            .map(|(s, d)| {
                (Vector2::new(s.output_point[0], s.output_point[1]) - (d.delta + goal)).norm()
            })
            .fold(0.0, f64::max)
    };
    let (track30, track60) = (track(30.0), track(60.0));

    // Conclusion.
    writeln!(w, "## 7. What the seed's method delivers\n")?;
    writeln!(
        w,
        "- **As printed (full-state, s ∈ R⁵), it does not work on the paper's own example.** The vehicle ends {} m from the goal (it starts {} m away); V stays near {} instead of decaying, and the torques chatter at up to {} N m. Two wheel torques cannot hold five sliding components at zero, and the desired dynamics of the wheel-angle components ask the wheels not to turn (errata E5, E9). No control period, switching function, ρ, ρ₀ or F⁺ in sections 3 and 5 changes that.",
        f3(fs.summary.final_distance),
        f3(base.scene.start.metric_distance(&goal)),
        f3(fs.final_v),
        f3(fs.summary.max_abs_torque)
    )?;
    writeln!(
        w,
        "- **On a 2-D output (the look-ahead point), the ISM part works as the theorem says:** with ρ = 0 the printed law cancels the nominal dynamics exactly and sup‖s‖ = {} m/s over 60 s at a 1 ms control period, so the look-ahead point follows the ideal desired dynamics (37), integrated on their own, within {} m over the first 30 s and {} m over 60 s.",
        f3(lk.summary.max_norm_s),
        f3(track30),
        f3(track60)
    )?;
    writeln!(
        w,
        "- **The desired dynamics are the weak part.** Lemma 1's O(1/t) bound holds on the convex goal-only cost (worst ratio {}), but convergence is slow and oscillatory: {} m from the goal after 60 s without obstacles (final F − F* = {}). With the published penalties (μ = 1, ε₀ = 0.5) the ideal dynamics pass through obstacles ({} s inside) — the penalty is flat inside an obstacle and not convex (E8) — and so does the closed loop ({} s inside).",
        f3(lemma_rows[0].1.worst_ratio),
        f3(ideal_free.last().map(|x| x.delta.norm()).unwrap_or(f64::NAN)),
        f3(lemma_rows[0].1.final_gap),
        f3(ideal_inside),
        f3(lk.summary.time_in_obstacles)
    )?;
    let strong: Vec<&Outcome> = (0..penalties.len())
        .skip(1)
        .map(|k| &outcomes[avoid_first + penalties.len() + k])
        .collect();
    let strong_inside = strong
        .iter()
        .map(|o| o.summary.time_in_obstacles)
        .fold(0.0, f64::max);
    let strong_lo = strong
        .iter()
        .map(|o| o.summary.final_distance)
        .fold(f64::INFINITY, f64::min);
    let strong_hi = strong
        .iter()
        .map(|o| o.summary.final_distance)
        .fold(0.0, f64::max);
    writeln!(
        w,
        "- **Stronger penalties trade collisions for not arriving.** With μ = 10 or ε = 0.05 (section 4) the look-ahead loop stays out of every obstacle (at most {} s inside) but is deflected away from the goal and ends {}–{} m from it after 60 s (with μ = 10, ε = 0.5 the path turns below the first ellipse and heads east). Avoidance is not guaranteed by the theory, since the penalised cost is not convex.",
        f3(strong_inside),
        f3(strong_lo),
        f3(strong_hi)
    )?;
    writeln!(w, "- **Conditions under which the ISM part can be used:** a 2-D output with an invertible Jacobian, ρ = 0 (or ρ ≪ σ²_min(J) ≈ 0.005: ρ = 0.01 already lets sup‖s‖ grow to {}), a gain k_t that covers the disturbance (F⁺ = 0 lets it grow to {}), and a control period of 1 ms or shorter. The paper's claim of goal reaching with obstacle avoidance is not reproduced by any configuration in this report.", f3(rho_bad), f3(fplus0_bad))?;
    writeln!(w)?;
    md.push_str(&super::report_beyond::section(dir, fast)?);
    Ok(md)
}
