//! An exact solver of the CBF filter's quadratic program: the Euclidean projection of a
//! point onto an intersection of half-planes in `R²`,
//!
//! ```text
//! u* = argmin ½‖u − u₀‖²   s.t.   a_jᵀ u ≥ c_j,   j = 1..m,
//! ```
//!
//! by enumeration of the active sets (a primal active-set method that visits every
//! candidate working set instead of walking between them, which for two unknowns costs
//! `O(m³)` flops and no iteration count, tolerance schedule or factorisation).
//!
//! # Method
//!
//! The objective is strictly convex, so the QP has at most one solution, and `u*` is it
//! exactly when the KKT conditions hold: `u*` feasible and `u* − u₀ = Σ λ_j a_j` with
//! `λ_j ≥ 0`, `λ_j = 0` for the inactive rows (Nocedal & Wright, Theorem 16.4). By
//! Carathéodory's theorem for cones the sum needs only linearly independent `a_j`, at
//! most two in `R²`. So `u*` is one of
//!
//! * `u₀` itself (no active row), when it is feasible;
//! * the projection of `u₀` onto the line of one row `j` violated at `u₀`,
//!   `u₀ + (c_j − a_jᵀu₀)/‖a_j‖² a_j` (one active row, `λ_j > 0` forces
//!   `c_j − a_jᵀu₀ = λ_j‖a_j‖² > 0`); it minimises the objective over the half-plane
//!   `j` alone, which contains the feasible set, so such a candidate that is feasible is
//!   `u*`;
//! * the intersection point of the lines of two rows with linearly independent `a_i`,
//!   `a_j` (two active rows).
//!
//! Every feasible candidate has an objective at least that of `u*` (it is feasible) and
//! `u*` is a candidate, so `u*` is the feasible candidate nearest to `u₀`; if no
//! candidate is feasible the feasible set is empty (were it not, `u*` would exist and
//! be a feasible candidate). Feasibility is tested with the tolerance
//! `c_j − a_jᵀu ≤ 10⁻⁹ (1 + |c_j| + ‖a_j‖‖u‖)`, which absorbs the rounding of the
//! candidate formulas; a problem within that tolerance of infeasibility is decided
//! either way. A row with `a_j = 0` is a pure feasibility condition `0 ≥ c_j`.
//!
//! # Reference
//! J. Nocedal, S. J. Wright, *Numerical Optimization*, 2nd ed., Springer 2006, ch. 16
//! (16.1 KKT conditions of equality-constrained QPs, 16.5 active-set methods for convex
//! QPs); D. Goldfarb, A. Idnani, "A numerically stable dual method for solving strictly
//! convex quadratic programs", Mathematical Programming 27:1–33, 1983 (the projection
//! form of a strictly convex QP).

use nalgebra::Vector2;

/// Relative feasibility tolerance of [`project`].
pub const FEASIBILITY_TOL: f64 = 1e-9;

/// Why [`project`] found no solution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QpError {
    /// No point satisfies every row (within [`FEASIBILITY_TOL`]).
    Infeasible,
    /// A coefficient or `u₀` is not finite.
    NonFinite,
}

impl core::fmt::Display for QpError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            QpError::Infeasible => write!(f, "the half-planes have no common point"),
            QpError::NonFinite => write!(f, "a coefficient is not finite"),
        }
    }
}

impl std::error::Error for QpError {}

/// Whether `u` satisfies row `(a, c)`, `aᵀu ≥ c`, within the tolerance.
#[inline]
fn satisfies(u: &Vector2<f64>, a: &Vector2<f64>, c: f64) -> bool {
    let tol = FEASIBILITY_TOL * (1.0 + c.abs() + a.norm() * u.norm());
    c - a.dot(u) <= tol
}

fn feasible(u: &Vector2<f64>, rows: &[(Vector2<f64>, f64)]) -> bool {
    rows.iter().all(|(a, c)| satisfies(u, a, *c))
}

