//! Proposition 1 of `docs/safe-variant.md`, premise by premise, along closed-loop runs
//! of `asg-ism-safe` with each scene's disturbance (the paper's viscous force):
//!
//! * (a) the filter's output satisfies `c_i·v_cmd ≥ −α h_i` for *every* obstacle at
//!   every update (recomputed here from the measured pose, not taken from the filter);
//! * (b) `‖s_k‖ ≤ s̄ = W T_c/λ` with `W = max‖w_k‖ < k_t` measured along the run;
//! * (c) `‖ṗ_k − v_cmd,k‖ ≤ ε = 2s̄ + A/k_v` with `A = max‖Δv_cmd‖/T_c`, and
//!   `k_v ‖ṗ_k − v_cmd,k‖ ≤ a_max` (the nominal acceleration never saturates);
//! * (d) the body barrier `min_i d_i(a) − r − m ≥ −ε/α` at every integration step;
//! * (e) the body clearance `min_i d_i(a) − r > 0`.
//!
//! The runs use the plan margin of the defaults and, as a stress, a zero plan margin
//! (the plan's free space is then exactly the set the barrier keeps, so the axle cuts
//! every corner and the filter must act). Also: the reduced-order nominal alone
//! (`ṗ = v_cmd`, integrated without the plant) keeps every barrier `h_i ≥ 0`.

mod safe_common;

use asgism_core::control::asg_ism_safe::{AsgIsmSafe, AsgIsmSafeParams};
use asgism_core::output::SlidingOutput;
use asgism_core::Obstacle;
use asgism_nav::SafeController;
use nalgebra::Vector2;
use safe_common::*;

/// `(∇d(a)·e, d(a))` by central differences, written here apart from the law.
fn slope(ob: &Obstacle, a: &Vector2<f64>, e: &Vector2<f64>) -> (f64, f64) {
    let h = 1e-6;
    (
        (ob.signed_distance(&(a + e * h)) - ob.signed_distance(&(a - e * h))) / (2.0 * h),
        ob.signed_distance(a),
    )
}

/// Premises (b)–(d) along a run: `W` (against the achieved acceleration `u_sat`, `u`
/// where nothing was clipped), the smallest `k_t`, `s̄`, `sup‖s‖`, `ε`, `sup‖ṗ − v_cmd‖`
/// and the smallest body barrier over every integration step.
struct Band {
    w: f64,
    k_min: f64,
    s_bar: f64,
    s_max: f64,
    eps: f64,
    e_max: f64,
    h_min: f64,
}

fn band(o: &Outcome, p: &AsgIsmSafeParams, obs: &[Obstacle]) -> Band {
    let t_c = p.control_period;
    let mut w: f64 = 0.0;
    for k in 0..o.steps.len() - 1 {
        let (a, b) = (&o.steps[k], &o.steps[k + 1]);
        w = w.max(((b.pdot - a.pdot) / (b.t - a.t) - a.u_sat).norm());
    }
    let k_min = o.steps.iter().map(|s| s.gain).fold(f64::INFINITY, f64::min);
    let s_bar = w * t_c / p.lambda;
    let s_max = o.steps.iter().map(|s| s.s.norm()).fold(0.0, f64::max);
    let mut acc = (o.steps[0].filtered.v - o.steps[0].pdot).norm() / t_c;
    for k in 1..o.steps.len() {
        acc = acc.max((o.steps[k].filtered.v - o.steps[k - 1].filtered.v).norm() / t_c);
    }
    let e_max = o
        .steps
        .iter()
        .map(|s| (s.pdot - s.filtered.v).norm())
        .fold(0.0, f64::max);
    let h_min = o
        .states
        .iter()
        .map(|(_, x)| barrier(obs, x, p.keep_out()))
        .fold(f64::INFINITY, f64::min);
    Band {
        w,
        k_min,
        s_bar,
        s_max,
        eps: 2.0 * s_bar + acc / p.k_v,
        e_max,
        h_min,
    }
}

struct Premises {
    slack: f64,
    binding: usize,
    s_max: f64,
    s_bar: f64,
    w: f64,
    k_min: f64,
    e_max: f64,
    eps: f64,
    h_min: f64,
    clearance: f64,
}

