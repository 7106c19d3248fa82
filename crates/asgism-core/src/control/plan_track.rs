//! `plan-track`: a stored global path tracked by regulated pure pursuit, through the
//! wheel-rate loop. A baseline for the ASG-ISM law: "global plan + tracker", what Nav2
//! users run.
//!
//! # Law
//!
//! The path is a polyline `P_0 … P_N` (`P_N` the goal) given at reset; the law may
//! also be given the obstacles (steps 4 and 5; without them it knows nothing beyond the
//! path, as in round 1). At every update, from the measured pose
//! `(x, y, θ)` and body rates `(v, ω)` (rows 1–3 of (24)):
//!
//! 1. **Progress.** `i` is the path vertex nearest to `p = (x, y)` among the vertices from
//!    the previous `i` to the first one farther than `L_max + ‖p − P_i‖` along the path
//!    (monotone: the tracker never jumps back, nor across a bend it has not reached).
//! 2. **Look-ahead distance, scaled with speed** (Macenski et al. 2023, §3.2):
//!    `L₀ = clamp(|v_c| t_L, L_min, L_max)`, `v_c` the current speed command. The
//!    look-ahead point `g(L)` is the point of the path after `i` at distance `L` from
//!    `p` (on the first segment that leaves the disc of radius `L`), or the goal when the
//!    rest of the path lies inside that disc.
//! 3. **Pure pursuit.** With `(g_x', g_y')` the look-ahead point in the body frame and
//!    `d = ‖g − p‖`, the arc through it has curvature `κ = 2 g_y' / d²` (Coulter 1992).
//! 4. **Collision check of the look-ahead arc** (Macenski et al. 2023, §3.4, there on
//!    the projected command): when the law knows the obstacles ([`PlanTrack::with_obstacles`]),
//!    the arc from `p` (tangent to the heading) to `g(L)` must keep the body disc of
//!    radius `r` (`body_radius`) clear by `collision_margin`: sampled every `δ = 0.05 m`,
//!    each sample's clearance `≥ r + collision_margin + δ/2` (a distance is 1-Lipschitz,
//!    so the whole arc is certified). Pure pursuit cuts a bend inwards by about
//!    `L²/(2R)` (`R` the bend's radius), so a shorter look-ahead cuts less: if the arc
//!    fails, `L` is retried at `(L₀ + L_min)/2` and at `L_min`; if `L_min` fails too, it is
//!    kept (the path's own margin is then the only protection, and step 5 slows down).
//!    An arc of heading error `|ε| ≤ π/2` lies within `d` of `p`, so a clearance
//!    `c(p) ≥ d + r + collision_margin` skips the sampling.
//! 5. **Regulated speed** (Macenski et al. 2023, §3.3): the speed target is
//!    `v* = min(v_reg, ω_max/|κ|, √(a ‖P_N − p‖))` with
//!    `v_reg = max(v_min, v_max · min(1, R/R_min) · min(1, (c(p) − r)/d_prox))` — the
//!    curvature heuristic (`R = 1/|κ|` below `min_turn_radius`) and the proximity
//!    heuristic (body clearance `c(p) − r` below `proximity_distance`, only with known
//!    obstacles), floored at `v_min` (`min_speed`) — then the yaw-rate limit and braking
//!    to rest at the goal with deceleration `a/2`; within `stop_radius` of the goal
//!    `v* = 0`. If the heading error to `g` exceeds `rotate_threshold`, the vehicle stops
//!    and rotates in place towards `g` (Nav2's rotate-to-heading).
//! 6. **Rate limits.** `v_c` moves towards `v*` by at most `a Δt` per update, and
//!    `ω_c` towards `v_c κ` (clamped to `±ω_max`; `±ω_max·sign` when rotating) by at
//!    most `α Δt`, `Δt` the time since the previous update.
//! 7. **Torque.** The wheel rates `φ̇_ref` of `(v_c, ω_c)`, with `φ̈_ref` their
//!    difference quotient over `Δt`, go to the computed-torque PI loop
//!    [`WheelRateLoop`] on the nominal model:
//!    `τ = D (φ̈_ref + k_p (φ̇_ref − φ̇) + k_i ∫ (φ̇_ref − φ̇) dt) + V̄ φ̇`.
//!
//! The diagnostics report the distance left along the path (from `P_i`) as the cost;
//! there is no sliding variable (`n = 0`). With an empty path the law reports
//! [`ControlError::NoPath`].
//!
//! # Assumptions
//! `q, φ̇` measured. The path is collision-free for the vehicle's disc with a margin
//! that covers the tracking error: pure pursuit cuts a corner inwards by up to about
//! `L²/(2 R_c)` on an arc of radius `R_c`, and the torque loop lags by a fraction of
//! `v_max·T_loop`. Without obstacles ([`PlanTrack::new`]) safety is the plan's margin
//! alone; with them (step 4) the look-ahead shrinks to `L_min` where its arc would
//! touch, so the cut is at most about `L_min²/(2R_c)` there (0.05 m for `L_min = 0.3 m`
//! around a wall's end of radius 0.9 m, 0.09 m at 0.5 m), and the proximity heuristic
//! slows the vehicle, which shrinks the loop's lag. Not a guarantee: the torque loop's
//! tracking error is not bounded here; measured in
//! `crates/asgism-sim/tests/safe_mazes.rs` and `plan_track.rs`.
//!
//! # Requirements on the plant
//! The nominal model [`PlanTrack::model`] in the torque loop; the PI loop rejects a
//! constant or slowly varying `F̄`.
//!
//! # Reference
//! R. C. Coulter, "Implementation of the pure pursuit path tracking algorithm",
//! Carnegie Mellon University, CMU-RI-TR-92-01, 1992. S. Macenski, S. Singh, F. Martín,
//! J. Ginés, "Regulated pure pursuit for robot path tracking", Autonomous Robots 47,
//! 2023 (arXiv:2305.20026).

