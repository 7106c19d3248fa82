//! Metrics accumulated at every integration step, and the run summary.

use crate::scene::Scene;
use crate::simulation::{Observer, Step};
use crate::status::RunStatus;
pub use crate::status::{Status, UnknownStatus};
use asgism_core::obstacle::DistanceHint;
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};
use std::ops::ControlFlow;

/// Margin (m) of the Lipschitz bound that skips exact distance evaluations: far above
/// the rounding of a distance (~1e-15 m at the scale of a scene), far below any
/// clearance worth reporting.
const LIPSCHITZ_MARGIN: f64 = 1e-9;

/// Last exact signed distance `d` of an obstacle, at `p`.
#[derive(Clone, Copy, Debug)]
struct Anchor {
    p: Vector2<f64>,
    d: f64,
}

/// Accumulates the metrics of `summary.json` over every step.
#[derive(Clone, Debug)]
pub struct Metrics<'a> {
    scene: &'a Scene,
    /// Stop the run once the goal is reached.
    pub stop_at_goal: bool,
    /// Stop the run once the vehicle has been inside the goal tolerance for this long
    /// without a break (s); 0 = never (`[simulation] settle_time`, issue #27). The run
    /// then ends as `stopped` at the first step `t` with `t − t_enter ≥ settle_time`,
    /// `t_enter` the time it last entered the tolerance, and every field of the summary
    /// is that of the horizon `[0, t]`: `duration = t`, `final_distance` at `t`
    /// (within the tolerance, so `reached`), `time_to_goal = t_enter`, the clearances,
    /// `control_effort` and `chattering` (total variation over `t`) over `[0, t]`. What
    /// a full horizon would add is not simulated: a disturbance could still push the
    /// vehicle out of the tolerance after `t`, so the truncated summary is not a bound
    /// on the full one (on the robustness campaign it changed plan-track's success in
    /// 2 of 100 samples: `bench/README.md`).
    pub settle_time: f64,
    /// Stop the run at the first step with a negative clearance (`[simulation]
    /// stop_at_collision`). `collided` is monotone in time and a success needs
    /// `!collided`, so its success as `reached-safe` or `safe` (not `reached`) is the
    /// same as over the full horizon; the other fields are those of the horizon
    /// `[0, t_collision]`.
    pub stop_at_collision: bool,
    /// Evaluate the exact distance of every obstacle at every step, without the
    /// Lipschitz skip (default `false`). The reference that the skipping is tested
    /// against (`crates/asgism-sim/tests/metrics.rs`); slower, same summary.
    pub every_step: bool,
    /// Warm-start the exact ellipse distances from the previous query of the same
    /// obstacle (default `true`). `false` evaluates each distance cold, so that a value
    /// does not depend on which earlier steps were evaluated: with it, the skipping and
    /// [`Metrics::every_step`] give bit-identical summaries.
    pub warm_start: bool,
    last_t: f64,
    final_distance: f64,
    entered_goal: Option<f64>,
    min_clearance: f64,
    per_obstacle: Vec<f64>,
    /// Last exact signed distance per obstacle (NaN until the first step).
    anchors: Vec<Anchor>,
    /// Warm starts of the exact distances, per obstacle.
    hints: Vec<DistanceHint>,
    time_in_obstacles: f64,
    inside: Vec<bool>,
    collisions: u64,
    max_abs_torque: f64,
    control_effort: f64,
    total_variation: f64,
    prev_tau: Option<Vector2<f64>>,
    final_cost: f64,
    max_norm_s: f64,
    final_norm_s: f64,
    updates: u64,
    update_ns: u64,
    steps: u64,
    /// Time of the first step at which a metric was not finite.
    first_non_finite: Option<f64>,
}

