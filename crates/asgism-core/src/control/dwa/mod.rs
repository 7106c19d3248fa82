//! Dynamic window approach (Fox, Burgard, Thrun 1997) with a velocity-tracking torque
//! loop. A baseline for the ASG-ISM law, with two objectives.
//!
//! # Law
//!
//! Every `T` seconds (the re-planning period `dt`) the planner searches the *dynamic
//! window* of forward speeds and yaw rates reachable within `T` from the measured
//! `(v, ω)` (rows 1–3 of (24)) and commands the best sample `(v_c, ω_c)`. Two objectives
//! ([`DwaObjective`]) pick it.
//!
//! ## `pythonrobotics` (the default)
//!
//! The objective and defaults of PythonRobotics' `dynamic_window_approach.py`
//! (A. Sakai et al.), the DWA a user downloads:
//!
//! ```text
//! V_d = [max(v_min, v − a T), min(v_max, v + a T)] × [max(−ω_max, ω − α T), min(ω_max, ω + α T)]
//! samples  v_i = v_lo + i Δv (v_i < v_hi),  ω_k = ω_lo + k Δω (ω_k < ω_hi)    (np.arange)
//! rollout  θ ← θ + ω Δ, x ← x + v cos θ Δ, y ← y + v sin θ Δ, 30 Euler steps of Δ = 0.1 s
//!          (its `while time <= predict_time: time += dt` loop with predict_time = 3 s)
//! J = k_g |wrap(atan2(p*_y − y_e, p*_x − x_e) − θ_e)| + k_s (v_max − v) + k_o / min_k r_k
//! ```
//!
//! minimised (ties go to the later sample, as its `min_cost >= final_cost`), with `r_k`
//! the exact signed distance from the `k`-th rollout point (the start included) to the
//! nearest obstacle, and `J = ∞` (inadmissible) when some `r_k ≤ ρ` (`ρ` = `margin`, its
//! `robot_radius`). Gains `k_g, k_s, k_o` = 0.15, 1, 1 (its defaults). Stuck escape (its
//! `robot_stuck_flag_cons`): if the best `|v_c|` and the measured `|v|` are both below
//! `ε_s` = 0.001 m/s, the yaw-rate command is replaced by `−min(α·1 s, ω_max)` (its
//! `−max_delta_yaw_rate`, whose numerical value there equals `max_yaw_rate`).
//!
//! Where this differs from that file, and why:
//! * limits are this project's (`v_max` 1 m/s, `ω_max` 1.5 rad/s, `a` 1 m/s², `α`
//!   2 rad/s²) instead of its 1 m/s, 40°/s, 0.2 m/s², 40°/s²; `v_min` = −0.5 m/s as there
//!   (a differential drive can reverse);
//! * its obstacles are points and `r` the distance to them; here `r` is the exact signed
//!   distance to each ellipse, circle or polygon ([`Obstacle::signed_distance`]), and
//!   `ρ` = 0.3 m (the 0.2 m body disc plus 0.1 m for the tracking lag of the torque loop);
//! * resolutions `Δv` = 0.02 m/s, `Δω` = 0.02 rad/s (its 0.01 m/s and 0.1°/s would be
//!   4,600 rollouts per re-plan with this window; 200 here);
//! * the window is centred on the *measured* `(v, ω)` (there the previous command, which
//!   its kinematic model reaches exactly);
//! * when no sample is admissible (all `J = ∞`) its loop keeps the last sample, which
//!   drives into the collision it predicted; here the command is the hardest braking the
//!   window allows along the current arc;
//! * a rollout point collides when `r_k ≤ min(ρ, r_0)` for `k ≥ 1`, so that a vehicle
//!   already inside the margin may back out (there every sample would be `∞`);
//! * its simulation ends when the goal is within `robot_radius`; here the run goes on,
//!   so the vehicle must stop: the speeds sampled are capped at `√(2 a ‖p* − p‖)`, and
//!   within `stop_radius` of the goal the command is `(0, 0)`.
//!
//! ## `fox1997` (asgism's objective until 2026, kept as a preset)
//!
//! ```text
//! V_d = [v − a T, v + a T] ∩ [0, v_max]  ×  [ω − α T, ω + α T] ∩ [−ω_max, ω_max]
//! ```
//!
//! on an `n_v × n_ω` grid. Each sample `(v_i, ω_k)` is rolled out as the unicycle
//! kinematics of the axle midpoint on the exact arc for the horizon `H`, checked every
//! `Δ` seconds, and scored (maximised)
//!
//! ```text
//! G = α_h · heading + β · dist + γ · velocity,
//! heading  = 1 − |∠(p* − p_e) − θ_e| / π     (goal bearing at the end of the free arc)
//! dist     = min(s_free, c) / c               (s_free: arc length before a collision)
//! velocity = v / v_max
//! ```
//!
//! A check point collides when its clearance `min_j d_j − m` is at most 0 (or, if the
//! vehicle is already inside the margin, at most the current clearance), with `d_j` the
//! exact signed distance, `m` the margin and `c` the cap of the distance term; without a
//! collision within `H`, `s_free = c`. A sample is admissible if the vehicle can still
//! brake before the collision: Fox et al.'s admissible velocities `v ≤ √(2 a s_free)`,
//! with the distance covered before braking can start — one re-planning period later —
//! added, `v T + v²/(2a) ≤ s_free`; the vehicle must also be able to stop at the goal,
//! `v ≤ √(2 a ‖p* − p‖)`. With none admissible the command is the hardest braking the
//! window allows along the current arc. The weights (2, 0.2, 0.2, cap 2 m) favour the
//! goal bearing ten to one, so that the vehicle stops in front of an obstacle that
//! blocks the bearing (16.8 m from the goal on the paper scene with `horizon = 2`,
//! `margin = 0.5`, which reproduce the 2026 runs). It is kept because it is Fox et
//! al.'s admissibility (a braking guarantee), which the PythonRobotics objective lacks
//! (its 3 s collision-free rollout is a braking margin only while `v_max ≤ a·1.5 s`).
//!
//! ## The torque loop (both objectives)
//!
//! A computed-torque PI loop on the wheel rates ([`WheelRateLoop`]) tracks the command
//! on the nominal model. The wheel-rate reference ramps from its value at the re-plan to
//! the new command over one period `T` and is then held:
//!
//! ```text
//! φ̇_c   = ( v_c/R + ω_c L/R,  v_c/R − ω_c L/R )
//! φ̇_ref = φ̇_0 + (φ̇_c − φ̇_0) min(1, (t − t_plan)/T),    φ̈_ref = dφ̇_ref/dt
//! τ     = D (φ̈_ref + k_p (φ̇_ref − φ̇) + k_i ∫ (φ̇_ref − φ̇) dt) + V̄ φ̇
//! ```
//!
//! (the integral, kept at the controller's rate with the left rectangle rule, removes
//! the steady error the unknown viscous force would leave).
//!
//! The exact distance to an obstacle is computed only where a cheap lower bound (its
//! bounding circle, and for an ellipse the scaled-ellipse bound `(s − 1) b`, computed
//! once per re-plan) cannot already decide the minimum (or the collision), so the
//! result is bit for bit that of evaluating every obstacle at every point.
//!
//! The `pythonrobotics` window is searched bound first: every sample's cost has the
//! lower bound `k_g·heading + k_s (v_max − v) + k_o / r_0` (the start is a rollout
//! point), samples are scored exactly in increasing bound, each abandoned once its cost
//! must exceed the best so far, and the search stops when the bound exceeds the best;
//! ties still go to the later sample, so the command is that of scoring every sample in
//! order, bit for bit (tested against that search), with far fewer exact distances.
//!
//! The diagnostics report the best objective value as the cost (`J` for
//! `pythonrobotics`, `G` for `fox1997`; −1 when no sample was admissible); there is no
//! sliding variable (`n = 0`).
//!
//! # Assumptions
//! `q, φ̇` measured; obstacles known; the commanded velocities are reached within about
//! `T` (the window is built so that they are, with accelerations `a`, `α`). Like every
//! local planner, DWA can stop or circle in front of obstacles that block the goal
//! bearing; no global path is given to it.
//!
//! # Requirements on the plant
//! The nominal model [`Dwa::model`] in the torque loop; the PI loop rejects a constant
//! or slowly varying `F̄`.
//!
//! # Reference
//! D. Fox, W. Burgard, S. Thrun, "The dynamic window approach to collision avoidance",
//! IEEE Robotics & Automation Magazine 4(1):23–33, 1997. A. Sakai, D. Ingram, J. Dinius,
//! K. Chawla, A. Raffin, A. Paques, "PythonRobotics: a Python code collection of
//! robotics algorithms", arXiv:1808.10703, 2018 (`PathPlanning/DynamicWindowApproach/
//! dynamic_window_approach.py`).

