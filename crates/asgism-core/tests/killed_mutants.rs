//! Tests written for mutants that `cargo mutants` (issue 18) left alive in
//! `control/asg_ism.rs`, and for hand-applied mutants of `output.rs` and `cost.rs` that
//! the finite-difference tests cannot see: each test names the mutants it kills (each
//! was applied by hand once and made the test fail). The run, its command and the list
//! of survivors are in ARCHITECTURE.md, "How we know the tests can fail".

use asgism_core::{
    AsgIsm, AsgIsmParams, ControlError, Controller, Cost, DiffDriveParams, FullState, LookAhead,
    Obstacle, Penalty, PenaltyCost, SlidingOutput, State, Subgradient, Switching,
};
use nalgebra::{Matrix2, SVector, Vector2, Vector5};

fn params(rho: f64) -> AsgIsmParams {
    AsgIsmParams {
        theta: 0.1,
        rho,
        rho0: 1.0,
        f_plus: 10.0,
        switching: Switching::Sign,
    }
}

fn penalties() -> [Penalty; 2] {
    [
        Penalty {
            obstacle: Obstacle::Ellipse {
                center: Vector2::new(-2.0, 3.0),
                a: Matrix2::new(1.0, 0.2, 0.2, 0.5),
                chi: 0.0,
            },
            mu: 1.0,
            eps: 0.1,
        },
        Penalty {
            obstacle: Obstacle::Ellipse {
                center: Vector2::new(3.0, -1.0),
                a: Matrix2::new(0.5, 0.0, 0.0, 2.0),
                chi: 0.0,
            },
            mu: 2.0,
            eps: 0.2,
        },
    ]
}

/// A smooth made-up measured trajectory (the law is a function of the measurement).
fn measured(t: f64) -> State {
    State {
        q: Vector5::new(
            -8.0 + 2.0 * t,
            -5.0 + 1.5 * t + 0.2 * (2.0 * t).sin(),
            0.7 * (1.1 * t).sin(),
            4.0 * t,
            3.0 * t,
        ),
        dphi: Vector2::new(4.0 + (2.0 * t).cos(), 2.5 - (0.6 * t).sin()),
    }
}

/// `sliding(t, δ, δ̇)` (36) with the controller's own offset is the `s_t` the last
/// update reported, for both outputs, at `t > 0` where `η` and `∫a` both count.
/// Kills the `sliding` mutants (each `+` → `-`, each `/` → `*`): nothing else calls it.
fn sliding_is_the_reported_s<O: SlidingOutput<N>, const N: usize>(
    output: O,
    weights: SVector<f64, N>,
    target: SVector<f64, N>,
) {
    let goal = Vector2::new(8.0, 13.0);
    let cost = PenaltyCost::new(weights, goal, penalties());
    let mut c = AsgIsm::new(
        params(0.01),
        DiffDriveParams::default(),
        output,
        cost,
        target,
    );
    c.reset(0.0, &measured(0.0));
    let mut checked = 0;
    for k in 0..200 {
        let t = 0.01 * k as f64;
        let meas = measured(t);
        c.update(t, &meas).unwrap();
        let (delta, ddelta) = c.offset(&meas);
        let s = c.sliding(t, &delta, &ddelta);
        let d = c.diagnostics();
        for i in 0..N {
            assert!(
                (s[i] - d.s[i]).abs() <= 1e-12 * (1.0 + d.s[i].abs()),
                "t = {t}, s[{i}] = {} vs reported {}",
                s[i],
                d.s[i]
            );
        }
        if k > 0 && c.integral().norm() > 1e-3 && c.eta().norm() > 1e-3 {
            checked += 1;
        }
    }
    assert!(checked > 100, "η and ∫a must both be non-zero: {checked}");
}

#[test]
fn sliding_is_the_sliding_variable_of_the_last_update() {
    sliding_is_the_reported_s(
        FullState,
        Vector5::new(1.0, 1.0, 0.0, 0.0, 0.0),
        Vector5::new(8.0, 13.0, 0.0, 0.0, 0.0),
    );
    sliding_is_the_reported_s(
        LookAhead { l: 0.3 },
        Vector2::new(1.0, 1.0),
        Vector2::new(8.0, 13.0),
    );
}

