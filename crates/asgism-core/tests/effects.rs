//! The unmodelled plant effects of issue 16 (`asgism_core::effects`): each model's
//! defining property on its own.

use asgism_core::effects::{extend, ExtStateVector, TAU_A, Z};
use asgism_core::{
    Actuator, BoucWen, DiffDriveParams, Disturbance, DryFriction, Effects, Plant, State,
};
use nalgebra::Vector2;

fn plant() -> Plant<Disturbance> {
    Plant {
        params: DiffDriveParams::default(),
        disturbance: Disturbance::None,
    }
}

fn rk4(
    p: &Plant<Disturbance>,
    e: &Effects,
    t: f64,
    x: &ExtStateVector,
    tau: &Vector2<f64>,
    h: f64,
) -> ExtStateVector {
    let f = |t: f64, x: &ExtStateVector| p.derivative_with(e, t, x, tau);
    let k1 = f(t, x);
    let k2 = f(t + 0.5 * h, &(x + 0.5 * h * k1));
    let k3 = f(t + 0.5 * h, &(x + 0.5 * h * k2));
    let k4 = f(t + h, &(x + h * k3));
    x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
}

fn at_rest() -> ExtStateVector {
    extend(&State::at_rest(0.0, 0.0, 0.0).to_vector())
}

/// The Bouc–Wen element driven by `φ(t) = a sin(2π t)`: its last cycle as
/// `(φ, φ̇, τ_h)` samples, and the largest `|z|` seen.
fn bouc_wen_cycle(bw: &BoucWen, a: f64) -> (Vec<(f64, f64, f64)>, f64) {
    let w = core::f64::consts::TAU;
    let n = 20_000; // steps per cycle
    let h = 1.0 / n as f64;
    let (mut z, mut zmax) = (0.0f64, 0.0f64);
    let mut cycle = Vec::new();
    for i in 0..3 * n {
        let t = i as f64 * h;
        let rate = |t: f64| a * w * (w * t).cos();
        if i >= 2 * n {
            cycle.push((a * (w * t).sin(), rate(t), bw.torque(a * (w * t).sin(), z)));
        }
        let k1 = bw.z_dot(rate(t), z);
        let k2 = bw.z_dot(rate(t + 0.5 * h), z + 0.5 * h * k1);
        let k3 = bw.z_dot(rate(t + 0.5 * h), z + 0.5 * h * k2);
        let k4 = bw.z_dot(rate(t + h), z + h * k3);
        z += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        zmax = zmax.max(z.abs());
    }
    let (p, r, _) = cycle[0];
    cycle.push((p, r, bw.torque(p, z)));
    (cycle, zmax)
}

/// `∮ y dx` over a closed polyline (trapezoid rule).
fn loop_integral(pts: &[(f64, f64)]) -> f64 {
    pts.windows(2)
        .map(|w| 0.5 * (w[0].1 + w[1].1) * (w[1].0 - w[0].0))
        .sum()
}

#[test]
fn bouc_wen_loop_is_hysteretic_bounded_and_dissipates_energy_per_cycle() {
    let bw = BoucWen::default();
    assert!(bw.is_bounded());
    let z0 = bw.z_bound();
    assert!((z0 - 0.05).abs() < 1e-15);
    for a in [0.02, 0.2, 1.0] {
        let (cycle, zmax) = bouc_wen_cycle(&bw, a);
        // |z| stays within z₀ = (A/(β+γ))^(1/n).
        assert!(
            zmax <= z0 * (1.0 + 1e-9),
            "a = {a}: |z| = {zmax} > z0 = {z0}"
        );
        // The work the element does on the wheel over one cycle, ∮ τ_h dφ, is negative:
        // the loop dissipates E = −∮ τ_h dφ > 0 per cycle.
        let work = loop_integral(&cycle.iter().map(|&(p, _, t)| (p, t)).collect::<Vec<_>>());
        let e = -work;
        assert!(
            e > 1e-4 * bw.k * a * a,
            "a = {a}: dissipated {e} J per cycle"
        );
        // For a large sweep z saturates at ±z₀ and the loop approaches the rectangle
        // 2a × 2k z₀ (area 4 a k z₀) minus the transitions.
        if a >= 1.0 {
            assert!(
                e > 0.8 * 4.0 * a * bw.k * z0 && e < 4.0 * a * bw.k * z0,
                "{e}"
            );
        }
        // The torque–velocity curve encloses an area too: it is not a function of φ̇.
        let tv = loop_integral(&cycle.iter().map(|&(_, r, t)| (r, t)).collect::<Vec<_>>());
        assert!(
            tv.abs() > 1e-3 * bw.k * z0 * a,
            "a = {a}: torque–velocity area {tv}"
        );
    }
}

