//! The controller node's logic without DDS: each premise of its guarantees
//! (`asgism_ros2::control`), and the lock-step loop against `asgism run`.

use asgism_core::{ControlError, Controller, Diagnostics, State};
use asgism_ros2::control::command_stamp;
use asgism_ros2::msg::{JointState, Point, Pose, PoseStamped, Quaternion, Time};
use asgism_ros2::sim::{joint_state, odometry};
use asgism_ros2::{ControlCore, ControlParams, Fault, SimCore};
use asgism_sim::{run, scenario, RunOptions, Scenario};
use nalgebra::Vector2;

fn paper(duration: f64) -> Scenario {
    let mut sc = scenario::from_str(
        scenario::PAPER_TOML,
        "paper",
        &[
            ("controller.kind".into(), "asg-ism-safe".into()),
            ("simulation.duration".into(), format!("{duration}")),
        ],
    )
    .unwrap();
    sc.record_every = 10;
    sc
}

const NAMES: [&str; 2] = ["wheel_right_joint", "wheel_left_joint"];

/// Feeds the robot's measurement at `stamp` (ns) received at `now`.
fn feed(core: &mut ControlCore, sim: &mut SimCore, stamp: i64, now: f64) {
    let m = sim.measure();
    let (r, l) = (sim.scenario().nominal.r, sim.scenario().nominal.l);
    let st = Time::from_nanos(stamp);
    core.on_odom(&odometry(&m, st, r, l), now);
    core.on_joint_state(&joint_state(&m, st, NAMES), now);
}

/// Feeds the robot's measurement at its own stamp.
fn feed_now(core: &mut ControlCore, sim: &mut SimCore, now: f64) {
    let stamp = sim.stamp().nanos();
    feed(core, sim, stamp, now);
}

#[test]
fn lock_step_loop_equals_asgism_run() {
    let sc = paper(4.0);
    let reference = run(&sc, RunOptions::default());
    let mut core = ControlCore::new(sc.clone(), ControlParams::default());
    let mut sim = SimCore::new(sc.clone());
    let mut periods = 0;
    while !sim.done() {
        let stamp = sim.stamp().nanos();
        feed(&mut core, &mut sim, stamp, 0.0);
        let out = core.step_lockstep().expect("an answer to a new stamp");
        assert!(out.fault.is_none(), "{:?}", out.fault);
        let cmd = out.command(core.params());
        assert_eq!(command_stamp(&cmd), Some(stamp));
        // A repeated measurement gets the same answer, the law is not updated again.
        feed(&mut core, &mut sim, stamp, 0.0);
        let again = core.step_lockstep().unwrap();
        assert_eq!(again.effort, out.effort);
        sim.advance([cmd.data[0], cmd.data[1]]);
        periods += 1;
    }
    assert_eq!(periods, sc.sim.n_steps() / sc.sim.steps_per_control);
    let (rec, summary) = sim.finish();
    let a = &reference.recording.samples;
    let b = &rec.samples;
    assert_eq!(a.len(), b.len());
    let worst = a
        .iter()
        .zip(b)
        .map(|(p, q)| (p.q[0] - q.q[0]).hypot(p.q[1] - q.q[1]))
        .fold(0.0, f64::max);
    assert!(worst <= 1e-9, "largest distance {worst:e} m");
    assert_eq!(summary.collisions, reference.summary.collisions);
    assert_eq!(summary.final_distance, reference.summary.final_distance);
}

/// A node fed good measurements for `k` periods at 1 kHz.
fn started(k: usize) -> (ControlCore, SimCore, f64) {
    let sc = paper(1.0);
    let mut core = ControlCore::new(sc.clone(), ControlParams::default());
    let mut sim = SimCore::new(sc);
    let mut now = 0.0;
    for _ in 0..k {
        feed_now(&mut core, &mut sim, now);
        let out = core.step(now);
        assert!(out.fault.is_none(), "{:?}", out.fault);
        sim.advance(out.effort);
        now += 0.001;
    }
    (core, sim, now)
}

fn assert_zero_with(out: &asgism_ros2::control::Output, state: &str, core: &ControlCore) {
    assert_eq!(out.effort, [0.0, 0.0]);
    assert_eq!(out.fault.as_ref().map(Fault::name), Some(state));
    let s = core.status();
    assert_eq!(s.value("state"), Some(state));
    assert!(s.level >= 2, "level {}", s.level);
}

