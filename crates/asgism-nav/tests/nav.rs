//! The planner of `asg-ism-safe`: the clearance grid is exact, fast marching
//! approximates the Euclidean distance in free space, the field has no local minimum
//! but the goal (so its descent leaves a dead end), and the flood-fill path check
//! tells an open door from one narrower than the disc.

use asgism_core::{Obstacle, Polygon};
use asgism_nav::grid::{clearance, GridSpec};
use asgism_nav::reach::{path_exists, Reach};
use asgism_nav::{Plan, PlanParams};
use nalgebra::Vector2;

fn rect(x0: f64, x1: f64, y0: f64, y1: f64) -> Obstacle {
    Obstacle::Polygon(
        Polygon::from_half_planes(
            &[
                (Vector2::new(1.0, 0.0), x1),
                (Vector2::new(-1.0, 0.0), -x0),
                (Vector2::new(0.0, 1.0), y1),
                (Vector2::new(0.0, -1.0), -y0),
            ],
            0.0,
        )
        .unwrap(),
    )
}

/// The bay of `scenarios/dead-end.toml` (without its χ).
fn bay() -> Vec<Obstacle> {
    vec![
        rect(2.0, 2.6, -3.0, 3.0),
        rect(-2.0, 2.6, 2.4, 3.0),
        rect(-2.0, 2.6, -3.0, -2.4),
    ]
}

/// A square room [-3, 3]² with 0.5 m walls around the origin and a door of width `w`
/// centred on y = 0 in its right wall.
fn room(w: f64) -> Vec<Obstacle> {
    vec![
        rect(-3.5, 3.5, 3.0, 3.5),
        rect(-3.5, 3.5, -3.5, -3.0),
        rect(-3.5, -3.0, -3.0, 3.0),
        rect(3.0, 3.5, 0.5 * w, 3.0),
        rect(3.0, 3.5, -3.0, -0.5 * w),
    ]
}

#[test]
fn clearance_grid_is_the_exact_distance_below_the_cap() {
    let obs = bay();
    let spec = GridSpec::covering(&obs, &[], 1.0, 0.1, 1_000_000);
    let c = clearance(&obs, &spec, 0.7);
    for k in (0..spec.len()).step_by(7) {
        let x = spec.node_at(k);
        let exact = obs
            .iter()
            .map(|o| o.signed_distance(&x))
            .fold(f64::INFINITY, f64::min);
        assert_eq!(c[k], exact.min(0.7), "node {k} at {x:?}");
    }
}

#[test]
fn fast_marching_approximates_the_euclidean_distance() {
    let goal = Vector2::new(0.3, -0.2);
    let plan = Plan::new(
        &[],
        &goal,
        &[Vector2::new(-8.0, -8.0), Vector2::new(8.0, 8.0)],
        &PlanParams::default(),
    );
    let s = *plan.spec();
    let (mut worst_rel, mut worst_angle): (f64, f64) = (0.0, 0.0);
    for j in (0..s.ny).step_by(5) {
        for i in (0..s.nx).step_by(5) {
            let x = s.node(i, j);
            let d = (x - goal).norm();
            // Off the source, and inside the grid (the probe below is offset up-right).
            if d < 1.0 || i + 1 >= s.nx || j + 1 >= s.ny {
                continue;
            }
            worst_rel = worst_rel.max((plan.node_value(i, j) - d).abs() / d);
            use asgism_core::NavField;
            let (_, g) = plan.eval(&(x + Vector2::new(0.013, 0.021)));
            let want = (x - goal) / d;
            worst_angle = worst_angle.max((g.normalize().dot(&want)).clamp(-1.0, 1.0).acos());
        }
    }
    // First-order fast marching overestimates by a few per cent, most along the
    // diagonals (measured 4.4 % at 1 m from the source on this 0.05 m grid).
    assert!(worst_rel < 0.05, "relative error {worst_rel}");
    assert!(worst_angle < 0.1, "gradient off by {worst_angle} rad");
}

