//! `plan-track`: a global path over the obstacles inflated by the body radius plus a
//! margin, computed once per run, tracked by regulated pure pursuit through the
//! wheel-rate PI loop (the law: `asgism_core::control::plan_track`). Table
//! `[controller.plan_track]`.
//!
//! The path comes from the planning crate `asgism-nav`: the geodesic distance field `T`
//! to the goal by fast marching on a grid of spacing `grid_step` over the obstacles
//! inflated by `body_radius + margin` ([`Plan`]), descended from the measured start
//! ([`Plan::extract_path`], step `grid_step`). The connectivity of the same grid for the
//! disc of radius `body_radius + margin` decides whether a path exists; if not (or if the
//! descent does not reach the goal), the run ends with the status `no_path`
//! ([`ControlError::NoPath`]) at the first update, before the vehicle moves.
//!
//! The law sees the scenario's obstacles: it checks the arc to its look-ahead point for
//! the body disc `body_radius` plus `collision_margin` and slows down within
//! `proximity_distance` of them (regulated pure pursuit, Macenski et al. 2023).

use super::{ControllerConfig, ControllerSpec, Kind};
use crate::run::BoxedController;
use crate::scenario::file::ScenarioFile;
use crate::scenario::{Check, Scenario, ScenarioError};
use asgism_core::{
    ControlError, Controller, Diagnostics, DiffDriveParams, Obstacle, PlanTrack, PlanTrackParams,
    State,
};
use asgism_nav::reach::Reach;
use asgism_nav::{Plan, PlanParams};
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

/// The registry entry.
pub const KIND: Kind = kind!(
    "plan-track",
    validate,
    label = "Global path (fast marching over the inflated obstacles) tracked by regulated pure pursuit",
    cost_rank = 2,
    builds_plan = true,
);

/// The table type of `[controller.plan_track]`.
pub type Table = PlanTrackFile;

/// `[controller.plan_track]`: a global path tracked by regulated pure pursuit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlanTrackFile {
    /// Largest look-ahead distance of pure pursuit (m), > 0 and ≥ `min_look_ahead`.
    /// Default 0.6.
    pub look_ahead: f64,
    /// Smallest look-ahead distance (m), > 0. Default 0.3.
    pub min_look_ahead: f64,
    /// Look-ahead time (s), ≥ 0: the look-ahead is speed × time, clamped to
    /// [`min_look_ahead`, `look_ahead`]. Default 1.2.
    pub look_ahead_time: f64,
    /// Below this radius of the pursuit arc the speed is scaled by radius / it (m),
    /// ≥ 0 (0: off). Default 0.9.
    pub min_turn_radius: f64,
    /// Floor of the regulated speed (m/s), ≥ 0. Default 0.25.
    pub min_speed: f64,
    /// Below this body clearance the speed is scaled by clearance / it (m), ≥ 0
    /// (0: off). Default 0.3.
    pub proximity_distance: f64,
    /// Clearance the arc to the look-ahead point must keep beyond the body disc (m),
    /// ≥ 0. Default 0.05.
    pub collision_margin: f64,
    /// Largest forward speed (m/s), > 0. Default 1.
    pub v_max: f64,
    /// Largest yaw rate (rad/s), > 0. Default 1.5.
    pub omega_max: f64,
    /// Forward acceleration (m/s²), > 0. Default 1.
    pub accel: f64,
    /// Yaw acceleration (rad/s²), > 0. Default 2.
    pub yaw_accel: f64,
    /// Heading error to the look-ahead point above which the vehicle rotates in place
    /// (rad), ≥ 0. Default π/4 ≈ 0.785.
    pub rotate_threshold: f64,
    /// Within this distance of the goal the speed target is zero (m), ≥ 0. Default 0.05.
    pub stop_radius: f64,
    /// Radius of the vehicle's body disc for the plan and the law's collision check
    /// (m), > 0. Default 0.2.
    pub body_radius: f64,
    /// Clearance kept beyond the body disc by the plan (m), ≥ 0. Default 0.15.
    pub margin: f64,
    /// Spacing of the planning grid and step of the extracted path (m), > 0 and
    /// ≤ `body_radius`. Default 0.05.
    pub grid_step: f64,
    /// Free border of the planning grid around the scene (m), ≥ 0. Default 3.
    pub padding: f64,
    /// Proportional gain of the wheel-rate loop (s⁻¹), ≥ 0. Default 10.
    pub kp: f64,
    /// Integral gain of the wheel-rate loop (s⁻²), ≥ 0. Default 25.
    pub ki: f64,
}