/// The names written into files. Kills `name -> ""` and `name -> "xyzzy"` of both outputs.
#[test]
fn output_names_are_the_file_names() {
    assert_eq!(FullState.name(), "full-state");
    assert_eq!(LookAhead { l: 0.3 }.name(), "look-ahead");
}

/// `SIGN` with `sign 0 = 0` and `sat(v/φ)`, by value. Kills `Switching::apply -> 0/1/-1`,
/// the `/` → `*`/`%` and the deleted `-` of `clamp(-1, 1)`, and `sign`'s `>` → `>=`,
/// `<` → `<=`.
#[test]
fn switching_functions_by_value() {
    let sign = Switching::Sign;
    assert_eq!(sign.apply(2.5), 1.0);
    assert_eq!(sign.apply(-0.3), -1.0);
    assert_eq!(sign.apply(0.0), 0.0);
    let sat = Switching::Saturation { width: 2.0 };
    assert_eq!(sat.apply(1.0), 0.5);
    assert_eq!(sat.apply(-1.5), -0.75);
    assert_eq!(sat.apply(7.0), 1.0);
    assert_eq!(sat.apply(-7.0), -1.0);
    assert_eq!(sat.apply(0.0), 0.0);
}

/// At `δ_i = 0` the goal term's subgradient is `f_i sign 0 = 0` (the choice of (50)).
/// Kills `sign`'s `>` → `>=` and `<` → `<=` through the cost.
#[test]
fn subgradient_is_zero_where_an_offset_component_is_zero() {
    let c = PenaltyCost::new(Vector5::new(1.0, 2.0, 3.0, 0.5, 1.0), Vector2::zeros(), []);
    let a = c.subgradient(&Vector5::new(0.0, -1.0, 0.0, 2.0, 0.0));
    assert_eq!(a, Vector5::new(0.0, -2.0, 0.0, 0.5, 0.0));
}

/// `F` from `value_and_subgradient` is `value`, with penalties. Kills the `+=` → `-=`/`*=`
/// mutants of the accumulated `F` (only the diagnostics read it).
#[test]
fn value_and_subgradient_has_the_value() {
    let c = PenaltyCost::new(
        Vector5::new(1.0, 1.0, 0.2, 0.0, 0.1),
        Vector2::new(1.0, 2.0),
        penalties(),
    );
    for k in 0..100 {
        let x = -6.0 + 0.12 * k as f64;
        let d = Vector5::new(x, 0.5 * x - 1.0, 0.3 * x, -x, 1.0 - 0.2 * x);
        let (f, a) = c.value_and_subgradient(&d);
        assert!((f - c.value(&d)).abs() <= 1e-12 * f.abs(), "δ = {d:?}");
        assert_eq!(a, c.subgradient(&d));
    }
}

/// The penalties are evaluated at `p = (δ₁, δ₂) + p*` (the absolute position), not
/// relative to the goal: at the centre of an obstacle of level `h = [g]_+ = 0` the
/// penalty is its maximum `μ/ε`. Kills `position`'s `+` → `-` (value and subgradient
/// would agree with each other, so the finite-difference tests cannot see it).
#[test]
fn penalties_are_evaluated_at_the_absolute_position() {
    let goal = Vector2::new(8.0, 13.0);
    let pens = penalties();
    let c = PenaltyCost::new(Vector2::new(0.0, 0.0), goal, pens);
    for pen in &pens {
        let Obstacle::Ellipse { center, .. } = pen.obstacle else {
            unreachable!()
        };
        let delta = center - goal;
        assert_eq!(c.position(&delta), center);
        let f = c.value(&delta);
        let own = pen.mu / pen.eps;
        assert!(f >= own && f < own + 0.2, "F = {f}, μ/ε = {own}");
    }
}