/// Every node but the four around the goal has a 4-neighbour with a smaller `T`: no
/// local minimum, in the bay or anywhere else.
#[test]
fn the_field_has_no_local_minimum_but_the_goal() {
    let goal = Vector2::new(8.0, 0.0);
    let plan = Plan::new(
        &bay(),
        &goal,
        &[Vector2::new(-8.0, 0.0)],
        &PlanParams::default(),
    );
    let s = *plan.spec();
    let (gi, gj, _, _) = s.cell(&goal);
    for j in 0..s.ny {
        for i in 0..s.nx {
            if (i == gi || i == gi + 1) && (j == gj || j == gj + 1) {
                continue;
            }
            let t = plan.node_value(i, j);
            let mut lower = false;
            for (di, dj) in [(-1i64, 0i64), (1, 0), (0, -1), (0, 1)] {
                let (a, b) = (i as i64 + di, j as i64 + dj);
                if a >= 0 && b >= 0 && (a as usize) < s.nx && (b as usize) < s.ny {
                    lower |= plan.node_value(a as usize, b as usize) < t;
                }
            }
            assert!(
                lower,
                "local minimum at node ({i}, {j}) = {:?}",
                s.node(i, j)
            );
        }
    }
}

/// The descent of `T` from deep inside the bay leaves it through the mouth and reaches
/// the goal, in the plan's free space all the way.
#[test]
fn descent_leaves_the_dead_end() {
    let obs = bay();
    let goal = Vector2::new(8.0, 0.0);
    let params = PlanParams::default();
    let plan = Plan::new(&obs, &goal, &[Vector2::new(-8.0, 0.0)], &params);
    let path = plan.extract_path(&Vector2::new(1.2, 0.3), 0.02, 100_000);
    assert_eq!(*path.last().unwrap(), goal, "ended at {:?}", path.last());
    assert!(path.iter().any(|p| p.x < -2.0), "never left the bay");
    for p in &path {
        let c = obs
            .iter()
            .map(|o| o.signed_distance(p))
            .fold(f64::INFINITY, f64::min);
        assert!(
            c >= params.connect_radius - 2.0 * plan.spec().h,
            "{p:?}: clearance {c}"
        );
    }
}

#[test]
fn path_check_tells_open_from_closed() {
    let r = 0.3;
    let start = Vector2::new(-8.0, 0.0);
    let inside = Vector2::new(0.0, 0.0);
    // A door narrower than the disc, then one a grid step wider than it.
    assert_eq!(
        path_exists(&room(0.55), &start, &inside, r, 0.05, 3.0),
        Reach::Enclosed
    );
    assert_eq!(
        path_exists(&room(0.0), &start, &inside, r, 0.05, 3.0),
        Reach::Enclosed
    );
    assert_eq!(
        path_exists(&room(0.75), &start, &inside, r, 0.05, 3.0),
        Reach::Exists
    );
    assert_eq!(
        path_exists(&room(0.75), &Vector2::new(3.2, 2.0), &inside, r, 0.05, 3.0),
        Reach::StartBlocked
    );
    assert_eq!(
        path_exists(&room(0.75), &start, &Vector2::new(2.9, 1.0), r, 0.05, 3.0),
        Reach::GoalBlocked
    );
    assert_eq!(
        path_exists(&bay(), &start, &Vector2::new(8.0, 0.0), r, 0.05, 3.0),
        Reach::Exists
    );
    // The plan's own connectivity agrees.
    let plan = |w: f64| {
        Plan::new(
            &room(w),
            &inside,
            &[start],
            &PlanParams {
                connect_radius: r,
                ..PlanParams::default()
            },
        )
    };
    assert_eq!(plan(0.55).reach(&start), Reach::Enclosed);
    assert_eq!(plan(0.75).reach(&start), Reach::Exists);
}