fn premises(sc: &asgism_sim::Scenario, plan_margin: f64) -> Premises {
    let p = params(sc);
    let plan = plan_with_margin(sc, &[], plan_margin);
    let o = run(sc, &plan, true);
    assert!(
        o.summary.reached,
        "{}: {} {}",
        sc.name, o.summary.status, o.summary.final_distance
    );
    let obs = obstacles(sc);
    let every = sc.sim.steps_per_control;
    // (a), recomputed for every obstacle from the measured pose.
    let mut slack = f64::INFINITY;
    let mut binding = 0;
    for (k, st) in o.steps.iter().enumerate() {
        let (_, x) = &o.states[k * every];
        assert!((o.states[k * every].0 - st.t).abs() < 1e-12);
        let a = Vector2::new(x.q[0], x.q[1]);
        let e = Vector2::new(x.q[2].cos(), x.q[2].sin());
        let v = st.filtered.v;
        for ob in &obs {
            let (gamma, d) = slope(ob, &a, &e);
            slack = slack.min(gamma * e.dot(&v) + p.alpha * (d - p.keep_out()));
        }
        if (st.filtered.v - st.v_ref).norm() > 1e-9 {
            binding += 1;
        }
    }
    let Band {
        w,
        k_min,
        s_bar,
        s_max,
        eps,
        e_max,
        h_min,
    } = band(&o, &p, &obs);
    Premises {
        slack,
        binding,
        s_max,
        s_bar,
        w,
        k_min,
        e_max,
        eps,
        h_min,
        clearance: h_min + p.margin,
    }
}

#[test]
fn each_premise_holds_along_the_closed_loop() {
    let mut binding = 0;
    for name in SCENES {
        for margin in [PLAN_MARGIN, 0.0] {
            let sc = scene(name, &[]);
            let p = params(&sc);
            let r = premises(&sc, margin);
            println!(
                "{name}, plan margin {margin} m: (a) min slack {:.3e} m/s ({} updates filtered); \
                 (b) sup‖s‖ {:.5} ≤ s̄ {:.5} m/s (W {:.3} < k_t {:.3} m/s²); (c) sup‖ṗ − v_cmd‖ {:.4} ≤ ε {:.4} m/s; \
                 (d) min h {:.4} ≥ −ε/α {:.4} m; (e) min body clearance {:.4} m",
                r.slack, r.binding, r.s_max, r.s_bar, r.w, r.k_min, r.e_max, r.eps, r.h_min,
                -r.eps / p.alpha, r.clearance
            );
            assert!(r.slack >= -1e-7, "{name}/{margin}: (a) slack {}", r.slack);
            assert!(
                r.w < r.k_min,
                "{name}/{margin}: (b) W {} ≥ k_t {}",
                r.w,
                r.k_min
            );
            assert!(
                r.s_max <= r.s_bar,
                "{name}/{margin}: (b) {} > {}",
                r.s_max,
                r.s_bar
            );
            assert!(
                r.e_max <= r.eps,
                "{name}/{margin}: (c) {} > {}",
                r.e_max,
                r.eps
            );
            // The recursion of (c) is linear (u_nom unsaturated) at every update.
            assert!(
                p.k_v * r.e_max <= p.a_max,
                "{name}/{margin}: (c) saturation"
            );
            assert!(
                r.h_min >= -r.eps / p.alpha,
                "{name}/{margin}: (d) {}",
                r.h_min
            );
            assert!(r.clearance > 0.0, "{name}/{margin}: (e) {}", r.clearance);
            binding += r.binding;
        }
    }
    // The stress runs make the filter act: the premises are not checked vacuously.
    assert!(binding > 100, "the filter acted at only {binding} updates");
}

