//! Random valid scenarios never panic: every run ends with finite metrics or with a
//! named numerical-failure status.

use asgism_sim::controllers;
use asgism_sim::scenario::{self, file::ObstacleFile, file::ScenarioFile};
use asgism_sim::{run, RunOptions};
use proptest::prelude::*;

fn obstacle() -> impl Strategy<Value = ObstacleFile> {
    let none = ObstacleFile {
        kind: String::new(),
        center: None,
        a: None,
        radius: None,
        half_planes: None,
        mu: None,
        eps: None,
        chi: None,
    };
    prop_oneof![
        ((-10.0f64..10.0, -10.0f64..10.0), 0.2f64..3.0, 0.0f64..10.0).prop_map({
            let none = none.clone();
            move |((x, y), r, mu)| ObstacleFile {
                kind: "circle".into(),
                center: Some([x, y]),
                radius: Some(r),
                mu: Some(mu),
                ..none.clone()
            }
        }),
        (
            (-10.0f64..10.0, -10.0f64..10.0),
            0.05f64..2.0,
            0.05f64..2.0,
            -0.2f64..0.2
        )
            .prop_map({
                let none = none.clone();
                move |((x, y), a, b, c)| ObstacleFile {
                    kind: "ellipse".into(),
                    center: Some([x, y]),
                    a: Some([[a, c * (a * b).sqrt()], [c * (a * b).sqrt(), b]]),
                    ..none.clone()
                }
            }),
        ((-10.0f64..10.0, -10.0f64..10.0), 0.3f64..3.0).prop_map(move |((x, y), h)| ObstacleFile {
            kind: "polygon".into(),
            half_planes: Some(vec![
                [1.0, 0.0, x + h],
                [-1.0, 0.0, -x + h],
                [0.0, 1.0, y + h],
                [0.0, -1.0, -y + h]
            ]),
            ..none.clone()
        }),
    ]
}

fn scenario_file() -> impl Strategy<Value = (ScenarioFile, usize)> {
    (
        (
            1.0f64..40.0,
            0.1f64..5.0,
            0.01f64..1.0,
            0.001f64..0.2,
            0.001f64..0.1,
            -0.2f64..0.2,
            0.05f64..0.5,
            0.02f64..0.3,
        ),
        (
            -15.0f64..15.0,
            -15.0f64..15.0,
            -3.2f64..3.2,
            -15.0f64..15.0,
            -15.0f64..15.0,
        ),
        proptest::collection::vec(obstacle(), 0..5),
        (
            0.05f64..1.0,
            0.0f64..0.5,
            0.0f64..5.0,
            0.0f64..50.0,
            prop::bool::ANY,
            -0.5f64..0.5,
        ),
        (
            0usize..controllers::names().len(),
            prop::sample::select(vec![1usize, 2, 5]),
            0.0f64..2.0,
        ),
    )
        .prop_map(|(v, pose, obstacles, c, (ctl, every, gain))| {
            let mut f = ScenarioFile::default();
            f.vehicle.m_c = v.0;
            f.vehicle.m_w = v.1;
            f.vehicle.i_c = v.2;
            f.vehicle.i_w = v.3;
            f.vehicle.i_m = v.4;
            f.vehicle.d = v.5;
            f.vehicle.l = v.6;
            f.vehicle.r = v.7;
            f.start.x = pose.0;
            f.start.y = pose.1;
            f.start.heading = pose.2;
            f.goal.x = pose.3;
            f.goal.y = pose.4;
            f.obstacles = obstacles;
            f.controller.theta = c.0;
            f.controller.rho = Some(c.1);
            f.controller.rho0 = c.2;
            f.controller.f_plus = c.3;
            f.controller.switching = if c.4 {
                "sign".into()
            } else {
                "saturation".into()
            };
            f.controller.lookahead = c.5;
            f.disturbance.gain = gain;
            f.simulation.duration = 1.0;
            f.simulation.control_period = 0.001 * every as f64;
            (f, ctl)
        })
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 256,
        // A fixed seed (issue 25): the same scenarios on every run; a failure found
        // with another seed is kept in the regressions file beside this one.
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_5ce0),
        ..ProptestConfig::default()
    })]
    #[test]
    fn random_valid_scenarios_never_panic((f, ctl) in scenario_file()) {
        let sc = scenario::validate(f, "random").expect("generated scenarios are valid");
        let name = controllers::names()[ctl];
        let sc = match sc.with_controller(name) {
            Ok(sc) => sc,
            // asg-ism-safe refuses a start whose body disc plus margin is not clear.
            Err(asgism_sim::ScenarioError::Invalid { field, .. })
                if name == "asg-ism-safe" && field == "start" =>
            {
                return Ok(());
            }
            Err(e) => panic!("every controller applies: {e}"),
        };
        let _ = sc.warnings();
        let r = run(&sc, RunOptions::default());
        let s = &r.summary;
        // Never `completed` with a non-finite metric: `non_finite_metric` instead.
        if s.status == asgism_sim::Status::Completed {
            // With no obstacle the clearance is +∞ (null in summary.json).
            prop_assert!(s.min_clearance.is_finite() || (sc.scene.penalties.is_empty() && s.min_clearance == f64::INFINITY));
            for (name, v) in [("final_distance", s.final_distance), ("max_abs_torque", s.max_abs_torque), ("control_effort", s.control_effort), ("chattering", s.chattering)] {
                prop_assert!(v.is_finite(), "{name} = {v} in a completed run");
            }
            prop_assert!(r.recording.samples.iter().all(|x| x.q.iter().all(|v| v.is_finite())));
        } else {
            prop_assert!(s.failure_time.is_some() || s.status == asgism_sim::Status::Stopped);
        }
    }
}
