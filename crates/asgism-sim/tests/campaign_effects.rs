//! Sampled unmodelled effects in campaign files (issue 16): the actuator lag
//! `plant.actuator.time_constant`, the encoder resolution `sensors.encoder.counts`, the
//! Bouc–Wen hysteresis `[plant.hysteresis]` and the dry friction `[plant.friction]`.
//!
//! Premises tested one by one: a campaign without the new fields draws exactly what it
//! drew before they existed (golden values from the binary before this change); each
//! new field has its own random stream, so adding it leaves every other column as it
//! was; the draws stay in their ranges with the stated rounding; the drawn values reach
//! the plant and the sensor of the run (and its effective scenario file); bad input is
//! a one-line error naming the file, the field and the value.

use asgism_core::EstimatorKind;
use asgism_sim::encoder::PoseSource;
use asgism_sim::scenario::{self, PAPER_TOML};
use asgism_sim::sweep::table::{self, RowCheck};
use asgism_sim::sweep::{BaseSource, Campaign, Sample};

fn campaign_on(base: &str, text: &str) -> Result<Campaign, String> {
    Campaign::from_text(text, "test.toml", "test", BaseSource::Text(base, "paper"))
        .map_err(|e| e.to_string())
}

fn campaign(text: &str) -> Campaign {
    campaign_on(PAPER_TOML, text).unwrap_or_else(|e| panic!("{e}"))
}

fn value(s: &Sample, name: &str) -> f64 {
    s.values
        .iter()
        .find(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("no column {name} in {:?}", s.values))
        .1
}

/// The sampled sections of `campaigns/paper-robustness.toml` as of this change (copied,
/// so that a later edit of that file does not move the golden values below).
const ROBUSTNESS: &str = r#"
set = ["simulation.footprint_radius=0.2"]
samples = 4
seed = 20240531
[plant]
m_c = { rel = 0.3 }
m_w = { rel = 0.3 }
i_c = { rel = 0.3 }
i_w = { rel = 0.3 }
i_m = { rel = 0.3 }
[disturbance]
scale = { uniform = [0.5, 2.0] }
[disturbance.piecewise]
amplitude = { uniform = [0.0, 2.0] }
period = { choice = [0.25, 0.5, 1.0] }
[disturbance.sinusoidal]
amplitude = { uniform = [0.0, 1.0] }
frequency = { uniform = [0.1, 2.0] }
phase = { uniform = [0.0, 6.283185307179586] }
[noise]
position = { uniform = [0.0, 0.005] }
heading = { uniform = [0.0, 0.005] }
wheel_rate = { uniform = [0.0, 0.05] }
[simulation]
control_period = { choice = [0.001, 0.002, 0.005] }
torque_limit = { choice = [0.0, 40.0, 25.0] }
[start]
x = { abs = 0.5 }
y = { abs = 0.5 }
heading = { abs = 0.3 }
[obstacles]
count = { choice = [0, 1, 2, 3] }
radius = { uniform = [0.3, 1.0] }
"#;

/// The new sections, inserted before `[disturbance]`.
const EFFECTS: &str = "[plant.actuator]\ntime_constant = { uniform = [0.0, 0.01] }\n\
                       [sensors.encoder]\ncounts = { uniform = [500, 4096] }\n";

fn with_effects(text: &str) -> String {
    text.replacen("[disturbance]\n", &format!("{EFFECTS}[disturbance]\n"), 1)
}

/// Sample 0 of `ROBUSTNESS`, from `samples.csv` of `asgism sweep` built from the commit
/// before this change (edb8175).
const GOLDEN_0: [(&str, &str); 21] = [
    ("plant.m_c", "16.86408183859382"),
    ("plant.m_w", "1.3662716454478607"),
    ("plant.i_c", "0.0963829781284852"),
    ("plant.i_w", "0.04970874771349158"),
    ("plant.i_m", "0.020770384442513556"),
    ("disturbance.scale", "1.1890336549545806"),
    ("disturbance.piecewise.amplitude", "1.932096937453937"),
    ("disturbance.piecewise.period", "0.5"),
    ("disturbance.sinusoidal.amplitude", "0.3965338529160932"),
    ("disturbance.sinusoidal.frequency", "0.21144189611015796"),
    ("disturbance.sinusoidal.phase_r", "0.6608604613585412"),
    ("disturbance.sinusoidal.phase_l", "2.531517548345524"),
    ("noise.position", "0.0027186988538681666"),
    ("noise.heading", "0.001513322365089137"),
    ("noise.wheel_rate", "0.028655387871876332"),
    ("simulation.control_period", "0.001"),
    ("simulation.torque_limit", "0"),
    ("start.x", "-8.188654054539445"),
    ("start.y", "-5.300361135266895"),
    ("start.heading", "0.14086653841770647"),
    ("obstacles.count", "2"),
];

