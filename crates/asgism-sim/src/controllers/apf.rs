//! `apf`: artificial potential field (Khatib 1986) on the look-ahead point, a baseline
//! (the law: `asgism_core::control::apf`). Table `[controller.apf]`.

use super::{lookahead, ControllerConfig, ControllerSpec, Kind, BASELINE_LOOKAHEAD};
use crate::run::BoxedController;
use crate::scenario::file::ScenarioFile;
use crate::scenario::{Check, Scenario, ScenarioError};
use serde::{Deserialize, Serialize};
use asgism_core::{Apf, ApfParams, LookAhead, Obstacle};

/// The registry entry.
pub const KIND: Kind = kind!(
    "apf",
    validate,
    label = "Artificial potential field (Khatib 1986) on the look-ahead point",
    cost_rank = 2,
    builds_plan = false,
);

/// The table type of `[controller.apf]`.
pub type Table = ApfFile;

/// `[controller.apf]`: artificial potential field (Khatib 1986) on the look-ahead point.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ApfFile {
    /// Look-ahead distance `ℓ` of the controlled point (m), ≠ 0. Default 0.15: below the
    /// default goal tolerance 0.5 m, so that parking the point on the goal brings the
    /// axle midpoint (`ℓ` behind it) within the tolerance.
    pub lookahead: f64,
    /// Attractive stiffness `k_p` (s⁻²), > 0. Default 1.
    pub kp: f64,
    /// Attractive damping `k_v` (s⁻¹), > 0. Default 2.
    pub kv: f64,
    /// Speed limit of the attraction `v_max` (m/s), > 0. Default 1.
    pub v_max: f64,
    /// Repulsive gain `η` (m⁴/s²), ≥ 0. Default 0.5.
    pub eta: f64,
    /// Influence distance `ρ₀` (m), > 0. Default 1.5.
    pub influence: f64,
    /// Margin by which every obstacle is inflated (m), ≥ 0. Default 0.5.
    pub margin: f64,
}

impl Default for ApfFile {
    fn default() -> Self {
        let p = asgism_core::ApfParams::default();
        ApfFile {
            lookahead: BASELINE_LOOKAHEAD,
            kp: p.kp,
            kv: p.kv,
            v_max: p.v_max,
            eta: p.eta,
            influence: p.influence,
            margin: p.margin,
        }
    }
}

/// A validated `apf` configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spec {
    /// Look-ahead distance `ℓ` of the controlled point (m).
    pub lookahead: f64,
    /// Law parameters.
    pub params: ApfParams,
}

impl ControllerConfig for Spec {
    fn name(&self) -> &'static str {
        KIND.kind
    }
    fn sliding_dim(&self) -> usize {
        0
    }
    fn output_lookahead(&self) -> f64 {
        self.lookahead
    }
    fn build(&self, sc: &Scenario) -> BoxedController {
        let obs: Vec<Obstacle> = sc.scene.obstacles().copied().collect();
        Box::new(Apf::new(
            self.params,
            sc.nominal,
            LookAhead { l: self.lookahead },
            sc.scene.goal,
            obs,
        ))
    }
}

fn validate(c: &Check, f: &ScenarioFile) -> Result<ControllerSpec, ScenarioError> {
    let a = &f.controller.apf;
    let f = |n: &str| format!("controller.apf.{n}");
    let params = ApfParams {
        kp: a.kp,
        kv: a.kv,
        v_max: a.v_max,
        eta: a.eta,
        influence: a.influence,
        margin: a.margin,
    };
    params
        .validate()
        .map_err(|e| c.param("controller.apf.", &[], e))?;
    let lookahead = lookahead(c, &f("lookahead"), a.lookahead)?;
    Ok(ControllerSpec::new(Spec { lookahead, params }))
}