#[test]
fn bounded_hysteresis_region_is_the_stated_one() {
    let ok = BoucWen::default();
    let with = |f: &dyn Fn(&mut BoucWen)| {
        let mut b = ok;
        f(&mut b);
        b.is_bounded()
    };
    assert!(!with(&|b| b.gamma = -15.0)); // β + γ = 0 is out ...
    assert!(with(&|b| b.gamma = -14.9)); // ... β + γ > 0 in
    assert!(!with(&|b| b.gamma = 16.0)); // γ > β
    assert!(with(&|b| b.gamma = 15.0)); // γ = β
    assert!(!with(&|b| b.a = 0.0));
    assert!(!with(&|b| b.n = 0.5));
    assert!(!with(&|b| b.alpha = 1.0));
    assert!(!with(&|b| b.k = 0.0));
}

#[test]
fn dry_friction_holds_a_wheel_below_breakaway_and_releases_it_above() {
    let p = plant();
    let fr = DryFriction::default();
    let e = Effects {
        friction: Some(fr),
        ..Effects::NONE
    };
    let h = 1e-4;
    for frac in [0.5, 0.8, 0.95] {
        let tau = Vector2::new(frac * fr.breakaway, frac * fr.breakaway);
        let mut x = at_rest();
        // Creep bound of the regularisation: |φ̇| ≤ ω_ε atanh(|τ|/τ_S).
        let creep = fr.width * frac.atanh();
        for i in 0..30_000 {
            x = rk4(&p, &e, i as f64 * h, &x, &tau, h);
            assert!(
                x[5].abs() <= creep * (1.0 + 1e-6) && x[6].abs() <= creep * (1.0 + 1e-6),
                "τ = {frac} τ_S: φ̇ = ({}, {}) above the creep bound {creep}",
                x[5],
                x[6]
            );
        }
        // ... and it settles at the bound (within the Stribeck and viscous corrections).
        assert!(x[5] > 0.9 * creep, "{} vs {creep}", x[5]);
    }
    // Above breakaway the wheels break loose: far beyond the regularisation width.
    let tau = Vector2::new(1.2 * fr.breakaway, 1.2 * fr.breakaway);
    let mut x = at_rest();
    for i in 0..20_000 {
        x = rk4(&p, &e, i as f64 * h, &x, &tau, h);
    }
    assert!(x[5] > 100.0 * fr.width, "φ̇ = {}", x[5]);
}

