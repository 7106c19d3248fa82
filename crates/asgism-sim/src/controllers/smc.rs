//! `smc`: conventional sliding mode with a reaching phase on the look-ahead point, a
//! baseline (the law: `asgism_core::control::smc`). Table `[controller.smc]`.

use super::{lookahead, ControllerConfig, ControllerSpec, Kind, BASELINE_LOOKAHEAD};
use crate::run::BoxedController;
use crate::scenario::file::ScenarioFile;
use crate::scenario::{Check, Scenario, ScenarioError};
use serde::{Deserialize, Serialize};
use asgism_core::{LookAhead, Smc, SmcParams, Switching};

/// The registry entry.
pub const KIND: Kind = kind!(
    "smc",
    validate,
    label = "Conventional sliding mode with a reaching phase (no integral term, no obstacles)",
    cost_rank = 0,
    builds_plan = false,
);

/// The table type of `[controller.smc]`.
pub type Table = SmcFile;

/// `[controller.smc]`: conventional sliding mode with a reaching phase on the look-ahead
/// point (no integral term, no obstacles).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SmcFile {
    /// Look-ahead distance `ℓ` of the controlled point (m), ≠ 0. Default 0.15: below the
    /// default goal tolerance 0.5 m, so that parking the point on the goal brings the
    /// axle midpoint (`ℓ` behind it) within the tolerance.
    pub lookahead: f64,
    /// Surface slope `λ` of `s = ė + λe` (s⁻¹), > 0. Default 0.5.
    pub lambda: f64,
    /// Speed limit of the surface (m/s), ≥ 0; 0 = none. Default 1.
    pub v_max: f64,
    /// Disturbance bound `F⁺` in the gain `k = ‖J D⁻¹ Jᵀ‖F⁺ + ρ₀` (N m), ≥ 0. Default 10.
    pub f_plus: f64,
    /// Reaching margin `ρ₀` of the gain (m/s²), ≥ 0. Default 1.
    pub rho0: f64,
    /// `sign` or `saturation`. Default `sign`.
    pub switching: String,
    /// Boundary-layer width for `saturation` (m/s, the units of `s`), > 0. Default 0.05.
    pub boundary_layer: f64,
}

impl Default for SmcFile {
    fn default() -> Self {
        let p = asgism_core::SmcParams::default();
        SmcFile {
            lookahead: BASELINE_LOOKAHEAD,
            lambda: p.lambda,
            v_max: p.v_max,
            f_plus: p.f_plus,
            rho0: p.rho0,
            switching: "sign".into(),
            boundary_layer: 0.05,
        }
    }
}

/// A validated `smc` configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spec {
    /// Look-ahead distance `ℓ` of the controlled point (m).
    pub lookahead: f64,
    /// Law parameters.
    pub params: SmcParams,
}

impl ControllerConfig for Spec {
    fn name(&self) -> &'static str {
        KIND.kind
    }
    fn sliding_dim(&self) -> usize {
        2
    }
    fn output_lookahead(&self) -> f64 {
        self.lookahead
    }
    fn build(&self, sc: &Scenario) -> BoxedController {
        Box::new(Smc::new(
            self.params,
            sc.nominal,
            LookAhead { l: self.lookahead },
            sc.scene.goal,
        ))
    }
}

fn validate(c: &Check, f: &ScenarioFile) -> Result<ControllerSpec, ScenarioError> {
    let m = &f.controller.smc;
    let f = |n: &str| format!("controller.smc.{n}");
    let switching = match c.one_of(&f("switching"), &m.switching, &["sign", "saturation"])? {
        "sign" => Switching::Sign,
        _ => Switching::Saturation {
            width: m.boundary_layer,
        },
    };
    let params = SmcParams {
        lambda: m.lambda,
        v_max: m.v_max,
        f_plus: m.f_plus,
        rho0: m.rho0,
        switching,
    };
    params.validate().map_err(|e| {
        c.param(
            "controller.smc.",
            &[("switching.width", "boundary_layer")],
            e,
        )
    })?;
    let lookahead = lookahead(c, &f("lookahead"), m.lookahead)?;
    Ok(ControllerSpec::new(Spec { lookahead, params }))
}
