//! `dwa`: dynamic window approach (Fox, Burgard, Thrun 1997) on the axle midpoint with a
//! wheel-rate PI torque loop, a baseline (the law: `asgism_core::control::dwa`). Table
//! `[controller.dwa]`.

use super::{ControllerConfig, ControllerSpec, Descriptor, Kind};
use crate::run::BoxedController;
use crate::scenario::file::ScenarioFile;
use crate::scenario::{Check, Scenario, ScenarioError};
use serde::{Deserialize, Serialize};
use asgism_core::{Dwa, DwaParams, Obstacle};

/// The registry entry.
pub const KIND: Kind = Kind {
    kind: "dwa",
    names: &[Descriptor {
        name: "dwa",
        label: "Dynamic window approach (Fox, Burgard, Thrun 1997) with a wheel-rate PI loop",
        select: &[("controller.kind", "dwa")],
        in_compare: true,
    }],
    validate,
};

/// The table type of `[controller.dwa]`.
pub type Table = DwaFile;

/// `[controller.dwa]`: dynamic window approach (Fox, Burgard, Thrun 1997) with a
/// wheel-rate PI torque loop.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DwaFile {
    /// Largest forward speed (m/s), > 0. Default 1.
    pub v_max: f64,
    /// Largest yaw rate (rad/s), > 0. Default 1.5.
    pub omega_max: f64,
    /// Forward acceleration of the window and of braking (m/s²), > 0. Default 1.
    pub accel: f64,
    /// Yaw acceleration of the window (rad/s²), > 0. Default 2.
    pub yaw_accel: f64,
    /// Re-planning period (s), > 0. Default 0.1.
    pub period: f64,
    /// Rollout horizon (s), > 0. Default 2.
    pub horizon: f64,
    /// Rollout check step (s), > 0. Default 0.1.
    pub rollout_step: f64,
    /// Number of speed samples in the window, 1 to 1000. Default 11.
    pub samples_v: usize,
    /// Number of yaw-rate samples in the window, 1 to 1000. Default 21.
    pub samples_omega: usize,
    /// Weight of the heading term, ≥ 0. Default 2.
    pub heading_weight: f64,
    /// Weight of the free-path-length term, ≥ 0. Default 0.2.
    pub clearance_weight: f64,
    /// Weight of the velocity term, ≥ 0. Default 0.2.
    pub velocity_weight: f64,
    /// Cap of the free path length (m), > 0. Default 2.
    pub clearance_cap: f64,
    /// Margin by which every obstacle is inflated (m), ≥ 0. Default 0.5.
    pub margin: f64,
    /// Proportional gain of the wheel-rate loop (s⁻¹), ≥ 0. Default 10.
    pub kp: f64,
    /// Integral gain of the wheel-rate loop (s⁻²), ≥ 0. Default 25.
    pub ki: f64,
}

impl Default for DwaFile {
    fn default() -> Self {
        let p = asgism_core::DwaParams::default();
        DwaFile {
            v_max: p.v_max,
            omega_max: p.omega_max,
            accel: p.accel,
            yaw_accel: p.yaw_accel,
            period: p.period,
            horizon: p.horizon,
            rollout_step: p.rollout_step,
            samples_v: p.samples_v,
            samples_omega: p.samples_omega,
            heading_weight: p.heading_weight,
            clearance_weight: p.clearance_weight,
            velocity_weight: p.velocity_weight,
            clearance_cap: p.clearance_cap,
            margin: p.margin,
            kp: p.kp,
            ki: p.ki,
        }
    }
}

/// A validated `dwa` configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spec {
    /// Law parameters.
    pub params: DwaParams,
}

impl ControllerConfig for Spec {
    fn name(&self) -> &'static str {
        "dwa"
    }
    fn sliding_dim(&self) -> usize {
        0
    }
    fn output_lookahead(&self) -> f64 {
        0.0
    }
    fn build(&self, sc: &Scenario) -> BoxedController {
        let obs: Vec<Obstacle> = sc.scene.obstacles().copied().collect();
        Box::new(Dwa::new(self.params, sc.nominal, sc.scene.goal, obs))
    }
}

fn validate(c: &Check, f: &ScenarioFile) -> Result<ControllerSpec, ScenarioError> {
    let d = &f.controller.dwa;
    let f = |n: &str| format!("controller.dwa.{n}");
    let params = DwaParams {
        v_max: c.positive(&f("v_max"), d.v_max)?,
        omega_max: c.positive(&f("omega_max"), d.omega_max)?,
        accel: c.positive(&f("accel"), d.accel)?,
        yaw_accel: c.positive(&f("yaw_accel"), d.yaw_accel)?,
        period: c.positive(&f("period"), d.period)?,
        horizon: c.positive(&f("horizon"), d.horizon)?,
        rollout_step: c.positive(&f("rollout_step"), d.rollout_step)?,
        samples_v: c.count(&f("samples_v"), d.samples_v, 1000)?,
        samples_omega: c.count(&f("samples_omega"), d.samples_omega, 1000)?,
        heading_weight: c.non_negative(&f("heading_weight"), d.heading_weight)?,
        clearance_weight: c.non_negative(&f("clearance_weight"), d.clearance_weight)?,
        velocity_weight: c.non_negative(&f("velocity_weight"), d.velocity_weight)?,
        clearance_cap: c.positive(&f("clearance_cap"), d.clearance_cap)?,
        margin: c.non_negative(&f("margin"), d.margin)?,
        kp: c.non_negative(&f("kp"), d.kp)?,
        ki: c.non_negative(&f("ki"), d.ki)?,
    };
    if params.horizon / params.rollout_step > 1e4 {
        return Err(c.fail(
            &f("rollout_step"),
            params.rollout_step,
            &format!(
                "gives more than 10000 check points over controller.dwa.horizon = {}",
                params.horizon
            ),
        ));
    }
    Ok(ControllerSpec::new(Spec { params }))
}
