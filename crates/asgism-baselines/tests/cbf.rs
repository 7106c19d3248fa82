//! The CBF filter's pieces: barrier derivatives, the margin the barriers keep, the QP
//! solution, and infeasibility reported as an error rather than a fallback input.
//!
//! Along any motion `p(t)` with `ṗ`, `p̈ = u`, the barrier `h(p)` has
//! `ḣ = ∇hᵀṗ` and `ḧ = ṗᵀ∇²h ṗ + ∇hᵀu`; the QP `min ‖u − u_nom‖²` subject to one
//! half-plane `aᵀu ≥ c` is solved by the Euclidean projection of `u_nom` onto it.

use approx::assert_relative_eq;
use asgism_baselines::cbf::{barrier, Cbf, CbfParams};
use asgism_core::control::look_ahead::kinematics;
use asgism_core::obstacle::Polygon;
use asgism_core::{ControlError, Controller, DiffDriveParams, LookAhead, Obstacle, State};
use nalgebra::{Matrix2, Vector2, Vector5};

fn shapes() -> Vec<Obstacle> {
    vec![
        Obstacle::Ellipse {
            center: Vector2::new(0.0, 0.0),
            a: Matrix2::new(0.3, 0.4, 0.4, 0.9),
            chi: 0.01,
        },
        Obstacle::Circle {
            center: Vector2::new(3.0, -1.0),
            radius: 1.2,
            chi: 0.0,
        },
        Obstacle::Polygon(
            Polygon::from_half_planes(
                &[
                    (Vector2::new(-1.0, -1.0), -5.0),
                    (Vector2::new(1.0, 0.0), 4.0),
                    (Vector2::new(0.0, 1.0), 9.0),
                ],
                0.01,
            )
            .unwrap(),
        ),
    ]
}

/// `ḣ` and `ḧ` of every barrier match central differences of `h` along
/// `p(t) = p₀ + v t + ½ u t²` (away from polygon face switches).
#[test]
fn barrier_derivatives_match_finite_differences() {
    let p0 = Vector2::new(5.5, 6.5);
    let v = Vector2::new(-0.7, 0.4);
    let u = Vector2::new(0.3, -1.1);
    let at = |t: f64| (p0 + v * t + u * (0.5 * t * t), v + u * t);
    for ob in shapes() {
        let b = barrier(&ob, 0.5, &p0, &v);
        let h = |t: f64| {
            let (p, pd) = at(t);
            barrier(&ob, 0.5, &p, &pd).h
        };
        let dt = 1e-4;
        let hd = (h(dt) - h(-dt)) / (2.0 * dt);
        let hdd = (h(dt) - 2.0 * h(0.0) + h(-dt)) / (dt * dt);
        assert_relative_eq!(b.h_dot, hd, epsilon = 1e-6);
        assert_relative_eq!(b.curvature + b.grad.dot(&u), hdd, epsilon = 1e-5);
    }
}