/// Sample 3 of `ROBUSTNESS`, as [`GOLDEN_0`].
const GOLDEN_3: [(&str, &str); 21] = [
    ("plant.m_c", "11.48663620946342"),
    ("plant.m_w", "1.0832863892451026"),
    ("plant.i_c", "0.13497346584166253"),
    ("plant.i_w", "0.045080849695461056"),
    ("plant.i_m", "0.021496115764607995"),
    ("disturbance.scale", "1.7460769381630168"),
    ("disturbance.piecewise.amplitude", "1.4844090396983862"),
    ("disturbance.piecewise.period", "0.25"),
    ("disturbance.sinusoidal.amplitude", "0.48739201847219993"),
    ("disturbance.sinusoidal.frequency", "1.4936360735029015"),
    ("disturbance.sinusoidal.phase_r", "0.03957155889686361"),
    ("disturbance.sinusoidal.phase_l", "2.5608571940716156"),
    ("noise.position", "0.00348261322845278"),
    ("noise.heading", "0.004374604604852817"),
    ("noise.wheel_rate", "0.042050053030239655"),
    ("simulation.control_period", "0.005"),
    ("simulation.torque_limit", "40"),
    ("start.x", "-7.653474830046628"),
    ("start.y", "-5.07702955450836"),
    ("start.heading", "-0.1994809870025916"),
    ("obstacles.count", "1"),
];

fn assert_golden(s: &Sample, golden: &[(&str, &str)]) {
    for (name, v) in golden {
        let want: f64 = v.parse().unwrap();
        assert_eq!(value(s, name).to_bits(), want.to_bits(), "{name}");
    }
}

/// Without the new fields: exactly the columns and values drawn before they existed.
#[test]
fn a_campaign_without_the_new_fields_draws_as_before() {
    let c = campaign(ROBUSTNESS);
    let cols = c.value_columns();
    assert_eq!(
        cols,
        GOLDEN_0
            .iter()
            .map(|(n, _)| n.to_string())
            .collect::<Vec<_>>()
    );
    let s0 = c.sample(0);
    assert_golden(&s0, &GOLDEN_0);
    assert_golden(&c.sample(3), &GOLDEN_3);
    assert_eq!(s0.actuator_lag, None);
    assert_eq!(s0.encoder_counts, None);
    let sc = c.scenario_for(&s0, 0);
    assert!(sc.effects.is_none());
    assert!(sc.encoder.is_none());
}

/// With them: every old column keeps its value (own streams), the new columns follow.
#[test]
fn the_new_fields_leave_every_other_draw_unchanged() {
    let c = campaign(&with_effects(ROBUSTNESS));
    let cols = c.value_columns();
    for name in ["plant.actuator.time_constant", "sensors.encoder.counts"] {
        assert!(cols.iter().any(|n| n == name), "{cols:?}");
    }
    assert_eq!(cols.len(), GOLDEN_0.len() + 2);
    assert_golden(&c.sample(0), &GOLDEN_0);
    assert_golden(&c.sample(3), &GOLDEN_3);
    // Either new field alone draws the same value as with the other.
    let lag_only = campaign(
        "samples = 4\nseed = 20240531\n[plant.actuator]\ntime_constant = { uniform = [0.0, 0.01] }\n",
    );
    for i in 0..4 {
        assert_eq!(
            value(&lag_only.sample(i), "plant.actuator.time_constant"),
            value(&c.sample(i), "plant.actuator.time_constant")
        );
    }
}

