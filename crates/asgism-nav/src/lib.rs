//! # asgism-nav
//!
//! Planning over an asgism scene, for the `asg-ism-safe` controller
//! ([`asgism_core::control::asg_ism_safe`]) and for campaigns that must know whether a
//! path exists at all:
//!
//! * [`grid`] — a regular grid over the scene and the exact clearance of its nodes
//!   (from [`Obstacle::signed_distance`]);
//! * [`field`] — the geodesic distance `T` to the goal by fast marching, with a smooth
//!   clearance cost above the keep-out (body radius + margin), a high cost in the
//!   keep-out band and a higher one in every grid cell an obstacle touches
//!   ([`PlanParams`]);
//! * [`reach`] — a flood-fill path-existence check for a disc, independent of the field;
//! * [`Plan`] — the field and the connectivity, built once, shared cheaply (`Arc`),
//!   evaluated by bilinear interpolation as a [`NavField`];
//! * [`SafeController`] — the boxed controller that owns a plan and the obstacles and
//!   runs [`AsgIsmSafe`] (reports [`ControlError::NoPath`] when the start is not
//!   connected to the goal).
//!
//! Deterministic and single-threaded. Units are SI. A process may keep recent plans
//! for reuse ([`set_plan_cache`], off by default; `asgism serve` and `asgism sweep` turn
//! it on).

// `!(x > 0.0)` is deliberate: it rejects NaN, which `x <= 0.0` would let through.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod field;
pub mod grid;
pub mod reach;

use asgism_core::control::asg_ism_safe::{AsgIsmSafe, AsgIsmSafeParams, NavField};
use asgism_core::{ControlError, Controller, Diagnostics, DiffDriveParams, Obstacle, State};
use grid::{clearance, GridSpec};
use nalgebra::Vector2;
use reach::{Connectivity, Reach};
use std::sync::{Arc, Mutex};

/// How the plan is built (SI units).
///
/// The slowness `S` of the eikonal equation at a node of exact clearance `c` (grid
/// spacing `h`, keep-out `k = connect_radius`, decay `L = clearance_decay`):
///
/// * `obstacle_slowness` where `c < h/√2`: inside an obstacle, and at every node whose
///   grid cell (the square of side `h` around it) an obstacle touches — a conservative
///   rasterisation, so that an obstacle of any thickness, even one lying between two
///   rows of nodes, is a barrier of marked nodes that the 4-neighbour front cannot
///   cross cheaply;
/// * `band_slowness` where `h/√2 ≤ c < k − band_ramp`: the keep-out band, where the
///   body disc plus margin would touch (the field is defined there and points out of
///   it); in `k − band_ramp ≤ c < k` the slowness rises geometrically from
///   `1 + clearance_cost` at `c = k` to `band_slowness`: the axle enters the band
///   only by the tracking error, and there the normalised gradient must not turn by
///   up to 90° within one cell (a jump of the slowness from 3 to 1000 does; in a door
///   0.65 m wide, one grid step wider than the disc, the jumping direction made the
///   tracking error large enough for the body to touch the jamb);
/// * `1 + clearance_cost · (e^{−(c−k)/L} − e^{−3}) / (1 − e^{−3})` where
///   `k ≤ c < k + 3L`, and 1 beyond: a smooth preference for clearance in the style
///   of Nav2's exponential inflation (costmap_2d's inflation layer), which never closes
///   a passage the disc fits through (the cost is finite and at most
///   `1 + clearance_cost` down to the keep-out itself);
/// * plus, where `narrow_cost > 0`, `narrow_cost · (e^{−(c−k)/(h/2)} − e^{−6}) /
///   (1 − e^{−6})` for `k ≤ c < k + 3h`, and the band's ramp then starts from
///   `1 + clearance_cost + narrow_cost` at `c = k`: a steep, still finite and
///   continuous, price on the strip within about one grid step of the keep-out. It
///   makes the plan prefer a wider way to a passage narrower than `2k + h` (open for
///   the disc, but narrower than the width for which the loop's deadlock-freedom is
///   argued), and it lifts the ramp inside the band, so that a gap a little narrower
///   than the disc, whose centre lies only a little inside the band, is no longer
///   cheap to cross (with the ramp from `1 + clearance_cost`, a gap 0.02 m narrower
///   than `2k` cost under 4 per metre: the plan led into it, and the barrier held the
///   vehicle there; the dense clutter of `crates/asgism-sim/tests/safe_clutter.rs`).
///
/// A free path of length `ℓ` costs at most `(1 + clearance_cost + narrow_cost) ℓ`
/// (`(1 + clearance_cost) ℓ` where its clearance is `≥ k + 3h`); crossing the band
/// costs up to `band_slowness` per metre, an obstacle `obstacle_slowness` per metre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanParams {
    /// Grid spacing (m), `> 0`. Default 0.05. Above `max_nodes` it is coarsened, with a
    /// warning on stderr.
    pub resolution: f64,
    /// Free border around the scene (m), `≥ 0`. Default 3.
    pub padding: f64,
    /// Keep-out `k` (m): the radius of the disc whose path existence decides
    /// [`ControlError::NoPath`], and the inner edge of the free space of `T`: body
    /// radius + barrier margin. Default 0.3.
    pub connect_radius: f64,
    /// Decay length `L` of the clearance cost (m), `≥ 0` (0: no clearance cost, the
    /// shortest path at the keep-out). Default 0.2 (the law's plan margin).
    pub clearance_decay: f64,
    /// Extra slowness of the clearance cost at the keep-out, `≥ 0`. Default 2.
    pub clearance_cost: f64,
    /// Slowness (cost per metre) in the keep-out band. Default 1000.
    pub band_slowness: f64,
    /// Width of the ramp of the slowness inside the keep-out (m), `≥ 0`. Default 0;
    /// the law's plan uses `min(|ℓ|, r + m)` (0.25 m by default).
    pub band_ramp: f64,
    /// Slowness inside the obstacles and in the grid cells they touch. Default 10⁶.
    pub obstacle_slowness: f64,
    /// Extra slowness `≥ 0` at the keep-out of the narrow-passage price, which decays
    /// over half a grid step (see the type's documentation). Default 0 (none); the
    /// law's plan uses 100.
    pub narrow_cost: f64,
    /// Radius around the requested goal within which the plan may move its goal (m),
    /// `≥ 0`: a goal whose clearance is below the keep-out is replaced by the nearest
    /// node of clearance `≥ k + h/2` within this radius ("as near as the barrier
    /// allows"); 0 keeps the goal. Default 0.
    pub goal_slack: f64,
    /// Largest number of grid nodes (the spacing grows beyond it). Default 4,000,000.
    pub max_nodes: usize,
}