#[test]
fn good_measurements_command_the_law() {
    let (mut core, mut sim, now) = started(50);
    feed_now(&mut core, &mut sim, now);
    let out = core.step(now);
    assert!(out.effort.iter().any(|&v| v != 0.0));
    assert_eq!(core.status().value("state"), Some("ok"));
    assert_eq!(core.status().level, 0);
}

#[test]
fn stale_measurement_gives_zero_effort_and_a_log_line() {
    let (mut core, _, now) = started(50);
    // Within the timeout (0.1 s) the newest measurement is still used.
    assert!(core.step(now + 0.05).fault.is_none());
    let out = core.step(now + 0.2);
    assert_zero_with(&out, "stale", &core);
    assert_eq!(core.status().level, 3);
    assert!(out.log.iter().any(|l| l.contains("stale")), "{:?}", out.log);
    // The log line is written once, when the fault begins.
    assert!(core.step(now + 0.3).log.is_empty());
}

/// A way to spoil a good `/joint_states`.
type Spoil = Box<dyn Fn(&mut JointState)>;

#[test]
fn malformed_joint_states_give_zero_effort() {
    let good = |sim: &mut SimCore| joint_state(&sim.measure(), sim.stamp(), NAMES);
    let cases: Vec<(&str, Spoil)> = vec![
        (
            "wrong joint names",
            Box::new(|m| m.name = vec!["left".into(), "right".into()]),
        ),
        ("NaN position", Box::new(|m| m.position[0] = f64::NAN)),
        (
            "infinite velocity",
            Box::new(|m| m.velocity[1] = f64::INFINITY),
        ),
        ("short position", Box::new(|m| m.position.truncate(1))),
        ("empty velocity", Box::new(|m| m.velocity.clear())),
    ];
    for (what, spoil) in cases {
        let (mut core, mut sim, now) = started(20);
        let mut m = good(&mut sim);
        spoil(&mut m);
        core.on_joint_state(&m, now);
        let out = core.step(now);
        assert_zero_with(&out, "malformed", &core);
        assert!(
            out.log.iter().any(|l| l.contains("malformed")),
            "{what}: {:?}",
            out.log
        );
        // The next good message restores the law's effort.
        feed_now(&mut core, &mut sim, now);
        let out = core.step(now);
        assert!(out.fault.is_none(), "{what}: {:?}", out.fault);
        assert!(out.effort.iter().all(|v| v.is_finite()));
    }
}

#[test]
fn malformed_odometry_gives_zero_effort() {
    let (mut core, mut sim, now) = started(20);
    let m = sim.measure();
    let mut o = odometry(&m, sim.stamp(), 0.1, 0.2);
    o.pose.pose.orientation = Quaternion {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        w: 0.0,
    };
    core.on_odom(&o, now);
    assert_zero_with(&core.step(now), "malformed", &core);
}

/// A law that fails, or returns a NaN, from its `k`-th update on.
struct Failing {
    k: usize,
    nan: bool,
}

impl Controller for Failing {
    fn reset(&mut self, _: f64, _: &State) {}
    fn update(&mut self, _: f64, _: &State) -> Result<Vector2<f64>, ControlError> {
        if self.k == 0 {
            if self.nan {
                return Ok(Vector2::new(f64::NAN, 1.0));
            }
            return Err(ControlError::Singular);
        }
        self.k -= 1;
        Ok(Vector2::new(1.0, 1.0))
    }
    fn diagnostics(&self) -> Diagnostics {
        Diagnostics::default()
    }
}

#[test]
fn controller_failure_and_nan_give_zero_effort_until_a_new_goal() {
    for nan in [false, true] {
        let sc = paper(1.0);
        let law = Box::new(Failing { k: 3, nan });
        let mut core = ControlCore::with_controller(sc.clone(), ControlParams::default(), law);
        let mut sim = SimCore::new(sc.clone());
        for i in 0..3 {
            feed(&mut core, &mut sim, i, 0.0);
            assert_eq!(core.step(0.0).effort, [1.0, 1.0]);
        }
        feed(&mut core, &mut sim, 3, 0.0);
        let out = core.step(0.0);
        assert_zero_with(&out, "control_failed", &core);
        assert!(out.log.iter().any(|l| l.contains("control_failed")));
        // It stays failed on good measurements...
        feed(&mut core, &mut sim, 4, 0.0);
        assert_zero_with(&core.step(0.0), "control_failed", &core);
        // ...until a new goal rebuilds the scenario's law.
        core.on_goal(&goal(sc.scene.goal.x, sc.scene.goal.y));
        feed(&mut core, &mut sim, 5, 0.0);
        let out = core.step(0.0);
        assert!(out.fault.is_none(), "{:?}", out.fault);
    }
}