/// The reduced-order nominal alone: `ȧ = (e·v)e`, `θ̇ = (e⊥·v)/ℓ` with `v = v_cmd`,
/// integrated at 1 ms from each scene's start and from random starts: every barrier
/// stays `≥ 0` (to the Euler step's O(dt²)), with the default plan margin and with a
/// zero one (the filter then acts at every corner). With the default plan margin the
/// look-ahead point also arrives every time; with the zero one the arrivals are
/// counted (the filter can still hold the axle at a corner: docs/safe-variant.md).
#[test]
fn nominal_alone_keeps_the_body_barrier() {
    let dt = 1e-3;
    for name in SCENES {
        for margin in [PLAN_MARGIN, 0.0] {
            let sc = scene(name, &[]);
            let p = params(&sc);
            let obs = obstacles(&sc);
            let (lo, hi) = start_region(&sc);
            let plan = plan_with_margin(&sc, &[lo, hi], margin);
            let mut starts = vec![(sc.scene.start.x, sc.scene.start.y, sc.scene.start_heading)];
            starts.extend(random_starts(&sc, 5, 0x0a11_0000 + name.len() as u64));
            let n = starts.len();
            let mut worst = f64::INFINITY;
            let mut filtered = 0;
            let mut arrived = 0;
            for (x, y, th) in starts {
                let mut law = AsgIsmSafe::new(p, sc.nominal, plan.clone(), obs.clone());
                law.reset_nominal(Vector2::zeros());
                let (mut a, mut th) = (Vector2::new(x, y), th);
                let mut cost = f64::INFINITY;
                for _ in 0..90_000 {
                    let (t, _, v_ref, f) = law.nominal_command(dt, &a, th);
                    cost = t;
                    if (f.v - v_ref).norm() > 1e-9 {
                        filtered += 1;
                    }
                    let e = Vector2::new(th.cos(), th.sin());
                    let en = Vector2::new(-th.sin(), th.cos());
                    a += e * (e.dot(&f.v) * dt);
                    th += en.dot(&f.v) / p.lookahead * dt;
                    let h = obs
                        .iter()
                        .map(|o| o.signed_distance(&a))
                        .fold(f64::INFINITY, f64::min)
                        - p.keep_out();
                    worst = worst.min(h);
                    assert!(h >= -1e-5, "{name}/{margin} from ({x}, {y}): h = {h}");
                }
                if cost < 0.05 {
                    arrived += 1;
                } else {
                    assert!(
                        margin == 0.0,
                        "{name} from ({x}, {y}): T = {cost} at the end"
                    );
                }
            }
            println!(
                "{name}, plan margin {margin} m: nominal alone from {n} starts, min barrier \
                 {worst:.4} m, {filtered} filtered steps, {arrived}/{n} arrived"
            );
        }
    }
}

/// One closed-loop run through the scenario's own measurement chain (exact without
/// one) and plant (with its effects): every update of the law and every true state.
fn run_measured(sc: &asgism_sim::Scenario, law: AsgIsmSafeParams) -> Outcome {
    use asgism_sim::metrics::Metrics;
    use asgism_sim::simulation::{simulate, PerfectSensor, Sensor, Timing};
    let plan = plan_with_margin(sc, &[], PLAN_MARGIN);
    let mut probe = Probe {
        inner: SafeController::with_plan(law, sc.nominal, obstacles(sc), plan),
        steps: Vec::new(),
    };
    let mut metrics = Metrics::new(&sc.scene);
    let mut states = States::default();
    let mut chain = sc.sensor();
    let mut perfect = PerfectSensor;
    let sensor: &mut dyn Sensor = match chain.as_mut() {
        Some(c) => c,
        None => &mut perfect,
    };
    let x0 = sc.initial_state();
    let mut obs = (&mut metrics, &mut states);
    let status = match sc.plant_with_effects() {
        Some(p) => simulate(&p, &mut probe, sensor, &x0, &sc.sim, Timing::Off, &mut obs),
        None => simulate(
            &sc.plant(),
            &mut probe,
            sensor,
            &x0,
            &sc.sim,
            Timing::Off,
            &mut obs,
        ),
    };
    Outcome {
        summary: metrics.summary(&status),
        status,
        steps: probe.steps,
        states: states.0,
    }
}

/// The law's parameters as the scenario's registry builds them (`lambda_encoders` with
/// encoders, the torque limit, the anti-windup).
fn registry_params(sc: &asgism_sim::Scenario) -> AsgIsmSafeParams {
    sc.controller
        .get::<asgism_sim::controllers::asg_ism_safe::Spec>()
        .expect("asg-ism-safe")
        .params_for(sc)
}

