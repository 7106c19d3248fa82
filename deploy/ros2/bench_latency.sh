#!/usr/bin/env bash
# Measurement-to-command latency of `asgism ros2 control` through DDS, free-running at
# the paper scene's 1 kHz (a benchmark, not a test; docs/ros2.md quotes its output):
#
#   bash deploy/ros2/bench_latency.sh [SECONDS [--set KEY=VALUE]...]
#
# (default 10 s = 10^4 control periods of the paper scene's 1 ms; e.g. `10 --set
# simulation.control_period=0.005` for 200 Hz).
#
# Starts the controller node and the robot node (`asgism ros2 sim`, real time, the
# newest command held) on one machine, both on RustDDS, on a DDS domain of their own.
# The robot stamps each /joint_states with the wall clock; the controller answers at
# its control period on the newest measurement and tags each command with the stamp
# of the measurement it used; the robot prints p50/p99/max of (arrival − stamp) over
# the commands it received: DDS there, waiting for the controller's next tick (up to
# one period), the law's update, DDS back. The load average is printed before and
# after.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "$root"
secs="${1:-10}"
shift || true
cargo build --release --quiet --bin asgism
domain="${ROS_DOMAIN_ID:-$(( 100 + $$ % 100 ))}"
set_args=(--set controller.kind=asg-ism-safe --set "simulation.duration=$secs" "$@")
echo "load before: $(cut -d' ' -f1-3 /proc/loadavg), $(nproc) cores"
target/release/asgism ros2 control --domain-id "$domain" "${set_args[@]}" \
    --duration "$((secs + 20))" --idle-exit 2 &
control=$!
trap 'kill "$control" 2>/dev/null || true' EXIT
target/release/asgism ros2 sim --domain-id "$domain" "${set_args[@]}" --timeout 20
wait "$control"
trap - EXIT
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
