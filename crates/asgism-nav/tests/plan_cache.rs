//! The plan cache of `asgism serve` ([`asgism_nav::set_plan_cache`]): a kept plan is
//! reused only for the same obstacles, goal, grid and parameters, and is then the plan
//! an uncached build gives, bit for bit. (Its own test binary: the cache is global to
//! the process.)

use asgism_core::Obstacle;
use asgism_nav::{set_plan_cache, Plan, PlanParams};
use nalgebra::{Matrix2, Vector2};

fn ellipse(x: f64, y: f64) -> Obstacle {
    Obstacle::Ellipse {
        center: Vector2::new(x, y),
        a: Matrix2::new(0.3, 0.4, 0.4, 0.9),
        chi: 0.0,
    }
}

#[test]
fn a_kept_plan_is_the_uncached_plan_and_only_for_the_same_scene() {
    let obs = vec![ellipse(0.0, 0.0), ellipse(4.0, 1.0)];
    let goal = Vector2::new(6.0, 3.0);
    let params = PlanParams {
        resolution: 0.1,
        ..PlanParams::default()
    };
    let start = Vector2::new(-2.0, -2.0);
    // Off (the default): every call builds.
    let a = Plan::new(&obs, &goal, &[start], &params);
    let b = Plan::new(&obs, &goal, &[start], &params);
    assert!(!a.shares(&b));
    let uncached = a.fingerprint();
    // Room for two plans of this grid.
    set_plan_cache(2 * a.spec().len());
    let c = Plan::new(&obs, &goal, &[start], &params);
    // Another start inside the grid (the grid covers the obstacles, goal and start
    // with 3 m around them): the same grid, the kept plan.
    let d = Plan::new(&obs, &goal, &[Vector2::new(-1.5, -1.0)], &params);
    assert!(c.shares(&d), "a start inside the grid reuses the plan");
    assert_eq!(
        d.fingerprint(),
        uncached,
        "the kept plan is the uncached plan"
    );
    assert_eq!(d.spec(), a.spec());
    // Anything else that shapes the plan gives a new one.
    let moved = vec![ellipse(0.0, 0.0), ellipse(4.0, 1.0 + 1e-12)];
    assert!(!Plan::new(&moved, &goal, &[start], &params).shares(&c));
    assert!(!Plan::new(&obs, &Vector2::new(6.0, 3.5), &[start], &params).shares(&c));
    let wider = PlanParams {
        clearance_decay: 0.3,
        ..params
    };
    assert!(!Plan::new(&obs, &goal, &[start], &wider).shares(&c));
    // A start outside the grid widens it: a new plan.
    assert!(!Plan::new(&obs, &goal, &[Vector2::new(-9.0, -2.0)], &params).shares(&c));
    // The room (two plans) evicts the least recently used; 0 drops every kept plan.
    let e = Plan::new(&obs, &goal, &[start], &params);
    assert!(!e.shares(&c), "evicted by the two plans since");
    assert_eq!(e.fingerprint(), uncached);
    set_plan_cache(0);
    assert!(!Plan::new(&obs, &goal, &[start], &params).shares(&e));
}
