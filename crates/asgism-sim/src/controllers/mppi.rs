//! `mppi`: model predictive path integral control as Nav2's `nav2_mppi_controller`
//! (Williams et al.; the law: `asgism_baselines::mppi`), over the fast-marching plan of
//! `plan-track`, tracked by the wheel-rate PI loop. Table `[controller.mppi]`.
//!
//! The plan is `plan-track`'s ([`plan_track::Spec::plan_params_for`] with this table's
//! `body_radius`, `margin`, `plan_step`, `padding`): built when the controller is, the
//! path descended from the measured start at every reset. Without a path the run ends
//! with the status `no_path` at the first update. The critics' thresholds and offsets
//! are Nav2's defaults (`asgism_baselines::MppiParams`).

use super::{plan_track, ControllerConfig, ControllerSpec, Kind};
use crate::run::BoxedController;
use crate::scenario::file::ScenarioFile;
use crate::scenario::{Check, Scenario, ScenarioError};
use asgism_baselines::{InitialRates, Mppi, MppiParams};
use asgism_core::{ControlError, Controller, Diagnostics, Obstacle, PlanTrackParams, State};
use asgism_nav::Plan;
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

/// The registry entry.
pub const KIND: Kind = kind!(
    "mppi",
    validate,
    label = "Model predictive path integral control (Williams et al.; Nav2's critics) over the fast-marching plan, with a wheel-rate PI loop",
    cost_rank = 3,
    builds_plan = true,
);

/// The table type of `[controller.mppi]`.
pub type Table = MppiFile;

/// `[controller.mppi]`: MPPI (Nav2's parameter names where they exist).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MppiFile {
    /// Sampled sequences per re-plan, 1 to 100000. Default 2000.
    pub batch_size: usize,
    /// Steps per sequence, 1 to 1000, ≥ period / model_dt. Default 56.
    pub time_steps: usize,
    /// Step of the prediction model (s), > 0. Default 0.05.
    pub model_dt: f64,
    /// Re-planning period (s), > 0. Default 1/30 (Nav2's 30 Hz).
    pub period: f64,
    /// Temperature of the weights, > 0. Default 0.3.
    pub temperature: f64,
    /// Weight of the control cost, ≥ 0. Default 0.015.
    pub gamma: f64,
    /// Standard deviation of the speed noise (m/s), > 0. Default 0.2.
    pub vx_std: f64,
    /// Standard deviation of the yaw-rate noise (rad/s), > 0. Default 0.4.
    pub wz_std: f64,
    /// Largest forward speed (m/s), > 0. Default 1.
    pub vx_max: f64,
    /// Smallest speed (m/s), ≤ 0. Default −0.35.
    pub vx_min: f64,
    /// Largest yaw rate (rad/s), > 0. Default 1.5.
    pub wz_max: f64,
    /// Largest speed change per second (m/s²), > 0. Default 1.
    pub ax_max: f64,
    /// Largest yaw-rate change per second (rad/s²), > 0. Default 2.
    pub az_max: f64,
    /// Savitzky–Golay smoothing of the sequence. Default true.
    pub smoothing: bool,
    /// Seed of the noise. Default 0.
    pub seed: u64,
    /// Collision radius of the cost critic around the axle midpoint (m), > 0.
    /// Default 0.3.
    pub inscribed_radius: f64,
    /// Distance from an obstacle beyond which the inflation cost is 0 (m),
    /// ≥ inscribed_radius. Default 0.7.
    pub inflation_radius: f64,
    /// Decay rate of the inflation cost (1/m), ≥ 0. Default 3.
    pub cost_scaling_factor: f64,
    /// Spacing of the cost critic's distance grid (m), > 0. Default 0.05.
    pub grid_step: f64,
    /// Weight of the cost (obstacle) critic, ≥ 0. Default 3.81.
    pub cost_weight: f64,
    /// Weight of the goal critic, ≥ 0. Default 5.
    pub goal_weight: f64,
    /// Weight of the path-follow critic, ≥ 0. Default 5.
    pub path_follow_weight: f64,
    /// Weight of the path-align critic, ≥ 0. Default 10.
    pub path_align_weight: f64,
    /// Weight of the prefer-forward critic, ≥ 0. Default 5.
    pub prefer_forward_weight: f64,
    /// Weight of the constraint critic, ≥ 0. Default 4.
    pub constraint_weight: f64,
    /// Radius of the body disc for the plan (m), > 0. Default 0.2.
    pub body_radius: f64,
    /// Clearance kept beyond the body disc by the plan (m), ≥ 0. Default 0.15.
    pub margin: f64,
    /// Spacing of the planning grid and step of the path (m), > 0 and ≤ body_radius.
    /// Default 0.05.
    pub plan_step: f64,
    /// Free border of the planning grid around the scene (m), ≥ 0. Default 3.
    pub padding: f64,
    /// Proportional gain of the wheel-rate loop (s⁻¹), ≥ 0. Default 10.
    pub kp: f64,
    /// Integral gain of the wheel-rate loop (s⁻²), ≥ 0. Default 25.
    pub ki: f64,
    /// The rates a re-plan starts from: `"reference"` (the wheel loop's reference, the
    /// default) or `"measured"` (the measured wheel rates, as Nav2 reads odometry).
    pub initial_rates: InitialRatesFile,
}

/// `initial_rates` of `[controller.mppi]` ([`InitialRates`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum InitialRatesFile {
    /// [`InitialRates::Reference`].
    Reference,
    /// [`InitialRates::Measured`].
    Measured,
}

impl From<InitialRatesFile> for InitialRates {
    fn from(f: InitialRatesFile) -> Self {
        match f {
            InitialRatesFile::Reference => InitialRates::Reference,
            InitialRatesFile::Measured => InitialRates::Measured,
        }
    }
}

