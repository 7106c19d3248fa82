#!/usr/bin/env bash
# mppi under the robustness campaign's draws (docs/mppi.md, "Under the campaign's
# disturbances"): campaigns/paper-robustness.toml with its controller list replaced by
# ["mppi"], run for SAMPLES draws (default 20) twice, once with each
# `controller.mppi.initial_rates` ("reference", the default, and "measured", Nav2's
# odometry), --jobs 2. Prints each run's success line and its wall and CPU time.
#
#   bash bench/mppi_campaign.sh [SAMPLES]
#
# The campaign files and outputs go to a temporary directory that is removed afterwards.
# Builds the release binary first. Not a test: the times depend on the machine and its load.
set -euo pipefail
cd "$(dirname "$0")/.."
samples="${1:-20}"
cargo build --release --quiet --bin asgism
bin="$PWD/target/release/asgism"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
echo "nproc $(nproc), load $(cut -d' ' -f1-3 /proc/loadavg)"
for rates in reference measured; do
    sed -e 's/^controllers = .*/controllers = ["mppi"]/' \
        -e "s/^name = .*/name = \"mppi-$rates\"/" \
        -e "s/^set = \[\(.*\)\]/set = [\1, \"controller.mppi.initial_rates=$rates\"]/" \
        campaigns/paper-robustness.toml >"$tmp/mppi-$rates.toml"
    grep -q "initial_rates=$rates" "$tmp/mppi-$rates.toml"
    TIMEFORMAT="initial_rates = $rates: %R s wall, %U s user CPU"
    time "$bin" sweep "$tmp/mppi-$rates.toml" --samples "$samples" --jobs 2 --no-figures \
        --out "$tmp/out-$rates" 2>&1 | grep -o 'ran .*'
done
