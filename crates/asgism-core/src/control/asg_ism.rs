//! ASG version of the Integral Sliding Mode controller, section 7 of the seed paper.
//!
//! # Law
//!
//! With an output `h(q) ∈ Rᴺ`, `ḣ = J(q) φ̇` (see [`crate::output`]), the offset
//! `δ = h(q) − h*` and `μ_t = t + θ`:
//!
//! ```text
//! s_t   = δ̇ + (δ + η)/μ_t + G̃_t,     G̃_t = (1/μ_t) ∫_{t0}^t a(δ_τ) dτ          (36)
//! η     = −μ_{t0} δ̇_{t0} − δ_{t0}     (= −θ δ̇_0 − δ_0 for t0 = 0)             (45)
//! p_t   = J̇φ̇ − J D⁻¹ V̄ φ̇ + (1/μ_t)(δ̇ − (δ + η)/μ_t − G̃_t + a(δ_t))          (44)
//! u_comp = −(I + ρ (J Jᵀ + ρI)⁻¹)⁻¹ p_t                                     (43)
//! k_t   = ‖J D⁻¹ Jᵀ‖ F⁺ + ρ₀                                                 (43)
//! τ_t   = D Jᵀ (J Jᵀ + ρI)⁻¹ [−k_t SIGN(s_t) + u_comp]                       (43)
//! ```
//!
//! with `J = S(q)` for the paper's full-state output. The law is implemented exactly as
//! printed, including the `+` in `u_comp` (erratum E5): an exact cancellation of `p_t`
//! would need `(I − ρ(JJᵀ+ρI)⁻¹)⁻¹`, which does not exist for `N > 2`.
//!
//! For speed the `N × N` inverses are never formed: with `G = JᵀJ` (2×2) the push-through
//! identity `Jᵀ f(JJᵀ) = f(JᵀJ) Jᵀ` gives the equivalent
//!
//! ```text
//! τ_t = D [ −k_t (G + ρI)⁻¹ Jᵀ SIGN(s_t) − (G + 2ρI)⁻¹ Jᵀ p_t ],
//! ```
//!
//! pinned against the literal `N × N` form by a test. `‖J D⁻¹ Jᵀ‖` is the spectral norm,
//! the largest eigenvalue of the 2×2 matrix `G D⁻¹`.
//!
//! The integral of `a(δ)` is kept by the controller at its own rate (left rectangle
//! rule over the control samples), as a real sampled-data controller would.
//!
//! # Assumptions (section 5)
//! `q, q̇` measured; `D` positive definite; `‖F̄‖ ≤ F⁺` known.
//!
//! # Requirements on the plant
//! The nominal model in [`AsgIsm::model`] is what the controller believes; the plant may
//! differ. `JJᵀ + ρI` must be invertible: `ρ > 0` for the full-state output (rank 2 in
//! R⁵), `ρ ≥ 0` with `ℓ ≠ 0` for the look-ahead output.
//!
//! # Reference
//! H. Vargas, J. A. Meda, A. Poznyak, "ASG Version of Integral Sliding Mode Robust
//! Controller for AV Nonholonomic 2D Models Avoiding Obstacles", eqs. (36)–(45).

use super::{ControlError, Controller, Diagnostics};
use crate::cost::Subgradient;
use crate::output::SlidingOutput;
use crate::vehicle::{solve2, DiffDriveParams, State};
use libm::sqrt;
use nalgebra::{Matrix2, SVector, Vector2};

/// The switching function applied componentwise to `s_t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Switching {
    /// `SIGN(s)` as printed in (43), with `sign 0 = 0`.
    Sign,
    /// Saturation `sat(s/φ)` with boundary-layer width `φ > 0` (same units as `s`).
    Saturation {
        /// Boundary-layer width `φ`.
        width: f64,
    },
}

impl Switching {
    /// The switching function at `v`: `sign(v)` or `sat(v/φ)`.
    #[inline]
    pub fn apply(&self, v: f64) -> f64 {
        match self {
            Switching::Sign => crate::cost::sign(v),
            Switching::Saturation { width } => (v / width).clamp(-1.0, 1.0),
        }
    }
}

