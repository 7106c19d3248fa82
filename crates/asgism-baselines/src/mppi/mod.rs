//! `mppi`: model predictive path integral control (Williams et al.) as Nav2's
//! `nav2_mppi_controller` implements it, over the global path the other planners share,
//! tracked on the torque level by the wheel-rate PI loop of `dwa`. A baseline.
//!
//! # Law
//!
//! Every `T` seconds (`period`, Nav2's `1/controller_frequency`), from the measured pose
//! `(x, y, θ)` and body rates `(v, ω)` (rows 1–3 of (24)):
//!
//! 1. **Mean.** The previous optimal sequence `ū_0 … ū_{N−1}` (`N` = `time_steps` steps
//!    of `Δ` = `model_dt`), shifted by the time elapsed since it was computed (linear
//!    interpolation, the last value held; Nav2 shifts by one element when `T = Δ`).
//! 2. **Samples.** `K` = `batch_size` sequences `u_{k,t} = ū_t + (σ_v ε, σ_ω ε')`,
//!    `ε, ε'` standard normal (xoshiro256++ and a ziggurat, [`rng`]), each made feasible
//!    — clamped to `[v_min, v_max] × [−ω_max, ω_max]` and to a change of at most
//!    `a Δ`, `α Δ` per step from the measured `(v, ω)` — and rolled out on the
//!    unicycle model of the axle midpoint, `x_t = x_{t−1} + v_t cos θ_{t−1} Δ`,
//!    `y_t = y_{t−1} + v_t sin θ_{t−1} Δ`, `θ_t = θ_{t−1} + ω_t Δ` (as Nav2's
//!    `integrateStateVelocities`; the rotation by `ω_t Δ` is applied to
//!    `(cos θ, sin θ)` from its Taylor series, exact to rounding for `|ω Δ| ≤ 0.5`, and
//!    by `libm` beyond).
//! 3. **Critics** (Nav2's, power 1), summed into the cost `S_k` of each sample, with
//!    `L` the path length left from the vehicle's path point to the goal:
//!    * cost (obstacles): at every `cost_point_step`-th point the distance `d̃` to the
//!      nearest obstacle ([`field`]); `d̃ ≤ r_in` (`inscribed_radius`) makes `S_k` the
//!      `collision_cost`; otherwise, unless `L < near_goal_distance`, the inflation cost
//!      ([`inflation_cost`], the costmap's inflation layer: `252 e^{−k (d − r_in)}` up
//!      to `inflation_radius`), stored on the grid's nodes and interpolated like the
//!      distance (Nav2 reads it from the costmap's cell), is summed; the sum times
//!      `cost_weight / (number of points)`;
//!    * goal (when `L ≤ goal_threshold`): `goal_weight` × the mean distance of the
//!      points to the goal;
//!    * goal angle (when `L ≤ goal_angle_threshold` and a goal heading is set):
//!      `goal_angle_weight` × the mean `|θ_t − θ*|`;
//!    * path follow (when `L ≥ path_follow_threshold`): `path_follow_weight` × the
//!      distance from the last point to the path point `path_follow_offset` points
//!      beyond the *furthest reached* one (the path point nearest to some sample's last
//!      point, furthest along the path);
//!    * path align (when `L ≥ path_align_threshold` and the furthest reached point is at
//!      least `path_align_offset` points ahead): `path_align_weight` × the mean
//!      distance from every `path_align_point_step`-th point to the path point at the
//!      same arc length from the vehicle's path point (at most the furthest reached);
//!    * prefer forward (when `L ≥ prefer_forward_threshold`):
//!      `prefer_forward_weight Σ_t max(−v_t, 0) Δ`;
//!    * constraint: `constraint_weight Σ_t (max(u_t − v_max, 0) + max(v_min − u_t, 0)) Δ`
//!      on the sampled (raw) speeds;
//!    * control cost (Williams et al. 2018, Nav2's `gamma`): `γ Σ_t ū_tᵀ Σ⁻¹ (u_{k,t} − ū_t)`,
//!      `Σ = diag(σ_v², σ_ω²)`, `u_{k,t}` the feasible sample.
//! 4. **Weights.** `w_k = exp(−(S_k − min_j S_j)/λ) / Σ_j exp(−(S_j − min S)/λ)`,
//!    `λ` = `temperature`; the new sequence `ū_t ← Σ_k w_k u_{k,t}` ([`softmax`]).
//! 5. **Smoothing** (optional, `smoothing`): the 9-point quadratic Savitzky–Golay filter
//!    `(−21, 14, 39, 54, 59, 54, 39, 14, −21)/231` over the sequence, the four last
//!    commands before it and its last value repeated after it; then the sequence is
//!    made feasible again from the measured `(v, ω)`.
//! 6. **Command.** `(v_c, ω_c) = ū_0`. The wheel-rate reference ramps from its value to
//!    that of the command over one period `T` and is held (as `dwa`); the torque is
//!    the computed-torque PI loop [`WheelRateLoop`] on the nominal model,
//!    `τ = D (φ̈_ref + k_p (φ̇_ref − φ̇) + k_i ∫ (φ̇_ref − φ̇) dt) + V̄ φ̇`.
//!
//! The diagnostics report the smallest sample cost `min_k S_k` as the cost; there is no
//! sliding variable (`n = 0`). With an empty path the law reports
//! [`ControlError::NoPath`]. All buffers are allocated at construction and
//! [`Mppi::set_path`]; an update allocates nothing. The noise is reseeded at every
//! reset: a run is reproducible bit for bit.
//!
//! # Assumptions
//! `q, φ̇` measured; obstacles known (their exact distance, sampled on a grid once);
//! the path is the fast-marching plan of `plan-track`, given before the run. The law is
//! local: within its 2.8 s horizon it only sees the path, the goal and the obstacles;
//! safety is the cost critic's, with the margin `r_in − 0.2 m` for the torque loop's lag
//! and the grid's error (`≤ h√2`).
//!
//! # Requirements on the plant
//! The nominal model [`Mppi::model`] in the torque loop; the PI loop rejects a constant
//! or slowly varying `F̄`.
//!
//! # References
//! G. Williams, A. Aldrich, E. A. Theodorou, "Model predictive path integral control:
//! from theory to parallel computation", J. Guidance, Control, and Dynamics 40(2), 2017;
//! G. Williams, P. Drews, B. Goldfain, J. M. Rehg, E. A. Theodorou, "Information
//! theoretic MPC for model-based reinforcement learning", ICRA 2017; G. Williams et al.,
//! "Information-theoretic model predictive control: theory and applications to
//! autonomous driving", IEEE T-RO 34(6), 2018. S. Macenski, T. Moore, D. V. Lu,
//! A. Merzlyakov, M. Ferguson, "From the desks of ROS maintainers: a survey of modern &
//! capable mobile robotics algorithms in the robot operating system 2", Robotics and
//! Autonomous Systems 168, 2023 (Nav2's controllers). `nav2_mppi_controller`
//! (ros-navigation/navigation2, read for its parameters and critics). A. Savitzky,
//! M. J. E. Golay, "Smoothing and differentiation of data by simplified least squares
//! procedures", Analytical Chemistry 36(8), 1964.

