//! The measurement grid of issue 24 (item 4): every controller × {exact, 4096, 1024,
//! 500 counts/rev} × each wheel-rate estimator (`observer`, `levant`,
//! `backward-difference`, at the defaults of `[sensors.estimator]`), with chattering,
//! peak torque, control effort, time to goal, body clearance and collisions. Section
//! 9.1 of `asgism report` (paper scene) and the measurement section of `asgism compare
//! --measurement` (the compared scene). Each cell is one run on the scene's single
//! measurement chain (`asgism_sim::sensing`), shared by every controller of its row
//! group: the comparison stays fair. Models and units: `docs/effects.md`.

use asgism_core::EstimatorKind;
use asgism_sim::encoder::{EncoderSpec, PoseSource};
use asgism_sim::scenario::file::EstimatorFile;
use asgism_sim::scenario::{self, Scenario};
use asgism_sim::{run, RunOptions, Summary};
use rayon::prelude::*;
use std::fmt::Write as _;

use super::beyond::FOOTPRINT;
use super::f3;

/// Encoder resolutions of the grid (counts per wheel revolution).
pub(crate) const COUNTS: [u32; 3] = [4096, 1024, 500];

/// One measurement chain: its label, the encoder (`None` = exact state) and the
/// estimator.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Chain {
    counts: Option<u32>,
    estimator: Option<(&'static str, EstimatorKind)>,
}

impl Chain {
    fn label(&self) -> String {
        match (self.counts, self.estimator) {
            (Some(n), Some((name, _))) => format!("{n} counts, {name}"),
            _ => "exact".to_string(),
        }
    }
}

