#!/usr/bin/env bash
# Wall time of the paper run as a user runs it: `asgism run --no-figures` (60 s at
# 1 kHz, trajectory.csv with 6,001 rows, summary.json, scenario.toml), for the built-in
# paper scenario (full-state output) and scenarios/paper-lookahead.toml.
#
#   bash bench/time_run.sh [RUNS]        # default 30 runs per case
#
# Uses hyperfine when installed (apt-get install hyperfine), else a loop over
# `date +%s%N` that prints the median and the minimum. Builds the release binary first.
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${1:-30}"
cargo build --release --quiet --bin asgism
bin=target/release/asgism
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

cases=(
    "$bin run --no-figures --out $out/paper"
    "$bin run scenarios/paper-lookahead.toml --no-figures --out $out/lookahead"
)

echo "nproc $(nproc), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), load $(cut -d' ' -f1-3 /proc/loadavg)"
if command -v hyperfine >/dev/null; then
    hyperfine -N --warmup 3 --runs "$runs" --export-json "$out/hf.json" "${cases[@]}"
    if command -v python3 >/dev/null; then
        python3 -c 'import json, sys
for r in json.load(open(sys.argv[1]))["results"]:
    print("median %6.1f ms  min %6.1f ms  user %5.1f ms  %s" % (r["median"] * 1e3, r["min"] * 1e3, r["user"] * 1e3, r["command"]))' "$out/hf.json"
    fi
else
    for c in "${cases[@]}"; do
        $c >/dev/null 2>&1
        times=()
        for _ in $(seq "$runs"); do
            t0=$(date +%s%N)
            $c >/dev/null 2>&1
            t1=$(date +%s%N)
            times+=($(( (t1 - t0) / 1000 )))
        done
        sorted=($(printf '%s\n' "${times[@]}" | sort -n))
        echo "$c"
        echo "  median $(( sorted[runs / 2] / 1000 )).$(( sorted[runs / 2] % 1000 / 100 )) ms, min $(( sorted[0] / 1000 )).$(( sorted[0] % 1000 / 100 )) ms over $runs runs"
    done
fi
