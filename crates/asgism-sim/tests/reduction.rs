//! The reduced model (28) and the full constrained Euler–Lagrange equations (22) with
//! multipliers solved at every evaluation give the same trajectory under the same
//! torques, to integration accuracy, and both keep the non-holonomic constraints
//! `Λ(q) q̇ = 0` (eq. (11)).

use asgism_core::DiffDriveParams;
use asgism_sim::constrained::cross_check;
use nalgebra::{Vector2, Vector5};

#[test]
fn constrained_and_reduced_models_agree() {
    let p = DiffDriveParams {
        d: 0.1,
        ..DiffDriveParams::default()
    };
    // Held torques that make the vehicle accelerate, turn both ways and brake.
    let torque = |t: f64| Vector2::new(0.6 * (0.7 * t).sin() + 0.2, 0.5 * (1.3 * t).cos() - 0.1);
    let run = cross_check(
        &p,
        Vector5::new(-8.0, -5.0, 0.3, 0.0, 0.0),
        Vector2::new(2.0, 1.0),
        torque,
        10.0,
        1e-3,
        100,
    );
    let mut worst_pos: f64 = 0.0;
    let mut worst_res_full: f64 = 0.0;
    let mut worst_res_red: f64 = 0.0;
    for s in &run {
        worst_pos = worst_pos.max((s.q_reduced - s.q_full).abs().max());
        worst_res_full = worst_res_full.max(s.residual_full);
        worst_res_red = worst_res_red.max(s.residual_reduced);
    }
    assert!(worst_pos < 1e-7, "max |q_reduced − q_full| = {worst_pos}");
    assert!(
        worst_res_red < 1e-12,
        "reduced constraint residual {worst_res_red}"
    );
    assert!(
        worst_res_full < 1e-7,
        "constrained-model residual drift {worst_res_full}"
    );
    // Not vacuous: the vehicle moved and turned.
    let last = run.last().unwrap();
    assert!((last.q_full.xy() - Vector2::new(-8.0, -5.0)).norm() > 1.0);
    assert!((last.q_full[2] - 0.3).abs() > 0.5);
}

/// The comparison is sensitive: two models that differ only in `d` (which enters `M`
/// through `m_c d`, the entry erratum E1 corrects) separate by millimetres in 5 s.
#[test]
fn cross_check_separates_models_that_differ_in_d() {
    let p = DiffDriveParams {
        d: 0.1,
        ..DiffDriveParams::default()
    };
    let q = DiffDriveParams { d: 0.3, ..p };
    let torque = |t: f64| Vector2::new(0.6 * (0.7 * t).sin() + 0.2, 0.5 * (1.3 * t).cos() - 0.1);
    let a = cross_check(
        &p,
        Vector5::zeros(),
        Vector2::new(2.0, 1.0),
        torque,
        5.0,
        1e-3,
        5000,
    );
    let b = cross_check(
        &q,
        Vector5::zeros(),
        Vector2::new(2.0, 1.0),
        torque,
        5.0,
        1e-3,
        5000,
    );
    assert!(
        (a.last().unwrap().q_full - b.last().unwrap().q_full)
            .abs()
            .max()
            > 1e-3
    );
}
