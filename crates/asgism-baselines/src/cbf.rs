//! Control-barrier-function safety filter (Ames et al. 2017) over a nominal PD-to-goal
//! law, on the look-ahead point, with a QP per update solved exactly ([`crate::qp`]).
//! A baseline for the ASG-ISM law.
//!
//! # Law
//!
//! The look-ahead point `p` with the computed-torque loop of
//! [`asgism_core::control::look_ahead`] is the double integrator `p̈ = u` (plus the
//! matched disturbance `J D⁻¹ F̄` on the true plant). The nominal input is Khatib's
//! velocity-limited PD law towards the goal `p*`,
//!
//! ```text
//! u_nom = −k_v (ṗ − ν v_d),   v_d = (k_p/k_v)(p* − p),   ν = min(1, v_max/‖v_d‖).
//! ```
//!
//! Every obstacle `j` has a barrier `h_j(p)`, positive outside the obstacle inflated by
//! the margin `m`. Since `p` has relative degree 2 in `u`, the filter imposes the
//! exponential (high-order) CBF condition
//!
//! ```text
//! ḧ_j + k₁ ḣ_j + k₀ h_j ≥ 0,     ḣ_j = ∇h_jᵀ ṗ,   ḧ_j = ṗᵀ∇²h_j ṗ + ∇h_jᵀ u,
//! ```
//!
//! which with `k₁ = α₁ + α₂`, `k₀ = α₁α₂` (`α₁, α₂ > 0`) is the cascade
//! `ψ₁ = ḣ + α₁h ≥ 0`, `ψ̇₁ + α₂ψ₁ ≥ 0`: if `h(0) ≥ 0` and `ψ₁(0) ≥ 0` (true at rest
//! outside the obstacles) then `h ≥ 0` for all time in continuous time with `p̈ = u`.
//! The input is the solution of the QP, solved at every update by enumerating its
//! active sets ([`crate::qp::project`]: two unknowns, so the solution is `u_nom`, a
//! projection onto one constraint's line or the vertex of two; exact up to rounding),
//!
//! ```text
//! u = argmin ‖u − u_nom‖²   s.t.   ∇h_jᵀ u ≥ −ṗᵀ∇²h_j ṗ − k₁ḣ_j − k₀h_j   ∀j,
//!                                  |u_i| ≤ u_max (if u_max > 0),
//! τ = D J⁻¹ (u − J̇φ̇) + V̄ φ̇.
//! ```
//!
//! When `u_nom` already satisfies every constraint it *is* the QP's solution and the
//! solver is skipped. When the QP is infeasible the update fails with
//! [`ControlError::Infeasible`] (the run ends with the status `infeasible`); there is
//! no fallback input. A non-finite constraint gives [`ControlError::NonFinite`]. (Until
//! 2026 the QP was solved by the interior-point solver Clarabel, which stays the
//! oracle of the solver's tests: they agree to 10⁻⁷ on random problems.)
//!
//! ## Barriers
//!
//! The exact signed distance is not smooth enough to differentiate twice cheaply, so
//! the barriers are the obstacles' own quadratic and affine constraint functions:
//!
//! * ellipse `(p − c)ᵀA(p − c) ≤ 1 − χ` (and circle, `A = I/r²`):
//!   `h = (p − c)ᵀ(A/σ²)(p − c) − (1 − χ)`, the forbidden area scaled about its centre by
//!   `σ = 1 + m/b`, `b = √((1 − χ)/λ_max(A))` the smallest semi-axis. The scaled ellipse
//!   contains every point within `m` of the forbidden area (it contains the
//!   forbidden area plus a disc of radius `(σ − 1) b = m`), so `h ≥ 0` keeps at least the
//!   margin; along the major axis it keeps more (`(σ − 1)a`, `a` the largest semi-axis);
//! * convex polygon `{n_iᵀp ≤ b_i − χ}`: `h = max_i (n_iᵀp − b_i + χ)/‖n_i‖ − m`, the
//!   largest face distance, which is a lower bound of the Euclidean distance outside
//!   the polygon. It is piecewise affine; the condition is imposed on the face attaining
//!   the maximum (a non-smooth barrier in the sense of Glotfelter, Cortés, Egerstedt
//!   2017: switching to another face can only increase `h`).
//!
//! `h` is a scale-free choice: multiplying `h_j` by a positive constant leaves its
//! constraint unchanged.
//!
//! The diagnostics report the filter's intervention `‖u − u_nom‖²` (m²/s⁴) as the cost;
//! there is no sliding variable (`n = 0`).
//!
//! # Assumptions
//! `q, φ̇` measured; obstacles known; the start outside every inflated obstacle. The
//! safety guarantee is for `p̈ = u` in continuous time: the zero-order hold and the
//! unknown force `F̄` (not compensated) can make `h` dip below zero by a small amount.
//! Like every QP filter over a goal-seeking law, it can stop in front of an obstacle
//! whose face is normal to the goal direction (a boundary equilibrium).
//!
//! # Requirements on the plant
//! The nominal model [`Cbf::model`]; `ℓ ≠ 0`.
//!
//! # Reference
//! A. D. Ames, X. Xu, J. W. Grizzle, P. Tabuada, "Control barrier function based
//! quadratic programs for safety critical systems", IEEE Trans. Automatic Control
//! 62(8):3861–3876, 2017; Q. Nguyen, K. Sreenath, "Exponential control barrier functions
//! for enforcing high relative-degree safety-critical constraints", American Control
//! Conference 2016; P. Glotfelter, J. Cortés, M. Egerstedt, "Nonsmooth barrier
//! functions with applications to multi-robot systems", IEEE Control Systems Letters
//! 1(2), 2017; J. Nocedal, S. J. Wright, *Numerical Optimization*, 2nd ed., Springer
//! 2006, ch. 16 (the QP's solver); P. J. Goulart, Y. Chen, "Clarabel: an
//! interior-point solver for conic programs with quadratic objectives",
//! arXiv:2405.12762, 2024 (the solver's test oracle).