impl Default for PlanParams {
    fn default() -> Self {
        PlanParams {
            resolution: 0.05,
            padding: 3.0,
            connect_radius: 0.3,
            clearance_decay: 0.2,
            clearance_cost: 2.0,
            band_slowness: 1000.0,
            band_ramp: 0.0,
            obstacle_slowness: 1e6,
            narrow_cost: 0.0,
            goal_slack: 0.0,
            max_nodes: 4_000_000,
        }
    }
}

impl PlanParams {
    /// The plan for a law: keep-out `r + m`, clearance decay `plan_margin`, band ramp
    /// `|ℓ|`, narrow-passage price [`NARROW_COST`].
    pub fn for_law(law: &AsgIsmSafeParams, plan_margin: f64) -> Self {
        PlanParams {
            connect_radius: law.keep_out(),
            clearance_decay: plan_margin,
            band_ramp: law.lookahead.abs().min(law.keep_out()),
            narrow_cost: NARROW_COST,
            ..PlanParams::default()
        }
    }

    /// The slowness at a node of clearance `c` on a grid of spacing `h` (see the
    /// type's documentation).
    pub fn slowness(&self, c: f64, h: f64) -> f64 {
        let k = self.connect_radius;
        if c < h * std::f64::consts::FRAC_1_SQRT_2 {
            self.obstacle_slowness
        } else if c < k - self.band_ramp {
            self.band_slowness
        } else if c < k {
            let edge = 1.0 + self.clearance_cost + self.narrow_cost;
            edge * (self.band_slowness / edge)
                .max(1.0)
                .powf((k - c) / self.band_ramp)
        } else {
            let mut s = 1.0;
            if self.clearance_decay > 0.0 && c < k + 3.0 * self.clearance_decay {
                let floor = (-3.0f64).exp();
                let x = ((-(c - k) / self.clearance_decay).exp() - floor) / (1.0 - floor);
                s += self.clearance_cost * x;
            }
            if self.narrow_cost > 0.0 && c < k + 3.0 * h {
                let floor = (-6.0f64).exp();
                let x = ((-(c - k) / (0.5 * h)).exp() - floor) / (1.0 - floor);
                s += self.narrow_cost * x;
            }
            s
        }
    }
}

