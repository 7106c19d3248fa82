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

/// The printed `N × N` law (43)–(45) evaluated literally, with the integral `∫a` and
/// `η` supplied by the caller (computed here, not read from the controller).
#[allow(clippy::too_many_arguments)]
fn printed_law<O: SlidingOutput<N>, const N: usize>(
    output: &O,
    m: &asgism_core::DiffDriveParams,
    params: &asgism_core::AsgIsmParams,
    target: &SVector<f64, N>,
    cost: &impl Subgradient<N>,
    t: f64,
    meas: &State,
    integral: &SVector<f64, N>,
    eta: &SVector<f64, N>,
) -> (Vector2<f64>, SVector<f64, N>) {
    let q = meas.q;
    let j = output.jacobian(m, &q);
    let d = m.d_matrix();
    let di = d.try_inverse().unwrap();
    let delta = output.value(m, &q) - target;
    let ddelta = j * meas.dphi;
    let a = cost.subgradient(&delta);
    let mu = t + params.theta;
    let g = integral / mu;
    let sv = ddelta + (delta + eta) / mu + g;
    let p = output.drift(m, &q, &meas.dphi) - j * di * m.v_bar(&meas.dphi) * meas.dphi
        + (ddelta - (delta + eta) / mu - g + a) / mu;
    let i = SMatrix::<f64, N, N>::identity();
    let pinv = (j * j.transpose() + params.rho * i).try_inverse().unwrap();
    let ucomp = -(i + params.rho * pinv).try_inverse().unwrap() * p;
    let jdj = j * di * j.transpose();
    // Spectral norm of the symmetric positive semi-definite J D⁻¹ Jᵀ by power iteration
    // (independent of the code's 2×2 eigenvalue formula).
    let mut v = SVector::<f64, N>::from_fn(|i, _| 1.0 + i as f64);
    for _ in 0..5000 {
        v = (jdj * v).normalize();
    }
    let norm = v.dot(&(jdj * v));
    let k = norm * params.f_plus + params.rho0;
    let sign = sv.map(|v| {
        if v > 0.0 {
            1.0
        } else if v < 0.0 {
            -1.0
        } else {
            0.0
        }
    });
    (d * j.transpose() * pinv * (-k * sign + ucomp), sv)
}

/// A smooth made-up measured trajectory (not a solution of the dynamics: the law is a
/// function of the measurement alone).
fn measured(t: f64) -> State {
    State {
        q: Vector5::new(
            -8.0 + 2.0 * t + 0.3 * (3.0 * t).sin(),
            -5.0 + 1.5 * t,
            0.8 * (1.3 * t).sin(),
            4.0 * t,
            3.0 * t + (2.0 * t).cos(),
        ),
        dphi: Vector2::new(4.0 + (2.5 * t).cos(), 2.5 - 1.5 * (0.7 * t).sin()),
    }
}

/// The fast 2×2 form of (43) equals the printed N×N form
/// `τ = D Jᵀ(JJᵀ+ρI)⁻¹[−k SIGN(s) + u_comp]`, `u_comp = −(I + ρ(JJᵀ+ρI)⁻¹)⁻¹ p`, along
/// 2 s of updates (t > 0, so `G̃ = ∫a/μ ≠ 0` and every term of (36) and (44) counts),
/// for both outputs and several ρ. The integral (left rectangle rule) and `η` (45) of
/// the literal side are computed here.
fn fast_law_equals_printed<O: SlidingOutput<N> + Clone, const N: usize>(
    output: O,
    target: SVector<f64, N>,
    weights: SVector<f64, N>,
    rhos: &[f64],
) {
    let sc = scenario::paper();
    let m = sc.nominal;
    let cost = PenaltyCost::new(weights, sc.scene.goal, sc.scene.penalties.clone());
    for &rho in rhos {
        let params = asgism_core::AsgIsmParams {
            rho,
            ..params_of(&sc)
        };
        let mut c = AsgIsm::new(params, m, output.clone(), cost.clone(), target);
        let x0 = measured(0.0);
        c.reset(0.0, &x0);
        let (d0, dd0) = c.offset(&x0);
        let eta = -params.theta * dd0 - d0;
        let mut integral = SVector::<f64, N>::zeros();
        let mut prev: Option<(f64, SVector<f64, N>)> = None;
        let mut checked = 0;
        let mut integral_seen = 0.0f64;
        for i in 0..=2000 {
            let t = i as f64 * 1e-3;
            let meas = measured(t);
            if let Some((tp, ap)) = prev {
                integral += ap * (t - tp);
            }
            let (delta, _) = c.offset(&meas);
            prev = Some((t, cost.subgradient(&delta)));
            let tau = c.update(t, &meas).unwrap();
            if i % 97 == 0 {
                let (literal, s) = printed_law(
                    &output, &m, &params, &target, &cost, t, &meas, &integral, &eta,
                );
                assert!(
                    (tau - literal).abs().max() < 1e-9 * (1.0 + literal.abs().max()),
                    "{} ρ = {rho}, t = {t}: {tau} vs {literal}",
                    output.name()
                );
                let ds = c.diagnostics().s;
                for k in 0..N {
                    assert!(
                        (ds[k] - s[k]).abs() < 1e-9 * (1.0 + s[k].abs()),
                        "s at t = {t}"
                    );
                }
                integral_seen = integral_seen.max((integral / (t + params.theta)).norm());
                checked += 1;
            }
        }
        assert!(checked > 10);
        // Not vacuous: G̃ grew large against the other terms of s.
        assert!(integral_seen > 1.0, "‖G̃‖ only reached {integral_seen}");
    }
}