use crate::qp::{self, QpError};
use asgism_core::control::look_ahead::{kinematics, speed_limited_pd, torque};
use asgism_core::{
    ControlError, Controller, Diagnostics, DiffDriveParams, LookAhead, Obstacle, State,
};
use nalgebra::{Matrix2, Vector2};

/// Tuning of the CBF filter (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CbfParams {
    /// Nominal stiffness `k_p` (s⁻²). Default 1.
    pub kp: f64,
    /// Nominal damping `k_v` (s⁻¹). Default 2.
    pub kv: f64,
    /// Speed limit `v_max` of the nominal law (m/s). Default 1.
    pub v_max: f64,
    /// `k₀` of the CBF condition (s⁻²). Default 1 (`α₁ = α₂ = 1 s⁻¹`).
    pub k0: f64,
    /// `k₁` of the CBF condition (s⁻¹). Default 2.
    pub k1: f64,
    /// Margin `m` by which every obstacle is inflated (m). Default 0.5.
    pub margin: f64,
    /// Bound `u_max` on each component of the look-ahead acceleration (m/s²);
    /// 0 = none. Default 0.
    pub accel_limit: f64,
}

impl CbfParams {
    /// Checks `k_p, k_v, v_max, k₀, k₁ > 0`, `m, u_max ≥ 0` and `k₁² ≥ 4k₀` (real poles
    /// of the cascade), naming the first field that breaks its rule.
    pub fn validate(&self) -> Result<(), asgism_core::params::ParamError> {
        use asgism_core::params::{check, Rule};
        check("kp", self.kp, Rule::Positive)?;
        check("kv", self.kv, Rule::Positive)?;
        check("v_max", self.v_max, Rule::Positive)?;
        check("k0", self.k0, Rule::Positive)?;
        check("k1", self.k1, Rule::Positive)?;
        check("margin", self.margin, Rule::NonNegative)?;
        check("accel_limit", self.accel_limit, Rule::NonNegative)?;
        if self.k1 * self.k1 < 4.0 * self.k0 {
            return Err(asgism_core::params::ParamError {
                field: "k1",
                value: self.k1,
                rule: Rule::AtLeast {
                    bound: 4.0 * self.k0,
                    why: "k1² ≥ 4·k0",
                    because: "real poles of the CBF cascade",
                },
            });
        }
        Ok(())
    }
}

impl Default for CbfParams {
    fn default() -> Self {
        CbfParams {
            kp: 1.0,
            kv: 2.0,
            v_max: 1.0,
            k0: 1.0,
            k1: 2.0,
            margin: 0.5,
            accel_limit: 0.0,
        }
    }
}

/// One barrier evaluated at a state: `h`, `ḣ`, `∇h` (the coefficient of `u` in `ḧ`)
/// and `ṗᵀ∇²h ṗ` (the rest of `ḧ`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BarrierValue {
    /// `h` (dimensionless for ellipses and circles, m for polygons).
    pub h: f64,
    /// `ḣ` (per second).
    pub h_dot: f64,
    /// `∇h`.
    pub grad: Vector2<f64>,
    /// `ṗᵀ∇²h ṗ`.
    pub curvature: f64,
}

