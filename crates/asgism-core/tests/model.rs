//! Physics of the vehicle model (section 4 of the seed paper).
//!
//! The kinetic energy is computed here independently of `M(q)`, from the positions the
//! text defines (centre of mass C at `A + d(cos θ, sin θ)`, right/left wheel centres at
//! `A ± L(sin θ, −cos θ)`) and point velocities by finite differences. The model must
//! satisfy: the non-holonomic constraints annihilate the admissible velocities
//! (`Λ S = 0`, eq. (25)); `M` is the Hessian of `T` in `q̇`; `M q̈ + V q̇` equals the
//! Lagrangian expression `d/dt ∂T/∂q̇ − ∂T/∂q` (eq. (21)); `D = SᵀMS` and
//! `V̄ = Sᵀ(MṠ + VS)` (eq. (29)) agree with their closed forms.

use asgism_core::vehicle::DiffDriveParams;
use nalgebra::{Matrix5, Vector2, Vector5};
use proptest::prelude::*;

fn points(p: &DiffDriveParams, q: &Vector5<f64>) -> [Vector2<f64>; 3] {
    let (s, c) = q[2].sin_cos();
    let a = Vector2::new(q[0], q[1]);
    [
        a + p.d * Vector2::new(c, s),  // centre of mass C
        a + p.l * Vector2::new(s, -c), // right wheel
        a - p.l * Vector2::new(s, -c), // left wheel
    ]
}

/// T from the definitions of section 4.1.3, velocities by central differences.
fn kinetic_energy_independent(p: &DiffDriveParams, q: &Vector5<f64>, qd: &Vector5<f64>) -> f64 {
    let h = 1e-5;
    let plus = points(p, &(q + h * qd));
    let minus = points(p, &(q - h * qd));
    let v: Vec<f64> = (0..3)
        .map(|k| ((plus[k] - minus[k]) / (2.0 * h)).norm_squared())
        .collect();
    let w = qd[2];
    0.5 * p.m_c * v[0]
        + 0.5 * p.i_c * w * w
        + 0.5 * p.m_w * (v[1] + v[2])
        + p.i_m * w * w
        + 0.5 * p.i_w * (qd[3] * qd[3] + qd[4] * qd[4])
}

/// The proptest seed of this file (fixed, so every run draws the same cases).
const SEED: u64 = 0x5eed_30de;

fn q_strategy() -> impl Strategy<Value = Vector5<f64>> {
    proptest::array::uniform5(-10.0f64..10.0).prop_map(Vector5::from)
}

proptest! {
    // A fixed seed (issue 25): the same draws on every run.
    #![proptest_config(ProptestConfig {
        rng_seed: proptest::test_runner::RngSeed::Fixed(SEED),
        ..ProptestConfig::default()
    })]

    #[test]
    fn constraints_annihilate_admissible_velocities(q in q_strategy()) {
        let p = DiffDriveParams::default();
        let ls = p.lambda(&q) * p.s(&q);
        prop_assert!(ls.abs().max() < 1e-14, "Λ S = {ls}");
    }
}

/// Erratum E3: the rolling constraints derived from the wheel positions themselves
/// (right wheel at `A + L(sin θ, −cos θ)`, to the right of the heading): the axle
/// midpoint does not slip sideways, and each wheel centre moves along the heading at
/// `R φ̇` of its own wheel. Their rows, linear in `q̇` and found by finite differences
/// of the positions, must be the rows of `Λ(q)` (12), and annihilate `S(q)` (24). A
/// model that swapped left and right in both `Λ` and `S` keeps `Λ S = 0` but fails here.
#[test]
fn constraints_follow_from_the_wheel_positions() {
    let p = DiffDriveParams::default();
    for q in [
        Vector5::new(0.3, -2.0, 0.7, 1.0, -4.0),
        Vector5::new(-1.0, 5.0, -2.4, 0.0, 0.3),
        Vector5::new(4.0, 1.0, 3.0, -2.0, 2.0),
    ] {
        let (sn, cs) = f64::sin_cos(q[2]);
        let heading = Vector2::new(cs, sn);
        let normal = Vector2::new(-sn, cs);
        // The constraint functions at velocity q̇, from point velocities.
        let constraints = |qd: &Vector5<f64>| -> [f64; 3] {
            let h = 1e-6;
            let plus = points(&p, &(q + h * qd));
            let minus = points(&p, &(q - h * qd));
            let v = |k: usize| (plus[k] - minus[k]) / (2.0 * h);
            let va = Vector2::new(qd[0], qd[1]);
            [
                va.dot(&normal),
                v(1).dot(&heading) - p.r * qd[3],
                v(2).dot(&heading) - p.r * qd[4],
            ]
        };
        let lambda = p.lambda(&q);
        for k in 0..5 {
            let e = Vector5::from_fn(|r, _| if r == k { 1.0 } else { 0.0 });
            let c = constraints(&e);
            for (row, want) in c.iter().enumerate() {
                assert!(
                    (lambda[(row, k)] - want).abs() < 1e-8,
                    "q = {q}: Λ[{row}][{k}] = {} but the wheel positions give {want}",
                    lambda[(row, k)]
                );
            }
        }
        let s = p.s(&q);
        for w in 0..2 {
            let c = constraints(&s.column(w).into_owned());
            assert!(
                c.iter().all(|v| v.abs() < 1e-8),
                "q = {q}: column {w} of S violates the rolling constraints: {c:?}"
            );
        }
    }
}

