//! `mppi`: reproducibility, the noise and the temperature matter, the parameter rules,
//! the distance grid's error bound, and a short closed loop on a kinematic vehicle.

use asgism_baselines::mppi::{softmax, DistanceField};
use asgism_baselines::{Mppi, MppiParams};
use asgism_core::{Controller, DiffDriveParams, Obstacle, State};
use nalgebra::Vector2;

/// One circle at (3, 0.9) of radius 0.5 (0.4 m above the path); start (0, 0) heading +x, goal (6, 0).
fn scene() -> (Vec<Obstacle>, Vector2<f64>, Vec<Vector2<f64>>) {
    let obs = vec![Obstacle::Circle {
        center: Vector2::new(3.0, 0.9),
        radius: 0.5,
        chi: 0.0,
    }];
    let goal = Vector2::new(6.0, 0.0);
    // A straight path below the circle, points 0.05 m apart.
    let path = (0..=120)
        .map(|i| Vector2::new(i as f64 * 0.05, 0.0))
        .collect();
    (obs, goal, path)
}

fn controller(params: MppiParams) -> Mppi {
    let (obs, goal, path) = scene();
    let mut c = Mppi::new(
        params,
        DiffDriveParams::default(),
        &obs,
        goal,
        &[Vector2::zeros()],
    );
    c.set_path(&path);
    c
}

/// A small batch keeps the tests quick.
fn small() -> MppiParams {
    MppiParams {
        batch_size: 200,
        ..MppiParams::default()
    }
}

/// Runs `steps` re-plans on a kinematic vehicle that follows the command exactly
/// (`dt` = the period); returns the commands and the torques.
fn drive(c: &mut Mppi, steps: usize) -> Vec<(f64, f64, f64, f64)> {
    let m = DiffDriveParams::default();
    let mut st = State::at_rest(0.0, 0.0, 0.0);
    c.reset(0.0, &st);
    let dt = c.params.period;
    let mut out = Vec::new();
    for i in 0..steps {
        let t = i as f64 * dt;
        let tau = c.update(t, &st).unwrap();
        let (v, w) = c.command();
        out.push((v, w, tau[0], tau[1]));
        let th = st.q[2];
        st.q[0] += v * th.cos() * dt;
        st.q[1] += v * th.sin() * dt;
        st.q[2] += w * dt;
        st.dphi = Vector2::new((v + w * m.l) / m.r, (v - w * m.l) / m.r);
    }
    out
}