impl From<InitialRates> for InitialRatesFile {
    fn from(r: InitialRates) -> Self {
        match r {
            InitialRates::Reference => InitialRatesFile::Reference,
            InitialRates::Measured => InitialRatesFile::Measured,
        }
    }
}

impl Default for MppiFile {
    fn default() -> Self {
        let p = MppiParams::default();
        let t = plan_track::PlanTrackFile::default();
        MppiFile {
            batch_size: p.batch_size,
            time_steps: p.time_steps,
            model_dt: p.model_dt,
            period: p.period,
            temperature: p.temperature,
            gamma: p.gamma,
            vx_std: p.vx_std,
            wz_std: p.wz_std,
            vx_max: p.vx_max,
            vx_min: p.vx_min,
            wz_max: p.wz_max,
            ax_max: p.ax_max,
            az_max: p.az_max,
            smoothing: p.smoothing,
            seed: p.seed,
            inscribed_radius: p.inscribed_radius,
            inflation_radius: p.inflation_radius,
            cost_scaling_factor: p.cost_scaling_factor,
            grid_step: p.grid_step,
            cost_weight: p.cost_weight,
            goal_weight: p.goal_weight,
            path_follow_weight: p.path_follow_weight,
            path_align_weight: p.path_align_weight,
            prefer_forward_weight: p.prefer_forward_weight,
            constraint_weight: p.constraint_weight,
            body_radius: t.body_radius,
            margin: t.margin,
            plan_step: t.grid_step,
            padding: t.padding,
            kp: p.kp,
            ki: p.ki,
            initial_rates: p.initial_rates.into(),
        }
    }
}

/// A validated `mppi` configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spec {
    /// Law parameters.
    pub params: MppiParams,
    /// The plan's settings (`plan-track`'s, whose law parameters are unused).
    pub plan: plan_track::Spec,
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
        let include = [sc.scene.start];
        let plan = Plan::new(
            &obs,
            &sc.scene.goal,
            &include,
            &self.plan.plan_params_for(sc),
        );
        let law = Mppi::new(self.params, sc.nominal, &obs, sc.scene.goal, &include);
        Box::new(MppiController { plan, law })
    }
}

/// The boxed `mppi` controller: the plan and the law.
#[derive(Clone, Debug)]
pub struct MppiController {
    plan: Plan,
    law: Mppi,
}

impl MppiController {
    /// The law.
    pub fn law(&self) -> &Mppi {
        &self.law
    }
}

impl Controller for MppiController {
    /// Descends the plan from the measured position (an empty path if none reaches the
    /// goal, which makes the first update report [`ControlError::NoPath`]) and resets
    /// the law.
    fn reset(&mut self, t0: f64, meas: &State) {
        let a = Vector2::new(meas.q[0], meas.q[1]);
        let goal = self.plan.goal();
        let mut path = Vec::new();
        if self.plan.reach(&a).exists() {
            path = self.plan.extract_path(&a, self.plan.spec().h, 1_000_000);
            if path.last() != Some(&goal) {
                path.clear();
            }
        }
        self.law.set_path(&path);
        self.law.reset(t0, meas);
    }
    fn update(&mut self, t: f64, meas: &State) -> Result<Vector2<f64>, ControlError> {
        self.law.update(t, meas)
    }
    fn diagnostics(&self) -> Diagnostics {
        self.law.diagnostics()
    }
}

fn validate(c: &Check, f: &ScenarioFile) -> Result<ControllerSpec, ScenarioError> {
    let d = &f.controller.mppi;
    let name = |n: &str| format!("controller.mppi.{n}");
    let params = MppiParams {
        batch_size: d.batch_size,
        time_steps: d.time_steps,
        model_dt: d.model_dt,
        period: d.period,
        temperature: d.temperature,
        gamma: d.gamma,
        vx_std: d.vx_std,
        wz_std: d.wz_std,
        vx_max: d.vx_max,
        vx_min: d.vx_min,
        wz_max: d.wz_max,
        ax_max: d.ax_max,
        az_max: d.az_max,
        smoothing: d.smoothing,
        seed: d.seed,
        inscribed_radius: d.inscribed_radius,
        inflation_radius: d.inflation_radius,
        cost_scaling_factor: d.cost_scaling_factor,
        grid_step: d.grid_step,
        cost_weight: d.cost_weight,
        goal_weight: d.goal_weight,
        path_follow_weight: d.path_follow_weight,
        path_align_weight: d.path_align_weight,
        prefer_forward_weight: d.prefer_forward_weight,
        constraint_weight: d.constraint_weight,
        kp: d.kp,
        ki: d.ki,
        initial_rates: d.initial_rates.into(),
        ..MppiParams::default()
    };
    params
        .validate()
        .map_err(|e| c.param("controller.mppi.", &[], e))?;
    let body_radius = c.positive(&name("body_radius"), d.body_radius)?;
    let margin = c.non_negative(&name("margin"), d.margin)?;
    let grid_step = c.positive(&name("plan_step"), d.plan_step)?;
    if grid_step > body_radius {
        return Err(c.fail(
            &name("plan_step"),
            grid_step,
            &format!("must be ≤ controller.mppi.body_radius = {body_radius} (a coarser grid cannot resolve the body's clearance)"),
        ));
    }
    let padding = c.non_negative(&name("padding"), d.padding)?;
    Ok(ControllerSpec::new(Spec {
        params,
        plan: plan_track::Spec {
            params: PlanTrackParams::default(),
            body_radius,
            margin,
            grid_step,
            padding,
        },
    }))
}