use super::asg_ism_safe::bounding_circle;
use super::dwa::{wheel_rates, WheelRateLoop};
use super::{ControlError, Controller, Diagnostics};
use crate::obstacle::Obstacle;
use crate::vehicle::{DiffDriveParams, State};
use core::f64::consts::PI;
use libm::{atan2, ceil, cos, sin, sqrt};
use nalgebra::Vector2;

/// Tuning of `plan-track` (SI units, radians).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanTrackParams {
    /// Largest look-ahead distance `L_max` (m), `> 0` and `≥ min_look_ahead`.
    /// Default 0.6.
    pub look_ahead: f64,
    /// Smallest look-ahead distance `L_min` (m), `> 0`. Default 0.3 (Nav2's
    /// `min_lookahead_dist`).
    pub min_look_ahead: f64,
    /// Look-ahead time `t_L` (s), `≥ 0`: `L₀ = clamp(|v_c| t_L, L_min, L_max)`; 0 keeps
    /// `L_min`. Default 1.2 (`L_max` from 0.5 m/s; Nav2: 1.5).
    pub look_ahead_time: f64,
    /// Curvature heuristic: below this radius of the pure-pursuit arc the speed is
    /// scaled by `R/R_min` (m), `≥ 0` (0 switches it off). Default 0.9 (Nav2's
    /// `regulated_linear_scaling_min_radius`).
    pub min_turn_radius: f64,
    /// Floor `v_min` of the regulated speed (m/s), `≥ 0`. Default 0.25 (Nav2's
    /// `regulated_linear_scaling_min_speed`).
    pub min_speed: f64,
    /// Proximity heuristic: below this body clearance the speed is scaled by
    /// `(c(p) − r)/d_prox` (m), `≥ 0` (0 switches it off). Default 0.3 (Nav2's
    /// `cost_scaling_dist`). Needs the obstacles.
    pub proximity_distance: f64,
    /// Radius `r` of the body disc for the collision check and the proximity heuristic
    /// (m), `≥ 0`. Default 0.2.
    pub body_radius: f64,
    /// Clearance the look-ahead arc must keep beyond the body disc (m), `≥ 0`.
    /// Default 0.05.
    pub collision_margin: f64,
    /// Largest forward speed `v_max` (m/s). Default 1.
    pub v_max: f64,
    /// Largest yaw rate `ω_max` (rad/s). Default 1.5.
    pub omega_max: f64,
    /// Forward acceleration `a` (m/s²). Default 1.
    pub accel: f64,
    /// Yaw acceleration `α` (rad/s²). Default 2.
    pub yaw_accel: f64,
    /// Heading error to the look-ahead point above which the vehicle rotates in place
    /// (rad). Default π/4 (Nav2's `rotate_to_heading_min_angle` 0.785).
    pub rotate_threshold: f64,
    /// Within this distance of the goal the speed target is zero (m). Default 0.05.
    pub stop_radius: f64,
    /// Proportional gain `k_p` of the wheel-rate loop (s⁻¹). Default 10.
    pub kp: f64,
    /// Integral gain `k_i` of the wheel-rate loop (s⁻²). Default 25.
    pub ki: f64,
}

