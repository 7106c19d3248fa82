#!/usr/bin/env bash
# Peak memory (max RSS, /usr/bin/time) of `asgism sweep`, the numbers in
# docs/reliability.md ("Measured memory of a sweep"):
#   1. the first 30 s of `--samples 1000000` (a one-step campaign, the largest count):
#      memory before and while sampling must not grow with the sample count (at commit
#      8e7cd65, before the cap was lowered, `--samples 100000000` was measured too);
#   2. the first 60 s of campaigns/paper-robustness.toml with --samples 1000000;
#   3. the final phase (resume check, sort, summary) of 10^6 samples x 5 controllers:
#      a samples.csv of 5 x 10^6 valid rows is built from a real 2-sample sweep (the
#      rows of sample 0 with each index's own seed; the campaign samples nothing, so
#      every row passes the resume check) and resumed with nothing left to run.
# Usage: bash bench/sweep_memory.sh [ASGISM_BINARY]   (about 5 minutes, 1.3 GB of disk)
set -euo pipefail
bin=${1:-target/release/asgism}
repo=$(pwd)
w=$(mktemp -d)
trap 'rm -rf "$w"' EXIT
cat > "$w/one-step.toml" <<'T'
name = "one-step"
set = ["simulation.duration=0.001"]
controllers = ["asg-ism/look-ahead", "asg-ism/full-state", "apf", "smc", "dwa"]
samples = 2
seed = 1
T
rss() { /usr/bin/time -f "$1: %e s wall, max RSS %M kB" "${@:2}" > /dev/null 2>> "$w/log" || true; tail -1 "$w/log"; }
rss "1. --samples 1000000, first 30 s" timeout 30 "$bin" sweep "$w/one-step.toml" --samples 1000000 --jobs 1 --no-figures --out "$w/big"
rss "2. paper-robustness --samples 1000000, first 60 s" timeout 60 "$bin" sweep "$repo/campaigns/paper-robustness.toml" --samples 1000000 --jobs 2 --no-figures --out "$w/paper"
"$bin" sweep "$w/one-step.toml" --no-figures --out "$w/two" > /dev/null 2>&1
mkdir "$w/synth"
cp "$w/two/campaign.toml" "$w/two/base-scenario.toml" "$w/synth/"
python3 - "$w/two" "$w/synth" 1000000 <<'P'
import json, sys
src, dst, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
M = (1 << 64) - 1
def mix64(z):  # asgism_sim::sweep::rng::mix64
    z = (z + 0x9E3779B97F4A7C15) & M
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & M
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & M
    return z ^ (z >> 31)
def seed(c, i):  # rng::sample_seed
    return mix64(c ^ mix64((i * 0xD1B54A32D192ED03) & M))
lines = open(f"{src}/samples.csv").read().splitlines()
rows = [",".join(l.split(",")[2:]) for l in lines[1:] if l.startswith("0,")]
m = json.load(open(f"{src}/sweep.json"))
with open(f"{dst}/samples.csv", "w") as f:
    f.write(lines[0] + "\n")
    for i in reversed(range(n)):
        s = seed(m["seed"], i)
        f.write("".join(f"{i},{s},{r}\n" for r in rows))
m["samples"] = n
json.dump(m, open(f"{dst}/sweep.json", "w"), indent=2)
P
ls -l "$w/synth/samples.csv" | awk '{print "samples.csv of the final phase: " $5 " bytes"}'
rss "3. final phase of 10^6 samples x 5 controllers" "$bin" sweep "$w/one-step.toml" --samples 1000000 --resume --no-figures --out "$w/synth"
