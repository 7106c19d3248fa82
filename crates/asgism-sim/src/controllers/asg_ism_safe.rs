//! `asg-ism-safe`: the seed's integral sliding mode carrying a deadlock-free,
//! barrier-filtered nominal to the uncertain plant (the law:
//! `asgism_core::control::asg_ism_safe`; the planner and the boxed controller:
//! `asgism_nav`; the guarantee: `docs/safe-variant.md`). Table
//! `[controller.asg_ism_safe]`.

use super::{lookahead, ControllerConfig, ControllerSpec, Kind};
use crate::run::BoxedController;
use crate::scenario::file::ScenarioFile;
use crate::scenario::{Check, Scenario, ScenarioError};
use asgism_core::{AsgIsmSafeParams, Obstacle};
use asgism_nav::{PlanParams, SafeController};
use serde::{Deserialize, Serialize};

/// The registry entry.
pub const KIND: Kind = kind!(
    "asg-ism-safe",
    validate,
    label = "ASG-ISM made safe: geodesic-field nominal, body-disc barrier filter, boundary-layer ISM",
    cost_rank = 2,
    builds_plan = true,
);

/// The table type of `[controller.asg_ism_safe]`.
pub type Table = AsgIsmSafeFile;

/// `[controller.asg_ism_safe]`: every key of [`AsgIsmSafeParams`] but the control
/// period and the torque limit (taken from `[simulation]`), and the plan's.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AsgIsmSafeFile {
    /// Look-ahead distance `ℓ` (m), ≠ 0. Default 0.25.
    pub lookahead: f64,
    /// Body radius `r` (m), > 0; the law uses `max(simulation.footprint_radius, r)`.
    /// Default 0.2.
    pub body_radius: f64,
    /// Design margin `m` of the barrier (m), > 0. Default 0.1.
    pub margin: f64,
    /// Barrier rate `α` (s⁻¹), > 0. Default 2.
    pub alpha: f64,
    /// Cruise speed `v_max` (m/s), > 0. Default 1.
    pub v_max: f64,
    /// Goal gain `k_g` (s⁻¹), > 0. Default 1.
    pub k_goal: f64,
    /// Floor `g₀` of `|∇T|` in the normalisation, > 0. Default 0.5.
    pub grad_floor: f64,
    /// Rate limit `A_ref` of the reference velocity (m/s²), > 0. Default 1.5.
    pub ref_accel: f64,
    /// Circulation `κ` of the filter, ≥ 0. Default 1.
    pub circulation: f64,
    /// Velocity-tracking gain `k_v` (s⁻¹), > 0, `k_v · control_period ≤ 1`. Default 20.
    pub k_v: f64,
    /// Saturation `a_max` of the nominal acceleration (m/s²), > 0. Default 5.
    pub a_max: f64,
    /// Disturbance bound `F⁺` (N m), ≥ 0. Default 10.
    pub f_plus: f64,
    /// Inertia-mismatch bound `δ_M`, ≥ 0. Default 0.
    pub mismatch: f64,
    /// Switching-gain margin `ρ₀` (m/s²), > 0. Default 1.
    pub rho0: f64,
    /// Boundary-layer ratio `λ` in (0, 1]: `φ = k_t · control_period / λ`. Default 0.5.
    pub lambda: f64,
    /// Boundary-layer ratio used instead of `lambda` when the scenario measures through
    /// encoders (`[sensors.encoder]`), in (0, 1]: a layer gain `λ/T_c` of 40 s⁻¹ rather
    /// than 500 s⁻¹, so the estimator's error is not amplified into the torque
    /// (`docs/safe-variant.md`, Proposition 1′). Default 0.04.
    pub lambda_encoders: f64,
    /// Anti-windup of the integral sliding variable under `simulation.torque_limit`
    /// (see `AsgIsmSafeParams::anti_windup`). Default true.
    pub anti_windup: bool,
    /// Plan margin (m), ≥ 0: the decay length of the plan's clearance cost above the
    /// keep-out `r + m` (`asgism_nav::PlanParams::clearance_decay`; 0: the shortest
    /// path at the keep-out). Default 0.2.
    pub plan_margin: f64,
    /// Grid spacing of the plan (m), > 0. Default 0.05.
    pub resolution: f64,
}

/// Default boundary-layer ratio with encoders.
pub const LAMBDA_ENCODERS: f64 = 0.04;

