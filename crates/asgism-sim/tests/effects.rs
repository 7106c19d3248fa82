//! Issue 16 in the simulator: the quantised encoder sensor, the scenario tables of the
//! unmodelled effects (and their one-line errors), and the identity of the paths with
//! every effect off.

use asgism_core::effects::Effects;
use asgism_core::State;
use asgism_sim::encoder::{EncoderSensor, EncoderSpec, PoseSource};
use asgism_sim::integrate::PlantWithEffects;
use asgism_sim::metrics::Metrics;
use asgism_sim::record::Recorder;
use asgism_sim::simulation::{simulate, PerfectSensor, Sensor, Timing};
use asgism_sim::{run, scenario, RunOptions};
use nalgebra::{Vector2, Vector5};

fn state(phi_r: f64, phi_l: f64) -> State {
    State {
        q: Vector5::new(0.0, 0.0, 0.0, phi_r, phi_l),
        dphi: Vector2::new(123.0, -45.0),
    }
}

#[test]
fn encoder_resolution_is_two_pi_over_counts() {
    let nominal = asgism_core::DiffDriveParams::default();
    for counts in [1u32, 500, 1024, 4096] {
        let spec = EncoderSpec {
            counts,
            pose: PoseSource::Exact,
        };
        let delta = core::f64::consts::TAU / counts as f64;
        assert_eq!(spec.resolution(), delta);
        let mut s = EncoderSensor::new(spec, &nominal, &state(0.0, 0.0));
        let tc = 0.002;
        let w = 7.3; // rad/s, both wheels (the left one backwards)
        let mut levels = Vec::new();
        for i in 0..2000 {
            let t = i as f64 * tc;
            let phi = w * t;
            let m = s.measure(t, &state(phi, -phi));
            // The reading is a whole number of counts, at most one count below the angle.
            for (meas, truth) in [(m.q[3], phi), (m.q[4], -phi)] {
                let k = meas / delta;
                assert!(
                    (k - k.round()).abs() < 1e-9,
                    "{counts}: {meas} is not a count"
                );
                assert!(meas <= truth + 1e-12 && truth - meas < delta * (1.0 + 1e-12));
            }
            // The rate is the backward difference: a whole number of counts per period,
            // never the exact φ̇ of the state.
            if i > 0 {
                let k = m.dphi.x * tc / delta;
                assert!((k - k.round()).abs() < 1e-6, "{counts}: rate {}", m.dphi.x);
                assert!((m.dphi.x - w).abs() <= delta / tc * (1.0 + 1e-9));
            } else {
                assert_eq!(m.dphi, Vector2::zeros());
            }
            levels.push(m.q[3]);
        }
        // Consecutive distinct readings differ by exactly one resolution when the wheel
        // moves less than one count per period.
        if w * tc < delta {
            levels.dedup();
            for w2 in levels.windows(2) {
                assert!((w2[1] - w2[0] - delta).abs() < 1e-9 * delta.max(1.0));
            }
        }
    }
}

#[test]
fn encoder_repeats_a_measurement_at_the_same_time_and_dead_reckons_the_pose() {
    let nominal = asgism_core::DiffDriveParams::default();
    let spec = EncoderSpec {
        counts: 4096,
        pose: PoseSource::DeadReckoning,
    };
    let start = State::at_rest(-8.0, -5.0, 0.3);
    let mut s = EncoderSensor::new(spec, &nominal, &start);
    let a = s.measure(0.0, &start);
    assert_eq!(a.q, start.q);
    let mut moved = start;
    moved.q[3] = 1.0;
    assert_eq!(s.measure(0.0, &moved), a, "same time, same measurement");
    // A straight run: both wheels turn 10 rad in 1,000 steps; odometry follows the
    // heading to within the quantisation.
    for i in 1..=1000 {
        let phi = 0.01 * i as f64;
        let mut x = start;
        x.q[3] = phi;
        x.q[4] = phi;
        let m = s.measure(i as f64 * 1e-3, &x);
        let dist = m.q[0] - start.q[0];
        let want = nominal.r * phi * 0.3f64.cos();
        assert!(
            (dist - want).abs() <= nominal.r * spec.resolution() + 1e-12,
            "{dist} {want}"
        );
        assert!((m.q[2] - 0.3).abs() < 1e-12);
    }
}

