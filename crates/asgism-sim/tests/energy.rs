//! With no torque and no friction the reduced dynamics (28) conserve kinetic energy:
//! `V̄` is skew-symmetric and `D` constant, so `d/dt ½φ̇ᵀDφ̇ = −φ̇ᵀV̄φ̇ = 0`. The RK4
//! integrator must keep `T` constant over 10 s to 1e-6 relative.

use asgism_core::{DiffDriveParams, Disturbance, Plant, State};
use asgism_sim::integrate::rk4_step;
use nalgebra::{Vector2, Vector5};

#[test]
fn kinetic_energy_is_conserved_without_torque_and_friction() {
    let params = DiffDriveParams {
        d: 0.1,
        ..DiffDriveParams::default()
    };
    let plant = Plant {
        params,
        disturbance: Disturbance::None,
    };
    let mut st = State {
        q: Vector5::new(1.0, -2.0, 0.4, 0.0, 0.0),
        dphi: Vector2::new(6.0, -2.5),
    };
    let energy = |s: &State| params.kinetic_energy(&s.q, &params.qdot(s));
    let e0 = energy(&st);
    let mut x = st.to_vector();
    let dt = 1e-3;
    let mut worst: f64 = 0.0;
    for i in 0..10_000 {
        x = rk4_step(&plant, i as f64 * dt, &x, &Vector2::zeros(), dt);
        st = State::from_vector(&x);
        worst = worst.max(((energy(&st) - e0) / e0).abs());
    }
    assert!(worst < 1e-6, "relative energy drift {worst}");
    // The vehicle did move and turn (the test is not vacuous).
    assert!((st.q[2] - 0.4).abs() > 1.0);
}

#[test]
fn viscous_disturbance_dissipates_energy() {
    let params = DiffDriveParams::default();
    let plant = Plant {
        params,
        disturbance: Disturbance::paper(),
    };
    let st = State {
        q: Vector5::zeros(),
        dphi: Vector2::new(5.0, 5.0),
    };
    let energy = |s: &State| params.kinetic_energy(&s.q, &params.qdot(s));
    let mut x = st.to_vector();
    for i in 0..1000 {
        x = rk4_step(&plant, i as f64 * 1e-3, &x, &Vector2::zeros(), 1e-3);
    }
    assert!(energy(&State::from_vector(&x)) < 0.9 * energy(&st));
}
