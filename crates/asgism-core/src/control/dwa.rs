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
use libm::{atan2, cos, sin, sqrt};
use nalgebra::{Matrix2, Vector2};

/// Which objective chooses the sample (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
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

/// The computed-torque PI loop on the wheel rates of the nominal model:
/// `τ = D (φ̈_ref + k_p e + k_i ∫ e dt) + V̄ φ̇`, `e = φ̇_ref − φ̇`, the integral kept with
/// the left rectangle rule at the controller's rate.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WheelRateLoop {
    /// Proportional gain `k_p` (s⁻¹).
    pub kp: f64,
    /// Integral gain `k_i` (s⁻²).
    pub ki: f64,
    integral: Vector2<f64>,
    last: Option<(f64, Vector2<f64>)>,
}

impl WheelRateLoop {
    /// A loop with gains `k_p`, `k_i` and an empty integral.
    pub fn new(kp: f64, ki: f64) -> Self {
        WheelRateLoop {
            kp,
            ki,
            integral: Vector2::zeros(),
            last: None,
        }
    }

    /// Empties the integral.
    pub fn reset(&mut self) {
        self.integral = Vector2::zeros();
        self.last = None;
    }

    /// The torque at time `t` for the reference `φ̇_ref`, its rate `φ̈_ref` and the
    /// measured `φ̇` (N m).
    pub fn torque(
        &mut self,
        model: &DiffDriveParams,
        t: f64,
        reference: &Vector2<f64>,
        feedforward: &Vector2<f64>,
        dphi: &Vector2<f64>,
    ) -> Result<Vector2<f64>, ControlError> {
        let err = reference - dphi;
        if let Some((tp, ep)) = self.last {
            self.integral += ep * (t - tp);
        }
        self.last = Some((t, err));
        let acc = feedforward + err * self.kp + self.integral * self.ki;
        let d: Matrix2<f64> = model.d_matrix();
        let tau = d * acc + model.v_bar(dphi) * dphi;
        if tau.iter().all(|x| x.is_finite()) {
            Ok(tau)
        } else {
            Err(ControlError::NonFinite)
        }
    }
}

/// Wheel rates `(φ̇_R, φ̇_L)` of the body rates `(v, ω)` (rad/s).
pub fn wheel_rates(model: &DiffDriveParams, v: f64, w: f64) -> Vector2<f64> {
    Vector2::new(
        v / model.r + w * model.l / model.r,
        v / model.r - w * model.l / model.r,
    )
}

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
    ramp: (f64, Vector2<f64>, Vector2<f64>),
    next_plan: f64,
    wheel_loop: WheelRateLoop,
    diag: Diagnostics,
    /// Scores the window sample by sample (the reference the bound-first search is
    /// tested against).
    sequential: bool,
}

/// A circle containing the forbidden area of `ob`: `(centre, radius)`.
fn bounding_circle(ob: &Obstacle) -> (Vector2<f64>, f64) {
    match ob {
        Obstacle::Circle {
            center,
            radius,
            chi,
        } => (*center, radius * sqrt(1.0 - chi)),
        Obstacle::Ellipse { center, a, chi } => {
            let (p, q, r) = (a[(0, 0)], a[(0, 1)], a[(1, 1)]);
            let l_min = 0.5 * (p + r) - sqrt(0.25 * (p - r) * (p - r) + q * q);
            (*center, sqrt((1.0 - chi) / l_min))
        }
        Obstacle::Polygon(poly) => {
            let v = poly.vertex_slice();
            let mut c = Vector2::zeros();
            for x in v {
                c += x;
            }
            c /= v.len().max(1) as f64;
            let r = v.iter().map(|x| (x - c).norm()).fold(0.0, f64::max);
            (c, r)
        }
    }
}