#[test]
fn energy_balance_closes_with_friction_hysteresis_and_lag() {
    // T(t) − T(0) = ∫ φ̇ᵀ (τ_a + τ_f + τ_h) dt, the torques recomputed here from the
    // models' own formulas (V̄ is skew and does no work; F̄ = 0).
    let p = plant();
    let e = Effects {
        friction: Some(DryFriction::default()),
        hysteresis: Some(BoucWen::default()),
        actuator: Some(Actuator {
            time_constant: 0.01,
            rate_limit: None,
        }),
    };
    let d = p.params.d_matrix();
    let ke = |x: &ExtStateVector| {
        let w = Vector2::new(x[5], x[6]);
        0.5 * w.dot(&(d * w))
    };
    let power = |x: &ExtStateVector| {
        let fr = e.friction.unwrap();
        let bw = e.hysteresis.unwrap();
        let t_r = x[TAU_A] + fr.torque(x[5]) + bw.torque(x[3], x[Z]);
        let t_l = x[TAU_A + 1] + fr.torque(x[6]) + bw.torque(x[4], x[Z + 1]);
        x[5] * t_r + x[6] * t_l
    };
    let h = 1e-4;
    let mut x = at_rest();
    let mut work = 0.0;
    let mut t = 0.0;
    for (tau, steps) in [
        ((2.0, 1.0), 20_000),
        ((-0.5, 0.4), 20_000),
        ((0.0, 0.0), 20_000),
    ] {
        let tau = Vector2::new(tau.0, tau.1);
        for _ in 0..steps {
            // The power integrated by the same RK4 stages as the state.
            let f = |x: &ExtStateVector| p.derivative_with(&e, t, x, &tau);
            let x1 = x;
            let k1 = f(&x1);
            let x2 = x + 0.5 * h * k1;
            let k2 = f(&x2);
            let x3 = x + 0.5 * h * k2;
            let k3 = f(&x3);
            let x4 = x + h * k3;
            let k4 = f(&x4);
            work += h / 6.0 * (power(&x1) + 2.0 * power(&x2) + 2.0 * power(&x3) + power(&x4));
            x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            t += h;
        }
    }
    let dt = ke(&x) - ke(&at_rest());
    let scale = work.abs().max(ke(&x)).max(1e-3);
    assert!(
        (dt - work).abs() <= 1e-8 * scale,
        "ΔT = {dt}, ∫ power = {work}, mismatch {}",
        dt - work
    );
    assert!(work.abs() > 1e-2, "the wheels moved: ∫ power = {work}");
}

#[test]
fn actuator_lag_has_its_time_constant_and_rate_limit() {
    let p = plant();
    let ta = 0.005;
    let e = Effects {
        actuator: Some(Actuator {
            time_constant: ta,
            rate_limit: None,
        }),
        ..Effects::NONE
    };
    let tau = Vector2::new(1.0, 1.0);
    let h = ta / 100.0;
    let mut x = at_rest();
    assert_eq!(e.applied_torque(&x, &tau), Vector2::zeros());
    let mut at = Vec::new();
    for i in 0..300 {
        x = rk4(&p, &e, i as f64 * h, &x, &tau, h);
        if (i + 1) % 100 == 0 {
            at.push(x[TAU_A]);
        }
    }
    // 63.2 % at T_a, 86.5 % at 2 T_a, 95.0 % at 3 T_a.
    for (k, v) in at.iter().enumerate() {
        let want = 1.0 - (-(k as f64 + 1.0)).exp();
        assert!(
            (v - want).abs() < 1e-9,
            "τ_a({} T_a) = {v}, want {want}",
            k + 1
        );
    }
    assert_eq!(x[TAU_A], x[TAU_A + 1]);
    // A rate limit of 10 N m/s: the ramp 10 t while the lag would be faster
    // (until τ_a = 1 − ρ T_a = 0.95).
    let e = Effects {
        actuator: Some(Actuator {
            time_constant: ta,
            rate_limit: Some(10.0),
        }),
        ..Effects::NONE
    };
    let mut x = at_rest();
    for i in 0..1000 {
        x = rk4(&p, &e, i as f64 * h, &x, &tau, h);
    }
    assert!((x[TAU_A] - 0.5).abs() < 1e-9, "τ_a(0.05 s) = {}", x[TAU_A]);
}

#[test]
fn effects_off_leave_the_reduced_dynamics_unchanged() {
    let p = Plant {
        params: DiffDriveParams::default(),
        disturbance: Disturbance::paper(),
    };
    let st = State {
        q: nalgebra::Vector5::new(1.0, -2.0, 0.3, 4.0, 5.0),
        dphi: Vector2::new(2.0, -1.0),
    };
    let tau = Vector2::new(0.7, -0.2);
    let a = p.derivative(0.5, &st.to_vector(), &tau);
    let b = p.derivative_with(&Effects::NONE, 0.5, &extend(&st.to_vector()), &tau);
    for k in 0..7 {
        assert_eq!(a[k].to_bits(), b[k].to_bits(), "component {k}");
    }
    assert!(b.fixed_rows::<4>(7).iter().all(|v| *v == 0.0));
}
