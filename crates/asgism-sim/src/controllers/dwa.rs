//! `dwa`: dynamic window approach (Fox, Burgard, Thrun 1997) on the axle midpoint with a
//! wheel-rate PI torque loop, a baseline (the law: `asgism_core::control::dwa`), with
//! PythonRobotics' objective by default and asgism's 2026 one as `objective =
//! "fox1997"`. Table `[controller.dwa]`.

use super::{ControllerConfig, ControllerSpec, Kind};
use crate::run::BoxedController;
use crate::scenario::file::ScenarioFile;
use crate::scenario::{Check, Scenario, ScenarioError};
use asgism_core::control::dwa::DwaObjective;
use asgism_core::{Dwa, DwaParams, Obstacle};

/// The registry entry.
pub const KIND: Kind = kind!(
    "dwa",
    validate,
    label = "Dynamic window approach (Fox, Burgard, Thrun 1997; PythonRobotics objective) with a wheel-rate PI loop",
    cost_rank = 3,
    builds_plan = false,
);

/// The table type of `[controller.dwa]`: the core's [`DwaParams`] itself (its keys,
/// units and defaults are documented there; `objective` is `pythonrobotics` or
/// `fox1997`), so every parameter is defined once.
pub type Table = DwaParams;

/// A validated `dwa` configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spec {
    /// Law parameters.
    pub params: DwaParams,
}

impl ControllerConfig for Spec {
    fn name(&self) -> &'static str {
        KIND.kind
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
    let objective = d.objective;
    let v_min = c.finite(&f("v_min"), d.v_min)?;
    if v_min > 0.0 {
        return Err(c.fail(&f("v_min"), v_min, "must be ≤ 0 (the vehicle must be able to stop)"));
    }
    let params = DwaParams {
        objective,
        v_min,
        v_resolution: c.positive(&f("v_resolution"), d.v_resolution)?,
        yaw_rate_resolution: c.positive(&f("yaw_rate_resolution"), d.yaw_rate_resolution)?,
        to_goal_cost_gain: c.non_negative(&f("to_goal_cost_gain"), d.to_goal_cost_gain)?,
        speed_cost_gain: c.non_negative(&f("speed_cost_gain"), d.speed_cost_gain)?,
        obstacle_cost_gain: c.non_negative(&f("obstacle_cost_gain"), d.obstacle_cost_gain)?,
        stuck_threshold: c.non_negative(&f("stuck_threshold"), d.stuck_threshold)?,
        stop_radius: c.non_negative(&f("stop_radius"), d.stop_radius)?,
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
    let window = (2.0 * params.accel * params.period / params.v_resolution + 1.0)
        * (2.0 * params.yaw_accel * params.period / params.yaw_rate_resolution + 1.0);
    if params.objective == DwaObjective::PythonRobotics && window > 1e5 {
        return Err(c.fail(
            &f("v_resolution"),
            params.v_resolution,
            &format!(
                "with controller.dwa.yaw_rate_resolution = {} gives more than 100000 samples per window",
                params.yaw_rate_resolution
            ),
        ));
    }
    // The core's own rules (the checks above already name each field in the file).
    params.validate().map_err(|e| c.param("controller.dwa.", &[], e))?;
    Ok(ControllerSpec::new(Spec { params }))
}