/// A cheap lower bound of an obstacle's signed distance, computed once per re-plan.
///
/// * The bounding circle `(c, r)`: `d(p) ≥ ‖p − c‖ − r`.
/// * For an ellipse `eᵀAe ≤ ℓ` (`e = p − c`, `ℓ = 1 − χ`) with smallest semi-axis
///   `b = √(ℓ/λ_max(A))`, outside it: `p` lies on the boundary of the homothetic
///   ellipse `E(s) = s E(1)` of scale `s = √(eᵀAe/ℓ) ≥ 1`, and `E(s) = E(1) +
///   (s − 1) E(1)` contains `E(1)` plus the open disc of radius `(s − 1) b` in its
///   interior; so no point of the forbidden ellipse `E(1)` is nearer to `p` than
///   `(s − 1) b`, `d(p) ≥ (s − 1) b` (much tighter than the circle across an elongated
///   ellipse).
///
/// The bound is lowered by `10⁻⁹ (1 + |bound|)` so that rounding can never make it
/// exceed the computed exact distance: an obstacle is skipped only when its exact
/// distance could not have changed the minimum, so the minimum is bit for bit that of
/// evaluating every obstacle.
#[derive(Clone, Copy, Debug)]
struct Bound {
    center: Vector2<f64>,
    radius: f64,
    /// `A/ℓ` and `b` of an ellipse.
    ellipse: Option<(Matrix2<f64>, f64)>,
}

impl Bound {
    fn new(ob: &Obstacle) -> Self {
        let (center, radius) = bounding_circle(ob);
        let ellipse = match ob {
            Obstacle::Ellipse { a, chi, .. } => {
                let level = 1.0 - chi;
                let (p, q, r) = (a[(0, 0)], a[(0, 1)], a[(1, 1)]);
                let l_max = 0.5 * (p + r) + sqrt(0.25 * (p - r) * (p - r) + q * q);
                let b = sqrt(level / l_max);
                if level > 0.0 && b.is_finite() {
                    Some((a / level, b))
                } else {
                    None
                }
            }
            _ => None,
        };
        Bound {
            center,
            radius,
            ellipse,
        }
    }

    #[inline]
    fn lower(&self, p: &Vector2<f64>) -> f64 {
        let e = p - self.center;
        let mut lb = e.norm() - self.radius;
        if let Some((a, b)) = &self.ellipse {
            let s2 = e.dot(&(a * e));
            if s2 > 1.0 {
                lb = lb.max((sqrt(s2) - 1.0) * b);
            }
        }
        lb - 1e-9 * (1.0 + lb.abs())
    }
}

/// The bounds of up to this many obstacles are kept on the stack for one re-plan; the
/// others are computed at each query.
const CACHED_BOUNDS: usize = 32;

/// Rollouts of up to this many points are scored nearest-bound first
/// ([`Dwa::cost`]); longer ones point by point.
const ROLLOUT_BUFFER: usize = 64;

/// Windows of up to this many samples are searched bound first
/// ([`Dwa::search_bounded`]); larger ones sample by sample.
const MAX_SAMPLES: usize = 1024;

/// The headings' `(cos θ, sin θ)` of up to this many rollout points (over all yaw
/// rates of a window) are kept for one bound-first search.
const TRIG_TABLE: usize = 2048;

/// The [`Bound`]s of the first [`CACHED_BOUNDS`] obstacles.
struct Bounds {
    n: usize,
    b: [Bound; CACHED_BOUNDS],
}

impl Bounds {
    fn new(obstacles: &[Obstacle]) -> Self {
        let empty = Bound {
            center: Vector2::zeros(),
            radius: 0.0,
            ellipse: None,
        };
        let mut b = [empty; CACHED_BOUNDS];
        let n = obstacles.len().min(CACHED_BOUNDS);
        for (slot, ob) in b.iter_mut().zip(obstacles) {
            *slot = Bound::new(ob);
        }
        Bounds { n, b }
    }