pub mod field;
mod params;
pub mod rng;

pub use field::DistanceField;
pub use params::MppiParams;

use asgism_core::control::dwa::{wheel_rates, RateRamp, WheelRateLoop};
use asgism_core::{ControlError, Controller, Diagnostics, DiffDriveParams, Obstacle, State};
use core::f64::consts::PI;
use libm::{cos, exp, remainder, sin, sqrt};
use nalgebra::Vector2;
use rng::Rng;

/// Border of the distance grid around the scene (m).
const GRID_PADDING: f64 = 3.0;

/// The 9-point quadratic Savitzky–Golay smoothing weights (sum 231).
const SGF: [f64; 9] = [-21.0, 14.0, 39.0, 54.0, 59.0, 54.0, 39.0, 14.0, -21.0];

/// Normalised weights `w_k = exp(−(S_k − min S)/λ) / Σ_j exp(−(S_j − min S)/λ)` of the
/// costs `S` at temperature `λ`, written to `out` (step 4 of the law; Williams et al.
/// 2018, eq. (30)).
pub fn softmax(costs: &[f64], temperature: f64, out: &mut [f64]) {
    let min = costs.iter().copied().fold(f64::INFINITY, f64::min);
    let inv = 1.0 / temperature;
    let mut sum = 0.0;
    for (w, &s) in out.iter_mut().zip(costs) {
        *w = exp(-(s - min) * inv);
        sum += *w;
    }
    let inv_sum = 1.0 / sum;
    for w in out.iter_mut() {
        *w *= inv_sum;
    }
}