use super::{ControlError, Controller, Diagnostics};
use crate::obstacle::Obstacle;
use crate::vehicle::{DiffDriveParams, State};
use core::f64::consts::PI;
use libm::{cos, sin};
use nalgebra::Vector2;

/// Which objective chooses the sample (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum DwaObjective {
    /// PythonRobotics' `dynamic_window_approach.py`: minimise goal-heading, speed and
    /// inverse-clearance costs over a 3 s Euler rollout (the default).
    #[default]
    PythonRobotics,
    /// asgism's objective until 2026: maximise heading, free path length and speed with
    /// Fox et al.'s braking admissibility.
    Fox1997,
}

impl DwaObjective {
    /// The name in scenario files (`pythonrobotics`, `fox1997`).
    pub fn name(&self) -> &'static str {
        match self {
            DwaObjective::PythonRobotics => "pythonrobotics",
            DwaObjective::Fox1997 => "fox1997",
        }
    }
}

/// Tuning of the dynamic window approach (SI units, radians).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct DwaParams {
    /// The objective. Default [`DwaObjective::PythonRobotics`].
    pub objective: DwaObjective,
    /// Largest forward speed `v_max` (m/s). Default 1.
    pub v_max: f64,
    /// Smallest forward speed `v_min` (m/s; `pythonrobotics` only, `fox1997` uses 0).
    /// Default −0.5 (PythonRobotics' `min_speed`).
    pub v_min: f64,
    /// Largest yaw rate `ω_max` (rad/s). Default 1.5.
    pub omega_max: f64,
    /// Forward acceleration `a` of the window and of braking (m/s²). Default 1.
    pub accel: f64,
    /// Yaw acceleration `α` of the window (rad/s²). Default 2.
    pub yaw_accel: f64,
    /// Re-planning period `T` (s). Default 0.1 (PythonRobotics' `dt`).
    pub period: f64,
    /// Rollout horizon `H` (s). Default 3 (PythonRobotics' `predict_time`).
    pub horizon: f64,
    /// Rollout step `Δ` (s). Default 0.1.
    pub rollout_step: f64,
    /// Speed resolution `Δv` of the window (m/s; `pythonrobotics`). Default 0.02.
    pub v_resolution: f64,
    /// Yaw-rate resolution `Δω` of the window (rad/s; `pythonrobotics`). Default 0.02.
    pub yaw_rate_resolution: f64,
    /// Gain `k_g` of the goal-heading cost (1/rad; `pythonrobotics`). Default 0.15.
    pub to_goal_cost_gain: f64,
    /// Gain `k_s` of the speed cost (s/m; `pythonrobotics`). Default 1.
    pub speed_cost_gain: f64,
    /// Gain `k_o` of the inverse-clearance cost (m; `pythonrobotics`). Default 1.
    pub obstacle_cost_gain: f64,
    /// Stuck threshold `ε_s` (m/s; `pythonrobotics`). Default 0.001.
    pub stuck_threshold: f64,
    /// Within this distance of the goal the command is `(0, 0)` (m; `pythonrobotics`).
    /// Default 0.25.
    pub stop_radius: f64,
    /// Number of speed samples `n_v` (≥ 1; `fox1997`). Default 11.
    pub samples_v: usize,
    /// Number of yaw-rate samples `n_ω` (≥ 1; `fox1997`). Default 21.
    pub samples_omega: usize,
    /// Weight `α_h` of the heading term (`fox1997`). Default 2.
    pub heading_weight: f64,
    /// Weight `β` of the free-path-length (`dist`) term (`fox1997`). Default 0.2.
    pub clearance_weight: f64,
    /// Weight `γ` of the velocity term (`fox1997`). Default 0.2.
    pub velocity_weight: f64,
    /// Cap `c` of the free-path-length term (m; `fox1997`). Default 2.
    pub clearance_cap: f64,
    /// Collision radius around the axle midpoint: `ρ` of `pythonrobotics` (its
    /// `robot_radius`), the inflation `m` of `fox1997` (m). Default 0.3.
    pub margin: f64,
    /// Proportional gain `k_p` of the wheel-rate loop (s⁻¹). Default 10.
    pub kp: f64,
    /// Integral gain `k_i` of the wheel-rate loop (s⁻²). Default 25.
    pub ki: f64,
}

