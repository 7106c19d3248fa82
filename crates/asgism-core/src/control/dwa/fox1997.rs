//! The `fox1997` objective: Fox, Burgard, Thrun's admissible velocities and weighted
//! score (see the module documentation of [`super`]).

use super::bounds::Bounds;
use super::{wrap, Dwa};
use crate::obstacle::Obstacle;
use core::f64::consts::PI;
use libm::{atan2, cos, sin, sqrt};
use nalgebra::Vector2;

impl<S: AsRef<[Obstacle]>> Dwa<S> {
    /// Scores one sample `(v, ω)` from pose `(x, y, θ)` with the `fox1997` objective:
    /// `Some(G)` if admissible.
    pub fn score(&self, pose: (f64, f64, f64), v: f64, w: f64) -> Option<f64> {
        self.score_with(&Bounds::new(self.obstacles.as_ref()), pose, v, w)
    }

    pub(super) fn score_with(
        &self,
        bounds: &Bounds,
        pose: (f64, f64, f64),
        v: f64,
        w: f64,
    ) -> Option<f64> {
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

    pub(super) fn plan_fox1997(
        &self,
        pose: (f64, f64, f64),
        v: f64,
        w: f64,
    ) -> ((f64, f64), Option<f64>) {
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