/// The narrow-passage price of the law's plan ([`PlanParams::for_law`],
/// [`PlanParams::narrow_cost`]): 100, so that crossing a passage narrower than
/// `2k + h` costs about as much as a detour of 10–20 m.
pub const NARROW_COST: f64 = 100.0;

/// The plans a process keeps for reuse, most recently used last.
struct PlanCache {
    max_nodes: usize,
    entries: Vec<(String, Arc<PlanData>)>,
}

impl PlanCache {
    /// Drops the least recently used plans until `extra` more nodes fit.
    fn make_room(&mut self, extra: usize) {
        let mut total: usize = self.entries.iter().map(|(_, d)| d.spec.len()).sum();
        while !self.entries.is_empty() && total + extra > self.max_nodes {
            total -= self.entries.remove(0).1.spec.len();
        }
    }
}

static PLAN_CACHE: Mutex<PlanCache> = Mutex::new(PlanCache {
    max_nodes: 0,
    entries: Vec::new(),
});

/// Keeps the plans most recently built in this process for reuse, as many as fit in
/// `max_nodes` grid nodes in all (about 36 bytes each; 0, the default: none, and the
/// kept ones are dropped; a plan larger than that is not kept). [`Plan::new`] then
/// returns a kept plan when
/// asked for the same obstacles, goal, grid ([`GridSpec`], which the `include` points
/// only widen) and [`PlanParams`], compared exactly (by their `Debug` text, which
/// writes every `f64` so that it reads back to the same bits). A plan depends on nothing
/// else and is built deterministically, so the kept plan is the one the call would
/// build, bit for bit; only [`Plan::build_seconds`] differs (the lookup's time).
pub fn set_plan_cache(max_nodes: usize) {
    let mut c = PLAN_CACHE.lock().unwrap_or_else(|e| e.into_inner());
    c.max_nodes = max_nodes;
    c.make_room(0);
}

#[derive(Debug)]
struct PlanData {
    spec: GridSpec,
    /// `(T, ∂T/∂x, ∂T/∂y)` per node.
    nodes: Vec<[f64; 3]>,
    /// The goal the field leads to (the requested one, or moved within `goal_slack`).
    goal: Vector2<f64>,
    /// The goal asked for.
    requested_goal: Vector2<f64>,
    /// The obstacles (for the exact joins of [`Plan::reach`]).
    obstacles: Vec<Obstacle>,
    connectivity: Connectivity,
    params: PlanParams,
}

/// A navigation plan towards one goal: the distance field and the connectivity of the
/// free space. Cloning shares it.
#[derive(Clone, Debug)]
pub struct Plan(Arc<PlanData>, f64);

impl Plan {
    /// Plans towards `goal` among `obstacles`; the grid covers the obstacles, the goal
    /// and the points `include` (e.g. the start, or the region random starts are drawn
    /// from) with `params.padding` around them.
    pub fn new(
        obstacles: &[Obstacle],
        goal: &Vector2<f64>,
        include: &[Vector2<f64>],
        params: &PlanParams,
    ) -> Self {
        let started = std::time::Instant::now();
        let mut pts = include.to_vec();
        pts.push(*goal);
        let spec = GridSpec::covering(
            obstacles,
            &pts,
            params.padding,
            params.resolution,
            params.max_nodes,
        );
        let key = {
            let c = PLAN_CACHE.lock().unwrap_or_else(|e| e.into_inner());
            if c.max_nodes == 0 {
                None
            } else {
                Some(format!("{obstacles:?} {goal:?} {spec:?} {params:?}"))
            }
        };
        if let Some(key) = &key {
            let mut c = PLAN_CACHE.lock().unwrap_or_else(|e| e.into_inner());
            if let Some(i) = c.entries.iter().position(|(k, _)| k == key) {
                let hit = c.entries.remove(i);
                let data = hit.1.clone();
                c.entries.push(hit);
                return Plan(data, started.elapsed().as_secs_f64());
            }
        }
        let data = Arc::new(Self::build(obstacles, goal, spec, params));
        if let Some(key) = key {
            let mut c = PLAN_CACHE.lock().unwrap_or_else(|e| e.into_inner());
            let n = data.spec.len();
            if n <= c.max_nodes && !c.entries.iter().any(|(k, _)| *k == key) {
                c.make_room(n);
                c.entries.push((key, data.clone()));
            }
        }
        Plan(data, started.elapsed().as_secs_f64())
    }