#[test]
fn fast_law_equals_the_printed_formula() {
    fast_law_equals_printed(
        FullState,
        Vector5::new(8.0, 13.0, 0.0, 0.0, 0.0),
        Vector5::new(1.0, 1.0, 0.0, 0.0, 0.0),
        &[0.01, 0.3, 2.0],
    );
    fast_law_equals_printed(
        LookAhead { l: 0.3 },
        Vector2::new(8.0, 13.0),
        Vector2::new(1.0, 1.0),
        &[0.0, 0.01, 0.3],
    );
}

/// Erratum E12: `∫a dτ` is the left rectangle rule over the control samples. Two
/// updates Δt apart with different subgradients a₀ ≠ a₁ give exactly a₀·Δt (the right
/// rule would give a₁·Δt, the trapezoid (a₀ + a₁)Δt/2).
#[test]
fn integral_is_the_left_rectangle_rule() {
    let sc = scenario::paper();
    let cost = PenaltyCost::new(
        Vector2::new(1.0, 1.0),
        sc.scene.goal,
        sc.scene.penalties.clone(),
    );
    let mut c = AsgIsm::new(
        params_of(&sc),
        sc.nominal,
        LookAhead { l: 0.3 },
        cost.clone(),
        sc.scene.goal,
    );
    let x0 = State::at_rest(-8.0, -5.0, 0.0);
    let x1 = State::at_rest(12.0, 20.0, 0.5);
    let a0 = cost.subgradient(&c.offset(&x0).0);
    let a1 = cost.subgradient(&c.offset(&x1).0);
    assert!((a0 - a1).abs().max() > 1.0, "a₀ = {a0}, a₁ = {a1}");
    c.reset(0.0, &x0);
    c.update(0.0, &x0).unwrap();
    assert_eq!(*c.integral(), Vector2::zeros());
    let dt = 0.004;
    c.update(dt, &x1).unwrap();
    assert_eq!(*c.integral(), a0 * dt, "∫a after two updates");
    c.update(3.0 * dt, &x0).unwrap();
    assert_eq!(
        *c.integral(),
        a0 * dt + a1 * (2.0 * dt),
        "∫a after three updates"
    );
}

