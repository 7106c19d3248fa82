//! The figures of `asgism report`: Figures 2–6 of both paper runs, the paths on the
//! paper scene, ‖s_t‖ for Theorem 1 and the Lemma 1 ratio.

use super::cases::Outcome;
use super::Measured;
use anyhow::Result;
use asgism_sim::desired::DesiredSample;
use asgism_sim::{Recording, Sample};
use nalgebra::Vector2;
use std::path::Path;

fn desired_recording(traj: &[DesiredSample<2>], goal: Vector2<f64>) -> Recording {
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

/// Draws every figure of the report into `dir`.
pub(super) fn draw(m: &Measured, dir: &Path) -> Result<()> {
    let o = &m.outcomes;
    let goal = m.base.scene.goal;
    let theta = m.theta;
    for (run, sub) in [(&o.full_state, "full-state"), (&o.look_ahead, "look-ahead")] {
        let d = dir.join(sub);
        crate::output::prepare_dir(&d)?;
        asgism_plot::paper_figures(
            &run.recording,
            &run.sc.scene,
            &format!("paper ({})", run.sc.controller.label()),
            &d,
        )?;
    }
    let ideal_rec = desired_recording(&m.ideal, goal);
    asgism_plot::overlay_paths(
        &[
            ("full-state (literal)", &o.full_state.recording),
            ("look-ahead ℓ = 0.3 m", &o.look_ahead.recording),
            ("ideal desired dynamics (37)", &ideal_rec),
        ],
        &m.base.scene,
        "Paths on the paper scene (Fig. 2)",
        dir,
        "paths",
    )?;

    // Theorem 1: ‖s_t‖ along both closed loops.
    let norm_s = |o: &Outcome| -> Vec<(f64, f64)> {
        let n = o.recording.n_sliding;
        o.recording
            .samples
            .iter()
            .map(|x| (x.t, x.s[..n].iter().map(|v| v * v).sum::<f64>().sqrt()))
            .collect()
    };
    let series = vec![
        ("full-state (literal)", norm_s(&o.full_state)),
        ("look-ahead ℓ = 0.3 m", norm_s(&o.look_ahead)),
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

    // Lemma 1: the ratio along the goal-only trajectories.
    let l = &m.lemma;
    let ratio = |run: &Outcome, phi0: f64| -> Vec<(f64, f64)> {
        run.recording
            .samples
            .iter()
            .map(|s| (s.t, s.cost * (s.t + theta) / phi0))
            .collect()
    };
    let series: Vec<(&str, Vec<(f64, f64)>)> = vec![
        (
            "ideal (37), goal-only",
            m.ideal_free
                .iter()
                .map(|s| (s.t, (s.cost) * (s.t + theta) / l.ideal_free.phi0))
                .collect(),
        ),
        (
            "look-ahead loop, goal-only",
            ratio(&o.lemma_look_ahead, l.look_ahead_free.phi0),
        ),
        (
            "full-state loop, goal-only",
            ratio(&o.lemma_full_state, l.full_state_free.phi0),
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
    Ok(())
}