#[test]
fn mass_matrix_is_the_hessian_of_kinetic_energy() {
    let p = DiffDriveParams {
        d: 0.08,
        ..DiffDriveParams::default()
    };
    for q in [
        Vector5::new(0.3, -2.0, 0.7, 1.0, -4.0),
        Vector5::new(-1.0, 5.0, -2.4, 0.0, 0.3),
    ] {
        let qd0 = Vector5::new(0.4, -0.3, 1.1, 2.0, -1.0);
        // T is quadratic in q̇, so a large step is exact up to the inner differences.
        let h = 0.1;
        let mut hess = Matrix5::zeros();
        for i in 0..5 {
            for j in 0..5 {
                let e = |k: usize| Vector5::from_fn(|r, _| if r == k { h } else { 0.0 });
                let t = |v: Vector5<f64>| kinetic_energy_independent(&p, &q, &v);
                hess[(i, j)] = (t(qd0 + e(i) + e(j)) - t(qd0 + e(i) - e(j)) - t(qd0 - e(i) + e(j))
                    + t(qd0 - e(i) - e(j)))
                    / (4.0 * h * h);
            }
        }
        let m = p.mass_matrix(&q);
        assert!((hess - m).abs().max() < 1e-7, "Hessian\n{hess}\nM\n{m}");
    }
}

/// The printed M (below eq. (22)) has `−md cos θ` in entry (2,3) and `m d` for `m_c d`:
/// it is not the Hessian of T (erratum E1).
#[test]
fn printed_mass_matrix_is_not_the_hessian() {
    let p = DiffDriveParams::default();
    let q = Vector5::new(0.0, 0.0, 0.7, 0.0, 0.0);
    let mut printed = p.mass_matrix(&q);
    let (s, c) = q[2].sin_cos();
    let md = p.total_mass() * p.d;
    printed[(0, 2)] = -md * s;
    printed[(2, 0)] = -md * s;
    printed[(1, 2)] = -md * c;
    printed[(2, 1)] = -md * c;
    let qd = Vector5::new(0.0, 1.0, 1.0, 0.0, 0.0);
    let t_true = kinetic_energy_independent(&p, &q, &qd);
    let t_printed = 0.5 * qd.dot(&(printed * qd));
    assert!((t_true - 0.5 * qd.dot(&(p.mass_matrix(&q) * qd))).abs() < 1e-9);
    assert!(
        (t_true - t_printed).abs() > 0.1,
        "the printed M should disagree with T"
    );
}

