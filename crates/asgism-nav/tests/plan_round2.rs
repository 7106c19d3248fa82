//! The plan of issue #23 (round 2), premise by premise: the exact segment test is
//! sound (and exact along a face), a door one grid step wider than the disc is open at
//! any offset to the grid, a wall thinner than the grid between two rows of nodes is
//! not crossed by the plan, far isolated obstacles do not coarsen the grid, and a goal
//! closer to an obstacle than the keep-out is moved to the nearest free node within the
//! slack.

use asgism_core::{Obstacle, Polygon};
use asgism_nav::grid::{segment_clears, GridSpec};
use asgism_nav::{Plan, PlanParams};
use nalgebra::{Matrix2, Vector2};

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

fn clearance(obs: &[Obstacle], x: &Vector2<f64>) -> f64 {
    obs.iter()
        .map(|o| o.signed_distance(x))
        .fold(f64::INFINITY, f64::min)
}

/// Whenever the test says "clear", 2,001 samples along the segment agree (soundness);
/// it says "clear" for a segment parallel to a face just outside the radius
/// (exactness along a face).
#[test]
fn segment_test_is_sound_and_exact_along_a_face() {
    let obs = [
        rect(0.0, 1.0, 0.0, 0.5),
        Obstacle::Circle {
            center: Vector2::new(3.0, 0.0),
            radius: 0.4,
            chi: 0.0,
        },
        Obstacle::Ellipse {
            center: Vector2::new(-2.0, 1.0),
            a: Matrix2::new(4.0, 1.0, 1.0, 2.0),
            chi: 0.0,
        },
    ];
    let r = 0.3;
    let mut state = 7u64;
    let mut u = |lo: f64, hi: f64| {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((state >> 11) as f64 / (1u64 << 53) as f64)
    };
    let mut cleared = 0;
    for _ in 0..4000 {
        let a = Vector2::new(u(-3.5, 4.0), u(-1.5, 2.5));
        let b = a + Vector2::new(u(-0.3, 0.3), u(-0.3, 0.3));
        if segment_clears(&obs, &a, &b, r) {
            cleared += 1;
            let m = (0..=2000)
                .map(|k| clearance(&obs, &(a + (b - a) * (k as f64 / 2000.0))))
                .fold(f64::INFINITY, f64::min);
            assert!(m >= r - 1e-9, "{a:?}–{b:?}: said clear, sampled {m}");
        }
    }
    assert!(cleared > 1000, "only {cleared} cleared");
    // Along the top face of the rectangle at r + 1e-6: clear; at r − 1e-6: not.
    let y = 0.5 + r;
    assert!(segment_clears(
        &obs,
        &Vector2::new(0.2, y + 1e-6),
        &Vector2::new(0.25, y + 1e-6),
        r
    ));
    assert!(!segment_clears(
        &obs,
        &Vector2::new(0.2, y - 1e-6),
        &Vector2::new(0.25, y - 1e-6),
        r
    ));
}

/// A room whose only way in is a door of width `w` at height `y0` in a wall `t` thick.
fn room(w: f64, y0: f64, t: f64) -> Vec<Obstacle> {
    vec![
        rect(-3.5, 3.5 + t, 3.0, 3.5),
        rect(-3.5, 3.5 + t, -3.5, -3.0),
        rect(-3.5, -3.0, -3.0, 3.0),
        rect(3.0, 3.0 + t, y0 + w, 3.0),
        rect(3.0, 3.0 + t, -3.0, y0),
    ]
}

/// `2(r + m) + h = 0.65 m` is open at 20 offsets to the grid; 0.58 m (narrower than
/// the disc) is not.
#[test]
fn a_door_one_step_wider_than_the_disc_is_open_at_any_offset() {
    let params = PlanParams::default();
    let start = Vector2::new(8.0, 0.0);
    for k in 0..20 {
        let y0 = -0.3 + 0.0123 * k as f64;
        let obs = room(0.65, y0, 0.3);
        let plan = Plan::new(&obs, &Vector2::new(0.0, 0.0), &[start], &params);
        assert!(
            plan.reach(&start).exists(),
            "door at y0 = {y0}: {:?}",
            plan.reach(&start)
        );
        let obs = room(0.58, y0, 0.3);
        let plan = Plan::new(&obs, &Vector2::new(0.0, 0.0), &[start], &params);
        assert!(
            !plan.reach(&start).exists(),
            "0.58 m door at y0 = {y0} is open"
        );
    }
}

