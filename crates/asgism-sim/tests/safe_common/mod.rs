//! Shared helpers of the `asg-ism-safe` tests: the scenes, the controller as a scenario
//! would build it, and a probe that records every update of the law.

#![allow(dead_code)]

use asgism_core::control::asg_ism_safe::{AsgIsmSafeParams, SafeStep};
use asgism_core::{ControlError, Controller, Diagnostics, Obstacle, State};
use asgism_nav::{Plan, PlanParams, SafeController};
use asgism_sim::metrics::{Metrics, Summary};
use asgism_sim::scenario::{self, Scenario};
use asgism_sim::simulation::{simulate, Observer, PerfectSensor, RunStatus, Step, Timing};
use nalgebra::Vector2;
use std::ops::ControlFlow;

/// Plan margin (m) added to `r + m` for the free space of the plan.
pub const PLAN_MARGIN: f64 = 0.2;

/// The four scenes of the brief, by name: `paper` (built in) or a file of `scenarios/`.
pub const SCENES: [&str; 4] = ["paper", "narrow-passage", "cluttered", "dead-end"];

/// A scene with `--set` pairs, footprint 0.2 m.
pub fn scene(name: &str, pairs: &[(&str, &str)]) -> Scenario {
    let sets: Vec<(String, String)> = pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    let mut sc = if name == "paper" {
        scenario::from_str(scenario::PAPER_TOML, "paper", &sets).unwrap()
    } else {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../scenarios")
            .join(format!("{name}.toml"));
        scenario::load(&path, &sets).unwrap()
    };
    sc.scene.footprint_radius = 0.2;
    sc
}

/// The law's parameters for a scenario: the defaults, with the body radius
/// `max(footprint, 0.2)`, the scenario's control period and torque limit.
pub fn params(sc: &Scenario) -> AsgIsmSafeParams {
    let d = AsgIsmSafeParams::default();
    AsgIsmSafeParams {
        body_radius: sc.scene.footprint_radius.max(d.body_radius),
        control_period: sc.sim.control_period(),
        torque_limit: sc.sim.torque_limit.unwrap_or(0.0),
        ..d
    }
}

/// The obstacles of a scenario.
pub fn obstacles(sc: &Scenario) -> Vec<Obstacle> {
    sc.scene.obstacles().copied().collect()
}

/// The plan of a scenario (grid over the scene, its start and `include`).
pub fn plan(sc: &Scenario, include: &[Vector2<f64>]) -> Plan {
    let mut pts = include.to_vec();
    pts.push(sc.scene.start);
    Plan::new(
        &obstacles(sc),
        &sc.scene.goal,
        &pts,
        &PlanParams::for_law(&params(sc), PLAN_MARGIN),
    )
}

/// The controller of a scenario over a plan.
pub fn controller(sc: &Scenario, plan: &Plan) -> SafeController {
    SafeController::with_plan(params(sc), sc.nominal, obstacles(sc), plan.clone())
}

/// Forwards to a [`SafeController`] and keeps every update's [`SafeStep`].
pub struct Probe {
    pub inner: SafeController,
    pub steps: Vec<SafeStep>,
}

impl Controller for Probe {
    fn reset(&mut self, t0: f64, meas: &State) {
        self.inner.reset(t0, meas)
    }
    fn update(&mut self, t: f64, meas: &State) -> Result<Vector2<f64>, ControlError> {
        let r = self.inner.update(t, meas);
        if r.is_ok() {
            self.steps.push(*self.inner.law().last_step());
        }
        r
    }
    fn diagnostics(&self) -> Diagnostics {
        self.inner.diagnostics()
    }
}

/// Every integration step's true state.
#[derive(Default)]
pub struct States(pub Vec<(f64, State)>);

impl Observer for States {
    fn on_step(&mut self, step: &Step) -> ControlFlow<()> {
        self.0.push((step.t, step.state));
        ControlFlow::Continue(())
    }
}

/// One closed-loop run of the safe controller on a scenario (its plant, disturbance and
/// timing), from its start: the status, the summary, every update and every state.
pub struct Outcome {
    pub status: RunStatus,
    pub summary: Summary,
    pub steps: Vec<SafeStep>,
    pub states: Vec<(f64, State)>,
}

pub fn run(sc: &Scenario, plan: &Plan, keep_states: bool) -> Outcome {
    let mut probe = Probe {
        inner: controller(sc, plan),
        steps: Vec::new(),
    };
    let mut metrics = Metrics::new(&sc.scene);
    metrics.stop_at_goal = sc.stop_at_goal;
    let mut states = States::default();
    let x0 = sc.initial_state();
    let status = if keep_states {
        let mut obs = (&mut metrics, &mut states);
        simulate(
            &sc.plant(),
            &mut probe,
            &mut PerfectSensor,
            &x0,
            &sc.sim,
            Timing::Off,
            &mut obs,
        )
    } else {
        simulate(
            &sc.plant(),
            &mut probe,
            &mut PerfectSensor,
            &x0,
            &sc.sim,
            Timing::Off,
            &mut metrics,
        )
    };
    Outcome {
        summary: metrics.summary(&status),
        status,
        steps: probe.steps,
        states: states.0,
    }
}