/// Tuning of the ASG-ISM law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AsgIsmParams {
    /// `θ > 0` of eq. (36) (s). The paper: 0.1.
    pub theta: f64,
    /// Regularisation `ρ ≥ 0` of the pseudo-inverse in (43).
    pub rho: f64,
    /// Reaching margin `ρ₀ > 0` of the gain in (43).
    pub rho0: f64,
    /// Disturbance bound `F⁺ ≥ 0` of assumption (31).
    pub f_plus: f64,
    /// Switching function.
    pub switching: Switching,
}

impl AsgIsmParams {
    /// Checks the rules above (`θ > 0`; `ρ, ρ₀, F⁺ ≥ 0`; `φ > 0` for saturation) and
    /// names the first field that breaks one.
    pub fn validate(&self) -> Result<(), crate::params::ParamError> {
        use crate::params::{check, Rule};
        if let Switching::Saturation { width } = self.switching {
            check("switching.width", width, Rule::Positive)?;
        }
        check("theta", self.theta, Rule::Positive)?;
        check("rho", self.rho, Rule::NonNegative)?;
        check("rho0", self.rho0, Rule::NonNegative)?;
        check("f_plus", self.f_plus, Rule::NonNegative)
    }
}

/// The ASG-ISM controller over a sliding output `O` and a cost `C`.
#[derive(Clone, Debug)]
pub struct AsgIsm<O, C, const N: usize> {
    /// Tuning.
    pub params: AsgIsmParams,
    /// The nominal vehicle model the controller believes.
    pub model: DiffDriveParams,
    /// Sliding output.
    pub output: O,
    /// Cost with its subgradient.
    pub cost: C,
    /// Target output `h*` (for the full-state output, `q* = (x*, y*, θ*, φ*_R, φ*_L)`).
    pub target: SVector<f64, N>,
    eta: SVector<f64, N>,
    integral: SVector<f64, N>,
    last: Option<(f64, SVector<f64, N>)>,
    diag: Diagnostics,
}

impl<O: SlidingOutput<N>, C: Subgradient<N>, const N: usize> AsgIsm<O, C, N> {
    /// A controller; call [`Controller::reset`] before the first update.
    ///
    /// The paper's law on the look-ahead point, goal-only cost (no obstacles): at rest
    /// away from the goal, `η` of (45) makes `s_0 = 0`, so the first torque is finite.
    ///
    /// ```
    /// use asgism_core::{AsgIsm, AsgIsmParams, Controller, DiffDriveParams, LookAhead};
    /// use asgism_core::{Penalty, PenaltyCost, State, Switching};
    /// use nalgebra::Vector2;
    ///
    /// let params = AsgIsmParams { theta: 0.1, rho: 0.0, rho0: 1.0, f_plus: 10.0, switching: Switching::Sign };
    /// assert!(params.validate().is_ok());
    /// let goal = Vector2::new(8.0, 13.0);
    /// let cost = PenaltyCost::new(Vector2::new(1.0, 1.0), goal, [] as [Penalty; 0]);
    /// let mut c = AsgIsm::new(params, DiffDriveParams::default(), LookAhead { l: 0.3 }, cost, goal);
    /// let x0 = State::at_rest(-8.0, -5.0, 0.0);
    /// c.reset(0.0, &x0);
    /// let tau = c.update(0.0, &x0).unwrap();
    /// assert!(tau.iter().all(|t| t.is_finite()));
    /// assert!(c.diagnostics().s[..2].iter().all(|s| s.abs() < 1e-12));
    /// ```
    pub fn new(
        params: AsgIsmParams,
        model: DiffDriveParams,
        output: O,
        cost: C,
        target: SVector<f64, N>,
    ) -> Self {
        AsgIsm {
            params,
            model,
            output,
            cost,
            target,
            eta: SVector::zeros(),
            integral: SVector::zeros(),
            last: None,
            diag: Diagnostics {
                n: N,
                ..Diagnostics::default()
            },
        }
    }

    /// `η` of eq. (45) as set by the last reset.
    pub fn eta(&self) -> &SVector<f64, N> {
        &self.eta
    }

    /// `∫ a(δ) dτ` accumulated so far (left rectangle rule).
    pub fn integral(&self) -> &SVector<f64, N> {
        &self.integral
    }

    /// Offset `δ = h(q) − h*` and its rate `δ̇ = J φ̇` for a measured state.
    #[inline]
    pub fn offset(&self, meas: &State) -> (SVector<f64, N>, SVector<f64, N>) {
        let h = self.output.value(&self.model, &meas.q);
        let j = self.output.jacobian(&self.model, &meas.q);
        (h - self.target, j * meas.dphi)
    }