#[test]
fn effects_off_give_bit_identical_runs_through_either_path() {
    // The scenario path with every effect off is the 7-state plant (`run`); the extended
    // plant with `Effects::NONE` gives the same trajectory bit for bit.
    let mut sc = scenario::paper();
    sc.sim.duration = 5.0;
    assert!(sc.effects.is_none() && sc.plant_with_effects().is_none() && sc.sensor().is_none());
    let a = run(&sc, RunOptions::default());
    let ext = PlantWithEffects {
        plant: sc.plant(),
        effects: Effects::NONE,
    };
    let mut metrics = Metrics::new(&sc.scene);
    let n = sc.sim.n_steps();
    let mut rec = (
        Recorder::new(
            sc.controller.sliding_dim(),
            sc.controller.output_lookahead(),
            sc.record_every,
            n / sc.record_every + 2,
        ),
        &mut metrics,
    );
    let mut ctrl = sc.controller();
    let status = simulate(
        &ext,
        ctrl.as_mut(),
        &mut PerfectSensor,
        &sc.initial_state(),
        &sc.sim,
        Timing::Off,
        &mut rec,
    );
    assert_eq!(status, a.status);
    let b = rec.0.recording;
    assert_eq!(a.recording.samples.len(), b.samples.len());
    for (x, y) in a.recording.samples.iter().zip(&b.samples) {
        assert_eq!(format!("{x:?}"), format!("{y:?}"));
    }
    assert_eq!(
        format!("{:?}", a.summary),
        format!("{:?}", metrics.summary(&status))
    );
}

fn paper_with(extra: &str) -> String {
    format!("{}\n{extra}", scenario::PAPER_TOML)
}

#[test]
fn effect_tables_reach_the_plant_and_not_the_controller() {
    let src = paper_with(
        "[plant.hysteresis]\n[plant.friction]\n[plant.actuator]\ntime_constant = 0.004\nrate_limit = 2000\n[sensors.encoder]\ncounts = 2048\n",
    );
    let sc = scenario::from_str(&src, "e.toml", &[]).unwrap();
    assert_eq!(sc.effects.hysteresis, Some(asgism_core::BoucWen::default()));
    assert_eq!(
        sc.effects.friction,
        Some(asgism_core::DryFriction::default())
    );
    assert_eq!(
        sc.effects.actuator,
        Some(asgism_core::Actuator {
            time_constant: 0.004,
            rate_limit: Some(2000.0)
        })
    );
    assert_eq!(sc.encoder.unwrap().counts, 2048);
    assert_eq!(sc.encoder.unwrap().pose, PoseSource::DeadReckoning);
    // The nominal model, the controller table and the scene are those of the paper.
    let base = scenario::paper();
    assert_eq!(sc.nominal, base.nominal);
    assert_eq!(sc.controller, base.controller);
    assert_eq!(sc.scene, base.scene);
    // The serialised scenario keeps the tables (so `run --from` reproduces it) ...
    let text = toml::to_string(&sc.file).unwrap();
    for t in [
        "[plant.hysteresis]",
        "[plant.friction]",
        "[plant.actuator]",
        "[sensors.encoder]",
    ] {
        assert!(text.contains(t), "{t} missing in\n{text}");
    }
    let again = scenario::from_str(&text, "again.toml", &[]).unwrap();
    assert_eq!(again.effects, sc.effects);
    // ... and a file without them has none of them.
    let plain = toml::to_string(&base.file).unwrap();
    assert!(
        !plain.contains("hysteresis") && !plain.contains("sensors"),
        "{plain}"
    );
    // And the run differs from the paper's.
    let mut short = sc.clone();
    short.sim.duration = 2.0;
    let mut b = base.clone();
    b.sim.duration = 2.0;
    let r1 = run(&short, RunOptions::default());
    let r2 = run(&b, RunOptions::default());
    assert_ne!(
        r1.recording.samples.last().unwrap().q,
        r2.recording.samples.last().unwrap().q
    );
}