#[test]
fn draws_stay_in_range_with_the_stated_rounding() {
    let c = campaign(
        "samples = 400\n[plant.actuator]\ntime_constant = { uniform = [0.0, 0.01] }\n\
         [sensors.encoder]\ncounts = { uniform = [500, 4096] }\n",
    );
    let dt = c.base.sim.dt;
    let (mut zeros, mut lags) = (0, 0);
    for i in 0..c.samples {
        let s = c.sample(i);
        let t = value(&s, "plant.actuator.time_constant");
        assert_eq!(s.actuator_lag, Some(t));
        assert!((0.0..0.01).contains(&t), "{t}");
        // Below the RK4 limit dt/2.5 a draw is no lag.
        assert!(t == 0.0 || t >= dt / 2.5, "{t}");
        if t == 0.0 {
            zeros += 1;
        } else {
            lags += 1;
        }
        let n = value(&s, "sensors.encoder.counts");
        assert_eq!(n.fract(), 0.0);
        assert!((500.0..=4096.0).contains(&n), "{n}");
        assert_eq!(s.encoder_counts, Some(n as u32));
    }
    // P(T_a < dt/2.5 = 0.4 ms) = 4 %: some zeros, mostly lags.
    assert!(zeros > 0 && lags > 300, "{zeros} {lags}");
}

/// The drawn values reach the run's plant and sensor, and its effective scenario file.
#[test]
fn drawn_values_reach_the_plant_and_the_sensor() {
    let c = campaign(
        "samples = 3\n[plant.actuator]\ntime_constant = { choice = [0.002, 0.008] }\n\
         [sensors.encoder]\ncounts = { choice = [512, 2048] }\n",
    );
    for i in 0..3 {
        let s = c.sample(i);
        let sc = c.scenario_for(&s, 0);
        let a = sc.effects.actuator.expect("a lag");
        assert_eq!(Some(a.time_constant), s.actuator_lag);
        assert_eq!(a.rate_limit, None);
        let e = sc.encoder.expect("an encoder");
        assert_eq!(Some(e.counts), s.encoder_counts);
        assert_eq!(e.pose, PoseSource::DeadReckoning);
        let fa = sc
            .file
            .plant
            .actuator
            .expect("[plant.actuator] in the file");
        assert_eq!(fa.time_constant, a.time_constant);
        let fe = sc.file.sensors.encoder.as_ref().expect("[sensors.encoder]");
        assert_eq!(fe.counts, e.counts as i64);
    }
    // A base with its own actuator and encoder keeps its rate limit and pose source.
    let base = format!(
        "{PAPER_TOML}\n[plant.actuator]\ntime_constant = 0.005\nrate_limit = 300.0\n\
         [sensors.encoder]\ncounts = 1024\npose = \"exact\"\n"
    );
    let c = campaign_on(
        &base,
        "samples = 2\n[plant.actuator]\ntime_constant = { rel = 0.5 }\n\
         [sensors.encoder]\ncounts = { abs = 100 }\n",
    )
    .unwrap();
    let s = c.sample(1);
    let sc = c.scenario_for(&s, 0);
    let a = sc.effects.actuator.unwrap();
    assert!((0.0025..=0.0075).contains(&a.time_constant));
    assert_eq!(a.rate_limit, Some(300.0));
    let e = sc.encoder.unwrap();
    assert!((924..=1124).contains(&e.counts));
    assert_eq!(e.pose, PoseSource::Exact);
}

/// Sampled encoders on a base scenario without them get the estimator a scenario with
/// `[sensors.encoder]` and no `[sensors.estimator]` gets (the recommended observer), so
/// the sample's effective scenario file, validated again, names the chain the sample
/// ran; a base scenario's own estimator is kept. (Before, such a sample ran the bare
/// backward difference while its file said the observer.)
#[test]
fn sampled_encoders_get_the_scenario_estimator() {
    let c = campaign("samples = 2\n[sensors.encoder]\ncounts = { choice = [512, 2048] }\n");
    for i in 0..2 {
        let sc = c.scenario_for(&c.sample(i), 0);
        assert_eq!(sc.estimator, Some(EstimatorKind::RECOMMENDED));
        let again = scenario::validate(sc.file.clone(), "again.toml").unwrap();
        assert_eq!(again.estimator, sc.estimator);
        assert_eq!(again.encoder, sc.encoder);
    }
    let base = format!(
        "{PAPER_TOML}\n[sensors.encoder]\ncounts = 1024\n\
         [sensors.estimator]\nkind = \"levant\"\nlipschitz = 80.0\n"
    );
    let c = campaign_on(
        &base,
        "samples = 1\n[sensors.encoder]\ncounts = { abs = 100 }\n",
    )
    .unwrap();
    let sc = c.scenario_for(&c.sample(0), 0);
    assert_eq!(
        sc.estimator,
        Some(EstimatorKind::Levant { lipschitz: 80.0 })
    );
}

