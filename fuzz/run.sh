#!/usr/bin/env bash
# Runs the scenario fuzzer for SECONDS (default 600), seeded with the shipped scenarios
# and the regression corpus. Needs the nightly toolchain and cargo-fuzz
# (`cargo install cargo-fuzz`). Crashes land in fuzz/artifacts/scenario/: minimise one
# with `cargo +nightly fuzz tmin scenario <file>`, copy it into fuzz/regressions/ and
# the regression test (crates/asgism-sim/tests/fuzz_regressions.rs) keeps it fixed.
set -euo pipefail
cd "$(dirname "$0")"
secs="${1:-600}"
mkdir -p corpus/scenario
for f in ../scenarios/*.toml regressions/*; do cp "$f" "corpus/scenario/$(basename "$(dirname "$f")")-$(basename "$f")"; done
cargo +nightly fuzz run scenario corpus/scenario -- -max_total_time="$secs" -max_len=8192 -rss_limit_mb=4096