    fn build(
        obstacles: &[Obstacle],
        goal: &Vector2<f64>,
        spec: GridSpec,
        params: &PlanParams,
    ) -> PlanData {
        if spec.h > params.resolution * (1.0 + 1e-9) {
            eprintln!(
                "warning: asgism-nav: the plan's grid at {} m would exceed {} nodes; its spacing is coarsened to {:.4} m, so passages narrower than {:.3} m may be reported as no path",
                params.resolution,
                params.max_nodes,
                spec.h,
                2.0 * params.connect_radius + spec.h
            );
        }
        let k = params.connect_radius;
        let cap = (k + 3.0 * params.clearance_decay).max(k + 4.0 * spec.h) + spec.h;
        let clear = clearance(obstacles, &spec, cap);
        let slow: Vec<f64> = clear.iter().map(|&c| params.slowness(c, spec.h)).collect();
        let connectivity = Connectivity::with_exact_edges(spec, clear, k, obstacles);
        let requested_goal = *goal;
        let goal = Self::settle_goal(obstacles, goal, &spec, &connectivity, params);
        let t = field::fast_march(&spec, &slow, &goal);
        drop(slow);
        let nodes = (0..t.len())
            .map(|k| {
                let g = field::gradient_at(&spec, &t, k);
                [t[k], g[0], g[1]]
            })
            .collect();
        PlanData {
            spec,
            nodes,
            goal,
            requested_goal,
            obstacles: obstacles.to_vec(),
            connectivity,
            params: *params,
        }
    }

    /// The goal the plan leads to: `goal` itself when its clearance is at least the
    /// keep-out or `goal_slack` is 0, else the nearest node within `goal_slack` whose
    /// clearance is `≥ k + h/2` (if there is none, `goal`: the reach check then says
    /// `goal_blocked`).
    fn settle_goal(
        obstacles: &[Obstacle],
        goal: &Vector2<f64>,
        spec: &GridSpec,
        conn: &Connectivity,
        params: &PlanParams,
    ) -> Vector2<f64> {
        let k = params.connect_radius;
        let c = obstacles
            .iter()
            .map(|o| o.signed_distance(goal))
            .fold(f64::INFINITY, f64::min);
        if c >= k || !(params.goal_slack > 0.0) {
            return *goal;
        }
        let n = (params.goal_slack / spec.h).ceil() as isize + 1;
        let (ci, cj, _, _) = spec.cell(goal);
        let mut best: Option<(f64, Vector2<f64>)> = None;
        for dj in -n..=n + 1 {
            for di in -n..=n + 1 {
                let (i, j) = (ci as isize + di, cj as isize + dj);
                if i < 0 || j < 0 || i as usize >= spec.nx || j as usize >= spec.ny {
                    continue;
                }
                let (i, j) = (i as usize, j as usize);
                let x = spec.node(i, j);
                let d = (x - goal).norm();
                if d > params.goal_slack || conn.clearance(j * spec.nx + i) < k + 0.5 * spec.h {
                    continue;
                }
                if best.is_none_or(|(b, _)| d < b) {
                    best = Some((d, x));
                }
            }
        }
        best.map_or(*goal, |(_, x)| x)
    }

