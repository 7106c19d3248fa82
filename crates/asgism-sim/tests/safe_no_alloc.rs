//! A control update of `asg-ism-safe` (the boxed controller of `asgism-nav`, which
//! owns its plan and obstacles) touches no heap, along the states of its own run on the
//! paper scene and on a map scene (`scenarios/maps/maze.toml`, its cells as rectangles). Its own test binary, for its counting `#[global_allocator]`; the
//! counter is per thread.

// The counting global allocator is an `unsafe impl`; it only forwards to `System`.
#![allow(unsafe_code)]

mod counting_alloc;

use counting_alloc::heap_events;

mod safe_common;

use asgism_core::Controller;
use asgism_sim::simulation::{simulate, PerfectSensor, Timing};
use nalgebra::Vector2;
use safe_common::*;

/// Every tenth state of the safe controller's own exact run.
fn reference_states(sc: &asgism_sim::Scenario, plan: &asgism_nav::Plan) -> Vec<asgism_core::State> {
    let mut states = States::default();
    let mut c = controller(sc, plan);
    simulate(
        &sc.plant(),
        &mut c,
        &mut PerfectSensor,
        &sc.initial_state(),
        &sc.sim,
        Timing::Off,
        &mut states,
    );
    states.0.iter().step_by(10).map(|(_, s)| *s).collect()
}

#[test]
fn safe_update_allocates_nothing() {
    for name in ["paper", "maps/maze"] {
        update_allocates_nothing(name);
    }
}

fn update_allocates_nothing(name: &str) {
    let sc = scene(name, &[]);
    let plan = plan(&sc, &[]);
    let states = reference_states(&sc, &plan);
    assert!(states.len() > 2000, "{name}: {}", states.len());
    let mut c = controller(&sc, &plan);
    c.reset(0.0, &states[0]);
    let (n, sum) = heap_events(|| {
        let mut sum = Vector2::zeros();
        for (i, st) in states.iter().enumerate() {
            sum += c.update(i as f64 * 1e-3, st).unwrap();
        }
        sum
    });
    assert_eq!(n, 0, "{name}: {n} heap events in {} updates", states.len());
    assert!(sum.iter().all(|v| v.is_finite()));
    // The counter works.
    let (n, v) = heap_events(|| vec![1.0f64; 16]);
    assert!(n > 0);
    drop(v);
}

/// The control update with the measurement chain in front of it (encoders, noise,
/// the default observer, told the torque) touches no heap either.
#[test]
fn measured_update_allocates_nothing() {
    use asgism_sim::simulation::Sensor;
    let sc = scene(
        "paper",
        &[
            ("sensors.encoder.counts", "1024"),
            ("sensors.noise.wheel_angle", "0.0005"),
        ],
    );
    let plan = plan(&sc, &[]);
    let states = reference_states(&sc, &plan);
    let mut chain = sc.sensor().expect("a chain");
    assert!(chain.estimator.is_some() && chain.noise.is_some());
    let mut c = controller(&sc, &plan);
    c.reset(0.0, &chain.measure(0.0, &states[0]));
    let (n, sum) = heap_events(|| {
        let mut sum = Vector2::zeros();
        for (i, st) in states.iter().enumerate() {
            let t = i as f64 * 1e-2;
            let m = chain.measure(t, st);
            let tau = c.update(t, &m).unwrap();
            chain.command(&tau);
            sum += tau;
        }
        sum
    });
    assert_eq!(n, 0, "{n} heap events in {} updates", states.len());
    assert!(sum.iter().all(|v| v.is_finite()));
}