impl Default for PlanTrackParams {
    fn default() -> Self {
        PlanTrackParams {
            look_ahead: 0.6,
            min_look_ahead: 0.3,
            look_ahead_time: 1.2,
            min_turn_radius: 0.9,
            min_speed: 0.25,
            proximity_distance: 0.3,
            body_radius: 0.2,
            collision_margin: 0.05,
            v_max: 1.0,
            omega_max: 1.5,
            accel: 1.0,
            yaw_accel: 2.0,
            rotate_threshold: PI / 4.0,
            stop_radius: 0.05,
            kp: 10.0,
            ki: 25.0,
        }
    }
}

/// Why a [`PlanTrackParams`] cannot be used: the field and a message.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InvalidParam {
    /// The field's name.
    pub field: &'static str,
    /// What it must be.
    pub message: &'static str,
}

impl PlanTrackParams {
    /// Checks every field (finite; the look-ahead distances, limits and accelerations
    /// `> 0`, `look_ahead ≥ min_look_ahead`; the rest `≥ 0`).
    pub fn validate(&self) -> Result<(), InvalidParam> {
        let pos = [
            ("look_ahead", self.look_ahead),
            ("min_look_ahead", self.min_look_ahead),
            ("v_max", self.v_max),
            ("omega_max", self.omega_max),
            ("accel", self.accel),
            ("yaw_accel", self.yaw_accel),
        ];
        for (field, v) in pos {
            if !(v.is_finite() && v > 0.0) {
                return Err(InvalidParam {
                    field,
                    message: "must be a finite number > 0",
                });
            }
        }
        let nonneg = [
            ("rotate_threshold", self.rotate_threshold),
            ("stop_radius", self.stop_radius),
            ("look_ahead_time", self.look_ahead_time),
            ("min_turn_radius", self.min_turn_radius),
            ("min_speed", self.min_speed),
            ("proximity_distance", self.proximity_distance),
            ("body_radius", self.body_radius),
            ("collision_margin", self.collision_margin),
            ("kp", self.kp),
            ("ki", self.ki),
        ];
        for (field, v) in nonneg {
            if !(v.is_finite() && v >= 0.0) {
                return Err(InvalidParam {
                    field,
                    message: "must be a finite number ≥ 0",
                });
            }
        }
        if self.look_ahead < self.min_look_ahead {
            return Err(InvalidParam {
                field: "look_ahead",
                message: "must be ≥ min_look_ahead",
            });
        }
        Ok(())
    }
}

/// Spacing `δ` of the samples of the look-ahead arc (m), step 4 of the law.
const ARC_STEP: f64 = 0.05;