impl<'a> Metrics<'a> {
    /// Metrics against a scene.
    pub fn new(scene: &'a Scene) -> Self {
        Metrics {
            scene,
            stop_at_goal: false,
            settle_time: 0.0,
            stop_at_collision: false,
            every_step: false,
            warm_start: true,
            last_t: 0.0,
            final_distance: f64::NAN,
            entered_goal: None,
            min_clearance: f64::INFINITY,
            per_obstacle: vec![f64::INFINITY; scene.penalties.len()],
            anchors: vec![
                Anchor {
                    p: Vector2::new(f64::NAN, f64::NAN),
                    d: f64::NAN,
                };
                scene.penalties.len()
            ],
            hints: vec![DistanceHint::default(); scene.penalties.len()],
            time_in_obstacles: 0.0,
            inside: vec![false; scene.penalties.len()],
            collisions: 0,
            max_abs_torque: 0.0,
            control_effort: 0.0,
            total_variation: 0.0,
            prev_tau: None,
            final_cost: f64::NAN,
            max_norm_s: 0.0,
            final_norm_s: f64::NAN,
            updates: 0,
            update_ns: 0,
            steps: 0,
            first_non_finite: None,
        }
    }

    /// The summary of the run that ended with `status`: a run that the simulator ended
    /// as `completed` or `stopped` but with a metric that is not finite becomes
    /// [`Status::NonFiniteMetric`], its failure time the first step where one was.
    pub fn summary(&self, status: &RunStatus) -> Summary {
        let (status, failure_time) = match (Status::from(status), self.first_non_finite) {
            (s, Some(t)) if !s.is_failure() => (Status::NonFiniteMetric, Some(t)),
            (s, _) => (s, status.time().filter(|_| s.is_failure())),
        };
        let reached = self.final_distance <= self.scene.goal_tolerance && !status.is_failure();
        Summary {
            status,
            failure_time,
            duration: self.last_t,
            final_distance: self.final_distance,
            reached,
            time_to_goal: if reached { self.entered_goal } else { None },
            min_clearance: self.min_clearance,
            min_clearance_per_obstacle: self.per_obstacle.clone(),
            time_in_obstacles: self.time_in_obstacles,
            collided: self.min_clearance < 0.0,
            collisions: self.collisions,
            max_abs_torque: self.max_abs_torque,
            control_effort: self.control_effort,
            chattering: if self.last_t > 0.0 {
                self.total_variation / self.last_t
            } else {
                0.0
            },
            final_cost: self.final_cost,
            max_norm_s: self.max_norm_s,
            final_norm_s: self.final_norm_s,
            control_updates: self.updates,
            mean_update_ns: if self.updates > 0 {
                self.update_ns as f64 / self.updates as f64
            } else {
                0.0
            },
        }
    }
}