/// The inflation cost of the distance `d` (m) from the nearest obstacle: Nav2's
/// inflation layer `252 e^{−k (d − r_in)}` for `r_in < d ≤ inflation_radius`, 253
/// (inscribed) for `d ≤ r_in`, 0 beyond.
pub fn inflation_cost(p: &MppiParams, d: f64) -> f64 {
    if d <= p.inscribed_radius {
        253.0
    } else if d <= p.inflation_radius {
        252.0 * exp(-p.cost_scaling_factor * (d - p.inscribed_radius))
    } else {
        0.0
    }
}

/// Taylor coefficients of `sin δ / δ` as factors of Horner's scheme in `δ²`: the
/// ratios 1/(2k(2k+1)) of consecutive terms (no division in the loop).
const S: [f64; 6] = [
    1.0 / 6.0,
    1.0 / 20.0,
    1.0 / 42.0,
    1.0 / 72.0,
    1.0 / 110.0,
    1.0 / 156.0,
];
/// Taylor coefficients of `cos δ` as factors of Horner's scheme in `δ²`: the ratios
/// 1/((2k−1)2k).
const C: [f64; 7] = [
    1.0 / 2.0,
    1.0 / 12.0,
    1.0 / 30.0,
    1.0 / 56.0,
    1.0 / 90.0,
    1.0 / 132.0,
    1.0 / 182.0,
];

/// `(cos δ, sin δ)`: the Taylor series to `δ¹⁴`/`δ¹³` for `|δ| ≤ 0.5` (remainders
/// below `2·10⁻¹⁷`; to `δ¹⁰`/`δ⁹` for `|δ| ≤ 0.1`), `libm` beyond.
#[inline]
fn cos_sin_small(d: f64) -> (f64, f64) {
    if d.abs() > 0.5 {
        return (cos(d), sin(d));
    }
    let d2 = d * d;
    // For |δ| ≤ 0.1 (every step at the default limits, |ω Δ| ≤ 0.075) the terms to
    // δ⁹/δ¹⁰ suffice: the remainders δ¹¹/11! and δ¹²/12! are below 10⁻¹⁸.
    if d.abs() <= 0.1 {
        series::<4, 5>(d, d2)
    } else {
        series::<6, 7>(d, d2)
    }
}

/// The Horner sums of [`cos_sin_small`] with `TS`/`TC` terms, fixed at compile time so
/// that the loops unroll (the same operations in the same order as a loop over the
/// first terms: the result does not depend on the unrolling).
#[inline(always)]
fn series<const TS: usize, const TC: usize>(d: f64, d2: f64) -> (f64, f64) {
    let mut s = 1.0;
    for k in S[..TS].iter().rev() {
        s = 1.0 - d2 * k * s;
    }
    let mut c = 1.0;
    for k in C[..TC].iter().rev() {
        c = 1.0 - d2 * k * c;
    }
    (c, d * s)
}

/// The sample buffers, struct of arrays, sample-major (`[k N + t]`).
#[derive(Clone, Debug)]
struct Batch {
    /// Feasible speeds and yaw rates.
    v: Vec<f64>,
    w: Vec<f64>,
    /// Rolled-out positions.
    x: Vec<f64>,
    y: Vec<f64>,
    /// Standard normal deviates of `LANES` samples (`2 LANES N`).
    noise: Vec<f64>,
    /// Costs and weights.
    cost: Vec<f64>,
    weight: Vec<f64>,
}

/// The MPPI controller (see the module documentation).
#[derive(Clone, Debug)]
pub struct Mppi {
    /// Tuning.
    pub params: MppiParams,
    /// The nominal vehicle model.
    pub model: DiffDriveParams,
    /// Goal of the axle midpoint (m).
    pub goal: Vector2<f64>,
    field: DistanceField,
    path: Vec<Vector2<f64>>,
    /// Arc length from the path's first point (m).
    arc: Vec<f64>,
    progress: usize,
    rng: Rng,
    mean_v: Vec<f64>,
    mean_w: Vec<f64>,
    next_v: Vec<f64>,
    next_w: Vec<f64>,
    batch: Batch,
    history: [(f64, f64); 4],
    plan_time: Option<f64>,
    next_plan: f64,
    command: (f64, f64),
    ramp: RateRamp,
    wheel_loop: WheelRateLoop,
    diag: Diagnostics,
}