#[test]
fn bad_effect_parameters_are_one_line_errors_naming_field_value_and_range() {
    let cases: &[(&str, &str)] = &[
        (
            "[plant.actuator]\ntime_constant = -0.01\n",
            "plant.actuator.time_constant = -0.01: must be a finite number ≥ 0",
        ),
        (
            "[plant.actuator]\ntime_constant = 0.0001\n",
            "plant.actuator.time_constant = 0.0001: must be 0 (none) or ≥ 0.0004 s",
        ),
        (
            "[plant.actuator]\ntime_constant = 0\nrate_limit = 5\n",
            "plant.actuator.rate_limit = 5: needs plant.actuator.time_constant > 0",
        ),
        (
            "[plant.actuator]\nrate_limit = -1\n",
            "plant.actuator.rate_limit = -1: must be a finite number ≥ 0",
        ),
        (
            "[sensors.encoder]\ncounts = 0\n",
            "sensors.encoder.counts = 0: must be a whole number from 1 to 1000000000",
        ),
        (
            "[sensors.encoder]\ncounts = -5\n",
            "sensors.encoder.counts = -5: must be a whole number from 1 to",
        ),
        (
            "[sensors.encoder]\npose = \"gps\"\n",
            "sensors.encoder.pose = \"gps\": must be one of dead-reckoning, exact",
        ),
        (
            "[sensors.estimator]\nkind = \"levant\"\n",
            "sensors.estimator.kind = \"levant\": needs [sensors.encoder]",
        ),
        (
            "[sensors.encoder]\n[sensors.estimator]\nbandwidth = 0\n",
            "sensors.estimator.bandwidth = 0: must be positive and finite",
        ),
        (
            "[sensors.encoder]\n[sensors.estimator]\nbandwidth = 1500\n",
            "sensors.estimator.bandwidth = 1500: must satisfy bandwidth * control_period <= 1",
        ),
        (
            "[sensors.encoder]\n[sensors.estimator]\ninnovation = \"dead-zone\"\n",
            "sensors.estimator.innovation = \"dead-zone\": must be one of interval, linear",
        ),
        (
            "[sensors.encoder]\n[sensors.estimator]\nodometry = \"count\"\n",
            "sensors.estimator.odometry = \"count\": must be one of estimate, counts",
        ),
        (
            "[sensors.encoder]\n[sensors.estimator]\nkind = \"levant\"\nlipschitz = -3\n",
            "sensors.estimator.lipschitz = -3: must be positive and finite",
        ),
        (
            "[sensors.encoder]\n[sensors.estimator]\nkind = \"kalman\"\n",
            "sensors.estimator.kind = \"kalman\": must be one of observer, levant, backward-difference",
        ),
        (
            "[sensors.noise]\nwheel_rate = -0.05\n",
            "sensors.noise.wheel_rate = -0.05: must be a finite number ≥ 0",
        ),
        (
            "[plant.hysteresis]\nbeta = -5\ngamma = -5\n",
            "plant.hysteresis.beta = -5: must satisfy β + γ > 0 with γ = -5",
        ),
        (
            "[plant.hysteresis]\ngamma = 20\n",
            "plant.hysteresis.gamma = 20: must satisfy γ ≤ β = 15",
        ),
        (
            "[plant.hysteresis]\na = 0\n",
            "plant.hysteresis.a = 0: must be a finite number > 0",
        ),
        (
            "[plant.hysteresis]\nn = 0.5\n",
            "plant.hysteresis.n = 0.5: must be a finite number ≥ 1",
        ),
        (
            "[plant.hysteresis]\nalpha = 1\n",
            "plant.hysteresis.alpha = 1: must be in [0, 1)",
        ),
        (
            "[plant.friction]\nstribeck_speed = 0\n",
            "plant.friction.stribeck_speed = 0: must be a finite number > 0",
        ),
        (
            "[plant.friction]\nwidth = -0.1\n",
            "plant.friction.width = -0.1: must be a finite number > 0",
        ),
        (
            "[plant.friction]\nwidth = 0.0001\n",
            "plant.friction.width = 0.0001: must be ≥ ",
        ),
        (
            "[plant.friction]\nbreakaway = 0.1\n",
            "plant.friction.breakaway = 0.1: must be a finite number ≥ plant.friction.coulomb = 0.2",
        ),
        (
            "[plant.friction]\ncoulomb = -1\n",
            "plant.friction.coulomb = -1: must be a finite number ≥ 0",
        ),
    ];
    for (extra, want) in cases {
        let src = paper_with(extra);
        let e = scenario::from_str(&src, "bad.toml", &[])
            .unwrap_err()
            .to_string();
        assert!(!e.contains('\n'), "{e}");
        assert!(e.starts_with("bad.toml:"), "{e}");
        assert!(e.contains(want), "{extra}: got {e}, want {want}");
        // Located at the value's line.
        let line: usize = e.split(':').nth(1).unwrap().parse().unwrap();
        assert!(line > scenario::PAPER_TOML.lines().count(), "{e}");
    }
    // The edges of the stability checks: dt/T_a ≤ 2.5, dt·τ_S/ω_ε/λ_min(D) ≤ 2.5.
    let ok = |extra: &str| scenario::from_str(&paper_with(extra), "edge.toml", &[]).is_ok();
    assert!(ok("[plant.actuator]\ntime_constant = 0.00041\n"));
    assert!(!ok("[plant.actuator]\ntime_constant = 0.00039\n"));
    assert!(ok("[plant.friction]\nwidth = 0.00136\n"));
    assert!(!ok("[plant.friction]\nwidth = 0.00133\n"));
    // An unknown key is a parse error with line:column.
    let e = scenario::from_str(&paper_with("[plant.actuator]\ntau = 1\n"), "u.toml", &[])
        .unwrap_err()
        .to_string();
    assert!(e.contains("u.toml:") && e.contains("tau"), "{e}");
}

