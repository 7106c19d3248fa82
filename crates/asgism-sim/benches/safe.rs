//! Benchmarks of `asg-ism-safe`: one control update on the paper scene (states along
//! its own closed-loop run, footprint 0.2 m) and on the map scenes of `scenarios/maps/`
//! (issue #26: ≤ 2 µs), and the plan built at reset (clearance grid, fast marching,
//! connectivity) on each scene.
//!
//! `cargo bench -p asgism-sim --bench safe`; the numbers are in `docs/safe-variant.md`
//! and, for the maps, `docs/maps.md`.

use asgism_core::control::asg_ism_safe::AsgIsmSafeParams;
use asgism_core::{Controller, Obstacle, State};
use asgism_nav::{Plan, PlanParams, SafeController};
use asgism_sim::scenario::{self, Scenario};
use asgism_sim::simulation::{simulate, Observer, PerfectSensor, Step, Timing};
use divan::{black_box, Bencher};
use std::ops::ControlFlow;

fn main() {
    divan::main();
}

fn paper() -> Scenario {
    let mut sc = scenario::from_str(scenario::PAPER_TOML, "paper", &[]).unwrap();
    sc.scene.footprint_radius = 0.2;
    sc
}

fn scene(name: &str) -> Scenario {
    if name == "paper" {
        return paper();
    }
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(format!("{name}.toml"));
    scenario::load(&path, &[]).unwrap()
}

fn params(sc: &Scenario) -> AsgIsmSafeParams {
    AsgIsmSafeParams {
        control_period: sc.sim.control_period(),
        ..AsgIsmSafeParams::default()
    }
}

fn plan(sc: &Scenario) -> Plan {
    let obs: Vec<Obstacle> = sc.scene.obstacles().copied().collect();
    Plan::new(
        &obs,
        &sc.scene.goal,
        &[sc.scene.start],
        &PlanParams::for_law(&params(sc), 0.2),
    )
}

fn controller(sc: &Scenario, plan: &Plan) -> SafeController {
    let obs: Vec<Obstacle> = sc.scene.obstacles().copied().collect();
    SafeController::with_plan(params(sc), sc.nominal, obs, plan.clone())
}

struct Every10ms(Vec<State>);

impl Observer for Every10ms {
    fn on_step(&mut self, step: &Step) -> ControlFlow<()> {
        if step.index.is_multiple_of(10) {
            self.0.push(step.state);
        }
        ControlFlow::Continue(())
    }
}

/// The states of the controller's own exact run, every 10 ms.
fn reference_states(sc: &Scenario, plan: &Plan) -> Vec<State> {
    let mut obs = Every10ms(Vec::new());
    let mut c = controller(sc, plan);
    simulate(
        &sc.plant(),
        &mut c,
        &mut PerfectSensor,
        &sc.initial_state(),
        &sc.sim,
        Timing::Off,
        &mut obs,
    );
    obs.0
}

/// One control update of `asg-ism-safe`, paper scene, cycling through the states of
/// its own run (every 10 ms over 60 s) with the time advancing 1 ms per update.
#[divan::bench(sample_count = 200, sample_size = 1000)]
fn update_paper(bencher: Bencher) {
    let sc = paper();
    let plan = plan(&sc);
    let states = reference_states(&sc, &plan);
    cycle_updates(bencher, controller(&sc, &plan), states);
}

/// One control update of `asg-ism-safe` on a map scene (the scenario's own controller,
/// its plan and its one map obstacle), cycling through the states of its own run
/// (every 10 ms until it stops at the goal).
#[divan::bench(args = ["maps/office", "maps/maze", "maps/warehouse"], sample_count = 200, sample_size = 1000)]
fn update_map(bencher: Bencher, name: &str) {
    let sc = scene(name);
    let mut states = Every10ms(Vec::new());
    let mut c = asgism_sim::controllers::build("asg-ism-safe", &sc).unwrap();
    simulate(
        &sc.plant(),
        &mut *c,
        &mut PerfectSensor,
        &sc.initial_state(),
        &sc.sim,
        Timing::Off,
        &mut states,
    );
    let states = states.0;
    let mut c = asgism_sim::controllers::build("asg-ism-safe", &sc).unwrap();
    cycle_updates(bencher, &mut *c, states);
}

/// Resets `c` at the first state and times one update per call, cycling through
/// `states` with the time advancing 1 ms per update.
fn cycle_updates(bencher: Bencher, mut c: impl Controller, states: Vec<State>) {
    c.reset(0.0, &states[0]);
    let mut i = 0usize;
    bencher.bench_local(move || {
        let st = &states[i % states.len()];
        let tau = c.update(i as f64 * 1e-3, black_box(st));
        i += 1;
        tau
    });
}

/// One control update with the measurement chain in front of it: 1024-count encoders
/// (dead-reckoned pose), the default observer told the torque, then the update; the
/// same states as `update_paper`.
#[divan::bench(sample_count = 200, sample_size = 1000)]
fn update_paper_with_estimator(bencher: Bencher) {
    use asgism_sim::simulation::Sensor;
    let sc = scenario::from_str(
        scenario::PAPER_TOML,
        "paper",
        &[("sensors.encoder.counts".into(), "1024".into())],
    )
    .unwrap();
    let plan = plan(&sc);
    let states = reference_states(&sc, &plan);
    let mut chain = sc.sensor().unwrap();
    let mut c = controller(&sc, &plan);
    c.reset(0.0, &chain.measure(0.0, &states[0]));
    let mut i = 1usize;
    bencher.bench_local(move || {
        let t = i as f64 * 1e-3;
        let m = chain.measure(t, black_box(&states[i % states.len()]));
        let tau = c.update(t, &m);
        if let Ok(tau) = tau {
            chain.command(&tau);
        }
        i += 1;
        tau
    });
}

/// The plan built at reset (0.05 m grid), per scene: the four scenes and the hard
/// scenes of `scenarios/hard/` (issue #23: "the plan at reset stays within 2×").
#[divan::bench(args = [
    "paper",
    "narrow-passage",
    "cluttered",
    "dead-end",
    "maps/warehouse",
    "hard/bigscene-gap0.9-no-path",
    "hard/channel-mouth-g0.8",
    "hard/cylinder-field",
    "hard/gap0.65-no-path",
    "hard/maze-c1.0-w0.2",
    "hard/spiral-c1.0",
    "hard/thinwall-2cm-60m",
], sample_count = 5, sample_size = 1)]
fn plan_at_reset(bencher: Bencher, name: &str) {
    let sc = scene(name);
    bencher.bench_local(|| plan(black_box(&sc)));
}