impl Mppi {
    /// A controller among `obstacles` (their distance is sampled on a grid over them,
    /// `goal` and `include`, with a 3 m border) towards `goal`, with no path yet
    /// ([`Mppi::set_path`]). `params` must be valid ([`MppiParams::validate`]).
    pub fn new(
        params: MppiParams,
        model: DiffDriveParams,
        obstacles: &[Obstacle],
        goal: Vector2<f64>,
        include: &[Vector2<f64>],
    ) -> Self {
        let mut pts: Vec<Vector2<f64>> = include.to_vec();
        pts.push(goal);
        let mut field = DistanceField::new(obstacles, &pts, params.grid_step, GRID_PADDING);
        field.set_cost(|d| inflation_cost(&params, d));
        let (k, n) = (params.batch_size, params.time_steps);
        Mppi {
            params,
            model,
            goal,
            field,
            path: Vec::new(),
            arc: Vec::new(),
            progress: 0,
            rng: Rng::new(params.seed),
            mean_v: vec![0.0; n],
            mean_w: vec![0.0; n],
            next_v: vec![0.0; n],
            next_w: vec![0.0; n],
            batch: Batch {
                v: vec![0.0; k * n],
                w: vec![0.0; k * n],
                x: vec![0.0; k * n],
                y: vec![0.0; k * n],
                noise: vec![0.0; 2 * LANES * n],
                cost: vec![0.0; k],
                weight: vec![0.0; k],
            },
            history: [(0.0, 0.0); 4],
            plan_time: None,
            next_plan: 0.0,
            command: (0.0, 0.0),
            ramp: RateRamp::rest(0.0),
            wheel_loop: WheelRateLoop::new(params.kp, params.ki),
            diag: Diagnostics::default(),
        }
    }

    /// Sets the path to follow (axle-midpoint positions ending at the goal, m); call it
    /// before [`Controller::reset`].
    pub fn set_path(&mut self, path: &[Vector2<f64>]) {
        self.path.clear();
        self.path.extend_from_slice(path);
        self.arc.clear();
        let mut s = 0.0;
        for (i, p) in path.iter().enumerate() {
            if i > 0 {
                s += (p - path[i - 1]).norm();
            }
            self.arc.push(s);
        }
        self.progress = 0;
    }

    /// The path.
    pub fn path(&self) -> &[Vector2<f64>] {
        &self.path
    }

    /// The distance field of the cost critic.
    pub fn field(&self) -> &DistanceField {
        &self.field
    }

    /// The current velocity command `(v_c, ω_c)` (m/s, rad/s).
    pub fn command(&self) -> (f64, f64) {
        self.command
    }

    /// The current optimal sequence `(ū_v, ū_ω)` (m/s, rad/s).
    pub fn sequence(&self) -> (&[f64], &[f64]) {
        (&self.mean_v, &self.mean_w)
    }

    /// The wheel-rate reference `φ̇_ref(t)` and its rate `φ̈_ref(t)` (rad/s, rad/s²).
    fn reference(&self, t: f64) -> (Vector2<f64>, Vector2<f64>) {
        self.ramp.at(t, self.params.period)
    }

    /// Path length from the vehicle's path point to the goal (m).
    fn path_left(&self) -> f64 {
        match self.arc.last() {
            Some(end) => end - self.arc[self.progress],
            None => 0.0,
        }
    }

    /// Moves the vehicle's path point forward to the nearest path point within the
    /// horizon's reach (monotone, as `plan-track`).
    fn advance(&mut self, p: &Vector2<f64>) {
        let path = &self.path;
        let mut best = self.progress;
        let mut best_d = (path[best] - p).norm_squared();
        let reach = self.arc[best] + sqrt(best_d) + self.horizon_reach();
        let mut k = best + 1;
        while k < path.len() && self.arc[k] <= reach {
            let d = (path[k] - p).norm_squared();
            if d < best_d {
                best = k;
                best_d = d;
            }
            k += 1;
        }
        self.progress = best;
    }

    /// The farthest a rollout can travel (m): `v_max N Δ`.
    fn horizon_reach(&self) -> f64 {
        self.params.vx_max * self.params.time_steps as f64 * self.params.model_dt
    }

    /// Shifts the mean sequence by `s` seconds (step 1 of the law).
    fn shift(&mut self, s: f64) {
        let n = self.params.time_steps;
        let step = s / self.params.model_dt;
        for j in 0..n {
            let f = j as f64 + step;
            let i = f.floor();
            let (v, w) = if i + 1.0 >= n as f64 {
                (self.mean_v[n - 1], self.mean_w[n - 1])
            } else {
                let (i0, a) = (i as usize, f - i);
                (
                    self.mean_v[i0] + (self.mean_v[i0 + 1] - self.mean_v[i0]) * a,
                    self.mean_w[i0] + (self.mean_w[i0 + 1] - self.mean_w[i0]) * a,
                )
            };
            self.next_v[j] = v;
            self.next_w[j] = w;
        }
        self.mean_v.copy_from_slice(&self.next_v);
        self.mean_w.copy_from_slice(&self.next_w);
    }