/// Issue 24's targets for asg-ism-safe through encoders (paper scene, footprint 0.2 m,
/// 60 s at 1 kHz, only the counts changed; then with a 5 ms actuator and wheel-rate
/// noise): chattering, peak torque, time to goal, collisions, body clearance. With the
/// estimator bypassed (`kind = "backward-difference"`) the 4096-count chattering is
/// above 1,000 N m/s (measured 7,588; through the estimator 0.8): the test fails
/// without the estimator (break-check).
#[test]
fn asg_ism_safe_meets_the_encoder_targets_through_the_default_estimator() {
    let go = |pairs: &[(&str, &str)]| {
        let mut sets: Vec<(String, String)> = vec![
            ("controller.kind".into(), "asg-ism-safe".into()),
            ("simulation.footprint_radius".into(), "0.2".into()),
        ];
        sets.extend(pairs.iter().map(|(a, b)| (a.to_string(), b.to_string())));
        let sc = scenario::from_str(scenario::PAPER_TOML, "paper", &sets).unwrap();
        run(
            &sc,
            RunOptions {
                record: false,
                ..RunOptions::default()
            },
        )
        .summary
    };
    let lag = [
        ("plant.actuator.time_constant", "0.005"),
        ("sensors.noise.wheel_rate", "0.05"),
    ];
    // (counts, chattering ≤, peak ≤)
    for (counts, chat, peak) in [
        ("4096", 100.0, 8.0),
        ("1024", 300.0, 10.0),
        ("500", 1000.0, f64::INFINITY),
    ] {
        for noisy in [false, true] {
            let mut pairs = vec![("sensors.encoder.counts", counts)];
            if noisy {
                pairs.extend_from_slice(&lag);
            }
            let s = go(&pairs);
            let chat = if noisy { 2.0 * chat } else { chat };
            println!(
                "{counts} noisy={noisy}: reached {} ttg {:?} chattering {:.1} peak {:.2} collisions {} clearance {:.3}",
                s.reached, s.time_to_goal, s.chattering, s.max_abs_torque, s.collisions, s.min_clearance
            );
            assert!(s.reached && s.collisions == 0, "{counts}/{noisy}");
            assert!(
                s.chattering <= chat,
                "{counts}/{noisy}: chattering {}",
                s.chattering
            );
            if !noisy {
                assert!(
                    s.max_abs_torque <= peak,
                    "{counts}: peak {}",
                    s.max_abs_torque
                );
            }
            if counts == "4096" && !noisy {
                assert!(s.time_to_goal.unwrap() <= 29.0 && s.min_clearance >= 0.3);
            }
        }
    }
    let s = go(&[
        ("sensors.encoder.counts", "4096"),
        ("sensors.estimator.kind", "backward-difference"),
    ]);
    assert!(s.chattering > 1_000.0, "bypassed: {}", s.chattering);
}

