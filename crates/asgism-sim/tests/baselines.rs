//! The baselines (APF, CBF, SMC, DWA) in closed loop on the torque-level vehicle.
//!
//! * On an obstacle-free scene with the paper's start and goal (24 m apart) and the
//!   nominal plant (no disturbance), every baseline brings the axle midpoint within
//!   the goal tolerance in 60 s and stays there, without entering an obstacle. This
//!   checks the laws, not their robustness: with the paper's viscous force the PD-based
//!   APF and CBF, which do not compensate it, cruise at about 0.43 m/s instead of 1 m/s
//!   and end 0.53 m short at 60 s
//!   (`asgism compare --controllers apf,cbf --set 'obstacles=[]'`).
//! * The CBF condition `ḧ + k₁ḣ + k₀h ≥ 0` keeps every barrier `h_j ≥ 0` along the
//!   sampled-data run on the nominal plant whenever the QP is feasible.
//! * A configuration whose constraints contradict each other ends the run with the
//!   status `infeasible` at the first update instead of applying some other torque.

use asgism_baselines::cbf::barrier;
use asgism_core::control::look_ahead::kinematics;
use asgism_core::{LookAhead, Obstacle};
use asgism_sim::controllers::cbf;
use asgism_sim::scenario::{self, Scenario};
use asgism_sim::simulation::{simulate, Observer, PerfectSensor, Step, Timing};
use asgism_sim::{run, RunOptions};
use std::ops::ControlFlow;

fn sets(pairs: &[(&str, &str)]) -> Vec<(String, String)> {
    pairs
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

fn paper_with(pairs: &[(&str, &str)]) -> Scenario {
    scenario::from_str(scenario::PAPER_TOML, "paper", &sets(pairs)).unwrap()
}

fn scene_file(name: &str, pairs: &[(&str, &str)]) -> Scenario {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name);
    scenario::load(&path, &sets(pairs)).unwrap()
}

/// On the paper scene itself (two ellipses and the triangle across the straight path,
/// the 0.2 m footprint of `asgism compare`, the paper's disturbance), the baselines that
/// know the obstacles never enter one; SMC, which knows none, does (so the scene does
/// test avoidance).
#[test]
fn baselines_avoid_the_obstacles_of_the_paper_scene() {
    let sc = paper_with(&[("simulation.footprint_radius", "0.2")]);
    std::thread::scope(|scope| {
        for name in ["apf", "cbf", "dwa", "smc"] {
            let s = sc.with_controller(name).unwrap();
            scope.spawn(move || {
                let r = run(
                    &s,
                    RunOptions {
                        record: false,
                        ..RunOptions::default()
                    },
                );
                let m = &r.summary;
                assert_eq!(m.status, asgism_sim::Status::Completed, "{name}");
                assert_eq!(m.min_clearance_per_obstacle.len(), 3, "{name}");
                if name == "smc" {
                    assert!(m.collisions > 0 && m.min_clearance < 0.0, "{name}: {m:?}");
                } else {
                    assert_eq!(m.collisions, 0, "{name}: {m:?}");
                    assert_eq!(m.time_in_obstacles, 0.0, "{name}");
                    assert!(m.min_clearance > 0.0, "{name}: {}", m.min_clearance);
                    // It did move past the obstacles towards the goal.
                    assert!(m.final_distance < 20.0, "{name}: {}", m.final_distance);
                }
            });
        }
    });
}

#[test]
fn every_baseline_reaches_the_goal_on_an_obstacle_free_scene() {
    let sc = paper_with(&[("obstacles", "[]"), ("disturbance.kind", "none")]);
    for name in ["apf", "cbf", "smc", "dwa"] {
        let s = sc.with_controller(name).unwrap();
        assert_eq!(s.sim.duration, 60.0);
        let r = run(
            &s,
            RunOptions {
                record: false,
                ..RunOptions::default()
            },
        );
        let m = &r.summary;
        assert_eq!(m.status, asgism_sim::Status::Completed, "{name}");
        assert!(m.reached, "{name}: final distance {} m", m.final_distance);
        assert!(m.time_to_goal.is_some_and(|t| t < 60.0), "{name}");
        assert_eq!(m.collisions, 0, "{name}");
        assert!(m.max_abs_torque.is_finite(), "{name}");
    }
}

/// Records the smallest barrier value over a run of the CBF controller.
struct MinBarrier {
    obstacles: Vec<Obstacle>,
    margin: f64,
    la: LookAhead,
    model: asgism_core::DiffDriveParams,
    min_h: f64,
    steps: usize,
}

