//! Shared helpers of the `asg-ism-safe` tests: the scenes, the controller as a scenario
//! would build it, and a probe that records every update of the law.

#![allow(dead_code)]

use asgism_core::control::asg_ism_safe::{AsgIsmSafeParams, SafeStep};
use asgism_core::{ControlError, Controller, Diagnostics, Obstacle, State};
use asgism_nav::{Plan, PlanParams, SafeController};
use asgism_sim::metrics::{Metrics, Summary};
use asgism_sim::scenario::{self, Scenario};
use asgism_sim::simulation::{simulate, Observer, PerfectSensor, RunStatus, Step, Timing};
use nalgebra::Vector2;
use std::ops::ControlFlow;

/// Plan margin (m) added to `r + m` for the free space of the plan.
pub const PLAN_MARGIN: f64 = 0.2;

/// The four scenes of the brief, by name: `paper` (built in) or a file of `scenarios/`.
pub const SCENES: [&str; 4] = ["paper", "narrow-passage", "cluttered", "dead-end"];

/// A scene with `--set` pairs, footprint 0.2 m.
pub fn scene(name: &str, pairs: &[(&str, &str)]) -> Scenario {
    let sets: Vec<(String, String)> = pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    let mut sc = if name == "paper" {
        scenario::from_str(scenario::PAPER_TOML, "paper", &sets).unwrap()
    } else {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../scenarios")
            .join(format!("{name}.toml"));
        scenario::load(&path, &sets).unwrap()
    };
    sc.scene.footprint_radius = 0.2;
    sc
}

/// The law's parameters for a scenario: the defaults, with the body radius
/// `max(footprint, 0.2)`, the scenario's control period and torque limit.
pub fn params(sc: &Scenario) -> AsgIsmSafeParams {
    let d = AsgIsmSafeParams::default();
    AsgIsmSafeParams {
        body_radius: sc.scene.footprint_radius.max(d.body_radius),
        control_period: sc.sim.control_period(),
        torque_limit: sc.sim.torque_limit.unwrap_or(0.0),
        ..d
    }
}

/// The obstacles of a scenario.
pub fn obstacles(sc: &Scenario) -> Vec<Obstacle> {
    sc.scene.obstacles().copied().collect()
}

/// The plan of a scenario (grid over the scene, its start and `include`).
pub fn plan(sc: &Scenario, include: &[Vector2<f64>]) -> Plan {
    plan_with_margin(sc, include, PLAN_MARGIN)
}

/// The plan with another plan margin (0: the plan's free space is exactly the set
/// the barrier keeps, so the filter has to act at every corner).
pub fn plan_with_margin(sc: &Scenario, include: &[Vector2<f64>], margin: f64) -> Plan {
    let mut pts = include.to_vec();
    pts.push(sc.scene.start);
    Plan::new(
        &obstacles(sc),
        &sc.scene.goal,
        &pts,
        &PlanParams::for_law(&params(sc), margin),
    )
}

/// The controller of a scenario over a plan.
pub fn controller(sc: &Scenario, plan: &Plan) -> SafeController {
    SafeController::with_plan(params(sc), sc.nominal, obstacles(sc), plan.clone())
}

/// Forwards to a [`SafeController`] and keeps every update's [`SafeStep`].
pub struct Probe {
    pub inner: SafeController,
    pub steps: Vec<SafeStep>,
}

impl Controller for Probe {
    fn reset(&mut self, t0: f64, meas: &State) {
        self.inner.reset(t0, meas)
    }
    fn update(&mut self, t: f64, meas: &State) -> Result<Vector2<f64>, ControlError> {
        let r = self.inner.update(t, meas);
        if r.is_ok() {
            self.steps.push(*self.inner.law().last_step());
        }
        r
    }
    fn diagnostics(&self) -> Diagnostics {
        self.inner.diagnostics()
    }
}

/// Every integration step's true state.
#[derive(Default)]
pub struct States(pub Vec<(f64, State)>);

impl Observer for States {
    fn on_step(&mut self, step: &Step) -> ControlFlow<()> {
        self.0.push((step.t, step.state));
        ControlFlow::Continue(())
    }
}

