//! `mppi` (the law: `asgism_baselines::mppi`) in closed loop on the torque-level vehicle
//! with the paper's viscous disturbance, the 0.2 m body disc: on the paper scene,
//! `narrow-passage`, `cluttered` and `dead-end` it reaches the goal with no collision;
//! the same seed gives the same run bit for bit; bad tuning is a one-line error.
//!
//! `cargo test --release -p asgism-sim --test mppi -- --nocapture` prints each scene's
//! time to goal and min clearance (`docs/mppi.md`).

use asgism_sim::scenario::{self, Scenario};
use asgism_sim::{run, RunOptions};

fn scene(name: &str, extra: &[(&str, &str)]) -> Scenario {
    let mut pairs: Vec<(String, String)> = vec![
        ("controller.kind".into(), "mppi".into()),
        ("simulation.footprint_radius".into(), "0.2".into()),
    ];
    pairs.extend(extra.iter().map(|(k, v)| (k.to_string(), v.to_string())));
    if name == "paper" {
        return scenario::from_str(scenario::PAPER_TOML, "paper", &pairs).unwrap();
    }
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(name);
    scenario::load(&path, &pairs).unwrap()
}

#[test]
fn reaches_the_goal_on_four_scenes_without_collision() {
    for name in [
        "paper",
        "narrow-passage.toml",
        "cluttered.toml",
        "dead-end.toml",
    ] {
        let sc = scene(name, &[]);
        let m = run(&sc, RunOptions::default()).summary;
        eprintln!(
            "{name}: reached {} time to goal {:?} s, final distance {:.3} m, min clearance {:.3} m, collisions {}",
            m.reached, m.time_to_goal, m.final_distance, m.min_clearance, m.collisions
        );
        assert_eq!(m.status, asgism_sim::Status::Completed, "{name}");
        assert!(m.reached, "{name}: final distance {}", m.final_distance);
        assert_eq!(m.collisions, 0, "{name}");
        assert!(m.min_clearance > 0.0, "{name}: {}", m.min_clearance);
    }
}

#[test]
fn same_seed_same_run_bit_for_bit() {
    let sc = scene("paper", &[("simulation.duration", "5")]);
    let a = run(&sc, RunOptions::default()).recording;
    let b = run(&sc, RunOptions::default()).recording;
    assert_eq!(a.samples.len(), b.samples.len());
    for (x, y) in a.samples.iter().zip(&b.samples) {
        for i in 0..5 {
            assert_eq!(x.q[i].to_bits(), y.q[i].to_bits());
        }
    }
    let c = run(
        &scene(
            "paper",
            &[("simulation.duration", "5"), ("controller.mppi.seed", "1")],
        ),
        RunOptions::default(),
    )
    .recording;
    assert!(a
        .samples
        .iter()
        .zip(&c.samples)
        .any(|(x, y)| x.q[0] != y.q[0]));
}

#[test]
fn bad_tuning_is_a_one_line_error() {
    for (key, value, want) in [
        (
            "controller.mppi.temperature",
            "0",
            "controller.mppi.temperature = 0",
        ),
        (
            "controller.mppi.vx_std",
            "-0.1",
            "controller.mppi.vx_std = -0.1",
        ),
        (
            "controller.mppi.batch_size",
            "0",
            "controller.mppi.batch_size = 0",
        ),
        (
            "controller.mppi.period",
            "3",
            "controller.mppi.time_steps = 56",
        ),
        (
            "controller.mppi.initial_rates",
            "odometry",
            "unknown variant `odometry`, expected `reference` or `measured` in `controller.mppi.initial_rates`",
        ),
    ] {
        let e = scenario::from_str(
            scenario::PAPER_TOML,
            "paper",
            &[
                ("controller.kind".into(), "mppi".into()),
                (key.into(), value.into()),
            ],
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains(want), "{e}");
        assert!(!e.contains('\n'), "{e}");
    }
}

/// A yaw torque the controller does not model (±0.5 N m at 1 Hz, opposite on the two
/// wheels, in place of the paper's viscous force): started from the wheel loop's
/// reference (`initial_rates = "reference"`, the default) mppi reaches the paper's
/// goal; started from the measured rates, as Nav2 reads odometry, each re-plan follows
/// the knocked rates and it does not (final distance 16.1 m when written).
#[test]
fn initial_rates_from_the_reference_reject_a_torque_disturbance() {
    let run_with = |rates: &str| {
        let sc = scene(
            "paper",
            &[
                ("disturbance.kind", "sinusoidal"),
                ("disturbance.amplitude", "[0.5, -0.5]"),
                ("disturbance.frequency", "1.0"),
                ("controller.mppi.initial_rates", rates),
            ],
        );
        run(&sc, RunOptions::default()).summary
    };
    let reference = run_with("reference");
    let measured = run_with("measured");
    eprintln!(
        "reference: reached {} final distance {:.3} m; measured: reached {} final distance {:.3} m",
        reference.reached, reference.final_distance, measured.reached, measured.final_distance
    );
    assert!(reference.reached && reference.collisions == 0);
    assert!(!measured.reached && measured.final_distance > 5.0);
}