    /// Whether `self` and `other` are the same kept plan (not a copy).
    pub fn shares(&self, other: &Plan) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }

    /// Every node's `(T, ∂T/∂x, ∂T/∂y)` and the connectivity labels, for comparing two
    /// plans exactly.
    pub fn fingerprint(&self) -> (Vec<[u64; 3]>, Vec<u32>) {
        let nodes = self
            .0
            .nodes
            .iter()
            .map(|n| [n[0].to_bits(), n[1].to_bits(), n[2].to_bits()])
            .collect();
        (nodes, self.0.connectivity.labels().to_vec())
    }

    /// The grid.
    pub fn spec(&self) -> &GridSpec {
        &self.0.spec
    }

    /// The goal the field leads to (m): the requested goal, or, when that is closer
    /// to an obstacle than the keep-out, the nearest node within
    /// [`PlanParams::goal_slack`] that is not.
    pub fn goal(&self) -> Vector2<f64> {
        self.0.goal
    }

    /// The goal asked for (m).
    pub fn requested_goal(&self) -> Vector2<f64> {
        self.0.requested_goal
    }

    /// The parameters it was built with.
    pub fn params(&self) -> &PlanParams {
        &self.0.params
    }

    /// Wall-clock time [`Plan::new`] took for this plan (s; a kept plan's lookup when it
    /// was reused); not deterministic.
    pub fn build_seconds(&self) -> f64 {
        self.1
    }

    /// Whether the disc of radius `connect_radius` can move from `start` to the goal
    /// ([`Plan::goal`]); the two points are joined to the grid by the exact segment
    /// test ([`reach::Connectivity::reach_among`]), so a start whose disc just clears
    /// the obstacles is joined.
    pub fn reach(&self, start: &Vector2<f64>) -> Reach {
        self.0
            .connectivity
            .reach_among(start, &self.0.goal, &self.0.obstacles)
    }

    /// `T` at a node.
    pub fn node_value(&self, i: usize, j: usize) -> f64 {
        self.0.nodes[j * self.0.spec.nx + i][0]
    }

    /// A path from `from` to the goal by descent of `T` with step `step` (m): the
    /// polyline of the points visited, ending at the goal, or after `max_points`
    /// points (a plan-track baseline can follow it).
    ///
    /// Each point lowers `T` strictly, so the path cannot loop: a step of length `step`
    /// along `−∇T` is taken when it lowers the interpolated `T` by at least `step/2`
    /// (`|∇T| = S ≥ 1` wherever the field is smooth); otherwise (the interpolated
    /// upwind gradient is not a gradient field, and near a gap between marked nodes it
    /// can circulate: a path 122 m long that orbited a 0.6 m gap for 110 m was found in
    /// a cluttered room, `crates/asgism-sim/tests/safe_clutter.rs`) the path moves to the
    /// grid node of least `T` among the corners of the current point's cell and, at a
    /// node, its four neighbours, if that is lower. Fast marching gives every node but
    /// those of the goal's cell a 4-neighbour of smaller `T`, so the node steps reach
    /// the goal's cell, from which the goal is joined.
    pub fn extract_path(
        &self,
        from: &Vector2<f64>,
        step: f64,
        max_points: usize,
    ) -> Vec<Vector2<f64>> {
        let d = &*self.0;
        let s = &d.spec;
        let mut out = vec![*from];
        let mut p = *from;
        let mut t = self.eval(&p).0;
        while out.len() < max_points {
            if (p - d.goal).norm() <= step {
                out.push(d.goal);
                break;
            }
            let (_, g) = self.eval(&p);
            let n = g.norm();
            if n > 0.0 {
                let q = p - g * (step / n);
                let tq = self.eval(&q).0;
                if tq <= t - 0.5 * step {
                    p = q;
                    t = tq;
                    out.push(p);
                    continue;
                }
            }
            match self.lower_node(&p, t) {
                Some(k) => {
                    p = s.node_at(k);
                    t = d.nodes[k][0];
                    out.push(p);
                }
                None => {
                    if (p - d.goal).norm() <= step + s.h * core::f64::consts::SQRT_2 {
                        out.push(d.goal);
                    }
                    break;
                }
            }
        }
        out
    }

    /// The grid node of least `T` below `t` among the corners of the cell of `p` and,
    /// when `p` is a node, its four neighbours ([`Plan::extract_path`]).
    fn lower_node(&self, p: &Vector2<f64>, t: f64) -> Option<usize> {
        let d = &*self.0;
        let s = &d.spec;
        let (i, j, fx, fy) = s.cell(p);
        let k = j * s.nx + i;
        let mut cand = [k, k + 1, k + s.nx, k + s.nx + 1, 0, 0, 0, 0];
        let mut len = 4;
        let at = |f: f64| f.abs() < 1e-9 || (1.0 - f).abs() < 1e-9;
        if at(fx) && at(fy) && (s.clamp(p) - p).norm() < 1e-9 {
            let kn = k + usize::from(fx > 0.5) + s.nx * usize::from(fy > 0.5);
            for nb in s.neighbours(kn) {
                if nb != usize::MAX {
                    cand[len] = nb;
                    len += 1;
                }
            }
        }
        cand[..len]
            .iter()
            .copied()
            .filter(|&c| d.nodes[c][0] < t)
            .min_by(|&a, &b| d.nodes[a][0].total_cmp(&d.nodes[b][0]))
    }
}