/// Default plan margin (m).
pub const PLAN_MARGIN: f64 = 0.2;

impl Default for AsgIsmSafeFile {
    fn default() -> Self {
        let p = AsgIsmSafeParams::default();
        AsgIsmSafeFile {
            lookahead: p.lookahead,
            body_radius: p.body_radius,
            margin: p.margin,
            alpha: p.alpha,
            v_max: p.v_max,
            k_goal: p.k_goal,
            grad_floor: p.grad_floor,
            ref_accel: p.ref_accel,
            circulation: p.circulation,
            k_v: p.k_v,
            a_max: p.a_max,
            f_plus: p.f_plus,
            mismatch: p.mismatch,
            rho0: p.rho0,
            lambda: p.lambda,
            lambda_encoders: LAMBDA_ENCODERS,
            anti_windup: p.anti_windup,
            plan_margin: PLAN_MARGIN,
            resolution: PlanParams::default().resolution,
        }
    }
}

/// A validated `asg-ism-safe` configuration (control period and torque limit are
/// filled in from the scenario at build time).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spec {
    /// Law parameters.
    pub params: AsgIsmSafeParams,
    /// Plan margin (m).
    pub plan_margin: f64,
    /// Grid spacing of the plan (m).
    pub resolution: f64,
    /// Boundary-layer ratio with encoders.
    pub lambda_encoders: f64,
}

impl Spec {
    /// The law's parameters for a scenario: body radius `max(footprint, r)`, the
    /// scenario's control period and torque limit, `lambda_encoders` when the scenario
    /// measures through encoders.
    pub fn params_for(&self, sc: &Scenario) -> AsgIsmSafeParams {
        AsgIsmSafeParams {
            lambda: if sc.encoder.is_some() {
                self.lambda_encoders
            } else {
                self.params.lambda
            },
            body_radius: self.params.body_radius.max(sc.scene.footprint_radius),
            control_period: sc.sim.control_period(),
            torque_limit: sc.sim.torque_limit.unwrap_or(0.0),
            ..self.params
        }
    }
}

impl Spec {
    /// The plan for a scenario: [`PlanParams::for_law`] at the configured spacing,
    /// with a goal slack of `goal.tolerance − |ℓ| − h` (≥ 0): a goal closer to an
    /// obstacle than `r + m` is replaced by the nearest node that is not, close enough
    /// that the axle midpoint, `|ℓ|` behind the look-ahead point, ends within the
    /// tolerance.
    pub fn plan_params(&self, sc: &Scenario) -> PlanParams {
        let params = self.params_for(sc);
        PlanParams {
            resolution: self.resolution,
            goal_slack: (sc.scene.goal_tolerance - params.lookahead.abs() - self.resolution)
                .max(0.0),
            ..PlanParams::for_law(&params, self.plan_margin)
        }
    }
}

