#!/usr/bin/env bash
# Wall time of the 1,000-sample robustness campaign (campaigns/paper-robustness.toml:
# the paper scene, 60 s at 1 kHz per run, five controllers per sample, i.e. 5,000
# closed-loop runs of up to 60,000 steps each) with --jobs 2, figures and summary included.
#
#   bash bench/sweep.sh [JOBS] [SAMPLES]     # defaults: 2 jobs, the campaign's 1,000 samples
#
# Prints the machine (nproc, CPU model, load average before the run), the wall time and
# the CPU time (user + system) of the sweep: on a busy machine the wall time includes
# waiting for the cores, the CPU time does not.
# The output goes to a temporary directory that is removed afterwards. Builds the
# release binary first. Not a test: the number depends on the machine and its load.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${1:-2}"
samples="${2:-}"
cargo build --release --quiet --bin asgism
bin=target/release/asgism
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

echo "nproc $(nproc), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), load $(cut -d' ' -f1-3 /proc/loadavg)"
args=(sweep campaigns/paper-robustness.toml --out "$out/sweep" --jobs "$jobs")
if [ -n "$samples" ]; then
    args+=(--samples "$samples")
fi
TIMEFORMAT='%R %U %S'
{ time "$bin" "${args[@]}" >"$out/stdout" 2>"$out/stderr"; } 2>"$out/time"
read -r wall user sys <"$out/time"
tail -n 2 "$out/stdout" | head -n 1
echo "asgism ${args[*]/$out\/sweep/DIR}"
echo "wall time ${wall} s (jobs $jobs); CPU time ${user} s user + ${sys} s system; load after $(cut -d' ' -f1-3 /proc/loadavg)"