/// What the regulation chose at one pose (steps 2–5 of the law).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Regulated {
    /// Speed target `v*` (m/s).
    pub v: f64,
    /// Curvature `κ` of the pure-pursuit arc (1/m).
    pub kappa: f64,
    /// Sign of the in-place turn (0 if none).
    pub rotate: f64,
    /// The look-ahead distance used (m).
    pub look_ahead: f64,
    /// Whether the arc to the look-ahead point passed the collision check (always
    /// `true` without obstacles or when rotating in place).
    pub arc_clear: bool,
    /// Clearance `c(p)` of the axle midpoint to the nearest obstacle (m), `+∞` without
    /// obstacles.
    pub clearance: f64,
}

/// The `plan-track` controller over a path stored in `P` (e.g. a `Vec` or a fixed
/// array of points, axle-midpoint positions in m) and, optionally, the obstacles in `O`
/// (`[Obstacle; 0]`: none, the round-1 law without steps 4 and the proximity part of 5).
#[derive(Clone, Debug)]
pub struct PlanTrack<P, O = [Obstacle; 0]> {
    /// Tuning.
    pub params: PlanTrackParams,
    /// The nominal vehicle model.
    pub model: DiffDriveParams,
    /// The path, ending at the goal.
    pub path: P,
    /// The obstacles the collision check and the proximity heuristic see.
    pub obstacles: O,
    index: usize,
    command: (f64, f64),
    last: Option<(f64, Vector2<f64>)>,
    wheel_loop: WheelRateLoop,
    diag: Diagnostics,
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

/// Moves `from` towards `to` by at most `step`.
#[inline]
fn towards(from: f64, to: f64, step: f64) -> f64 {
    from + (to - from).clamp(-step, step)
}

impl<P: AsRef<[Vector2<f64>]>> PlanTrack<P> {
    /// A controller following `path`, blind to the obstacles.
    pub fn new(params: PlanTrackParams, model: DiffDriveParams, path: P) -> Self {
        PlanTrack::with_obstacles(params, model, path, [])
    }
}

impl<P: AsRef<[Vector2<f64>]>, O: AsRef<[Obstacle]>> PlanTrack<P, O> {
    /// A controller following `path` that checks its look-ahead arc against
    /// `obstacles` and slows down near them (steps 4–5 of the law).
    pub fn with_obstacles(
        params: PlanTrackParams,
        model: DiffDriveParams,
        path: P,
        obstacles: O,
    ) -> Self {
        PlanTrack {
            params,
            model,
            path,
            obstacles,
            index: 0,
            command: (0.0, 0.0),
            last: None,
            wheel_loop: WheelRateLoop::new(params.kp, params.ki),
            diag: Diagnostics::default(),
        }
    }

    /// Index of the path vertex the tracker has reached.
    pub fn progress(&self) -> usize {
        self.index
    }

    /// The current velocity command `(v_c, ω_c)` (m/s, rad/s).
    pub fn command(&self) -> (f64, f64) {
        self.command
    }

    /// Advances the progress index from `p` (step 1 of the law).
    fn advance(&mut self, p: &Vector2<f64>) {
        let path = self.path.as_ref();
        let mut best = self.index;
        let mut best_d = (path[best] - p).norm();
        let reach = self.params.look_ahead + best_d;
        let mut along = 0.0;
        let mut k = self.index;
        while k + 1 < path.len() {
            along += (path[k + 1] - path[k]).norm();
            if along > reach {
                break;
            }
            k += 1;
            let d = (path[k] - p).norm();
            if d < best_d {
                best = k;
                best_d = d;
            }
        }
        self.index = best;
    }