impl Default for PlanTrackFile {
    fn default() -> Self {
        let p = PlanTrackParams::default();
        PlanTrackFile {
            look_ahead: p.look_ahead,
            min_look_ahead: p.min_look_ahead,
            look_ahead_time: p.look_ahead_time,
            min_turn_radius: p.min_turn_radius,
            min_speed: p.min_speed,
            proximity_distance: p.proximity_distance,
            collision_margin: p.collision_margin,
            v_max: p.v_max,
            omega_max: p.omega_max,
            accel: p.accel,
            yaw_accel: p.yaw_accel,
            rotate_threshold: p.rotate_threshold,
            stop_radius: p.stop_radius,
            body_radius: p.body_radius,
            margin: 0.15,
            grid_step: 0.05,
            padding: 3.0,
            kp: p.kp,
            ki: p.ki,
        }
    }
}

/// A validated `plan-track` configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spec {
    /// Law parameters.
    pub params: PlanTrackParams,
    /// Body radius (m).
    pub body_radius: f64,
    /// Plan margin beyond the body (m).
    pub margin: f64,
    /// Grid spacing and path step (m).
    pub grid_step: f64,
    /// Grid border (m).
    pub padding: f64,
}

impl Spec {
    /// The plan's parameters: keep-out `body_radius + margin` (the free space of the
    /// field and the disc of the connectivity), the default clearance cost above it,
    /// and no goal slack.
    pub fn plan_params(&self) -> PlanParams {
        PlanParams {
            resolution: self.grid_step,
            padding: self.padding,
            connect_radius: self.body_radius + self.margin,
            ..PlanParams::default()
        }
    }

    /// [`Spec::plan_params`] for a scenario: the plan may move a goal that is closer to
    /// an obstacle than the keep-out by up to 0.9 × the goal tolerance (the tracked
    /// axle midpoint ends at the moved goal, inside the tolerance).
    pub fn plan_params_for(&self, sc: &Scenario) -> PlanParams {
        PlanParams {
            goal_slack: 0.9 * sc.scene.goal_tolerance,
            ..self.plan_params()
        }
    }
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
        Box::new(PlanTrackController::new(
            self.params,
            sc.nominal,
            &obs,
            sc.scene.goal,
            &[sc.scene.start],
            &self.plan_params_for(sc),
        ))
    }
}

/// The boxed `plan-track` controller: it owns the plan and the path it tracks.
#[derive(Clone, Debug)]
pub struct PlanTrackController {
    plan: Plan,
    law: PlanTrack<Vec<Vector2<f64>>, Vec<Obstacle>>,
    reach: Option<Reach>,
    path_seconds: f64,
}

impl PlanTrackController {
    /// Plans towards `goal` among `obstacles` now (the grid covers `include` too); the
    /// law checks its look-ahead arc against the same obstacles.
    pub fn new(
        params: PlanTrackParams,
        model: DiffDriveParams,
        obstacles: &[Obstacle],
        goal: Vector2<f64>,
        include: &[Vector2<f64>],
        plan: &PlanParams,
    ) -> Self {
        let plan = Plan::new(obstacles, &goal, include, plan);
        PlanTrackController {
            plan,
            law: PlanTrack::with_obstacles(params, model, Vec::new(), obstacles.to_vec()),
            reach: None,
            path_seconds: 0.0,
        }
    }

