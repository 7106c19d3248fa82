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
                !msg.contains('\n'),
                "error message is not one line: {msg:?}"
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
    assert!(!s.status.is_empty());
    if s.status == "completed" {
        assert!(
            s.final_distance.is_finite(),
            "completed run with non-finite distance"
        );
    }
}
