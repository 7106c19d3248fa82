//! Benchmarks of the hot path: one ASG-ISM control update, and one closed-loop step
//! (RK4: four evaluations of the plant's dynamics, plus one control update).
//!
//! `cargo bench -p asgism-sim --bench control`; see `bench/README.md` for the numbers.

mod common;

use asgism_core::{AsgIsm, Controller, FullState, LookAhead, Penalty, PenaltyCost, State};
use asgism_sim::controllers::asg_ism::AsgIsmSpec;
use asgism_sim::integrate::rk4_step;
use divan::{black_box, Bencher};
use nalgebra::{Vector2, Vector5};

fn main() {
    divan::main();
}

// Fixed sample sizes: divan's automatic sizing drops to one call per sample when the
// first samples are preempted (other builds on the 2-core machine), and one call is too
// short to time.

/// Obstacle counts for the linearity check.
const COUNTS: &[usize] = &[0, 3, 10, 25, 50, 100];

fn params() -> asgism_core::AsgIsmParams {
    match common::paper("full-state").controller.get::<AsgIsmSpec>() {
        Some(spec) => spec.params,
        None => unreachable!(),
    }
}

/// Cycles through recorded states so that branches (signs, active penalties) vary as
/// in a run; the time advances 1 ms per update.
fn bench_updates<C: Controller + ?Sized>(bencher: Bencher, ctrl: &mut C) {
    let states = common::states();
    ctrl.reset(0.0, &states[0]);
    let mut i = 0usize;
    bencher.bench_local(move || {
        let st: &State = &states[i % states.len()];
        let tau = ctrl.update(i as f64 * 1e-3, black_box(st));
        i += 1;
        tau
    });
}

fn full_state(pens: Vec<Penalty>) -> AsgIsm<FullState, PenaltyCost<Vec<Penalty>, 5>, 5> {
    let sc = common::paper("full-state");
    let g = sc.scene.goal;
    let cost = PenaltyCost::new(Vector5::new(1.0, 1.0, 0.0, 0.0, 0.0), g, pens);
    AsgIsm::new(
        params(),
        sc.nominal,
        FullState,
        cost,
        Vector5::new(g.x, g.y, 0.0, 0.0, 0.0),
    )
}

fn look_ahead(pens: Vec<Penalty>) -> AsgIsm<LookAhead, PenaltyCost<Vec<Penalty>, 2>, 2> {
    let sc = common::paper("look-ahead");
    let g = sc.scene.goal;
    let cost = PenaltyCost::new(Vector2::new(1.0, 1.0), g, pens);
    AsgIsm::new(params(), sc.nominal, LookAhead { l: 0.3 }, cost, g)
}

/// One control update, look-ahead output (N = 2), `n` obstacles.
#[divan::bench(args = COUNTS, sample_count = 200, sample_size = 1000)]
fn update_look_ahead(bencher: Bencher, n: usize) {
    bench_updates(bencher, &mut look_ahead(common::obstacles(n)));
}

/// One control update, full-state output (N = 5, the paper's law), `n` obstacles.
#[divan::bench(args = COUNTS, sample_count = 200, sample_size = 1000)]
fn update_full_state(bencher: Bencher, n: usize) {
    bench_updates(bencher, &mut full_state(common::obstacles(n)));
}

/// One control update through the scenario's boxed controller (dynamic dispatch), as
/// the simulator calls it, paper scene.
#[divan::bench(args = ["look-ahead", "full-state"], sample_count = 200, sample_size = 1000)]
fn update_boxed(bencher: Bencher, output: &str) {
    bench_updates(bencher, common::paper(output).controller().as_mut());
}

/// One closed-loop step: the control update at `t` and one RK4 step of 1 ms with the
/// torque held, on the paper scenario (`n` obstacles: 3 = the paper's). The loop runs
/// on along the trajectory and starts over every 60 s of simulated time.
fn bench_steps(bencher: Bencher, output: &str, n: usize) {
    let sc = common::with_obstacles(output, n);
    let plant = sc.plant();
    let mut ctrl = sc.controller();
    let x0 = sc.initial_state();
    let dt = sc.sim.dt;
    let steps = sc.sim.n_steps();
    ctrl.reset(0.0, &x0);
    let mut x = x0.to_vector();
    let mut i = 0usize;
    bencher.bench_local(move || {
        if i == steps {
            i = 0;
            x = x0.to_vector();
            ctrl.reset(0.0, &x0);
        }
        let t = i as f64 * dt;
        let tau = ctrl
            .update(t, &State::from_vector(&x))
            .unwrap_or_else(|_| Vector2::zeros());
        x = rk4_step(&plant, t, black_box(&x), &tau, dt);
        i += 1;
    });
}

/// One closed-loop step, look-ahead output.
#[divan::bench(args = [3, 50], sample_count = 200, sample_size = 1000)]
fn step_look_ahead(bencher: Bencher, n: usize) {
    bench_steps(bencher, "look-ahead", n);
}

/// One closed-loop step, full-state output.
#[divan::bench(args = [3, 50], sample_count = 200, sample_size = 1000)]
fn step_full_state(bencher: Bencher, n: usize) {
    bench_steps(bencher, "full-state", n);
}

/// The plant alone: one RK4 step (four dynamics evaluations) with a fixed torque.
#[divan::bench(sample_count = 200, sample_size = 1000)]
fn rk4_only(bencher: Bencher) {
    let sc = common::paper("look-ahead");
    let plant = sc.plant();
    let x = State {
        q: Vector5::new(1.0, 2.0, 0.7, 3.0, -1.0),
        dphi: Vector2::new(4.0, 2.0),
    }
    .to_vector();
    let tau = Vector2::new(0.5, -0.3);
    bencher.bench_local(|| rk4_step(&plant, 1.0, black_box(&x), black_box(&tau), 1e-3));
}
