//! The ASG-ISM controller (36), (43)–(45) on the paper's scene.

use asgism_core::{
    AsgIsm, Controller, Cost, FullState, LookAhead, PenaltyCost, SlidingOutput, State, Subgradient,
};
use asgism_sim::controllers::asg_ism::AsgIsmSpec;
use asgism_sim::scenario::{self, OutputSpec, Scenario};
use asgism_sim::{desired, run, RunOptions};
use nalgebra::{Matrix2, SMatrix, SVector, Vector2, Vector5};

fn lookahead_scenario(duration: f64) -> Scenario {
    let sets = [
        ("controller.output".to_string(), "look-ahead".to_string()),
        ("simulation.duration".into(), duration.to_string()),
    ];
    scenario::from_str(scenario::PAPER_TOML, "paper", &sets).unwrap()
}

fn params_of(sc: &Scenario) -> asgism_core::AsgIsmParams {
    match sc.controller.get::<AsgIsmSpec>() {
        Some(spec) => spec.params,
        None => unreachable!("the paper scenario is ASG-ISM"),
    }
}

/// η of (45) makes s_0 = 0 from any initial velocity, for both outputs.
#[test]
fn eta_makes_the_sliding_variable_start_at_zero() {
    let sc = scenario::paper();
    let start = State {
        q: Vector5::new(-8.0, -5.0, 0.3, 1.0, -2.0),
        dphi: Vector2::new(3.0, -1.0),
    };
    let cost5 = PenaltyCost::new(
        Vector5::new(1.0, 1.0, 0.0, 0.0, 0.0),
        sc.scene.goal,
        sc.scene.penalties.clone(),
    );
    let mut c5 = AsgIsm::new(
        params_of(&sc),
        sc.nominal,
        FullState,
        cost5,
        Vector5::new(8.0, 13.0, 0.0, 0.0, 0.0),
    );
    c5.reset(0.0, &start);
    c5.update(0.0, &start).unwrap();
    let d = c5.diagnostics();
    assert!(d.s.iter().all(|v| v.abs() < 1e-12), "s_0 = {:?}", d.s);
    // η = −θ δ̇_0 − δ_0 literally.
    let (delta, ddelta) = c5.offset(&start);
    assert!((c5.eta() - (-0.1 * ddelta - delta)).abs().max() < 1e-12);

    let cost2 = PenaltyCost::new(
        Vector2::new(1.0, 1.0),
        sc.scene.goal,
        sc.scene.penalties.clone(),
    );
    let mut c2 = AsgIsm::new(
        params_of(&sc),
        sc.nominal,
        LookAhead { l: 0.3 },
        cost2,
        sc.scene.goal,
    );
    c2.reset(0.0, &start);
    c2.update(0.0, &start).unwrap();
    assert!(c2.diagnostics().s[..2].iter().all(|v| v.abs() < 1e-12));
    // And a later update does see a non-zero s (the test is not vacuous).
    let moved = State {
        dphi: Vector2::new(0.0, 0.0),
        ..start
    };
    c2.update(0.1, &moved).unwrap();
    assert!(c2.diagnostics().s[..2].iter().any(|v| v.abs() > 1e-3));
}

/// The fast 2×2 form of (43) equals the printed N×N form
/// `τ = D Jᵀ(JJᵀ+ρI)⁻¹[−k SIGN(s) + u_comp]`, `u_comp = −(I + ρ(JJᵀ+ρI)⁻¹)⁻¹ p`.
#[test]
fn fast_law_equals_the_printed_formula() {
    let sc = scenario::paper();
    let m = sc.nominal;
    let cost = PenaltyCost::new(
        Vector5::new(1.0, 1.0, 0.0, 0.0, 0.0),
        sc.scene.goal,
        sc.scene.penalties.clone(),
    );
    for rho in [0.01, 0.3, 2.0] {
        let params = asgism_core::AsgIsmParams {
            rho,
            ..params_of(&sc)
        };
        let mut c = AsgIsm::new(
            params,
            m,
            FullState,
            cost.clone(),
            Vector5::new(8.0, 13.0, 0.0, 0.0, 0.0),
        );
        let s0 = State {
            q: Vector5::new(-8.0, -5.0, 0.0, 0.0, 0.0),
            dphi: Vector2::zeros(),
        };
        c.reset(0.0, &s0);
        c.update(0.0, &s0).unwrap();
        let meas = State {
            q: Vector5::new(-7.5, -4.0, 0.8, 3.0, 1.0),
            dphi: Vector2::new(4.0, 2.5),
        };
        let t = 0.0; // integral still zero at a second update at the same instant
        let tau = c.update(t, &meas).unwrap();
        // Literal evaluation.
        let q = meas.q;
        let s = m.s(&q);
        let d = m.d_matrix();
        let di = d.try_inverse().unwrap();
        let (delta, ddelta) = c.offset(&meas);
        let a = cost.subgradient(&delta);
        let mu = t + 0.1;
        let g = c.integral() / mu;
        let eta = *c.eta();
        let sv = ddelta + (delta + eta) / mu + g;
        let p = FullState.drift(&m, &q, &meas.dphi) - s * di * m.v_bar(&meas.dphi) * meas.dphi
            + (ddelta - (delta + eta) / mu - g + a) / mu;
        let i5 = SMatrix::<f64, 5, 5>::identity();
        let pinv = (s * s.transpose() + rho * i5).try_inverse().unwrap();
        let ucomp = -(i5 + rho * pinv).try_inverse().unwrap() * p;
        let k = (s * di * s.transpose()).singular_values().max() * params.f_plus + params.rho0;
        assert!((k - c.diagnostics().gain).abs() < 1e-9 * k);
        let sign = sv.map(|v| {
            if v > 0.0 {
                1.0
            } else if v < 0.0 {
                -1.0
            } else {
                0.0
            }
        });
        let literal = d * s.transpose() * pinv * (-k * sign + ucomp);
        assert!(
            (tau - literal).abs().max() < 1e-9 * (1.0 + literal.abs().max()),
            "ρ = {rho}: {tau} vs {literal}"
        );
        let _ = c.cost.value(&delta);
    }
}