/// Proposition 1 measured through encoders (`docs/safe-variant.md`, "Measured through
/// encoders"), premise by premise, on the paper scene with 4096, 1024 and 500 counts
/// (dead-reckoned pose, the default observer) and with 500 counts, a 5 ms actuator and
/// wheel-rate noise:
///
/// * (η) the estimation error `η = sup‖ṗ̂_k − ṗ_k‖` (the true `ṗ` from the plant) and
///   the pose error `δ = sup‖â_k − a_k‖` are what they are; they enter the bounds;
/// * (a) the slack `c_i·v_cmd + αh_i ≥ 0` at the *measured* pose;
/// * (b) `Ŵ = max‖(ṗ̂_{k+1} − ṗ̂_k)/T_c − u_sat,k‖ < k_t` and `‖ŝ_k‖ ≤ ŝ̄ = Ŵ T_c/λ`;
/// * (c) `‖ṗ̂_k − v_cmd,k‖ ≤ ε̂ = 2ŝ̄ + A/k_v`, so the true `‖ṗ_k − v_cmd,k‖ ≤ ε̂ + η`;
/// * (d) the true body barrier `≥ −(ε̂ + η)/α − δ` at every integration step;
/// * (e) the body clearance `> 0`.
///
/// Break-check: with the estimator bypassed (`kind = "backward-difference"`), Ŵ exceeds
/// `k_t` (premise (b) fails: 1.53 rad/s count steps per period are no bounded `w`).
#[test]
fn each_premise_holds_measured_through_encoders() {
    let lag = [
        ("plant.actuator.time_constant", "0.005"),
        ("sensors.noise.wheel_rate", "0.05"),
    ];
    let cases: [(&str, &[(&str, &str)]); 5] = [
        ("4096", &[]),
        ("1024", &[]),
        ("500", &[]),
        ("500", &lag),
        ("4096", &[("sensors.estimator.kind", "backward-difference")]),
    ];
    for (counts, extra) in cases {
        let mut pairs = vec![
            ("controller.kind", "asg-ism-safe"),
            ("sensors.encoder.counts", counts),
        ];
        pairs.extend_from_slice(extra);
        let sc = scene("paper", &pairs);
        let p = registry_params(&sc);
        let o = run_measured(&sc, p);
        let bypassed = !extra.is_empty() && extra[0].1 == "backward-difference";
        let every = sc.sim.steps_per_control;
        let obs = obstacles(&sc);
        let la = asgism_core::LookAhead { l: p.lookahead };
        // (η), δ against the true states at the update times.
        let (mut eta, mut delta): (f64, f64) = (0.0, 0.0);
        let mut slack = f64::INFINITY;
        for (k, st) in o.steps.iter().enumerate() {
            let (t, x) = &o.states[k * every];
            assert!((t - st.t).abs() < 1e-12);
            let j = la.jacobian(&sc.nominal, &x.q);
            eta = eta.max((st.pdot - j * x.dphi).norm());
            // δ: the error of the measured look-ahead point (the dead-reckoned heading
            // is exact to one count, so it bounds the axle's); the measured axle is
            // reconstructed from p̂ with the true heading.
            let a_true = Vector2::new(x.q[0], x.q[1]);
            let e_m = Vector2::new(x.q[2].cos(), x.q[2].sin());
            delta = delta.max((st.p - (a_true + e_m * p.lookahead)).norm());
            let a_meas = st.p - e_m * p.lookahead;
            // (a) at the measured pose.
            for ob in &obs {
                let (gamma, d) = slope(ob, &a_meas, &e_m);
                slack = slack.min(gamma * e_m.dot(&st.filtered.v) + p.alpha * (d - p.keep_out()));
            }
        }
        // (b)–(e) in measured quantities, with the achieved acceleration u_sat.
        let Band {
            w,
            k_min,
            s_bar,
            s_max,
            eps,
            e_max,
            h_min,
        } = band(&o, &p, &obs);
        println!(
            "{counts} counts {extra:?}: η {eta:.4} m/s, δ {delta:.4} m; (a) slack {slack:.3e}; \
             (b) Ŵ {w:.3} vs k_t {k_min:.3}, sup‖ŝ‖ {s_max:.4} ≤ ŝ̄ {s_bar:.4}; (c) {e_max:.4} ≤ ε̂ {eps:.4}; \
             (d) min h {h_min:.4} ≥ {:.4}; (e) clearance {:.4}; reached {} chattering {:.1}",
            -(eps + eta) / p.alpha - delta,
            h_min + p.margin,
            o.summary.reached,
            o.summary.chattering
        );
        if bypassed {
            assert!(w >= k_min, "bypassed estimator: Ŵ {w} < k_t {k_min}");
            continue;
        }
        assert!(o.summary.reached, "{counts}: not reached");
        assert!(slack >= -1e-7, "{counts}: (a) {slack}");
        assert!(w < k_min, "{counts}: (b) Ŵ {w} ≥ k_t {k_min}");
        assert!(s_max <= s_bar, "{counts}: (b) {s_max} > {s_bar}");
        assert!(e_max <= eps, "{counts}: (c) {e_max} > {eps}");
        assert!(
            h_min >= -(eps + eta) / p.alpha - delta,
            "{counts}: (d) {h_min}"
        );
        assert!(h_min + p.margin > 0.0, "{counts}: (e)");
    }
}

