//! Unit tests of the dynamic-window controller.

use super::bounds::Bounds;
use super::pythonrobotics::arange_len;
use super::*;
use libm::sqrt;
use nalgebra::Matrix2;

/// Without obstacles and facing the goal, the best command speeds up straight on.
#[test]
fn free_space_plan_accelerates_towards_the_goal() {
    let dwa = Dwa::new(
        DwaParams::fox1997(),
        DiffDriveParams::default(),
        Vector2::new(10.0, 0.0),
        [] as [Obstacle; 0],
    );
    let ((v, w), score) = dwa.plan((0.0, 0.0, 0.0), 0.5, 0.0);
    assert!(score.is_some());
    assert!((v - 0.6).abs() < 1e-12, "v = {v}");
    assert!(w.abs() < 1e-12, "ω = {w}");
}

/// SplitMix64: a small deterministic generator for the cases below.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// `cos_sin` is `(cos, sin)` bit for bit, on tiny, ordinary and huge angles.
#[test]
fn cos_sin_is_cos_and_sin_bit_for_bit() {
    let mut rng = Rng(1);
    for i in 0..200_000 {
        let th = match i % 4 {
            0 => rng.range(-8.0, 8.0),
            1 => rng.range(-1.0, 1.0) * libm::pow(10.0, rng.range(-12.0, 0.0)),
            2 => (rng.next() - 0.5) * 1e6,
            _ => (i / 4) as f64 * 0.5 * PI * if i % 8 == 3 { 1.0 } else { -1.0 },
        };
        let (c, s) = cos_sin(th);
        assert_eq!(c.to_bits(), cos(th).to_bits(), "cos {th:e}");
        assert_eq!(s.to_bits(), sin(th).to_bits(), "sin {th:e}");
    }
}

/// The bound-first search of the `pythonrobotics` window gives the command and cost
/// of the sequential search bit for bit: random scenes of an ellipse, a circle and
/// a triangle, random poses and previous commands, random gains (all zero in one
/// case of eight, where every sample ties and the last admissible one wins) and
/// resolutions; and it is the search that ran (not the fallback) in most cases.
#[test]
fn bound_first_search_is_the_sequential_search_bit_for_bit() {
    let mut rng = Rng(7);
    let mut searched = 0;
    let mut admissible = 0;
    let cases = 4000;
    for case in 0..cases {
        let a11 = rng.range(0.1, 1.5);
        let a22 = rng.range(0.1, 1.5);
        let a12 = rng.range(-0.9, 0.9) * sqrt(a11 * a22);
        let (cx, cy) = (rng.range(-4.0, 4.0), rng.range(-4.0, 4.0));
        let (tx, ty) = (rng.range(-4.0, 4.0), rng.range(-4.0, 4.0));
        let obs = [
            Obstacle::Ellipse {
                center: Vector2::new(rng.range(-4.0, 4.0), rng.range(-4.0, 4.0)),
                a: Matrix2::new(a11, a12, a12, a22),
                chi: rng.range(0.0, 0.5),
            },
            Obstacle::Circle {
                center: Vector2::new(cx, cy),
                radius: rng.range(0.2, 1.5),
                chi: 0.0,
            },
            Obstacle::Polygon(
                crate::obstacle::Polygon::from_half_planes(
                    &[
                        (Vector2::new(-1.0, -1.0), -(tx + ty) - 1.0),
                        (Vector2::new(1.0, 0.0), tx + 1.0),
                        (Vector2::new(0.0, 1.0), ty + 1.0),
                    ],
                    0.0,
                )
                .unwrap(),
            ),
        ];
        let mut params = DwaParams::default();
        if case % 8 == 0 {
            params.to_goal_cost_gain = 0.0;
            params.speed_cost_gain = 0.0;
            params.obstacle_cost_gain = 0.0;
        } else {
            params.to_goal_cost_gain = rng.range(0.0, 1.0);
            params.speed_cost_gain = rng.range(0.0, 2.0);
            params.obstacle_cost_gain = rng.range(0.0, 2.0);
        }
        if case % 3 == 0 {
            params.v_resolution = rng.range(0.01, 0.1);
            params.yaw_rate_resolution = rng.range(0.01, 0.1);
            params.margin = rng.range(0.0, 0.6);
        }
        let goal = Vector2::new(rng.range(-6.0, 6.0), rng.range(-6.0, 6.0));
        let fast = Dwa::new(params, DiffDriveParams::default(), goal, obs);
        let slow = fast.clone().with_sequential_search(true);
        let pose = (
            rng.range(-6.0, 6.0),
            rng.range(-6.0, 6.0),
            rng.range(-4.0, 4.0),
        );
        let (v, w) = (rng.range(-0.5, 1.0), rng.range(-1.5, 1.5));
        let ((fv, fw), fj) = fast.plan(pose, v, w);
        let ((sv, sw), sj) = slow.plan(pose, v, w);
        assert_eq!(
            (fv.to_bits(), fw.to_bits(), fj.map(f64::to_bits)),
            (sv.to_bits(), sw.to_bits(), sj.map(f64::to_bits)),
            "case {case}: bound first ({fv}, {fw}, {fj:?}), sequential ({sv}, {sw}, {sj:?})"
        );
        admissible += usize::from(fj.is_some());
        // Did the bound-first search run? (The same window as `plan_pythonrobotics`.)
        let p = Vector2::new(pose.0, pose.1);
        let d_goal = (goal - p).norm();
        if d_goal > params.stop_radius {
            let t = params.period;
            let cap = sqrt(2.0 * params.accel * d_goal).min(params.v_max);
            let v_hi = (v + params.accel * t).min(cap);
            let v_lo = (v - params.accel * t).max(params.v_min).min(v_hi);
            let w_hi = (w + params.yaw_accel * t).min(params.omega_max);
            let w_lo = (w - params.yaw_accel * t).max(-params.omega_max).min(w_hi);
            let bounds = Bounds::new(fast.obstacles.as_ref());
            let r0 = fast.distance_below_with(&bounds, &p, f64::INFINITY);
            let n_v = arange_len(v_lo, v_hi, params.v_resolution);
            let n_w = arange_len(w_lo, w_hi, params.yaw_rate_resolution);
            if fast
                .search_bounded(&bounds, pose, r0, (v_lo, n_v), (w_lo, n_w))
                .is_some()
            {
                searched += 1;
            }
        }
    }
    assert!(
        searched > cases * 9 / 10,
        "bound first in {searched} of {cases}"
    );
    assert!(admissible > cases / 2, "{admissible} of {cases} admissible");
}

/// An obstacle ahead inside the braking distance makes driving on inadmissible, and
/// the planner slows down; farther away it keeps the speed.
#[test]
fn obstacle_ahead_inside_the_braking_distance_slows_down() {
    let obs = [Obstacle::Circle {
        center: Vector2::new(1.3, 0.0),
        radius: 0.5,
        chi: 0.0,
    }];
    let dwa = Dwa::new(
        DwaParams::fox1997(),
        DiffDriveParams::default(),
        Vector2::new(10.0, 0.0),
        obs,
    );
    // Inflated boundary 0.3 m ahead; braking from 0.8 m/s at 1 m/s² takes 0.32 m.
    assert_eq!(dwa.score((0.0, 0.0, 0.0), 0.8, 0.0), None);
    let ((v, _), _) = dwa.plan((0.0, 0.0, 0.0), 0.8, 0.0);
    assert!(v < 0.8, "v = {v}");
    let ((v, _), score) = dwa.plan((-3.0, 0.0, 0.0), 0.8, 0.0);
    assert!(score.is_some() && v >= 0.8, "v = {v}");
}