    /// Samples, rolls out and scores the batch; replaces the mean by the weighted
    /// average (steps 2–5). Returns `min_k S_k`.
    pub fn optimise(&mut self, pose: (f64, f64, f64), v0: f64, w0: f64) -> f64 {
        let pr = self.params;
        let (k_n, n) = (pr.batch_size, pr.time_steps);
        let left = self.path_left();
        let ctx = Rollout {
            pr,
            pose,
            cs0: (cos(pose.2), sin(pose.2)),
            rates0: (v0, w0),
            use_goal: left <= pr.goal_threshold,
            use_goal_angle: left <= pr.goal_angle_threshold && pr.goal_heading.is_some(),
            use_forward: left >= pr.prefer_forward_threshold,
            use_inflation: left >= pr.near_goal_distance,
            goal: self.goal,
            mean_v: &self.mean_v[..n],
            mean_w: &self.mean_w[..n],
            field: &self.field,
        };
        // Every |ω_t Δ| ≤ ω_max Δ: the short series of `cos_sin_small` for all of them.
        let small = pr.wz_max * pr.model_dt <= 0.1;
        let b = &mut self.batch;
        let rng = &mut self.rng;
        let chunks = k_n / LANES;
        for j in 0..chunks + k_n % LANES {
            // LANES samples at a time, then the rest one by one.
            let (k0, m) = if j < chunks {
                (j * LANES, LANES)
            } else {
                (chunks * LANES + (j - chunks), 1)
            };
            let span = k0 * n..(k0 + m) * n;
            let out = Lanes {
                noise: &mut b.noise[..2 * m * n],
                v: &mut b.v[span.clone()],
                w: &mut b.w[span.clone()],
                x: &mut b.x[span.clone()],
                y: &mut b.y[span],
                cost: &mut b.cost[k0..k0 + m],
            };
            match (m, small) {
                (LANES, true) => ctx.roll::<LANES, true>(rng, out),
                (LANES, false) => ctx.roll::<LANES, false>(rng, out),
                (_, true) => ctx.roll::<1, true>(rng, out),
                (_, false) => ctx.roll::<1, false>(rng, out),
            }
        }
        self.score_path();
        let b = &mut self.batch;
        let best = b.cost.iter().copied().fold(f64::INFINITY, f64::min);
        softmax(&b.cost, pr.temperature, &mut b.weight);
        self.next_v.fill(0.0);
        self.next_w.fill(0.0);
        for k in 0..k_n {
            let wk = b.weight[k];
            let (bv, bw) = (&b.v[k * n..(k + 1) * n], &b.w[k * n..(k + 1) * n]);
            for t in 0..n {
                self.next_v[t] += wk * bv[t];
                self.next_w[t] += wk * bw[t];
            }
        }
        if pr.smoothing {
            self.smooth();
        }
        // Feasible again from the measured rates.
        let (dv, dw) = (pr.ax_max * pr.model_dt, pr.az_max * pr.model_dt);
        let (mut vp, mut wp) = (v0, w0);
        for t in 0..n {
            let v = self.next_v[t]
                .clamp(pr.vx_min, pr.vx_max)
                .clamp(vp - dv, vp + dv);
            let w = self.next_w[t]
                .clamp(-pr.wz_max, pr.wz_max)
                .clamp(wp - dw, wp + dw);
            self.mean_v[t] = v;
            self.mean_w[t] = w;
            vp = v;
            wp = w;
        }
        best
    }

