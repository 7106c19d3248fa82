//! Conventional sliding-mode control with a reaching phase on the look-ahead point.
//! A baseline for the ASG-ISM law: the same switching term and gain, but a linear
//! sliding surface with no integral term and no cost.
//!
//! # Law
//!
//! With the look-ahead point `p`, the error `e = p − p*` and the computed-torque loop of
//! [`super::look_ahead`] (so that `p̈ = u + J D⁻¹ F̄`):
//!
//! ```text
//! s   = ė − v_d(e),        v_d(e) = −λ ν e,   ν = min(1, v_max / (λ‖e‖))
//!     = ė + λ e            wherever λ‖e‖ ≤ v_max (and everywhere for v_max = 0)
//! u   = (∂v_d/∂e) ė − k SIGN(s)
//! k   = ‖J D⁻¹ Jᵀ‖ F⁺ + ρ₀                                 (the gain of (43))
//! τ   = D J⁻¹ (u − J̇φ̇) + V̄ φ̇
//! ```
//!
//! with `∂v_d/∂e = −λ I` on the linear part and `−(v_max/‖e‖)(I − ê êᵀ)` on the
//! saturated part. Then `ṡ = −k SIGN(s) + J D⁻¹ F̄`: `s` reaches zero in finite time
//! (the reaching phase: `s_0 = −v_d(e_0) ≠ 0` from rest, unlike ASG-ISM whose `η` makes
//! `s_0 = 0`) as long as every component of `J D⁻¹ F̄` stays below `k`, and then
//! `ė = v_d(e)`: a straight run at `v_max` towards the goal followed by exponential
//! convergence with rate `λ`. The speed limit is the classic saturated surface; it
//! keeps the speed (and the viscous disturbance, which grows with it) inside the range
//! the gain covers.
//!
//! The law knows **no obstacles**: it drives straight at the goal. It is in the
//! comparison to show what the sliding-mode machinery alone does, without the
//! averaged subgradient of the penalty cost that steers ASG-ISM.
//!
//! The diagnostics report `s` (`n = 2`), the gain `k` and, as the cost, `‖e‖₁`.
//!
//! # Assumptions
//! `q, φ̇` measured; `‖F̄‖ ≤ F⁺` (assumption (31)) with the gain large enough that
//! `‖J D⁻¹ F̄‖_∞ < k`; `ℓ ≠ 0`.
//!
//! # Requirements on the plant
//! The nominal model [`Smc::model`]; the plant may differ, the difference being part of
//! the matched disturbance the switching term must dominate.
//!
//! # Reference
//! V. I. Utkin, "Variable structure systems with sliding modes", IEEE Trans. Automatic
//! Control 22(2):212–222, 1977; J.-J. E. Slotine, W. Li, *Applied Nonlinear Control*,
//! Prentice Hall 1991, ch. 7 (sliding surface `s = ė + λe`, reaching condition).

use super::asg_ism::Switching;
use super::look_ahead::{kinematics, torque};
use super::{ControlError, Controller, Diagnostics};
use crate::output::{LookAhead, SlidingOutput};
use crate::vehicle::{DiffDriveParams, State};
use libm::sqrt;
use nalgebra::{Matrix2, Vector2};

/// Tuning of the sliding-mode law (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmcParams {
    /// Surface slope `λ` (s⁻¹). Default 0.5.
    pub lambda: f64,
    /// Speed limit `v_max` of the surface (m/s); 0 = none (`s = ė + λe` everywhere).
    /// Default 1.
    pub v_max: f64,
    /// Disturbance bound `F⁺` of (31) in the gain (N m). Default 10.
    pub f_plus: f64,
    /// Reaching margin `ρ₀` of the gain (m/s²). Default 1.
    pub rho0: f64,
    /// Switching function. Default `SIGN`.
    pub switching: Switching,
}

impl SmcParams {
    /// Checks `φ > 0` for saturation, `λ > 0` and `v_max, F⁺, ρ₀ ≥ 0`, naming the first
    /// field that breaks its rule.
    pub fn validate(&self) -> Result<(), crate::params::ParamError> {
        use crate::params::{check, Rule};
        if let crate::Switching::Saturation { width } = self.switching {
            check("switching.width", width, Rule::Positive)?;
        }
        check("lambda", self.lambda, Rule::Positive)?;
        check("v_max", self.v_max, Rule::NonNegative)?;
        check("f_plus", self.f_plus, Rule::NonNegative)?;
        check("rho0", self.rho0, Rule::NonNegative)
    }
}

