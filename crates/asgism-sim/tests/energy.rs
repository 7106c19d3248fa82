//! With no torque and no friction the reduced dynamics (28) conserve kinetic energy:
//! `V̄` is skew-symmetric and `D` constant, so `d/dt ½φ̇ᵀDφ̇ = −φ̇ᵀV̄φ̇ = 0`. The RK4
//! integrator must keep `T` constant over 10 s to what it justifies (below). Any
//! skew-symmetric `V̄` conserves `T`, so a second test checks its magnitude: along a
//! trajectory integrated under torque, the Lagrangian identity `Sᵀ(M q̈ + V q̇) = τ`
//! (eq. (22) projected by `Sᵀ`, `SᵀB = I`, `SᵀΛᵀ = 0`) with `q̇, q̈` taken by finite
//! differences of the integrated positions, not from the reduced model.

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
    // What RK4 justifies: its error is O(h⁴). The same 10⁴ steps at h = 4 ms and 16 ms
    // drift by 8.7e-13 and 2.1e-10 (over 40 s and 160 s); scaled to h = 1 ms over 10 s
    // the truncation part is ~1e-15, below the rounding of 10⁴ steps (~1e-14; measured
    // 7.5e-15). 1e-12 keeps a factor 100 above that and catches a non-skew part of V̄
    // that a 1e-6 tolerance let through.
    assert!(worst < 1e-12, "relative energy drift {worst}");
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

/// `Sᵀ(M q̈ + V q̇) = τ` along an RK4 trajectory under a constant torque (constant, so
/// that q̈ is smooth across the zero-order-hold steps), with `q̇` and `q̈` by central
/// differences of the integrated `q`: a `V̄` of the wrong magnitude (or sign) in the
/// reduced model (28) bends the trajectory away from the Euler–Lagrange equations.
#[test]
fn lagrangian_identity_holds_along_a_trajectory_with_torque() {
    let params = DiffDriveParams {
        d: 0.1,
        ..DiffDriveParams::default()
    };
    let plant = Plant {
        params,
        disturbance: Disturbance::None,
    };
    let tau = Vector2::new(0.35, -0.15);
    let dt = 1e-3;
    let mut x = State {
        q: Vector5::new(-1.0, 2.0, 0.3, 0.0, 0.0),
        dphi: Vector2::new(4.0, 1.0),
    }
    .to_vector();
    let mut qs: Vec<Vector5<f64>> = vec![State::from_vector(&x).q];
    for i in 0..3000 {
        x = rk4_step(&plant, i as f64 * dt, &x, &tau, dt);
        qs.push(State::from_vector(&x).q);
    }
    let mut worst: f64 = 0.0;
    let mut vbar_term: f64 = 0.0;
    for k in (100..2900).step_by(250) {
        let q = qs[k];
        let qd = (qs[k + 1] - qs[k - 1]) / (2.0 * dt);
        let qdd = (qs[k + 1] - 2.0 * qs[k] + qs[k - 1]) / (dt * dt);
        let s = params.s(&q);
        let lhs =
            s.transpose() * (params.mass_matrix(&q) * qdd + params.velocity_matrix(&q, &qd) * qd);
        worst = worst.max((lhs - tau).abs().max());
        let dphi = Vector2::new(qd[3], qd[4]);
        vbar_term = vbar_term.max((params.v_bar(&dphi) * dphi).abs().max());
    }
    // Central differences at h = 1 ms: truncation ~h²·|q⁗|/12 ≈ 1e-6, rounding of the
    // second difference ~1e-16·|q|/h² ≈ 1e-9 (measured below 1e-5 N m).
    assert!(worst < 1e-4, "Sᵀ(M q̈ + V q̇) − τ reaches {worst} N m");
    // Not vacuous: the V̄ term is far above the tolerance (a 10 % error in its magnitude
    // would show).
    assert!(vbar_term > 0.05, "V̄ φ̇ only reaches {vbar_term} N m");
}
