//! Dynamic window approach (Fox, Burgard, Thrun 1997) with a velocity-tracking torque
//! loop. A baseline for the ASG-ISM law.
//!
//! # Law
//!
//! Every `T` seconds (the re-planning period) the planner searches the *dynamic window*
//! of forward speeds and yaw rates reachable within `T` from the measured `(v, ω)`
//! (rows 1–3 of (24)):
//!
//! ```text
//! V_d = [v − a T, v + a T] ∩ [0, v_max]  ×  [ω − α T, ω + α T] ∩ [−ω_max, ω_max],
//! ```
//!
//! on an `n_v × n_ω` grid. Each sample `(v_i, ω_k)` is rolled out as the unicycle
//! kinematics of the axle midpoint, `ẋ = v cos θ, ẏ = v sin θ, θ̇ = ω`, on the exact arc
//! for the horizon `H`, checked every `Δ` seconds, and scored
//!
//! ```text
//! G = α_h · heading + β · dist + γ · velocity,
//! heading  = 1 − |∠(p* − p_e) − θ_e| / π     (goal bearing at the end of the free arc)
//! dist     = min(s_free, c) / c               (s_free: arc length before a collision)
//! velocity = v / v_max
//! ```
//!
//! A check point collides when its clearance `min_j d_j − m` is at most 0 (or, if the
//! vehicle is already inside the margin, at most the current clearance, so that it can
//! back out), with `d_j` the exact signed distance [`Obstacle::signed_distance`], `m`
//! the margin and `c` the cap of the distance term; without a collision within `H`,
//! `s_free = c`. A sample is admissible if the vehicle can still brake before the
//! collision: Fox et al.'s admissible velocities `v ≤ √(2 a s_free)`, with the distance
//! covered before braking can start — one re-planning period later — added,
//! `v T + v²/(2a) ≤ s_free` (without that term a sample admissible at one re-plan can
//! leave no admissible sample at the next). As an addition to the paper, which has no
//! notion of stopping, the vehicle must also be able to stop at the goal,
//! `v ≤ √(2 a ‖p* − p‖)`. The best admissible sample is the command `(v_c, ω_c)`; with
//! none admissible the command is the hardest braking the window allows along the
//! current arc (speed `max(v − aT, 0)`, curvature `ω/v` kept).
//!
//! A computed-torque PI loop on the wheel rates tracks the command on the nominal
//! model. The wheel-rate reference ramps from its value at the re-plan to the new
//! command over one period `T` (so that the window's accelerations are what the loop
//! is asked for) and is then held:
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
//! The exact distance to an obstacle is computed only where the point is within `c + m`
//! of the obstacle's bounding circle; farther away the clearance is capped at `c`, which
//! cannot be a collision.
//!
//! The diagnostics report the best score `G` as the cost (−1 when no sample was
//! admissible); there is no sliding variable (`n = 0`).
//!
//! # Assumptions
//! `q, φ̇` measured; obstacles known; the commanded velocities are reached within `T`
//! (the window is built so that they are, with accelerations `a`, `α`). Like every
//! local planner, DWA can stop or circle in front of obstacles that block the goal
//! bearing; no global path is given to it.
//!
//! # Requirements on the plant
//! The nominal model [`Dwa::model`] in the torque loop; the PI loop rejects a constant
//! or slowly varying `F̄`.
//!
//! # Reference
//! D. Fox, W. Burgard, S. Thrun, "The dynamic window approach to collision avoidance",
//! IEEE Robotics & Automation Magazine 4(1):23–33, 1997.

use super::{ControlError, Controller, Diagnostics};
use crate::obstacle::Obstacle;
use crate::vehicle::{DiffDriveParams, State};
use core::f64::consts::PI;
use libm::{atan2, cos, sin, sqrt};
use nalgebra::{Matrix2, Vector2};

