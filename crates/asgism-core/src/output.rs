//! Sliding outputs: where the sliding variable (36) lives.
//!
//! An output is a map `h(q) ∈ Rᴺ` with Jacobian `J(q)` in the wheel rates,
//! `ḣ = J(q) φ̇`, and drift `J̇ φ̇`. The offset is `δ = h(q) − h*` and the cost is
//! evaluated at the position `(δ_1, δ_2) + p*`.
//!
//! * [`FullState`] — the paper as printed: `h(q) = q`, `N = 5`, `J = S(q)` (eq. (24)).
//! * [`LookAhead`] — the point `ℓ` ahead of the axle,
//!   `h(q) = (x_a + ℓ cos θ, y_a + ℓ sin θ)`, `N = 2`, whose Jacobian
//!   `J = [[cos θ, −ℓ sin θ], [sin θ, ℓ cos θ]] · [[R/2, R/2], [R/(2L), −R/(2L)]]`
//!   has determinant `−ℓR²/(2L)` and is invertible for `ℓ ≠ 0`.

use crate::vehicle::DiffDriveParams;
use libm::{cos, sin};
use nalgebra::{SMatrix, SVector, Vector2, Vector5};

/// A sliding output of dimension `N`.
pub trait SlidingOutput<const N: usize> {
    /// `h(q)`.
    fn value(&self, model: &DiffDriveParams, q: &Vector5<f64>) -> SVector<f64, N>;
    /// `J(q)` with `ḣ = J φ̇`.
    fn jacobian(&self, model: &DiffDriveParams, q: &Vector5<f64>) -> SMatrix<f64, N, 2>;
    /// `J̇(q, q̇) φ̇`, the part of `ḧ` that does not depend on `φ̈`.
    fn drift(
        &self,
        model: &DiffDriveParams,
        q: &Vector5<f64>,
        dphi: &Vector2<f64>,
    ) -> SVector<f64, N>;
    /// Short name used in files (`full-state`, `look-ahead`).
    fn name(&self) -> &'static str;
}

/// The paper's output: the whole generalised coordinate vector, `h(q) = q`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FullState;

impl SlidingOutput<5> for FullState {
    #[inline]
    fn value(&self, _: &DiffDriveParams, q: &Vector5<f64>) -> Vector5<f64> {
        *q
    }
    #[inline]
    fn jacobian(&self, model: &DiffDriveParams, q: &Vector5<f64>) -> SMatrix<f64, 5, 2> {
        model.s(q)
    }
    #[inline]
    fn drift(
        &self,
        model: &DiffDriveParams,
        q: &Vector5<f64>,
        dphi: &Vector2<f64>,
    ) -> Vector5<f64> {
        model.s_dot(q, dphi) * dphi
    }
    fn name(&self) -> &'static str {
        "full-state"
    }
}

/// The look-ahead point at distance `ℓ` (m) ahead of the axle midpoint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LookAhead {
    /// Look-ahead distance `ℓ` (m); the Jacobian is singular for `ℓ = 0`.
    pub l: f64,
}

impl SlidingOutput<2> for LookAhead {
    #[inline]
    fn value(&self, _: &DiffDriveParams, q: &Vector5<f64>) -> Vector2<f64> {
        Vector2::new(q[0] + self.l * cos(q[2]), q[1] + self.l * sin(q[2]))
    }
    #[inline]
    fn jacobian(&self, model: &DiffDriveParams, q: &Vector5<f64>) -> SMatrix<f64, 2, 2> {
        let (s, c) = (sin(q[2]), cos(q[2]));
        let h = 0.5 * model.r;
        let w = h / model.l;
        // [c, −ℓs; s, ℓc] · [h, h; w, −w]
        SMatrix::<f64, 2, 2>::new(
            c * h - self.l * s * w,
            c * h + self.l * s * w,
            s * h + self.l * c * w,
            s * h - self.l * c * w,
        )
    }
    #[inline]
    fn drift(
        &self,
        model: &DiffDriveParams,
        q: &Vector5<f64>,
        dphi: &Vector2<f64>,
    ) -> Vector2<f64> {
        let (s, c) = (sin(q[2]), cos(q[2]));
        let (v, w) = model.body_rates(dphi);
        Vector2::new(
            -v * w * s - self.l * w * w * c,
            v * w * c - self.l * w * w * s,
        )
    }
    fn name(&self) -> &'static str {
        "look-ahead"
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn check_output<O: SlidingOutput<N>, const N: usize>(o: &O) {
        let m = DiffDriveParams::default();
        let q = Vector5::new(1.0, 2.0, 0.9, 0.1, -0.2);
        let dphi = Vector2::new(4.0, -2.0);
        let qd = m.s(&q) * dphi;
        let h = 1e-6;
        // J φ̇ equals the numerical derivative of h along the motion.
        let num = (o.value(&m, &(q + h * qd)) - o.value(&m, &(q - h * qd))) / (2.0 * h);
        assert_relative_eq!(num, o.jacobian(&m, &q) * dphi, epsilon = 1e-7);
        // J̇ φ̇ equals the numerical derivative of J along the motion, times φ̇.
        let num =
            (o.jacobian(&m, &(q + h * qd)) - o.jacobian(&m, &(q - h * qd))) * dphi / (2.0 * h);
        assert_relative_eq!(num, o.drift(&m, &q, &dphi), epsilon = 1e-6);
    }

    #[test]
    fn jacobians_and_drifts_match_finite_differences() {
        check_output(&FullState);
        check_output(&LookAhead { l: 0.3 });
        check_output(&LookAhead { l: -0.2 });
    }
}
