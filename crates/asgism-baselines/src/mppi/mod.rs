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
pub mod rng;

pub use field::DistanceField;
use field::{max_f as max32, min_f as min32};
pub use params::{InitialRates, MppiParams};

use asgism_core::control::dwa::{wheel_rates, RateRamp, WheelRateLoop};
use asgism_core::{ControlError, Controller, Diagnostics, DiffDriveParams, Obstacle, State};
use core::f64::consts::PI;
use libm::{cos, exp, remainder, sin, sqrt};
use nalgebra::Vector2;
use rng::NormalBatch;

/// Border of the distance grid around the scene (m).
const GRID_PADDING: f64 = 3.0;

/// The 9-point quadratic Savitzky–Golay smoothing weights (sum 231).
const SGF: [f64; 9] = [-21.0, 14.0, 39.0, 54.0, 59.0, 54.0, 39.0, 14.0, -21.0];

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

/// Samples rolled out together in [`Mppi::optimise`]: a block's state lives in `f32`
/// arrays of this length, which the compiler vectorises.
const BLOCK: usize = 64;
const _: () = assert!(BLOCK <= field::GATHER);

/// No slot (a step whose positions are not kept).
const NO_SLOT: usize = usize::MAX;

/// The sample buffers, struct of arrays in blocks of [`BLOCK`] samples: the block of
/// `m` samples from `k0` holds step `t` of its sample `k0 + b` at `k0 N + t m + b`
/// (positions: `k0 S + slot m + b`, `S` kept steps).
#[derive(Clone, Debug)]
struct Batch {
    /// Feasible speeds and yaw rates.
    v: Vec<f32>,
    w: Vec<f32>,
    /// Rolled-out positions relative to the pose, at the kept steps.
    x: Vec<f32>,
    y: Vec<f32>,
    /// The slot of each step's positions, or [`NO_SLOT`]: the first, every
    /// `path_align_point_step`-th and the last step (the path critics' points).
    slot: Vec<usize>,
    /// Number of slots `S`.
    slots: usize,
    /// Standard normal deviates of one step of a block (`2 BLOCK`).
    noise: Vec<f32>,
    /// The mean sequence in `f32`.
    mean_v: Vec<f32>,
    mean_w: Vec<f32>,
    /// The path's points relative to the pose (the path critics' window).
    path_x: Vec<f32>,
    path_y: Vec<f32>,
    /// Arc length from the vehicle's path point (the path-align window).
    arc: Vec<f32>,
    /// The path-align critic's midpoints of the arc length and its bins.
    mid: Vec<f32>,
    bins: Vec<u32>,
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