impl DwaParams {
    /// Checks every rate, period, horizon and cap `> 0`, the sample counts in 1..=1000,
    /// the weights, margin and gains `≥ 0`, and at most 10,000 rollout check points,
    /// naming the first field that breaks its rule.
    pub fn validate(&self) -> Result<(), crate::params::ParamError> {
        use crate::params::{check, ParamError, Rule};
        check("v_max", self.v_max, Rule::Positive)?;
        check("omega_max", self.omega_max, Rule::Positive)?;
        check("accel", self.accel, Rule::Positive)?;
        check("yaw_accel", self.yaw_accel, Rule::Positive)?;
        check("period", self.period, Rule::Positive)?;
        check("horizon", self.horizon, Rule::Positive)?;
        check("rollout_step", self.rollout_step, Rule::Positive)?;
        check(
            "samples_v",
            self.samples_v as f64,
            Rule::Count { max: 1000 },
        )?;
        check(
            "samples_omega",
            self.samples_omega as f64,
            Rule::Count { max: 1000 },
        )?;
        check("heading_weight", self.heading_weight, Rule::NonNegative)?;
        check("clearance_weight", self.clearance_weight, Rule::NonNegative)?;
        check("velocity_weight", self.velocity_weight, Rule::NonNegative)?;
        check("clearance_cap", self.clearance_cap, Rule::Positive)?;
        check("margin", self.margin, Rule::NonNegative)?;
        check("kp", self.kp, Rule::NonNegative)?;
        check("ki", self.ki, Rule::NonNegative)?;
        if self.horizon / self.rollout_step > 1e4 {
            return Err(ParamError {
                field: "rollout_step",
                value: self.rollout_step,
                rule: Rule::TooFine {
                    max: 10000,
                    over: "horizon",
                    over_value: self.horizon,
                },
            });
        }
        Ok(())
    }
}