/// The simulator holds the torque between control updates (zero-order hold) and updates
/// the controller exactly at t = k·T_c: a probe controller returning τ = (t, −t) sees
/// its torque applied unchanged until its next update.
#[test]
fn torque_is_held_between_control_updates() {
    use asgism_core::{ControlError, Diagnostics};
    use asgism_sim::simulation::{simulate, Observer, PerfectSensor, Step, Timing};
    use std::ops::ControlFlow;

    struct Probe(Vec<f64>);
    impl Controller for Probe {
        fn reset(&mut self, _: f64, _: &State) {}
        fn update(&mut self, t: f64, _: &State) -> Result<Vector2<f64>, ControlError> {
            self.0.push(t);
            Ok(Vector2::new(t, -t))
        }
        fn diagnostics(&self) -> Diagnostics {
            Diagnostics::default()
        }
    }
    struct Held {
        last: Option<Vector2<f64>>,
        steps: usize,
        updates: usize,
    }
    impl Observer for Held {
        fn on_step(&mut self, st: &Step) -> ControlFlow<()> {
            if st.dt == 0.0 {
                return ControlFlow::Continue(());
            }
            if st.control_update {
                assert_eq!(st.index % 5, 0, "update at step {}", st.index);
                assert_eq!(st.tau, Vector2::new(st.t, -st.t));
                self.last = Some(st.tau);
                self.updates += 1;
            } else {
                assert_eq!(
                    Some(st.tau),
                    self.last,
                    "torque not held at step {}",
                    st.index
                );
            }
            self.steps += 1;
            ControlFlow::Continue(())
        }
    }
    let sets = [
        ("simulation.duration".to_string(), "0.5".to_string()),
        ("simulation.control_period".to_string(), "0.005".to_string()),
    ];
    let sc = scenario::from_str(scenario::PAPER_TOML, "zoh", &sets).unwrap();
    let mut probe = Probe(vec![]);
    let mut held = Held {
        last: None,
        steps: 0,
        updates: 0,
    };
    let status = simulate(
        &sc.plant(),
        &mut probe,
        &mut PerfectSensor,
        &sc.initial_state(),
        &sc.sim,
        Timing::Off,
        &mut held,
    );
    assert_eq!(status.name(), "completed");
    assert_eq!((held.steps, held.updates), (500, 100));
    assert_eq!(probe.0.len(), 100);
    for (k, t) in probe.0.iter().enumerate() {
        assert_eq!(*t, k as f64 * 0.005, "update {k}");
    }
}

/// Erratum E13: a restart at t₀ = 2 s uses η = −(t₀ + θ)δ̇_{t₀} − δ_{t₀}, so s_{t₀} = 0,
/// for both outputs (a moving vehicle, so δ̇ ≠ 0 and the factor t₀ + θ matters).
#[test]
fn eta_makes_s_zero_at_a_restart_at_t0_2s() {
    let sc = scenario::paper();
    let st = measured(0.7);
    let t0 = 2.0;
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
    // Both controllers ran before: the restart must forget the integral too.
    for k in 0..50 {
        let t = k as f64 * 0.01;
        c5.update(t, &measured(t)).unwrap();
        c2.update(t, &measured(t)).unwrap();
    }
    c5.reset(t0, &st);
    c5.update(t0, &st).unwrap();
    let (d, dd) = c5.offset(&st);
    assert!(dd.norm() > 1.0);
    assert!((c5.eta() - (-(t0 + 0.1) * dd - d)).abs().max() < 1e-12);
    let s5 = c5.diagnostics().s;
    assert!(s5.iter().all(|v| v.abs() < 1e-12), "s_t0 = {s5:?}");
    c2.reset(t0, &st);
    c2.update(t0, &st).unwrap();
    let s2 = c2.diagnostics().s;
    assert!(s2[..2].iter().all(|v| v.abs() < 1e-12), "s_t0 = {s2:?}");
    // Not vacuous: a later update sees s ≠ 0.
    let later = measured(1.5);
    c2.update(t0 + 0.5, &later).unwrap();
    assert!(c2.diagnostics().s[..2].iter().any(|v| v.abs() > 1e-3));
}

/// In look-ahead mode on the paper scene, ‖s‖ stays in a small band over the whole run,
/// and the look-ahead point follows the ideal desired dynamics (37), integrated on
/// their own, within 5 cm for 30 s.
#[test]
fn look_ahead_tracks_the_desired_dynamics() {
    let sc = lookahead_scenario(60.0);
    let r = run(&sc, RunOptions::default());
    assert_eq!(r.summary.status, asgism_sim::Status::Completed);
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
    assert_eq!(r.summary.status, asgism_sim::Status::Completed);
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
    assert_eq!(
        run(&sc, RunOptions::default()).summary.status,
        asgism_sim::Status::Singular
    );
    let sets = [
        ("controller.output".into(), "look-ahead".into()),
        ("controller.lookahead".into(), "0".into()),
    ];
    let sc = scenario::from_str(scenario::PAPER_TOML, "p", &sets).unwrap();
    assert_eq!(
        run(&sc, RunOptions::default()).summary.status,
        asgism_sim::Status::Singular
    );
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
