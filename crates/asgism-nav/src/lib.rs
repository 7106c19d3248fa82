//! # asgism-nav
//!
//! Planning over an asgism scene, for the `asg-ism-safe` controller
//! ([`asgism_core::control::asg_ism_safe`]) and for campaigns that must know whether a
//! path exists at all:
//!
//! * [`grid`] — a regular grid over the scene and the exact clearance of its nodes
//!   (from [`Obstacle::signed_distance`]);
//! * [`field`] — the geodesic distance `T` to the goal by fast marching over the
//!   obstacles inflated by the body radius and margins, with a high cost in the band and
//!   inside the obstacles;
//! * [`reach`] — a flood-fill path-existence check for a disc, independent of the field;
//! * [`Plan`] — the field and the connectivity, built once, shared cheaply (`Arc`),
//!   evaluated by bilinear interpolation as a [`NavField`];
//! * [`SafeController`] — the boxed controller that owns a plan and the obstacles and
//!   runs [`AsgIsmSafe`] (reports [`ControlError::NoPath`] when the start is not
//!   connected to the goal).
//!
//! Deterministic and single-threaded. Units are SI. A process may keep recent plans
//! for reuse ([`set_plan_cache`], off by default; `asgism serve` turns it on).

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
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanParams {
    /// Grid spacing (m), `> 0`. Default 0.05.
    pub resolution: f64,
    /// Free border around the scene (m), `≥ 0`. Default 3.
    pub padding: f64,
    /// Inflation of the obstacles for the free space of `T` (m): body radius + barrier
    /// margin + plan margin. Default 0.5.
    pub inflate: f64,
    /// Radius of the disc whose path existence decides [`ControlError::NoPath`] (m):
    /// body radius + barrier margin. Default 0.3.
    pub connect_radius: f64,
    /// Slowness (cost per metre) in the inflated band. Default 50.
    pub band_slowness: f64,
    /// Slowness inside the obstacles. Default 1000.
    pub obstacle_slowness: f64,
    /// Largest number of grid nodes (the spacing grows beyond it). Default 4,000,000.
    pub max_nodes: usize,
}

impl Default for PlanParams {
    fn default() -> Self {
        PlanParams {
            resolution: 0.05,
            padding: 3.0,
            inflate: 0.5,
            connect_radius: 0.3,
            band_slowness: 50.0,
            obstacle_slowness: 1000.0,
            max_nodes: 4_000_000,
        }
    }
}

impl PlanParams {
    /// The plan for a law: `inflate = r + m + plan_margin`, `connect_radius = r + m`.
    pub fn for_law(law: &AsgIsmSafeParams, plan_margin: f64) -> Self {
        PlanParams {
            inflate: law.keep_out() + plan_margin,
            connect_radius: law.keep_out(),
            ..PlanParams::default()
        }
    }
}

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
    goal: Vector2<f64>,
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
        let cap = params.inflate.max(params.connect_radius + 4.0 * spec.h) + spec.h;
        let clear = clearance(obstacles, &spec, cap);
        let slow: Vec<f64> = clear
            .iter()
            .map(|&c| {
                if c >= params.inflate {
                    1.0
                } else if c >= 0.0 {
                    params.band_slowness
                } else {
                    params.obstacle_slowness
                }
            })
            .collect();
        let t = field::fast_march(&spec, &slow, goal);
        let g = field::upwind_gradient(&spec, &t);
        let nodes = t.iter().zip(&g).map(|(&t, g)| [t, g[0], g[1]]).collect();
        let connectivity = Connectivity::new(spec, clear, params.connect_radius);
        PlanData {
            spec,
            nodes,
            goal: *goal,
            connectivity,
            params: *params,
        }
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

    /// The goal (m).
    pub fn goal(&self) -> Vector2<f64> {
        self.0.goal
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

    /// Whether the disc of radius `connect_radius` can move from `start` to the goal.
    pub fn reach(&self, start: &Vector2<f64>) -> Reach {
        self.0.connectivity.reach(start, &self.0.goal)
    }

    /// `T` at a node.
    pub fn node_value(&self, i: usize, j: usize) -> f64 {
        self.0.nodes[j * self.0.spec.nx + i][0]
    }

    /// A path from `from` to the goal by descent of `T` with step `step` (m): the
    /// polyline of the points visited, ending within `step` of the goal, or after
    /// `max_points` points (a plan-track baseline can follow it).
    pub fn extract_path(
        &self,
        from: &Vector2<f64>,
        step: f64,
        max_points: usize,
    ) -> Vec<Vector2<f64>> {
        let mut out = vec![*from];
        let mut p = *from;
        while out.len() < max_points {
            if (p - self.0.goal).norm() <= step {
                out.push(self.0.goal);
                break;
            }
            let (_, g) = self.eval(&p);
            let n = g.norm();
            if !(n > 0.0) {
                break;
            }
            p -= g * (step / n);
            out.push(p);
        }
        out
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