    #[inline]
    fn lower(&self, i: usize, ob: &Obstacle, p: &Vector2<f64>) -> f64 {
        if i < self.n {
            self.b[i].lower(p)
        } else {
            Bound::new(ob).lower(p)
        }
    }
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

/// Rollout points of a `pythonrobotics` sample: its `while time <= predict_time: time
/// += dt` loop, float accumulation included (30 for 3 s and 0.1 s).
fn rollout_steps(pr: &DwaParams) -> usize {
    let mut steps = 0usize;
    let mut time = 0.0;
    while time <= pr.horizon && steps < 100_000 {
        steps += 1;
        time += pr.rollout_step;
    }
    steps
}

impl DwaParams {
    /// The `pythonrobotics` cost `k_g·heading + k_s (v_max − v) + k_o·obstacle`, in one
    /// order of operations for the cost and its lower bound.
    #[inline]
    fn cost_of(&self, heading: f64, v: f64, obstacle: f64) -> f64 {
        self.to_goal_cost_gain * heading
            + self.speed_cost_gain * (self.v_max - v)
            + self.obstacle_cost_gain * obstacle
    }
}

/// Number of samples `np.arange(lo, hi, step)` yields (at least 1: `lo` itself).
fn arange_len(lo: f64, hi: f64, step: f64) -> usize {
    let n = libm::ceil((hi - lo) / step);
    if n >= 1.0 {
        (n as usize).min(100_000)
    } else {
        1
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
            ramp: (0.0, Vector2::zeros(), Vector2::zeros()),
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
        let (t_plan, from, to) = self.ramp;
        let period = self.params.period;
        let x = (t - t_plan) / period;
        if x < 1.0 {
            (from + (to - from) * x.max(0.0), (to - from) / period)
        } else {
            (to, Vector2::zeros())
        }
    }

    /// Clearance `min(c, min_j d_j(p) − m)` at `p` (m), `c` the cap (`fox1997`).
    pub fn clearance(&self, p: &Vector2<f64>) -> f64 {
        self.clearance_with(&Bounds::new(self.obstacles.as_ref()), p)
    }

    fn clearance_with(&self, bounds: &Bounds, p: &Vector2<f64>) -> f64 {
        let cap = self.params.clearance_cap;
        let m = self.params.margin;
        let mut best = cap;
        for (i, ob) in self.obstacles.as_ref().iter().enumerate() {
            if bounds.lower(i, ob, p) - m >= best {
                continue;
            }
            best = best.min(ob.signed_distance(p) - m);
        }
        best
    }

    /// Smallest exact signed distance from `p` to an obstacle, if it is below `bound`
    /// (m); otherwise some value `≥ bound` (`+∞` without obstacles).
    pub fn distance_below(&self, p: &Vector2<f64>, bound: f64) -> f64 {
        self.distance_below_with(&Bounds::new(self.obstacles.as_ref()), p, bound)
    }

    fn distance_below_with(&self, bounds: &Bounds, p: &Vector2<f64>, bound: f64) -> f64 {
        let mut best = bound;
        for (i, ob) in self.obstacles.as_ref().iter().enumerate() {
            if bounds.lower(i, ob, p) >= best {
                continue;
            }
            best = best.min(ob.signed_distance(p));
        }
        best
    }

    /// The `pythonrobotics` cost `J` of the sample `(v, ω)` from pose `(x, y, θ)`, with
    /// `r0` the signed distance at the pose: `None` if a rollout point collides.
    pub fn cost(&self, pose: (f64, f64, f64), r0: f64, v: f64, w: f64) -> Option<f64> {
        self.cost_with(
            &Bounds::new(self.obstacles.as_ref()),
            pose,
            r0,
            v,
            w,
            f64::INFINITY,
            None,
        )
    }

    /// [`Dwa::cost`], or `None` as soon as the cost is sure to exceed `beat` (the
    /// minimum `r` only falls as more points are scored, so the cost only rises). With
    /// `trig`, the `(cos θ_k, sin θ_k)` of the rollout's headings, computed as here.
    fn cost_with(
        &self,
        bounds: &Bounds,
        pose: (f64, f64, f64),
        r0: f64,
        v: f64,
        w: f64,
        beat: f64,
        trig: Option<&[(f64, f64)]>,
    ) -> Option<f64> {
        let pr = &self.params;
        let threshold = pr.margin.min(r0);
        let steps = rollout_steps(pr);
        let (mut x, mut y, mut th) = pose;
        let mut min_r = r0;
        if steps <= ROLLOUT_BUFFER {
            // The rollout first, with each point's lower bound; then the exact distances,
            // the point of least bound first and the others in order, skipping the points
            // whose bound already shows they neither collide nor lower the minimum. Both
            // the minimum and the collision verdict are order-free, so this is the
            // sequential loop below bit for bit, with far fewer exact distances.
            let mut pts = [(0.0, 0.0, 0.0); ROLLOUT_BUFFER];
            let obstacles = self.obstacles.as_ref();
            for (k, pt) in pts[..steps].iter_mut().enumerate() {
                th += w * pr.rollout_step;
                let (c, s) = match trig {
                    Some(t) => t[k],
                    None => (cos(th), sin(th)),
                };
                x += v * c * pr.rollout_step;
                y += v * s * pr.rollout_step;
                *pt = (x, y, 0.0);
            }
            let heading = self.heading_cost(x, y, th);
            if beat.is_finite() && steps > 0 {
                // Against a best so far, the end point first (where a rollout heading
                // into an obstacle is nearest to it): one exact distance that may show
                // the sample cannot win before any bound is computed.
                let r = self.distance_below_with(
                    bounds,
                    &Vector2::new(x, y),
                    min_r.max(threshold + 1e-12),
                );
                if r <= threshold {
                    return None;
                }
                if r < min_r {
                    min_r = r;
                    if min_r.is_finite() && pr.cost_of(heading, v, 1.0 / min_r.max(1e-9)) > beat {
                        return None;
                    }
                }
            }
            let (mut first, mut first_lb) = (0, f64::INFINITY);
            for (k, pt) in pts[..steps].iter_mut().enumerate() {
                let p = Vector2::new(pt.0, pt.1);
                let mut lb = f64::INFINITY;
                for (i, ob) in obstacles.iter().enumerate() {
                    lb = lb.min(bounds.lower(i, ob, &p));
                }
                pt.2 = lb;
                if lb < first_lb {
                    (first, first_lb) = (k, lb);
                }
            }
            let rest = (0..steps).filter(|&k| k != first);
            for k in core::iter::once(first).chain(rest) {
                // A NaN bound is never skipped.
                let (px, py, lb) = pts[k];
                let bound = min_r.max(threshold + 1e-12);
                if lb >= bound {
                    continue;
                }
                let r = self.distance_below_with(bounds, &Vector2::new(px, py), bound);
                if r <= threshold {
                    return None;
                }
                if r < min_r {
                    min_r = r;
                    if min_r.is_finite() && pr.cost_of(heading, v, 1.0 / min_r.max(1e-9)) > beat {
                        return None;
                    }
                }
            }
        } else {
            for _ in 0..steps {
                th += w * pr.rollout_step;
                x += v * cos(th) * pr.rollout_step;
                y += v * sin(th) * pr.rollout_step;
                // Exact where it matters: the minimum so far, or a possible collision.
                let r = self.distance_below_with(
                    bounds,
                    &Vector2::new(x, y),
                    min_r.max(threshold + 1e-12),
                );
                if r <= threshold {
                    return None;
                }
                min_r = min_r.min(r);
            }
        }
        let obstacle = if min_r.is_finite() {
            1.0 / min_r.max(1e-9)
        } else {
            0.0
        };
        Some(pr.cost_of(self.heading_cost(x, y, th), v, obstacle))
    }

    /// `|wrap(∠(p* − p_e) − θ_e)|` at the rollout's end `(x, y, θ)`.
    #[inline]
    fn heading_cost(&self, x: f64, y: f64, th: f64) -> f64 {
        let bearing = atan2(self.goal.y - y, self.goal.x - x);
        wrap(bearing - th).abs()
    }

    /// The `pythonrobotics` search of the window `v_lo + i Δv` (`i < n_v`), `w_lo + k Δω`
    /// (`k < n_w`), bound first: the best sample and its cost exactly as scoring every
    /// sample in order with [`Dwa::cost`] (the smallest `J`, ties to the later sample),
    /// with far fewer exact distances. `None` when the window is too large for it (or
    /// a bound is not a number), and the caller scores sample by sample.
    ///
    /// 1. Every sample is rolled out (the `sin`/`cos` of the headings, which do not
    ///    depend on `v`, once per yaw rate, kept for step 2) and given the lower bound
    ///    `J_lb = k_g·heading + k_s (v_max − v) + k_o / r_0` of its cost (`min_k r_k ≤ r_0`,
    ///    the start being a rollout point); the heading and speed terms are those of `J`
    ///    bit for bit and rounding is monotone, so `J_lb ≤ J` in floating point too.
    /// 2. Samples are scored exactly in increasing `J_lb`, each abandoned as soon as its
    ///    cost is sure to exceed the best found ([`Dwa::cost_with`]'s `beat`); once `J_lb`
    ///    exceeds the best `J`, no remaining sample can be better or tie, and the search
    ///    stops.
    #[allow(clippy::too_many_arguments)]
    fn search_bounded(
        &self,
        bounds: &Bounds,
        pose: (f64, f64, f64),
        r0: f64,
        (v_lo, n_v): (f64, usize),
        (w_lo, n_w): (f64, usize),
    ) -> Option<Option<(f64, (f64, f64))>> {
        let pr = &self.params;
        let steps = rollout_steps(pr);
        let obstacles = self.obstacles.as_ref();
        let gains_ok = [
            pr.to_goal_cost_gain,
            pr.speed_cost_gain,
            pr.obstacle_cost_gain,
        ]
        .iter()
        .all(|g| g.is_finite() && *g >= 0.0);
        let n = n_v.checked_mul(n_w)?;
        if !gains_ok
            || !r0.is_finite()
            || steps > ROLLOUT_BUFFER
            || n > MAX_SAMPLES
            || n_w.checked_mul(steps)? > TRIG_TABLE
            || obstacles.len() > bounds.n
        {
            return None;
        }
        let mut lower = [(0.0f64, 0u32); MAX_SAMPLES];
        let mut table = [(0.0f64, 0.0f64); TRIG_TABLE];
        for (k, trig) in table.chunks_exact_mut(steps).take(n_w).enumerate() {
            let wk = w_lo + k as f64 * pr.yaw_rate_resolution;
            let mut th = pose.2;
            for t in trig.iter_mut() {
                th += wk * pr.rollout_step;
                *t = cos_sin(th);
            }
            for i in 0..n_v {
                let vi = v_lo + i as f64 * pr.v_resolution;
                let (mut x, mut y) = (pose.0, pose.1);
                for &(c, s) in trig.iter() {
                    x += vi * c * pr.rollout_step;
                    y += vi * s * pr.rollout_step;
                }
                let jl = pr.cost_of(self.heading_cost(x, y, th), vi, 1.0 / r0.max(1e-9));
                if jl.is_nan() {
                    return None;
                }
                // The index of the sample in the sequential order (v outer, ω inner).
                let idx = i * n_w + k;
                lower[idx] = (jl, idx as u32);
            }
        }
        let lower = &mut lower[..n];
        lower.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        let mut best: Option<(f64, usize)> = None;
        for &(jl, idx) in lower.iter() {
            let idx = idx as usize;
            if matches!(best, Some((b, _)) if jl > b) {
                break;
            }
            let (i, k) = (idx / n_w, idx % n_w);
            let vi = v_lo + i as f64 * pr.v_resolution;
            let wk = w_lo + k as f64 * pr.yaw_rate_resolution;
            let beat = best.map_or(f64::INFINITY, |(b, _)| b);
            let trig = &table[k * steps..(k + 1) * steps];
            if let Some(j) = self.cost_with(bounds, pose, r0, vi, wk, beat, Some(trig)) {
                if !matches!(best, Some((b, bi)) if b < j || (b == j && bi > idx)) {
                    best = Some((j, idx));
                }
            }
        }
        Some(best.map(|(j, idx)| {
            let (i, k) = (idx / n_w, idx % n_w);
            (
                j,
                (
                    v_lo + i as f64 * pr.v_resolution,
                    w_lo + k as f64 * pr.yaw_rate_resolution,
                ),
            )
        }))
    }

    /// Scores one sample `(v, ω)` from pose `(x, y, θ)` with the `fox1997` objective:
    /// `Some(G)` if admissible.
    pub fn score(&self, pose: (f64, f64, f64), v: f64, w: f64) -> Option<f64> {
        self.score_with(&Bounds::new(self.obstacles.as_ref()), pose, v, w)
    }

    fn score_with(&self, bounds: &Bounds, pose: (f64, f64, f64), v: f64, w: f64) -> Option<f64> {
        let pr = &self.params;
        let (x0, y0, th0) = pose;
        let d_goal = (self.goal - Vector2::new(x0, y0)).norm();
        if v > sqrt(2.0 * pr.accel * d_goal) {
            return None;
        }
        // Collision threshold: the inflated boundary, or the current clearance if the
        // vehicle is already inside the margin (so that it may back out of it).
        let c0 = self.clearance_with(bounds, &Vector2::new(x0, y0));
        let threshold = c0.min(0.0);
        let n = libm::ceil(pr.horizon / pr.rollout_step).max(1.0) as usize;
        let mut free = pr.clearance_cap;
        let mut end = (x0, y0, th0);
        for k in 1..=n {
            let t = (k as f64 * pr.rollout_step).min(pr.horizon);
            let th = th0 + w * t;
            let (x, y) = if w.abs() > 1e-9 {
                (
                    x0 + v / w * (sin(th) - sin(th0)),
                    y0 - v / w * (cos(th) - cos(th0)),
                )
            } else {
                (x0 + v * t * cos(th0), y0 + v * t * sin(th0))
            };
            if self.clearance_with(bounds, &Vector2::new(x, y)) <= threshold {
                // Free path length: the arc travelled before this check point.
                free = free.min(v * (k - 1) as f64 * pr.rollout_step);
                break;
            }
            end = (x, y, th);
        }
        if c0 <= 0.0 && v == 0.0 && w == 0.0 {
            // Standing still inside the margin is never admissible.
            return None;
        }
        if v * pr.period + v * v / (2.0 * pr.accel) > free {
            return None;
        }
        let bearing = atan2(self.goal.y - end.1, self.goal.x - end.0);
        let heading = 1.0 - wrap(bearing - end.2).abs() / PI;
        let clearance = free / pr.clearance_cap;
        let velocity = if pr.v_max > 0.0 { v / pr.v_max } else { 0.0 };
        Some(
            pr.heading_weight * heading
                + pr.clearance_weight * clearance
                + pr.velocity_weight * velocity,
        )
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

    fn plan_pythonrobotics(
        &self,
        pose: (f64, f64, f64),
        v: f64,
        w: f64,
    ) -> ((f64, f64), Option<f64>) {
        let pr = &self.params;
        let t = pr.period;
        let p = Vector2::new(pose.0, pose.1);
        let d_goal = (self.goal - p).norm();
        if d_goal <= pr.stop_radius {
            return ((0.0, 0.0), Some(0.0));
        }
        let cap = sqrt(2.0 * pr.accel * d_goal).min(pr.v_max);
        let v_hi = (v + pr.accel * t).min(cap);
        let v_lo = (v - pr.accel * t).max(pr.v_min).min(v_hi);
        let w_hi = (w + pr.yaw_accel * t).min(pr.omega_max);
        let w_lo = (w - pr.yaw_accel * t).max(-pr.omega_max).min(w_hi);
        let bounds = Bounds::new(self.obstacles.as_ref());
        let r0 = self.distance_below_with(&bounds, &p, f64::INFINITY);
        let n_v = arange_len(v_lo, v_hi, pr.v_resolution);
        let n_w = arange_len(w_lo, w_hi, pr.yaw_rate_resolution);
        let best = match self.search_bounded(&bounds, pose, r0, (v_lo, n_v), (w_lo, n_w)) {
            Some(best) if !self.sequential => best,
            _ => self.search_sequential(&bounds, pose, r0, (v_lo, n_v), (w_lo, n_w)),
        };
        match best {
            Some((j, (vc, mut wc))) => {
                if vc.abs() < pr.stuck_threshold && v.abs() < pr.stuck_threshold {
                    wc = -pr.yaw_accel.min(pr.omega_max);
                }
                ((vc, wc), Some(j))
            }
            None => (self.brake(v, w), None),
        }
    }

    /// Every sample of the window scored in order with [`Dwa::cost`]; the smallest `J`,
    /// ties to the later sample (PythonRobotics' `min_cost >= final_cost`).
    fn search_sequential(
        &self,
        bounds: &Bounds,
        pose: (f64, f64, f64),
        r0: f64,
        (v_lo, n_v): (f64, usize),
        (w_lo, n_w): (f64, usize),
    ) -> Option<(f64, (f64, f64))> {
        let pr = &self.params;
        let mut best: Option<(f64, (f64, f64))> = None;
        for i in 0..n_v {
            let vi = v_lo + i as f64 * pr.v_resolution;
            for k in 0..n_w {
                let wk = w_lo + k as f64 * pr.yaw_rate_resolution;
                if let Some(j) = self.cost_with(bounds, pose, r0, vi, wk, f64::INFINITY, None) {
                    if !matches!(best, Some((b, _)) if b < j) {
                        best = Some((j, (vi, wk)));
                    }
                }
            }
        }
        best
    }

    fn plan_fox1997(&self, pose: (f64, f64, f64), v: f64, w: f64) -> ((f64, f64), Option<f64>) {
        let pr = &self.params;
        let t = pr.period;
        let v_lo = (v - pr.accel * t).max(0.0).min(pr.v_max);
        let v_hi = (v + pr.accel * t).min(pr.v_max).max(v_lo);
        let w_lo = (w - pr.yaw_accel * t).max(-pr.omega_max).min(pr.omega_max);
        let w_hi = (w + pr.yaw_accel * t).min(pr.omega_max).max(w_lo);
        let grid = |lo: f64, hi: f64, n: usize, i: usize| {
            if n <= 1 {
                0.5 * (lo + hi)
            } else {
                lo + (hi - lo) * i as f64 / (n - 1) as f64
            }
        };
        let bounds = Bounds::new(self.obstacles.as_ref());
        let mut best: Option<(f64, (f64, f64))> = None;
        for i in 0..pr.samples_v.max(1) {
            let vi = grid(v_lo, v_hi, pr.samples_v, i);
            for k in 0..pr.samples_omega.max(1) {
                let wk = grid(w_lo, w_hi, pr.samples_omega, k);
                if let Some(g) = self.score_with(&bounds, pose, vi, wk) {
                    if !matches!(best, Some((b, _)) if g <= b) {
                        best = Some((g, (vi, wk)));
                    }
                }
            }
        }
        match best {
            Some((g, c)) => (c, Some(g)),
            None => (self.brake(v.max(0.0), w), None),
        }
    }
}

impl<S: AsRef<[Obstacle]>> Controller for Dwa<S> {
    fn reset(&mut self, t0: f64, _meas: &State) {
        self.command = (0.0, 0.0);
        self.ramp = (t0, Vector2::zeros(), Vector2::zeros());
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
            self.ramp = (t, self.reference(t).0, target);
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Without obstacles and facing the goal, the best command speeds up straight on.
    #[test]
    fn free_space_plan_accelerates_towards_the_goal() {
        let dwa = Dwa::new(
            DwaParams::fox1997(),
            DiffDriveParams::default(),
            Vector2::new(10.0, 0.0),
            [] as [Obstacle; 0],
        );
        let ((v, w), score) = dwa.plan((0.0, 0.0, 0.0), 0.5, 0.0);
        assert!(score.is_some());
        assert!((v - 0.6).abs() < 1e-12, "v = {v}");
        assert!(w.abs() < 1e-12, "ω = {w}");
    }

    /// SplitMix64: a small deterministic generator for the cases below.
    struct Rng(u64);

    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        }
        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.next()
        }
    }

