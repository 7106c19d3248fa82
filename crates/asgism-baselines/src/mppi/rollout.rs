//! Steps 2–3 of the law but the path critics (see the module documentation of
//! [`super`]): the sample buffers ([`Batch`]); the samples of a block of [`BLOCK`]
//! drawn, made feasible, rolled out on the unicycle model and scored, in `f32`, by the
//! critics that need no path ([`Rollout::roll`]); the small-angle series.

use super::field::{self, max_f as max32, min_f as min32, DistanceField};
use super::rng::NormalBatch;
use super::MppiParams;
use core::f64::consts::PI;
use libm::{cos, remainder, sin};

/// Samples rolled out together in [`Mppi::optimise`](super::Mppi::optimise): a block's state lives in `f32`
/// arrays of this length, which the compiler vectorises.
pub(super) const BLOCK: usize = 64;
const _: () = assert!(BLOCK <= field::GATHER);

/// No slot (a step whose positions are not kept).
pub(super) const NO_SLOT: usize = usize::MAX;

/// The sample buffers, struct of arrays in blocks of [`BLOCK`] samples: the block of
/// `m` samples from `k0` holds step `t` of its sample `k0 + b` at `k0 N + t m + b`
/// (positions: `k0 S + slot m + b`, `S` kept steps).
#[derive(Clone, Debug)]
pub(super) struct Batch {
    /// Feasible speeds and yaw rates.
    pub(super) v: Vec<f32>,
    pub(super) w: Vec<f32>,
    /// Rolled-out positions relative to the pose, at the kept steps.
    pub(super) x: Vec<f32>,
    pub(super) y: Vec<f32>,
    /// The slot of each step's positions, or [`NO_SLOT`]: the first, every
    /// `path_align_point_step`-th and the last step (the path critics' points).
    pub(super) slot: Vec<usize>,
    /// Number of slots `S`.
    pub(super) slots: usize,
    /// Standard normal deviates of one step of a block (`2 BLOCK`).
    pub(super) noise: Vec<f32>,
    /// The mean sequence in `f32`.
    pub(super) mean_v: Vec<f32>,
    pub(super) mean_w: Vec<f32>,
    /// The path's points relative to the pose (the path critics' window).
    pub(super) path_x: Vec<f32>,
    pub(super) path_y: Vec<f32>,
    /// Arc length from the vehicle's path point (the path-align window).
    pub(super) arc: Vec<f32>,
    /// The path-align critic's midpoints of the arc length and its bins.
    pub(super) mid: Vec<f32>,
    pub(super) bins: Vec<u32>,
    /// Costs and weights.
    pub(super) cost: Vec<f64>,
    pub(super) weight: Vec<f64>,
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
pub(super) fn cos_sin_small(d: f64) -> (f64, f64) {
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
pub(super) fn sqrt_f32(x: f32) -> f32 {
    x.sqrt()
}

/// What a re-plan's rollouts share (steps 2–3 of the law, the critics but the path's);
/// positions relative to the pose, in `f32`.
pub(super) struct Rollout<'a> {
    pub(super) pr: MppiParams,
    /// `(cos θ, sin θ)` of the pose.
    pub(super) cs0: (f32, f32),
    /// The pose's heading `θ` (rad).
    pub(super) th0: f64,
    /// The initial `(v, ω)` (`initial_rates`).
    pub(super) rates0: (f32, f32),
    pub(super) use_goal: bool,
    pub(super) use_goal_angle: bool,
    pub(super) use_forward: bool,
    pub(super) use_inflation: bool,
    /// The goal relative to the pose.
    pub(super) goal: (f32, f32),
    /// The pose's grid coordinates.
    pub(super) grid0: (f32, f32),
    pub(super) mean_v: &'a [f32],
    pub(super) mean_w: &'a [f32],
    pub(super) slot: &'a [usize],
    pub(super) field: &'a DistanceField,
    /// Skip the cost critic's lookups that are provably clear (the result is the same).
    pub(super) early_out: bool,
}

/// The buffers of a block of `m` consecutive samples (see [`Batch`]).
pub(super) struct Block<'b> {
    /// One step's deviates: `m` for `v`, then `m` for `ω`.
    pub(super) noise: &'b mut [f32],
    pub(super) v: &'b mut [f32],
    pub(super) w: &'b mut [f32],
    pub(super) x: &'b mut [f32],
    pub(super) y: &'b mut [f32],
    pub(super) cost: &'b mut [f64],
}

impl Rollout<'_> {
    /// Rolls out and scores a block of `m ≤ BLOCK` samples, step by step: at each step
    /// the deviates of the block are drawn (`m` for `v`, then `m` for `ω`), then every
    /// sample advances by one step in a loop the compiler vectorises. `SMALL`: every
    /// `|ω Δ| ≤ 0.1`, the rotation by the series `cos δ ≈ 1 − δ²/2 + δ⁴/24`,
    /// `sin δ ≈ δ (1 − δ²/6 + δ⁴/120)` (remainders below `1.4·10⁻⁹`, under `f32`'s
    /// resolution); otherwise [`cos_sin_small`] in `f64`.
    #[inline(never)]
    pub(super) fn roll<const SMALL: bool>(&self, rng: &mut NormalBatch, out: Block<'_>) {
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
                    super::tests::LOOKUPS.fetch_add(1, core::sync::atomic::Ordering::Relaxed);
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
