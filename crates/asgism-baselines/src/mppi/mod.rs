//! `mppi`: model predictive path integral control (Williams et al.) as Nav2's
//! `nav2_mppi_controller` implements it, over the global path the other planners share,
//! tracked on the torque level by the wheel-rate PI loop of `dwa`. A baseline.
//!
//! # Law
//!
//! Every `T` seconds (`period`, Nav2's `1/controller_frequency`), from the measured pose
//! `(x, y, θ)` and the body rates `(v, ω)` of the wheel loop's reference at that time
//! (`initial_rates`: [`InitialRates::Reference`], the default; or the measured rates,
//! rows 1–3 of (24), as Nav2 reads its odometry: [`InitialRates::Measured`]):
//!
//! 1. **Mean.** The previous optimal sequence `ū_0 … ū_{N−1}` (`N` = `time_steps` steps
//!    of `Δ` = `model_dt`), shifted by the time elapsed since it was computed (linear
//!    interpolation, the last value held; Nav2 shifts by one element when `T = Δ`).
//! 2. **Samples.** `K` = `batch_size` sequences `u_{k,t} = ū_t + (σ_v ε, σ_ω ε')`,
//!    `ε, ε'` standard normal (two xoshiro256++ streams and a ziggurat,
//!    [`rng::NormalBatch`]), each made feasible — clamped to
//!    `[v_min, v_max] × [−ω_max, ω_max]` and to a change of at most `a Δ`, `α Δ` per
//!    step from `(v, ω)` — and rolled out on the unicycle model of the
//!    axle midpoint, `x_t = x_{t−1} + v_t cos θ_{t−1} Δ`,
//!    `y_t = y_{t−1} + v_t sin θ_{t−1} Δ`, `θ_t = θ_{t−1} + ω_t Δ` (as Nav2's
//!    `integrateStateVelocities`; the rotation by `ω_t Δ` is applied to
//!    `(cos θ, sin θ)` from its Taylor series to `δ⁴` when `ω_max Δ ≤ 0.1`, exact to
//!    `f32` rounding, and from the `f64` series of `cos_sin_small` (`libm` beyond 0.5)).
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
//!    made feasible again from `(v, ω)`.
//! 6. **Command.** `(v_c, ω_c) = ū_0`. The wheel-rate reference ramps from its value to
//!    that of the command over one period `T` and is held (as `dwa`); the torque is
//!    the computed-torque PI loop [`WheelRateLoop`] on the nominal model,
//!    `τ = D (φ̈_ref + k_p (φ̇_ref − φ̇) + k_i ∫ (φ̇_ref − φ̇) dt) + V̄ φ̇`.
//!
//! # Arithmetic
//! Steps 2–3 run in `f32`, in blocks of 64 samples whose state lies in arrays that the
//! compiler vectorises (SSE2 lanes of four), the positions relative to the pose; the
//! sum of each sample's critics, the weights, the average and steps 1, 5 and 6 are in
//! `f64`. Against an `f64` reference of the same samples (`libm`'s `cos`/`sin` of the
//! accumulated heading, the `f64` grid) the positions agree within `10⁻⁶` m and the
//! costs within `2·10⁻⁶` relative (test `f32_rollouts_match_an_f64_reference`).
//! The cost critic skips the lookups of a block while every alive sample is provably
//! clear: `j` points after a lookup whose cell's nodes are at least `D` from the
//! obstacles, a sample has moved at most `j s` (`s = max(v_max, −v_min) Δ`
//! `cost_point_step`), so the nodes of its cell are at least `D − j s − 2√2 h` away
//! (the distance is 1-Lipschitz, nodes are within `h√2` of their point); while that
//! exceeds the inflation radius (the inscribed one without inflation) plus `10⁻³` m
//! the point's cost is 0 and it does not collide, as the lookup would give (test
//! `early_out_skips_lookups_and_changes_nothing`: the same costs to the bit).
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
mod path;
pub mod rng;
mod rollout;
mod smooth;
mod support;
#[cfg(test)]
mod tests;

pub use field::DistanceField;
pub use params::{InitialRates, MppiParams};
#[doc(hidden)]
pub use support::straight_path_scene;

use asgism_core::control::dwa::{wheel_rates, RateRamp, WheelRateLoop};
use asgism_core::{ControlError, Controller, Diagnostics, DiffDriveParams, Obstacle, State};
use libm::{cos, exp, sin, sqrt};
use nalgebra::Vector2;
use rng::NormalBatch;
use rollout::{Batch, Block, Rollout, BLOCK, NO_SLOT};

/// Border of the distance grid around the scene (m).
const GRID_PADDING: f64 = 3.0;