/// In look-ahead mode on the paper scene, ‖s‖ stays in a small band over the whole run,
/// and the look-ahead point follows the ideal desired dynamics (37), integrated on
/// their own, within 5 cm for 30 s.
#[test]
fn look_ahead_tracks_the_desired_dynamics() {
    let sc = lookahead_scenario(60.0);
    let r = run(&sc, RunOptions::default());
    assert_eq!(r.summary.status, "completed");
    assert!(
        r.summary.max_norm_s < 0.02,
        "sup ‖s‖ = {}",
        r.summary.max_norm_s
    );

    let params = params_of(&sc);
    let l = match sc.controller.get::<AsgIsmSpec>() {
        Some(AsgIsmSpec {
            output: OutputSpec::LookAhead(l),
            ..
        }) => *l,
        _ => unreachable!(),
    };
    let cost = PenaltyCost::new(
        Vector2::new(1.0, 1.0),
        sc.scene.goal,
        sc.scene.penalties.clone(),
    );
    let x0 = sc.initial_state();
    let y0 = LookAhead { l }.value(&sc.nominal, &x0.q);
    let ideal = desired::integrate(
        &cost,
        params.theta,
        y0 - sc.scene.goal,
        SVector::<f64, 2>::zeros(),
        30.0,
        sc.sim.dt,
        sc.record_every,
    );
    let mut worst: f64 = 0.0;
    for (smp, des) in r.recording.samples.iter().zip(&ideal) {
        assert!((smp.t - des.t).abs() < 1e-9);
        let y = Vector2::new(smp.output_point[0], smp.output_point[1]);
        worst = worst.max((y - (des.delta + sc.scene.goal)).norm());
    }
    assert!(
        worst < 0.05,
        "look-ahead point deviates {worst} m from the desired dynamics"
    );
    // Not vacuous: the point travelled far in those 30 s.
    let end = &ideal.last().unwrap().delta;
    assert!((end - (y0 - sc.scene.goal)).norm() > 10.0);
}

/// The printed gain k_t = ‖J D⁻¹ Jᵀ‖ F⁺ + ρ₀ with the default F⁺ covers the actual
/// disturbance acceleration ‖J D⁻¹ F̄‖_∞ of the look-ahead run (scenarios/paper.toml).
#[test]
fn default_gain_covers_the_disturbance_in_look_ahead() {
    use asgism_core::DisturbanceModel;
    let sc = lookahead_scenario(60.0);
    let r = run(&sc, RunOptions::default());
    let m = sc.nominal;
    let di: Matrix2<f64> = m.d_matrix().try_inverse().unwrap();
    let mut worst_ratio: f64 = 0.0;
    for smp in &r.recording.samples {
        let st = State {
            q: Vector5::from(smp.q),
            dphi: Vector2::from(smp.dphi),
        };
        let fbar = sc.disturbance.force(smp.t, &st, &m.qdot(&st));
        let j = LookAhead { l: 0.3 }.jacobian(&m, &st.q);
        let acc = j * di * fbar;
        let k = (j * di * j.transpose()).singular_values().max() * params_of(&sc).f_plus
            + params_of(&sc).rho0;
        worst_ratio = worst_ratio.max(acc.abs().max() / k);
    }
    assert!(
        worst_ratio < 1.0,
        "the disturbance exceeds the gain: ratio {worst_ratio}"
    );
}

/// Finding (README, erratum E9): the literal full-state law does not bring the vehicle
/// to the goal on the paper scene, and ‖s‖ is not held at 0.
#[test]
fn literal_full_state_does_not_reach_the_goal() {
    let r = run(&scenario::paper(), RunOptions::default());
    assert_eq!(r.summary.status, "completed");
    assert!(!r.summary.reached);
    assert!(
        r.summary.final_distance > 20.0,
        "final distance {}",
        r.summary.final_distance
    );
    assert!(
        r.summary.max_norm_s > 0.5,
        "sup ‖s‖ = {}",
        r.summary.max_norm_s
    );
}

/// ρ = 0 with the full-state output makes the printed SSᵀ + ρI singular: the run ends
/// with a named status, not a panic. Likewise ℓ = 0 with ρ = 0 in look-ahead.
#[test]
fn singular_pseudo_inverse_is_a_named_status() {
    let sc = scenario::from_str(
        scenario::PAPER_TOML,
        "p",
        &[("controller.rho".into(), "0".into())],
    )
    .unwrap();
    assert_eq!(run(&sc, RunOptions::default()).summary.status, "singular");
    let sets = [
        ("controller.output".into(), "look-ahead".into()),
        ("controller.lookahead".into(), "0".into()),
    ];
    let sc = scenario::from_str(scenario::PAPER_TOML, "p", &sets).unwrap();
    assert_eq!(run(&sc, RunOptions::default()).summary.status, "singular");
}

#[test]
fn cost_value_is_consistent_with_subgradient_call() {
    let sc = scenario::paper();
    let cost = PenaltyCost::new(
        Vector2::new(1.0, 1.0),
        sc.scene.goal,
        sc.scene.penalties.clone(),
    );
    let d = Vector2::new(-3.0, 2.0);
    assert_eq!(cost.value_and_subgradient(&d).0, cost.value(&d));
}
