//! Cross-check of the reduction (22) → (28): the full constrained Euler–Lagrange
//! equations in `q`, with the multipliers `λ` solved at every evaluation and no use of
//! `S(q)`:
//!
//! ```text
//! M(q) q̈ + V(q, q̇) q̇ = B τ + F − Λᵀ(q) λ,      Λ(q) q̇ = 0   (22), (11)
//! ```
//!
//! Differentiating the constraint, `Λ q̈ + Λ̇ q̇ = 0`, so at every evaluation
//!
//! ```text
//! [ M   Λᵀ ] [ q̈ ]   [ Bτ + F − V q̇ ]
//! [ Λ   0  ] [ λ  ] = [ −Λ̇ q̇        ].
//! ```
//!
//! No constraint stabilisation is applied: the drift of `‖Λ(q) q̇‖` is reported.

use asgism_core::DiffDriveParams;
use nalgebra::{SMatrix, SVector, Vector2, Vector5};

/// Full state `(q, q̇)` ∈ R¹⁰.
pub type FullVector = SVector<f64, 10>;

/// `(q̇, q̈)` of the constrained equations (22) with torque `tau` and generalised
/// force `force` (in `q` coordinates).
pub fn constrained_derivative(
    p: &DiffDriveParams,
    x: &FullVector,
    tau: &Vector2<f64>,
    force: &Vector5<f64>,
) -> FullVector {
    let q: Vector5<f64> = x.fixed_rows::<5>(0).into_owned();
    let qd: Vector5<f64> = x.fixed_rows::<5>(5).into_owned();
    let m = p.mass_matrix(&q);
    let v = p.velocity_matrix(&q, &qd);
    let lam = p.lambda(&q);
    let (s, c) = q[2].sin_cos();
    let w = qd[2];
    // Λ̇ q̇: only the θ-dependent entries of (12) change.
    let lam_dot = SMatrix::<f64, 3, 5>::new(
        -c * w,
        -s * w,
        0.0,
        0.0,
        0.0, //
        -s * w,
        c * w,
        0.0,
        0.0,
        0.0, //
        -s * w,
        c * w,
        0.0,
        0.0,
        0.0,
    );
    let mut kkt = SMatrix::<f64, 8, 8>::zeros();
    kkt.fixed_view_mut::<5, 5>(0, 0).copy_from(&m);
    kkt.fixed_view_mut::<5, 3>(0, 5).copy_from(&lam.transpose());
    kkt.fixed_view_mut::<3, 5>(5, 0).copy_from(&lam);
    let mut rhs = SVector::<f64, 8>::zeros();
    rhs.fixed_rows_mut::<5>(0)
        .copy_from(&(p.input_matrix() * tau + force - v * qd));
    rhs.fixed_rows_mut::<3>(5).copy_from(&(-(lam_dot * qd)));
    let sol = kkt
        .lu()
        .solve(&rhs)
        .unwrap_or_else(|| SVector::from_element(f64::NAN));
    let mut out = FullVector::zeros();
    out.fixed_rows_mut::<5>(0).copy_from(&qd);
    out.fixed_rows_mut::<5>(5)
        .copy_from(&sol.fixed_rows::<5>(0));
    out
}

/// One sample of the cross-check.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CrossSample {
    /// Time (s).
    pub t: f64,
    /// `q` from the reduced model (28).
    pub q_reduced: Vector5<f64>,
    /// `q` from the constrained model (22).
    pub q_full: Vector5<f64>,
    /// `‖Λ(q) q̇‖` along the reduced model (q̇ = S φ̇).
    pub residual_reduced: f64,
    /// `‖Λ(q) q̇‖` along the constrained model.
    pub residual_full: f64,
}

/// Integrates both models with RK4 of step `dt` under the same held torques
/// `torque(t_k)` from the same initial state at rest (or moving with wheel rates
/// `dphi0`), without disturbance, and samples every `every` steps.
pub fn cross_check(
    p: &DiffDriveParams,
    q0: Vector5<f64>,
    dphi0: Vector2<f64>,
    torque: impl Fn(f64) -> Vector2<f64>,
    duration: f64,
    dt: f64,
    every: usize,
) -> Vec<CrossSample> {
    use asgism_core::{Disturbance, Plant, State};
    let plant = Plant {
        params: *p,
        disturbance: Disturbance::None,
    };
    let st0 = State { q: q0, dphi: dphi0 };
    let mut xr = st0.to_vector();
    let mut xf = FullVector::zeros();
    xf.fixed_rows_mut::<5>(0).copy_from(&q0);
    xf.fixed_rows_mut::<5>(5).copy_from(&p.qdot(&st0));
    let n = (duration / dt).round() as usize;
    let zero = Vector5::zeros();
    let mut out = Vec::new();
    for i in 0..=n {
        let t = i as f64 * dt;
        if i % every.max(1) == 0 || i == n {
            let sr = State::from_vector(&xr);
            let qf: Vector5<f64> = xf.fixed_rows::<5>(0).into_owned();
            let qdf: Vector5<f64> = xf.fixed_rows::<5>(5).into_owned();
            out.push(CrossSample {
                t,
                q_reduced: sr.q,
                q_full: qf,
                residual_reduced: (p.lambda(&sr.q) * p.qdot(&sr)).norm(),
                residual_full: (p.lambda(&qf) * qdf).norm(),
            });
        }
        if i == n {
            break;
        }
        let tau = torque(t);
        xr = crate::integrate::rk4_step(&plant, t, &xr, &tau, dt);
        let f = |x: &FullVector| constrained_derivative(p, x, &tau, &zero);
        let k1 = f(&xf);
        let k2 = f(&(xf + 0.5 * dt * k1));
        let k3 = f(&(xf + 0.5 * dt * k2));
        let k4 = f(&(xf + dt * k3));
        xf += (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    out
}