/// Normalised weights `w_k = exp(−(S_k − min S)/λ) / Σ_j exp(−(S_j − min S)/λ)` of the
/// costs `S` at temperature `λ`, written to `out` (step 4 of the law; Williams et al.
/// 2018, eq. (30)). A weight below `e^{−50}` before the normalisation (≈ 2·10⁻²², a
/// share of the sum `≥ 1` below `f64`'s resolution) is set to 0 without `exp`.
pub fn softmax(costs: &[f64], temperature: f64, out: &mut [f64]) {
    let min = costs.iter().copied().fold(f64::INFINITY, f64::min);
    let inv = 1.0 / temperature;
    let mut sum = 0.0;
    for (w, &s) in out.iter_mut().zip(costs) {
        let x = (s - min) * inv;
        *w = if x > 50.0 { 0.0 } else { exp(-x) };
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
    noise: NormalBatch,
    mean_v: Vec<f64>,
    mean_w: Vec<f64>,
    next_v: Vec<f64>,
    next_w: Vec<f64>,
    batch: Batch,
    history: [(f64, f64); 4],
    plan_time: Option<f64>,
    /// The cost critic's early out (on; off only in the test that it changes nothing).
    early_out: bool,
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
        let mut slot = vec![NO_SLOT; n];
        let mut slots = 0;
        for (t, sl) in slot.iter_mut().enumerate() {
            if t == 0 || t % params.path_align_point_step == 0 || t == n - 1 {
                *sl = slots;
                slots += 1;
            }
        }
        Mppi {
            params,
            model,
            goal,
            field,
            path: Vec::new(),
            arc: Vec::new(),
            progress: 0,
            noise: NormalBatch::new(params.seed),
            mean_v: vec![0.0; n],
            mean_w: vec![0.0; n],
            next_v: vec![0.0; n],
            next_w: vec![0.0; n],
            batch: Batch {
                v: vec![0.0; k * n],
                w: vec![0.0; k * n],
                x: vec![0.0; k * slots],
                y: vec![0.0; k * slots],
                slot,
                slots,
                noise: vec![0.0; 2 * BLOCK],
                mean_v: vec![0.0; n],
                mean_w: vec![0.0; n],
                path_x: Vec::new(),
                path_y: Vec::new(),
                arc: Vec::new(),
                mid: Vec::new(),
                bins: Vec::new(),
                cost: vec![0.0; k],
                weight: vec![0.0; k],
            },
            history: [(0.0, 0.0); 4],
            plan_time: None,
            early_out: true,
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
        let b = &mut self.batch;
        for buf in [&mut b.path_x, &mut b.path_y, &mut b.arc] {
            buf.clear();
            buf.resize(path.len(), 0.0);
        }
        b.mid.clear();
        b.mid.resize(path.len(), 0.0);
        b.bins.clear();
        b.bins.resize(2 * path.len(), 0);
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
        let b = &mut self.batch;
        for t in 0..n {
            b.mean_v[t] = self.mean_v[t] as f32;
            b.mean_w[t] = self.mean_w[t] as f32;
        }
        let (ox, oy) = self.field.grid_coords(pose.0, pose.1);
        let ctx = Rollout {
            pr,
            cs0: (cos(pose.2) as f32, sin(pose.2) as f32),
            th0: pose.2,
            rates0: (v0 as f32, w0 as f32),
            use_goal: left <= pr.goal_threshold,
            use_goal_angle: left <= pr.goal_angle_threshold && pr.goal_heading.is_some(),
            use_forward: left >= pr.prefer_forward_threshold,
            use_inflation: left >= pr.near_goal_distance,
            goal: ((self.goal.x - pose.0) as f32, (self.goal.y - pose.1) as f32),
            grid0: (ox as f32, oy as f32),
            mean_v: &b.mean_v,
            mean_w: &b.mean_w,
            slot: &b.slot,
            field: &self.field,
            early_out: self.early_out,
        };
        // Every |ω_t Δ| ≤ ω_max Δ: the short series for all of them.
        let small = pr.wz_max * pr.model_dt <= 0.1;
        let s_n = b.slots;
        for k0 in (0..k_n).step_by(BLOCK) {
            let m = BLOCK.min(k_n - k0);
            let out = Block {
                noise: &mut b.noise[..2 * m],
                v: &mut b.v[k0 * n..(k0 + m) * n],
                w: &mut b.w[k0 * n..(k0 + m) * n],
                x: &mut b.x[k0 * s_n..(k0 + m) * s_n],
                y: &mut b.y[k0 * s_n..(k0 + m) * s_n],
                cost: &mut b.cost[k0..k0 + m],
            };
            if small {
                ctx.roll::<true>(&mut self.noise, out);
            } else {
                ctx.roll::<false>(&mut self.noise, out);
            }
        }
        self.score_path(pose);
        let b = &mut self.batch;
        let best = b.cost.iter().copied().fold(f64::INFINITY, f64::min);
        softmax(&b.cost, pr.temperature, &mut b.weight);
        self.next_v.fill(0.0);
        self.next_w.fill(0.0);
        for k0 in (0..k_n).step_by(BLOCK) {
            let m = BLOCK.min(k_n - k0);
            let wk = &b.weight[k0..k0 + m];
            if wk.iter().all(|&w| w == 0.0) {
                continue;
            }
            for t in 0..n {
                let row = k0 * n + t * m..k0 * n + (t + 1) * m;
                self.next_v[t] += dot(wk, &b.v[row.clone()]);
                self.next_w[t] += dot(wk, &b.w[row]);
            }
        }
        if pr.smoothing {
            self.smooth();
        }
        // Feasible again from the initial rates.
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
}

/// `Σ_l w_l u_l` in `f64`, four partial sums in a fixed order (vectorised; the same
/// result on every machine).
#[inline]
fn dot(w: &[f64], u: &[f32]) -> f64 {
    let mut acc = [0.0f64; 4];
    let (wc, uc) = (w.chunks_exact(4), u.chunks_exact(4));
    let (wr, ur) = (wc.remainder(), uc.remainder());
    for (a, b) in wc.zip(uc) {
        for l in 0..4 {
            acc[l] += a[l] * b[l] as f64;
        }
    }
    for (l, (a, b)) in wr.iter().zip(ur).enumerate() {
        acc[l] += a * *b as f64;
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3])
}

impl Controller for Mppi {
    /// Reseeds the noise, empties the sequence, the command history and the loop's
    /// integral, and restarts at the path's first point.
    fn reset(&mut self, t0: f64, _meas: &State) {
        self.noise.seed(self.params.seed);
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
            let (v, w) = match self.params.initial_rates {
                InitialRates::Reference => m.body_rates(&self.ramp.at(t, period).0),
                InitialRates::Measured => m.body_rates(&meas.dphi),
            };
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