/// A 2 cm wall lying between two rows of nodes, 30 m long, with the goal 2 m behind it:
/// the descent of `T` goes around it, never through it — also with a keep-out band as
/// cheap as free space (slowness 2), where only the marked cells the wall touches
/// (conservative rasterisation) stop the front.
#[test]
fn a_wall_thinner_than_the_grid_is_not_crossed() {
    let mut walls_between_rows = 0;
    for (k, band) in (0..5).flat_map(|k| [(k, 1000.0), (k, 2.0)]) {
        let params = PlanParams {
            band_slowness: band,
            ..PlanParams::default()
        };
        // Offsets within a cell of the grid the plan will build.
        let y = 0.011 + 0.009 * k as f64;
        let obs = [rect(-15.0, 15.0, y, y + 0.02)];
        let start = Vector2::new(0.0, -2.0);
        let goal = Vector2::new(0.0, 2.0);
        // (0, −20) fixes the grid's origin, so the wall's offset to the rows varies.
        let plan = Plan::new(&obs, &goal, &[start, Vector2::new(0.0, -20.0)], &params);
        let spec = plan.spec();
        let below = ((y - spec.origin.y) / spec.h).floor();
        let above = ((y + 0.02 - spec.origin.y) / spec.h).floor();
        walls_between_rows += (below == above) as usize;
        let path = plan.extract_path(&start, 0.02, 200_000);
        let end = *path.last().unwrap();
        assert!(
            (end - plan.goal()).norm() < 0.05,
            "wall at {y}: ended at {end:?}"
        );
        for w in path.windows(2) {
            let crosses = w[0].y.min(w[1].y) <= y + 0.02
                && w[0].y.max(w[1].y) >= y
                && w[0].x.abs().min(w[1].x.abs()) < 15.0;
            assert!(!crosses, "wall at {y}: path crosses at {:?}", w[0]);
        }
        assert!(
            path.iter().any(|p| p.x.abs() > 15.0),
            "wall at {y}: never went round"
        );
    }
    assert!(
        walls_between_rows >= 2,
        "{walls_between_rows} walls between rows"
    );
}

/// Four posts 200 m away do not coarsen the grid of a room.
#[test]
fn far_posts_do_not_coarsen_the_grid() {
    let mut obs = vec![rect(-1.0, 1.0, 3.0, 3.5)];
    for (x, y) in [
        (200.0, 200.0),
        (-200.0, 200.0),
        (200.0, -200.0),
        (-200.0, -200.0),
    ] {
        obs.push(rect(x, x + 0.1, y, y + 0.1));
    }
    let spec = GridSpec::covering(
        &obs,
        &[Vector2::new(0.0, 0.0), Vector2::new(0.0, 6.0)],
        3.0,
        0.05,
        4_000_000,
    );
    assert_eq!(spec.h, 0.05);
    assert!(spec.len() < 100_000, "{} nodes", spec.len());
}

/// A goal 0.15 m from a wall (keep-out 0.3 m) moves, within the slack, to a node of
/// clearance ≥ 0.325 m; with no slack it stays and is blocked.
#[test]
fn a_goal_inside_the_keep_out_moves_within_the_slack() {
    let obs = [rect(-5.0, 5.0, 1.0, 1.5)];
    let goal = Vector2::new(0.0, 0.85);
    let start = Vector2::new(0.0, -3.0);
    let plan = Plan::new(
        &obs,
        &goal,
        &[start],
        &PlanParams {
            goal_slack: 0.3,
            ..PlanParams::default()
        },
    );
    let g = plan.goal();
    assert!((g - goal).norm() <= 0.3, "{g:?}");
    assert!(
        clearance(&obs, &g) >= 0.325,
        "{g:?}: {}",
        clearance(&obs, &g)
    );
    assert!((g - goal).norm() < 0.175 + 0.05, "not the nearest: {g:?}");
    assert!(plan.reach(&start).exists());
    let plan = Plan::new(&obs, &goal, &[start], &PlanParams::default());
    assert_eq!(plan.goal(), goal);
    assert!(!plan.reach(&start).exists());
}