    /// The path critics (follow, align), which need the furthest reached path point;
    /// in `f32`, relative to the pose.
    #[inline(never)]
    fn score_path(&mut self, pose: (f64, f64, f64)) {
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
        let b = &mut self.batch;
        for i in start..end {
            b.path_x[i] = (self.path[i].x - pose.0) as f32;
            b.path_y[i] = (self.path[i].y - pose.1) as f32;
            b.arc[i] = (self.arc[i] - self.arc[start]) as f32;
        }
        let s_n = b.slots;
        let last = b.slot[n - 1];
        // The furthest path point that is the nearest to some sample's last point
        // (the first of equals for each sample).
        let (px, py) = (&b.path_x[start..end], &b.path_y[start..end]);
        let mut furthest = 0u32;
        for k0 in (0..k_n).step_by(BLOCK) {
            let m = BLOCK.min(k_n - k0);
            let row = k0 * s_n + last * m..k0 * s_n + (last + 1) * m;
            let (xs, ys) = (&b.x[row.clone()], &b.y[row]);
            let mut best_d = [f32::INFINITY; BLOCK];
            // The index as an f32 (exact below 2²⁴), blended arithmetically so that the
            // loop vectorises.
            let mut best = [0.0f32; BLOCK];
            let (best_d, best) = (&mut best_d[..m], &mut best[..m]);
            for (p, (&qx, &qy)) in px.iter().zip(py).enumerate() {
                let pf = p as f32;
                for l in 0..m {
                    let (ex, ey) = (xs[l] - qx, ys[l] - qy);
                    let d = ex * ex + ey * ey;
                    let closer = if d < best_d[l] { 1.0 } else { 0.0 };
                    best_d[l] = min32(d, best_d[l]);
                    best[l] += closer * (pf - best[l]);
                }
            }
            furthest = best.iter().fold(furthest, |a, &i| a.max(i as u32));
        }
        let furthest = start + furthest as usize;
        if use_follow {
            let target = (furthest + pr.path_follow_offset).min(self.path.len() - 1);
            let tx = (self.path[target].x - pose.0) as f32;
            let ty = (self.path[target].y - pose.1) as f32;
            for k0 in (0..k_n).step_by(BLOCK) {
                let m = BLOCK.min(k_n - k0);
                let row = k0 * s_n + last * m..k0 * s_n + (last + 1) * m;
                let (xs, ys) = (&b.x[row.clone()], &b.y[row]);
                for (c, (&x, &y)) in b.cost[k0..k0 + m].iter_mut().zip(xs.iter().zip(ys)) {
                    let (ex, ey) = (x - tx, y - ty);
                    *c += pr.path_follow_weight * sqrt_f32(ex * ex + ey * ey) as f64;
                }
            }
        }
        if use_align && furthest - start >= pr.path_align_offset {
            let arc = &b.arc[start..=furthest];
            let (px, py) = (&b.path_x[start..=furthest], &b.path_y[start..=furthest]);
            let len = arc.len();
            let n_bins = 2 * len;
            let inv_delta = arc_bins(arc, &mut b.mid[..len], &mut b.bins[..n_bins]);
            let (mid, first) = (&b.mid[..len], &b.bins[..n_bins]);
            let step = pr.path_align_point_step;
            let mut along = [0.0f32; BLOCK];
            let mut sum = [0.0f32; BLOCK];
            let mut qx = [0.0f32; BLOCK];
            let mut qy = [0.0f32; BLOCK];
            for k0 in (0..k_n).step_by(BLOCK) {
                let m = BLOCK.min(k_n - k0);
                let base = k0 * s_n;
                let (along, sum) = (&mut along[..m], &mut sum[..m]);
                let (qx, qy) = (&mut qx[..m], &mut qy[..m]);
                along.fill(0.0);
                sum.fill(0.0);
                let mut count = 0usize;
                let mut prev = b.slot[0];
                let mut t = step;
                while t < n {
                    let sl = b.slot[t];
                    let (r0, r1) = (base + prev * m, base + sl * m);
                    let (x0, y0) = (&b.x[r0..r0 + m], &b.y[r0..r0 + m]);
                    let (x1, y1) = (&b.x[r1..r1 + m], &b.y[r1..r1 + m]);
                    for l in 0..m {
                        let (dx, dy) = (x1[l] - x0[l], y1[l] - y0[l]);
                        along[l] += sqrt_f32(dx * dx + dy * dy);
                    }
                    for l in 0..m {
                        let j = arc_point(along[l], mid, first, inv_delta);
                        qx[l] = px[j];
                        qy[l] = py[j];
                    }
                    for l in 0..m {
                        let (ex, ey) = (qx[l] - x1[l], qy[l] - y1[l]);
                        sum[l] += sqrt_f32(ex * ex + ey * ey);
                    }
                    count += 1;
                    prev = sl;
                    t += step;
                }
                if count > 0 {
                    let scale = pr.path_align_weight / count as f64;
                    for (c, &s) in b.cost[k0..k0 + m].iter_mut().zip(sum.iter()) {
                        *c += scale * s as f64;
                    }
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

/// The path-align critic's index of the arc lengths `arc` (non-decreasing, from 0):
/// the path point at an arc length `a`, the nearer of the two that bracket it (the
/// first point below 0, the last beyond the end), is the number of midpoints
/// `(arc[i] + arc[i+1])/2` below `a`. Writes the midpoints (and `+∞` last) to `mid`
/// and to `bins[q]` how many lie below `q δ`, `δ` = `arc`'s end over `bins.len()`;
/// returns `1/δ` (0 for a path of length 0). [`arc_point`] reads it.
fn arc_bins(arc: &[f32], mid: &mut [f32], bins: &mut [u32]) -> f32 {
    let len = arc.len();
    for i in 0..len - 1 {
        mid[i] = 0.5 * (arc[i] + arc[i + 1]);
    }
    mid[len - 1] = f32::INFINITY;
    let delta = arc[len - 1] / bins.len() as f32;
    let mut i = 0usize;
    for (q, f) in bins.iter_mut().enumerate() {
        let edge = q as f32 * delta;
        while mid[i] < edge {
            i += 1;
        }
        *f = i as u32;
    }
    if delta > 0.0 {
        1.0 / delta
    } else {
        0.0
    }
}

/// The index of the path point at the arc length `a` ([`arc_bins`]): from bin
/// `⌊a/δ⌋ − 1`, two branch-free steps over the midpoints (rarely more; the bins are
/// half the mean spacing).
#[inline(always)]
fn arc_point(a: f32, mid: &[f32], bins: &[u32], inv_delta: f32) -> usize {
    let q = ((a * inv_delta) as usize)
        .saturating_sub(1)
        .min(bins.len() - 1);
    let mut j = bins[q] as usize;
    j += (mid[j] < a) as usize;
    j += (mid[j] < a) as usize;
    while mid[j] < a {
        j += 1;
    }
    j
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

/// The smallest of `a` (four running minima; `+∞` for an empty slice).
#[inline(always)]
fn min_lanes(a: &[f32]) -> f32 {
    let mut acc = [f32::INFINITY; 4];
    let chunks = a.chunks_exact(4);
    let rest = chunks.remainder();
    for c in chunks {
        for l in 0..4 {
            acc[l] = min32(acc[l], c[l]);
        }
    }
    for (l, &v) in rest.iter().enumerate() {
        acc[l] = min32(acc[l], v);
    }
    min32(min32(acc[0], acc[1]), min32(acc[2], acc[3]))
}

/// `√x` in `f32` (IEEE, correctly rounded: the same on every machine).
#[inline(always)]
fn sqrt_f32(x: f32) -> f32 {
    x.sqrt()
}

/// What a re-plan's rollouts share (steps 2–3 of the law, the critics but the path's);
/// positions relative to the pose, in `f32`.
struct Rollout<'a> {
    pr: MppiParams,
    /// `(cos θ, sin θ)` of the pose.
    cs0: (f32, f32),
    /// The pose's heading `θ` (rad).
    th0: f64,
    /// The initial `(v, ω)` (`initial_rates`).
    rates0: (f32, f32),
    use_goal: bool,
    use_goal_angle: bool,
    use_forward: bool,
    use_inflation: bool,
    /// The goal relative to the pose.
    goal: (f32, f32),
    /// The pose's grid coordinates.
    grid0: (f32, f32),
    mean_v: &'a [f32],
    mean_w: &'a [f32],
    slot: &'a [usize],
    field: &'a DistanceField,
    /// Skip the cost critic's lookups that are provably clear (the result is the same).
    early_out: bool,
}

/// The buffers of a block of `m` consecutive samples (see [`Batch`]).
struct Block<'b> {
    /// One step's deviates: `m` for `v`, then `m` for `ω`.
    noise: &'b mut [f32],
    v: &'b mut [f32],
    w: &'b mut [f32],
    x: &'b mut [f32],
    y: &'b mut [f32],
    cost: &'b mut [f64],
}

impl Rollout<'_> {
    /// Rolls out and scores a block of `m ≤ BLOCK` samples, step by step: at each step
    /// the deviates of the block are drawn (`m` for `v`, then `m` for `ω`), then every
    /// sample advances by one step in a loop the compiler vectorises. `SMALL`: every
    /// `|ω Δ| ≤ 0.1`, the rotation by the series `cos δ ≈ 1 − δ²/2 + δ⁴/24`,
    /// `sin δ ≈ δ (1 − δ²/6 + δ⁴/120)` (remainders below `1.4·10⁻⁹`, under `f32`'s
    /// resolution); otherwise [`cos_sin_small`] in `f64`.
    #[inline(never)]
    fn roll<const SMALL: bool>(&self, rng: &mut NormalBatch, out: Block<'_>) {
        let pr = &self.pr;
        let n = pr.time_steps;
        let m = out.cost.len();
        // (Lets the compiler drop the bounds checks of the fixed-size lanes.)
        assert!(m <= BLOCK);
        let s_n = out.x.len() / m;
        let dt = pr.model_dt as f32;
        let (dv, dw) = (
            (pr.ax_max * pr.model_dt) as f32,
            (pr.az_max * pr.model_dt) as f32,
        );
        let (v_min, v_max, w_max) = (pr.vx_min as f32, pr.vx_max as f32, pr.wz_max as f32);
        let (sv, sw) = (pr.vx_std as f32, pr.wz_std as f32);
        let gv = (pr.gamma / (pr.vx_std * pr.vx_std)) as f32;
        let gw = (pr.gamma / (pr.wz_std * pr.wz_std)) as f32;
        let r_in = pr.inscribed_radius as f32;
        let inv_h = self.field.inv_spacing() as f32;
        let goal_heading = pr.goal_heading.unwrap_or(0.0);
        let (gx, gy) = self.goal;
        let (ox, oy) = self.grid0;
        let mut x = [0.0f32; BLOCK];
        let mut y = [0.0f32; BLOCK];
        let mut c = [self.cs0.0; BLOCK];
        let mut s = [self.cs0.1; BLOCK];
        let mut vp = [self.rates0.0; BLOCK];
        let mut wp = [self.rates0.1; BLOCK];
        let mut score = [0.0f32; BLOCK];
        let mut constraint = [0.0f32; BLOCK];
        let mut backward = [0.0f32; BLOCK];
        let mut goal_sum = [0.0f32; BLOCK];
        let mut repulsive = [0.0f32; BLOCK];
        // 1 until the sample enters the inscribed radius, then 0.
        let mut alive = [1.0f32; BLOCK];
        let mut skip = 0u32;
        let mut ahead = [0.0f32; BLOCK];
        let mut gxs = [0.0f32; BLOCK];
        let mut gys = [0.0f32; BLOCK];
        let mut nodes = field::Nodes::new();
        let mut th = [self.th0; BLOCK];
        let mut angle_sum = [0.0f64; BLOCK];
        let (x, y, c, s) = (&mut x[..m], &mut y[..m], &mut c[..m], &mut s[..m]);
        let (vp, wp, score) = (&mut vp[..m], &mut wp[..m], &mut score[..m]);
        let (constraint, backward) = (&mut constraint[..m], &mut backward[..m]);
        let (goal_sum, repulsive) = (&mut goal_sum[..m], &mut repulsive[..m]);
        let (alive, th, angle_sum) = (&mut alive[..m], &mut th[..m], &mut angle_sum[..m]);
        let (gxs, gys, ahead) = (&mut gxs[..m], &mut gys[..m], &mut ahead[..m]);
        let inflation = if self.use_inflation { 1.0 } else { 0.0 };
        // The early out's bound: a point of the cost critic is provably clear (cost 0,
        // no collision) when every node of its cell is farther than `thr` (the
        // inflation radius, or the inscribed radius without inflation). From one
        // point to the next a sample moves at most `reach`, nodes are within h√2 of
        // their point and the exact distance is 1-Lipschitz: `j` points after a
        // lookup whose cell's nodes are at least `D` away, the nodes are at least
        // `D − j reach − 2√2 h` away. `1e-3` m covers the `f32` rounding.
        let thr = if self.use_inflation {
            pr.inflation_radius
        } else {
            pr.inscribed_radius
        };
        let h = self.field.spacing();
        let clear = (thr + 2.0 * core::f64::consts::SQRT_2 * h + 1e-3) as f32;
        let reach = pr.vx_max.max(-pr.vx_min) * pr.model_dt * pr.cost_point_step as f64;
        let inv_reach = (1.0 / (reach * (1.0 + 1e-4))) as f32;
        // Steps until the next point of the cost critic (every cost_point_step-th,
        // from the first).
        let mut until_check = 0usize;
        for t in 0..n {
            rng.fill(out.noise);
            let (zv, zw) = out.noise.split_at(m);
            let (mv, mw) = (self.mean_v[t], self.mean_w[t]);
            let (av, aw) = (gv * mv, gw * mw);
            let row = t * m..(t + 1) * m;
            let (ov, ow) = (&mut out.v[row.clone()], &mut out.w[row]);
            for l in 0..m {
                let uv = mv + sv * zv[l];
                let uw = mw + sw * zw[l];
                constraint[l] += max32(uv - v_max, 0.0) + max32(v_min - uv, 0.0);
                let v = min32(
                    max32(min32(max32(uv, v_min), v_max), vp[l] - dv),
                    vp[l] + dv,
                );
                let w = min32(
                    max32(min32(max32(uw, -w_max), w_max), wp[l] - dw),
                    wp[l] + dw,
                );
                vp[l] = v;
                wp[l] = w;
                x[l] += v * c[l] * dt;
                y[l] += v * s[l] * dt;
                let d = w * dt;
                let (cd, sd) = if SMALL {
                    let d2 = d * d;
                    (
                        1.0 - d2 * (0.5 - d2 * (1.0 / 24.0)),
                        d * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0))),
                    )
                } else {
                    let (cd, sd) = cos_sin_small(d as f64);
                    (cd as f32, sd as f32)
                };
                let c1 = c[l] * cd - s[l] * sd;
                s[l] = s[l] * cd + c[l] * sd;
                c[l] = c1;
                ov[l] = v;
                ow[l] = w;
                score[l] += av * (v - mv) + aw * (w - mw);
                backward[l] += max32(-v, 0.0);
            }
            let sl = self.slot[t];
            if sl != NO_SLOT {
                let row = sl * m..(sl + 1) * m;
                out.x[row.clone()].copy_from_slice(x);
                out.y[row].copy_from_slice(y);
            }
            if self.use_goal {
                for l in 0..m {
                    let (ex, ey) = (x[l] - gx, y[l] - gy);
                    goal_sum[l] += sqrt_f32(ex * ex + ey * ey);
                }
            }
            if self.use_goal_angle {
                for l in 0..m {
                    th[l] += (ow[l] * dt) as f64;
                    // The angle difference in [−π, π].
                    angle_sum[l] += remainder(th[l] - goal_heading, 2.0 * PI).abs();
                }
            }
            if until_check == 0 {
                until_check = pr.cost_point_step;
                if skip > 0 {
                    // Early out: every alive sample of the block is provably clear.
                    skip -= 1;
                } else {
                    #[cfg(test)]
                    tests::LOOKUPS.fetch_add(1, core::sync::atomic::Ordering::Relaxed);
                    // The grid coordinates (vectorised), the cells' nodes (gathered),
                    // the interpolation and the critic (vectorised).
                    for l in 0..m {
                        gxs[l] = x[l] * inv_h + ox;
                        gys[l] = y[l] * inv_h + oy;
                    }
                    self.field.gather(gxs, gys, &mut nodes);
                    // Branch-free (selects of constants and products with the 0/1
                    // flag), so that the loop vectorises.
                    for l in 0..m {
                        let (d, cost) = nodes.lerp(l);
                        let keep = if d <= r_in { 0.0 } else { 1.0 };
                        let a = alive[l] * keep;
                        alive[l] = a;
                        repulsive[l] += a * cost;
                        // How many of the next points of the cost critic are
                        // provably clear for this sample (10³⁰ if it is out).
                        let clear_for = (min32(nodes.min_distance(l), 1e30) - clear) * inv_reach;
                        ahead[l] = a * clear_for + (1.0 - a) * 1e30;
                    }
                    if self.early_out {
                        let a = min_lanes(ahead);
                        skip = if a > 0.0 { a as u32 } else { 0 };
                    }
                }
            }
            until_check -= 1;
        }
        debug_assert_eq!(s_n * m, out.x.len());
        let dt = pr.model_dt;
        let inv_n = 1.0 / n as f64;
        let n_cost = (n - 1) / pr.cost_point_step + 1;
        let cost_scale = pr.cost_weight / n_cost as f64;
        for l in 0..m {
            let mut sc = score[l] as f64;
            sc += pr.constraint_weight * constraint[l] as f64 * dt;
            if self.use_forward {
                sc += pr.prefer_forward_weight * backward[l] as f64 * dt;
            }
            if self.use_goal {
                sc += pr.goal_weight * goal_sum[l] as f64 * inv_n;
            }
            if self.use_goal_angle {
                sc += pr.goal_angle_weight * angle_sum[l] * inv_n;
            }
            sc += if alive[l] == 0.0 {
                pr.collision_cost * cost_scale
            } else {
                inflation * repulsive[l] as f64 * cost_scale
            };
            out.cost[l] = sc;
        }
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use core::sync::atomic::{AtomicUsize, Ordering};

    /// Block lookups of the cost critic (the early out's test counts them).
    pub(super) static LOOKUPS: AtomicUsize = AtomicUsize::new(0);

    /// Two circles, a straight path along `y = 0` from the origin to `(10, 0)`.
    fn scene(params: MppiParams) -> Mppi {
        let obs: Vec<Obstacle> = [(4.0, 0.9), (7.0, -1.2)]
            .iter()
            .map(|&(x, y)| Obstacle::Circle {
                center: Vector2::new(x, y),
                radius: 0.4,
                chi: 0.0,
            })
            .collect();
        let goal = Vector2::new(10.0, 0.0);
        let path: Vec<Vector2<f64>> = (0..=200)
            .map(|i| Vector2::new(i as f64 * 0.05, 0.0))
            .collect();
        let mut c = Mppi::new(
            params,
            DiffDriveParams::default(),
            &obs,
            goal,
            &[Vector2::zeros()],
        );
        c.set_path(&path);
        c
    }

    /// The `f32` rollouts against an `f64` reference of the same samples (the same
    /// deviates, `libm`'s `cos`/`sin` of the accumulated heading, the `f64` grid
    /// interpolation): positions within 2·10⁻⁵ m, every sample's cost within 10⁻⁵
    /// relative (path critics off: their weights 0), the same collisions. The
    /// message gives the measured worst errors (`docs/mppi.md`).
    #[test]
    fn f32_rollouts_match_an_f64_reference() {
        let params = MppiParams {
            batch_size: 300,
            path_follow_weight: 0.0,
            path_align_weight: 0.0,
            ..MppiParams::default()
        };
        let pr = params;
        let mut c = scene(params);
        c.mean_v.fill(0.6);
        for (t, w) in c.mean_w.iter_mut().enumerate() {
            *w = 0.3 * sin(t as f64 * 0.2);
        }
        let (mean_v, mean_w) = (c.mean_v.clone(), c.mean_w.clone());
        let pose = (2.2, 0.05, 0.05);
        let (v0, w0) = (0.5, 0.1);
        c.optimise(pose, v0, w0);
        // The same deviates, block by block and step by step.
        let (k_n, n, s_n) = (pr.batch_size, pr.time_steps, c.batch.slots);
        let mut rng = NormalBatch::new(pr.seed);
        let mut z = vec![0.0f32; 2 * BLOCK];
        let (mut worst_pos, mut worst_cost) = (0.0f64, 0.0f64);
        let mut free = 0;
        let left = c.path_left();
        let n_cost = (n - 1) / pr.cost_point_step + 1;
        for k0 in (0..k_n).step_by(BLOCK) {
            let m = BLOCK.min(k_n - k0);
            let mut zs = vec![[0.0f64; 2]; m * n];
            for t in 0..n {
                rng.fill(&mut z[..2 * m]);
                for l in 0..m {
                    zs[l * n + t] = [z[l] as f64, z[m + l] as f64];
                }
            }
            for l in 0..m {
                let (mut x, mut y, mut th) = pose;
                let (mut vp, mut wp) = (v0, w0);
                let (dv, dw) = (pr.ax_max * pr.model_dt, pr.az_max * pr.model_dt);
                let (gv, gw) = (
                    pr.gamma / (pr.vx_std * pr.vx_std),
                    pr.gamma / (pr.wz_std * pr.wz_std),
                );
                let (mut score, mut con, mut back, mut rep, mut hit) = (0.0, 0.0, 0.0, 0.0, false);
                for t in 0..n {
                    let (mv, mw) = (mean_v[t], mean_w[t]);
                    let uv = mv + pr.vx_std * zs[l * n + t][0];
                    let uw = mw + pr.wz_std * zs[l * n + t][1];
                    con += (uv - pr.vx_max).max(0.0) + (pr.vx_min - uv).max(0.0);
                    let v = uv.clamp(pr.vx_min, pr.vx_max).clamp(vp - dv, vp + dv);
                    let w = uw.clamp(-pr.wz_max, pr.wz_max).clamp(wp - dw, wp + dw);
                    vp = v;
                    wp = w;
                    x += v * cos(th) * pr.model_dt;
                    y += v * sin(th) * pr.model_dt;
                    th += w * pr.model_dt;
                    score += gv * mv * (v - mv) + gw * mw * (w - mw);
                    back += (-v).max(0.0);
                    let sl = c.batch.slot[t];
                    if sl != NO_SLOT {
                        let i = k0 * s_n + sl * m + l;
                        let ex = (pose.0 + c.batch.x[i] as f64 - x).abs();
                        let ey = (pose.1 + c.batch.y[i] as f64 - y).abs();
                        worst_pos = worst_pos.max(ex).max(ey);
                    }
                    if t % pr.cost_point_step == 0 && !hit {
                        let (d, cost) = c.field.at2(x, y);
                        if d <= pr.inscribed_radius {
                            hit = true;
                        } else {
                            rep += cost;
                        }
                    }
                }
                let mut sc = score + pr.constraint_weight * con * pr.model_dt;
                if left >= pr.prefer_forward_threshold {
                    sc += pr.prefer_forward_weight * back * pr.model_dt;
                }
                let scale = pr.cost_weight / n_cost as f64;
                sc += if hit {
                    pr.collision_cost * scale
                } else {
                    rep * scale
                };
                let got = c.batch.cost[k0 + l];
                assert_eq!(
                    got > 0.5 * pr.collision_cost * scale,
                    hit,
                    "sample {}",
                    k0 + l
                );
                if !hit {
                    worst_cost = worst_cost.max((got - sc).abs() / sc.abs().max(1.0));
                    free += 1;
                }
            }
        }
        eprintln!(
            "f32 rollouts against f64: positions {worst_pos:.2e} m, costs of the {free} \
             samples clear of the obstacles {worst_cost:.2e} relative"
        );
        assert!(free > k_n / 4, "{free}");
        assert!(worst_pos < 2e-5, "{worst_pos}");
        assert!(worst_cost < 1e-5, "{worst_cost}");
    }

    /// The arc-length index gives the path point of the original walk: the last
    /// point with `arc[i] < a` (or the first), then the nearer of it and the next.
    #[test]
    fn arc_index_matches_the_walk() {
        let mut x = 0.377_f64;
        let mut next = || {
            x = (x * 997.0 + 0.31).fract();
            x
        };
        for len in [1usize, 2, 3, 17, 80] {
            let mut arc = vec![0.0f32; len];
            for i in 1..len {
                // Uneven steps, some of them 0 (repeated points).
                let r = next();
                arc[i] = arc[i - 1] + if r < 0.1 { 0.0 } else { (0.1 * r) as f32 };
            }
            let mut mid = vec![0.0f32; len];
            let mut bins = vec![0u32; 2 * len];
            let inv = arc_bins(&arc, &mut mid, &mut bins);
            for _ in 0..2000 {
                let a = ((next() * 1.2 - 0.1) * arc[len - 1].max(0.1) as f64) as f32;
                let mut i = 0;
                while i + 1 < len && arc[i + 1] < a {
                    i += 1;
                }
                let want = if i + 1 < len && arc[i + 1] - a < a - arc[i] {
                    i + 1
                } else {
                    i
                };
                let got = arc_point(a, &mid, &bins, inv);
                // Equal, but for a within rounding of a midpoint.
                let tie = i + 1 < len && (a - mid[i]).abs() <= 1e-6;
                assert!(got == want || tie, "len {len}, a {a}: {got} vs {want}");
            }
        }
    }

    /// The early out of the cost critic skips lookups and changes no cost: along a
    /// closed loop, every sample's cost is the same to the bit with and without it.
    #[test]
    fn early_out_skips_lookups_and_changes_nothing() {
        let params = MppiParams {
            batch_size: 256,
            ..MppiParams::default()
        };
        let mut on = scene(params);
        let mut off = scene(params);
        off.early_out = false;
        let (mut looked_on, mut looked_off) = (0, 0);
        let mut pose = (1.0, 0.0, 0.0);
        let mut rates = (0.8, 0.0);
        on.mean_v.fill(0.8);
        off.mean_v.fill(0.8);
        for _ in 0..90 {
            let before = LOOKUPS.load(Ordering::Relaxed);
            on.optimise(pose, rates.0, rates.1);
            let mid = LOOKUPS.load(Ordering::Relaxed);
            off.optimise(pose, rates.0, rates.1);
            looked_on += mid - before;
            looked_off += LOOKUPS.load(Ordering::Relaxed) - mid;
            for (a, b) in on.batch.cost.iter().zip(&off.batch.cost) {
                assert_eq!(a.to_bits(), b.to_bits());
            }
            // Follow the command for one period (kinematics).
            rates = (on.mean_v[0], on.mean_w[0]);
            let dt = params.period;
            pose.0 += rates.0 * cos(pose.2) * dt;
            pose.1 += rates.0 * sin(pose.2) * dt;
            pose.2 += rates.1 * dt;
            on.shift(dt);
            off.shift(dt);
            let p = Vector2::new(pose.0, pose.1);
            on.advance(&p);
            off.advance(&p);
        }
        eprintln!("early out: {looked_on} of {looked_off} block lookups, moved to {pose:?}");
        assert!(pose.0 > 1.2, "moved {pose:?}");
        assert!(
            (looked_on as f64) < 0.8 * looked_off as f64,
            "{looked_on} of {looked_off} block lookups"
        );
    }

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
