//! Unit tests of `asg-ism-safe`.

use super::*;
use approx::assert_relative_eq;

/// A straight-line field towards a goal (no obstacle in the way).
struct Straight(Vector2<f64>);
impl NavField for Straight {
    fn eval(&self, p: &Vector2<f64>) -> (f64, Vector2<f64>) {
        let d = p - self.0;
        let n = d.norm();
        (n, if n > 0.0 { d / n } else { Vector2::zeros() })
    }
}

fn wall() -> [Obstacle; 1] {
    [Obstacle::Circle {
        center: Vector2::new(2.0, 0.0),
        radius: 1.0,
        chi: 0.0,
    }]
}

/// Facing the obstacle with h = 0 the forward speed is clamped to 0 but the
/// lateral part passes; backing away is left alone; far obstacles are skipped.
#[test]
fn filter_clamps_only_the_forward_speed() {
    let obs = wall();
    let a = Vector2::new(0.7, 0.0);
    let e = Vector2::new(1.0, 0.0);
    let f = safety_filter(&obs, &a, &e, &Vector2::new(0.8, 0.3), 0.3, 2.0, 0.5, 0.0);
    assert!(f.feasible);
    assert_relative_eq!(f.h_min, 0.0, epsilon = 1e-9);
    assert_relative_eq!(f.v, Vector2::new(0.0, 0.3), epsilon = 1e-6);
    assert!(f.slack >= -1e-9);
    let f = safety_filter(&obs, &a, &e, &Vector2::new(-0.5, 0.3), 0.3, 2.0, 0.5, 0.0);
    assert_relative_eq!(f.v, Vector2::new(-0.5, 0.3), epsilon = 1e-12);
    // h = 0.2: σ ≤ α h / |γ| = 0.4.
    let a = Vector2::new(0.5, 0.0);
    let f = safety_filter(&obs, &a, &e, &Vector2::new(1.0, 0.0), 0.3, 2.0, 0.5, 0.0);
    assert_relative_eq!(f.v.x, 0.4, epsilon = 1e-6);
    let far = Vector2::new(-5.0, 0.0);
    let f = safety_filter(&obs, &far, &e, &Vector2::new(1.0, 0.0), 0.3, 2.0, 0.5, 0.0);
    assert_eq!((f.evaluated, f.v), (0, Vector2::new(1.0, 0.0)));
}

/// Blocked head-on, the circulation turns the clamped forward speed into a lateral
/// one (left by default); blocked at an angle, it turns away from the obstacle.
/// The forward part is the QP's either way.
#[test]
fn circulation_turns_a_blocked_vehicle() {
    let obs = wall();
    let e = Vector2::new(1.0, 0.0);
    let a = Vector2::new(0.7, 0.0);
    let f = safety_filter(&obs, &a, &e, &Vector2::new(0.8, 0.0), 0.3, 2.0, 0.5, 1.0);
    assert_relative_eq!(f.v, Vector2::new(0.0, 0.8), epsilon = 1e-6);
    assert!(f.slack >= -1e-9);
    // The obstacle ahead and to the left (+y): turn right (−e⊥).
    let a = Vector2::new(2.0 - 1.3 * 0.8, -1.3 * 0.6);
    let f = safety_filter(&obs, &a, &e, &Vector2::new(0.8, 0.0), 0.3, 2.0, 0.5, 1.0);
    assert!(f.v.x.abs() < 1e-6 && f.v.y < -0.5, "{:?}", f.v);
}

#[test]
fn bounding_circles_contain_the_shapes() {
    let e = Obstacle::Ellipse {
        center: Vector2::new(1.0, 2.0),
        a: Matrix2::new(0.3, 0.4, 0.4, 0.9),
        chi: 0.01,
    };
    let (c, r) = bounding_circle(&e);
    for k in 0..3600 {
        let t = k as f64 * core::f64::consts::TAU / 3600.0;
        let p = c + Vector2::new(libm::cos(t), libm::sin(t)) * (r + 1e-9);
        assert!(e.signed_distance(&p) >= 0.0);
    }
    assert!(e.signed_distance(&(c + Vector2::new(0.0, 0.0))) < 0.0);
}

#[test]
fn default_params_are_valid_and_bad_ones_named() {
    assert_eq!(AsgIsmSafeParams::default().validate(), Ok(()));
    let p = AsgIsmSafeParams {
        lambda: 1.5,
        ..AsgIsmSafeParams::default()
    };
    assert_eq!(p.validate().unwrap_err().0, "lambda");
    let p = AsgIsmSafeParams {
        margin: 0.0,
        ..AsgIsmSafeParams::default()
    };
    assert_eq!(p.validate().unwrap_err().0, "margin");
}

/// s = 0 at the first update after a reset, whatever the initial velocity.
#[test]
fn sliding_variable_starts_at_zero() {
    let obs = wall();
    let mut c = AsgIsmSafe::new(
        AsgIsmSafeParams::default(),
        DiffDriveParams::default(),
        Straight(Vector2::new(-10.0, 3.0)),
        &obs[..],
    );
    let st = State {
        q: nalgebra::Vector5::new(-1.0, 0.0, 0.3, 0.0, 0.0),
        dphi: Vector2::new(4.0, 2.0),
    };
    c.reset(0.0, &st);
    c.update(0.0, &st).unwrap();
    assert_eq!(c.last_step().s, Vector2::zeros());
    assert!(c.last_step().tau.iter().all(|v| v.is_finite()));
}

#[test]
fn stop_at_rest_reports_no_path() {
    let obs = wall();
    let mut c = AsgIsmSafe::new(
        AsgIsmSafeParams::default(),
        DiffDriveParams::default(),
        Straight(Vector2::new(-10.0, 3.0)),
        &obs[..],
    );
    c.stop = true;
    let st = State::at_rest(-1.0, 0.0, 0.0);
    c.reset(0.0, &st);
    assert_eq!(c.update(0.0, &st), Err(ControlError::NoPath));
}
