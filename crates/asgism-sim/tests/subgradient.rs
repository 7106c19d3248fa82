//! The subgradient a(δ) of (50)–(51) equals the gradient of F (central finite
//! differences) wherever F is differentiable: away from δ_i = 0 and from the level sets
//! h_j = 0 where the penalties have kinks.

use asgism_core::{Cost, Penalty, PenaltyCost, Subgradient};
use asgism_sim::scenario;
use nalgebra::{SVector, Vector2, Vector5};
use proptest::prelude::*;

fn paper_penalties() -> Vec<Penalty> {
    scenario::paper().scene.penalties
}

fn differentiable_at(pens: &[Penalty], p: &Vector2<f64>, delta: &[f64]) -> bool {
    delta.iter().all(|d| d.abs() > 1e-3)
        && pens.iter().all(|pen| {
            let h = pen.obstacle.level(p);
            // Away from the kink h = 0 (g = 0 on ellipses, a polygon's boundary lines).
            let g = pen.obstacle.g(p);
            (h > 1e-3 || g < -1e-3)
                && match pen.obstacle {
                    asgism_core::Obstacle::Polygon(poly) => poly
                        .half_planes()
                        .all(|(n, b)| (n.dot(p) - b + poly.chi).abs() > 1e-3),
                    _ => true,
                }
        })
}

fn check<const N: usize>(
    cost: &PenaltyCost<Vec<Penalty>, N>,
    delta: SVector<f64, N>,
) -> Result<(), TestCaseError> {
    let p = cost.position(&delta);
    prop_assume!(differentiable_at(&cost.penalties, &p, delta.as_slice()));
    let a = cost.subgradient(&delta);
    let h = 1e-6;
    for i in 0..N {
        let mut e = SVector::<f64, N>::zeros();
        e[i] = h;
        let fd = (cost.value(&(delta + e)) - cost.value(&(delta - e))) / (2.0 * h);
        prop_assert!(
            (fd - a[i]).abs() < 1e-5 * (1.0 + fd.abs()),
            "component {i}: a = {}, FD = {fd}",
            a[i]
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 2000,
        // A fixed seed (issue 25): the same points on every run.
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_5b6d),
        ..ProptestConfig::default()
    })]
    #[test]
    fn full_state_subgradient_is_the_gradient(x in -12.0f64..20.0, y in -10.0f64..20.0, t in -3.0f64..3.0, a in -5.0f64..5.0, b in -5.0f64..5.0) {
        let goal = Vector2::new(8.0, 13.0);
        let cost = PenaltyCost::new(Vector5::new(1.0, 1.0, 0.2, 0.0, 0.1), goal, paper_penalties());
        check(&cost, Vector5::new(x - goal.x, y - goal.y, t, a, b))?;
    }

    #[test]
    fn look_ahead_subgradient_is_the_gradient(x in -12.0f64..20.0, y in -10.0f64..20.0) {
        let goal = Vector2::new(8.0, 13.0);
        let cost = PenaltyCost::new(Vector2::new(1.0, 1.0), goal, paper_penalties());
        check(&cost, Vector2::new(x - goal.x, y - goal.y))?;
    }

    /// The goal term is convex: F(y) ≥ F(x) + a(x)ᵀ(y − x).
    #[test]
    fn goal_term_satisfies_the_subgradient_inequality(x in proptest::array::uniform5(-10.0f64..10.0), y in proptest::array::uniform5(-10.0f64..10.0)) {
        let cost = PenaltyCost::new(Vector5::new(1.0, 1.0, 0.0, 0.5, 0.0), Vector2::new(8.0, 13.0), Vec::<Penalty>::new());
        let (x, y) = (Vector5::from(x), Vector5::from(y));
        prop_assert!(cost.value(&y) >= cost.value(&x) + cost.subgradient(&x).dot(&(y - x)) - 1e-12);
    }
}

/// The penalties μ/([g]_+ + ε) are not convex (erratum E8): the midpoint of two points
/// straddling an ellipse has a higher penalty than their average.
#[test]
fn penalty_cost_is_not_convex() {
    let pens = paper_penalties();
    let cost = PenaltyCost::new(Vector2::new(0.0, 0.0), Vector2::zeros(), vec![pens[0]]);
    let (a, b) = (Vector2::new(-4.0, 3.0), Vector2::new(4.0, -3.0));
    let mid = 0.5 * (a + b);
    assert!(cost.value(&mid) > 0.5 * (cost.value(&a) + cost.value(&b)) + 1.0);
}