    /// The look-ahead point at distance `l` from `p` (step 2 of the law).
    pub fn look_ahead_point(&self, p: &Vector2<f64>, l: f64) -> Vector2<f64> {
        let path = self.path.as_ref();
        for k in self.index..path.len().saturating_sub(1) {
            let (a, b) = (path[k], path[k + 1]);
            if (b - p).norm() < l {
                continue;
            }
            // The segment leaves the disc: the root of |a + s (b − a) − p| = L in [0, 1]
            // nearest to b.
            let d = b - a;
            let f = a - p;
            let qa = d.dot(&d);
            if qa <= 0.0 {
                return b;
            }
            let qb = 2.0 * f.dot(&d);
            let qc = f.dot(&f) - l * l;
            let disc = qb * qb - 4.0 * qa * qc;
            let s = if disc >= 0.0 {
                ((-qb + sqrt(disc)) / (2.0 * qa)).clamp(0.0, 1.0)
            } else {
                1.0
            };
            return a + d * s;
        }
        path[path.len() - 1]
    }

    /// Clearance of `x` to the nearest obstacle, skipping those whose bounding circle
    /// is farther than `cap` (m; `+∞` if none is nearer).
    fn clearance_within(&self, x: &Vector2<f64>, cap: f64) -> f64 {
        let mut c = f64::INFINITY;
        for ob in self.obstacles.as_ref() {
            let (centre, rad) = bounding_circle(ob);
            if (x - centre).norm() - rad >= cap.min(c) {
                continue;
            }
            c = c.min(ob.signed_distance(x));
        }
        c
    }

    /// Whether the arc from the pose, tangent to the heading, of curvature `kappa` and
    /// chord `g − p` (body frame `(gx, gy)`, heading error `err`) keeps the body disc
    /// clear by `collision_margin` (step 4), given the clearance `c_p` at `p`.
    fn arc_clears(&self, pose: (f64, f64, f64), gx: f64, gy: f64, err: f64, c_p: f64) -> bool {
        let pr = &self.params;
        let need = pr.body_radius + pr.collision_margin + 0.5 * ARC_STEP;
        let d = sqrt(gx * gx + gy * gy);
        if err.abs() <= 0.5 * PI && c_p - d >= need {
            return true;
        }
        // Arc length: d·ε/sin ε (the chord subtends 2ε), capped at a half-turn's
        // worth of samples (|ε| → π near the goal only).
        let len = if err.abs() > 1e-9 {
            d * err / sin(err)
        } else {
            d
        };
        let len = len.min(PI * d.max(ARC_STEP));
        let kappa = if d > 0.0 { 2.0 * gy / (d * d) } else { 0.0 };
        let n = ceil(len / ARC_STEP).clamp(1.0, 256.0) as usize;
        let (c, s) = (cos(pose.2), sin(pose.2));
        for k in 1..=n {
            let t = len * k as f64 / n as f64;
            let (bx, by) = if kappa.abs() > 1e-9 {
                (sin(kappa * t) / kappa, (1.0 - cos(kappa * t)) / kappa)
            } else {
                (t, 0.0)
            };
            let x = Vector2::new(pose.0 + c * bx - s * by, pose.1 + s * bx + c * by);
            if self.clearance_within(&x, need) < need {
                return false;
            }
        }
        true
    }

