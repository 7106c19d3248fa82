//! Cost functions with obstacle penalties and their subgradients, eqs. (33), (49)–(51).
//!
//! ```text
//! F(δ) = Σ_i f_i |δ_i| + Σ_j μ_j / (h_j(p) + ε_j),   p = (δ_1, δ_2) + p*,
//! ```
//!
//! where `h_j = [g_j]_+` for ellipses and circles and `h_j = κ` for polygons
//! (see [`crate::obstacle`]). The subgradient returned is
//!
//! ```text
//! a(δ) = (f_i sign δ_i)_i − Σ_j μ_j ∇h_j(p) / (h_j(p) + ε_j)²   (in components 1, 2),
//! ```
//!
//! with the choices `sign 0 = 0` and `∇h_j = 0` on `h_j = 0` (the indicator `χ̄` of
//! eq. (51)). The penalty terms are *not* convex (erratum E8): the goal term alone is.

use crate::obstacle::Obstacle;
use nalgebra::{SVector, Vector2};

/// A cost `F : Rⁿ → R` of the offset `δ = h(q) − h*` (eq. (32)).
pub trait Cost<const N: usize> {
    /// `F(δ)`.
    fn value(&self, delta: &SVector<f64, N>) -> f64;
}

/// A cost with one element `a(δ) ∈ ∂F(δ)` available on-line (eq. (36)).
pub trait Subgradient<const N: usize>: Cost<N> {
    /// One subgradient `a(δ)`; each implementation documents its choice at kinks.
    fn subgradient(&self, delta: &SVector<f64, N>) -> SVector<f64, N>;

    /// `F(δ)` and `a(δ)` together (implementations may share work).
    fn value_and_subgradient(&self, delta: &SVector<f64, N>) -> (f64, SVector<f64, N>) {
        (self.value(delta), self.subgradient(delta))
    }
}

/// One penalty term `μ / (h(p) + ε)` of eq. (33).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Penalty {
    /// The obstacle whose level `h` is penalised.
    pub obstacle: Obstacle,
    /// Weight `μ_j` (positive).
    pub mu: f64,
    /// Offset `ε_j` (positive): the penalty is at most `μ/ε` (on the forbidden area).
    pub eps: f64,
}

impl Penalty {
    /// `μ/(h+ε)` and its gradient in the position `p`.
    #[inline]
    pub fn value_and_gradient(&self, p: &Vector2<f64>) -> (f64, Vector2<f64>) {
        let (h, dh) = self.obstacle.level_and_gradient(p);
        let den = h + self.eps;
        let v = self.mu / den;
        (v, -(v / den) * dh)
    }
}

/// The cost (33): weighted ℓ₁ distance to the goal plus obstacle penalties.
///
/// Generic over the storage of the penalties so that the core never allocates: a
/// `&[Penalty]`, an array or (with `std`) a `Vec<Penalty>`.
#[derive(Clone, Debug, PartialEq)]
pub struct PenaltyCost<S, const N: usize> {
    /// Weights `f_i ≥ 0` of `|δ_i|` (eq. (49): `f_1 = f_2 = 1`, `f_{i>2} = 0`).
    pub weights: SVector<f64, N>,
    /// Goal position `p* = (x*, y*)` (m): obstacle terms are evaluated at `δ_{1,2} + p*`.
    pub goal: Vector2<f64>,
    /// Penalty terms.
    pub penalties: S,
}

impl<S: AsRef<[Penalty]>, const N: usize> PenaltyCost<S, N> {
    /// Builds the cost.
    pub fn new(weights: SVector<f64, N>, goal: Vector2<f64>, penalties: S) -> Self {
        PenaltyCost {
            weights,
            goal,
            penalties,
        }
    }

    /// The goal term `Σ f_i |δ_i|` alone.
    pub fn goal_term(&self, delta: &SVector<f64, N>) -> f64 {
        self.weights
            .iter()
            .zip(delta.iter())
            .map(|(f, d)| f * d.abs())
            .sum()
    }

    /// The position `p = (δ_1, δ_2) + p*` at which the penalties are evaluated.
    #[inline]
    pub fn position(&self, delta: &SVector<f64, N>) -> Vector2<f64> {
        Vector2::new(delta[0], delta[1]) + self.goal
    }
}

/// `sign v` with the subgradient choice `sign 0 = 0` (eqs. (43), (50)).
#[inline]
pub(crate) fn sign(v: f64) -> f64 {
    if v > 0.0 {
        1.0
    } else if v < 0.0 {
        -1.0
    } else {
        0.0
    }
}

impl<S: AsRef<[Penalty]>, const N: usize> Cost<N> for PenaltyCost<S, N> {
    fn value(&self, delta: &SVector<f64, N>) -> f64 {
        let p = self.position(delta);
        self.goal_term(delta)
            + self
                .penalties
                .as_ref()
                .iter()
                .map(|pen| pen.value_and_gradient(&p).0)
                .sum::<f64>()
    }
}

impl<S: AsRef<[Penalty]>, const N: usize> Subgradient<N> for PenaltyCost<S, N> {
    fn subgradient(&self, delta: &SVector<f64, N>) -> SVector<f64, N> {
        self.value_and_subgradient(delta).1
    }

    #[inline]
    fn value_and_subgradient(&self, delta: &SVector<f64, N>) -> (f64, SVector<f64, N>) {
        let mut a = SVector::<f64, N>::zeros();
        let mut f = 0.0;
        for i in 0..N {
            f += self.weights[i] * delta[i].abs();
            a[i] = self.weights[i] * sign(delta[i]);
        }
        let p = self.position(delta);
        for pen in self.penalties.as_ref() {
            let (v, g) = pen.value_and_gradient(&p);
            f += v;
            a[0] += g.x;
            a[1] += g.y;
        }
        (f, a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Vector5};

    #[test]
    fn subgradient_inequality_on_goal_term() {
        let c: PenaltyCost<[Penalty; 0], 5> = PenaltyCost::new(
            Vector5::new(1.0, 1.0, 0.0, 0.0, 0.0),
            Vector2::new(8.0, 13.0),
            [],
        );
        let x = Vector5::new(1.0, -2.0, 0.3, 0.0, 1.0);
        let y = Vector5::new(-3.0, 0.5, 1.0, 2.0, -1.0);
        let a = c.subgradient(&x);
        assert!(c.value(&y) >= c.value(&x) + a.dot(&(y - x)) - 1e-12);
    }

    #[test]
    fn penalty_is_flat_inside_the_obstacle() {
        let pen = Penalty {
            obstacle: Obstacle::Ellipse {
                center: Vector2::zeros(),
                a: Matrix2::identity(),
                chi: 0.0,
            },
            mu: 1.0,
            eps: 0.5,
        };
        let (v, g) = pen.value_and_gradient(&Vector2::new(0.1, 0.2));
        assert_eq!(v, 2.0);
        assert_eq!(g, Vector2::zeros());
    }
}
