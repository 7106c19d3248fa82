//! The `pythonrobotics` objective and its bound-first search (see the module
//! documentation of [`super`]).

use super::bounds::{Bounds, MAX_SAMPLES, ROLLOUT_BUFFER, TRIG_TABLE};
use super::{cos_sin, wrap, Dwa, DwaParams};
use crate::obstacle::Obstacle;
use libm::{atan2, cos, sin, sqrt};
use nalgebra::Vector2;

/// Rollout points of a `pythonrobotics` sample: its `while time <= predict_time: time
/// += dt` loop, float accumulation included (30 for 3 s and 0.1 s).
pub(super) fn rollout_steps(pr: &DwaParams) -> usize {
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
    pub(super) fn cost_of(&self, heading: f64, v: f64, obstacle: f64) -> f64 {
        self.to_goal_cost_gain * heading
            + self.speed_cost_gain * (self.v_max - v)
            + self.obstacle_cost_gain * obstacle
    }
}

/// Number of samples `np.arange(lo, hi, step)` yields (at least 1: `lo` itself).
pub(super) fn arange_len(lo: f64, hi: f64, step: f64) -> usize {
    let n = libm::ceil((hi - lo) / step);
    if n >= 1.0 {
        (n as usize).min(100_000)
    } else {
        1
    }
}

impl<S: AsRef<[Obstacle]>> Dwa<S> {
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
    pub(super) fn cost_with(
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
    pub(super) fn heading_cost(&self, x: f64, y: f64, th: f64) -> f64 {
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
    pub(super) fn search_bounded(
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

    pub(super) fn plan_pythonrobotics(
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
    pub(super) fn search_sequential(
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
}