/// One closed-loop run of the safe controller on a scenario (its plant, disturbance and
/// timing), from its start: the status, the summary, every update and every state.
pub struct Outcome {
    pub status: RunStatus,
    pub summary: Summary,
    pub steps: Vec<SafeStep>,
    pub states: Vec<(f64, State)>,
}

pub fn run(sc: &Scenario, plan: &Plan, keep_states: bool) -> Outcome {
    let mut probe = Probe {
        inner: controller(sc, plan),
        steps: Vec::new(),
    };
    let mut metrics = Metrics::new(&sc.scene);
    metrics.stop_at_goal = sc.stop_at_goal;
    let mut states = States::default();
    let x0 = sc.initial_state();
    let status = if keep_states {
        let mut obs = (&mut metrics, &mut states);
        simulate(
            &sc.plant(),
            &mut probe,
            &mut PerfectSensor,
            &x0,
            &sc.sim,
            Timing::Off,
            &mut obs,
        )
    } else {
        simulate(
            &sc.plant(),
            &mut probe,
            &mut PerfectSensor,
            &x0,
            &sc.sim,
            Timing::Off,
            &mut metrics,
        )
    };
    Outcome {
        summary: metrics.summary(&status),
        status,
        steps: probe.steps,
        states: states.0,
    }
}

/// `min_i d_i(a) − keep_out` at the axle midpoint of `st`: the body barrier.
pub fn barrier(obs: &[Obstacle], st: &State, keep_out: f64) -> f64 {
    let a = Vector2::new(st.q[0], st.q[1]);
    obs.iter()
        .map(|o| o.signed_distance(&a))
        .fold(f64::INFINITY, f64::min)
        - keep_out
}

/// A small deterministic generator (64-bit LCG, top 53 bits).
pub struct Lcg(pub u64);