impl Default for DwaParams {
    fn default() -> Self {
        DwaParams {
            objective: DwaObjective::PythonRobotics,
            v_max: 1.0,
            v_min: -0.5,
            omega_max: 1.5,
            accel: 1.0,
            yaw_accel: 2.0,
            period: 0.1,
            horizon: 3.0,
            rollout_step: 0.1,
            v_resolution: 0.02,
            yaw_rate_resolution: 0.02,
            to_goal_cost_gain: 0.15,
            speed_cost_gain: 1.0,
            obstacle_cost_gain: 1.0,
            stuck_threshold: 0.001,
            stop_radius: 0.25,
            samples_v: 11,
            samples_omega: 21,
            heading_weight: 2.0,
            clearance_weight: 0.2,
            velocity_weight: 0.2,
            clearance_cap: 2.0,
            margin: 0.3,
            kp: 10.0,
            ki: 25.0,
        }
    }
}

impl DwaParams {
    /// asgism's settings until 2026: the `fox1997` objective, a 2 s horizon and a
    /// 0.5 m margin, the rest default.
    pub fn fox1997() -> Self {
        DwaParams {
            objective: DwaObjective::Fox1997,
            horizon: 2.0,
            margin: 0.5,
            ..DwaParams::default()
        }
    }
}
mod bounds;
mod fox1997;
mod pythonrobotics;
#[cfg(test)]
mod tests;
mod wheel_loop;

pub use wheel_loop::{wheel_rates, RateRamp, WheelRateLoop};

/// The dynamic-window controller over obstacles stored in `S`.
#[derive(Clone, Debug)]
pub struct Dwa<S> {
    /// Tuning.
    pub params: DwaParams,
    /// The nominal vehicle model.
    pub model: DiffDriveParams,
    /// Goal of the axle midpoint `p*` (m).
    pub goal: Vector2<f64>,
    /// Obstacles.
    pub obstacles: S,
    command: (f64, f64),
    ramp: RateRamp,
    next_plan: f64,
    wheel_loop: WheelRateLoop,
    diag: Diagnostics,
    /// Scores the window sample by sample (the reference the bound-first search is
    /// tested against).
    sequential: bool,
}

#[inline]
fn wrap(a: f64) -> f64 {
    let mut a = a % (2.0 * PI);
    if a > PI {
        a -= 2.0 * PI;
    } else if a < -PI {
        a += 2.0 * PI;
    }
    a
}