/// Right after a reset the diagnostics already carry the output's dimension (and a
/// zero `s`). Kills "delete field n from struct Diagnostics expression" in `reset`.
#[test]
fn diagnostics_after_reset_have_the_dimension() {
    let goal = Vector2::new(8.0, 13.0);
    let mut c5 = AsgIsm::new(
        params(0.01),
        DiffDriveParams::default(),
        FullState,
        PenaltyCost::new(Vector5::new(1.0, 1.0, 0.0, 0.0, 0.0), goal, penalties()),
        Vector5::new(8.0, 13.0, 0.0, 0.0, 0.0),
    );
    let mut c2 = AsgIsm::new(
        params(0.0),
        DiffDriveParams::default(),
        LookAhead { l: 0.3 },
        PenaltyCost::new(Vector2::new(1.0, 1.0), goal, penalties()),
        goal,
    );
    // A stale update first, so that reset has something to clear.
    c5.update(0.3, &measured(0.3)).unwrap();
    c2.update(0.3, &measured(0.3)).unwrap();
    c5.reset(0.0, &measured(0.0));
    c2.reset(0.0, &measured(0.0));
    assert_eq!(c5.diagnostics().n, 5);
    assert_eq!(c2.diagnostics().n, 2);
    assert_eq!(c5.diagnostics().s, [0.0; 5]);
    assert_eq!(c2.diagnostics().gain, 0.0);
}

/// The printed `(JJᵀ + ρI)⁻¹` does not exist for the full-state output (rank 2 in R⁵)
/// with `ρ = 0`: the law refuses, although its 2×2 form could be evaluated. Kills
/// `rho <= 0.0` → `rho < 0.0` (and `N > 2` → `N < 2`/`N == 2`).
#[test]
fn full_state_with_rho_zero_is_singular() {
    let goal = Vector2::new(8.0, 13.0);
    let mut c = AsgIsm::new(
        params(0.0),
        DiffDriveParams::default(),
        FullState,
        PenaltyCost::new(Vector5::new(1.0, 1.0, 0.0, 0.0, 0.0), goal, penalties()),
        Vector5::new(8.0, 13.0, 0.0, 0.0, 0.0),
    );
    c.reset(0.0, &measured(0.0));
    assert_eq!(c.update(0.0, &measured(0.0)), Err(ControlError::Singular));
    c.params.rho = 0.01;
    assert!(c.update(0.01, &measured(0.01)).is_ok());
}

fn look_ahead_update(l: f64, model: DiffDriveParams) -> Result<Vector2<f64>, ControlError> {
    let goal = Vector2::new(8.0, 13.0);
    let mut c = AsgIsm::new(
        params(0.0),
        model,
        LookAhead { l },
        PenaltyCost::new(Vector2::new(1.0, 1.0), goal, penalties()),
        goal,
    );
    c.reset(0.0, &measured(0.0));
    c.update(0.0, &measured(0.0))?;
    c.update(0.05, &measured(0.05))
}

/// The look-ahead output with `ℓ = 0` (exactly singular `J`) and `ℓ = 10⁻⁸` (singular
/// to working precision: `det G / (tr G)² ≈ 4·10⁻¹⁵ < 10⁻¹⁴`, yet `det G ≈ 8·10⁻²⁰` is well above its rounding error) and `ρ = 0` is `Singular`, not a
/// huge or non-finite torque. Kills the mutants of `solve_shifted`'s determinant
/// (`-` → `+`) and of its scale (`+` → `-`/`*`).
#[test]
fn singular_look_ahead_is_reported_singular() {
    let m = DiffDriveParams::default();
    assert_eq!(look_ahead_update(0.0, m), Err(ControlError::Singular));
    assert_eq!(look_ahead_update(1e-8, m), Err(ControlError::Singular));
    assert!(look_ahead_update(0.3, m).is_ok());
}

/// The singularity test of `solve_shifted` is relative to the size of the matrix: a
/// vehicle with tiny wheels (`R = 10⁻⁴` m, so `G = JᵀJ ~ 10⁻⁸` and `det G ~ 10⁻¹⁷`) is
/// well conditioned and gets a finite torque. Kills the mutants that turn the threshold
/// `10⁻¹⁴·scale²` into an absolute one (`*` → `/`, `*` → `+`).
#[test]
fn singularity_test_is_scale_free() {
    let m = DiffDriveParams {
        r: 1e-4,
        ..DiffDriveParams::default()
    };
    let tau = look_ahead_update(0.3, m).expect("well conditioned");
    assert!(tau.iter().all(|t| t.is_finite()));
}
