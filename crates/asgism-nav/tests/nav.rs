//! The planner of `asg-ism-safe`: the clearance grid is exact, fast marching
//! approximates the Euclidean distance in free space, the field has no local minimum
//! but the goal (so its descent leaves a dead end), and the flood-fill path check
//! tells an open door from one narrower than the disc; and, for the plan of issue #23
//! (round 2), the exact segment test, doors one grid step wider than the disc at any
//! offset, thin walls between grid rows, far posts and the goal slack.

use asgism_core::{Obstacle, Polygon};
use asgism_nav::grid::{clearance, segment_clears, GridSpec};
use asgism_nav::reach::{path_exists, Reach};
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

// ---- Round 2 of the plan (issue #23), premise by premise: the exact segment test is
// sound (and exact along a face), a door one grid step wider than the disc is open at
// any offset to the grid, a wall thinner than the grid between two rows of nodes is not
// crossed by the plan, far isolated obstacles do not coarsen the grid, and a goal closer
// to an obstacle than the keep-out is moved to the nearest free node within the slack.

fn min_distance(obs: &[Obstacle], x: &Vector2<f64>) -> f64 {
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
    let mut cleared = 0;
    for k in 0..4000 {
        // A deterministic spread of starts and short segments over the obstacles.
        let (i, j) = (k % 80, k / 80);
        let a = Vector2::new(-3.5 + 7.5 * i as f64 / 79.0, -1.5 + 4.0 * j as f64 / 49.0);
        let ang = 0.7 * k as f64;
        let b = a + Vector2::new(ang.cos(), ang.sin())
            * (0.05 + 0.25 * ((k * 7919) % 97) as f64 / 96.0);
        if segment_clears(&obs, &a, &b, r) {
            cleared += 1;
            let m = (0..=2000)
                .map(|k| min_distance(&obs, &(a + (b - a) * (k as f64 / 2000.0))))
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
fn room_at(w: f64, y0: f64, t: f64) -> Vec<Obstacle> {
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
        let obs = room_at(0.65, y0, 0.3);
        let plan = Plan::new(&obs, &Vector2::new(0.0, 0.0), &[start], &params);
        assert!(
            plan.reach(&start).exists(),
            "door at y0 = {y0}: {:?}",
            plan.reach(&start)
        );
        let obs = room_at(0.58, y0, 0.3);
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
        min_distance(&obs, &g) >= 0.325,
        "{g:?}: {}",
        min_distance(&obs, &g)
    );
    assert!((g - goal).norm() < 0.175 + 0.05, "not the nearest: {g:?}");
    assert!(plan.reach(&start).exists());
    let plan = Plan::new(&obs, &goal, &[start], &PlanParams::default());
    assert_eq!(plan.goal(), goal);
    assert!(!plan.reach(&start).exists());
}

/// The untidy queue of [`asgism_nav::field::fast_march`] against the exact order of
/// [`asgism_nav::field::fast_march_exact`] on the same slowness (the bay, a room with
/// a door and 200 random squares and circles): at the nodes of the free space (slowness
/// below the band's), the untidy `T` is within one bucket width `δ = h/8` of the exact
/// one (measured: at most 1.4e-3 m, 1.3e-4 relative), and on its own it has no local
/// minimum but the goal's
/// cell (every other node has a 4-neighbour of smaller `T`). The largest differences
/// are printed (`-- --nocapture`).
#[test]
fn untidy_queue_stays_within_its_bound_of_the_exact_order() {
    use asgism_nav::field::{fast_march, fast_march_exact, BUCKETS_PER_STEP};
    type Scene = (&'static str, Vec<Obstacle>, Vector2<f64>, Vector2<f64>);
    let scenes: Vec<Scene> = vec![
        (
            "bay",
            bay(),
            Vector2::new(-8.0, 0.0),
            Vector2::new(8.0, 0.0),
        ),
        (
            "room",
            room(0.8),
            Vector2::new(-3.0, 0.0),
            Vector2::new(3.0, 0.5),
        ),
        (
            "random",
            {
                let mut state = 11u64;
                let mut next = || {
                    state = state
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    (state >> 11) as f64 / (1u64 << 53) as f64
                };
                (0..200)
                    .map(|k| {
                        let (x, y, s) = (next() * 20.0, next() * 15.0, 0.05 + next() * 0.4);
                        if k % 2 == 0 {
                            rect(x, x + s, y, y + s)
                        } else {
                            Obstacle::Circle {
                                center: Vector2::new(x, y),
                                radius: s,
                                chi: 0.0,
                            }
                        }
                    })
                    .collect()
            },
            Vector2::new(-1.0, -1.0),
            Vector2::new(21.0, 16.0),
        ),
    ];
    let p = PlanParams::default();
    for (name, obs, start, goal) in scenes {
        let spec = GridSpec::covering(&obs, &[start, goal], p.padding, p.resolution, p.max_nodes);
        let k = p.connect_radius;
        let cap = (k + 3.0 * p.clearance_decay).max(k + 4.0 * spec.h) + spec.h;
        let slow: Vec<f64> = clearance(&obs, &spec, cap)
            .iter()
            .map(|&c| p.slowness(c, spec.h))
            .collect();
        let untidy = fast_march(&spec, &slow, &goal);
        let exact = fast_march_exact(&spec, &slow, &goal);
        let delta = spec.h / BUCKETS_PER_STEP as f64;
        let (mut worst_abs, mut worst_rel, mut free) = (0.0f64, 0.0f64, 0);
        for (kk, (&a, &b)) in untidy.iter().zip(&exact).enumerate() {
            if slow[kk] >= p.band_slowness {
                continue;
            }
            free += 1;
            let d = (a - b).abs();
            worst_abs = worst_abs.max(d);
            worst_rel = worst_rel.max(d / b.max(spec.h));
            assert!(d <= delta, "{name}: node {kk}: untidy {a} vs exact {b}");
        }
        println!("{name}: {free} free nodes, largest |untidy - exact| {worst_abs:.2e} (relative {worst_rel:.2e})");
        assert!(free > 10_000, "{name}: {free}");
        // No local minimum but the goal's cell, in the untidy field on its own.
        let (gi, gj, _, _) = spec.cell(&goal);
        for j in 0..spec.ny {
            for i in 0..spec.nx {
                if (i == gi || i == gi + 1) && (j == gj || j == gj + 1) {
                    continue;
                }
                let t = untidy[j * spec.nx + i];
                let lower = [(-1i64, 0i64), (1, 0), (0, -1), (0, 1)]
                    .iter()
                    .any(|&(di, dj)| {
                        let (a, b) = (i as i64 + di, j as i64 + dj);
                        a >= 0
                            && b >= 0
                            && (a as usize) < spec.nx
                            && (b as usize) < spec.ny
                            && untidy[b as usize * spec.nx + a as usize] < t
                    });
                assert!(lower, "{name}: local minimum at ({i}, {j})");
            }
        }
    }
}