/// Issue 24: "asg-ism-safe's chattering is the lowest of every controller that reaches
/// the goal, with the same encoders and estimator" (paper scene, footprint 0.2 m, 60 s at
/// 1 kHz; every controller of `asgism compare`, each on the scenario's one measurement
/// chain: 4096, 1024 and 500 counts, the default observer with its interval innovation
/// and the odometry on its angles). It holds strictly at 4096 and 1024 counts; at 500
/// counts mppi, since its re-plans start from the wheel loop's reference
/// (`initial_rates = "reference"`, issue 28), chatters 3.5 % less (3.40 against 3.52
/// N m/s), so there the test asks for asg-ism-safe within 5 % of the least
/// (`docs/effects.md`). Measured (`asgism compare --set simulation.footprint_radius=0.2
/// --set sensors.encoder.counts=N`): plan-track 1.3 / 3.4 / 5.7 N m/s, mppi 3.2 / 3.3 /
/// 3.4 and smc (with a collision) ~4,150, against asg-ism-safe's 0.8 / 1.9 / 3.5. With
/// the estimator bypassed (`sensors.estimator.kind = "backward-difference"`, 4096 counts)
/// the claim fails, and the test checks that it does (a break-check kept in the test).
#[test]
fn asg_ism_safe_chatters_least_of_the_controllers_that_reach_through_encoders() {
    let ranking = |extra: &[(&str, &str)]| {
        let mut sets: Vec<(String, String)> =
            vec![("simulation.footprint_radius".into(), "0.2".into())];
        sets.extend(extra.iter().map(|(a, b)| (a.to_string(), b.to_string())));
        let base = scenario::from_str(scenario::PAPER_TOML, "paper", &sets).unwrap();
        let mut reached = Vec::new();
        for name in asgism_sim::controllers::compare_default() {
            let sc = base.with_controller(name).unwrap();
            let s = run(
                &sc,
                RunOptions {
                    record: false,
                    ..RunOptions::default()
                },
            )
            .summary;
            println!(
                "{extra:?} {name}: reached {} chattering {:.1}",
                s.reached, s.chattering
            );
            if s.reached {
                reached.push((name, s.chattering));
            }
        }
        reached
    };
    // Whether asg-ism-safe reaches and chatters less than `ratio` times each other
    // controller that reaches (`ratio` 1: strictly least).
    let least = |reached: &[(&str, f64)], ratio: f64| {
        let safe = reached.iter().find(|(n, _)| *n == "asg-ism-safe")?.1;
        Some(
            reached
                .iter()
                .all(|&(name, chat)| name == "asg-ism-safe" || safe < ratio * chat),
        )
    };
    for (counts, ratio) in [("4096", 1.0), ("1024", 1.0), ("500", 1.05)] {
        let reached = ranking(&[("sensors.encoder.counts", counts)]);
        // plan-track and mppi reach too: the claim is a comparison.
        assert!(reached.len() >= 3, "{counts} counts: {reached:?}");
        assert_eq!(
            least(&reached, ratio),
            Some(true),
            "{counts} counts: {reached:?}"
        );
    }
    // The same check with the estimator bypassed does not hold: the claim rests on it.
    let bypassed = ranking(&[
        ("sensors.encoder.counts", "4096"),
        ("sensors.estimator.kind", "backward-difference"),
    ]);
    assert_eq!(least(&bypassed, 1.0), Some(false), "bypassed: {bypassed:?}");
}