/// The estimators at the defaults of `[sensors.estimator]`.
fn estimators() -> [(&'static str, EstimatorKind); 3] {
    let d = EstimatorFile::default();
    [
        (
            "observer",
            EstimatorKind::Observer {
                bandwidth: d.bandwidth,
            },
        ),
        (
            "levant",
            EstimatorKind::Levant {
                lipschitz: d.lipschitz,
            },
        ),
        ("backward-difference", EstimatorKind::BackwardDifference),
    ]
}

/// Exact, then every resolution with every estimator.
pub(crate) fn chains() -> Vec<Chain> {
    let mut v = vec![Chain {
        counts: None,
        estimator: None,
    }];
    for n in COUNTS {
        for e in estimators() {
            v.push(Chain {
                counts: Some(n),
                estimator: Some(e),
            });
        }
    }
    v
}

/// `sc` measured through `chain` (the scenario's own pose source and noise are kept; the
/// exact chain drops its encoders). The controller is built from the result, so a law
/// that sizes itself for encoders (asg-ism-safe's `lambda_encoders`) sees them.
fn with_chain(sc: &Scenario, chain: &Chain) -> Scenario {
    let mut sc = sc.clone();
    match (chain.counts, chain.estimator) {
        (Some(counts), Some((_, kind))) => {
            let pose = sc.encoder.map_or(PoseSource::DeadReckoning, |e| e.pose);
            sc.encoder = Some(EncoderSpec { counts, pose });
            sc.estimator = Some(kind);
        }
        _ => {
            sc.encoder = None;
            sc.estimator = None;
        }
    }
    sc
}

/// The grid's results, chain-major: `results[c * controllers.len() + k]` is chain `c`
/// with controller `k`. Estimators invalid for the scene's control period (the
/// observer needs `bandwidth · T_c ≤ 1`) are left out of `chains`.
pub(crate) struct Grid {
    /// The chains run.
    pub chains: Vec<Chain>,
    /// The controllers run.
    pub controllers: Vec<String>,
    /// One summary per (chain, controller).
    pub results: Vec<Summary>,
}

impl Grid {
    fn at(&self, c: usize, k: usize) -> &Summary {
        &self.results[c * self.controllers.len() + k]
    }
}

/// Runs every controller of `controllers` on `base` (with that controller) through every
/// chain, in parallel.
pub(crate) fn grid(base: &Scenario, controllers: &[String]) -> anyhow::Result<Grid> {
    let period = base.sim.control_period();
    let chains: Vec<Chain> = chains()
        .into_iter()
        .filter(|c| c.estimator.is_none_or(|(_, k)| k.validate(period).is_ok()))
        .collect();
    let scenes: Vec<Scenario> = controllers
        .iter()
        .map(|n| base.with_controller(n))
        .collect::<Result<_, _>>()?;
    let jobs: Vec<(usize, usize)> = (0..chains.len())
        .flat_map(|c| (0..controllers.len()).map(move |k| (c, k)))
        .collect();
    let results = jobs
        .par_iter()
        .map(|&(c, k)| {
            run(
                &with_chain(&scenes[k], &chains[c]),
                RunOptions {
                    record: false,
                    ..RunOptions::default()
                },
            )
            .summary
        })
        .collect();
    Ok(Grid {
        chains,
        controllers: controllers.to_vec(),
        results,
    })
}

/// The grid as a markdown table (one row per chain and controller) and a generated
/// reading: per chain, the reaching controller with the least chattering.
pub(crate) fn table(g: &Grid) -> String {
    let mut w = String::from(
        "| measurement | controller | reached | time to goal (s) | peak torque (N m) | \
         chattering (N m/s) | control effort (N² m² s) | min clearance (m) | collisions |\n\
         |---|---|---|---:|---:|---:|---:|---:|---:|\n",
    );
    for (c, chain) in g.chains.iter().enumerate() {
        for (k, name) in g.controllers.iter().enumerate() {
            let m = g.at(c, k);
            let _ = writeln!(
                w,
                "| {} | {name} | {} | {} | {} | {} | {} | {} | {} |",
                chain.label(),
                if m.reached { "yes" } else { "no" },
                m.time_to_goal.map_or("–".to_string(), f3),
                f3(m.max_abs_torque),
                f3(m.chattering),
                f3(m.control_effort),
                f3(m.min_clearance),
                m.collisions
            );
        }
    }
    w.push('\n');
    let mut parts = Vec::new();
    for (c, chain) in g.chains.iter().enumerate() {
        let best = (0..g.controllers.len())
            .filter(|&k| g.at(c, k).reached)
            .min_by(|&a, &b| g.at(c, a).chattering.total_cmp(&g.at(c, b).chattering));
        parts.push(match best {
            Some(k) => format!(
                "{}: {} ({} N m/s)",
                chain.label(),
                g.controllers[k],
                f3(g.at(c, k).chattering)
            ),
            None => format!("{}: none reaches", chain.label()),
        });
    }
    let _ = writeln!(
        w,
        "**Least chattering among the controllers that reach the goal** (generated from the \
         table): {}.",
        parts.join("; ")
    );
    w
}

/// Section 9.1 of the report: the grid on the paper scene (footprint disc
/// [`FOOTPRINT`] m; 10 s with `fast`).
pub fn section(fast: bool) -> anyhow::Result<String> {
    let sets = vec![(
        "simulation.footprint_radius".to_string(),
        FOOTPRINT.to_string(),
    )];
    let mut base = scenario::from_str(scenario::PAPER_TOML, "paper", &sets)?;
    if fast {
        base.sim.duration = 10.0;
    }
    let names: Vec<String> = asgism_sim::controllers::compare_default()
        .iter()
        .map(|s| s.to_string())
        .collect();
    let g = grid(&base, &names)?;
    let mut w = String::new();
    writeln!(
        w,
        "### 9.1 Measured through encoders and a wheel-rate estimator\n"
    )?;
    writeln!(
        w,
        "Every controller of `asgism compare` on the paper scene ({} s, footprint disc {FOOTPRINT} m, the paper's disturbance), measured exactly or through quantised wheel encoders (pose by dead reckoning) and each wheel-rate estimator of `[sensors.estimator]` at its defaults (the observer at {bw} rad/s fed the commanded torque, the default with encoders; Levant's differentiator with L = 100 rad/s², implicit; the backward difference). One measurement chain per row group, the same for every controller; asg-ism-safe uses `lambda_encoders` with encoders (`docs/safe-variant.md`, Proposition 1′). The same table for any scene: `asgism compare --measurement`; models and units in [`effects.md`](effects.md).\n",
        base.sim.duration,
        bw = asgism_core::RECOMMENDED_BANDWIDTH
    )?;
    w.push_str(&table(&g));
    w.push('\n');
    Ok(w)
}