    /// The look-ahead, curvature, speed target (or in-place rotation) from the pose and
    /// the current speed command `v_c` (steps 2–5 of the law).
    pub fn regulate(&self, pose: (f64, f64, f64), v_c: f64) -> Regulated {
        let pr = &self.params;
        let p = Vector2::new(pose.0, pose.1);
        let path = self.path.as_ref();
        let goal = path[path.len() - 1];
        let d_goal = (goal - p).norm();
        let blind = self.obstacles.as_ref().is_empty();
        let clearance = if blind {
            f64::INFINITY
        } else {
            self.clearance_within(&p, f64::INFINITY)
        };
        let l0 = (v_c.abs() * pr.look_ahead_time).clamp(pr.min_look_ahead, pr.look_ahead);
        let mut out = Regulated {
            v: 0.0,
            kappa: 0.0,
            rotate: 0.0,
            look_ahead: l0,
            arc_clear: true,
            clearance,
        };
        if d_goal <= pr.stop_radius {
            return out;
        }
        let (c, s) = (cos(pose.2), sin(pose.2));
        let candidates = [l0, 0.5 * (l0 + pr.min_look_ahead), pr.min_look_ahead];
        let mut chosen = None;
        for (k, &l) in candidates.iter().enumerate() {
            if k > 0 && l >= candidates[k - 1] {
                continue;
            }
            let rel = self.look_ahead_point(&p, l) - p;
            let gx = c * rel.x + s * rel.y;
            let gy = -s * rel.x + c * rel.y;
            let err = atan2(gy, gx);
            let rotate = err.abs() > pr.rotate_threshold && d_goal > l;
            let clear = blind || rotate || self.arc_clears(pose, gx, gy, err, clearance);
            chosen = Some((l, gx, gy, err, rotate, clear));
            if clear {
                break;
            }
        }
        let (l, gx, gy, err, rotate, clear) = chosen.expect("L₀ is always tried");
        out.look_ahead = l;
        out.arc_clear = clear;
        if rotate {
            out.rotate = if err >= 0.0 { 1.0 } else { -1.0 };
            return out;
        }
        let d2 = gx * gx + gy * gy;
        let kappa = if d2 > 0.0 { 2.0 * gy / d2 } else { 0.0 };
        let mut scale: f64 = 1.0;
        if pr.min_turn_radius > 0.0 && kappa.abs() * pr.min_turn_radius > 1.0 {
            scale = 1.0 / (kappa.abs() * pr.min_turn_radius);
        }
        if pr.proximity_distance > 0.0 {
            let b = (clearance - pr.body_radius).max(0.0);
            scale = scale.min(b / pr.proximity_distance);
        }
        let v_reg = (pr.v_max * scale).max(pr.min_speed).min(pr.v_max);
        let mut v = v_reg.min(sqrt(pr.accel * d_goal));
        if kappa.abs() > 0.0 {
            v = v.min(pr.omega_max / kappa.abs());
        }
        out.v = v;
        out.kappa = kappa;
        out
    }

    /// The speed target and curvature (or in-place rotation) from the pose at rest
    /// (`v_c = 0`, so `L = L_min`): `(v*, κ, rotate)`, `rotate` the sign of the in-place
    /// turn (0 if none). See [`PlanTrack::regulate`].
    pub fn target(&self, pose: (f64, f64, f64)) -> (f64, f64, f64) {
        let r = self.regulate(pose, 0.0);
        (r.v, r.kappa, r.rotate)
    }

    /// Distance along the path from vertex `i` to the goal (m).
    pub fn remaining(&self) -> f64 {
        let path = self.path.as_ref();
        path[self.index.min(path.len() - 1)..]
            .windows(2)
            .map(|w| (w[1] - w[0]).norm())
            .sum()
    }
}

impl<P: AsRef<[Vector2<f64>]>, O: AsRef<[Obstacle]>> Controller for PlanTrack<P, O> {
    fn reset(&mut self, _t0: f64, _meas: &State) {
        self.index = 0;
        self.command = (0.0, 0.0);
        self.last = None;
        self.wheel_loop = WheelRateLoop::new(self.params.kp, self.params.ki);
        self.diag = Diagnostics::default();
    }