    /// The path critics (follow, align), which need the furthest reached path point.
    fn score_path(&mut self) {
        let pr = self.params;
        let (k_n, n) = (pr.batch_size, pr.time_steps);
        if self.path.len() < 2 {
            return;
        }
        let left = self.path_left();
        let use_follow = left >= pr.path_follow_threshold;
        let use_align = left >= pr.path_align_threshold;
        if !use_follow && !use_align {
            return;
        }
        let start = self.progress;
        // The window of path points a rollout can reach.
        let reach = self.arc[start] + self.horizon_reach() + 1.0;
        let mut end = start + 1;
        while end < self.path.len() && self.arc[end] <= reach {
            end += 1;
        }
        let path = &self.path[..end];
        let b = &mut self.batch;
        let mut furthest = start;
        for k in 0..k_n {
            let (x, y) = (b.x[k * n + n - 1], b.y[k * n + n - 1]);
            furthest = furthest.max(nearest(&path[start..], x, y) + start);
        }
        if use_follow {
            let target = self.path[(furthest + pr.path_follow_offset).min(self.path.len() - 1)];
            for k in 0..k_n {
                let (x, y) = (b.x[k * n + n - 1], b.y[k * n + n - 1]);
                let (ex, ey) = (x - target.x, y - target.y);
                b.cost[k] += pr.path_follow_weight * sqrt(ex * ex + ey * ey);
            }
        }
        if use_align && furthest - start >= pr.path_align_offset {
            let arc = &self.arc[start..=furthest];
            let pts = &self.path[start..=furthest];
            let s0 = arc[0];
            let step = pr.path_align_point_step;
            for k in 0..k_n {
                let xs = &b.x[k * n..(k + 1) * n];
                let ys = &b.y[k * n..(k + 1) * n];
                let (mut px, mut py) = (xs[0], ys[0]);
                let mut along = 0.0;
                let mut i = 0usize;
                let mut sum = 0.0;
                let mut count = 0usize;
                let mut t = step;
                while t < n {
                    let (x, y) = (xs[t], ys[t]);
                    along += sqrt((x - px) * (x - px) + (y - py) * (y - py));
                    px = x;
                    py = y;
                    // The path point at the same arc length (the nearer of the two
                    // that bracket it).
                    while i + 1 < arc.len() && arc[i + 1] - s0 < along {
                        i += 1;
                    }
                    let j = if i + 1 < arc.len() && arc[i + 1] - s0 - along < along - (arc[i] - s0)
                    {
                        i + 1
                    } else {
                        i
                    };
                    let p = pts[j];
                    sum += sqrt((p.x - x) * (p.x - x) + (p.y - y) * (p.y - y));
                    count += 1;
                    t += step;
                }
                if count > 0 {
                    b.cost[k] += pr.path_align_weight * sum / count as f64;
                }
            }
        }
    }

    /// Savitzky–Golay smoothing of `next_*` (step 5) with the last four commands before
    /// the sequence and its last value after it.
    fn smooth(&mut self) {
        let n = self.params.time_steps;
        let at = |seq: &[f64], hist: &[(f64, f64); 4], pick: fn(&(f64, f64)) -> f64, i: isize| {
            if i < 0 {
                pick(&hist[(4 + i) as usize])
            } else {
                seq[(i as usize).min(n - 1)]
            }
        };
        // Written into mean_* (the old mean is no longer needed), then copied back.
        for t in 0..n {
            let (mut sv, mut sw) = (0.0, 0.0);
            for (j, c) in SGF.iter().enumerate() {
                let i = t as isize + j as isize - 4;
                sv += c * at(&self.next_v, &self.history, |h| h.0, i);
                sw += c * at(&self.next_w, &self.history, |h| h.1, i);
            }
            self.mean_v[t] = sv / 231.0;
            self.mean_w[t] = sw / 231.0;
        }
        self.next_v.copy_from_slice(&self.mean_v);
        self.next_w.copy_from_slice(&self.mean_w);
    }
}

/// The index of the point of `path` nearest to `(x, y)`, the first of equals (0 for an
/// empty path): four interleaved running minima, merged by (distance, index), so that
/// the result is that of one pass with a strict `<`.
#[inline]
fn nearest(path: &[Vector2<f64>], x: f64, y: f64) -> usize {
    const W: usize = 4;
    let mut best_d = [f64::INFINITY; W];
    let mut best = [0usize; W];
    let chunks = path.chunks_exact(W);
    let rest = chunks.remainder();
    for (c, ps) in chunks.enumerate() {
        for l in 0..W {
            let p = ps[l];
            let d = (p.x - x) * (p.x - x) + (p.y - y) * (p.y - y);
            if d < best_d[l] {
                best_d[l] = d;
                best[l] = c * W + l;
            }
        }
    }
    let base = path.len() - rest.len();
    for (l, p) in rest.iter().enumerate() {
        let d = (p.x - x) * (p.x - x) + (p.y - y) * (p.y - y);
        if d < best_d[l] {
            best_d[l] = d;
            best[l] = base + l;
        }
    }
    let mut i = 0;
    let (mut d, mut j) = (f64::INFINITY, 0usize);
    while i < W {
        if best_d[i] < d || (best_d[i] == d && best[i] < j) {
            d = best_d[i];
            j = best[i];
        }
        i += 1;
    }
    j
}

