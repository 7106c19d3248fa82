//! The exact QP solver [`asgism_baselines::qp::project`] against the interior-point
//! solver Clarabel (which solved the CBF filter's QP until 2026): on random feasible
//! problems both give the same point to 10⁻⁷, on random infeasible ones both report
//! infeasibility.
//!
//! Feasible problems are built around a point `u_f` that satisfies every row with a
//! random slack (some slacks zero, so `u_f` may be a vertex); infeasible ones add to
//! them a pair of opposite rows `aᵀu ≥ c` and `−aᵀu ≥ −c + δ`, `δ ≥ 0.1`, which no point
//! satisfies.

use asgism_baselines::qp::{project, QpError};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::Vector2;
use proptest::prelude::*;

/// What Clarabel says about `min ½‖u − u₀‖²` s.t. `aᵀu ≥ c`.
#[derive(Debug, PartialEq)]
enum Oracle {
    Solved(Vector2<f64>),
    Infeasible,
    Other(String),
}

fn clarabel(u0: &Vector2<f64>, rows: &[(Vector2<f64>, f64)]) -> Oracle {
    // min ½uᵀPu + qᵀu  s.t.  A u + s = b, s ≥ 0, with A = −[a_jᵀ], b = −c.
    let p = CscMatrix::new(2, 2, vec![0, 1, 2], vec![0, 1], vec![1.0, 1.0]);
    let q = [-u0.x, -u0.y];
    let m = rows.len();
    let mut nz: Vec<f64> = rows.iter().map(|(a, _)| -a.x).collect();
    nz.extend(rows.iter().map(|(a, _)| -a.y));
    let rowval: Vec<usize> = (0..m).chain(0..m).collect();
    let a = CscMatrix::new(m, 2, vec![0, m, 2 * m], rowval, nz);
    let b: Vec<f64> = rows.iter().map(|(_, c)| -c).collect();
    let cones = [SupportedConeT::NonnegativeConeT(m)];
    // Tighter than Clarabel's defaults (10⁻⁸; 10⁻¹² stalls), so that its own error stays well below
    // the 10⁻⁷ compared.
    let settings = DefaultSettings::<f64> {
        verbose: false,
        tol_gap_abs: 1e-10,
        tol_gap_rel: 1e-10,
        tol_feas: 1e-10,
        max_iter: 500,
        ..DefaultSettings::default()
    };
    let mut s = DefaultSolver::new(&p, &q, &a, &b, &cones, settings).unwrap();
    s.solve();
    match s.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {
            Oracle::Solved(Vector2::new(s.solution.x[0], s.solution.x[1]))
        }
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => Oracle::Infeasible,
        other => Oracle::Other(format!("{other:?}")),
    }
}

fn unit(angle: f64) -> Vector2<f64> {
    Vector2::new(angle.cos(), angle.sin())
}

/// Rows satisfied by `uf`: directions, scales and slacks (a slack below 0.3 is 0).
fn rows_around(uf: Vector2<f64>, spec: &[(f64, f64, f64)]) -> Vec<(Vector2<f64>, f64)> {
    spec.iter()
        .map(|&(ang, scale, slack)| {
            let a = unit(ang) * scale;
            let slack = if slack < 0.3 { 0.0 } else { slack };
            (a, a.dot(&uf) - slack)
        })
        .collect()
}

fn row_spec() -> impl Strategy<Value = Vec<(f64, f64, f64)>> {
    prop::collection::vec((-3.2f64..3.2, 0.05f64..20.0, 0.0f64..3.0), 1..9)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// On feasible problems the two solvers agree to 10⁻⁷ and the exact solution
    /// satisfies every row.
    #[test]
    fn agrees_with_clarabel_on_feasible_problems(
        u0 in (-20.0f64..20.0, -20.0f64..20.0),
        uf in (-5.0f64..5.0, -5.0f64..5.0),
        spec in row_spec(),
    ) {
        let u0 = Vector2::new(u0.0, u0.1);
        let rows = rows_around(Vector2::new(uf.0, uf.1), &spec);
        let exact = project(&u0, &rows).expect("feasible by construction");
        for (a, c) in &rows {
            prop_assert!(a.dot(&exact) >= c - 1e-8 * (1.0 + c.abs() + a.norm() * exact.norm()));
        }
        match clarabel(&u0, &rows) {
            Oracle::Solved(u) => {
                let err = (u - exact).norm() / (1.0 + exact.norm());
                prop_assert!(err < 1e-7, "exact {exact}, clarabel {u}, error {err:e}");
            }
            other => prop_assert!(false, "clarabel: {other:?}"),
        }
    }

    /// On infeasible problems both report infeasibility.
    #[test]
    fn detects_infeasibility_as_clarabel_does(
        u0 in (-20.0f64..20.0, -20.0f64..20.0),
        uf in (-5.0f64..5.0, -5.0f64..5.0),
        spec in row_spec(),
        cut in (-3.2f64..3.2, 0.05f64..20.0, -5.0f64..5.0, 0.1f64..3.0),
    ) {
        let u0 = Vector2::new(u0.0, u0.1);
        let mut rows = rows_around(Vector2::new(uf.0, uf.1), &spec);
        let (ang, scale, c, delta) = cut;
        let a = unit(ang) * scale;
        rows.push((a, c));
        rows.push((-a, -c + delta * scale));
        prop_assert_eq!(project(&u0, &rows), Err(QpError::Infeasible));
        prop_assert_eq!(clarabel(&u0, &rows), Oracle::Infeasible);
    }
}