    fn update(&mut self, t: f64, meas: &State) -> Result<Vector2<f64>, ControlError> {
        if self.path.as_ref().is_empty() {
            return Err(ControlError::NoPath);
        }
        let pr = self.params;
        let m = self.model;
        let p = Vector2::new(meas.q[0], meas.q[1]);
        self.advance(&p);
        let (v0, w0) = self.command;
        let reg = self.regulate((meas.q[0], meas.q[1], wrap(meas.q[2])), v0);
        let (v_star, kappa, rotate) = (reg.v, reg.kappa, reg.rotate);
        let dt = self.last.map_or(0.0, |(tp, _)| (t - tp).max(0.0));
        let vc = towards(v0, v_star, pr.accel * dt);
        let w_star = if rotate != 0.0 {
            rotate * pr.omega_max
        } else {
            (vc * kappa).clamp(-pr.omega_max, pr.omega_max)
        };
        let wc = towards(w0, w_star, pr.yaw_accel * dt);
        self.command = (vc, wc);
        let reference = wheel_rates(&m, vc, wc);
        let feedforward = match self.last {
            Some((_, r0)) if dt > 0.0 => (reference - r0) / dt,
            _ => Vector2::zeros(),
        };
        self.last = Some((t, reference));
        self.diag = Diagnostics {
            cost: self.remaining(),
            ..Diagnostics::default()
        };
        self.wheel_loop
            .torque(&m, t, &reference, &feedforward, &meas.dphi)
    }