/// Tuning of the dynamic window approach (SI units, radians).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DwaParams {
    /// Largest forward speed `v_max` (m/s). Default 1.
    pub v_max: f64,
    /// Largest yaw rate `ω_max` (rad/s). Default 1.5.
    pub omega_max: f64,
    /// Forward acceleration `a` of the window and of braking (m/s²). Default 1.
    pub accel: f64,
    /// Yaw acceleration `α` of the window (rad/s²). Default 2.
    pub yaw_accel: f64,
    /// Re-planning period `T` (s). Default 0.1.
    pub period: f64,
    /// Rollout horizon `H` (s). Default 2.
    pub horizon: f64,
    /// Rollout check step `Δ` (s). Default 0.1.
    pub rollout_step: f64,
    /// Number of speed samples `n_v` (≥ 1). Default 11.
    pub samples_v: usize,
    /// Number of yaw-rate samples `n_ω` (≥ 1). Default 21.
    pub samples_omega: usize,
    /// Weight `α_h` of the heading term. Default 2.
    pub heading_weight: f64,
    /// Weight `β` of the free-path-length (`dist`) term. Default 0.2.
    pub clearance_weight: f64,
    /// Weight `γ` of the velocity term. Default 0.2.
    pub velocity_weight: f64,
    /// Cap `c` of the free-path-length term (m). Default 2.
    pub clearance_cap: f64,
    /// Margin `m` by which every obstacle is inflated (m). Default 0.5.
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
            v_max: 1.0,
            omega_max: 1.5,
            accel: 1.0,
            yaw_accel: 2.0,
            period: 0.1,
            horizon: 2.0,
            rollout_step: 0.1,
            samples_v: 11,
            samples_omega: 21,
            heading_weight: 2.0,
            clearance_weight: 0.2,
            velocity_weight: 0.2,
            clearance_cap: 2.0,
            margin: 0.5,
            kp: 10.0,
            ki: 25.0,
        }
    }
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
    integral: Vector2<f64>,
    last: Option<(f64, Vector2<f64>)>,
    diag: Diagnostics,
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
            integral: Vector2::zeros(),
            last: None,
            diag: Diagnostics::default(),
        }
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

    /// Clearance `min(c, min_j d_j(p) − m)` at `p` (m), `c` the cap.
    pub fn clearance(&self, p: &Vector2<f64>) -> f64 {
        let cap = self.params.clearance_cap;
        let m = self.params.margin;
        let mut best = cap;
        for ob in self.obstacles.as_ref() {
            let (c, r) = bounding_circle(ob);
            if (p - c).norm() - r - m >= best {
                continue;
            }
            best = best.min(ob.signed_distance(p) - m);
        }
        best
    }

    /// Scores one sample `(v, ω)` from pose `(x, y, θ)`: `Some(G)` if admissible.
    pub fn score(&self, pose: (f64, f64, f64), v: f64, w: f64) -> Option<f64> {
        let pr = &self.params;
        let (x0, y0, th0) = pose;
        let d_goal = (self.goal - Vector2::new(x0, y0)).norm();
        if v > sqrt(2.0 * pr.accel * d_goal) {
            return None;
        }
        // Collision threshold: the inflated boundary, or the current clearance if the
        // vehicle is already inside the margin (so that it may back out of it).
        let c0 = self.clearance(&Vector2::new(x0, y0));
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
            if self.clearance(&Vector2::new(x, y)) <= threshold {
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
    /// command and its score (`None` if no sample is admissible).
    pub fn plan(&self, pose: (f64, f64, f64), v: f64, w: f64) -> ((f64, f64), Option<f64>) {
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
        let mut best: Option<(f64, (f64, f64))> = None;
        for i in 0..pr.samples_v.max(1) {
            let vi = grid(v_lo, v_hi, pr.samples_v, i);
            for k in 0..pr.samples_omega.max(1) {
                let wk = grid(w_lo, w_hi, pr.samples_omega, k);
                if let Some(g) = self.score(pose, vi, wk) {
                    if !matches!(best, Some((b, _)) if g <= b) {
                        best = Some((g, (vi, wk)));
                    }
                }
            }
        }
        match best {
            Some((g, c)) => (c, Some(g)),
            None => {
                // Hardest braking the window allows, along the current arc.
                let vb = (v - pr.accel * t).max(0.0);
                let wb = if v > 1e-9 { w * vb / v } else { 0.0 };
                ((vb, wb), None)
            }
        }
    }
}

impl<S: AsRef<[Obstacle]>> Controller for Dwa<S> {
    fn reset(&mut self, t0: f64, _meas: &State) {
        self.command = (0.0, 0.0);
        self.ramp = (t0, Vector2::zeros(), Vector2::zeros());
        self.next_plan = t0;
        self.integral = Vector2::zeros();
        self.last = None;
        self.diag = Diagnostics::default();
    }

    fn update(&mut self, t: f64, meas: &State) -> Result<Vector2<f64>, ControlError> {
        let m = &self.model;
        let (v, w) = m.body_rates(&meas.dphi);
        if t >= self.next_plan - 1e-9 * self.params.period {
            let pose = (meas.q[0], meas.q[1], meas.q[2]);
            let (cmd, score) = self.plan(pose, v, w);
            self.command = cmd;
            let (vc, wc) = cmd;
            let target = Vector2::new(vc / m.r + wc * m.l / m.r, vc / m.r - wc * m.l / m.r);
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
        let err = reference - meas.dphi;
        if let Some((tp, ep)) = self.last {
            self.integral += ep * (t - tp);
        }
        self.last = Some((t, err));
        let acc = feedforward + err * self.params.kp + self.integral * self.params.ki;
        let d: Matrix2<f64> = m.d_matrix();
        let tau = d * acc + m.v_bar(&meas.dphi) * meas.dphi;
        if tau.iter().all(|x| x.is_finite()) {
            Ok(tau)
        } else {
            Err(ControlError::NonFinite)
        }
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
            DwaParams::default(),
            DiffDriveParams::default(),
            Vector2::new(10.0, 0.0),
            [] as [Obstacle; 0],
        );
        let ((v, w), score) = dwa.plan((0.0, 0.0, 0.0), 0.5, 0.0);
        assert!(score.is_some());
        assert!((v - 0.6).abs() < 1e-12, "v = {v}");
        assert!(w.abs() < 1e-12, "ω = {w}");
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
            DwaParams::default(),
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
