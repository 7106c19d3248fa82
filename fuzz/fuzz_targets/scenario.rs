//! Fuzz target: parse, override, validate and run a short piece of any scenario text.
//! Must never panic: bad input is a `ScenarioError`, a bad run a named status.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    asgism_sim::fuzzing::parse_validate_run(data);
});
