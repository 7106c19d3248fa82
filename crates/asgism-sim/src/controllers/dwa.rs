//! `dwa`: dynamic window approach (Fox, Burgard, Thrun 1997) on the axle midpoint with a
//! wheel-rate PI torque loop, a baseline (the law: `asgism_core::control::dwa`), with
//! PythonRobotics' objective by default and asgism's 2026 one as `objective =
//! "fox1997"`. Table `[controller.dwa]`.

use super::{ControllerConfig, ControllerSpec, Descriptor, Kind};
use crate::run::BoxedController;
use crate::scenario::file::ScenarioFile;
use crate::scenario::{Check, Scenario, ScenarioError};
use serde::{Deserialize, Serialize};
use asgism_core::control::dwa::DwaObjective;
use asgism_core::{Dwa, DwaParams, Obstacle};

/// The registry entry.
pub const KIND: Kind = Kind {
    kind: "dwa",
    names: &[Descriptor {
        name: "dwa",
        label: "Dynamic window approach (Fox, Burgard, Thrun 1997; PythonRobotics objective) with a wheel-rate PI loop",
        select: &[("controller.kind", "dwa")],
        in_compare: true,
    }],
    validate,
};

/// The table type of `[controller.dwa]`.
pub type Table = DwaFile;

/// `[controller.dwa]`: dynamic window approach (Fox, Burgard, Thrun 1997) with a
/// wheel-rate PI torque loop.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DwaFile {
    /// Objective: `pythonrobotics` (PythonRobotics' `dynamic_window_approach.py`) or
    /// `fox1997` (asgism's until 2026; with `horizon = 2`, `margin = 0.5` it reproduces
    /// those runs). Default `pythonrobotics`.
    pub objective: String,
    /// Largest forward speed (m/s), > 0. Default 1.
    pub v_max: f64,
    /// Smallest forward speed (m/s), ≤ 0 (`pythonrobotics`). Default −0.5.
    pub v_min: f64,
    /// Largest yaw rate (rad/s), > 0. Default 1.5.
    pub omega_max: f64,
    /// Forward acceleration of the window and of braking (m/s²), > 0. Default 1.
    pub accel: f64,
    /// Yaw acceleration of the window (rad/s²), > 0. Default 2.
    pub yaw_accel: f64,
    /// Re-planning period (s), > 0. Default 0.1.
    pub period: f64,
    /// Rollout horizon (s), > 0. Default 3.
    pub horizon: f64,
    /// Rollout step (s), > 0. Default 0.1.
    pub rollout_step: f64,
    /// Speed resolution of the window (m/s), > 0 (`pythonrobotics`). Default 0.02.
    pub v_resolution: f64,
    /// Yaw-rate resolution of the window (rad/s), > 0 (`pythonrobotics`). Default 0.02.
    pub yaw_rate_resolution: f64,
    /// Gain of the goal-heading cost (1/rad), ≥ 0 (`pythonrobotics`). Default 0.15.
    pub to_goal_cost_gain: f64,
    /// Gain of the speed cost (s/m), ≥ 0 (`pythonrobotics`). Default 1.
    pub speed_cost_gain: f64,
    /// Gain of the inverse-clearance cost (m), ≥ 0 (`pythonrobotics`). Default 1.
    pub obstacle_cost_gain: f64,
    /// Stuck threshold on the speeds (m/s), ≥ 0 (`pythonrobotics`). Default 0.001.
    pub stuck_threshold: f64,
    /// Within this distance of the goal the command is zero (m), ≥ 0
    /// (`pythonrobotics`). Default 0.25.
    pub stop_radius: f64,
    /// Number of speed samples in the window, 1 to 1000 (`fox1997`). Default 11.
    pub samples_v: usize,
    /// Number of yaw-rate samples in the window, 1 to 1000 (`fox1997`). Default 21.
    pub samples_omega: usize,
    /// Weight of the heading term, ≥ 0 (`fox1997`). Default 2.
    pub heading_weight: f64,
    /// Weight of the free-path-length term, ≥ 0 (`fox1997`). Default 0.2.
    pub clearance_weight: f64,
    /// Weight of the speed term, ≥ 0 (`fox1997`). Default 0.2.
    pub velocity_weight: f64,
    /// Cap of the free path length (m), > 0 (`fox1997`). Default 2.
    pub clearance_cap: f64,
    /// Collision radius around the axle midpoint (`pythonrobotics`' robot radius; the
    /// obstacle inflation of `fox1997`) (m), ≥ 0. Default 0.3.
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
            objective: p.objective.name().into(),
            v_max: p.v_max,
            v_min: p.v_min,
            v_resolution: p.v_resolution,
            yaw_rate_resolution: p.yaw_rate_resolution,
            to_goal_cost_gain: p.to_goal_cost_gain,
            speed_cost_gain: p.speed_cost_gain,
            obstacle_cost_gain: p.obstacle_cost_gain,
            stuck_threshold: p.stuck_threshold,
            stop_radius: p.stop_radius,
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
    let objective = match c.one_of(&f("objective"), &d.objective, &["pythonrobotics", "fox1997"])? {
        "fox1997" => DwaObjective::Fox1997,
        _ => DwaObjective::PythonRobotics,
    };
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