/// Samples rolled out side by side (lanes) in [`Mppi::optimise`].
const LANES: usize = 4;

/// What a re-plan's rollouts share (step 2–3 of the law, the critics but the path's).
struct Rollout<'a> {
    pr: MppiParams,
    pose: (f64, f64, f64),
    /// `(cos θ, sin θ)` of the pose.
    cs0: (f64, f64),
    /// The measured `(v, ω)`.
    rates0: (f64, f64),
    use_goal: bool,
    use_goal_angle: bool,
    use_forward: bool,
    use_inflation: bool,
    goal: Vector2<f64>,
    mean_v: &'a [f64],
    mean_w: &'a [f64],
    field: &'a DistanceField,
}

/// The buffers of `M` consecutive samples (sample-major, `[l N + t]`).
struct Lanes<'b> {
    /// Their standard normal deviates, `[2 (l N + t)]` for `v`, `+ 1` for `ω`.
    noise: &'b mut [f64],
    v: &'b mut [f64],
    w: &'b mut [f64],
    x: &'b mut [f64],
    y: &'b mut [f64],
    cost: &'b mut [f64],
}

impl Rollout<'_> {
    /// Draws the noise of `M` samples in the order of one sample after the other (so
    /// the stream, hence every result, does not depend on `M`), then rolls them out
    /// side by side and scores them; the operations of each sample are those of one
    /// rollout alone, in the same order (bit-identical for every `M`). `SMALL`: every
    /// `|ω Δ| ≤ 0.1`, the short series of [`cos_sin_small`] without its branches.
    #[inline(always)]
    fn roll<const M: usize, const SMALL: bool>(&self, rng: &mut Rng, out: Lanes<'_>) {
        let pr = &self.pr;
        let n = pr.time_steps;
        let dt = pr.model_dt;
        let (dv, dw) = (pr.ax_max * dt, pr.az_max * dt);
        let gv = pr.gamma / (pr.vx_std * pr.vx_std);
        let gw = pr.gamma / (pr.wz_std * pr.wz_std);
        let goal_heading = pr.goal_heading.unwrap_or(0.0);
        let goal = self.goal;
        for z in out.noise.iter_mut() {
            *z = rng.normal();
        }
        let noise = &*out.noise;
        let mut x = [self.pose.0; M];
        let mut y = [self.pose.1; M];
        let mut c = [self.cs0.0; M];
        let mut s = [self.cs0.1; M];
        let mut th = [self.pose.2; M];
        let mut vp = [self.rates0.0; M];
        let mut wp = [self.rates0.1; M];
        let mut score = [0.0; M];
        let mut constraint = [0.0; M];
        let mut goal_sum = [0.0; M];
        let mut angle_sum = [0.0; M];
        let mut backward = [0.0; M];
        let mut repulsive = [0.0; M];
        let mut collided = [false; M];
        // Steps until the next point of the cost critic (every cost_point_step-th,
        // from the first).
        let mut until_check = 0usize;
        for t in 0..n {
            let (mv, mw) = (self.mean_v[t], self.mean_w[t]);
            for l in 0..M {
                let i = l * n + t;
                let uv = mv + pr.vx_std * noise[2 * i];
                let uw = mw + pr.wz_std * noise[2 * i + 1];
                constraint[l] += (uv - pr.vx_max).max(0.0) + (pr.vx_min - uv).max(0.0);
                // clamp(lo, hi) as max then min (lo ≤ hi; no NaN here).
                let v = uv
                    .max(pr.vx_min)
                    .min(pr.vx_max)
                    .max(vp[l] - dv)
                    .min(vp[l] + dv);
                let w = uw
                    .max(-pr.wz_max)
                    .min(pr.wz_max)
                    .max(wp[l] - dw)
                    .min(wp[l] + dw);
                vp[l] = v;
                wp[l] = w;
                x[l] += v * c[l] * dt;
                y[l] += v * s[l] * dt;
                let d = w * dt;
                let (cd, sd) = if SMALL {
                    series::<4, 5>(d, d * d)
                } else {
                    cos_sin_small(d)
                };
                let c1 = c[l] * cd - s[l] * sd;
                s[l] = s[l] * cd + c[l] * sd;
                c[l] = c1;
                out.v[i] = v;
                out.w[i] = w;
                out.x[i] = x[l];
                out.y[i] = y[l];
                score[l] += gv * mv * (v - mv) + gw * mw * (w - mw);
                backward[l] += (-v).max(0.0);
            }
            if self.use_goal {
                for l in 0..M {
                    let (ex, ey) = (x[l] - goal.x, y[l] - goal.y);
                    goal_sum[l] += sqrt(ex * ex + ey * ey);
                }
            }
            if self.use_goal_angle {
                for l in 0..M {
                    th[l] += out.w[l * n + t] * dt;
                    // The angle difference in [−π, π].
                    angle_sum[l] += remainder(th[l] - goal_heading, 2.0 * PI).abs();
                }
            }
            if until_check == 0 {
                until_check = pr.cost_point_step;
                for l in 0..M {
                    if !collided[l] {
                        let (d, cost) = self.field.at2(x[l], y[l]);
                        if d <= pr.inscribed_radius {
                            collided[l] = true;
                        } else if self.use_inflation {
                            repulsive[l] += cost;
                        }
                    }
                }
            }
            until_check -= 1;
        }
        let inv_n = 1.0 / n as f64;
        let n_cost = (n - 1) / pr.cost_point_step + 1;
        let cost_scale = pr.cost_weight / n_cost as f64;
        for l in 0..M {
            let mut score = score[l];
            score += pr.constraint_weight * constraint[l] * dt;
            if self.use_forward {
                score += pr.prefer_forward_weight * backward[l] * dt;
            }
            if self.use_goal {
                score += pr.goal_weight * goal_sum[l] * inv_n;
            }
            if self.use_goal_angle {
                score += pr.goal_angle_weight * angle_sum[l] * inv_n;
            }
            score += if collided[l] {
                pr.collision_cost * cost_scale
            } else {
                repulsive[l] * cost_scale
            };
            out.cost[l] = score;
        }
    }
}

