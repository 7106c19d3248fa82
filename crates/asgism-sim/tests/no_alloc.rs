//! The control loop does not touch the heap: a control update of the ASG-ISM law (both
//! sliding outputs, the paper's three obstacles) and a closed-loop simulation step (one
//! RK4 step of the plant plus one control update) perform no allocation, reallocation
//! or deallocation.
//!
//! This file is its own test binary so that its counting `#[global_allocator]` affects
//! nothing else. The counter is per thread (the test harness allocates on other
//! threads), so each test counts only its own work. Everything that may allocate — the
//! scenario, the `Vec` of penalties inside the cost, the controller box — is built
//! before counting starts.

// The counting global allocator is an `unsafe impl`; it only forwards to `System`.
#![allow(unsafe_code)]

mod counting_alloc;

use counting_alloc::heap_events;

use asgism_core::{
    AsgIsm, Controller, FullState, LookAhead, Penalty, PenaltyCost, Plant, State, StateVector,
};
use asgism_sim::controllers::asg_ism::AsgIsmSpec;
use asgism_sim::integrate::rk4_step;
use asgism_sim::scenario::{self, Scenario};
use asgism_sim::simulation::{simulate, Observer, PerfectSensor, Step, Timing};
use nalgebra::{Vector2, Vector5};
use std::ops::ControlFlow;

fn params(sc: &Scenario) -> asgism_core::AsgIsmParams {
    match sc.controller.get::<AsgIsmSpec>() {
        Some(spec) => spec.params,
        None => unreachable!("the paper scenario is ASG-ISM"),
    }
}

/// States along a short look-ahead run of the paper scene, so that the updates below
/// see moving wheels, turning headings and active obstacle penalties.
fn states_along_a_run() -> Vec<State> {
    let sets = [
        ("controller.output".to_string(), "look-ahead".to_string()),
        ("simulation.duration".into(), "20".into()),
    ];
    let la = scenario::from_str(scenario::PAPER_TOML, "paper", &sets).unwrap();
    let r = asgism_sim::run(&la, asgism_sim::RunOptions::default());
    assert!(r.recording.samples.len() > 1000);
    r.recording
        .samples
        .iter()
        .map(|s| State {
            q: Vector5::from(s.q),
            dphi: Vector2::from(s.dphi),
        })
        .collect()
}

/// The counter works: the test would notice an allocation.
#[test]
fn the_counter_sees_allocations() {
    let (n, v) = heap_events(|| vec![1.0f64; 16]);
    assert!(n >= 1, "a Vec allocation was not counted");
    drop(v);
}

/// A control update of the ASG-ISM law allocates nothing, for both outputs, with the
/// paper's three obstacles held in a `Vec` (built beforehand) inside the cost.
#[test]
fn control_update_allocates_nothing() {
    let sc = scenario::paper();
    assert_eq!(sc.scene.penalties.len(), 3);
    let states = states_along_a_run();
    let goal = sc.scene.goal;
    let pens: Vec<Penalty> = sc.scene.penalties.clone();

    let cost5 = PenaltyCost::new(Vector5::new(1.0, 1.0, 0.0, 0.0, 0.0), goal, pens.clone());
    let mut full = AsgIsm::new(
        params(&sc),
        sc.nominal,
        FullState,
        cost5,
        Vector5::new(goal.x, goal.y, 0.0, 0.0, 0.0),
    );
    let cost2 = PenaltyCost::new(Vector2::new(1.0, 1.0), goal, pens);
    let mut look = AsgIsm::new(params(&sc), sc.nominal, LookAhead { l: 0.3 }, cost2, goal);
    full.reset(0.0, &states[0]);
    look.reset(0.0, &states[0]);

    let (n, sum) = heap_events(|| {
        let mut sum = Vector2::zeros();
        for (i, st) in states.iter().enumerate() {
            let t = i as f64 * 0.01;
            sum += full.update(t, st).unwrap();
            sum += look.update(t, st).unwrap();
        }
        sum
    });
    assert_eq!(
        n,
        0,
        "{n} heap events in {} control updates",
        2 * states.len()
    );
    assert!(sum.iter().all(|v| v.is_finite()));

    // The scenario's boxed controller (dynamic dispatch) is no different.
    let mut boxed = sc.controller();
    boxed.reset(0.0, &states[0]);
    let (n, _) = heap_events(|| {
        for (i, st) in states.iter().enumerate() {
            let _ = boxed.update(i as f64 * 0.01, st);
        }
    });
    assert_eq!(n, 0, "{n} heap events in the boxed controller's updates");
}

/// A closed-loop step — `rk4_step` (four evaluations of the plant's dynamics with the
/// paper's viscous disturbance) and one control update — allocates nothing, for both
/// outputs over 20 s of simulated time at 1 kHz.
#[test]
fn closed_loop_step_allocates_nothing() {
    for output in ["full-state", "look-ahead"] {
        let sets = [("controller.output".to_string(), output.to_string())];
        let sc = scenario::from_str(scenario::PAPER_TOML, "paper", &sets).unwrap();
        let plant: Plant<_> = sc.plant();
        let mut ctrl = sc.controller();
        let x0 = sc.initial_state();
        ctrl.reset(0.0, &x0);
        let dt = sc.sim.dt;
        let (n, x) = heap_events(|| {
            let mut x: StateVector = x0.to_vector();
            for i in 0..20_000 {
                let t = i as f64 * dt;
                let tau = ctrl.update(t, &State::from_vector(&x)).unwrap();
                x = rk4_step(&plant, t, &x, &tau, dt);
            }
            x
        });
        assert_eq!(
            n, 0,
            "{output}: {n} heap events in 20,000 closed-loop steps"
        );
        // Not vacuous: the vehicle moved (the literal full-state law moves it only
        // millimetres, erratum E9) and its wheels turn.
        let moved = (x.fixed_rows::<2>(0) - x0.q.fixed_rows::<2>(0)).norm();
        assert!(
            moved > 1e-3 && x[5].abs() + x[6].abs() > 1e-2,
            "{output}: {x:?}"
        );
    }
}

struct Nothing(usize);

impl Observer for Nothing {
    fn on_step(&mut self, _: &Step) -> ControlFlow<()> {
        self.0 += 1;
        ControlFlow::Continue(())
    }
}

/// The simulator's own loop (`simulate`, with a perfect sensor, no timing and an
/// observer that records nothing) adds no allocation either.
#[test]
fn simulate_loop_allocates_nothing() {
    let sets = [
        ("controller.output".to_string(), "look-ahead".to_string()),
        ("simulation.duration".into(), "10".into()),
    ];
    let sc = scenario::from_str(scenario::PAPER_TOML, "paper", &sets).unwrap();
    let plant = sc.plant();
    let mut ctrl = sc.controller();
    let x0 = sc.initial_state();
    let mut obs = Nothing(0);
    let mut sensor = PerfectSensor;
    let (n, status) = heap_events(|| {
        simulate(
            &plant,
            ctrl.as_mut(),
            &mut sensor,
            &x0,
            &sc.sim,
            Timing::Off,
            &mut obs,
        )
    });
    assert_eq!(n, 0, "{n} heap events in simulate");
    assert!(!status.is_failure(), "{status:?}");
    assert_eq!(obs.0, sc.sim.n_steps() + 1);
}
