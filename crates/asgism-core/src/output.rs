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
use libm::sincos;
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
    /// `(h(q), J(q), J̇φ̇)` at once, as a control update needs them; implementations
    /// share the trigonometry. The default calls the three methods.
    #[inline]
    fn evaluate(
        &self,
        model: &DiffDriveParams,
        q: &Vector5<f64>,
        dphi: &Vector2<f64>,
    ) -> (SVector<f64, N>, SMatrix<f64, N, 2>, SVector<f64, N>) {
        (
            self.value(model, q),
            self.jacobian(model, q),
            self.drift(model, q, dphi),
        )
    }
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
    #[inline]
    fn evaluate(
        &self,
        model: &DiffDriveParams,
        q: &Vector5<f64>,
        dphi: &Vector2<f64>,
    ) -> (Vector5<f64>, SMatrix<f64, 5, 2>, Vector5<f64>) {
        let sc = sincos(q[2]);
        (*q, model.s_from(sc), model.s_dot_from(sc, dphi) * dphi)
    }
}

/// The look-ahead point at distance `ℓ` (m) ahead of the axle midpoint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LookAhead {
    /// Look-ahead distance `ℓ` (m); the Jacobian is singular for `ℓ = 0`.
    pub l: f64,
}

impl LookAhead {
    #[inline]
    fn value_from(&self, q: &Vector5<f64>, (s, c): (f64, f64)) -> Vector2<f64> {
        Vector2::new(q[0] + self.l * c, q[1] + self.l * s)
    }
    #[inline]
    fn jacobian_from(&self, model: &DiffDriveParams, (s, c): (f64, f64)) -> SMatrix<f64, 2, 2> {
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
    fn drift_from(
        &self,
        model: &DiffDriveParams,
        (s, c): (f64, f64),
        dphi: &Vector2<f64>,
    ) -> Vector2<f64> {
        let (v, w) = model.body_rates(dphi);
        Vector2::new(
            -v * w * s - self.l * w * w * c,
            v * w * c - self.l * w * w * s,
        )
    }
}

impl SlidingOutput<2> for LookAhead {
    #[inline]
    fn value(&self, _: &DiffDriveParams, q: &Vector5<f64>) -> Vector2<f64> {
        self.value_from(q, sincos(q[2]))
    }
    #[inline]
    fn jacobian(&self, model: &DiffDriveParams, q: &Vector5<f64>) -> SMatrix<f64, 2, 2> {
        self.jacobian_from(model, sincos(q[2]))
    }
    #[inline]
    fn drift(
        &self,
        model: &DiffDriveParams,
        q: &Vector5<f64>,
        dphi: &Vector2<f64>,
    ) -> Vector2<f64> {
        self.drift_from(model, sincos(q[2]), dphi)
    }
    fn name(&self) -> &'static str {
        "look-ahead"
    }
    #[inline]
    fn evaluate(
        &self,
        model: &DiffDriveParams,
        q: &Vector5<f64>,
        dphi: &Vector2<f64>,
    ) -> (Vector2<f64>, SMatrix<f64, 2, 2>, Vector2<f64>) {
        let sc = sincos(q[2]);
        (
            self.value_from(q, sc),
            self.jacobian_from(model, sc),
            self.drift_from(model, sc, dphi),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn check_output<O: SlidingOutput<N>, const N: usize>(o: &O) {
        let m = DiffDriveParams::default();
        // `evaluate` is exactly the three methods (it only shares sin/cos).
        for k in 0..1000 {
            let q = Vector5::new(1.0, 2.0, -20.0 + 0.04 * k as f64, 0.1, -0.2);
            let dphi = Vector2::new(4.0, -2.0);
            let (h, j, dr) = o.evaluate(&m, &q, &dphi);
            assert_eq!(h, o.value(&m, &q));
            assert_eq!(j, o.jacobian(&m, &q));
            assert_eq!(dr, o.drift(&m, &q, &dphi));
        }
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