/// Saturated actuators (issue 23, item 4; `docs/safe-variant.md`, "Saturated
/// actuators"): the paper scene with a 3 N m torque limit, the ×2 disturbance with 5 N m,
/// and a 0.7 m door behind a 5 ms actuator with a 100 N m/s rate limit. Premises:
///
/// * (b) with the achieved acceleration: `Ŵ = max‖(ṗ_{k+1} − ṗ_k)/T_c − u_sat,k‖`
///   is measured, and with the anti-windup `‖s_k‖ ≤ φ` at every update (the layer is
///   never left, whatever the actuator did);
/// * the clip is active at some updates (the runs are not vacuous);
/// * the barrier: body clearance `> 0`, 0 collisions; reached where the torque can hold
///   the cruise speed against the disturbance, else a warning says it cannot.
///
/// Break-check: with `anti_windup = false`, `s` winds up beyond `φ` by orders of
/// magnitude and the paper scene at 3 N m collides (asserted below).
#[test]
fn saturated_actuators_keep_the_barrier() {
    let door = asgism_sim::scenario::load(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data/door-0.7-actuator-rate100.toml"),
        &[],
    )
    .unwrap();
    let paper = |pairs: &[(&str, &str)]| {
        let mut p = vec![("controller.kind", "asg-ism-safe")];
        p.extend_from_slice(pairs);
        scene("paper", &p)
    };
    let cases = [
        ("tl3", paper(&[("simulation.torque_limit", "3")]), true),
        (
            "x2-tl5",
            paper(&[
                ("simulation.torque_limit", "5"),
                ("disturbance.gain", "0.2"),
            ]),
            false,
        ),
        ("door", door, true),
    ];
    for (name, sc, reach) in cases {
        let p = registry_params(&sc);
        assert!(p.anti_windup);
        let o = run_measured(&sc, p);
        let obs = obstacles(&sc);
        let s_over = o
            .steps
            .iter()
            .map(|s| s.s.norm() / s.phi)
            .fold(0.0, f64::max);
        let clipped = o
            .steps
            .iter()
            .filter(|s| (s.u_sat - s.u).norm() > 1e-9)
            .count();
        let h_min = o
            .states
            .iter()
            .map(|(_, x)| barrier(&obs, x, p.keep_out()))
            .fold(f64::INFINITY, f64::min);
        let warned = sc.warnings().iter().any(|w| w.contains("cannot reject"));
        println!(
            "{name}: sup‖s‖/φ {s_over:.3}, clipped at {clipped} updates, min h {h_min:.4}, \
             clearance {:.4}, collisions {}, reached {}, warned {warned}",
            h_min + p.margin,
            o.summary.collisions,
            o.summary.reached
        );
        assert!(s_over <= 1.0 + 1e-9, "{name}: s left the layer ({s_over})");
        assert!(
            h_min + p.margin > 0.0 && o.summary.collisions == 0,
            "{name}"
        );
        // A case expected to arrive must arrive; the others (the actuator cannot reject
        // the disturbance at cruise speed) must arrive or be warned about.
        assert!(!reach || o.summary.reached, "{name}: not reached");
        assert!(
            o.summary.reached || warned,
            "{name}: neither reached nor warned"
        );
        if name != "door" {
            assert!(
                clipped > 100,
                "{name}: the clip acted at {clipped} updates only"
            );
        }
        // The break-check: the literal integral winds up.
        if name == "tl3" {
            let off = AsgIsmSafeParams {
                anti_windup: false,
                ..p
            };
            let o = run_measured(&sc, off);
            let s_over = o
                .steps
                .iter()
                .map(|s| s.s.norm() / s.phi)
                .fold(0.0, f64::max);
            assert!(s_over > 100.0 && o.summary.collisions > 0, "{s_over}");
        }
    }
}