/// A lag of `{ value = 0 }` runs exactly like the campaign without the field; a real
/// lag changes the run.
#[test]
fn zero_lag_is_no_lag_and_a_lag_changes_the_run() {
    let head =
        "set = [\"simulation.duration=2\"]\ncontrollers = [\"asg-ism/look-ahead\"]\nsamples = 1\n";
    let none = campaign(head);
    let zero = campaign(&format!(
        "{head}[plant.actuator]\ntime_constant = {{ value = 0.0 }}\n"
    ));
    let lag = campaign(&format!(
        "{head}[plant.actuator]\ntime_constant = {{ value = 0.01 }}\n"
    ));
    let run = |c: &Campaign| c.run_sample(&c.sample(0), 0, false).summary;
    let (a, b, l) = (run(&none), run(&zero), run(&lag));
    assert_eq!(format!("{a:?}"), format!("{b:?}"));
    assert_ne!(a.final_distance, l.final_distance);
}

/// Bad input: one line naming the file, the field and the value.
#[test]
fn bad_input_names_file_field_and_value() {
    let cases = [
        (
            "[plant.actuator]\ntime_constant = { uniform = [-0.001, 0.01] }\n",
            "plant.actuator.time_constant",
            "-0.001",
        ),
        (
            "[plant.actuator]\ntime_constant = { value = -1.0 }\n",
            "plant.actuator.time_constant",
            "-1",
        ),
        (
            "[plant.actuator]\ntime_constant = { uniform = [0.01, 0.0] }\n",
            "plant.actuator.time_constant.uniform",
            "[0.01, 0]",
        ),
        (
            "[sensors.encoder]\ncounts = { uniform = [0, 4096] }\n",
            "sensors.encoder.counts",
            "1..=1000000000",
        ),
        (
            "[sensors.encoder]\ncounts = { choice = [512, 0.4] }\n",
            "sensors.encoder.counts",
            "0.4",
        ),
        (
            "[sensors.encoder]\ncounts = { uniform = [4096, 500] }\n",
            "sensors.encoder.counts.uniform",
            "[4096, 500]",
        ),
        (
            "[sensors.encoder]\ncounts = { value = 2e9 }\n",
            "sensors.encoder.counts",
            "2000000000",
        ),
        // No base encoder: a spread around a base value has nothing to spread around.
        (
            "[sensors.encoder]\ncounts = { rel = 0.1 }\n",
            "sensors.encoder.counts",
            "rel",
        ),
        ("[sensors.encoder]\ncount = { value = 512 }\n", "count", ""),
    ];
    for (text, field, value) in cases {
        let e = match campaign_on(PAPER_TOML, text) {
            Ok(_) => panic!("accepted: {text}"),
            Err(e) => e,
        };
        assert!(!e.contains('\n'), "{e}");
        assert!(e.contains("test.toml"), "{e}");
        assert!(e.contains(field), "{field}: {e}");
        assert!(e.contains(value), "{value}: {e}");
    }
}

/// The hysteresis and friction sections of `campaigns/paper-robustness.toml`.
const DRY: &str = "[plant.hysteresis]\nk = { uniform = [2.0, 6.0] }\n\
                   beta = { uniform = [10.0, 20.0] }\ngamma = { uniform = [0.0, 10.0] }\n\
                   [plant.friction]\ncoulomb = { uniform = [0.0, 0.3] }\n\
                   breakaway = { uniform = [0.3, 0.45] }\n\
                   stribeck_speed = { uniform = [0.1, 1.0] }\n\
                   viscous = { uniform = [0.0, 0.02] }\n";

fn with_dry(text: &str) -> String {
    text.replacen("[disturbance]\n", &format!("{DRY}[disturbance]\n"), 1)
}