impl ControllerConfig for Spec {
    fn name(&self) -> &'static str {
        KIND.kind
    }
    fn sliding_dim(&self) -> usize {
        2
    }
    fn output_lookahead(&self) -> f64 {
        self.params.lookahead
    }
    fn build(&self, sc: &Scenario) -> BoxedController {
        let obs: Vec<Obstacle> = sc.scene.obstacles().copied().collect();
        let params = self.params_for(sc);
        let plan = asgism_nav::Plan::new(
            &obs,
            &sc.scene.goal,
            &[sc.scene.start],
            &self.plan_params(sc),
        );
        Box::new(SafeController::with_plan(params, sc.nominal, obs, plan))
    }
    fn check_scenario(&self, c: &Check, sc: &Scenario) -> Result<(), ScenarioError> {
        let p = self.params_for(sc);
        let t = p.control_period;
        if p.k_v * t > 1.0 || p.k_v.is_nan() {
            return Err(c.fail(
                "controller.asg_ism_safe.k_v",
                p.k_v,
                &format!("must satisfy k_v * simulation.control_period <= 1 (control period {t} s)"),
            ));
        }
        // The torque per wheel that accelerates the nominal vehicle straight ahead at
        // the reference rate `ref_accel` from rest (both wheels alike:
        // φ̈ = ref_accel / R).
        let need = {
            let dm = sc.nominal.d_matrix();
            let per = p.ref_accel / sc.nominal.r;
            ((dm[(0, 0)] + dm[(0, 1)]) * per)
                .abs()
                .max(((dm[(1, 0)] + dm[(1, 1)]) * per).abs())
        };
        if let Some(rate) = sc.effects.actuator.and_then(|a| a.rate_limit) {
            // The actuator must swing that torque from accelerating to braking
            // (2 · need) within the velocity loop's time constant 1/k_v; slower, the
            // barrier's braking arrives too late (measured: collisions in the 0.65 m
            // and 0.7 m doors at 40 N m/s, none from 50 N m/s up;
            // `tests/safe_actuator_sweep.rs`).
            let rate_need = 2.0 * need * p.k_v;
            if rate < rate_need {
                return Err(c.fail(
                    "plant.actuator.rate_limit",
                    rate,
                    &format!(
                        "too low for asg-ism-safe: swinging the {need:.3} N m per wheel that \
                         accelerates at controller.asg_ism_safe.ref_accel = {} m/s² from \
                         accelerating to braking within 1/k_v (k_v = {} 1/s) needs \
                         {rate_need:.3} N m/s (0 = no rate limit)",
                        p.ref_accel, p.k_v
                    ),
                ));
            }
        }
        if let Some(limit) = sc.sim.torque_limit {
            // Below `need` the law cannot follow its own reference.
            if limit < need {
                return Err(c.fail(
                    "simulation.torque_limit",
                    limit,
                    &format!(
                        "too low for asg-ism-safe: accelerating straight ahead at \
                         controller.asg_ism_safe.ref_accel = {} m/s² needs {need:.3} N m per \
                         wheel on the nominal vehicle (0 = no limit)",
                        p.ref_accel
                    ),
                ));
            }
        }
        let a = sc.scene.start;
        let d = sc
            .scene
            .obstacles()
            .map(|o| o.signed_distance(&a))
            .fold(f64::INFINITY, f64::min);
        if d < p.keep_out() {
            return Err(c.fail(
                "start",
                format!("({}, {})", a.x, a.y),
                &format!(
                    "the body disc (radius {} m) plus the margin {} m of asg-ism-safe must clear \
                     every obstacle; the start is {d:.3} m from the nearest obstacle{}",
                    p.body_radius,
                    p.margin,
                    if d < 0.0 { " (negative: inside it)" } else { "" }
                ),
            ));
        }
        Ok(())
    }
}

fn validate(c: &Check, f: &ScenarioFile) -> Result<ControllerSpec, ScenarioError> {
    let a = &f.controller.asg_ism_safe;
    let f = |n: &str| format!("controller.asg_ism_safe.{n}");
    let lambda = c.positive(&f("lambda"), a.lambda)?;
    if lambda > 1.0 {
        return Err(c.fail(&f("lambda"), lambda, "must be in (0, 1]"));
    }
    let lambda_encoders = c.positive(&f("lambda_encoders"), a.lambda_encoders)?;
    if lambda_encoders > 1.0 {
        return Err(c.fail(
            &f("lambda_encoders"),
            lambda_encoders,
            "must be in (0, 1]",
        ));
    }
    let params = AsgIsmSafeParams {
        lookahead: lookahead(c, &f("lookahead"), a.lookahead)?,
        body_radius: c.positive(&f("body_radius"), a.body_radius)?,
        margin: c.positive(&f("margin"), a.margin)?,
        alpha: c.positive(&f("alpha"), a.alpha)?,
        v_max: c.positive(&f("v_max"), a.v_max)?,
        k_goal: c.positive(&f("k_goal"), a.k_goal)?,
        grad_floor: c.positive(&f("grad_floor"), a.grad_floor)?,
        ref_accel: c.positive(&f("ref_accel"), a.ref_accel)?,
        circulation: c.non_negative(&f("circulation"), a.circulation)?,
        k_v: c.positive(&f("k_v"), a.k_v)?,
        a_max: c.positive(&f("a_max"), a.a_max)?,
        f_plus: c.non_negative(&f("f_plus"), a.f_plus)?,
        mismatch: c.non_negative(&f("mismatch"), a.mismatch)?,
        rho0: c.positive(&f("rho0"), a.rho0)?,
        lambda,
        anti_windup: a.anti_windup,
        ..AsgIsmSafeParams::default()
    };
    let plan_margin = c.non_negative(&f("plan_margin"), a.plan_margin)?;
    let resolution = c.positive(&f("resolution"), a.resolution)?;
    Ok(ControllerSpec::new(Spec {
        params,
        plan_margin,
        resolution,
        lambda_encoders,
    }))
}