impl Observer for Metrics<'_> {
    fn on_step(&mut self, step: &Step) -> ControlFlow<()> {
        let p = Vector2::new(step.state.q[0], step.state.q[1]);
        self.last_t = step.t;
        self.final_distance = (p - self.scene.goal).norm();
        if self.final_distance <= self.scene.goal_tolerance {
            if self.entered_goal.is_none() {
                self.entered_goal = Some(step.t);
            }
        } else {
            self.entered_goal = None;
        }
        let mut clearance = f64::INFINITY;
        let mut finite = self.final_distance.is_finite();
        let fr = self.scene.footprint_radius;
        for (k, pen) in self.scene.penalties.iter().enumerate() {
            // The signed distance is 1-Lipschitz: from the last exact value d_a at p_a,
            // d(p) ≥ d_a − |p − p_a|. When that bound (less a margin far above rounding)
            // shows the clearance positive and above this obstacle's minimum so far, the
            // exact value could change no metric and is not computed: the summary is
            // that of evaluating every step (bit for bit with cold evaluations; the
            // warm-started ones agree to rounding).
            let a = self.anchors[k];
            let lower = a.d - (p - a.p).norm() - LIPSCHITZ_MARGIN - fr;
            if !self.every_step && lower > 0.0 && lower > self.per_obstacle[k] {
                self.inside[k] = false;
                continue;
            }
            let d = if self.warm_start {
                pen.obstacle.signed_distance_hinted(&p, &mut self.hints[k])
            } else {
                pen.obstacle.signed_distance(&p)
            };
            self.anchors[k] = Anchor { p, d };
            let c = d - fr;
            finite &= c.is_finite();
            self.per_obstacle[k] = self.per_obstacle[k].min(c);
            clearance = clearance.min(c);
            if c < 0.0 && !self.inside[k] {
                self.collisions += 1;
            }
            self.inside[k] = c < 0.0;
        }
        self.min_clearance = self.min_clearance.min(clearance);
        if clearance < 0.0 {
            self.time_in_obstacles += step.dt;
        }
        let tau = step.tau;
        self.max_abs_torque = self.max_abs_torque.max(tau.x.abs()).max(tau.y.abs());
        self.control_effort += tau.norm_squared() * step.dt;
        if step.control_update {
            if let Some(prev) = self.prev_tau {
                self.total_variation += (tau - prev).abs().sum();
            }
            self.prev_tau = Some(tau);
            self.updates += 1;
            self.update_ns += step.update_ns;
        }
        let d = &step.diag;
        let ns = d.s[..d.n].iter().map(|v| v * v).sum::<f64>().sqrt();
        self.max_norm_s = self.max_norm_s.max(ns);
        self.final_norm_s = ns;
        self.final_cost = d.cost;
        if step.dt > 0.0 {
            self.steps += 1;
        }
        finite &= self.max_abs_torque.is_finite()
            && self.control_effort.is_finite()
            && self.total_variation.is_finite()
            && self.final_cost.is_finite()
            && ns.is_finite();
        if !finite && self.first_non_finite.is_none() {
            self.first_non_finite = Some(step.t);
        }
        let settled = match self.entered_goal {
            Some(t0) => {
                self.stop_at_goal || (self.settle_time > 0.0 && step.t - t0 >= self.settle_time)
            }
            None => false,
        };
        if settled || (self.stop_at_collision && clearance < 0.0) {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }
}

/// The contents of `summary.json` (SI units).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// How the run ended (see [`Status`]): never `completed` or `stopped` with a
    /// non-finite metric (except [`Summary::min_clearance`] = +∞ in a scene without
    /// obstacles, `null` in JSON).
    pub status: Status,
    /// Time of a numerical failure (s), if any.
    pub failure_time: Option<f64>,
    /// Simulated time (s).
    pub duration: f64,
    /// Distance from the axle midpoint to the goal at the end (m).
    pub final_distance: f64,
    /// Whether the run ended within the goal tolerance (and without a failure).
    pub reached: bool,
    /// Time from which the axle midpoint stayed within the goal tolerance to the end (s).
    pub time_to_goal: Option<f64>,
    /// Minimum signed clearance of the footprint over the run (m; negative = inside an
    /// obstacle; `null` in JSON when the scene has no obstacle).
    pub min_clearance: f64,
    /// Minimum signed clearance per obstacle (m), in scenario order.
    pub min_clearance_per_obstacle: Vec<f64>,
    /// Time with the footprint overlapping an obstacle (s).
    pub time_in_obstacles: f64,
    /// Whether the footprint ever overlapped an obstacle.
    pub collided: bool,
    /// Number of entries of the footprint into an obstacle, counted per obstacle (an
    /// overlap at the start counts as one).
    #[serde(default)]
    pub collisions: u64,
    /// Peak `|τ_i|` (N m).
    pub max_abs_torque: f64,
    /// `∫‖τ‖² dt` (N² m² s).
    pub control_effort: f64,
    /// Total variation of `τ` per second, `Σ|Δτ|/T` (N m/s): a chattering measure.
    pub chattering: f64,
    /// Cost `F(δ)` at the last control update.
    pub final_cost: f64,
    /// `sup_t ‖s_t‖` over the run.
    pub max_norm_s: f64,
    /// `‖s_t‖` at the end.
    pub final_norm_s: f64,
    /// Number of control updates.
    pub control_updates: u64,
    /// Mean wall-clock time of a control update (ns); not deterministic.
    pub mean_update_ns: f64,
}