fn goal(x: f64, y: f64) -> PoseStamped {
    PoseStamped {
        pose: Pose {
            position: Point { x, y, z: 0.0 },
            orientation: Quaternion::yaw(0.0),
        },
        ..Default::default()
    }
}

#[test]
fn goal_inside_an_obstacle_is_rejected_and_a_free_one_taken() {
    let (mut core, mut sim, now) = started(20);
    let before = core.scenario().scene.goal;
    // The deepest point of the first obstacle on a 0.1 m grid.
    let o = *core.scenario().scene.obstacles().next().unwrap();
    let mut best = (f64::INFINITY, Vector2::zeros());
    for i in -200..200 {
        for j in -200..200 {
            let p = Vector2::new(i as f64 * 0.1, j as f64 * 0.1);
            let d = o.signed_distance(&p);
            if d < best.0 {
                best = (d, p);
            }
        }
    }
    assert!(best.0 < 0.0);
    let c = best.1;
    core.on_goal(&goal(c.x, c.y));
    assert_eq!(core.scenario().scene.goal, before);
    feed_now(&mut core, &mut sim, now);
    let out = core.step(now);
    assert!(out.fault.is_none());
    assert!(
        out.log.iter().any(|l| l.contains("rejected")),
        "{:?}",
        out.log
    );
    let s = core.status();
    assert_eq!(s.level, 1);
    assert!(s.value("goal_note").unwrap().contains("rejected"));
    core.on_goal(&goal(f64::NAN, 0.0));
    assert_eq!(core.scenario().scene.goal, before);
    // A free goal is taken.
    core.on_goal(&goal(before.x - 1.0, before.y));
    assert_eq!(
        core.scenario().scene.goal,
        Vector2::new(before.x - 1.0, before.y)
    );
    assert_eq!(core.status().level, 0);
}

#[test]
fn wheel_odometry_without_odom_starts_at_the_start_pose() {
    let sc = paper(1.0);
    let params = ControlParams {
        use_odom: false,
        ..ControlParams::default()
    };
    let mut core = ControlCore::new(sc.clone(), params);
    let mut sim = SimCore::new(sc.clone());
    let mut now = 0.0;
    for _ in 0..500 {
        let m = sim.measure();
        core.on_joint_state(&joint_state(&m, sim.stamp(), NAMES), now);
        let out = core.step(now);
        assert!(out.fault.is_none());
        sim.advance(out.effort);
        now += 0.001;
    }
    // The dead-reckoned look-ahead point stays near the true one (nominal = true
    // geometry in the paper scene, no slip).
    let s = sim.state();
    let ell = sc.controller.output_lookahead();
    let p = core.step(now).lookahead.unwrap();
    let truth = [s.q[0] + ell * s.q[2].cos(), s.q[1] + ell * s.q[2].sin()];
    assert!(
        (p[0] - truth[0]).hypot(p[1] - truth[1]) < 1e-2,
        "{p:?} vs {truth:?}"
    );
}

#[test]
fn heading_from_odom_is_unwrapped_onto_the_previous_one() {
    let (mut core, mut sim, mut now) = started(1);
    let m = sim.measure();
    let theta0 = m.q[2];
    // Turn on the spot through ±π twice, 0.1 rad per message.
    for k in 1..=80 {
        let theta = theta0 + 0.1 * k as f64;
        let mut o = odometry(&m, Time::from_nanos(k), 0.1, 0.2);
        o.pose.pose.orientation = Quaternion::yaw(theta);
        core.on_odom(&o, now);
        core.on_joint_state(&joint_state(&m, Time::from_nanos(k), NAMES), now);
        let out = core.step(now);
        let got = out.state.expect("a state").q[2];
        assert!((got - theta).abs() < 1e-12, "step {k}: {got} vs {theta}");
        now += 0.001;
    }
}
