//! `plan-track`: a stored global path tracked by regulated pure pursuit, through the
//! wheel-rate loop. A baseline for the ASG-ISM law: "global plan + tracker", what Nav2
//! users run.
//!
//! # Law
//!
//! The path is a polyline `P_0 … P_N` (`P_N` the goal) given at reset; the law knows
//! nothing of the obstacles beyond it. At every update, from the measured pose
//! `(x, y, θ)` and body rates `(v, ω)` (rows 1–3 of (24)):
//!
//! 1. **Progress.** `i` is the path vertex nearest to `p = (x, y)` among the vertices from
//!    the previous `i` to the first one farther than `L + ‖p − P_i‖` along the path
//!    (monotone: the tracker never jumps back, nor across a bend it has not reached).
//! 2. **Look-ahead point.** `g` is the point of the path after `i` at distance `L` from
//!    `p` (on the first segment that leaves the disc of radius `L`), or the goal when the
//!    rest of the path lies inside that disc.
//! 3. **Pure pursuit.** With `(g_x', g_y')` the look-ahead point in the body frame and
//!    `d = ‖g − p‖`, the arc through it has curvature `κ = 2 g_y' / d²` (Coulter 1992).
//! 4. **Regulated speed** (Macenski et al. 2023): the speed target is
//!    `v* = min(v_max, ω_max/|κ|, √(2 a_b ‖P_N − p‖))` — the yaw-rate limit, and braking
//!    to rest at the goal with deceleration `a_b = a/2` (a margin on the loop's lag);
//!    within `stop_radius` of the goal `v* = 0`. If the heading error to `g` exceeds
//!    `rotate_threshold`, the vehicle stops and rotates in place towards `g` (Nav2's
//!    rotate-to-heading).
//! 5. **Rate limits.** `v_c` moves towards `v*` by at most `a Δt` per update, and
//!    `ω_c` towards `v_c κ` (clamped to `±ω_max`; `±ω_max·sign` when rotating) by at
//!    most `α Δt`, `Δt` the time since the previous update.
//! 6. **Torque.** The wheel rates `φ̇_ref` of `(v_c, ω_c)`, with `φ̈_ref` their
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
//! `v_max·T_loop`. Nothing in the law sees an obstacle: safety is the plan's margin.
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

use super::dwa::{wheel_rates, WheelRateLoop};
use super::{ControlError, Controller, Diagnostics};
use crate::vehicle::{DiffDriveParams, State};
use core::f64::consts::PI;
use libm::{atan2, cos, sin, sqrt};
use nalgebra::Vector2;

/// Tuning of `plan-track` (SI units, radians).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanTrackParams {
    /// Look-ahead distance `L` (m), `> 0`. Default 0.6.
    pub look_ahead: f64,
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
    /// Checks every field (finite; `look_ahead`, limits and accelerations `> 0`; the
    /// rest `≥ 0`).
    pub fn validate(&self) -> Result<(), InvalidParam> {
        let pos = [
            ("look_ahead", self.look_ahead),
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
        Ok(())
    }
}

/// The `plan-track` controller over a path stored in `P` (e.g. a `Vec` or a fixed
/// array of points, axle-midpoint positions in m).
#[derive(Clone, Debug)]
pub struct PlanTrack<P> {
    /// Tuning.
    pub params: PlanTrackParams,
    /// The nominal vehicle model.
    pub model: DiffDriveParams,
    /// The path, ending at the goal.
    pub path: P,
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
    /// A controller following `path`.
    pub fn new(params: PlanTrackParams, model: DiffDriveParams, path: P) -> Self {
        PlanTrack {
            params,
            model,
            path,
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

    /// The look-ahead point from `p` (step 2 of the law).
    pub fn look_ahead_point(&self, p: &Vector2<f64>) -> Vector2<f64> {
        let path = self.path.as_ref();
        let l = self.params.look_ahead;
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

    /// The speed target and curvature (or in-place rotation) from the pose (steps 3–4).
    /// Returns `(v*, κ, rotate)` where `rotate` is the sign of the in-place turn (0 if
    /// none).
    pub fn target(&self, pose: (f64, f64, f64)) -> (f64, f64, f64) {
        let pr = &self.params;
        let p = Vector2::new(pose.0, pose.1);
        let path = self.path.as_ref();
        let goal = path[path.len() - 1];
        let d_goal = (goal - p).norm();
        if d_goal <= pr.stop_radius {
            return (0.0, 0.0, 0.0);
        }
        let g = self.look_ahead_point(&p);
        let rel = g - p;
        let (c, s) = (cos(pose.2), sin(pose.2));
        let gx = c * rel.x + s * rel.y;
        let gy = -s * rel.x + c * rel.y;
        let d2 = gx * gx + gy * gy;
        let err = atan2(gy, gx);
        if err.abs() > pr.rotate_threshold && d_goal > pr.look_ahead {
            return (0.0, 0.0, if err >= 0.0 { 1.0 } else { -1.0 });
        }
        let kappa = if d2 > 0.0 { 2.0 * gy / d2 } else { 0.0 };
        let mut v = pr.v_max.min(sqrt(pr.accel * d_goal));
        if kappa.abs() > 0.0 {
            v = v.min(pr.omega_max / kappa.abs());
        }
        (v, kappa, 0.0)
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

impl<P: AsRef<[Vector2<f64>]>> Controller for PlanTrack<P> {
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
        let (v_star, kappa, rotate) = self.target((meas.q[0], meas.q[1], wrap(meas.q[2])));
        let dt = self.last.map_or(0.0, |(tp, _)| (t - tp).max(0.0));
        let (v0, w0) = self.command;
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
        let g = pt.look_ahead_point(&Vector2::new(1.0, 0.0));
        assert!((g - Vector2::new(1.6, 0.0)).norm() < 1e-12, "{g}");
        let (v, kappa, rot) = pt.target((1.0, 0.0, 0.0));
        assert!(kappa.abs() < 1e-12 && rot == 0.0 && v > 0.9, "{v} {kappa}");
        // Near the corner the point is on the second segment, curvature to the left.
        let g = pt.look_ahead_point(&Vector2::new(4.5, 0.0));
        assert!((g.x - 5.0).abs() < 1e-12 && g.y > 0.0, "{g}");
        let (_, kappa, rot) = pt.target((4.5, 0.0, 0.0));
        assert!(kappa > 0.0 && rot == 0.0, "{kappa} {rot}");
        // Closer to it the heading error exceeds π/4: rotate left in place.
        let (v, _, rot) = pt.target((4.8, 0.0, 0.0));
        assert!(v == 0.0 && rot == 1.0, "{v} {rot}");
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

    #[test]
    fn validate_names_the_field() {
        let p = PlanTrackParams {
            look_ahead: 0.0,
            ..PlanTrackParams::default()
        };
        assert_eq!(p.validate().unwrap_err().field, "look_ahead");
        assert!(PlanTrackParams::default().validate().is_ok());
    }
}