const DRY_COLUMNS: [&str; 7] = [
    "plant.hysteresis.k",
    "plant.hysteresis.beta",
    "plant.hysteresis.gamma",
    "plant.friction.coulomb",
    "plant.friction.breakaway",
    "plant.friction.stribeck_speed",
    "plant.friction.viscous",
];

/// Without `[plant.hysteresis]` / `[plant.friction]` a sample has neither; with them
/// every old column keeps its value (own streams) and the new ones follow the plant's.
#[test]
fn hysteresis_and_friction_leave_every_other_draw_unchanged() {
    let old = campaign(&with_effects(ROBUSTNESS));
    let s = old.sample(0);
    assert_eq!((s.hysteresis, s.friction), (None, None));
    let sc = old.scenario_for(&s, 0);
    assert_eq!((sc.effects.hysteresis, sc.effects.friction), (None, None));
    assert!(sc.file.plant.hysteresis.is_none() && sc.file.plant.friction.is_none());

    let c = campaign(&with_dry(&with_effects(ROBUSTNESS)));
    let cols = c.value_columns();
    assert_eq!(cols.len(), old.value_columns().len() + DRY_COLUMNS.len());
    // Order: with the other effects, before the actuator lag, in their key order.
    let at = cols
        .iter()
        .position(|n| n == "plant.actuator.time_constant")
        .unwrap();
    assert_eq!(&cols[at - 7..at], &DRY_COLUMNS.map(String::from)[..]);
    for i in [0, 3] {
        let (a, b) = (old.sample(i), c.sample(i));
        for (name, v) in &a.values {
            assert_eq!(value(&b, name).to_bits(), v.to_bits(), "{name}");
        }
        assert_eq!(a.actuator_lag, b.actuator_lag);
        assert_eq!(a.encoder_counts, b.encoder_counts);
    }
    assert_golden(&c.sample(0), &GOLDEN_0);
    // The table alone draws the same values as with everything else.
    let alone = campaign(&format!("samples = 4\nseed = 20240531\n{DRY}"));
    for i in 0..4 {
        for name in DRY_COLUMNS {
            assert_eq!(
                value(&alone.sample(i), name).to_bits(),
                value(&c.sample(i), name).to_bits(),
                "{name}"
            );
        }
    }
}

/// The draws stay in their ranges and in the valid region, and reach the run's plant
/// and its effective scenario file (which parses back to the same effects).
#[test]
fn hysteresis_and_friction_draws_reach_the_plant_and_the_file() {
    let c = campaign(&format!("samples = 200\n{DRY}"));
    let (mut k_lo, mut k_hi) = (f64::INFINITY, 0.0f64);
    for i in 0..c.samples {
        let s = c.sample(i);
        let h = s.hysteresis.expect("hysteresis");
        let f = s.friction.expect("friction");
        assert_eq!(h.k, value(&s, "plant.hysteresis.k"));
        assert_eq!(h.beta, value(&s, "plant.hysteresis.beta"));
        assert_eq!(h.gamma, value(&s, "plant.hysteresis.gamma"));
        assert_eq!(f.coulomb, value(&s, "plant.friction.coulomb"));
        assert_eq!(f.breakaway, value(&s, "plant.friction.breakaway"));
        assert_eq!(f.stribeck_speed, value(&s, "plant.friction.stribeck_speed"));
        assert_eq!(f.viscous, value(&s, "plant.friction.viscous"));
        // Unsampled keys: the scenario table's defaults (the base has no table).
        assert_eq!((h.alpha, h.a, h.n), (0.0, 1.0, 1.0));
        assert_eq!(f.width, 0.01);
        assert!((2.0..6.0).contains(&h.k), "{}", h.k);
        assert!(h.beta + h.gamma > 0.0 && h.gamma <= h.beta, "{h:?}");
        assert!(
            (0.0..0.3).contains(&f.coulomb) && f.breakaway >= f.coulomb,
            "{f:?}"
        );
        (k_lo, k_hi) = (k_lo.min(h.k), k_hi.max(h.k));
        if i < 3 {
            let sc = c.scenario_for(&s, 0);
            assert_eq!(sc.effects.hysteresis, Some(h));
            assert_eq!(sc.effects.friction, Some(f));
            let text = toml::to_string(&sc.file).unwrap();
            let again = scenario::from_str(&text, "again.toml", &[]).unwrap();
            assert_eq!(again.effects, sc.effects);
        }
    }
    // The draws spread over the range.
    assert!(k_lo < 2.2 && k_hi > 5.8, "{k_lo} {k_hi}");
    // A base with its own tables: unsampled keys keep its values, rel is around them.
    let base = format!(
        "{PAPER_TOML}\n[plant.hysteresis]\nk = 3.0\nalpha = 0.01\nbeta = 12.0\ngamma = 2.0\n\
         [plant.friction]\ncoulomb = 0.1\nbreakaway = 0.2\nwidth = 0.02\n"
    );
    let c = campaign_on(
        &base,
        "samples = 2\n[plant.hysteresis]\nk = { rel = 0.5 }\n[plant.friction]\n\
         coulomb = { abs = 0.05 }\n",
    )
    .unwrap();
    let s = c.sample(1);
    let h = s.hysteresis.unwrap();
    assert!((1.5..=4.5).contains(&h.k), "{}", h.k);
    assert_eq!((h.alpha, h.beta, h.gamma), (0.01, 12.0, 2.0));
    let f = s.friction.unwrap();
    assert!((0.05..=0.15).contains(&f.coulomb), "{}", f.coulomb);
    assert_eq!((f.breakaway, f.width), (0.2, 0.02));
}