#[test]
fn lagrangian_identity_holds_along_a_trajectory() {
    let p = DiffDriveParams {
        d: 0.1,
        ..DiffDriveParams::default()
    };
    // An arbitrary smooth curve q(t) (the identity does not need the constraints).
    let amp = [1.0, -0.7, 2.0, 3.0, -1.5];
    let om = [0.9, 1.3, 0.7, 2.1, 1.7];
    let ph = [0.1, 0.5, -0.3, 0.0, 1.0];
    let q = |t: f64| Vector5::from_fn(|i, _| amp[i] * (om[i] * t + ph[i]).sin());
    let qd = |t: f64| Vector5::from_fn(|i, _| amp[i] * om[i] * (om[i] * t + ph[i]).cos());
    let qdd = |t: f64| Vector5::from_fn(|i, _| -amp[i] * om[i] * om[i] * (om[i] * t + ph[i]).sin());
    let h = 1e-5;
    let e = |k: usize| Vector5::from_fn(|r, _| if r == k { h } else { 0.0 });
    let dt_dqd = |qq: &Vector5<f64>, vv: &Vector5<f64>| {
        Vector5::from_fn(|k, _| {
            (p.kinetic_energy(qq, &(vv + e(k))) - p.kinetic_energy(qq, &(vv - e(k)))) / (2.0 * h)
        })
    };
    for t in [0.0, 0.4, 1.7, 3.2] {
        let ht = 1e-4;
        let ddt = (dt_dqd(&q(t + ht), &qd(t + ht)) - dt_dqd(&q(t - ht), &qd(t - ht))) / (2.0 * ht);
        let dt_dq = Vector5::from_fn(|k, _| {
            (kinetic_energy_independent(&p, &(q(t) + e(k)), &qd(t))
                - kinetic_energy_independent(&p, &(q(t) - e(k)), &qd(t)))
                / (2.0 * h)
        });
        let lhs = ddt - dt_dq;
        let rhs = p.mass_matrix(&q(t)) * qdd(t) + p.velocity_matrix(&q(t), &qd(t)) * qd(t);
        assert!(
            (lhs - rhs).abs().max() < 2e-3,
            "t = {t}: Lagrange {lhs} vs M q̈ + V q̇ {rhs}"
        );
    }
}

#[test]
fn reduced_matrices_match_closed_forms() {
    let p = DiffDriveParams {
        d: 0.07,
        ..DiffDriveParams::default()
    };
    for (q, dphi) in [
        (
            Vector5::new(0.3, -2.0, 0.7, 1.0, -4.0),
            Vector2::new(3.0, -1.0),
        ),
        (
            Vector5::new(1.0, 1.0, -2.9, 0.0, 0.0),
            Vector2::new(-0.5, 6.0),
        ),
    ] {
        let s = p.s(&q);
        let m = p.mass_matrix(&q);
        let qd = s * dphi;
        let d = s.transpose() * m * s;
        assert!((d - p.d_matrix()).abs().max() < 1e-14);
        let vbar = s.transpose() * (m * p.s_dot(&q, &dphi) + p.velocity_matrix(&q, &qd) * s);
        assert!(
            (vbar - p.v_bar(&dphi)).abs().max() < 1e-13,
            "{vbar} vs {}",
            p.v_bar(&dphi)
        );
        // B̄ = SᵀB = I (eq. (29)) with the torques on the wheel angles.
        assert!(
            (s.transpose() * p.input_matrix() - nalgebra::Matrix2::identity())
                .abs()
                .max()
                < 1e-15
        );
    }
}

/// The printed B (identity in the x, y rows) gives SᵀB ≠ I, contradicting (29) (erratum E2).
#[test]
fn printed_input_matrix_contradicts_b_bar() {
    let p = DiffDriveParams::default();
    let q = Vector5::new(0.0, 0.0, 0.3, 0.0, 0.0);
    let mut b = nalgebra::Matrix5x2::zeros();
    b[(0, 0)] = 1.0;
    b[(1, 1)] = 1.0;
    let sb = p.s(&q).transpose() * b;
    assert!((sb - nalgebra::Matrix2::identity()).abs().max() > 0.5);
}

proptest! {
    // A fixed seed (issue 25): the same draws on every run.
    #![proptest_config(ProptestConfig {
        rng_seed: proptest::test_runner::RngSeed::Fixed(SEED),
        ..ProptestConfig::default()
    })]

    #[test]
    fn reduced_inertia_is_symmetric_positive_definite(
        m_c in 0.1f64..100.0, m_w in 0.01f64..10.0, i_c in 0.001f64..10.0, i_w in 0.0001f64..1.0,
        i_m in 0.0001f64..1.0, d in -0.5f64..0.5, l in 0.01f64..1.0, r in 0.01f64..0.5, th in -7.0f64..7.0,
    ) {
        let p = DiffDriveParams { m_c, m_w, i_c, i_w, i_m, d, l, r };
        let q = Vector5::new(0.0, 0.0, th, 0.0, 0.0);
        let s = p.s(&q);
        let dm = s.transpose() * p.mass_matrix(&q) * s;
        prop_assert!((dm - dm.transpose()).abs().max() < 1e-12);
        let e = dm.symmetric_eigenvalues();
        prop_assert!(e.min() > 0.0, "eigenvalues {e}");
    }
}