    fn diagnostics(&self) -> Diagnostics {
        self.diag
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn straight() -> [Vector2<f64>; 3] {
        [
            Vector2::new(0.0, 0.0),
            Vector2::new(5.0, 0.0),
            Vector2::new(5.0, 5.0),
        ]
    }

    /// On the path, heading along it, the look-ahead point is `L` ahead and the arc
    /// is straight; past the bend it is on the second segment.
    #[test]
    fn look_ahead_point_is_on_the_path_at_distance_l() {
        let pt = PlanTrack::new(
            PlanTrackParams::default(),
            DiffDriveParams::default(),
            straight(),
        );
        let g = pt.look_ahead_point(&Vector2::new(1.0, 0.0), 0.6);
        assert!((g - Vector2::new(1.6, 0.0)).norm() < 1e-12, "{g}");
        let r = pt.regulate((1.0, 0.0, 0.0), 1.0);
        assert!(
            r.kappa.abs() < 1e-12 && r.rotate == 0.0 && r.v > 0.9,
            "{r:?}"
        );
        assert_eq!(r.look_ahead, 0.6);
        // At rest the look-ahead is L_min.
        assert_eq!(pt.regulate((1.0, 0.0, 0.0), 0.0).look_ahead, 0.3);
        // Near the corner the point is on the second segment, curvature to the left.
        let g = pt.look_ahead_point(&Vector2::new(4.5, 0.0), 0.6);
        assert!((g.x - 5.0).abs() < 1e-12 && g.y > 0.0, "{g}");
        let r = pt.regulate((4.5, 0.0, 0.0), 1.0);
        assert!(r.kappa > 0.0 && r.rotate == 0.0, "{r:?}");
        // The curvature heuristic: R = 1/κ below 0.9 m scales the speed by R/0.9.
        assert!(1.0 / r.kappa < 0.9, "{r:?}");
        let expect = (1.0 / (r.kappa * 0.9)).max(0.25).min(1.5 / r.kappa);
        assert!((r.v - expect).abs() < 1e-12, "{r:?} {expect}");
        // Closer to it the heading error exceeds π/4: rotate left in place.
        let r = pt.regulate((4.8, 0.0, 0.0), 1.0);
        assert!(r.v == 0.0 && r.rotate == 1.0, "{r:?}");
    }

    /// Facing away from the path, the vehicle rotates in place towards it.
    #[test]
    fn facing_away_rotates_in_place() {
        let pt = PlanTrack::new(
            PlanTrackParams::default(),
            DiffDriveParams::default(),
            straight(),
        );
        let (v, _, rot) = pt.target((0.0, 0.0, 0.5 * PI + 0.3));
        assert_eq!(v, 0.0);
        assert_eq!(rot, -1.0);
    }

    /// A U-turn around the end of a thin wall: path from below the wall, around its
    /// end at x = 5, back above it. The long look-ahead's arc cuts the wall's end; the
    /// collision check shortens it to one whose arc clears, and the proximity heuristic
    /// slows down next to the wall. Blind (no obstacles), the same pose keeps `L₀`.
    #[test]
    fn the_arc_check_shortens_the_look_ahead_at_a_wall_end() {
        // Straight from (3, −0.4) to x = 5, a half circle of radius 0.4 around (5, 0),
        // back along y = 0.4 to x = 3; the wall [2, 5] × [−0.01, 0.01] between them
        // (the path's clearance 0.39 m, the plan-track keep-out 0.35 m).
        let mut full = [Vector2::zeros(); 103];
        full[0] = Vector2::new(3.0, -0.4);
        for (k, x) in full[1..102].iter_mut().enumerate() {
            let t = k as f64 / 100.0 * PI;
            *x = Vector2::new(5.0 + 0.4 * sin(t), -0.4 * cos(t));
        }
        full[102] = Vector2::new(3.0, 0.4);
        let wall = Obstacle::Polygon(
            crate::obstacle::Polygon::from_half_planes(
                &[
                    (Vector2::new(1.0, 0.0), 4.9),
                    (Vector2::new(-1.0, 0.0), -2.0),
                    (Vector2::new(0.0, 1.0), 0.01),
                    (Vector2::new(0.0, -1.0), 0.01),
                ],
                0.0,
            )
            .unwrap(),
        );
        let params = PlanTrackParams::default();
        // Beside the path, 0.05 m nearer the wall, heading 0.6 rad to the left.
        let pose = (4.6, -0.35, 0.6);
        let seeing = PlanTrack::with_obstacles(params, DiffDriveParams::default(), full, [wall]);
        let blind = PlanTrack::new(params, DiffDriveParams::default(), full);
        let b = blind.regulate(pose, 1.0);
        assert!(
            b.look_ahead == 0.6 && b.arc_clear && b.rotate == 0.0,
            "{b:?}"
        );
        // The blind arc (its first 0.6 m, a part of it) comes nearer than
        // r + collision_margin = 0.25 m to the wall (0.246 m), sampled finely and apart
        // from the law.
        let near = (0..=600)
            .map(|k| {
                let t = k as f64 * 1e-3;
                let (bx, by) = (
                    sin(b.kappa * t) / b.kappa,
                    (1.0 - cos(b.kappa * t)) / b.kappa,
                );
                let (c, s) = (cos(pose.2), sin(pose.2));
                wall.signed_distance(&Vector2::new(
                    pose.0 + c * bx - s * by,
                    pose.1 + s * bx + c * by,
                ))
            })
            .fold(f64::INFINITY, f64::min);
        assert!(near < 0.25, "{near}");
        // Seeing the wall, the law shortens the look-ahead to (0.6 + 0.3)/2 and the
        // arc clears; the proximity heuristic scales the speed by (c − r)/0.3.
        let r = seeing.regulate(pose, 1.0);
        assert!(
            (r.look_ahead - 0.45).abs() < 1e-12 && r.arc_clear && r.rotate == 0.0,
            "{r:?}"
        );
        assert!((r.clearance - 0.34).abs() < 1e-9, "{r:?}");
        assert!(
            r.v <= (0.34 - 0.2) / 0.3 + 1e-12 && r.v < b.v,
            "{r:?} {b:?}"
        );
    }

    #[test]
    fn validate_names_the_field() {
        let p = PlanTrackParams {
            look_ahead: 0.0,
            ..PlanTrackParams::default()
        };
        assert_eq!(p.validate().unwrap_err().field, "look_ahead");
        assert!(PlanTrackParams::default().validate().is_ok());
        let p = PlanTrackParams {
            look_ahead: 0.2,
            ..PlanTrackParams::default()
        };
        assert_eq!(p.validate().unwrap_err().field, "look_ahead");
        let p = PlanTrackParams {
            collision_margin: -1.0,
            ..PlanTrackParams::default()
        };
        assert_eq!(p.validate().unwrap_err().field, "collision_margin");
    }
}