impl Observer for MinBarrier {
    fn on_step(&mut self, step: &Step) -> ControlFlow<()> {
        let (p, pd) = kinematics(&self.model, &self.la, &step.state);
        for ob in &self.obstacles {
            self.min_h = self.min_h.min(barrier(ob, self.margin, &p, &pd).h);
        }
        self.steps += 1;
        ControlFlow::Continue(())
    }
}

fn min_barrier(sc: &Scenario) -> (String, f64, usize) {
    let Some(&cbf::Spec { lookahead, params }) = sc.controller.get::<cbf::Spec>() else {
        panic!("not a CBF scenario")
    };
    let mut obs = MinBarrier {
        obstacles: sc.scene.obstacles().copied().collect(),
        margin: params.margin,
        la: LookAhead { l: lookahead },
        model: sc.nominal,
        min_h: f64::INFINITY,
        steps: 0,
    };
    let mut controller = sc.controller();
    let status = simulate(
        &sc.plant(),
        controller.as_mut(),
        &mut PerfectSensor,
        &sc.initial_state(),
        &sc.sim,
        Timing::Off,
        &mut obs,
    );
    (status.name().to_string(), obs.min_h, obs.steps)
}

#[test]
fn cbf_keeps_every_barrier_non_negative_while_its_qp_is_feasible() {
    let cases = [
        ("paper", paper_with(&[("disturbance.kind", "none")])),
        (
            "narrow-passage",
            scene_file("narrow-passage.toml", &[("disturbance.kind", "none")]),
        ),
        (
            "cluttered",
            scene_file("cluttered.toml", &[("disturbance.kind", "none")]),
        ),
    ];
    for (name, sc) in cases {
        let sc = sc.with_controller("cbf").unwrap();
        let (status, min_h, steps) = min_barrier(&sc);
        assert_ne!(status, "infeasible", "{name}");
        assert!(steps > 1000, "{name}");
        assert!(min_h >= -1e-6, "{name}: min h = {min_h}");
    }
}

#[test]
fn infeasible_cbf_configuration_ends_with_the_status_infeasible() {
    // The narrow passage with a 1 m margin: the inflated ellipses overlap across the
    // gap, and the vehicle starts at rest with its look-ahead point (ℓ = 0.15 m ahead)
    // on the line between their centres, inside both: one barrier asks for a push up,
    // the other for a push down, and neither leaves a way out along x.
    let sc = scene_file(
        "narrow-passage.toml",
        &[
            ("controller.cbf.margin", "1.0"),
            ("start.x", "-0.15"),
            ("start.y", "0.0"),
        ],
    )
    .with_controller("cbf")
    .unwrap();
    let r = run(&sc, RunOptions::default());
    assert_eq!(r.summary.status, asgism_sim::Status::Infeasible);
    assert_eq!(r.summary.failure_time, Some(0.0));
    assert!(!r.summary.reached);
}

/// Each name of `asgism compare` selects its law; the baseline tables are validated
/// with one-line errors naming the field.
#[test]
fn controller_names_and_baseline_validation() {
    let sc = scenario::paper();
    for name in asgism_sim::controllers::names() {
        assert_eq!(sc.with_controller(name).unwrap().controller.label(), name);
    }
    assert!(sc.with_controller("pid").is_err());
    let e = scenario::from_str("[controller.dwa]\nsamples_v = 0\n", "x.toml", &[])
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("x.toml")
            && e.ends_with("controller.dwa.samples_v = 0: must be a whole number from 1 to 1000"),
        "{e}"
    );
    let e = scenario::from_str("[controller.cbf]\nk0 = 4.0\n", "x.toml", &[])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("controller.cbf.k1 = 2: must satisfy k1² ≥ 4·k0"),
        "{e}"
    );
    let e = scenario::from_str("[controller.apf]\nlookahead = 0.0\n", "x.toml", &[])
        .unwrap_err()
        .to_string();
    assert!(
        e.ends_with("controller.apf.lookahead = 0: must be a finite number ≠ 0"),
        "{e}"
    );
    let e = scenario::from_str("[controller.smc]\ngain = 1.0\n", "x.toml", &[])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("controller.smc") && e.contains("gain") && !e.contains('\n'),
        "{e}"
    );
    let e = scenario::from_str("[controller]\nkind = \"pid\"\n", "x.toml", &[])
        .unwrap_err()
        .to_string();
    let kinds = asgism_sim::controllers::kinds().join(", ");
    assert!(e.contains(&format!("must be one of {kinds}")), "{e}");
}