impl Lcg {
    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// The rectangle random starts are drawn from: the bounding box of the scene's start,
/// goal and obstacle bounding circles, 1 m around.
pub fn start_region(sc: &Scenario) -> (Vector2<f64>, Vector2<f64>) {
    let mut lo = sc.scene.start.inf(&sc.scene.goal);
    let mut hi = sc.scene.start.sup(&sc.scene.goal);
    for ob in sc.scene.obstacles() {
        let (c, r) = asgism_core::control::asg_ism_safe::bounding_circle(ob);
        lo = lo.inf(&(c - Vector2::new(r, r)));
        hi = hi.sup(&(c + Vector2::new(r, r)));
    }
    (lo - Vector2::new(1.0, 1.0), hi + Vector2::new(1.0, 1.0))
}

/// `n` random starts `(x, y, heading)` in the start region whose body disc plus margin
/// (and 0.05 m more) is clear of every obstacle, at least 1 m from the goal.
pub fn random_starts(sc: &Scenario, n: usize, seed: u64) -> Vec<(f64, f64, f64)> {
    let (lo, hi) = start_region(sc);
    let obs = obstacles(sc);
    let keep = params(sc).keep_out() + 0.05;
    let mut rng = Lcg(seed);
    let mut out = Vec::new();
    while out.len() < n {
        let (x, y) = (rng.uniform(lo.x, hi.x), rng.uniform(lo.y, hi.y));
        let th = rng.uniform(-std::f64::consts::PI, std::f64::consts::PI);
        let st = State::at_rest(x, y, th);
        if barrier(&obs, &st, keep) >= 0.0 && (Vector2::new(x, y) - sc.scene.goal).norm() > 1.0 {
            out.push((x, y, th));
        }
    }
    out
}

/// The scenario from another start pose, with a longer horizon for far starts.
pub fn from_start(sc: &Scenario, (x, y, th): (f64, f64, f64), duration: f64) -> Scenario {
    let mut s = sc.clone();
    s.scene.start = Vector2::new(x, y);
    s.scene.start_heading = th;
    s.sim.duration = duration;
    s
}

/// The scenes of the torque and actuator sweeps: name and path below the repository
/// (`None`: the built-in paper scene) — the four scenes and the doors of
/// `scenarios/hard/`. The torque sweep leaves out [`RATE_DOOR`].
pub const SWEEP_SCENES: [(&str, Option<&str>); 7] = [
    ("paper", None),
    ("narrow-passage", Some("scenarios/narrow-passage.toml")),
    ("cluttered", Some("scenarios/cluttered.toml")),
    ("dead-end", Some("scenarios/dead-end.toml")),
    ("door 0.65 m", Some("scenarios/hard/gap0.65-no-path.toml")),
    (
        RATE_DOOR,
        Some("scenarios/hard/gap0.7-actuator5ms-rate100-collision.toml"),
    ),
    (
        "gap 0.9 m",
        Some("scenarios/hard/bigscene-gap0.9-no-path.toml"),
    ),
];

/// The scene of [`SWEEP_SCENES`] that sets its own actuator (a 5 ms lag, 100 N m/s): a
/// scene of the actuator sweep only.
pub const RATE_DOOR: &str = "door 0.7 m";

/// How [`smallest_accepted`] rounds the bisection's upper end up.
#[derive(Clone, Copy, Debug)]
pub enum Round {
    /// To `d` decimals (bisected to a tenth of the last one); the value one unit of the
    /// last decimal below must then be refused.
    Decimals(i32),
    /// To `d` significant digits (bisected to 10⁻⁶ relative).
    Digits(i32),
}

/// The smallest value in `(lo, hi)` at which `accepted` holds (monotone), by bisection,
/// rounded up by `round`; asserts that it is accepted (and, with
/// [`Round::Decimals`], that one unit of the last decimal below is not).
pub fn smallest_accepted(
    accepted: impl Fn(f64) -> bool,
    mut lo: f64,
    mut hi: f64,
    round: Round,
) -> f64 {
    assert!(!accepted(lo) && accepted(hi));
    let tol = |hi: f64| match round {
        Round::Decimals(d) => 0.1 / 10f64.powi(d),
        Round::Digits(_) => 1e-6 * hi,
    };
    while hi - lo > tol(hi) {
        let mid = 0.5 * (lo + hi);
        if accepted(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let v = match round {
        Round::Decimals(d) => (hi * 10f64.powi(d)).ceil() / 10f64.powi(d),
        Round::Digits(d) => {
            let scale = 10f64.powi(hi.log10().floor() as i32 - (d - 1));
            (hi / scale).ceil() * scale
        }
    };
    assert!(accepted(v), "{v}");
    if let Round::Decimals(d) = round {
        let unit = 1.0 / 10f64.powi(d);
        assert!(!accepted(v - unit), "{v}");
    }
    v
}

/// A scene of the sweeps (`None`: the built-in paper scene; else a path below the
/// repository) with asg-ism-safe, footprint 0.2 m, stopping at the goal, a 120 s
/// horizon and the `--set` pairs `extra`; the check's message on refusal.
pub fn sweep_scene(path: Option<&str>, extra: &[(&str, String)]) -> Result<Scenario, String> {
    let mut sets: Vec<(String, String)> = [
        ("controller.kind", "asg-ism-safe"),
        ("simulation.footprint_radius", "0.2"),
        ("simulation.stop_at_goal", "true"),
        ("simulation.duration", "120"),
    ]
    .iter()
    .map(|(k, v)| (k.to_string(), v.to_string()))
    .collect();
    sets.extend(extra.iter().map(|(k, v)| (k.to_string(), v.clone())));
    match path {
        None => scenario::from_str(scenario::PAPER_TOML, "paper", &sets),
        Some(p) => scenario::load(
            &std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                .join("../..")
                .join(p),
            &sets,
        ),
    }
    .map_err(|e| e.to_string())
}

/// `f` over `items` on two threads (the items split in two halves), in order.
pub fn on_two_threads<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    let f = &f;
    std::thread::scope(|sc| {
        let handles: Vec<_> = items
            .chunks(items.len().div_ceil(2).max(1))
            .map(|c| sc.spawn(move || c.iter().map(f).collect::<Vec<_>>()))
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap())
            .collect()
    })
}