    /// Sliding variable (36) at time `t` for offset `δ`, rate `δ̇` and the current
    /// integral (without advancing it).
    pub fn sliding(
        &self,
        t: f64,
        delta: &SVector<f64, N>,
        ddelta: &SVector<f64, N>,
    ) -> SVector<f64, N> {
        let mu = t + self.params.theta;
        ddelta + (delta + self.eta) / mu + self.integral / mu
    }
}

/// `(A + cI)⁻¹ b` for a symmetric 2×2 `A`, or `None` if singular.
#[inline]
fn solve_shifted(a: &Matrix2<f64>, c: f64, b: &Vector2<f64>) -> Option<Vector2<f64>> {
    let m = a + Matrix2::identity() * c;
    let det = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
    let scale = m[(0, 0)].abs() + m[(1, 1)].abs();
    if !(det.abs() > 1e-14 * scale * scale) {
        return None;
    }
    Some(solve2(&m, b))
}

impl<O: SlidingOutput<N>, C: Subgradient<N>, const N: usize> Controller for AsgIsm<O, C, N> {
    fn reset(&mut self, t0: f64, meas: &State) {
        let (delta, ddelta) = self.offset(meas);
        // η = −μ_{t0} δ̇_{t0} − δ_{t0}, eq. (45) generalised to t0 ≠ 0: s_{t0} = 0.
        self.eta = -(t0 + self.params.theta) * ddelta - delta;
        self.integral = SVector::zeros();
        self.last = None;
        self.diag = Diagnostics {
            n: N,
            ..Diagnostics::default()
        };
    }

    fn update(&mut self, t: f64, meas: &State) -> Result<Vector2<f64>, ControlError> {
        let m = &self.model;
        let q = &meas.q;
        let dphi = &meas.dphi;
        let (h, j, drift) = self.output.evaluate(m, q, dphi);
        let delta = h - self.target;
        let ddelta = j * dphi;
        let (f, a) = self.cost.value_and_subgradient(&delta);

        // ∫ a dτ at the controller's own rate (left rectangle rule).
        if let Some((tp, ap)) = self.last {
            self.integral += ap * (t - tp);
        }
        self.last = Some((t, a));

        let mu = t + self.params.theta;
        let g_tilde = self.integral / mu;
        let s = ddelta + (delta + self.eta) / mu + g_tilde;

        let d = m.d_matrix();
        let vb = m.v_bar(dphi) * dphi;
        let dinv_vb = solve2(&d, &vb);
        // p_t of eq. (44).
        let p = drift - j * dinv_vb + (ddelta - (delta + self.eta) / mu - g_tilde + a) / mu;

        // ‖J D⁻¹ Jᵀ‖₂ = λ_max(G D⁻¹), G = JᵀJ.
        let g = j.transpose() * j;
        let det_d = d.determinant();
        let d_inv = Matrix2::new(d[(1, 1)], -d[(0, 1)], -d[(1, 0)], d[(0, 0)]) / det_d;
        let gd = g * d_inv;
        let tr = gd.trace();
        let det = gd.determinant();
        let norm = 0.5 * tr + sqrt((0.25 * tr * tr - det).max(0.0));
        let k = norm * self.params.f_plus + self.params.rho0;

        let mut sw = SVector::<f64, N>::zeros();
        for i in 0..N {
            sw[i] = self.params.switching.apply(s[i]);
        }

        let rho = self.params.rho;
        // The printed (JJᵀ + ρI) is singular for ρ = 0 when N > 2.
        if N > 2 && rho <= 0.0 {
            return Err(ControlError::Singular);
        }
        let jt_sw = j.transpose() * sw;
        let jt_p = j.transpose() * p;
        let w1 = solve_shifted(&g, rho, &jt_sw).ok_or(ControlError::Singular)?;
        let w2 = solve_shifted(&g, 2.0 * rho, &jt_p).ok_or(ControlError::Singular)?;
        let tau = d * (-k * w1 - w2);

        let mut sd = [0.0; 5];
        for i in 0..N.min(5) {
            sd[i] = s[i];
        }
        self.diag = Diagnostics {
            s: sd,
            n: N,
            cost: f,
            gain: k,
        };
        if !(tau.x.is_finite() && tau.y.is_finite()) {
            return Err(ControlError::NonFinite);
        }
        Ok(tau)
    }

    fn diagnostics(&self) -> Diagnostics {
        self.diag
    }
}
