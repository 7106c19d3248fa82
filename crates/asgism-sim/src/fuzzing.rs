//! The body of the fuzz target (`fuzz/fuzz_targets/scenario.rs`), kept here so the
//! regression corpus (`fuzz/regressions/`) runs under `cargo test` without a fuzzer.

use crate::scenario;
use crate::{run, RunOptions};

/// Longest run the fuzz body simulates (integration steps).
pub const MAX_STEPS: usize = 2000;

/// Parses `data` as a scenario (the first line may be `#set KEY=VALUE;KEY=VALUE` to
/// exercise overrides), validates it, checks that the effective file round-trips, and
/// runs at most [`MAX_STEPS`] steps. Panics only on a bug.
pub fn parse_validate_run(data: &[u8]) {
    let Ok(src) = std::str::from_utf8(data) else {
        return;
    };
    let mut sets = Vec::new();
    if let Some(first) = src.lines().next() {
        if let Some(rest) = first.strip_prefix("#set ") {
            for kv in rest.split(';') {
                if let Some(kv) = crate::input::split_key_value(kv) {
                    sets.push(kv);
                }
            }
        }
    }
    let sc = match scenario::from_str(src, "fuzz.toml", &sets) {
        Ok(sc) => sc,
        Err(e) => {
            let msg = e.to_string();
            assert!(
                !msg.chars().any(char::is_control),
                "error message is not one line of printable text: {msg:?}"
            );
            return;
        }
    };
    let _ = sc.warnings();
    // The effective file written next to results must read back to the same file.
    let text = toml::to_string(&sc.file).expect("a validated scenario serialises");
    let again = scenario::from_str(&text, "roundtrip.toml", &[])
        .expect("the effective scenario re-validates");
    assert_eq!(
        toml::to_string(&again.file).expect("serialises"),
        text,
        "scenario.toml does not round-trip"
    );
    let mut short = sc;
    if short.sim.n_steps() > MAX_STEPS {
        short.sim.duration = short.sim.dt * MAX_STEPS as f64;
    }
    let r = run(&short, RunOptions::default());
    let s = &r.summary;
    if !s.status.is_failure() {
        // Never `completed` (or `stopped`) with a non-finite metric.
        let no_obstacle = short.scene.penalties.is_empty() && s.min_clearance == f64::INFINITY;
        for (name, v) in [
            ("final_distance", s.final_distance),
            ("time_in_obstacles", s.time_in_obstacles),
            ("max_abs_torque", s.max_abs_torque),
            ("control_effort", s.control_effort),
            ("chattering", s.chattering),
            ("final_cost", s.final_cost),
            ("max_norm_s", s.max_norm_s),
            ("final_norm_s", s.final_norm_s),
        ] {
            assert!(v.is_finite(), "{} run with {name} = {v}", s.status);
        }
        assert!(
            s.min_clearance.is_finite() || no_obstacle,
            "{} run with min_clearance = {}",
            s.status,
            s.min_clearance
        );
    } else {
        assert!(
            s.failure_time.is_some(),
            "{} without a failure time",
            s.status
        );
    }
}