/// Hysteresis and friction change a run (the plant holds them).
#[test]
fn hysteresis_and_friction_change_the_run() {
    let head =
        "set = [\"simulation.duration=2\"]\ncontrollers = [\"asg-ism/look-ahead\"]\nsamples = 1\n";
    let run = |text: &str| {
        let c = campaign(text);
        c.run_sample(&c.sample(0), 0, false).summary
    };
    let none = run(head);
    let h = run(&format!(
        "{head}[plant.hysteresis]\nk = {{ value = 6.0 }}\n"
    ));
    let f = run(&format!(
        "{head}[plant.friction]\ncoulomb = {{ value = 0.3 }}\n"
    ));
    assert_ne!(none.final_distance, h.final_distance);
    assert_ne!(none.final_distance, f.final_distance);
    assert_ne!(h.final_distance, f.final_distance);
}

/// `--resume` re-derives the new columns: a row with a changed hysteresis or friction
/// value is refused, naming the column.
#[test]
fn resume_checks_the_new_columns() {
    let c = campaign(&format!(
        "set = [\"simulation.duration=0.05\"]\ncontrollers = [\"asg-ism/look-ahead\"]\n\
         samples = 2\n{DRY}"
    ));
    let s = c.sample(1);
    let run = c.run_sample(&s, 0, false);
    let line = table::row(&c, &s, 0, &run.summary);
    let line = line.trim_end();
    RowCheck::new(&c).check(line).expect("a written row passes");
    let header = table::header(&c);
    for name in ["plant.hysteresis.gamma", "plant.friction.viscous"] {
        let col = header.iter().position(|h| h == name).unwrap();
        let mut cells: Vec<String> = line.split(',').map(String::from).collect();
        cells[col] = format!("{}1", cells[col]);
        let e = RowCheck::new(&c).check(&cells.join(",")).unwrap_err();
        assert!(e.contains(name), "{e}");
    }
}