impl Controller for Mppi {
    /// Reseeds the noise, empties the sequence, the command history and the loop's
    /// integral, and restarts at the path's first point.
    fn reset(&mut self, t0: f64, _meas: &State) {
        self.rng.seed(self.params.seed);
        self.mean_v.fill(0.0);
        self.mean_w.fill(0.0);
        self.history = [(0.0, 0.0); 4];
        self.progress = 0;
        self.plan_time = None;
        self.next_plan = t0;
        self.command = (0.0, 0.0);
        self.ramp = RateRamp::rest(t0);
        self.wheel_loop = WheelRateLoop::new(self.params.kp, self.params.ki);
        self.diag = Diagnostics::default();
    }

    fn update(&mut self, t: f64, meas: &State) -> Result<Vector2<f64>, ControlError> {
        if self.path.is_empty() {
            return Err(ControlError::NoPath);
        }
        let m = self.model;
        let period = self.params.period;
        if t >= self.next_plan - 1e-9 * period {
            let (v, w) = m.body_rates(&meas.dphi);
            if let Some(tp) = self.plan_time {
                self.shift(t - tp);
            }
            self.advance(&Vector2::new(meas.q[0], meas.q[1]));
            let best = self.optimise((meas.q[0], meas.q[1], meas.q[2]), v, w);
            self.plan_time = Some(t);
            let cmd = (self.mean_v[0], self.mean_w[0]);
            self.command = cmd;
            self.history.rotate_left(1);
            self.history[3] = cmd;
            let target = wheel_rates(&m, cmd.0, cmd.1);
            self.ramp.retarget(t, target, self.params.period);
            self.diag = Diagnostics {
                cost: best,
                ..Diagnostics::default()
            };
            self.next_plan += period;
            if self.next_plan <= t {
                self.next_plan = t + period;
            }
        }
        let (reference, feedforward) = self.reference(t);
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

    /// The series agrees with `libm` to a few ulps over `|δ| ≤ 0.5`.
    #[test]
    fn small_angle_series_matches_libm() {
        for i in -1000..=1000 {
            let d = i as f64 * 5e-4;
            let (c, s) = cos_sin_small(d);
            assert!((c - cos(d)).abs() <= 4.0 * f64::EPSILON, "{d}");
            assert!(
                (s - sin(d)).abs() <= 4.0 * f64::EPSILON * d.abs().max(1e-300),
                "{d}"
            );
        }
    }
}