    /// The plan (distance field and connectivity).
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The path tracked since the last reset (empty when there is none).
    pub fn path(&self) -> &[Vector2<f64>] {
        &self.law.path
    }

    /// The law.
    pub fn law(&self) -> &PlanTrack<Vec<Vector2<f64>>, Vec<Obstacle>> {
        &self.law
    }

    /// What the last reset found about a path from the start.
    pub fn reach(&self) -> Option<Reach> {
        self.reach
    }

    /// Wall-clock time of the plan (field and connectivity) plus the path extraction of
    /// the last reset (s); not deterministic.
    pub fn planning_seconds(&self) -> f64 {
        self.plan.build_seconds() + self.path_seconds
    }
}

impl Controller for PlanTrackController {
    /// Extracts the path from the measured position (empty if no path exists, which
    /// makes the first update report [`ControlError::NoPath`]) and resets the law.
    fn reset(&mut self, t0: f64, meas: &State) {
        let started = std::time::Instant::now();
        let a = Vector2::new(meas.q[0], meas.q[1]);
        let r = self.plan.reach(&a);
        self.reach = Some(r);
        let goal = self.plan.goal();
        let step = self.plan.spec().h;
        let mut path = Vec::new();
        if r.exists() {
            path = self.plan.extract_path(&a, step, 1_000_000);
            if path.last() != Some(&goal) {
                path.clear();
            }
        }
        self.law.path = path;
        self.path_seconds = started.elapsed().as_secs_f64();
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
    let d = &f.controller.plan_track;
    let f = |n: &str| format!("controller.plan_track.{n}");
    let params = PlanTrackParams {
        look_ahead: c.positive(&f("look_ahead"), d.look_ahead)?,
        min_look_ahead: c.positive(&f("min_look_ahead"), d.min_look_ahead)?,
        look_ahead_time: c.non_negative(&f("look_ahead_time"), d.look_ahead_time)?,
        min_turn_radius: c.non_negative(&f("min_turn_radius"), d.min_turn_radius)?,
        min_speed: c.non_negative(&f("min_speed"), d.min_speed)?,
        proximity_distance: c.non_negative(&f("proximity_distance"), d.proximity_distance)?,
        body_radius: c.positive(&f("body_radius"), d.body_radius)?,
        collision_margin: c.non_negative(&f("collision_margin"), d.collision_margin)?,
        v_max: c.positive(&f("v_max"), d.v_max)?,
        omega_max: c.positive(&f("omega_max"), d.omega_max)?,
        accel: c.positive(&f("accel"), d.accel)?,
        yaw_accel: c.positive(&f("yaw_accel"), d.yaw_accel)?,
        rotate_threshold: c.non_negative(&f("rotate_threshold"), d.rotate_threshold)?,
        stop_radius: c.non_negative(&f("stop_radius"), d.stop_radius)?,
        kp: c.non_negative(&f("kp"), d.kp)?,
        ki: c.non_negative(&f("ki"), d.ki)?,
    };
    if let Err(e) = params.validate() {
        let value = match e.field {
            "look_ahead" => d.look_ahead.to_string(),
            _ => String::new(),
        };
        return Err(c.fail(&f(e.field), value, e.message));
    }
    let body_radius = params.body_radius;
    let margin = c.non_negative(&f("margin"), d.margin)?;
    let grid_step = c.positive(&f("grid_step"), d.grid_step)?;
    if grid_step > body_radius {
        return Err(c.fail(
            &f("grid_step"),
            grid_step,
            &format!(
                "must be ≤ controller.plan_track.body_radius = {body_radius} (a coarser grid cannot resolve the body's clearance)"
            ),
        ));
    }
    let padding = c.non_negative(&f("padding"), d.padding)?;
    Ok(ControllerSpec::new(Spec {
        params,
        body_radius,
        margin,
        grid_step,
        padding,
    }))
}