/// The barrier of `ob` inflated by `margin`, at the point `p` moving with `ṗ`.
pub fn barrier(ob: &Obstacle, margin: f64, p: &Vector2<f64>, pdot: &Vector2<f64>) -> BarrierValue {
    let quadratic = |center: &Vector2<f64>, a: &Matrix2<f64>, chi: f64| {
        let lmax = {
            let (x, q, r) = (a[(0, 0)], a[(0, 1)], a[(1, 1)]);
            0.5 * (x + r) + (0.25 * (x - r) * (x - r) + q * q).sqrt()
        };
        let b = ((1.0 - chi) / lmax).sqrt();
        let sigma = 1.0 + margin / b;
        let a_s = a / (sigma * sigma);
        let e = p - center;
        let ae = a_s * e;
        BarrierValue {
            h: e.dot(&ae) - (1.0 - chi),
            h_dot: 2.0 * ae.dot(pdot),
            grad: 2.0 * ae,
            curvature: 2.0 * pdot.dot(&(a_s * pdot)),
        }
    };
    match ob {
        Obstacle::Ellipse { center, a, chi } => quadratic(center, a, *chi),
        Obstacle::Circle {
            center,
            radius,
            chi,
        } => quadratic(center, &(Matrix2::identity() / (radius * radius)), *chi),
        Obstacle::Polygon(poly) => {
            let mut best = (f64::NEG_INFINITY, Vector2::zeros());
            for (n, b) in poly.half_planes() {
                let nn = n.norm();
                let d = (n.dot(p) - b + poly.chi) / nn;
                if d > best.0 {
                    best = (d, n / nn);
                }
            }
            let (d, nh) = best;
            BarrierValue {
                h: d - margin,
                h_dot: nh.dot(pdot),
                grad: nh,
                curvature: 0.0,
            }
        }
        // A map: its exact signed distance, curvature 0 as for a polygon's face (exact
        // along a face; ≤ the true, non-negative curvature near a convex corner).
        Obstacle::Map(m) => {
            let (d, nh) = m.distance_and_gradient(p);
            BarrierValue {
                h: d - margin,
                h_dot: nh.dot(pdot),
                grad: nh,
                curvature: 0.0,
            }
        }
    }
}

/// The CBF safety filter over a nominal PD law.
#[derive(Clone, Debug)]
pub struct Cbf {
    /// Tuning.
    pub params: CbfParams,
    /// The nominal vehicle model.
    pub model: DiffDriveParams,
    /// The controlled point.
    pub output: LookAhead,
    /// Goal of the look-ahead point `p*` (m).
    pub goal: Vector2<f64>,
    /// Obstacles.
    pub obstacles: Vec<Obstacle>,
    qp_solves: u64,
    diag: Diagnostics,
}

impl Cbf {
    /// A controller.
    pub fn new(
        params: CbfParams,
        model: DiffDriveParams,
        output: LookAhead,
        goal: Vector2<f64>,
        obstacles: Vec<Obstacle>,
    ) -> Self {
        Cbf {
            params,
            model,
            output,
            goal,
            obstacles,
            qp_solves: 0,
            diag: Diagnostics::default(),
        }
    }

    /// The barriers `h_j` at a measured state, in obstacle order.
    pub fn barriers(&self, meas: &State) -> Vec<BarrierValue> {
        let (p, pdot) = kinematics(&self.model, &self.output, meas);
        self.obstacles
            .iter()
            .map(|ob| barrier(ob, self.params.margin, &p, &pdot))
            .collect()
    }

    /// How many updates needed the QP solver since the last reset (the others had
    /// `u = u_nom` feasible).
    pub fn qp_solves(&self) -> u64 {
        self.qp_solves
    }

    /// The filtered look-ahead acceleration at a measured state, and the nominal one.
    pub fn filter(&mut self, meas: &State) -> Result<(Vector2<f64>, Vector2<f64>), ControlError> {
        let CbfParams {
            kp,
            kv,
            v_max,
            k0,
            k1,
            margin,
            accel_limit,
        } = self.params;
        let (p, pdot) = kinematics(&self.model, &self.output, meas);
        let u_nom = speed_limited_pd(&p, &pdot, &self.goal, kp, kv, v_max);
        // Rows a_jᵀ u ≥ c_j.
        let mut rows: Vec<(Vector2<f64>, f64)> = self
            .obstacles
            .iter()
            .map(|ob| {
                let b = barrier(ob, margin, &p, &pdot);
                (b.grad, -(b.curvature + k1 * b.h_dot + k0 * b.h))
            })
            .collect();
        if accel_limit > 0.0 {
            for k in 0..2 {
                let mut e = Vector2::zeros();
                e[k] = 1.0;
                rows.push((e, -accel_limit));
                rows.push((-e, -accel_limit));
            }
        }
        if rows.iter().all(|(a, c)| a.dot(&u_nom) >= *c) {
            return Ok((u_nom, u_nom));
        }
        self.qp_solves += 1;
        match qp::project(&u_nom, &rows) {
            Ok(u) => Ok((u, u_nom)),
            Err(QpError::Infeasible) => Err(ControlError::Infeasible),
            Err(QpError::NonFinite) => Err(ControlError::NonFinite),
        }
    }
}

impl Controller for Cbf {
    fn reset(&mut self, _t0: f64, _meas: &State) {
        self.qp_solves = 0;
        self.diag = Diagnostics::default();
    }

    fn update(&mut self, _t: f64, meas: &State) -> Result<Vector2<f64>, ControlError> {
        let (u, u_nom) = self.filter(meas)?;
        self.diag = Diagnostics {
            cost: (u - u_nom).norm_squared(),
            ..Diagnostics::default()
        };
        torque(&self.model, &self.output, meas, &u)
    }

    fn diagnostics(&self) -> Diagnostics {
        self.diag
    }
}