/// Bad input for every new sampled field: one line naming the file, the field, the
/// value and the valid range.
#[test]
fn bad_hysteresis_and_friction_name_file_field_value_and_range() {
    let cases = [
        (
            "[plant.friction]\nwidth = { uniform = [-0.01, 0.02] }\n",
            "plant.friction.width",
            "-0.01",
            "> 0",
        ),
        (
            "[plant.friction]\nwidth = { value = 0.0001 }\n",
            "plant.friction.width",
            "0.0001",
            "width ≥ 1.",
        ),
        (
            "[plant.friction]\nstribeck_speed = { choice = [0.5, 0.0] }\n",
            "plant.friction.stribeck_speed",
            "0.5, 0.0",
            "> 0",
        ),
        (
            "[plant.friction]\ncoulomb = { uniform = [-0.1, 0.2] }\n",
            "plant.friction.coulomb",
            "-0.1",
            "≥ 0",
        ),
        (
            "[plant.friction]\ncoulomb = { uniform = [0.1, 0.4] }\n",
            "plant.friction.coulomb",
            "uniform = [0.1, 0.4]",
            "breakaway = 0.3 with coulomb = 0.4",
        ),
        (
            "[plant.friction]\ncoulomb = { uniform = [0.1, 0.4] }\nbreakaway = { uniform = [0.35, 0.5] }\n",
            "plant.friction.breakaway",
            "uniform = [0.35, 0.5]",
            "breakaway ≥ coulomb",
        ),
        (
            "[plant.friction]\nviscous = { value = -0.01 }\n",
            "plant.friction.viscous",
            "-0.01",
            "≥ 0",
        ),
        (
            "[plant.hysteresis]\nbeta = { uniform = [-10, 15] }\n",
            "plant.hysteresis.beta",
            "uniform = [-10, 15]",
            "β + γ > 0",
        ),
        (
            "[plant.hysteresis]\ngamma = { uniform = [0, 20] }\n",
            "plant.hysteresis.gamma",
            "uniform = [0, 20]",
            "γ ≤ β",
        ),
        (
            "[plant.hysteresis]\nbeta = { uniform = [2, 15] }\n",
            "plant.hysteresis.beta",
            "uniform = [2, 15]",
            "γ ≤ β",
        ),
        (
            "[plant.hysteresis]\nalpha = { uniform = [0, 1] }\n",
            "plant.hysteresis.alpha",
            "uniform = [0, 1]",
            "[0, 1)",
        ),
        (
            "[plant.hysteresis]\nn = { choice = [1, 0.5] }\n",
            "plant.hysteresis.n",
            "0.5",
            "≥ 1",
        ),
        (
            "[plant.hysteresis]\nk = { value = 0 }\n",
            "plant.hysteresis.k",
            "0",
            "> 0",
        ),
        (
            "[plant.hysteresis]\na = { rel = 1.5 }\n",
            "plant.hysteresis.a",
            "rel = 1.5",
            "> 0",
        ),
        (
            "[plant.hysteresis]\nkk = { value = 1 }\n",
            "kk",
            "",
            "",
        ),
        (
            "[sensors.encoder]\ncounts = { value = 0 }\n",
            "sensors.encoder.counts",
            "0",
            "1..=1000000000",
        ),
    ];
    for (text, field, value, range) in cases {
        let e = match campaign_on(PAPER_TOML, text) {
            Ok(_) => panic!("accepted: {text}"),
            Err(e) => e,
        };
        assert!(!e.contains('\n'), "{e}");
        assert!(e.contains("test.toml"), "{e}");
        assert!(e.contains(field), "{field}: {e}");
        assert!(e.contains(value), "{value}: {e}");
        assert!(e.contains(range), "{range}: {e}");
    }
    // The stability check uses the softest plant the campaign can draw: a width
    // stable on the nominal plant is refused when the masses and inertias can halve.
    let width = "[plant.friction]\nwidth = { value = 0.0016 }\n";
    campaign_on(PAPER_TOML, width).unwrap();
    let soft = format!("[plant]\ni_w = {{ rel = 0.5 }}\nm_c = {{ rel = 0.5 }}\nm_w = {{ rel = 0.5 }}\ni_c = {{ rel = 0.5 }}\ni_m = {{ rel = 0.5 }}\n{width}");
    let e = campaign_on(PAPER_TOML, &soft).unwrap_err();
    assert!(
        e.contains("plant.friction.width") && e.contains("least λ_min(D)"),
        "{e}"
    );
    // The same width in the base scenario, the campaign sampling only the plant.
    let base = format!("{PAPER_TOML}\n[plant.friction]\nwidth = 0.0016\n");
    let plant_only = soft.replace(width, "");
    campaign_on(&base, "[plant]\nm_c = { rel = 0.1 }\n").unwrap();
    let e = campaign_on(&base, &plant_only).unwrap_err();
    assert!(!e.contains('\n'), "{e}");
    assert!(
        e.contains("test.toml") && e.contains("plant.friction.width = 0.0016"),
        "{e}"
    );
    assert!(e.contains("base scenario's [plant.friction]"), "{e}");
}