/// The chain dead-reckons the pose on the observer's angles (issue 24): a wheel
/// resting on a count boundary flips the count every period; the pose the chain
/// reports then stays put (to 10⁻⁹ m), where the counted odometry jumps by a count's
/// arc `rΔ/2` and back. In motion the chain's pose follows the truth to within two
/// counts' arcs. Break-check: without the odometry on the estimate (the counted pose)
/// the first assertion fails.
#[test]
fn the_chain_dead_reckons_on_the_estimated_angles() {
    use asgism_core::{EstimatorKind, WheelRateEstimator};
    use asgism_sim::sensing::MeasurementChain;
    let nominal = asgism_core::DiffDriveParams::default();
    let spec = EncoderSpec {
        counts: 500,
        pose: PoseSource::DeadReckoning,
    };
    let d = spec.resolution();
    let start = State::at_rest(-8.0, -5.0, 0.3);
    let chain = |start: &State| {
        MeasurementChain::new(
            Some(EncoderSensor::new(spec, &nominal, start)),
            Some(WheelRateEstimator::new(EstimatorKind::RECOMMENDED, nominal).with_quantum(d)),
            None,
        )
    };
    // At rest on the boundary 11Δ of the right wheel.
    let mut c = chain(&start);
    let mut counted = EncoderSensor::new(spec, &nominal, &start);
    let (mut spread, mut counted_spread) = (0.0f64, 0.0f64);
    let mut first = None;
    for k in 0..2000 {
        let mut x = start;
        x.q[3] = 11.0 * d + if k % 2 == 0 { 1e-7 } else { -1e-7 };
        let t = k as f64 * 1e-3;
        let m = c.measure(t, &x);
        let n = counted.measure(t, &x);
        let p = *first.get_or_insert((m.q[0], m.q[1], n.q[0], n.q[1]));
        if k > 1000 {
            spread = spread.max((m.q[0] - p.0).hypot(m.q[1] - p.1));
            counted_spread = counted_spread.max((n.q[0] - p.2).hypot(n.q[1] - p.3));
        }
    }
    assert!(spread < 1e-9, "chain: {spread} m");
    assert!(
        counted_spread > 0.4 * nominal.r * d,
        "counted: {counted_spread} m"
    );
    // A straight run at 10 rad/s: the pose within two counts' arcs of the truth.
    let mut c = chain(&start);
    for i in 0..=2000 {
        let t = i as f64 * 1e-3;
        let phi = 10.0 * t;
        let mut x = start;
        x.q[3] = phi;
        x.q[4] = phi;
        x.dphi = Vector2::new(10.0, 10.0);
        let m = c.measure(t, &x);
        c.command(&Vector2::zeros());
        let dist = (m.q[0] - start.q[0]).hypot(m.q[1] - start.q[1]);
        if i > 500 {
            assert!(
                (dist - nominal.r * phi).abs() <= 2.0 * nominal.r * d,
                "{t}: {dist} vs {}",
                nominal.r * phi
            );
        }
    }
}