#[test]
fn same_seed_gives_the_same_commands_bit_for_bit() {
    let a = drive(&mut controller(small()), 60);
    let mut c = controller(small());
    let b = drive(&mut c, 60);
    // And again after a reset of the same instance.
    let again = drive(&mut c, 60);
    let bits = |x: &[(f64, f64, f64, f64)]| {
        x.iter()
            .flat_map(|r| [r.0.to_bits(), r.1.to_bits(), r.2.to_bits(), r.3.to_bits()])
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(bits(&a), bits(&again));
    // Another seed gives other commands.
    let other = drive(&mut controller(MppiParams { seed: 1, ..small() }), 60);
    assert_ne!(bits(&a), bits(&other));
}

/// From rest with an all-zero mean, only the noise can move the vehicle: after the
/// first re-plan the command must be a forward speed (without the noise every sample
/// is the zero sequence and the command stays exactly 0).
#[test]
fn the_noise_moves_the_vehicle_off_the_zero_sequence() {
    let mut c = controller(small());
    let st = State::at_rest(0.0, 0.0, 0.0);
    c.reset(0.0, &st);
    c.update(0.0, &st).unwrap();
    let (v, _) = c.command();
    // At most a Δ = 0.05 m/s from rest; its size depends on the draw (0.0069 m/s with
    // seed 0 since the 256-layer batched ziggurat): any forward speed is the noise's.
    assert!(v > 1e-3, "first command {v}");
    // And after a second of driving the vehicle has gone forward towards the goal.
    let cmds = drive(&mut controller(small()), 30);
    let travelled: f64 = cmds.iter().map(|r| r.0 * small().period).sum();
    assert!(travelled > 0.05, "travelled {travelled} m");
}

#[test]
fn softmax_uses_the_temperature() {
    let mut w = [0.0; 3];
    // Costs 0 and λ ln 2 and λ ln 4: weights 4/7, 2/7, 1/7.
    let lambda = 0.3;
    let l2 = core::f64::consts::LN_2;
    softmax(&[0.0, lambda * l2, 2.0 * lambda * l2], lambda, &mut w);
    for (got, want) in w.iter().zip([4.0 / 7.0, 2.0 / 7.0, 1.0 / 7.0]) {
        assert!((got - want).abs() < 1e-12, "{w:?}");
    }
    // Shifting every cost changes nothing (the minimum is subtracted).
    let mut v = [0.0; 3];
    softmax(
        &[5.0, 5.0 + lambda * l2, 5.0 + 2.0 * lambda * l2],
        lambda,
        &mut v,
    );
    for (a, b) in w.iter().zip(&v) {
        assert!((a - b).abs() < 1e-15, "{w:?} {v:?}");
    }
}

/// A hotter temperature averages over more samples: the commands differ.
#[test]
fn the_temperature_changes_the_commands() {
    let cold = drive(&mut controller(small()), 20);
    let hot = drive(
        &mut controller(MppiParams {
            temperature: 30.0,
            ..small()
        }),
        20,
    );
    let differ = cold
        .iter()
        .zip(&hot)
        .filter(|(a, b)| a.0 != b.0 || a.1 != b.1)
        .count();
    assert!(differ > 10, "{differ} of 20 commands differ");
}

#[test]
fn validate_names_the_field_and_value() {
    let bad = |p: MppiParams| p.validate().unwrap_err();
    let e = bad(MppiParams {
        temperature: 0.0,
        ..MppiParams::default()
    });
    assert_eq!((e.field, e.value), ("temperature", 0.0));
    let e = bad(MppiParams {
        vx_std: -0.1,
        ..MppiParams::default()
    });
    assert_eq!((e.field, e.value), ("vx_std", -0.1));
    let e = bad(MppiParams {
        wz_std: 0.0,
        ..MppiParams::default()
    });
    assert_eq!(e.field, "wz_std");
    let e = bad(MppiParams {
        batch_size: 0,
        ..MppiParams::default()
    });
    assert_eq!((e.field, e.value), ("batch_size", 0.0));
    // A horizon shorter than the re-planning period.
    let e = bad(MppiParams {
        time_steps: 2,
        period: 0.2,
        ..MppiParams::default()
    });
    assert_eq!((e.field, e.value), ("time_steps", 2.0));
    assert!(e.to_string().contains("period"), "{e}");
    assert!(MppiParams {
        time_steps: 4,
        period: 0.2,
        ..MppiParams::default()
    }
    .validate()
    .is_ok());
    assert!(MppiParams::default().validate().is_ok());
}

/// The bilinear grid stays within `h√2` of the exact distance (measured: see the
/// message), on a circle, an ellipse and a triangle.
#[test]
fn field_error_is_within_the_bound() {
    let tri = asgism_core::Polygon::from_half_planes(
        &[
            (Vector2::new(0.0, -1.0), 0.0),
            (Vector2::new(1.0, 1.0), 4.0),
            (Vector2::new(-1.0, 1.0), 0.0),
        ],
        0.0,
    )
    .unwrap();
    let obs = vec![
        Obstacle::Circle {
            center: Vector2::new(-2.0, 1.0),
            radius: 0.7,
            chi: 0.0,
        },
        Obstacle::Ellipse {
            center: Vector2::new(1.0, -2.0),
            a: nalgebra::Matrix2::new(0.25, 0.0, 0.0, 1.0),
            chi: 0.0,
        },
        Obstacle::Polygon(tri),
    ];
    let h = 0.05;
    let f = DistanceField::new(
        &obs,
        &[Vector2::new(-4.0, -4.0), Vector2::new(4.0, 4.0)],
        h,
        1.0,
    );
    let mut worst: f64 = 0.0;
    let mut x = 0.123_f64;
    for _ in 0..20_000 {
        // A cheap deterministic sequence over [−4, 4]².
        x = (x * 997.0 + 0.3).fract();
        let px = -4.0 + 8.0 * x;
        x = (x * 991.0 + 0.577).fract();
        let py = -4.0 + 8.0 * x;
        let p = Vector2::new(px, py);
        let exact = obs
            .iter()
            .map(|o| o.signed_distance(&p))
            .fold(f64::INFINITY, f64::min);
        worst = worst.max((f.at(px, py) - exact).abs());
    }
    assert!(worst <= h * 2f64.sqrt(), "worst error {worst} m");
    eprintln!("distance grid h = {h}: worst error {worst:.4} m over 20000 points");
}

/// A kinematic closed loop: the vehicle reaches the goal past the circle without
/// entering the inscribed radius.
#[test]
fn closed_loop_reaches_the_goal_clear_of_the_circle() {
    let mut c = controller(small());
    let m = DiffDriveParams::default();
    let mut st = State::at_rest(0.0, 0.0, 0.0);
    c.reset(0.0, &st);
    let dt = c.params.period;
    let mut min_d = f64::INFINITY;
    let circle = Vector2::new(3.0, 0.9);
    for i in 0..(25.0 / dt) as usize {
        c.update(i as f64 * dt, &st).unwrap();
        let (v, w) = c.command();
        let th = st.q[2];
        st.q[0] += v * th.cos() * dt;
        st.q[1] += v * th.sin() * dt;
        st.q[2] += w * dt;
        st.dphi = Vector2::new((v + w * m.l) / m.r, (v - w * m.l) / m.r);
        min_d = min_d.min((Vector2::new(st.q[0], st.q[1]) - circle).norm() - 0.5);
    }
    let end = Vector2::new(st.q[0], st.q[1]);
    assert!(
        (end - Vector2::new(6.0, 0.0)).norm() < 0.3,
        "ended at {end}"
    );
    assert!(min_d > 0.3, "closest approach {min_d} m");
}
