//! The metrics skip exact obstacle distances that a Lipschitz bound proves irrelevant
//! (ARCHITECTURE.md: "the summary is that of evaluating every step"). Each run here
//! drives three `Metrics` observers through the same simulation: the default (skipping,
//! warm-started ellipse distances), skipping with cold distances, and the reference
//! that evaluates every obstacle at every step with cold distances. Skipping must give
//! the reference's summary bit for bit; the default (warm starts) must agree with it to
//! rounding (`obstacle.rs` pins warm against cold distances).

use asgism_sim::metrics::Metrics;
use asgism_sim::scenario::{self, Scenario};
use asgism_sim::simulation::{simulate, PerfectSensor, Timing};
use asgism_sim::{RunStatus, Summary};
use proptest::prelude::*;

/// The three summaries of one run: (default, skipping cold, every step cold).
fn summaries(sc: &Scenario) -> (Summary, Summary, Summary) {
    let plant = sc.plant();
    let mut controller = sc.controller();
    let mut default = Metrics::new(&sc.scene);
    let mut cold = Metrics::new(&sc.scene);
    cold.warm_start = false;
    let mut every = Metrics::new(&sc.scene);
    every.warm_start = false;
    every.every_step = true;
    let mut obs = (&mut default, (&mut cold, &mut every));
    let status: RunStatus = simulate(
        &plant,
        controller.as_mut(),
        &mut PerfectSensor,
        &sc.initial_state(),
        &sc.sim,
        Timing::Off,
        &mut obs,
    );
    (
        default.summary(&status),
        cold.summary(&status),
        every.summary(&status),
    )
}

/// Debug formatting of an `f64` is its shortest round-trip form: equal strings are
/// equal bits (up to NaN payloads).
fn bits(s: &Summary) -> String {
    format!("{s:#?}")
}

fn assert_bit_equal(what: &str, skipping: &Summary, every: &Summary) {
    assert_eq!(
        bits(skipping),
        bits(every),
        "{what}: skipping the exact distances changed the summary"
    );
}

/// Clearances of the default (warm starts) within rounding of the reference.
fn assert_close(what: &str, default: &Summary, every: &Summary) {
    let close = |a: f64, b: f64| a == b || (a - b).abs() <= 1e-9 * (1.0 + b.abs());
    assert!(
        close(default.min_clearance, every.min_clearance),
        "{what}: min_clearance {} vs every step {}",
        default.min_clearance,
        every.min_clearance
    );
    for (k, (a, b)) in default
        .min_clearance_per_obstacle
        .iter()
        .zip(&every.min_clearance_per_obstacle)
        .enumerate()
    {
        assert!(close(*a, *b), "{what}: obstacle {k}: {a} vs every step {b}");
    }
    assert_eq!(default.collisions, every.collisions, "{what}: collisions");
    assert!(
        close(default.time_in_obstacles, every.time_in_obstacles),
        "{what}: time in obstacles"
    );
    let rest = |s: &Summary| Summary {
        min_clearance: 0.0,
        min_clearance_per_obstacle: vec![],
        time_in_obstacles: 0.0,
        ..s.clone()
    };
    assert_eq!(bits(&rest(default)), bits(&rest(every)), "{what}");
}

/// The paper scene with a 0.2 m footprint (as `asgism compare`), for every controller:
/// both ASG-ISM outputs and every baseline, over the whole 60 s.
#[test]
fn skipping_distances_gives_the_every_step_summary_on_the_paper_scene() {
    let controllers: [(&str, &str); 6] = [
        ("asg-ism", "full-state"),
        ("asg-ism", "look-ahead"),
        ("apf", "full-state"),
        ("cbf", "full-state"),
        ("smc", "full-state"),
        ("dwa", "full-state"),
    ];
    std::thread::scope(|scope| {
        for (kind, output) in controllers {
            scope.spawn(move || {
                let sets = [
                    ("controller.kind".to_string(), kind.to_string()),
                    ("controller.output".to_string(), output.to_string()),
                    ("simulation.footprint_radius".to_string(), "0.2".to_string()),
                ];
                let sc = scenario::from_str(scenario::PAPER_TOML, "paper", &sets).unwrap();
                let what = format!("{kind}/{output}");
                let (default, cold, every) = summaries(&sc);
                assert_eq!(every.min_clearance_per_obstacle.len(), 3);
                assert!(every.min_clearance.is_finite(), "{what}: {every:?}");
                assert_bit_equal(&what, &cold, &every);
                assert_close(&what, &default, &every);
            });
        }
    });
}

/// One obstacle as an inline TOML table.
fn obstacle_toml(kind: u8, x: f64, y: f64, size: f64, tilt: f64) -> String {
    match kind {
        0 => format!("{{ kind = \"circle\", center = [{x}, {y}], radius = {size} }}"),
        1 => {
            let (a, b) = (1.0 / (size * size), 4.0 / (size * size));
            let c = tilt * (a * b).sqrt();
            format!("{{ kind = \"ellipse\", center = [{x}, {y}], a = [[{a}, {c}], [{c}, {b}]] }}")
        }
        _ => format!(
            "{{ kind = \"polygon\", half_planes = [[1, 0, {}], [-1, 0, {}], [0, 1, {}], [0, -1, {}]] }}",
            x + size,
            -x + size,
            y + size,
            -y + size
        ),
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 24,
        // A fixed seed (issue 25): the same runs on every run.
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_3e7c),
        ..ProptestConfig::default()
    })]

    /// Random scenes (circles, ellipses, boxes placed between start and goal, random
    /// footprint, controller and start) give the reference's summary too.
    #[test]
    fn skipping_distances_gives_the_every_step_summary_on_random_scenes(
        obstacles in proptest::collection::vec(
            (0u8..3, -6.0f64..6.0, -4.0f64..10.0, 0.3f64..2.5, -0.6f64..0.6), 1..5),
        start in (-9.0f64..-6.0, -6.0f64..-3.0, -3.0f64..3.0),
        footprint in 0.0f64..0.4,
        controller in 0usize..6,
    ) {
        let list: Vec<String> = obstacles
            .iter()
            .map(|&(k, x, y, s, t)| obstacle_toml(k, x, y, s, t))
            .collect();
        let (kind, output) = [
            ("asg-ism", "full-state"),
            ("asg-ism", "look-ahead"),
            ("apf", "full-state"),
            ("cbf", "full-state"),
            ("smc", "full-state"),
            ("dwa", "full-state"),
        ][controller];
        let sets = [
            ("obstacles".to_string(), format!("[{}]", list.join(", "))),
            ("start.x".to_string(), start.0.to_string()),
            ("start.y".to_string(), start.1.to_string()),
            ("start.heading".to_string(), start.2.to_string()),
            ("simulation.footprint_radius".to_string(), footprint.to_string()),
            ("simulation.duration".to_string(), "15".to_string()),
            ("controller.kind".to_string(), kind.to_string()),
            ("controller.output".to_string(), output.to_string()),
        ];
        let sc = scenario::from_str(scenario::PAPER_TOML, "random", &sets).unwrap();
        let what = format!("{kind}/{output} {sets:?}");
        let (default, cold, every) = summaries(&sc);
        assert_bit_equal(&what, &cold, &every);
        assert_close(&what, &default, &every);
    }
}