impl NavField for Plan {
    /// Bilinear interpolation of `T` and of the node gradients inside the grid; outside
    /// it, `T` grows with the distance to the grid and `∇T` points away from it.
    #[inline]
    fn eval(&self, p: &Vector2<f64>) -> (f64, Vector2<f64>) {
        let d = &*self.0;
        let s = &d.spec;
        let q = s.clamp(p);
        let out = p - q;
        let (i, j, fx, fy) = s.cell(&q);
        let k = j * s.nx + i;
        let n = &d.nodes;
        let (a, b, c, e) = (n[k], n[k + 1], n[k + s.nx], n[k + s.nx + 1]);
        let w00 = (1.0 - fx) * (1.0 - fy);
        let w10 = fx * (1.0 - fy);
        let w01 = (1.0 - fx) * fy;
        let w11 = fx * fy;
        let mix = |m: usize| w00 * a[m] + w10 * b[m] + w01 * c[m] + w11 * e[m];
        let t = mix(0);
        let dist = out.norm();
        if dist > 0.0 {
            (t + dist, out / dist)
        } else {
            (t, Vector2::new(mix(1), mix(2)))
        }
    }

    /// The straight-line distance to the plan's goal: a lower bound of the remaining
    /// path, for the nominal's arrival.
    #[inline]
    fn remaining(&self, p: &Vector2<f64>) -> f64 {
        (p - self.0.goal).norm()
    }
}

/// The `asg-ism-safe` controller with its plan and obstacles, as a scenario builds it.
#[derive(Clone, Debug)]
pub struct SafeController {
    law: AsgIsmSafe<Plan, Vec<Obstacle>>,
    goal: Vector2<f64>,
    reach: Option<Reach>,
}

impl SafeController {
    /// A controller that plans towards `goal` among `obstacles` now (the grid covers the
    /// points `include` too, e.g. the start), with `plan_margin` (m) added to `r + m`
    /// for the free space of the plan.
    pub fn new(
        params: AsgIsmSafeParams,
        model: DiffDriveParams,
        obstacles: Vec<Obstacle>,
        goal: Vector2<f64>,
        include: &[Vector2<f64>],
        plan_margin: f64,
    ) -> Self {
        let plan = Plan::new(
            &obstacles,
            &goal,
            include,
            &PlanParams::for_law(&params, plan_margin),
        );
        Self::with_plan(params, model, obstacles, plan)
    }

    /// A controller over an existing plan (shared by many runs towards the same goal).
    pub fn with_plan(
        params: AsgIsmSafeParams,
        model: DiffDriveParams,
        obstacles: Vec<Obstacle>,
        plan: Plan,
    ) -> Self {
        let goal = plan.goal();
        SafeController {
            law: AsgIsmSafe::new(params, model, plan, obstacles),
            goal,
            reach: None,
        }
    }

    /// The law (its parameters, last step, field).
    pub fn law(&self) -> &AsgIsmSafe<Plan, Vec<Obstacle>> {
        &self.law
    }

    /// The plan.
    pub fn plan(&self) -> &Plan {
        &self.law.field
    }

    /// The goal (m).
    pub fn goal(&self) -> Vector2<f64> {
        self.goal
    }

    /// What the last reset found about the path from the start to the goal.
    pub fn reach(&self) -> Option<Reach> {
        self.reach
    }
}

impl Controller for SafeController {
    /// Resets the law and checks, on the plan's connectivity, that the disc of radius
    /// `r + m` at the axle midpoint is connected to the goal; if not, the law brakes to
    /// rest and then reports [`ControlError::NoPath`].
    fn reset(&mut self, t0: f64, meas: &State) {
        let a = Vector2::new(meas.q[0], meas.q[1]);
        let r = self.law.field.reach(&a);
        self.reach = Some(r);
        self.law.stop = !r.exists();
        self.law.reset(t0, meas);
    }
    fn update(&mut self, t: f64, meas: &State) -> Result<Vector2<f64>, ControlError> {
        self.law.update(t, meas)
    }
    fn diagnostics(&self) -> Diagnostics {
        self.law.diagnostics()
    }
}