impl Default for SmcParams {
    fn default() -> Self {
        SmcParams {
            lambda: 0.5,
            v_max: 1.0,
            f_plus: 10.0,
            rho0: 1.0,
            switching: Switching::Sign,
        }
    }
}

/// The conventional sliding-mode controller.
#[derive(Clone, Debug)]
pub struct Smc {
    /// Tuning.
    pub params: SmcParams,
    /// The nominal vehicle model.
    pub model: DiffDriveParams,
    /// The controlled point.
    pub output: LookAhead,
    /// Goal of the look-ahead point `p*` (m).
    pub goal: Vector2<f64>,
    diag: Diagnostics,
}

impl Smc {
    /// A controller.
    pub fn new(
        params: SmcParams,
        model: DiffDriveParams,
        output: LookAhead,
        goal: Vector2<f64>,
    ) -> Self {
        Smc {
            params,
            model,
            output,
            goal,
            diag: Diagnostics {
                n: 2,
                ..Diagnostics::default()
            },
        }
    }

    /// The reference velocity `v_d(e)` and its Jacobian `∂v_d/∂e`.
    pub fn reference(&self, e: &Vector2<f64>) -> (Vector2<f64>, Matrix2<f64>) {
        let SmcParams { lambda, v_max, .. } = self.params;
        let n = sqrt(e.norm_squared());
        if v_max > 0.0 && lambda * n > v_max {
            let eh = e / n;
            (
                -eh * v_max,
                -(Matrix2::identity() - eh * eh.transpose()) * (v_max / n),
            )
        } else {
            (-e * lambda, -Matrix2::identity() * lambda)
        }
    }

    /// `k = ‖J D⁻¹ Jᵀ‖₂ F⁺ + ρ₀` at `q`.
    pub fn gain(&self, meas: &State) -> f64 {
        let j = self.output.jacobian(&self.model, &meas.q);
        let d = self.model.d_matrix();
        let m = j * d.try_inverse().unwrap_or_else(Matrix2::zeros) * j.transpose();
        // Spectral norm of the symmetric positive semi-definite 2×2 matrix.
        let tr = m.trace();
        let det = m.determinant();
        let norm = 0.5 * tr + sqrt((0.25 * tr * tr - det).max(0.0));
        norm * self.params.f_plus + self.params.rho0
    }
}

impl Controller for Smc {
    fn reset(&mut self, _t0: f64, _meas: &State) {
        self.diag = Diagnostics {
            n: 2,
            ..Diagnostics::default()
        };
    }

    fn update(&mut self, _t: f64, meas: &State) -> Result<Vector2<f64>, ControlError> {
        let (p, pdot) = kinematics(&self.model, &self.output, meas);
        let e = p - self.goal;
        let (vd, dvd) = self.reference(&e);
        let s = pdot - vd;
        let k = self.gain(meas);
        let sw = Vector2::new(
            self.params.switching.apply(s.x),
            self.params.switching.apply(s.y),
        );
        let u = dvd * pdot - sw * k;
        let mut sd = [0.0; 5];
        sd[0] = s.x;
        sd[1] = s.y;
        self.diag = Diagnostics {
            s: sd,
            n: 2,
            cost: e.x.abs() + e.y.abs(),
            gain: k,
        };
        torque(&self.model, &self.output, meas, &u)
    }

    fn diagnostics(&self) -> Diagnostics {
        self.diag
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// The reference is continuous across the speed limit and its Jacobian matches
    /// finite differences on both sides.
    #[test]
    fn reference_and_jacobian_are_consistent() {
        let smc = Smc::new(
            SmcParams::default(),
            DiffDriveParams::default(),
            LookAhead { l: 0.3 },
            Vector2::zeros(),
        );
        for e in [Vector2::new(0.5, -1.0), Vector2::new(3.0, 4.0)] {
            let (_, jac) = smc.reference(&e);
            let h = 1e-6;
            for k in 0..2 {
                let mut d = Vector2::zeros();
                d[k] = h;
                let num = (smc.reference(&(e + d)).0 - smc.reference(&(e - d)).0) / (2.0 * h);
                assert_relative_eq!(num, jac.column(k).into_owned(), epsilon = 1e-6);
            }
        }
        // On the boundary λ‖e‖ = v_max both branches give −λe.
        let e = Vector2::new(1.2, 1.6);
        assert_relative_eq!(smc.reference(&e).0, -e * 0.5, epsilon = 1e-12);
    }
}