    /// `cos_sin` is `(cos, sin)` bit for bit, on tiny, ordinary and huge angles.
    #[test]
    fn cos_sin_is_cos_and_sin_bit_for_bit() {
        let mut rng = Rng(1);
        for i in 0..200_000 {
            let th = match i % 4 {
                0 => rng.range(-8.0, 8.0),
                1 => rng.range(-1.0, 1.0) * libm::pow(10.0, rng.range(-12.0, 0.0)),
                2 => (rng.next() - 0.5) * 1e6,
                _ => (i / 4) as f64 * 0.5 * PI * if i % 8 == 3 { 1.0 } else { -1.0 },
            };
            let (c, s) = cos_sin(th);
            assert_eq!(c.to_bits(), cos(th).to_bits(), "cos {th:e}");
            assert_eq!(s.to_bits(), sin(th).to_bits(), "sin {th:e}");
        }
    }

    /// The bound-first search of the `pythonrobotics` window gives the command and cost
    /// of the sequential search bit for bit: random scenes of an ellipse, a circle and
    /// a triangle, random poses and previous commands, random gains (all zero in one
    /// case of eight, where every sample ties and the last admissible one wins) and
    /// resolutions; and it is the search that ran (not the fallback) in most cases.
    #[test]
    fn bound_first_search_is_the_sequential_search_bit_for_bit() {
        let mut rng = Rng(7);
        let mut searched = 0;
        let mut admissible = 0;
        let cases = 4000;
        for case in 0..cases {
            let a11 = rng.range(0.1, 1.5);
            let a22 = rng.range(0.1, 1.5);
            let a12 = rng.range(-0.9, 0.9) * sqrt(a11 * a22);
            let (cx, cy) = (rng.range(-4.0, 4.0), rng.range(-4.0, 4.0));
            let (tx, ty) = (rng.range(-4.0, 4.0), rng.range(-4.0, 4.0));
            let obs = [
                Obstacle::Ellipse {
                    center: Vector2::new(rng.range(-4.0, 4.0), rng.range(-4.0, 4.0)),
                    a: Matrix2::new(a11, a12, a12, a22),
                    chi: rng.range(0.0, 0.5),
                },
                Obstacle::Circle {
                    center: Vector2::new(cx, cy),
                    radius: rng.range(0.2, 1.5),
                    chi: 0.0,
                },
                Obstacle::Polygon(
                    crate::obstacle::Polygon::from_half_planes(
                        &[
                            (Vector2::new(-1.0, -1.0), -(tx + ty) - 1.0),
                            (Vector2::new(1.0, 0.0), tx + 1.0),
                            (Vector2::new(0.0, 1.0), ty + 1.0),
                        ],
                        0.0,
                    )
                    .unwrap(),
                ),
            ];
            let mut params = DwaParams::default();
            if case % 8 == 0 {
                params.to_goal_cost_gain = 0.0;
                params.speed_cost_gain = 0.0;
                params.obstacle_cost_gain = 0.0;
            } else {
                params.to_goal_cost_gain = rng.range(0.0, 1.0);
                params.speed_cost_gain = rng.range(0.0, 2.0);
                params.obstacle_cost_gain = rng.range(0.0, 2.0);
            }
            if case % 3 == 0 {
                params.v_resolution = rng.range(0.01, 0.1);
                params.yaw_rate_resolution = rng.range(0.01, 0.1);
                params.margin = rng.range(0.0, 0.6);
            }
            let goal = Vector2::new(rng.range(-6.0, 6.0), rng.range(-6.0, 6.0));
            let fast = Dwa::new(params, DiffDriveParams::default(), goal, obs);
            let slow = fast.clone().with_sequential_search(true);
            let pose = (
                rng.range(-6.0, 6.0),
                rng.range(-6.0, 6.0),
                rng.range(-4.0, 4.0),
            );
            let (v, w) = (rng.range(-0.5, 1.0), rng.range(-1.5, 1.5));
            let ((fv, fw), fj) = fast.plan(pose, v, w);
            let ((sv, sw), sj) = slow.plan(pose, v, w);
            assert_eq!(
                (fv.to_bits(), fw.to_bits(), fj.map(f64::to_bits)),
                (sv.to_bits(), sw.to_bits(), sj.map(f64::to_bits)),
                "case {case}: bound first ({fv}, {fw}, {fj:?}), sequential ({sv}, {sw}, {sj:?})"
            );
            admissible += usize::from(fj.is_some());
            // Did the bound-first search run? (The same window as `plan_pythonrobotics`.)
            let p = Vector2::new(pose.0, pose.1);
            let d_goal = (goal - p).norm();
            if d_goal > params.stop_radius {
                let t = params.period;
                let cap = sqrt(2.0 * params.accel * d_goal).min(params.v_max);
                let v_hi = (v + params.accel * t).min(cap);
                let v_lo = (v - params.accel * t).max(params.v_min).min(v_hi);
                let w_hi = (w + params.yaw_accel * t).min(params.omega_max);
                let w_lo = (w - params.yaw_accel * t).max(-params.omega_max).min(w_hi);
                let bounds = Bounds::new(fast.obstacles.as_ref());
                let r0 = fast.distance_below_with(&bounds, &p, f64::INFINITY);
                let n_v = arange_len(v_lo, v_hi, params.v_resolution);
                let n_w = arange_len(w_lo, w_hi, params.yaw_rate_resolution);
                if fast
                    .search_bounded(&bounds, pose, r0, (v_lo, n_v), (w_lo, n_w))
                    .is_some()
                {
                    searched += 1;
                }
            }
        }
        assert!(
            searched > cases * 9 / 10,
            "bound first in {searched} of {cases}"
        );
        assert!(admissible > cases / 2, "{admissible} of {cases} admissible");
    }

    /// An obstacle ahead inside the braking distance makes driving on inadmissible, and
    /// the planner slows down; farther away it keeps the speed.
    #[test]
    fn obstacle_ahead_inside_the_braking_distance_slows_down() {
        let obs = [Obstacle::Circle {
            center: Vector2::new(1.3, 0.0),
            radius: 0.5,
            chi: 0.0,
        }];
        let dwa = Dwa::new(
            DwaParams::fox1997(),
            DiffDriveParams::default(),
            Vector2::new(10.0, 0.0),
            obs,
        );
        // Inflated boundary 0.3 m ahead; braking from 0.8 m/s at 1 m/s² takes 0.32 m.
        assert_eq!(dwa.score((0.0, 0.0, 0.0), 0.8, 0.0), None);
        let ((v, _), _) = dwa.plan((0.0, 0.0, 0.0), 0.8, 0.0);
        assert!(v < 0.8, "v = {v}");
        let ((v, _), score) = dwa.plan((-3.0, 0.0, 0.0), 0.8, 0.0);
        assert!(score.is_some() && v >= 0.8, "v = {v}");
    }
}
