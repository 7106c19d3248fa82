//! `cbf`: control-barrier-function safety filter (Ames et al. 2017) over a PD law on
//! the look-ahead point, a baseline (the law: `asgism_baselines::cbf`). Table
//! `[controller.cbf]`.

use super::{lookahead, ControllerConfig, ControllerSpec, Kind, BASELINE_LOOKAHEAD};
use crate::run::BoxedController;
use crate::scenario::file::ScenarioFile;
use crate::scenario::{Check, Scenario, ScenarioError};
use serde::{Deserialize, Serialize};
use asgism_baselines::{Cbf, CbfParams};
use asgism_core::{LookAhead, Obstacle};

/// The registry entry.
pub const KIND: Kind = kind!(
    "cbf",
    validate,
    label = "Control-barrier-function QP filter (Ames et al. 2017) over a PD law",
    cost_rank = 1,
    builds_plan = false,
);

/// The table type of `[controller.cbf]`.
pub type Table = CbfFile;

/// `[controller.cbf]`: control-barrier-function safety filter (Ames et al. 2017) over a
/// PD law, on the look-ahead point.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CbfFile {
    /// Look-ahead distance `ℓ` of the controlled point (m), ≠ 0. Default 0.15: below the
    /// default goal tolerance 0.5 m, so that parking the point on the goal brings the
    /// axle midpoint (`ℓ` behind it) within the tolerance.
    pub lookahead: f64,
    /// Nominal stiffness `k_p` (s⁻²), > 0. Default 1.
    pub kp: f64,
    /// Nominal damping `k_v` (s⁻¹), > 0. Default 2.
    pub kv: f64,
    /// Speed limit of the nominal law `v_max` (m/s), > 0. Default 1.
    pub v_max: f64,
    /// `k₀` of `ḧ + k₁ḣ + k₀h ≥ 0` (s⁻²), > 0. Default 1.
    pub k0: f64,
    /// `k₁` of `ḧ + k₁ḣ + k₀h ≥ 0` (s⁻¹), > 0, with `k₁² ≥ 4k₀` (real poles). Default 2.
    pub k1: f64,
    /// Margin by which every obstacle is inflated (m), ≥ 0. Default 0.5.
    pub margin: f64,
    /// Bound on each component of the look-ahead acceleration (m/s²), ≥ 0; 0 = none.
    /// Default 0.
    pub accel_limit: f64,
}

impl Default for CbfFile {
    fn default() -> Self {
        let p = asgism_baselines::CbfParams::default();
        CbfFile {
            lookahead: BASELINE_LOOKAHEAD,
            kp: p.kp,
            kv: p.kv,
            v_max: p.v_max,
            k0: p.k0,
            k1: p.k1,
            margin: p.margin,
            accel_limit: p.accel_limit,
        }
    }
}

/// A validated `cbf` configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spec {
    /// Look-ahead distance `ℓ` of the controlled point (m).
    pub lookahead: f64,
    /// Law parameters.
    pub params: CbfParams,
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
        // A map as its convex rectangles: the QP needs one constraint per convex piece
        // (a single barrier on the distance to the union keeps only the nearest wall
        // of a concave corner; docs/maps.md).
        let mut obs: Vec<Obstacle> = Vec::new();
        for o in sc.scene.obstacles() {
            o.for_each_part(&mut |part| obs.push(*part));
        }
        Box::new(Cbf::new(
            self.params,
            sc.nominal,
            LookAhead { l: self.lookahead },
            sc.scene.goal,
            obs,
        ))
    }
}

fn validate(c: &Check, f: &ScenarioFile) -> Result<ControllerSpec, ScenarioError> {
    let b = &f.controller.cbf;
    let f = |n: &str| format!("controller.cbf.{n}");
    let params = CbfParams {
        kp: b.kp,
        kv: b.kv,
        v_max: b.v_max,
        k0: b.k0,
        k1: b.k1,
        margin: b.margin,
        accel_limit: b.accel_limit,
    };
    params
        .validate()
        .map_err(|e| c.param("controller.cbf.", &[], e))?;
    let lookahead = lookahead(c, &f("lookahead"), b.lookahead)?;
    Ok(ControllerSpec::new(Spec { lookahead, params }))
}