/// `(cos θ, sin θ)`, bit for bit `(libm::cos(θ), libm::sin(θ))`: `libm::sincos`
/// shares the argument reduction and the kernels of both; its code path differs from
/// `sin`'s only for `|θ| < 2⁻²⁶` (`sin` returns `θ`, `sincos` its kernel's value from
/// `2⁻²⁷√2` up), so tiny angles take `cos` and `sin` themselves.
#[inline]
fn cos_sin(th: f64) -> (f64, f64) {
    if th.abs() < 1e-7 {
        (cos(th), sin(th))
    } else {
        let (s, c) = libm::sincos(th);
        (c, s)
    }
}

impl<S: AsRef<[Obstacle]>> Dwa<S> {
    /// A controller.
    pub fn new(
        params: DwaParams,
        model: DiffDriveParams,
        goal: Vector2<f64>,
        obstacles: S,
    ) -> Self {
        Dwa {
            params,
            model,
            goal,
            obstacles,
            command: (0.0, 0.0),
            ramp: RateRamp::rest(0.0),
            next_plan: 0.0,
            wheel_loop: WheelRateLoop::new(params.kp, params.ki),
            diag: Diagnostics::default(),
            sequential: false,
        }
    }

    /// The same controller scoring every sample of the window in order (`true`) instead
    /// of bound first (`false`, the default); both give the same commands bit for bit,
    /// the sequential search with many more exact distances.
    pub fn with_sequential_search(mut self, sequential: bool) -> Self {
        self.sequential = sequential;
        self
    }

    /// The current velocity command `(v_c, ω_c)` (m/s, rad/s).
    pub fn command(&self) -> (f64, f64) {
        self.command
    }

    /// The wheel-rate reference `φ̇_ref(t)` and its rate `φ̈_ref(t)` (rad/s, rad/s²).
    pub fn reference(&self, t: f64) -> (Vector2<f64>, Vector2<f64>) {
        self.ramp.at(t, self.params.period)
    }

    /// Searches the dynamic window around the measured `(v, ω)` from `pose`; returns the
    /// command and its objective value (`None` if no sample is admissible).
    pub fn plan(&self, pose: (f64, f64, f64), v: f64, w: f64) -> ((f64, f64), Option<f64>) {
        match self.params.objective {
            DwaObjective::PythonRobotics => self.plan_pythonrobotics(pose, v, w),
            DwaObjective::Fox1997 => self.plan_fox1997(pose, v, w),
        }
    }

    /// Hardest braking the window allows, along the current arc.
    fn brake(&self, v: f64, w: f64) -> (f64, f64) {
        let at = self.params.accel * self.params.period;
        let vb = if v >= 0.0 {
            (v - at).max(0.0)
        } else {
            (v + at).min(0.0)
        };
        let wb = if v.abs() > 1e-9 { w * vb / v } else { 0.0 };
        (vb, wb)
    }
}

impl<S: AsRef<[Obstacle]>> Controller for Dwa<S> {
    fn reset(&mut self, t0: f64, _meas: &State) {
        self.command = (0.0, 0.0);
        self.ramp = RateRamp::rest(t0);
        self.next_plan = t0;
        self.wheel_loop = WheelRateLoop::new(self.params.kp, self.params.ki);
        self.diag = Diagnostics::default();
    }

    fn update(&mut self, t: f64, meas: &State) -> Result<Vector2<f64>, ControlError> {
        let m = &self.model;
        let (v, w) = m.body_rates(&meas.dphi);
        if t >= self.next_plan - 1e-9 * self.params.period {
            let pose = (meas.q[0], meas.q[1], meas.q[2]);
            let (cv, cw) = match self.params.objective {
                // PythonRobotics' state carries the previous command (x[3], x[4] = u).
                DwaObjective::PythonRobotics => self.command,
                DwaObjective::Fox1997 => (v, w),
            };
            let (cmd, score) = self.plan(pose, cv, cw);
            self.command = cmd;
            let target = wheel_rates(m, cmd.0, cmd.1);
            self.ramp.retarget(t, target, self.params.period);
            self.diag = Diagnostics {
                cost: score.unwrap_or(-1.0),
                ..Diagnostics::default()
            };
            self.next_plan += self.params.period;
            if self.next_plan <= t {
                self.next_plan = t + self.params.period;
            }
        }
        let (reference, feedforward) = self.reference(t);
        let model = self.model;
        self.wheel_loop
            .torque(&model, t, &reference, &feedforward, &meas.dphi)
    }

    fn diagnostics(&self) -> Diagnostics {
        self.diag
    }
}