/// Wherever a barrier is non-negative, the point is at least the margin away from the
/// forbidden area (exact distance): the barriers are conservative.
#[test]
fn barriers_keep_at_least_the_margin() {
    let margin = 0.5;
    for ob in shapes() {
        let mut checked = 0;
        for i in -120..=120 {
            for j in -120..=120 {
                let p = Vector2::new(i as f64 * 0.1, j as f64 * 0.1);
                if barrier(&ob, margin, &p, &Vector2::zeros()).h >= 0.0 {
                    assert!(
                        ob.signed_distance(&p) >= margin - 1e-9,
                        "{ob:?} at {p:?}: distance {}",
                        ob.signed_distance(&p)
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked > 1000);
    }
}

fn lookahead_state(x: f64, y: f64, th: f64, dphi: Vector2<f64>) -> State {
    State {
        q: Vector5::new(x, y, th, 0.0, 0.0),
        dphi,
    }
}

/// With one violated constraint the QP solution is the projection of `u_nom` onto
/// `{aᵀu ≥ c}` (to solver tolerance), and the constraint holds.
#[test]
fn qp_solution_is_the_projection_onto_the_active_constraint() {
    let model = DiffDriveParams::default();
    let la = LookAhead { l: 0.15 };
    let params = CbfParams::default();
    let obs = vec![Obstacle::Circle {
        center: Vector2::new(2.0, 0.0),
        radius: 0.5,
        chi: 0.0,
    }];
    let mut cbf = Cbf::new(params, model, la, Vector2::new(10.0, 0.0), obs.clone());
    // Heading at the circle at speed: the nominal law accelerates into it.
    let meas = lookahead_state(0.2, 0.1, 0.0, Vector2::new(8.0, 8.0));
    let (u, u_nom) = cbf.filter(&meas).unwrap();
    assert_eq!(cbf.qp_solves(), 1);
    let (p, pd) = kinematics(&model, &la, &meas);
    let b = barrier(&obs[0], params.margin, &p, &pd);
    let c = -(b.curvature + params.k1 * b.h_dot + params.k0 * b.h);
    assert!(
        b.grad.dot(&u_nom) < c,
        "the nominal input must violate the constraint for this test"
    );
    let want = u_nom + b.grad * ((c - b.grad.dot(&u_nom)) / b.grad.norm_squared());
    assert_relative_eq!(u, want, epsilon = 1e-6);
    assert!(b.grad.dot(&u) >= c - 1e-6);
}

/// Far from every obstacle the filter leaves the nominal input alone and needs no QP.
#[test]
fn inactive_filter_passes_the_nominal_input() {
    let mut cbf = Cbf::new(
        CbfParams::default(),
        DiffDriveParams::default(),
        LookAhead { l: 0.15 },
        Vector2::new(10.0, 0.0),
        shapes(),
    );
    let meas = lookahead_state(-9.0, -9.0, 0.0, Vector2::zeros());
    let (u, u_nom) = cbf.filter(&meas).unwrap();
    assert_eq!(u, u_nom);
    assert_eq!(cbf.qp_solves(), 0);
}

/// Between two obstacles whose inflated regions overlap, at rest, the two constraints
/// ask for accelerations in opposite directions: the QP is infeasible and the update
/// fails with `Infeasible` — no torque is returned.
#[test]
fn contradictory_constraints_are_reported_as_infeasible() {
    let a = Matrix2::new(1.0 / 16.0, 0.0, 0.0, 1.0 / 2.25);
    let obs = vec![
        Obstacle::Ellipse {
            center: Vector2::new(0.0, 2.4),
            a,
            chi: 0.01,
        },
        Obstacle::Ellipse {
            center: Vector2::new(0.0, -2.4),
            a,
            chi: 0.01,
        },
    ];
    let params = CbfParams {
        margin: 1.0,
        ..CbfParams::default()
    };
    let mut cbf = Cbf::new(
        params,
        DiffDriveParams::default(),
        LookAhead { l: 0.15 },
        Vector2::new(10.0, 0.0),
        obs,
    );
    let meas = lookahead_state(-0.15, 0.0, 0.0, Vector2::zeros());
    assert!(cbf.barriers(&meas).iter().all(|b| b.h < 0.0));
    cbf.reset(0.0, &meas);
    assert_eq!(cbf.update(0.0, &meas), Err(ControlError::Infeasible));
    // An acceleration bound below what one barrier alone needs is infeasible too.
    let obs = vec![Obstacle::Circle {
        center: Vector2::new(0.0, 0.0),
        radius: 1.0,
        chi: 0.0,
    }];
    let params = CbfParams {
        accel_limit: 0.01,
        ..CbfParams::default()
    };
    let mut cbf = Cbf::new(
        params,
        DiffDriveParams::default(),
        LookAhead { l: 0.15 },
        Vector2::new(10.0, 0.0),
        obs,
    );
    let meas = lookahead_state(1.2 - 0.15, 0.0, 0.0, Vector2::zeros());
    assert!(cbf.barriers(&meas)[0].h < 0.0);
    assert_eq!(cbf.update(0.0, &meas), Err(ControlError::Infeasible));
}
