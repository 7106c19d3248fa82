//! Campaign sampling: a sample is a function of (campaign seed, index) alone, its draws
//! stay inside their distributions, the controller keeps the nominal model while the
//! plant changes, and a campaign that samples nothing runs exactly `asgism run`.

use asgism_sim::scenario::{self, PAPER_TOML};
use asgism_sim::simulation::{PerfectSensor, Sensor};
use asgism_sim::sweep::{table, BaseSource, Campaign, NoisySensor};
use asgism_sim::{run, RunOptions};

fn campaign(text: &str) -> Campaign {
    Campaign::from_text(
        text,
        "test.toml",
        "test",
        BaseSource::Text(PAPER_TOML, "paper"),
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

const FULL: &str = r#"
controllers = ["asg-ism/look-ahead", "asg-ism/full-state"]
samples = 50
seed = 3
[plant]
m_c = { rel = 0.3 }
i_c = { abs = 0.02 }
r = { choice = [0.09, 0.1] }
[disturbance]
scale = { uniform = [0.5, 2.0] }
[disturbance.piecewise]
amplitude = { uniform = [0.0, 1.0] }
[noise]
wheel_rate = { value = 0.01 }
[simulation]
control_period = { uniform = [0.001, 0.01] }
torque_limit = { choice = [0.0, 20.0] }
[start]
heading = { abs = 0.3 }
[obstacles]
count = { uniform = [0, 6] }
radius = { uniform = [0.5, 1.5] }
keep_clear = 1.5
"#;

fn value(s: &asgism_sim::sweep::Sample, name: &str) -> f64 {
    s.values
        .iter()
        .find(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("{name}"))
        .1
}

#[test]
fn a_sample_depends_on_the_campaign_seed_and_its_index_only() {
    let c = campaign(FULL);
    let forward: Vec<_> = (0..20).map(|i| c.sample(i)).collect();
    let backward: Vec<_> = (0..20).rev().map(|i| c.sample(i)).collect();
    for (i, s) in forward.iter().enumerate() {
        assert_eq!(*s, backward[19 - i]);
        assert_eq!(s.index, i as u64);
    }
    assert_ne!(forward[0].values, forward[1].values);
    let other = campaign(&FULL.replace("seed = 3", "seed = 4"));
    assert_ne!(other.sample(0).values, forward[0].values);
    // The sample count does not change a sample either.
    let more = campaign(&FULL.replace("samples = 50", "samples = 5000"));
    assert_eq!(more.sample(7), forward[7]);
}

/// Each field draws from its own stream: sampling another field leaves it unchanged.
#[test]
fn draws_do_not_shift_when_other_fields_are_sampled() {
    let a = campaign("[plant]\nm_c = { rel = 0.3 }\n");
    let b = campaign(
        "[plant]\nm_w = { rel = 0.1 }\nm_c = { rel = 0.3 }\n[noise]\nheading = { value = 0.01 }\n",
    );
    for i in 0..10 {
        assert_eq!(
            value(&a.sample(i), "plant.m_c"),
            value(&b.sample(i), "plant.m_c")
        );
    }
}

#[test]
fn draws_stay_inside_their_distributions() {
    let c = campaign(FULL);
    let base = scenario::paper();
    let dt = base.sim.dt;
    let mut counts = [0usize; 7];
    for i in 0..c.samples {
        let s = c.sample(i);
        let m_c = value(&s, "plant.m_c");
        assert!((16.0 * 0.7..=16.0 * 1.3).contains(&m_c));
        assert_eq!(s.plant.m_c, m_c);
        let i_c = value(&s, "plant.i_c");
        assert!((0.1307 - 0.02..=0.1307 + 0.02).contains(&i_c));
        assert!([0.09, 0.1].contains(&value(&s, "plant.r")));
        let cp = value(&s, "simulation.control_period");
        let steps = (cp / dt).round();
        assert!(
            (cp / dt - steps).abs() < 1e-9 && (1.0..=10.0).contains(&steps),
            "{cp}"
        );
        assert!([0.0, 20.0].contains(&value(&s, "simulation.torque_limit")));
        let h = value(&s, "start.heading");
        assert!(h.abs() <= 0.3 && h == s.start.1);
        let n = value(&s, "obstacles.count") as usize;
        assert_eq!(n, s.circles.len());
        counts[n] += 1;
        for p in &s.circles {
            let asgism_core::Obstacle::Circle {
                center,
                radius,
                chi,
            } = p.obstacle
            else {
                panic!("not a circle")
            };
            assert!((0.5..=1.5).contains(&radius));
            let r = radius * (1.0 - chi).sqrt();
            assert!((center - s.start.0).norm() - r >= 1.5);
            assert!((center - base.scene.goal).norm() - r >= 1.5);
        }
        assert!(s.uncertainty <= c.uncertainty_bound + 1e-15);
        assert!(s.uncertainty >= (m_c / 16.0 - 1.0).abs());
    }
    assert!(counts.iter().filter(|n| **n > 0).count() >= 5, "{counts:?}");
    assert!(
        (c.uncertainty_bound - 0.3).abs() < 1e-12,
        "{}",
        c.uncertainty_bound
    );
}

#[test]
fn the_controller_keeps_the_nominal_model_while_the_plant_changes() {
    let c = campaign(FULL);
    let s = c.sample(5);
    for k in 0..2 {
        let sc = c.scenario_for(&s, k);
        assert_eq!(sc.nominal, scenario::paper().nominal);
        assert_eq!(sc.plant, s.plant);
        assert_ne!(sc.plant, sc.nominal);
        assert_eq!(sc.scene.penalties.len(), 3 + s.circles.len());
        assert_eq!(sc.file.obstacles.len(), 3 + s.circles.len());
        assert_eq!(sc.scene.start_heading, s.start.1);
    }
    assert_eq!(
        c.scenario_for(&s, 0).controller.label(),
        "asg-ism/look-ahead"
    );
    assert_eq!(
        c.scenario_for(&s, 1).controller.label(),
        "asg-ism/full-state"
    );
}

/// With no distribution at all, the campaign's run is `asgism run` of its base
/// scenario, metric for metric.
#[test]
fn a_campaign_that_samples_nothing_runs_the_base_scenario() {
    let c = campaign("controllers = [\"base\"]\nset = [\"simulation.duration=5\"]\n");
    let s = c.sample(0);
    assert!(s.values.is_empty());
    let mine = c.run_sample(&s, 0, false).summary;
    let sc = scenario::from_str(
        PAPER_TOML,
        "paper",
        &[("simulation.duration".into(), "5".into())],
    )
    .unwrap();
    let theirs = run(
        &sc,
        RunOptions {
            record: false,
            ..RunOptions::default()
        },
    )
    .summary;
    assert_eq!(mine, theirs);
}

#[test]
fn a_run_is_repeatable_and_recording_does_not_change_it() {
    let c = campaign(&FULL.replace(
        "samples = 50",
        "samples = 50\nset = [\"simulation.duration=2\"]",
    ));
    let s = c.sample(9);
    let a = c.run_sample(&s, 0, false);
    let b = c.run_sample(&s, 0, true);
    assert_eq!(a.summary, b.summary);
    assert!(b.recording.is_some_and(|r| !r.samples.is_empty()));
    assert_eq!(
        table::row(&c, &s, 0, &a.summary),
        table::row(&c, &s, 0, &b.summary)
    );
}

#[test]
fn noise_is_seeded_and_zero_noise_is_exact() {
    let st = asgism_core::State::at_rest(1.0, 2.0, 0.3);
    let mut a = NoisySensor::new(5, [0.01, 0.02, 0.0, 0.1]);
    let mut b = NoisySensor::new(5, [0.01, 0.02, 0.0, 0.1]);
    let mut c = NoisySensor::new(6, [0.01, 0.02, 0.0, 0.1]);
    let (ma, mb, mc) = (
        a.measure(0.0, &st),
        b.measure(0.0, &st),
        c.measure(0.0, &st),
    );
    assert_eq!(ma, mb);
    assert_ne!(ma, mc);
    assert_eq!(ma.q[3], st.q[3]);
    assert_ne!(ma.q[0], st.q[0]);
    let mut z = NoisySensor::new(5, [0.0; 4]);
    assert_eq!(z.measure(0.0, &st), PerfectSensor.measure(0.0, &st));
    // The standard deviation is the one asked for.
    let mut n = NoisySensor::new(1, [0.5, 0.0, 0.0, 0.0]);
    let k = 20_000;
    let var = (0..k)
        .map(|_| (n.measure(0.0, &st).q[0] - 1.0).powi(2))
        .sum::<f64>()
        / k as f64;
    assert!((var.sqrt() - 0.5).abs() < 0.01, "{}", var.sqrt());
}

/// `[sensors.noise]` samples the scenario's noise keys; `[noise]` is its older
/// spelling (same draws, columns `noise.*`); both at once are refused in one line.
#[test]
fn sensors_noise_is_the_new_name_of_noise() {
    let new = campaign("[sensors.noise]\nwheel_rate = { uniform = [0.0, 0.05] }\n");
    let old = campaign("[noise]\nwheel_rate = { uniform = [0.0, 0.05] }\n");
    for i in 0..5 {
        let (a, b) = (new.sample(i), old.sample(i));
        let v = value(&a, "sensors.noise.wheel_rate");
        assert!((0.0..=0.05).contains(&v));
        assert_eq!(a.noise.unwrap()[3], v);
        assert!(a.values.iter().all(|(n, _)| n != "noise.wheel_rate"));
        assert!((0.0..=0.05).contains(&value(&b, "noise.wheel_rate")));
    }
    let e = Campaign::from_text(
        "[noise]\nheading = { value = 0.01 }\n[sensors.noise]\nheading = { value = 0.01 }\n",
        "test.toml",
        "test",
        BaseSource::Text(PAPER_TOML, "paper"),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("given together with [sensors.noise]") && !e.contains('\n'),
        "{e}"
    );
}