/// `argmin ½‖u − u₀‖²` subject to `aᵀu ≥ c` for every `(a, c)` in `rows` (see the
/// module documentation). `u₀` is returned unchanged when it satisfies every row
/// exactly.
pub fn project(u0: &Vector2<f64>, rows: &[(Vector2<f64>, f64)]) -> Result<Vector2<f64>, QpError> {
    if !(u0.iter().all(|x| x.is_finite())
        && rows
            .iter()
            .all(|(a, c)| a.iter().all(|x| x.is_finite()) && c.is_finite()))
    {
        return Err(QpError::NonFinite);
    }
    if rows.iter().all(|(a, c)| a.dot(u0) >= *c) {
        return Ok(*u0);
    }
    // One active row: the projection onto the line of a violated row; if feasible it
    // is the solution.
    for (a, c) in rows {
        let nn = a.norm_squared();
        let viol = c - a.dot(u0);
        if nn > 0.0 && viol > 0.0 {
            let u = u0 + a * (viol / nn);
            if feasible(&u, rows) {
                return Ok(u);
            }
        }
    }
    // Two active rows: the vertices; the feasible one nearest to u₀.
    let mut best: Option<(f64, Vector2<f64>)> = None;
    for (i, (ai, ci)) in rows.iter().enumerate() {
        for (aj, cj) in &rows[i + 1..] {
            let det = ai.x * aj.y - ai.y * aj.x;
            if det.abs() <= 1e-12 * ai.norm() * aj.norm() || det == 0.0 {
                continue;
            }
            // Cramer's rule for [aᵢᵀ; aⱼᵀ] u = (cᵢ, cⱼ).
            let u = Vector2::new((ci * aj.y - cj * ai.y) / det, (ai.x * cj - aj.x * ci) / det);
            let d = (u - u0).norm_squared();
            if matches!(best, Some((b, _)) if b <= d) {
                continue;
            }
            if feasible(&u, rows) {
                best = Some((d, u));
            }
        }
    }
    best.map(|(_, u)| u).ok_or(QpError::Infeasible)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn feasible_start_is_returned() {
        let rows = [(Vector2::new(1.0, 0.0), -1.0)];
        assert_eq!(
            project(&Vector2::new(0.5, 2.0), &rows),
            Ok(Vector2::new(0.5, 2.0))
        );
    }

    #[test]
    fn corner_of_two_rows() {
        // u ≥ 1 componentwise from the origin: the corner (1, 1).
        let rows = [(Vector2::new(1.0, 0.0), 1.0), (Vector2::new(0.0, 1.0), 1.0)];
        let u = project(&Vector2::zeros(), &rows).unwrap();
        assert!((u - Vector2::new(1.0, 1.0)).norm() < 1e-15, "{u}");
    }

    #[test]
    fn a_strip_of_opposite_rows() {
        // 1 ≤ x ≤ 1 (a line) and y free: the projection of (3, 2) is (1, 2).
        let rows = [
            (Vector2::new(1.0, 0.0), 1.0),
            (Vector2::new(-1.0, 0.0), -1.0),
        ];
        let u = project(&Vector2::new(3.0, 2.0), &rows).unwrap();
        assert!((u - Vector2::new(1.0, 2.0)).norm() < 1e-15, "{u}");
    }

    #[test]
    fn contradictions_and_zero_rows() {
        let rows = [
            (Vector2::new(1.0, 0.0), 1.0),
            (Vector2::new(-1.0, 0.0), 0.0),
        ];
        assert_eq!(project(&Vector2::zeros(), &rows), Err(QpError::Infeasible));
        let zero_ok = [(Vector2::zeros(), -1.0), (Vector2::new(0.0, 1.0), 1.0)];
        assert_eq!(
            project(&Vector2::zeros(), &zero_ok),
            Ok(Vector2::new(0.0, 1.0))
        );
        let zero_bad = [(Vector2::zeros(), 1.0)];
        assert_eq!(
            project(&Vector2::zeros(), &zero_bad),
            Err(QpError::Infeasible)
        );
        let nan = [(Vector2::new(f64::NAN, 0.0), 1.0)];
        assert_eq!(project(&Vector2::zeros(), &nan), Err(QpError::NonFinite));
    }
}
